r"""Cable geometry on a Pinocchio model: polylines, lengths, A(q) and its derivative ∂A/∂q.

A cable is a polyline p_0 → p_1 → … → p_n: its anchor p_0, fixed in the world, then its via
points in order (each fixed to a frame of the arm, or to the base: ``frame = "world"``), then
its end p_n on a frame of the arm. A straight cable has no via point (n = 1). Its length is the
sum of the segment lengths,

.. math:: L_i(q) = \sum_{s=0}^{n-1} \|p_{s+1}(q) - p_s(q)\| ,

and the structure matrix is its exact derivative, A(q) = −(∂L/∂q)ᵀ (Eqs. 4, 9): with the unit
vector u_s = (p_s − p_{s+1}) / ‖p_s − p_{s+1}‖ of segment s, seen from its far point,

.. math:: A_{:,i} = \sum_s (J_{p_{s+1}} - J_{p_s})^T u_s ,

J_p the translational Jacobian of point p (3×nv; zero for points fixed in the world). Each via
point therefore takes the pull of both its segments (u toward the previous point, −u of the next
segment toward the next point), and the resultant acts on its frame. The tension is the same
along the whole cable: the via points are frictionless eyelets of zero radius, fixed to their
frame (a fixed pulley on the base is a via point on ``"world"``). Wrapping over a drum or a
limb's surface, pulley radii, friction at the eyelets and a cable's mass are not modelled.

Computation (one Pinocchio call for every cable): ``computeJointJacobians`` gives the joint
placements H_j and the joint motion subspaces J (6×nv, world frame, linear part at the world
origin). The force of segment s (points a on the arm, b) on a has the line wrench
w̃_s = [b − a; a × b] / L_s about the world origin, the same from either point, so the segment's
torque is Jᵀ w̃_s masked by S_a − S_b, S_p the support of the joint carrying p (the joints that
move it): joints that move both points cancel. For a segment whose b is fixed, w̃_s is affine in
H_j, so the wrenches of all such segments are one product Q h with Q precomputed here; for a
segment between two moving points Q h gives both points and the kernel forms w̃_s. A compiled
kernel (:mod:`cdrr_pin.cables._kernels`) does all of this for straight and routed cables alike.

The derivative (:meth:`CableGeometry.structure_derivative`) is worked out by hand from the
expression above (see ``docs/cables.md``): with D_s = J_a − J_b, u_s = (b − a)/L_s and
P_s = I − u_s u_sᵀ,

.. math:: \frac{\partial A_{k,i}}{\partial q_l} = \sum_s u_s \cdot
          \left(\frac{\partial^2 a}{\partial q_k \partial q_l}
                - \frac{\partial^2 b}{\partial q_k \partial q_l}\right)
          - \frac{(D_s^T P_s D_s)_{kl}}{L_s},
          \qquad \frac{\partial^2 p}{\partial q_k \partial q_l} = \omega_{\min(k,l)} \times
          J_{p,\max(k,l)} ,

the second-order kinematics of a point on a serial chain (ω_k the world-frame axis of joint k
scaled as in J, both k and l moving p; zero otherwise). ∂A_{k,i}/∂q_l = −∂²L_i/∂q_k∂q_l is
symmetric in (k, l). A second compiled kernel evaluates it from the same Pinocchio call.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from operator import itemgetter
from typing import Any

import numpy as np
import pinocchio as pin

from cdrr_pin._jit import compiled_for
from cdrr_pin._types import FloatArray
from cdrr_pin.cables._kernels import cables_into as _cables_into
from cdrr_pin.cables._kernels import derivative_into as _derivative_into
from cdrr_pin.cables.cable_set import CableSet
from cdrr_pin.errors import CableSetError, FrameNotFound, NonFiniteError
from cdrr_pin.schema.cables import WORLD

#: The frame name of a via point fixed to the base (world) frame: its offset is in the world.
WORLD_FRAME = WORLD
MIN_LENGTH = 1e-9  # [m] below this a cable segment has no direction
FIXED = -1  # PathPoint.joint of a point fixed in the world
_HOMOGENEOUS = pin.SE3.homogeneous.fget  # SE3 -> its 4×4 matrix, as a plain function


@dataclass(frozen=True)
class PathPoint:
    """One point of a cable's polyline, resolved on a model.

    Attributes:
        joint: Index of the Pinocchio joint that carries the point, or ``FIXED`` (−1) for a
            point fixed in the world (the anchor, a via point on ``"world"``).
        local: Its coordinates in that joint's frame (the world frame when fixed) [m].
        label: What it is, for messages: ``anchor``, ``via[0] 'cuff'``, ``end 'hand'``.
    """

    joint: int
    local: tuple[float, float, float]
    label: str

    @property
    def fixed(self) -> bool:
        """The point does not move with the arm."""
        return self.joint == FIXED


def _resolve(
    model: pin.Model,
    cables: CableSet,
    cable: str,
    field: str,
    frame: str,
    offset: Sequence[float],
    label: str,
    via: bool,
) -> PathPoint:
    """A path point from a frame name and an offset in that frame [m]."""
    if via and frame == WORLD_FRAME:
        if model.existFrame(WORLD_FRAME):
            moving = model.frames[model.getFrameId(WORLD_FRAME)].parentJoint
            if moving != 0:  # a link that moves is called "world": which one is meant?
                raise CableSetError(
                    cables.source,
                    f"the model has a moving link named {WORLD_FRAME!r} (on joint "
                    f"{model.names[moving]!r}), so a via point on frame {WORLD_FRAME!r} is "
                    f"ambiguous ({WORLD_FRAME!r} means the fixed base here); rename the link",
                    cable,
                    field,
                )
        return PathPoint(FIXED, (float(offset[0]), float(offset[1]), float(offset[2])), label)
    if not model.existFrame(frame):
        hint = f" (or {WORLD_FRAME!r} for a via point fixed to the base)" if via else ""
        raise FrameNotFound(
            frame,
            [f.name for f in model.frames],
            where=f"the model for {cables.source} (cable {cable!r}, field {field!r}){hint}",
        )
    f = model.frames[model.getFrameId(frame)]
    p = np.asarray(f.placement.act(np.asarray(offset, dtype=np.float64)))
    return PathPoint(int(f.parentJoint), (float(p[0]), float(p[1]), float(p[2])), label)


def cable_paths(cables: CableSet, model: pin.Model) -> tuple[tuple[PathPoint, ...], ...]:
    """Every cable's polyline anchor → via points → end, resolved on ``model``.

    Raises:
        FrameNotFound: A cable or via point names a frame the model lacks.
    """
    paths = []
    for c in cables:
        pts = [PathPoint(FIXED, tuple(map(float, c.anchor)), "anchor")]  # type: ignore[arg-type]
        for k, v in enumerate(c.via):
            # a ViaPoint, or the table the schema checked (a cable built in code may hold one)
            frame, offset = (
                (v["frame"], v.get("offset", (0.0, 0.0, 0.0)))
                if isinstance(v, Mapping)
                else (v.frame, v.offset)
            )
            label = f"via[{k}] {frame!r}"
            pts.append(
                _resolve(model, cables, c.name, f"via[{k}].frame", frame, offset, label, True)
            )
        pts.append(
            _resolve(model, cables, c.name, "frame", c.frame, c.offset, f"end {c.frame!r}", False)
        )
        paths.append(tuple(pts))
    return tuple(paths)


class CableGeometry:
    """Precomputed, model-bound cable data: the kinematics of all cables in one pass.

    See the module docstring for the model and the computation.

    Attributes:
        cables: The cable set.
        paths: Each cable's polyline (anchor, via points, end) as :class:`PathPoint` objects.
        parent_joints: The joint carrying each cable's end point (m,).
        segments: Per moving segment (ns,): (cable index, index of the segment in the cable).

    Raises:
        FrameNotFound: A cable or via point names a frame the model lacks.
        CableSetError: Two consecutive points of a cable coincide at the model's neutral
            configuration (the segment has no direction).
    """

    def __init__(self, cables: CableSet, model: pin.Model) -> None:
        self.cables = cables
        self.paths = cable_paths(cables, model)
        m, nv = len(cables), model.nv
        self._m = m
        self.parent_joints = np.array([path[-1].joint for path in self.paths])
        # the points on the arm (kernel and derivative) and the fixed ones, numbered apart
        moving = sorted({p.joint for path in self.paths for p in path if not p.fixed})
        self.unique_parents = moving
        g = len(moving)
        group = {j: gi for gi, j in enumerate(moving)}
        # a tuple of the parents' items, picklable for every g
        self._pick: Callable[[list[Any]], Any] = (
            itemgetter(*moving) if g > 1 else itemgetter(slice(moving[0], moving[0] + 1))
        )
        support = np.zeros((model.njoints, nv))  # S_j: the velocity indices that move joint j
        for j in range(1, model.njoints):
            for s in model.supports[j]:
                if s:
                    jm = model.joints[s]
                    support[j, jm.idx_v : jm.idx_v + jm.nv] = 1.0
        seg_cable, seg_index, seg_a, seg_b, bilinear, masks, rows = [], [], [], [], [], [], []
        fixed_length = np.zeros(m)
        self._static: list[tuple[int, int, float]] = []  # (cable, segment, length): world-world
        self._last: list[int] = []
        for i, path in enumerate(self.paths):
            for s in range(len(path) - 1):
                near, far = path[s], path[s + 1]
                if near.fixed and far.fixed:
                    length = float(np.linalg.norm(np.subtract(far.local, near.local)))
                    self._static.append((i, s, length))
                    fixed_length[i] += length
                    continue
                a, b = (far, near) if not far.fixed else (near, far)  # a is on the arm
                qrow = np.zeros((6, 16 * g))
                pa = _point_rows(a, group[a.joint], g)
                if b.fixed:  # w̃ = [b − a; a × b], affine in a's placement
                    e = b.local
                    qrow[:3] = -pa
                    for r, (u, w) in enumerate(((1, 2), (2, 0), (0, 1))):
                        qrow[3 + r] = pa[u] * e[w] - pa[w] * e[u]
                    qrow[:3, 15] = e  # the constant part: the first placement's H[3, 3] = 1
                    mask = support[a.joint]
                else:  # both points: a's then b's coordinates
                    qrow[:3] = pa
                    qrow[3:] = _point_rows(b, group[b.joint], g)
                    mask = support[a.joint] - support[b.joint]
                seg_cable.append(i)
                seg_index.append(s)
                seg_a.append(a)
                seg_b.append(b)
                bilinear.append(not b.fixed)
                masks.append(mask)
                rows.append(qrow)
            self._last.append(len(seg_cable) - 1)  # the end's segment (the end is on the arm)
        ns = len(seg_cable)
        # Q (6 ns, 16 g): row r = 6-component index × ns + segment, as the kernel reads it
        self._q = np.ascontiguousarray(np.stack(rows, axis=1).reshape(6 * ns, 16 * g))
        self._mask = np.ascontiguousarray(np.array(masks).reshape(ns, nv).T)
        self._cable_of = np.array(seg_cable, dtype=np.int64)
        self._bilinear = np.array(bilinear, dtype=np.bool_)
        self._fixed_length = fixed_length
        # the kernel's tables after (Q, placements, J), in its argument order
        self._tables = (self._mask, self._cable_of, self._bilinear, self._fixed_length)
        self.segments = tuple(zip(seg_cable, seg_index))
        self.support = support[self.parent_joints].T.copy()  # (nv, m): the joints moving each end
        # the derivative's and path_points' tables: the moving points, then the fixed ones
        moving_pts = sorted({p for path in self.paths for p in path if not p.fixed}, key=_key)
        fixed_pts = sorted({p for path in self.paths for p in path if p.fixed}, key=_key)
        where = {p: k for k, p in enumerate([*moving_pts, *fixed_pts])}
        self._pt_group = np.array([group[p.joint] for p in moving_pts], dtype=np.int64)
        self._pt_local = np.array([(*p.local, 1.0) for p in moving_pts]).reshape(-1, 4)
        self._pt_support = support[[p.joint for p in moving_pts]].reshape(-1, nv)
        self._fixed_points = np.array([p.local for p in fixed_pts]).reshape(-1, 3)
        self._path_rows = [np.array([where[p] for p in path]) for path in self.paths]
        self._seg_a = np.array([where[p] for p in seg_a], dtype=np.int64)
        self._seg_b = np.array([where[p] for p in seg_b], dtype=np.int64)
        self._check_static()
        scratch = model.createData()
        q0 = pin.neutral(model)
        _, _, _, seg = self._evaluate(model, scratch, q0, check=False)
        short = np.flatnonzero(~(seg[3] >= MIN_LENGTH))
        if short.size:
            raise self._zero_length(int(short[0]), "at the neutral configuration", neutral=True)

    # --- the kernel --------------------------------------------------------------------------
    def _buffers(self, nv: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Fresh (A, lengths, segments) arrays for the kernel."""
        return np.empty((nv, self._m)), np.empty(self._m), np.empty((4, self._cable_of.size))

    def _run(
        self,
        kernel: Callable[..., float],
        model: pin.Model,
        data: pin.Data,
        q: FloatArray,
        out: FloatArray,
        lengths: FloatArray,
        seg: FloatArray,
        check: bool = True,
    ) -> None:
        """The kernel (``kernel``: it or its compiled code) at q, its outputs in the arrays."""
        jac = pin.computeJointJacobians(model, data, q)
        if jac.ndim == 1:  # one velocity variable: Pinocchio returns J as a vector
            jac = jac.reshape(6, 1)
        hs = tuple(map(_HOMOGENEOUS, self._pick(data.oMi.tolist())))
        shortest = kernel(self._q, hs, jac, *self._tables, out, lengths, seg)
        if check and not shortest >= MIN_LENGTH:
            raise self._short_segment(q, seg[3])

    def _evaluate(
        self, model: pin.Model, data: pin.Data, q: FloatArray, check: bool = True
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        _check_finite(q)
        out, lengths, seg = self._buffers(model.nv)
        self._run(_cables_into, model, data, q, out, lengths, seg, check)
        return lengths, seg[:3, self._last].T.copy(), out, seg

    # --- public ------------------------------------------------------------------------------
    def kinematics(
        self, model: pin.Model, data: pin.Data, q: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Lengths (m,) [m], directions (m×3) and A(q) (nv×m) from one pass.

        The direction of cable i is the unit vector at its end point toward the previous point
        of its polyline (its anchor when straight): the direction in which it pulls the end.
        """
        lengths, directions, a, _ = self._evaluate(model, data, q)
        return lengths, directions, a

    def lengths(self, model: pin.Model, data: pin.Data, q: FloatArray) -> FloatArray:
        """Cable lengths L_i(q), the sums of their segment lengths [m]."""
        return self._evaluate(model, data, q)[0]

    def structure_matrix(self, model: pin.Model, data: pin.Data, q: FloatArray) -> FloatArray:
        """A(q) = −(∂L/∂q)ᵀ (nv×m), Eqs. 6-9: τ = A F [N·m/N]."""
        return self._evaluate(model, data, q)[2]

    def structure_into(
        self, model: pin.Model, data: pin.Data, q: FloatArray, out: FloatArray
    ) -> FloatArray:
        """:meth:`structure_matrix` written into ``out`` (nv×m, float64), by the kernel.

        One Pinocchio call, the placements, one kernel call. ``q`` is not validated: a
        non-finite q gives NaN entries (the simulation loop reports its divergence itself).
        """
        _, lengths, seg = self._buffers(model.nv)
        self._run(_cables_into, model, data, q, out, lengths, seg)
        return out

    def kinematics_writer(
        self, model: pin.Model, data: pin.Data
    ) -> tuple[Callable[[FloatArray], FloatArray], FloatArray, FloatArray]:
        """The kernel bound to ``model``, ``data`` and arrays of its own, for a loop.

        Returns ``(write, a, lengths)``: ``write(q)`` writes A(q) (nv×m) into ``a`` and the
        cable lengths [m] into ``lengths``, and returns ``a``. The arrays belong to the
        writer (float64, C-contiguous, made here), so the kernel's machine code is called
        without numba's per-call type dispatch (:func:`cdrr_pin._jit.compiled_for`); read
        them, do not replace or resize them. ``q`` is not validated (a non-finite q gives NaN
        entries, which the loop reports as a divergence); ``write`` runs
        Pinocchio's kinematics in ``data``.
        """
        out, lengths, seg = self._buffers(model.nv)
        # the kernel's argument types: Pinocchio's Jacobian and placements as Pinocchio returns
        # them (typed on real ones, in a data of their own), and this geometry's arrays
        scratch = model.createData()
        jac = pin.computeJointJacobians(model, scratch, pin.neutral(model)).reshape(6, -1)
        hs = tuple(map(_HOMOGENEOUS, self._pick(scratch.oMi.tolist())))
        kernel = compiled_for(_cables_into, self._q, hs, jac, *self._tables, out, lengths, seg)
        run = self._run

        def write(q: FloatArray) -> FloatArray:
            run(kernel, model, data, q, out, lengths, seg)
            return out

        return write, out, lengths

    def structure_writer(
        self, model: pin.Model, data: pin.Data
    ) -> tuple[Callable[[FloatArray], FloatArray], FloatArray]:
        """:meth:`kinematics_writer` without the lengths: ``(write, out)``, ``write(q)`` → A(q).

        The simulation loop's writer; the same kernel as :meth:`structure_into`, so the same
        bits.
        """
        write, out, _ = self.kinematics_writer(model, data)
        return write, out

    def _moving_positions(self, data: pin.Data) -> FloatArray:
        """World coordinates of the points on the arm (np, 3), from ``data.oMi``."""
        hs = np.array(list(map(_HOMOGENEOUS, self._pick(data.oMi.tolist()))))
        return np.einsum("pab,pb->pa", hs[self._pt_group], self._pt_local)[:, :3]

    def path_points(self, model: pin.Model, data: pin.Data, q: FloatArray) -> list[FloatArray]:
        """World coordinates of every cable's polyline at q: one (n_i + 1, 3) array per cable [m].

        Row 0 is the anchor, the last row the end point. Runs Pinocchio's forward kinematics
        in ``data``.
        """
        pin.forwardKinematics(model, data, q)
        table = np.vstack([self._moving_positions(data), self._fixed_points])
        return [table[rows] for rows in self._path_rows]

    def structure_derivative(self, model: pin.Model, data: pin.Data, q: FloatArray) -> FloatArray:
        r"""∂A/∂q at q (nv, nv, m): ``dA[l] = ∂A/∂q_l`` [N·m/(N·rad)], analytic.

        ``dA[l][k, i] = −∂²L_i/∂q_k∂q_l``, symmetric in (k, l); see the module docstring for
        the formula. For the joint stiffness of elastic cables use
        :func:`cdrr_pin.cables.joint_stiffness`. Pinocchio's kinematics run in ``data``.

        Raises:
            NonFiniteError: q holds NaN or inf.
            CableSetError: A segment has zero length at q (the message names it).
        """
        _check_finite(q)
        jac = pin.computeJointJacobians(model, data, q).reshape(6, -1)  # updates data.oMi
        hs = tuple(map(_HOMOGENEOUS, self._pick(data.oMi.tolist())))
        out = np.empty((model.nv, model.nv, self._m))
        shortest = _derivative_into(
            hs,
            jac,
            self._pt_group,
            self._pt_local,
            self._pt_support,
            self._fixed_points,
            self._seg_a,
            self._seg_b,
            self._cable_of,
            out,
        )
        if not shortest >= MIN_LENGTH:
            raise self._short_segment(q, self._evaluate(model, data, q, check=False)[3][3])
        return out

    # --- checks ------------------------------------------------------------------------------
    def _segment_name(self, cable: int, s: int) -> str:
        path = self.paths[cable]
        return f"segment {s} ({path[s].label} -> {path[s + 1].label})"

    def _short_segment(self, q: FloatArray, seg_lengths: FloatArray) -> CableSetError:
        """The error for a kernel that found a segment shorter than MIN_LENGTH."""
        k = int(np.argmin(np.where(np.isnan(seg_lengths), np.inf, seg_lengths)))
        return self._zero_length(k, f"at q = {np.asarray(q).tolist()}")

    def _zero_length(self, k: int, when: str, neutral: bool = False) -> CableSetError:
        """The error for moving segment k of zero length ``when``."""
        i, s = self.segments[k]
        name = self.cables.cables[i].name
        if len(self.paths[i]) == 2:  # a straight cable: the words of earlier releases
            problem = (
                "anchor coincides with the attachment point (zero cable length at the neutral "
                "configuration); move the anchor or the offset"
                if neutral
                else f"zero cable length {when}: the attachment point reaches the anchor, the "
                "cable has no direction"
            )
            return CableSetError(self.cables.source, problem, name, "anchor")
        return CableSetError(
            self.cables.source,
            f"zero cable length in {self._segment_name(i, s)} {when}: its two points "
            "coincide and the segment has no direction; move a via point or the offsets",
            name,
            "via",
        )

    def _check_static(self) -> None:
        for i, s, length in self._static:
            if length < MIN_LENGTH:
                raise CableSetError(
                    self.cables.source,
                    f"{self._segment_name(i, s)} joins two coinciding points fixed in the "
                    "world; remove one of them",
                    self.cables.cables[i].name,
                    "via",
                )


def _check_finite(q: FloatArray) -> None:
    """Refuse a non-finite q by name (the loop's writers skip this: NaN in, NaN out)."""
    if not np.isfinite(q).all():
        raise NonFiniteError("q", int(np.flatnonzero(~np.isfinite(np.asarray(q)))[0]))


def _key(p: PathPoint) -> tuple[int, tuple[float, float, float], str]:
    return (p.joint, p.local, p.label)


def _point_rows(p: PathPoint, gi: int, g: int) -> FloatArray:
    """The (3, 16 g) coefficients of p = H_j r in the stacked placements h (j = group gi)."""
    rows = np.zeros((3, 16 * g))
    local = (*p.local, 1.0)
    for a in range(3):
        rows[a, 16 * gi + 4 * a : 16 * gi + 4 * a + 4] = local
    return rows
