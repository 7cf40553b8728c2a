"""Validation of controller parameters (constructors only, never the hot path)."""

from __future__ import annotations

from typing import Any

import numpy as np

from cdrr_pin._types import FloatArray
from cdrr_pin.errors import ControlError


def _not_numeric(value: object) -> bool:
    """A string, a boolean, or a sequence holding one (numpy would coerce them to floats)."""
    if isinstance(value, str | bytes | bool | np.bool_):
        return True
    if isinstance(value, np.ndarray):
        return value.dtype.kind not in "iuf"
    if isinstance(value, list | tuple):
        return any(_not_numeric(x) for x in value)
    return False


def positive_array(
    name: str, value: object, n: int | None, *, units: str, allow_zero: bool = False
) -> FloatArray:
    """``value`` as a float64 array of finite numbers > 0 (≥ 0 if ``allow_zero``).

    Args:
        name: Parameter name used in the message, e.g. ``"kp"``.
        value: A scalar or a 1-D sequence (one value per joint).
        n: Number of joints: scalars are broadcast to ``(n,)`` and arrays must have length ``n``.
            None: scalars stay 0-d (they broadcast over any number of joints).
        units: Units for the message, e.g. ``"N·m/rad"``.
        allow_zero: Accept zeros.

    Raises:
        ControlError: Not numeric, not a scalar or 1-D array, wrong length, NaN/inf, or ≤ 0.
    """
    what = "≥ 0" if allow_zero else "> 0"
    expect = f"a finite number {what} [{units}]" + (
        f" or a length-{n} array of them" if n is not None else " or a 1-D array of them"
    )
    if _not_numeric(value):  # "90" or true must not run as 90 or 1.0
        raise ControlError(f"{name} must be {expect}, got {value!r} ({type(value).__name__})")
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ControlError(f"{name} must be {expect}, got {value!r}") from None
    if arr.ndim > 1 or (arr.ndim == 1 and (arr.size == 0 or (n is not None and arr.size != n))):
        raise ControlError(f"{name} must be {expect}, got shape {arr.shape}: {value!r}")
    if not np.isfinite(arr).all():
        raise ControlError(f"{name} must be {expect}, got non-finite {value!r}")
    bad = arr < 0.0 if allow_zero else arr <= 0.0
    if bad.any():
        raise ControlError(f"{name} must be {expect}, got {value!r}")
    if n is not None and arr.ndim == 0:
        arr = np.full(n, float(arr))
    arr.setflags(write=False)
    return arr


def _slot_names(cls: type) -> tuple[str, ...]:
    """The attributes of the ``__slots__`` of ``cls`` and its bases (names mangled as Python
    stores them), as pickle's default state lists them."""
    names = []
    for c in cls.__mro__:
        slots = c.__dict__.get("__slots__", ())
        for name in (slots,) if isinstance(slots, str) else slots:
            if name in ("__dict__", "__weakref__"):
                continue
            if name.startswith("__") and not name.endswith("__"):
                name = f"_{c.__name__.lstrip('_')}{name}"
            names.append(name)
    return tuple(names)


class FrozenArrays:
    """Keeps the object's read-only arrays read-only in its copies and pickles.

    The parameters are frozen (:func:`positive_array`), but numpy's deep copy and unpickling
    give writable arrays: a copy (the warm-up's, the checks') or a worker's object would then
    pass the kernels arrays of another numba type than the original (a read-only array is a
    type of its own), and each type compiles once more (about 0.2 s per kernel and type).
    """

    def __getstate__(self) -> dict[str, Any] | tuple[dict[str, Any], dict[str, Any]]:
        # the instance's attributes, and, as pickle's default state, those of a subclass's
        # __slots__ in a second dict (without it, a copy would lose them)
        state = dict(self.__dict__)
        slots = {k: getattr(self, k) for k in _slot_names(type(self)) if hasattr(self, k)}
        state["_frozen_arrays"] = tuple(
            k
            for k, v in (*state.items(), *slots.items())
            if isinstance(v, np.ndarray) and not v.flags.writeable
        )
        return (state, slots) if slots else state

    def __setstate__(self, state: dict[str, Any] | tuple[Any, dict[str, Any]]) -> None:
        state, slots = state if isinstance(state, tuple) else (state, {})
        state = dict(state or {})
        frozen = state.pop("_frozen_arrays", ())
        self.__dict__.update(state)
        for k, v in slots.items():
            setattr(self, k, v)
        restored = {**state, **slots}  # not getattr: a property may shadow an attribute
        for k in frozen:
            restored[k].setflags(write=False)


def positive_float(name: str, value: object, *, units: str) -> float:
    """``value`` as a finite float > 0, or a ControlError naming ``name`` and the value."""
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ControlError(f"{name} must be a finite number > 0 [{units}], got {value!r}") from None
    if not np.isfinite(x) or x <= 0.0:
        raise ControlError(f"{name} must be a finite number > 0 [{units}], got {value!r}")
    return x


def common_size(**arrays: FloatArray) -> int | None:
    """The common length of the 1-D arrays among ``arrays`` (None if all are 0-d).

    Raises:
        ControlError: Two 1-D arrays have different lengths (the message names both).
    """
    size: int | None = None
    first = ""
    for name, arr in arrays.items():
        if arr.ndim == 1:
            if size is None:
                size, first = arr.size, name
            elif arr.size != size:
                raise ControlError(
                    f"{name} has {arr.size} entries but {first} has {size}: per-joint "
                    "parameters must have one entry per joint"
                )
    return size


def check_joint_count(n: int, owner: str, **arrays: FloatArray) -> None:
    """Per-joint parameters fit n joints: each has one entry (all joints) or n.

    Raises:
        ControlError: A parameter has another length (the message names it and n).
    """
    for name, arr in arrays.items():
        if arr.size not in (1, n):
            raise ControlError(
                f"{owner}: {name} has {arr.size} entries but the state has {n} joints; give "
                f"one value or {n}"
            )


def to_json(arr: FloatArray) -> float | list[float]:
    """A float (0-d) or a list of floats, for :meth:`Controller.params`."""
    out: float | list[float] = arr.tolist()
    return out


def model_and_gains(
    robot: Any,
    kp: object,
    kd: object,
    *,
    kp_units: str = "N·m/rad",
    kd_units: str = "N·m·s/rad",
) -> tuple[FloatArray, FloatArray, Any, Any]:
    """The validated diagonal gains of a model-based controller, its model and its own data.

    Each controller gets its own Pinocchio data, so that it never overwrites the robot's.

    Raises:
        ControlError: A gain is not finite and positive, or has the wrong length.
    """
    n = int(robot.model.nv)
    gains_p = positive_array("kp", kp, n, units=kp_units)
    gains_d = positive_array("kd", kd, n, units=kd_units)
    return gains_p, gains_d, robot.model, robot.model.createData()
