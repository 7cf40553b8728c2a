"""The longer messages of :mod:`cdrr_pin.errors`, one function per exception that needs one.

Each returns the text its exception carries (what was wrong, with the values, and what to
change); the exception classes keep their data and call these. Nothing here imports the tree.
"""

from __future__ import annotations

from collections.abc import Sequence


def cable_set_where(source: str, cable: str | None, field: str | None, key: str | None) -> str:
    """Where a :class:`~cdrr_pin.errors.CableSetError` is: the file, then the dotted key (and
    the cable) or, without a key, the cable and its field."""
    where = source
    if key is not None:
        return where + f": key {key!r}" + (f" (cable {cable!r})" if cable is not None else "")
    if cable is not None:
        where += f": cable {cable!r}"
    if field is not None:
        where += f", field {field!r}"
    return where


def infeasible_torque(tau: Sequence[float], tensions: Sequence[float], residual: float) -> str:
    """:class:`~cdrr_pin.errors.InfeasibleTorque`: the torque [N·m], the closest bounded
    tensions [N] and their residual [N·m]."""
    return (
        f"no tensions within the bounds give tau={tau} N·m; the closest "
        f"bounded tensions {tensions} N miss it by {residual:.3g} N·m. "
        "Widen the bounds or change the command."
    )


def unstable_time_step(
    dt: float,
    dt_max: float,
    spectral_radius: float,
    controller: str,
    joint_torques: str = "",
    continuous_abscissa: float | None = None,
) -> str:
    """:class:`~cdrr_pin.errors.UnstableTimeStep`: the step dt [s], the largest stable one
    dt_max [s] (0: none), the spectral radius ρ at dt, and what to change: the joint torques'
    parameters (a patient's) when they are given (the controller alone is stable at dt), else
    the controller's gains; "every step" only when the continuous-time loop's abscissa [1/s]
    is >= 0 (or unknown)."""
    rho, abscissa = spectral_radius, continuous_abscissa
    shown = f"{rho:.4f}" if abs(rho - 1.0) > 5e-5 else f"{rho:.8f}"
    loop = controller + (f" and the joint torques {joint_torques}" if joint_torques else "")
    who = (
        "lower the joint torques' stiffness or damping (the controller alone is stable at this "
        "step): the patient's passive stiffness or damping, spasticity gain or voluntary "
        "bandwidth"
        if joint_torques
        else ""
    )
    head = (
        f"time step dt = {dt:g} s with {loop}: the sampled closed loop (plant "
        f"and controller, linearised) has spectral radius {shown}"
    )
    if dt_max > 0.0:
        limit = f"{dt_max:.3g} s"
        return (
            head
            + f" (largest stable step {limit}): unstable, use dt < {limit}, or "
            + (
                who
                or "lower the controller's gains (the fastest pole of M^-1 K_D sets the limit: a "
                "smaller K_D, K_P, or a boundary layer's phi rho^2 / beta_min, raises it)"
            )
        )
    if abscissa is not None and abscissa < 0.0:
        return head + (
            ": unstable at every step longer than 1e-9 s (the continuous-time loop is stable, "
            "but its fastest mode is too fast to sample); "
            + (who or "lower the controller's gains")
        )
    return head + (
        ": unstable at every time step (the continuous-time closed loop has a pole "
        "with a real part >= 0); " + (who or "change the controller's gains, not the step")
    )


def unsupported_joint(source: str, joint: str, kind: str, nq: int, nv: int) -> str:
    """:class:`~cdrr_pin.errors.UnsupportedJoint`: the joint, its kind and sizes, the fix."""
    return (
        f"{source}: joint {joint!r} ({kind}) has {nq} configuration and {nv} velocity "
        "variables; cdrr-pin plans and integrates joint angles as plain vectors, so every "
        "joint must have nq = nv (revolute or prismatic with limits): make it a revolute "
        "joint with <limit lower=... upper=...>, or lock it (load_robot(..., joints=[...]) "
        "keeps only the joints you name)"
    )


def too_few_cables(n: int, m: int) -> str:
    """:class:`~cdrr_pin.errors.TooFewCables`: n joints, m < n cables."""
    return (
        f"A has {n} rows (joints) and {m} columns (cables): cables only pull, so at least "
        f"{n + 1} cables are needed for {n} joints and the capacity margin needs m >= n; "
        "add cables or remove joints"
    )


def missing_extra(module: str, extra: str, purpose: str) -> str:
    """:class:`~cdrr_pin.errors.MissingExtra`: what needs which module, and the pip line."""
    return (
        f"{purpose} needs the optional package {module!r}, which is not installed: "
        f"pip install 'cdrr-pin[{extra}]'"
    )


def worker_died(pid: int, returncode: int | None, task: str) -> str:
    """:class:`~cdrr_pin.errors.WorkerDied`: the process, its exit code and its task."""
    return (
        f"worker process {pid} ended (exit code {returncode}) while running {task}; "
        "was it killed, or out of memory?"
    )
