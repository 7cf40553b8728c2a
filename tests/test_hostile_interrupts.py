"""Interrupts at awkward moments: real signals sent to real ``cdrr-pin`` processes.

Before, a Ctrl-C in the first seconds of a sweep, while the workers were still starting, ended
in a raw BrokenProcessPool (rc 1), and a SIGKILL of the parent left its workers running and
left staging directories and ``.tmp`` files that later runs never cleaned up. Now: an
interrupt at any moment ends with rc 130 and the same message, workers never outlive their
parent, and a rerun removes what a killed run left.

Each test starts the command in its own process group with SIGINT at its default disposition
and sends SIGINT to the whole group, as a terminal's Ctrl-C does. The moments are found by
polling for markers (files, worker processes), never by sleeping a fixed time.
"""

from __future__ import annotations

import os
import re
import signal
import sys
import time

import pytest
from hostile_inputs import (
    ROOT,
    SWEEPS,
    alive,
    poll,
    short_data,
    start_cli,
    worker_pids,
    write_scenario,
)

pytestmark = pytest.mark.skipif(not os.path.isdir("/proc"), reason="reads /proc")

SMALL = SWEEPS / "small.toml"
SWEEP_MESSAGE = re.compile(r"interrupted: \d+/8 runs stored; rerun the same command to finish")


def sweep_cmd(out) -> list[str]:
    return ["sweep", str(SMALL), "--out", str(out), "--workers", "2", "--no-figures"]


def finish(proc, timeout: float = 120.0) -> str:
    _, err = proc.communicate(timeout=timeout)
    return err


def no_worker_survives(pids: list[int]) -> None:
    poll(lambda: not any(alive(p) for p in pids), timeout=30.0)


MOMENTS = {
    # the parent has opened the store and is compiling / checking (no worker yet)
    "store opened": lambda proc, out: (out / "sweep.json").exists(),
    # a worker process exists: the interrupt lands while workers start
    "worker start-up": lambda proc, out: worker_pids(proc.pid),
    # runs are being stored
    "first record": lambda proc, out: list((out / "runs").glob("*.json")),
}


@pytest.mark.parametrize("moment", list(MOMENTS))
def test_sweep_ctrl_c_at_any_moment_gives_rc_130_and_the_same_message(tmp_path, moment):
    out = tmp_path / "out"
    proc = start_cli(sweep_cmd(out), ROOT)
    seen: list[int] = []

    def marker():
        seen.extend(p for p in worker_pids(proc.pid) if p not in seen)
        return proc.poll() is not None or MOMENTS[moment](proc, out)

    poll(marker)
    seen.extend(p for p in worker_pids(proc.pid) if p not in seen)
    os.killpg(proc.pid, signal.SIGINT)
    err = finish(proc)
    assert proc.returncode == 130, err
    assert SWEEP_MESSAGE.search(err), err
    assert "Traceback" not in err and "BrokenProcessPool" not in err, err
    no_worker_survives(seen)
    assert not list(out.rglob("*.tmp"))


def test_sweep_ctrl_c_while_kernels_compile_is_not_lost(tmp_path):
    """With an empty kernel cache the parent compiles; a Ctrl-C then used to land in a ctypes
    callback of llvmlite, which swallowed it (the sweep ran on, or numba failed with "no
    compiled object yet"). Sent once the first kernel is cached, it now stops the sweep."""
    out, cache = tmp_path / "out", tmp_path / "numba"
    proc = start_cli(sweep_cmd(out), ROOT, env={"NUMBA_CACHE_DIR": str(cache)})
    poll(lambda: proc.poll() is not None or list(cache.rglob("*.nbi")))
    assert proc.poll() is None, "the sweep ended before it compiled anything"
    os.killpg(proc.pid, signal.SIGINT)
    err = finish(proc)
    assert proc.returncode == 130, err
    assert SWEEP_MESSAGE.search(err), err
    assert "Traceback" not in err and "Exception ignored" not in err, err
    assert not list((out / "runs").glob("*.json"))


def test_an_interrupt_inside_a_ctypes_callback_of_the_compiler_is_delivered_after_it():
    """The mechanism, in this process: a signal that arrives inside a C-to-Python callback while
    numba's compiler lock is held is raised once the lock is released, not swallowed."""
    import ctypes

    from numba.core.compiler_lock import global_compiler_lock

    from cdrr_pin._interrupts import interruptible

    steps: list[str] = []

    def callback() -> None:  # as llvmlite's object-cache notification, called from C
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(10_000):  # the handler runs at one of these bytecodes
            pass
        steps.append("callback finished")

    c_callback = ctypes.CFUNCTYPE(None)(callback)
    # as in a terminal: pytest started in the background of a non-interactive shell inherits
    # SIGINT ignored, which interruptible() leaves ignored on purpose (its docstring)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with interruptible(), pytest.raises(KeyboardInterrupt):
            with global_compiler_lock:
                c_callback()
                steps.append("compilation finished")
    finally:
        signal.signal(signal.SIGINT, previous)
    assert steps == ["callback finished", "compilation finished"]


def test_an_interrupt_inside_a_callback_python_ignores_is_raised_after_it(capfd):
    """A signal handled inside a weakref callback (as the import system's module-lock ones,
    where CI once lost a sweep's Ctrl-C: 'Exception ignored in: <function
    _get_module_lock.<locals>.cb>', then rc 0): Python ignores the callback's exception, so
    the interrupt is sent again after the callback, silently."""
    import weakref

    from cdrr_pin._interrupts import interruptible

    class Owner:
        pass

    steps: list[str] = []

    def callback(ref: object) -> None:  # called while the last reference goes
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(10_000):  # the handler runs at one of these bytecodes
            pass
        steps.append("callback finished")  # never: the interrupt left the callback

    hook = sys.unraisablehook
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with interruptible(), pytest.raises(KeyboardInterrupt):
            owner = Owner()
            ref = weakref.ref(owner, callback)
            del owner
            steps.append("after the callback")
            time.sleep(5.0)  # the interrupt sent again arrives here (AGAIN_AFTER: 0.01 s)
            steps.append("never reached")
    finally:
        signal.signal(signal.SIGINT, previous)
    assert ref() is None
    assert steps == ["after the callback"]
    assert "Exception ignored" not in capfd.readouterr().err
    assert sys.unraisablehook is hook  # the block's hook is gone with it


def test_sweep_after_an_interrupt_at_start_up_completes_on_rerun(tmp_path):
    out = tmp_path / "out"
    proc = start_cli(sweep_cmd(out), ROOT)
    poll(lambda: proc.poll() is not None or worker_pids(proc.pid))
    os.killpg(proc.pid, signal.SIGINT)
    assert finish(proc) and proc.returncode == 130
    rerun = start_cli(sweep_cmd(out), ROOT)
    err = finish(rerun, timeout=300.0)
    assert rerun.returncode == 0, err
    assert len(list((out / "runs").glob("*.json"))) == 8


def test_sigkill_of_the_parent_takes_the_workers_and_a_rerun_cleans_up(tmp_path):
    out = tmp_path / "out"
    proc = start_cli(sweep_cmd(out), ROOT)
    pids = poll(
        lambda: proc.poll() is None and len(worker_pids(proc.pid)) == 2 and worker_pids(proc.pid)
    )
    os.kill(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=60)
    no_worker_survives(pids)  # the kernel killed them with their parent
    # what a killed run can leave: a temporary record and a staging directory (dead pid)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    tmp = out / "runs" / ".cdrr-pin-99999999-x1abcdef.000003_lyapunov.json.tmp"
    tmp.write_text('{"key": "000003_lyap')
    staging = out / ".cdrr-pin-staging-99999999-abcdefgh"
    staging.mkdir()
    (staging / ".cdrr-pin-staging").write_text("cdrr-pin staging directory of process 99999999\n")
    (staging / "a.npz").write_bytes(b"PK")
    rerun = start_cli(sweep_cmd(out), ROOT)
    err = finish(rerun, timeout=300.0)
    assert rerun.returncode == 0, err
    assert not tmp.exists() and not staging.exists()
    assert f"removed {tmp}" in err
    assert len(list((out / "runs").glob("*.json"))) == 8


def long_scenario(tmp_path):
    data = short_data()
    data["duration"] = 3.0  # [s]: long enough to be interrupted while it runs
    return write_scenario(tmp_path, data)


RUN_MOMENTS = {
    "checks": lambda proc, out: out.exists(),  # out is created, the cases are being checked
    "worker start-up": lambda proc, out: worker_pids(proc.pid),
}


@pytest.mark.parametrize("moment", list(RUN_MOMENTS))
def test_run_ctrl_c_at_any_moment_gives_rc_130(tmp_path, moment):
    path = long_scenario(tmp_path)
    out = tmp_path / "out"
    proc = start_cli(["run", str(path), "--out", str(out), "--workers", "2"], ROOT)
    seen: list[int] = []

    def marker():
        seen.extend(p for p in worker_pids(proc.pid) if p not in seen)
        return proc.poll() is not None or RUN_MOMENTS[moment](proc, out)

    poll(marker)
    os.killpg(proc.pid, signal.SIGINT)
    err = finish(proc)
    assert proc.returncode == 130, err
    assert err.strip().endswith("cdrr-pin run: interrupted"), err
    assert "Traceback" not in err, err
    no_worker_survives(seen)
    assert not list(out.glob("*.npz")) and not list(out.glob(".*.tmp"))


def test_sigterm_stops_run_like_ctrl_c(tmp_path):
    path = long_scenario(tmp_path)
    out = tmp_path / "out"
    proc = start_cli(["run", str(path), "--out", str(out), "--workers", "1"], ROOT)
    pids = poll(lambda: proc.poll() is not None or worker_pids(proc.pid))
    proc.send_signal(signal.SIGTERM)  # to the parent only, as a job scheduler does
    err = finish(proc)
    assert proc.returncode == 130 and "cdrr-pin run: interrupted" in err, err
    if isinstance(pids, list):
        no_worker_survives(pids)


def _other_thread_running():
    """A thread that does not block signals (as numpy's BLAS threads and Dask's do not)."""
    import threading

    stop = threading.Event()
    t = threading.Thread(target=stop.wait, daemon=True)
    t.start()
    return stop, t


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signals_held_delivers_a_signal_after_the_block_even_with_other_threads(sig):
    """The signal acts only when the block ends, with another thread running (a signal mask
    of the main thread let it through in the middle of reproduce's renames: test_reproduce)."""
    from cdrr_pin._interrupts import interruptible, signals_held

    stop, t = _other_thread_running()
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    reached = []
    try:
        with interruptible():  # SIGTERM as Ctrl-C, as the CLI runs it
            with pytest.raises(KeyboardInterrupt):
                with signals_held():
                    os.kill(os.getpid(), sig)
                    for _ in range(1000):  # many bytecodes: where an unheld signal acts
                        sum(range(100))
                    reached.append("end of block")
    finally:
        signal.signal(signal.SIGINT, previous)
        stop.set()
        t.join()
    assert reached == ["end of block"]


def test_signals_held_keeps_an_ignored_sigint_ignored():
    from cdrr_pin._interrupts import signals_held

    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with signals_held():
            os.kill(os.getpid(), signal.SIGINT)
        for _ in range(1000):
            sum(range(100))
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, previous)
