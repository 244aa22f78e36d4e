"""Named layouts of the packed float vectors the kernels share.

A kernel reads a packed vector (a law's state, the guidance's output, the nominal model) by
index; :class:`Layout` declares each vector once as a list of named fields with their sizes,
and every index a kernel uses is an offset taken from it. numba reads module-level integers
as constants, so ``L_THETA = LAW_STATE.at('theta')`` compiles as the literal would.
"""
from __future__ import annotations

from typing import Dict, Iterable, Mapping, Sequence, Tuple, Union

import numpy as np

Field = Union[str, Tuple[str, int]]


class Layout:
    """Fields of a packed vector in order, each ``name`` (one float) or ``(name, size)``.

    :param name: what the vector is, for messages.
    :param fields: the fields; the last may be open-ended (``size`` -1, what follows).
    """

    def __init__(self, name: str, fields: Iterable[Field]) -> None:
        self.name = name
        self.offsets: Dict[str, int] = {}
        self.sizes: Dict[str, int] = {}
        at = 0
        items = [(f, 1) if isinstance(f, str) else f for f in fields]
        for i, (field, size) in enumerate(items):
            if field in self.offsets:
                raise ValueError(f'{name}: field {field!r} twice')
            if size < 0 and i != len(items) - 1:
                raise ValueError(f'{name}: only the last field may be open-ended')
            self.offsets[field], self.sizes[field] = at, size
            at += max(size, 0)
        self.size = at           # of the fixed fields

    @property
    def names(self) -> Tuple[str, ...]:
        return tuple(self.offsets)

    def at(self, field: str) -> int:
        """The index of ``field``'s first float."""
        return self.offsets[field]

    def slice(self, field: str, n: int = 0) -> slice:
        """Where ``field`` lies (an open-ended field: its ``n`` floats)."""
        size = self.sizes[field]
        return slice(self.offsets[field], self.offsets[field] + (n if size < 0 else size))

    def pack(self, values: Mapping[str, Union[float, Sequence[float], np.ndarray]]
             ) -> np.ndarray:
        """The vector of ``values``, every field given, each of its size (row-major)."""
        missing = set(self.offsets) - set(values)
        extra = set(values) - set(self.offsets)
        if missing or extra:
            raise ValueError(f'{self.name}: missing {sorted(missing)}, unknown {sorted(extra)}')
        parts = []
        for field, size in self.sizes.items():
            v = np.asarray(values[field], dtype=float).ravel()
            if size >= 0 and v.size != size:
                raise ValueError(f'{self.name}: {field} has {v.size} floats, not {size}')
            parts.append(v)
        return np.concatenate(parts)

    def unpack(self, vector: np.ndarray, n: int = 0) -> Dict[str, np.ndarray]:
        """Each field's floats of ``vector`` (an open-ended one: ``n`` of them)."""
        return {f: vector[self.slice(f, n)] for f in self.offsets}
