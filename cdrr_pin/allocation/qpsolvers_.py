"""Baseline: the same QP through any backend that qpsolvers has installed, rebuilt every call.

This is how the problem is usually written today (``qpsolvers.solve_qp(P, q, A=A, b=tau,
lb=f_min, ub=f_max, solver=...)``). The answer is certified like OSQP's
(:func:`~cdrr_pin.allocation.exact.certify`, with the equality multipliers qpsolvers returns)
but not replaced: an answer that fails the check has status ``"inaccurate"``. Only when the
backend finds no solution at all does the exact least-wrench-error method give the tensions, so
the result is never NaN.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.allocation._kernels import exact as _exact_k
from cdrr_pin.allocation._kernels import layout as _layout
from cdrr_pin.allocation._kernels import linalg as _linalg
from cdrr_pin.allocation.base import Allocator, make_allocation
from cdrr_pin.allocation.box import TensionBox
from cdrr_pin.allocation.exact import certify, method_name
from cdrr_pin.allocation.osqp_ import OSQP_RANGE
from cdrr_pin.allocation.result import CERTIFY_TOL, Allocation, Status, new_row, view_allocation
from cdrr_pin.errors import SolverNotFound

INSTALL_HINT = "https://qpsolvers.github.io/qpsolvers/installation.html"


def installed_backends() -> list[str]:
    """QP backends that qpsolvers can use in this environment."""
    import qpsolvers

    return sorted(qpsolvers.available_solvers)


class QpsolversAllocator(Allocator):
    """Tensions from ``qpsolvers.solve_problem`` with a chosen backend (a baseline).

    Args:
        f_min: Lower bounds [N], scalar or per cable, or a whole
            :class:`~cdrr_pin.allocation.box.TensionBox` (bounds, weights, reference, rate
            limit).
        f_max: Upper bounds [N], scalar or per cable (with scalar or per-cable f_min).
        solver: qpsolvers backend name, e.g. ``"osqp"``, ``"clarabel"``, ``"proxqp"``.
        solver_options: Keyword arguments passed to the backend (e.g. tolerances).
        strict: Raise :class:`~cdrr_pin.errors.InfeasibleTorque` on an infeasible τ.

    Raises:
        SolverNotFound: The backend is not installed; the message lists the installed ones.
    """

    name = "qpsolvers"

    def __init__(
        self,
        f_min: ArrayLike | TensionBox,
        f_max: ArrayLike | None = None,
        *,
        solver: str = "osqp",
        solver_options: dict[str, Any] | None = None,
        strict: bool = False,
    ) -> None:
        super().__init__(f_min, f_max, strict=strict)
        available = installed_backends()
        if solver not in available:
            raise SolverNotFound(
                f"qpsolvers backend {solver!r} is not installed; installed backends: "
                f"{', '.join(available) or 'none'}. Install the backend's Python package "
                f"(see {INSTALL_HINT}) or pick one of those."
            )
        self.solver = solver
        self.solver_options = dict(solver_options or {})
        import qpsolvers

        # a backend that takes sparse matrices only (OSQP, Clarabel, ...) is given them
        self._sparse_only = solver not in qpsolvers.dense_solvers
        self.name = f"qpsolvers:{solver}"

    def _options(self) -> dict[str, object]:
        return {"solver": self.solver, "solver_options": dict(self.solver_options)}

    def _solve(self, A: FloatArray, tau: FloatArray, t0: float) -> Allocation:
        import qpsolvers

        n, m = A.shape
        lo, hi = self._box()
        c = self._target()
        tau_norm = _linalg.norm(tau)
        sol = None
        if max(float(np.abs(A).max()), float(np.abs(tau).max())) <= OSQP_RANGE:
            P: Any = np.diag(self._h)
            Aeq: Any = A
            if self._sparse_only:  # what qpsolvers would convert them to, without its warning
                import scipy.sparse as spa

                P, Aeq = spa.csc_matrix(P), spa.csc_matrix(A)
            problem = qpsolvers.Problem(
                P=P, q=-self._h * c, A=Aeq, b=tau, lb=lo, ub=np.minimum(hi, 1e20)
            )
            try:
                sol = qpsolvers.solve_problem(problem, solver=self.solver, **self.solver_options)
            except Exception:
                sol = None
        x = None if sol is None else sol.x
        if sol is not None and sol.found and x is not None and np.isfinite(x).all():
            y = sol.y if sol.y is not None else np.full(n, np.nan)
            Fc = certify(A, tau, self._h, c, lo, hi, y, CERTIFY_TOL * (1.0 + tau_norm))
            if Fc is not None:
                return make_allocation(A, tau, Fc, lo, hi, Status.OPTIMAL, self.name, t0)
            F = np.clip(x, lo, hi)
            return make_allocation(A, tau, F, lo, hi, Status.INACCURATE, self.name, t0)
        row = new_row(m)
        nu = np.zeros(n)
        code = _exact_k.exact_into(A, tau, self._h, c, lo, hi, nu, False, _layout.FALLBACK, row)
        return view_allocation(
            row, m, method_name(code, tau), time.perf_counter() - t0, math.hypot(*tau.tolist())
        )
