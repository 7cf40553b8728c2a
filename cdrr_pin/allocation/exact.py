"""Exact methods behind every allocator: certificate, dual Newton QP, least wrench error.

The problem (see :mod:`cdrr_pin.allocation.base`) has a diagonal Hessian H = WᵀW and box
constraints, so for a multiplier ν of the equality A F = τ the Lagrangian

.. math::

    L(F, \\nu) = \\tfrac12 (F - c)^T H (F - c) + \\nu^T (A F - \\tau)

is minimised over the box in closed form, cable by cable:
F(ν) = clip(c − H⁻¹Aᵀν, lo, hi). F(ν) always satisfies the bounds, stationarity and
complementarity; it is *the* optimum as soon as A F(ν) = τ. Two consequences used here:

- :func:`certify`: candidate multipliers ν, e.g. OSQP's, give tensions F(ν) that are exactly
  optimal for the torque A F(ν); they are accepted when that torque is τ to 1e-12·(1 + ‖τ‖).
- :func:`dual_newton`: maximising the concave dual g(ν) = L(F(ν), ν) by semismooth Newton
  (∇g = A F(ν) − τ, −∇²g = A_f H_f⁻¹ A_fᵀ over the cables not at a bound) is an active-set
  method on the cables that ends with an exact linear solve: finite and exact (1e-12) for any
  redundancy.

For an infeasible τ, :func:`least_wrench_error` solves min ‖A F − τ‖ within the bounds by
bounded-variable least squares (scipy's BVLS, an exact active-set method), then the QP again for
the torque it reaches, to get the minimum-norm tensions among the minimisers.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def certify(
    A: FloatArray,
    tau: FloatArray,
    h: FloatArray,
    c: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    nu: FloatArray,
    tol_residual: float,
) -> FloatArray | None:
    """Turn candidate multipliers ν of A F = τ (e.g. OSQP's) into certified exact tensions.

    F(ν) = clip(c − H⁻¹Aᵀν, lo, hi) is, by construction, within the bounds and the exact
    optimum of the problem for the torque τ̂ = A F(ν) it gives (bounds, stationarity and
    complementarity hold exactly). It is accepted when that torque is τ to ``tol_residual``:
    then F(ν) is the exact answer for a torque within ``tol_residual`` of τ (a backward-error
    certificate; the forward error is at most that times the sensitivity of the optimum to τ,
    ≈ 1/σ_min of the free columns of A).

    Args:
        A: Structure matrix (n, m) [N·m/N].
        tau: Joint torque (n,) [N·m].
        h: Diagonal of H (m,).
        c: Reference tensions (m,) [N].
        lo: Lower bounds (m,) [N].
        hi: Upper bounds (m,) [N].
        nu: Candidate multipliers (n,).
        tol_residual: Largest accepted ‖A F(ν) − τ‖ [N·m].

    Returns:
        F(ν) [N], or None when it does not give τ to the tolerance (or ν is not finite).
    """
    cert = certified_tensions(A, tau, h, c, lo, hi, nu, tol_residual)
    return None if cert is None else cert[0]


def certified_tensions(
    A: FloatArray,
    tau: FloatArray,
    h: FloatArray,
    c: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    nu: FloatArray,
    tol_residual: float,
) -> tuple[FloatArray, float] | None:
    """:func:`certify` that also returns the residual ‖A F(ν) − τ‖ [N·m] it checked.

    Returns:
        (F(ν), residual), or None when the residual exceeds ``tol_residual`` (or is NaN).
    """
    # minimum/maximum: the values of np.clip (NaN included) at half its overhead
    F = np.minimum(np.maximum(c - (A.T @ nu) / h, lo), hi)
    r = A @ F - tau
    residual = math.sqrt(r.dot(r))
    if not residual <= tol_residual:  # also rejects NaN
        return None
    return F, residual


def dual_newton(
    A: FloatArray,
    tau: FloatArray,
    h: FloatArray,
    c: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    nu0: FloatArray | None = None,
    tol: float = 1e-12,
    max_iter: int = 100,
) -> tuple[FloatArray, FloatArray, int, bool]:
    """Solve min ½(F−c)ᵀH(F−c) s.t. A F = τ, lo ≤ F ≤ hi by semismooth Newton on the dual.

    Each iteration takes the Newton step of the dual on the current free set (cables strictly
    inside their bounds at F(ν)), Levenberg-regularised when that set does not span the rows of
    A, with an Armijo line search on the concave dual. Once the free set is right, one exact
    linear solve lands on the optimum.

    Args:
        A: Structure matrix (n, m) [N·m/N].
        tau: Joint torque (n,) [N·m].
        h: Diagonal of H, > 0 (m,).
        c: Reference tensions (m,) [N].
        lo: Lower bounds (m,) [N].
        hi: Upper bounds (m,) [N] (lo ≤ hi).
        nu0: Warm start of the multipliers (n,), e.g. OSQP's.
        tol: Stop when ‖A F − τ‖ ≤ tol·(1 + ‖τ‖) [N·m].
        max_iter: Iteration limit.

    Returns:
        (F, ν, iterations, converged). F is within the bounds and optimal for the torque A F it
        gives; ``converged`` says whether that torque is τ (to ``tol``). An infeasible τ never
        converges (the dual is unbounded).
    """
    n = A.shape[0]
    nu = np.zeros(n) if nu0 is None or not np.isfinite(nu0).all() else np.array(nu0, float)
    atol = tol * (1.0 + float(np.linalg.norm(tau)))
    hinv = 1.0 / h
    scale = float(np.trace((A * hinv) @ A.T)) / n or 1.0

    def state(v: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, float]:
        z = c - (A.T @ v) * hinv
        F = np.clip(z, lo, hi)
        r = A @ F - tau
        g = 0.5 * float((h * (F - c)) @ (F - c)) + float(v @ r)
        return z, F, r, g

    z, F, r, g = state(nu)
    rn = float(np.linalg.norm(r))
    for it in range(max_iter):
        if rn <= atol:
            return F, nu, it, True
        free = (z > lo) & (z < hi)
        Af = A[:, free]
        M = (Af * hinv[free]) @ Af.T
        mu = 0.0
        for _attempt in range(8):
            try:
                d = np.linalg.solve(M + mu * np.eye(n), r) if mu or free.sum() >= n else None
            except np.linalg.LinAlgError:
                d = None
            if d is None or not np.isfinite(d).all():
                mu = scale * max(min(rn, 1.0), 1e-12) if mu == 0.0 else mu * 100.0
                continue
            slope = float(r @ d)
            step = 1.0
            accepted = False
            while step > 1e-12:
                nu_new = nu + step * d
                z_new, F_new, r_new, g_new = state(nu_new)
                if g_new >= g + 1e-4 * step * slope - 1e-15 * (1.0 + abs(g)):
                    accepted = True
                    break
                step *= 0.5
            if accepted:
                break
            mu = scale * max(min(rn, 1.0), 1e-12) if mu == 0.0 else mu * 100.0
        else:
            return F, nu, it, False
        if not accepted:
            return F, nu, it, False
        nu, z, F, r, g = nu_new, z_new, F_new, r_new, g_new
        rn = float(np.linalg.norm(r))
    return F, nu, max_iter, rn <= atol


def least_wrench_error(
    A: FloatArray, tau: FloatArray, lo: FloatArray, hi: FloatArray
) -> FloatArray:
    """Bounded tensions with the least wrench error: argmin ‖A F − τ‖₂ s.t. lo ≤ F ≤ hi.

    Uses scipy's bounded-variable least squares (BVLS, an exact active-set method); cables with
    lo = hi are fixed first (BVLS needs lo < hi).

    Returns:
        F (m,) [N], within the bounds.
    """
    from scipy.optimize import lsq_linear  # imported here: only the infeasible path needs it

    F = lo.copy()
    free = hi > lo
    if not free.any():
        return F
    rhs = tau - A[:, ~free] @ lo[~free]
    res = lsq_linear(A[:, free], rhs, bounds=(lo[free], hi[free]), method="bvls", tol=1e-14)
    F[free] = np.clip(res.x, lo[free], hi[free])
    return F


def exact_solve(
    A: FloatArray,
    tau: FloatArray,
    h: FloatArray,
    c: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    nu0: FloatArray | None = None,
    tol_residual: float | None = None,
) -> tuple[FloatArray, bool, str, int]:
    """The exact fallback for any redundancy: dual Newton, else the least-wrench-error answer.

    Returns:
        (F, feasible, method, iterations): F within the bounds; ``feasible`` is False when no
        bounded tensions give τ (then F minimises ‖A F − τ‖ and, among those minimisers, the
        objective when the second QP solve succeeds).
    """
    if tol_residual is None:
        tol_residual = 1e-9 * (1.0 + float(np.linalg.norm(tau)))
    F, nu, it, ok = dual_newton(A, tau, h, c, lo, hi, nu0)
    if ok:
        return F, True, "dual-newton", it
    if nu0 is not None:  # a bad warm start must not decide feasibility
        F, nu, it2, ok = dual_newton(A, tau, h, c, lo, hi, None)
        it += it2
        if ok:
            return F, True, "dual-newton", it
    Fl = least_wrench_error(A, tau, lo, hi)
    reached = A @ Fl
    feasible = float(np.linalg.norm(reached - tau)) <= tol_residual
    F2, _, it2, ok2 = dual_newton(A, reached, h, c, lo, hi, nu)
    it += it2
    if ok2 and float(np.linalg.norm(A @ F2 - tau)) <= float(np.linalg.norm(reached - tau)) + 1e-12:
        return F2, feasible, "bvls+dual-newton", it
    return Fl, feasible, "bvls", it
