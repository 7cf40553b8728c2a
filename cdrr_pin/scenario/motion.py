"""A scenario's motion: the hand path of its ``[trajectory]`` and the planned reference.

The path is named by ``trajectory.path`` (or, for an optimal motion, by
``trajectory.optimal.reference``) and takes its parameters from the section of the same name:

- ``"paper"``: Eq. 37 about hand(q0) (:func:`~cdrr_pin.planning.paper_hand_path`; no
  parameters: Eq. 37's amplitudes and frequencies are the paper's);
- ``"cross_body_reach"``: ``[trajectory.cross_body_reach]``
  (:func:`~cdrr_pin.planning.cross_body_reach_path`);
- ``"waypoints"``: ``[trajectory.waypoints]`` (:mod:`cdrr_pin.planning.waypoints`).

Every one is planned by the same JLA planner (:func:`~cdrr_pin.planning.plan`). With
``path = "optimal"`` the reference is that plan's end point reached by the optimiser
(:func:`~cdrr_pin.planning.optimise`, the ``[ocp]`` extra) from q0, the plan as its warm start
and the named path as the reference of its path term (:func:`plan_and_optimise`).
"""

from __future__ import annotations

import math

import numpy as np

from cdrr_pin._types import FloatArray
from cdrr_pin.errors import InvalidArgument, ScenarioError
from cdrr_pin.model.robot import CableRobot
from cdrr_pin.planning import (
    HandPath,
    JointTrajectory,
    OcpWeights,
    cross_body_reach_path,
    optimise,
    paper_hand_path,
)
from cdrr_pin.planning import plan as plan_path
from cdrr_pin.planning.optimise_result import OptimalMotion
from cdrr_pin.planning.waypoints import joint_waypoint_path, waypoint_hand_path
from cdrr_pin.schema.scenario import Scenario


def initial_configuration(s: Scenario, robot: CableRobot) -> FloatArray:
    """q0 [rad]: the scenario's ``initial.q0_deg`` (required: no robot gets a default pose).

    Raises:
        ScenarioError: ``initial.q0_deg`` is missing, has the wrong number of angles, or is
            outside the patient's range (``robot.lower_deg``/``upper_deg``) when one is given.
    """
    q0 = s.initial.q0
    if q0 is None:
        raise ScenarioError(
            s.source,
            "initial.q0_deg",
            f"missing; give the {robot.nq} initial joint angles [deg] of "
            f"{', '.join(robot.model.names[1:])}",
        )
    if len(q0) != robot.nq:
        raise ScenarioError(
            s.source, "initial.q0_deg", f"expected {robot.nq} angles, got {len(q0)}"
        )
    q = np.array(q0)
    if s.robot.lower_deg is not None or s.robot.upper_deg is not None:
        lo, hi = robot.lower_limits, robot.upper_limits  # the patient's range
        outside = np.flatnonzero((q < lo - 1e-9) | (q > hi + 1e-9))
        if outside.size:
            j = int(outside[0])
            raise ScenarioError(
                s.source,
                "initial.q0_deg",
                f"joint {robot.joint_names[j]!r}: {math.degrees(q[j]):.6g}° is outside the "
                f"patient's range [{math.degrees(lo[j]):.6g}°, {math.degrees(hi[j]):.6g}°] "
                "(robot.lower_deg, robot.upper_deg): start inside it",
            )
    return q


def hand_path(s: Scenario, robot: CableRobot, q0: FloatArray) -> HandPath:
    """The hand path the scenario plans (``trajectory.planned_path``), with its section's
    parameters.

    Raises:
        ScenarioError: Joint waypoints that do not fit the robot (naming the key).
    """
    t = s.trajectory
    name = t.planned_path
    if name == "paper":
        return paper_hand_path(robot, q0)
    if name == "cross_body_reach":
        r = t.cross_body_reach
        return cross_body_reach_path(
            robot, q0, r.length, r.direction, start=r.start, rise=r.rise, hold=r.hold
        )
    w = t.waypoints
    if w.hand is not None:
        return waypoint_hand_path(robot.hand_position(q0), w.times, w.hand, w.relative)
    joints = w.joints_deg or ()
    for i, row in enumerate(joints):
        if len(row) != robot.nq:
            raise ScenarioError(
                s.source,
                f"trajectory.waypoints.joints_deg[{i}]",
                f"expected {robot.nq} angles [deg] ({', '.join(robot.joint_names)}), "
                f"got {len(row)}",
            )
    try:
        return joint_waypoint_path(robot, q0, w.times, np.radians(np.array(joints)))
    except InvalidArgument as exc:
        raise ScenarioError(s.source, "trajectory.waypoints.joints_deg", str(exc)) from None


def build_trajectory(s: Scenario, robot: CableRobot, dt: float | None = None) -> JointTrajectory:
    """Plan the reference of the scenario, sampled at the simulation step (or ``dt`` [s])."""
    q0 = initial_configuration(s, robot)
    t = s.trajectory
    step = s.simulation.dt if dt is None else dt
    if t.path == "optimal":  # [trajectory.optimal]: cdrr_pin.planning.optimise, the [ocp] extra
        return optimal_trajectory(s, robot, step)
    path = hand_path(s, robot, q0)
    return plan_path(robot, path, q0, s.duration, step, params=t.planner, jla=t.jla)


def plan_and_optimise(
    s: Scenario,
    robot: CableRobot,
    intervals: int | None,
    weights: OcpWeights | None,
    min_margin: float | None,
    end_at_rest: bool = True,
) -> tuple[JointTrajectory, OptimalMotion]:
    """(the JLA plan of the scenario's path, the motion optimised between its end points).

    Args:
        s: The scenario (robot, q0, path, duration, planner).
        robot: Its robot.
        intervals: Knot intervals of the optimiser (None: 10 per second of the scenario).
        weights: Cost weights (None: :class:`~cdrr_pin.planning.OcpWeights`' defaults).
        min_margin: Optional capacity margin constraint [N·m].
        end_at_rest: Whether the optimised motion ends with zero velocity.

    Raises:
        MissingExtra: The [ocp] extra is missing.
        OptimisationFailed: The optimiser found no motion that meets every constraint.
    """
    q0 = initial_configuration(s, robot)
    path = hand_path(s, robot, q0)
    t = s.trajectory
    jla = plan_path(robot, path, q0, s.duration, s.simulation.dt, params=t.planner, jla=t.jla)
    n_int = max(2, round(10 * s.duration)) if intervals is None else intervals
    motion = optimise(
        robot,
        s.duration,
        jla.hand[-1],
        q0,
        intervals=n_int,
        reference=path,
        weights=weights,
        min_margin=min_margin,
        end_at_rest=end_at_rest,
        initial=jla,
    )
    return jla, motion


def optimal_trajectory(s: Scenario, robot: CableRobot, dt: float) -> JointTrajectory:
    """The reference of a scenario with ``path = "optimal"``, sampled every ``dt`` [s].

    Raises:
        MissingExtra: The [ocp] extra is missing.
        OptimisationFailed: The request of ``[trajectory.optimal]`` failed (the message names
            the violated constraints).
    """
    o = s.trajectory.optimal
    weights = OcpWeights(tension=o.tension_weight, rate=o.rate_weight, path=o.path_weight)
    motion = plan_and_optimise(s, robot, o.intervals, weights, o.min_margin, o.end_at_rest)[1]
    return motion.trajectory(dt)
