"""Exact minimum-norm bounded tensions for any redundancy: the active-set method.

:class:`ActiveSetAllocator` runs the engine's exact method (one compiled kernel,
:func:`cdrr_pin.allocation._kernels.exact_into`): semismooth Newton on the dual of

.. math::

    \\min_F \\tfrac12 (F - c)^T H (F - c) \\quad \\text{s.t.} \\quad A F = \\tau,
    \\quad lo \\le F \\le hi

which is an active-set method on the cables (a cable is free while c − H⁻¹Aᵀν is strictly
inside its bounds) ending with one exact linear solve on the final free set. It starts from the
previous call's multipliers, so along a smooth motion the previous active set is usually the
right one and the first Newton step lands on the answer. An infeasible τ gives the bounded
tensions with the least wrench error ‖A F − τ‖ (an exact active-set method for bounded least
squares), the minimum-norm ones among those.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.allocation._kernels import layout as _layout
from cdrr_pin.allocation.base import Allocator
from cdrr_pin.allocation.box import TensionBox
from cdrr_pin.allocation.exact import METHOD_NAMES, method_name

_OPTIMAL = _layout.OPTIMAL
_OVERFLOW = _layout.M_OVERFLOW


class ActiveSetAllocator(Allocator):
    """Exact minimum-norm (or weighted, reference-tracking) tensions within bounds, any n×m.

    The active-set method (semismooth Newton on the dual), warm-started from the previous call's
    multipliers (and so from its active set); status ``"optimal"`` when the tensions give τ,
    ``"infeasible"`` (least wrench error, then minimum norm) otherwise. A warm start never
    decides feasibility: when it does not converge, the method starts again from zero.

    Args:
        f_min: Lower bounds [N], scalar or per cable, or a whole
            :class:`~cdrr_pin.allocation.box.TensionBox` (bounds, weights, reference, rate
            limit).
        f_max: Upper bounds [N], scalar or per cable (with scalar or per-cable f_min).
        warm_start: Start from the previous call's multipliers (default True).
        strict: Raise :class:`~cdrr_pin.errors.InfeasibleTorque` on an infeasible τ.
    """

    name = "active-set"
    _row_solver = True

    def __init__(
        self,
        f_min: ArrayLike | TensionBox,
        f_max: ArrayLike | None = None,
        *,
        warm_start: bool = True,
        strict: bool = False,
    ) -> None:
        super().__init__(f_min, f_max, strict=strict)
        self.warm_start = bool(warm_start)
        self._nu = np.zeros(0)
        self._warm = False

    def _options(self) -> dict[str, object]:
        return {"warm_start": self.warm_start}

    def reset(self) -> None:
        """Forget the previous tensions and the warm start."""
        super().reset()
        self._warm = False
        self._nu[:] = 0.0

    def _packed(self) -> bool:
        """Whether weights, reference and box stay fixed from call to call (no rate limit, no
        ``"previous"`` reference): then one (4, m) array holds them (``exact_into_packed``)."""
        return self._rate_step is None and self._reference_mode != "previous"

    def row_kernels(self) -> tuple[str, ...]:
        """The row check and the one exact kernel this allocator's box calls for."""
        return ("_inputs_ok", "_exact_into_packed" if self._packed() else "_exact_into")

    def _on_configure(self, m: int) -> None:
        self._nu = np.zeros(0)
        self._warm = False
        self._problem = np.stack([self._h, self._c, self._lo, self._hi])  # rows h, c, lo, hi

    def _solve_row(self, A: FloatArray, tau: FloatArray, row: FloatArray) -> str:
        nu = self._nu
        if nu.shape[0] != A.shape[0]:
            nu = self._nu = np.zeros(A.shape[0])
            self._warm = False
        warm = self._warm and self.warm_start
        if self._packed():
            # weights, reference and box fixed since _configure: one (4, m) array
            code = self._exact_into_packed(A, tau, self._problem, nu, warm, _OPTIMAL, row)
        else:  # the box narrowed by the rate limit, or the previous tensions as reference
            lo, hi = self._box()
            c = self._target()
            code = self._exact_into(A, tau, self._h, c, lo, hi, nu, warm, _OPTIMAL, row)
        self._warm = True
        return METHOD_NAMES[code] if code != _OVERFLOW else method_name(code, tau)
