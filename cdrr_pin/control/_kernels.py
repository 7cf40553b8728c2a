"""Compiled arithmetic of the controllers' laws (the Pinocchio calls stay in the controllers).

Per-joint parameters are 1-D arrays of length 1 (one value for every joint) or n. Each kernel
is the numpy expression in the docstring of the law it serves; the tests compare them.
"""

from __future__ import annotations

import math

import numpy as np

from cdrr_pin._jit import kernel


@kernel
def _at(p: np.ndarray, i: int) -> float:
    return p[0] if p.size == 1 else p[i]


@kernel
def shifted_acceleration(
    a_d: np.ndarray, v: np.ndarray, v_d: np.ndarray, eps: float, out: np.ndarray
) -> np.ndarray:
    """q̈_s = q̈_d − ε ė into ``out`` (Eq. 29 differentiated) [rad/s²]."""
    for i in range(out.size):
        out[i] = a_d[i] - eps * (v[i] - v_d[i])
    return out


@kernel
def lyapunov_feedback(
    tau: np.ndarray,
    coriolis: np.ndarray,
    kd: np.ndarray,
    kp_shifted: np.ndarray,
    eps: float,
    q: np.ndarray,
    q_d: np.ndarray,
    v: np.ndarray,
    v_d: np.ndarray,
) -> np.ndarray:
    """τ −= (C + K_D) z + (K_P − ε K_D) e with z = ė + ε e, in place (Eq. 27) [N·m]."""
    n = tau.size
    z = np.empty(n)
    for i in range(n):
        z[i] = (v[i] - v_d[i]) + eps * (q[i] - q_d[i])
    for i in range(n):
        s = kd[i] * z[i]
        for j in range(n):
            s += coriolis[i, j] * z[j]
        tau[i] -= s + kp_shifted[i] * (q[i] - q_d[i])
    return tau


@kernel
def pd_feedback(
    tau: np.ndarray,
    kp: np.ndarray,
    kd: np.ndarray,
    q: np.ndarray,
    q_d: np.ndarray,
    v: np.ndarray,
    v_d: np.ndarray,
) -> np.ndarray:
    """τ −= K_P e + K_D ė, in place [N·m] (PD + gravity; CTL from τ = 0, Eq. 42; computed
    torque's outer loop from τ = q̈_d)."""
    for i in range(tau.size):
        tau[i] -= _at(kp, i) * (q[i] - q_d[i]) + _at(kd, i) * (v[i] - v_d[i])
    return tau


@kernel
def compensated_feedback(
    kp: np.ndarray,
    kd: np.ndarray,
    q: np.ndarray,
    q_d: np.ndarray,
    v: np.ndarray,
    v_d: np.ndarray,
    a_d: np.ndarray,
    phi: np.ndarray,
    beta: np.ndarray,
    d1: float,
    d2: float,
    d3: float,
) -> np.ndarray:
    """u = −K_P e − K_D ė + Δμ (Eqs. 42, 56), a new array [N·m].

    Δμ_i = clip(−ρ² (e_i + φ_i ė_i)/β_i, −ρ, ρ) = −ρ sat(ρ τ_i/β_i) with
    ρ = δ1 + δ2 ‖q̇‖ + δ3 ‖q̈_d‖ (``IndependentJointCompensation.delta_mu``).
    """
    n = q.size
    vv = 0.0
    aa = 0.0
    for i in range(n):
        vv += v[i] * v[i]
        aa += a_d[i] * a_d[i]
    rho = d1 + d2 * math.sqrt(vv) + d3 * math.sqrt(aa)
    gain = -rho * rho
    out = np.empty(n)
    for i in range(n):
        e = q[i] - q_d[i]
        ed = v[i] - v_d[i]
        x = (_at(phi, i) * ed + e) * gain / _at(beta, i)
        mu = min(max(x, -rho), rho)
        out[i] = -_at(kp, i) * e - _at(kd, i) * ed + mu
    return out
