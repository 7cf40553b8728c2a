"""Planning (issue 5): Eq. 37 path, Eq. 22 weight, Eqs. 23-25 planner, trajectories, figure.

Each check compares with an independent computation: the printed Eq. 37, finite differences,
the closed-form hand position of ``cdrr_pin.paper`` (no Pinocchio), differential kinematics
J(q) q̇ = Ẋ_des, and OSQP for the box QP of a planning step.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import cdrr_pin
from cdrr_pin import paper
from cdrr_pin.errors import InvalidArgument, PlanningError
from cdrr_pin.planning import (
    JointTrajectory,
    PaperHandPath,
    PlannerParams,
    ReachHandPath,
    cross_body_reach_path,
    eq37,
    jla_weight,
    paper_hand_path,
    plan,
    solve_box_qp,
)

DUR = 10.0  # [s] the paper's run
DT = 1e-3  # [s] sampling of the plans in these tests (the simulation uses 1e-4)
LIM = paper.JOINT_LIMITS  # Table II [rad], rows (lower, upper)
LOWER, UPPER = LIM[:, 0], LIM[:, 1]
RHO = math.radians(10.0)


def closed_form_hands(q: np.ndarray) -> np.ndarray:
    """Hand positions from the paper's closed form, one per row of q (independent of Pinocchio)."""
    return np.array([paper.hand_position(row) for row in q])


def fd(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Central differences of y (k, n) over t, at the interior samples."""
    return (y[2:] - y[:-2]) / (t[2:] - t[:-2])[:, None]


@pytest.fixture(scope="module")
def robot() -> cdrr_pin.CableRobot:
    return cdrr_pin.load_robot()


@pytest.fixture(scope="module")
def paper_path(robot: cdrr_pin.CableRobot) -> PaperHandPath:
    return paper_hand_path(robot, paper.PHI0)


@pytest.fixture(scope="module")
def reach_path(robot: cdrr_pin.CableRobot) -> ReachHandPath:
    return cross_body_reach_path(robot, paper.PHI0)


@pytest.fixture(scope="module")
def plans(
    robot: cdrr_pin.CableRobot, paper_path: PaperHandPath, reach_path: ReachHandPath
) -> dict[str, JointTrajectory]:
    out = {}
    for mode in ("closed_loop", "incremental"):
        params = PlannerParams(mode=mode)
        out[f"paper-{mode}"] = plan(robot, paper_path, paper.PHI0, DUR, DT, params)
        out[f"reach-{mode}"] = plan(robot, reach_path, paper.PHI0, DUR, DT, params)
    out["paper-free"] = plan(robot, paper_path, paper.PHI0, DUR, DT, jla=False)
    out["reach-free"] = plan(robot, reach_path, paper.PHI0, DUR, DT, jla=False)
    return out


# --- hand paths -------------------------------------------------------------------------------


def test_paper_path_is_eq37_displaced_to_hand_at_phi0(paper_path: PaperHandPath) -> None:
    t = np.linspace(0.0, DUR, 101)
    origin = paper.hand_position(paper.PHI0)  # closed form
    np.testing.assert_allclose(paper_path.origin, origin, atol=1e-12)
    np.testing.assert_allclose(paper_path.position(t), origin + eq37(t) - eq37(0.0), atol=1e-15)
    assert paper_path.position(2.0).shape == (3,)
    # Eq. 37 as printed at t = 0 is (-0.1, 0, 0.2) m.
    np.testing.assert_allclose(eq37(0.0), [-0.1, 0.0, 0.2])


@pytest.mark.parametrize("which", ["paper", "reach"])
def test_path_derivatives_match_finite_differences(
    which: str, paper_path: PaperHandPath, reach_path: ReachHandPath
) -> None:
    path = paper_path if which == "paper" else reach_path
    t = np.linspace(0.0, DUR, 20001)
    np.testing.assert_allclose(fd(path.position(t), t), path.velocity(t)[1:-1], atol=1e-6)
    # The minimum-jerk profile has a jerk step where each segment starts and ends: skip those.
    junctions = [1.0, 3.5, 5.5, 8.0] if which == "reach" else []
    keep = np.all([np.abs(t[1:-1] - j) > 1e-3 for j in junctions], axis=0)
    acc_fd = fd(path.velocity(t), t)[keep]
    np.testing.assert_allclose(acc_fd, path.acceleration(t)[1:-1][keep], atol=1e-5)


def test_reach_path_goes_out_and_back(reach_path: ReachHandPath) -> None:
    origin = paper.hand_position(paper.PHI0)
    np.testing.assert_allclose(reach_path.position(0.0), origin)
    np.testing.assert_allclose(
        reach_path.position(4.5), origin + np.array([0.0, 0.35, 0.0]), atol=1e-15
    )
    np.testing.assert_allclose(reach_path.position(reach_path.end), origin, atol=1e-15)
    # The far point lies in the plane phi1 = atan2(-y, -z) ≈ -69°, beyond the -40° limit.
    far = reach_path.position(4.5)
    assert math.degrees(math.atan2(-far[1], -far[2])) == pytest.approx(-69.0, abs=0.5)


# --- Eq. 22 -----------------------------------------------------------------------------------


def test_jla_weight_values() -> None:
    b0 = 2.5
    mid = 0.5 * (LOWER + UPPER)
    np.testing.assert_array_equal(jla_weight(mid, LOWER, UPPER, b0, RHO), 0.0)
    for q in (LOWER, UPPER, LOWER - 0.3, UPPER + 1.0):
        np.testing.assert_allclose(jla_weight(q, LOWER, UPPER, b0, RHO), b0)
    d = np.array([0.25, 0.5, 0.75]) * RHO  # inside the lower region of each joint
    expected = b0 / 2 * (1 + np.cos(np.pi * d / RHO))  # Eq. 22 as printed
    np.testing.assert_allclose(jla_weight(LOWER + d, LOWER, UPPER, b0, RHO), expected)
    np.testing.assert_allclose(jla_weight(UPPER - d, LOWER, UPPER, b0, RHO), expected)
    # Vectorised over rows, per-joint rho.
    rng = np.random.default_rng(5)
    q = rng.uniform(LOWER - 0.2, UPPER + 0.2, size=(50, 3))
    w = jla_weight(q, LOWER, UPPER, b0, [RHO, 2 * RHO, RHO])
    assert w.shape == (50, 3)
    assert ((w >= 0.0) & (w <= b0)).all()


@pytest.mark.parametrize("edge", ["lower", "lower+rho", "upper-rho", "upper"])
def test_jla_weight_is_c1_at_region_boundaries(edge: str) -> None:
    b0, h = 1.0, 1e-6
    at = {"lower": LOWER, "lower+rho": LOWER + RHO, "upper-rho": UPPER - RHO, "upper": UPPER}[edge]

    def w(q: np.ndarray) -> np.ndarray:
        return jla_weight(q, LOWER, UPPER, b0, RHO)

    # Continuity, and equal one-sided slopes (both ~0, of order h).
    np.testing.assert_allclose(w(at - 1e-9), w(at + 1e-9), atol=1e-8)
    left = (w(at) - w(at - h)) / h
    right = (w(at + h) - w(at)) / h
    np.testing.assert_allclose(left, right, atol=1e-4)
    # The derivative itself is continuous: its largest value, b0 π / (2ρ) at d = ρ/2, is far
    # larger than the one-sided slopes at the boundary.
    assert b0 * math.pi / (2 * RHO) > 1e3 * max(np.abs(left).max(), np.abs(right).max())


@pytest.mark.parametrize(
    ("lower", "upper", "b0", "rho", "match"),
    [
        (UPPER, LOWER, 1.0, RHO, "inverted joint range"),
        (LOWER, np.where([True, False, False], LOWER, UPPER), 1.0, RHO, "empty joint range"),
        (LOWER, UPPER, 1.0, math.radians(71.0), "larger than half its range"),
        (LOWER, UPPER, 0.0, RHO, "b0 must be a finite weight > 0"),
        (LOWER, UPPER, 1.0, -RHO, "rho must be a finite width > 0"),
    ],
)
def test_jla_weight_bad_input(
    lower: np.ndarray, upper: np.ndarray, b0: float, rho: float, match: str
) -> None:
    with pytest.raises(PlanningError, match=match):
        jla_weight(paper.PHI0, lower, upper, b0, rho)


# --- one step: box QP against OSQP ------------------------------------------------------------


def test_box_qp_matches_osqp() -> None:
    osqp = pytest.importorskip("osqp")
    from scipy import sparse

    rng = np.random.default_rng(11)
    for n in (3, 6):
        for _ in range(20):
            a = rng.normal(size=(n, n))
            h = a @ a.T + 0.1 * np.eye(n)
            g = rng.normal(size=n) * 3.0
            lo = -rng.uniform(0.0, 1.0, n)
            hi = rng.uniform(0.0, 1.0, n)
            x, _ = solve_box_qp(h, g, lo, hi)
            prob = osqp.OSQP()
            prob.setup(
                sparse.csc_matrix(h),
                -g,
                sparse.eye(n, format="csc"),
                lo,
                hi,
                verbose=False,
                eps_abs=1e-10,
                eps_rel=1e-10,
                polishing=True,
                max_iter=200000,
            )
            ref = prob.solve(raise_error=True).x
            np.testing.assert_allclose(x, ref, atol=1e-6)
            assert (x >= lo - 1e-15).all() and (x <= hi + 1e-15).all()


# --- the paper's motion -----------------------------------------------------------------------


@pytest.mark.parametrize("mode", ["closed_loop", "incremental"])
def test_paper_motion_inside_table_ii_and_on_path(
    mode: str, plans: dict[str, JointTrajectory]
) -> None:
    traj = plans[f"paper-{mode}"]
    assert traj.t[0] == 0.0 and traj.t[-1] == pytest.approx(DUR)
    assert ((traj.q > LOWER) & (traj.q < UPPER)).all()
    # The limits never come closer than ~27° (docs/planning.md), so L_A stays 0 along the motion.
    assert np.degrees(traj.min_limit_distance).min() > 26.0
    # Hand from the closed form at the planned q (every 10th sample).
    hands = closed_form_hands(traj.q[::10])
    err = np.linalg.norm(hands - traj.hand_des[::10], axis=1)
    np.testing.assert_allclose(traj.task_error[::10], err, atol=1e-9)
    bound = 1e-6 if mode == "closed_loop" else 1e-3  # [m] (closed loop: requirement is 1 mm)
    assert err.max() < bound


def test_closed_loop_drifts_less_than_eq25(plans: dict[str, JointTrajectory]) -> None:
    closed = plans["paper-closed_loop"].max_task_error
    incremental = plans["paper-incremental"].max_task_error
    assert closed < 1e-6 < incremental < 1e-3  # measured: 5e-12 m and 4.0e-5 m


def test_jla_does_not_change_the_paper_motion(plans: dict[str, JointTrajectory]) -> None:
    np.testing.assert_allclose(plans["paper-closed_loop"].q, plans["paper-free"].q, atol=1e-12)


def test_rates_are_consistent_and_follow_the_path(
    robot: cdrr_pin.CableRobot, paper_path: PaperHandPath, plans: dict[str, JointTrajectory]
) -> None:
    traj = plans["paper-closed_loop"]
    np.testing.assert_allclose(fd(traj.q, traj.t), traj.v[1:-1], atol=1e-6)
    np.testing.assert_allclose(fd(traj.v, traj.t), traj.a[1:-1], atol=1e-4)
    # Differential kinematics, an independent check of q̇_d: J(q) q̇ = Ẋ_des.
    for i in range(0, traj.t.size, 500):
        xdot = robot.hand_jacobian(traj.q[i]) @ traj.v[i]
        np.testing.assert_allclose(xdot, paper_path.velocity(traj.t[i]), atol=2e-5)
    # Smooth and bounded: the paper's motion needs well under 1 rad/s² (measured max 0.14).
    assert np.abs(traj.v).max() < 0.5 and np.abs(traj.a).max() < 0.5
    # No step-size noise: q̈ changes by a tiny amount between samples.
    assert np.abs(np.diff(traj.a[10:], axis=0)).max() < 1e-3


def test_at_and_resample_are_consistent(plans: dict[str, JointTrajectory]) -> None:
    traj = plans["paper-closed_loop"]
    q, v, a = traj.at(traj.t[::97])
    np.testing.assert_allclose(q, traj.q[::97], atol=1e-14)
    np.testing.assert_allclose(v, traj.v[::97], atol=1e-12)
    np.testing.assert_allclose(a, traj.a[::97], atol=1e-10)
    q1, v1, a1 = traj.at(3.2105)
    assert q1.shape == v1.shape == a1.shape == (3,)
    fine = traj.resample(1e-4)
    assert fine.t.size == 100001 and fine.q.shape == (100001, 3)
    np.testing.assert_allclose(fine.q[::10], traj.q, atol=1e-14)
    np.testing.assert_allclose(fine.at(3.2105)[0], q1, atol=1e-15)
    hands = closed_form_hands(fine.q[::1357])
    np.testing.assert_allclose(fine.hand[::1357], hands, atol=1e-9)
    assert not fine.q.flags.writeable
    with pytest.raises(InvalidArgument, match=r"within \[0, 10\] s"):
        traj.at(10.5)


def test_default_sampling_is_the_simulation_step(
    robot: cdrr_pin.CableRobot, paper_path: PaperHandPath
) -> None:
    traj = plan(robot, paper_path, paper.PHI0, 10.0)
    assert traj.t.size == 100001
    assert traj.dt == pytest.approx(1e-4)
    assert traj.inside_limits and traj.max_task_error < 1e-3


def test_patient_range_overrides_urdf_limits(
    robot: cdrr_pin.CableRobot, paper_path: PaperHandPath, plans: dict[str, JointTrajectory]
) -> None:
    # A patient who cannot abduct beyond 10°: the paper's motion needs 18.8°.
    upper = UPPER.copy()
    upper[0] = math.radians(10.0)
    traj = plan(robot, paper_path, paper.PHI0, DUR, DT, upper=upper)
    assert np.degrees(plans["paper-free"].q[:, 0].max()) > 18.0
    assert traj.q[:, 0].max() <= upper[0]
    assert traj.q[:, 0].max() > upper[0] - math.radians(1.0)
    np.testing.assert_array_equal(traj.upper, upper)


# --- a path that pushes phi1 past its limit ---------------------------------------------------


def test_without_jla_phi1_leaves_its_range(plans: dict[str, JointTrajectory]) -> None:
    traj = plans["reach-free"]
    assert math.degrees(traj.q[:, 0].min()) == pytest.approx(-69.0, abs=0.5)
    assert traj.max_task_error < 1e-5  # the hand follows, the joint does not respect Table II


@pytest.mark.parametrize("mode", ["closed_loop", "incremental"])
def test_with_jla_the_limit_wins(mode: str, plans: dict[str, JointTrajectory]) -> None:
    traj = plans[f"reach-{mode}"]
    phi1 = traj.q[:, 0]
    assert traj.inside_limits
    assert phi1.min() > LOWER[0]
    assert phi1.min() < LOWER[0] + math.radians(2.5)  # held at the limit (-39.5° / -37.9°)
    err = traj.task_error
    # The task error grows only while the limit binds (phi1 in the last rho of its range)...
    binding = traj.limit_distance[:, 0] < RHO
    assert err.max() > 0.15
    assert (err[~binding] < 1e-3).all()
    # ... and the hand comes back to the path once the path is back in reach (t >= 8 s).
    back = traj.t >= 8.0
    assert err[back].max() < (1e-6 if mode == "closed_loop" else 1e-3)
    np.testing.assert_allclose(
        err[::50],
        np.linalg.norm(closed_form_hands(traj.q[::50]) - traj.hand_des[::50], axis=1),
        atol=1e-9,
    )
    # q̇_d, q̈_d consistent with q_d (at the simulation's step) and bounded.
    fine = traj.resample(1e-4)
    # (The release from the limit is sharp, q̈ changes by ~60 rad/s² within a few ms, so q̈ is
    # checked by integration, which a kink does not upset, rather than by differences.)
    np.testing.assert_allclose(fd(fine.q, fine.t), fine.v[1:-1], atol=5e-4)
    steps = 0.5 * (fine.a[1:] + fine.a[:-1]) * np.diff(fine.t)[:, None]
    np.testing.assert_allclose(fine.v[1:] - fine.v[0], np.cumsum(steps, axis=0), atol=1e-3)
    assert np.abs(traj.v).max() < 2.0 and np.abs(traj.a).max() < 100.0


@pytest.mark.parametrize("b0", [1.0, 1000.0])
def test_naive_closed_loop_loses_against_the_error_but_the_guard_holds(
    b0: float, robot: cdrr_pin.CableRobot, reach_path: ReachHandPath
) -> None:
    """Weight only (the paper's form, closed loop): the accumulated error beats any b0."""
    naive = plan(robot, reach_path, paper.PHI0, DUR, DT, PlannerParams(b0=b0, limit_guard=False))
    assert naive.q[:, 0].min() < LOWER[0] - math.radians(5.0)  # -69° / -58° measured
    guarded = plan(robot, reach_path, paper.PHI0, DUR, DT, PlannerParams(b0=b0))
    assert guarded.inside_limits
    assert guarded.q[:, 0].min() > LOWER[0]


def test_one_sided_weight_lets_a_large_b0_release(
    robot: cdrr_pin.CableRobot, reach_path: ReachHandPath
) -> None:
    two_way = plan(robot, reach_path, paper.PHI0, DUR, DT, PlannerParams(b0=1000.0))
    one_way = plan(robot, reach_path, paper.PHI0, DUR, DT, PlannerParams(b0=1000.0, one_sided=True))
    assert two_way.task_error[-1] > 0.01  # Eq. 24's two-way weight holds phi1 at the limit
    assert one_way.task_error[-1] < 1e-6 and one_way.inside_limits


# --- another arm ------------------------------------------------------------------------------


def test_other_arm_with_a_narrow_patient_range(human_arm: cdrr_pin.CableRobot) -> None:
    lo, up = human_arm.lower_limits, human_arm.upper_limits
    q0 = 0.5 * (lo + up)
    path = paper_hand_path(human_arm, q0)
    free = plan(human_arm, path, q0, DUR, 1e-2, jla=False)
    np.testing.assert_allclose(free.hand, free.hand_des, atol=1e-6)
    span = np.abs(free.q - q0).max(axis=0)  # how far each joint moves without JLA
    lower, upper = q0 - 0.5 * span - 0.05, q0 + 0.5 * span + 0.05
    assert not ((free.q > lower) & (free.q < upper)).all()
    rho = tuple(0.25 * (upper - lower))  # a narrow range needs a narrower JLA region
    params = PlannerParams(rho=rho)
    held = plan(human_arm, path, q0, DUR, 1e-2, params, lower=lower, upper=upper)
    assert ((held.q >= lower) & (held.q <= upper)).all()


# --- bad input --------------------------------------------------------------------------------


@pytest.mark.parametrize("jla", [True, False])
@pytest.mark.parametrize("mode", ["closed_loop", "incremental"])
def test_unreachable_target_reports_the_error(
    jla: bool, mode: str, robot: cdrr_pin.CableRobot
) -> None:
    origin = robot.hand_position(paper.PHI0)
    path = ReachHandPath(tuple(origin), (1.5, 0.0, 0.0))  # 2 m from the shoulder, reach 0.71 m
    traj = plan(robot, path, paper.PHI0, DUR, 1e-2, PlannerParams(mode=mode), jla=jla)
    for arr in (traj.q, traj.v, traj.a, traj.hand, traj.task_error):
        assert np.isfinite(arr).all()
    far = (traj.t > 3.5) & (traj.t < 5.5)
    reach = np.linalg.norm(traj.hand_des[far], axis=1) - (paper.L_A + paper.HAND_DISTANCE)
    assert (traj.task_error[far] >= reach - 1e-9).all()  # no plan can do better than the reach
    assert traj.task_error[far].min() > 1.0
    if jla:
        assert traj.inside_limits


def test_planner_input_errors(robot: cdrr_pin.CableRobot, paper_path: PaperHandPath) -> None:
    with pytest.raises(PlanningError, match="inverted joint range"):
        plan(robot, paper_path, paper.PHI0, DUR, lower=UPPER, upper=LOWER)
    with pytest.raises(PlanningError, match="empty joint range"):
        plan(
            robot,
            paper_path,
            paper.PHI0,
            DUR,
            lower=LOWER,
            upper=np.array([LOWER[0], UPPER[1], UPPER[2]]),
        )
    with pytest.raises(PlanningError, match="larger than half its range"):
        plan(robot, paper_path, paper.PHI0, DUR, params=PlannerParams(rho=math.radians(80.0)))
    with pytest.raises(PlanningError, match="outside the joint range"):
        plan(robot, paper_path, np.radians([-50.0, 150.0, 280.0]), DUR)
    with pytest.raises(PlanningError, match="l_s must be a scalar or have 3 entries"):
        plan(robot, paper_path, paper.PHI0, DUR, params=PlannerParams(l_s=(1e-5, 1e-5)))
    with pytest.raises(InvalidArgument, match="duration must be finite and > 0"):
        plan(robot, paper_path, paper.PHI0, duration=0.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"b0": 0.0}, "b0 must be finite and > 0"),
        ({"l_e": -1.0}, "l_e must be finite and > 0"),
        ({"l_s": 0.0}, "l_s must be finite and > 0"),
        ({"rho": (0.1, -0.1, 0.1)}, "rho must be finite and > 0"),
        ({"mode": "exact"}, "mode must be one of 'closed_loop', 'incremental'"),
        ({"plan_dt": float("nan")}, "plan_dt must be finite and > 0"),
    ],
)
def test_planner_params_errors(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(PlanningError, match=match):
        PlannerParams(**kwargs)  # type: ignore[arg-type]


def test_params_from_mapping() -> None:
    p = PlannerParams.from_mapping({"b0": 2.0, "rho": [0.1, 0.2, 0.3], "mode": "incremental"})
    assert p.b0 == 2.0 and p.rho == (0.1, 0.2, 0.3) and p.mode == "incremental"
    with pytest.raises(PlanningError, match=r"unknown planner parameter.*'bo'"):
        PlannerParams.from_mapping({"bo": 2.0})


# --- figure -----------------------------------------------------------------------------------


def test_jla_figure_is_a_png(tmp_path, plans: dict[str, JointTrajectory]) -> None:  # type: ignore[no-untyped-def]
    from cdrr_pin.plotting.planning import plot_jla_comparison

    out = plot_jla_comparison(
        plans["paper-closed_loop"],
        plans["paper-free"],
        plans["reach-closed_loop"],
        plans["reach-free"],
        tmp_path / "fig2_jla.png",
    )
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    assert [p.name for p in tmp_path.iterdir()] == ["fig2_jla.png"]  # no temporary file left
