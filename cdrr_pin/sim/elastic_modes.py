"""The elastic plant's own modes: a plant step must resolve them, a tension loop be stable.

The elastic plant (:mod:`cdrr_pin.sim.elastic`) adds modes of its own to the arm's: the arm on
its stretchy cables and, with driven winches, each winch on its cable. A fixed plant step
resolves a mode when the mode's period spans :data:`STEPS_PER_PERIOD` steps
(:func:`elastic_modes`, linearised about rest); a winch's tension loop, sampled every period T,
must be stable on its own (:func:`tension_loop_radius`). :func:`check_elastic` refuses or warns
about a step or period that fails either. The closed loop's own time-step check is
:mod:`cdrr_pin.sim.stability`.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.linalg import expm

from cdrr_pin._types import FloatArray
from cdrr_pin.errors import UnresolvedMode

if TYPE_CHECKING:
    from cdrr_pin.model.robot import CableRobot

STEPS_PER_PERIOD = 10
"""A plant step resolves a mode of the plant when the mode's period spans at least this many
steps (|λ| dt ≤ 2π / 10: RK4's amplitude error is then below 1e-3 per step)."""


@dataclass(frozen=True)
class PlantModes:
    """The elastic plant linearised about rest at q0, tensions small (the cables' stiffness
    A K Aᵀ, not the tensions' geometric term, which is F/l against EA/l here).

    Attributes:
        eigenvalues: Of the first-order system ż = [[0, I], [−𝓜⁻¹𝓚, −𝓜⁻¹𝓒]] z, z = (δx, δẋ),
            x = (q, θ) (θ only with driven winches), 𝓜 = diag(M(q0), J) [1/s].
        fastest: Index of the largest |λ|.
        name: The fastest mode in words (which cable's winch, or the arm on which joint).
    """

    eigenvalues: FloatArray
    fastest: int
    name: str

    @property
    def frequency(self) -> float:
        """|λ| / 2π of the fastest mode [Hz]."""
        return float(abs(self.eigenvalues[self.fastest])) / (2.0 * math.pi)

    def largest_step(self) -> float:
        """The longest plant step that resolves every mode [s]."""
        return 2.0 * math.pi / STEPS_PER_PERIOD / float(abs(self.eigenvalues[self.fastest]))


def elastic_modes(
    robot: CableRobot, params: FloatArray, driven: bool, q0: FloatArray
) -> PlantModes:
    """The linearised modes of an elastic plant at rest at q0 (see :class:`PlantModes`).

    With s_i = l_i(q) − l₀,i + r_i θ_i the stretch, ∂s/∂q = −a_iᵀ and ∂s/∂θ_i = r_i, so the
    stiffness of Σ ½ k_i s_i² is 𝓚 = Gᵀ K_c G with G = [−Aᵀ, R] (R = diag r; G = −Aᵀ when the
    winches are locked), and the damping 𝓒 = Gᵀ C_c G + diag(0, b + K_D).
    """
    from cdrr_pin.sim import _kernels as kern

    n, m = robot.nv, robot.ncables
    a = robot.structure_matrix(q0)
    lengths = robot.cable_lengths(q0)
    k_c = params[kern.P_EA] / lengths
    c_c = params[kern.P_DAMPING]
    g = -a.T
    mass = robot.mass_matrix(q0)
    names = list(robot.joint_names)
    damping_extra = np.zeros(n)
    if driven:
        g = np.hstack([g, np.diag(params[kern.P_RADIUS])])
        mass = np.block(
            [[mass, np.zeros((n, m))], [np.zeros((m, n)), np.diag(params[kern.P_INERTIA])]]
        )
        damping_extra = np.concatenate([damping_extra, params[kern.P_VISCOUS] + params[kern.P_KD]])
        names += [f"the winch of cable {c!r}" for c in robot.cables.names]  # type: ignore[union-attr]
    size = g.shape[1]
    stiff = g.T @ (k_c[:, None] * g)
    damp = g.T @ (c_c[:, None] * g) + np.diag(damping_extra)
    m_inv = np.linalg.inv(mass)
    system = np.zeros((2 * size, 2 * size))
    system[:size, size:] = np.eye(size)
    system[size:, :size] = -m_inv @ stiff
    system[size:, size:] = -m_inv @ damp
    values, vectors = np.linalg.eig(system)
    fastest = int(np.argmax(np.abs(values)))
    shape = np.abs(vectors[:size, fastest]) ** 2 * np.diag(mass)  # kinetic-energy weights
    where = int(np.argmax(shape))
    name = (
        f"the mode of {names[where]} on its cable"
        if where >= n
        else f"the arm's mode on its elastic cables (mostly joint {names[where]!r})"
    )
    return PlantModes(values, fastest, f"{name}, {abs(values[fastest]) / (2 * math.pi):.4g} Hz")


def tension_loop_radius(params: FloatArray, lengths: FloatArray, c: int, period: float) -> float:
    """Spectral radius of cable c's sampled tension loop, the arm held still.

    The winch on its cable, x = (δθ, δθ̇): J δθ̈ = τ_m − r δF − b δθ̇ with δF = k r δθ + c r δθ̇,
    discretised exactly with τ_m held over the period T (zero-order hold); the loop
    τ_m = −(K_P + K_I T) δF + K_I I − K_D δθ̇, I⁺ = I − T δF, I the integral of the error
    (:func:`~cdrr_pin.sim._kernels.tension_loop`).
    """
    from cdrr_pin.sim import _kernels as kern

    p = params[:, c]
    r, inertia = p[kern.P_RADIUS], p[kern.P_INERTIA]
    k = p[kern.P_EA] / lengths[c]
    h = np.array([k * r, p[kern.P_DAMPING] * r])  # δF = h · x
    a = np.array([[0.0, 1.0], [-r * h[0] / inertia, -(r * h[1] + p[kern.P_VISCOUS]) / inertia]])
    aug = np.zeros((3, 3))
    aug[:2, :2] = a * period
    aug[1, 2] = period / inertia
    e = expm(aug)
    phi, gamma = e[:2, :2], e[:2, 2]
    kp, ki, kd = p[kern.P_KP], p[kern.P_KI], p[kern.P_KD]
    gain = -(kp + ki * period) * h - np.array([0.0, kd])  # τ_m = gain · x + K_I I
    closed = np.zeros((3, 3))
    closed[:2, :2] = phi + np.outer(gamma, gain)
    closed[:2, 2] = gamma * ki
    closed[2, :2] = -period * h
    closed[2, 2] = 1.0
    return float(np.abs(np.linalg.eigvals(closed)).max())


def check_elastic(
    robot: CableRobot,
    params: FloatArray,
    dt: float,
    q0: FloatArray,
    mode: str,
    loop_period: float | None = None,
) -> None:
    """Refuse (``mode="raise"``) or warn about (``"warn"``) a plant step dt [s] that cannot
    resolve the elastic plant's fastest mode (:func:`elastic_modes`), and a tension-loop period
    that makes a winch's sampled loop unstable (:func:`tension_loop_radius`).

    Args:
        robot: The plant's robot (its first, when the plant has a schedule of them).
        params: The cables' parameters, one column per cable
            (:func:`~cdrr_pin.sim.elastic.elastic_parameters`).
        dt: The plant step [s].
        q0: The configuration the modes are linearised about [rad].
        mode: ``"raise"`` or ``"warn"``.
        loop_period: The tension loop's period [s] with driven winches; None: winches locked.

    Raises:
        UnresolvedMode: Names the mode or the cable, and a step or period that works.
    """
    problems: list[UnresolvedMode] = []
    modes = elastic_modes(robot, params, loop_period is not None, q0)
    if dt > modes.largest_step():
        problems.append(
            UnresolvedMode(
                "plant step dt", dt, modes.name, modes.largest_step(),
                f"{STEPS_PER_PERIOD} steps per period; or soften EA / raise the winch inertia",
            )
        )  # fmt: skip
    if loop_period is not None:
        period = loop_period
        lengths = robot.cable_lengths(q0)
        for c, cable in enumerate(robot.cables.names):  # type: ignore[union-attr]
            if tension_loop_radius(params, lengths, c, period) < 1.0:
                continue
            lo, hi = 0.0, period
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                lo, hi = (
                    (mid, hi) if tension_loop_radius(params, lengths, c, mid) < 1 else (lo, mid)
                )
            change = (
                "a multiple of dt"
                if lo > 1e-3 * period
                else "unstable at every period: raise tension_loop.kd or the cable damping, "
                "or lower ki"
            )
            problems.append(
                UnresolvedMode(
                    "tension loop period", period,
                    f"the tension loop of cable {cable!r} (its sampled PI on winch and cable "
                    "is unstable)", lo, change,
                )
            )  # fmt: skip
            break
    for problem in problems:
        if mode == "raise":
            raise problem
        warnings.warn(f"{problem} (check_dt='warn')", RuntimeWarning, stacklevel=3)
