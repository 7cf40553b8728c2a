"""`PDGravity`: PD control plus gravity compensation, the simplest model-based baseline."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pinocchio as pin
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.control._kernels import pd_feedback as _pd_feedback
from cdrr_pin.control._params import model_and_gains
from cdrr_pin.control.base import Controller

if TYPE_CHECKING:
    from cdrr_pin.model.robot import CableRobot


class PDGravity(Controller):
    """PD + gravity compensation with the controller's model.

    .. math:: \\tau = -K_P e - K_D \\dot e + G(q)

    One Pinocchio call (generalized gravity). For a constant reference the equilibrium e = 0 is
    globally asymptotically stable with an exact G; along a moving reference it leaves an error
    of order (M q̈_d + C q̇_d)/K_P.

    Args:
        robot: The controller's model (only ``robot.model`` is used; own Pinocchio data).
        kp: K_P, a scalar or one value per joint [N·m/rad].
        kd: K_D, a scalar or one value per joint [N·m·s/rad].

    Raises:
        ControlError: A gain is not finite and positive, or has the wrong length.
    """

    name = "pd_gravity"

    def __init__(self, robot: CableRobot, kp: ArrayLike, kd: ArrayLike) -> None:
        self.kp, self.kd, self._model, self._data = model_and_gains(robot, kp, kd)

    def torque(
        self,
        t: float,
        q: FloatArray,
        v: FloatArray,
        q_d: FloatArray,
        v_d: FloatArray,
        a_d: FloatArray,
    ) -> FloatArray:
        """τ = −K_P e − K_D ė + G(q) [N·m] (inputs not validated)."""
        tau: FloatArray = pin.computeGeneralizedGravity(self._model, self._data, q)
        return _pd_feedback(tau, self.kp, self.kd, q, q_d, v, v_d)

    def params(self) -> dict[str, object]:
        """``name``, ``kp`` [N·m/rad], ``kd`` [N·m·s/rad]."""
        return self._named(kp=self.kp, kd=self.kd)
