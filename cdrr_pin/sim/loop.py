"""The fixed-step simulation loop (DESIGN §3).

At each sample t_k = k·dt:

1. the controller gives τ_cmd from the measured state and the reference (q_d, q̇_d, q̈_d)(t_k);
2. the allocator gives tensions F within bounds with A(q_k) F ≈ τ_cmd;
3. the plant receives τ = A(q_k)(F + Ω(t_k)) (Eq. 6), held over [t_k, t_k+1) as a motor drive
   holds its command; with ``cable_update="stage"`` the tensions are held but the cable
   geometry A(q) is re-evaluated at every integrator stage instead;
4. the plant's own forward dynamics (ABA, Eq. 31 with M⁻¹) advance the state by RK4 (default)
   or symplectic (semi-implicit) Euler in momentum form. The plant is the schedule's robot at
   t_k, which may differ from the controller's model (the paper's 1.1× mass uncertainty).

The controller and the allocator are the only places a user's choice enters; the loop itself
only composes them.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from cdrr_pin.allocation.record import AllocationRecord
from cdrr_pin.errors import InvalidArgument, SimulationDiverged, UnstableTimeStep
from cdrr_pin.sim._kernels import applied_into as _applied_into
from cdrr_pin.sim._kernels import finish_into as _finish_into
from cdrr_pin.sim._kernels import stage_into as _stage_into
from cdrr_pin.sim.result import SimResult
from cdrr_pin.sim.schedules import (
    ConstantPlant,
    DisturbanceSchedule,
    NoDisturbance,
    PlantSchedule,
)

if TYPE_CHECKING:
    from cdrr_pin.allocation import Allocator
    from cdrr_pin.control import Controller
    from cdrr_pin.model.robot import CableRobot

FloatArray = NDArray[np.float64]

DEFAULT_DT = 1e-4  # [s] stable and accurate for the paper's gains (see README, "Time step")
INTEGRATORS = ("rk4", "euler")
CABLE_UPDATES = ("hold", "stage")
DIVERGENCE_SPEED = 1e6  # [rad/s] a joint rate above this is treated as divergence


class Trajectory(Protocol):
    """What the loop needs of a planned reference (``cdrr_pin.planning.JointTrajectory``)."""

    t: FloatArray
    q: FloatArray
    v: FloatArray
    a: FloatArray
    hand_des: FloatArray

    def resample(self, dt: float) -> Trajectory: ...


@dataclass(frozen=True)
class StabilityCheck:
    """Linearised sample-and-hold stability of the closed loop at one time step.

    The controller's torque is linearised by finite differences (stiffness K = −∂τ/∂q,
    damping D = −∂τ/∂q̇) at the start (and end) of the reference, the plant is the double
    integrator M q̈ = τ held over the step (exact zero-order-hold discretisation), and the
    spectral radius of the sampled closed loop decides: ρ < 1 is stable.

    Attributes:
        dt: The step checked [s].
        spectral_radius: ρ of the sampled closed loop (worst of the probed times).
        dt_max: Largest stable step found by bisection [s].
        fast_eigenvalue: Largest eigenvalue of M⁻¹D [1/s].
    """

    dt: float
    spectral_radius: float
    dt_max: float
    fast_eigenvalue: float


def _linearise(
    controller: Controller,
    robot: CableRobot,
    t: float,
    q: FloatArray,
    v: FloatArray,
    q_d: FloatArray,
    v_d: FloatArray,
    a_d: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    n = q.size
    h = 1e-7
    stiff = np.zeros((n, n))
    damp = np.zeros((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        stiff[:, j] = -(
            controller.torque(t, q + e, v, q_d, v_d, a_d)
            - controller.torque(t, q - e, v, q_d, v_d, a_d)
        ) / (2 * h)
        damp[:, j] = -(
            controller.torque(t, q, v + e, q_d, v_d, a_d)
            - controller.torque(t, q, v - e, q_d, v_d, a_d)
        ) / (2 * h)
    return robot.mass_matrix(q), stiff, damp


def _spectral_radius(m_inv: FloatArray, stiff: FloatArray, damp: FloatArray, dt: float) -> float:
    n = m_inv.shape[0]
    eye = np.eye(n)
    phi = np.block([[eye, dt * eye], [np.zeros((n, n)), eye]])
    gamma = np.vstack([0.5 * dt**2 * m_inv, dt * m_inv])
    closed = phi - gamma @ np.hstack([stiff, damp])
    return float(np.abs(np.linalg.eigvals(closed)).max())


def check_time_step(
    controller: Controller, robot: CableRobot, trajectory: Trajectory, dt: float
) -> StabilityCheck:
    """Linearised stability of the sampled closed loop (see :class:`StabilityCheck`).

    Probes the controller at the first and the last sample of the reference (its gains may
    change over time, e.g. a shrinking boundary layer) and at the sample where the reference
    is fastest (‖q̇_d‖ + ‖q̈_d‖: gains that depend on the state, e.g. the compensation's
    bound δᵀθ), in time order, then resets it.
    """
    worst = 0.0
    dt_max = math.inf
    fast = 0.0
    speed = np.linalg.norm(trajectory.v, axis=1) + np.linalg.norm(trajectory.a, axis=1)
    probes = sorted({0, int(np.argmax(speed)), len(trajectory.t) - 1})
    try:
        for k in probes:
            t = float(trajectory.t[k])
            q_d, v_d, a_d = trajectory.q[k], trajectory.v[k], trajectory.a[k]
            mass, stiff, damp = _linearise(
                controller, robot, t, q_d.copy(), v_d.copy(), q_d, v_d, a_d
            )
            m_inv: FloatArray = np.asarray(np.linalg.inv(mass), dtype=np.float64)
            fast = max(fast, float(np.abs(np.linalg.eigvals(m_inv @ damp)).max()))
            worst = max(worst, _spectral_radius(m_inv, stiff, damp, dt))
            lo, hi = 0.0, 1.0
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if _spectral_radius(m_inv, stiff, damp, mid) < 1.0:
                    lo = mid
                else:
                    hi = mid
            dt_max = min(dt_max, lo)
    finally:
        controller.reset()
    return StabilityCheck(dt, worst, dt_max, fast)


class Simulation:
    """A closed loop: controller → allocator → cables → plant, at a fixed step.

    Args:
        controller: Gives τ_cmd (it holds its own, nominal, model).
        allocator: Gives the tensions; it is reset before each run.
        trajectory: The reference, sampled at ``dt`` (resampled if it is not).
        plant: The plant robot, or a :class:`PlantSchedule` (model uncertainty).
        disturbance: Ω(t) added to the tensions (default none).
        dt: Time step [s] (default 0.1 ms, see :data:`DEFAULT_DT`).
        integrator: ``"rk4"`` (default) or ``"euler"`` (symplectic Euler, see
            :func:`symplectic_euler_step`).
        cable_update: ``"hold"`` (A(q_k) held over the step, default) or ``"stage"`` (A
            re-evaluated at each integrator stage with the tensions held).
        check_dt: ``"raise"`` (default) refuses a step that the linearised closed loop makes
            unstable and warns when it is within 20 % of the limit; ``"warn"`` only warns;
            ``"off"`` skips the check.
        q0: Initial joint angles [rad] (default: the reference's first sample).
        v0: Initial joint rates [rad/s] (default zero).

    Raises:
        UnstableTimeStep: ``dt`` is too large for the controller's gains (see
            :func:`check_time_step`); the message gives the largest stable step.
        InvalidArgument: Mismatched sizes, unknown integrator, robot without cables.
    """

    def __init__(
        self,
        controller: Controller,
        allocator: Allocator,
        trajectory: Trajectory,
        plant: CableRobot | PlantSchedule,
        disturbance: DisturbanceSchedule | None = None,
        dt: float = DEFAULT_DT,
        integrator: str = "rk4",
        cable_update: str = "hold",
        check_dt: str = "raise",
        q0: FloatArray | None = None,
        v0: FloatArray | None = None,
    ) -> None:
        if not (math.isfinite(dt) and dt > 0):
            raise InvalidArgument(f"dt must be a finite time step > 0 [s], got {dt}")
        if integrator not in INTEGRATORS:
            raise InvalidArgument(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
        if cable_update not in CABLE_UPDATES:
            raise InvalidArgument(
                f"cable_update must be one of {CABLE_UPDATES}, got {cable_update!r}"
            )
        if check_dt not in ("raise", "warn", "off"):
            raise InvalidArgument(f"check_dt must be 'raise', 'warn' or 'off', got {check_dt!r}")
        self.controller = controller
        self.allocator = allocator
        self.schedule = plant if isinstance(plant, PlantSchedule) else ConstantPlant(plant)
        self.robot = self.schedule.plants()[0]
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
        self.stability: StabilityCheck | None = None
        if check_dt != "off":
            self.stability = check_time_step(controller, self.robot, trajectory, self.dt)
            rho, dt_max = self.stability.spectral_radius, self.stability.dt_max
            message = (
                f"time step dt = {self.dt:g} s with {controller!r}: the sampled closed loop "
                f"has spectral radius {rho:.4f} (largest stable step {dt_max:.3g} s; the "
                f"fastest pole of M^-1 K_D is {self.stability.fast_eigenvalue:.0f} 1/s)"
            )
            if rho >= 1.0:
                if check_dt == "raise":
                    raise UnstableTimeStep(message + f": unstable, use dt < {dt_max:.3g} s")
                warnings.warn(message + ": UNSTABLE", RuntimeWarning, stacklevel=2)
            elif self.dt > 0.8 * dt_max:
                warnings.warn(message + ": close to the limit", RuntimeWarning, stacklevel=2)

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
            SimulationDiverged: The state became non-finite (or a joint rate exceeded
                1e6 rad/s); the message names the time and the step, ``exc.result`` holds the
                samples computed so far (also saved to ``partial_path`` if given).
        """
        traj = self.trajectory
        total = len(traj.t) - 1
        steps = total if duration is None else round(duration / self.dt)
        if steps < 1 or steps > total:
            raise InvalidArgument(
                f"duration must be within the reference's (0, {total * self.dt:g}] s, "
                f"got {duration}"
            )
        # compile (or load from the cache) every kernel of the step before the clock starts
        warm_up(self.controller, self.allocator, self.robot, self.q0, self.v0)
        self.controller.reset()
        self.allocator.reset()
        dt = self.dt
        m = self.robot.ncables
        n = self.robot.nv
        k_all = steps + 1
        t_grid = np.arange(k_all, dtype=np.float64)
        t_grid *= dt  # t_k = k dt [s]
        omega_all = np.ascontiguousarray(self.disturbance.values(t_grid, m), dtype=np.float64)
        omega_on: list[bool] = np.any(omega_all != 0.0, axis=1).tolist()
        plant_idx = self.schedule.index(t_grid).astype(np.int8)
        # the plant's own Pinocchio data, so that nothing else the robot does can touch it
        models = [(p.model, p.model.createData()) for p in self.schedule.plants()]
        plant_of: list[int] = plant_idx.tolist()
        geo = self.robot.cable_geometry
        geo_model, geo_data = self.robot.model, self.robot.model.createData()

        # Records are preallocated and written row by row, each row once: the controller gets
        # q_k, v_k as rows of the state records (never modified afterwards). The allocator
        # writes row k of the allocation record (tensions and evidence); the commanded torques
        # (new arrays from the controller) are collected in a list and stacked at the end.
        q_rec = np.empty((k_all, n))
        v_rec = np.empty((k_all, n))
        q_rec[0], v_rec[0] = self.q0, self.v0
        app_rec = np.empty((k_all, n))
        record = AllocationRecord(k_all, m)
        tensions = record.tensions  # a view of the record's tension columns
        tau_rec: list[FloatArray] = []
        a_mat = np.empty((n, m))  # A(q_k), overwritten every step

        torque = self.controller.torque
        solve_into = _solve_into(self.allocator)
        structure_into = geo.structure_into
        aba = pin.aba
        rk4 = self.integrator == "rk4"
        stage = self.cable_update == "stage"
        # RK4: every stage state (q_s, v_s) and the next state are linear combinations of the
        # rows of b = [q; v; k1; k2; k3; k4] (sim/_kernels.py). The rows of the stages not yet
        # computed hold the previous step's (finite) values, which the zero coefficients drop
        # exactly; b starts as [q0; v0; 0; 0; 0; 0].
        h, h2, h6 = dt, 0.5 * dt, dt / 6.0
        c_stage2 = np.array([[1.0, h2, 0.0, 0.0, 0.0, 0.0], [0.0, 1.0, h2, 0.0, 0.0, 0.0]])
        c_stage3 = np.array([[1.0, h2, h2 * h2, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, h2, 0.0, 0.0]])
        c_stage4 = np.array([[1.0, h, 0.0, h * h2, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0, h, 0.0]])
        c_next = np.array(
            [[1.0, h, h * h6, h * h6, h * h6, 0.0], [0.0, 1.0, h6, 2.0 * h6, 2.0 * h6, h6]]
        )
        b = np.zeros((6, n))
        b[0], b[1] = self.q0, self.v0
        qs = np.empty(n)  # stage state, overwritten at every stage
        vs = np.empty(n)
        a_stage = np.empty((n, m))  # A(q_s) with cable_update="stage"
        limit2 = DIVERGENCE_SPEED**2
        every = max(1, k_all // 100)
        diverged: tuple[int, str] | None = None
        references = zip(traj.q[:k_all], traj.v[:k_all], traj.a[:k_all], strict=True)
        k = 0
        started = time.perf_counter()

        for k, (q_d, v_d, a_d) in enumerate(references):
            q = q_rec[k]
            v = v_rec[k]
            structure_into(geo_model, geo_data, q, a_mat)
            tau = torque(k * dt, q, v, q_d, v_d, a_d)
            tau_rec.append(tau)
            solve_into(a_mat, tau, record, k)
            _applied_into(a_mat, tensions, k, omega_all, omega_on[k], app_rec)
            if k == steps:
                break
            applied = app_rec[k]
            model, data = models[plant_of[k]]
            if rk4 and not stage:
                # Classical RK4 on (q, v) with the torque held:
                # q2 = q + h/2 v,           v2 = v + h/2 k1,
                # q3 = q + h/2 v2,          v3 = v + h/2 k2,
                # q4 = q + h v3,            v4 = v + h k3,
                # q⁺ = q + h v + h²/6 (k1 + k2 + k3), v⁺ = v + h/6 (k1 + 2 k2 + 2 k3 + k4).
                _stage_into(c_stage2, b, 2, aba(model, data, q, v, applied), qs, vs)
                _stage_into(c_stage3, b, 3, aba(model, data, qs, vs, applied), qs, vs)
                _stage_into(c_stage4, b, 4, aba(model, data, qs, vs, applied), qs, vs)
                vv = _finish_into(c_next, b, aba(model, data, qs, vs, applied), q_rec, v_rec, k + 1)
            elif rk4:
                # the same RK4 with the tensions held and A(q_s) at every stage
                f_applied = tensions[k] + omega_all[k] if omega_on[k] else tensions[k]
                _stage_into(c_stage2, b, 2, aba(model, data, q, v, applied), qs, vs)
                tau_s = structure_into(geo_model, geo_data, qs, a_stage).dot(f_applied)
                _stage_into(c_stage3, b, 3, aba(model, data, qs, vs, tau_s), qs, vs)
                tau_s = structure_into(geo_model, geo_data, qs, a_stage).dot(f_applied)
                _stage_into(c_stage4, b, 4, aba(model, data, qs, vs, tau_s), qs, vs)
                tau_s = structure_into(geo_model, geo_data, qs, a_stage).dot(f_applied)
                vv = _finish_into(c_next, b, aba(model, data, qs, vs, tau_s), q_rec, v_rec, k + 1)
            else:  # symplectic Euler (see symplectic_euler_step)
                euler = symplectic_euler_step(model, data, q, v, applied, dt)
                if euler is None:
                    diverged = (k + 1, "the implicit Euler step did not converge (reduce dt)")
                    break
                q_rec[k + 1], v_rec[k + 1] = euler
                vv = float(euler[1].dot(euler[1]))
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
            if progress is not None and k % every == 0:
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
            tau_cmd=np.array(tau_rec[:kept]),
            tau_app=app_rec[:kept],
            record=record,
            omega=omega_all,
            plant_idx=plant_idx,
            wall=wall,
            steps=steps,
        )
        if diverged is not None:
            step, why = diverged
            saved = None
            if partial_path is not None:
                saved = str(result.save(partial_path))
            where = f"; the {step} samples computed are saved in {saved}" if saved else ""
            exc = SimulationDiverged(
                f"simulation diverged at step {step} (t = {step * dt:.6g} s): {why}{where}",
                step=step,
                time=step * dt,
                partial_path=saved,
            )
            exc.result = result  # type: ignore[attr-defined]
            raise exc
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
            "dt": self.dt,
            "integrator": self.integrator,
            "cable_update": self.cable_update,
            "plant": self.schedule.describe(),
            "disturbance": self.disturbance.describe(),
            "robot": robot.source,
            "cables": None if robot.cables is None else robot.cables.source,
            "wall_time": wall,
            "steps": steps,
            "us_per_step": 1e6 * wall / max(kept, 1),
        }
        if self.stability is not None:
            meta["dt_max"] = self.stability.dt_max
            meta["spectral_radius"] = self.stability.spectral_radius
        return SimResult(
            t=t_grid[:kept].copy(),
            q=q[:kept],
            v=v[:kept],
            q_des=np.array(traj.q[:kept]),
            v_des=np.array(traj.v[:kept]),
            a_des=np.array(traj.a[:kept]),
            hand=hand,
            hand_des=np.array(traj.hand_des[:kept]),
            tau_cmd=tau_cmd[:kept],
            tau_applied=tau_app[:kept],
            tensions=record.tensions[:kept],
            disturbance=omega[:kept],
            status=record.status[:kept],
            residual=record.residual[:kept],
            bound_violation=record.bound_violation[:kept],
            interval_width=record.interval_width[:kept],
            slack=record.slack[:kept],
            plant_index=plant_idx[:kept],
            lower_limits=robot.lower_limits,
            upper_limits=robot.upper_limits,
            meta=meta,
        )


EULER_TOL = 1e-14
"""Relative change of the iterate u (see :func:`symplectic_euler_step`) that ends the
iteration."""
EULER_MAX_ITER = 50


def symplectic_euler_step(
    model: pin.Model, data: pin.Data, q: FloatArray, v: FloatArray, tau: FloatArray, h: float
) -> tuple[FloatArray, FloatArray] | None:
    r"""One symplectic Euler step (momentum implicit, position explicit): (q⁺, v⁺).

    For H(q, p) = ½ pᵀM(q)⁻¹p + V(q) with p = M(q) q̇ and the torque τ held, symplectic
    Euler is p⁺ = p + h (τ − ∂H/∂q(q, p⁺)), q⁺ = q + h M(q)⁻¹p⁺. With u = M(q)⁻¹p⁺ and
    −∂H/∂q = ∂L/∂q = C(q, u)ᵀu − G(q) (Pinocchio's C satisfies Ṁ = C + Cᵀ):

    .. math::
        M(q)\,u = M(q)\,v + h\,(\tau + C(q, u)^T u - G(q)), \qquad
        q^+ = q + h\,u, \qquad v^+ = M(q^+)^{-1} M(q)\,u

    u is found by fixed-point iteration from the explicit step v + h q̈(q, v) (a contraction
    for h‖M⁻¹‖‖∂(Cᵀu)/∂u‖ < 1: a few iterations at these steps). The arm's M depends on q,
    so H is not separable and the explicit velocity form v⁺ = v + h q̈(q, v), q⁺ = q + h v⁺
    is not symplectic (its energy error grows linearly in time); this form is, so the energy
    error of a passive swing stays bounded.

    Returns:
        (q⁺ [rad], v⁺ [rad/s]), or None when the iteration does not settle to ``EULER_TOL``
        in ``EULER_MAX_ITER`` iterations (the step is too large for the motion).
    """
    mass = _symmetric(pin.crba(model, data, q))
    m_inv = np.linalg.inv(mass)
    rhs = mass.dot(v) + h * (tau - pin.computeGeneralizedGravity(model, data, q))
    u = v + h * pin.aba(model, data, q, v, tau)
    for _ in range(EULER_MAX_ITER):
        u_next = m_inv.dot(rhs + h * pin.computeCoriolisMatrix(model, data, q, u).T.dot(u))
        step = u_next - u
        u = u_next
        if not math.isfinite(u.dot(u)):
            return None
        if math.sqrt(step.dot(step)) <= EULER_TOL * (1.0 + math.sqrt(u.dot(u))):
            q_next = q + h * u
            mass_next = _symmetric(pin.crba(model, data, q_next))
            return q_next, np.linalg.solve(mass_next, mass.dot(u))
    return None


def _symmetric(upper: FloatArray) -> FloatArray:
    """The symmetric matrix whose upper triangle is that of ``upper`` (CRBA fills it)."""
    return np.triu(upper) + np.triu(upper, 1).T


def warm_up(
    controller: Controller,
    allocator: Allocator,
    robot: CableRobot,
    q0: FloatArray,
    v0: FloatArray | None = None,
) -> None:
    """Run every compiled kernel of a simulation step once, on throw-away arrays.

    numba compiles a kernel on its first call in a process (about 5 s for all of them with a
    cold cache, tens of ms to load them from the cache): this takes that cost out of a timed
    run, and, called in a parent process before a pool is started, lets the workers load
    the kernels from the cache instead of compiling them each. The controller and the
    allocator are reset afterwards.
    """
    n, m = robot.nv, robot.ncables
    v0 = np.zeros(n) if v0 is None else v0
    a_mat = np.empty((n, m))
    robot.cable_geometry.structure_into(robot.model, robot.model.createData(), q0, a_mat)
    zeros = np.zeros(n)
    # the reference as a planner gives it (read-only rows): numba compiles per array type
    ref = np.array([q0, zeros, zeros])
    ref.setflags(write=False)
    try:
        tau = controller.torque(0.0, q0, v0, ref[0], ref[1], ref[2])
        record = AllocationRecord(1, m)
        _solve_into(allocator)(a_mat, np.asarray(tau, dtype=np.float64), record, 0)
    finally:
        controller.reset()
        allocator.reset()
    states = np.zeros((1, n))
    _applied_into(a_mat, record.tensions, 0, np.zeros((1, m)), True, states)
    b = np.zeros((6, n))
    coef = np.zeros((2, 6))
    _stage_into(coef, b, 2, zeros, np.empty(n), np.empty(n))
    _finish_into(coef, b, zeros, states, np.zeros((1, n)), 0)


def _solve_into(
    allocator: Any,
) -> Callable[[FloatArray, FloatArray, AllocationRecord, int], None]:
    """The allocator's ``solve_into``, or an adapter for one that only has ``solve``."""
    method = getattr(allocator, "solve_into", None)
    if method is not None:
        return method  # type: ignore[no-any-return,unused-ignore]

    def solve_into(A: FloatArray, tau: FloatArray, record: AllocationRecord, k: int) -> None:
        record.write(k, allocator.solve(A, tau))

    return solve_into


def hand_positions(robot: CableRobot, q: FloatArray) -> FloatArray:
    """Hand positions for a sequence of configurations (k, 3) [m]."""
    model, data = robot.model, robot.model.createData()
    fid = model.getFrameId(robot.hand_frame)
    out = np.empty((q.shape[0], 3))
    for i in range(q.shape[0]):
        pin.forwardKinematics(model, data, q[i])
        out[i] = pin.updateFramePlacement(model, data, fid).translation
    return out
