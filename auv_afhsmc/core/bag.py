"""rosbag2-compatible MCAP writing and robust reading, without rclpy (docs/recordings.md).

Messages arrive here already serialized (CDR bytes as rclpy produces them); this module only
builds the ``ros2msg`` schema text from the installed ``.msg`` files, the channel metadata
(``offered_qos_profiles``, ``topic_type_hash``) and the MCAP records.
"""
from __future__ import annotations

import json
import os
from pathlib import Path
import re
import struct
import sys
from typing import Any, Dict, Iterator, List, Mapping, NamedTuple, Optional, Sequence, Tuple
import zlib

from mcap.exceptions import McapError
from mcap.data_stream import RecordBuilder
from mcap.records import Channel, ChunkIndex, DataEnd, Message, Schema
from mcap.stream_reader import CRCValidationError, StreamReader
from mcap.writer import CompressionType, Writer
import yaml

PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
              'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}
SEPARATOR = '=' * 80
INFINITE = {'sec': 9223372036, 'nsec': 854775807}   # rmw's "infinite" duration


class BagError(Exception):
    """A recording that cannot be read (missing, not MCAP, corrupt); one-line message."""


# --- message definitions -------------------------------------------------------------------
def share_dirs() -> List[Path]:
    """Where ``<pkg>/msg/<Type>.msg`` files live: AMENT_PREFIX_PATH, then this Python's prefix."""
    dirs = [Path(p) / 'share' for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)
            if p]
    dirs.append(Path(sys.prefix) / 'share')
    return dirs


def _msg_file(type_name: str, suffix: str) -> Path:
    pkg, _, name = _split(type_name)
    for d in share_dirs():
        f = d / pkg / 'msg' / f'{name}{suffix}'
        if f.is_file():
            return f
    raise FileNotFoundError(f'no definition of {type_name} ({pkg}/msg/{name}{suffix}) under '
                            f'{", ".join(map(str, share_dirs()))}')


def _split(type_name: str) -> Tuple[str, str, str]:
    parts = type_name.split('/')
    if len(parts) == 3:
        return parts[0], parts[1], parts[2]
    if len(parts) == 2:
        return parts[0], 'msg', parts[1]
    raise ValueError(f'not a message type name: {type_name!r}')


def _dependencies(text: str, pkg: str) -> List[str]:
    """Message types a ``.msg`` text uses (``pkg/Type``), sorted, without duplicates."""
    deps = set()
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        base = re.sub(r'(\[.*\])$', '', line.split()[0])
        base = re.sub(r'<=\d+$', '', base)
        if base in PRIMITIVES:
            continue
        deps.add(base if '/' in base else f'{pkg}/{base}')
    return sorted(deps)


def schema_text(type_name: str) -> str:
    """The ``ros2msg`` schema of a type, byte-identical to rosbag2's.

    The top-level text, then each dependency depth-first (alphabetical within a file, each
    type once) after a line of 80 ``=`` and ``MSG: pkg/Type``.
    """
    pkg, _, name = _split(type_name)
    top = _msg_file(type_name, '.msg').read_text()
    out = [top]
    seen = set()

    def visit(text: str, p: str) -> None:
        for dep in _dependencies(text, p):
            if dep in seen:
                continue
            seen.add(dep)
            dtext = _msg_file(dep, '.msg').read_text()
            out.append(f'{SEPARATOR}\nMSG: {dep}\n{dtext}')
            visit(dtext, dep.split('/')[0])

    visit(top, pkg)
    return ''.join(out)


def type_hash(type_name: str) -> str:
    """The RIHS01 type hash of a message type, from its installed ``.json`` description."""
    data = json.loads(_msg_file(type_name, '.json').read_text())
    return data['type_hashes'][0]['hash_string']


# --- QoS -----------------------------------------------------------------------------------
def stamp_offset(type_name: str) -> bool:
    """Whether a type's first field is a std_msgs/Header or a builtin_interfaces/Time, so the
    stamp can be read from the serialized bytes without deserializing (:func:`cdr_stamp`)."""
    try:
        text = schema_text(type_name)
    except (FileNotFoundError, KeyError, ValueError):
        return False
    for line in text.split('\n'):
        line = line.split('#', 1)[0].strip()
        if line:
            return line.split()[0] in ('std_msgs/Header', 'Header', 'builtin_interfaces/Time')
    return False


def cdr_stamp(data: bytes) -> Optional[int]:
    """The leading Time (sec int32, nanosec uint32) of a CDR message, in ns, or None.

    In CDR the 4-byte encapsulation header comes first; a Header or Time at the start of the
    message begins right after it, aligned, in the byte order the encapsulation names.
    """
    if len(data) < 12:
        return None
    order = '<' if data[1] in (1, 3) else '>'
    sec, nsec = struct.unpack_from(order + 'iI', data, 4)
    return sec * 1_000_000_000 + nsec


def qos_dict(history: str = 'keep_last', depth: int = 10, reliability: str = 'reliable',
             durability: str = 'volatile', liveliness: str = 'automatic',
             deadline: Optional[Mapping[str, int]] = None,
             lifespan: Optional[Mapping[str, int]] = None,
             lease: Optional[Mapping[str, int]] = None) -> Dict[str, Any]:
    """One offered QoS profile in rosbag2's Jazzy (metadata version 9) form."""
    return {'history': history, 'depth': int(depth), 'reliability': reliability,
            'durability': durability, 'deadline': dict(deadline or INFINITE),
            'lifespan': dict(lifespan or INFINITE), 'liveliness': liveliness,
            'liveliness_lease_duration': dict(lease or INFINITE),
            'avoid_ros_namespace_conventions': False}


def qos_yaml(profiles: Sequence[Mapping[str, Any]]) -> str:
    """The ``offered_qos_profiles`` channel metadata text (a YAML list)."""
    if not profiles:
        return ''
    return yaml.safe_dump([dict(p) for p in profiles], sort_keys=False,
                          default_flow_style=False).rstrip('\n')


# --- writing -------------------------------------------------------------------------------
class PackedIndex:
    """The chunk index entries of a summary kept as their serialized records, compressed in
    one stream (an entry's offsets are mostly zero bytes): what the summary writes of them,
    without an object and a dict of offsets per chunk."""

    def __init__(self) -> None:
        self._zip = zlib.compressobj(6)
        self._parts: List[bytes] = []

    def add(self, record: Any) -> None:
        """Append a record (anything with ``write(RecordBuilder)``)."""
        builder = RecordBuilder()
        record.write(builder)
        part = self._zip.compress(builder.end())
        if part:
            self._parts.append(part)

    def write(self, stream: RecordBuilder) -> None:
        """Write every record added, in order (once: the stream is closed after)."""
        self._parts.append(self._zip.flush())
        stream.write(zlib.decompress(b''.join(self._parts)))
        self._parts = []


class BagWriter:
    """Writes a rosbag2-compatible MCAP file (profile ``ros2``, zstd chunks).

    Messages must be added with non-decreasing log times for strict readers; the writer does not
    reorder. Call :meth:`close` (or use it as a context manager) to write the summary; a file
    cut short before that is still readable up to its last complete chunk, and chunks are
    flushed to disk as they complete.

    The summary's chunk index has to be kept until the file is closed, one entry a chunk. The
    mcap writer keeps each as an object with a dict of offsets per channel (about 2.4 KB a chunk
    with 36 channels: 12 MB over a 30 min fleet soak); this writer packs each entry into its
    serialized record, compressed, as soon as the chunk is written (:class:`PackedIndex`), so
    the file is the same byte for byte and the memory grows far slower. ``~/split`` starts a
    new index.

    :param chunk_size: bytes per chunk before compression; smaller loses less on a crash.
    :param compact_index: pack the chunk index as described (False: the mcap writer's own).
    """

    def __init__(self, path: str, chunk_size: int = 256 * 1024,
                 compression: str = 'zstd', compact_index: bool = True) -> None:
        self.path = str(path)
        Path(self.path).parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, 'wb')
        comp = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
                'none': CompressionType.NONE}[compression]
        # the data section's CRC (in DataEnd) lets a reader tell a damaged record outside the
        # chunks (a schema, a channel, a metadata record), which no other CRC covers
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=comp,
                              enable_data_crcs=True)
        self._writer.start(profile='ros2', library='auv_afhsmc')
        self._schemas: Dict[str, int] = {}
        self._channels: Dict[str, int] = {}
        self._types: Dict[str, str] = {}
        self._qos: Dict[str, str] = {}
        self.counts: Dict[str, int] = {}
        #: messages in the chunks completed and flushed to disk: what survives a crash [-]
        self.on_disk = 0
        #: log time of the first message of the open chunk, if it holds any [ns]
        self.open_since: Optional[int] = None
        self._start: Optional[int] = None
        self._end = 0
        self._closed = False
        # the mcap writer's list of chunk index entries (None: not packed)
        self._indexes: Optional[list] = getattr(self._writer, '_Writer__chunk_indices', None) \
            if compact_index else None

    def __enter__(self) -> 'BagWriter':
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    @property
    def size(self) -> int:
        """Bytes written to the file so far [bytes]: its header and the completed chunks (the
        open chunk stays in memory until it completes); the whole file once closed."""
        return os.path.getsize(self.path) if self._closed else self._file.tell()

    @property
    def in_open_chunk(self) -> int:
        """Messages in the open chunk, still in memory: what a crash would lose now [-]."""
        return sum(self.counts.values()) - self.on_disk

    @property
    def open_span(self) -> float:
        """Log time from the open chunk's first message to the last one written [s]."""
        return 0.0 if self.open_since is None else (self._end - self.open_since) * 1e-9

    def has_topic(self, topic: str) -> bool:
        """Whether a channel for ``topic`` exists."""
        return topic in self._channels

    def add_topic(self, topic: str, type_name: str,
                  qos_profiles: Sequence[Mapping[str, Any]] = (),
                  hash_string: Optional[str] = None) -> int:
        """Register a channel (once per topic); returns its id."""
        if topic in self._channels:
            return self._channels[topic]
        type_name = '/'.join(_split(type_name))     # pkg/msg/Type
        if type_name not in self._schemas:
            self._schemas[type_name] = self._writer.register_schema(
                name=type_name, encoding='ros2msg', data=schema_text(type_name).encode())
        meta = {'offered_qos_profiles': qos_yaml(qos_profiles)}
        try:
            meta['topic_type_hash'] = hash_string or type_hash(type_name)
        except (FileNotFoundError, KeyError, ValueError):
            pass
        cid = self._writer.register_channel(topic=topic, message_encoding='cdr',
                                            schema_id=self._schemas[type_name], metadata=meta)
        self._channels[topic] = cid
        self._types[topic] = type_name
        self._qos[topic] = meta['offered_qos_profiles']
        self.counts[topic] = 0
        return cid

    def write(self, topic: str, data: bytes, log_time: int,
              publish_time: Optional[int] = None) -> None:
        """Add one serialized message; times in nanoseconds."""
        cid = self._channels[topic]
        seq = self.counts[topic]
        before = self._file.tell()
        self._writer.add_message(channel_id=cid, log_time=int(log_time), data=bytes(data),
                                 publish_time=int(log_time if publish_time is None
                                                  else publish_time), sequence=seq)
        self.counts[topic] = seq + 1
        if self.open_since is None:
            self.open_since = int(log_time)
        if self._file.tell() != before:
            self._file.flush()   # a chunk was completed (with this message): put it on disk
            self.on_disk = sum(self.counts.values())
            self.open_since = None
            self._pack_indexes()
        self._start = log_time if self._start is None else min(self._start, log_time)
        self._end = max(self._end, log_time)

    def _pack_indexes(self) -> None:
        """Move the chunk index entries written since the last call into the packed index,
        which stands first in the writer's list (it holds every older entry, in order)."""
        if self._indexes is None:
            return
        if not self._indexes or not isinstance(self._indexes[0], PackedIndex):
            self._indexes.insert(0, PackedIndex())
        new = self._indexes[1:]
        if not all(isinstance(entry, ChunkIndex) for entry in new):
            return                  # not the layout this was written for: leave it alone
        for entry in new:
            self._indexes[0].add(entry)
        del self._indexes[1:]

    def add_metadata(self, name: str, values: Mapping[str, str]) -> None:
        """An MCAP metadata record (string to string)."""
        self._writer.add_metadata(name, {k: str(v) for k, v in values.items()})

    def add_attachment(self, name: str, data: bytes, media_type: str,
                       log_time: int = 0) -> None:
        """An MCAP attachment (for example the run's configuration as YAML)."""
        self._writer.add_attachment(create_time=log_time, log_time=log_time, name=name,
                                    media_type=media_type, data=data)

    def rosbag2_metadata(self) -> Dict[str, Any]:
        """rosbag2's ``rosbag2_bagfile_information`` (version 9) for this file."""
        start = self._start or 0
        topics = []
        for topic, type_name in self._types.items():
            try:
                hash_string = type_hash(type_name)
            except (FileNotFoundError, KeyError, ValueError):
                hash_string = ''
            topics.append({'topic_metadata': {
                'name': topic, 'type': type_name, 'serialization_format': 'cdr',
                'offered_qos_profiles': self._qos[topic], 'type_description_hash': hash_string},
                'message_count': self.counts[topic]})
        return {'rosbag2_bagfile_information': {
            'version': 9, 'storage_identifier': 'mcap',
            'duration': {'nanoseconds': max(0, self._end - start)},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': sum(self.counts.values()),
            'topics_with_message_count': topics,
            'compression_format': '', 'compression_mode': '',
            'relative_file_paths': [os.path.basename(self.path)],
            'files': [{'path': os.path.basename(self.path),
                       'starting_time': {'nanoseconds_since_epoch': start},
                       'duration': {'nanoseconds': max(0, self._end - start)},
                       'message_count': sum(self.counts.values())}],
            'custom_data': {}, 'ros_distro': 'jazzy'}}

    def abandon(self) -> None:
        """Close the file after a failed write, without a summary: what is on disk stays as it
        is (its complete chunks readable as a cut-short file); the unwritten rest is dropped."""
        if self._closed:
            return
        self._closed = True
        try:
            self._file.close()
        except OSError:
            pass        # the same fault again, flushing what it could not write before

    def close(self, bag_dir_metadata: bool = False) -> None:
        """Write the ``rosbag2`` metadata record and the summary; optionally metadata.yaml."""
        if self._closed:
            return
        self._closed = True
        info = self.rosbag2_metadata()
        self._writer.add_metadata('rosbag2', {'serialized_metadata': yaml.safe_dump(
            info, sort_keys=False)})
        self._writer.finish()
        self._file.close()
        if bag_dir_metadata:
            meta = Path(self.path).parent / 'metadata.yaml'
            meta.write_text(yaml.safe_dump(info, sort_keys=False))


# --- reading -------------------------------------------------------------------------------
class RawMessage(NamedTuple):
    """One message of a recording, still serialized."""

    topic: str
    type_name: str
    log_time: int
    publish_time: int
    data: bytes
    qos: str


class BagContents(NamedTuple):
    """What :func:`read_bag` found."""

    messages: List[RawMessage]
    topics: Dict[str, str]              # topic -> type
    metadata: Dict[str, Dict[str, str]]
    attachments: Dict[str, bytes]
    truncated: Optional[str]            # why reading stopped early, or None
    #: a damage the reader read past (a record outside the chunks whose bytes the data
    #: section's CRC does not match), or None; the messages may all be there
    damaged: Optional[str] = None


def read_bag(path: str, topics: Optional[Sequence[str]] = None) -> BagContents:
    """Read every message of an MCAP file in file order, tolerating a cut-short file.

    A rosbag2 folder gives the files its metadata.yaml lists, one after another (a split
    recording); with a metadata.yaml that cannot be read, its .mcap files in natural order and
    the reason in ``damaged``. A file that ends early (a crash) gives the messages of its
    complete records and the reason in ``truncated``. CRCs are checked: each chunk's, and the
    data section's (when the writer stored one, as ours does), whose mismatch is told in
    ``damaged``.

    :raises BagError: when the file is missing, not MCAP, or corrupt before any message.
    """
    if not os.path.exists(path):
        raise BagError(f'{path}: no such file')
    if os.path.isdir(path):
        return _read_folder(path, topics)
    return _read_file(path, topics)


def _natural(p: Path) -> Tuple[str, int]:
    """Sort key of a bag's files: bag_2.mcap before bag_10.mcap."""
    m = re.match(r'(.*?)(\d*)$', p.stem)
    return m.group(1), int(m.group(2) or -1)


def bag_folder_files(path: str) -> Tuple[List[str], Optional[str]]:
    """The files of a rosbag2 folder, in order: those its metadata.yaml lists
    (``relative_file_paths``), or, when it has none or it cannot be read, its .mcap files in
    natural order with the reason metadata.yaml was passed over.

    :raises BagError: a file listed that is missing or outside the folder, or a folder with no
        .mcap file at all.
    """
    folder = Path(path)
    meta = folder / 'metadata.yaml'
    why = None
    listed: Optional[List[str]] = None
    if meta.is_file():
        try:
            info = yaml.safe_load(meta.read_text(errors='replace'))
            files = info['rosbag2_bagfile_information']['relative_file_paths']
            if not isinstance(files, list) or not files or \
                    not all(isinstance(f, str) and f for f in files):
                raise TypeError('relative_file_paths is not a list of file names')
            listed = files
        except (yaml.YAMLError, TypeError, KeyError, ValueError) as exc:
            why = f'metadata.yaml unreadable ({type(exc).__name__}: {str(exc)[:120]})'
    if listed is not None:
        out: List[str] = []
        for name in listed:
            f = (folder / name)
            if f.resolve().parent != folder.resolve():
                raise BagError(f'{path}: metadata.yaml lists {name!r}, outside the folder')
            if not f.is_file():
                raise BagError(f'{path}: metadata.yaml lists {name!r}, which is missing')
            if str(f) not in out:
                out.append(str(f))
        return out, None
    found = sorted(folder.glob('*.mcap'), key=_natural)
    if not found:
        raise BagError(f'{path}: a directory without an .mcap file')
    return [str(f) for f in found], why


def _read_folder(path: str, topics: Optional[Sequence[str]]) -> BagContents:
    """A rosbag2 folder: its files read one after another, as one recording."""
    files, why = bag_folder_files(path)
    parts = [_read_file(f, topics) for f in files]
    topic_types: Dict[str, str] = {}
    metadata: Dict[str, Dict[str, str]] = {}
    attachments: Dict[str, bytes] = {}
    for part in parts:
        topic_types.update(part.topics)
        metadata.update(part.metadata)
        attachments.update(part.attachments)
    faults = [f'{os.path.basename(f)}: {part.truncated}' for f, part in zip(files, parts)
              if part.truncated]
    damage = [why] if why else []
    damage += [f'{os.path.basename(f)}: {part.damaged}' for f, part in zip(files, parts)
               if part.damaged]
    return BagContents([m for part in parts for m in part.messages], topic_types, metadata,
                       attachments, '; '.join(faults) or None, '; '.join(damage) or None)


def _read_file(path: str, topics: Optional[Sequence[str]]) -> BagContents:
    """One MCAP file (see :func:`read_bag`)."""
    wanted = set(topics) if topics else None
    schemas: Dict[int, Schema] = {}
    channels: Dict[int, Channel] = {}
    out: List[RawMessage] = []
    metadata: Dict[str, Dict[str, str]] = {}
    attachments: Dict[str, bytes] = {}
    truncated = None
    damaged = None
    with open(path, 'rb') as f:
        magic = f.read(8)
        if magic != b'\x89MCAP0\r\n':
            raise BagError(f'{path}: not an MCAP file')
        f.seek(0)
        reader = StreamReader(f, skip_magic=False, validate_crcs=True)
        try:
            for rec in reader.records:
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    channels[rec.id] = rec
                elif isinstance(rec, Message):
                    ch = channels.get(rec.channel_id)
                    if ch is None or (wanted is not None and ch.topic not in wanted):
                        continue
                    sc = schemas.get(ch.schema_id)
                    out.append(RawMessage(ch.topic, sc.name if sc else '', rec.log_time,
                                          rec.publish_time, rec.data,
                                          ch.metadata.get('offered_qos_profiles', '')))
                elif type(rec).__name__ == 'Metadata':
                    metadata[rec.name] = dict(rec.metadata)
                elif type(rec).__name__ == 'Attachment':
                    attachments[rec.name] = rec.data
        except CRCValidationError as exc:
            if isinstance(exc.record, DataEnd):
                # every record was read; one outside the chunks (no CRC of its own) is not
                # what was written
                damaged = ('the data section does not match its CRC: a record outside the '
                           'chunks (header, schema, channel, metadata) is damaged')
            else:
                truncated = f'{type(exc).__name__}: {exc}'
        except decompression_errors() as exc:
            # what the decompressor says of a damaged chunk varies with the damage ("buffer
            # too small", "unknown frame"): told as what it is
            truncated = f'corrupt chunk, it does not decompress ({type(exc).__name__}: {exc})'
        except (McapError, EOFError, ValueError, KeyError, struct_error()) as exc:
            truncated = f'{type(exc).__name__}: {exc}'
        except MemoryError:
            # a corrupt record length: the reader asked for that many bytes at once
            truncated = 'corrupt record length (a buffer past any file size was asked for)'
        if truncated and not out and not channels:
            raise BagError(f'{path}: unreadable MCAP ({truncated})') from None
    types = {c.topic: (schemas[c.schema_id].name if c.schema_id in schemas else '')
             for c in channels.values()}
    return BagContents(out, types, metadata, attachments, truncated, damaged)


def decompression_errors() -> Tuple[type, ...]:
    """What a corrupt compressed chunk raises (zstandard's error, when installed): a flipped
    byte there is often caught by the decompressor before the chunk's CRC."""
    try:
        import zstandard
    except ImportError:
        return ()
    return (zstandard.ZstdError,)


def struct_error() -> type:
    """struct.error, named for the except clause above."""
    import struct
    return struct.error


def iter_topic(contents: BagContents, topic: str) -> Iterator[RawMessage]:
    """The messages of one topic, in file order."""
    return (m for m in contents.messages if m.topic == topic)
