"""`optimise`: optimal therapy motions, the cable tensions as bounded controls (CasADi + IPOPT).

The problem and its transcription are in :mod:`~cdrr_pin.planning.optimise_problem`, the
symbolic arm in :mod:`~cdrr_pin.planning.optimise_model`, the evidence in
:mod:`~cdrr_pin.planning.optimise_result`. This module checks the request, builds the initial
guess (cold: the arm held still at q0; warm: any :class:`JointTrajectory`, e.g. the JLA plan,
with minimum-norm tensions along it), solves, and checks the answer with Pinocchio.
"""

from __future__ import annotations

import contextlib
import math
import signal
import threading
import time
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cdrr_pin._checks import as_vector
from cdrr_pin._types import FloatArray
from cdrr_pin.errors import OptimisationError
from cdrr_pin.model.robot import CableRobot
from cdrr_pin.planning.joint_trajectory import JointTrajectory
from cdrr_pin.planning.optimise_model import SymbolicArm, symbolic_arm
from cdrr_pin.planning.optimise_problem import (
    HandWaypoint,
    OcpSpec,
    OcpWeights,
    Transcription,
    build_problem,
)
from cdrr_pin.planning.optimise_result import OptimalMotion, check_motion, finite_or_nan
from cdrr_pin.planning.paths import HandPath

WARM_OPTIONS: dict[str, Any] = {"mu_init": 1e-3}
"""IPOPT options of a warm start (the caller's options override them): a guess near the optimum
needs no large barrier at first (IPOPT's default mu_init is 0.1). Measured on the paper's arm
(2 s, 30 intervals, Eq. 37 as the reference): 16 iterations cold, 9 warm with the default, 8
with this one."""

MAX_INTERVALS = 2000
"""Most knot intervals accepted (the program grows as N (n + m) variables)."""


def _positive(name: str, value: Any) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise OptimisationError(f"{name} must be a number, got {value!r}") from None
    if not (math.isfinite(out) and out > 0.0):
        raise OptimisationError(f"{name} must be finite and > 0, got {value!r}")
    return out


def _weights(weights: OcpWeights | None) -> OcpWeights:
    w = OcpWeights() if weights is None else weights
    for name in ("tension", "rate", "path"):
        val = getattr(w, name)
        if not (isinstance(val, int | float) and math.isfinite(val) and val >= 0.0):
            raise OptimisationError(f"weight {name!r} must be finite and >= 0, got {val!r}")
    if w.tension == 0.0 and w.rate == 0.0 and w.path == 0.0:
        raise OptimisationError("every cost weight is 0: give tension, rate or path a weight > 0")
    return w


REQUEST_DEFAULTS: dict[str, Any] = {
    "intervals": 50,
    "v0": None,
    "waypoints": (),
    "lower": None,
    "upper": None,
    "weights": None,
    "reference": None,
    "end_at_rest": True,
    "min_margin": None,
}
"""The optional arguments of a request (those of :func:`optimise`) and their defaults."""


def make_spec(robot: CableRobot, request: Mapping[str, Any]) -> OcpSpec:
    """Check a request and return its :class:`OcpSpec`.

    Args:
        robot: The arm.
        request: ``duration``, ``hand_end``, ``q0`` and any of :data:`REQUEST_DEFAULTS`, as the
            arguments of :func:`optimise`.

    Raises:
        OptimisationError: A missing or unknown key, or a value out of range (the message
            names the argument and the value).
        InvalidArgument, ShapeError, NonFiniteError: A vector of the wrong size or not finite.
    """
    required = ("duration", "hand_end", "q0")
    unknown = set(request) - set(required) - set(REQUEST_DEFAULTS)
    missing = [k for k in required if k not in request]
    if unknown or missing:
        raise OptimisationError(
            f"request: unknown {sorted(unknown)}, missing {missing}; the arguments are "
            f"{[*required, *REQUEST_DEFAULTS]}"
        )
    r = {**REQUEST_DEFAULTS, **request}
    duration, hand_end, q0, intervals = r["duration"], r["hand_end"], r["q0"], r["intervals"]
    v0, waypoints, lower, upper = r["v0"], r["waypoints"], r["lower"], r["upper"]
    weights, reference, min_margin = r["weights"], r["reference"], r["min_margin"]
    n = robot.nq
    if robot.ncables == 0:
        raise OptimisationError(f"{robot.source} has no cables: the optimiser needs a cable set")
    dur = _positive("duration [s]", duration)
    if isinstance(intervals, bool) or not isinstance(intervals, int | np.integer):
        raise OptimisationError(f"intervals must be an integer, got {intervals!r}")
    if not 2 <= int(intervals) <= MAX_INTERVALS:
        raise OptimisationError(f"intervals must be within [2, {MAX_INTERVALS}], got {intervals}")
    lo = as_vector("lower", robot.lower_limits if lower is None else lower, n)
    up = as_vector("upper", robot.upper_limits if upper is None else upper, n)
    if not (np.isfinite(lo).all() and np.isfinite(up).all()):
        raise OptimisationError("joint limits must be finite [rad] (the URDF's or a patient's)")
    if (lo >= up).any():
        i = int(np.argmax(lo >= up))
        raise OptimisationError(
            f"joint {robot.joint_names[i]!r}: lower limit {math.degrees(lo[i]):.4g}° is not "
            f"below the upper {math.degrees(up[i]):.4g}°"
        )
    q_init = as_vector("q0", q0, n)
    if ((q_init < lo) | (q_init > up)).any():
        i = int(np.argmax((q_init < lo) | (q_init > up)))
        raise OptimisationError(
            f"q0 of joint {robot.joint_names[i]!r} = {math.degrees(q_init[i]):.4g}° is outside "
            f"its range [{math.degrees(lo[i]):.4g}°, {math.degrees(up[i]):.4g}°]"
        )
    v_init = np.zeros(n) if v0 is None else as_vector("v0", v0, n)
    end = None if hand_end is None else as_vector("hand_end", hand_end, 3)
    wps = []
    for item in waypoints:
        try:
            t_raw, pos = item
        except (TypeError, ValueError):
            raise OptimisationError(
                f"a waypoint must be (t [s], (x, y, z) [m]), got {item!r}"
            ) from None
        t = _positive("waypoint time [s]", t_raw)
        if not t < dur:
            raise OptimisationError(f"waypoint time {t:g} s is not inside (0, {dur:g}) s")
        p = as_vector("waypoint position", pos, 3)
        wps.append(HandWaypoint(t, (float(p[0]), float(p[1]), float(p[2]))))
    wps.sort(key=lambda w: w.t)
    s_min = None
    if min_margin is not None:
        s_min = float(min_margin)
        if not math.isfinite(s_min):
            raise OptimisationError(f"min_margin must be finite [N·m], got {min_margin!r}")
    f_min, f_max = robot.tension_bounds
    if reference is not None and not isinstance(reference, HandPath):
        raise OptimisationError(f"reference must be a HandPath, got {type(reference).__name__}")
    return OcpSpec(
        duration=dur,
        intervals=int(intervals),
        q0=q_init,
        v0=v_init,
        hand_end=end,
        waypoints=tuple(wps),
        lower=lo,
        upper=up,
        f_min=np.asarray(f_min, dtype=np.float64),
        f_max=np.asarray(f_max, dtype=np.float64),
        weights=_weights(weights),
        reference=reference,
        end_at_rest=bool(r["end_at_rest"]),
        min_margin=s_min,
    )


def _min_norm(robot: CableRobot, spec: OcpSpec, q: FloatArray, tau: FloatArray) -> FloatArray:
    """Minimum-norm tensions for τ at each configuration, clipped to the bounds (k, m) [N]."""
    from cdrr_pin.allocation import solve_batch

    a_stack = np.array([robot.structure_matrix(row) for row in q])
    rec = solve_batch(a_stack, tau, spec.f_min, spec.f_max)
    return np.clip(np.nan_to_num(rec.tensions, nan=0.0), spec.f_min, spec.f_max)


def initial_guess(
    robot: CableRobot, spec: OcpSpec, initial: JointTrajectory | None
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """(Q, V, M, F) at the knots: the arm held still at q0 (cold), or ``initial`` (warm).

    The tensions are the minimum-norm ones for the guess's inverse dynamics, clipped to the
    bounds (where the bounds cannot give that torque).
    """
    knots = spec.knots
    if initial is None:
        q = np.tile(spec.q0, (knots.size, 1))
        v = np.zeros_like(q)
        v[0] = spec.v0
        acc = np.zeros_like(q)
        tau = np.tile(robot.gravity(spec.q0), (knots.size, 1))
    else:
        if initial.q.shape[1] != robot.nq:
            raise OptimisationError(
                f"the initial trajectory has {initial.q.shape[1]} joints, the robot {robot.nq}"
            )
        if initial.duration < spec.duration - 1e-9:
            raise OptimisationError(
                f"the initial trajectory lasts {initial.duration:g} s, less than the "
                f"{spec.duration:g} s to optimise"
            )
        q, v, acc = initial.at(knots)
        q = np.clip(q, spec.lower, spec.upper)
        q[0], v[0] = spec.q0, spec.v0
        if spec.end_at_rest:
            v[-1] = acc[-1] = 0.0
        tau = np.array([robot.inverse_dynamics(*row) for row in zip(q, v, acc)])
    return q, v, acc, _min_norm(robot, spec, q, tau)


@contextlib.contextmanager
def _interrupts_kept() -> Iterator[None]:
    """Ctrl-C (or SIGTERM) during IPOPT ends the block with KeyboardInterrupt.

    CasADi runs Python's signal handlers between iterations, turns the KeyboardInterrupt they
    raise into IPOPT's ``NonIpopt_Exception_Thrown`` and returns as if the request had failed,
    with a warning: the interrupt is lost. The handlers are wrapped to note the signal (and
    still run, so that IPOPT stops), and a noted signal is raised once IPOPT has returned.
    """
    noted: list[int] = []
    wrapped: dict[int, Any] = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous = signal.getsignal(sig)
            if callable(previous):  # not SIG_IGN / SIG_DFL: ignored stays ignored

                def note(signum: int, frame: Any, previous: Any = previous) -> None:
                    noted.append(signum)
                    previous(signum, frame)

                wrapped[sig] = previous
                signal.signal(sig, note)
    try:
        yield
    finally:
        for restored, handler in wrapped.items():
            signal.signal(restored, handler)
    if noted:
        raise KeyboardInterrupt


def solve(
    robot: CableRobot,
    problem: Transcription,
    guess: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    warm: bool = False,
) -> OptimalMotion:
    """Solve a built program from ``guess`` and check the answer (module docstring)."""
    start = time.perf_counter()
    x0 = problem.pack(*guess)
    with _interrupts_kept():
        out = problem.solver(
            x0=x0, lbx=problem.lbx, ubx=problem.ubx, lbg=problem.lbg, ubg=problem.ubg
        )
    solve_time = time.perf_counter() - start
    stats = problem.solver.stats()
    x = np.asarray(out["x"], dtype=np.float64).ravel()
    if not np.isfinite(x).all():
        raise OptimisationError(
            f"IPOPT returned a non-finite point ({stats.get('return_status')}); the request "
            "is badly scaled or singular"
        )
    q, v, _, f = problem.unpack(x)
    spec = problem.spec
    v_end = v[-1].copy()
    arrays, violations = check_motion(robot, spec, q, v[0], v_end, f)
    from cdrr_pin.workspace.capacity import capacity_margin

    hold = capacity_margin(
        robot.structure_matrix(spec.q0), spec.f_min, spec.f_max, robot.gravity(spec.q0)
    )
    return OptimalMotion(
        spec=spec,
        status=str(stats.get("return_status", "unknown")),
        iterations=int(stats.get("iter_count", -1)),
        build_time=problem.build_time,
        solve_time=solve_time,
        knots=spec.knots,
        q=q,
        v=arrays["v"],
        a=arrays["a"],
        tensions=f,
        hand=arrays["hand"],
        v_end=v_end,
        objective=finite_or_nan(out["f"]),
        costs=arrays["costs"],
        margins=arrays["margins"],
        violations=violations,
        between_knots=float(arrays["between"]),
        hold_margin=float(hold),
        warm=warm,
        _robot=robot,
    )


def optimise(
    robot: CableRobot,
    duration: float,
    hand_end: ArrayLike | None,
    q0: ArrayLike,
    *,
    intervals: int = 50,
    v0: ArrayLike | None = None,
    waypoints: Sequence[tuple[float, ArrayLike]] = (),
    lower: ArrayLike | None = None,
    upper: ArrayLike | None = None,
    weights: OcpWeights | None = None,
    reference: HandPath | None = None,
    end_at_rest: bool = True,
    min_margin: float | None = None,
    initial: JointTrajectory | None = None,
    options: dict[str, Any] | None = None,
    arm: SymbolicArm | None = None,
) -> OptimalMotion:
    """An optimal motion from q0 to a hand position, the tensions as bounded controls.

    Minimises w_F ∫ΣF² dt + w_Ḟ ∫‖Ḟ‖² dt + w_X ∫‖X − X_ref‖² dt subject to the arm's dynamics
    M q̈ + C q̇ + G = A(q) F at every knot, f_min ≤ F ≤ f_max, the joint limits, the start state,
    the end hand position and the waypoints, and optionally a capacity margin
    (:mod:`~cdrr_pin.planning.optimise_problem`).

    Args:
        robot: The arm with its cables, loaded from a URDF (its gravity vector is used).
        duration: T [s].
        hand_end: End hand position X(q(T)) in the world frame (3,) [m], or None.
        q0: Start configuration [rad] (inside the limits).
        intervals: N knot intervals (N + 1 knots, step T / N).
        v0: Start joint rates [rad/s] (default 0).
        waypoints: (t [s], (x, y, z) [m]) hand positions to pass through, 0 < t < T.
        lower, upper: Joint limits [rad] (default the URDF's; a patient's range).
        weights: Cost weights (default :class:`OcpWeights`).
        reference: Reference hand path X_ref(t) for the path term (e.g. Eq. 37), or None.
        end_at_rest: Require q̇(T) = 0 and q̈(T) = 0 (default).
        min_margin: Smallest capacity margin of τ = A F allowed at the knots [N·m], or None.
        initial: Warm start from this trajectory (e.g. the JLA plan); None: the arm held
            still at q0 with minimum-norm tensions.
        options: IPOPT options (e.g. ``{"max_iter": 1000}``).
        arm: A prebuilt :func:`~cdrr_pin.planning.optimise_model.symbolic_arm` of ``robot``.

    Returns:
        An :class:`~cdrr_pin.planning.optimise_result.OptimalMotion`: check ``ok`` (or call
        ``raise_for_status()``); ``trajectory(dt)`` gives the JointTrajectory and raises
        :class:`~cdrr_pin.errors.OptimisationFailed` when the request failed.

    Raises:
        MissingExtra: casadi or adam-robotics is missing (``pip install 'cdrr-pin[ocp]'``).
        OptimisationError: A bad request (the message names the argument and the value).
    """
    request = {
        "duration": duration,
        "hand_end": hand_end,
        "q0": q0,
        "intervals": intervals,
        "v0": v0,
        "waypoints": waypoints,
        "lower": lower,
        "upper": upper,
        "weights": weights,
        "reference": reference,
        "end_at_rest": end_at_rest,
        "min_margin": min_margin,
    }
    spec = make_spec(robot, request)
    arm = symbolic_arm(robot) if arm is None else arm
    if initial is not None:
        options = {**WARM_OPTIONS, **(options or {})}
    problem = build_problem(arm, spec, options)
    return solve(robot, problem, initial_guess(robot, spec, initial), warm=initial is not None)
