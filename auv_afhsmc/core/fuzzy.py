"""The fuzzy layer-weight system of the paper (Table 2, Fig. 3).

Two inputs, e and e_dot, each normalized to [-1, 1] (saturating outside) with three triangular
sets N, Z, P peaking at -1, 0, 1 (Fig. 3). Nine rules map the pair to an output index -2..2
(Table 2: rows e_dot = +1, 0, -1; columns e = -1, 0, +1), the index to a singleton
[c1..c5] = [3, 2.5, 2, 2.5, 3], and the output k is their weighted average (zero-order Sugeno).
"""
from __future__ import annotations

from typing import Dict, Tuple

import numpy as np

from .jit import njit

LABELS = (-1, 0, 1)                                   # N, Z, P
#: Table 2: RULES[(e_dot label, e label)] = output index
RULES: Dict[Tuple[int, int], int] = {
    (1, -1): 0, (1, 0): -1, (1, 1): -2,
    (0, -1): 1, (0, 0): 0, (0, 1): -1,
    (-1, -1): 2, (-1, 0): 1, (-1, 1): 0,
}
#: output singletons by index -2..2
SINGLETONS: Dict[int, float] = {-2: 3.0, -1: 2.5, 0: 2.0, 1: 2.5, 2: 3.0}


# rule table as a 3x3 array of singleton values, rows e_dot N Z P, columns e N Z P
_TABLE = np.array([[SINGLETONS[RULES[(ed, e)]] for e in LABELS] for ed in LABELS])


@njit
def memberships_kernel(x: float, out: np.ndarray) -> None:
    """Degrees of N, Z, P of a normalized input (saturated to [-1, 1]) into ``out``."""
    x = min(1.0, max(-1.0, x))
    out[0] = max(0.0, -x)
    out[1] = 1.0 - abs(x)
    out[2] = max(0.0, x)


@njit
def _degrees(x: float) -> Tuple[float, float, float]:
    """:func:`memberships_kernel` as a tuple (no array)."""
    x = min(1.0, max(-1.0, x))
    return max(0.0, -x), 1.0 - abs(x), max(0.0, x)


@njit
def layer_weight_kernel(e: float, e_dot: float) -> float:
    """k for normalized e and e_dot: the weighted average of the nine rule outputs."""
    me, md = _degrees(e), _degrees(e_dot)
    num, den = 0.0, 0.0
    for i in range(3):
        for j in range(3):
            w = md[i] * me[j]
            num += w * _TABLE[i, j]
            den += w
    return num / den


@njit
def basis_kernel(x: float, out: np.ndarray) -> None:
    """Normalized basis functions (N, Z, P) of a normalized input into ``out``: they sum to 1."""
    memberships_kernel(x, out)
    total = out[0] + out[1] + out[2]
    for i in range(3):
        out[i] /= total


def memberships(x: float) -> np.ndarray:
    """Degrees of N, Z, P for a normalized input (saturated to [-1, 1])."""
    out = np.empty(3)
    memberships_kernel(float(x), out)
    return out


def layer_weight(e: float, e_dot: float) -> float:
    """k for normalized e and e_dot: the weighted average of the nine rule outputs."""
    return float(layer_weight_kernel(float(e), float(e_dot)))


def basis(x: float) -> np.ndarray:
    """Normalized fuzzy basis functions (N, Z, P) of a normalized input: they sum to 1.

    Used by the adaptive approximator of the lumped uncertainty.
    """
    out = np.empty(3)
    basis_kernel(float(x), out)
    return out
