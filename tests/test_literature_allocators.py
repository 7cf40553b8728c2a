"""The literature's tension distributions, each against a hand-worked case or an independent
computation (brute-force polygon vertices, the exact QP optimum by face enumeration), their
continuity as each paper claims, and the infeasible and rank-deficient cases.

Hand-worked one-joint cases (τ = A F, bounds [0, 10] N, so f_m = (5, 5, 5) N):

- A = [1 2 −1], τ = 28: A f_m = 10 and A⁺ = (1, 2, −1)/6, so the closed form is
  F = 5 + 18/6·(1, 2, −1) = (8, 11, 2): cable 2 is over its bound although F = (10, 9, 0) gives
  τ. The improved closed form pins cable 2 at 10; cables 1 and 3 then share τ' = 28 − 20 = 8
  with A' = [1 −1]: F' = 5 + 8/2·(1, −1) = (9, 1), so F = (9, 10, 1) after one round.
- Same A, τ = 20: F_p = A⁺τ = 20/6·(1, 2, −1) has cable 3 at −10/3 N; the closed form
  F_c = 5 + 10/6·(1, 2, −1) is admissible; the segment F_p + s(F_c − F_p) with
  F_c − F_p = (10/3, 5/3, 20/3) reaches F_3 = 0 at s = 1/2: the puncture point (5, 7.5, 0).
- A = [1 1 1], τ = 15, lo = (0, 0, 6), hi = 10: the polygon is the trapezoid with vertices
  (9, 0, 6), (0, 9, 6), (0, 5, 10), (5, 0, 10). Its centroid lies on F_1 = F_2, at the fraction
  (a + 2b)/(3(a + b)) = 19/42 of the height from the side of length a = 9√2 to the side of
  length b = 5√2: F_3 = 6 + 4·19/42, F_1 = F_2 = (15 − F_3)/2. The minimum-norm point pins
  cable 3 at 6 and splits the rest: (4.5, 4.5, 6).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from allocation_problems import brute_force_qp, multi_redundant
from scipy.spatial import ConvexHull

from cdrr_pin import paper
from cdrr_pin.allocation import (
    LITERATURE_ALLOCATORS,
    ClosedFormAllocator,
    DykstraAllocator,
    FeasiblePolygonAllocator,
    ImprovedClosedFormAllocator,
    PunctureAllocator,
    TensionBox,
    installed_backends,
    make_allocator,
)
from cdrr_pin.allocation.polygon import feasible_polygon, null_space_frame
from cdrr_pin.allocation.result import MAX_STRUCTURE
from cdrr_pin.errors import InfeasibleTorque, InvalidArgument, UnsupportedRedundancy

A_123 = np.array([[1.0, 2.0, -1.0]])


def _all(lo, hi, m_minus_n):
    """One of each literature allocator (the polygon only with two redundant cables)."""
    out = [
        ClosedFormAllocator(lo, hi),
        ImprovedClosedFormAllocator(lo, hi),
        PunctureAllocator(lo, hi),
        DykstraAllocator(lo, hi),
    ]
    if m_minus_n == 2:
        out += [
            FeasiblePolygonAllocator(lo, hi),
            FeasiblePolygonAllocator(lo, hi, objective="min_norm"),
        ]
    return out


# --- hand-worked examples ----------------------------------------------------------------------


def test_closed_form_hand_worked_and_its_honest_failure():
    a = ClosedFormAllocator(0.0, 10.0)
    ok = a.solve(A_123, np.array([14.0]))  # 5 + 4/6·(1, 2, −1)
    np.testing.assert_allclose(ok.tensions, 5 + 4 / 6 * np.array([1, 2, -1]), atol=1e-12)
    assert ok.status == "optimal" and ok.ok
    bad = a.solve(A_123, np.array([28.0]))  # (8, 11, 2): cable 2 over 10 N
    assert bad.status == "infeasible" and not bad.ok
    np.testing.assert_allclose(bad.tensions, [8.0, 10.0, 2.0], atol=1e-12)  # clipped
    assert bad.residual == pytest.approx(2.0, abs=1e-12)  # 8 + 20 − 2 = 26, not 28
    # ... although admissible tensions exist (the failure is the method's, not the problem's)
    assert brute_force_qp(A_123, np.array([28.0]), np.zeros(3), np.full(3, 10.0)) is not None


def test_improved_closed_form_hand_worked():
    alloc = ImprovedClosedFormAllocator(0.0, 10.0).solve(A_123, np.array([28.0]))
    np.testing.assert_allclose(alloc.tensions, [9.0, 10.0, 1.0], atol=1e-12)
    assert alloc.status == "optimal" and alloc.ok and alloc.iterations == 1


def test_puncture_hand_worked():
    alloc = PunctureAllocator(0.0, 10.0).solve(A_123, np.array([20.0]))
    np.testing.assert_allclose(alloc.tensions, [5.0, 7.5, 0.0], atol=1e-12)
    assert alloc.status == "optimal" and alloc.iterations == 1
    # A⁺τ admissible: it is the answer itself
    inside = PunctureAllocator(0.0, 10.0).solve(np.array([[1.0, 1.0, 1.0]]), np.array([6.0]))
    np.testing.assert_allclose(inside.tensions, [2.0, 2.0, 2.0], atol=1e-12)
    assert inside.iterations == 0


def test_polygon_hand_worked_trapezoid():
    A, tau = np.array([[1.0, 1.0, 1.0]]), np.array([15.0])
    lo, hi = np.array([0.0, 0.0, 6.0]), np.full(3, 10.0)
    f3 = 6.0 + 4.0 * 19.0 / 42.0
    cen = FeasiblePolygonAllocator(lo, hi).solve(A, tau)
    np.testing.assert_allclose(cen.tensions, [(15 - f3) / 2, (15 - f3) / 2, f3], atol=1e-12)
    assert cen.status == "optimal" and cen.iterations == 4  # four vertices
    mn = FeasiblePolygonAllocator(lo, hi, objective="min_norm").solve(A, tau)
    np.testing.assert_allclose(mn.tensions, [4.5, 4.5, 6.0], atol=1e-12)
    Fp, N, _ = null_space_frame(A, tau)
    verts = Fp + feasible_polygon(Fp, N, lo, hi) @ N.T
    expected = np.array([[9, 0, 6], [0, 9, 6], [0, 5, 10], [5, 0, 10]], dtype=float)
    for v in expected:
        assert np.abs(verts - v).max(axis=1).min() < 1e-12, v


# --- independent computations ------------------------------------------------------------------


def brute_force_vertices(A, tau, lo, hi):
    """Every admissible F with A F = τ and two cables at a bound (m = n + 2), by direct solve."""
    m = A.shape[1]
    out = []
    for i, j in itertools.combinations(range(m), 2):
        for bi, bj in itertools.product((lo, hi), repeat=2):
            rows = np.zeros((2, m))
            rows[0, i] = rows[1, j] = 1.0
            M = np.vstack([A, rows])
            if abs(np.linalg.det(M)) < 1e-12:
                continue
            F = np.linalg.solve(M, np.concatenate([tau, [bi[i], bj[j]]]))
            if (F >= lo - 1e-9).all() and (F <= hi + 1e-9).all():
                out.append(F)
    return np.array(out).reshape(-1, m)


def robot_cases(robot, q0, count, seed, spread=0.25, noise=0.5):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = q0 + rng.uniform(-spread, spread, robot.nq)
        yield robot.structure_matrix(q), robot.gravity(q) + rng.normal(0, noise, robot.nq)


@pytest.mark.parametrize("which", ["five_cable_arm", "human_arm"])
def test_polygon_against_brute_force_vertices_and_exact_qp(which, request):
    robot = request.getfixturevalue(which)
    q0 = paper.PHI0 if which == "five_cable_arm" else np.zeros(robot.nq)
    lo, hi = robot.tension_bounds
    cen = FeasiblePolygonAllocator(lo, hi)
    mn = FeasiblePolygonAllocator(lo, hi, objective="min_norm")
    checked = 0
    for A, tau in robot_cases(robot, q0, 12, seed=3, spread=0.1, noise=0.1):
        verts = brute_force_vertices(A, tau, lo, hi)
        a = cen.solve(A, tau)
        if verts.shape[0] < 3:
            assert a.status == "infeasible" or verts.shape[0] > 0
            continue
        Fp, N, _ = null_space_frame(A, tau)
        poly = Fp + feasible_polygon(Fp, N, lo, hi) @ N.T
        # the same vertex set, both ways
        for v in verts:
            assert np.abs(poly - v).max(axis=1).min() < 1e-7
        for v in poly:
            assert np.abs(verts - v).max(axis=1).min() < 1e-7
        # centroid: scipy's convex hull of the brute-force vertices, by a triangle fan
        lam = (verts - Fp) @ N
        hull = ConvexHull(lam)
        ring = lam[hull.vertices]
        tri = [(ring[0], ring[k], ring[k + 1]) for k in range(1, len(ring) - 1)]
        cross = lambda u, v: u[0] * v[1] - u[1] * v[0]  # noqa: E731
        areas = np.array([0.5 * abs(cross(b - a_, c - a_)) for a_, b, c in tri])
        cents = np.array([(a_ + b + c) / 3 for a_, b, c in tri])
        centroid = Fp + N @ (areas @ cents / areas.sum())
        assert a.status == "optimal"
        np.testing.assert_allclose(a.tensions, centroid, atol=1e-7)
        # min-norm point: the exact QP optimum by face enumeration (3^m faces)
        if robot.ncables <= 7:
            exact = brute_force_qp(A, tau, lo, hi)
            np.testing.assert_allclose(mn.solve(A, tau).tensions, exact, atol=1e-7)
        checked += 1
    assert checked >= 6


def test_closed_form_is_the_mid_reference_optimum_when_admissible(paper_robot):
    lo, hi = paper_robot.tension_bounds
    a = ClosedFormAllocator(lo, hi)
    fm = 0.5 * (lo + hi)
    for A, tau in robot_cases(paper_robot, paper.PHI0, 10, seed=4):
        alloc = a.solve(A, tau)
        assert alloc.status == "optimal"
        exact = brute_force_qp(A, tau, lo, hi, c=fm)
        np.testing.assert_allclose(alloc.tensions, exact, atol=1e-8)


def test_puncture_is_the_min_norm_optimum_with_one_redundant_cable(paper_robot):
    """With m = n + 1 the segment runs along the null vector from λ = 0 to the admissible
    interval, so its entry point is the admissible λ nearest 0: the minimum-norm optimum."""
    lo, hi = paper_robot.tension_bounds
    a = PunctureAllocator(lo, hi)
    for A, tau in robot_cases(paper_robot, paper.PHI0, 10, seed=5):
        alloc = a.solve(A, tau)
        assert alloc.status == "optimal"
        np.testing.assert_allclose(alloc.tensions, brute_force_qp(A, tau, lo, hi), atol=1e-8)


def test_improved_closed_form_rounds_and_admissible_answers():
    problems = multi_redundant(30, seed=6)
    for p in problems:
        n, m = p.A.shape
        alloc = ImprovedClosedFormAllocator(p.lo, p.hi).solve(p.A, p.tau)
        assert alloc.iterations <= m - n
        assert (alloc.tensions >= p.lo).all() and (alloc.tensions <= p.hi).all()
        if alloc.status == "optimal":
            assert alloc.ok
        first = ClosedFormAllocator(p.lo, p.hi).solve(p.A, p.tau)
        if first.status == "optimal":  # round 0 is the closed form
            assert alloc.iterations == 0
            np.testing.assert_allclose(alloc.tensions, first.tensions, atol=1e-12)


@pytest.mark.parametrize("reference", [None, "mid"])
def test_dykstra_converges_to_the_exact_optimum(reference):
    for p in multi_redundant(10, seed=7):
        if p.A.shape[1] > 7:
            continue
        w = np.linspace(1.0, 2.0, p.A.shape[1])
        a = DykstraAllocator(
            TensionBox(p.lo, p.hi, weights=w, reference=reference), tol=1e-11, max_iter=50000
        )
        alloc = a.solve(p.A, p.tau)
        c = 0.5 * (p.lo + p.hi) if reference == "mid" else None
        exact = brute_force_qp(p.A, p.tau, p.lo, p.hi, h=w**2, c=c)
        assert alloc.status == "optimal", alloc
        np.testing.assert_allclose(alloc.tensions, exact, atol=1e-6)


def test_dykstra_iteration_cap_and_loose_tolerance():
    A, tau = A_123, np.array([20.0])
    capped = DykstraAllocator(0.0, 10.0, max_iter=2).solve(A, tau)
    assert capped.iterations == 2 and capped.status == "infeasible"
    loose = DykstraAllocator(0.0, 10.0, tol=1e-3).solve(A, tau)
    assert loose.status in ("inaccurate", "optimal")
    assert loose.residual <= 1e-3 * 21 and loose.iterations < 1000


# --- continuity along a smooth motion ----------------------------------------------------------


def max_step(alloc, As, taus):
    F = np.array([alloc.solve(A, t).tensions for A, t in zip(As, taus, strict=True)])
    return float(np.abs(np.diff(F, axis=0)).max())


def smooth_motion(robot, q0, count):
    t = np.linspace(0.0, 1.0, count)
    qs = q0 + 0.15 * np.sin(np.outer(t, np.arange(1, robot.nq + 1) * 0.9))
    return [robot.structure_matrix(q) for q in qs], [robot.gravity(q) for q in qs]


@pytest.mark.parametrize(
    "make",
    [
        ClosedFormAllocator,
        PunctureAllocator,
        DykstraAllocator,
        FeasiblePolygonAllocator,
        lambda lo, hi: FeasiblePolygonAllocator(lo, hi, objective="min_norm"),
    ],
    ids=["closed-form", "puncture", "dykstra", "polygon-centroid", "polygon-min-norm"],
)
def test_continuous_methods_halve_their_step_with_the_sampling_step(make, five_cable_arm):
    """Lipschitz along the motion: halving the sampling step halves the largest tension step."""
    lo, hi = five_cable_arm.tension_bounds
    coarse = smooth_motion(five_cable_arm, paper.PHI0, 101)
    fine = smooth_motion(five_cable_arm, paper.PHI0, 201)
    a = make(lo, hi)
    for A, t in zip(*fine, strict=True):
        assert a.solve(A, t).status == "optimal"
    s1, s2 = max_step(a, *coarse), max_step(a, *fine)
    assert s1 > 1e-3
    assert s2 <= 0.6 * s1, (s1, s2)


def test_improved_closed_form_jumps_between_arbitrarily_close_torques():
    """Pinning is a discrete choice: bisecting a tension step down to torques 1e-12 apart
    leaves a step of more than 1 N, with both answers admissible (a 2×4 case found by search).
    Every continuous method, on the same bracket, shrinks to nothing."""
    A = np.array([[-0.4, 1.3, -1.0, -1.9], [-0.6, -1.8, -1.1, -1.1]])
    d = np.array([-0.5, -0.6])  # τ(t) = t·d [N·m]

    def bisected_step(alloc):
        lo, hi = 3.05, 3.10
        f = lambda t: alloc.solve(A, t * d)  # noqa: E731
        for _ in range(45):
            mid = 0.5 * (lo + hi)
            left = np.abs(f(mid).tensions - f(lo).tensions).max()
            right = np.abs(f(hi).tensions - f(mid).tensions).max()
            lo, hi = (lo, mid) if left >= right else (mid, hi)
        a, b = f(lo), f(hi)
        assert a.ok and b.ok
        return float(np.abs(a.tensions - b.tensions).max())

    assert bisected_step(ImprovedClosedFormAllocator(0.0, 10.0)) > 1.0
    for alloc in (
        FeasiblePolygonAllocator(0.0, 10.0),
        FeasiblePolygonAllocator(0.0, 10.0, objective="min_norm"),
        DykstraAllocator(0.0, 10.0, tol=1e-12),
    ):
        assert bisected_step(alloc) < 1e-6, alloc.name


# --- infeasible and rank-deficient -------------------------------------------------------------


@pytest.mark.parametrize("m_minus_n", [1, 2])
def test_infeasible_torque_is_reported_with_bounded_tensions(m_minus_n):
    A = np.array([[1.0, 2.0, -1.0][: 1 + m_minus_n]])
    tau = np.array([50.0])  # more than the 10·(1 + 2) = 30 N·m the cables can give
    for a in _all(0.0, 10.0, m_minus_n):
        alloc = a.solve(A, tau)
        assert alloc.status == "infeasible", a.name
        assert not alloc.ok and alloc.residual > 1.0
        assert np.isfinite(alloc.tensions).all()
        assert (alloc.tensions >= 0).all() and (alloc.tensions <= 10).all()


def test_strict_raises_when_the_method_fails():
    with pytest.raises(InfeasibleTorque, match="no tensions within the bounds"):
        ClosedFormAllocator(0.0, 10.0, strict=True).solve(A_123, np.array([28.0]))


def test_rank_deficient_structure_matrix():
    """Rows 1 and 2 of A are equal (rank 2 of 3): τ in the range is allocated by the
    pseudo-inverse methods; τ outside it (τ₁ ≠ τ₂) is reported infeasible, never NaN."""
    rng = np.random.default_rng(8)
    B = np.abs(rng.normal(size=(2, 5))) * np.array([[1, 1, -1, 1, -1], [1, -1, 1, 1, -1]])
    A = np.vstack([B[0], B[0], B[1]])
    F_true = rng.uniform(3.0, 7.0, 5)
    tau = A @ F_true
    for a in _all(0.0, 10.0, 2):
        alloc = a.solve(A, tau)
        assert np.isfinite(alloc.tensions).all()
        if isinstance(a, FeasiblePolygonAllocator):  # null space 3-D: outside the method
            assert alloc.status == "infeasible"
        else:
            assert alloc.status == "optimal" and alloc.ok, a.name
        off = a.solve(A, tau + np.array([0.0, 1.0, 0.0]))
        assert off.status == "infeasible" and off.residual > 0.5, a.name


# --- bad input ---------------------------------------------------------------------------------


def test_bad_options():
    with pytest.raises(InvalidArgument, match="finite upper bounds"):
        ClosedFormAllocator(1.0, np.inf)
    with pytest.raises(InvalidArgument, match="finite upper bounds"):
        FeasiblePolygonAllocator(1.0, [10, 10, np.inf])
    with pytest.raises(InvalidArgument, match="objective must be one of"):
        FeasiblePolygonAllocator(1.0, 10.0, objective="vertex")
    with pytest.raises(InvalidArgument, match="max_iter"):
        DykstraAllocator(1.0, 10.0, max_iter=0)
    with pytest.raises(InvalidArgument, match="tol must be"):
        DykstraAllocator(1.0, 10.0, tol=float("nan"))
    with pytest.raises(UnsupportedRedundancy, match=r"m = n \+ 2"):
        FeasiblePolygonAllocator(1.0, 10.0).solve(np.ones((3, 4)), np.ones(3))


def test_registry_names():
    for name, cls in LITERATURE_ALLOCATORS.items():
        assert isinstance(make_allocator(name, 1.0, 10.0), cls)
    a = make_allocator("polygon", 1.0, 10.0, objective="min_norm")
    assert a.name == "polygon:min_norm"


# --- the qpsolvers backends as named baselines -------------------------------------------------


@pytest.mark.parametrize("backend", ["daqp", "quadprog", "proxqp", "clarabel", "osqp"])
@pytest.mark.filterwarnings("error::qpsolvers.warnings.SparseConversionWarning")
def test_qpsolvers_backends_as_baselines(backend, paper_robot):
    """Each backend's answers against a brute-force QP; a sparse-only backend (Clarabel,
    OSQP) is given sparse matrices (qpsolvers warns when it has to convert them)."""
    if backend not in installed_backends():
        pytest.skip(f"{backend} is not installed (pip install 'cdrr-pin[bench]')")
    lo, hi = paper_robot.tension_bounds
    a = make_allocator(f"qpsolvers:{backend}", lo, hi)
    for A, tau in robot_cases(paper_robot, paper.PHI0, 5, seed=9):
        alloc = a.solve(A, tau)
        exact = brute_force_qp(A, tau, lo, hi)
        # certified answers are exact; the others are flagged (interior-point and ADMM
        # backends at their default tolerances are ~1e-4 N off)
        if alloc.status == "optimal":
            np.testing.assert_allclose(alloc.tensions, exact, atol=1e-8)
        else:
            assert alloc.status == "inaccurate"
            np.testing.assert_allclose(alloc.tensions, exact, atol=1e-2)
    far = a.solve(A, tau * 1e3)
    assert far.status == "infeasible" and far.residual > 1.0


@pytest.mark.parametrize("scale", [1e-200, 1e200, 0.0])
@pytest.mark.filterwarnings("error:overflow:RuntimeWarning")
@pytest.mark.filterwarnings("error:invalid value:RuntimeWarning")
@pytest.mark.filterwarnings("error:divide by zero:RuntimeWarning")
def test_extreme_structure_matrices_give_finite_answers(scale):
    """Huge, tiny or zero entries: no exception from deep inside numpy, no NaN and no numpy
    warning (overflow, invalid value, division by zero: errors here); a zero A with a non-zero
    τ cannot be allocated; entries beyond the engine's limit on lever arms are a named error
    that names the entry."""
    A = scale * np.random.default_rng(10).normal(size=(3, 5))
    for a in _all(1.0, 150.0, 2):
        if scale > MAX_STRUCTURE:
            with pytest.raises(InvalidArgument, match=r"entry A\(0, 0\) .* is beyond"):
                a.solve(A, np.ones(3))
            continue
        alloc = a.solve(A, np.ones(3))
        assert np.isfinite(alloc.tensions).all(), a.name
        assert (alloc.tensions >= 1.0).all() and (alloc.tensions <= 150.0).all()
        if scale == 0.0:
            assert alloc.status == "infeasible"


def test_rate_limit_narrows_the_box_of_every_method():
    """With max_rate·dt = 0.5 N the second answer stays within 0.5 N of the first (or the
    method reports that it could not)."""
    A = np.array([[1.0, 1.0, -1.0, 0.5]])
    for a in (
        ClosedFormAllocator(TensionBox(0.0, 10.0, max_rate=0.5, dt=1.0)),
        ImprovedClosedFormAllocator(TensionBox(0.0, 10.0, max_rate=0.5, dt=1.0)),
        PunctureAllocator(TensionBox(0.0, 10.0, max_rate=0.5, dt=1.0)),
        DykstraAllocator(TensionBox(0.0, 10.0, max_rate=0.5, dt=1.0)),
    ):
        first = a.solve(A, np.array([3.0])).tensions
        second = a.solve(A, np.array([6.0]))
        assert np.abs(second.tensions - first).max() <= 0.5 + 1e-12, a.name
        if second.status == "optimal":
            assert second.ok
        jump = a.solve(A, np.array([30.0]))  # needs far more than 0.5 N per cable
        assert jump.status == "infeasible", a.name
