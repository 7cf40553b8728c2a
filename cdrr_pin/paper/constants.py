"""The paper's numbers: Tables I-IV, the initial condition, and the values we assume for it.

Reference: "Robust Lyapunov-based motion control of a redundant upper limb cable-driven
rehabilitation robot", Robotica (2022). Only :mod:`cdrr_pin.paper` and the paper's scenario
(``paper.toml``) use these; the generic layers take every value from their caller.
"""

from __future__ import annotations

import numpy as np

# --- Table I: robot and upper-limb parameters --------------------------------------------------
L_A = 0.323  # [m] upper-arm length l_a (shoulder to elbow)
L_F = 0.29  # [m] forearm length l_f (elbow to wrist)
L_H = 0.2  # [m] hand length l_h
M_A = 3.25  # [kg] arm mass m_a (does not appear in the appendix)
M_F = 1.87  # [kg] m_f: carried by the upper-arm link at l_a/2 (as the appendix implies)
M_H = 0.65  # [kg] m_h: carried by the forearm link at l_f/2 (as the appendix implies)
#: Scalar motor positions E_1..E_5 [m] of Table I (only distances; 3-D anchors are our choice).
E_TABLE = (0.6, 0.9, 1.4, 0.5, 1.0)
#: Attachment distances R_1..R_4 [m] of Table I: R_1, R_2 from the shoulder on the upper arm,
#: R_3, R_4 from the elbow on the forearm.
R_TABLE = (0.1, 0.2, 0.2, 0.38)

# --- Assumptions the paper does not state -------------------------------------------------------
GRAVITY = 9.81  # [m/s^2] the paper gives no value
I2Z = M_F * L_A**2 / 12.0  # [kg·m^2] slender rod, transverse inertia of the upper arm about its CoM
I3Z = M_H * L_F**2 / 12.0  # [kg·m^2] slender rod, transverse inertia of the forearm about its CoM
HAND_DISTANCE = L_F + L_H / 2.0  # [m] elbow to the palm centre, frame {3}

# --- Table II: joint limits, and the initial condition ------------------------------------------
JOINT_LIMITS_DEG = ((-40.0, 100.0), (0.0, 200.0), (210.0, 360.0))  # [deg]
JOINT_LIMITS = np.deg2rad(np.array(JOINT_LIMITS_DEG))  # [rad], rows (lower, upper)
PHI0_DEG = (-10.0, 150.0, 280.0)  # [deg]
PHI0 = np.deg2rad(np.array(PHI0_DEG))  # [rad]

# --- Reported results (Tables III and IV), labelled as the paper's -----------------------------
PAPER_TABLE_III = {
    "without_compensation": {"tracking_integral": 0.0222, "tension_integral": 3.8862e3},
    "with_compensation": {"tracking_integral": 0.0140, "tension_integral": 3.7241e3},
}
PAPER_TABLE_IV = {
    "computed_torque_like_compensated": {"tracking_integral": 0.0140, "tension_integral": 3.4184e3},
    "lyapunov": {"tracking_integral": 0.0195, "tension_integral": 1.1103e4},
}
PAPER_IMPROVEMENTS_PERCENT = {"III": (36.94, 4.18), "IV": (28.21, 69.22)}
