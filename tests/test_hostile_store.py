"""The sweep store trusts no file name: a record counts only if it parses, belongs to this
sweep (its digest) and its key matches its file name. Anything else is reported, set aside
(renamed into ``set_aside/``, never deleted) and its run redone.

Before: a truncated or empty record counted as done (and the rerun then refused); a record
without ``index``, or one that is not an object, raised KeyError or AttributeError; a copy of a
record under another name was counted twice in the summary.
"""

from __future__ import annotations

import itertools
import json
import shutil
import sys
import tracemalloc

import pytest
from hostile_inputs import SWEEPS, InlineExecutor, stub_record

from cdrr_pin.sweep import LocalExecutor, ResultStore, parse_sweep, run_sweep, summarize
from cdrr_pin.sweep.runner import pending_tasks

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

KEY = "000000_lyapunov"


@pytest.fixture(scope="module")
def one_run():
    data = tomllib.loads((SWEEPS / "small.toml").read_text())
    data.update(samples=2, controllers=["lyapunov"])
    return parse_sweep(data, source="one.toml", base_dir=SWEEPS)


@pytest.fixture(scope="module")
def stored(one_run, tmp_path_factory):
    out = tmp_path_factory.mktemp("one")
    outcome = run_sweep(one_run, out, LocalExecutor(1), progress=False)
    assert outcome.complete
    return out


def corrupt(path, how: str, sweep) -> None:
    rec = json.loads(path.read_text())
    if how == "truncated":
        path.write_text(path.read_text()[:40])
    elif how == "empty":
        path.write_text("")
    elif how == "not an object":
        path.write_text(json.dumps([rec]))
    elif how == "no index":
        del rec["index"]
        path.write_text(json.dumps(rec))
    elif how == "other digest":
        rec["sweep_digest"] = "0" * 64
        path.write_text(json.dumps(rec))
    elif how == "key mismatch":
        rec["key"] = "000001_lyapunov"
        path.write_text(json.dumps(rec))
    elif how == "bad status":
        rec["status"] = "done"
        path.write_text(json.dumps(rec))
    else:
        raise AssertionError(how)


REASONS = {
    "truncated": "does not parse",
    "empty": "does not parse",
    "not an object": "is not a JSON object",
    "no index": "index None is not an integer",
    "other digest": "belongs to another sweep definition",
    "key mismatch": "does not match its file name",
    "bad status": "neither 'ok' nor 'failed'",
}


@pytest.mark.parametrize("how", list(REASONS))
def test_a_bad_record_is_set_aside_and_reported(one_run, stored, tmp_path, how):
    out = tmp_path / "out"
    shutil.copytree(stored, out)
    corrupt(out / "runs" / f"{KEY}.json", how, one_run)
    before = (out / "runs" / f"{KEY}.json").read_bytes()
    store = ResultStore(out, one_run)
    assert store.done() == {"000001_lyapunov"}  # the bad one does not count
    report = "\n".join(store.report())
    assert REASONS[how] in report and f"{KEY}.json" in report and "redone" in report
    assert (out / "set_aside" / f"{KEY}.json").read_bytes() == before  # renamed, not deleted
    assert not (out / "runs" / f"{KEY}.json").exists()


def test_a_truncated_record_is_redone(one_run, stored, tmp_path, capsys):
    out = tmp_path / "out"
    shutil.copytree(stored, out)
    good = json.loads((out / "runs" / f"{KEY}.json").read_text())
    corrupt(out / "runs" / f"{KEY}.json", "truncated", one_run)
    outcome = run_sweep(one_run, out, LocalExecutor(1), progress=False)
    err = capsys.readouterr().err
    assert "does not parse" in err and f"{KEY}.json" in err and "that run is redone" in err
    assert outcome.executed == [KEY] and outcome.complete  # redone, the other run skipped
    redone = json.loads((out / "runs" / f"{KEY}.json").read_text())
    assert {k: v for k, v in redone.items() if k != "timing"} == {
        k: v for k, v in good.items() if k != "timing"
    }


def test_a_copy_under_another_name_is_not_counted_twice(one_run, stored, tmp_path, capsys):
    out = tmp_path / "out"
    shutil.copytree(stored, out)
    shutil.copy(out / "runs" / f"{KEY}.json", out / "runs" / "000001_lyapunov.json")
    shutil.copy(out / "runs" / f"{KEY}.json", out / "runs" / "copy.json")
    (out / "runs" / "notes.txt").write_text("mine")
    store = ResultStore(out, one_run)
    reasons = {old.name: reason for old, _new, reason in store.set_aside}
    assert "does not match its file name" in reasons["000001_lyapunov.json"]
    assert "does not match its file name" in reasons["copy.json"]
    assert "not a record file" in reasons["notes.txt"]
    assert (out / "set_aside" / "notes.txt").read_text() == "mine"
    records = list(store.records())
    assert [r["key"] for r in records] == [KEY]
    assert summarize(one_run, records)["done"] == 1


def test_setting_aside_never_overwrites(one_run, stored, tmp_path):
    out = tmp_path / "out"
    shutil.copytree(stored, out)
    for text in ("", "{"):
        (out / "runs" / f"{KEY}.json").write_text(text)
        ResultStore(out, one_run)
    assert (out / "set_aside" / f"{KEY}.json").read_text() == ""
    assert (out / "set_aside" / f"{KEY}.json.1").read_text() == "{"


def test_an_unreadable_manifest_is_set_aside_and_rebuilt(one_run, stored, tmp_path):
    out = tmp_path / "out"
    shutil.copytree(stored, out)
    (out / "sweep.json").write_text("[1, 2")
    store = ResultStore(out, one_run)
    assert store.done() == {KEY, "000001_lyapunov"}
    assert (out / "set_aside" / "sweep.json").read_text() == "[1, 2"
    assert json.loads((out / "sweep.json").read_text())["digest"] == one_run.digest


def test_leftover_temporary_files_of_a_killed_run_are_removed(one_run, stored, tmp_path):
    out = tmp_path / "out"
    shutil.copytree(stored, out)
    dead = out / "runs" / f".cdrr-pin-99999999-abcd1234.{KEY}.json.tmp"  # beyond pid_max
    dead.write_text("{")
    live = out / "runs" / f".cdrr-pin-1-abcd1234.{KEY}.json.tmp"  # pid 1 is alive: kept
    live.write_text("{")
    store = ResultStore(out, one_run)
    assert not dead.exists() and live.exists()
    assert dead in store.removed and store.done() == {KEY, "000001_lyapunov"}


def limited_peak(sweep, out) -> tuple[int, list[str]]:
    """Peak traced memory [B] of ``run_sweep(limit=1)`` with a stub task, and what it ran."""
    kwargs = dict(executor=InlineExecutor(), limit=1, progress=False, task_fn=stub_record)
    tracemalloc.start()
    try:
        outcome = run_sweep(sweep, out, **kwargs)
        return tracemalloc.get_traced_memory()[1], outcome.executed
    finally:
        tracemalloc.stop()


def test_limit_1_of_a_large_sweep_makes_one_task_not_all(tmp_path):
    """Before, ``--limit 1`` on 3·10⁵ samples built every task first (412 MB). Now the tasks
    are made as they are submitted: the memory does not grow with the sample count."""
    data = tomllib.loads((SWEEPS / "small.toml").read_text())
    sweeps = {}
    for n in (30, 30_000):
        data.update(samples=n)
        sweeps[n] = parse_sweep(data, source=f"{n}.toml", base_dir=SWEEPS)
    limited_peak(sweeps[30], tmp_path / "warm")  # compiles the kernels outside the measure
    small_peak, small_ran = limited_peak(sweeps[30], tmp_path / "small")
    big_peak, big_ran = limited_peak(sweeps[30_000], tmp_path / "big")
    assert small_ran == big_ran == ["000000_lyapunov"]
    tracemalloc.start()
    try:  # what building a tenth of the large sweep's tasks costs, measured here
        tasks = list(itertools.islice(pending_tasks(sweeps[30_000], set()), 6_000))
        tenth = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(tasks) == 6_000
    assert big_peak - small_peak < 0.1 * tenth, (big_peak, small_peak, tenth)
