"""A case is prepared once, in the parent, and the worker runs what it receives.

The counts are those of the paper's scenario file (cdrr_pin/paper/paper.toml), read by hand:
8 cases, two of them ``same_as`` another (6 simulations), one motion for all (no patient,
no session), 5 cases with the disturbance on, 5 controller kinds, one allocator (osqp).
"""

from __future__ import annotations

import collections
import pickle
import sys
from collections.abc import Callable, Collection
from typing import Any

import numpy as np
import pytest

from cdrr_pin.allocation.osqp_ import OsqpAllocator
from cdrr_pin.executor import Executor
from cdrr_pin.paper.scenario import load_paper_scenario
from cdrr_pin.scenario import build, motion, runner
from cdrr_pin.scenario import prepare as prepare_module
from cdrr_pin.scenario.therapy import build_reference
from cdrr_pin.sim import NoDisturbance, Simulation, cosine_disturbance
from cdrr_pin.sim import loop as loop_module

BUILDERS = {
    "build_robot": build,
    "initial_configuration": motion,
    "check_size": build,
    "build_plant": build,
    "build_disturbance": build,
    "build_controller": build,
    "build_allocator": build,
    "build_trajectory": motion,
}


class InProcess(Executor):
    """Runs each task at once in this process, on a pickled copy of its argument (what a
    worker process receives), with ``phase["now"] = "worker"`` while it runs."""

    def __init__(self, phase: dict[str, str]) -> None:
        self.phase = phase
        self.values: list[Any] = []
        self.args: list[Any] = []

    def submit(self, fn: Callable[[Any], Any], arg: Any) -> int:
        arg = pickle.loads(pickle.dumps(arg))
        self.args.append(arg)
        self.phase["now"] = "worker"
        try:
            self.values.append(fn(arg))
        finally:
            self.phase["now"] = "parent"
        return len(self.values) - 1

    def wait(self, handles: Collection[Any], timeout: float) -> tuple[set[Any], set[Any]]:
        return set(handles), set()

    def result(self, handle: Any) -> Any:
        return self.values[handle]

    def cancel(self, handles: Collection[Any]) -> None:
        pass

    def close(self) -> None:
        pass


def _count(
    monkeypatch: pytest.MonkeyPatch,
    module: Any,
    name: str,
    counts: collections.Counter[str],
    phase: dict[str, str],
    everywhere: bool = True,
) -> None:
    """Count the calls of ``module.name`` in the parent, wherever the tree imported it (or
    only there); in the worker phase a call raises."""
    original = getattr(module, name)

    def counted(*args: Any, **kwargs: Any) -> Any:
        if phase["now"] == "worker":
            raise AssertionError(f"the worker called {name}")
        counts[name] += 1
        return original(*args, **kwargs)

    modules = list(sys.modules.values()) if everywhere else [module]
    for mod in modules:
        if getattr(mod, "__name__", "").startswith("cdrr_pin") and (
            getattr(mod, name, None) is original
        ):
            monkeypatch.setattr(mod, name, counted)


def test_a_run_of_the_paper_builds_each_case_once_in_the_parent_only(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    s = load_paper_scenario().with_changes(duration=0.5)  # a shorter plan, the same cases
    counts: collections.Counter[str] = collections.Counter()
    phase = {"now": "parent"}
    for name, module in BUILDERS.items():
        _count(monkeypatch, module, name, counts, phase)
    _count(monkeypatch, loop_module, "check_time_step", counts, phase)  # Simulation's check
    monkeypatch.setattr(prepare_module, "_WARM", set())  # as in a new process
    # the parent's warm-up (the loop's own, before its clock, runs in the worker)
    _count(monkeypatch, prepare_module, "warm_up", counts, phase, everywhere=False)
    ex = InProcess(phase)
    names = [c.name for c in s.cases]
    results = runner.run_cases(s, names, duration=0.002, executor=ex, log=lambda line: None)

    assert sorted(results) == sorted(names)
    # one per simulated case; build_trajectory once (one motion); initial_configuration once
    # per case and once more inside the planner
    expected = {
        "build_robot": 6,
        "initial_configuration": 7,
        "check_size": 6,
        "build_plant": 6,
        "build_disturbance": 5,
        "build_controller": 6,
        "build_allocator": 6,
        "build_trajectory": 1,
        "check_time_step": 6,
        "warm_up": 5,
    }
    assert dict(counts) == expected
    assert len(ex.args) == 6
    for job in ex.args:
        assert isinstance(job.prepared, prepare_module.PreparedCase)
    # same_as: the second name gets its target's run
    assert results["6.3_lyapunov"].metrics == results["6.1.2_lyapunov"].metrics
    assert results["6.3_lyapunov"].spec.same_as == "6.1.2_lyapunov"


def test_a_prepared_case_sent_to_a_worker_runs_as_the_loop_built_by_hand() -> None:
    """The checks (first allocation, warm-up) leave the case's objects as built: after a
    pickle round trip the run equals a Simulation composed by hand from the builders."""
    s = load_paper_scenario().with_changes(duration=0.5)
    case = s.case("6.1.2_lyapunov")
    prepared, notes = runner.prepare_checked([(case.name, s, case.name, None)], 0.05)
    assert len(notes) == 1 and "6.1.2_lyapunov" in notes[0]  # at rest, the reference moves
    got = pickle.loads(pickle.dumps(prepared[0])).run()

    robot = build.build_robot(s, case)
    q0 = motion.initial_configuration(s, robot)
    sim = Simulation(
        build.build_controller(s, case.controller, robot),
        build.build_allocator(s, robot),
        build_reference(s, prepared[0].plan),
        build.build_plant(s, robot, case.uncertainty),
        build.build_disturbance(s) if case.disturbance else NoDisturbance(),
        dt=s.simulation.dt,
        integrator=s.simulation.integrator,
        cable_update=s.simulation.cable_update,
        q0=q0,
    )
    ref = sim.run(duration=0.05)
    assert got.q.tobytes() == ref.q.tobytes()
    assert got.tensions.tobytes() == ref.tensions.tobytes()
    assert got.meta["case"] == "6.1.2_lyapunov"


def test_an_osqp_allocator_pickled_after_solving_solves_as_a_new_one() -> None:
    rng = np.random.default_rng(7)
    problems = [(rng.normal(size=(3, 4)), rng.normal(size=3)) for _ in range(5)]
    used = OsqpAllocator(1.0, 60.0)
    for A, tau in problems[::-1]:
        used.solve(A, tau)
    used.reset()
    copy = pickle.loads(pickle.dumps(used))
    fresh = OsqpAllocator(1.0, 60.0)
    for A, tau in problems:
        a, b = copy.solve(A, tau), fresh.solve(A, tau)
        assert a.tensions.tobytes() == b.tensions.tobytes()
        assert a.status == b.status


def test_the_papers_disturbance_pickles_and_keeps_its_values() -> None:
    omega = pickle.loads(pickle.dumps(cosine_disturbance(6.0, 0.5, 8.0, 9.0)))
    t = np.array([7.9, 8.0, 8.5, 8.99, 9.0])
    got = omega.values(t, 4)
    inside = np.array([False, True, True, True, False])
    expected = np.where(inside, 6.0 * np.cos(0.5 * t), 0.0)  # Ω = 6 cos(t/2) N in [8, 9) s
    np.testing.assert_array_equal(got, np.repeat(expected[:, None], 4, axis=1))


def test_a_case_made_in_python_with_an_unknown_controller_or_patient_is_named() -> None:
    """prepare() of a CaseSpec that is not the file's: an unknown controller label was a bare
    KeyError, an unknown patient was dropped silently (the case ran on the URDF's arm)."""
    from cdrr_pin.errors import ScenarioError
    from cdrr_pin.scenario.config import CaseSpec

    s = load_paper_scenario()
    with pytest.raises(ScenarioError, match=r"'x' names no controller.*'lyapnov'; controllers: "):
        prepare_module.prepare(s, CaseSpec("x", "lyapnov"), duration=0.01)
    with pytest.raises(ScenarioError, match=r"'y' names no patient.*'bob'; patients: none"):
        prepare_module.prepare(s, CaseSpec("y", "lyapunov", patient="bob"), duration=0.01)


def test_run_tasks_gives_each_task_its_own_prepared_case_whatever_the_order_returned(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The prepared cases are matched to the tasks by label: in the reverse order, each task
    still runs its own case (matched by position, each ran the other's); one missing is an
    internal error naming it, before anything is submitted."""
    from cdrr_pin.errors import InternalError

    s = load_paper_scenario().with_changes(duration=0.5)
    tasks = [runner.Task(n, s, n) for n in ("6.1.1_lyapunov", "6.2.1_computed_torque_like")]
    checked = runner.prepare_checked

    def reversed_order(*args: Any, **kwargs: Any) -> Any:
        prepared, notes = checked(*args, **kwargs)
        return prepared[::-1], notes

    monkeypatch.setattr(runner, "prepare_checked", reversed_order)
    ex = InProcess({"now": "parent"})
    results = runner.run_tasks(
        tasks, duration=0.002, executor=ex, keep_results=True, log=lambda line: None
    )
    for t in tasks:
        run = results[t.key].result
        assert run is not None and run.meta["case"] == t.case
        assert run.meta["controller_label"] == s.case(t.case).controller

    def one_dropped(*args: Any, **kwargs: Any) -> Any:
        prepared, notes = checked(*args, **kwargs)
        return prepared[1:], notes

    monkeypatch.setattr(runner, "prepare_checked", one_dropped)
    ex = InProcess({"now": "parent"})
    with pytest.raises(InternalError, match=r"no case for \['6.1.1_lyapunov'\]"):
        runner.run_tasks(tasks, duration=0.002, executor=ex, log=lambda line: None)
    assert ex.args == []


def test_run_tasks_refuses_two_tasks_under_one_key() -> None:
    from cdrr_pin.errors import InvalidArgument

    s = load_paper_scenario()
    tasks = [runner.Task("a", s, "6.1.1_lyapunov"), runner.Task("a", s, "6.1.2_lyapunov")]
    with pytest.raises(InvalidArgument, match=r"task key\(s\) 'a' given to more than one task"):
        runner.run_tasks(tasks, executor=InProcess({"now": "parent"}))


def test_two_controllers_of_one_kind_with_other_options_are_each_warmed(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """warm() keys on the controller's options, not its kind alone (with the kind alone, the
    second Lyapunov controller, K_P = 45, was never warmed: its kernels were left to the
    workers); a case with the same controller and allocator is not warmed again."""
    from cdrr_pin.scenario.config import CaseSpec
    from cdrr_pin.schema.controllers import ControllerSpec

    s = load_paper_scenario().with_changes(duration=0.5)
    base = s.controllers["lyapunov"]
    soft = ControllerSpec(kind="lyapunov", params={**base.params, "kp": 45.0})
    s = s.with_changes(controllers={**s.controllers, "soft": soft})
    warmed: list[object] = []
    monkeypatch.setattr(prepare_module, "_WARM", set())  # as in a new process
    monkeypatch.setattr(
        prepare_module, "warm_up", lambda controller, *rest: warmed.append(controller.params())
    )
    first = prepare_module.prepare(s, "6.1.1_lyapunov", duration=0.01)
    other = prepare_module.prepare(s, CaseSpec("soft_case", "soft"), duration=0.01)
    again = prepare_module.prepare(s, "6.1.2_lyapunov", duration=0.01)  # same controller
    assert [prepare_module.warm(p) for p in (first, other, again)] == [True, True, False]
    assert [w["kp"] for w in warmed] == [[90.0] * 3, [45.0] * 3]  # type: ignore[index]
