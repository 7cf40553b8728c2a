"""Build a scenario's objects and check its size and metric windows before anything runs.

The builders (robot, disturbance, plant, controller, allocator) are what
:func:`cdrr_pin.scenario.runner.simulate` composes; the checks refuse a run that cannot fit in
memory or whose metric windows lie outside it, before any planning.
"""

from __future__ import annotations

import math

from numpy.typing import ArrayLike

from cdrr_pin.allocation import Allocator, make_allocator
from cdrr_pin.control import Controller, make_controller
from cdrr_pin.model.robot import CableRobot, load_robot
from cdrr_pin.model.world import World
from cdrr_pin.scenario.actuation import actuated
from cdrr_pin.scenario.config import CaseSpec, Scenario
from cdrr_pin.sim import (
    ConstantPlant,
    DisturbanceSchedule,
    MassScaleSchedule,
    MujocoPlant,
    NoDisturbance,
    PlantSchedule,
    periodic_disturbance,
)
from cdrr_pin.sim.plant import Plant


def build_robot(s: Scenario, case: CaseSpec | None = None) -> CableRobot:
    """The (nominal) robot of the scenario: the case's patient's arm when it has patients
    (``[patient]``, ``[patients.NAME]``; the first one without a case), its joint limits
    narrowed to ``[robot] lower_deg``/``upper_deg`` when the file gives them.

    Raises:
        ScenarioError: A range of motion of the wrong size, reversed or outside the URDF's
            limits (naming the key and the joint).
    """
    from cdrr_pin.errors import ScenarioError
    from cdrr_pin.scenario.config import apply_range_of_motion

    patient = s.patient_of(None if case is None else s.resolved(case))
    r = s.robot
    robot: CableRobot
    if patient is not None:
        from cdrr_pin.patient import patient_arm

        cables = patient.cables or r.cables
        world = None if r.world == World() else r.world  # the patient's default: human.urdf's
        robot = patient_arm(patient.height, patient.mass, patient.sex, patient.side, cables, world)
    else:
        robot = load_robot(
            r.urdf, r.cables, hand_frame=r.hand_frame, joints=r.joints, world=r.world
        )
    apply_range_of_motion(r, robot, lambda key, msg: ScenarioError(s.source, key, msg))
    return robot


def build_disturbance(s: Scenario) -> DisturbanceSchedule:
    """Ω(t) of the scenario (Eq. 6)."""
    d = s.disturbance
    if d.kind == "none":
        return NoDisturbance()
    return periodic_disturbance(d.kind, *d.shape())


def build_plant(s: Scenario, robot: CableRobot, uncertainty: bool) -> PlantSchedule | Plant:
    """The plant: the nominal robot, or the scenario's mass-scale windows; integrated by MuJoCo
    with ``[simulation] plant = "mujoco"``; elastic cables on winches with ``[actuation]``."""
    schedule: PlantSchedule = (
        MassScaleSchedule(robot, [tuple(w) for w in s.uncertainty.windows])
        if uncertainty and s.uncertainty.windows
        else ConstantPlant(robot)
    )
    if s.actuation.elastic:  # [actuation] cables = "elastic" (cdrr_pin.scenario.actuation)
        return actuated(s, schedule)
    return MujocoPlant(schedule) if s.simulation.plant == "mujoco" else schedule


def build_controller(s: Scenario, label: str, robot: CableRobot) -> Controller:
    """The controller ``label`` of the scenario, with the nominal model; the parameters that
    are the loop's (:data:`~cdrr_pin.control.LOOP_PARAMETERS`) come from the scenario: ``dt``
    from ``[simulation] dt``, ``period`` from the duration (one repetition)."""
    from cdrr_pin.control import CONTROLLER_PARAMETERS

    spec = s.controllers[label]
    loop = {"dt": s.simulation.dt, "period": s.duration}
    accepted = CONTROLLER_PARAMETERS[spec.kind]
    params = {**spec.params, **{k: v for k, v in loop.items() if k in accepted}}
    return make_controller(spec.kind, robot, **params)


def build_allocator(s: Scenario, robot: CableRobot, name: str | None = None) -> Allocator:
    """The tension allocator, with the cable set's bounds; a rate-limited one (``max_rate``
    among the options) gets the simulation's step ``simulation.dt`` as its ``dt``."""
    f_min, f_max = robot.tension_bounds
    return allocator_with_bounds(s, f_min, f_max, name)


def allocator_with_bounds(
    s: Scenario, f_min: ArrayLike, f_max: ArrayLike, name: str | None = None
) -> Allocator:
    """:func:`build_allocator` with the bounds ``f_min``, ``f_max`` [N] given, not the robot's."""
    sim = s.simulation
    options = dict(sim.allocator_options)
    if options.get("max_rate") is not None:
        options["dt"] = sim.dt if sim.control_dt is None else sim.control_dt
    return make_allocator(name or sim.allocator, f_min, f_max, **options)


# --- checks before anything runs -------------------------------------------------------------

#: Floats recorded per simulated step, besides n·(joint arrays) and m·(cable arrays): the
#: time, status, margin, residual and plant index (see :class:`~cdrr_pin.sim.SimResult`).
_TRAJECTORY_ARRAYS = 4  # q_d, v_d, a_d and the hand path, sampled at dt by the planner


def check_size(s: Scenario, robot: CableRobot, duration: float | None = None) -> None:
    """Refuse a run whose arrays cannot fit in memory, before planning or simulating it.

    Raises:
        SizeError: The steps of ``duration`` (default: the scenario's) at the scenario's dt
            would need more memory than this machine has (the message gives both and what to
            change).
        InvalidArgument: ``duration`` is not a finite number > 0 within the scenario's.
    """
    from cdrr_pin.errors import InvalidArgument
    from cdrr_pin.sim.result import check_record_size

    dt, plan_dt = s.simulation.dt, s.trajectory.plan_dt

    if duration is not None:
        if (
            isinstance(duration, bool)
            or not isinstance(duration, int | float)
            or not math.isfinite(duration)
            or duration <= 0.0
        ):
            raise InvalidArgument(
                f"--duration must be a finite number of seconds > 0, got {duration!r}"
            )
        if duration < dt:
            raise InvalidArgument(
                f"--duration {duration:g} s is shorter than one time step dt = {dt:g} s "
                f"({s.source}): give at least {dt:g} s"
            )
        if duration > s.duration:
            raise InvalidArgument(
                f"--duration {duration:g} s is longer than the scenario's duration "
                f"{s.duration:g} s ({s.source}): give at most {s.duration:g} s"
            )
    if duration is not None and s.session.repetitions > 1:
        raise InvalidArgument(
            f"--duration cannot shorten a session ({s.source}: {s.session.repetitions} "
            f"repetitions of "
            f"{s.duration:g} s): lower [session] repetitions or the scenario's duration"
        )
    seconds = s.duration  # the plan covers the whole scenario, whatever is simulated
    check_record_size(
        seconds * s.session.repetitions / dt,
        robot.nq,
        robot.ncables,
        extra_per_step=_TRAJECTORY_ARRAYS * max(robot.nq, 3),
        what=f"{s.source}: duration {seconds:g} s at dt = {dt:g} s",
    )
    check_record_size(  # the planner's knots (q, the hand and their spline at each)
        seconds / plan_dt,
        robot.nq,
        0,
        extra_per_step=_TRAJECTORY_ARRAYS * max(robot.nq, 3),
        what=f"{s.source}: duration {seconds:g} s at trajectory.plan_dt = {plan_dt:g} s",
        change="shorten the scenario's duration or raise trajectory.plan_dt",
    )


def check_metric_windows(s: Scenario, duration: float | None = None) -> None:
    """Refuse a run that ends before a metric window of ``[metrics]`` starts.

    A window with fewer than two samples has no integral (:meth:`SimResult.metrics` gives NaN
    for it); ``cdrr-pin run`` calls this before planning anything, so a ``--duration`` shorter
    than ``metrics.track_from`` is refused with the reason instead of printing ``nan``.

    Raises:
        InvalidArgument: ``metrics.track_from`` or ``metrics.tension_from`` is later than the
            last step but one of the run (``duration``, default the scenario's).
    """
    from cdrr_pin.errors import InvalidArgument

    dt = s.simulation.dt
    if duration is not None and not (isinstance(duration, float | int) and duration > 0.0):
        return  # not a duration: check_size says why
    simulated = s.duration * s.session.repetitions if duration is None else float(duration)
    for key in ("track_from", "tension_from"):
        start = float(getattr(s.metrics, key))
        if start > simulated - dt + 1e-12:
            given = "--duration" if duration is not None else "duration"
            raise InvalidArgument(
                f"{s.source}: [metrics] {key} = {start:g} s is not inside the run "
                f"({given} {simulated:g} s): the integral from there would have no samples "
                f"(nan); simulate longer than {start + dt:g} s or lower [metrics] {key}"
            )
