"""Workspace maps: every measure over a grid of joint angles or along a trajectory.

:func:`workspace_map` evaluates, per configuration q, the capacity margin of the required set
(:class:`~cdrr_pin.workspace.required.RequiredSet`), wrench closure, the tension factor,
σ_min(A) and cond(A), and the hand position. Large sets of configurations are cut into chunks;
the chunks run in this process or through a sweep executor (a local process pool or a Dask
cluster, :mod:`cdrr_pin.sweep.executor`), with the same numbers either way.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdrr_pin._io import atomic_write
from cdrr_pin._moved import moved_attribute, moved_getattr
from cdrr_pin._types import FloatArray
from cdrr_pin.errors import EmptyGrid, InvalidArgument, ShapeError, SizeError
from cdrr_pin.model.robot import CableRobot
from cdrr_pin.workspace.capacity import margin_stack
from cdrr_pin.workspace.measures import measures
from cdrr_pin.workspace.required import RequiredSet

if TYPE_CHECKING:
    from cdrr_pin.sweep.executor import Executor


DEFAULT_CHUNK = 2048  # configurations per chunk


MAX_GRID = 10**7
"""Most configurations one map may hold (its arrays then take about 1-2 GB; 25 points per joint
for 5 joints is 9.8e6)."""


def grid_shape(n: int, points: int | Sequence[int]) -> tuple[int, ...]:
    """The samples per joint of a grid over n joints, checked.

    Raises:
        EmptyGrid: A joint would have fewer than 1 sample.
        SizeError: More than :data:`MAX_GRID` configurations.
    """
    counts = np.broadcast_to(np.asarray(points), (n,)) if np.ndim(points) == 0 else points
    shape = tuple(int(c) for c in np.asarray(counts).ravel())
    if len(shape) != n or min(shape) < 1:
        raise EmptyGrid(
            f"a grid needs at least 1 point per joint for {n} joints, got points = {points!r}; "
            "give --grid N with N >= 1"
        )
    total = math.prod(shape)
    if total > MAX_GRID:
        raise SizeError(
            f"a grid of {' x '.join(map(str, shape))} points",
            f"{total:.3g} configurations",
            f"the limit of {MAX_GRID:.0e} configurations per map",
            "give fewer points per joint (--grid N), or map along a trajectory instead",
        )
    return shape


def joint_grid(
    lower: ArrayLike, upper: ArrayLike, points: int | Sequence[int]
) -> tuple[FloatArray, tuple[int, ...]]:
    """A full grid over a joint box: (k, n) configurations [rad] and its shape (one per joint).

    Args:
        lower: Lower joint bounds (n,) [rad].
        upper: Upper joint bounds (n,) [rad].
        points: Samples per joint (one number for all, or one per joint), each ≥ 1 (1: the
            middle of the range).

    Raises:
        EmptyGrid: A joint has fewer than 1 sample, or the bounds are inverted or not finite.
        SizeError: More than :data:`MAX_GRID` configurations (see :func:`grid_shape`).
    """
    lo = np.atleast_1d(np.asarray(lower, dtype=np.float64))
    hi = np.atleast_1d(np.asarray(upper, dtype=np.float64))
    n = lo.size
    if hi.shape != lo.shape or n == 0:
        raise EmptyGrid(f"joint bounds must be two vectors of the same length, got {lo}, {hi}")
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()):
        raise EmptyGrid(f"joint bounds must be finite [rad], got lower {lo}, upper {hi}")
    if (hi < lo).any():
        j = int(np.flatnonzero(hi < lo)[0])
        raise EmptyGrid(f"joint {j}: upper bound {hi[j]:g} < lower bound {lo[j]:g} rad; swap them")
    shape = grid_shape(n, points)
    axes = [
        np.linspace(lo[j], hi[j], shape[j]) if shape[j] > 1 else np.array([0.5 * (lo[j] + hi[j])])
        for j in range(n)
    ]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in mesh], axis=1), shape


@dataclass
class WorkspaceMap:
    """Arrays of a workspace map (one row per configuration) and what they were computed for.

    Attributes:
        q: Configurations (k, n) [rad].
        hand: Hand positions (k, 3) [m], world frame.
        capacity_margin: Capacity margin of the required set (k,) [N·m].
        full_rank: A(q) has rank n (k,).
        wrench_closed: Wrench closure (k,).
        closure_margin: max over unit null vectors of min F_i (k,).
        tension_factor: TF (k,) in [0, 1].
        sigma_min: σ_min(A) (k,) [m].
        condition: cond(A) (k,) (inf when rank-deficient).
        joint_names: Names of the joints, in the order of q's columns.
        lower, upper: The robot's joint limits [rad].
        required: The required set.
        grid_shape: Samples per joint when ``q`` is a full grid (C order), else None.
    """

    q: FloatArray
    hand: FloatArray
    capacity_margin: FloatArray
    full_rank: NDArray[np.bool_]
    wrench_closed: NDArray[np.bool_]
    closure_margin: FloatArray
    tension_factor: FloatArray
    sigma_min: FloatArray
    condition: FloatArray
    joint_names: tuple[str, ...]
    lower: FloatArray
    upper: FloatArray
    required: RequiredSet = field(default_factory=RequiredSet)
    grid_shape: tuple[int, ...] | None = None

    ARRAYS = (
        "q",
        "hand",
        "capacity_margin",
        "full_rank",
        "wrench_closed",
        "closure_margin",
        "tension_factor",
        "sigma_min",
        "condition",
    )

    margin = moved_attribute("cdrr_pin.workspace.maps.WorkspaceMap.margin")

    def __len__(self) -> int:
        return int(self.q.shape[0])

    @property
    def fraction_feasible(self) -> float:
        """Share of configurations with a positive capacity margin."""
        return float(np.mean(self.capacity_margin > 0.0)) if len(self) else math.nan

    def summary(self) -> str:
        """A few lines for people."""
        k = len(self)
        return (
            f"{k} configurations, required set: {self.required.describe()}\n"
            f"capacity margin > 0 in {100 * self.fraction_feasible:.1f} % "
            f"(min {self.capacity_margin.min():.3f}, median {np.median(self.capacity_margin):.3f}, "
            f"max {self.capacity_margin.max():.3f} N·m)\n"
            f"wrench-closed in {100 * np.mean(self.wrench_closed):.1f} %, "
            f"tension factor median {np.median(self.tension_factor):.3f}, "
            f"sigma_min min {self.sigma_min.min():.4g} m"
        )

    def save(self, path: str | os.PathLike[str]) -> str:
        """Write every array and the metadata to ``path`` (.npz), atomically."""
        req = self.required
        arrays: dict[str, Any] = {name: getattr(self, name) for name in self.ARRAYS}
        arrays.update(
            joint_names=np.array(self.joint_names),
            lower=self.lower,
            upper=self.upper,
            grid_shape=np.array(self.grid_shape or (), dtype=np.int64),
            required_gravity=np.array(req.gravity),
            required_torque_box=np.array(req.torque_box or (), dtype=float),
            required_hand_force_box=np.array(req.hand_force_box or (), dtype=float),
        )
        return str(atomic_write(path, lambda fh: np.savez_compressed(fh, **arrays)))

    @staticmethod
    def concatenate(parts: Sequence[WorkspaceMap]) -> WorkspaceMap:
        """Chunks joined in order (metadata from the first)."""
        first = parts[0]
        joined = {name: np.concatenate([getattr(p, name) for p in parts]) for name in first.ARRAYS}
        return WorkspaceMap(
            **joined,  # type: ignore[arg-type]
            joint_names=first.joint_names,
            lower=first.lower,
            upper=first.upper,
            required=first.required,
        )


def evaluate(
    robot: CableRobot, configurations: FloatArray, required: RequiredSet, measures_too: bool = True
) -> WorkspaceMap:
    """All measures at ``configurations`` (k, n) [rad], in this process (one chunk)."""
    k, n = configurations.shape
    m = robot.ncables
    geo, model = robot.cable_geometry, robot.model
    data = model.createData()
    a = np.empty((k, n, m))
    taus = np.zeros((k, n))
    hand = np.empty((k, 3))
    gens = np.zeros((k, n, 3)) if required.hand_force_box is not None else None
    for i, q in enumerate(configurations):
        geo.structure_into(model, data, q, a[i])
        if required.gravity:
            taus[i] = robot.gravity(q)
        hand[i] = robot.hand_position(q)
        if gens is not None:
            gens[i] = required.hand_generators(robot.hand_jacobian(q))
    f_min, f_max = robot.tension_bounds
    ms = margin_stack(a, f_min, f_max, taus, required.torque_half_widths(n), gens)
    closed = np.zeros(k, dtype=np.bool_)
    cmargin, tf = np.full(k, math.nan), np.full(k, math.nan)
    smin, cond = np.full(k, math.nan), np.full(k, math.nan)
    if measures_too:
        for i in range(k):
            mi = measures(a[i])
            closed[i], cmargin[i], tf[i] = mi.wrench_closed, mi.closure_margin, mi.tension_factor
            smin[i], cond[i] = mi.sigma_min, mi.condition
    return WorkspaceMap(
        q=configurations.copy(),
        hand=hand,
        capacity_margin=ms.capacity_margin,
        full_rank=ms.full_rank,
        wrench_closed=closed,
        closure_margin=cmargin,
        tension_factor=tf,
        sigma_min=smin,
        condition=cond,
        joint_names=tuple(robot.joint_names),
        lower=robot.lower_limits,
        upper=robot.upper_limits,
        required=required,
    )


def _evaluate_chunk(arg: tuple[CableRobot, FloatArray, RequiredSet, bool]) -> WorkspaceMap:
    """What an executor's worker runs (module level, so it pickles)."""
    return evaluate(*arg)


def workspace_map(
    robot: CableRobot,
    configurations: ArrayLike | None = None,
    grid: int | Sequence[int] | None = None,
    required: RequiredSet | None = None,
    lower: ArrayLike | None = None,
    upper: ArrayLike | None = None,
    executor: Executor | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: Callable[[int, int], None] | None = None,
    measures_too: bool = True,
) -> WorkspaceMap:
    """Evaluate the capacity margin and the standard measures over configurations.

    Give either ``configurations`` (a trajectory or any list, (k, n) [rad]) or ``grid``
    (samples per joint over [lower, upper], default the robot's joint limits).

    Args:
        robot: An arm with cables.
        configurations: Configurations (k, n) [rad].
        grid: Samples per joint (one number or one per joint), see :func:`joint_grid`.
        required: The required set (default: gravity only).
        lower, upper: Bounds of the grid [rad] (default: the robot's joint limits).
        executor: Run the chunks through this executor (local processes or Dask, all
            submitted at once, :func:`cdrr_pin.drive.drive`); None runs them here. It stays
            the caller's: an interruption or an exception cancels the chunks not handed back
            yet and is re-raised, and the executor stays open and usable (the caller closes
            it; its ``with`` block abandons it when the exception leaves the block).
        chunk: Configurations per chunk (≥ 1).
        progress: Called as ``progress(done, total)`` after each chunk.
        measures_too: Also compute closure, tension factor, σ_min and cond (otherwise NaN).

    Raises:
        EmptyGrid: No configuration to evaluate (an empty list, a grid with 0 points).
        ShapeError: ``configurations`` is not (k, n).
        InvalidArgument: Both or neither of ``configurations`` and ``grid``; no cables.
    """
    required = RequiredSet() if required is None else required
    if robot.ncables == 0:
        raise InvalidArgument(f"{robot.source} has no cables: load it with a cable set")
    if (configurations is None) == (grid is None):
        raise InvalidArgument("give workspace_map either configurations or grid, not both")
    shape = None
    if grid is not None:
        qs, shape = joint_grid(
            robot.lower_limits if lower is None else lower,
            robot.upper_limits if upper is None else upper,
            grid,
        )
    else:
        qs = np.asarray(configurations, dtype=np.float64)
        if qs.ndim == 1 and qs.size == 0:
            qs = qs.reshape(0, robot.nq)
        if qs.ndim != 2 or qs.shape[1] != robot.nq:
            raise ShapeError("configurations", f"(k, {robot.nq})", qs.shape)
        if not np.isfinite(qs).all():
            raise InvalidArgument("configurations contain NaN or inf; pass finite angles [rad]")
    if qs.shape[0] == 0:
        raise EmptyGrid("no configuration to evaluate: give at least one (or a grid)")
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise InvalidArgument(f"chunk must be an integer >= 1, got {chunk!r}")
    if required.torque_box is not None:
        required.torque_half_widths(robot.nq)  # wrong length fails here, not in a worker
    pieces = [qs[i : i + chunk] for i in range(0, qs.shape[0], chunk)]
    total = qs.shape[0]
    parts: list[WorkspaceMap | None] = [None] * len(pieces)
    done = 0
    if executor is None:
        for i, piece in enumerate(pieces):
            parts[i] = evaluate(robot, piece, required, measures_too)
            done += piece.shape[0]
            if progress is not None:
                progress(done, total)
    else:
        from cdrr_pin.drive import drive

        def keep(i: int, part: WorkspaceMap) -> None:
            nonlocal done
            parts[i] = part
            done += pieces[i].shape[0]
            if progress is not None:
                progress(done, total)

        chunks = (
            (_evaluate_chunk, (robot, piece, required, measures_too), i)
            for i, piece in enumerate(pieces)
        )
        drive(
            executor,
            chunks,
            keep,
            in_flight=len(pieces),
            interrupt="abandon",
            poll=0.5,
            owned=False,  # the caller's: it stays usable, the caller closes it
        )
    result = WorkspaceMap.concatenate([p for p in parts if p is not None])
    result.grid_shape = shape
    return result


__getattr__ = moved_getattr(__name__)
