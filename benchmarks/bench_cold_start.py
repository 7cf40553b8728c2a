"""Benchmark of the first run after a fresh install: what compiles, what it costs, first vs warm.

Three tables, each measured in this run:

1. **kernels**: every numba compilation of one command from an empty kernel cache
   (``NUMBA_CACHE_DIR`` = a fresh temporary folder), per kernel and signature: wall time
   including the kernels it compiled on the way (``incl``) and without them (``excl``), and
   the entry point that triggered it (the outermost kernel being compiled). Only the
   command's own process is seen (a listener on numba's ``"numba:compile"`` event); kernels
   found in the cache afterwards that it did not compile were compiled by another process (the
   background compile of the exact method, or a worker) and are listed as such.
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
import pickle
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


# --- the probe: runs in a child process with the fresh cache ---------------------------------


def _probe(out: str, argv: list[str]) -> None:
    """Run ``cdrr-pin argv`` (or the tiny command for ``argv == ["tiny"]``) with a listener on
    numba's compile events; write the compilations to ``out`` (JSON)."""
    from numba.core import event

    rows: list[dict[str, Any]] = []
    stack: list[list[Any]] = []

    class Recorder(event.Listener):
        def on_start(self, ev: Any) -> None:
            disp = ev.data["dispatcher"]
            name = f"{disp.py_func.__module__}.{disp.py_func.__qualname__}"
            stack.append([time.process_time(), 0.0, name, str(ev.data["args"])])

        def on_end(self, ev: Any) -> None:
            t0, nested, name, sig = stack.pop()
            dt = time.process_time() - t0
            top = stack[0][2] if stack else name
            rows.append({"kernel": name, "sig": sig, "incl": dt, "excl": dt - nested, "top": top})
            if stack:
                stack[-1][1] += dt

    event.register("numba:compile", Recorder())
    if argv == ["tiny"]:
        exec(TINY, {})
    else:
        from cdrr_pin.cli import main

        code = main(argv)
        if code:
            raise SystemExit(code)
    Path(out).write_text(json.dumps(rows))


# --- the measurements ------------------------------------------------------------------------


def _cached_signatures(cache: Path) -> set[tuple[str, str]]:
    """(kernel file stem.qualname, signature) of every entry of numba's cache indexes."""
    found = set()
    for index in cache.rglob("*.nbi"):
        try:
            with index.open("rb") as f:  # numba's index: its version, then (stamp, overloads)
                pickle.load(f)
                _stamp, overloads = pickle.loads(f.read())
        except Exception:  # another numba's format: skip it
            continue
        name = index.name.split("-")[0]
        for key in overloads:
            found.add((name, str(key[0])))
    return found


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
    """Table 1 for one command."""
    tmp.mkdir(parents=True, exist_ok=True)
    cache = tmp / "kernels-cache"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    out = tmp / "compiles.json"
    cli = argv if argv == ["tiny"] else [*argv, "--out", str(tmp / "kernels-out")]
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, str(HERE), "--probe", str(out), "--", *cli],
        env=env,
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    wall = time.perf_counter() - t0
    rows = json.loads(out.read_text())
    rows.sort(key=lambda r: -r["excl"])
    lines = [
        f"kernels compiled by `{' '.join(argv)}` from an empty cache (process wall {wall:.1f} s)",
        f"{'kernel':<44} {'incl s':>7} {'excl s':>7}  {'entry point':<28} signature (CPU s)",
    ]
    for r in rows:
        kernel = r["kernel"].replace("cdrr_pin.", "")
        top = r["top"].replace("cdrr_pin.", "").split(".")[-1]
        lines.append(f"{kernel:<44} {r['incl']:7.2f} {r['excl']:7.2f}  {top:<28} {r['sig']}")
    total = sum(r["excl"] for r in rows)
    label = "total (compiles in this process)"
    lines.append(f"{label:<44} {'':>7} {total:7.2f}  {len(rows)} compiles")
    tops: dict[str, float] = {}
    for r in rows:
        tops[r["top"]] = tops.get(r["top"], 0.0) + r["excl"]
    for name, t in sorted(tops.items(), key=lambda kv: -kv[1]):
        lines.append(f"  entry point {name.replace('cdrr_pin.', ''):<50} {t:7.2f} s")
    seen = {(".".join(r["kernel"].split(".")[-2:]), r["sig"]) for r in rows}
    elsewhere = sorted(_cached_signatures(cache) - seen)
    lines.append(f"compiled by another process (background compile or worker): {len(elsewhere)}")
    lines.extend(f"  {name} {sig}" for name, sig in elsewhere)
    return lines


def first_vs_warm(argv: list[str], tmp: Path, label: str) -> list[str]:
    """Table 2 for one command: first run from an empty cache, then a warm run."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp / f"{label}-cache")}
    cmd = _command(argv, str(tmp / f"{label}-out"))
    first = _timed(cmd, env)
    warm = _timed(cmd, env)
    name = " ".join(argv)
    return [
        f"{name:<28} {first[0]:8.1f} {first[1]:8.1f} {warm[0]:8.1f} {warm[1]:8.1f} "
        f"{first[0] / warm[0]:7.2f}x {first[1] / warm[1]:7.2f}x"
    ]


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
    p.add_argument("--probe", help=argparse.SUPPRESS)
    p.add_argument("rest", nargs="*", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.probe:
        _probe(args.probe, args.rest)
        return 0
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
            print("\n".join(first_vs_warm(cmd, tmp, f"run{i}")), flush=True)
        print()
        print("other first-run costs")
        print("\n".join(other_costs(tmp, args.quick)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
