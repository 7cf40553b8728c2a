"""Hostile pass over sweeps of therapy scenarios (patients, sessions).

A patient's run records a metric ``repetitions`` (a row of numbers per repetition): every run of
such a sweep failed with ``TypeError: float() argument must be ... not 'list'`` when its record
was written, after the whole simulation. A session of several repetitions simulates
repetitions x duration, which the sweep's records refused ("simulated 100 s, more than the
sweep's 10 s") and redid on every call, and a base with several patients was swept on its
first patient alone: such bases are refused when the sweep is read.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

import cdrr_pin
from cdrr_pin.cli import main
from cdrr_pin.errors import CdrrError
from cdrr_pin.sweep.config import load_sweep

SHIPPED = Path(cdrr_pin.__file__).parent / "scenario"


def _base(tmp_path: Path, repetitions: int, one_patient: bool = True) -> Path:
    for cables in SHIPPED.glob("patient_*.cables.toml"):
        shutil.copy(cables, tmp_path / cables.name)
    text = (SHIPPED / "assist_as_needed.toml").read_text()
    assert "repetitions = 10" in text
    text = text.replace("repetitions = 10", f"repetitions = {repetitions}", 1)
    if one_patient:  # small_weak and its two cases only
        text = text[: text.index("[patients.small_spastic]")] + "".join(
            f'[[cases]]\nname = "small_weak_{c}"\ncontroller = "{k}"\npatient = "small_weak"\n\n'
            for c, k in (("aan", "assist_as_needed"), ("tracking", "tracking"))
        )
    path = tmp_path / "aan.toml"
    path.write_text(text)
    return path


def _sweep(tmp_path: Path, repetitions: int, one_patient: bool = True) -> Path:
    base = _base(tmp_path, repetitions, one_patient)
    path = tmp_path / "sweep.toml"
    path.write_text(
        f'name = "aan"\nbase = "{base.name}"\ncontrollers = ["tracking"]\nsamples = 1\n'
        'seed = 1\nduration = 0.5\n[parameters.kp_scale]\ndistribution = "fixed"\nvalue = 1.0\n'
    )
    return path


def test_a_sweep_of_a_session_is_refused_when_read(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(CdrrError, match=r"key 'base': .* therapy session of 10 repetitions"):
        load_sweep(_sweep(tmp_path, 10))


def test_a_sweep_of_several_patients_is_refused_when_read(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """A sweep's run is a controller label: it simulated the first patient only, under the
    label of the whole study."""
    with pytest.raises(CdrrError, match=r"key 'base': .* has 4 patients \(small_weak, small_"):
        load_sweep(_sweep(tmp_path, 1, one_patient=False))


def test_a_patients_run_is_recorded_with_its_repetition_rows(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    sweep = _sweep(tmp_path, 1)
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "s"), "--no-figures"]) == 0
    (record,) = (tmp_path / "s" / "runs").glob("*.json")
    rec = json.loads(record.read_text())
    assert rec["status"] == "ok", rec["error"]
    # independent: cdrr-pin run of the case the sweep simulates (the first patient, the
    # tracking controller, kp x 1.0, the base has no uncertainty or disturbance), 0.5 s
    out = tmp_path / "r"
    args = ["run", str(tmp_path / "aan.toml"), "--case", "small_weak_tracking", "--out", str(out)]
    assert main([*args, "--duration", "0.5", "--workers", "1"]) == 0
    capsys.readouterr()
    run = json.loads((out / "metrics.json").read_text())["small_weak_tracking"]
    assert len(rec["metrics"]["repetitions"]) == 1
    assert rec["metrics"]["repetitions"] == run["repetitions"]


def test_animate_with_a_patients_scenario_draws_the_arm_of_the_runs_patient(
    tmp_path, capsys
) -> None:  # type: ignore[no-untyped-def]
    """``cdrr-pin animate RUN --scenario FILE`` drew every run on the scenario's first patient:
    a run of the large patient (1.85 m) on the small one's arm (1.55 m), with no error (both
    arms have 5 joints and 8 cables)."""
    import numpy as np

    from cdrr_pin.visualisation.animate import load_run, scenario_robot

    base = _base(tmp_path, 1, one_patient=False)
    out = tmp_path / "r"
    args = ["run", str(base), "--case", "large_weak_tracking", "--out", str(out)]
    assert main([*args, "--duration", "0.05", "--workers", "1"]) == 0
    capsys.readouterr()
    run = out / "large_weak_tracking.npz"
    result = load_run(run)
    robot = scenario_robot(base, result, str(run))
    # independent: the hand the simulation recorded, on the arm it simulated
    hand = np.array([robot.hand_position(q) for q in result.q[:: len(result.t) // 4]])
    np.testing.assert_allclose(hand, result.hand[:: len(result.t) // 4], atol=1e-9)
    assert "1.85 m" in robot.source
    page = tmp_path / "page.html"
    assert main(["animate", str(run), "--scenario", str(base), "--out", str(page)]) == 0
