"""The plant interface: what the loop advances from one sample to the next.

The loop (:mod:`cdrr_pin.sim.loop`) samples the controller and the allocator at the control
rate and holds their command (the allocator's tensions, zero-order hold) while the plant
advances at its own, finer or equal, step dt. A plant is any object that, given that command,
advances the true state of the arm — and whatever state of its own it has (winch angles and
rates, a tension loop's integrators) — by one step:

- :class:`~cdrr_pin.sim.rigid.RigidPlant`: ideal cables, the allocator's tensions applied
  exactly (τ = A(q)(F + Ω), Eq. 6), the arm integrated by Pinocchio's ABA and an integrator of
  :mod:`cdrr_pin.sim.integrators` (the default, today's bits);
- :class:`~cdrr_pin.sim.mujoco_plant.MujocoPlant`: the same plant integrated by MuJoCo;
- :class:`~cdrr_pin.sim.elastic.ElasticPlant`: elastic cables, winches and a tension loop.

A :class:`Plant` is a reusable description (like a controller or an allocator); for each run
the loop calls :meth:`Plant.bind` with a :class:`RunSpec` and drives the :class:`PlantRun` it
returns:

1. after the first allocation, :meth:`PlantRun.start` (an elastic plant sets its rest lengths
   so that the start pose is a static equilibrium with those tensions);
2. for each sample k < K, ``step(k, j)``: record sample k (applied torque, cable states) and
   advance the state from t_k to t_k+1 = t_k + dt with row j of the allocator's record held;
   it returns ‖v_k+1‖² for the loop's divergence check, or raises
   :class:`~cdrr_pin.sim.integrators.StepFailed`;
3. at the last sample, ``finish(K, j)``: record it without advancing.

The plant owns the state records ``q`` and ``v`` (K + 1, n): the loop reads row k (the true
state at t_k) and a plant step writes row k + 1.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from cdrr_pin._types import FloatArray
from cdrr_pin.sim.schedules import ConstantPlant, PlantSchedule

if TYPE_CHECKING:
    from cdrr_pin.model.robot import CableRobot
    from cdrr_pin.sim.joint_torque import JointTorque
    from cdrr_pin.sim.sensors import SensorReadings


DIVERGENCE_SPEED = 1e6  # [rad/s] a rate of the state above this is treated as divergence


@dataclass(frozen=True)
class RunSpec:
    """What the loop hands a plant for one run (arrays owned by the loop, read-only here).

    Attributes:
        dt: The plant step [s].
        steps: K: the run has samples 0..K at t_k = k dt.
        q0, v0: The initial state (n,) [rad, rad/s].
        tensions: The allocator's record of tensions (J, m) [N], one row per control sample;
            a step with command row j holds ``tensions[j]``.
        omega: Ω(t_k) (K + 1, m) [N], added to the cable forces on the arm (Eq. 6).
        omega_on: Whether row k of ``omega`` is nonzero (K + 1 entries).
        plant_of: Index into ``plants()`` of the plant active at each sample (K + 1 entries).
        integrator: The integrator's name (:data:`~cdrr_pin.sim.integrators.INTEGRATORS`).
        cable_update: ``"hold"`` or ``"stage"`` (see :class:`~cdrr_pin.sim.Simulation`).
        joint_torques: Torques besides the cables' (a patient's), at the true state.
        shared_structure: A(q_k) at the true q_k, written by the loop before each step, when
            the loop computes it there anyway (control at every step, exact measurements);
            None when the plant must evaluate A itself.
        readings: The run's sensor readings (noise drawn once, seeded), or None for exact
            measurements.
        control_every: Plant steps per control period (sample k holds command row
            k // control_every).
    """

    dt: float
    steps: int
    q0: FloatArray
    v0: FloatArray
    tensions: FloatArray
    omega: FloatArray
    omega_on: list[bool]
    plant_of: list[int]
    integrator: str
    cable_update: str
    joint_torques: tuple[JointTorque, ...] = ()
    shared_structure: FloatArray | None = None
    readings: SensorReadings | None = None
    control_every: int = 1


StepFn = Callable[[int, int], float]
"""``step(k, j)``: record sample k and advance it to k + 1 with command row j held;
returns ‖v_k+1‖² [rad²/s²]."""
FinishFn = Callable[[int, int], None]
"""``finish(K, j)``: record the last sample without advancing."""


def _no_start() -> None:
    return None


def _no_records(kept: int) -> dict[str, FloatArray]:
    return {}


@dataclass
class PlantRun:
    """One run of a plant: its state records and its step (see the module docstring).

    Attributes:
        q: Joint angle records (K + 1, n) [rad]; row 0 is q0.
        v: Joint rate records (K + 1, n) [rad/s]; row 0 is v0.
        applied: The cable torque A(q_k)(F + Ω_k) on the arm at each sample (K + 1, n) [N·m].
        step: See :data:`StepFn`.
        finish: See :data:`FinishFn`.
        measure: ``measure(k, out)`` writes the tensions the sensors read at sample k [N]
            into ``out`` (for ``Controller.observe``; noise included, not delayed).
        start: Called once, after the first allocation (row 0 of ``RunSpec.tensions`` set).
        records: ``records(kept)``: the plant's own records of samples 0..kept − 1, by the
            names of ``SimResult``'s optional arrays.
        meta: What the plant adds to the result's ``meta``.
    """

    q: FloatArray
    v: FloatArray
    applied: FloatArray
    step: StepFn
    finish: FinishFn
    measure: Callable[[int, FloatArray], None]
    start: Callable[[], None] = _no_start
    records: Callable[[int], dict[str, FloatArray]] = _no_records
    meta: dict[str, Any] = field(default_factory=dict)


def state_records(run: RunSpec, n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The records every plant keeps, (K + 1, n) each: q and v (row 0 the initial state, the
    other rows written by the steps) and the applied cable torque (written by the steps)."""
    k_all = run.steps + 1
    q_rec = np.empty((k_all, n))
    v_rec = np.empty((k_all, n))
    q_rec[0], v_rec[0] = run.q0, run.v0
    return q_rec, v_rec, np.empty((k_all, n))


def spring_records(
    kept: int,
    tension: FloatArray,
    length: FloatArray,
    rest: FloatArray,
    patient: FloatArray | None,
    winches: tuple[FloatArray, FloatArray, FloatArray] | None = None,
) -> dict[str, FloatArray]:
    """The records of a plant with elastic cables, samples 0..kept − 1, by the names of
    ``SimResult``'s optional arrays: ``cable_tension`` [N], ``cable_length`` and
    ``rest_length`` [m], with driven winches ``winch_angle`` [rad], ``winch_rate`` [rad/s] and
    ``motor_torque`` [N·m] (``winches``, in that order), and with a patient
    ``patient_torque`` [N·m]."""
    out = {
        "cable_tension": tension[:kept],
        "cable_length": length[:kept],
        "rest_length": rest[:kept],
    }
    if winches is not None:
        angle, rate, motor = winches
        out.update(winch_angle=angle[:kept], winch_rate=rate[:kept], motor_torque=motor[:kept])
    if patient is not None:
        out["patient_torque"] = patient[:kept]
    return out


class Plant(ABC):
    """A plant the loop drives (see the module docstring).

    Args:
        plant: The robot (a constant plant) or a schedule of robots (model uncertainty); the
            loop picks the plant of :meth:`index` at each sample.
    """

    def __init__(self, plant: CableRobot | PlantSchedule) -> None:
        self.schedule = plant if isinstance(plant, PlantSchedule) else ConstantPlant(plant)

    def plants(self) -> list[CableRobot]:
        """Every distinct robot model the plant can be."""
        return self.schedule.plants()

    def index(self, t: FloatArray) -> NDArray[np.int64]:
        """For each time, the index into :meth:`plants` of the model active then."""
        return self.schedule.index(t)

    def describe(self) -> str:
        """One line for records."""
        return self.schedule.describe()

    def check(self, dt: float, q0: FloatArray, mode: str) -> None:  # noqa: B027 (no modes)
        """Refuse (``mode="raise"``) or warn about (``"warn"``) a plant step ``dt`` [s] that
        this plant cannot resolve about rest at ``q0`` [rad]. The rigid plant has no modes of
        its own (the loop's time-step check covers the closed loop)."""

    @abstractmethod
    def bind(self, run: RunSpec) -> PlantRun:
        """Prepare one run: the state records, work arrays and the step."""
