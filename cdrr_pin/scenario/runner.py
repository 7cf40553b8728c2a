"""Build a scenario's objects, check every case, and run them on an executor (in parallel)."""

from __future__ import annotations

import math
import os
import time
import warnings
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from cdrr_pin.drive import drive
from cdrr_pin.model.robot import CableRobot
from cdrr_pin.planning import JointTrajectory
from cdrr_pin.progress import RunProgress
from cdrr_pin.scenario.actuation import loop_options
from cdrr_pin.scenario.build import (
    build_allocator,
    build_controller,
    build_disturbance,
    build_plant,
    build_robot,
    check_size,
)
from cdrr_pin.scenario.config import CaseSpec, Scenario
from cdrr_pin.scenario.motion import build_trajectory, initial_configuration
from cdrr_pin.scenario.therapy import (
    build_joint_torques,
    build_reference,
    session_meta,
    session_metrics,
)
from cdrr_pin.sim import (
    NoDisturbance,
    SimResult,
    Simulation,
)
from cdrr_pin.sim.loop import warm_up
from cdrr_pin.sim.result import STATUS_NAMES

if TYPE_CHECKING:
    from cdrr_pin.executor import Executor


def preflight(s: Scenario, case: CaseSpec, allocator: str | None = None) -> None:
    """Check one case as :func:`check_cases` does (build, plan, time step, first allocation).

    Raises:
        ScenarioCheckFailed: What is wrong with the case (the message names the file or key).
    """
    check_cases([(case.name, s, case.name, allocator)])


@dataclass(frozen=True)
class CaseResult:
    """A finished case: its metrics, where its .npz is (if saved) and the run's wall time."""

    name: str
    spec: CaseSpec
    metrics: dict[str, float]
    npz: str | None
    wall_time: float
    result: SimResult | None = None


def simulate(
    s: Scenario,
    case: CaseSpec,
    allocator: str | None = None,
    duration: float | None = None,
    progress: Callable[[float], None] | None = None,
    robot: CableRobot | None = None,
    trajectory: JointTrajectory | None = None,
) -> SimResult:
    """Run one case of a scenario and return its :class:`SimResult`."""
    case = s.resolved(case)
    robot = build_robot(s, case) if robot is None else robot
    check_size(s, robot, duration)
    traj = build_trajectory(s, robot) if trajectory is None else trajectory
    reference = build_reference(s, traj)
    sim = Simulation(
        build_controller(s, case.controller, robot),
        build_allocator(s, robot, allocator or case.allocator),
        reference,
        build_plant(s, robot, case.uncertainty),
        build_disturbance(s) if case.disturbance else NoDisturbance(),
        dt=s.simulation.dt,
        integrator=s.simulation.integrator,
        cable_update=s.simulation.cable_update,
        q0=initial_configuration(s, robot),
        joint_torques=build_joint_torques(
            s, case, robot, reference, initial_configuration(s, robot)
        ),
        **loop_options(s, robot),
    )
    result = sim.run(duration=duration, progress=progress)
    result.meta.update(
        {
            "scenario": s.name,
            "case": case.name,
            "controller_label": case.controller,
            "uncertainty": case.uncertainty,
            "disturbance_on": case.disturbance,
        }
    )
    result.meta.update(session_meta(s, case))
    return result


def case_metrics(s: Scenario, result: SimResult) -> dict[str, Any]:
    """The scenario's metrics of a result (windows from ``[metrics]``); with a session or a
    patient, ``repetitions`` holds the metrics of each repetition
    (:func:`cdrr_pin.patient.session.repetition_metrics`)."""
    windows = s.metrics
    m: dict[str, Any] = dict(
        result.metrics(track_from=windows.track_from, tension_from=windows.tension_from)
    )
    if "repetitions" in result.meta:
        m["repetitions"] = session_metrics(result, build_robot(s, s.case(result.meta["case"])))
    m["us_per_step"] = float(result.meta.get("us_per_step", math.nan))
    m["allocator"] = str(result.meta.get("allocator"))
    m["status_counts"] = {
        name: int(np.count_nonzero(result.status == code)) for code, name in enumerate(STATUS_NAMES)
    }
    return m


def plan_key(s: Scenario, case: CaseSpec | None = None) -> tuple[Any, ...]:
    """What a case's reference depends on (cases with equal keys share one plan):
    :meth:`Scenario.plan_key`, from the sections the planner reads and the case's patient."""
    return s.plan_key(None if case is None else s.resolved(case))


def check_cases(
    checks: Iterable[tuple[str, Scenario, str, str | None]],
    duration: float | None = None,
    plans: dict[tuple[Any, ...], JointTrajectory] | None = None,
) -> list[str]:
    """Check every case before the first one starts; report all the problems at once.

    For each (label, scenario, case, allocator): the robot, the initial state, the size of the run,
    the controller and the allocator are built, the reference is planned (once per scenario),
    the loop's time-step check is run (the one :class:`~cdrr_pin.sim.Simulation` runs) and the
    allocation at t = 0 (the controller's first torque at q0 with A(q0)) is solved. An
    allocation that raises (a strict allocator on an infeasible torque, a redundancy the
    allocator cannot handle) is a problem; one that is merely infeasible is not (the loop
    applies the least-wrench-error tensions and records the step as infeasible, as the
    paper's runs do in their first milliseconds, when the reference starts moving and the arm
    is at rest): it is returned as a note.

    Args:
        checks: (label, scenario, case name, allocator override) of each case.
        duration: The simulated time asked for [s] (default: each scenario's).
        plans: Filled with the references planned, by :func:`plan_key` (for reuse).

    Returns:
        Notes: the cases whose first allocation is infeasible, with status and residual.

    Raises:
        ScenarioCheckFailed: Any problem, all of them listed (case, what, what to change).
    """
    from cdrr_pin.errors import CdrrError, ScenarioCheckFailed

    problems: list[str] = []
    notes: list[str] = []
    plans = {} if plans is None else plans
    source = None
    for key_label, s, name, allocator in checks:
        source = source or s.source
        label = f"case {key_label!r}" + (f" ({s.source})" if s.source != source else "")
        try:
            case = s.resolved(s.case(name))
            robot = build_robot(s, case)
            q0 = initial_configuration(s, robot)
            check_size(s, robot, duration)
            plant = build_plant(s, robot, case.uncertainty)
            if case.disturbance:
                d = s.disturbance
                build_disturbance(s).values(np.array([d.start]), robot.ncables)
            controller = build_controller(s, case.controller, robot)
            alloc = build_allocator(s, robot, allocator or case.allocator)
            key = plan_key(s, case)
            if key not in plans:
                plans[key] = build_trajectory(s, robot)
            traj = plans[key]
            reference = build_reference(s, traj)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)  # the run itself warns
                Simulation(
                    controller,
                    alloc,
                    cast(Any, reference),
                    plant,
                    dt=s.simulation.dt,
                    integrator=s.simulation.integrator,
                    cable_update=s.simulation.cable_update,
                    q0=q0,
                    joint_torques=build_joint_torques(s, case, robot, reference, q0),
                    **loop_options(s, robot),
                )
            # compiled here once, the kernels load from numba's cache in the workers
            warm_up(controller, alloc, robot, q0)
            controller.reset()
            alloc.reset()
            v0 = np.zeros(robot.nv)
            tau = controller.torque(0.0, q0, v0, traj.q[0], traj.v[0], traj.a[0])
            try:
                first = alloc.solve(robot.structure_matrix(q0), tau)
            except CdrrError as exc:
                problems.append(f"{label}: the allocation at t = 0: {type(exc).__name__}: {exc}")
                continue
            finally:
                controller.reset()
                alloc.reset()
            if not first.ok:  # strict allocators raised above: the run goes on, say so
                notes.append(
                    f"{label}: the allocation at t = 0 is {first.status} (residual "
                    f"{first.residual:.3g} N m for tau = {np.round(tau, 3).tolist()} N m)"
                )
        except CdrrError as exc:
            problems.append(f"{label}: {exc}")
    if problems:
        raise ScenarioCheckFailed(source or "<scenario>", problems)
    return notes


# --- parallel execution ---------------------------------------------------------------------


@dataclass(frozen=True)
class Task:
    """One simulation to run: a key for the results, a scenario and one of its cases."""

    key: str
    scenario: Scenario
    case: str
    allocator: str | None = None
    save: bool = True


@dataclass(frozen=True)
class _Job:
    """What a worker needs for one task (picklable)."""

    task: Task
    duration: float | None
    keep: bool
    trajectory: JointTrajectory | None = None  # planned by the caller (else in the worker)

    @property
    def key(self) -> str:
        return self.task.key


def _run_job(job: _Job) -> CaseResult:
    """Simulate one task (in a worker); the result travels back when it is saved or kept."""
    from cdrr_pin.reporting import report

    started = time.perf_counter()
    last = [-1.0]
    key = job.task.key

    def progress(frac: float) -> None:
        if frac - last[0] >= 0.01 or frac >= 1.0:
            last[0] = frac
            report((key, frac))

    t = job.task
    spec = t.scenario.case(t.case)
    result = simulate(
        t.scenario,
        spec,
        allocator=t.allocator,
        duration=job.duration,
        progress=progress,
        trajectory=job.trajectory,
    )
    metrics = case_metrics(t.scenario, result)
    wall = time.perf_counter() - started
    return CaseResult(key, spec, metrics, None, wall, result if (t.save or job.keep) else None)


def _plan_of(t: Task) -> tuple[Any, ...]:
    return plan_key(t.scenario, t.scenario.case(t.case))


def run_tasks(
    tasks: list[Task],
    out_dir: str | None = None,
    duration: float | None = None,
    workers: int | None = None,
    progress: RunProgress | None = None,
    keep_results: bool = False,
    executor: Executor | None = None,
    log: Callable[[str], None] | None = None,
) -> dict[str, CaseResult]:
    """Run simulations on ``executor`` (default: ``workers`` local processes, all cores).

    Every task is checked first (:func:`check_cases`: nothing starts if any fails). The
    cases that start with an infeasible allocation (the paper's do: the reference moves at
    t = 0 while the arm is at rest) are reported through ``log`` when given, else as one
    :class:`RuntimeWarning`. The .npz
    of a task with ``save`` is written atomically into ``out_dir`` (as ``KEY.npz``) by this
    process when ``out_dir`` is given, so a Dask cluster needs no shared file system.
    An interruption (KeyboardInterrupt) stops the workers at once and is re-raised
    (:func:`cdrr_pin.drive.drive`'s ``"abandon"`` policy).
    """
    from cdrr_pin.executor import LocalExecutor

    seen: set[tuple[int, str, str | None]] = set()
    checks = []
    for t in tasks:
        k = (id(t.scenario), t.case, t.allocator)
        if k not in seen:
            seen.add(k)
            checks.append((t.key, t.scenario, t.case, t.allocator))
    plans: dict[tuple[Any, ...], JointTrajectory] = {}
    notes = check_cases(checks, duration, plans)
    if notes:
        note = (
            f"{len(notes)} case(s) start with an infeasible allocation (recorded as such, "
            "the least-wrench-error tensions applied):\n  " + "\n  ".join(notes)
        )
        if log is not None:
            log("note: " + note)
        else:
            warnings.warn(note, RuntimeWarning, stacklevel=2)
    own = executor is None
    ex: Executor = (
        LocalExecutor(max(1, min(workers or os.cpu_count() or 1, len(tasks))))
        if executor is None
        else executor
    )
    results: dict[str, CaseResult] = {}

    def store(t: Task, res: CaseResult) -> None:
        npz = None
        if out_dir is not None and t.save and res.result is not None:
            npz = str(res.result.save(os.path.join(out_dir, f"{t.key}.npz")))
        results[t.key] = CaseResult(
            res.name,
            res.spec,
            res.metrics,
            npz,
            res.wall_time,
            res.result if keep_results else None,
        )
        if progress is not None:
            progress.finish(t.key)

    def show(item: tuple[str, float]) -> None:  # (key, fraction) from _run_job's worker
        if progress is not None:
            progress.update(*item)

    jobs = ((_run_job, _Job(t, duration, keep_results, plans.get(_plan_of(t))), t) for t in tasks)
    try:  # all submitted at once: the workers never wait for this process to store a result
        drive(
            ex,
            jobs,
            store,
            in_flight=max(len(tasks), 1),
            on_progress=show,
            interrupt="abandon",
        )
    finally:
        if own:
            ex.close()
        if progress is not None:
            progress.close()
    return results


def case_durations(tasks: Iterable[Task], duration: float | None = None) -> dict[str, float]:
    """Simulated time of each task [s] (for :class:`~cdrr_pin.progress.RunProgress`)."""
    return {t.key: duration if duration else t.scenario.duration for t in tasks}


def run_cases(
    s: Scenario,
    names: Iterable[str],
    out_dir: str | None = None,
    allocator: str | None = None,
    duration: float | None = None,
    workers: int | None = None,
    progress: RunProgress | bool | None = None,
    keep_results: bool = False,
    executor: Executor | None = None,
    log: Callable[[str], None] | None = None,
) -> dict[str, CaseResult]:
    """Run the distinct cases among ``names`` in parallel and return them by name; a case with
    ``same_as`` gets the result of its target (one simulation for both).

    ``progress=True``: the default display (a bar on a terminal) labelled with the scenario.
    """
    names = list(names)
    distinct: list[str] = []
    for n in names:
        simulated = s.resolved(s.case(n)).name
        if simulated not in distinct:
            distinct.append(simulated)
    tasks = [Task(n, s, n, allocator) for n in distinct]
    bar = (
        RunProgress(s.name, case_durations(tasks, duration))
        if progress is True
        else (progress or None)
    )
    results = run_tasks(tasks, out_dir, duration, workers, bar, keep_results, executor, log)
    out: dict[str, CaseResult] = {}
    for n in names:
        spec = s.case(n)
        target = results[s.resolved(spec).name]
        out[n] = (
            target
            if target.name == n
            else CaseResult(n, spec, target.metrics, target.npz, target.wall_time, target.result)
        )
    return out


def metrics_table(results: Mapping[str, CaseResult]) -> str:
    """A plain-text table of the main metrics of each case."""
    head = (
        f"{'case':<42} {'int |E|^2 dt [m^2 s]':>21} {'int sum F^2 dt [N^2 s]':>23} "
        f"{'max F [N]':>9} {'max |E| [mm]':>12} {'infeas.':>7} {'fallb.':>6}"
    )
    lines = [head, "-" * len(head)]
    for name, r in results.items():
        m = r.metrics
        lines.append(
            f"{name:<42} {m['tracking_integral']:>21.4e} {m['tension_integral']:>23.1f} "
            f"{m['max_tension']:>9.2f} {1e3 * m['max_hand_error']:>12.3f} "
            f"{m['steps_infeasible']:>7d} {m['steps_fallback']:>6d}"
        )
    return "\n".join(lines)
