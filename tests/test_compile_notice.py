"""The kernels say on the terminal when they compile (a cache miss), once per process."""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import pytest
from numba.core.caching import FunctionCache

import cdrr_pin._jit as jit
from cdrr_pin.allocation._kernels import linalg


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize(("stream", "shown"), [(_Terminal(), True), (io.StringIO(), False)])
def test_a_cache_miss_prints_the_notice_once_on_a_terminal(monkeypatch, stream, shown) -> None:
    cache = linalg.inputs_ok._cache  # a kernel's KernelCache
    assert isinstance(cache, jit.KernelCache)
    monkeypatch.setattr(jit, "_noticed", [])
    monkeypatch.setattr(jit.sys, "stderr", stream)
    hit = object()
    monkeypatch.setattr(FunctionCache, "load_overload", lambda self, sig, ctx: hit)
    assert cache.load_overload(None, None) is hit  # loaded from the cache: nothing said
    assert stream.getvalue() == ""
    monkeypatch.setattr(FunctionCache, "load_overload", lambda self, sig, ctx: None)
    assert cache.load_overload(None, None) is None  # a miss: numba compiles next
    assert cache.load_overload(None, None) is None
    expected = jit.COMPILING_NOTICE + "\n" if shown else ""
    assert stream.getvalue() == expected  # once, and only on a terminal


def test_an_allocator_binds_only_the_kernels_it_uses(paper_robot) -> None:
    """Compile only what a call needs: a feasible torque by the interval method never touches
    the exact method's entry points (the largest compile with a cold cache)."""
    import pickle

    import numpy as np

    from cdrr_pin import paper
    from cdrr_pin.allocation import LambdaIntervalAllocator

    alloc = LambdaIntervalAllocator.for_robot(paper_robot)
    assert not {"_exact_into", "_exact_into_packed", "_interval_into"} & set(vars(alloc))
    A, tau = paper_robot.structure_matrix(paper.PHI0), paper_robot.gravity(paper.PHI0)
    first = alloc.solve(A, tau)
    assert first.status == "optimal" and first.method == "interval"
    assert "_interval_into" in vars(alloc) and "_exact_into" not in vars(alloc)
    again = pickle.loads(pickle.dumps(alloc))  # the entry points do not travel; they rebind
    assert "_interval_into" not in vars(again)
    np.testing.assert_array_equal(again.solve(A, tau).tensions, first.tensions)


@pytest.mark.parametrize(
    ("name", "options", "bound"),
    [
        ("active-set", {}, {"_inputs_ok", "_exact_into_packed"}),
        ("active-set", {"max_rate": 1e3, "dt": 1e-3}, {"_inputs_ok", "_exact_into"}),
        ("interval", {}, {"_inputs_ok", "_interval_into", "_exact_into"}),
        ("osqp", {}, {"_inputs_ok", "_interval_into", "_exact_into"}),
    ],
)
def test_warm_up_binds_the_kernels_the_allocator_may_call(paper_robot, name, options, bound):
    """warm_up compiles the row kernels a run of this allocator may call (fallbacks included)
    and no other: the exact method's packed entry point only for a fixed box."""
    from cdrr_pin import paper
    from cdrr_pin.allocation import make_allocator
    from cdrr_pin.control import make_controller
    from cdrr_pin.sim.loop import warm_up

    alloc = make_allocator(name, *paper_robot.tension_bounds, **options)
    controller = make_controller("pd_gravity", paper_robot)
    warm_up(controller, alloc, paper_robot, paper.PHI0)
    fields = {"_exact_into", "_exact_into_packed", "_interval_into", "_inputs_ok"}
    assert fields & set(vars(alloc)) == bound


def test_is_cached_reads_the_cache_index(tmp_path) -> None:
    """is_cached is False before numba compiled a signature into an empty cache, True after,
    and True in a new process from the index on disk (numba's own record of the compile)."""
    import subprocess
    import sys

    code = (
        "import sys, numpy as np\n"
        "from cdrr_pin._jit import is_cached\n"
        "from cdrr_pin.allocation._kernels import linalg\n"
        "x = np.ones(3)\n"
        "before = is_cached(linalg.norm, x)\n"
        "linalg.norm(x)\n"
        "print(before, is_cached(linalg.norm, x), is_cached(linalg.norm, np.ones(3, np.float32)))\n"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    runs = [
        subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
        for _ in range(2)
    ]
    assert [r.stdout.split() for r in runs] == [
        ["False", "True", "False"],
        ["True", "True", "False"],
    ], [r.stderr for r in runs]


def test_row_kernel_waits_for_the_process_compiling_it(monkeypatch) -> None:
    """A kernel compiled in the background: its first use here waits for that process."""
    from cdrr_pin.allocation import row_kernels

    class Process:
        waited = False

        def wait(self) -> int:
            Process.waited = True
            return 0

    monkeypatch.setitem(row_kernels._pending, "inputs_ok", Process())
    row_kernels.row_kernel.cache_clear()
    fn = row_kernels.row_kernel("inputs_ok")
    assert Process.waited and "inputs_ok" not in row_kernels._pending
    import numpy as np

    assert fn(np.eye(2), np.ones(2), 10.0) and not fn(np.eye(2), np.array([1.0, np.nan]), 10.0)


def test_a_second_thread_waits_for_the_process_too(monkeypatch) -> None:
    """Two threads binding the kernel while its process compiles (a thread pool of
    simulations): both wait for it, neither compiles it here meanwhile."""
    import threading

    from cdrr_pin.allocation import row_kernels

    entered, release = threading.Event(), threading.Event()

    class Process:
        def wait(self) -> int:
            entered.set()
            release.wait(10.0)
            return 0

    seen: list[bool] = []  # whether the process had ended when a thread compiled
    monkeypatch.setattr(
        row_kernels._jit, "compiled_for", lambda fn, *a: seen.append(release.is_set())
    )
    monkeypatch.setitem(row_kernels._pending, "inputs_ok", Process())
    bind = row_kernels.row_kernel.__wrapped__  # the cache would hide the second call
    first = threading.Thread(target=bind, args=("inputs_ok",))
    first.start()
    assert entered.wait(10.0)
    second = threading.Thread(target=bind, args=("inputs_ok",))
    second.start()
    second.join(0.5)  # the old code compiled at once here: the first had taken the process
    release.set()
    first.join(10.0)
    second.join(10.0)
    assert seen == [True, True] and "inputs_ok" not in row_kernels._pending


def test_a_forked_child_does_not_inherit_the_parents_compiles(monkeypatch) -> None:
    """The parent's compile processes are not a forked child's children: it neither waits for
    them nor kills them at its exit."""
    import os

    from cdrr_pin.allocation import row_kernels

    monkeypatch.setitem(row_kernels._pending, "exact_into", object())
    pid = os.fork()
    if pid == 0:  # the child: report and leave at once (no pytest clean-up here)
        os._exit(0 if not row_kernels._pending else 1)
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0
    assert "exact_into" in row_kernels._pending  # the parent's own is untouched


def test_nothing_compiles_in_the_background_when_it_is_cached(monkeypatch) -> None:
    """An entry point already compiled here (or cached) starts no process."""
    from cdrr_pin.allocation import row_kernels

    monkeypatch.setattr(row_kernels.subprocess, "Popen", None)  # a start would fail loudly
    monkeypatch.setattr(row_kernels, "usable_cpus", lambda: 4)  # a 1-core machine never starts one
    row_kernels.row_kernel("exact_into")  # compiled here (or loaded from the cache)
    assert row_kernels.compile_in_background(("exact_into", "inputs_ok")) == ()


def test_an_earlier_start_is_still_pending_for_the_warm_up(monkeypatch) -> None:
    """A compile started earlier (by prepare) is reported to the warm-up as pending, so that it
    compiles the rest first and does not wait for that process at once."""
    from cdrr_pin.allocation import row_kernels

    monkeypatch.setattr(row_kernels.subprocess, "Popen", None)  # a second start would fail
    monkeypatch.setattr(row_kernels, "usable_cpus", lambda: 4)
    monkeypatch.setitem(row_kernels._pending, "exact_into", object())
    assert row_kernels.compile_in_background(("inputs_ok", "exact_into")) == ("exact_into",)


def test_prepare_starts_the_compile_before_it_plans(monkeypatch) -> None:
    """The exact method starts compiling as soon as the allocator is built: the planning and
    the checks of the case overlap it."""
    from cdrr_pin.paper.scenario import load_paper_scenario
    from cdrr_pin.scenario import prepare as prep

    order: list[str] = []
    plan = prep.build_trajectory

    def planned(*args, **kwargs):
        order.append("plan")
        return plan(*args, **kwargs)

    monkeypatch.setattr(prep, "build_trajectory", planned)
    monkeypatch.setattr(prep, "start_compiling", lambda alloc: order.append(type(alloc).__name__))
    prep.prepare(load_paper_scenario(), "6.1.2_lyapunov", duration=0.01)
    assert order == ["OsqpAllocator", "plan"]


def test_the_checks_start_the_compile_before_any_robot_is_built(monkeypatch) -> None:
    """Before the first case is prepared, each case's allocator (with a placeholder box) says
    which kernels to start compiling: the robot's loading and the planning overlap it too."""
    from cdrr_pin.paper.scenario import load_paper_scenario
    from cdrr_pin.scenario import prepare as prep
    from cdrr_pin.scenario import runner

    order: list[str] = []
    build = prep.build_robot

    def built(*args, **kwargs):
        order.append("robot")
        return build(*args, **kwargs)

    monkeypatch.setattr(prep, "build_robot", built)
    monkeypatch.setattr(prep, "start_compiling", lambda alloc: order.append(alloc.name))
    monkeypatch.setattr(runner, "warm", lambda p: False)
    s = load_paper_scenario()
    checks = [("a", s, "6.1.2_lyapunov", None), ("b", s, "6.1.2_lyapunov", "interval")]
    runner.prepare_checked(checks, duration=0.01)
    assert order[:3] == ["osqp", "interval", "robot"]


def test_an_allocator_that_cannot_be_built_is_left_to_prepare(monkeypatch) -> None:
    """start_compiling_for skips what it cannot build; prepare reports it, naming the case."""
    from cdrr_pin.errors import ScenarioCheckFailed
    from cdrr_pin.paper.scenario import load_paper_scenario
    from cdrr_pin.scenario import prepare as prep
    from cdrr_pin.scenario import runner

    started: list[str] = []
    monkeypatch.setattr(prep, "start_compiling", lambda alloc: started.append(alloc.name))
    s = load_paper_scenario()
    prep.start_compiling_for([(s, "6.1.2_lyapunov", "no-such"), (s, "no-such-case", None)])
    assert started == []
    with pytest.raises(ScenarioCheckFailed, match=r"case 'x'.*no-such"):
        runner.prepare_checked([("x", s, "6.1.2_lyapunov", "no-such")], duration=0.01)


_BOX_OPTIONS = (
    {},
    {"max_rate": 100.0},
    {"max_rate": 0.0},
    {"reference": "previous"},
    {"reference": "mid"},
    {"reference": [10.0] * 4},
    {"weights": [1.0, 2.0, 3.0, 4.0]},
    {"reference": "previous", "max_rate": 5.0},
    {"strict": True},
)


@pytest.mark.parametrize("options", _BOX_OPTIONS, ids=lambda o: ",".join(o) or "none")
def test_the_placeholder_box_asks_for_the_kernels_of_the_real_allocator(
    paper_robot, options
) -> None:
    """start_compiling_for builds each allocator with bounds 0 and 1 N: its row kernels must be
    those of the allocator built with the robot's bounds (a rate limit or a "previous"
    reference changes the active set's kernel), else the early compile is of a kernel the run
    never calls, or misses the one it calls."""
    from cdrr_pin._toml import read_toml
    from cdrr_pin.allocation import ALLOCATOR_NAMES
    from cdrr_pin.errors import CdrrError, ScenarioError
    from cdrr_pin.paper.scenario import paper_scenario_path
    from cdrr_pin.scenario.build import allocator_with_bounds, build_allocator
    from cdrr_pin.scenario.config import parse_scenario
    from cdrr_pin.sim.warmup import _row_kernels

    path = paper_scenario_path()
    data = read_toml(path, "scenario file", lambda f, msg: ScenarioError(f, "(file)", msg))
    data.setdefault("simulation", {})["allocator_options"] = options
    s = parse_scenario(data, str(path), path.parent)
    f_min, f_max = paper_robot.tension_bounds
    assert paper_robot.ncables == 4 and f_min.min() > 0.0 and f_max.max() > 1.0  # not 0..1

    def kernels(build, *args):
        try:
            return _row_kernels(build(*args))
        except CdrrError as exc:  # refused by both, or the placeholder's start is lost only
            return type(exc).__name__

    compared = 0
    for name in (n for n in ALLOCATOR_NAMES if not n.startswith("qpsolvers")):
        real = kernels(build_allocator, s, paper_robot, name)
        placeholder = kernels(allocator_with_bounds, s, 0.0, 1.0, name)
        assert placeholder == real, name
        compared += isinstance(real, tuple) and bool(real)
    assert compared >= 3  # osqp, active-set, interval have row kernels


_ORPHAN = """
import os, sys
from cdrr_pin.allocation import row_kernels
row_kernels._spawn(("exact_into",))
print(row_kernels._pending["exact_into"].pid, flush=True)
{end}
"""


@pytest.mark.parametrize(
    "end",
    ["os._exit(0)", "sys.exit(0)"],  # killed (no clean-up: the child sees it), or a normal exit
    ids=["parent-killed", "parent-exits"],
)
def test_the_background_compile_ends_with_its_parent(tmp_path, end) -> None:
    """The compile does not outlive the process that wanted it (the cache stays whole: numba
    writes each entry to a temporary file, then renames it)."""
    import os
    import time

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}  # empty: compiling takes > 10 s
    run = subprocess.run(
        [sys.executable, "-c", _ORPHAN.format(end=end)],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr
    pid = int(run.stdout.split()[0])
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return
        if Path(f"/proc/{pid}/stat").exists():  # a zombie has ended too
            if Path(f"/proc/{pid}/stat").read_text().split()[2] == "Z":
                return
        time.sleep(0.2)
    os.kill(pid, 9)
    raise AssertionError(f"the background compile (pid {pid}) outlived its parent by 10 s")


def test_the_child_imports_this_cdrr_pin_after_a_chdir(monkeypatch, tmp_path) -> None:
    """A relative sys.path entry ('' of python -c or a REPL) finds another folder once the
    parent changed directory: the child must still import the parent's cdrr_pin (its kernels'
    hash and cache folder), not a cdrr_pin it finds in the new working directory."""
    from pathlib import Path

    from cdrr_pin import _jit
    from cdrr_pin.allocation import row_kernels

    fake = tmp_path / "cdrr_pin"
    fake.mkdir()
    marker = tmp_path / "imported-the-wrong-cdrr_pin"
    (fake / "__init__.py").write_text(f"open({str(marker)!r}, 'w').close()\n")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(row_kernels.sys, "path", ["", Path("not-a-str"), *row_kernels.sys.path])
    monkeypatch.setattr(row_kernels._jit, "notice_compiling", lambda: None)
    row_kernels._spawn(("inputs_ok",))  # its callees are few: loaded or compiled in seconds
    process = row_kernels._pending.pop("inputs_ok")
    assert process.wait(120) == 0
    assert not marker.exists()
    from cdrr_pin import _child

    assert _child.child_sys_path()[0] == _child.PACKAGE_PARENT == str(_jit.PACKAGE_DIR.parent)


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="reads /proc")
def test_a_compile_no_one_waits_for_leaves_no_zombie(monkeypatch) -> None:
    """The process ended and this one never used its kernel (its prepare failed in a notebook):
    it is reaped anyway, not left as a zombie until this process exits."""
    import time

    from cdrr_pin.allocation import row_kernels

    monkeypatch.setattr(row_kernels._jit, "notice_compiling", lambda: None)
    assert row_kernels._spawn(("inputs_ok",))
    process = row_kernels._pending.pop("inputs_ok")  # no one will wait for it here
    stat = f"/proc/{process.pid}/stat"
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline:
        try:
            with open(stat) as f:
                state = f.read().rsplit(")", 1)[1].split()[0]
        except FileNotFoundError:
            break  # ended and reaped
        if state == "Z":  # ended: a reaper has a moment to collect it
            time.sleep(2.0)
            assert not os.path.exists(stat), f"pid {process.pid} left as a zombie"
            break
        time.sleep(0.1)
    else:
        process.kill()
        raise AssertionError(f"the compile of inputs_ok (pid {process.pid}) ran over 120 s")
    assert process.returncode == 0


def test_the_child_caches_where_this_process_looks(monkeypatch, tmp_path) -> None:
    """NUMBA_CACHE_DIR set after the kernels were imported (a notebook's os.environ): this
    process still looks in the folder chosen at import, so the child must cache there too, not
    under the new NUMBA_CACHE_DIR (the parent would wait for it, then compile anyway)."""
    from pathlib import Path

    from cdrr_pin import _jit
    from cdrr_pin.allocation import row_kernels

    fn = row_kernels._example("inputs_ok")[0]
    if not isinstance(getattr(fn, "_cache", None), _jit.KernelCache):
        pytest.skip("no kernel cache in this process")
    here = Path(_jit.cache_dir(fn))
    assert not here.is_relative_to(tmp_path)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(row_kernels._jit, "notice_compiling", lambda: None)
    row_kernels._spawn(("inputs_ok",))
    process = row_kernels._pending.pop("inputs_ok")
    assert process.wait(120) == 0
    assert not list(tmp_path.rglob("*.nbi"))  # nothing cached where this process never looks
    env = _jit.cache_environment(fn)
    assert "NUMBA_CACHE_DIR" not in env or Path(env["NUMBA_CACHE_DIR"]) in here.parents


def test_a_cache_under_numba_cache_dir_is_passed_on_after_it_was_unset(monkeypatch) -> None:
    """The other way round: kernels cached under NUMBA_CACHE_DIR at import, the variable
    removed since: the child is given the folder this process uses."""
    from types import SimpleNamespace

    from cdrr_pin import _jit

    locator = _jit._UserDirLocator.__new__(_jit._UserDirLocator)
    locator.user_dir = "/somewhere/numba-cache"
    fn = SimpleNamespace(_cache=SimpleNamespace(_impl=SimpleNamespace(locator=locator)))
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    assert _jit.cache_environment(fn)["NUMBA_CACHE_DIR"] == "/somewhere/numba-cache"
    monkeypatch.setenv("NUMBA_CACHE_DIR", "/elsewhere")
    assert _jit.cache_environment(fn)["NUMBA_CACHE_DIR"] == "/somewhere/numba-cache"
    assert _jit.cache_environment(object())["NUMBA_CACHE_DIR"] == "/elsewhere"  # no cache: as is


def test_threads_preparing_at_once_start_one_process(monkeypatch) -> None:
    """Two threads of one process preparing cases on an empty cache (Dask's threads): one
    process compiles the exact method, both are told it is pending (the old check-then-start
    let both start one, the first left to run for nobody, out of _pending)."""
    import threading
    import time

    from cdrr_pin.allocation import row_kernels

    started: list[object] = []

    class Popen:
        def __init__(self, *args, **kwargs) -> None:
            time.sleep(0.3)  # the window in which the other thread checked
            started.append(self)

        def wait(self) -> int:  # the reaper's
            return 0

    monkeypatch.setattr(row_kernels, "_pending", {})
    monkeypatch.setattr(row_kernels.subprocess, "Popen", Popen)
    monkeypatch.setattr(row_kernels, "usable_cpus", lambda: 4)
    monkeypatch.setattr(row_kernels._jit, "is_cached", lambda fn, *a: False)
    monkeypatch.setattr(row_kernels._jit, "cache_dir", lambda fn: "somewhere")
    monkeypatch.setattr(row_kernels._jit, "notice_compiling", lambda: None)
    monkeypatch.setattr(row_kernels, "_parts", lambda name: ())
    told: list[tuple[str, ...]] = []
    threads = [
        threading.Thread(
            target=lambda: told.append(row_kernels.compile_in_background(("exact_into",)))
        )
        for _ in range(2)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join(10.0)
    assert len(started) == 1 and told == [("exact_into",), ("exact_into",)]
    assert row_kernels._pending == {"exact_into": started[0]}
