"""Compiled 3×4 allocation: the paper's interval method and the OSQP certificate.

The four-cable, three-joint problem (the paper's) is solved by these kernels, in the
allocators' ``solve`` and in the simulation loop's ``solve_into`` alike; other sizes use the
numpy code of :mod:`cdrr_pin.allocation.interval` and :mod:`cdrr_pin.allocation.exact`, which
the tests compare these kernels against (SVD null space and particular solution, numpy
certificate, exact QP).

The result kernels write one row ``rec[k] = [F (4) [N], status code, residual [N·m],
margin [N]]`` and return whether they could; a case they do not handle (rank-deficient A,
empty interval, failed certificate, non-finite τ) returns False and the allocator's general
path takes over.
"""

from __future__ import annotations

import math

import numpy as np

from cdrr_pin._jit import kernel
from cdrr_pin.allocation.base import STATUS_CODES

RANK_TOL = 1e-12
"""Relative size of ‖ξ‖ (product of singular values) below which A is taken as rank-deficient."""

POINT_TOL = 1e-10
"""[N] an interval of λ that is empty by less than this is a single point (rounding)."""

OPTIMAL = 0.0  # the code of "optimal" (a literal: numba freezes globals into its cache)
if STATUS_CODES["optimal"] != OPTIMAL:  # pragma: no cover - guards the literal
    raise ImportError("allocation._kernels.OPTIMAL must be STATUS_CODES['optimal']")


@kernel
def _null_vector(A: np.ndarray, xi: np.ndarray) -> bool:
    """Unit null vector of a 3×4 A into ``xi`` (Σξ ≥ 0); False if A is rank-deficient."""
    a0, a1, a2, a3 = A[0, 0], A[0, 1], A[0, 2], A[0, 3]
    b0, b1, b2, b3 = A[1, 0], A[1, 1], A[1, 2], A[1, 3]
    e0, e1, e2, e3 = A[2, 0], A[2, 1], A[2, 2], A[2, 3]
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
        return False
    s = 1.0 / nrm if x0 + x1 + x2 + x3 >= 0 else -1.0 / nrm
    xi[0] = x0 * s
    xi[1] = x1 * s
    xi[2] = x2 * s
    xi[3] = x3 * s
    return True


@kernel
def null_vectors_3x4(A: np.ndarray, xi: np.ndarray, full: np.ndarray) -> None:
    """Unit null vectors of a stack of 3×4 matrices (k, 3, 4) into ``xi`` (k, 4), and whether
    each has full rank into ``full`` (k,); rank-deficient rows of ``xi`` are left as they are."""
    for i in range(A.shape[0]):
        full[i] = _null_vector(A[i], xi[i])


@kernel
def interval(fp: np.ndarray, xi: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[float, float]:
    """[λ_lo, λ_hi] with lo ≤ F_p + ξ λ ≤ hi (Eqs. 14-15); empty when λ_lo > λ_hi."""
    lam_lo = -math.inf
    lam_hi = math.inf
    for j in range(fp.size):
        f, x, lj, uj = fp[j], xi[j], lo[j], hi[j]
        if x > 0.0:
            v = (lj - f) / x
            w = (uj - f) / x
        elif x < 0.0:
            v = (uj - f) / x
            w = (lj - f) / x
        elif lj <= f <= uj:
            continue
        else:
            return math.inf, -math.inf
        if v > lam_lo:
            lam_lo = v
        if w < lam_hi:
            lam_hi = w
    return lam_lo, lam_hi


@kernel
def _residual(A: np.ndarray, tau: np.ndarray, F: np.ndarray) -> float:
    """‖A F − τ‖₂ of a 3×4 system [N·m]."""
    f0, f1, f2, f3 = F[0], F[1], F[2], F[3]
    r0 = A[0, 0] * f0 + A[0, 1] * f1 + A[0, 2] * f2 + A[0, 3] * f3 - tau[0]
    r1 = A[1, 0] * f0 + A[1, 1] * f1 + A[1, 2] * f2 + A[1, 3] * f3 - tau[1]
    r2 = A[2, 0] * f0 + A[2, 1] * f1 + A[2, 2] * f2 + A[2, 3] * f3 - tau[2]
    return math.hypot(math.hypot(r0, r1), r2)


@kernel
def null_and_particular(A: np.ndarray, tau: np.ndarray, xi: np.ndarray, fp: np.ndarray) -> bool:
    """Unit null vector ξ (Σξ ≥ 0) and minimum-norm solution F_p = A⁺τ of a 3×4 system.

    ξ_j = (−1)^j det(A without column j), the generalised cross product of the rows (Eq. 13);
    F_p by Cramer's rule on the three columns with the largest minor (the largest |ξ_j| marks
    the column left out), projected orthogonally to ξ (Eqs. 11-12). False when A is
    rank-deficient (‖ξ‖ below ``RANK_TOL``·‖A‖_F³) or τ is not finite.
    """
    t0, t1, t2 = tau[0], tau[1], tau[2]
    if not (math.isfinite(t0) and math.isfinite(t1) and math.isfinite(t2)):
        return False
    if not _null_vector(A, xi):
        return False
    j = 0
    big = abs(xi[0])
    for c in range(1, 4):
        if abs(xi[c]) > big:
            j, big = c, abs(xi[c])
    i = 1 if j == 0 else 0
    kk = 2 if j <= 1 else 1
    ll = 3 if j <= 2 else 2
    p0, p1, p2 = A[0, i], A[1, i], A[2, i]
    q0, q1, q2 = A[0, kk], A[1, kk], A[2, kk]
    r0, r1, r2 = A[0, ll], A[1, ll], A[2, ll]
    c0 = q1 * r2 - q2 * r1
    c1 = q2 * r0 - q0 * r2
    c2 = q0 * r1 - q1 * r0
    inv = 1.0 / (p0 * c0 + p1 * c1 + p2 * c2)
    for c in range(4):
        fp[c] = 0.0
    fp[i] = (t0 * c0 + t1 * c1 + t2 * c2) * inv
    fp[kk] = (p0 * (t1 * r2 - t2 * r1) + p1 * (t2 * r0 - t0 * r2) + p2 * (t0 * r1 - t1 * r0)) * inv
    fp[ll] = (p0 * (q1 * t2 - q2 * t1) + p1 * (q2 * t0 - q0 * t2) + p2 * (q0 * t1 - q1 * t0)) * inv
    p = fp[0] * xi[0] + fp[1] * xi[1] + fp[2] * xi[2] + fp[3] * xi[3]
    for c in range(4):
        fp[c] -= p * xi[c]
    return True


@kernel
def interval_into(
    A: np.ndarray,
    tau: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    h: np.ndarray,
    c: np.ndarray,
    weighted: bool,
    rec: np.ndarray,
    k: int,
) -> bool:
    """Optimal tensions of a 3×4 problem by the interval method (Eqs. 10-15) into rec[k].

    F = F_p + ξ λ* clipped to the bounds, with λ* the vertex of ½ Σ h_j (F_p,j + ξ_j λ − c_j)²
    (λ* = −F_p·ξ ≈ 0 for the minimum-norm tensions, ``weighted`` False) clipped to
    [λ_lo, λ_hi]; the margin is the interval's width [N]. False for a rank-deficient A or a
    non-finite τ (rec[k, 6] = NaN) and for an empty interval (rec[k, 6] = its negative width,
    −inf when a cable the null space does not move is out of its bounds); the tensions are
    then not written. Shapes are not checked: (3, 4), (3,), and a row of 7.
    """
    row = rec[k]
    xi = np.empty(4)
    fp = np.empty(4)
    if not null_and_particular(A, tau, xi, fp):
        row[6] = math.nan
        return False
    lam_lo, lam_hi = interval(fp, xi, lo, hi)
    if lam_lo > lam_hi:
        if lam_lo - lam_hi > POINT_TOL:
            row[6] = lam_hi - lam_lo
            return False
        lam_lo = lam_hi = 0.5 * (lam_lo + lam_hi)  # a one-point interval, up to rounding
    if weighted:
        num = 0.0
        den = 0.0
        for j in range(4):
            num += h[j] * xi[j] * (fp[j] - c[j])
            den += h[j] * xi[j] * xi[j]
        lam = -num / den
    else:
        lam = -(fp[0] * xi[0]) - fp[1] * xi[1] - fp[2] * xi[2] - fp[3] * xi[3]  # ≈ 0: F_p ⟂ ξ
    lam = lam_lo if lam < lam_lo else (lam_hi if lam > lam_hi else lam)
    for j in range(4):
        v = fp[j] + xi[j] * lam
        row[j] = lo[j] if v < lo[j] else (hi[j] if v > hi[j] else v)
    row[4] = OPTIMAL
    row[5] = _residual(A, tau, row[:4])
    row[6] = lam_hi - lam_lo
    return True


@kernel
def certify_into(
    A: np.ndarray,
    tau: np.ndarray,
    h: np.ndarray,
    c: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    nu: np.ndarray,
    tol: float,
    rec: np.ndarray,
    k: int,
) -> bool:
    """Certified tensions F(ν) = clip(c − H⁻¹Aᵀν, lo, hi) of a 3×4 problem into rec[k].

    :func:`cdrr_pin.allocation.exact.certify` for 3×4: accepted when ‖A F(ν) − τ‖ ≤ ``tol``
    (NaN in ν is rejected);
    the margin is the width of the λ interval around F(ν) (``-inf`` for a rank-deficient A).
    False (nothing written) when the certificate fails.
    """
    F = np.empty(4)
    for j in range(4):
        z = c[j] - (A[0, j] * nu[0] + A[1, j] * nu[1] + A[2, j] * nu[2]) / h[j]
        F[j] = lo[j] if z < lo[j] else (hi[j] if z > hi[j] else z)
    residual = _residual(A, tau, F)
    if not residual <= tol:
        return False
    xi = np.empty(4)
    if _null_vector(A, xi):
        lam_lo, lam_hi = interval(F, xi, lo, hi)
        margin = lam_hi - lam_lo
    else:
        margin = -math.inf
    row = rec[k]
    for j in range(4):
        row[j] = F[j]
    row[4] = OPTIMAL
    row[5] = residual
    row[6] = margin
    return True
