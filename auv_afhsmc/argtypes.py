"""argparse types that refuse what makes no sense with a reason (argparse then prints it and
exits with status 2): a negative, zero, NaN or infinite duration, a count below one."""
from __future__ import annotations

import argparse
import math
from typing import Callable


def _number(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not a number') from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f'{text!r} is not a finite number')
    return v


def finite(text: str) -> float:
    """A finite number."""
    return _number(text)


def positive(text: str) -> float:
    """A finite number > 0."""
    v = _number(text)
    if v <= 0.0:
        raise argparse.ArgumentTypeError(f'must be > 0, got {text}')
    return v


def non_negative(text: str) -> float:
    """A finite number >= 0."""
    v = _number(text)
    if v < 0.0:
        raise argparse.ArgumentTypeError(f'must be >= 0, got {text}')
    return v


def count(minimum: int) -> Callable[[str], int]:
    """An integer >= ``minimum``."""
    def _count(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f'{text!r} is not an integer') from None
        if v < minimum:
            raise argparse.ArgumentTypeError(f'must be an integer >= {minimum}, got {text}')
        return v
    _count.__name__ = f'integer >= {minimum}'
    return _count
