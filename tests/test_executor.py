"""The executor layer shared by run, reproduce and sweep: local workers and a Dask cluster."""

from __future__ import annotations

import io
import os
import signal
import threading
import time
from types import SimpleNamespace

import numpy as np
import pytest
from hostile_inputs import SWEEPS, alive, short_data

from cdrr_pin.cli import main
from cdrr_pin.errors import InvalidArgument, ScenarioError, WorkerDied
from cdrr_pin.executor import DaskExecutor, LocalExecutor
from cdrr_pin.progress import RunProgress
from cdrr_pin.reporting import report
from cdrr_pin.scenario.config import parse_scenario
from cdrr_pin.scenario.runner import Task, case_durations, run_cases
from cdrr_pin.sim import SimResult


def _square(x: int) -> int:
    return x * x


def _reporting(n: int) -> int:
    for i in range(n):
        report(("k", i))
    return n


def _fails(message: str) -> None:
    raise ScenarioError("f.toml", "k", message)


def _dies(code: int) -> None:
    os._exit(code)


def _pid(_: object) -> int:
    time.sleep(0.2)
    return os.getpid()


def _sleep(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


def test_local_executor_runs_reports_and_reraises():
    with LocalExecutor(2) as ex:
        handles = [ex.submit(_square, i) for i in range(6)]
        assert [ex.result(h) for h in handles] == [i * i for i in range(6)]
        assert ex.result(ex.submit(_reporting, 3)) == 3
        assert ex.drain() == [("k", 0), ("k", 1), ("k", 2)]
        with pytest.raises(ScenarioError, match="key 'k': boom"):
            ex.result(ex.submit(_fails, "boom"))
        pids = {ex.result(ex.submit(_pid, None)) for _ in range(4)}
        assert os.getpid() not in pids and 1 <= len(pids) <= 2


def test_a_task_that_cannot_travel_is_named():
    from cdrr_pin.errors import InvalidArgument

    with LocalExecutor(1) as ex:
        with pytest.raises(InvalidArgument, match="cannot send"):
            ex.result(ex.submit(lambda x: x, 1))
        assert ex.result(ex.submit(_square, 4)) == 16
        # a case's task names the case (its key), not only the function that runs it
        job = SimpleNamespace(key="6.1.1_lyapunov", plant=threading.Lock())
        with pytest.raises(InvalidArgument, match=r"cannot send '6\.1\.1_lyapunov' \(_square\)"):
            ex.result(ex.submit(_square, job))


def test_a_dying_worker_is_named_and_replaced():
    with LocalExecutor(1) as ex:
        with pytest.raises(WorkerDied, match="exit code 7"):
            ex.result(ex.submit(_dies, 7))
        assert ex.result(ex.submit(_square, 3)) == 9  # a new worker took over


def _interrupted_by_the_group(_: object) -> None:
    """What a Ctrl-C to the process group does to a worker caught between its fork and its own
    session: SIGINT at its default disposition."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(10)


def test_a_worker_ended_by_sigint_is_the_users_interrupt_not_a_dead_worker():
    with LocalExecutor(1) as ex:
        with pytest.raises(KeyboardInterrupt):
            ex.result(ex.submit(_interrupted_by_the_group, None))
        with pytest.raises(WorkerDied, match="exit code 7"):  # any other end is still named
            ex.result(ex.submit(_dies, 7))


def test_abandon_kills_running_workers_at_once():
    ex = LocalExecutor(2)
    handles = [ex.submit(_sleep, 60.0) for _ in range(3)]
    deadline = time.monotonic() + 60
    while len(ex.pids) < 2 and time.monotonic() < deadline:
        time.sleep(0.01)
    pids = ex.pids
    ex.abandon()
    for p in pids:
        deadline = time.monotonic() + 30
        while alive(p) and time.monotonic() < deadline:
            time.sleep(0.01)
        assert not alive(p)
    assert all(h.done() for h in handles)


def test_workers_ignore_a_ctrl_c_sent_to_them():
    with LocalExecutor(1) as ex:
        h = ex.submit(_sleep, 0.5)
        deadline = time.monotonic() + 60
        while not ex.pids and time.monotonic() < deadline:
            time.sleep(0.01)
        os.kill(ex.pids[0], signal.SIGINT)
        assert ex.result(h) == 0.5


@pytest.fixture(scope="module")
def short():
    return parse_scenario(short_data(), source="short.toml", base=SWEEPS)


@pytest.fixture(scope="module")
def local_results(short, tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    return out, run_cases(short, ["lyapunov", "ctl_comp"], out_dir=str(out), workers=2)


class RecordingProgress(RunProgress):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.calls: list[tuple[str, float]] = []

    def update(self, key, frac):
        self.calls.append((key, frac))
        super().update(key, frac)


def test_progress_shows_simulated_time_within_a_case_and_the_cases(short):
    stream = io.StringIO()
    tasks = [Task("lyapunov", short, "lyapunov")]
    bar = RecordingProgress("short", case_durations(tasks), stream=stream, enabled=True)
    run_cases(short, ["lyapunov"], workers=1, progress=bar)
    inside = [f for k, f in bar.calls if 0.0 < f < 1.0]
    assert len(inside) >= 10 and inside == sorted(inside)  # the worker reported as it ran
    last = stream.getvalue().split("\r")[-1]
    assert "1/1 cases" in last and "0.2/0.2 sim s" in last and "100%" in last
    # half of a 0.2 s case is 0.1 simulated seconds on the bar
    half = RunProgress("h", {"a": 0.2, "b": 0.2}, stream=io.StringIO(), enabled=True)
    half.update("a", 0.5)
    half.finish("b")
    assert half._bar.n == pytest.approx(0.3) and half.done == 1


def test_a_case_that_diverges_in_a_worker_is_named(short):
    """The loop's SimulationDiverged names the step and the time; raised by one of several
    cases run in worker processes it did not say which case (nor which file)."""
    from cdrr_pin.errors import SimulationDiverged

    s = short.changed("disturbance", amplitude=1e6)  # [N] on every cable from t = 0.1 s
    with LocalExecutor(1) as ex, pytest.raises(SimulationDiverged) as caught:
        run_cases(s, ["lyapunov"], executor=ex, log=lambda line: None)
    assert str(caught.value).startswith("case 'lyapunov' (short.toml): simulation diverged at")
    assert 0.1 < caught.value.time < 0.2 and caught.value.result is not None


def test_a_large_task_goes_to_a_dask_cluster_without_distributeds_warning():
    """A prepared case carries its plan (17 MiB for the paper's): ``run --scheduler`` printed
    distributed's "UserWarning: Sending large graph of size 17.14 MiB ..." for each case."""
    import warnings

    import distributed

    big = np.arange(1_500_000, dtype=np.float64)  # 12 MB, above distributed's 10 MB threshold
    with (
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        with DaskExecutor(client=client) as ex, warnings.catch_warnings():
            warnings.simplefilter("error")  # any warning fails the test
            assert ex.result(ex.submit(np.sum, big)) == 1_500_000 * 1_499_999 / 2


def test_progress_is_quiet_off_a_terminal(short):
    stream = io.StringIO()
    bar = RunProgress("short", {"lyapunov": 0.2}, stream=stream)
    run_cases(short, ["lyapunov"], workers=1, progress=bar)
    assert stream.getvalue() == ""


def test_run_on_a_dask_cluster_gives_the_local_results(short, local_results, tmp_path, capsys):
    import distributed  # not skipped: .ci/run installs the dask extra

    local_out, local = local_results
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        with DaskExecutor(cluster.scheduler_address) as ex:
            assert ex.result(ex.submit(_reporting, 3)) == 3
            assert ex.drain() == [("k", 0), ("k", 1), ("k", 2)]  # progress from the cluster
            durations = {"lyapunov": 0.2, "ctl_comp": 0.2}
            bar = RecordingProgress("short", durations, stream=io.StringIO(), enabled=True)
            remote = run_cases(
                short,
                ["lyapunov", "ctl_comp"],
                out_dir=str(tmp_path),
                executor=ex,
                progress=bar,
            )
            assert [f for _, f in bar.calls if 0.0 < f < 1.0]  # moved within the cases
        path = tmp_path / "s.toml"
        from hostile_inputs import dump_toml

        path.write_text(dump_toml(short_data()))
        from cdrr_pin.paper.reproduce import reproduce

        paper = {}
        for label, executor in (("local", None), ("dask", DaskExecutor(cluster.scheduler_address))):
            paper[label] = reproduce(
                tmp_path / f"paper_{label}",
                duration=0.02,
                figures=False,
                workers=2,
                executor=executor,
                log=lambda line: None,
                show_progress=False,
            )
            if executor is not None:
                executor.close()
        code = main(
            [
                "run",
                str(path),
                "--out",
                str(tmp_path / "cli"),
                "--scheduler",
                cluster.scheduler_address,
            ]
        )
    assert code == 0, capsys.readouterr().err
    assert paper["dask"]["tables"] == paper["local"]["tables"]  # reproduce on the cluster
    for name in ("6.1.1_lyapunov", "6.3_computed_torque_like_compensated"):
        a = SimResult.load(tmp_path / "paper_local" / f"{name}.npz")
        b = SimResult.load(tmp_path / "paper_dask" / f"{name}.npz")
        np.testing.assert_array_equal(a.q, b.q)
        np.testing.assert_array_equal(a.tensions, b.tensions)
    for name in ("lyapunov", "ctl_comp"):
        a = SimResult.load(local_out / f"{name}.npz")
        for other in (tmp_path / f"{name}.npz", tmp_path / "cli" / f"{name}.npz"):
            b = SimResult.load(other)
            for field in ("t", "q", "v", "tensions", "tau_cmd", "status"):
                np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
        timing = ("us_per_step",)  # wall-clock, not a result
        assert {k: v for k, v in remote[name].metrics.items() if k not in timing} == {
            k: v for k, v in local[name].metrics.items() if k not in timing
        }


def test_a_worker_imports_this_cdrr_pin_not_one_in_the_current_folder(monkeypatch, tmp_path):
    """Started in a clone of the repository with an installed copy (the README's first
    command), a worker run as ``python -m`` imported the clone's cdrr_pin: other code and
    another kernel cache than the parent's (every worker compiled every kernel again)."""
    import cdrr_pin

    fake = tmp_path / "cdrr_pin"
    fake.mkdir()
    (fake / "__init__.py").write_text("raise ImportError('the cdrr_pin of the current folder')\n")
    monkeypatch.chdir(tmp_path)
    with LocalExecutor(1) as ex:
        found = ex.result(ex.submit(eval, "__import__('cdrr_pin').__file__"))
    assert found == cdrr_pin.__file__


def test_workers_and_the_background_compile_count_the_cpus_this_process_may_use(monkeypatch):
    """A container or ``taskset`` limited to one CPU of a larger machine: one worker, and no
    second compile process (each would only compete), whatever ``os.cpu_count()`` says."""
    import cdrr_pin._child as child
    from cdrr_pin.allocation import row_kernels

    monkeypatch.setattr(child.os, "cpu_count", lambda: 8)
    monkeypatch.setattr(child.os, "sched_getaffinity", lambda pid: {3}, raising=False)
    assert child.usable_cpus() == 1
    assert LocalExecutor().slots == 1
    monkeypatch.setattr(row_kernels.subprocess, "Popen", None)  # a start would fail loudly
    monkeypatch.setattr(row_kernels._jit, "is_cached", lambda fn, *example: False)
    assert row_kernels.compile_in_background(("exact_into",)) == ()
    monkeypatch.setattr(child.os, "sched_getaffinity", lambda pid: {0, 1, 5}, raising=False)
    assert child.usable_cpus() == 3 and LocalExecutor().slots == 3
    monkeypatch.delattr(child.os, "sched_getaffinity", raising=False)  # macOS, Windows
    assert child.usable_cpus() == 8


def test_a_local_pool_has_no_more_workers_than_tasks(monkeypatch):
    """run_tasks, run_sweep and reproduce's first line size a local pool by one rule: the
    workers asked for (default: one per usable CPU), at most one per task, at least one."""
    import cdrr_pin.executor as executor

    monkeypatch.setattr(executor, "usable_cpus", lambda: 16)
    assert executor.pool_size(6) == 6
    assert executor.pool_size(40) == 16
    assert executor.pool_size(6, workers=3) == 3
    assert executor.pool_size(2, workers=8) == 2
    assert executor.pool_size(0) == 1
    for bad in (0, -3, 2.5, True, "2"):  # 0 once meant "all CPUs" here, as `workers or ...`
        with pytest.raises(InvalidArgument, match="workers must be an integer >= 1"):
            executor.pool_size(6, workers=bad)  # type: ignore[arg-type]
