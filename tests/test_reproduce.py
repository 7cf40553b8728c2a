"""`cdrr-pin reproduce` and `cdrr-pin run` in reduced mode: files, metrics, figures, errors."""

from __future__ import annotations

import hashlib
import json
import os
import re
import signal
import subprocess
import sys

import numpy as np
import pytest

from cdrr_pin import errors
from cdrr_pin.cli import main
from cdrr_pin.paper import reproduce as rep
from cdrr_pin.paper.scenario import load_paper_scenario
from cdrr_pin.sim import SimResult, trapezoid

PNG = b"\x89PNG\r\n\x1a\n"
SHORT = 0.3  # [s] of simulated time per case


@pytest.fixture(scope="module")
def short_scenario():
    # Track from t = 0 so that the short runs have a non-empty tracking window.
    return load_paper_scenario().changed("metrics", track_from=0.0)


def quiet(scenario, **changes):
    """reproduce()'s arguments for a short, silent run without figures (``changes`` override)."""
    return (
        dict(
            sensitivity=False,
            figures=False,
            workers=2,
            scenario=scenario,
            log=lambda s: None,
            show_progress=False,
        )
        | changes
    )


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory, short_scenario):
    out = tmp_path_factory.mktemp("results")
    summary = rep.reproduce(out, **quiet(short_scenario, duration=SHORT, figures=True))
    return out, summary


def test_files_and_metrics_of_every_case(reproduced):
    out, summary = reproduced
    data = json.loads((out / "metrics.json").read_text())
    assert set(data) == set(rep.PAPER_CASES)
    for name, m in data.items():
        assert m["tracking_integral"] > 0 and m["tension_integral"] > 0, name
        assert (out / f"{name}.npz").is_file()
    # Table IV reuses the runs of 6.1.2 and 6.2.1 (identical inputs).
    assert data["6.3_lyapunov"]["tension_integral"] == data["6.1.2_lyapunov"]["tension_integral"]
    assert not list(out.glob(".cdrr-pin-staging-*")) and not list(out.glob("*.tmp"))
    assert "Table III" in summary["tables"] and "Table IV" in summary["tables"]


def test_metrics_recomputed_from_the_npz(reproduced):
    out, _ = reproduced
    data = json.loads((out / "metrics.json").read_text())
    for name in ("6.1.1_lyapunov", "6.2.1_computed_torque_like"):
        with np.load(out / f"{name}.npz") as f:
            t, hand, hand_des, tensions = f["t"], f["hand"], f["hand_des"], f["tensions"]
        err2 = ((hand - hand_des) ** 2).sum(axis=1)
        track = np.sum(0.5 * (err2[1:] + err2[:-1]) * np.diff(t))  # window [0, end]
        f2 = (tensions**2).sum(axis=1)
        assert data[name]["tracking_integral"] == pytest.approx(track, rel=1e-12)
        assert data[name]["tension_integral"] == pytest.approx(trapezoid(f2, t), rel=1e-12)
        assert t[-1] == pytest.approx(SHORT)


def test_figures_are_valid_pngs(reproduced):
    out, _ = reproduced
    pngs = sorted(out.glob("*.png"))
    names = {p.name.split("_")[0] for p in pngs}
    assert {
        "fig02",
        "fig04a",
        "fig04b",
        "fig05",
        "fig06a",
        "fig06b",
        "fig07",
        "fig09",
        "fig10",
        "fig11",
        "fig12",
        "fig13",
        "fig14",
        "fig15",
    } <= names
    for p in pngs:
        data = p.read_bytes()
        assert data.startswith(PNG) and len(data) > 5000, p.name


def test_interval_allocator_gives_the_same_tables(reproduced, tmp_path, short_scenario):
    out, _ = reproduced
    osqp = json.loads((out / "metrics.json").read_text())
    summary = rep.reproduce(tmp_path, allocator="interval", **quiet(short_scenario, duration=SHORT))
    for name in rep.PAPER_CASES:
        for key in ("tracking_integral", "tension_integral", "max_tension"):
            assert summary["metrics"][name][key] == pytest.approx(osqp[name][key], rel=1e-6), (
                name,
                key,
            )
        assert summary["metrics"][name]["allocator"] == "interval"
        assert osqp[name]["allocator"] == "osqp"


def test_running_twice_overwrites_cleanly(tmp_path, short_scenario):
    kwargs = quiet(short_scenario, duration=0.05)
    rep.reproduce(tmp_path, **kwargs)
    first = sorted(p.name for p in tmp_path.iterdir())
    rep.reproduce(tmp_path, **kwargs)
    assert sorted(p.name for p in tmp_path.iterdir()) == first
    assert not [n for n in first if n.startswith(".")]


def test_unwritable_out_is_refused_before_running(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    with pytest.raises(errors.OutputError, match=r"cannot write results to .*a_file/out.*--out"):
        rep.reproduce(blocker / "out", duration=0.05, log=lambda s: None, show_progress=False)
    # The CLI turns it into a message and exit code 2, no traceback.
    code = main(["reproduce", "--out", str(blocker / "out"), "--duration", "0.05"])
    assert code == 2


def test_interrupted_run_leaves_no_partial_files(tmp_path, short_scenario, monkeypatch):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(rep, "make_figures", interrupted)
    with pytest.raises(KeyboardInterrupt):
        rep.reproduce(tmp_path, **quiet(short_scenario, duration=0.05, figures=True))
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.startswith(".")]
    assert leftovers == []
    for npz in tmp_path.glob("*.npz"):  # whatever is there is complete
        assert SimResult.load(npz).t.size > 0
    json.loads((tmp_path / "metrics.json").read_text())


@pytest.mark.parametrize("where", ["stage", "run_tasks"])
def test_the_folder_lock_is_released_however_the_run_ends(
    tmp_path, short_scenario, monkeypatch, where
):
    """A Ctrl-C while the folder is staged or while the cases run, and a refused folder, all
    release the folder's lock: its file is gone and a second process can take it at once."""
    from cdrr_pin._lock import LOCK_NAME

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    target = rep.RunFolder if where == "stage" else rep
    monkeypatch.setattr(target, where, interrupted)
    with pytest.raises(KeyboardInterrupt):
        rep.reproduce(tmp_path, **quiet(short_scenario, duration=0.05))
    assert not (tmp_path / LOCK_NAME).exists()
    monkeypatch.undo()
    (tmp_path / "run.json").write_text(json.dumps({"command": "sweep"}))  # a refused folder
    with pytest.raises(errors.OutputError, match=r"run.json is not a cdrr-pin run manifest"):
        rep.reproduce(tmp_path, **quiet(short_scenario, duration=0.05))
    assert not (tmp_path / LOCK_NAME).exists()
    probe = (
        "import sys; from cdrr_pin._lock import FolderLock; "
        "FolderLock(sys.argv[1], 'probe').acquire(); print('locked')"
    )
    taken = subprocess.run(
        [sys.executable, "-c", probe, str(tmp_path)], capture_output=True, text=True, check=False
    )
    assert taken.stdout.strip() == "locked", taken.stderr


def test_a_ctrl_c_between_the_renames_leaves_one_whole_run(tmp_path, short_scenario, monkeypatch):
    """A rerun into a folder holding an earlier run, interrupted after its first .npz rename:
    the signal waits until every file of the new run and its manifest are in place."""
    kwargs = quiet(short_scenario)
    rep.reproduce(tmp_path, duration=0.05, **kwargs)
    old = {p.name: p.read_bytes() for p in tmp_path.glob("*.npz")}
    real_replace = os.replace
    moved: list[str] = []

    def replace_then_interrupt(src, dst, *a, **k):
        real_replace(src, dst, *a, **k)
        dst = os.fspath(dst)
        if os.path.dirname(dst) == str(tmp_path) and dst.endswith(".npz"):
            moved.append(os.path.basename(dst))
            if len(moved) == 1:  # the awkward moment: one file of the new run is in
                os.kill(os.getpid(), signal.SIGINT)

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)  # even if inherited off
    monkeypatch.setattr(os, "replace", replace_then_interrupt)
    try:
        with pytest.raises(KeyboardInterrupt):
            rep.reproduce(tmp_path, duration=0.05, **kwargs)
    finally:
        monkeypatch.undo()
        signal.signal(signal.SIGINT, previous)
    assert sorted(moved) == sorted(old)  # the interrupt waited for every rename
    manifest = json.loads((tmp_path / "run.json").read_text())
    for name, entry in manifest["cases"].items():  # the manifest describes the files there
        data = (tmp_path / entry["npz"]).read_bytes()
        assert entry["sha256"] == hashlib.sha256(data).hexdigest(), name
    assert set(manifest["cases"]) == set(json.loads((tmp_path / "metrics.json").read_text()))
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".cdrr-pin-staging")]


def test_run_command_on_a_user_scenario(tmp_path):
    scenario = tmp_path / "mine.toml"
    scenario.write_text("""
duration = 0.2
[initial]
q0_deg = [-10.0, 150.0, 280.0]
[metrics]
track_from = 0.0
[simulation]
allocator = "interval"
[disturbance]
kind = "constant"
amplitude = [1.0, 0.0, 0.0, 2.0]
start = 0.05
end = 0.1
[controllers.pd]
kind = "pd_gravity"
kp = 60.0
kd = 60.0
[[cases]]
name = "pd_disturbed"
controller = "pd"
disturbance = true
""")
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "cdrr_pin", "run", str(scenario), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert "pd_disturbed" in proc.stdout
    result = SimResult.load(out / "pd_disturbed.npz")
    on = (result.t >= 0.05) & (result.t < 0.1)
    np.testing.assert_array_equal(
        result.disturbance[on], np.tile([1.0, 0.0, 0.0, 2.0], (on.sum(), 1))
    )
    assert not result.disturbance[~on].any()
    assert json.loads((out / "metrics.json").read_text())["pd_disturbed"]["npz"] == (
        "pd_disturbed.npz"
    )


def test_run_command_reports_an_invalid_scenario(tmp_path, capsys):
    scenario = tmp_path / "bad.toml"
    scenario.write_text("duration = 0\n[controllers.a]\nkind = 'pd_gravity'\n")
    assert main(["run", str(scenario)]) == 2
    assert "key 'duration': expected a number > 0" in capsys.readouterr().err


def test_sensitivity_and_baselines(tmp_path, short_scenario):
    summary = rep.reproduce(
        tmp_path, baselines=True, **quiet(short_scenario, duration=0.05, sensitivity=True)
    )
    assert set(summary["metrics"]) == set(rep.PAPER_CASES) | set(rep.BASELINE_CASES)
    table = summary["sensitivity"]
    for parameter in ("epsilon", "delta", "beta(0)", "psi"):
        assert parameter in table
    # one row per variant, plus the two default rows
    rows = [line for line in table.splitlines() if re.search(r" (Lyap\.|CTLc) +\|", line)]
    assert len(rows) == len(rep.sensitivity_variants(short_scenario)) + 2
    text = (tmp_path / "tables.txt").read_text()
    assert "baseline_pd_gravity" in text and "Sensitivity" in text


def test_output_files_get_the_usual_permissions(tmp_path):
    from cdrr_pin._io import atomic_write_text

    path = atomic_write_text(tmp_path / "x.json", "{}")
    mask = os.umask(0)
    os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask


def test_run_with_a_bad_urdf_fails_with_its_message(tmp_path, capsys):
    scenario = tmp_path / "bad_robot.toml"
    scenario.write_text(f"""
duration = 0.2
[robot]
urdf = "{tmp_path / "nope.urdf"}"
[controllers.pd]
kind = "pd_gravity"
""")
    assert main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "nope.urdf: URDF file not found" in err


def test_metrics_of_a_run_shorter_than_the_tracking_window_are_nan(tmp_path):
    from cdrr_pin.scenario.runner import case_metrics, simulate

    s = load_paper_scenario()
    result = simulate(s, s.case("6.1.1_lyapunov"), allocator="interval", duration=0.01)
    m = case_metrics(s, result)  # the window [3, 10] s is not reached
    assert np.isnan(m["tracking_integral"]) and np.isnan(m["max_hand_error"])
    assert m["tension_integral"] > 0
