"""`CableRobot`: one Pinocchio model and data, its frames, and its cables.

Dynamics follow Eq. 5 of the paper, ``M(q) q̈ + C(q, q̇) q̇ + G(q) = τ``, computed by Pinocchio
(CRBA for M, the Coriolis matrix algorithm for C, RNEA for G and inverse dynamics, ABA for
forward dynamics). Angles [rad], lengths [m], torques [N·m], SI units throughout.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from cdrr_pin._checks import as_vector
from cdrr_pin._io import file_sha256
from cdrr_pin._moved import moved_method
from cdrr_pin._types import FloatArray
from cdrr_pin.errors import (
    FrameNotFound,
    InvalidArgument,
    MalformedUrdf,
    UnsupportedJoint,
    UrdfNotFound,
)
from cdrr_pin.model import resources
from cdrr_pin.model.world import World, place_in_world

if TYPE_CHECKING:
    from cdrr_pin.cables.cable_set import CableSet
    from cdrr_pin.cables.geometry import CableGeometry


HAND_FRAME = "hand"

#: Largest magnitudes a model may hold (beyond them it is not a human-scale arm, and squares
#: of lengths, masses times lengths squared, start to lose every digit or overflow).
MAX_LENGTH = 1e3  # [m] any joint or frame placement, any centre of mass
MAX_MASS = 1e4  # [kg] any link
MAX_INERTIA = 1e4  # [kg m^2] any entry of a link's rotational inertia


def check_model(model: pin.Model, source: str) -> None:
    """Refuse joints the pipeline cannot handle and non-physical magnitudes, naming them.

    Every joint must have as many configuration as velocity variables (nq = nv): the planner,
    the controllers and the integrators treat q as a plain vector (q + dt v), which is wrong
    on the manifold of a continuous (cos, sin), spherical or free-flyer joint. Placements,
    masses and inertias must be finite and within :data:`MAX_LENGTH`, :data:`MAX_MASS`,
    :data:`MAX_INERTIA`.

    Raises:
        UnsupportedJoint: A joint with nq ≠ nv (the message names it and what to change).
        MalformedUrdf: No moving joint, or a non-finite or non-physical magnitude (the
            message names the joint, the value and the limit).
    """
    if model.nq == 0:
        raise MalformedUrdf(
            source,
            "has no moving joint (every joint is fixed): a cable robot needs at least one "
            "revolute or prismatic joint with <limit lower=... upper=...>",
        )
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        name = str(model.names[jid])
        if joint.nq != joint.nv:
            raise UnsupportedJoint(source, name, joint.shortname(), joint.nq, joint.nv)
        placement = model.jointPlacements[jid].translation
        inertia = model.inertias[jid]
        checks = (
            ("placement (origin xyz)", np.abs(placement).max(), MAX_LENGTH, "m"),
            ("mass", abs(inertia.mass), MAX_MASS, "kg"),
            ("centre of mass", np.abs(inertia.lever).max(), MAX_LENGTH, "m"),
            ("rotational inertia", np.abs(inertia.inertia).max(), MAX_INERTIA, "kg m^2"),
        )
        for what, value, limit, unit in checks:
            if not (np.isfinite(value) and value <= limit):
                raise MalformedUrdf(
                    source,
                    f"joint {name!r}: its link's {what} reaches {value:g} {unit}, beyond the "
                    f"limit of {limit:g} {unit} for a physical arm; check the URDF's units",
                )
    for frame in model.frames:
        value = float(np.abs(frame.placement.translation).max())
        if not (np.isfinite(value) and value <= MAX_LENGTH):
            raise MalformedUrdf(
                source,
                f"frame {frame.name!r}: its placement reaches {value:g} m, beyond the limit of "
                f"{MAX_LENGTH:g} m for a physical arm; check the URDF's units",
            )


def load_pinocchio_model(urdf: str | os.PathLike[str]) -> pin.Model:
    """Parse a URDF into a Pinocchio model, with errors that name the file.

    Raises:
        UrdfNotFound: The path does not exist or is not a readable file.
        MalformedUrdf: The file exists but is not a URDF Pinocchio can read.
    """
    path = Path(urdf)
    if not path.is_file():
        raise UrdfNotFound(path, "URDF file not found (check the path)")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise UrdfNotFound(path, f"URDF file cannot be read ({exc})") from None
    if "<robot" not in text:
        raise MalformedUrdf(path, "not a URDF: no <robot> element found")
    try:
        return pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise MalformedUrdf(
            path, f"malformed URDF, Pinocchio could not parse it: {first}"
        ) from None


class CableRobot:
    """A serial arm (Pinocchio model) driven by cables.

    Args:
        model: The Pinocchio model (not copied: pass a copy if you keep using it).
        cables: The cable set attached to the model's frames, or None for a robot without cables.
        hand_frame: Name of the frame whose position is the task ("end effector").
        source: Where the model came from, for messages.

    Raises:
        FrameNotFound: ``hand_frame`` is not a frame of the model (the message lists the frames).
    """

    def __init__(
        self,
        model: pin.Model,
        cables: CableSet | None = None,
        hand_frame: str = HAND_FRAME,
        source: str = "the model",
    ) -> None:
        if not isinstance(hand_frame, str):
            raise InvalidArgument(f"hand_frame must be a frame name (str), got {hand_frame!r}")
        check_model(model, source)
        self.model = model
        self.data = model.createData()
        self.source = source
        frame_names = [f.name for f in model.frames]
        if not model.existFrame(hand_frame):
            raise FrameNotFound(hand_frame, frame_names, where=source)
        self.hand_frame = hand_frame
        self._hand_id = model.getFrameId(hand_frame)
        self.cables = cables
        self._geometry: CableGeometry | None = None
        if cables is not None:  # deferred: the kernels' module loads numba
            from cdrr_pin.cables.geometry import CableGeometry

            self._geometry = CableGeometry(cables, model)
        #: Pose of the model's root frame in the world, as :func:`load_robot` placed it
        #: (position [m], roll-pitch-yaw [rad]); the kinematics already include it.
        self.base_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self.base_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
        #: SHA-256 of the URDF the model was read from, as :func:`load_robot` read it (None: a
        #: model built in code or changed after loading, which no file describes).
        self.source_sha256: str | None = None

    def recorded_files(self) -> dict[str, str | None]:
        """What a run records to find this robot's files again: the URDF and the cable file,
        as absolute paths when they were read from files, with their SHA-256 (``robot``,
        ``robot_sha256``, ``cables``, ``cables_sha256``; a hash is None when no file holds
        the model or the cables)."""
        cables = self.cables
        cables_hash = None if cables is None else cables.sha256
        return {
            "robot": os.path.abspath(self.source) if self.source_sha256 else self.source,
            "robot_sha256": self.source_sha256,
            "cables": None
            if cables is None
            else (os.path.abspath(cables.source) if cables_hash else cables.source),
            "cables_sha256": cables_hash,
        }

    @property
    def world(self) -> World:
        """Where the model stands: its gravity (the Pinocchio model's) and its base pose."""
        g = self.model.gravity.linear
        return World((float(g[0]), float(g[1]), float(g[2])), self.base_xyz, self.base_rpy)

    # --- sizes and limits ------------------------------------------------------------------
    @property
    def nq(self) -> int:
        """Number of configuration variables (= nv for the revolute arms used here)."""
        return int(self.model.nq)

    @property
    def nv(self) -> int:
        """Number of velocity variables."""
        return int(self.model.nv)

    @property
    def joint_names(self) -> list[str]:
        """Names of the actuated joints, in configuration order."""
        return [str(n) for n in list(self.model.names)[1:]]

    @property
    def lower_limits(self) -> FloatArray:
        """Lower joint limits [rad]: the URDF's, or the patient's range of motion the robot was
        narrowed to (:func:`~cdrr_pin.model.joint_range.restrict_joint_range`)."""
        return np.array(self.model.lowerPositionLimit, dtype=np.float64)

    @property
    def upper_limits(self) -> FloatArray:
        """Upper joint limits [rad]: the URDF's, or the patient's range of motion."""
        return np.array(self.model.upperPositionLimit, dtype=np.float64)

    # --- input checking --------------------------------------------------------------------
    def _q(self, q: ArrayLike) -> FloatArray:
        return as_vector("q", q, self.nq)

    def _v(self, v: ArrayLike, name: str = "v") -> FloatArray:
        return as_vector(name, v, self.nv)

    # --- dynamics (Eq. 5) --------------------------------------------------------------------
    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """Joint-space inertia matrix M(q) (CRBA, symmetrised) [kg·m²]."""
        m = pin.crba(self.model, self.data, self._q(q))
        return np.triu(m) + np.triu(m, 1).T

    def coriolis_matrix(self, q: ArrayLike, v: ArrayLike) -> FloatArray:
        """Coriolis matrix C(q, v) [N·m·s]: C v is the Coriolis/centrifugal torque, Ṁ − 2C skew."""
        return np.array(pin.computeCoriolisMatrix(self.model, self.data, self._q(q), self._v(v)))

    def gravity(self, q: ArrayLike) -> FloatArray:
        """Gravity torque G(q) (gravity −9.81 m/s² along the base z axis) [N·m]."""
        return np.array(pin.computeGeneralizedGravity(self.model, self.data, self._q(q)))

    def inverse_dynamics(self, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> FloatArray:
        """τ = M(q) a + C(q, v) v + G(q) by RNEA [N·m]."""
        return np.array(pin.rnea(self.model, self.data, self._q(q), self._v(v), self._v(a, "a")))

    def forward_dynamics(self, q: ArrayLike, v: ArrayLike, tau: ArrayLike) -> FloatArray:
        """q̈ = M(q)⁻¹ (τ − C(q, v) v − G(q)) by ABA [rad/s²]."""
        return np.array(pin.aba(self.model, self.data, self._q(q), self._v(v), self._v(tau, "tau")))

    # --- task kinematics ---------------------------------------------------------------------
    def hand_position(self, q: ArrayLike) -> FloatArray:
        """Position of the hand frame in the world (base) frame [m]."""
        pin.forwardKinematics(self.model, self.data, self._q(q))
        return np.array(pin.updateFramePlacement(self.model, self.data, self._hand_id).translation)

    def hand_jacobian(self, q: ArrayLike) -> FloatArray:
        """Translational Jacobian of the hand frame, world-aligned axes (3×nv) [m/rad]."""
        j = pin.computeFrameJacobian(
            self.model, self.data, self._q(q), self._hand_id, pin.LOCAL_WORLD_ALIGNED
        )
        return np.array(j[:3, :])

    # --- cables (Eqs. 1-9) ------------------------------------------------------------------
    def _require_cables(self) -> CableGeometry:
        if self._geometry is None:
            raise InvalidArgument(
                f"{self.source} has no cables: load it with load_robot(urdf, cables=FILE.toml)"
            )
        return self._geometry

    @property
    def cable_geometry(self) -> CableGeometry:
        """The precomputed cable kinematics (unchecked fast path for the simulation loop)."""
        return self._require_cables()

    @property
    def ncables(self) -> int:
        """Number of cables m (0 without a cable set)."""
        return 0 if self.cables is None else len(self.cables)

    @property
    def tension_bounds(self) -> tuple[FloatArray, FloatArray]:
        """(f_min, f_max) per cable [N]."""
        cables = self._require_cables().cables
        return cables.f_min, cables.f_max

    def cable_lengths(self, q: ArrayLike) -> FloatArray:
        """Cable lengths L_i(q) = ‖E_i − P_i(q)‖, Eq. 1 (m,) [m]."""
        geo = self._require_cables()
        return geo.kinematics(self.model, self.data, self._q(q))[0]

    def cable_directions(self, q: ArrayLike) -> FloatArray:
        """Unit vectors t_i from the attachment point to the anchor (m×3), Eq. 1."""
        geo = self._require_cables()
        return geo.kinematics(self.model, self.data, self._q(q))[1]

    def structure_matrix(self, q: ArrayLike) -> FloatArray:
        """Structure matrix A(q) = J_cᵀ (nv×m), Eqs. 6-9: joint torque τ = A(q) F [N·m/N]."""
        geo = self._require_cables()
        return geo.structure_matrix(self.model, self.data, self._q(q))

    def structure_derivative(self, q: ArrayLike) -> FloatArray:
        """∂A/∂q (nv, nv, m) with ``dA[l] = ∂A/∂q_l`` [N·m/(N·rad)], analytic (straight and
        routed cables; :meth:`CableGeometry.structure_derivative`)."""
        geo = self._require_cables()
        return geo.structure_derivative(self.model, self.data, self._q(q))

    def cable_kinematics(self, q: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Lengths (m,) [m], directions (m×3) and A(q) (nv×m) from one kinematics pass."""
        geo = self._require_cables()
        return geo.kinematics(self.model, self.data, self._q(q))

    def cable_length_rates(self, q: ArrayLike, v: ArrayLike) -> FloatArray:
        """L̇ = (∂L/∂q) q̇ = −A(q)ᵀ q̇, Eq. 4 (m,) [m/s]."""
        a = self.structure_matrix(q)
        return np.asarray(-(a.T @ self._v(v)))

    # --- copies --------------------------------------------------------------------------------
    def with_mass_scale(self, scale: float) -> CableRobot:
        """An independent copy with link masses and rotational inertias multiplied by ``scale``.

        The centres of mass stay in place, so M(q) and G(q) scale by exactly ``scale`` (the
        paper's 1.1× mass uncertainty). The original robot is left untouched.

        Raises:
            InvalidArgument: ``scale`` is not a finite positive number.
        """
        try:
            s = float(scale)
        except (TypeError, ValueError):
            raise InvalidArgument(
                f"mass scale must be a finite number > 0, got {scale!r}"
            ) from None
        if not np.isfinite(s) or s <= 0.0:
            raise InvalidArgument(f"mass scale must be a finite number > 0, got {scale!r}")
        heaviest = max(float(self.model.inertias[i].mass) for i in range(len(self.model.inertias)))
        if s * heaviest > MAX_MASS:
            raise InvalidArgument(
                f"mass scale {s:g} makes the heaviest link {s * heaviest:g} kg, beyond the "
                f"limit of {MAX_MASS:g} kg for a physical arm"
            )
        model = self.model.copy()
        for i in range(len(model.inertias)):
            old = model.inertias[i]
            model.inertias[i] = pin.Inertia(s * old.mass, old.lever.copy(), s * old.inertia)
        twin = copy.copy(self)
        twin.model = model
        twin.data = model.createData()
        twin.source = f"{self.source} (masses x{s:g})"
        twin.source_sha256 = None  # no file describes the scaled model
        return twin

    to_mjcf = moved_method("cdrr_pin.model.robot.CableRobot.to_mjcf")

    def __repr__(self) -> str:
        nc = 0 if self.cables is None else len(self.cables)
        return f"CableRobot({self.source!r}, nq={self.nq}, cables={nc}, hand={self.hand_frame!r})"


def reduce_model(
    model: pin.Model,
    joints: Sequence[str],
    source: str = "the model",
    reference: ArrayLike | None = None,
) -> pin.Model:
    """Keep only ``joints`` of ``model``; lock every other joint at ``reference`` (default neutral).

    ``joints`` must be listed in the model's own order (the URDF's kinematic tree, depth first):
    that is the order of ``q``, and so of every per-joint number given with it (``q0_deg``, the
    controllers' per-joint gains, the joint limits) and of every record. Pinocchio orders the
    kept joints by the tree whatever the list says, so a list in another order would silently
    apply those numbers to the wrong joints; it is refused, with the order to write.

    Raises:
        InvalidArgument: No joint given, a joint name is not in the model (the message lists
            the joints), is listed twice, or the list is not in the model's order (the message
            gives it).
    """
    names = list(model.names)
    if not joints:
        raise InvalidArgument(
            f"joints is empty: a robot needs at least one joint of {source}; list the joints to "
            f"keep (of {names[1:]}), or leave joints out to keep them all"
        )
    missing = [j for j in joints if j not in names]
    if missing:
        raise InvalidArgument(
            f"joint(s) {missing} not found in {source}; joints that exist: {names[1:]}"
        )
    twice = sorted({j for j in joints if list(joints).count(j) > 1})
    if twice:
        raise InvalidArgument(f"joint(s) {twice} listed more than once in joints for {source}")
    ordered = [n for n in names[1:] if n in set(joints)]
    if list(joints) != ordered:
        raise InvalidArgument(
            f"joints {list(joints)} are not listed in the order of {source}'s kinematic tree, "
            f"which is the order of q (and of q0_deg, per-joint gains, limits and records): "
            f"list them as {ordered}"
        )
    keep = set(joints)
    lock = [model.getJointId(n) for n in names[1:] if n not in keep]
    q_ref = pin.neutral(model) if reference is None else as_vector("reference", reference, model.nq)
    return pin.buildReducedModel(model, lock, q_ref)


def load_robot(
    urdf: str | os.PathLike[str] | None = None,
    cables: str | os.PathLike[str] | CableSet | None = None,
    hand_frame: str = HAND_FRAME,
    joints: Sequence[str] | None = None,
    gravity: ArrayLike | None = None,
    base_xyz: ArrayLike | None = None,
    base_rpy: ArrayLike | None = None,
    world: World | None = None,
) -> CableRobot:
    """Load a cable-driven arm.

    Args:
        urdf: Path of a URDF; None loads the paper's 3-DOF arm (``urdf/upper_limb_3dof.urdf``).
        cables: Path of a cable set TOML file, or a :class:`CableSet`. None: with the paper's
            URDF, the paper's 4 cables; with another URDF, no cables.
        hand_frame: Frame used as the hand (task point).
        joints: Keep only these joints (the others are locked at the neutral configuration
            with ``pinocchio.buildReducedModel``), e.g. one arm of a humanoid.
        gravity: Gravity in the world frame [m/s²] (default ``(0, 0, -9.81)``: right for a
            z-up model only; example-robot-data's ``human.urdf`` is y-up and needs
            ``(0, -9.81, 0)``). See :mod:`cdrr_pin.model.world`.
        base_xyz: Position of the URDF's root frame in the world [m] (default the origin).
        base_rpy: Its roll, pitch, yaw in the world [rad] (default none): the kinematics,
            the cable anchors and the hand are then in the world frame.
        world: All three at once (a :class:`~cdrr_pin.model.world.World`); not with them.

    Raises:
        UrdfNotFound, MalformedUrdf: The URDF cannot be read or parsed (the message names it).
        FrameNotFound: ``hand_frame`` or a cable's frame is not in the URDF.
        CableSetError: The cable file is invalid (the message names the cable and field).
    """
    from cdrr_pin.cables.cable_set import CableSet, load_cable_set

    if urdf is not None and not isinstance(urdf, str | os.PathLike):
        raise InvalidArgument(
            f"urdf must be a path (str or os.PathLike) or None for the paper's arm, got {urdf!r}"
        )
    if cables is not None and not isinstance(cables, str | os.PathLike | CableSet):
        raise InvalidArgument(
            f"cables must be a path of a cable set TOML, a CableSet or None, got {cables!r}"
        )
    if not isinstance(hand_frame, str):
        raise InvalidArgument(f"hand_frame must be a frame name (str), got {hand_frame!r}")
    if joints is not None and (
        isinstance(joints, str) or not all(isinstance(j, str) for j in joints)
    ):
        raise InvalidArgument(f"joints must be a list of joint names, got {joints!r}")
    if world is None:
        world = World.of(gravity, base_xyz, base_rpy)
    elif not isinstance(world, World) or any(x is not None for x in (gravity, base_xyz, base_rpy)):
        raise InvalidArgument(
            "give world= (a cdrr_pin.model.world.World) or gravity=, base_xyz=, base_rpy=, "
            f"not both; got world={world!r}"
        )
    paper = urdf is None
    path = resources.paper_urdf() if paper else resources.model_path(urdf)  # type: ignore[arg-type]
    model = load_pinocchio_model(path)
    if joints is not None:
        model = reduce_model(model, joints, source=str(path))
    place_in_world(model, world)
    cable_set: CableSet | None
    if cables is None:
        cable_set = load_cable_set(resources.paper_cables()) if paper else None
    elif isinstance(cables, CableSet):
        cable_set = cables
    else:
        cable_set = load_cable_set(cables)
    robot = CableRobot(model, cable_set, hand_frame=hand_frame, source=str(path))
    robot.base_xyz, robot.base_rpy = world.base_xyz, world.base_rpy
    robot.source_sha256 = file_sha256(path)
    return robot
