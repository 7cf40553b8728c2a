"""Controllers (Section 6) against independent computations.

- The Lyapunov law against Eq. 30 and Eq. 27 written with the paper's closed-form M, C, G.
- Computed torque against forward dynamics (ABA): the closed loop is ë + K_D ė + K_P e = 0.
- PD + gravity at zero error against the paper's G.
- The independent-joint compensation against Eq. 56 written branch by branch, the boundary
  layer against exp(−t/ψ).
- Short closed loops (semi-implicit Euler, dt = 0.1 ms, torque applied directly, no cables).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest

import cdrr_pin
from cdrr_pin import paper
from cdrr_pin.control import (
    CONTROLLER_NAMES,
    CONTROLLER_PARAMETERS,
    ComputedTorque,
    ComputedTorqueLike,
    Controller,
    IndependentJointCompensation,
    LyapunovController,
    PDGravity,
    defaults,
    make_controller,
)
from cdrr_pin.errors import ControlError

DT = 1e-4  # [s] the loop's time step


@pytest.fixture(scope="module")
def robot() -> cdrr_pin.CableRobot:
    return cdrr_pin.load_robot()


def _states(seed: int, n: int = 200):
    """Random states and references around the planned motion's joint box."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q_d = paper.PHI0 + rng.uniform(-0.5, 0.5, 3)
        q = q_d + rng.normal(0.0, 0.05, 3)
        v = rng.normal(0.0, 0.5, 3)
        v_d = rng.normal(0.0, 0.3, 3)
        a_d = rng.normal(0.0, 0.5, 3)
        yield q, v, q_d, v_d, a_d


def _default_compensation(**overrides: object) -> IndependentJointCompensation:
    p: dict[str, object] = {
        "delta": defaults.DELTA,
        "phi": defaults.PHI,
        "psi": defaults.PSI,
        "beta0": defaults.BETA0,
        "beta_min": defaults.BETA_MIN,
    }
    p.update(overrides)
    return IndependentJointCompensation(**p)  # type: ignore[arg-type]


# --- the Lyapunov controller (Eqs. 27-30) ----------------------------------------------------


def test_lyapunov_matches_eq30_and_eq27_with_closed_form(robot):
    rng = np.random.default_rng(3)
    kp, kd, eps = rng.uniform(20, 150, 3), rng.uniform(20, 150, 3), 2.5
    ctrl = LyapunovController(robot, kp, kd, eps)
    worst = 0.0
    for q, v, q_d, v_d, a_d in _states(4):
        e, ed = q - q_d, v - v_d
        m, c, g = paper.M(q), paper.C(q, v), paper.G(q)
        eq30 = (
            m @ a_d - eps * m @ ed + c @ v_d - eps * c @ e + g - kd * ed - kp * e
        )  # Eq. 30 as printed (B is the Coriolis matrix)
        vs, as_ = v_d - eps * e, a_d - eps * ed  # Eq. 29 and its derivative
        eq27 = m @ as_ + c @ vs + g - kd * ed - kp * e
        np.testing.assert_allclose(eq27, eq30, rtol=0, atol=1e-12)
        worst = max(worst, float(np.abs(ctrl.torque(0.0, q, v, q_d, v_d, a_d) - eq30).max()))
    assert worst <= 1e-10, worst


def test_lyapunov_zero_error_is_inverse_dynamics(robot):
    ctrl = LyapunovController(robot, 90.0, 90.0, 1.0)
    for q, v, _, _, a_d in _states(5, 20):
        tau = ctrl.torque(0.0, q, v, q, v, a_d)
        np.testing.assert_allclose(tau, paper.inverse_dynamics(q, v, a_d), rtol=0, atol=1e-10)


# --- computed torque and PD + gravity ---------------------------------------------------------


def test_computed_torque_gives_linear_error_dynamics(robot):
    """With the exact model, forward dynamics of τ gives q̈ = q̈_d − K_D ė − K_P e."""
    kp, kd = np.array([90.0, 50.0, 120.0]), np.array([90.0, 30.0, 20.0])
    ctrl = ComputedTorque(robot, kp, kd)
    worst = 0.0
    for q, v, q_d, v_d, a_d in _states(6):
        tau = ctrl.torque(0.0, q, v, q_d, v_d, a_d)
        acc = robot.forward_dynamics(q, v, tau)
        expected = a_d - kd * (v - v_d) - kp * (q - q_d)
        worst = max(worst, float(np.abs(acc - expected).max()))
    assert worst <= 1e-9, worst


def test_pd_gravity_at_zero_error_is_gravity(robot):
    ctrl = PDGravity(robot, 90.0, 90.0)
    for q, v, _, _, a_d in _states(7, 50):
        tau = ctrl.torque(1.0, q, v, q, v, a_d)
        np.testing.assert_array_equal(tau, robot.gravity(q))  # zero error: exactly G
        np.testing.assert_allclose(tau, paper.G(q), rtol=0, atol=1e-12)


def test_pd_gravity_with_error(robot):
    kp, kd = np.array([10.0, 20.0, 30.0]), np.array([1.0, 2.0, 3.0])
    ctrl = PDGravity(robot, kp, kd)
    for q, v, q_d, v_d, a_d in _states(8, 50):
        expected = -kp * (q - q_d) - kd * (v - v_d) + paper.G(q)
        tau = ctrl.torque(0.0, q, v, q_d, v_d, a_d)
        np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-12)


# --- computed-torque-like control (Eqs. 40-42) -------------------------------------------------


def test_ctl_without_model_is_pd_exactly():
    kp, kd = np.array([90.0, 80.0, 70.0]), 60.0
    ctrl = ComputedTorqueLike(kp, kd)
    assert ctrl.name == "computed_torque_like"
    for q, v, q_d, v_d, a_d in _states(9, 50):
        u = ctrl.torque(0.0, q, v, q_d, v_d, a_d)
        np.testing.assert_array_equal(u, -kd * (v - v_d) - kp * (q - q_d))


def test_ctl_gains_that_do_not_fit_the_state_are_refused():
    """Per-joint gains of another length: a ControlError, never a silent out-of-bounds read."""
    q = np.zeros(3)
    with pytest.raises(ControlError, match="kp has 2 entries but the state has 3 joints"):
        ComputedTorqueLike([90.0, 80.0], 90.0).torque(0.0, q, q, q, q, q)
    comp = IndependentJointCompensation(
        delta=(6.0, 0.02, 0.2), phi=[0.08, 0.08], psi=0.5, beta0=1.0
    )
    with pytest.raises(ControlError, match="phi has 2 entries but the state has 3 joints"):
        ComputedTorqueLike(90.0, 90.0, comp).torque(0.0, q, q, q, q, q)
    np.testing.assert_array_equal(
        ComputedTorqueLike([1.0, 2.0], 1.0).torque(0.0, *[np.ones(2)] * 5), 0.0
    )


def test_ctl_with_compensation_adds_delta_mu():
    ctrl = ComputedTorqueLike(90.0, 90.0, _default_compensation())
    twin = _default_compensation()
    assert ctrl.name == "computed_torque_like_compensated"
    for k, (q, v, q_d, v_d, a_d) in enumerate(_states(10, 50)):
        t = 0.01 * k
        e, ed = q - q_d, v - v_d
        u = ctrl.torque(t, q, v, q_d, v_d, a_d)
        np.testing.assert_allclose(
            u, -90.0 * ed - 90.0 * e + twin.delta_mu(t, e, ed, v, a_d), rtol=0, atol=1e-13
        )


# --- the independent-joint compensation (Eqs. 52, 56, 57) ------------------------------------


def _eq56(rho: float, tau: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """Eq. 56 as printed, joint by joint."""
    out = np.empty_like(tau)
    for i in range(tau.size):
        if abs(tau[i]) <= beta[i] / rho:
            out[i] = -(rho**2) * tau[i] / beta[i]
        else:
            out[i] = -rho * tau[i] / abs(tau[i])
    return out


def test_delta_mu_matches_eq56_both_branches():
    rng = np.random.default_rng(11)
    comp = _default_compensation(phi=[0.05, 0.08, 0.1], beta0=[1.0, 0.5, 0.2], beta_min=0.01)
    inside = outside = 0
    for k in range(400):
        t = 0.005 * k
        e, ed = rng.normal(0.0, 0.05, 3), rng.normal(0.0, 0.5, 3)
        v, a_d = rng.normal(0.0, 0.3, 3), rng.normal(0.0, 0.2, 3)
        got = comp.delta_mu(t, e, ed, v, a_d)
        rho = (
            defaults.DELTA[0]
            + defaults.DELTA[1] * np.linalg.norm(v)
            + defaults.DELTA[2] * np.linalg.norm(a_d)
        )  # δᵀθ with θ = (1, ‖q̇‖, ‖q̈_d‖)
        beta = np.maximum(np.array([1.0, 0.5, 0.2]) * math.exp(-t / defaults.PSI), 0.01)
        tau = e + np.array([0.05, 0.08, 0.1]) * ed  # Eq. 57
        np.testing.assert_allclose(comp.beta, beta, rtol=1e-14)
        np.testing.assert_allclose(got, _eq56(rho, tau, beta), rtol=1e-12, atol=1e-15)
        n_in = int((np.abs(tau) <= beta / rho).sum())
        inside, outside = inside + n_in, outside + 3 - n_in
        # The compensation opposes τ_i and never exceeds the bound.
        assert (got * tau <= 0.0).all()
        assert (got[tau != 0.0] * tau[tau != 0.0] < 0.0).all()
        assert (np.abs(got) <= rho * (1 + 1e-15)).all()
    assert inside > 100 and outside > 100, (inside, outside)  # both branches exercised


def test_delta_mu_is_continuous_at_the_switch():
    comp = _default_compensation(phi=0.08, beta_min=0.05, beta0=0.05)  # constant β
    zero = np.zeros(3)
    rho = comp.bound(zero, zero)
    width = 0.05 / rho  # |τ| = β/ρ is the switch
    for sign in (1.0, -1.0):
        for h in (1e-6, 1e-9, 1e-12):
            below = comp.delta_mu(0.0, np.full(3, sign * (width - h)), zero, zero, zero)
            above = comp.delta_mu(0.0, np.full(3, sign * (width + h)), zero, zero, zero)
            at = comp.delta_mu(0.0, np.full(3, sign * width), zero, zero, zero)
            np.testing.assert_allclose(above, -sign * rho, rtol=1e-15)  # saturated branch
            np.testing.assert_allclose(at, -sign * rho, rtol=1e-14)
            # Smooth branch: Lipschitz with slope ρ²/β, so the jump is at most ρ²/β · 2h.
            assert np.abs(above - below).max() <= rho**2 / 0.05 * 2 * h * (1 + 1e-6) + 1e-14


def test_boundary_layer_decays_exactly_and_reset_restores_it():
    psi = np.array([0.5, 1.0, 2.0])
    beta0 = np.array([1.0, 2.0, 3.0])
    comp = _default_compensation(psi=psi, beta0=beta0, beta_min=1e-3)
    np.testing.assert_array_equal(comp.beta, beta0)
    zero = np.zeros(3)
    for t in np.linspace(0.0, 3.0, 31):
        comp.delta_mu(float(t), zero, zero, zero, zero)
        np.testing.assert_allclose(comp.beta, beta0 * np.exp(-t / psi), rtol=1e-14)
    # The floor: after long enough every β_i sits on β_min.
    comp.delta_mu(100.0, zero, zero, zero, zero)
    np.testing.assert_array_equal(comp.beta, np.full(3, 1e-3))
    comp.reset()
    assert comp.t_start is None
    np.testing.assert_array_equal(comp.beta, beta0)
    # The layer starts at the first call's time, whatever it is.
    comp.delta_mu(5.0, zero, zero, zero, zero)
    np.testing.assert_array_equal(comp.beta, beta0)
    comp.delta_mu(5.5, zero, zero, zero, zero)
    np.testing.assert_allclose(comp.beta, beta0 * np.exp(-0.5 / psi), rtol=1e-14)
    with pytest.raises(ControlError, match=r"time went backwards.*call reset"):
        comp.delta_mu(4.0, zero, zero, zero, zero)


def test_boundary_layer_does_not_depend_on_call_rate():
    """β(t) comes from the exact solution: calling every step or every 10th gives the same Δμ."""
    fine, coarse = _default_compensation(), _default_compensation()
    e, ed, v, a_d = (
        np.array([0.01, -0.02, 0.005]),
        np.array([0.1, 0.0, -0.1]),
        np.ones(3),
        0.1 * np.ones(3),
    )
    for k in range(0, 20001):
        t = k * DT
        a = fine.delta_mu(t, e, ed, v, a_d)
        if k % 1000 == 0:
            b = coarse.delta_mu(t, e, ed, v, a_d)
            np.testing.assert_array_equal(a, b)
            np.testing.assert_array_equal(fine.beta, coarse.beta)


def test_ctl_reset_restores_initial_state():
    ctrl = ComputedTorqueLike(90.0, 90.0, _default_compensation())
    rng = np.random.default_rng(12)
    inputs = [tuple(rng.normal(0.0, 0.1, 3) for _ in range(5)) for _ in range(50)]
    first = [ctrl.torque(0.02 * k, *x) for k, x in enumerate(inputs)]
    assert ctrl.compensation is not None
    assert not np.array_equal(ctrl.compensation.beta, ctrl.compensation.beta0)
    ctrl.reset()
    np.testing.assert_array_equal(ctrl.compensation.beta, ctrl.compensation.beta0)
    second = [ctrl.torque(0.02 * k, *x) for k, x in enumerate(inputs)]
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a, b)


# --- every controller: interface, determinism, aliasing, records ------------------------------


def _loop_parameters(name: str) -> dict[str, float]:
    """dt and period for the controllers that need the loop's (the scenario sets them)."""
    accepted = CONTROLLER_PARAMETERS[name]
    return {k: v for k, v in (("dt", 0.01), ("period", 0.1)) if k in accepted}


@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_every_controller_is_deterministic_and_returns_fresh_arrays(robot, name):
    loop = _loop_parameters(name)
    a, b = make_controller(name, robot, **loop), make_controller(name, robot, **loop)
    assert isinstance(a, Controller)
    assert a.name == name
    states = list(_states(13, 30))
    out_a = [a.torque(0.01 * k, *s) for k, s in enumerate(states)]
    kept = [x.copy() for x in out_a]
    out_b = [b.torque(0.01 * k, *s) for k, s in enumerate(states)]
    for x, y, z in zip(out_a, kept, out_b, strict=True):
        assert x.shape == (3,) and x.dtype == np.float64
        np.testing.assert_array_equal(x, y)  # not overwritten by later calls
        np.testing.assert_array_equal(x, z)  # bit-identical across instances
    a.reset()
    again = [a.torque(0.01 * k, *s) for k, s in enumerate(states)]
    for x, y in zip(again, kept, strict=True):
        np.testing.assert_array_equal(x, y)
    record = json.loads(json.dumps(a.params()))
    assert record["name"] == name
    if CONTROLLER_PARAMETERS[name].get("kp") == defaults.KP:  # the paper's controllers
        assert record["kp"] == [defaults.KP] * 3 and record["kd"] == [defaults.KD] * 3


def test_controller_does_not_touch_the_robot_data(robot):
    """Controllers own their Pinocchio data: the robot's kinematics stay as the caller left them."""
    ctrl = make_controller("lyapunov", robot)
    q = paper.PHI0.copy()
    robot.hand_position(q)
    before = np.array(robot.data.oMf[robot.model.getFrameId("hand")].translation)
    ctrl.torque(0.0, q + 0.3, np.ones(3), q, np.zeros(3), np.zeros(3))
    after = np.array(robot.data.oMf[robot.model.getFrameId("hand")].translation)
    np.testing.assert_array_equal(before, after)


def test_make_controller_passes_parameters(robot):
    c = make_controller("computed_torque_like_compensated", robot, kp=50.0, phi=[0.1, 0.2, 0.3])
    rec = c.params()
    assert rec["kp"] == [50.0] * 3
    assert rec["compensation"]["phi"] == [0.1, 0.2, 0.3]  # type: ignore[index]
    assert rec["compensation"]["theta"] == "(1, |v|, |a_d|)"  # type: ignore[index]
    lyap = make_controller("lyapunov", robot, epsilon=3.0)
    assert lyap.params()["epsilon"] == 3.0


# --- parameter errors ---------------------------------------------------------------------


@pytest.mark.parametrize(
    ("build", "match"),
    [
        (
            lambda r: LyapunovController(r, -1.0, 90.0, 1.0),
            r"kp must be a finite number > 0.*-1\.0",
        ),
        (lambda r: LyapunovController(r, 90.0, float("nan"), 1.0), r"kd must be .*non-finite"),
        (lambda r: LyapunovController(r, 90.0, 90.0, 0.0), r"epsilon must be .* > 0 \[1/s\].*0\.0"),
        (lambda r: LyapunovController(r, 90.0, 90.0, "fast"), r"epsilon .*'fast'"),
        (lambda r: LyapunovController(r, [1.0, 2.0], 90.0, 1.0), r"kp must be .*length-3.*\(2,\)"),
        (lambda r: ComputedTorque(r, 90.0, [[1.0, 2.0, 3.0]]), r"kd must be .*shape \(1, 3\)"),
        (lambda r: PDGravity(r, 0.0, 90.0), r"kp must be a finite number > 0 \[N·m/rad\]"),
        (
            lambda r: ComputedTorqueLike([1.0, 2.0], [1.0, 2.0, 3.0]),
            r"kd has 3 entries but kp has 2",
        ),
        (lambda r: ComputedTorqueLike(90.0, 90.0, "yes"), r"compensation must be an Independent"),
        (
            lambda r: ComputedTorqueLike([90.0] * 3, 90.0, _default_compensation(phi=[0.1, 0.1])),
            r"gains have 3 entries but the compensation's per-joint parameters have 2",
        ),
        (lambda r: _default_compensation(delta=(1.0, 2.0)), r"delta must be .*length-3"),
        (lambda r: _default_compensation(delta=(0.0, 1.0, 1.0)), r"delta\[0\] .*must be > 0"),
        (lambda r: _default_compensation(delta=(1.0, -1.0, 1.0)), r"delta must be .*≥ 0"),
        (lambda r: _default_compensation(phi=-0.1), r"phi must be .* > 0 \[s\].*-0\.1"),
        (lambda r: _default_compensation(psi=0.0), r"psi must be .* > 0 \[s\]"),
        (lambda r: _default_compensation(beta0="wide"), r"beta0 must be .*'wide'"),
        (lambda r: _default_compensation(beta0=0.01), r"beta_min \(0\.08\) must not exceed beta0"),
        (
            lambda r: _default_compensation(psi=[1.0, 1.0, 1.0], beta0=[1.0, 1.0]),
            r"beta0 has 2 entries but psi has 3",
        ),
        (lambda r: make_controller("pid", r), r"unknown controller 'pid'; known controllers: lyap"),
        (
            lambda r: make_controller("pd_gravity", r, epsilon=1.0),
            r"'pd_gravity' does not take parameter\(s\) epsilon; it accepts: kp, kd",
        ),
        (
            lambda r: make_controller("computed_torque_like", r, kp=[1.0, 2.0]),
            r"kp must be .*length-3",
        ),
    ],
)
def test_parameter_errors_name_the_parameter(robot, build, match):
    with pytest.raises(ControlError, match=match):
        build(robot)


# --- closed loops: semi-implicit Euler at dt = 0.1 ms, torque applied directly -------------


def _simulate(robot, ctrl, reference, q0, v0, duration):
    """Semi-implicit Euler on the exact arm (ABA); returns times, q, v, τ per step."""
    model, data = robot.model, robot.model.createData()
    steps = round(duration / DT)
    q, v = np.array(q0, dtype=float), np.array(v0, dtype=float)
    qs, taus = np.empty((steps + 1, 3)), np.empty((steps, 3))
    qs[0] = q
    ctrl.reset()
    for k in range(steps):
        t = k * DT
        q_d, v_d, a_d = reference(t)
        tau = ctrl.torque(t, q, v, q_d, v_d, a_d)
        v = v + DT * pin.aba(model, data, q, v, tau)
        q = q + DT * v
        qs[k + 1], taus[k] = q, tau
    return qs, taus


AMP = np.array([0.05, 0.08, 0.06])  # [rad]
OMEGA = 1.0  # [rad/s]: joint speeds ≤ 0.08 rad/s, like the planned motion


def _sine(t):
    s, c = math.sin(OMEGA * t), math.cos(OMEGA * t)
    return paper.PHI0 + AMP * s, AMP * OMEGA * c, -AMP * OMEGA**2 * s


def _constant(t):
    return paper.PHI0, np.zeros(3), np.zeros(3)


@pytest.mark.parametrize(
    ("name", "bound"),
    [("lyapunov", 1e-5), ("computed_torque", 1e-5), ("pd_gravity", 1e-3)],
)
def test_model_based_controllers_track_a_moving_reference(robot, name, bound):
    """Started on the reference, the exact-model controllers stay on it (up to Euler error)."""
    ctrl = make_controller(name, robot)
    q_d0, v_d0, _ = _sine(0.0)
    qs, taus = _simulate(robot, ctrl, _sine, q_d0, v_d0, 2.0)
    times = DT * np.arange(qs.shape[0])
    err = np.abs(qs - np.array([_sine(t)[0] for t in times])).max()
    print(f"{name}: max |e| over 2 s = {err:.2e} rad")
    assert err < bound
    assert np.isfinite(taus).all()


@pytest.mark.parametrize("name", ["lyapunov", "computed_torque", "pd_gravity"])
def test_model_based_controllers_converge_from_an_offset(robot, name):
    """From a 0.03 rad offset the error decays at the slow pole K_P/K_D ≈ 1 s⁻¹."""
    ctrl = make_controller(name, robot)
    e0 = np.array([0.03, -0.03, 0.03])
    qs, _ = _simulate(robot, ctrl, _constant, paper.PHI0 + e0, np.zeros(3), 3.0)
    e = qs - paper.PHI0
    norms = np.linalg.norm(e, axis=1)
    assert norms[-1] < 0.1 * norms[0]  # e^{-3} ≈ 0.05
    # No overshoot beyond the start and a monotone decay after the fast transient.
    assert norms.max() <= norms[0] * (1 + 1e-9)
    assert (np.diff(norms[1000:]) <= 1e-12).all()
    if name == "computed_torque":
        # ë + K_D ė + K_P e = 0 with e(0) = e0, ė(0) = 0: compare with the analytic solution.
        r1, r2 = np.roots([1.0, defaults.KD, defaults.KP])
        t = 3.0
        exact = e0 * (r1 * np.exp(r2 * t) - r2 * np.exp(r1 * t)) / (r1 - r2)
        np.testing.assert_allclose(e[-1], exact, rtol=2e-3)


def _gravity_equilibrium(gain: float) -> np.ndarray:
    """Solve gain · e = −G(φ0 + e) by fixed-point iteration (the paper's closed form G)."""
    e = np.zeros(3)
    for _ in range(50):
        e = -paper.G(paper.PHI0 + e) / gain
    return e


def test_compensation_reduces_the_gravity_error_of_ctl(robot):
    """CTL alone settles at e = −G/K_P; the compensation's layer makes it −G/(K_P + δ1²/β_min)."""
    results = {}
    for name in ("computed_torque_like", "computed_torque_like_compensated"):
        ctrl = make_controller(name, robot)
        qs, taus = _simulate(robot, ctrl, _constant, paper.PHI0, np.zeros(3), 6.0)
        results[name] = (qs[-1] - paper.PHI0, taus)
    e_plain, _ = results["computed_torque_like"]
    e_comp, taus = results["computed_torque_like_compensated"]
    gain_layer = defaults.DELTA[0] ** 2 / defaults.BETA_MIN  # at rest θ = (1, 0, 0)
    print(f"steady-state error without compensation {e_plain} rad, with {e_comp} rad")
    # e^{-6} of the slow transient is left in the uncompensated run.
    np.testing.assert_allclose(e_plain, _gravity_equilibrium(defaults.KP), rtol=5e-3)
    np.testing.assert_allclose(e_comp, _gravity_equilibrium(defaults.KP + gain_layer), rtol=1e-3)
    assert np.abs(e_comp[1]) < 0.2 * np.abs(e_plain[1])
    # No chattering at the 10 kHz rate: the torque is still at the end of the run.
    assert np.abs(np.diff(taus[-1000:], axis=0)).max() < 1e-6


@pytest.mark.parametrize("name", ["lyapunov", "computed_torque_like_compensated", "pd_gravity"])
def test_frozen_parameters_stay_read_only_in_copies_and_pickles(name, robot):
    # numpy's deepcopy and unpickling make writable arrays: a copy would pass the kernels
    # arrays of another numba type (read-only is a type of its own) and compile again
    import copy
    import pickle

    ctrl = make_controller(name, robot)

    def frozen(c):
        arrays = {
            (id(o), k): v
            for o in (c, getattr(c, "compensation", None))
            if o is not None
            for k, v in vars(o).items()
            if isinstance(v, np.ndarray)
        }
        return sorted(k for (_, k), v in arrays.items() if not v.flags.writeable)

    before = frozen(ctrl)
    assert before  # the gains at least
    for twin in (copy.deepcopy(ctrl), pickle.loads(pickle.dumps(ctrl))):
        assert frozen(twin) == before
        q = np.array([0.1, 0.2, 0.3])
        v = np.array([0.01, -0.02, 0.03])
        args = (0.0, q, v, q + 0.01, v * 0.5, np.array([0.1, 0.0, -0.1]))
        np.testing.assert_array_equal(twin.torque(*args), ctrl.torque(*args))
        ctrl.reset()


class _Slotted(Controller):
    """A user's controller with __slots__ (module level: pickle finds classes by name)."""

    __slots__ = ("gain", "limit")
    name = "slotted"

    def __init__(self) -> None:
        self.gain = 2.5
        self.limit = np.array([1.0, 2.0])
        self.limit.setflags(write=False)
        self.bias = np.array([0.5])  # in __dict__, writable

    def torque(self, t, q, v, q_d, v_d, a_d):
        return self.gain * (q_d - q)

    def params(self):
        return {"gain": self.gain}


def test_a_subclass_with_slots_keeps_them_in_copies_and_pickles():
    # FrozenArrays' state must carry a subclass's __slots__ as pickle's default does (the
    # second dict of the state), frozen arrays among them staying read-only
    import copy
    import pickle

    ctrl = _Slotted()
    for twin in (copy.copy(ctrl), copy.deepcopy(ctrl), pickle.loads(pickle.dumps(ctrl))):
        assert twin.gain == 2.5
        np.testing.assert_array_equal(twin.limit, [1.0, 2.0])
        assert not twin.limit.flags.writeable
        assert twin.bias.flags.writeable
    # a state written before FrozenArrays (no list of frozen names) still loads
    old = _Slotted.__new__(_Slotted)
    old.__setstate__(({"bias": np.array([0.5])}, {"gain": 1.0}))
    assert old.gain == 1.0 and old.bias.flags.writeable
