"""Defaults that more than one layer reads, each defined here once and imported where read."""

from __future__ import annotations

DEFAULT_DT = 1e-4
"""Default time step of the simulation, and the planner's default output sampling [s].

0.1 ms: the paper's gains K_D = 90 N·m·s/rad on the forearm's inertia (about 0.018 kg·m²) put
a pole of the closed loop near 6200 1/s, and the sampled loop is unstable above about 0.3 ms
(see docs/control.md, "Time step")."""
