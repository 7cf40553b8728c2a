"""`cdrr-pin reproduce`: the paper's study, Tables III and IV beside the paper's, and figures.

Every number in the "ours" columns is computed by the run; the paper's numbers come from
:mod:`cdrr_pin.paper.constants` and are labelled as the paper's. The direction of each comparison is
whatever the simulation gives (see docs/reproduction.md for why it differs from the paper).
"""

from __future__ import annotations

import math
import os
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cdrr_pin._io import (
    atomic_write_text,
    check_output_dir,
    remove_leftovers,
)
from cdrr_pin._lock import FolderLock
from cdrr_pin.control import defaults
from cdrr_pin.paper import constants as paper
from cdrr_pin.paper.figures import make_figures
from cdrr_pin.paper.scenario import load_paper_scenario
from cdrr_pin.progress import RunProgress
from cdrr_pin.scenario.config import Scenario
from cdrr_pin.scenario.folder import RunFolder, run_definition
from cdrr_pin.scenario.runner import Task, case_durations, metrics_table, run_tasks
from cdrr_pin.sim.result import SimResult

if TYPE_CHECKING:
    from cdrr_pin.executor import Executor

#: The paper's cases (Section numbers) and the runs they need.
PAPER_CASES = (
    "6.1.1_lyapunov",
    "6.1.2_lyapunov",
    "6.2.1_computed_torque_like",
    "6.2.1_computed_torque_like_compensated",
    "6.3_computed_torque_like_compensated",
    "6.3_lyapunov",
)
#: Two standard baselines under the same perturbations (``--baselines``), not in the paper.
BASELINE_CASES = ("baseline_computed_torque", "baseline_pd_gravity")
QUICK_DURATION = 3.5  # [s] reduced mode: long enough to enter the [3, 10] s tracking window
SENSITIVITY_ALLOCATOR = "interval"  # exact min-norm like OSQP for r = 1, and faster


@dataclass(frozen=True)
class Variant:
    """One row of the sensitivity table: a parameter the paper leaves out, changed."""

    parameter: str
    value: str
    controller: str  # the controller label that the change affects
    changes: dict[str, Any]


def sensitivity_variants(s: Scenario) -> list[Variant]:
    """ε of the Lyapunov law; δ, β(0), ψ (and β_min, φ) of the compensation."""
    lyap: dict[str, Any] = dict(s.controllers["lyapunov"].params)
    comp: dict[str, Any] = dict(s.controllers["computed_torque_like_compensated"].params)
    eps0 = float(lyap.get("epsilon", 1.0))
    delta0 = [float(x) for x in comp.get("delta", list(defaults.DELTA))]
    out = [
        Variant("epsilon [1/s]", f"{eps0 * f:g}", "lyapunov", {"epsilon": eps0 * f})
        for f in (0.2, 5.0, 20.0)
    ]
    out += [
        Variant(
            "delta (x default)",
            f"x{f:g}",
            "computed_torque_like_compensated",
            {"delta": [d * f for d in delta0]},
        )
        for f in (0.5, 2.0)
    ]
    for key, label, factors in (
        ("beta0", "beta(0)", (0.1, 10.0)),
        ("psi", "psi [s]", (0.2, 4.0)),
        ("beta_min", "beta_min", (0.5, 4.0)),
    ):
        base = float(comp.get(key, 1.0))
        out += [
            Variant(label, f"{base * f:g}", "computed_torque_like_compensated", {key: base * f})
            for f in factors
        ]
    return out


def _variant_scenario(s: Scenario, v: Variant) -> Scenario:
    spec = s.controllers[v.controller]
    controllers = dict(s.controllers)
    controllers[v.controller] = replace(spec, params={**spec.params, **v.changes})
    return s.with_changes(controllers=controllers)


def improvement(before: float, after: float) -> float:
    """Relative improvement (before − after)/before [%]."""
    return 100.0 * (before - after) / before if before else math.nan


def _table(
    title: str,
    columns: tuple[str, str],
    paper_vals: tuple[dict[str, float], ...],
    ours: tuple[dict[str, Any], ...],
) -> str:
    rows = (
        ("tracking_integral", "int_3^10 |E|^2 dt [m^2 s]", "{:.4e}"),
        ("tension_integral", "int_0^10 sum F^2 dt [N^2 s]", "{:.1f}"),
    )
    w = 24
    head = f"{'metric':<29}| {columns[0]:<{w}}| {columns[1]:<{w}}| {'improvement':<{w}}"
    sub = (
        f"{'':<29}| {'paper':>10}  {'ours':>11} | {'paper':>10}  {'ours':>11} "
        f"| {'paper':>10}  {'ours':>11}"
    )
    lines = [title, head, sub, "-" * len(sub)]
    for key, label, fmt in rows:
        p0, p1 = paper_vals[0][key], paper_vals[1][key]
        o0, o1 = ours[0][key], ours[1][key]
        lines.append(
            f"{label:<29}| {fmt.format(p0):>10}  {fmt.format(o0):>11} "
            f"| {fmt.format(p1):>10}  {fmt.format(o1):>11} "
            f"| {improvement(p0, p1):>9.2f}%  {improvement(o0, o1):>10.2f}%"
        )
    return "\n".join(lines)


def paper_tables(metrics: dict[str, dict[str, Any]]) -> str:
    """Tables III and IV: the paper's value, ours and the relative improvement per metric."""
    t3 = _table(
        "Table III - computed-torque-like control, with uncertainty and disturbance (6.2.1)",
        ("without compensation", "with compensation"),
        (paper.PAPER_TABLE_III["without_compensation"], paper.PAPER_TABLE_III["with_compensation"]),
        (metrics["6.2.1_computed_torque_like"], metrics["6.2.1_computed_torque_like_compensated"]),
    )
    t4 = _table(
        "Table IV - Lyapunov vs computed-torque-like with compensation, both perturbations (6.3)",
        ("Lyapunov-based", "CTL + compensation"),
        (
            paper.PAPER_TABLE_IV["lyapunov"],
            paper.PAPER_TABLE_IV["computed_torque_like_compensated"],
        ),
        (metrics["6.3_lyapunov"], metrics["6.3_computed_torque_like_compensated"]),
    )
    note = (
        "improvement = (left - right)/left. Paper's columns: Tables III/IV of the paper as "
        "printed;\nours: computed by this run. The paper's own text gives two values for the "
        "CTL+compensation\ntension integral (3.7241e3 in Table III, 3.4184e3 in Table IV) "
        "for the same run."
    )
    return f"{t3}\n\n{t4}\n\n{note}"


#: The directions the paper claims: (claim, case that should be lower, case it is compared
#: with, metric). "Lower" is better for both integrals.
CLAIMS = (
    (
        "compensation improves tracking (III)",
        "6.2.1_computed_torque_like_compensated",
        "6.2.1_computed_torque_like",
        "tracking_integral",
    ),
    (
        "compensation lowers tension (III)",
        "6.2.1_computed_torque_like_compensated",
        "6.2.1_computed_torque_like",
        "tension_integral",
    ),
    (
        "CTL+comp tracks better than Lyapunov (IV)",
        "6.2.1_computed_torque_like_compensated",
        "6.3_lyapunov",
        "tracking_integral",
    ),
    (
        "CTL+comp needs less tension than Lyapunov (IV)",
        "6.2.1_computed_torque_like_compensated",
        "6.3_lyapunov",
        "tension_integral",
    ),
)
_WINDOW = {"tracking_integral": "track_from", "tension_integral": "tension_from"}


def conclusions(metrics: dict[str, dict[str, Any]]) -> dict[str, bool | None]:
    """The directions the paper claims, as our run gives them: True or False, or None when a
    metric compared is not a number (a window the run does not reach gives NaN), which can
    support no conclusion (:func:`conclusion_lines` says why)."""
    out: dict[str, bool | None] = {}
    for claim, lower, other, key in CLAIMS:
        a, b = float(metrics[lower][key]), float(metrics[other][key])
        out[claim] = bool(a < b) if math.isfinite(a) and math.isfinite(b) else None
    return out


def conclusion_lines(metrics: dict[str, dict[str, Any]], windows: Any = None) -> list[str]:
    """One line per claim: ``yes``, ``no`` or ``cannot tell`` with the metric at fault and why.

    Args:
        metrics: The cases' metrics.
        windows: The scenario's ``[metrics]`` (``track_from``, ``tension_from`` [s]), to say
            when a window starts after the run ends; None: not said.
    """
    lines = []
    for (claim, lower, other, key), verdict in zip(CLAIMS, conclusions(metrics).values()):
        if verdict is not None:
            lines.append(f"  {claim}: {'yes' if verdict else 'no'}")
            continue
        why = []
        for case in (lower, other):
            value = float(metrics[case][key])
            if math.isfinite(value):
                continue
            start = getattr(windows, _WINDOW[key], None)
            end = metrics[case].get("duration")
            reason = "its window holds fewer than two samples"
            if start is not None and isinstance(end, float) and end < start:
                reason = f"its window starts at {start:g} s, after the run ends at {end:g} s"
            why.append(f"{key} of {case} is {value} ({reason})")
        lines.append(f"  {claim}: cannot tell: {'; '.join(why)}")
    return lines


def sensitivity_table(
    base: dict[str, dict[str, Any]], rows: list[tuple[Variant, dict[str, Any]]]
) -> str:
    """How the conclusions move with the parameters the paper leaves out.

    Each row changes one parameter of one controller and compares, with both perturbations:
    the compensated CTL against the CTL without compensation (Table III's tracking claim) and
    against the Lyapunov controller (Table IV's claims), as ratios and differences.
    """
    ctl = base["6.2.1_computed_torque_like"]
    lyap0 = base["6.3_lyapunov"]
    comp0 = base["6.3_computed_torque_like_compensated"]
    head = (
        f"{'parameter':<18} {'value':>7} {'of':<6} | {'tracking':>10} {'tension':>8} | "
        f"{'CTLc/CTL':>9} {'CTLc/Lyap':>9} {'CTLc-Lyap':>10}"
    )
    sub = (
        f"{'':<18} {'':>7} {'':<6} | {'[m^2 s]':>10} {'[N^2 s]':>8} | "
        f"{'tracking':>9} {'tracking':>9} {'tension':>10}"
    )
    lines = [
        "Sensitivity to the parameters the paper leaves out: each row changes one value of one",
        "controller (both perturbations). CTLc/CTL < 1: the compensation improves tracking",
        "(Table III); CTLc/Lyap < 1, CTLc-Lyap < 0: CTL + compensation beats Lyapunov (Table IV).",
        head,
        sub,
        "-" * len(head),
    ]
    all_rows: list[tuple[str, str, str, dict[str, Any]]] = [
        ("(defaults)", "", "lyapunov", lyap0),
        ("(defaults)", "", "computed_torque_like_compensated", comp0),
    ] + [(v.parameter, v.value, v.controller, m) for v, m in rows]
    for parameter, value, controller, m in all_rows:
        lyap = m if controller == "lyapunov" else lyap0
        comp = m if controller != "lyapunov" else comp0
        tag = "Lyap." if controller == "lyapunov" else "CTLc"
        dt = (
            100.0 * (comp["tension_integral"] - lyap["tension_integral"]) / lyap["tension_integral"]
        )
        lines.append(
            f"{parameter:<18} {value:>7} {tag:<6} | {m['tracking_integral']:>10.3e} "
            f"{m['tension_integral']:>8.1f} | "
            f"{comp['tracking_integral'] / ctl['tracking_integral']:>9.3f} "
            f"{comp['tracking_integral'] / lyap['tracking_integral']:>9.3f} {dt:>9.2f}%"
        )
    return "\n".join(lines)


def reproduce(
    out: str | os.PathLike[str] = "results",
    allocator: str | None = None,
    duration: float | None = None,
    sensitivity: bool = False,
    baselines: bool = False,
    figures: bool = True,
    workers: int | None = None,
    scenario: Scenario | None = None,
    log: Callable[[str], None] = print,
    show_progress: bool = True,
    executor: Executor | None = None,
) -> dict[str, Any]:
    """Run the paper's study and write ``metrics.json``, one ``.npz`` per case, ``tables.txt``
    and the figures into ``out``.

    Args:
        out: Output directory (created; files in it are replaced atomically).
        allocator: Override the scenario's allocator (``"osqp"`` by default, ``"interval"``).
        duration: Simulate only this long [s] (reduced mode; the paper's is 10 s).
        sensitivity: Also run the sensitivity table (11 more runs, interval allocator).
        baselines: Also run computed torque and PD + gravity with both perturbations.
        figures: Write the PNG figures.
        workers: Processes (default: one per CPU this process may use).
        scenario: Default: the shipped paper scenario.
        log: Where the report lines go.
        show_progress: Show the progress bar (on a terminal).
        executor: Where the cases run (default: ``workers`` local processes).

    Returns:
        ``{"metrics": ..., "tables": str, "sensitivity": str | None, "conclusions": ...}``.

    Raises:
        OutputError: ``out`` is not writable (checked before anything runs), another
            process is writing into it (:class:`~cdrr_pin._lock.FolderLock`), or it holds
            another run (:class:`~cdrr_pin.scenario.folder.RunFolder`).
    """
    s = scenario or load_paper_scenario()
    out_dir = Path(out)
    check_output_dir(out_dir)
    for p in remove_leftovers(out_dir):
        log(f"removed {p}, left by an interrupted run")
    started = time.perf_counter()
    case_names = PAPER_CASES + (BASELINE_CASES if baselines else ())
    distinct = []
    for name in case_names:
        target = s.resolved(s.case(name)).name
        if target not in distinct:
            distinct.append(target)
    tasks = [Task(n, s, n, allocator) for n in distinct]
    variants = sensitivity_variants(s) if sensitivity else []
    label_case = {
        "lyapunov": "6.1.2_lyapunov",
        "computed_torque_like_compensated": "6.2.1_computed_torque_like_compensated",
    }
    for i, v in enumerate(variants):
        tasks.append(
            Task(
                f"sensitivity_{i:02d}",
                _variant_scenario(s, v),
                label_case[v.controller],
                allocator=SENSITIVITY_ALLOCATOR,
                save=False,
            )
        )
    from cdrr_pin.executor import pool_size

    alloc_name = allocator or s.simulation.allocator
    log(
        f"cdrr-pin reproduce: {len(distinct)} runs"
        + (f" + {len(variants)} sensitivity runs" if variants else "")
        + ", "
        f"dt = {s.simulation.dt:g} s, {s.simulation.integrator}, allocator {alloc_name}, "
        f"{duration if duration else s.duration:g} s each, "
        + (executor.describe() if executor else f"{pool_size(len(tasks), workers)} workers")
    )
    progress = RunProgress("simulating", case_durations(tasks, duration)) if show_progress else None
    # one writer per folder (released on the way out, whatever ends the run), one run per
    # folder: another run's folder is refused before anything runs
    with FolderLock(out_dir, "reproduce"):
        definition = run_definition("reproduce", s.source, duration or s.duration, alloc_name)
        folder = RunFolder(out_dir, definition)
        staging = folder.stage()
        try:
            done = run_tasks(
                tasks,
                out_dir=str(staging),
                duration=duration,
                workers=workers,
                progress=progress,
                executor=executor,
                log=log,
            )
            metrics: dict[str, dict[str, Any]] = {}
            for name in case_names:
                spec = s.case(name)
                res = done[s.resolved(spec).name]
                m: dict[str, Any] = dict(res.metrics)
                m.update(
                    {
                        "section": name.split("_")[0],
                        "controller": s.resolved(spec).controller,
                        "uncertainty": s.resolved(spec).uncertainty,
                        "disturbance": s.resolved(spec).disturbance,
                        "npz": f"{name}.npz",
                        "same_run_as": spec.same_as,
                    }
                )
                metrics[name] = m
            # One staged .npz per case, named after it (the same run under a second name: a hard
            # link if we can); moved in with tables.txt by folder.commit, signals held.
            for name in case_names:
                if s.case(name).same_as:
                    src = staging / f"{s.resolved(s.case(name)).name}.npz"
                    try:
                        os.link(src, staging / f"{name}.npz")
                    except OSError:
                        shutil.copyfile(src, staging / f"{name}.npz")
            tables = paper_tables(metrics)
            concl = conclusions(metrics)
            sens = None
            if variants:
                sens = sensitivity_table(
                    metrics,
                    [(v, done[f"sensitivity_{i:02d}"].metrics) for i, v in enumerate(variants)],
                )
            meta = {"dt": s.simulation.dt, "wall_time": time.perf_counter() - started}
            text = (
                tables
                + "\n\nConclusions as our run gives them:\n"
                + "\n".join(conclusion_lines(metrics, s.metrics))
            )
            if baselines:
                text += "\n\nAll cases (ours):\n" + metrics_table(
                    {n: done[s.resolved(s.case(n)).name] for n in case_names}
                )
            if sens:
                text += "\n\n" + sens
            atomic_write_text(staging / "tables.txt", text + "\n")
            folder.commit(metrics, meta, also=("tables.txt",))  # run.json, metrics.json, merged
            if figures:
                loaded = {
                    n: SimResult.load(out_dir / f"{n}.npz")
                    for n in (
                        "6.1.1_lyapunov",
                        "6.1.2_lyapunov",
                        "6.2.1_computed_torque_like",
                        "6.2.1_computed_torque_like_compensated",
                    )
                }
                make_figures(s, out_dir, loaded, log)
        finally:
            folder.discard()
    log("")
    log(text)
    log(
        f"\nwrote {out_dir}/metrics.json, tables.txt, {len(case_names)} .npz"
        f"{' and the figures' if figures else ''} in {time.perf_counter() - started:.1f} s"
    )
    return {"metrics": metrics, "tables": tables, "sensitivity": sens, "conclusions": concl}
