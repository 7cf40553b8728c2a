"""`AssistAsNeeded`: an error-based trainer with a forgetting factor (Emken et al. 2007)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.control._params import model_and_gains, positive_array, positive_float
from cdrr_pin.control.base import Controller
from cdrr_pin.errors import ControlError

if TYPE_CHECKING:
    from cdrr_pin.model.robot import CableRobot

#: Defaults of the law: f (forgetting factor) [-] and g (error gain) [N m/rad]; and the
#: weak feedback inside a repetition [N m/rad], [N m s/rad].
FORGETTING = 0.9
LEARNING_GAIN = 10.0
KP = 15.0
KD = 3.0


class AssistAsNeeded(Controller):
    """Assist-as-needed: the robot learns, repetition after repetition, the torque the patient
    lacks, and forgets a share of it every time, so it gives less when the patient does more.

    Emken et al. (2007) model motor adaptation, and design their robotic trainer, as an
    error-based update with a forgetting factor. Here, per joint and per sample j of a
    repetition of ``period`` seconds (sampled every ``dt``):

    .. math::
        u_{k+1}(j) = f\\,u_k(j) - g\\,e_k(j), \\qquad
        \\tau(t) = u_k(j) - K_P e - K_D \\dot e

    with e = q − q_d, e_k(j) the error seen at sample j of repetition k, 0 ≤ f ≤ 1 the
    forgetting factor and g ≥ 0 the learning gain; K_P, K_D is a weak feedback within the
    repetition. With zero error the assistance decays by f per repetition exactly; under a
    constant deficit d (a torque the patient lacks, static) with the feedback stiffness K_P,
    the error of repetition k is e_k = (u_k − d)/K_P with u_k → u* = g d / (g + (1 − f) K_P),
    so |e_∞| = (1 − f)|d| / (g + (1 − f) K_P) ≤ (1 − f)|d|/g: a bound the forgetting sets.

    The first repetition's assistance u_0(j) is ``initial_support`` × Ĝ(q_d) of the
    controller's model along the reference (1: full weight support, as a therapist starts; 0:
    none). The repetition k and sample j come from the time: k = ⌊t/period⌋, j = round(t/dt)
    mod S, S = round(period/dt); the update runs when t enters a new repetition.
    :meth:`reset` forgets what was learnt (the start of a session); the memory is kept from
    one repetition to the next of one run (a therapy session is one run of N repetitions).

    Args:
        robot: The controller's model (own Pinocchio data).
        kp: K_P per joint (or one for all) [N·m/rad] (> 0).
        kd: K_D per joint [N·m·s/rad] (> 0).
        forgetting: f ∈ [0, 1] [-].
        gain: g ≥ 0 per joint (or one for all) [N·m/rad].
        period: Duration of one repetition [s] (set by the session from the scenario's
            duration).
        dt: The loop's step [s] (from ``[simulation] dt``).
        initial_support: Share of the nominal gravity torque given at the first repetition
            [-] (≥ 0).

    Raises:
        ControlError: A parameter out of range (named), or a period shorter than dt.
    """

    name = "assist_as_needed"

    def __init__(
        self,
        robot: CableRobot,
        kp: ArrayLike = KP,
        kd: ArrayLike = KD,
        forgetting: float = FORGETTING,
        gain: ArrayLike = LEARNING_GAIN,
        period: float = 10.0,
        dt: float = 1e-3,
        initial_support: float = 1.0,
    ) -> None:
        self.kp, self.kd, self._model, self._data = model_and_gains(robot, kp, kd)
        n = self.kp.size
        f = float(forgetting) if isinstance(forgetting, int | float) else math.nan
        if isinstance(forgetting, bool) or not 0.0 <= f <= 1.0:
            raise ControlError(f"forgetting must be a number in [0, 1] [-], got {forgetting!r}")
        self.forgetting = f
        self.gain = positive_array("gain", gain, n, units="N·m/rad", allow_zero=True)
        self.period = positive_float("period", period, units="s")
        self.dt = positive_float("dt", dt, units="s")
        self.samples = round(self.period / self.dt)
        if self.samples < 1 or abs(self.samples * self.dt - self.period) > 1e-9 * self.period:
            raise ControlError(
                f"period = {period!r} s must be a whole number of steps dt = {dt!r} s"
            )
        support = float(initial_support) if isinstance(initial_support, int | float) else -1.0
        if isinstance(initial_support, bool) or not (math.isfinite(support) and support >= 0.0):
            raise ControlError(
                f"initial_support must be a finite number >= 0 [-], got {initial_support!r}"
            )
        self.initial_support = support
        self._n = n
        self.reset()

    def reset(self) -> None:
        """Forget the learnt assistance: the next call starts repetition 0 with u_0."""
        self.memory = np.full((self.samples, self._n), math.nan)  # u_k(j), filled by u_0
        self.errors = np.zeros((self.samples, self._n))  # e_k(j) of the running repetition
        self.repetition = 0
        self.history: list[FloatArray] = []  # mean |u_k| per joint of each finished repetition

    def end_repetition(self) -> None:
        """Apply the update u ← f u − g e with the errors of the repetition just finished."""
        self.history.append(np.nanmean(np.abs(self.memory), axis=0))
        np.multiply(self.memory, self.forgetting, out=self.memory)
        self.memory -= self.gain * self.errors
        self.errors[:] = 0.0
        self.repetition += 1

    def torque(
        self,
        t: float,
        q: FloatArray,
        v: FloatArray,
        q_d: FloatArray,
        v_d: FloatArray,
        a_d: FloatArray,
    ) -> FloatArray:
        """τ = u_k(j) − K_P e − K_D ė [N·m] (see the class docstring)."""
        step = math.floor(t / self.dt + 0.5)
        rep, j = divmod(step, self.samples)
        if rep == self.repetition + 1:  # entering the next repetition: learn from the last
            self.end_repetition()
        u = self.memory[j]
        if math.isnan(u[0]):  # the first repetition: the initial support along the reference
            u[:] = self.initial_support * pin.computeGeneralizedGravity(
                self._model, self._data, q_d
            )
        e = q - q_d
        if rep == self.repetition:
            self.errors[j] = e
        out: FloatArray = u - self.kp * e - self.kd * (v - v_d)
        return out

    def assistance(self) -> FloatArray:
        """The learnt assistance u_k(j) of the current repetition (S, n) [N·m] (NaN where the
        first repetition has not been reached yet)."""
        return self.memory.copy()

    def params(self) -> dict[str, object]:
        """``name``, ``kp``, ``kd``, ``forgetting``, ``gain``, ``period``, ``dt``,
        ``initial_support``."""
        return self._named(
            kp=self.kp,
            kd=self.kd,
            forgetting=self.forgetting,
            gain=self.gain,
            period=self.period,
            dt=self.dt,
            initial_support=self.initial_support,
        )
