"""The paper's closed-form model, in plain numpy: Appendix A1-A18 (constants: Tables I/II).

Reference: "Robust Lyapunov-based motion control of a redundant upper limb cable-driven
rehabilitation robot", Robotica (2022). Equation numbers below are the paper's.

This module is the *independent* cross-check of the Pinocchio model: nothing here calls
Pinocchio. ``M``, ``B`` and ``G`` are written term by term as printed in the appendix, with the
four misprints corrected where they occur; each correction is marked ``ERRATUM`` with the
equation number, the printed form and the corrected form. The printed forms stay available as
``M_printed`` and ``B_printed`` so that a test can show that they really disagree with the
Lagrangian model.

Convention (see ``urdf/upper_limb_3dof.urdf``): shoulder frame {0} with x forward, y left, z up;
phi1 rotates about -x, phi2 and phi3 about the rotated y axis; q = 0 points the arm straight
up. Angles in [rad], lengths in [m], masses in [kg], torques in [N·m].

The appendix gives the Coriolis/centrifugal *vector* B(q, v). The matrix ``C(q, v)`` below is the
Christoffel-symbol matrix of the appendix's ``M`` (its partial derivatives written out by hand),
which is also what Pinocchio's ``computeCoriolisMatrix`` gives (checked to 1e-14);
``C(q, v) @ v`` equals ``B(q, v)``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from cdrr_pin._checks import as_vector
from cdrr_pin._types import FloatArray
from cdrr_pin.paper.constants import GRAVITY, HAND_DISTANCE, I2Z, I3Z, L_A, L_F, M_F, M_H


def _q(q: ArrayLike) -> tuple[float, float, float]:
    arr = as_vector("q", q, 3)
    return float(arr[0]), float(arr[1]), float(arr[2])


def _mass_terms(p2: float, p3: float, *, printed: bool) -> FloatArray:
    la, lf, mf, mh, i2, i3 = L_A, L_F, M_F, M_H, I2Z, I3Z
    c2, c23, c3 = math.cos(2 * p2), math.cos(2 * p2 + 2 * p3), math.cos(p3)
    c223 = math.cos(2 * p2 + p3)
    # A2. ERRATUM: printed `l_a^2 m_h cos(2phi2 + 2phi3)/8`; corrected `l_f^2 m_h cos(...)/8`.
    l_in_a2 = la if printed else lf
    m11 = (
        i2 / 2
        + i3 / 2
        + i3 * c23 / 2
        + la**2 * mf / 8
        + la**2 * mh / 2
        + lf**2 * mh / 8
        + i2 * c2 / 2
        + la**2 * mf * c2 / 8
        + la**2 * mh * c2 / 2
        + l_in_a2**2 * mh * c23 / 8
        + la * lf * mh * c3 / 2
        + la * lf * mh * c223 / 2
    )
    # A6
    m22 = i2 + i3 + la**2 * mf / 4 + la**2 * mh + lf**2 * mh / 4 + la * lf * mh * c3
    # A7. ERRATUM: printed `(l_f^2 m_h/4 + l_a l_f m_h cos(phi3)/2) I3z` (a product);
    # corrected `l_f^2 m_h/4 + l_a l_f m_h cos(phi3)/2 + I3z` (M is symmetric; compare A9).
    if printed:
        m23 = (lf**2 * mh / 4 + la * lf * mh * c3 / 2) * i3
    else:
        m23 = lf**2 * mh / 4 + la * lf * mh * c3 / 2 + i3
    # A9
    m32 = lf**2 * mh / 4 + la * lf * mh * c3 / 2 + i3
    # A10
    m33 = lf**2 * mh / 4 + i3
    # A3, A4, A5, A8: the off-diagonal terms with phi1 vanish.
    return np.array([[m11, 0.0, 0.0], [0.0, m22, m23], [0.0, m32, m33]])


def M(q: ArrayLike) -> FloatArray:
    """Mass matrix M(q), Eqs. A1-A10 with the A2 and A7 errata corrected [kg·m²]."""
    _, p2, p3 = _q(q)
    return _mass_terms(p2, p3, printed=False)


def M_printed(q: ArrayLike) -> FloatArray:
    """M(q) exactly as printed (A2 and A7 misprints kept): for tests that document the typos."""
    _, p2, p3 = _q(q)
    return _mass_terms(p2, p3, printed=True)


def _coriolis_terms(q: ArrayLike, v: ArrayLike, *, printed: bool) -> FloatArray:
    _, p2, p3 = _q(q)
    vv = as_vector("v", v, 3)
    d1, d2, d3 = float(vv[0]), float(vv[1]), float(vv[2])
    la, lf, mf, mh, i2, i3 = L_A, L_F, M_F, M_H, I2Z, I3Z
    s2, s23, s3 = math.sin(2 * p2), math.sin(2 * p2 + 2 * p3), math.sin(p3)
    s223 = math.sin(2 * p2 + p3)
    # A12. ERRATUM: the second product is printed `-dphi1 dphi2 (...)`; it is `-dphi1 dphi3 (...)`.
    second = d2 if printed else d3
    b1 = -d1 * d2 * (
        i3 * s23
        + i2 * s2
        + lf**2 * mh * s23 / 4
        + la**2 * mf * s2 / 4
        + la**2 * mh * s2
        + la * lf * mh * s223
    ) - d1 * second * (
        i3 * s23 + lf**2 * mh * s23 / 4 + la * lf * mh * s3 / 2 + la * lf * mh * s223 / 2
    )
    # A13 (correct as printed)
    b2 = (
        i2 * d1**2 * s2 / 2
        + i3 * d1**2 * s23 / 2
        + d1**2 * la**2 * mf * s2 / 8
        + d1**2 * la**2 * mh * s2 / 2
        + d1**2 * lf**2 * mh * s23 / 8
        - la * lf * mh * d3**2 * s3 / 2
        + la * lf * mh * d1**2 * s223 / 2
        - la * lf * mh * d2 * d3 * s3
    )
    # A14. ERRATUM: dphi1^2 multiplies all four terms of the first bracket; printed, it
    # multiplies only the last of them (`l_a l_f m_h dphi1^2 sin(2phi2 + phi3)/4`).
    if printed:
        b3 = (
            i3 * s23 / 2
            + lf**2 * mh * s23 / 8
            + la * lf * mh * s3 / 4
            + la * lf * mh * d1**2 * s223 / 4
            + d2**2 * la * lf * mh * s3 / 2
        )
    else:
        b3 = (
            d1**2
            * (
                i3 * s23 / 2
                + lf**2 * mh * s23 / 8
                + la * lf * mh * s3 / 4
                + la * lf * mh * s223 / 4
            )
            + d2**2 * la * lf * mh * s3 / 2
        )
    return np.array([b1, b2, b3])


def B(q: ArrayLike, v: ArrayLike) -> FloatArray:
    """Coriolis/centrifugal vector B(q, v) q̇ of Eq. 5, Eqs. A11-A14 corrected [N·m].

    Args:
        q: Joint angles (phi1, phi2, phi3) [rad].
        v: Joint rates [rad/s].
    """
    return _coriolis_terms(q, v, printed=False)


def B_printed(q: ArrayLike, v: ArrayLike) -> FloatArray:
    """B(q, v) exactly as printed (A12 and A14 misprints kept)."""
    return _coriolis_terms(q, v, printed=True)


def mass_matrix_partials(q: ArrayLike) -> FloatArray:
    """dM/dq_k for k = 1..3, differentiated by hand from A2-A10 (corrected): shape (3, 3, 3)."""
    _, p2, p3 = _q(q)
    la, lf, mh, i3 = L_A, L_F, M_H, I3Z
    a1 = I2Z / 2 + la**2 * M_F / 8 + la**2 * mh / 2  # coefficient of cos(2phi2) in M11
    a2 = i3 / 2 + lf**2 * mh / 8  # coefficient of cos(2phi2 + 2phi3) in M11
    a3 = la * lf * mh / 2  # coefficient of cos(phi3) in M11, and of cos(2phi2 + phi3)
    s2, s23, s3 = math.sin(2 * p2), math.sin(2 * p2 + 2 * p3), math.sin(p3)
    s223 = math.sin(2 * p2 + p3)
    d = np.zeros((3, 3, 3))
    # d/dphi1 = 0: M does not depend on phi1.
    d[1, 0, 0] = -2 * a1 * s2 - 2 * a2 * s23 - 2 * a3 * s223
    d[2, 0, 0] = -2 * a2 * s23 - a3 * s3 - a3 * s223
    d[2, 1, 1] = -2 * a3 * s3  # from A6: l_a l_f m_h cos(phi3)
    d[2, 1, 2] = d[2, 2, 1] = -a3 * s3  # from A7/A9
    return d


def C(q: ArrayLike, v: ArrayLike) -> FloatArray:
    """Coriolis matrix C(q, v) from the Christoffel symbols of the appendix's M [N·m·s/rad].

    .. math:: C_{ij} = \\sum_k \\tfrac12 (\\partial_k M_{ij} + \\partial_j M_{ik}
              - \\partial_i M_{jk})\\, \\dot q_k

    so that ``C @ v == B(q, v)`` and ``Ṁ - 2C`` is skew-symmetric.
    """
    vv = as_vector("v", v, 3)
    d = mass_matrix_partials(q)  # d[k, i, j] = dM_ij / dq_k
    gamma = 0.5 * (d.transpose(1, 2, 0) + d.transpose(1, 0, 2) - d)  # gamma[i, j, k]
    # d.transpose(1,2,0)[i,j,k] = d[k,i,j]; d.transpose(1,0,2)[i,j,k] = d[j,i,k]; d[i,j,k]
    return np.asarray(gamma @ vv)


def G(q: ArrayLike) -> FloatArray:
    """Gravity torque G(q) of Eq. 5, Eqs. A15-A18 (correct as printed), g = 9.81 m/s² [N·m]."""
    p1, p2, p3 = _q(q)
    g, la, lf, mf, mh = GRAVITY, L_A, L_F, M_F, M_H
    g1 = (
        -g
        * math.sin(p1)
        * (la * mf * math.cos(p2) + 2 * la * mh * math.cos(p2) + lf * mh * math.cos(p2 + p3))
        / 2
    )
    g2 = (
        -g
        * math.cos(p1)
        * (la * mf * math.sin(p2) + 2 * la * mh * math.sin(p2) + lf * mh * math.sin(p2 + p3))
        / 2
    )
    g3 = -g * lf * mh * math.sin(p2 + p3) * math.cos(p1) / 2
    return np.array([g1, g2, g3])


def hand_position(q: ArrayLike) -> FloatArray:
    """Position of frame {3} (palm centre) in the shoulder frame {0} [m].

    In the plane rotated by phi1 the arm is a planar 2-link chain (upper arm l_a, forearm up
    to the palm l_f + l_h/2); the rotation about -x by phi1 then maps (x', 0, z') to
    (x', z' sin phi1, z' cos phi1).
    """
    p1, p2, p3 = _q(q)
    x = L_A * math.sin(p2) + HAND_DISTANCE * math.sin(p2 + p3)
    z = L_A * math.cos(p2) + HAND_DISTANCE * math.cos(p2 + p3)
    return np.array([x, z * math.sin(p1), z * math.cos(p1)])


def inverse_dynamics(q: ArrayLike, v: ArrayLike, a: ArrayLike) -> FloatArray:
    """T = M(q) a + B(q, v) + G(q), Eq. 5 [N·m]."""
    return M(q) @ as_vector("a", a, 3) + B(q, v) + G(q)
