"""Pinocchio's dynamics of the paper's arm against the paper's closed form (Appendix A1-A18)."""

from __future__ import annotations

import numpy as np
import pytest

import cdrr_pin
from cdrr_pin import paper

N_SAMPLES = 500


def _samples(seed: int, n: int = N_SAMPLES):
    """Configurations inside and far outside Table II, and velocities/accelerations/torques."""
    rng = np.random.default_rng(seed)
    for k in range(n):
        if k % 2:
            q = rng.uniform(paper.JOINT_LIMITS[:, 0], paper.JOINT_LIMITS[:, 1])
        else:
            q = rng.uniform(-2 * np.pi, 3 * np.pi, 3)
        yield q, rng.normal(0.0, 3.0, 3), rng.normal(0.0, 10.0, 3), rng.normal(0.0, 5.0, 3)


def test_mass_gravity_coriolis_match_closed_form(paper_robot):
    worst = dict.fromkeys(("M", "G", "C", "Cv", "B", "rnea"), 0.0)
    for q, v, a, _ in _samples(1):
        c = paper_robot.coriolis_matrix(q, v)
        worst["M"] = max(worst["M"], np.abs(paper_robot.mass_matrix(q) - paper.M(q)).max())
        worst["G"] = max(worst["G"], np.abs(paper_robot.gravity(q) - paper.G(q)).max())
        worst["C"] = max(worst["C"], np.abs(c - paper.C(q, v)).max())
        worst["Cv"] = max(worst["Cv"], np.abs(c @ v - paper.B(q, v)).max())
        worst["B"] = max(worst["B"], np.abs(paper.C(q, v) @ v - paper.B(q, v)).max())
        rnea = paper_robot.inverse_dynamics(q, v, a)
        worst["rnea"] = max(worst["rnea"], np.abs(rnea - paper.inverse_dynamics(q, v, a)).max())
    for name, err in worst.items():
        assert err <= 1e-10, f"{name}: max abs difference {err:.3e}"


def test_mdot_minus_2c_is_skew_symmetric(paper_robot):
    h = 1e-6
    worst = 0.0
    for q, v, _, _ in _samples(2, 200):
        mdot = (paper_robot.mass_matrix(q + h * v) - paper_robot.mass_matrix(q - h * v)) / (2 * h)
        n = mdot - 2 * paper_robot.coriolis_matrix(q, v)
        worst = max(worst, np.abs(n + n.T).max())
    assert worst <= 1e-6


def test_forward_dynamics_inverts_inverse_dynamics(paper_robot):
    # Tolerance relative to |q̈|: with the arm near vertical M is nearly singular (the rods have no
    # inertia about their own axis) and q̈ reaches 1e4 rad/s², so 1e-9 absolute is 1e-13 relative.
    for q, v, _, tau in _samples(3, 300):
        qdd = paper_robot.forward_dynamics(q, v, tau)
        expected = np.linalg.solve(paper.M(q), tau - paper.B(q, v) - paper.G(q))
        assert np.abs(qdd - expected).max() <= 1e-9 * (1.0 + np.abs(expected).max())
        assert np.abs(paper_robot.inverse_dynamics(q, v, qdd) - tau).max() <= 1e-9 * (
            1.0 + np.abs(qdd).max()
        )


def test_hand_position_and_jacobian(paper_robot):
    h = 1e-6
    for q, _, _, _ in _samples(4, 200):
        assert np.abs(paper_robot.hand_position(q) - paper.hand_position(q)).max() <= 1e-12
        jac = paper_robot.hand_jacobian(q)
        fd = np.column_stack(
            [
                (paper.hand_position(q + h * e) - paper.hand_position(q - h * e)) / (2 * h)
                for e in np.eye(3)
            ]
        )
        assert jac.shape == (3, 3)
        assert np.abs(jac - fd).max() <= 1e-7


def test_values_at_phi0_match_the_design_notes(paper_robot):
    # docs/model.md gives these (computed from the convention before this code existed).
    np.testing.assert_allclose(
        paper_robot.hand_position(paper.PHI0), [0.528, 0.025, -0.144], atol=1e-3
    )
    np.testing.assert_allclose(paper_robot.gravity(paper.PHI0), [-0.700, -3.329, -0.856], atol=1e-3)


@pytest.mark.parametrize(
    ("equation", "printed", "corrected"),
    [
        ("A2/A7 (M)", lambda q, v: paper.M_printed(q), lambda q, v: paper.M(q)),
        ("A12/A14 (B)", paper.B_printed, paper.B),
    ],
)
def test_printed_appendix_misprints_disagree_with_the_lagrangian(
    paper_robot, equation, printed, corrected
):
    rng = np.random.default_rng(5)
    for _ in range(20):
        q, v = rng.uniform(-3, 3, 3), rng.normal(0, 2, 3)
        lagrangian = (
            paper_robot.mass_matrix(q)
            if equation.endswith("(M)")
            else paper_robot.coriolis_matrix(q, v) @ v
        )
        assert np.abs(corrected(q, v) - lagrangian).max() <= 1e-10
        assert np.abs(printed(q, v) - lagrangian).max() > 1e-4, equation


def test_each_misprint_individually():
    """Each erratum changes exactly the entry it names, at a generic configuration."""
    q, v = np.array([0.3, 1.1, 4.2]), np.array([0.7, -0.4, 1.3])
    dm = paper.M_printed(q) - paper.M(q)
    assert abs(dm[0, 0]) > 1e-4  # A2: l_a^2 instead of l_f^2
    assert abs(dm[1, 2]) > 1e-3  # A7: product instead of sum
    assert np.count_nonzero(np.abs(dm) > 1e-15) == 2
    db = paper.B_printed(q, v) - paper.B(q, v)
    assert abs(db[0]) > 1e-4  # A12: dphi1 dphi2 instead of dphi1 dphi3
    assert abs(db[1]) == 0.0  # A13 is correct as printed
    assert abs(db[2]) > 1e-4  # A14: dphi1^2 on one term only
    # A12's misprint vanishes when dphi2 == dphi3; A14's when dphi1^2 == 1.
    assert paper.B_printed(q, [0.7, 0.5, 0.5])[0] == pytest.approx(paper.B(q, [0.7, 0.5, 0.5])[0])
    assert paper.B_printed(q, [1.0, 0.2, 0.3])[2] == pytest.approx(paper.B(q, [1.0, 0.2, 0.3])[2])


def test_mass_scale_copy(paper_robot):
    scaled = paper_robot.with_mass_scale(1.1)
    rng = np.random.default_rng(6)
    for _ in range(50):
        q = rng.uniform(-3, 3, 3)
        np.testing.assert_allclose(scaled.mass_matrix(q), 1.1 * paper.M(q), rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(scaled.gravity(q), 1.1 * paper.G(q), rtol=1e-12, atol=1e-15)
        # The original is untouched.
        np.testing.assert_allclose(paper_robot.mass_matrix(q), paper.M(q), atol=1e-12)
    assert scaled.model is not paper_robot.model
    assert scaled.ncables == paper_robot.ncables
    np.testing.assert_allclose(
        scaled.structure_matrix(paper.PHI0), paper_robot.structure_matrix(paper.PHI0)
    )


def test_urdf_limits_are_table_ii(paper_robot):
    np.testing.assert_allclose(paper_robot.lower_limits, paper.JOINT_LIMITS[:, 0], atol=1e-12)
    np.testing.assert_allclose(paper_robot.upper_limits, paper.JOINT_LIMITS[:, 1], atol=1e-12)
    assert paper_robot.joint_names == ["phi1", "phi2", "phi3"]


def test_shipped_urdf_is_package_data():
    """The URDF resolves through the installed package (also after a non-editable install)."""
    from cdrr_pin.model import resources

    assert resources.paper_urdf().is_file()
    assert resources.paper_cables().is_file()
    assert cdrr_pin.load_robot().ncables == 4
