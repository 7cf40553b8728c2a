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
orthogonally to ξ, in one compiled kernel (:mod:`cdrr_pin.allocation._kernels`); other sizes
use one SVD and a per-cable loop. :func:`solve_batch` does the same on stacks of problems with
numpy, without a Python loop.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdrr_pin.allocation._kernels import POINT_TOL, RANK_TOL
from cdrr_pin.allocation._kernels import interval as _lambda_interval
from cdrr_pin.allocation._kernels import interval_into as _interval_into
from cdrr_pin.allocation._kernels import null_and_particular as _null_and_particular
from cdrr_pin.allocation._kernels import null_vectors_3x4 as _null_vectors_3x4
from cdrr_pin.allocation.base import (
    _SHAPE_3X4,
    Allocation,
    Allocator,
    FloatArray,
    Status,
    make_allocation,
    new_allocation,
)
from cdrr_pin.allocation.exact import exact_solve
from cdrr_pin.errors import InvalidArgument, ShapeError, UnsupportedRedundancy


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
    f64 = np.float64
    return _lambda_interval(
        np.asarray(Fp, f64), np.asarray(xi, f64), np.asarray(lo, f64), np.asarray(hi, f64)
    )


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
    """ξ and F_p as float lists: the compiled 3×4 formulas, one SVD otherwise."""
    if A.shape == _SHAPE_3X4:
        xi, fp = np.empty(4), np.empty(4)
        if not _null_and_particular(A, tau, xi, fp):
            return None
        return xi.tolist(), fp.tolist()
    sol = null_and_particular(A, tau)
    return None if sol is None else (sol[0].tolist(), sol[1].tolist())


class LambdaIntervalAllocator(Allocator):
    """The paper's allocation for one redundant cable (Eqs. 10-15), exact and in closed form.

    Finds the interval of λ in F = F_p + ξ λ that keeps every tension within its bounds and the
    λ in it that minimises ½‖W(F − F_ref)‖² (the minimum-norm tensions by default). The
    allocation's ``margin`` is the interval's width [N] (ξ has unit norm). 3×4 problems run in
    one compiled kernel (:mod:`cdrr_pin.allocation._kernels`); other n×(n+1) sizes use one SVD.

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

    def _on_configure(self, m: int) -> None:
        # solve_into's kernel path: four cables and a fixed reference (and, checked at each
        # call, no rate limit: the box must not depend on the previous answer)
        self._compiled = m == 4 and self._reference_mode != "previous"
        self._row = np.empty((1, 7))  # solve's scratch record row

    def solve_into(self, A: FloatArray, tau: FloatArray, rec: FloatArray, k: int) -> None:
        """:meth:`solve` into row k of ``rec`` (see :meth:`Allocator.solve_into`).

        3×4 float64 problems without a rate limit or a ``"previous"`` reference go straight
        to the compiled kernel, without :meth:`solve`'s result object; anything it does not
        handle (rank-deficient A, empty interval, non-finite input, other sizes) through
        :meth:`solve`.
        """
        if self._compiled_ok(A, tau, rec, k) and _interval_into(
            A, tau, self._lo, self._hi, self._h, self._c, self._weighted, rec, k
        ):
            self._previous = rec[k, :4]
            return
        super().solve_into(A, tau, rec, k)

    def _solve(self, A: FloatArray, tau: FloatArray, t0: float) -> Allocation:
        n, m = A.shape
        if m != n + 1:
            raise UnsupportedRedundancy(
                f"LambdaIntervalAllocator handles exactly one redundant cable (m = n + 1), got "
                f"A of shape {A.shape} (redundancy {m - n}); use OsqpAllocator for other cases"
            )
        if n == 3:
            lo_a, hi_a = self._box()
            row = self._row
            if _interval_into(A, tau, lo_a, hi_a, self._h, self._target(), self._weighted, row, 0):
                return new_allocation(
                    row[0, :4].copy(),
                    Status.OPTIMAL,
                    float(row[0, 5]),
                    0.0,  # bound violation: F is clipped to the box
                    float(row[0, 6]),
                    0,
                    time.perf_counter() - t0,
                    math.hypot(*tau.tolist()),
                    "interval",
                )
            width = float(row[0, 6])  # NaN: rank-deficient A (no interval to speak of)
            return self._exact(A, tau, t0, None if math.isnan(width) else width)
        if self.max_rate is not None and self._previous is not None:
            lo_b, hi_b = self._box()
            lo, hi = lo_b.tolist(), hi_b.tolist()
        else:
            lo, hi = self._lo_list, self._hi_list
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
        r = A @ np.array(F) - tau
        return new_allocation(
            np.array(F),
            Status.OPTIMAL,
            math.sqrt(r.dot(r)),
            0.0,  # bound violation: F is clipped to the box
            width,
            0,
            time.perf_counter() - t0,
            math.sqrt(tau.dot(tau)),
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
        null_vectors: Unit null vectors ξ (k, m), Σξ ≥ 0 (for a rank-deficient 3×4 A, zeros;
            for other sizes, the unnormalised signed minors).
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
    if n == 3:  # the compiled signed minors of the single solves (zeros where rank-deficient)
        xi = np.zeros((k, 4))
        full = np.empty(k, dtype=np.bool_)
        _null_vectors_3x4(np.ascontiguousarray(A), xi, full)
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
