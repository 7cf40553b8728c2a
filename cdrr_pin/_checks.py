"""Validation of array arguments at the public boundary (never ``assert``)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.errors import NonFiniteError, ShapeError, TensionBoundsError

_F64 = np.dtype(np.float64)


def as_vector(name: str, value: ArrayLike, size: int) -> FloatArray:
    """Return ``value`` as a float64 vector of length ``size``, or raise a clear error.

    Args:
        name: Argument name used in the message, e.g. ``"q"``.
        value: Anything numpy can turn into an array.
        size: Expected length.

    Raises:
        ShapeError: The array is not of shape ``(size,)``.
        NonFiniteError: The array contains NaN or inf.
    """
    if type(value) is np.ndarray and value.dtype is _F64 and value.shape == (size,):
        # Fast path (the simulation loop): a float64 vector of the right shape, all finite.
        if all(map(math.isfinite, value.tolist())):
            return value
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ShapeError(name, (size,), f"a value numpy cannot read as floats ({exc})") from None
    if arr.shape != (size,):
        raise ShapeError(name, (size,), arr.shape)
    if not np.isfinite(arr).all():
        raise NonFiniteError(name, int(np.flatnonzero(~np.isfinite(arr))[0]))
    return arr


def as_matrix(name: str, value: ArrayLike, shape: tuple[int | None, int | None]) -> FloatArray:
    """Return ``value`` as a finite float64 matrix whose shape matches ``shape`` (None: any)."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ShapeError(name, shape, f"a value numpy cannot read as floats ({exc})") from None
    if arr.ndim != 2 or any(s is not None and s != a for s, a in zip(shape, arr.shape)):
        raise ShapeError(name, tuple("any" if s is None else s for s in shape), arr.shape)
    if not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise NonFiniteError(name, tuple(int(i) for i in bad))
    return arr


def check_tension_bounds(f_min: ArrayLike, f_max: ArrayLike) -> None:
    """The one check of tension bounds [N], used by cable sets, allocators, batches and the
    workspace analysis: f_min finite and ≥ 0 (cables only pull), f_max ≥ f_min (f_max may be
    +inf where the caller allows it). The arrays must have one shape (broadcast them first);
    NaN is refused before, as a :class:`~cdrr_pin.errors.NonFiniteError` naming the argument.

    Raises:
        TensionBoundsError: The first cable (the last index) whose bounds fail, with both bounds
            and what to change.
    """
    lo = np.asarray(f_min, dtype=np.float64)
    hi = np.asarray(f_max, dtype=np.float64)
    for bad, problem in (
        (~np.isfinite(lo) | (lo < 0.0), "f_min must be finite and >= 0 (cables only pull)"),
        (hi < lo, "f_max must be >= f_min; swap or fix them"),
    ):
        if bad.any():
            at = tuple(int(i) for i in np.argwhere(bad)[0]) if bad.ndim else ()
            cable = at[-1] if at else 0
            raise TensionBoundsError(cable, float(lo[at]), float(hi[at]), problem)
