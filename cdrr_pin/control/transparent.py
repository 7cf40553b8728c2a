"""`Transparent`: gravity and friction compensation only (the patient moves a weightless arm)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.control._params import positive_array, positive_float
from cdrr_pin.control.base import Controller

if TYPE_CHECKING:
    from cdrr_pin.model.robot import CableRobot

#: ε of the smooth Coulomb term tanh(q̇/ε) [rad/s] (the winches' ``coulomb_rate``).
COULOMB_RATE = 0.1


class Transparent(Controller):
    """Transparent mode: the robot carries the arm's weight and cancels friction, nothing else.

    .. math:: \\tau = \\hat G(q) + b\\,\\dot q + \\tau_c \\tanh(\\dot q / \\varepsilon)

    The reference is ignored: the patient leads. With an exact model and no friction the
    interaction torque τ_int = A(q)(F + Ω) − G(q) (the robot's torque beyond the arm's weight,
    see docs/therapy.md) is zero up to the allocator's residual.

    Args:
        robot: The controller's model (own Pinocchio data).
        viscous: b per joint (or one for all), the viscous friction compensated [N·m·s/rad]
            (≥ 0; default 0).
        coulomb: τ_c per joint (or one for all), the Coulomb friction compensated [N·m]
            (≥ 0; default 0).
        coulomb_rate: ε > 0 of the smooth sign [rad/s].

    Raises:
        ControlError: A negative or non-finite parameter, or one of the wrong length.
    """

    name = "transparent"

    def __init__(
        self,
        robot: CableRobot,
        viscous: ArrayLike = 0.0,
        coulomb: ArrayLike = 0.0,
        coulomb_rate: float = COULOMB_RATE,
    ) -> None:
        n = int(robot.model.nv)
        self.viscous = positive_array("viscous", viscous, n, units="N·m·s/rad", allow_zero=True)
        self.coulomb = positive_array("coulomb", coulomb, n, units="N·m", allow_zero=True)
        self.coulomb_rate = positive_float("coulomb_rate", coulomb_rate, units="rad/s")
        self._friction = bool(np.any(self.viscous) or np.any(self.coulomb))
        self._model, self._data = robot.model, robot.model.createData()

    def torque(
        self,
        t: float,
        q: FloatArray,
        v: FloatArray,
        q_d: FloatArray,
        v_d: FloatArray,
        a_d: FloatArray,
    ) -> FloatArray:
        """τ = Ĝ(q) + b q̇ + τ_c tanh(q̇/ε) [N·m] (the reference is not used)."""
        tau: FloatArray = pin.computeGeneralizedGravity(self._model, self._data, q)
        if self._friction:
            tau = tau + self.viscous * v + self.coulomb * np.tanh(v / self.coulomb_rate)
        return tau

    def params(self) -> dict[str, object]:
        """``name``, ``viscous`` [N·m·s/rad], ``coulomb`` [N·m], ``coulomb_rate`` [rad/s]."""
        return self._named(
            viscous=self.viscous, coulomb=self.coulomb, coulomb_rate=self.coulomb_rate
        )
