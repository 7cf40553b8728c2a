"""Benchmark of the first run after a fresh install: what compiles, what it costs, first vs warm.

Three tables, each measured in this run:

1. **kernels**: every numba compilation of one command from an empty kernel cache
   (``NUMBA_CACHE_DIR`` = a fresh temporary folder), per kernel and signature: CPU time
   including the kernels it compiled on the way (``incl``) and without them (``excl``), the
   process that compiled it (the command, the background compile of the exact method, a
   worker) and the entry point that triggered it (the outermost kernel being compiled); then
   the totals per process, and every kernel and signature that more than one process
   compiled (work done twice: two processes missed the cache at the same time). A
   ``sitecustomize`` module (:data:`RECORDER`) puts a listener on numba's
   ``"numba:compile"`` event in every process of the command.
2. **first vs warm**: the command's wall and CPU time (its process and its children) from an
   empty kernel cache, then again with the cache that the first run filled, and the ratios
   first/warm of the same sitting (the issue's target: ≤ 1.5× wall).
3. **other first-run costs**: what a fresh installation pays besides numba: the import of the
   package with no ``.pyc`` (``PYTHONPYCACHEPREFIX`` = an empty folder; ``pip install``
   writes them, an editable install or a source checkout does not) against a warm import,
   and matplotlib's font cache (``MPLCONFIGDIR`` = an empty folder) against a warm one.

Run: ``python benchmarks/bench_cold_start.py`` (``cdrr-pin reproduce --quick``, about 3 min
on 2 cores), ``--full`` to add the default ``cdrr-pin reproduce``, ``--quick`` for a smoke run
(one tiny kernel instead of the paper's runs).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve()

TINY = (
    "import numpy as np; from cdrr_pin.allocation._kernels import linalg\nlinalg.norm(np.ones(2))"
)
"""The smoke run's command (``python -c``): one small kernel."""


# --- the recorder: in every process of the command (sitecustomize) --------------------------

RECORDER = """import json, os, sys, time
_out = os.environ.get("CDRR_BENCH_COMPILES")
if _out:
    from numba.core import event

    _stack = []
    _log = os.path.join(_out, "%d.jsonl" % os.getpid())

    class _Recorder(event.Listener):
        def on_start(self, ev):
            disp = ev.data["dispatcher"]
            name = disp.py_func.__module__ + "." + disp.py_func.__qualname__
            _stack.append([time.process_time(), 0.0, name, str(ev.data["args"])])

        def on_end(self, ev):
            t0, nested, name, sig = _stack.pop()
            dt = time.process_time() - t0
            top = _stack[0][2] if _stack else name
            row = dict(kernel=name, sig=sig, incl=dt, excl=dt - nested, top=top, argv=sys.argv,
                       ppid=os.getppid())
            if _stack:
                _stack[-1][1] += dt
            with open(_log, "a") as f:  # a line per compile: a worker ends without atexit
                f.write(json.dumps(row) + "\\n")

    event.register("numba:compile", _Recorder())
"""
"""``sitecustomize.py`` for the kernel table: every Python process started with it on its path
(the command, the background compile, the pool's workers) appends one JSON line per numba
compile to ``$CDRR_BENCH_COMPILES/<pid>.jsonl``. It imports numba at start-up (about 1 s per
process), so the table's process wall time is not a first-run time (table 2 is)."""


def _role(row: dict[str, Any]) -> str:
    """Which process of the command compiled: the command itself (a child of this one), the
    background compile (a ``python -c`` program started by it), or a worker."""
    if row["ppid"] == os.getpid():
        return "command"
    return "background" if row["argv"][:1] == ["-c"] else "worker"


# --- the measurements ------------------------------------------------------------------------


def _timed(cmd: list[str], env: dict[str, str]) -> tuple[float, float]:
    """(wall, CPU of the process and its children) of one command [s]."""
    before = os.times()
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = os.times()
    return wall, (after.children_user - before.children_user) + (
        after.children_system - before.children_system
    )


def _command(argv: list[str], out_dir: str) -> list[str]:
    if argv == ["tiny"]:
        return [sys.executable, "-c", TINY]
    return [sys.executable, "-m", "cdrr_pin", *argv, "--out", out_dir]


def kernel_table(argv: list[str], tmp: Path) -> list[str]:
    """Table 1 for one command: the compiles of each of its processes, and any kernel and
    signature compiled by more than one process (work done twice)."""
    tmp.mkdir(parents=True, exist_ok=True)
    site, logs = tmp / "site", tmp / "compiles"
    site.mkdir()
    logs.mkdir()
    (site / "sitecustomize.py").write_text(RECORDER)
    path = os.pathsep.join(p for p in (str(site), os.environ.get("PYTHONPATH", "")) if p)
    env = {
        **os.environ,
        "NUMBA_CACHE_DIR": str(tmp / "kernels-cache"),
        "PYTHONPATH": path,
        "CDRR_BENCH_COMPILES": str(logs),
    }
    t0 = time.perf_counter()
    subprocess.run(
        _command(argv, str(tmp / "kernels-out")),
        env=env,
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    wall = time.perf_counter() - t0
    rows = []
    for log in sorted(logs.glob("*.jsonl")):
        for line in log.read_text().splitlines():
            row = json.loads(line)
            row["role"] = _role(row)
            row["pid"] = log.stem
            rows.append(row)
    rows.sort(key=lambda r: -r["excl"])
    lines = [
        f"kernels compiled by `{' '.join(argv)}` from an empty cache (process wall {wall:.1f} s)",
        f"{'kernel':<44} {'incl s':>7} {'excl s':>7}  {'process':<10} {'entry point':<24} "
        "signature (CPU s)",
    ]
    for r in rows:
        kernel = r["kernel"].replace("cdrr_pin.", "")
        top = r["top"].replace("cdrr_pin.", "").split(".")[-1]
        lines.append(
            f"{kernel:<44} {r['incl']:7.2f} {r['excl']:7.2f}  {r['role']:<10} {top:<24} {r['sig']}"
        )
    by_process: dict[tuple[str, str], list[float]] = {}
    for r in rows:
        by_process.setdefault((r["role"], r["pid"]), []).append(r["excl"])
    for (role, pid), times in sorted(by_process.items()):
        label = f"total, {role} (pid {pid})"
        lines.append(f"{label:<44} {'':>7} {sum(times):7.2f}  {len(times)} compiles")
    tops: dict[str, float] = {}
    for r in rows:
        tops[r["top"]] = tops.get(r["top"], 0.0) + r["excl"]
    for name, t in sorted(tops.items(), key=lambda kv: -kv[1]):
        lines.append(f"  entry point {name.replace('cdrr_pin.', ''):<50} {t:7.2f} s")
    where: dict[tuple[str, str], set[str]] = {}
    for r in rows:
        where.setdefault((r["kernel"], r["sig"]), set()).add(r["pid"])
    twice = sorted(k for k, pids in where.items() if len(pids) > 1)
    spent = sum(r["excl"] for r in rows if (r["kernel"], r["sig"]) in set(twice))
    lines.append(f"compiled by more than one process: {len(twice)} ({spent:.2f} s CPU in all)")
    lines.extend(f"  {name.replace('cdrr_pin.', '')} {sig}" for name, sig in twice)
    return lines


def first_vs_warm(argv: list[str], tmp: Path, label: str, repeat: int = 1) -> list[str]:
    """Table 2 for one command: a first run from an empty cache, then a warm run, ``repeat``
    times in turn (a new empty cache each time); one line per pair, then the median and the
    largest of the ratios when there are several (the machine's load changes between pairs
    more than within one)."""
    name = " ".join(argv)
    lines, ratios = [], []
    for k in range(repeat):
        env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp / f"{label}-{k}-cache")}
        cmd = _command(argv, str(tmp / f"{label}-{k}-out"))
        first = _timed(cmd, env)
        warm = _timed(cmd, env)
        ratios.append((first[0] / warm[0], first[1] / warm[1]))
        lines.append(
            f"{name:<28} {first[0]:8.1f} {first[1]:8.1f} {warm[0]:8.1f} {warm[1]:8.1f} "
            f"{ratios[-1][0]:7.2f}x {ratios[-1][1]:7.2f}x"
        )
    if repeat > 1:
        for what, pick in (("median", statistics.median), ("largest", max)):
            wall, cpu = pick(r[0] for r in ratios), pick(r[1] for r in ratios)
            label = f"  {what} of {repeat} pairs"
            lines.append(f"{label:<65} {wall:7.2f}x {cpu:7.2f}x")
    return lines


def _empty_then_warm(label: str, code: str, var: str, folder: Path) -> str:
    """``python -c code`` with the environment variable ``var`` = an empty ``folder``, then
    again with what the first run left there: one line of table 3."""
    env = {**os.environ, var: str(folder)}
    empty = _timed([sys.executable, "-c", code], env)
    warm = _timed([sys.executable, "-c", code], env)
    return (
        f"{label:<36} {empty[1]:7.2f} {warm[1]:7.2f} s CPU ({empty[0]:.2f} / {warm[0]:.2f} s wall)"
    )


def other_costs(tmp: Path, smoke: bool) -> list[str]:
    """Table 3: imports without .pyc, matplotlib's font cache."""
    imp = "import cdrr_pin.allocation" if smoke else "import cdrr_pin.paper.reproduce, cdrr_pin.cli"
    mpl = "import matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot as plt; plt.figure()"
    return [
        _empty_then_warm("import, no .pyc / warm", imp, "PYTHONPYCACHEPREFIX", tmp / "pyc"),
        _empty_then_warm("matplotlib font cache, empty / warm", mpl, "MPLCONFIGDIR", tmp / "mpl"),
    ]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--full", action="store_true", help="also the default `cdrr-pin reproduce`")
    p.add_argument("--quick", action="store_true", help="a smoke run: one tiny kernel")
    p.add_argument("--kernels-only", action="store_true", help="only the table of compiles")
    p.add_argument("--repeat", type=int, default=1, help="first/warm pairs per command")
    args = p.parse_args(argv)
    commands = [["tiny"]] if args.quick else [["reproduce", "--quick"]]
    if args.full and not args.quick:
        commands.append(["reproduce"])
    with tempfile.TemporaryDirectory(prefix="bench-cold-") as name:
        tmp = Path(name)
        for lines in (kernel_table(commands[0], tmp / "k"),):
            print("\n".join(lines))
        if args.kernels_only:
            return 0
        print()
        print("first run (empty kernel cache) vs warm run (the cache it filled), same sitting")
        heads = ("wall 1st", "CPU 1st", "wall", "CPU", "wall x", "CPU x")
        print(f"{'command':<28} " + " ".join(f"{h:>8}" for h in heads))
        for i, cmd in enumerate(commands):
            print("\n".join(first_vs_warm(cmd, tmp, f"run{i}", args.repeat)), flush=True)
        print()
        print("other first-run costs")
        print("\n".join(other_costs(tmp, args.quick)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
