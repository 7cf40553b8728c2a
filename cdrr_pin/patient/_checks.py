"""Validation of the patient models' parameters (constructors only, never the hot path)."""

from __future__ import annotations

import math

import numpy as np

from cdrr_pin._types import FloatArray
from cdrr_pin.errors import PatientError


def _bound(low: float, high: float, strict_low: bool) -> str:
    """The range in words: ``"> 0"``, ``">= 0 and <= 1"``."""
    upper = f" and <= {high:g}" if high < math.inf else ""
    return f"{'>' if strict_low else '>='} {low:g}{upper}"


def per_joint(
    name: str,
    value: object,
    n: int,
    *,
    unit: str,
    low: float = 0.0,
    high: float = math.inf,
    strict_low: bool = False,
) -> FloatArray:
    """``value`` as a read-only float64 (n,) array of finite numbers in [low, high].

    A scalar applies to every joint; a sequence must have n entries.

    Raises:
        PatientError: Not numeric, wrong length, non-finite or out of range (the message names
            the parameter, its value and the range).
    """
    bound = _bound(low, high, strict_low)
    expect = f"a finite number {bound} [{unit}] or a list of {n} of them (one per joint)"
    if isinstance(value, str | bytes | bool) or (
        isinstance(value, list | tuple) and any(isinstance(x, str | bytes | bool) for x in value)
    ):
        raise PatientError(name, value, f"must be {expect}")
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise PatientError(name, value, f"must be {expect}") from None
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise PatientError(name, value, f"must be {expect}; got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise PatientError(name, value, f"must be {expect}; got a non-finite value")
    bad = (arr <= low) if strict_low else (arr < low)
    if bad.any() or (arr > high).any():
        raise PatientError(name, value, f"must be {expect}")
    arr.setflags(write=False)
    return arr


def scalar(
    name: str,
    value: object,
    *,
    unit: str,
    low: float = 0.0,
    high: float = math.inf,
    strict_low: bool = False,
) -> float:
    """``value`` as a finite float in [low, high] (or (low, high] with ``strict_low``).

    Raises:
        PatientError: Not a number, non-finite or out of range.
    """
    bound = _bound(low, high, strict_low)
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise PatientError(name, value, f"must be a finite number {bound} [{unit}]")
    x = float(value)
    if not math.isfinite(x) or (x <= low if strict_low else x < low) or x > high:
        raise PatientError(name, value, f"must be a finite number {bound} [{unit}]")
    return x
