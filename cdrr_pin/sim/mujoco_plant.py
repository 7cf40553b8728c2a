"""`MujocoPlant`: the plant advanced by MuJoCo instead of Pinocchio's ABA and the loop's RK4.

The loop computes the tensions as usual (controller → allocator, from the Pinocchio model); the
plant then takes one MuJoCo step of the exported model (:mod:`cdrr_pin.model.mjcf`: the same
bodies, inertias, joints and cables) with MuJoCo's RK4 at the loop's step:

* ``cable_update="stage"``: the tensions F + Ω are the motors' controls (``ctrl``, gear −1), held
  over the step, and MuJoCo evaluates its tendons (lengths, Jacobians) at every RK4 stage. This
  is the loop's ``"stage"`` mode computed entirely by MuJoCo: M, the bias forces and the cable
  torque A(q) (F + Ω) all come from MuJoCo's own code.
* ``cable_update="hold"`` (the loop's default): the loop's torque τ = A(q_k)(F + Ω), held over the
  step, is applied as ``qfrc_applied``; MuJoCo's M and bias forces and its RK4 advance the state.

Control clamping is switched off in the plant's copy of the model so that the disturbance Ω
can take the cable force outside [f_min, f_max] as it does on the Pinocchio plant (Eq. 6); the
exported file keeps ``ctrlrange``. MuJoCo resets the state when it meets a non-finite or huge
acceleration; the plant reports that step as non-finite so the loop stops with
:class:`~cdrr_pin.errors.SimulationDiverged` instead of going on from the reset state.

With ``cables="elastic"`` the tendons are MuJoCo's own tension-only springs (no motors) and
the allocator's first tensions set their rest lengths (:mod:`cdrr_pin.sim.mujoco_elastic`);
the winches are locked (rest lengths held).

Needs the ``mujoco`` extra: ``pip install 'cdrr-pin[mujoco]'``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from cdrr_pin._types import FloatArray
from cdrr_pin.errors import InvalidArgument
from cdrr_pin.model.mjcf import CABLE_MODES, mjcf_document
from cdrr_pin.sim.mujoco_elastic import bind_elastic
from cdrr_pin.sim.plant import Plant, PlantRun, RunSpec
from cdrr_pin.sim.rigid import rigid_drive

if TYPE_CHECKING:
    from cdrr_pin.model.robot import CableRobot
    from cdrr_pin.sim.schedules import PlantSchedule


def _import_mujoco() -> Any:
    try:
        import mujoco
    except ImportError:
        raise InvalidArgument(
            "the MuJoCo plant needs the 'mujoco' package: pip install 'cdrr-pin[mujoco]'"
        ) from None
    return mujoco


def _compile(
    mujoco: Any, robot: CableRobot, cables: str = "rigid", rest: FloatArray | None = None
) -> Any:
    """The MuJoCo model of ``robot``'s MJCF export (``cables`` and ``rest``: see
    :func:`~cdrr_pin.model.mjcf.mjcf_document`).

    Raises:
        InvalidArgument: MuJoCo refuses the export (its message, and the robot's files).
    """
    text = mjcf_document(robot, cables=cables, rest_lengths=rest)
    try:
        return mujoco.MjModel.from_xml_string(text)
    except ValueError as exc:
        reason = " ".join(str(exc).split())
        raise InvalidArgument(
            f"MuJoCo refuses the model exported from {robot.source}: {reason} (write the export "
            "with cdrr_pin.model.mjcf.write_mjcf to see the file it read)"
        ) from None


class MujocoPlant(Plant):
    """A plant whose arm MuJoCo integrates (see the module docstring).

    It wraps a robot (the constant plant) or a schedule and keeps its timing: at each step the
    loop picks the plant of :meth:`index` as usual, and this object advances the state with
    that plant's MuJoCo model.

    Args:
        plant: The robot, or a schedule (e.g. :class:`~cdrr_pin.sim.MassScaleSchedule`).
        cables: ``"rigid"`` (tendons with motors: the loop's tensions are applied) or
            ``"elastic"`` (MuJoCo's tension-only spring tendons; every cable needs EA).
        winches: With elastic cables, ``"locked"`` (rest lengths held at their start values)
            is the one MuJoCo mode; ``"driven"`` is refused.

    Raises:
        InvalidArgument: mujoco is not installed, a plant cannot be exported, an unknown
            mode, elastic cables without EA, or driven winches.
    """

    def __init__(
        self, plant: CableRobot | PlantSchedule, cables: str = "rigid", winches: str = "locked"
    ) -> None:
        super().__init__(plant)
        self._mujoco = _import_mujoco()
        if cables not in CABLE_MODES:
            raise InvalidArgument(f"cables must be one of {CABLE_MODES}, got {cables!r}")
        if winches != "locked":
            raise InvalidArgument(
                f"winches = {winches!r}: the MuJoCo plant has locked winches only (rest lengths "
                "held at their start values); run driven winches on the Pinocchio plant "
                '(plant = "pinocchio") or set winches = "locked"'
            )
        self.cables = cables
        self.winches = winches
        robots = self.schedule.plants()
        rest = None
        if cables == "elastic":  # placeholders: bind() sets the rest lengths at the start pose
            rest = robots[0].cable_lengths(pin.neutral(robots[0].model))
        self._models = [_compile(self._mujoco, p, cables, rest) for p in robots]
        for m in self._models:
            m.opt.disableflags |= int(self._mujoco.mjtDisableBit.mjDSBL_CLAMPCTRL)
        self._data = [self._mujoco.MjData(m) for m in self._models]
        self._stage = False
        self._bad = [
            int(self._mujoco.mjtWarning.mjWARN_BADQACC),
            int(self._mujoco.mjtWarning.mjWARN_BADQVEL),
            int(self._mujoco.mjtWarning.mjWARN_BADQPOS),
        ]

    def __getstate__(self) -> dict[str, Any]:
        """Pickled without the ``mujoco`` module (a worker process imports its own); the
        models and their data pickle themselves."""
        state = self.__dict__.copy()
        del state["_mujoco"]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._mujoco = _import_mujoco()

    def describe(self) -> str:
        cables = ", elastic tendons, locked winches" if self.cables == "elastic" else ""
        return f"MuJoCo {self._mujoco.__version__} RK4{cables}, {self.schedule.describe()}"

    def check(self, dt: float, q0: FloatArray, mode: str) -> None:
        """With elastic cables, the elastic plant's check of its cable modes (locked winches:
        :func:`cdrr_pin.sim.elastic_modes.check_elastic`); rigid cables have no modes of their
        own.

        Raises:
            UnresolvedMode: ``dt`` [s] cannot resolve the fastest cable mode about ``q0``.
        """
        if self.cables != "elastic":
            return
        from cdrr_pin.sim.elastic import ElasticPlant
        from cdrr_pin.sim.elastic_modes import check_elastic

        locked = ElasticPlant(self.schedule, "locked")
        check_elastic(locked.plants()[0], locked.params, dt, q0, mode)

    @property
    def models(self) -> list[Any]:
        """The MuJoCo models (``mujoco.MjModel``), one per plant of the schedule."""
        return list(self._models)

    def prepare(self, dt: float, integrator: str, cable_update: str) -> None:
        """Set the step [s] and the cable mode before a run (called by :meth:`bind`).

        Raises:
            InvalidArgument: ``integrator`` is not ``"rk4"`` (MuJoCo's RK4 is the one used).
        """
        if integrator != "rk4":
            raise InvalidArgument(
                f"the MuJoCo plant integrates with RK4; got integrator={integrator!r} "
                '(set integrator = "rk4")'
            )
        for m in self._models:
            m.opt.timestep = float(dt)
        self._stage = cable_update == "stage"
        for d in self._data:
            d.ctrl[:] = 0.0
            d.qfrc_applied[:] = 0.0

    def bind(self, run: RunSpec) -> PlantRun:
        """One run on MuJoCo: the rigid plant's records and step, MuJoCo's RK4 inside.

        Raises:
            InvalidArgument: See :meth:`prepare`.
        """
        self.prepare(run.dt, run.integrator, run.cable_update)
        if self.cables == "elastic":
            return bind_elastic(self.plants()[0], self._mujoco, self._models, self._data, run)
        # the rigid plant's bookkeeping (the applied torque, the joint torques, the measured
        # tensions) with MuJoCo's step in place of the integrator
        drive = rigid_drive(self.plants()[0], run)
        q_rec, v_rec = drive.q, drive.v
        record, hold, held, extra = drive.record, drive.hold, drive.held, drive.extra
        plant_of = run.plant_of
        advance = self.advance

        def step(k: int, j: int) -> float:
            torque = record(k, j)  # cables (+ joint torques), for "hold"
            hold(k, j)  # F + Ω, for "stage"
            return advance(
                plant_of[k], q_rec[k], v_rec[k], held, torque, q_rec[k + 1], v_rec[k + 1], extra
            )

        def finish(k: int, j: int) -> None:
            record(k, j)

        return PlantRun(
            q_rec, v_rec, drive.applied, step, finish, drive.measure, records=drive.records
        )

    def advance(
        self,
        index: int,
        q: FloatArray,
        v: FloatArray,
        tensions: FloatArray,
        torque: FloatArray,
        q_out: FloatArray,
        v_out: FloatArray,
        extra: FloatArray | None = None,
    ) -> float:
        """Advance (q, v) by one MuJoCo RK4 step of plant ``index``.

        Args:
            index: Which plant of :meth:`plants` [-].
            q, v: The state at t_k [rad, rad/s].
            tensions: F + Ω, the cable forces held over the step [N] (``"stage"`` mode).
            torque: τ = A(q_k)(F + Ω) (+ ``extra``) held over the step [N·m] (``"hold"``
                mode).
            q_out, v_out: Where the state at t_k+1 is written.
            extra: The joint torques besides the cables' (a patient's) held over the step
                [N·m], applied as ``qfrc_applied`` in ``"stage"`` mode (in ``"hold"`` mode
                they are already in ``torque``); None: none.

        Returns:
            ‖v_k+1‖² [rad²/s²], or inf when MuJoCo met a bad state and reset it.
        """
        mj = self._mujoco
        m, d = self._models[index], self._data[index]
        d.time = 0.0
        d.qpos[:] = q
        d.qvel[:] = v
        if self._stage:
            d.ctrl[:] = tensions
            if extra is not None:
                d.qfrc_applied[:] = extra
        else:
            d.qfrc_applied[:] = torque
        before = [int(d.warning[w].number) for w in self._bad]
        mj.mj_step(m, d)
        if [int(d.warning[w].number) for w in self._bad] != before:
            q_out[:] = np.nan  # MuJoCo reset the state: report the step as non-finite
            v_out[:] = np.nan
            return float("inf")
        q_out[:] = d.qpos
        v_out[:] = d.qvel
        return float(v_out.dot(v_out))
