"""Check every case of a call, run them on an executor (in parallel), gather their results.

Each case is prepared once (:mod:`cdrr_pin.scenario.prepare`) in this process and the worker
runs the prepared case. The builders (``build_robot``, ``build_trajectory``, ...) are
re-exported here for the callers that import them from the runner.
"""

from __future__ import annotations

import collections
import math
import os
import time
import warnings
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from cdrr_pin.drive import drive
from cdrr_pin.model.robot import CableRobot
from cdrr_pin.planning import JointTrajectory
from cdrr_pin.progress import RunProgress
from cdrr_pin.scenario.build import build_allocator as build_allocator
from cdrr_pin.scenario.build import build_controller as build_controller
from cdrr_pin.scenario.build import build_disturbance as build_disturbance
from cdrr_pin.scenario.build import build_plant as build_plant
from cdrr_pin.scenario.build import build_robot
from cdrr_pin.scenario.build import check_size as check_size
from cdrr_pin.scenario.config import CaseSpec, Scenario
from cdrr_pin.scenario.motion import build_trajectory as build_trajectory
from cdrr_pin.scenario.motion import initial_configuration as initial_configuration
from cdrr_pin.scenario.prepare import (
    Plans,
    PreparedCase,
    first_allocation,
    prepare,
    start_compiling_for,
    warm,
)
from cdrr_pin.scenario.therapy import build_joint_torques as build_joint_torques
from cdrr_pin.scenario.therapy import build_reference as build_reference
from cdrr_pin.scenario.therapy import session_metrics
from cdrr_pin.sim import SimResult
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
    """Run one case of a scenario and return its :class:`SimResult` (:func:`prepare`, then
    :meth:`PreparedCase.run`); ``robot`` and ``trajectory`` replace the scenario's robot and
    plan when given."""
    plans = None if trajectory is None else {plan_key(s, case): trajectory}
    return prepare(s, case, allocator, duration, plans, robot=robot).run(progress)


def case_metrics(s: Scenario, result: SimResult, robot: CableRobot | None = None) -> dict[str, Any]:
    """The scenario's metrics of a result (windows from ``[metrics]``); with a session or a
    patient, ``repetitions`` holds the metrics of each repetition
    (:func:`cdrr_pin.patient.session.repetition_metrics`, on ``robot``, default the case's
    robot built again)."""
    windows = s.metrics
    m: dict[str, Any] = dict(
        result.metrics(track_from=windows.track_from, tension_from=windows.tension_from)
    )
    if "repetitions" in result.meta:
        robot = build_robot(s, s.case(result.meta["case"])) if robot is None else robot
        m["repetitions"] = session_metrics(result, robot)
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
    plans: Plans | None = None,
) -> list[str]:
    """Check every case before the first one starts; report all the problems at once.

    For each (label, scenario, case, allocator): the case is prepared (:func:`prepare`: the
    robot, the initial state, the size of the run, the plant, the controller and the
    allocator are built, the reference is planned once per plan key, the loop's time-step
    check is run) and the allocation at t = 0 (the controller's first torque at q0 with
    A(q0)) is solved (:func:`~cdrr_pin.scenario.prepare.first_allocation`). An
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
    return prepare_checked(checks, duration, plans)[1]


def prepare_checked(
    checks: Iterable[tuple[str, Scenario, str, str | None]],
    duration: float | None = None,
    plans: Plans | None = None,
) -> tuple[list[PreparedCase], list[str]]:
    """:func:`check_cases`, returning the prepared cases (in the order of ``checks``, named by
    their labels) with the notes; the kernels of each are compiled in this process once
    (:func:`~cdrr_pin.scenario.prepare.warm`), so that workers load them from numba's cache.

    Raises:
        ScenarioCheckFailed: As :func:`check_cases`.
    """
    from cdrr_pin.errors import CdrrError, ScenarioCheckFailed

    problems: list[str] = []
    notes: list[str] = []
    prepared: list[PreparedCase] = []
    plans = {} if plans is None else plans
    checks = list(checks)
    start_compiling_for((s, name, allocator) for _, s, name, allocator in checks)
    source = None
    for key_label, s, name, allocator in checks:
        source = source or s.source
        label = f"case {key_label!r}" + (f" ({s.source})" if s.source != source else "")
        try:
            p = prepare(s, name, allocator, duration, plans, name=key_label)
            warm(p)
            try:
                tau, first = first_allocation(p)
            except CdrrError as exc:
                problems.append(f"{label}: the allocation at t = 0: {type(exc).__name__}: {exc}")
                continue
            prepared.append(p)
            if not first.ok:  # strict allocators raised above: the run goes on, say so
                notes.append(
                    f"{label}: the allocation at t = 0 is {first.status} (residual "
                    f"{first.residual:.3g} N m for tau = {np.round(tau, 3).tolist()} N m)"
                )
        except CdrrError as exc:
            problems.append(f"{label}: {exc}")
    if problems:
        raise ScenarioCheckFailed(source or "<scenario>", problems)
    return prepared, notes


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
    """What a worker needs for one task (picklable): the prepared case, nothing to build."""

    key: str
    prepared: PreparedCase
    send_result: bool  # the SimResult travels back (to be saved or kept)


@dataclass(frozen=True)
class _Done:
    """What a worker sends back: the case's metrics, its wall time [s] and maybe its result."""

    metrics: dict[str, Any]
    wall_time: float
    result: SimResult | None


def _run_job(job: _Job) -> _Done:
    """Simulate one prepared task (in a worker)."""
    from cdrr_pin.errors import SimulationDiverged
    from cdrr_pin.reporting import report

    started = time.perf_counter()
    last = [-1.0]
    key = job.key

    def progress(frac: float) -> None:
        if frac - last[0] >= 0.01 or frac >= 1.0:
            last[0] = frac
            report((key, frac))

    p = job.prepared
    try:
        result = p.run(progress)
    except SimulationDiverged as exc:  # the loop's message names the step, not the case
        exc.args = (f"case {key!r} ({p.scenario.source}): {exc}",)
        raise
    metrics = case_metrics(p.scenario, result, p.robot)
    wall = time.perf_counter() - started
    return _Done(metrics, wall, result if job.send_result else None)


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
    """Run simulations on ``executor`` (default: ``workers`` local processes, one per usable CPU).

    Every task is checked first (:func:`check_cases`: nothing starts if any fails). The
    cases that start with an infeasible allocation (the paper's do: the reference moves at
    t = 0 while the arm is at rest) are reported through ``log`` when given, else as one
    :class:`RuntimeWarning`. The .npz
    of a task with ``save`` is written atomically into ``out_dir`` (as ``KEY.npz``) by this
    process when ``out_dir`` is given, so a Dask cluster needs no shared file system.
    An interruption (KeyboardInterrupt) or a failing case stops the workers at once and is
    re-raised (:func:`cdrr_pin.drive.drive`'s ``"abandon"`` policy); on a given ``executor``
    it cancels the cases not done yet instead and leaves the executor to the caller.
    """
    from cdrr_pin.executor import LocalExecutor, pool_size

    _check_keys_unique(tasks)
    label: dict[tuple[int, str, str | None], str] = {}  # a check's label: its first task's key
    checks: list[tuple[str, Scenario, str, str | None]] = []
    for t in tasks:
        if _check_of(t) not in label:
            label[_check_of(t)] = t.key
            checks.append((t.key, t.scenario, t.case, t.allocator))
    prepared, notes = prepare_checked(checks, duration)
    by_label = _by_label(prepared, label.values())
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
    ex: Executor = LocalExecutor(pool_size(len(tasks), workers)) if executor is None else executor
    results: dict[str, CaseResult] = {}

    def store(t: Task, done: _Done) -> None:
        npz = None
        if out_dir is not None and t.save and done.result is not None:
            npz = str(done.result.save(os.path.join(out_dir, f"{t.key}.npz")))
        results[t.key] = CaseResult(
            t.key,
            t.scenario.case(t.case),
            done.metrics,
            npz,
            done.wall_time,
            done.result if keep_results else None,
        )
        if progress is not None:
            progress.finish(t.key)

    def show(item: tuple[str, float]) -> None:  # (key, fraction) from _run_job's worker
        if progress is not None:
            progress.update(*item)

    def job(t: Task) -> _Job:
        return _Job(t.key, by_label[label[_check_of(t)]], t.save or keep_results)

    jobs = ((_run_job, job(t), t) for t in tasks)
    try:  # all submitted at once: the workers never wait for this process to store a result
        drive(
            ex,
            jobs,
            store,
            in_flight=max(len(tasks), 1),
            on_progress=show,
            interrupt="abandon",
            owned=own,  # a caller's executor is left usable, the caller closes it
        )
    finally:
        if own:
            ex.close()
        if progress is not None:
            progress.close()
    return results


def _check_of(t: Task) -> tuple[int, str, str | None]:
    """What a task's check and prepared case depend on: tasks with equal values share them."""
    return (id(t.scenario), t.case, t.allocator)


def _check_keys_unique(tasks: Iterable[Task]) -> None:
    """Each task has its own key (its result and its ``KEY.npz`` are stored under it).

    Raises:
        InvalidArgument: A key given to two tasks (named).
    """
    from cdrr_pin.errors import InvalidArgument

    counts = collections.Counter(t.key for t in tasks)
    twice = sorted(k for k, n in counts.items() if n > 1)
    if twice:
        raise InvalidArgument(
            f"run_tasks: task key(s) {', '.join(map(repr, twice))} given to more than one "
            "task; give each task its own key (its result and KEY.npz are stored under it)"
        )


def _by_label(prepared: list[PreparedCase], labels: Iterable[str]) -> dict[str, PreparedCase]:
    """The prepared cases by the label each was checked under (:attr:`PreparedCase.name`).

    Raises:
        InternalError: A label without a prepared case, or two cases under one label
            (:func:`prepare_checked` returns one case per check, named by its label).
    """
    from cdrr_pin.errors import InternalError

    by_label = {p.name: p for p in prepared}
    missing = [x for x in labels if x not in by_label]
    if missing or len(by_label) != len(prepared):
        raise InternalError(
            f"prepare_checked returned {len(prepared)} case(s) named "
            f"{sorted(p.name for p in prepared)}; no case for {missing}"
            + ("" if len(by_label) == len(prepared) else ", and a name given twice")
        )
    return by_label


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
        out[n] = target if target.name == n else replace(target, name=n, spec=spec)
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
