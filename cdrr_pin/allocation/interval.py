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

The whole method is one compiled kernel for any n
(:func:`cdrr_pin.allocation._kernels.interval_into`): ξ and F_p from the signed minors and
Cramer's rule for 3×4, from a Householder QR of Aᵀ otherwise.
"""

from __future__ import annotations

import numpy as np

from cdrr_pin._types import FloatArray
from cdrr_pin.allocation._kernels import layout as _layout
from cdrr_pin.allocation.base import Allocator
from cdrr_pin.allocation.exact import method_name
from cdrr_pin.errors import UnsupportedRedundancy


class LambdaIntervalAllocator(Allocator):
    """The paper's allocation for one redundant cable (Eqs. 10-15), exact and in closed form.

    Finds the interval of λ in F = F_p + ξ λ that keeps every tension within its bounds and the
    λ in it that minimises ½‖W(F − F_ref)‖² (the minimum-norm tensions by default). The
    allocation's ``interval_width`` is the interval's width [N] (ξ has unit norm).

    Infeasible τ (empty interval): the least-wrench-error tensions, status ``"infeasible"``. A
    rank-deficient A (a singular configuration): the exact general method, status
    ``"fallback"``.

    Args:
        f_min: Lower bounds [N], scalar or per cable, or a whole
            :class:`~cdrr_pin.allocation.box.TensionBox` (bounds, weights, reference, rate
            limit).
        f_max: Upper bounds [N], scalar or per cable (with scalar or per-cable f_min).
        strict: Raise :class:`~cdrr_pin.errors.InfeasibleTorque` on an infeasible τ.

    Raises:
        UnsupportedRedundancy: (from ``solve``) A does not have exactly one more column than
            rows.
    """

    name = "interval"
    _row_solver = True

    def row_kernels(self) -> tuple[str, ...]:
        """The row check, the interval kernel and its exact fallback."""
        return ("_inputs_ok", "_interval_into", "_exact_into")

    def _on_configure(self, m: int) -> None:
        self._nu = np.zeros(0)

    def _solve_row(self, A: FloatArray, tau: FloatArray, row: FloatArray) -> str:
        n, m = A.shape
        if m != n + 1:
            raise UnsupportedRedundancy(
                f"LambdaIntervalAllocator handles exactly one redundant cable (m = n + 1), got "
                f"A of shape {A.shape} (redundancy {m - n}); use ActiveSetAllocator or "
                "OsqpAllocator for other cases"
            )
        lo, hi = self._box()
        c = self._target()
        if self._interval_into(A, tau, lo, hi, self._h, c, self._weighted, row) == 1:
            return "interval"
        # empty interval (infeasible τ) or rank-deficient A: the exact general method
        if self._nu.shape[0] != n:
            self._nu = np.zeros(n)
        else:
            self._nu[:] = 0.0
        code = self._exact_into(A, tau, self._h, c, lo, hi, self._nu, False, _layout.FALLBACK, row)
        return method_name(code, tau)
