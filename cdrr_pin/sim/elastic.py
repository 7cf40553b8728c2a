r"""`ElasticPlant`: elastic cables wound on winches, driven by a tension loop.

Each cable i is a tension-only spring-damper on its path length l_i(q) (the polyline of
:mod:`cdrr_pin.cables.geometry`):

.. math::
    F_i = \max\bigl(0,\; k_i (l_i - l_{0,i}) + c_i (\dot l_i - \dot l_{0,i})\bigr),
    \qquad k_i = EA_i / l_{0,i},

zero whenever the cable is slack (l_i ≤ l₀,i, damping included: a slack cable pulls nothing).
Its rest length is wound on a drum of radius r_i: l₀,i = l₀,i(0) − r_i (θ_i − θ_i(0)), θ_i
the winch angle (positive reels in), and the winch obeys

.. math::
    J_i \ddot\theta_i = \tau_{m,i} - r_i F_i - b_i \dot\theta_i
        - \tau_{c,i} \tanh(\dot\theta_i / \omega_{\varepsilon,i}),

with the motor torque τ_m from the tension loop (:class:`TensionLoop`): a PI on the cable
tension, with feed-forward r F_ref, F_ref the allocator's tension (held), an optional damping
on the winch rate, saturation at ± ``torque_max`` and conditional integration (anti-windup),
sampled every ``period`` and held in between. The arm receives τ = A(q)(F + Ω) (Eq. 6 with
the cables' actual tensions) and is integrated with Pinocchio's ABA; the state (q, θ) and
its rates advance together by classical RK4 (the stage kernels of :mod:`cdrr_pin.sim.rigid`'s
integrator, on n + m columns). With ``winches="locked"`` the rest lengths stay at their start
values (no motor, no tension loop): free responses and checks.

``cable_update`` (the loop's option) chooses the geometry within a step: ``"hold"`` keeps
A(q_k) over the step and moves the stretch to first order, l(q) ≈ l(q_k) − A(q_k)ᵀ (q − q_k)
(one geometry call per step); ``"stage"`` re-evaluates A(q) and l(q) at every RK4 stage
(four calls, the integrator's full order).

At the first allocation (:meth:`PlantRun.start`) the rest lengths are set so that the start
pose is a static equilibrium with the allocator's tensions F(0): EA (l − l₀)/l₀ = F gives
l₀ = l EA / (EA + F) (:func:`cdrr_pin.cables.spring.rest_lengths`), the winches at θ = 0 with
τ_m = r F(0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from cdrr_pin._jit import compiled_for
from cdrr_pin._types import FloatArray
from cdrr_pin.cables.spring import rest_lengths
from cdrr_pin.errors import CableSetError, InvalidArgument
from cdrr_pin.sim import _kernels as kern
from cdrr_pin.sim.elastic_modes import check_elastic
from cdrr_pin.sim.integrators import rk4_coefficients
from cdrr_pin.sim.plant import Plant, PlantRun, RunSpec, spring_records, state_records
from cdrr_pin.sim.rates import whole_steps

if TYPE_CHECKING:
    from cdrr_pin.model.robot import CableRobot
    from cdrr_pin.sim.schedules import PlantSchedule

WINCH_MODES = ("driven", "locked")
"""``winches``: driven by the tension loop, or locked (rest lengths held)."""


def _gain(name: str, value: float, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InvalidArgument(f"TensionLoop.{name} must be a finite number [{unit}], got {value!r}")
    if value < 0:
        raise InvalidArgument(f"TensionLoop.{name} must be >= 0 [{unit}], got {value!r}")
    return float(value)


@dataclass(frozen=True)
class TensionLoop:
    """The winches' tension loop: τ_m = sat(r F_ref + K_P e + K_I ∫e dt − K_D θ̇), e = F_ref − F.

    Attributes:
        kp: K_P [N·m/N].
        ki: K_I [N·m/(N·s)].
        kd: K_D, damping on the winch rate [N·m·s/rad] (a motor drive's velocity feedback;
            0: a pure PI).
        period: The loop's sampling period [s], a whole number of plant steps (None: every
            plant step).

    Raises:
        InvalidArgument: A gain is negative or not finite, or the period is not > 0.
    """

    kp: float = 0.02
    ki: float = 1.0
    kd: float = 0.0
    period: float | None = None

    def __post_init__(self) -> None:
        _gain("kp", self.kp, "N m/N")
        _gain("ki", self.ki, "N m/(N s)")
        _gain("kd", self.kd, "N m s/rad")
        if self.period is not None and not (_gain("period", self.period, "s") > 0):
            raise InvalidArgument(f"TensionLoop.period must be > 0 [s], got {self.period!r}")

    def every(self, dt: float) -> int:
        """Plant steps per loop sample (InvalidArgument when not a whole number)."""
        return 1 if self.period is None else whole_steps(dt, self.period, "tension loop")


def elastic_parameters(robot: CableRobot, driven: bool, loop: TensionLoop) -> FloatArray:
    """The plant's parameter table (``P_ROWS``, m), rows as :mod:`cdrr_pin.sim._kernels`
    names them; the rest lengths (row ``P_REST``) are set at the start of a run.

    Raises:
        CableSetError: A cable has no ``EA`` (elastic cables need one), or, with driven
            winches, no winch (the message names the cable and what to add).
    """
    cables = robot.cables
    if cables is None:
        raise InvalidArgument(f"{robot.source} has no cables: an elastic plant needs a cable set")
    p = np.zeros((kern.P_ROWS, len(cables)))
    for i, c in enumerate(cables):
        if c.ea is None:
            raise _missing(cables.source, c.name, i, "EA", "elastic cables need the axial "
                           "stiffness EA [N] of every cable (give EA in [defaults] or in this "
                           '[[cable]]), or run with [actuation] cables = "rigid"')  # fmt: skip
        p[kern.P_EA, i] = c.ea
        p[kern.P_DAMPING, i] = c.damping
        p[kern.P_REST, i] = math.nan  # set by the run's start
        if not driven:
            continue
        w = c.winch
        if w is None:
            raise _missing(cables.source, c.name, i, "winch", "driven winches need radius, "
                           "inertia and torque_max (give [defaults.winch] or [cable.winch]), or "
                           'run with [actuation] winches = "locked"')  # fmt: skip
        p[kern.P_RADIUS, i] = w.radius
        p[kern.P_INERTIA, i] = w.inertia
        p[kern.P_VISCOUS, i] = w.viscous
        p[kern.P_COULOMB, i] = w.coulomb
        p[kern.P_COULOMB_RATE, i] = w.coulomb_rate
        p[kern.P_TORQUE_MAX, i] = w.torque_max
        p[kern.P_KP, i] = loop.kp
        p[kern.P_KI, i] = loop.ki
        p[kern.P_KD, i] = loop.kd
    if not driven:
        p[kern.P_COULOMB_RATE] = 1.0  # never read (no winch), kept finite
    return p


def _missing(source: str, cable: str, index: int, key: str, why: str) -> CableSetError:
    return CableSetError(source, f"no {key}: {why}", cable, key, index=index)


class ElasticPlant(Plant):
    """Elastic cables, winches and a tension loop (see the module docstring).

    Args:
        plant: The robot or a schedule of robots (model uncertainty); its cable set gives
            EA, damping and the winches (``[defaults.winch]`` / ``[cable.winch]``).
        winches: ``"driven"`` (the tension loop drives each winch) or ``"locked"`` (the rest
            lengths stay at their start values).
        loop: The tension loop's gains and period (driven winches).

    Raises:
        CableSetError: A cable lacks EA, or a winch when the winches are driven.
        InvalidArgument: An unknown ``winches``, or a robot whose configuration is not a
            vector space (nq ≠ nv).
    """

    def __init__(
        self,
        plant: CableRobot | PlantSchedule,
        winches: str = "driven",
        loop: TensionLoop | None = None,
    ) -> None:
        super().__init__(plant)
        if winches not in WINCH_MODES:
            raise InvalidArgument(f"winches must be one of {WINCH_MODES}, got {winches!r}")
        robot = self.plants()[0]
        if robot.nq != robot.nv:
            raise InvalidArgument(
                f"{robot.source}: the elastic plant integrates q as a vector (nq = nv); this "
                f"model has nq = {robot.nq}, nv = {robot.nv}"
            )
        self.winches = winches
        self.loop = TensionLoop() if loop is None else loop
        if not isinstance(self.loop, TensionLoop):
            raise InvalidArgument(f"loop must be a TensionLoop, got {type(loop).__name__}")
        self.driven = winches == "driven"
        self.params = elastic_parameters(robot, self.driven, self.loop)

    def describe(self) -> str:
        """One line for records."""
        tail = (
            f"winches driven (tension loop kp={self.loop.kp:g}, ki={self.loop.ki:g}, "
            f"kd={self.loop.kd:g}, period={self.loop.period})"
            if self.driven
            else "winches locked"
        )
        return f"{self.schedule.describe()}; elastic cables, {tail}"

    def check(self, dt: float, q0: FloatArray, mode: str) -> None:
        """Refuse (``"raise"``) or warn about a plant step that cannot resolve the plant's
        fastest cable or winch mode, and a tension loop its period makes unstable
        (:func:`cdrr_pin.sim.elastic_modes.check_elastic`)."""
        period = self.loop.every(dt) * dt if self.driven else None
        check_elastic(self.plants()[0], self.params, dt, q0, mode, period)

    def bind(self, run: RunSpec) -> PlantRun:
        robot = self.plants()[0]
        n, m = robot.nv, robot.ncables
        k_all = run.steps + 1
        dt = run.dt
        driven = self.driven
        p = self.params.copy()
        every = self.loop.every(dt) if driven else 1
        period = every * dt
        q_rec, v_rec, app_rec = state_records(run, n)
        th_rec, thd_rec = np.zeros((k_all, m)), np.zeros((k_all, m))
        f_rec, len_rec, l0_rec = np.empty((k_all, m)), np.empty((k_all, m)), np.empty((k_all, m))
        tm_rec = np.zeros((k_all, m))
        tensions, omega, omega_on = run.tensions, run.omega, run.omega_on
        readings = run.readings
        noise = (
            readings.tension_noise_rows(k_all, m)
            if readings is not None and readings.noisy_tensions
            else np.zeros((k_all, m))
        )
        kin, a_mat, lengths = robot.cable_geometry.kinematics_writer(
            robot.model, robot.model.createData()
        )
        models = [(pl.model, pl.model.createData()) for pl in self.plants()]
        plant_of = run.plant_of
        b = np.zeros((6, n + m))  # [x; ẋ; k1..k4], x = (q, θ)
        b[0, :n], b[1, :n] = run.q0, run.v0
        x0, xd0, q0v, v0v, wrate = b[0], b[1], b[0, :n], b[1, :n], b[1, n:]
        qs, vs = np.empty(n + m), np.empty(n + m)
        qsa, vsa = qs[:n], vs[:n]
        forces, tau, extra = np.empty(m), np.empty(n), np.zeros(n)
        motor, integral = np.zeros(m), np.zeros(m)
        joint_torques = run.joint_torques
        patient_rec = np.zeros((k_all, n)) if joint_torques else None
        c2, c3, c4, cn = rk4_coefficients(dt)
        staged = run.cable_update == "stage"
        rates = compiled_for(
            kern.elastic_rates, a_mat, lengths, q0v, x0, xd0, p, True, motor, omega, 0, True,
            extra, b, 2, forces, tau, f_rec, len_rec, l0_rec, app_rec, 0,
        )  # fmt: skip
        stage = compiled_for(kern.stage_into, c2, b, 2, qs, qs, vs)
        finish = compiled_for(
            kern.elastic_finish, cn, b, qs, q_rec, v_rec, th_rec, thd_rec, 1
        )  # fmt: skip
        pi = compiled_for(
            kern.tension_loop, p, tensions, 0, f_rec, noise, 0, wrate, period, integral, motor,
            tm_rec, True,
        )  # fmt: skip
        from pinocchio import aba

        def start() -> None:
            kin(q0v)
            f0 = np.maximum(tensions[0], 0.0)
            p[kern.P_REST] = rest_lengths(p[kern.P_EA], lengths, f0)
            if driven:
                motor[:] = p[kern.P_RADIUS] * f0
            rates(
                a_mat, lengths, q0v, x0, xd0, p, driven, motor, omega, 0, omega_on[0],
                extra, b, 2, forces, tau, f_rec, len_rec, l0_rec, app_rec, 0,
            )  # fmt: skip

        def patient(k: int) -> None:
            extra[:] = 0.0
            for jt in joint_torques:
                np.add(extra, jt.torque(k * dt, q_rec[k], v_rec[k]), out=extra)
            patient_rec[k] = extra  # type: ignore[index]

        def sample(k: int, j: int) -> None:
            # at sample k: the tension loop (τ_m held over the step), the joint torques
            if driven:
                pi(p, tensions, j, f_rec, noise, k, wrate, period, integral, motor, tm_rec,
                   k % every == 0)  # fmt: skip
            if patient_rec is not None:
                patient(k)

        def step(k: int, j: int) -> float:
            sample(k, j)
            on = omega_on[k]
            model, data = models[plant_of[k]]
            rates(a_mat, lengths, q0v, x0, xd0, p, driven, motor, omega, k, on, extra, b, 2,
                  forces, tau, f_rec, len_rec, l0_rec, app_rec, -1)  # fmt: skip
            stage(c2, b, 2, aba(model, data, q0v, v0v, tau), qs, vs)
            q_lin = q0v
            if staged:
                kin(qsa)
                q_lin = qs
            rates(a_mat, lengths, q_lin, qs, vs, p, driven, motor, omega, k, on, extra, b, 3,
                  forces, tau, f_rec, len_rec, l0_rec, app_rec, -1)  # fmt: skip
            stage(c3, b, 3, aba(model, data, qsa, vsa, tau), qs, vs)
            if staged:
                kin(qsa)
            rates(a_mat, lengths, q_lin, qs, vs, p, driven, motor, omega, k, on, extra, b, 4,
                  forces, tau, f_rec, len_rec, l0_rec, app_rec, -1)  # fmt: skip
            stage(c4, b, 4, aba(model, data, qsa, vsa, tau), qs, vs)
            if staged:
                kin(qsa)
            rates(a_mat, lengths, q_lin, qs, vs, p, driven, motor, omega, k, on, extra, b, 5,
                  forces, tau, f_rec, len_rec, l0_rec, app_rec, -1)  # fmt: skip
            vv = finish(cn, b, aba(model, data, qsa, vsa, tau), q_rec, v_rec, th_rec, thd_rec,
                        k + 1)  # fmt: skip
            # the cables at the new state: its records, and A, l for the next step's start
            kin(q0v)
            rates(a_mat, lengths, q0v, x0, xd0, p, driven, motor, omega, k + 1,
                  omega_on[k + 1], extra, b, 2, forces, tau, f_rec, len_rec, l0_rec, app_rec,
                  k + 1)  # fmt: skip
            return float(vv)

        def measure(k: int, out: FloatArray) -> None:
            # the tension sensors at sample k (none before the first allocation sets l₀)
            if k == 0:
                out[:] = 0.0
            else:
                np.add(f_rec[k], noise[k], out=out)

        winches = (th_rec, thd_rec, tm_rec) if driven else None

        def records(kept: int) -> dict[str, FloatArray]:
            return spring_records(kept, f_rec, len_rec, l0_rec, patient_rec, winches)

        return PlantRun(
            q_rec,
            v_rec,
            app_rec,
            step,
            sample,
            measure,
            start=start,
            records=records,
            meta={"elastic": self.record(period)},
        )

    def record(self, period: float) -> dict[str, Any]:
        """The plant's parameters for a result's ``meta`` (JSON-serialisable)."""
        p = self.params
        out: dict[str, Any] = {
            "winches": self.winches,
            "EA": p[kern.P_EA].tolist(),
            "damping": p[kern.P_DAMPING].tolist(),
        }
        if self.driven:
            out["tension_loop"] = {
                "kp": self.loop.kp,
                "ki": self.loop.ki,
                "kd": self.loop.kd,
                "period": period,
            }
        return out
