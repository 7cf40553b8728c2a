"""OSQP allocator: one persistent OSQP problem, updated in place, verified, with exact fallback.

The QP (see :mod:`cdrr_pin.allocation.base`) is written for OSQP as

.. math::

    \\min_F \\tfrac12 F^T H F - (H c)^T F
    \\quad \\text{s.t.} \\quad
    \\begin{bmatrix} \\tau \\\\ lo \\end{bmatrix} \\le
    \\begin{bmatrix} A \\\\ I \\end{bmatrix} F \\le
    \\begin{bmatrix} \\tau \\\\ hi \\end{bmatrix}

The constraint matrix has a dense pattern for A, so its CSC values are, column by column,
(A[:, j], 1): one buffer ``X`` of shape (m, n+1) holds Aᵀ and a column of ones, and
``X.ravel()`` is the value array OSQP's ``update(Ax=...)`` expects, whatever entries of A are 0.
The problem is set up on the first call (and when the size changes) and then only updated, with
OSQP's warm start from the previous solution.

OSQP is a first-order method: on ill-conditioned problems it can stop at an answer that is not
exact to 1e-6 N even with polishing. Every answer is therefore checked by
:func:`~cdrr_pin.allocation.exact.certify`: OSQP's multipliers ν of A F = τ give the tensions
F(ν) = clip(c − H⁻¹Aᵀν, lo, hi), exactly optimal for the torque they produce, and that torque
must be τ to 1e-12·(1 + ‖τ‖). When the check fails or OSQP reports
failure, an exact method takes over: the interval method for one redundant cable, the dual
active-set Newton method otherwise (warm-started with OSQP's multipliers), and the status says
``"fallback"``.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cdrr_pin.allocation._kernels import certify_into as _certify_into
from cdrr_pin.allocation.base import (
    CERTIFY_TOL,
    FEASIBILITY_TOL,
    Allocation,
    Allocator,
    FloatArray,
    Status,
    make_allocation,
    new_allocation,
    write_record,
)
from cdrr_pin.allocation.exact import certified_tensions, exact_solve
from cdrr_pin.allocation.interval import (
    interval_tensions,
    lambda_interval,
    null_and_particular,
    null_and_particular_any,
)
from cdrr_pin.errors import InvalidArgument

DEFAULT_SETTINGS: dict[str, Any] = {
    "eps_abs": 1e-6,
    "eps_rel": 1e-6,
    "eps_prim_inf": 1e-8,
    "eps_dual_inf": 1e-8,
    "polishing": True,
    "polish_refine_iter": 3,
    "max_iter": 4000,
    "check_termination": 5,
    # A fixed interval for OSQP's adaptive rho: the default (0) times the factorisation to pick
    # the interval, which on these tiny problems leaves rho at its first value; a cold solve of
    # the paper's gravity-holding problem then hit max_iter (4000 iterations) and needed the
    # fallback, and converges in under 200 iterations with 25.
    "adaptive_rho_interval": 25,
    "warm_starting": True,
    "verbose": False,
}
"""OSQP settings: ADMM to 1e-6, then polishing (active-set guess + refinement) for exactness."""


class OsqpAllocator(Allocator):
    """Minimum-norm (or weighted, reference-tracking) tensions within bounds, by OSQP.

    Works for any redundancy. One OSQP problem is built on the first call and updated in place
    at each call (matrix values, bounds, linear term), warm-started; every answer is certified
    and, if it fails, replaced by an exact method (status ``"fallback"``). An infeasible τ gives
    the bounded tensions with the least wrench error (status ``"infeasible"``).

    Args:
        f_min: Lower bounds [N], scalar or per cable.
        f_max: Upper bounds [N], scalar or per cable.
        settings: OSQP settings that override :data:`DEFAULT_SETTINGS`.
        fallback: Use the exact fallback (default). With False, an answer that fails the
            check is returned with status ``"inaccurate"`` (for benchmarks of OSQP alone).
        **options: ``weights``, ``reference``, ``max_rate``, ``dt``, ``strict`` as in
            :class:`~cdrr_pin.allocation.base.Allocator`.
    """

    name = "osqp"

    def __init__(
        self,
        f_min: ArrayLike,
        f_max: ArrayLike,
        *,
        settings: dict[str, Any] | None = None,
        fallback: bool = True,
        weights: ArrayLike | None = None,
        reference: str | ArrayLike | None = None,
        max_rate: float | None = None,
        dt: float | None = None,
        strict: bool = False,
    ) -> None:
        super().__init__(
            f_min,
            f_max,
            weights=weights,
            reference=reference,
            max_rate=max_rate,
            dt=dt,
            strict=strict,
        )
        import osqp  # imported here: the other allocators do not need it

        self._osqp_module = osqp
        self.settings = dict(DEFAULT_SETTINGS)
        if settings:
            self.settings.update(settings)
        self.fallback = fallback
        self._solver: Any = None
        self._n = -1
        self._fast = False
        self._fp_solved = 0

    def reset(self) -> None:
        """Forget the previous tensions and OSQP's warm start."""
        super().reset()
        if self._solver is not None:
            self._solver.warm_start(x=np.zeros(self._m), y=np.zeros(self._n + self._m))

    def _setup(self, A: FloatArray, tau: FloatArray) -> None:
        import scipy.sparse as sp

        n, m = A.shape
        self._n = n
        X = np.empty((m, n + 1))
        X[:, :n] = A.T
        X[:, n] = 1.0
        indices = np.concatenate([np.r_[0:n, n + j] for j in range(m)]).astype(np.int64)
        indptr = np.arange(0, (n + 1) * m + 1, n + 1, dtype=np.int64)
        C = sp.csc_matrix((X.ravel().copy(), indices, indptr), shape=(n + m, m))
        P = sp.diags(self._h).tocsc()
        self._q = -self._h * self._c
        self._l = np.concatenate([tau, self._lo])
        self._u = np.concatenate([tau, self._hi])
        solver = self._osqp_module.OSQP()
        try:
            solver.setup(P, self._q.copy(), C, self._l.copy(), self._u.copy(), **self.settings)
        except ValueError as exc:
            raise InvalidArgument(f"OSQP rejected the settings {self.settings}: {exc}") from None
        self._solver = solver
        self._X = X
        # OSQP's compiled solver object gives the same calls without the Python wrapper's
        # per-call bookkeeping; use it when this osqp version has it.
        raw: Any = getattr(solver, "_solver", None)
        self._raw = raw
        self._fast = all(
            hasattr(raw, name) for name in ("update_data_mat", "update_data_vec", "solve")
        )
        self._ref_dynamic = self._reference_mode == "previous"
        infty = float(solver.constant("OSQP_INFTY"))
        self._infty = infty
        self._write_box(self._lo, self._hi)

    def _write_box(self, lo: FloatArray, hi: FloatArray) -> None:
        """Write the bounds rows of OSQP's l ≤ C F ≤ u (clipped to OSQP_INFTY)."""
        n = self._n
        self._l[n:] = np.maximum(lo, -self._infty)
        self._u[n:] = np.minimum(hi, self._infty)
        self._box_written = (lo, hi)

    def _on_configure(self, m: int) -> None:
        self._solver = None
        # solve_into's compiled certificate: 3×4 problems whose box and reference do not
        # depend on the previous answer (no "previous" reference; the rate limit is checked
        # at each call)
        self._compiled = m == 4 and self._reference_mode != "previous"
        self._row = np.empty((1, 7))  # the 3×4 certificate's scratch record row

    def solve_into(self, A: FloatArray, tau: FloatArray, rec: FloatArray, k: int) -> None:
        """:meth:`solve` into row k of ``rec`` (see :meth:`Allocator.solve_into`).

        The same OSQP calls; for 3×4 problems (without a rate limit or a ``"previous"``
        reference) the certificate and the margin are computed by a compiled kernel, and a
        failed certificate goes on to the same fallback as :meth:`solve`.
        """
        if not (self._solver is not None and self._compiled_ok(A, tau, rec, k)):
            super().solve_into(A, tau, rec, k)
            return
        tau_norm = math.hypot(*tau.tolist())
        flat = A.ravel()
        if not (math.isfinite(tau_norm) and math.isfinite(flat.dot(flat))):
            super().solve_into(A, tau, rec, k)  # solve raises its NonFiniteError
            return
        t0 = time.perf_counter()
        status_ok, iters, sol, y, lo, hi, c = self._run(A, tau)
        if status_ok and _certify_into(
            A, tau, self._h, c, lo, hi, y, CERTIFY_TOL * (1.0 + tau_norm), rec, k
        ):
            self._previous = rec[k, :4]
            return
        alloc = self._answer(A, tau, t0, status_ok, iters, sol, y, lo, hi, c)
        self._previous = alloc.tensions
        self._raise_if_strict(alloc, tau)
        write_record(rec, k, alloc)

    def _run(
        self, A: FloatArray, tau: FloatArray
    ) -> tuple[bool, int, Any, FloatArray, FloatArray, FloatArray, FloatArray]:
        """Update OSQP's problem to (A, τ) and solve it: (solved?, iterations, solution,
        multipliers y, the call's bounds lo, hi, and reference c)."""
        n = A.shape[0]
        if self._solver is None or n != self._n:
            self._setup(A, tau)
        lo, hi = self._box()
        c = self._target()
        X = self._X
        X[:, :n] = A.T
        l, u = self._l, self._u
        l[:n] = tau
        u[:n] = tau
        written_lo, written_hi = self._box_written
        if lo is not written_lo or hi is not written_hi:  # rate limit, or its first call
            self._write_box(lo, hi)
        q = -self._h * c if self._ref_dynamic else None
        if self._fast:
            raw = self._raw
            raw.update_data_mat(P_x=None, P_i=None, A_x=X.ravel(), A_i=None)
            raw.update_data_vec(q=q, l=l, u=u)
            raw.solve()
            info = raw.info
            status_ok = info.status_val in (1, 2)  # OSQP_SOLVED, OSQP_SOLVED_INACCURATE
            iters = int(info.iter)
            sol = raw.solution
            y = sol.y  # each attribute read copies a vector: x only where it is used
        else:
            if q is not None:
                self._solver.update(q=q)
            self._solver.update(Ax=X.ravel().copy(), l=l, u=u)
            res = self._solver.solve(raise_error=False)
            status_ok = res.info.status_val in (1, 2)
            iters = int(res.info.iter)
            sol = res
            y = res.y
        return status_ok, iters, sol, y, lo, hi, c

    def _solve(self, A: FloatArray, tau: FloatArray, t0: float) -> Allocation:
        status_ok, iters, sol, y, lo, hi, c = self._run(A, tau)
        return self._answer(A, tau, t0, status_ok, iters, sol, y, lo, hi, c)

    def _answer(
        self,
        A: FloatArray,
        tau: FloatArray,
        t0: float,
        status_ok: bool,
        iters: int,
        sol: Any,
        y: FloatArray,
        lo: FloatArray,
        hi: FloatArray,
        c: FloatArray,
    ) -> Allocation:
        """Certify OSQP's answer, or replace it by the exact fallback."""
        n, m = A.shape
        small = n == 3 and m == 4
        tau_norm = math.sqrt(tau.dot(tau))
        if status_ok:
            tol_cert = CERTIFY_TOL * (1.0 + tau_norm)
            if small:
                row = self._row
                if _certify_into(A, tau, self._h, c, lo, hi, y, tol_cert, row, 0):
                    return new_allocation(
                        row[0, :4].copy(),
                        Status.OPTIMAL,
                        float(row[0, 5]),
                        0.0,  # bound violation: F(ν) is clipped to the box
                        float(row[0, 6]),
                        iters,
                        time.perf_counter() - t0,
                        tau_norm,
                        "osqp",
                    )
            else:
                cert_a = certified_tensions(A, tau, self._h, c, lo, hi, y[:n], tol_cert)
                if cert_a is not None:
                    Fc, residual = cert_a
                    if m == n + 1:
                        margin = self._interval_margin(A, Fc, lo, hi)
                    else:
                        margin = min((Fc - lo).min(), (hi - Fc).min()).item()
                    return new_allocation(
                        Fc,
                        Status.OPTIMAL,
                        residual,
                        0.0,  # bound violation: F(ν) is clipped to the box
                        margin,
                        iters,
                        time.perf_counter() - t0,
                        tau_norm,
                        "osqp",
                    )
            if not self.fallback:
                F = np.clip(sol.x, lo, hi)
                return make_allocation(A, tau, F, lo, hi, Status.INACCURATE, "osqp", t0, iters)
        elif not self.fallback:
            F = np.clip(np.nan_to_num(sol.x), lo, hi)
            return make_allocation(A, tau, F, lo, hi, Status.INACCURATE, "osqp", t0, iters)
        tol_res = FEASIBILITY_TOL * (1.0 + tau_norm)
        fb_margin: float | None = None
        if m == n + 1:  # one redundant cable: the closed-form interval method (Eqs. 10-15)
            sol_i = null_and_particular_any(A, tau)
            if sol_i is not None:
                Fl, fb_margin = interval_tensions(
                    sol_i[0], sol_i[1], lo.tolist(), hi.tolist(), self._h.tolist(), c.tolist()
                )
                if Fl is not None:
                    F = np.array(Fl)
                    return make_allocation(
                        A, tau, F, lo, hi, Status.FALLBACK, "interval", t0, iters, fb_margin
                    )
        nu0 = y[:n] if status_ok and np.isfinite(y).all() else None
        F, feasible, method, it = exact_solve(A, tau, self._h, c, lo, hi, nu0, tol_res)
        status = Status.FALLBACK if feasible else Status.INFEASIBLE
        # warm start the next call from the exact answer, not from OSQP's failed one
        if self._fast:
            self._raw.warm_start(F, np.zeros(n + m))
        return make_allocation(A, tau, F, lo, hi, status, method, t0, iters + it, fb_margin)

    @staticmethod
    def _interval_margin(A: FloatArray, F: FloatArray, lo: FloatArray, hi: FloatArray) -> float:
        """Width of the feasible λ interval (Eq. 15) for one redundant cable [N].

        The interval of λ in F + ξ λ for any solution F of A F = τ (here the certified
        tensions) has the width of the one around F_p: only ξ is needed.
        """
        sol = null_and_particular(A, np.zeros(A.shape[0]))
        if sol is None:
            return -math.inf
        lam_lo, lam_hi = lambda_interval(F.tolist(), sol[0].tolist(), lo.tolist(), hi.tolist())
        return lam_hi - lam_lo
