"""``cdrr-pin workspace [SCENARIO.toml | --urdf ... --cables ...] [--grid N] [--out DIR]``: maps,
figures, workspace.npz."""

from __future__ import annotations

import argparse
import itertools
import math
from pathlib import Path

import numpy as np


def _cmd_workspace(args: argparse.Namespace) -> int:
    from cdrr_pin.errors import InvalidArgument, OutputError
    from cdrr_pin.progress import RunProgress
    from cdrr_pin.robot_options import command_configuration, command_robot, given_options
    from cdrr_pin.scenario.runner import build_trajectory
    from cdrr_pin.sweep.executor import make_executor
    from cdrr_pin.workspace.config import WorkspaceSpec, check_joint_ranges, load_workspace_spec
    from cdrr_pin.workspace.figures import plot_hand_positions, plot_slices, slice_map
    from cdrr_pin.workspace.maps import grid_shape, workspace_map

    robot, scenario = command_robot(args)
    if robot.ncables == 0:
        raise InvalidArgument(
            f"{' '.join(given_options(args))}: the arm has no cables; give --cables FILE.toml"
        )
    source = str(args.scenario) if scenario is not None else " ".join(given_options(args))
    spec = WorkspaceSpec() if scenario is None else load_workspace_spec(args.scenario, robot.nq)
    check_joint_ranges(spec, robot, source or "the paper's arm", args.grid)  # before any map
    q_ref = command_configuration(args, robot, scenario)  # where the slices hold the rest
    name = scenario.name if scenario is not None else Path(robot.source).stem
    grid = spec.grid if args.grid is None else args.grid
    shape = grid_shape(robot.nq, grid)  # refused here, before any output, if it cannot run
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create the output directory {out}: {exc}") from None
    label = f"workspace {name}"
    print(f"{label}: {robot}, {grid}^{robot.nq} = {math.prod(shape)} configurations")
    # configurations done; off a terminal (a log, CI) a line per 10 %
    bar = RunProgress(
        label, {"map": math.prod(shape)}, unit="configurations", items=None, digits=0, lines=10
    )

    def show(done: int, total: int) -> None:
        bar.update("map", done / total)

    try:
        if args.workers is None and args.scheduler is None:
            wmap = workspace_map(
                robot, grid=grid, required=spec.required, chunk=args.chunk, progress=show
            )
        else:
            with make_executor(args.workers, args.scheduler) as ex:
                print(f"{label}: chunks of {args.chunk} on {ex.describe()}")
                wmap = workspace_map(
                    robot,
                    grid=grid,
                    required=spec.required,
                    executor=ex,
                    chunk=args.chunk,
                    progress=show,
                )
    finally:
        bar.close()
    wmap.save(out / "workspace.npz")
    print(wmap.summary())
    pairs = spec.slices or tuple(itertools.pairwise(range(robot.nq)))
    slices = [(p, slice_map(robot, p, q_ref, args.slice_points, spec.required)) for p in pairs]
    title = f"{name}: {spec.required.describe()}"
    written = [
        plot_slices(robot, slices, out / "workspace_slices.png", title, q_ref),
        plot_hand_positions(robot, wmap, q_ref, out / "workspace_hand.png", title),
    ]
    if scenario is None and not args.no_path:
        print("no scenario, so no planned path: the map along the path is skipped")
    elif scenario is not None and not args.no_path:
        traj = build_trajectory(scenario, robot, dt=spec.path_step)
        along = workspace_map(robot, configurations=traj.q, required=spec.required)
        along.save(out / "workspace_path.npz")
        worst = int(np.argmin(along.capacity_margin))
        print(
            f"along the planned path ({len(along)} samples every {spec.path_step:g} s): "
            f"margin min {along.capacity_margin[worst]:.3f} N·m at t = {traj.t[worst]:.2f} s, "
            f"> 0 in {100 * along.fraction_feasible:.1f} %, "
            f"wrench-closed in {100 * np.mean(along.wrench_closed):.1f} %"
        )
    print("wrote " + ", ".join(str(p) for p in [out / "workspace.npz", *written]))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``workspace`` to the ``cdrr-pin`` parser."""
    p = sub.add_parser(
        "workspace",
        help="capacity margin, wrench closure, tension factor and conditioning over a grid",
    )
    from cdrr_pin.robot_options import add_robot_options

    # a scenario file (its [workspace] table is optional), or the options
    add_robot_options(p, configuration="where the slices hold the other joints")
    p.add_argument("--grid", type=int, default=None, help="samples per joint (default: file's)")
    p.add_argument("--out", default="workspace", help="output directory (default: workspace/)")
    p.add_argument("--slice-points", type=int, default=61, help="samples per axis of a slice")
    p.add_argument("--chunk", type=int, default=2048, help="configurations per chunk")
    p.add_argument("--workers", type=int, default=None, help="local processes for the chunks")
    p.add_argument("--scheduler", default=None, help="a Dask scheduler address for the chunks")
    p.add_argument("--no-path", action="store_true", help="skip the map along the planned path")
    p.set_defaults(handler=_cmd_workspace)
