"""The joint-limit-avoidance weight L_A of Eq. 22, and the checks on joint limits it needs.

For joint i with range [φ_min, φ_max], width ρ_i of the region where the weight acts and
d_i = min(φ_i − φ_min, φ_max − φ_i) the distance to the nearer limit:

.. math::

    L_{A,i}(\\phi_i) = \\begin{cases}
        b_0 & d_i \\le 0 \\ \\text{(at or beyond a limit)} \\\\
        \\tfrac{b_0}{2}\\,\\{1 + \\cos(\\pi d_i / \\rho_i)\\} & 0 < d_i < \\rho_i \\\\
        0 & d_i \\ge \\rho_i \\ \\text{(middle of the range)}
    \\end{cases}

which is Eq. 22 as printed, written with the distance to the limit. It is C¹: the cosine has
slope 0 at d = 0 and at d = ρ, where it meets the constant pieces.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.errors import PlanningError


def check_limits(
    lower: ArrayLike, upper: ArrayLike, n: int | None = None
) -> tuple[FloatArray, FloatArray]:
    """Return (lower, upper) as float vectors, or raise if they are not a usable range.

    Args:
        lower: Lower joint limits [rad].
        upper: Upper joint limits [rad].
        n: Expected number of joints (None: any).

    Raises:
        PlanningError: Wrong length, non-finite values, or an empty or inverted range
            (lower ≥ upper) for some joint; the message names the joint and the values.
    """
    lo = np.atleast_1d(np.asarray(lower, dtype=np.float64))
    up = np.atleast_1d(np.asarray(upper, dtype=np.float64))
    if lo.ndim != 1 or lo.shape != up.shape or (n is not None and lo.shape != (n,)):
        want = f"({n},)" if n is not None else "the same 1-D shape"
        raise PlanningError(
            f"joint limits must have shape {want}, got lower {lo.shape} and upper {up.shape}"
        )
    bad = np.flatnonzero(~(np.isfinite(lo) & np.isfinite(up)))
    if bad.size:
        i = int(bad[0])
        raise PlanningError(
            f"joint {i}: limits must be finite to plan with JLA, got [{lo[i]}, {up[i]}] rad; "
            "pass lower=/upper= (a patient's range of motion) for joints without URDF limits"
        )
    bad = np.flatnonzero(lo >= up)
    if bad.size:
        i = int(bad[0])
        kind = "empty" if lo[i] == up[i] else "inverted"
        raise PlanningError(
            f"joint {i}: {kind} joint range, lower {lo[i]:.6g} rad >= upper {up[i]:.6g} rad "
            f"({math.degrees(lo[i]):.3g}° >= {math.degrees(up[i]):.3g}°); lower must be < upper"
        )
    return lo, up


def check_rho(rho: ArrayLike, lower: FloatArray, upper: FloatArray) -> FloatArray:
    """Return ρ as a per-joint vector [rad], checked against the ranges.

    Raises:
        PlanningError: ρ_i ≤ 0, non-finite, or larger than half the range of joint i (the
            two regions would overlap and the weight would not vanish in the middle).
    """
    r = np.broadcast_to(np.asarray(rho, dtype=np.float64), lower.shape).astype(np.float64)
    half = 0.5 * (upper - lower)
    bad = np.flatnonzero(~np.isfinite(r) | (r <= 0.0))
    if bad.size:
        i = int(bad[0])
        raise PlanningError(f"joint {i}: rho must be a finite width > 0 [rad], got {r[i]!r}")
    bad = np.flatnonzero(r > half * (1.0 + 1e-12))
    if bad.size:
        i = int(bad[0])
        raise PlanningError(
            f"joint {i}: rho = {r[i]:.6g} rad ({math.degrees(r[i]):.3g}°) is larger than half "
            f"its range, {half[i]:.6g} rad ({math.degrees(half[i]):.3g}°); choose rho <= half "
            "the range so that L_A vanishes in the middle (Eq. 22)"
        )
    return r


def limit_distance(q: ArrayLike, lower: FloatArray, upper: FloatArray) -> FloatArray:
    """Signed distance of each joint to its nearer limit [rad]: > 0 inside, < 0 beyond."""
    qq = np.asarray(q, dtype=np.float64)
    return np.minimum(qq - lower, upper - qq)


def _weight(d: FloatArray, b0: float, rho: FloatArray) -> FloatArray:
    """Eq. 22 from the signed distance d to the nearer limit, no checks (hot loop)."""
    u = np.clip(d / rho, 0.0, 1.0)
    return 0.5 * b0 * (1.0 + np.cos(np.pi * u))


def jla_weight(
    q: ArrayLike, lower: ArrayLike, upper: ArrayLike, b0: float, rho: ArrayLike
) -> FloatArray:
    """Diagonal of the joint-limit weight L_A(q) of Eq. 22, one entry per joint.

    Args:
        q: Joint angles [rad], shape (n,) or (k, n) (vectorised over rows).
        lower: Lower limits φ_min [rad], shape (n,).
        upper: Upper limits φ_max [rad], shape (n,).
        b0: Weight at and beyond the limits (b_0 of Eq. 22) [1/rad²], > 0.
        rho: Width ρ_i of the region next to each limit where the weight rises [rad], scalar
            or shape (n,), 0 < ρ_i ≤ (φ_max − φ_min)/2.

    Returns:
        L_A,i(q) with the shape of ``q``: 0 at distance ≥ ρ_i from both limits, b0 at and
        beyond a limit, b0/2 (1 + cos(π d/ρ_i)) in between.

    Raises:
        PlanningError: Inverted or empty limits, ρ out of range, or b0 ≤ 0.
    """
    lo, up = check_limits(lower, upper)
    r = check_rho(rho, lo, up)
    b = float(b0)
    if not math.isfinite(b) or b <= 0.0:
        raise PlanningError(f"b0 must be a finite weight > 0 (Eq. 22), got {b0!r}")
    qq = np.asarray(q, dtype=np.float64)
    if qq.shape[-1:] != lo.shape:
        raise PlanningError(f"q must have {lo.size} joints in its last axis, got shape {qq.shape}")
    return _weight(limit_distance(qq, lo, up), b, r)
