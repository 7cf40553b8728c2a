"""Default controller parameters: the paper's gains and our choices for what it leaves out.

The paper (Sections 6.1.1 and 6.2.1) gives only K_P = K_D = diag(90, 90, 90). Everything else
below is our choice, with the reason next to it; the scenario definition repeats these values
(it is the one place a run's parameters are read from) and these constants are only the
defaults of :func:`cdrr_pin.control.make_controller` and of the constructors' documentation.

Numbers of the paper's arm used for the reasons (along the planned motion, φ1 ∈ [−10°, 19°],
φ2 ∈ [150°, 173°], φ3 ∈ [269°, 292°], sampled every 10 ms): max ‖G(q)‖ = 3.61 N·m (G(φ0) ≈
(−0.70, −3.33, −0.86) N·m), max ‖M(q)‖ = 0.18 kg·m², max ‖C(q, v)‖/‖v‖ = 0.0944 N·m·s²/rad²,
max λ(M⁻¹) = 78.4 kg⁻¹·m⁻², planned ‖q̇_d‖ ≤ 0.199 rad/s and ‖q̈_d‖ ≤ 0.079 rad/s²; the
paper's disturbance A(q)Ω with Ω = 6 cos(t/2) N on each cable during [8, 9) s reaches
‖A Ω‖ = 1.48 N·m.
"""

from __future__ import annotations

#: Proportional gain K_P (paper: diag(90, 90, 90)) [N·m/rad]; for
#: :class:`~cdrr_pin.control.ComputedTorque` the same number in acceleration units [1/s²].
KP: float = 90.0

#: Derivative gain K_D (paper: diag(90, 90, 90)) [N·m·s/rad]; for
#: :class:`~cdrr_pin.control.ComputedTorque` the same number in acceleration units [1/s].
KD: float = 90.0

#: ε of the Lyapunov controller, Eq. 29 [1/s]. Any ε > 0 makes W of Eq. 34 positive definite
#: (its Schur complement is εK_D + K_P). With the exact model the closed loop is
#: M(ë + εė) + C(ė + εe) + K_D ė + K_P e = 0 (Eq. 32): ε adds εM (≤ 0.18 N·m·s/rad, 0.2 % of
#: K_D) to the damping, so it neither moves the fast pole nor costs stability margin at
#: dt = 0.1 ms. ε = K_P/K_D = 1 s⁻¹ puts the velocity correction −εe on the same time scale as
#: the PD's slow pole.
EPSILON: float = 1.0

#: δ = (δ1, δ2, δ3) of the bound δᵀθ ≥ ‖M q̈_d + C q̇_d + G‖ (Eq. 45), with θ = (1, ‖q̇‖, ‖q̈_d‖)
#: (see :class:`~cdrr_pin.control.IndependentJointCompensation`). With ‖G‖ ≤ σ2, ‖C(q, v)‖ ≤
#: σ3‖v‖, ‖q̇_d‖ ≤ α2, ‖M‖ ≤ σ1: δ1 = σ2, δ2 = σ3 α2, δ3 = σ1. Values: δ1 = 6.0 N·m ≥ 1.1 ×
#: 3.61 (the 1.1× mass uncertainty) + 1.48 (the disturbance, which the compensator must also
#: cover) = 5.45; δ2 = 0.021 N·m·s/rad ≥ 1.1 × 0.0944 × 0.199 = 0.0207; δ3 = 0.2 kg·m² ≥
#: 1.1 × 0.18. Units [N·m, N·m·s/rad, N·m·s²/rad].
DELTA: tuple[float, float, float] = (6.0, 0.021, 0.2)

#: φ_i of τ_i = e_i + φ_i ė_i (Eq. 57) [s]. The Lyapunov matrix P of Eq. 53 is positive
#: definite iff φ² K_P > M, i.e. φ > √(0.18/90) ≈ 0.045 s (0.047 s with 1.1× masses): φ = 0.08 s
#: keeps a margin of 2.9 on φ². A larger φ raises the compensator's derivative gain
#: φ(δᵀθ)²/β (see BETA_MIN), which the 0.1 ms loop must absorb.
PHI: float = 0.08

#: ψ_i of the boundary layer β̇_i = −β_i/ψ_i (Eq. 52) [s]. β falls from BETA0 to BETA_MIN in
#: ψ ln(BETA0/BETA_MIN) = 1.26 s: the layer is at its final width before the paper's mass
#: uncertainty (2 s) and the tracking metric window (3 s) start.
PSI: float = 0.5

#: β_i(0) of Eq. 52 [N·m·rad] (β has the units of (δᵀθ)² τ/Δμ). A wide initial layer, |τ_i| ≤
#: β0/δ1 = 0.17 rad, so the compensator starts as a gentle linear term of gain δ1²/β0 =
#: 36 N·m/rad (0.4 K_P) rather than a sign function.
BETA0: float = 1.0

#: Floor β_min of the boundary layer [N·m·rad] (not in the paper, where β → 0 turns Eq. 56 into
#: a sign function that chatters at the loop rate). Inside the layer Δμ = −(δᵀθ)²/β (e + φė),
#: a PD term of gain (δᵀθ)²/β_min = 6²/0.08 = 450 N·m/rad = 5 K_P and φ × 450 = 36 N·m·s/rad at
#: rest. The total damping K_D + 36 = 126 N·m·s/rad gives dt·λ_max(M⁻¹ K_D,eff) =
#: 1e-4 × 78.4 × 126 = 0.99 at dt = 0.1 ms (a sampled damper is stable below 2 and does not
#: alternate in sign below 1). The gravity error of CTL, −G/K_P (37 mrad on joint 2), falls to
#: −G/(K_P + 450) (6.2 mrad).
BETA_MIN: float = 0.08
