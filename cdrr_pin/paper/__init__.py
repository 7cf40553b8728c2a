"""Everything that is specific to the reference paper, in one package.

"Robust Lyapunov-based motion control of a redundant upper limb cable-driven rehabilitation
robot", Robotica (2022): a 3-DOF arm driven by 4 cables.

- :mod:`~cdrr_pin.paper.constants`: Tables I-IV, φ0, and the values we assume where the paper
  gives none (g, the links' inertias);
- :mod:`~cdrr_pin.paper.closed_form`: the appendix's closed-form dynamics (A1-A18), errata
  corrected, in plain numpy: the independent cross-check of the Pinocchio model;
- :mod:`~cdrr_pin.paper.scenario`: the paper's study as a scenario file (``paper.toml``);
- :mod:`~cdrr_pin.paper.reproduce`: ``cdrr-pin reproduce``, Tables III/IV beside the paper's;
- :mod:`~cdrr_pin.paper.figures`: the paper's figures from a reproduction's results.

The closed form and the constants are importable from here (``from cdrr_pin import paper;
paper.M(q)``, ``paper.PHI0``); the reproduction is imported on use (it needs the simulation).
"""

from cdrr_pin.paper.closed_form import (
    B,
    B_printed,
    C,
    G,
    M,
    M_printed,
    hand_position,
    inverse_dynamics,
    mass_matrix_partials,
)
from cdrr_pin.paper.constants import (
    E_TABLE,
    GRAVITY,
    HAND_DISTANCE,
    I2Z,
    I3Z,
    JOINT_LIMITS,
    JOINT_LIMITS_DEG,
    L_A,
    L_F,
    L_H,
    M_A,
    M_F,
    M_H,
    PAPER_IMPROVEMENTS_PERCENT,
    PAPER_TABLE_III,
    PAPER_TABLE_IV,
    PHI0,
    PHI0_DEG,
    R_TABLE,
)

__all__ = [
    "E_TABLE",
    "GRAVITY",
    "HAND_DISTANCE",
    "I2Z",
    "I3Z",
    "JOINT_LIMITS",
    "JOINT_LIMITS_DEG",
    "L_A",
    "L_F",
    "L_H",
    "M_A",
    "M_F",
    "M_H",
    "PAPER_IMPROVEMENTS_PERCENT",
    "PAPER_TABLE_III",
    "PAPER_TABLE_IV",
    "PHI0",
    "PHI0_DEG",
    "R_TABLE",
    "B",
    "B_printed",
    "C",
    "G",
    "M",
    "M_printed",
    "hand_position",
    "inverse_dynamics",
    "mass_matrix_partials",
]
