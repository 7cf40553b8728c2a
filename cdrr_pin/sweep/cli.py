"""``cdrr-pin sweep SWEEP.toml [--out DIR] [--workers N | --scheduler ADDRESS]``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _stored(out: Path) -> int:
    try:
        return sum(1 for _ in (out / "runs").glob("*.json"))
    except OSError:
        return 0


def _interrupted(sweep_total: int, out: Path) -> int:
    print(
        f"interrupted: {_stored(out)}/{sweep_total} runs stored; rerun the same command to finish",
        file=sys.stderr,
    )
    return 130


def _cmd_sweep(args: argparse.Namespace) -> int:
    from cdrr_pin._interrupts import interruptible
    from cdrr_pin._lock import FolderLock
    from cdrr_pin.errors import ClusterLost
    from cdrr_pin.executor import make_executor
    from cdrr_pin.sweep.config import load_sweep
    from cdrr_pin.sweep.runner import run_sweep
    from cdrr_pin.sweep.store import ResultStore
    from cdrr_pin.sweep.summary import summary_table, write_summary

    sweep = load_sweep(args.sweep)
    out = Path(args.out)
    # the same message and rc 130 whenever the interruption comes (start-up, runs, summary)
    try:
        with interruptible(), FolderLock(out, "sweep"):  # one writer, until the summary
            with make_executor(args.workers, args.scheduler) as executor:
                outcome = run_sweep(sweep, out, executor, limit=args.limit)
            if outcome.interrupted:
                return _interrupted(sweep.total, out)
            records = [r for r in ResultStore(out, sweep).records()]
            summary, paths = write_summary(sweep, records, out, figures=not args.no_figures)
    except KeyboardInterrupt:
        return _interrupted(sweep.total, out)
    except ClusterLost as exc:  # the records stored before are kept
        print(
            f"cdrr-pin sweep: error: {exc}; {_stored(out)}/{sweep.total} runs are stored",
            file=sys.stderr,
        )
        return 2
    print(summary_table(summary))
    rate = outcome.simulated / outcome.wall if outcome.wall > 0 else 0.0
    print(
        f"\nthis call: {len(outcome.executed)} runs ({len(outcome.failed)} failed), "
        f"{outcome.skipped} already stored, {outcome.wall:.1f} s wall, "
        f"{rate:.2f} simulated s per wall s"
    )
    print(
        f"wrote {len(paths)} files in {out}/ (summary.json"
        + (", figures)" if len(paths) > 1 else ")")
        + f" and {summary['done']} run records "
        f"in {out}/runs/"
    )
    return 0


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg, unused-ignore]
    """Add ``sweep`` to the ``cdrr-pin`` parser."""
    p = sub.add_parser(
        "sweep",
        help="Monte Carlo / grid sweep of a scenario (local cores or a Dask cluster)",
        description="Run the samples of a sweep file (see cdrr_pin/sweep/example_sweep.toml), "
        "storing one record per run in OUT/runs/ as it finishes; rerunning the same command "
        "skips what is stored and finishes the rest.",
    )
    p.add_argument("sweep", help="sweep TOML file")
    p.add_argument(
        "--out", default="sweep_results", help="output directory (default: sweep_results/)"
    )
    p.add_argument(
        "--workers", type=int, default=None, help="local processes (default: one per usable CPU)"
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on an existing Dask cluster, e.g. tcp://HOST:8786 (pip install 'cdrr-pin[dask]')",
    )
    p.add_argument(
        "--limit",
        type=int,
        default=None,
        metavar="K",
        help="run at most K of the missing runs, then stop (rerun to continue)",
    )
    p.add_argument("--no-figures", action="store_true", help="do not write the PNG figures")
    p.set_defaults(handler=_cmd_sweep)
