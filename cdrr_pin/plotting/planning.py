"""Fig. 2 of the paper, extended: joint paths with and without JLA, with the limits drawn."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from cdrr_pin.errors import OutputError
from cdrr_pin.planning.joint_trajectory import JointTrajectory
from cdrr_pin.plotting._io import new_figure, save_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes

_JOINT_LABELS = ("φ1", "φ2", "φ3")


def _row(
    axes: Sequence[Axes], title: str, with_jla: JointTrajectory, without: JointTrajectory
) -> None:
    for j, ax in enumerate(axes):
        label = _JOINT_LABELS[j] if j < len(_JOINT_LABELS) else f"q{j + 1}"
        ax.plot(
            without.t,
            np.degrees(without.q[:, j]),
            color="tab:red",
            lw=1.2,
            ls="--",
            label="without JLA",
        )
        ax.plot(
            with_jla.t, np.degrees(with_jla.q[:, j]), color="tab:blue", lw=1.5, label="with JLA"
        )
        for bound in (with_jla.lower[j], with_jla.upper[j]):
            ax.axhline(np.degrees(bound), color="k", lw=1.0, ls=":")
        lo, up = np.degrees(with_jla.lower[j]), np.degrees(with_jla.upper[j])
        data = np.concatenate([np.degrees(without.q[:, j]), np.degrees(with_jla.q[:, j])])
        span = max(data.max(), up) - min(data.min(), lo)
        ax.set_ylim(min(data.min(), lo) - 0.05 * span, max(data.max(), up) + 0.05 * span)
        ax.set_title(f"{title}: {label}", fontsize=9)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{label} [deg]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="best")


def plot_jla_comparison(
    paper_jla: JointTrajectory,
    paper_free: JointTrajectory,
    push_jla: JointTrajectory,
    push_free: JointTrajectory,
    path: str | os.PathLike[str],
    dpi: int = 120,
) -> Path:
    """Write a PNG like the paper's Fig. 2: joint paths with and without JLA, limits dotted.

    Row (a): the paper's motion (Eq. 37), where the limits do not bind (the closest approach is
    about 27°), so both plans coincide. Row (b): the cross-body reach, which drives φ1 past its
    limit without JLA and is held inside with JLA. Joints in [deg]; the dotted lines are the
    joint limits used by the JLA plan (Table II for the paper's arm).

    Args:
        paper_jla: Plan of the paper's motion with JLA.
        paper_free: Plan of the paper's motion without JLA.
        push_jla: Plan of the limit-pushing path with JLA.
        push_free: Plan of the limit-pushing path without JLA.
        path: Output file (.png); written to a temporary file beside it, then renamed.
        dpi: Resolution [dots per inch].

    Returns:
        The path written.

    Raises:
        OutputError: The directory does not exist or the file cannot be written.
    """
    out = Path(path)
    if not out.parent.is_dir():
        raise OutputError(f"cannot write {out}: directory {out.parent} does not exist")
    n = paper_jla.q.shape[1]
    fig = new_figure(3.6 * n, 6.4)
    axes = fig.subplots(2, n, squeeze=False)
    _row(axes[0], "(a) paper's motion, Eq. 37", paper_jla, paper_free)
    _row(axes[1], "(b) cross-body reach", push_jla, push_free)
    return save_figure(fig, out, dpi=dpi)
