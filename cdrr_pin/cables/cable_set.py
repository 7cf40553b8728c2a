"""Cable sets as data: a TOML file of anchors, via points, attachment frames and tension bounds.

A straight cable i runs from its attachment point P_i(q) on a link to its anchor E_i, fixed in
the world (Eq. 1: E_i − R_i = L_i t_i). Its length is L_i = ‖E_i − P_i(q)‖ and its unit
direction t_i = (E_i − P_i)/L_i points from the attachment to the anchor. A tension F_i ≥ 0
pulls the link along t_i, so the joint torque of all cables is τ = A(q) F with the structure
matrix A(q) = J_cᵀ (Eqs. 6-9), column i = J_Piᵀ t_i = −(∂L_i/∂q)ᵀ (Eq. 4). A routed cable
(via points) is a polyline anchor → via points → end point; its geometry, and the kinematics
of every cable, are in :mod:`cdrr_pin.cables.geometry`.

File format: see :mod:`cdrr_pin.schema.cables` (anchors, via points, attachment frames,
tension bounds, and the optional elasticity ``EA``, ``damping`` and ``winch`` of each cable,
with ``[defaults]`` for the keys every cable shares). The file is read by one schema
(:mod:`cdrr_pin.schema`), whose messages name the file, the key (``cable[3].winch.radius``),
what was expected and what was found.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cdrr_pin._checks import check_tension_bounds
from cdrr_pin._io import file_sha256
from cdrr_pin._moved import moved_method
from cdrr_pin._toml import read_toml
from cdrr_pin._types import FloatArray
from cdrr_pin.errors import CableSetError, TensionBoundsError
from cdrr_pin.schema.cables import MAX_COORDINATE as MAX_COORDINATE  # re-exported
from cdrr_pin.schema.cables import MAX_TENSION as MAX_TENSION  # re-exported
from cdrr_pin.schema.cables import CableEntry, CableFile, ViaPoint, Winch, merged
from cdrr_pin.schema.decode import decode

DEFAULT_F_MIN = 1.0  # [N] a cable must stay taut
DEFAULT_F_MAX = 150.0  # [N] what a rehabilitation motor can give
#: Whether :class:`~cdrr_pin.cables.geometry.CableGeometry` computes routed cables (via
#: points): it does, with the polyline model of :mod:`cdrr_pin.cables.geometry` (tests read
#: this flag).
ROUTED_GEOMETRY = True


@dataclass(frozen=True)
class Cable:
    """One cable: anchor in the world, via points, attachment frame (plus offset), tension
    bounds, and optionally its elasticity and winch.

    Attributes:
        name: Unique cable name.
        anchor: Anchor point E_i in the world frame [m].
        frame: Name of the model frame the cable is attached to.
        offset: Attachment point in that frame [m].
        f_min: Minimum tension [N] (≥ 0: cables only pull).
        f_max: Maximum tension [N].
        via: Via points between the anchor and the end point, in order (none: a straight
            cable from the anchor to the attachment point).
        ea: Axial stiffness E·A [N] of an elastic cable (k = EA / rest length); None: rigid.
        damping: Cable damping c [N·s/m] (elastic cables only).
        winch: The winch at the anchor, or None (the cable's length is commanded directly).
    """

    name: str
    anchor: tuple[float, float, float]
    frame: str
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    f_min: float = DEFAULT_F_MIN
    f_max: float = DEFAULT_F_MAX
    via: tuple[ViaPoint, ...] = ()
    ea: float | None = None
    damping: float = 0.0
    winch: Winch | None = None


def _fields(c: Cable) -> dict[str, object]:
    """A cable's keys as the file writes them (for the schema's check of a built cable)."""
    return {
        "name": c.name,
        "anchor": c.anchor,
        "frame": c.frame,
        "offset": c.offset,
        "f_min": c.f_min,
        "f_max": c.f_max,
        "via": [dataclasses.asdict(v) if isinstance(v, ViaPoint) else v for v in c.via],
        "EA": c.ea,
        "damping": c.damping,
        "winch": dataclasses.asdict(c.winch) if isinstance(c.winch, Winch) else c.winch,
    }


def _check_cable(source: str, index: int, c: Cable) -> None:
    """The schema's checks of one cable (types, finite, bounded), then its tension bounds."""

    def fail(key: str, message: str) -> CableSetError:
        return CableSetError(source, message, c.name, key, index=index)

    decode(CableEntry, _fields(c), fail)
    if c.damping and c.ea is None:
        raise CableSetError(
            source,
            f"damping = {c.damping:g} N s/m on a rigid cable: give EA (an elastic cable) or "
            "remove the damping",
            c.name,
            "damping",
            index=index,
        )
    if c.winch is not None and not isinstance(c.winch, Winch):
        raise CableSetError(source, "expected a Winch", c.name, "winch", index=index)
    try:
        check_tension_bounds(c.f_min, c.f_max)
    except TensionBoundsError as exc:
        raise CableSetError(
            source,
            f"f_min = {c.f_min:g} N, f_max = {c.f_max:g} N: {exc.problem}",
            c.name,
            "f_min",
            index=index,
        ) from None


@dataclass(frozen=True)
class CableSet:
    """An ordered, validated set of cables (the order is the order of F and of A's columns)."""

    cables: tuple[Cable, ...]
    source: str = "<cable set>"
    description: str = ""
    #: SHA-256 of the file the set was read from (None: built in code); runs record it.
    sha256: str | None = field(default=None, compare=False)
    _names: tuple[str, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not self.cables:
            raise CableSetError(self.source, "no cable defined (add [[cable]] tables)")
        seen: set[str] = set()
        for i, c in enumerate(self.cables):
            if not isinstance(c, Cable):
                raise CableSetError(
                    self.source, f"expected a Cable, got {type(c).__name__}", index=i
                )
            _check_cable(self.source, i, c)
            if c.name in seen:
                raise CableSetError(self.source, "duplicate cable name", c.name, "name", index=i)
            seen.add(c.name)
        object.__setattr__(self, "_names", tuple(c.name for c in self.cables))

    build_geometry = moved_method("cdrr_pin.cables.cable_set.CableSet.build_geometry")

    def __len__(self) -> int:
        return len(self.cables)

    def __iter__(self) -> Iterator[Cable]:
        return iter(self.cables)

    @property
    def names(self) -> tuple[str, ...]:
        """Cable names in order."""
        return self._names

    @property
    def f_min(self) -> FloatArray:
        """Minimum tensions [N], one per cable."""
        return np.array([c.f_min for c in self.cables])

    @property
    def f_max(self) -> FloatArray:
        """Maximum tensions [N], one per cable."""
        return np.array([c.f_max for c in self.cables])

    @property
    def anchors(self) -> FloatArray:
        """Anchor points E_i in the world frame (m×3) [m]."""
        return np.array([c.anchor for c in self.cables])

    @staticmethod
    def from_mapping(
        data: Mapping[str, Any], source: str = "<cable set>", sha256: str | None = None
    ) -> CableSet:
        """Build a cable set from parsed TOML (:mod:`cdrr_pin.schema.cables` is the format);
        ``sha256`` is the hash of the file it was read from, if any.

        Raises:
            CableSetError: A key is unknown, missing, of the wrong type or out of range (the
                message names the file, the key, e.g. ``cable[0].anchor``, and the cable).
        """
        raw = data.get("cable") if isinstance(data, Mapping) else None

        def fail(key: str, message: str) -> CableSetError:
            index, name = _cable_of(key, raw)
            field = key.split(".", 1)[1] if index is not None and "." in key else None
            return CableSetError(source, message, name, field, index=index, key=key)

        spec = decode(CableFile, data, fail)
        cables = []
        for i, entry in enumerate(spec.cable):
            keys = merged(entry, spec.defaults)
            for bound in ("f_min", "f_max"):
                if keys[bound] is None:
                    raise CableSetError(
                        source,
                        "missing required field (give it here or in [defaults])",
                        entry.name,
                        bound,
                        index=i,
                    )
            winch = None
            if keys["winch"] is not None:
                winch = decode(Winch, keys["winch"], fail_in(source, entry.name, i, "winch"))
            cables.append(
                Cable(
                    name=entry.name,
                    anchor=entry.anchor,  # type: ignore[arg-type]
                    frame=entry.frame,
                    offset=entry.offset,  # type: ignore[arg-type]
                    f_min=keys["f_min"],
                    f_max=keys["f_max"],
                    via=entry.via,
                    ea=keys["EA"],
                    damping=0.0 if keys["damping"] is None else keys["damping"],
                    winch=winch,
                )
            )
        return CableSet(tuple(cables), source=source, description=spec.description, sha256=sha256)


def fail_in(source: str, cable: str, index: int, table: str) -> Callable[[str, str], Exception]:
    """The error builder for a key below ``cable[index].table``."""

    def fail(key: str, message: str) -> CableSetError:
        full = f"{table}.{key}" if key != "(file)" else table
        if message.startswith("missing"):
            message += f" (give it in [cable.{table}] or [defaults.{table}])"
        return CableSetError(source, message, cable, full, index=index)

    return fail


def _cable_of(key: str, raw: Any) -> tuple[int | None, str | None]:
    """The index and name of the cable a dotted key ``cable[i]...`` is under."""
    if not key.startswith("cable["):
        return None, None
    index = int(key[len("cable[") : key.index("]")])
    entry = raw[index] if isinstance(raw, list) and index < len(raw) else None
    name = entry.get("name") if isinstance(entry, Mapping) else None
    return index, name if isinstance(name, str) else f"#{index + 1}"


def load_cable_set(path: str | os.PathLike[str]) -> CableSet:
    """Read and validate a cable set TOML file.

    Raises:
        CableSetError: The file is missing, not valid TOML, or a cable is invalid (the message
            names the file, the cable and the field).
    """
    p = Path(path)
    data = read_toml(p, "cable set file", lambda f, msg: CableSetError(f, msg))
    return CableSet.from_mapping(data, source=str(p), sha256=file_sha256(p))
