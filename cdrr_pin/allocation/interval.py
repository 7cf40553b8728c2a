"""The paper's method for one redundant cable (Eqs. 10-15), in closed form.

With m = n + 1 cables and A (n×m) of full rank, every solution of A F = τ is

.. math::

    F = F_p + \\xi \\lambda, \\qquad F_p = A^{+} \\tau = A^T (A A^T)^{-1} \\tau
    \\quad (\\text{Eqs. 10-13})

with ξ the unit null vector of A. Each bound f_min,i ≤ F_p,i + ξ_i λ ≤ f_max,i (Eqs. 14-15)
bounds λ on one side or the other according to the sign of ξ_i, so the feasible λ form one
interval [λ_lo, λ_hi] (the paper's "possible region", found here directly instead of by
intersecting the six pairs of lines). The objective ½‖W(F − F_ref)‖² is a parabola in λ, so the
optimum is its vertex clipped to the interval; for the minimum-norm tensions the vertex is λ = 0
(F_p is orthogonal to ξ).

For 3×4 problems the null vector is the generalised cross product of the rows of A (signed 3×3
minors) and F_p comes from Cramer's rule on the three best-conditioned columns, projected
orthogonally to ξ: a few hundred float operations in plain Python, no numpy call in between.
:func:`solve_batch` does the same on stacks of problems with numpy, without a Python loop.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdrr_pin.allocation.base import (
    Allocation,
    Allocator,
    FloatArray,
    Status,
    make_allocation,
    new_allocation,
)
from cdrr_pin.allocation.exact import exact_solve, residual_3x4
from cdrr_pin.errors import InvalidArgument, ShapeError, UnsupportedRedundancy

RANK_TOL = 1e-12
"""Relative size of ‖ξ‖ (product of singular values) below which A is taken as rank-deficient."""


POINT_TOL = 1e-10
"""[N] an interval of λ that is empty by less than this is a single point (rounding)."""


def null_vector_3x4(rows: list[list[float]]) -> list[float] | None:
    """Unit null vector ξ of a 3×4 matrix, in floats (Eq. 13).

    ξ_j = (−1)^j det(A without column j): the generalised cross product of the rows.

    Args:
        rows: The three rows of A (4 floats each) [N·m/N].

    Returns:
        ξ with unit norm and Σξ ≥ 0; None when A is rank-deficient (‖ξ‖, the product of the
        singular values, below ``RANK_TOL``·‖A‖_F³).
    """
    a, b, e = rows
    a0, a1, a2, a3 = a
    b0, b1, b2, b3 = b
    e0, e1, e2, e3 = e
    m01 = b0 * e1 - b1 * e0
    m02 = b0 * e2 - b2 * e0
    m03 = b0 * e3 - b3 * e0
    m12 = b1 * e2 - b2 * e1
    m13 = b1 * e3 - b3 * e1
    m23 = b2 * e3 - b3 * e2
    x0 = a1 * m23 - a2 * m13 + a3 * m12
    x1 = a2 * m03 - a0 * m23 - a3 * m02
    x2 = a0 * m13 - a1 * m03 + a3 * m01
    x3 = a1 * m02 - a0 * m12 - a2 * m01
    nrm = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2 + x3 * x3)
    fro2 = (
        a0 * a0
        + a1 * a1
        + a2 * a2
        + a3 * a3
        + b0 * b0
        + b1 * b1
        + b2 * b2
        + b3 * b3
        + e0 * e0
        + e1 * e1
        + e2 * e2
        + e3 * e3
    )
    if not nrm > RANK_TOL * fro2 * math.sqrt(fro2):
        return None
    s = 1.0 / nrm if x0 + x1 + x2 + x3 >= 0 else -1.0 / nrm
    return [x0 * s, x1 * s, x2 * s, x3 * s]


_OTHER_COLUMNS = ((1, 2, 3), (0, 2, 3), (0, 1, 3), (0, 1, 2))


def null_and_particular_3x4(
    rows: list[list[float]], tau: list[float]
) -> tuple[list[float], list[float]] | None:
    """Unit null vector ξ and minimum-norm solution F_p = A⁺τ of a 3×4 system, in floats.

    ξ from :func:`null_vector_3x4` (Eq. 13); F_p from Cramer's rule on the three columns with
    the largest determinant (the largest |ξ_j| marks the column left out), projected
    orthogonally to ξ (Eqs. 11-12).

    Args:
        rows: The three rows of A (4 floats each) [N·m/N].
        tau: Joint torque (3 floats) [N·m].

    Returns:
        (ξ, F_p), with ξ of unit norm and Σξ ≥ 0; None when A is rank-deficient.
    """
    xi = null_vector_3x4(rows)
    if xi is None:
        return None
    x0, x1, x2, x3 = xi
    j = 0
    big = abs(x0)
    if abs(x1) > big:
        j, big = 1, abs(x1)
    if abs(x2) > big:
        j, big = 2, abs(x2)
    if abs(x3) > big:
        j = 3
    i, k, l = _OTHER_COLUMNS[j]
    a, b, e = rows
    p0, p1, p2 = a[i], b[i], e[i]
    q0, q1, q2 = a[k], b[k], e[k]
    r0, r1, r2 = a[l], b[l], e[l]
    t0, t1, t2 = tau
    c0 = q1 * r2 - q2 * r1
    c1 = q2 * r0 - q0 * r2
    c2 = q0 * r1 - q1 * r0
    inv = 1.0 / (p0 * c0 + p1 * c1 + p2 * c2)
    y = [
        (t0 * c0 + t1 * c1 + t2 * c2) * inv,
        (p0 * (t1 * r2 - t2 * r1) + p1 * (t2 * r0 - t0 * r2) + p2 * (t0 * r1 - t1 * r0)) * inv,
        (p0 * (q1 * t2 - q2 * t1) + p1 * (q2 * t0 - q0 * t2) + p2 * (q0 * t1 - q1 * t0)) * inv,
    ]
    y.insert(j, 0.0)
    y0, y1, y2, y3 = y
    p = y0 * x0 + y1 * x1 + y2 * x2 + y3 * x3
    return xi, [y0 - p * x0, y1 - p * x1, y2 - p * x2, y3 - p * x3]


def null_and_particular(A: FloatArray, tau: FloatArray) -> tuple[FloatArray, FloatArray] | None:
    """Unit null vector ξ (Eq. 13) and F_p = A⁺τ (Eqs. 11-12) of an n×(n+1) system (numpy).

    Returns:
        (ξ, F_p) with Σξ ≥ 0, or None when A is rank-deficient.
    """
    U, s, Vt = np.linalg.svd(A)
    if s[-1] <= RANK_TOL * s[0] or s[0] == 0.0:
        return None
    xi = Vt[-1]
    if xi.sum() < 0:
        xi = -xi
    Fp = Vt[: A.shape[0]].T @ ((U.T @ tau) / s)
    return xi, Fp


def lambda_interval(
    Fp: list[float], xi: list[float], lo: list[float], hi: list[float]
) -> tuple[float, float]:
    """Interval [λ_lo, λ_hi] of λ with lo ≤ F_p + ξ λ ≤ hi (Eqs. 14-15); empty when λ_lo > λ_hi.

    Args:
        Fp: Particular solution [N].
        xi: Null vector (unit norm).
        lo: Lower bounds [N].
        hi: Upper bounds [N].
    """
    lam_lo = -math.inf
    lam_hi = math.inf
    for f, x, l, u in zip(Fp, xi, lo, hi, strict=True):
        if x > 0.0:
            v = (l - f) / x
            w = (u - f) / x
        elif x < 0.0:
            v = (u - f) / x
            w = (l - f) / x
        elif l <= f <= u:
            continue
        else:
            return math.inf, -math.inf
        if v > lam_lo:
            lam_lo = v
        if w < lam_hi:
            lam_hi = w
    return lam_lo, lam_hi


def interval_tensions(
    xi: list[float],
    Fp: list[float],
    lo: list[float],
    hi: list[float],
    h: list[float] | None = None,
    c: list[float] | None = None,
) -> tuple[list[float] | None, float]:
    """Optimal tensions on the line F = F_p + ξ λ within the bounds (Eqs. 13-15).

    Args:
        xi: Unit null vector ξ.
        Fp: Particular solution F_p [N].
        lo: Lower bounds [N].
        hi: Upper bounds [N].
        h: Diagonal of WᵀW, or None for the minimum-norm tensions.
        c: Reference tensions [N] (with ``h``).

    Returns:
        (F, width): F = F_p + ξ λ* clipped to the bounds, with λ* the vertex of the parabola
        ½ Σ h_i (F_p,i + ξ_i λ − c_i)² clipped to [λ_lo, λ_hi] (None when that interval is
        empty), and the interval's width λ_hi − λ_lo [N] (negative when empty).
    """
    if (h is None or c is None) and len(xi) == 4:
        return _min_norm_tensions_4(xi, Fp, lo, hi)
    return _interval_tensions_any(xi, Fp, lo, hi, h, c)


def _min_norm_tensions_4(
    xi: list[float], Fp: list[float], lo: list[float], hi: list[float]
) -> tuple[list[float] | None, float]:
    """:func:`interval_tensions` for four cables and the minimum-norm tensions, unrolled.

    The same operations in the same order as :func:`_interval_tensions_any` (the same bits),
    without its per-cable loops: ≈ 1 µs instead of ≈ 2.5 µs.
    """
    f0, f1, f2, f3 = Fp
    x0, x1, x2, x3 = xi
    l0, l1, l2, l3 = lo
    u0, u1, u2, u3 = hi
    lam_lo = -math.inf
    lam_hi = math.inf
    for f, x, l, u in ((f0, x0, l0, u0), (f1, x1, l1, u1), (f2, x2, l2, u2), (f3, x3, l3, u3)):
        if x > 0.0:
            v = (l - f) / x
            w = (u - f) / x
        elif x < 0.0:
            v = (u - f) / x
            w = (l - f) / x
        elif l <= f <= u:
            continue
        else:
            return None, -math.inf
        if v > lam_lo:
            lam_lo = v
        if w < lam_hi:
            lam_hi = w
    if lam_lo > lam_hi:
        if lam_lo - lam_hi > POINT_TOL:
            return None, lam_hi - lam_lo
        lam_lo = lam_hi = 0.5 * (lam_lo + lam_hi)  # a one-point interval, up to rounding
    lam = -(f0 * x0) - f1 * x1 - f2 * x2 - f3 * x3  # ≈ 0: F_p ⟂ ξ
    lam = lam_lo if lam < lam_lo else (lam_hi if lam > lam_hi else lam)
    v0 = f0 + x0 * lam
    v1 = f1 + x1 * lam
    v2 = f2 + x2 * lam
    v3 = f3 + x3 * lam
    F = [
        l0 if v0 < l0 else (u0 if v0 > u0 else v0),
        l1 if v1 < l1 else (u1 if v1 > u1 else v1),
        l2 if v2 < l2 else (u2 if v2 > u2 else v2),
        l3 if v3 < l3 else (u3 if v3 > u3 else v3),
    ]
    return F, lam_hi - lam_lo


def _interval_tensions_any(
    xi: list[float],
    Fp: list[float],
    lo: list[float],
    hi: list[float],
    h: list[float] | None = None,
    c: list[float] | None = None,
) -> tuple[list[float] | None, float]:
    """:func:`interval_tensions` for any number of cables, weighted or not (per-cable loops)."""
    lam_lo, lam_hi = lambda_interval(Fp, xi, lo, hi)
    if lam_lo > lam_hi:
        if lam_lo - lam_hi > POINT_TOL:
            return None, lam_hi - lam_lo
        lam_lo = lam_hi = 0.5 * (lam_lo + lam_hi)  # a one-point interval, up to rounding
    if h is None or c is None:
        lam = 0.0
        for f, x in zip(Fp, xi, strict=True):
            lam -= f * x  # ≈ 0: F_p ⟂ ξ
    else:
        num = 0.0
        den = 0.0
        for hk, xk, fk, ck in zip(h, xi, Fp, c, strict=True):
            num += hk * xk * (fk - ck)
            den += hk * xk * xk
        lam = -num / den
    lam = lam_lo if lam < lam_lo else (lam_hi if lam > lam_hi else lam)
    F = []
    for f, x, l, u in zip(Fp, xi, lo, hi, strict=True):
        v = f + x * lam
        F.append(l if v < l else (u if v > u else v))
    return F, lam_hi - lam_lo


def null_and_particular_any(
    A: FloatArray, tau: FloatArray
) -> tuple[list[float], list[float]] | None:
    """ξ and F_p as float lists: the plain-float formulas for 3×4, one SVD otherwise."""
    if A.shape == (3, 4):
        return null_and_particular_3x4(A.tolist(), tau.tolist())
    sol = null_and_particular(A, tau)
    return None if sol is None else (sol[0].tolist(), sol[1].tolist())


class LambdaIntervalAllocator(Allocator):
    """The paper's allocation for one redundant cable (Eqs. 10-15), exact and in closed form.

    Finds the interval of λ in F = F_p + ξ λ that keeps every tension within its bounds and the
    λ in it that minimises ½‖W(F − F_ref)‖² (the minimum-norm tensions by default). The
    allocation's ``margin`` is the interval's width [N] (ξ has unit norm). 3×4 problems run in
    plain Python floats; other n×(n+1) sizes use one SVD.

    Infeasible τ (empty interval): the least-wrench-error tensions, status ``"infeasible"``. A
    rank-deficient A (a singular configuration): the exact general method, status
    ``"fallback"``.

    Args:
        f_min: Lower bounds [N], scalar or per cable.
        f_max: Upper bounds [N], scalar or per cable.
        **options: ``weights``, ``reference``, ``max_rate``, ``dt``, ``strict`` as in
            :class:`~cdrr_pin.allocation.base.Allocator`.

    Raises:
        UnsupportedRedundancy: (from ``solve``) A does not have exactly one more column than
            rows.
    """

    name = "interval"

    def _solve(self, A: FloatArray, tau: FloatArray, t0: float) -> Allocation:
        n, m = A.shape
        if m != n + 1:
            raise UnsupportedRedundancy(
                f"LambdaIntervalAllocator handles exactly one redundant cable (m = n + 1), got "
                f"A of shape {A.shape} (redundancy {m - n}); use OsqpAllocator for other cases"
            )
        if self.max_rate is not None and self._previous is not None:
            lo_a, hi_a = self._box()
            lo, hi = lo_a.tolist(), hi_a.tolist()
        else:
            lo, hi = self._lo_list, self._hi_list
        if n == 3:  # plain floats from here to the result: no numpy call on 4-vectors
            rows = A.tolist()
            t = tau.tolist()
            sol = null_and_particular_3x4(rows, t)
        else:
            sol = null_and_particular_any(A, tau)
        if sol is None:
            return self._exact(A, tau, t0, None)
        xi, Fp = sol
        if self._weighted:
            F, width = interval_tensions(xi, Fp, lo, hi, self._h_list, self._target().tolist())
        else:
            F, width = interval_tensions(xi, Fp, lo, hi)
        if F is None:
            return self._exact(A, tau, t0, width)
        if n == 3:
            residual = residual_3x4(rows, t, F)
            tau_norm = math.hypot(*t)
        else:
            r = A @ np.array(F) - tau
            residual = math.sqrt(r.dot(r))
            tau_norm = math.sqrt(tau.dot(tau))
        return new_allocation(
            np.array(F),
            Status.OPTIMAL,
            residual,
            0.0,  # bound violation: F is clipped to the box
            width,
            0,
            time.perf_counter() - t0,
            tau_norm,
            "interval",
        )

    def _exact(self, A: FloatArray, tau: FloatArray, t0: float, width: float | None) -> Allocation:
        """Empty interval (infeasible τ) or rank-deficient A: the exact general method."""
        lo, hi = self._box()
        F, feasible, method, it = exact_solve(A, tau, self._h, self._target(), lo, hi)
        # with an empty interval, "feasible" can only come from rounding at a one-point
        # interval; then the exact method's tensions are the answer
        status = Status.FALLBACK if feasible else Status.INFEASIBLE
        return make_allocation(A, tau, F, lo, hi, status, method, t0, it, margin=width)


@dataclass(frozen=True)
class BatchAllocation:
    """Results of :func:`solve_batch` for k problems with one redundant cable.

    Attributes:
        tensions: Minimum-norm tensions (k, m) [N]; for infeasible problems the tensions at the
            λ that best balances the two violated bounds, clipped to the bounds (use
            :meth:`Allocator.solve` for the least-wrench-error answer).
        feasible: (k,) True where the interval of λ is not empty and A is full rank.
        margin: Width of the feasible interval of λ (k,) [N], negative when infeasible.
        lam: The chosen λ (k,) [N].
        null_vectors: Unit null vectors ξ (k, m), Σξ ≥ 0.
        residual: ‖A F − τ‖ (k,) [N·m].
    """

    tensions: FloatArray
    feasible: NDArray[np.bool_]
    margin: FloatArray
    lam: FloatArray
    null_vectors: FloatArray
    residual: FloatArray


def solve_batch(
    A: ArrayLike, tau: ArrayLike, f_min: ArrayLike = 0.0, f_max: ArrayLike = np.inf
) -> BatchAllocation:
    """Minimum-norm bounded tensions for a stack of problems with one redundant cable.

    The interval method (Eqs. 10-15) vectorised over the first axis: ξ from the signed n×n
    minors of each A, F_p from [A; ξᵀ] F_p = [τ; 0], the interval of λ by masked divisions,
    λ = clip(0, λ_lo, λ_hi). No Python loop over problems.

    Args:
        A: Structure matrices (k, n, n+1) [N·m/N].
        tau: Joint torques (k, n) [N·m].
        f_min: Lower bounds [N], scalar, (m,) or (k, m).
        f_max: Upper bounds [N], scalar, (m,) or (k, m).

    Raises:
        ShapeError: Shapes do not match (k, n, n+1) and (k, n).
        InvalidArgument: f_max < f_min somewhere.
    """
    A = np.asarray(A, dtype=np.float64)
    tau = np.asarray(tau, dtype=np.float64)
    if A.ndim != 3 or A.shape[2] != A.shape[1] + 1:
        raise ShapeError("A", "(k, n, n+1)", A.shape)
    k, n, m = A.shape
    if tau.shape != (k, n):
        raise ShapeError("tau", (k, n), tau.shape)
    try:
        lo = np.broadcast_to(np.asarray(f_min, dtype=np.float64), (k, m))
        hi = np.broadcast_to(np.asarray(f_max, dtype=np.float64), (k, m))
    except ValueError:
        raise ShapeError(
            "f_min/f_max", f"a scalar, ({m},) or ({k}, {m})", f"{np.shape(f_min)}/{np.shape(f_max)}"
        ) from None
    if (hi < lo).any():
        raise InvalidArgument("f_max must be >= f_min for every cable [N]")
    if n == 3:
        a0, a1, a2, a3 = (A[:, 0, j] for j in range(4))
        b0, b1, b2, b3 = (A[:, 1, j] for j in range(4))
        e0, e1, e2, e3 = (A[:, 2, j] for j in range(4))
        m01 = b0 * e1 - b1 * e0
        m02 = b0 * e2 - b2 * e0
        m03 = b0 * e3 - b3 * e0
        m12 = b1 * e2 - b2 * e1
        m13 = b1 * e3 - b3 * e1
        m23 = b2 * e3 - b3 * e2
        x = np.empty((k, 4))
        x[:, 0] = a1 * m23 - a2 * m13 + a3 * m12
        x[:, 1] = -(a0 * m23 - a2 * m03 + a3 * m02)
        x[:, 2] = a0 * m13 - a1 * m03 + a3 * m01
        x[:, 3] = -(a0 * m12 - a1 * m02 + a2 * m01)
    else:
        idx = np.array([[c for c in range(m) if c != j] for j in range(m)])
        minors = np.moveaxis(A[:, :, idx], 2, 1)  # (k, m, n, n)
        sign = np.where(np.arange(m) % 2 == 0, 1.0, -1.0)
        x = np.linalg.det(minors) * sign
    nrm = np.sqrt(np.einsum("ij,ij->i", x, x))
    fro = np.sqrt(np.einsum("ijk,ijk->i", A, A))
    full = nrm > RANK_TOL * fro**n
    s = np.where(x.sum(axis=1) >= 0, 1.0, -1.0) / np.where(full, nrm, 1.0)
    xi = x * s[:, None]
    # F_p: minimum-norm solution = the solution orthogonal to ξ
    K = np.empty((k, m, m))
    K[:, :n, :] = A
    K[:, n, :] = xi
    K[~full, n, :] = 1.0  # keeps the system solvable; those rows are reported infeasible
    rhs = np.zeros((k, m))
    rhs[:, :n] = tau
    try:
        Fp = np.linalg.solve(K, rhs[:, :, None])[:, :, 0]
    except np.linalg.LinAlgError:  # a singular A in the stack: solve one by one with lstsq
        Fp = np.stack(
            [np.linalg.lstsq(Ki, ri, rcond=None)[0] for Ki, ri in zip(K, rhs, strict=True)]
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        t_lo = (lo - Fp) / xi
        t_hi = (hi - Fp) / xi
    pos = xi > 0
    neg = xi < 0
    zero = ~(pos | neg)
    low = np.where(pos, t_lo, np.where(neg, t_hi, -np.inf))
    high = np.where(pos, t_hi, np.where(neg, t_lo, np.inf))
    lam_lo = low.max(axis=1)
    lam_hi = high.min(axis=1)
    stuck = (zero & ((Fp < lo) | (Fp > hi))).any(axis=1)
    feasible = (lam_lo <= lam_hi) & full & ~stuck
    lam = np.where(lam_lo <= lam_hi, np.clip(0.0, lam_lo, lam_hi), 0.5 * (lam_lo + lam_hi))
    lam = np.where(np.isfinite(lam), lam, 0.0)
    F = np.clip(Fp + xi * lam[:, None], lo, hi)
    res = np.einsum("knm,km->kn", A, F) - tau
    residual = np.sqrt(np.einsum("ij,ij->i", res, res))
    margin = np.where(full & ~stuck, lam_hi - lam_lo, -np.inf)
    return BatchAllocation(
        tensions=F,
        feasible=feasible,
        margin=margin,
        lam=lam,
        null_vectors=xi,
        residual=residual,
    )
