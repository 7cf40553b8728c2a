"""A sweep task carries no plan: the process that runs it plans the motion once and keeps it.

The sweep of ``tests/sweeps/small.toml`` is 4 samples x 2 controllers of 0.2 s on the paper's
arm; its sampled values (masses, disturbance, gains) leave the motion as it is, so all its runs
have one plan key. Sample 3 multiplies K_D by 20, which the loop's time-step check refuses
after the plan is made.
"""

from __future__ import annotations

import collections
import itertools
import os
import pickle
import threading
import time
from pathlib import Path
from typing import Any

import pytest

from cdrr_pin.executor import LocalExecutor
from cdrr_pin.scenario import motion
from cdrr_pin.scenario import prepare as prepare_module
from cdrr_pin.scenario.build import build_robot
from cdrr_pin.sweep import load_sweep, parse_sweep
from cdrr_pin.sweep import task as task_module
from cdrr_pin.sweep.plan_cache import PlanCache
from cdrr_pin.sweep.runner import pending_tasks
from cdrr_pin.sweep.task import prepare_task, run_task, vary

SWEEPS = Path(__file__).parent / "sweeps"


@pytest.fixture
def planned(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """The scenarios planned (prepare's build_trajectory counted), in a process whose plan
    cache starts empty, as a new worker's does."""
    calls: list[Any] = []
    original = prepare_module.build_trajectory

    def counted(s: Any, robot: Any, dt: float | None = None) -> Any:
        calls.append(s)
        return original(s, robot, dt)

    monkeypatch.setattr(prepare_module, "build_trajectory", counted)
    monkeypatch.setattr(task_module, "PROCESS_PLANS", PlanCache())
    return calls


def _through_a_pipe(task: Any) -> Any:
    return pickle.loads(pickle.dumps(task, protocol=pickle.HIGHEST_PROTOCOL))


# --- the cache ---------------------------------------------------------------------------


def test_the_cache_keeps_the_last_plans_used_and_drops_the_oldest() -> None:
    cache = PlanCache(size=2)
    made: list[str] = []

    def make(name: str) -> Any:
        def run(plans: dict[Any, Any]) -> Any:
            if ("pk",) not in plans:
                made.append(name)
                plans[("pk",)] = f"plan {name}"
            return plans[("pk",)]

        return run

    assert cache.use("a", ("pk",), make("a")) == "plan a"
    assert cache.use("b", ("pk",), make("b")) == "plan b"
    assert cache.use("a", ("pk",), make("a")) == "plan a"  # kept; "a" is now the newest
    assert cache.use("c", ("pk",), make("c")) == "plan c"  # drops "b", the least recent
    assert made == ["a", "b", "c"]
    assert "a" in cache and "c" in cache and "b" not in cache and len(cache) == 2
    assert cache.use("b", ("pk",), make("b")) == "plan b"  # planned again
    assert made == ["a", "b", "c", "b"]


def test_a_plan_made_before_a_later_check_fails_is_kept() -> None:
    cache = PlanCache()

    def plans_then_fails(plans: dict[Any, Any]) -> None:
        plans[("pk",)] = "the plan"
        raise RuntimeError("time-step check")

    with pytest.raises(RuntimeError, match="time-step check"):
        cache.use("k", ("pk",), plans_then_fails)
    assert cache.use("k", ("pk",), lambda plans: plans) == {("pk",): "the plan"}


def test_threads_of_one_process_plan_a_missing_plan_once() -> None:
    cache = PlanCache()
    made: list[int] = []
    got: list[Any] = []

    def slow(plans: dict[Any, Any]) -> Any:
        if ("pk",) not in plans:
            made.append(threading.get_ident())
            time.sleep(0.2)  # [s] the others arrive while it plans
            plans[("pk",)] = object()
        return plans[("pk",)]

    threads = [
        threading.Thread(target=lambda: got.append(cache.use("k", ("pk",), slow))) for _ in range(4)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(made) == 1
    assert len(got) == 4 and all(g is got[0] for g in got)


# --- sweep runs in one process -----------------------------------------------------------


def test_a_second_run_plans_nothing_and_records_what_it_records_planning_alone(
    planned: list[Any], monkeypatch: pytest.MonkeyPatch
) -> None:
    sweep = load_sweep(SWEEPS / "small.toml")
    first, second = itertools.islice(pending_tasks(sweep, set()), 0, 3, 2)  # samples 0, 1
    assert (first.index, second.index) == (0, 1)
    assert run_task(_through_a_pipe(first))["status"] == "ok"
    assert len(planned) == 1
    kept = run_task(_through_a_pipe(second))
    assert len(planned) == 1  # the process's plan

    monkeypatch.setattr(task_module, "PROCESS_PLANS", PlanCache())  # a new process
    alone = run_task(_through_a_pipe(second))
    assert len(planned) == 2
    assert kept["status"] == alone["status"] == "ok"
    assert kept["metrics"] == alone["metrics"]
    # what travels: the sweep and the sample, not the plan (this one alone pickles to more)
    plan_bytes = len(pickle.dumps(prepare_task(second).plan))
    assert len(pickle.dumps(second)) < plan_bytes / 10


def test_a_run_refused_after_planning_leaves_its_plan_to_the_next(planned: list[Any]) -> None:
    sweep = load_sweep(SWEEPS / "small.toml")
    tasks = {(t.index, t.controller): t for t in pending_tasks(sweep, set())}
    refused = run_task(tasks[3, "lyapunov"])  # K_D x 20: the loop's time-step check
    assert refused["status"] == "failed" and refused["error"]["type"] == "UnstableTimeStep"
    assert run_task(tasks[0, "lyapunov"])["status"] == "ok"
    assert len(planned) == 1


def test_two_sweeps_in_one_process_each_get_their_own_plan(
    planned: list[Any], tmp_path: Path
) -> None:
    """Another base (another start q0) and another seed of the same base: neither takes the
    plan of the sweep run before it in the process."""
    text = (SWEEPS / "short_base.toml").read_text()
    moved = text.replace("q0_deg = [-10.0, 150.0, 280.0]", "q0_deg = [-5.0, 140.0, 275.0]")
    assert moved != text
    (tmp_path / "moved_base.toml").write_text(moved)
    data = {"base": str(SWEEPS / "short_base.toml"), "controllers": ["lyapunov"], "samples": 1}
    sweeps = [
        parse_sweep({**data, "name": "a", "seed": 1}),
        parse_sweep({**data, "name": "b", "seed": 1, "base": str(tmp_path / "moved_base.toml")}),
        parse_sweep({**data, "name": "c", "seed": 2}),
    ]
    plans = [prepare_task(next(pending_tasks(s, set()))).plan for s in sweeps]
    assert len(planned) == 3
    for sweep, plan in zip(sweeps, plans, strict=True):  # each its own base's, made here
        base = vary(sweep, {})
        own = motion.build_trajectory(base, build_robot(base))
        assert plan.q.tobytes() == own.q.tobytes()
    assert plans[0].q.tobytes() != plans[1].q.tobytes()


# --- local worker processes --------------------------------------------------------------

_PLANNED_HERE: list[int] = []


def _counting_run(task: Any) -> dict[str, Any]:
    """run_task in a worker process, with that process's planner calls counted (into the
    record's timing, beside its pid)."""
    if not _PLANNED_HERE:
        original = prepare_module.build_trajectory

        def counted(*args: Any, **kwargs: Any) -> Any:
            _PLANNED_HERE[0] += 1
            return original(*args, **kwargs)

        prepare_module.build_trajectory = counted  # type: ignore[assignment]
        _PLANNED_HERE.append(0)
    record = run_task(task)
    record["timing"]["planned_in_process"] = _PLANNED_HERE[0]
    assert record["timing"]["pid"] == os.getpid()
    return record


def test_each_worker_process_plans_the_sweeps_motion_once() -> None:
    sweep = load_sweep(SWEEPS / "small.toml")
    tasks = list(pending_tasks(sweep, set()))
    with LocalExecutor(2) as ex:  # all queued at once: each worker takes the next as it frees
        records = [ex.result(h) for h in [ex.submit(_counting_run, t) for t in tasks]]
    assert len(records) == sweep.total == 8
    planned_by_pid: dict[int, list[int]] = collections.defaultdict(list)
    for record in records:
        timing = record["timing"]
        planned_by_pid[timing["pid"]].append(timing["planned_in_process"])
    assert os.getpid() not in planned_by_pid  # the runs ran in workers
    assert max(len(counts) for counts in planned_by_pid.values()) >= 2  # a worker ran several
    assert all(set(counts) == {1} for counts in planned_by_pid.values())
