"""The scenario command of ``cdrr-pin``: ``run`` (``reproduce``: :mod:`cdrr_pin.paper.cli`)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from cdrr_pin._io import check_output_dir


def _cmd_run(args: argparse.Namespace) -> int:
    import sys

    from cdrr_pin._interrupts import interruptible
    from cdrr_pin._io import remove_leftovers
    from cdrr_pin._lock import FolderLock
    from cdrr_pin.executor import make_executor
    from cdrr_pin.scenario.actuation import actuation_table, rigid_twin
    from cdrr_pin.scenario.build import check_metric_windows
    from cdrr_pin.scenario.config import load_scenario
    from cdrr_pin.scenario.folder import RunFolder, run_definition
    from cdrr_pin.scenario.runner import metrics_table, run_cases

    s = load_scenario(args.scenario)
    check_metric_windows(s, args.duration)  # a window the run never reaches: refused now
    names = args.case or [c.name for c in s.cases]
    for n in names:
        s.case(n)  # unknown names fail before anything runs
    out = Path(args.out)
    check_output_dir(out)
    runs = [(s, out)]
    if s.actuation.elastic:  # an elastic scenario runs on the rigid plant too, into out/rigid
        runs.append((rigid_twin(s), out / "rigid"))
    with FolderLock(out, "run"):  # one writer for out and out/rigid
        allocator = args.allocator or s.simulation.allocator
        definition = run_definition("run", args.scenario, args.duration or s.duration, allocator)
        folders = []
        for _, where in runs:
            check_output_dir(where)
            for p in remove_leftovers(where):
                print(f"removed {p}, left by an interrupted run", file=sys.stderr)
            folders.append(RunFolder(where, definition))  # another run's folder: refused now
        done = []
        try:
            with interruptible(), make_executor(args.workers, args.scheduler) as executor:
                for (scenario, _), folder in zip(runs, folders, strict=True):
                    done.append(
                        run_cases(
                            scenario,
                            names,
                            out_dir=str(folder.stage()),
                            allocator=args.allocator,
                            duration=args.duration,
                            progress=True,
                            executor=executor,
                            log=lambda line: print(line, file=sys.stderr),
                        )
                    )
            for folder, results in zip(folders, done, strict=True):  # all done: move them in
                folder.commit(
                    {
                        n: {**r.metrics, "npz": Path(r.npz).name if r.npz else None}
                        for n, r in results.items()
                    }
                )
        finally:
            for folder in folders:
                folder.discard()
    results = done[0]
    print(metrics_table(results))
    if len(done) > 1:
        print("\n" + actuation_table(results))
        print(f"\nthe same cases on the rigid plant ({out}/rigid)\n{metrics_table(done[1])}")
    written = f"{out}/metrics.json (merged per case), run.json and one .npz per simulated case"
    sessions: dict[str, Any] = {
        n: r.metrics["repetitions"] for n, r in results.items() if "repetitions" in r.metrics
    }
    if sessions:
        from cdrr_pin.patient.session import session_table
        from cdrr_pin.plotting.therapy import plot_session

        for n, rows in sessions.items():
            print("\n" + session_table(n, rows))
        plot_session(sessions, out / "therapy.png", title=f"{s.name}: per repetition")
        written += ", therapy.png"
    print(f"\nwrote {written}")
    return 0


def add_executor_arguments(p: argparse.ArgumentParser) -> None:
    """``--workers`` and ``--scheduler``, for a command that runs cases on an executor."""
    p.add_argument(
        "--workers", type=int, default=None, help="processes (default: one per usable CPU)"
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run the cases on an existing Dask cluster, e.g. tcp://HOST:8786 "
        "(pip install 'cdrr-pin[dask]')",
    )


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``run`` to the ``cdrr-pin`` parser."""
    p = sub.add_parser("run", help="run the cases of a scenario file")
    p.add_argument("scenario", help="scenario TOML file (see cdrr_pin/paper/paper.toml)")
    p.add_argument("--out", default="results", help="output directory (default: results/)")
    p.add_argument("--case", action="append", default=None, help="run only this case (repeatable)")
    p.add_argument("--allocator", default=None, help="override the scenario's allocator")
    p.add_argument("--duration", type=float, default=None, help="simulate only this long [s]")
    add_executor_arguments(p)
    p.set_defaults(handler=_cmd_run)
