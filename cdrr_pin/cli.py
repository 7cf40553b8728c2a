"""Command-line interface: ``cdrr-pin <command>``.

Degrees appear only here and in scenario files, where people type numbers; the library works in
radians.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

import numpy as np

from cdrr_pin.errors import CdrrError

Handler = Callable[[argparse.Namespace], int]


def _fmt(a: np.ndarray, digits: int = 4) -> str:
    return np.array2string(
        np.asarray(a), precision=digits, suppress_small=True, floatmode="fixed", max_line_width=100
    )


def _cmd_demo(args: argparse.Namespace) -> int:
    from cdrr_pin import load_robot, paper

    robot = load_robot(args.urdf, args.cables_file)
    q = paper.PHI0 if args.q is None else np.deg2rad(np.array(args.q, dtype=float))
    print(f"robot: {robot}")
    print(f"q = {_fmt(np.rad2deg(q), 2)} deg")
    print(f"M(q) [kg m^2] =\n{_fmt(robot.mass_matrix(q), 5)}")
    print(f"G(q) [N m] = {_fmt(robot.gravity(q))}")
    print(f"hand(q) [m] = {_fmt(robot.hand_position(q))}")
    return 0


def _cmd_cables(args: argparse.Namespace) -> int:
    from cdrr_pin import load_robot, paper
    from cdrr_pin.cables import wrench_closure

    robot = load_robot(args.urdf, args.cables_file)
    if robot.cables is None:
        print("this robot has no cables: give --cables FILE.toml", file=sys.stderr)
        return 2
    q = paper.PHI0 if args.q is None else np.deg2rad(np.array(args.q, dtype=float))
    lengths, _, a = robot.cable_kinematics(q)
    report = wrench_closure(a)
    f_min, f_max = robot.tension_bounds
    print(f"cable set: {robot.cables.source}")
    print(f"q = {_fmt(np.rad2deg(q), 2)} deg")
    print(
        f"{'cable':<10} {'anchor [m]':<28} {'frame':<12} {'length [m]':>10} "
        f"{'f_min [N]':>9} {'f_max [N]':>9}"
    )
    for c, length, lo, hi in zip(robot.cables, lengths, f_min, f_max):
        anchor = "(" + ", ".join(f"{x:+.3f}" for x in c.anchor) + ")"
        print(f"{c.name:<10} {anchor:<28} {c.frame:<12} {length:>10.4f} {lo:>9.1f} {hi:>9.1f}")
    print(f"A(q) = J_c^T [N m / N] (tau = A F):\n{_fmt(a)}")
    if report.null_space.shape[1] == 1:
        print(f"null-space vector xi = {_fmt(report.null_space[:, 0])}")
    else:
        print(f"null space: {report.null_space.shape[1]} dimensions")
    print(report.summary())
    return 0


def _build_parser() -> argparse.ArgumentParser:
    from cdrr_pin import __version__

    parser = argparse.ArgumentParser(
        prog="cdrr-pin",
        description="Cable-driven rehabilitation robots on Pinocchio: dynamics, cables, tension "
        "allocation, joint-limit-avoidance planning and robust control.",
    )
    parser.add_argument("--version", action="version", version=f"cdrr-pin {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    def robot_args(p: argparse.ArgumentParser) -> None:
        p.add_argument("--urdf", default=None, help="URDF file (default: the paper's arm)")
        p.add_argument(
            "--cables",
            dest="cables_file",
            default=None,
            help="cable set TOML (default: the paper's 4 cables)",
        )
        p.add_argument(
            "--q",
            nargs="+",
            type=float,
            default=None,
            metavar="DEG",
            help="configuration in degrees (default: the paper's phi0)",
        )

    p = sub.add_parser("demo", help="print M, G and the hand position at phi0")
    robot_args(p)
    p.set_defaults(handler=_cmd_demo)
    p = sub.add_parser("cables", help="cable lengths, A(q), null space and closure margin")
    robot_args(p)
    p.set_defaults(handler=_cmd_cables)
    _register_later_commands(sub)
    return parser


def _register_later_commands(sub: argparse._SubParsersAction) -> None:
    """Commands whose modules sit on top of the simulation (imported lazily)."""
    try:
        from cdrr_pin.scenario.cli import register
    except ImportError:
        return
    register(sub)
    # workspace analysis and cable-layout design (issue 13)
    from cdrr_pin.design.cli import register as register_design
    from cdrr_pin.workspace.cli import register as register_workspace

    register_workspace(sub)
    register_design(sub)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``cdrr-pin`` console script."""
    parser = _build_parser()
    args = parser.parse_args(argv)
    handler: Handler | None = getattr(args, "handler", None)
    if handler is None:
        parser.print_help()
        return 0
    try:
        return handler(args)
    except CdrrError as exc:
        print(f"cdrr-pin {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"cdrr-pin {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
