"""Figures of simulation results (the paper's Figs. 4-7 and 9-15).

Time plots shade the uncertainty window (mass ×1.1) and the disturbance window (Ω on the
cables). All functions take :class:`~cdrr_pin.sim.SimResult` objects keyed by a legend label
and write a PNG atomically; matplotlib runs headless (Agg, no pyplot state).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cdrr_pin._types import FloatArray
from cdrr_pin.plotting._io import new_figure, save_figure
from cdrr_pin.sim.result import SimResult

MAX_POINTS = 4000
STARTUP = 0.02  # [s] force plots are scaled to t > STARTUP (the start-up transient is noted)
Windows = Sequence[tuple[float, float, str]]  # (start, end, label)
_STYLES = ("-", "--", "-.", ":")


def _to_mm(x: FloatArray) -> FloatArray:
    """[m] → [mm]."""
    return 1e3 * x


def _stride(r: SimResult) -> slice:
    return slice(None, None, max(1, r.t.size // MAX_POINTS))


def _shade(ax: Any, windows: Windows) -> None:
    colours = ("tab:orange", "tab:purple", "tab:green")
    for i, (a, b, label) in enumerate(windows):
        ax.axvspan(a, b, color=colours[i % len(colours)], alpha=0.15, lw=0, label=label)


def _time_panel(
    ax: Any,
    results: Mapping[str, SimResult],
    field: str,
    column: int,
    ylabel: str,
    windows: Windows,
    *,
    scale: Callable[[FloatArray], FloatArray] | None = None,
    lw: float = 1.1,
) -> None:
    """One panel against time t [s]: column ``column`` of the array ``field`` of every result,
    in its line style (``scale``d, e.g. to degrees), over the shaded ``windows``."""
    for (label, r), style in zip(results.items(), _STYLES):
        s = _stride(r)
        y = getattr(r, field)[s, column]
        ax.plot(r.t[s], y if scale is None else scale(y), style, lw=lw, label=label)
    _shade(ax, windows)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)


def _finish(fig: Any, legend_ax: Any, title: str, path: str | os.PathLike[str]) -> Path:
    """The legend on ``legend_ax``, the title, and the PNG written atomically."""
    legend_ax.legend(fontsize=7)
    fig.suptitle(title)
    return save_figure(fig, path)


def windows_of(result: SimResult) -> list[tuple[float, float, str]]:
    """The uncertainty and disturbance windows that a result actually contains."""
    out: list[tuple[float, float, str]] = []
    t = result.t
    dt = float(t[1] - t[0]) if t.size > 1 else 0.0
    for mask, label in (
        (result.plant_index != 0, "mass x1.1"),
        (np.any(result.disturbance != 0, axis=1), "disturbance"),
    ):
        if mask.any():
            idx = np.flatnonzero(mask)
            # contiguous runs
            splits = np.flatnonzero(np.diff(idx) > 1)
            starts = np.concatenate([[idx[0]], idx[splits + 1]])
            ends = np.concatenate([idx[splits], [idx[-1]]])
            for a, b in zip(starts, ends):
                out.append((float(t[a]), float(t[b]) + dt, label))
    return out


def plot_joints(
    results: Mapping[str, SimResult],
    path: str | os.PathLike[str],
    title: str,
    windows: Windows = (),
) -> Path:
    """Desired and actual joint angles [deg], one panel per joint."""
    first = next(iter(results.values()))
    n = first.q.shape[1]
    fig = new_figure(4.0 * n, 3.4)
    axes = fig.subplots(1, n, squeeze=False)[0]
    for j, ax in enumerate(axes):
        s = _stride(first)
        ax.plot(
            first.t[s],
            np.rad2deg(first.q_des[s, j]),
            color="k",
            lw=2.2,
            alpha=0.35,
            label="desired",
        )
        _time_panel(ax, results, "q", j, f"joint {j + 1} [deg]", windows, scale=np.rad2deg, lw=1.2)
    return _finish(fig, axes[0], title, path)


def plot_hand_path(
    results: Mapping[str, SimResult], path: str | os.PathLike[str], title: str
) -> Path:
    """3-D hand path: desired X_des(t) and actual hand positions [m]."""
    fig = new_figure(5.6, 5.0)
    ax = fig.add_subplot(projection="3d")
    first = next(iter(results.values()))
    s = _stride(first)
    ax.plot(*first.hand_des[s].T, color="k", lw=2.5, alpha=0.35, label="desired (Eq. 37)")
    for (label, r), style in zip(results.items(), _STYLES):
        s = _stride(r)
        ax.plot(*r.hand[s].T, style, lw=1.1, label=label)
    ax.scatter(*first.hand_des[0], color="k", s=12)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(fontsize=7)
    ax.set_title(title, fontsize=10)
    return save_figure(fig, path)


def plot_errors(
    results: Mapping[str, SimResult],
    path: str | os.PathLike[str],
    title: str,
    windows: Windows = (),
) -> Path:
    """Hand tracking errors E_x, E_y, E_z [mm] against time."""
    fig = new_figure(12.0, 3.4)
    axes = fig.subplots(1, 3)
    for i, (ax, axis) in enumerate(zip(axes, "xyz")):
        _time_panel(ax, results, "hand_error", i, f"E_{axis} [mm]", windows, scale=_to_mm)
    return _finish(fig, axes[0], title, path)


def _clip_startup(
    ax: Any, results: Mapping[str, SimResult], cable: int, skip: float = STARTUP
) -> None:
    """Scale the axis to t > ``skip`` and say so when the start-up transient is cut off."""
    late = [r.tensions[r.t > skip, cable] for r in results.values()]
    early = [r.tensions[r.t <= skip, cable] for r in results.values()]
    if not all(x.size for x in late) or not all(x.size for x in early):
        return
    lo = min(float(x.min()) for x in late)
    hi = max(float(x.max()) for x in late)
    peak = max(float(x.max()) for x in early)
    if peak > hi + 0.1 * (hi - lo + 1e-9):
        pad = 0.08 * (hi - lo + 1e-9)
        ax.set_ylim(lo - pad, hi + pad)
        ax.text(
            0.98,
            0.97,
            f"start-up peak {peak:.0f} N at t < {1e3 * skip:g} ms (cut)",
            transform=ax.transAxes,
            ha="right",
            va="top",
            fontsize=6.5,
            color="0.35",
        )


def plot_forces(
    results: Mapping[str, SimResult],
    path: str | os.PathLike[str],
    title: str,
    windows: Windows = (),
) -> Path:
    """Cable tensions F_i [N] given by the allocator, one panel per cable."""
    first = next(iter(results.values()))
    m = first.tensions.shape[1]
    cols = min(m, 4)
    rows = int(np.ceil(m / cols))
    fig = new_figure(3.3 * cols, 3.0 * rows)
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).ravel()
    for i in range(m):
        _time_panel(axes[i], results, "tensions", i, f"F_{i + 1} [N]", windows)
        _clip_startup(axes[i], results, i)
    for ax in axes[m:]:
        ax.set_visible(False)
    return _finish(fig, axes[0], title, path)
