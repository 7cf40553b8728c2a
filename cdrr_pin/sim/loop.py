"""The simulation loop: it composes the controller, the allocator and the plant.

At each control sample t_j = j·T_c (T_c = ``control_dt``, a whole number of plant steps; by
default T_c = dt, one control sample per plant step):

1. the sensors (:mod:`cdrr_pin.sim.sensors`, exact by default) measure the plant's state;
2. the controller gives τ_cmd from the measured state and the reference (q_d, q̇_d, q̈_d)(t_j);
3. the allocator gives tensions F within bounds with A(q) F ≈ τ_cmd, A at the measured q;
4. the command F is held (zero-order hold) while the plant (:mod:`cdrr_pin.sim.plant`)
   advances its true state by plant steps of dt until the next control sample: the rigid
   plant (:mod:`cdrr_pin.sim.rigid`, the default) applies τ = A(q_k)(F + Ω(t_k)) (Eq. 6) and
   integrates Pinocchio's ABA; the MuJoCo plant and the elastic plant (cables, winches, a
   tension loop) have their own steps behind the same interface.

The controller and the allocator are the only places a user's choice enters; the loop itself
only composes them. The time-step check is :mod:`cdrr_pin.sim.stability`.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from cdrr_pin._defaults import DEFAULT_DT
from cdrr_pin._types import FloatArray
from cdrr_pin.allocation.result import AllocationRecord
from cdrr_pin.errors import InvalidArgument, SimulationDiverged, UnstableTimeStep
from cdrr_pin.sim.integrators import (
    DEFAULT_INTEGRATOR,
    INTEGRATOR_NAMES,
    INTEGRATORS,
    StepFailed,
)
from cdrr_pin.sim.integrators import symplectic_euler_step as symplectic_euler_step
from cdrr_pin.sim.joint_torque import JointTorque
from cdrr_pin.sim.plant import DIVERGENCE_SPEED, Plant, RunSpec
from cdrr_pin.sim.rates import whole_steps
from cdrr_pin.sim.reference import Trajectory as Trajectory
from cdrr_pin.sim.result import SimResult
from cdrr_pin.sim.rigid import RigidPlant
from cdrr_pin.sim.schedules import DisturbanceSchedule, NoDisturbance, PlantSchedule
from cdrr_pin.sim.sensors import Sensors
from cdrr_pin.sim.stability import StabilityCheck as StabilityCheck
from cdrr_pin.sim.stability import check_time_step
from cdrr_pin.sim.warmup import _solve_into, observer
from cdrr_pin.sim.warmup import warm_up as warm_up

if TYPE_CHECKING:
    from cdrr_pin.allocation import Allocator
    from cdrr_pin.control import Controller
    from cdrr_pin.model.robot import CableRobot


CABLE_UPDATES = ("hold", "stage")
"""Valid ``cable_update`` names (the first is the default): A(q_k) held over the step, or
A(q_s) re-evaluated at each integrator stage with the tensions held."""
DEFAULT_CABLE_UPDATE = CABLE_UPDATES[0]


class Simulation:
    """A closed loop: sensors → controller → allocator → (held) → plant, at fixed steps.

    Args:
        controller: Gives τ_cmd (it holds its own, nominal, model).
        allocator: Gives the tensions; it is reset before each run.
        trajectory: The reference, sampled at ``dt`` (resampled if it is not).
        plant: The plant: a robot or a :class:`PlantSchedule` (model uncertainty) for the
            rigid plant, or a :class:`~cdrr_pin.sim.plant.Plant` (the MuJoCo or the elastic
            plant).
        disturbance: Ω(t) added to the cable forces on the arm (default none).
        dt: The plant's time step [s] (default 0.1 ms, see :data:`DEFAULT_DT`).
        integrator: ``"rk4"`` (default) or ``"euler"`` (symplectic Euler, see
            :func:`symplectic_euler_step`).
        cable_update: ``"hold"`` (A(q_k) held over the step, default) or ``"stage"`` (A
            re-evaluated at each integrator stage with the tensions held).
        check_dt: ``"raise"`` (default) refuses a control period that the linearised closed
            loop makes unstable, or a plant step that cannot resolve the plant's fastest mode,
            and warns when the period is within 20 % of the limit; ``"warn"`` only warns;
            ``"off"`` skips the checks.
        q0: Initial joint angles [rad] (default: the reference's first sample).
        v0: Initial joint rates [rad/s] (default zero).
        joint_torques: Torques on the joints besides the cables' (a patient's, see
            :class:`~cdrr_pin.sim.joint_torque.JointTorque`), evaluated at the true state at
            the start of each plant step and held over it, added to the cable torque; their
            sum is recorded as ``patient_torque``. Default none.
        control_dt: The control period T_c [s] of the controller and the allocator, a whole
            number of plant steps (default: ``dt``).
        sensors: The measurement model (:class:`~cdrr_pin.sim.sensors.Sensors`; default:
            exact measurements).

    Raises:
        UnstableTimeStep: ``control_dt`` is too large for the controller's gains (see
            :func:`check_time_step`); the message gives the largest stable period.
        InvalidArgument: Mismatched sizes, unknown integrator, robot without cables, a
            control period that is not a whole number of plant steps, or a rate-limited
            allocator (``max_rate``) whose ``dt`` is not the control period.
    """

    def __init__(
        self,
        controller: Controller,
        allocator: Allocator,
        trajectory: Trajectory,
        plant: CableRobot | PlantSchedule | Plant,
        disturbance: DisturbanceSchedule | None = None,
        dt: float = DEFAULT_DT,
        integrator: str = DEFAULT_INTEGRATOR,
        cable_update: str = DEFAULT_CABLE_UPDATE,
        check_dt: str = "raise",
        q0: FloatArray | None = None,
        v0: FloatArray | None = None,
        joint_torques: Sequence[JointTorque] = (),
        control_dt: float | None = None,
        sensors: Sensors | None = None,
    ) -> None:
        if not (math.isfinite(dt) and dt > 0):
            raise InvalidArgument(f"dt must be a finite time step > 0 [s], got {dt}")
        if integrator not in INTEGRATORS:
            raise InvalidArgument(
                f"integrator must be one of {INTEGRATOR_NAMES}, got {integrator!r}"
            )
        if cable_update not in CABLE_UPDATES:
            raise InvalidArgument(
                f"cable_update must be one of {CABLE_UPDATES}, got {cable_update!r}"
            )
        if check_dt not in ("raise", "warn", "off"):
            raise InvalidArgument(f"check_dt must be 'raise', 'warn' or 'off', got {check_dt!r}")
        self.control_every = 1 if control_dt is None else whole_steps(dt, control_dt, "control")
        self.control_dt = self.control_every * float(dt)
        if getattr(allocator, "max_rate", None) is not None:
            alloc_dt = getattr(allocator, "dt", None)
            if alloc_dt is None or abs(alloc_dt - self.control_dt) > 1e-12 * self.control_dt:
                steps = (
                    f"the simulation steps dt = {dt:g} s"
                    if self.control_every == 1
                    else f"the allocator runs every control_dt = {self.control_dt:g} s"
                )
                raise InvalidArgument(
                    f"the allocator limits the tension rate over dt = {alloc_dt} s but {steps}: "
                    f"build the allocator with dt={self.control_dt:g}"
                )
        if sensors is not None and not isinstance(sensors, Sensors):
            raise InvalidArgument(f"sensors must be a Sensors object, got {type(sensors).__name__}")
        self.sensors = None if sensors is None or sensors.exact else sensors
        self.joint_torques = tuple(joint_torques)
        for jt in self.joint_torques:
            if not isinstance(jt, JointTorque):
                raise InvalidArgument(
                    f"joint_torques must hold JointTorque objects, got {type(jt).__name__}"
                )
            jt.check_step(float(dt))
        self.controller = controller
        self.allocator = allocator
        self.plant = plant if isinstance(plant, Plant) else RigidPlant(plant)
        self.schedule = self.plant.schedule
        self.robot = self.plant.plants()[0]
        if self.robot.ncables == 0:
            raise InvalidArgument(f"{self.robot.source} has no cables: the loop needs a cable set")
        self.disturbance = disturbance if disturbance is not None else NoDisturbance()
        self.dt = float(dt)
        self.integrator = integrator
        self.cable_update = cable_update
        traj_dt = float(trajectory.t[1] - trajectory.t[0]) if len(trajectory.t) > 1 else dt
        if abs(traj_dt - self.dt) > 1e-12 * self.dt:
            trajectory = trajectory.resample(self.dt)
        self.trajectory = trajectory
        n = self.robot.nq
        if trajectory.q.shape[1] != n:
            raise InvalidArgument(f"trajectory has {trajectory.q.shape[1]} joints, the robot {n}")
        self.q0 = np.array(trajectory.q[0] if q0 is None else q0, dtype=np.float64)
        self.v0 = np.zeros(n) if v0 is None else np.array(v0, dtype=np.float64)
        if self.q0.shape != (n,) or self.v0.shape != (n,):
            raise InvalidArgument(f"q0 and v0 must have shape ({n},)")
        if not (np.isfinite(self.q0).all() and np.isfinite(self.v0).all()):
            raise InvalidArgument(
                f"q0 and v0 must be finite, got q0 = {self.q0.tolist()}, v0 = {self.v0.tolist()}"
            )
        self.stability: StabilityCheck | None = None
        if check_dt != "off":
            self.plant.check(self.dt, self.q0, check_dt)
            self.stability = check = check_time_step(
                controller, self.robot, trajectory, self.control_dt, self.joint_torques
            )
            if not check.stable:
                at_fault = ""  # the patient's torques, when the controller alone is stable
                if self.joint_torques:
                    own = check_time_step(controller, self.robot, trajectory, self.control_dt)
                    at_fault = ", ".join(map(repr, self.joint_torques)) if own.stable else ""
                error = UnstableTimeStep(
                    self.control_dt,
                    check.dt_max,
                    check.spectral_radius,
                    repr(controller),
                    at_fault,
                    check.continuous_abscissa,
                )
                if check_dt == "raise":
                    raise error
                warnings.warn(f"{error} (check_dt='warn')", RuntimeWarning, stacklevel=2)
            elif self.control_dt > 0.8 * check.dt_max:
                warnings.warn(
                    f"control period {self.control_dt:g} s with {controller!r} is close to the "
                    f"largest stable period {check.dt_max:.3g} s of the linearised closed loop "
                    f"(spectral radius {check.spectral_radius:.4f}; the fastest pole of "
                    f"M^-1 K_D is {check.fast_eigenvalue:.0f} 1/s)",
                    RuntimeWarning,
                    stacklevel=2,
                )

    # ------------------------------------------------------------------------------------------
    def run(
        self,
        duration: float | None = None,
        progress: Callable[[float], None] | None = None,
        partial_path: str | None = None,
    ) -> SimResult:
        """Simulate from t = 0 for ``duration`` [s] (default: the whole reference).

        Args:
            duration: Simulated time [s], at most the reference's duration.
            progress: Called with the fraction done (0..1) about a hundred times per run.
            partial_path: Where to save what was computed if the simulation diverges.

        Raises:
            SimulationDiverged: The state became non-finite (or a rate exceeded 1e6 rad/s);
                the message names the time and the step, its ``result`` field holds the
                samples computed so far (also saved to ``partial_path`` if given).
            InvalidArgument: ``duration`` is outside the reference, or the sensors' delay is
                not shorter than it.

        Warns:
            RuntimeWarning: Once, when allocations after the start-up were infeasible
                (:meth:`SimResult.infeasible_steps`); the start-up's are expected.
        """
        traj = self.trajectory
        total = len(traj.t) - 1
        steps = total if duration is None else round(duration / self.dt)
        if steps < 1 or steps > total:
            raise InvalidArgument(
                f"duration must be within the reference's (0, {total * self.dt:g}] s, "
                f"got {duration}"
            )
        every = self.control_every
        delay = 0 if self.sensors is None else self.sensors.delay_periods * every  # [samples]
        if delay >= steps:
            raise InvalidArgument(
                f"the sensors' delay of {self.sensors.delay_periods} control periods "  # type: ignore[union-attr]
                f"({delay * self.dt:g} s) is not shorter than the run ({steps * self.dt:g} s): "
                "shorten Sensors.delay_periods or run longer"
            )
        # compile (or load from the cache) every kernel of the step before the clock starts
        warm_up(self.controller, self.allocator, self.robot, self.q0, self.v0)
        self.controller.reset()
        self.allocator.reset()
        for jt in self.joint_torques:
            jt.reset()
        dt = self.dt
        m = self.robot.ncables
        n = self.robot.nv
        k_all = steps + 1
        j_all = steps // every + 1  # control samples t_j = j T_c within the run
        t_grid = np.arange(k_all, dtype=np.float64)
        t_grid *= dt  # t_k = k dt [s]
        omega_all = np.ascontiguousarray(self.disturbance.values(t_grid, m), dtype=np.float64)
        omega_on: list[bool] = np.any(omega_all != 0.0, axis=1).tolist()
        plant_idx = self.plant.index(t_grid).astype(np.int8)
        geo = self.robot.cable_geometry
        geo_model, geo_data = self.robot.model, self.robot.model.createData()
        readings = None if self.sensors is None else self.sensors.readings(j_all, n, k_all, m)
        exact = readings is None

        # Records are preallocated and written row by row, each row once: the controller gets
        # q_k, v_k as rows of the plant's state records (never modified afterwards), or rows
        # of the measurement records. The allocator writes row j of the allocation record
        # (tensions and evidence); the commanded torques (new arrays from the controller) are
        # collected in a list and stacked at the end.
        record = AllocationRecord(j_all, m)
        tau_rec: list[FloatArray] = []
        torque = self.controller.torque
        solve_into = _solve_into(self.allocator)
        structure, a_mat = geo.structure_writer(geo_model, geo_data)  # q -> A(q) in a_mat
        observe = observer(self.controller)
        run = self.plant.bind(
            RunSpec(
                dt=dt,
                steps=steps,
                q0=self.q0,
                v0=self.v0,
                tensions=record.tensions,
                omega=omega_all,
                omega_on=omega_on,
                plant_of=plant_idx.tolist(),
                integrator=self.integrator,
                cable_update=self.cable_update,
                joint_torques=self.joint_torques,
                shared_structure=a_mat if exact and every == 1 else None,
                readings=readings,
                control_every=every,
            )
        )
        q_rec, v_rec = run.q, run.v
        step, finish = run.step, run.finish
        measure = run.measure
        f_meas = np.zeros(m)  # the tensions the controller observes
        q_meas = None if exact else np.empty((j_all, n))  # what the controller saw
        v_meas = None if exact else np.empty((j_all, n))
        limit2 = DIVERGENCE_SPEED**2
        every_progress = max(1, k_all // 100)
        diverged: tuple[int, str] | None = None
        references = zip(traj.q[:k_all], traj.v[:k_all], traj.a[:k_all], strict=True)
        k = j = 0
        started = time.perf_counter()

        for k, (q_d, v_d, a_d) in enumerate(references):
            if k % every == 0:  # a control sample
                j = k // every
                k_seen = k - delay if k >= delay else 0  # the sample the sensors measured
                if exact:
                    q = q_rec[k]
                    v = v_rec[k]
                else:
                    q = q_meas[j]  # type: ignore[index]
                    v = v_meas[j]  # type: ignore[index]
                    readings.joints(j, q_rec[k_seen], v_rec[k_seen], q, v)  # type: ignore[union-attr]
                structure(q)
                if observe is not None:
                    measure(k_seen, f_meas)
                    observe(f_meas, a_mat)
                tau = torque(k * dt, q, v, q_d, v_d, a_d)
                tau_rec.append(tau)
                solve_into(a_mat, tau, record, j)
                if k == 0:
                    run.start()
            if k == steps:
                finish(k, j)
                break
            try:
                vv = step(k, j)  # writes row k + 1 of the plant's records
            except StepFailed as failed:
                diverged = (k + 1, str(failed))
                break
            # every stage derivative enters v⁺, so a finite v⁺ below the limit means a finite,
            # bounded step (q⁺ is then finite too)
            if not vv < limit2:
                v_next = v_rec[k + 1]
                diverged = (
                    k + 1,
                    "non-finite state"
                    if not np.isfinite(v_next).all()
                    else f"joint rate above {DIVERGENCE_SPEED:g} rad/s",
                )
                break
            if progress is not None and k % every_progress == 0:
                progress(k / steps)
        wall = time.perf_counter() - started
        if progress is not None and diverged is None:
            progress(1.0)

        kept = k + 1  # samples 0..k: the diverged state itself is not recorded
        result = self._result(
            kept,
            t_grid,
            q=q_rec[:kept],
            v=v_rec[:kept],
            tau_cmd=np.array(tau_rec),
            tau_app=run.applied[:kept],
            record=record,
            omega=omega_all,
            plant_idx=plant_idx,
            wall=wall,
            steps=steps,
        )
        for name, values in run.records(kept).items():
            setattr(result, name, values)
        if q_meas is not None:
            result.q_measured = _held(q_meas, every, kept)
            result.v_measured = _held(v_meas, every, kept)
        result.meta.update(run.meta)
        if self.joint_torques:
            result.meta["joint_torques"] = [jt.params() for jt in self.joint_torques]
        if diverged is not None:
            step_at, why = diverged
            saved = None
            if partial_path is not None:
                saved = str(result.save(partial_path))
            where = f"; the {step_at} samples computed are saved in {saved}" if saved else ""
            raise SimulationDiverged(
                f"simulation diverged at step {step_at} (t = {step_at * dt:.6g} s): {why}{where}",
                step=step_at,
                time=step_at * dt,
                partial_path=saved,
                result=result,
            )
        note = result.infeasible_steps().note()
        if note is not None:  # once per run, whatever the number of steps
            warnings.warn(note, RuntimeWarning, stacklevel=2)
        return result

    def _result(
        self,
        kept: int,
        t_grid: FloatArray,
        q: FloatArray,
        v: FloatArray,
        tau_cmd: FloatArray,
        tau_app: FloatArray,
        record: AllocationRecord,
        omega: FloatArray,
        plant_idx: NDArray[np.int8],
        wall: float,
        steps: int,
    ) -> SimResult:
        traj = self.trajectory
        robot = self.robot
        hand = hand_positions(robot, q[:kept])
        meta: dict[str, Any] = {
            "controller": self.controller.params(),
            "allocator": getattr(self.allocator, "name", type(self.allocator).__name__),
            "allocator_params": _allocator_params(self.allocator),
            "dt": self.dt,
            "integrator": self.integrator,
            "cable_update": self.cable_update,
            "plant": self.plant.describe(),
            "disturbance": self.disturbance.describe(),
            **robot.recorded_files(),  # absolute paths and content hashes (animate checks)
            "joints": robot.joint_names,  # with "robot" and "cables": enough to reload it
            "hand_frame": robot.hand_frame,
            "world": robot.world.record(),  # gravity and base pose: with the above, a reload
            "wall_time": wall,
            "steps": steps,
            "us_per_step": 1e6 * wall / max(kept, 1),
        }
        if self.stability is not None:
            meta["dt_max"] = self.stability.dt_max
            meta["spectral_radius"] = self.stability.spectral_radius
        every = self.control_every
        if every > 1:
            meta["control_dt"] = self.control_dt
            meta["control_every"] = every
        if self.sensors is not None:
            meta["sensors"] = self.sensors.describe()
        # the controller's and the allocator's outputs, held over each control period
        return SimResult(
            t=t_grid[:kept].copy(),
            q=q[:kept],
            v=v[:kept],
            q_des=np.array(traj.q[:kept]),
            v_des=np.array(traj.v[:kept]),
            a_des=np.array(traj.a[:kept]),
            hand=hand,
            hand_des=np.array(traj.hand_des[:kept]),
            tau_cmd=_held(tau_cmd, every, kept),
            tau_applied=tau_app[:kept],
            tensions=_held(record.tensions, every, kept),
            disturbance=omega[:kept],
            status=_held(record.status, every, kept),
            residual=_held(record.residual, every, kept),
            bound_violation=_held(record.bound_violation, every, kept),
            interval_width=_held(record.interval_width, every, kept),
            slack=_held(record.slack, every, kept),
            plant_index=plant_idx[:kept],
            lower_limits=robot.lower_limits,
            upper_limits=robot.upper_limits,
            meta=meta,
        )


def _held(rows: Any, every: int, kept: int) -> Any:
    """Control-sample rows as plant-sample rows: each held for ``every`` samples (ZOH)."""
    if every == 1:
        return rows[:kept]
    return np.repeat(rows, every, axis=0)[:kept]


def hand_positions(robot: CableRobot, q: FloatArray) -> FloatArray:
    """Hand positions for a sequence of configurations (k, 3) [m]."""
    model, data = robot.model, robot.model.createData()
    fid = model.getFrameId(robot.hand_frame)
    out = np.empty((q.shape[0], 3))
    for i in range(q.shape[0]):
        pin.forwardKinematics(model, data, q[i])
        out[i] = pin.updateFramePlacement(model, data, fid).translation
    return out


def _allocator_params(allocator: Any) -> dict[str, object]:
    """The allocator's ``params()``, or its name alone for one that only has ``solve``."""
    params = getattr(allocator, "params", None)
    if callable(params):
        return dict(params())
    return {"name": getattr(allocator, "name", type(allocator).__name__)}
