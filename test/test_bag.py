"""MCAP recordings: rosbag2 layout, and round trips checked by independent readers."""
import os
from pathlib import Path
import shutil

import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from rosbags.highlevel import AnyReader
from rosbags.typesys import get_typestore, Stores
import yaml

from auv_afhsmc.core.bag import BagError, read_bag, schema_text, type_hash
from auv_afhsmc.ros.messages import message_class

TOPICS = {'/auv/pose', '/auv/twist', '/auv/odom', '/auv/setpoint', '/auv/setpoint_twist',
          '/auv/cmd_wrench', '/auv/applied_wrench', '/auv/disturbance',
          '/auv/controller/state', '/clock', '/tf'}


def _flat(obj, prefix=''):
    """Flatten a decoded message (rclpy or rosbags) to {field path: value}."""
    out = {}
    if hasattr(obj, 'get_fields_and_field_types'):
        names = obj.get_fields_and_field_types().keys()
    elif hasattr(obj, '__dataclass_fields__'):
        names = [n for n in obj.__dataclass_fields__ if n != '__msgtype__']
    else:
        return {prefix: obj.tolist() if isinstance(obj, np.ndarray) else obj}
    for n in names:
        v = getattr(obj, n)
        if isinstance(v, (list, tuple)) or (hasattr(v, 'tolist') and not hasattr(
                v, 'get_fields_and_field_types')):
            v = list(v) if not hasattr(v, 'tolist') else v.tolist()
            if v and hasattr(v[0], '__dataclass_fields__') or v and hasattr(
                    v[0], 'get_fields_and_field_types'):
                for i, item in enumerate(v):
                    out.update(_flat(item, f'{prefix}{n}[{i}].'))
                continue
            out[prefix + n] = v
        else:
            out.update(_flat(v, prefix + n + '.'))
    return out


def test_recording_has_the_graph_topics_in_rosbag2_form(short_run):
    from mcap.reader import make_reader
    with open(short_run, 'rb') as f:
        r = make_reader(f)
        assert r.get_header().profile == 'ros2'
        s = r.get_summary()
        topics = {c.topic: c for c in s.channels.values()}
        assert set(topics) == TOPICS
        for ch in s.channels.values():
            sc = s.schemas[ch.schema_id]
            assert ch.message_encoding == 'cdr' and sc.encoding == 'ros2msg'
            assert sc.data.decode() == schema_text(sc.name)
            assert ch.metadata['topic_type_hash'] == type_hash(sc.name)
            qos = yaml.safe_load(ch.metadata['offered_qos_profiles'])
            assert qos[0]['reliability'] == 'reliable'
            assert qos[0]['deadline'] == {'sec': 9223372036, 'nsec': 854775807}
        assert {c.compression for c in s.chunk_indexes} == {'zstd'}
        meta = {m.name: m.metadata for m in r.iter_metadata()}
    assert 'rosbag2' in meta and 'auv_afhsmc' in meta
    info = yaml.safe_load(meta['rosbag2']['serialized_metadata'])['rosbag2_bagfile_information']
    assert info['version'] == 9 and info['storage_identifier'] == 'mcap'
    counts = {t['topic_metadata']['name']: t['message_count']
              for t in info['topics_with_message_count']}
    assert counts['/auv/pose'] == 601
    params = yaml.safe_load(meta['auv_afhsmc']['params_yaml'])
    assert params['/**/plant']['ros__parameters']['vehicle']['m'] == 18.5


def test_schema_text_matches_rosbag2_for_a_peer_bag(peer_bags):
    from mcap.reader import make_reader
    with open(peer_bags / 'talker.mcap', 'rb') as f:
        s = make_reader(f).get_summary()
    string = next(sc for sc in s.schemas.values() if sc.name == 'std_msgs/msg/String')
    assert schema_text('std_msgs/msg/String').encode() == string.data
    odom = schema_text('nav_msgs/msg/Odometry')
    deps = [line[5:] for line in odom.splitlines() if line.startswith('MSG: ')]
    assert deps[:2] == ['geometry_msgs/PoseWithCovariance', 'geometry_msgs/Pose']
    assert len(deps) == len(set(deps))


def test_rosbags_and_rclpy_decode_equal_values(short_run):
    """Every message decoded by rosbags (its own CDR parser) equals rclpy's decoding."""
    ours = read_bag(str(short_run))
    assert ours.truncated is None
    store = get_typestore(Stores.ROS2_JAZZY)
    n = 0
    with AnyReader([Path(short_run)], default_typestore=store) as reader:
        for (conn, _t, raw), mine in zip(reader.messages(), ours.messages):
            assert conn.topic == mine.topic
            theirs = reader.deserialize(raw, conn.msgtype)
            rc = deserialize_message(mine.data, message_class(mine.type_name))
            a, b = _flat(theirs), _flat(rc)
            assert a.keys() == b.keys(), conn.topic
            for k in a:
                assert a[k] == pytest.approx(b[k]) if not isinstance(a[k], str) \
                    else a[k] == b[k], (conn.topic, k)
            n += 1
    assert n == len(ours.messages) > 5000


def test_truncated_file_keeps_its_prefix(short_run, tmp_path):
    data = Path(short_run).read_bytes()
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(data[:len(data) // 2])
    got = read_bag(str(cut))
    assert got.truncated
    assert 0 < len(got.messages) < len(read_bag(str(short_run)).messages)


def test_corrupt_or_missing_files_give_one_clear_error(short_run, tmp_path):
    with pytest.raises(BagError, match='no such file'):
        read_bag(str(tmp_path / 'nope.mcap'))
    junk = tmp_path / 'junk.mcap'
    junk.write_bytes(b'not an mcap file at all')
    with pytest.raises(BagError, match='not an MCAP'):
        read_bag(str(junk))
    data = bytearray(Path(short_run).read_bytes())
    # a flipped byte inside the compressed records of a chunk (what a CRC guards; a byte of
    # a message index, which the reader does not need, would pass unnoticed)
    from mcap.reader import make_reader
    with open(short_run, 'rb') as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    c = chunks[len(chunks) // 3]
    data[c.chunk_start_offset + c.chunk_length // 2] ^= 0xFF
    flipped = tmp_path / 'flipped.mcap'
    flipped.write_bytes(bytes(data))
    got = read_bag(str(flipped))
    # told as corrupt (by the chunk's CRC or by the decompressor), the messages before kept
    assert got.truncated and ('crc' in got.truncated.lower() or
                              'corrupt' in got.truncated.lower()), got.truncated
    assert got.messages, 'the chunks before the flipped one are lost'


def test_reads_peer_bags_written_by_rosbag2(tmp_path, peer_bags):
    peer = peer_bags
    got = read_bag(str(peer / 'talker.mcap'))
    assert sum(1 for m in got.messages if m.topic == '/topic') == 10
    bag_dir = tmp_path / 'bag'
    shutil.copytree(peer / 'talker_bag', bag_dir)
    assert len(read_bag(str(bag_dir)).messages) == 20


def test_report_gives_one_line_for_bad_files_and_reports_a_truncated_prefix(short_run, tmp_path):
    import subprocess
    import sys
    data = Path(short_run).read_bytes()
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(data[:len(data) // 2])
    flipped = bytearray(data)
    # the top byte of the length of the record after the header: the reader meets a record
    # longer than the file. (Byte 40, a low byte of it, gave a length that by chance of the
    # metadata's size re-aligned the reader on a later record, and the file read whole.)
    after_header = 8 + 1 + 8 + int.from_bytes(data[9:17], 'little')   # magic, op, length
    flipped[after_header + 8] ^= 0xFF        # its opcode, then its length's 8 bytes
    bad = tmp_path / 'bad.mcap'
    bad.write_bytes(bytes(flipped))
    # a byte of the first metadata record's text: the reader reads past it, and every
    # message survives, but the file is not what was written (the data section's CRC)
    meta = bytearray(data)
    meta[data.index(b'auv_afhsmc', 40) + 3] ^= 0x01
    damaged = tmp_path / 'damaged.mcap'
    damaged.write_bytes(bytes(meta))
    junk = tmp_path / 'junk.mcap'
    junk.write_bytes(b'not an mcap file at all')

    def report(path):
        return subprocess.run([sys.executable, '-m', 'auv_afhsmc.cli', 'report', str(path)],
                              capture_output=True, text=True, timeout=120)
    for path in (tmp_path / 'missing.mcap', junk):
        res = report(path)
        assert res.returncode == 2, res.stderr
        assert len(res.stderr.strip().splitlines()) == 1 and 'Traceback' not in res.stderr
    res = report(cut)
    assert res.returncode == 0, res.stderr
    assert 'x ' in res.stdout and 'cut short' in res.stdout + res.stderr
    res = report(bad)
    assert 'Traceback' not in res.stderr
    assert res.returncode == 2 and 'unreadable' in res.stderr, res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    res = report(damaged)
    assert res.returncode == 0, res.stderr
    assert 'damaged' in res.stdout and 'x ' in res.stdout, res.stdout
    got = read_bag(str(damaged))
    assert got.damaged and got.truncated is None
    assert [m.data for m in got.messages] == [m.data for m in read_bag(str(short_run)).messages]
    env = dict(os.environ, ROS_DOMAIN_ID=str(90 + os.getpid() % 9))
    res = subprocess.run([sys.executable, '-m', 'auv_afhsmc.cli', 'play', str(damaged),
                          '--wait', '0', '--rate', '50'], capture_output=True, text=True,
                         timeout=120, env=env)
    assert res.returncode == 0 and 'is damaged' in res.stderr, res.stderr


def test_a_rosbag2_folder_reads_its_listed_files_in_order_or_says_what_is_wrong(short_run,
                                                                                tmp_path):
    data = Path(short_run).read_bytes()
    want = [m.data for m in read_bag(str(short_run)).messages]
    folder = tmp_path / 'split'
    folder.mkdir()
    for name in ('run_2.mcap', 'run_10.mcap'):
        (folder / name).write_bytes(data)
    files = ['run_10.mcap', 'run_2.mcap']
    info = {'rosbag2_bagfile_information': {'relative_file_paths': files}}
    (folder / 'metadata.yaml').write_text(yaml.safe_dump(info))
    got = read_bag(str(folder))
    assert [m.data for m in got.messages] == want + want and got.damaged is None
    # without a readable metadata.yaml: the .mcap files in natural order, and why
    (folder / 'metadata.yaml').write_text('rosbag2_bagfile_information: [')
    got = read_bag(str(folder))
    assert len(got.messages) == 2 * len(want) and 'metadata.yaml' in got.damaged
    for files, why in ((['gone.mcap'], 'missing'), (['../run_2.mcap'], 'outside')):
        info['rosbag2_bagfile_information']['relative_file_paths'] = files
        (folder / 'metadata.yaml').write_text(yaml.safe_dump(info))
        with pytest.raises(BagError, match=why):
            read_bag(str(folder))


def test_the_packed_chunk_index_writes_the_same_file_and_keeps_little(tmp_path):
    """The summary's chunk index, one entry a chunk, is kept packed: the file is byte for byte
    the mcap writer's own, and what is kept a chunk is a small part of its dict of offsets."""
    import tracemalloc
    from mcap.reader import make_reader
    from auv_afhsmc.core.bag import BagWriter
    topics = [f'/auv{k}/{t}' for k in range(1, 5) for t in ('pose', 'twist', 'odom', 'cmd')]
    files = {}
    kept = {}
    for compact in (False, True):
        (tmp_path / str(compact)).mkdir()
        path = tmp_path / str(compact) / 'run.mcap'        # the same name: the same metadata
        w = BagWriter(str(path), chunk_size=4096, compact_index=compact)
        for t in topics:
            w.add_topic(t, 'geometry_msgs/msg/PoseStamped')
        tracemalloc.start()
        before = tracemalloc.get_traced_memory()[0]
        for i in range(40000):
            w.write(topics[i % len(topics)], bytes(200), i * 1000, i * 1000)
        kept[compact] = tracemalloc.get_traced_memory()[0] - before
        tracemalloc.stop()
        w.close()
        files[compact] = path.read_bytes()
    assert files[True] == files[False]
    with open(tmp_path / 'True' / 'run.mcap', 'rb') as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    assert len(chunks) > 1500 and all(c.message_index_offsets for c in chunks)
    assert kept[True] < 0.25 * kept[False], kept
