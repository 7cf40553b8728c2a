"""Desired hand paths X_des(t): the paper's Eq. 37 and a reach that pushes a joint to its limit.

Every path follows the :class:`HandPath` protocol: ``position(t)``, ``velocity(t)`` and
``acceleration(t)``, analytic and vectorised over ``t`` (a scalar gives shape (3,), an array of
shape (k,) gives (k, 3)), in the world (base) frame of the robot, [m], [m/s], [m/s²].

Frame of Eq. 37 (kept here, and only here)
------------------------------------------
Eq. 37 prints a path of ±0.1 m without saying in which frame. Read relative to the shoulder it
is unreachable within Table II (docs/planning.md). We adopt the reading that is consistent with
Eq. 25, which uses only *increments* of X: Eq. 37 is a displacement, with its axes along the
shoulder frame {0} (x forward, y left, z up), about the hand position at the initial
configuration phi0:

.. math:: X_{des}(t) = X(\\phi_0) + X_d(t) - X_d(0)

so that the planned motion starts where the arm is. :func:`paper_hand_path` builds it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from cdrr_pin._checks import as_vector
from cdrr_pin._types import FloatArray
from cdrr_pin.errors import InvalidArgument


@runtime_checkable
class HandPath(Protocol):
    """A desired hand path with analytic derivatives, in the robot's world frame."""

    def position(self, t: ArrayLike) -> FloatArray:
        """X_des(t) [m]: shape (3,) for a scalar t, (k, 3) for t of shape (k,)."""
        ...

    def velocity(self, t: ArrayLike) -> FloatArray:
        """Ẋ_des(t) [m/s], same shapes as :meth:`position`."""
        ...

    def acceleration(self, t: ArrayLike) -> FloatArray:
        """Ẍ_des(t) [m/s²], same shapes as :meth:`position`."""
        ...


def _times(t: ArrayLike) -> tuple[FloatArray, bool]:
    arr = np.asarray(t, dtype=np.float64)
    if arr.ndim > 1:
        raise InvalidArgument(
            f"t must be a scalar or a 1-D array of times [s], got shape {arr.shape}"
        )
    if not np.isfinite(arr).all():
        raise InvalidArgument("t contains NaN or inf; pass finite times [s]")
    return np.atleast_1d(arr), arr.ndim == 0


def _shape(out: FloatArray, scalar: bool) -> FloatArray:
    return out[0] if scalar else out


# --- Eq. 37 ----------------------------------------------------------------------------------

#: Eq. 37 amplitudes [m] and angular frequencies [rad/s]: X_d = -a sin(t/3) - a,
#: Y_d = -a sin(t/7), Z_d = a cos(t/2) + a with a = 0.1 m.
EQ37_AMPLITUDE = 0.1  # [m]
EQ37_OMEGA = (1.0 / 3.0, 1.0 / 7.0, 1.0 / 2.0)  # [rad/s]


def eq37(t: ArrayLike) -> FloatArray:
    """Eq. 37 exactly as printed, X_d(t) [m] (its own, unstated frame): shape (3,) or (k, 3)."""
    tt, scalar = _times(t)
    a = EQ37_AMPLITUDE
    wx, wy, wz = EQ37_OMEGA
    out = np.stack(
        [-a * np.sin(wx * tt) - a, -a * np.sin(wy * tt), a * np.cos(wz * tt) + a], axis=-1
    )
    return _shape(out, scalar)


@dataclass(frozen=True)
class PaperHandPath:
    """Eq. 37 as a displacement about ``origin``: X_des(t) = origin + X_d(t) − X_d(0).

    Args:
        origin: Hand position at t = 0 in the world frame [m] (normally hand(phi0)).

    With a = 0.1 m and (ω_x, ω_y, ω_z) = (1/3, 1/7, 1/2) rad/s the displacement is
    (−a sin ω_x t, −a sin ω_y t, a (cos ω_z t − 1)); velocity and acceleration are its exact
    derivatives.
    """

    origin: tuple[float, float, float]

    def __post_init__(self) -> None:
        o = as_vector("origin", self.origin, 3)
        object.__setattr__(self, "origin", (float(o[0]), float(o[1]), float(o[2])))

    def position(self, t: ArrayLike) -> FloatArray:
        """X_des(t) [m]."""
        tt, scalar = _times(t)
        a = EQ37_AMPLITUDE
        wx, wy, wz = EQ37_OMEGA
        disp = np.stack(
            [-a * np.sin(wx * tt), -a * np.sin(wy * tt), a * (np.cos(wz * tt) - 1.0)], axis=-1
        )
        return _shape(np.asarray(self.origin) + disp, scalar)

    def velocity(self, t: ArrayLike) -> FloatArray:
        """Ẋ_des(t) [m/s]."""
        tt, scalar = _times(t)
        a = EQ37_AMPLITUDE
        wx, wy, wz = EQ37_OMEGA
        out = np.stack(
            [-a * wx * np.cos(wx * tt), -a * wy * np.cos(wy * tt), -a * wz * np.sin(wz * tt)],
            axis=-1,
        )
        return _shape(out, scalar)

    def acceleration(self, t: ArrayLike) -> FloatArray:
        """Ẍ_des(t) [m/s²]."""
        tt, scalar = _times(t)
        a = EQ37_AMPLITUDE
        wx, wy, wz = EQ37_OMEGA
        out = np.stack(
            [
                a * wx**2 * np.sin(wx * tt),
                a * wy**2 * np.sin(wy * tt),
                -a * wz**2 * np.cos(wz * tt),
            ],
            axis=-1,
        )
        return _shape(out, scalar)


class _HasHand(Protocol):
    def hand_position(self, q: ArrayLike) -> FloatArray: ...


def paper_hand_path(robot: _HasHand, q0: ArrayLike) -> PaperHandPath:
    """The paper's hand path (Eq. 37) anchored at the hand position of ``q0``.

    Args:
        robot: Any arm with ``hand_position(q)`` (a :class:`~cdrr_pin.model.CableRobot`).
        q0: Initial configuration [rad] (the paper's study uses φ0 = (−10°, 150°, 280°),
            ``cdrr_pin.paper.PHI0``).
    """
    origin = robot.hand_position(q0)
    return PaperHandPath((float(origin[0]), float(origin[1]), float(origin[2])))


# --- a reach out and back ----------------------------------------------------------------------


def _min_jerk(u: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """s(u) = 10u³ − 15u⁴ + 6u⁵ on [0, 1] (clamped outside) and its first two derivatives."""
    uc = np.clip(u, 0.0, 1.0)
    inside = (u > 0.0) & (u < 1.0)
    s = uc**3 * (10.0 - 15.0 * uc + 6.0 * uc**2)
    ds = np.where(inside, 30.0 * uc**2 * (1.0 - uc) ** 2, 0.0)
    dds = np.where(inside, 60.0 * uc * (1.0 - uc) * (1.0 - 2.0 * uc), 0.0)
    return s, ds, dds


@dataclass(frozen=True)
class ReachHandPath:
    """A straight reach out and back: X_des(t) = origin + s(t) · displacement.

    The profile s(t) is 0 until ``start``, rises to 1 with a minimum-jerk (quintic) profile over
    ``rise`` seconds, holds for ``hold`` seconds, returns to 0 over ``rise`` seconds and stays
    there. Position, velocity and acceleration are continuous (C²).

    Args:
        origin: Hand position at rest [m].
        displacement: Displacement at full reach [m].
        start: Time the reach begins [s].
        rise: Duration of the way out, and of the way back [s] (> 0).
        hold: Time spent at full reach [s] (≥ 0).
    """

    origin: tuple[float, float, float]
    displacement: tuple[float, float, float]
    start: float = 1.0
    rise: float = 2.5
    hold: float = 2.0

    def __post_init__(self) -> None:
        for name in ("origin", "displacement"):
            v = as_vector(name, getattr(self, name), 3)
            object.__setattr__(self, name, (float(v[0]), float(v[1]), float(v[2])))
        for name, strict in (("start", False), ("rise", True), ("hold", False)):
            val = float(getattr(self, name))
            if not math.isfinite(val) or val < 0.0 or (strict and val == 0.0):
                need = "> 0" if strict else ">= 0"
                raise InvalidArgument(
                    f"ReachHandPath: {name} must be finite and {need} [s], "
                    f"got {getattr(self, name)!r}"
                )
            object.__setattr__(self, name, val)

    @property
    def end(self) -> float:
        """Time the hand is back at ``origin`` [s]."""
        return self.start + 2.0 * self.rise + self.hold

    def _profile(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray, bool]:
        tt, scalar = _times(t)
        back = self.start + self.rise + self.hold
        s1, d1, dd1 = _min_jerk((tt - self.start) / self.rise)
        s2, d2, dd2 = _min_jerk((tt - back) / self.rise)
        s = s1 - s2
        ds = (d1 - d2) / self.rise
        dds = (dd1 - dd2) / self.rise**2
        return s, ds, dds, scalar

    def position(self, t: ArrayLike) -> FloatArray:
        """X_des(t) [m]."""
        s, _, _, scalar = self._profile(t)
        out = np.asarray(self.origin) + s[:, None] * np.asarray(self.displacement)
        return _shape(out, scalar)

    def velocity(self, t: ArrayLike) -> FloatArray:
        """Ẋ_des(t) [m/s]."""
        _, ds, _, scalar = self._profile(t)
        return _shape(ds[:, None] * np.asarray(self.displacement), scalar)

    def acceleration(self, t: ArrayLike) -> FloatArray:
        """Ẍ_des(t) [m/s²]."""
        _, _, dds, scalar = self._profile(t)
        return _shape(dds[:, None] * np.asarray(self.displacement), scalar)


#: Reach of the limit-pushing demo [m]: 0.35 m towards +y (across the body of the paper's right
#: arm) from hand(phi0) needs phi1 ≈ −69°, beyond the −40° limit of Table II.
CROSS_BODY_REACH = 0.35  # [m]


def cross_body_reach_path(
    robot: _HasHand,
    q0: ArrayLike,
    reach: float = CROSS_BODY_REACH,
    direction: ArrayLike = (0.0, 1.0, 0.0),
    start: float = 1.0,
    rise: float = 2.5,
    hold: float = 2.0,
) -> ReachHandPath:
    """The limit-pushing demo: a reach of ``reach`` metres across the body and back.

    From hand(q0) the hand moves ``reach`` along ``direction`` (normalised; default +y of the
    shoulder frame, the patient's left, i.e. across the body of the paper's right arm), holds,
    and comes back: with the defaults it leaves at 1 s, is at full reach from 3.5 s to 5.5 s and
    is back at 8 s (:attr:`ReachHandPath.end`), inside the paper's 10 s run. On the paper's arm
    the far point is hand(phi0) + (0, 0.35, 0) ≈ (0.528, 0.375, −0.144) m; the arm is not
    redundant for a 3-D position, so it is reached only with phi1 = −atan2(0.375, 0.144) ≈ −69°,
    past the −40° limit: without JLA phi1 leaves its range, with JLA it stops at the limit and
    the hand falls short until the path comes back into reach.

    Args:
        robot: Any arm with ``hand_position(q)``.
        q0: Initial configuration [rad].
        reach: Length of the reach [m] (> 0).
        direction: Direction of the reach in the world frame (any non-zero 3-vector).
        start, rise, hold: Timing of the reach [s], see :class:`ReachHandPath`.

    Raises:
        InvalidArgument: ``reach`` is not positive, or ``direction`` is zero.
    """
    r = float(reach)
    if not math.isfinite(r) or r <= 0.0:
        raise InvalidArgument(f"reach must be a finite length > 0 [m], got {reach!r}")
    d = as_vector("direction", direction, 3)
    norm = float(np.linalg.norm(d))
    if norm == 0.0:
        raise InvalidArgument("direction must be a non-zero 3-vector, got (0, 0, 0)")
    origin = robot.hand_position(q0)
    disp = r * d / norm
    return ReachHandPath(
        (float(origin[0]), float(origin[1]), float(origin[2])),
        (float(disp[0]), float(disp[1]), float(disp[2])),
        start=start,
        rise=rise,
        hold=hold,
    )
