"""Prepare a case once: every object of its run, built and checked, ready to simulate.

:func:`prepare` resolves the case's name, builds the robot, the start state q0, the plant,
the disturbance, the controller, the allocator and the reference (a plan is shared by the
cases with equal :meth:`~cdrr_pin.scenario.config.Scenario.plan_key`), and composes them into
a :class:`~cdrr_pin.sim.Simulation`, whose constructor runs the loop's time-step check. The
size of the run (:func:`~cdrr_pin.scenario.build.check_size`) is checked once, before the
plan. The :class:`PreparedCase` it returns pickles: it is what a worker process receives and
runs (:meth:`PreparedCase.run`); nothing is built again from the scenario there.

The checks before a run (:func:`first_allocation`, :func:`warm`) work on copies of the
controller and the allocator, so the objects that run have seen no call before the loop's own
warm-up, whatever their ``reset`` keeps (an OSQP allocator keeps its solver, set up on its
first solve, across a reset).
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from cdrr_pin._types import FloatArray
from cdrr_pin.allocation import Allocation
from cdrr_pin.scenario.actuation import loop_options
from cdrr_pin.scenario.build import (
    allocator_with_bounds,
    build_allocator,
    build_controller,
    build_disturbance,
    build_plant,
    build_robot,
    check_size,
)
from cdrr_pin.scenario.config import CaseSpec, Scenario
from cdrr_pin.scenario.motion import build_trajectory, initial_configuration
from cdrr_pin.scenario.therapy import build_joint_torques, build_reference, session_meta
from cdrr_pin.sim import DisturbanceSchedule, NoDisturbance, SimResult, Simulation
from cdrr_pin.sim.warmup import start_compiling, warm_up

if TYPE_CHECKING:
    from cdrr_pin.allocation import Allocator
    from cdrr_pin.control import Controller
    from cdrr_pin.model.robot import CableRobot
    from cdrr_pin.planning import JointTrajectory

#: Plans by :meth:`Scenario.plan_key`, shared between the cases prepared with the same dict.
Plans = dict[tuple[Any, ...], "JointTrajectory"]


@dataclass(frozen=True)
class PreparedCase:
    """One case of a scenario, built and checked, ready to run (picklable).

    Attributes:
        name: The name it was asked under (a case name or a task's key).
        spec: The case as asked (it may be ``same_as`` another).
        case: The case simulated (``spec`` resolved).
        scenario: Its scenario.
        duration: Simulated time [s] (None: the reference's, i.e. the scenario's).
        robot: The nominal robot (the case's patient's arm when it has one).
        q0: The start configuration [rad].
        plan: The planned reference of one repetition.
        simulation: The loop, with the controller, allocator, plant, disturbance and the
            patient's torques; its time-step check has passed.
    """

    name: str
    spec: CaseSpec
    case: CaseSpec
    scenario: Scenario
    duration: float | None
    robot: CableRobot
    q0: FloatArray
    plan: JointTrajectory
    simulation: Simulation

    @property
    def controller(self) -> Controller:
        """The case's controller (the one the loop calls)."""
        return self.simulation.controller

    @property
    def allocator(self) -> Allocator:
        """The case's tension allocator (the one the loop calls)."""
        return self.simulation.allocator

    def run(self, progress: Callable[[float], None] | None = None) -> SimResult:
        """Simulate the case; the result's meta names the scenario, the case and its options.

        Args:
            progress: Called with the fraction done (0..1) about a hundred times.
        """
        result = self.simulation.run(duration=self.duration, progress=progress)
        c = self.case
        result.meta.update(
            {
                "scenario": self.scenario.name,
                "case": c.name,
                "controller_label": c.controller,
                "uncertainty": c.uncertainty,
                "disturbance_on": c.disturbance,
            }
        )
        result.meta.update(session_meta(self.scenario, c))
        return result


def prepare(
    scenario: Scenario,
    case: CaseSpec | str,
    allocator: str | None = None,
    duration: float | None = None,
    plans: Plans | None = None,
    *,
    robot: CableRobot | None = None,
    name: str | None = None,
) -> PreparedCase:
    """Build and check everything one case's run needs, once.

    Args:
        scenario: The scenario.
        case: One of its cases, or a case's name.
        allocator: The allocator's name instead of the case's (or the scenario's).
        duration: Simulate only this long [s] (default: the scenario's duration).
        plans: Plans by plan key: one found there is used, one planned here is added.
        robot: Use this nominal robot instead of building the scenario's.
        name: The name the case is asked under (default: the case's name).

    Raises:
        CdrrError: What cannot be built or does not pass a check (naming the file and key):
            ScenarioError, SizeError and InvalidArgument (check_size), UnstableTimeStep (the
            loop's time-step check), errors of the planner.
    """
    s = scenario
    spec = s.case(case) if isinstance(case, str) else case
    resolved = s.resolved(spec)
    if resolved not in s.cases:  # a case made in Python: the file's rules were not applied
        _check_case(s, resolved)
    robot = build_robot(s, resolved) if robot is None else robot
    q0 = initial_configuration(s, robot)
    check_size(s, robot, duration)
    plant = build_plant(s, robot, resolved.uncertainty)
    disturbance: DisturbanceSchedule = NoDisturbance()
    if resolved.disturbance:
        disturbance = build_disturbance(s)
        disturbance.values(np.array([s.disturbance.start]), robot.ncables)  # checks its shape
    controller = build_controller(s, resolved.controller, robot)
    alloc = build_allocator(s, robot, allocator or resolved.allocator)
    start_compiling(alloc)  # an empty kernel cache: meanwhile, while this process plans
    plans = {} if plans is None else plans
    key = s.plan_key(resolved)
    if key not in plans:
        plans[key] = build_trajectory(s, robot)
    plan = plans[key]
    reference = build_reference(s, plan)
    simulation = Simulation(
        controller,
        alloc,
        reference,
        plant,
        disturbance,
        dt=s.simulation.dt,
        integrator=s.simulation.integrator,
        cable_update=s.simulation.cable_update,
        q0=q0,
        joint_torques=build_joint_torques(s, resolved, robot, reference, q0),
        **loop_options(s, robot),
    )
    return PreparedCase(
        spec.name if name is None else name,
        spec,
        resolved,
        s,
        duration,
        robot,
        q0,
        plan,
        simulation,
    )


def start_compiling_for(cases: Iterable[tuple[Scenario, str, str | None]]) -> None:
    """Start compiling the largest row kernels that these cases' allocators may call in a second
    process, before any case is built (:func:`~cdrr_pin.sim.warmup.start_compiling`; nothing
    when they are in the cache): called before the first :func:`prepare` of a run, so that with
    an empty kernel cache the compile overlaps loading the robot and planning too.

    Args:
        cases: (scenario, case name, allocator name or None for the case's) per case.

    The allocators are built here with a placeholder box (bounds 0 and 1 N): which row kernels
    an allocator calls depends on its class and options only. A case or an allocator that
    cannot be built is left out here; :func:`prepare` reports it.
    """
    from cdrr_pin.errors import CdrrError

    for s, name, allocator in cases:
        try:
            resolved = s.resolved(s.case(name))
            alloc = allocator_with_bounds(s, 0.0, 1.0, allocator or resolved.allocator)
        except CdrrError:
            continue
        start_compiling(alloc)


def _check_case(s: Scenario, case: CaseSpec) -> None:
    """A case that is not one of the scenario's names its controller and its patient there.

    Raises:
        ScenarioError: An unknown controller label or patient (naming both lists).
    """
    from cdrr_pin.errors import ScenarioError

    if case.controller not in s.controllers:
        raise ScenarioError(
            s.source,
            "controllers",
            f"case {case.name!r} names no controller of the scenario: {case.controller!r}; "
            f"controllers: {', '.join(s.controllers)}",
        )
    if case.patient is not None and case.patient not in s.patients:
        known = ", ".join(s.patients) or "none ([patients.NAME] tables)"
        raise ScenarioError(
            s.source,
            "patients",
            f"case {case.name!r} names no patient of the scenario: {case.patient!r}; "
            f"patients: {known}",
        )


def first_allocation(p: PreparedCase) -> tuple[FloatArray, Allocation]:
    """The allocation at t = 0: the controller's first torque τ [N m] at q0 (at rest, on the
    plan's first sample) and its allocation with A(q0), on copies of the controller and the
    allocator (the case's own stay as built).

    Raises:
        CdrrError: The allocation raised (a strict allocator on an infeasible τ, a redundancy
            the allocator cannot handle).
    """
    controller, alloc = copy.deepcopy((p.controller, p.allocator))
    traj, q0 = p.plan, p.q0
    tau = controller.torque(0.0, q0, np.zeros(p.robot.nv), traj.q[0], traj.v[0], traj.a[0])
    return tau, alloc.solve(p.robot.structure_matrix(q0), tau)


_WARM: set[tuple[str, ...]] = set()
"""What :func:`warm` compiled in this process: numba's compiled kernels are per process."""


def warm(p: PreparedCase) -> bool:
    """Compile (or load from numba's cache) the kernels of the case's step in this process, once
    per controller (with its options), allocator (with its options) and kind of cable geometry
    (:func:`~cdrr_pin.sim.warmup.warm_up`, on copies of the controller and the allocator).

    Called in the parent before a pool starts, so the workers load the kernels from the cache
    instead of each compiling them. The controller's options are in the key, not only its
    kind: none of today's options changes the kernels a controller calls or their argument
    types (gains are 1-D arrays whether given as one value or one per joint), but an option
    that did would otherwise leave its kernels to each worker to compile. A warm-up whose
    kernels are all compiled costs about 10 ms.

    Returns:
        Whether it ran (False: these kernels were warm already).
    """
    key = (repr(p.controller), repr(p.allocator), type(p.robot.cable_geometry).__name__)
    if key in _WARM:
        return False
    controller, alloc = copy.deepcopy((p.controller, p.allocator))
    warm_up(controller, alloc, p.robot, p.q0)
    _WARM.add(key)
    return True
