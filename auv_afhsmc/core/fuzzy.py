"""The fuzzy layer-weight system of the paper (Table 2, Fig. 3).

Two inputs, e and e_dot, each normalized to [-1, 1] (saturating outside) with three triangular
sets N, Z, P peaking at -1, 0, 1 (Fig. 3). Nine rules map the pair to an output index -2..2
(Table 2: rows e_dot = +1, 0, -1; columns e = -1, 0, +1), the index to a singleton
[c1..c5] = [3, 2.5, 2, 2.5, 3], and the output k is their weighted average (zero-order Sugeno).
"""
from __future__ import annotations

from typing import Dict, Tuple

import numpy as np

LABELS = (-1, 0, 1)                                   # N, Z, P
#: Table 2: RULES[(e_dot label, e label)] = output index
RULES: Dict[Tuple[int, int], int] = {
    (1, -1): 0, (1, 0): -1, (1, 1): -2,
    (0, -1): 1, (0, 0): 0, (0, 1): -1,
    (-1, -1): 2, (-1, 0): 1, (-1, 1): 0,
}
#: output singletons by index -2..2
SINGLETONS: Dict[int, float] = {-2: 3.0, -1: 2.5, 0: 2.0, 1: 2.5, 2: 3.0}


def memberships(x: float) -> np.ndarray:
    """Degrees of N, Z, P for a normalized input (saturated to [-1, 1])."""
    x = min(1.0, max(-1.0, float(x)))
    return np.array([max(0.0, -x), 1.0 - abs(x), max(0.0, x)])


# rule table as a 3x3 array of singleton values, rows e_dot N Z P, columns e N Z P
_TABLE = np.array([[SINGLETONS[RULES[(ed, e)]] for e in LABELS] for ed in LABELS])


def layer_weight(e: float, e_dot: float) -> float:
    """k for normalized e and e_dot: the weighted average of the nine rule outputs."""
    w = np.outer(memberships(e_dot), memberships(e))
    return float(np.sum(w * _TABLE) / np.sum(w))


def basis(x: float) -> np.ndarray:
    """Normalized fuzzy basis functions (N, Z, P) of a normalized input: they sum to 1.

    Used by the adaptive approximator of the lumped uncertainty.
    """
    m = memberships(x)
    return m / np.sum(m)
