"""`LyapunovController`: the paper's Lyapunov-based tracking control, Eqs. 27-30."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.control._kernels import lyapunov_feedback as _lyapunov_feedback
from cdrr_pin.control._kernels import shifted_acceleration as _shifted_acceleration
from cdrr_pin.control._params import model_and_gains, positive_float
from cdrr_pin.control.base import Controller

if TYPE_CHECKING:
    from cdrr_pin.model.robot import CableRobot


class LyapunovController(Controller):
    """Lyapunov-based control with the controller's own (nominal) model, Eqs. 27-30.

    .. math::
        T = M(q)\\,\\ddot q_s + C(q, \\dot q)\\,\\dot q_s + G(q) - K_D \\dot e - K_P e,
        \\qquad \\dot q_s = \\dot q_d - \\varepsilon e,
        \\qquad \\ddot q_s = \\ddot q_d - \\varepsilon \\dot e

    (Eq. 27 with Eq. 29; expanded, it is Eq. 30). It is evaluated as
    ``rnea(q, q̇, q̈_s) − C(q, q̇)(ė + εe) − K_D ė − K_P e``: RNEA gives M q̈_s + C q̇ + G and
    q̇_s − q̇ = −(ė + εe), so two Pinocchio calls per step. With z = ė + εe the last three
    terms are −(C + K_D) z − (K_P − ε K_D) e, which is how they are computed (by compiled
    kernels around the two Pinocchio calls). With the exact model the closed
    loop is M(ë + εė) + C(ė + εe) + K_D ė + K_P e = 0 (Eq. 32) and Ḣ = −ε eᵀK_P e − ėᵀK_D ė
    (Eq. 36).

    Args:
        robot: The controller's model (not the plant: model uncertainty is a property of the
            scenario). Only ``robot.model`` is used; the controller owns its Pinocchio data.
        kp: K_P, a scalar or one value per joint [N·m/rad]; the paper uses 90.
        kd: K_D, a scalar or one value per joint [N·m·s/rad]; the paper uses 90.
        epsilon: ε of Eq. 29 [1/s] (not given in the paper; see
            :data:`cdrr_pin.control.defaults.EPSILON`).

    Raises:
        ControlError: A gain or ε is not finite and positive, or has the wrong length.
    """

    name = "lyapunov"

    def __init__(self, robot: CableRobot, kp: ArrayLike, kd: ArrayLike, epsilon: float) -> None:
        self.kp, self.kd, self._model, self._data = model_and_gains(robot, kp, kd)
        self.epsilon = positive_float("epsilon", epsilon, units="1/s")
        self._a_s = np.empty(self.kp.size)  # q̈_s, a buffer (Pinocchio copies its inputs)
        self._kp_shifted = self.kp - self.epsilon * self.kd  # K_P − ε K_D [N·m/rad]

    def torque(
        self,
        t: float,
        q: FloatArray,
        v: FloatArray,
        q_d: FloatArray,
        v_d: FloatArray,
        a_d: FloatArray,
    ) -> FloatArray:
        """T of Eq. 27 [N·m] (see the class docstring; inputs not validated)."""
        a_s = _shifted_acceleration(a_d, v, v_d, self.epsilon, self._a_s)
        tau: FloatArray = pin.rnea(self._model, self._data, q, v, a_s)
        coriolis = pin.computeCoriolisMatrix(self._model, self._data, q, v)
        _lyapunov_feedback(tau, coriolis, self.kd, self._kp_shifted, self.epsilon, q, q_d, v, v_d)
        return tau

    def params(self) -> dict[str, object]:
        """``name``, ``kp`` [N·m/rad], ``kd`` [N·m·s/rad], ``epsilon`` [1/s]."""
        return self._named(kp=self.kp, kd=self.kd, epsilon=self.epsilon)
