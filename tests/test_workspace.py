"""Capacity margins against pycapacity and a linear programme; the workspace map and its CLI."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from numpy.typing import NDArray
from pycapacity.algorithms import hyper_plane_shift_method
from scipy.optimize import linprog

import cdrr_pin
from cdrr_pin.errors import NonFiniteError, ShapeError, TensionBoundsError, TooFewCables
from cdrr_pin.paper import PHI0
from cdrr_pin.workspace import capacity_margin, capacity_margins, margin_stack

F_MIN, F_MAX = 1.0, 150.0  # [N] the shipped cable sets' bounds


def pycapacity_margin(
    a: NDArray[np.float64],
    f_min: NDArray[np.float64],
    f_max: NDArray[np.float64],
    tau: NDArray[np.float64],
    half_width: NDArray[np.float64] | None = None,
) -> float:
    """min over pycapacity's half-spaces H x ≤ d of (d − Hτ − |H|δ)/‖H‖ (its own SVD normals)."""
    h, d = hyper_plane_shift_method(a, f_min, f_max)
    h = np.asarray(h, dtype=float)
    d = np.asarray(d, dtype=float).ravel()
    gap = d - h @ tau
    if half_width is not None:
        gap = gap - np.abs(h) @ half_width
    return float(np.min(gap / np.linalg.norm(h, axis=1)))


def ray_length(
    a: NDArray[np.float64], f_min: float, f_max: float, tau: NDArray[np.float64], u: np.ndarray
) -> float:
    """Largest t with τ + t u ∈ W, by LP over (F, t): A F − t u = τ, f_min ≤ F ≤ f_max."""
    m = a.shape[1]
    res = linprog(
        c=np.r_[np.zeros(m), -1.0],
        A_eq=np.hstack([a, -u[:, None]]),
        b_eq=tau,
        bounds=[(f_min, f_max)] * m + [(None, None)],
        method="highs",
        options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10},
    )
    assert res.status == 0, res.message
    return float(-res.fun)


def _configs(robot: cdrr_pin.CableRobot, q0: np.ndarray, count: int, spread: float, seed: int):
    rng = np.random.default_rng(seed)
    qs = q0 + rng.uniform(-spread, spread, (count, robot.nq))
    a = np.array([robot.structure_matrix(q) for q in qs])
    g = np.array([robot.gravity(q) for q in qs])
    return qs, a, g


@pytest.fixture(scope="module", params=["paper_robot", "human_arm"])
def arm_stack(request):
    robot = request.getfixturevalue(request.param)
    q0 = PHI0 if robot.nq == 3 else np.array([0.3, -0.2, 0.4, 0.3, -0.8])
    return (request.param, robot, *_configs(robot, q0, 40, 0.8, seed=7))


def test_capacity_margin_agrees_with_pycapacity_on_both_arms(arm_stack) -> None:
    name, robot, _, a_stack, g = arm_stack
    f_min, f_max = robot.tension_bounds
    rng = np.random.default_rng(3)
    signs = set()
    for a, tau in zip(a_stack, g):
        ref = pycapacity_margin(a, f_min, f_max, tau)
        assert capacity_margin(a, f_min, f_max, tau) == pytest.approx(ref, abs=1e-9)
        delta = rng.uniform(0.0, 2.0, robot.nq)
        ref_box = pycapacity_margin(a, f_min, f_max, tau, delta)
        assert capacity_margin(a, f_min, f_max, tau, delta) == pytest.approx(ref_box, abs=1e-9)
        signs.add(bool(ref > 0))
    if name == "paper_robot":
        assert signs == {True, False}, "the sample must hold poses inside and outside W"


@pytest.mark.parametrize(("n", "m"), [(2, 2), (2, 5), (3, 4), (4, 6), (5, 8), (6, 7)])
def test_random_shapes_agree_with_pycapacity(n: int, m: int) -> None:
    rng = np.random.default_rng(n * 100 + m)
    for _ in range(20):
        a = rng.normal(size=(n, m))
        lo = rng.uniform(0.0, 3.0, m)
        hi = lo + rng.uniform(0.5, 10.0, m)
        tau = a @ rng.uniform(lo, hi) * rng.uniform(0.3, 1.7)
        delta = rng.uniform(0.0, 1.0, n)
        assert capacity_margin(a, lo, hi, tau) == pytest.approx(
            pycapacity_margin(a, lo, hi, tau), abs=1e-9
        )
        assert capacity_margin(a, lo, hi, tau, delta) == pytest.approx(
            pycapacity_margin(a, lo, hi, tau, delta), abs=1e-9
        )


def test_stack_gives_the_single_answers(paper_robot) -> None:
    _, a_stack, g = _configs(paper_robot, PHI0, 200, 0.5, seed=11)
    delta = np.array([0.5, 1.0, 0.2])
    stack = capacity_margins(a_stack, F_MIN, F_MAX, g, delta)
    single = [capacity_margin(a, F_MIN, F_MAX, t, delta) for a, t in zip(a_stack, g)]
    np.testing.assert_array_equal(stack, single)


def test_lp_rays_bound_the_margin_and_touch_it_on_the_critical_normal(arm_stack) -> None:
    _, robot, _, a_stack, g = arm_stack
    rng = np.random.default_rng(5)
    ms = margin_stack(a_stack, F_MIN, F_MAX, g)
    inside = np.flatnonzero(ms.capacity_margin > 1e-3)
    assert inside.size >= 5
    for i in inside[:6]:
        a, tau, s = a_stack[i], g[i], ms.capacity_margin[i]
        dirs = rng.normal(size=(60, robot.nq))
        dirs /= np.linalg.norm(dirs, axis=1)[:, None]
        rays = [ray_length(a, F_MIN, F_MAX, tau, u) for u in dirs]
        assert min(rays) >= s - 1e-8
        # along the critical facet normal the ray ends exactly on that facet
        assert ray_length(a, F_MIN, F_MAX, tau, ms.normal[i]) == pytest.approx(s, abs=1e-7)
        # and the LP's minimum over directions is not far above it (60 directions)
        assert min(rays) < s + 0.5 * (max(rays) - s)


def test_box_margin_is_the_worst_corner(paper_robot) -> None:
    _, a_stack, g = _configs(paper_robot, PHI0, 30, 0.3, seed=2)
    delta = np.array([0.7, 0.3, 1.1])
    for a, tau in zip(a_stack, g):
        corners = [
            capacity_margin(a, F_MIN, F_MAX, tau + np.array(sig) * delta)
            for sig in itertools.product((-1.0, 1.0), repeat=3)
        ]
        assert capacity_margin(a, F_MIN, F_MAX, tau, delta) == pytest.approx(
            min(corners), abs=1e-12
        )


def test_closed_forms() -> None:
    # one joint, three cables: W = [f_min·Σa⁻ ... ] = [-2, 1.5] for a = (1, -2, 0.5), F ∈ [0, 1]
    assert capacity_margin([[1.0, -2.0, 0.5]], 0.0, 1.0, [0.2]) == pytest.approx(1.3)
    # identity: W is the unit cube, the margin is the distance to its nearest face
    assert capacity_margin(np.eye(4), 0.0, 1.0, [0.5, 0.5, 0.5, 0.2]) == pytest.approx(0.2)
    assert capacity_margin(np.eye(2), 0.0, 1.0, [1.5, 0.5]) == pytest.approx(-0.5)


def test_rank_deficient_structure_matrix() -> None:
    rng = np.random.default_rng(1)
    a = rng.normal(size=(3, 2)) @ rng.normal(size=(2, 5))  # rank 2
    null = np.linalg.svd(a)[0][:, 2]  # unit normal of range(A)
    f = rng.uniform(1.0, 5.0, 5)
    # a torque the cables give: on the flat set, so no clearance (0, not positive)
    assert capacity_margin(a, 0.0, 6.0, a @ f) == pytest.approx(0.0, abs=1e-12)
    # off the plane by 0.3: the margin is the distance, negative
    assert capacity_margin(a, 0.0, 6.0, a @ f + 0.3 * null) == pytest.approx(-0.3, abs=1e-12)
    # a box δ along x adds its reach out of the plane
    delta = np.array([0.1, 0.0, 0.0])
    expected = -0.3 - 0.1 * abs(null[0])
    assert capacity_margin(a, 0.0, 6.0, a @ f + 0.3 * null, delta) == pytest.approx(expected)
    # in the plane but beyond W: the in-plane facets still count (pycapacity would say 0)
    far = a @ np.full(5, 20.0)
    assert capacity_margin(a, 0.0, 6.0, far) < -1.0
    ms = margin_stack(a[None], 0.0, 6.0, (a @ f + 0.3 * null)[None])
    assert not ms.full_rank[0]
    np.testing.assert_allclose(abs(ms.normal[0] @ null), 1.0)
    # A = 0: W = {0}, the margin is minus the distance of τ from the origin
    assert capacity_margin(np.zeros((3, 4)), 0.0, 1.0, [0.3, 0.4, 0.0]) == pytest.approx(-0.5)


def test_bad_input_names_what_to_change() -> None:
    a = np.ones((3, 4))
    with pytest.raises(TooFewCables, match="at least 4 cables"):
        capacity_margin(np.ones((3, 2)), 0.0, 1.0, np.zeros(3))
    with pytest.raises(TensionBoundsError, match=r"cable 2.*f_max must be >= f_min"):
        capacity_margin(a, [0.0, 0.0, 5.0, 0.0], 1.0, np.zeros(3))
    with pytest.raises(TensionBoundsError, match="cables only pull"):
        capacity_margin(a, -1.0, 1.0, np.zeros(3))
    with pytest.raises(NonFiniteError, match=r"'A'.*NaN"):
        capacity_margin(np.array([[np.nan, 1, 1, 1]] * 3), 0.0, 1.0, np.zeros(3))
    with pytest.raises(NonFiniteError, match="'tau'"):
        capacity_margin(a, 0.0, 1.0, [0.0, np.inf, 0.0])
    with pytest.raises(NonFiniteError, match="'f_max'"):
        capacity_margin(a, 0.0, np.nan, np.zeros(3))
    with pytest.raises(ShapeError, match=r"'tau' must have shape \(3,\)"):
        capacity_margin(a, 0.0, 1.0, np.zeros(4))
    with pytest.raises(ShapeError, match="'f_min'"):
        capacity_margin(a, [0.0, 1.0], 2.0, np.zeros(3))
    with pytest.raises(ShapeError, match=r"'tau'.*one torque per structure matrix"):
        capacity_margins(np.ones((5, 3, 4)), 0.0, 1.0, np.zeros((4, 3)))
    with pytest.raises(ShapeError, match=r"half_width.*non-negative"):
        capacity_margin(a, 0.0, 1.0, np.zeros(3), [-1.0, 0.0, 0.0])


# --- measures, maps and the CLI --------------------------------------------------------------

from cdrr_pin.errors import EmptyGrid, InvalidArgument, ScenarioError, SizeError  # noqa: E402
from cdrr_pin.workspace import RequiredSet, joint_grid, workspace_map  # noqa: E402
from cdrr_pin.workspace.measures import tension_factor  # noqa: E402


def test_map_margins_are_the_capacity_margins_of_gravity(paper_robot) -> None:
    wmap = workspace_map(paper_robot, grid=4, chunk=7)
    assert wmap.grid_shape == (4, 4, 4) and len(wmap) == 64
    lo, hi = paper_robot.lower_limits, paper_robot.upper_limits
    np.testing.assert_allclose(wmap.q.min(axis=0), lo)
    np.testing.assert_allclose(wmap.q.max(axis=0), hi)
    a = np.array([paper_robot.structure_matrix(q) for q in wmap.q])
    g = np.array([paper_robot.gravity(q) for q in wmap.q])
    np.testing.assert_allclose(
        wmap.capacity_margin, capacity_margins(a, F_MIN, F_MAX, g), atol=1e-12
    )
    np.testing.assert_allclose(wmap.hand, [paper_robot.hand_position(q) for q in wmap.q])
    s = np.linalg.svd(a, compute_uv=False)
    np.testing.assert_allclose(wmap.sigma_min, s[:, -1], rtol=1e-12)
    np.testing.assert_allclose(wmap.condition, s[:, 0] / s[:, -1], rtol=1e-10)
    # a positive margin needs a full-dimensional W, so A of full rank (not wrench closure:
    # a pointed cone of cable torques can hold gravity with clearance)
    assert np.all(wmap.full_rank[wmap.capacity_margin > 0]) and np.all(
        wmap.sigma_min[wmap.capacity_margin > 0] > 0
    )
    assert (wmap.capacity_margin > 0).any() and (wmap.capacity_margin < 0).any()
    one = workspace_map(paper_robot, configurations=wmap.q, chunk=1000)
    np.testing.assert_array_equal(one.capacity_margin, wmap.capacity_margin)


def test_hand_force_box_is_its_worst_corner(human_arm) -> None:
    q = np.array([[0.3, -0.2, 0.4, 0.3, -0.8], [0.5, 0.3, 0.0, 0.9, 0.2]])
    box = (3.0, 1.0, 2.0)
    wmap = workspace_map(human_arm, configurations=q, required=RequiredSet(True, None, box))
    f_min, f_max = human_arm.tension_bounds
    for i, qi in enumerate(q):
        a, g, jac = (
            human_arm.structure_matrix(qi),
            human_arm.gravity(qi),
            human_arm.hand_jacobian(qi),
        )
        corners = [
            capacity_margin(a, f_min, f_max, g + jac.T @ (np.array(sig) * box))
            for sig in itertools.product((-1.0, 1.0), repeat=3)
        ]
        assert wmap.capacity_margin[i] == pytest.approx(min(corners), abs=1e-12)


def test_tension_factor_one_and_many_redundant_cables() -> None:
    xi = np.array([[0.2], [0.4], [0.8]]) / np.linalg.norm([0.2, 0.4, 0.8])
    assert tension_factor(xi) == pytest.approx(0.25)
    assert tension_factor(np.array([[0.5], [-0.5], [0.7]])) == 0.0
    # two redundant cables: ker A = span{(1,0,1,1), (0,1,1,2)}: F = (a, b, a+b, a+2b); with
    # a = t b the ratio min/max is min(t, 1)/(t + 2), largest (1/3) at t = 1
    basis = np.linalg.qr(np.array([[1.0, 0, 1, 1], [0, 1, 1, 2]]).T)[0]
    assert tension_factor(basis) == pytest.approx(1.0 / 3.0)
    rng = np.random.default_rng(0)
    basis = np.linalg.qr(rng.uniform(0.2, 1.0, (6, 2)))[0]
    tf = tension_factor(basis)
    samples = rng.normal(size=(20000, 2)) @ basis.T
    ok = samples[(samples > 0).all(axis=1)]
    brute = (ok.min(axis=1) / ok.max(axis=1)).max()
    assert brute <= tf + 1e-9 and tf - brute < 0.02


def test_empty_and_inverted_grids_are_named(paper_robot) -> None:
    with pytest.raises(EmptyGrid, match="at least 1 point per joint"):
        workspace_map(paper_robot, grid=0)
    with pytest.raises(EmptyGrid, match="no configuration"):
        workspace_map(paper_robot, configurations=np.zeros((0, 3)))
    with pytest.raises(EmptyGrid, match="swap them"):
        joint_grid([0.0, 1.0], [1.0, 0.5], 3)
    # a grid that cannot fit is refused before anything is allocated, with its size
    with pytest.raises(SizeError, match=r"1000 x 1000 x 1000 points: would need 1e\+09"):
        workspace_map(paper_robot, grid=1000)
    with pytest.raises(InvalidArgument, match="either configurations or grid"):
        workspace_map(paper_robot)
    with pytest.raises(ShapeError, match=r"\(k, 3\)"):
        workspace_map(paper_robot, configurations=np.zeros((4, 2)))
    with pytest.raises(InvalidArgument, match="torque_box has 2"):
        workspace_map(paper_robot, grid=2, required=RequiredSet(True, (1.0, 2.0)))


def test_map_through_a_local_executor_gives_the_same_numbers(paper_robot) -> None:
    from cdrr_pin.sweep.executor import LocalExecutor

    here = workspace_map(paper_robot, grid=3, chunk=10)
    seen = []
    with LocalExecutor(workers=1) as ex:
        there = workspace_map(
            paper_robot, grid=3, chunk=10, executor=ex, progress=lambda d, t: seen.append(d)
        )
    np.testing.assert_array_equal(here.capacity_margin, there.capacity_margin)
    np.testing.assert_array_equal(here.q, there.q)
    assert sorted(seen) == [10, 20, 27]


def test_an_interrupt_during_a_map_cancels_its_chunks_and_leaves_the_executor(
    paper_robot,
) -> None:
    from fake_executor import FakeExecutor

    calls: list[int] = []

    def progress(done: int, total: int) -> None:
        calls.append(done)
        if len(calls) == 2:  # as the second of the three chunks comes back
            raise KeyboardInterrupt

    ex = FakeExecutor(slots=1)
    with pytest.raises(KeyboardInterrupt):
        workspace_map(paper_robot, grid=3, chunk=10, executor=ex, progress=progress)
    assert len(calls) == 2 and len(ex.handles) == 3  # all submitted at once
    assert not ex.abandoned and not ex.closed  # the caller's: it closes it
    assert ex.cancelled == ex.handles[2:]  # the third chunk, not handed back


def test_a_failing_chunk_leaves_the_callers_executor_usable(paper_robot, monkeypatch) -> None:
    """An exception in a chunk abandoned the caller's executor (a LocalExecutor's workers
    killed, the executor closed): the next map on it failed. Now the chunks not handed back
    are cancelled and the executor runs the next map."""
    from fake_executor import FakeExecutor

    from cdrr_pin.workspace import maps

    here = workspace_map(paper_robot, grid=3, chunk=10)
    real = maps.evaluate
    failing = [True]

    def evaluate(robot, qs, required, measures_too):
        if failing[0] and qs.shape[0] < 10:  # the last chunk: 27 = 10 + 10 + 7
            raise ValueError("chunk of 7 failed")
        return real(robot, qs, required, measures_too)

    monkeypatch.setattr(maps, "evaluate", evaluate)
    ex = FakeExecutor(slots=2)
    with pytest.raises(ValueError, match="chunk of 7 failed"):
        workspace_map(paper_robot, grid=3, chunk=10, executor=ex)
    assert not ex.abandoned and not ex.closed
    failing[0] = False
    again = workspace_map(paper_robot, grid=3, chunk=10, executor=ex)
    np.testing.assert_array_equal(again.capacity_margin, here.capacity_margin)
    np.testing.assert_array_equal(again.q, here.q)


def test_workspace_cli_writes_maps_and_figures(tmp_path, capsys) -> None:
    from cdrr_pin.cli import main
    from cdrr_pin.paper.scenario import paper_scenario_path

    out = tmp_path / "ws"
    code = main(
        ["workspace", str(paper_scenario_path()), "--grid", "3", "--out", str(out),
         "--slice-points", "5", "--no-path"]
    )  # fmt: skip
    assert code == 0
    captured = capsys.readouterr()
    assert "27 configurations" in captured.out
    assert "workspace paper" in captured.err  # the progress display
    for name in ("workspace.npz", "workspace_slices.png", "workspace_hand.png"):
        assert (out / name).stat().st_size > 0
    data = np.load(out / "workspace.npz")
    assert data["capacity_margin"].shape == (27,) and list(data["grid_shape"]) == [3, 3, 3]
    robot = cdrr_pin.load_robot()
    q = data["q"][13]
    expect = capacity_margin(robot.structure_matrix(q), F_MIN, F_MAX, robot.gravity(q))
    assert data["capacity_margin"][13] == pytest.approx(expect, abs=1e-12)
    assert not list(out.glob(".*.tmp"))


def test_workspace_table_errors_name_the_key(tmp_path) -> None:
    from cdrr_pin.workspace.config import load_workspace_spec

    path = tmp_path / "s.toml"
    path.write_text("[workspace]\ngrid = 0\n")
    with pytest.raises(ScenarioError, match=r"workspace\.grid.*integer >= 1"):
        load_workspace_spec(path)
    path.write_text("[workspace]\nslices = [[0, 0]]\n")
    with pytest.raises(ScenarioError, match=r"workspace\.slices"):
        load_workspace_spec(path, nq=3)
    path.write_text("[workspace]\ntorque_box = [1.0, -2.0]\n")
    with pytest.raises(ScenarioError, match=r"workspace\.torque_box.*>= 0"):
        load_workspace_spec(path)
    path.write_text("[workspace]\ncolour = 1\n")
    with pytest.raises(ScenarioError, match="unknown key"):
        load_workspace_spec(path)


def test_map_through_a_dask_cluster_gives_the_same_numbers(paper_robot) -> None:
    distributed = pytest.importorskip("distributed")
    from cdrr_pin.sweep.executor import DaskExecutor

    here = workspace_map(paper_robot, grid=3, chunk=10, measures_too=False)
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=2) as client:
        with DaskExecutor(client=client) as ex:
            there = workspace_map(paper_robot, grid=3, chunk=10, executor=ex, measures_too=False)
    np.testing.assert_array_equal(here.capacity_margin, there.capacity_margin)


def test_tiny_and_huge_magnitudes_scale_the_margin_exactly() -> None:
    rng = np.random.default_rng(9)
    a = rng.normal(size=(4, 6))
    tau = a @ rng.uniform(0.2, 0.8, 6)
    ref = capacity_margin(a, 0.0, 1.0, tau)
    for scale in (1e-300, 1e-150, 1e150, 1e300):
        got = capacity_margin(a * scale, 0.0, 1.0, tau * scale)
        assert got / scale == pytest.approx(ref, rel=1e-12)
    with pytest.raises(InvalidArgument, match="overflowed"):
        capacity_margin(a * 1e300, 0.0, 1e300, tau)
    # a zero column is no cable at all: the margin is that of the other five
    a0 = a.copy()
    a0[:, 2] = 0.0
    assert capacity_margin(a0, 0.0, 1.0, tau) == pytest.approx(
        pycapacity_margin(np.delete(a, 2, axis=1), np.zeros(5), np.ones(5), tau), abs=1e-9
    )
