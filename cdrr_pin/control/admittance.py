"""`Admittance`: a virtual mass-damper driven by the estimated interaction torque."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.control._params import positive_array, positive_float
from cdrr_pin.control.base import Controller
from cdrr_pin.control.interaction import OBSERVER_GAIN, InteractionObserver

if TYPE_CHECKING:
    from cdrr_pin.model.robot import CableRobot

#: Defaults: a virtual inertia and damping per joint, no spring to the reference, and a stiff
#: inner loop (computed torque, acceleration units) that makes the arm follow the virtual one.
VIRTUAL_MASS = 0.2  # [kg m^2]
VIRTUAL_DAMPING = 2.0  # [N m s/rad]
INNER_KP = 400.0  # [1/s^2]
INNER_KD = 40.0  # [1/s]


class Admittance(Controller):
    """Joint-space admittance control: the arm moves as a virtual mass-damper (and spring)
    pushed by the patient's torque, which is estimated from the measured tensions.

    The virtual arm q_r obeys

    .. math:: M_a \\ddot q_r + D_a \\dot q_r + K_a (q_r - q_d) = \\hat\\tau_{ext}

    where τ̂_ext is the :class:`~cdrr_pin.control.interaction.InteractionObserver`'s estimate of
    the non-cable joint torque (the patient's), from the tensions the loop passes to
    :meth:`observe` and the controller's model: never the simulator's truth. K_a = 0 (default)
    is a free mass-damper: a constant torque τ gives the steady velocity q̇_r = D_a⁻¹ τ; K_a > 0
    pulls the virtual arm back to the reference (a patient-cooperative guide). The virtual arm
    is integrated by semi-implicit Euler at the loop's step, and the arm follows it with
    computed torque on the controller's model, cancelling the estimated torque so that the
    patient's push moves the virtual arm, not the arm off it:

    .. math::
        \\tau = \\hat M(q)\\,(\\ddot q_r - K_D (\\dot q - \\dot q_r) - K_P (q - q_r))
              + \\hat C(q, \\dot q)\\,\\dot q + \\hat G(q) - \\hat\\tau_{ext}

    The virtual arm starts on the reference. A call whose time is not one step ``dt`` after
    the previous one (the time-step check's probes) restarts the observer and the virtual arm
    there; a call at the same time re-evaluates without advancing.

    Args:
        robot: The controller's model (own Pinocchio data).
        mass: M_a per joint (or one for all) [kg·m²] (> 0).
        damping: D_a per joint [N·m·s/rad] (> 0).
        stiffness: K_a per joint [N·m/rad] (≥ 0).
        kp: Inner loop K_P [1/s²] (> 0).
        kd: Inner loop K_D [1/s] (> 0).
        observer_gain: K_o of the observer [1/s].
        dt: The loop's step [s] (set by the scenario from ``[simulation] dt``).

    Raises:
        ControlError: A parameter that is not finite and positive (or ≥ 0 for ``stiffness``).
    """

    name = "admittance"

    def __init__(
        self,
        robot: CableRobot,
        mass: ArrayLike = VIRTUAL_MASS,
        damping: ArrayLike = VIRTUAL_DAMPING,
        stiffness: ArrayLike = 0.0,
        kp: ArrayLike = INNER_KP,
        kd: ArrayLike = INNER_KD,
        observer_gain: float = OBSERVER_GAIN,
        dt: float = 1e-3,
    ) -> None:
        n = int(robot.model.nv)
        self.mass = positive_array("mass", mass, n, units="kg·m²")
        self.damping = positive_array("damping", damping, n, units="N·m·s/rad")
        self.stiffness = positive_array("stiffness", stiffness, n, units="N·m/rad", allow_zero=True)
        self.kp = positive_array("kp", kp, n, units="1/s²")
        self.kd = positive_array("kd", kd, n, units="1/s")
        self.dt = positive_float("dt", dt, units="s")
        self.observer = InteractionObserver(robot, observer_gain)
        self._model, self._data = robot.model, robot.model.createData()
        self._n = n
        self.reset()

    def reset(self) -> None:
        """The virtual arm and the observer start again at the next call."""
        self.observer.reset()
        self._t_last = math.nan
        self.q_r = np.zeros(self._n)
        self.v_r = np.zeros(self._n)
        self.a_r = np.zeros(self._n)

    def observe(self, tensions: FloatArray, a_mat: FloatArray) -> None:
        """Pass the measured tensions and A(q) to the observer."""
        self.observer.observe(tensions, a_mat)

    def torque(
        self,
        t: float,
        q: FloatArray,
        v: FloatArray,
        q_d: FloatArray,
        v_d: FloatArray,
        a_d: FloatArray,
    ) -> FloatArray:
        """τ of the class docstring [N·m] (inputs not validated)."""
        step = t - self._t_last
        tol = 1e-9 * max(1.0, abs(t))
        if abs(step - self.dt) <= tol:  # the next step: advance the observer, the virtual arm
            tau_ext = self.observer.update(q, v, self.dt)
            self.a_r = (
                tau_ext - self.damping * self.v_r - self.stiffness * (self.q_r - q_d)
            ) / self.mass
            self.v_r = self.v_r + self.dt * self.a_r
            self.q_r = self.q_r + self.dt * self.v_r
        elif abs(step) <= tol:  # the same time again: re-evaluate only
            tau_ext = self.observer.update(q, v, 0.0)
        else:  # the first call, or a jump in time: start on the reference
            self.observer.restart()
            self.observer.update(q, v, 0.0)
            self.q_r, self.v_r, self.a_r = q_d.copy(), v_d.copy(), np.zeros(self._n)
        self._t_last = t
        a_cmd = self.a_r - self.kd * (v - self.v_r) - self.kp * (q - self.q_r)
        tau: FloatArray = pin.rnea(self._model, self._data, q, v, a_cmd) - self.observer.estimate
        return tau

    def params(self) -> dict[str, object]:
        """``name``, ``mass`` [kg·m²], ``damping`` [N·m·s/rad], ``stiffness`` [N·m/rad],
        ``kp`` [1/s²], ``kd`` [1/s], ``observer_gain`` [1/s], ``dt`` [s]."""
        return self._named(
            mass=self.mass,
            damping=self.damping,
            stiffness=self.stiffness,
            kp=self.kp,
            kd=self.kd,
            observer_gain=self.observer.gain,
            dt=self.dt,
        )
