"""Build a scenario's objects and run its cases (one process per case, in parallel)."""

from __future__ import annotations

import math
import os
import queue as queue_mod
import sys
import time
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from multiprocessing import get_context
from typing import Any, TextIO, cast

import numpy as np

from cdrr_pin.allocation import Allocator, make_allocator
from cdrr_pin.control import Controller, make_controller
from cdrr_pin.model.robot import CableRobot, load_robot
from cdrr_pin.planning import (
    JointTrajectory,
    cross_body_reach_path,
    paper_hand_path,
    plan,
)
from cdrr_pin.scenario.config import CaseSpec, Scenario
from cdrr_pin.sim import (
    ConstantPlant,
    DisturbanceSchedule,
    MassScaleSchedule,
    MujocoPlant,
    NoDisturbance,
    PlantSchedule,
    SimResult,
    Simulation,
    periodic_disturbance,
)
from cdrr_pin.sim.loop import warm_up
from cdrr_pin.sim.result import STATUS_NAMES


def build_robot(s: Scenario) -> CableRobot:
    """The (nominal) robot of the scenario."""
    return load_robot(s.urdf, s.cables, hand_frame=s.hand_frame, joints=s.joints)


def initial_configuration(s: Scenario, robot: CableRobot) -> np.ndarray:
    """q0 [rad]: the scenario's, or phi0 for the paper's arm."""
    from cdrr_pin.errors import ScenarioError
    from cdrr_pin.paper import PHI0

    if s.q0 is None:
        if robot.nq != 3:
            raise ScenarioError(
                s.source, "initial.q0_deg", f"missing; the robot has {robot.nq} joints"
            )
        return PHI0.copy()
    if len(s.q0) != robot.nq:
        raise ScenarioError(
            s.source, "initial.q0_deg", f"expected {robot.nq} angles, got {len(s.q0)}"
        )
    return np.array(s.q0)


def build_trajectory(s: Scenario, robot: CableRobot, dt: float | None = None) -> JointTrajectory:
    """Plan the reference of the scenario, sampled at the simulation step."""
    q0 = initial_configuration(s, robot)
    path = paper_hand_path(robot, q0) if s.path == "paper" else cross_body_reach_path(robot, q0)
    return plan(
        robot, path, q0, s.duration, s.dt if dt is None else dt, params=s.planner, jla=s.jla
    )


def build_disturbance(s: Scenario) -> DisturbanceSchedule:
    """Ω(t) of the scenario (Eq. 6)."""
    d = s.disturbance
    if d.kind == "none":
        return NoDisturbance()
    return periodic_disturbance(d.kind, d.amplitude, d.frequency, d.start, d.end)


def build_plant(s: Scenario, robot: CableRobot, uncertainty: bool) -> PlantSchedule:
    """The plant: the nominal robot, or the scenario's mass-scale windows; integrated by MuJoCo
    with ``[simulation] plant = "mujoco"``."""
    schedule: PlantSchedule = (
        MassScaleSchedule(robot, s.uncertainty)
        if uncertainty and s.uncertainty
        else ConstantPlant(robot)
    )
    return MujocoPlant(schedule) if s.plant == "mujoco" else schedule


def build_controller(s: Scenario, label: str, robot: CableRobot) -> Controller:
    """The controller ``label`` of the scenario, with the nominal model."""
    spec = s.controllers[label]
    return make_controller(spec.kind, robot, **spec.params)


def build_allocator(s: Scenario, robot: CableRobot, name: str | None = None) -> Allocator:
    """The tension allocator, with the cable set's bounds."""
    f_min, f_max = robot.tension_bounds
    return make_allocator(name or s.allocator, f_min, f_max, **s.allocator_options)


def preflight(s: Scenario, case: CaseSpec, allocator: str | None = None) -> None:
    """Build everything a case needs except the plan, so that a bad file fails here, in the
    calling process, with its message (not in a worker after seconds of planning), and
    compile the simulation's kernels for it (:func:`cdrr_pin.sim.loop.warm_up`).

    Raises:
        CdrrError: Whatever building the robot, the initial state, the schedules, the
            controller or the allocator raises (the message names the file or key).
    """
    case = s.resolved(case)
    robot = build_robot(s)
    q0 = initial_configuration(s, robot)
    build_plant(s, robot, case.uncertainty)
    if case.disturbance:
        d = s.disturbance
        build_disturbance(s).values(np.array([d.start]), robot.ncables)
    controller = build_controller(s, case.controller, robot)
    alloc = build_allocator(s, robot, allocator or case.allocator)
    # compiled here once, the kernels are loaded from numba's cache by the workers
    warm_up(controller, alloc, robot, q0)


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
    robot = build_robot(s) if robot is None else robot
    traj = build_trajectory(s, robot) if trajectory is None else trajectory
    sim = Simulation(
        build_controller(s, case.controller, robot),
        build_allocator(s, robot, allocator or case.allocator),
        cast(Any, traj),
        build_plant(s, robot, case.uncertainty),
        build_disturbance(s) if case.disturbance else NoDisturbance(),
        dt=s.dt,
        integrator=s.integrator,
        cable_update=s.cable_update,
        q0=initial_configuration(s, robot),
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
    return result


def case_metrics(s: Scenario, result: SimResult) -> dict[str, Any]:
    """The scenario's metrics of a result (windows from ``[metrics]``)."""
    m: dict[str, Any] = dict(result.metrics(track_from=s.track_from, tension_from=s.tension_from))
    m["us_per_step"] = float(result.meta.get("us_per_step", math.nan))
    m["allocator"] = str(result.meta.get("allocator"))
    m["status_counts"] = {
        name: int(np.count_nonzero(result.status == code)) for code, name in enumerate(STATUS_NAMES)
    }
    return m


# --- parallel execution ---------------------------------------------------------------------


def _worker(
    s: Scenario,
    name: str,
    key: str,
    allocator: str | None,
    duration: float | None,
    out_dir: str | None,
    q: Any,
    keep: bool,
) -> CaseResult:
    started = time.perf_counter()
    last = [-1.0]

    def progress(frac: float) -> None:
        if q is not None and frac - last[0] >= 0.01:
            last[0] = frac
            q.put((key, frac))

    spec = s.case(name)
    result = simulate(s, spec, allocator=allocator, duration=duration, progress=progress)
    path = None
    if out_dir is not None:
        path = str(result.save(os.path.join(out_dir, f"{key}.npz")))
    metrics = case_metrics(s, result)
    return CaseResult(
        key, spec, metrics, path, time.perf_counter() - started, result if keep else None
    )


class Progress:
    """A one-line progress display on a terminal, or a line per finished case otherwise."""

    def __init__(
        self, names: Iterable[str], stream: TextIO | None = None, label: str = "running"
    ) -> None:
        self.fractions = dict.fromkeys(names, 0.0)
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.label = label
        self.started = time.perf_counter()
        self.done: list[str] = []

    def update(self, name: str, frac: float) -> None:
        self.fractions[name] = max(self.fractions.get(name, 0.0), frac)
        if self.tty:
            self._draw()

    def finish(self, name: str, note: str = "") -> None:
        self.fractions[name] = 1.0
        self.done.append(name)
        if self.tty:
            self._draw()
        else:
            print(
                f"[{len(self.done)}/{len(self.fractions)}] {name} done {note}",
                file=self.stream,
                flush=True,
            )

    def _draw(self) -> None:
        total = sum(self.fractions.values()) / max(len(self.fractions), 1)
        width = 30
        bar = "#" * round(total * width)
        elapsed = time.perf_counter() - self.started
        line = (
            f"\r{self.label} [{bar:<{width}}] {100 * total:5.1f}% "
            f"{len(self.done)}/{len(self.fractions)} cases, {elapsed:5.1f} s"
        )
        self.stream.write(line)
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


@dataclass(frozen=True)
class Task:
    """One simulation to run: a key for the results, a scenario and one of its cases."""

    key: str
    scenario: Scenario
    case: str
    allocator: str | None = None
    save: bool = True


def run_tasks(
    tasks: list[Task],
    out_dir: str | None = None,
    duration: float | None = None,
    workers: int | None = None,
    progress: Progress | None = None,
    keep_results: bool = False,
) -> dict[str, CaseResult]:
    """Run simulations in parallel (``workers`` processes, default all cores).

    Each worker plans its scenario's reference and runs one case; the .npz of a task with
    ``save`` is written atomically into ``out_dir`` (as ``KEY.npz``) when ``out_dir`` is given.
    """
    checked: set[tuple[int, str, str | None]] = set()
    for t in tasks:
        key = (id(t.scenario), t.case, t.allocator)
        if key not in checked:
            checked.add(key)
            preflight(t.scenario, t.scenario.case(t.case), t.allocator)
    workers = max(1, min(workers or os.cpu_count() or 1, len(tasks)))
    results: dict[str, CaseResult] = {}
    ctx = get_context("spawn")
    with ctx.Manager() as manager:
        q = manager.Queue() if progress is not None else None
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            futures: dict[Future[CaseResult], Task] = {
                pool.submit(
                    _worker,
                    t.scenario,
                    t.case,
                    t.key,
                    t.allocator,
                    duration,
                    out_dir if t.save else None,
                    q,
                    keep_results,
                ): t
                for t in tasks
            }
            pending = set(futures)
            try:
                while pending:
                    finished, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                    _drain(q, progress)
                    for fut in finished:
                        res = fut.result()
                        results[futures[fut].key] = res
                        if progress is not None:
                            progress.finish(futures[fut].key, f"({res.wall_time:.1f} s)")
            except BaseException:
                for fut in pending:
                    fut.cancel()
                raise
    if progress is not None:
        progress.close()
    return results


def run_cases(
    s: Scenario,
    names: Iterable[str],
    out_dir: str | None = None,
    allocator: str | None = None,
    duration: float | None = None,
    workers: int | None = None,
    progress: Progress | None = None,
    keep_results: bool = False,
) -> dict[str, CaseResult]:
    """Run the distinct cases among ``names`` in parallel and return them by name; a case with
    ``same_as`` gets the result of its target (one simulation for both)."""
    names = list(names)
    distinct: list[str] = []
    for n in names:
        simulated = s.resolved(s.case(n)).name
        if simulated not in distinct:
            distinct.append(simulated)
    results = run_tasks(
        [Task(n, s, n, allocator) for n in distinct],
        out_dir,
        duration,
        workers,
        progress,
        keep_results,
    )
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


def _drain(q: Any, progress: Progress | None) -> None:
    if q is None or progress is None:
        return
    while True:
        try:
            name, frac = q.get_nowait()
        except (queue_mod.Empty, EOFError, OSError):
            return
        progress.update(name, frac)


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
