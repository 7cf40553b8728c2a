"""`ComputedTorque`: the full computed-torque (inverse dynamics) baseline."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.control._kernels import pd_feedback as _pd_feedback
from cdrr_pin.control._params import model_and_gains
from cdrr_pin.control.base import Controller

if TYPE_CHECKING:
    from cdrr_pin.model.robot import CableRobot


class ComputedTorque(Controller):
    """Computed-torque control with the controller's model (Eq. 40 with the exact M, C, G).

    .. math::
        \\tau = M(q)\\,(\\ddot q_d - K_D \\dot e - K_P e) + C(q, \\dot q)\\,\\dot q + G(q)

    evaluated by one RNEA call. **The gains act in acceleration units**: K_P [1/s²], K_D [1/s].
    With an exact model the closed loop is ë + K_D ė + K_P e = 0 whatever M(q) is; with the
    paper's K_P = K_D = 90 its poles are −1.01 s⁻¹ and −89 s⁻¹.

    Args:
        robot: The controller's model (only ``robot.model`` is used; own Pinocchio data).
        kp: K_P, a scalar or one value per joint [1/s²].
        kd: K_D, a scalar or one value per joint [1/s].

    Raises:
        ControlError: A gain is not finite and positive, or has the wrong length.
    """

    name = "computed_torque"

    def __init__(self, robot: CableRobot, kp: ArrayLike, kd: ArrayLike) -> None:
        self.kp, self.kd, self._model, self._data = model_and_gains(
            robot, kp, kd, kp_units="1/s²", kd_units="1/s"
        )

    def torque(
        self,
        t: float,
        q: FloatArray,
        v: FloatArray,
        q_d: FloatArray,
        v_d: FloatArray,
        a_d: FloatArray,
    ) -> FloatArray:
        """τ = M(q)(q̈_d − K_D ė − K_P e) + C q̇ + G [N·m] (inputs not validated)."""
        a = _pd_feedback(np.array(a_d), self.kp, self.kd, q, q_d, v, v_d)  # q̈_d − K_P e − K_D ė
        tau: FloatArray = pin.rnea(self._model, self._data, q, v, a)
        return tau

    def params(self) -> dict[str, object]:
        """``name``, ``kp`` [1/s²], ``kd`` [1/s] (acceleration units)."""
        return self._named(kp=self.kp, kd=self.kd, gain_units="acceleration (kp [1/s^2], kd [1/s])")
