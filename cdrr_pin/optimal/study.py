"""The JLA-planned therapy motion against the optimised one, between the same start and end.

:func:`compare` takes a scenario (its robot, q0, hand path and duration), plans the JLA motion,
optimises a motion from the same q0 to the hand position the plan ends at (the scenario's path
as the reference of the path term, the plan as the warm start), and measures both the same way:

- ∫ΣF² dt, peak tension and the smallest capacity margin along the motion of the minimum-norm
  tensions of its inverse dynamics (what an allocator gives for the motion itself, sampled every
  ``sample_dt``), and for the optimised motion also of its own tensions;
- the hand's deviation from the scenario's path;
- optionally, tracking: a case of the scenario (its controller, the paper's mass and
  disturbance schedules) run on each motion as the reference, with the scenario's metrics.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cdrr_pin._moved import moved_getattr
from cdrr_pin._types import FloatArray
from cdrr_pin.model.robot import CableRobot
from cdrr_pin.planning import JointTrajectory, OcpWeights
from cdrr_pin.planning.optimise_result import OptimalMotion
from cdrr_pin.scenario.config import Scenario
from cdrr_pin.scenario.motion import plan_and_optimise

SAMPLE_DT = 1e-3
"""Sampling step of the comparison's integrals [s]."""


@dataclass(frozen=True)
class MotionMeasures:
    """One motion measured (see the module docstring).

    Attributes:
        t: Sample times (k,) [s].
        tensions: Minimum-norm tensions along the motion (k, m) [N] (NaN rows: infeasible).
        margins: Capacity margin of the motion's torque (k,) [N·m].
        hand: Hand positions (k, 3) [m]; ``hand_des``: the scenario's path there.
        feasible: Fraction of samples whose torque the bounds can give.
    """

    t: FloatArray
    tensions: FloatArray
    margins: FloatArray
    hand: FloatArray
    hand_des: FloatArray
    feasible: float

    def summary(self) -> dict[str, float]:
        """∫ΣF² dt [N² s], peak tension [N], min margin [N·m], path deviation ∫‖ΔX‖² dt [m² s]
        and its largest value [m]."""
        f2 = np.nansum(self.tensions**2, axis=1)
        dev = np.linalg.norm(self.hand - self.hand_des, axis=1)
        return {
            "tension_integral": float(np.trapezoid(f2, self.t)),
            "peak_tension": float(np.nanmax(self.tensions)),
            "min_margin": float(self.margins.min()),
            "path_integral": float(np.trapezoid(dev**2, self.t)),
            "max_path_error": float(dev.max()),
            "feasible": self.feasible,
        }


def measure(
    robot: CableRobot,
    traj: JointTrajectory,
    sample_dt: float = SAMPLE_DT,
    path: JointTrajectory | None = None,
) -> MotionMeasures:
    """Minimum-norm tensions, margins and hand positions along ``traj`` every ``sample_dt``;
    the hand's deviation from ``path``'s X_des (default ``traj``'s own: an optimal motion's
    X_des is its own hand, so it must be measured against the plan's path)."""
    from cdrr_pin.allocation import solve_batch
    from cdrr_pin.workspace.capacity import capacity_margins

    coarse = traj.resample(sample_dt)
    q, v, a = coarse.q, coarse.v, coarse.a
    tau = np.array([robot.inverse_dynamics(*row) for row in zip(q, v, a)])
    a_stack = np.array([robot.structure_matrix(row) for row in q])
    f_min, f_max = robot.tension_bounds
    rec = solve_batch(a_stack, tau, f_min, f_max)
    tensions = np.array(rec.tensions)
    ok = rec.ok(np.linalg.norm(tau, axis=1))
    tensions[~ok] = np.nan
    x_des = coarse.hand_des
    if path is not None:  # the path at the motion's sample times [m]
        x_des = np.column_stack(
            [np.interp(coarse.t, path.t, path.hand_des[:, i]) for i in range(3)]
        )
    return MotionMeasures(
        t=np.array(coarse.t),
        tensions=tensions,
        margins=capacity_margins(a_stack, f_min, f_max, tau),
        hand=np.array(coarse.hand),
        hand_des=np.array(x_des),
        feasible=float(np.mean(ok)),
    )


@dataclass
class Comparison:
    """The outcome of :func:`compare`."""

    scenario: str
    robot: str
    jla: JointTrajectory
    motion: OptimalMotion
    optimal: JointTrajectory
    jla_measures: MotionMeasures
    optimal_measures: MotionMeasures
    tracking: dict[str, dict[str, float]] = field(default_factory=dict)

    def table(self) -> dict[str, dict[str, float]]:
        """Rows ``jla``, ``optimal`` (minimum-norm tensions of each motion) and
        ``optimal (own tensions)``."""
        own = self.motion
        rows = {"jla": self.jla_measures.summary(), "optimal": self.optimal_measures.summary()}
        rows["optimal (own tensions)"] = {
            "tension_integral": own.costs["tension"],
            "peak_tension": own.peak_tension,
            "min_margin": own.min_margin,
        }
        return rows

    def text(self) -> str:
        """The comparison as a text table."""
        lines = [
            f"{self.scenario}: {self.robot}, {self.jla.duration:g} s, optimised at "
            f"{self.motion.spec.intervals} intervals ({self.motion.status}, "
            f"{self.motion.iterations} iterations, {self.motion.solve_time:.1f} s)",
            f"{'motion':24s} {'int F^2 dt':>11s} {'peak F':>8s} {'min margin':>11s} "
            f"{'int dX^2 dt':>12s} {'max dX':>8s}",
        ]
        for name, row in self.table().items():
            path = (  # the own-tension row has no path columns: blank, not "nan"
                f" {row['path_integral']:12.3g} {row['max_path_error']:8.4f}"
                if "path_integral" in row
                else ""
            )
            lines.append(
                f"{name:24s} {row['tension_integral']:11.1f} {row['peak_tension']:8.2f} "
                f"{row['min_margin']:11.3f}{path}"
            )
        ratio = (
            self.table()["jla"]["tension_integral"] / self.table()["optimal"]["tension_integral"]
        )
        lines.append(f"JLA / optimal, int F^2 dt: {ratio:.2f}")
        for label, metrics in self.tracking.items():
            lines.append(
                f"tracking {label:18s} int |E|^2 dt = {metrics['tracking_integral']:.4g} m^2 s, "
                f"int F^2 dt = {metrics['tension_integral']:.1f} N^2 s, max F = "
                f"{metrics['max_tension']:.2f} N"
            )
        return "\n".join(lines)


def compare(
    s: Scenario,
    robot: CableRobot,
    *,
    intervals: int | None = None,
    weights: OcpWeights | None = None,
    min_margin: float | None = None,
    case: str | None = None,
    sample_dt: float = SAMPLE_DT,
) -> Comparison:
    """Plan, optimise and measure (module docstring); ``case``: also track both motions.

    Args:
        s: The scenario (robot, q0, path, duration, planner; cases for the tracking).
        robot: Its robot (with the gravity the study wants, e.g. −y for human.urdf).
        intervals: Knot intervals (default: 10 per second of the scenario).
        weights: Cost weights (default :class:`~cdrr_pin.planning.OcpWeights`).
        min_margin: Optional capacity margin constraint [N·m].
        case: A case name of the scenario to run on both motions, or None.
        sample_dt: Step of the measures [s].
    """
    from cdrr_pin.scenario.runner import case_metrics, simulate

    jla, motion = plan_and_optimise(s, robot, intervals, weights, min_margin)
    optimal = motion.trajectory(s.simulation.dt)
    out = Comparison(
        scenario=s.name,
        robot=repr(robot),
        jla=jla,
        motion=motion,
        optimal=optimal,
        jla_measures=measure(robot, jla, sample_dt),
        optimal_measures=measure(robot, optimal, sample_dt, path=jla),
    )
    if case is not None:
        spec = next((c for c in s.cases if c.name == case), None)
        if spec is None:
            from cdrr_pin.errors import ScenarioError

            raise ScenarioError(
                s.source, "cases", f"no case {case!r}; cases: {[c.name for c in s.cases]}"
            )
        for label, traj in (("jla", jla), ("optimal", optimal)):
            result = simulate(s, spec, robot=robot, trajectory=traj)
            out.tracking[label] = case_metrics(s, result)
    return out


__getattr__ = moved_getattr(__name__)
