"""The figure of a therapy session: assistance, error and contribution against repetition."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

from cdrr_pin.plotting._io import new_figure, save_figure

_PANELS = (
    ("mean_assistance", 1.0, "mean assistance ‖τ_r‖ [N·m]"),
    ("rms_error", 1e3, "RMS hand error [mm]"),
    ("contribution", 1.0, "patient's contribution [%]"),
)


def plot_session(
    sessions: Mapping[str, Sequence[Mapping[str, float]]],
    path: str | os.PathLike[str],
    title: str = "therapy sessions",
) -> Path:
    """One line per case: mean assistance, RMS hand error and the patient's contribution of
    each repetition (the rows of :func:`~cdrr_pin.patient.session.repetition_metrics`).

    Cases whose name ends in ``_tracking`` are dashed, the others solid; a case's colour is
    shared with the case of the same patient (the name up to its last ``_``).
    """
    fig = new_figure(13.0, 4.0)
    axes = fig.subplots(1, len(_PANELS))
    patients: list[str] = []
    for name in sessions:
        who = name.rsplit("_", 1)[0]
        if who not in patients:
            patients.append(who)
    colours = [f"C{i % 10}" for i in range(len(patients))]
    for name, rows in sessions.items():
        reps = [int(r["repetition"]) for r in rows]
        colour = colours[patients.index(name.rsplit("_", 1)[0])]
        style = "--" if name.endswith("_tracking") else "-"
        for ax, (key, scale, _) in zip(axes, _PANELS, strict=True):
            ax.plot(
                reps,
                [scale * r[key] for r in rows],
                style,
                marker="o",
                ms=3,
                color=colour,
                label=name,
            )
    for ax, (_, _, label) in zip(axes, _PANELS, strict=True):
        ax.xaxis.get_major_locator().set_params(integer=True)
        ax.set_xlabel("repetition")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(title)
    return save_figure(fig, path)
