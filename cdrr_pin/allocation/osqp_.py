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
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.allocation._kernels import certificate as _certificate
from cdrr_pin.allocation._kernels import layout as _layout
from cdrr_pin.allocation.base import Allocator
from cdrr_pin.allocation.box import TensionBox
from cdrr_pin.allocation.exact import method_name
from cdrr_pin.allocation.result import CERTIFY_TOL
from cdrr_pin.errors import InvalidArgument

OSQP_RANGE = 1e20
"""Entries of A or τ beyond this magnitude skip OSQP (its own infinity is 1e30, and it raises
on data near it) and go to the exact method directly [N·m/N, N·m]."""
_RANGE_SQ = OSQP_RANGE**2

DEFAULT_SETTINGS: dict[str, Any] = {
    "eps_abs": 1e-6,
    "eps_rel": 1e-6,
    "eps_prim_inf": 1e-8,
    "eps_dual_inf": 1e-8,
    "polishing": True,
    "polish_refine_iter": 3,
    # The cap bounds OSQP's worst case: every answer is certified and a failed one goes to the
    # exact kernel (microseconds), so iterations beyond the point where OSQP converges on
    # well-posed problems only add latency. 1000 iterations cost about 0.3 ms on a 5×8
    # problem; with 4000, 1 % of the 5×8 arm's feasible torques took over 1 ms. In the paper's
    # reproduction 8 of 600 000 solves needed more than 1000 iterations (6 of them reached 4000
    # and fell back anyway); with the cap its tables are unchanged and one more step falls
    # back, to tensions within 2e-14 N of OSQP's.
    "max_iter": 1000,
    "check_termination": 5,
    # A fixed interval for OSQP's adaptive rho: the default (0) times the factorisation to pick
    # the interval, which on these tiny problems leaves rho at its first value; a cold solve of
    # the paper's gravity-holding problem then hit the iteration cap (4000 then) and needed the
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
        f_min: Lower bounds [N], scalar or per cable, or a whole
            :class:`~cdrr_pin.allocation.box.TensionBox` (bounds, weights, reference, rate
            limit).
        f_max: Upper bounds [N], scalar or per cable (with scalar or per-cable f_min).
        settings: OSQP settings that override :data:`DEFAULT_SETTINGS`.
        fallback: Use the exact fallback (default). With False, an answer that fails the
            check is returned with status ``"inaccurate"`` (for benchmarks of OSQP alone).
        strict: Raise :class:`~cdrr_pin.errors.InfeasibleTorque` on an infeasible τ.
    """

    name = "osqp"

    def __init__(
        self,
        f_min: ArrayLike | TensionBox,
        f_max: ArrayLike | None = None,
        *,
        settings: dict[str, Any] | None = None,
        fallback: bool = True,
        strict: bool = False,
    ) -> None:
        super().__init__(f_min, f_max, strict=strict)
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

    def _options(self) -> dict[str, object]:
        return {"settings": dict(self.settings), "fallback": self.fallback}

    def __getstate__(self) -> dict[str, Any]:
        """The state without the osqp module and OSQP's solver (neither pickles): the copy
        sets its problem up on its first solve, as a new allocator does."""
        state = super().__getstate__()
        state.pop("_osqp_module", None)
        state.pop("_raw", None)
        state.update(_solver=None, _n=-1, _fast=False)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        import osqp

        super().__setstate__(state)
        self._osqp_module = osqp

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
        self._nu = np.zeros(0)

    _row_solver = True

    def row_kernels(self) -> tuple[str, ...]:
        """The row check, the interval method and the exact method (the fallbacks of an
        answer that is not certified)."""
        return ("_inputs_ok", "_interval_into", "_exact_into")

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

    def _in_range(self, A: FloatArray, tau: FloatArray) -> bool:
        """Whether OSQP can take the data (entries within :data:`OSQP_RANGE`; checked on the
        norms, which bound every entry: two cheap calls instead of numpy reductions)."""
        flat = A.ravel()
        return bool(flat.dot(flat) <= _RANGE_SQ) and math.hypot(*tau.tolist()) <= OSQP_RANGE

    def _solve_row(self, A: FloatArray, tau: FloatArray, row: FloatArray) -> str:
        """OSQP, its certificate, and the exact fallback, into a record row."""
        n, m = A.shape
        iters = 0
        status_ok = False
        y: Any = None
        sol: Any = None
        if self._in_range(A, tau):
            try:
                status_ok, iters, sol, y, lo, hi, c = self._run(A, tau)
            except (ValueError, self._osqp_module.OSQPException):  # e.g. data beyond its range
                self._solver = None  # rebuilt on the next call
                status_ok = False
                lo, hi = self._box()
                c = self._target()
        else:
            lo, hi = self._box()
            c = self._target()
        if status_ok:
            tol_cert = CERTIFY_TOL * (1.0 + math.hypot(*tau.tolist()))
            if _certificate.certify_into(A, tau, self._h, c, lo, hi, y, tol_cert, row):
                row[m + _layout.ITERATIONS] = iters
                return "osqp"
            if not self.fallback:
                F = np.clip(sol.x, lo, hi)
                _certificate.evidence_into(A, tau, F, lo, hi, _layout.INACCURATE, iters, row)
                return "osqp"
        elif not self.fallback:
            x = np.zeros(m) if sol is None else np.nan_to_num(sol.x, posinf=0.0, neginf=0.0)
            _certificate.evidence_into(
                A, tau, np.clip(x, lo, hi), lo, hi, _layout.INACCURATE, iters, row
            )
            return "osqp"
        if m == n + 1:  # one redundant cable: the closed-form interval method (Eqs. 10-15)
            if self._interval_into(A, tau, lo, hi, self._h, c, True, row) == 1:
                row[_layout.STATUS + m] = _layout.FALLBACK
                row[_layout.ITERATIONS + m] = iters
                return "interval"
        nu = self._nu
        if nu.shape[0] != n:
            nu = self._nu = np.zeros(n)
        warm = status_ok and y is not None and bool(np.isfinite(y[:n]).all())
        if warm:
            nu[:] = y[:n]
        code = self._exact_into(A, tau, self._h, c, lo, hi, nu, warm, _layout.FALLBACK, row)
        row[_layout.ITERATIONS + m] += iters
        # warm start the next call from the exact answer, not from OSQP's failed one
        if self._fast and self._solver is not None:
            self._raw.warm_start(row[:m].copy(), np.zeros(n + m))
        return method_name(code, tau)
