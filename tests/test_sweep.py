"""Sweeps: definitions, per-sample draws, local pool vs Dask, resume after a kill, failures.

The sweep of ``tests/sweeps/small.toml`` is 4 samples x 2 controllers of 0.2 s; its sample 3
multiplies K_D by 20, which the loop's time-step check refuses (a deterministic failing run).
"""

from __future__ import annotations

import dataclasses
import io
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

from hostile_inputs import InlineExecutor, stub_record

from cdrr_pin.cli import main
from cdrr_pin.errors import InvalidArgument, NameMoved, OutputError, ScenarioError
from cdrr_pin.progress import RunProgress
from cdrr_pin.scenario.config import CaseSpec, ControllerSpec, load_scenario
from cdrr_pin.scenario.runner import case_metrics, simulate
from cdrr_pin.schema.simulation import Uncertainty, Window
from cdrr_pin.sweep import (
    DaskExecutor,
    LocalExecutor,
    ResultStore,
    load_sweep,
    make_executor,
    parse_sweep,
    run_sweep,
    sample_parameters,
    summarize,
    vary,
)
from cdrr_pin.sweep.config import definition_digest
from cdrr_pin.sweep.task import task_key

SWEEPS = Path(__file__).parent / "sweeps"
SMALL = SWEEPS / "small.toml"
ROOT = Path(__file__).resolve().parents[1]


def small_data(**changes: Any) -> dict[str, Any]:
    data = tomllib.loads(SMALL.read_text())
    data.update(changes)
    return data


def comparable(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Records without their wall-clock part (timing), by key."""
    return {r["key"]: {k: v for k, v in r.items() if k != "timing"} for r in records}


@pytest.fixture(scope="module")
def small():
    return load_sweep(SMALL)


@pytest.fixture(scope="module")
def local_run(small, tmp_path_factory):
    """The whole small sweep on a local pool of 2 processes (the reference run)."""
    out = tmp_path_factory.mktemp("local")
    outcome = run_sweep(small, out, LocalExecutor(2), progress=False)
    records = list(ResultStore(out, small).records())
    return out, outcome, records


# --- definitions -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("changes", "key", "match"),
    [
        ({"sample": 3}, "sample", "unknown key"),
        ({"controllers": ["nope"]}, "controllers", "not a controller of"),
        ({"controllers": []}, "controllers", "non-empty list"),
        ({"samples": 0}, "samples", "integer >= 1"),
        ({"seed": 1.5}, "seed", "expected an integer"),
        ({"duration": 1e-6}, "duration", "dt = 0.0001"),
        (
            {"parameters": {"mass": {"distribution": "uniform", "low": 1, "high": 2}}},
            "parameters.mass",
            "unknown parameter",
        ),
        (
            {"parameters": {"mass_scale": {"distribution": "beta"}}},
            "parameters.mass_scale.distribution",
            "expected one of",
        ),
        (
            {"parameters": {"mass_scale": {"distribution": "uniform", "low": 0.0, "high": 2}}},
            "parameters.mass_scale.low",
            "mass_scale must be > 0",
        ),
        (
            {"parameters": {"kp_scale": {"distribution": "uniform", "low": 2.0, "high": 1.0}}},
            "parameters.kp_scale.high",
            "high >= low",
        ),
        (
            {"parameters": {"kp_scale": {"distribution": "normal", "mean": 1.0}}},
            "parameters.kp_scale.std",
            "missing",
        ),
        (
            {
                "parameters": {
                    "kp_scale": {"distribution": "uniform", "low": 1, "high": 2, "std": 1}
                }
            },
            "parameters.kp_scale.std",
            "unknown key for a uniform",
        ),
        (
            {"parameters": {"kd_scale": {"distribution": "grid", "values": []}}},
            "parameters.kd_scale.values",
            "non-empty list",
        ),
        (
            {
                "parameters": {
                    "disturbance_start": {"distribution": "loguniform", "low": 0.0, "high": 1.0}
                }
            },
            "parameters.disturbance_start.low",
            "loguniform distribution needs low > 0",
        ),
    ],
)
def test_invalid_sweep_names_the_key(changes, key, match):
    with pytest.raises(ScenarioError, match=match) as info:
        parse_sweep(small_data(**changes), source="small.toml", base_dir=SWEEPS)
    assert info.value.key == key


def test_disturbance_parameter_needs_a_base_disturbance(tmp_path):
    base = (SWEEPS / "short_base.toml").read_text().replace('kind = "cosine"', 'kind = "none"')
    (tmp_path / "base.toml").write_text(base)
    data = small_data(base=str(tmp_path / "base.toml"))
    with pytest.raises(ScenarioError, match="has no disturbance"):
        parse_sweep(data, source="x.toml")


def test_example_sweep_is_valid():
    sw = load_sweep(Path(__file__).resolve().parents[1] / "cdrr_pin/sweep/example_sweep.toml")
    assert sw.controllers == ("lyapunov", "computed_torque_like_compensated")
    assert sw.total == 400 and sw.duration == 10.0
    assert [p.name for p in sw.parameters] == [
        "mass_scale",
        "disturbance_amplitude",
        "disturbance_start",
        "kp_scale",
        "kd_scale",
    ]
    s = vary(sw, sample_parameters(sw, 0))
    assert s.disturbance.end - s.disturbance.start == pytest.approx(1.0)
    windows = s.uncertainty.windows
    assert len(windows) == 1 and (windows[0].start, windows[0].end) == (2.0, 3.0)


def test_digest_ignores_samples_and_name_but_not_the_seed(small):
    same = parse_sweep(small_data(samples=50, name="other"), base_dir=SWEEPS)
    other = parse_sweep(small_data(seed=8), base_dir=SWEEPS)
    assert same.digest == small.digest
    assert other.digest != small.digest


# --- draws -------------------------------------------------------------------------------------


def test_sample_is_drawn_from_seed_and_index_alone(small):
    # independent computation: the documented generator, parameters in the file's order
    rng = np.random.default_rng([7, 2])
    mass = rng.uniform(0.8, 1.3)
    amp = rng.uniform(0.0, 12.0)
    start = rng.uniform(0.05, 0.12)
    kp = np.exp(rng.uniform(np.log(0.7), np.log(1.3)))
    expected = {
        "mass_scale": mass,
        "disturbance_amplitude": amp,
        "disturbance_start": start,
        "kp_scale": kp,
        "kd_scale": 1.2,
    }  # grid point 2 of [1.0, 0.8, 1.2, 20.0]
    assert sample_parameters(small, 2) == expected
    bigger = parse_sweep(small_data(samples=1000), base_dir=SWEEPS)
    assert sample_parameters(bigger, 2) == expected
    assert sample_parameters(bigger, 6)["kd_scale"] == 1.2  # the grid repeats every 4 samples


def test_grids_form_a_cartesian_product():
    params = {
        "mass_scale": {"distribution": "grid", "values": [0.9, 1.1]},
        "kp_scale": {"distribution": "grid", "values": [0.5, 1.0, 2.0]},
        "disturbance_amplitude": {
            "distribution": "normal",
            "mean": 0.0,
            "std": 1.0,
            "low": -0.5,
            "high": 0.5,
        },
        "kd_scale": {"distribution": "fixed", "value": 1.5},
    }
    sw = parse_sweep(small_data(samples=6, parameters=params), base_dir=SWEEPS)
    points = [
        (p["mass_scale"], p["kp_scale"]) for p in map(lambda i: sample_parameters(sw, i), range(6))
    ]
    assert points == [(0.9, 0.5), (0.9, 1.0), (0.9, 2.0), (1.1, 0.5), (1.1, 1.0), (1.1, 2.0)]
    amps = [sample_parameters(sw, i)["disturbance_amplitude"] for i in range(200)]
    assert min(amps) == -0.5 and max(amps) == 0.5  # clipped normal
    assert {sample_parameters(sw, i)["kd_scale"] for i in range(6)} == {1.5}


def test_vary_applies_each_parameter(small):
    p = {
        "mass_scale": 1.25,
        "disturbance_amplitude": 3.0,
        "disturbance_start": 0.07,
        "kp_scale": 2.0,
        "kd_scale": 0.5,
    }
    s = vary(small, p)
    assert [tuple(w) for w in s.uncertainty.windows] == [(0.05, 0.15, 1.25)]
    assert (s.disturbance.amplitude, s.disturbance.start) == (3.0, 0.07)
    assert s.disturbance.end == pytest.approx(0.12)  # the base's 0.05 s window length
    assert s.controllers["lyapunov"].params["kp"] == 180.0
    assert s.controllers["ctl_comp"].params["kd"] == 45.0
    assert s.controllers["lyapunov"].params["epsilon"] == 1.0
    assert small.base.controllers["lyapunov"].params["kp"] == 90.0  # the base is untouched
    # a base without uncertainty windows gets the scale over the whole run
    bare = dataclasses.replace(small, base=small.base.with_changes(uncertainty=Uncertainty()))
    windows = vary(bare, {"mass_scale": 0.9}).uncertainty.windows
    assert [tuple(w) for w in windows] == [(0.0, 0.2, 0.9)]


# --- running -----------------------------------------------------------------------------------


def test_record_equals_a_direct_simulation(small, local_run):
    _, _, records = local_run
    rec = next(r for r in records if r["key"] == "000001_lyapunov")
    p = sample_parameters(small, 1)
    base = load_scenario(SWEEPS / "short_base.toml")
    ctrl = base.controllers["lyapunov"]
    s = base.with_changes(
        uncertainty=Uncertainty((Window(0.05, 0.15, p["mass_scale"]),)),
        disturbance=dataclasses.replace(
            base.disturbance,
            amplitude=p["disturbance_amplitude"],
            start=p["disturbance_start"],
            end=p["disturbance_start"] + 0.05,
        ),
        controllers={
            "lyapunov": ControllerSpec(
                "lyapunov",
                {**ctrl.params, "kp": 90.0 * p["kp_scale"], "kd": 90.0 * p["kd_scale"]},
            )
        },
        cases=(CaseSpec("x", "lyapunov", True, True),),
    )
    m = case_metrics(s, simulate(s, CaseSpec("x", "lyapunov", True, True)))
    m.pop("us_per_step")
    assert rec["status"] == "ok"
    assert rec["metrics"] == m
    assert rec["simulated"] == pytest.approx(0.2, abs=1e-3)


def test_failing_samples_are_recorded_and_do_not_stop_the_sweep(small, local_run):
    _out, outcome, records = local_run
    assert outcome.complete and not outcome.interrupted
    assert len(records) == small.total == 8
    failed = sorted(r["key"] for r in records if r["status"] == "failed")
    assert failed == ["000003_ctl_comp", "000003_lyapunov"] == sorted(outcome.failed)
    for r in records:
        if r["status"] == "failed":
            assert r["error"]["type"] == "UnstableTimeStep"
            assert "dt = 0.0001" in r["error"]["message"]
            assert r["metrics"] is None
    s = summarize(small, records)
    for c in small.controllers:
        assert s["controllers"][c]["failures"] == {"UnstableTimeStep": 1}
        assert s["controllers"][c]["failed_samples"] == [3]
        assert s["controllers"][c]["ok"] == 3


def test_summary_statistics_against_the_records(small, local_run):
    _, _, records = local_run
    s = summarize(small, records)
    for c in small.controllers:
        ok = [r["metrics"] for r in records if r["controller"] == c and r["status"] == "ok"]
        values = sorted(m["tension_integral"] for m in ok)
        st = s["controllers"][c]["metrics"]["tension_integral"]
        assert st["median"] == statistics.median(values)
        assert st["worst"] == values[-1]
        # p95 of 3 values, linear interpolation between the 2nd and 3rd (rank 0.95 * 2 = 1.9)
        assert st["p95"] == pytest.approx(values[1] + 0.9 * (values[2] - values[1]), rel=1e-12)
        # shares of steps, not of runs (every paper run has its start-up steps)
        steps = sum(sum(m["status_counts"].values()) for m in ok)
        for status in ("fallback", "infeasible"):
            share = sum(m["status_counts"][status] for m in ok) / steps
            assert s["controllers"][c]["share_" + status] == pytest.approx(share, rel=1e-12)


def test_dask_cluster_gives_the_local_pool_records(small, local_run, tmp_path):
    import distributed  # not skipped: .ci/run installs the dask extra

    _, _, local_records = local_run
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        # the CLI's path: make_executor(workers=None, scheduler=ADDRESS)
        with make_executor(None, cluster.scheduler_address) as ex:
            assert isinstance(ex, DaskExecutor) and ex.slots == 2
            stream = io.StringIO()
            bar = RunProgress("small", {}, stream=stream, enabled=True, total_cases=small.total)
            outcome = run_sweep(small, tmp_path, ex, progress=bar)
    assert outcome.complete
    assert "dask tcp://127.0.0.1" in stream.getvalue() and "8/8 cases" in stream.getvalue()
    dask_records = list(ResultStore(tmp_path, small).records())
    assert comparable(dask_records) == comparable(local_records)  # bit-identical floats
    pids = {r["timing"]["pid"] for r in dask_records}
    assert os.getpid() not in pids


class CountingExecutor(LocalExecutor):
    """A local pool that remembers what it was asked to run."""

    def __init__(self, workers: int, log: list[str]) -> None:
        super().__init__(workers)
        self.log = log

    def submit(self, fn, arg):
        self.log.append(arg.key)
        return super().submit(fn, arg)


def test_stop_after_k_results_then_resume_runs_each_sample_once(small, local_run, tmp_path):
    _, _, reference = local_run
    submitted: list[str] = []
    with CountingExecutor(2, submitted) as ex:
        first = run_sweep(small, tmp_path, ex, limit=3, progress=False)
    assert len(first.executed) == 3 and not first.complete
    assert len(list((tmp_path / "runs").glob("*.json"))) == 3
    with CountingExecutor(2, submitted) as ex:
        second = run_sweep(small, tmp_path, ex, progress=False)
    assert second.skipped == 3 and second.complete
    assert sorted(submitted) == sorted(r["key"] for r in reference)  # each run exactly once
    assert not set(first.executed) & set(second.executed)
    records = list(ResultStore(tmp_path, small).records())
    assert comparable(records) == comparable(reference)
    assert summarize(small, records) == summarize(small, reference)


def test_raising_samples_extends_the_sweep(local_run, tmp_path):
    out, _, reference = local_run
    shutil.copytree(out, tmp_path / "out")
    bigger = parse_sweep(small_data(samples=5), source=str(SMALL), base_dir=SWEEPS)
    outcome = run_sweep(bigger, tmp_path / "out", LocalExecutor(2), progress=False)
    assert outcome.skipped == 8
    assert sorted(outcome.executed) == ["000004_ctl_comp", "000004_lyapunov"]
    records = comparable(list(ResultStore(tmp_path / "out", bigger).records()))
    assert {k: records[k] for k in comparable(reference)} == comparable(reference)


def test_changed_definition_is_refused(local_run, tmp_path):
    out, _, _ = local_run
    other = parse_sweep(small_data(seed=8), source="other.toml", base_dir=SWEEPS)
    with pytest.raises(OutputError, match="different sweep definition"):
        run_sweep(other, out, progress=False)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_interrupt_part_way_then_rerun_completes(signum, small, local_run, tmp_path):
    _, _, reference = local_run
    out = tmp_path / "out"
    cmd = [
        sys.executable,
        "-m",
        "cdrr_pin",
        "sweep",
        str(SMALL),
        "--out",
        str(out),
        "--workers",
        "1",
        "--no-figures",
    ]
    # A shell that starts pytest in the background (`cmd &` without job control) makes it
    # ignore SIGINT, and children inherit that: Python then installs no KeyboardInterrupt
    # handler. Give the sweep the default disposition, as an interactive Ctrl-C would find.
    proc = subprocess.Popen(
        cmd,
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 60.0
    while not list((out / "runs").glob("*.json")) and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(signum)
    _stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "rerun the same command" in stderr
    stored = sorted((out / "runs").glob("*.json"))
    assert 1 <= len(stored) < 8
    assert not list(out.rglob("*.tmp"))  # no half-written record
    before = {p.stem for p in stored}
    for p in stored:
        json.loads(p.read_text())
    outcome = run_sweep(small, out, LocalExecutor(2), progress=False)
    assert outcome.complete and not set(outcome.executed) & before
    records = list(ResultStore(out, small).records())
    assert comparable(records) == comparable(reference)
    assert summarize(small, records) == summarize(small, reference)


# --- command line, progress, executors ---------------------------------------------------------


def test_cli_on_a_finished_sweep_prints_the_summary(local_run, tmp_path, capsys):
    out, _, _ = local_run
    shutil.copytree(out, tmp_path / "out")
    code = main(["sweep", str(SMALL), "--out", str(tmp_path / "out"), "--workers", "1"])
    captured = capsys.readouterr()
    assert code == 0
    assert "sweep small: 8/8 runs" in captured.out
    assert "UnstableTimeStep x1" in captured.out
    assert "nothing to do, 8 of 8 runs already stored" in captured.err
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["complete"] and summary["controllers"]["lyapunov"]["failed"] == 1
    assert (tmp_path / "out" / "metrics_vs_mass_scale.png").stat().st_size > 0
    assert (tmp_path / "out" / "metrics_vs_disturbance_amplitude.png").stat().st_size > 0


def _interrupted_at_the_third(task) -> dict:
    if task.key.startswith("000001_"):  # sample 1: the third run of two controllers each
        raise KeyboardInterrupt
    return stub_record(task)


def test_an_interrupt_stores_what_finished_and_says_interrupted(small, tmp_path):
    # inline, the third run is interrupted as it is submitted; the two before are stored
    outcome = run_sweep(
        small, tmp_path, InlineExecutor(), progress=False, task_fn=_interrupted_at_the_third
    )
    assert outcome.interrupted and not outcome.complete
    assert outcome.executed == [task_key(0, c) for c in small.controllers]
    assert sorted(p.stem for p in (tmp_path / "runs").glob("*.json")) == sorted(outcome.executed)


def test_an_interrupt_while_a_record_is_stored_keeps_that_record(small, tmp_path, monkeypatch):
    """Ctrl-C in the middle of storing the first record: the record is written whole, then the
    sweep stops as interrupted (before, the interrupt left the write and the run was lost)."""
    from cdrr_pin.sweep.store import ResultStore

    real_write = ResultStore.write
    calls: list[str] = []

    def write_interrupted(self, record):
        calls.append(record["key"])
        if len(calls) == 1:
            os.kill(os.getpid(), signal.SIGINT)  # arrives while the record is being written
            for _ in range(1000):  # many bytecodes: where an unheld signal acts
                sum(range(100))
        return real_write(self, record)

    monkeypatch.setattr(ResultStore, "write", write_interrupted)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)  # even if inherited off
    try:
        outcome = run_sweep(small, tmp_path, InlineExecutor(), progress=False, task_fn=stub_record)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert outcome.interrupted and not outcome.complete
    assert outcome.executed[:1] == calls[:1]
    stored = sorted(p.stem for p in (tmp_path / "runs").glob("*.json"))
    assert calls[0] in stored and stored == sorted(outcome.executed)


def test_sweep_progress_moved_to_the_one_display():
    with pytest.raises(NameMoved, match=r"cdrr_pin\.progress\.RunProgress"):
        from cdrr_pin.sweep import SweepProgress  # noqa: F401


def test_progress_is_quiet_when_not_a_terminal_and_counts_on_one(small, tmp_path, capsys):
    run_sweep(
        small, tmp_path, InlineExecutor(), limit=3, task_fn=stub_record
    )  # the default display
    err = capsys.readouterr().err  # stderr is not a terminal here: only the first line
    assert err.strip() == "small: 8 of 8 runs to do (0 already stored); InlineExecutor", err
    shown = io.StringIO()  # as run_sweep makes it: the runs to do, 0.5 s each, by key
    keys = [task_key(i, c) for i in range(15) for c in ("a", "b")]
    bar = RunProgress("t", dict.fromkeys(keys, 0.5), stream=shown, enabled=True, already=10,
                      total_cases=40)  # fmt: skip
    for i, key in enumerate(keys):
        bar.finish(key, failed=not i)
    bar.close()
    last = shown.getvalue().split("\r")[-1]
    assert "40/40 cases, 1 failed" in last and "15.0/15.0 sim s" in last and "100%" in last


def test_executor_arguments_are_checked():
    with pytest.raises(InvalidArgument, match="workers must be an integer >= 1"):
        LocalExecutor(0)
    with pytest.raises(InvalidArgument, match="either a scheduler address or a client"):
        DaskExecutor()
    with pytest.raises(InvalidArgument, match="--workers applies to the local pool"):
        make_executor(2, "tcp://127.0.0.1:1")


def test_digest_covers_each_patients_cable_file(tmp_path):
    """A worker's plan cache and a sweep's store are keyed by the digest: a patient's own cable
    set (the plan of an optimal motion depends on it) must change it."""
    for name in ("assist_as_needed.toml", "patient_small.cables.toml", "patient_large.cables.toml"):
        (tmp_path / name).write_bytes((ROOT / "cdrr_pin/scenario" / name).read_bytes())
    base = load_scenario(tmp_path / "assist_as_needed.toml")
    assert {Path(f).name for f in base.input_files()} >= {
        "patient_small.cables.toml",
        "patient_large.cables.toml",
    }
    data = small_data(base=str(tmp_path / "assist_as_needed.toml"))
    before = definition_digest(data, tmp_path / "assist_as_needed.toml", base)
    cables = tmp_path / "patient_large.cables.toml"
    cables.write_text(cables.read_text().replace("f_max", "f_max ", 1))  # same values, new bytes
    after = definition_digest(data, tmp_path / "assist_as_needed.toml", base)
    assert after != before
    assert definition_digest(data, tmp_path / "assist_as_needed.toml", base) == after
