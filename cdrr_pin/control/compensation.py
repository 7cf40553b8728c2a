"""`IndependentJointCompensation`: the robust term Δμ of Eqs. 52, 56 and 57."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.control import defaults
from cdrr_pin.control._kernels import compensated_feedback as _compensated_feedback
from cdrr_pin.control._params import (
    FrozenArrays,
    check_joint_count,
    common_size,
    positive_array,
    to_json,
)
from cdrr_pin.errors import ControlError

#: The bound's regressor θ, as recorded in :meth:`IndependentJointCompensation.params`.
THETA = "(1, |v|, |a_d|)"


class IndependentJointCompensation(FrozenArrays):
    """Independent-joint compensation with a decaying boundary layer (Eqs. 52, 56, 57).

    Per joint i, with τ_i = e_i + φ_i ė_i (Eq. 57) and the bound ρ = δᵀθ (Eq. 45):

    .. math::
        \\Delta\\mu_i = \\begin{cases}
            -\\rho^2 \\tau_i / \\beta_i & |\\tau_i| \\le \\beta_i / \\rho \\\\
            -\\rho\\, \\operatorname{sign}(\\tau_i) & |\\tau_i| > \\beta_i / \\rho
        \\end{cases}
        \\quad = -\\rho\\, \\operatorname{clip}(\\rho \\tau_i / \\beta_i, -1, 1)

    (Eq. 56): continuous at the switch |τ_i| = β_i/ρ, where both branches equal −ρ sign(τ_i),
    and always opposing τ_i. The boundary layer follows β̇_i = −β_i/ψ_i (Eq. 52), integrated
    exactly, β_i(t) = max(β0_i exp(−(t − t₀)/ψ_i), β_min,i), where t₀ is the time of the first
    call after construction or :meth:`reset`. β therefore depends only on the times passed in,
    not on how often the compensation is called.

    **Choice of θ.** The paper writes θ = [1 φ φ̇]ᵀ under Eq. 45, which does not match the bound
    it states, ‖u‖ ≤ δ1 + δ2‖φ̇‖ + δ3‖φ̈‖ (φ itself does not enter: G is bounded for revolute
    joints, and a vector φ in a scalar product with δ ∈ R³ has no meaning). We use

        θ = (1, ‖q̇‖, ‖q̈_d‖),

    Eq. 45's bound with the *desired* acceleration in place of φ̈: the measured acceleration is
    not available to a sampled controller, and it is q̈_d that enters u = M q̈_d + C q̇_d + G.
    With ‖M‖ ≤ σ1, ‖G‖ ≤ σ2, ‖C(q, q̇)‖ ≤ σ3‖q̇‖ and ‖q̇_d‖ ≤ α2 (the paper's assumptions),
    ‖u‖ ≤ σ2 + σ3 α2 ‖q̇‖ + σ1 ‖q̈_d‖, so δ = (σ2, σ3 α2, σ1) makes δᵀθ a true bound.

    **Floor β_min.** As β → 0 the smooth branch's gain ρ²/β grows without bound and Eq. 56 turns
    into a sign function that chatters at the loop rate. Inside the layer Δμ is a PD term,
    −(ρ²/β)(e + φ ė); the floor bounds its gains at ρ²/β_min [N·m/rad] and φ ρ²/β_min
    [N·m·s/rad]. The defaults (:mod:`cdrr_pin.control.defaults`) give 450 N·m/rad and
    36 N·m·s/rad at rest, which keeps the 0.1 ms sample-and-hold loop well damped.

    Args:
        delta: δ = (δ1, δ2, δ3) [N·m, N·m·s/rad, N·m·s²/rad]; δ1 > 0, δ2, δ3 ≥ 0.
        phi: φ_i of Eq. 57, a scalar or one value per joint [s].
        psi: ψ_i of Eq. 52, a scalar or one value per joint [s].
        beta0: β_i(0) of Eq. 52, a scalar or one value per joint [N·m·rad].
        beta_min: Floor of β_i, ≤ beta0, a scalar or one value per joint [N·m·rad]; default
            :data:`~cdrr_pin.control.defaults.BETA_MIN` = 0.08 (bounds the layer's gain).
            Use a tiny value (e.g. 1e-12) to approximate the paper's unclamped layer.

    Raises:
        ControlError: A parameter is not finite and positive, has the wrong shape, the
            per-joint arrays differ in length, or ``beta_min`` exceeds ``beta0``.
    """

    def __init__(
        self,
        delta: ArrayLike,
        phi: ArrayLike,
        psi: ArrayLike,
        beta0: ArrayLike,
        beta_min: ArrayLike = defaults.BETA_MIN,
    ) -> None:
        d = positive_array("delta", delta, 3, units="N·m, N·m·s/rad, N·m·s²/rad", allow_zero=True)
        if d[0] <= 0.0:
            raise ControlError(
                f"delta[0] (δ1, the constant part of the bound δᵀθ) must be > 0 [N·m], got "
                f"{delta!r}"
            )
        self.delta = d
        self.phi = positive_array("phi", phi, None, units="s")
        self.psi = positive_array("psi", psi, None, units="s")
        self.beta0 = positive_array("beta0", beta0, None, units="N·m·rad")
        self.beta_min = positive_array("beta_min", beta_min, None, units="N·m·rad")
        #: Number of joints if any per-joint parameter is an array, else None (scalars).
        self.size = common_size(
            phi=self.phi, psi=self.psi, beta0=self.beta0, beta_min=self.beta_min
        )
        if (self.beta_min > self.beta0).any():
            raise ControlError(
                f"beta_min ({to_json(self.beta_min)}) must not exceed beta0 "
                f"({to_json(self.beta0)}) [N·m·rad]: lower beta_min or raise beta0"
            )
        self._d1, self._d2, self._d3 = (float(x) for x in d)
        self._phi1 = np.atleast_1d(self.phi)  # for the compiled control law
        self._n = -1  # the number of joints the sizes were checked for
        self._neg_inv_psi = -1.0 / self.psi
        # After this elapsed time every β_i sits on its floor: skip the exponential.
        self._t_floor = float(np.max(self.psi * np.log(self.beta0 / self.beta_min)))
        self._t_start: float | None = None
        self._beta: FloatArray = self.beta0

    @property
    def beta(self) -> FloatArray:
        """Boundary layer β at the last call (β(0) after construction or reset) [N·m·rad]."""
        return np.array(self._beta)

    @property
    def t_start(self) -> float | None:
        """Time t₀ of the first call since construction or reset (None before it) [s]."""
        return self._t_start

    def reset(self) -> None:
        """Restore β = β(0) and forget t₀ (the next call starts the layer's decay again)."""
        self._t_start = None
        self._beta = self.beta0

    def bound(self, v: FloatArray, a_d: FloatArray) -> float:
        """ρ = δᵀθ with θ = (1, ‖q̇‖, ‖q̈_d‖), Eq. 45 [N·m].

        Args:
            v: Measured joint rates [rad/s].
            a_d: Desired joint accelerations [rad/s²].
        """
        return self._d1 + self._d2 * math.sqrt(v.dot(v)) + self._d3 * math.sqrt(a_d.dot(a_d))

    def _advance(self, t: float) -> FloatArray:
        """β(t) from the exact solution of Eq. 52, clamped at β_min; stores it."""
        if self._t_start is None:
            self._t_start = t
        elapsed = t - self._t_start
        if elapsed >= self._t_floor:
            beta = self.beta_min
        elif elapsed >= 0.0:
            beta = np.maximum(self.beta0 * np.exp(elapsed * self._neg_inv_psi), self.beta_min)
            beta.setflags(write=False)  # as β0 and β_min: one array type for the compiled law
        else:
            raise ControlError(
                f"time went backwards: t = {t} s is before the boundary layer's start "
                f"t0 = {self._t_start} s; call reset() before starting a new run"
            )
        self._beta = beta
        return beta

    def delta_mu(
        self, t: float, e: FloatArray, e_dot: FloatArray, v: FloatArray, a_d: FloatArray
    ) -> FloatArray:
        """Δμ of Eq. 56 at time t, advancing the boundary layer to t [N·m].

        Hot path: inputs are not validated.

        Args:
            t: Time [s], not earlier than the first call's time t₀ since the last reset
                (β is a function of t − t₀ only, so calls may repeat or revisit times).
            e: Position error q − q_d (n,) [rad].
            e_dot: Velocity error q̇ − q̇_d (n,) [rad/s].
            v: Measured joint rates (n,) [rad/s] (for θ).
            a_d: Desired joint accelerations (n,) [rad/s²] (for θ).

        Raises:
            ControlError: ``t`` is earlier than the first call's time since the last reset.
        """
        beta = self._advance(t)
        rho = self.bound(v, a_d)
        # −ρ clip(ρ τ/β, −1, 1) = clip(−ρ² τ/β, −ρ, ρ): one array operation fewer
        x = self.phi * e_dot
        x += e
        x *= -rho * rho
        x /= beta
        out: FloatArray = np.minimum(np.maximum(x, -rho), rho)
        return out

    def with_pd(
        self,
        t: float,
        kp: FloatArray,
        kd: FloatArray,
        q: FloatArray,
        q_d: FloatArray,
        v: FloatArray,
        v_d: FloatArray,
        a_d: FloatArray,
    ) -> FloatArray:
        """−K_P e − K_D ė + Δμ(t), Eq. 42 with Eq. 56, in one compiled call [N·m].

        The same as ``-kp * e - kd * e_dot + delta_mu(t, e, e_dot, v, a_d)`` (to rounding),
        advancing the boundary layer likewise. ``kp``, ``kd``: 1-D arrays, length 1 or n.

        Raises:
            ControlError: A per-joint parameter has neither one entry nor n (checked when n
                changes), or ``t`` is before the layer's start.
        """
        if q.size != self._n:
            check_joint_count(
                q.size,
                type(self).__name__,
                kp=kp,
                kd=kd,
                phi=self.phi,
                psi=self.psi,
                beta0=self.beta0,
                beta_min=self.beta_min,
            )
            self._n = q.size
        return _compensated_feedback(
            kp,
            kd,
            q,
            q_d,
            v,
            v_d,
            a_d,
            self._phi1,
            np.atleast_1d(self._advance(t)),
            self._d1,
            self._d2,
            self._d3,
        )

    def params(self) -> dict[str, object]:
        """δ, φ, ψ, β0, β_min and θ's definition (JSON-serialisable)."""
        return {
            "delta": to_json(self.delta),
            "theta": THETA,
            "phi": to_json(self.phi),
            "psi": to_json(self.psi),
            "beta0": to_json(self.beta0),
            "beta_min": to_json(self.beta_min),
        }

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={v!r}" for k, v in self.params().items() if k != "theta")
        return f"{type(self).__name__}({inner})"
