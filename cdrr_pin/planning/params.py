"""Parameters of the JLA planner (Eqs. 16-25), with the reasons for their defaults.

The paper gives none of b0, ρ_i, L_E, L_S (docs/planning.md). Units: the cost of Eq. 16 is made
dimensionless with L_E in [1/m²] (hand velocities in m/s) and L_A, L_S in [1/rad²] (joint
velocities in rad/s); only their ratios matter.

Defaults and why
----------------
- ``l_e = 1`` [1/m²]: the reference scale; the other weights are relative to JᵀL_E J, whose
  entries on the paper's arm are 0.02-0.4 m² (hand-Jacobian singular values 0.15-0.64 m at
  phi0).
- ``l_s = 1e-5`` [1/rad²]: damping of the least squares, far below σ_min² ≈ 0.02 m² of the
  paper's arm, so it costs < 0.1 % of each hand increment (Eq. 25 drifts by 0.04 mm over the
  paper's motion), yet bounds the joint rate near a singularity (straight elbow) at about
  |Ẋ| / (2 √l_s) ≈ 8 rad/s for the paper's 0.05 m/s.
- ``b0 = 1`` [1/rad²]: 2.5-50 times JᵀL_E J, so at a limit the weight takes over the joint:
  with Eq. 25 on the cross-body reach it holds φ1 at −37.9° for the −40° limit. A larger b0
  holds harder but stops the joint more abruptly on entering the last ρ (q̈_d of ~1000 rad/s²
  with b0 = 1000, against ~60 rad/s² with b0 = 1) and, because Eq. 24 weighs motion both
  ways, also holds the joint when the task pulls it back (with b0 = 1000 the closed-loop hand
  never returns to the path; see ``one_sided``).
- ``rho = 10°``: the weight acts in the last 10° of each range; 10° is well below half of
  every Table II range (70°, 100°, 75°) and the paper's motion stays ≥ 26.8° from the limits,
  so the weight is zero along it.
- ``mode = "closed_loop"``: corrects the accumulated task error (hand within 1e-11 m of the
  paper's path, where Eq. 25 drifts by 4e-5 m); ``"incremental"`` is Eq. 25 as printed.
- ``task_gain = 1000`` [1/s]: with the 1 ms step, each step corrects the whole accumulated
  error, i.e. the step solves for X_des(t_k) − X(q_{k−1}) (fraction min(1, task_gain · h)).
  Lower gains are smoother at t = 0 but, with the two-way weight, let the error pile up while
  a joint sits at its limit and release it in a jerk when the path comes back.
- ``plan_dt = 1 ms``: the hand path moves at most 0.05 mm per step, so the linearisation
  error per step is ~1e-9 m; planning 10 s costs 10⁴ steps (≈ 0.3 s). The trajectory is the
  cubic spline through these knots, sampled at any step (0.1 ms for the simulation).
- ``limit_guard = True``, ``guard_margin = 0.5°``, ``guard_gain = 20`` [1/s]: the weight alone
  does not make the limit win against a closed-loop correction (the accumulated error keeps
  growing and eventually beats any b0: φ1 reaches −69° with b0 = 1 and −58° with b0 = 1000),
  so each step is the box-constrained QP
  min ‖J Δq − e‖²_{L_E} + Δqᵀ(L_A + L_S)Δq subject to the velocity damper
  −γ (q − (φ_min + m)) ≤ Δq ≤ γ (φ_max − m − q), γ = min(1, guard_gain · h). A joint then
  approaches its guarded bound exponentially with a 50 ms time constant and never crosses it;
  the 0.5° margin keeps the spline between knots, and the controllers' tracking error, inside
  the range.
- ``one_sided = False``: Eq. 24 as printed (the weight acts on motion in both directions).
  True releases it for joints the step moves back towards the middle (the hand then returns
  for any b0, at the price of a jump in q̈_d at the release).
- ``error_damping = True``: Levenberg-Marquardt damping ½‖e‖²_{L_E} (Sugihara 2011), zero on
  the path, keeps the steps tame when the target is out of reach.
- ``max_joint_rate = 2π rad/s``: far above therapy speeds (≤ 1.5 rad/s on the reach demo,
  0.1 rad/s on the paper's motion); it only bounds q̇_d for unreachable targets.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Literal

from cdrr_pin.errors import PlanningError

PlannerMode = Literal["closed_loop", "incremental"]
MODES: tuple[str, ...] = ("closed_loop", "incremental")


def _positive(name: str, value: object, allow_zero: bool = False) -> float | tuple[float, ...]:
    """Check a scalar or a sequence of finite values > 0 (≥ 0 with allow_zero)."""
    seq = isinstance(value, Sequence) and not isinstance(value, str)
    items: list[object] = list(value) if isinstance(value, Sequence) and seq else [value]
    try:
        vals = [float(v) for v in items]  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise PlanningError(
            f"{name} must be a number or a sequence of numbers, got {value!r}"
        ) from None
    for v in vals:
        ok = math.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0)
        if not ok:
            need = ">= 0" if allow_zero else "> 0"
            raise PlanningError(f"{name} must be finite and {need}, got {value!r}")
    if seq:
        if not vals:
            raise PlanningError(f"{name} must not be an empty sequence")
        return tuple(vals)
    return vals[0]


@dataclass(frozen=True)
class PlannerParams:
    """Weights and steps of the JLA planner (Eqs. 16-25). Radians and seconds.

    Args:
        b0: Weight of L_A at and beyond the limits, Eq. 22 [1/rad²].
        rho: Width ρ_i of the region where L_A rises, scalar or one per joint [rad].
        l_e: Diagonal of L_E, scalar or one per task axis (3) [1/m²].
        l_s: Diagonal of L_S (damping), scalar or one per joint [1/rad²].
        mode: ``"closed_loop"`` (corrects X_des(t_k) − X(q_{k−1})) or ``"incremental"``
            (Eq. 25: increments X_des(t_k) − X_des(t_{k−1}) only).
        task_gain: Closed-loop gain on the accumulated task error [1/s]; the fraction
            corrected per step is min(1, task_gain · h). Unused in ``"incremental"`` mode.
        plan_dt: Planning step h [s] (the output is sampled at any step afterwards).
        limit_guard: Add the joint-limit inequalities to each step (makes the limit win in
            every mode); False leaves only the weight of Eq. 22, as in the paper.
        guard_margin: Distance kept from each limit by the inequalities [rad].
        guard_gain: Rate of the velocity damper [1/s]: a step may close at most
            min(1, guard_gain · h) of the remaining distance to the guarded bound.
        one_sided: Apply L_A only to joints that the step moves towards their nearer limit
            (released when the task pulls a joint back towards the middle); False applies it
            both ways, as Eq. 24 is printed.
        error_damping: Add ½‖X_des(t_k) − X(q_{k−1})‖²_{L_E} to L_S (Levenberg-Marquardt
            damping, Sugihara 2011): negligible while the hand is on the path (≤ 1e-9), it
            keeps the steps bounded when the target is out of reach or a limit binds.
        max_joint_rate: Cap on |Δq_i| / h [rad/s]; a step that would exceed it is scaled down
            as a whole.

    Raises:
        PlanningError: A non-positive or non-finite weight, gain or step, or an unknown mode.
    """

    b0: float = 1.0  # [1/rad^2]
    rho: float | tuple[float, ...] = math.radians(10.0)  # [rad]
    l_e: float | tuple[float, ...] = 1.0  # [1/m^2]
    l_s: float | tuple[float, ...] = 1e-5  # [1/rad^2]
    mode: PlannerMode = "closed_loop"
    task_gain: float = 1000.0  # [1/s]
    plan_dt: float = 1e-3  # [s]
    limit_guard: bool = True
    guard_margin: float = math.radians(0.5)  # [rad]
    guard_gain: float = 20.0  # [1/s]
    one_sided: bool = False
    error_damping: bool = True
    max_joint_rate: float = 2.0 * math.pi  # [rad/s]

    def __post_init__(self) -> None:
        for name in ("rho", "l_e", "l_s"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))
        for name in ("b0", "task_gain", "plan_dt", "guard_gain", "max_joint_rate"):
            val = _positive(name, getattr(self, name))
            if isinstance(val, tuple):
                raise PlanningError(f"{name} must be a scalar, got {getattr(self, name)!r}")
            object.__setattr__(self, name, val)
        margin = _positive("guard_margin", self.guard_margin, allow_zero=True)
        if isinstance(margin, tuple):
            raise PlanningError(f"guard_margin must be a scalar, got {self.guard_margin!r}")
        object.__setattr__(self, "guard_margin", margin)
        if self.mode not in MODES:
            raise PlanningError(
                f"mode must be one of {', '.join(repr(m) for m in MODES)}, got {self.mode!r}"
            )
        for name in ("limit_guard", "one_sided", "error_damping"):
            if not isinstance(getattr(self, name), bool):
                raise PlanningError(f"{name} must be True or False, got {getattr(self, name)!r}")

    @classmethod
    def from_mapping(cls, values: Mapping[str, object]) -> PlannerParams:
        """Build from a mapping of field names (radians, seconds), rejecting unknown keys.

        Raises:
            PlanningError: A key that is not a field (the message lists the fields), or a bad
                value.
        """
        names = [f.name for f in fields(cls)]
        unknown = sorted(set(values) - set(names))
        if unknown:
            raise PlanningError(
                f"unknown planner parameter(s) {', '.join(map(repr, unknown))}; "
                f"known: {', '.join(names)}"
            )
        return cls(**values)  # type: ignore[arg-type]
