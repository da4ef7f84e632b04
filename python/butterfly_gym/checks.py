"""Checks of arguments at the package's Python entry points: a value of the wrong type is a
``TypeError``, one out of range a ``ValueError``, and both name the argument and what it may be."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

REAL_TYPES = (int, float, np.integer, np.floating)


def is_real(value: Any) -> bool:
    """Whether ``value`` is a real number (a bool is not)."""
    return isinstance(value, REAL_TYPES) and not isinstance(value, (bool, np.bool_))


def real(name: str, value: Any, low: float = -math.inf, high: float = math.inf, *, low_open: bool = False,
         unit: str = "") -> float:
    """``value`` as a finite float in ``[low, high]`` (``(low, high]`` when ``low_open``)."""
    bracket = "(" if low_open else "["
    valid = f"a finite number in {bracket}{low:g}, {high:g}]" + (f" {unit}" if unit else "")
    if not is_real(value):
        raise TypeError(f"{name} must be {valid}, got {value!r}")
    v = float(value)
    above = v > low if low_open else v >= low
    if not (math.isfinite(v) and above and v <= high):
        raise ValueError(f"{name} = {value!r} is invalid: must be {valid}")
    return v


def flag(name: str, value: Any) -> bool:
    """``value`` as a bool, which it must be."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def reals(name: str, value: Any, length: int | None = None) -> list[float]:
    """``value`` as a list of finite floats (of ``length`` values where given)."""
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise TypeError(f"{name} must be a sequence of numbers, got {value!r}")
    out = [real(f"{name}[{i}]", v) for i, v in enumerate(value)]
    if length is not None and len(out) != length:
        raise ValueError(f"{name} must have {length} numbers, got {len(out)}")
    return out


def seed(name: str, value: Any) -> int | None:
    """A seed: None or an integer >= 0 (what Gymnasium's seeding takes)."""
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer >= 0 or None, got {value!r}")
    if value < 0:
        raise ValueError(f"{name} = {value} is invalid: must be an integer >= 0 or None")
    return int(value)
