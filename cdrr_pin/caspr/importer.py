"""``import_caspr``: a CASPR model (bodies + cables XML) as a URDF and a cable file.

CASPR (darwinlau/CASPR, BSD-3-Clause) describes a multilink cable-driven robot in two XML
files. This module reads both, checks them (every refusal names the file, the element and its
line), and writes ``DIR/NAME.urdf``, ``DIR/NAME.cables.toml`` and ``DIR/NAME.caspr.json`` (what
was converted, from which files, and every warning). ``cdrr_pin.load_robot(DIR/NAME.urdf,
DIR/NAME.cables.toml)`` then loads the robot with no other argument.

Sign convention: CASPR writes ``M q̈ + C + G = −Lᵀ f`` with ``L = ∂l/∂q``; cdrr-pin writes
``M q̈ + C q̇ + G = A F``, so ``A = −Lᵀ``: the same tensions give the same joint torques.
"""

from __future__ import annotations

import os
import tempfile
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from cdrr_pin._checks import as_vector
from cdrr_pin._io import atomic_write_text, check_output_dir, file_sha256, write_json
from cdrr_pin._types import FloatArray
from cdrr_pin.caspr.bodies import ZERO_INERTIA, read_bodies, triangle_violation
from cdrr_pin.caspr.cables import read_cable_set
from cdrr_pin.caspr.convert import (
    HAND,
    InertiaChange,
    cables_text,
    check_min_inertia,
    inertias,
    joint_names,
    urdf_text,
)
from cdrr_pin.errors import InvalidArgument


class CasprImportWarning(UserWarning):
    """Something the importer converted as written but that the user must know about."""


SIGN_CONVENTION = (
    "CASPR writes M qdd + C + G = -L^T f with L = dl/dq; cdrr-pin writes M qdd + C qd + G = A F, "
    "so A = -L^T (the same tensions give the same joint torques)"
)


@dataclass(frozen=True)
class CasprImport:
    """What :func:`import_caspr` wrote, and how its q relates to CASPR's.

    Attributes:
        name: The model's name (the files' stem).
        urdf, cables, report: The files written.
        cable_set: The id of the cable set converted.
        caspr_index: For each coordinate of the URDF model (Pinocchio's order), its index in
            CASPR's q. The identity except for S_FIXED_XYZ joints (whose URDF joints are z, y,
            x) and link trees not numbered depth first.
        q_initial: CASPR's ``q_initial``, in the URDF model's order [rad or m].
        warnings: Every warning issued (also given to :mod:`warnings`).
        inertia_changes: Links with a zero principal inertia, or raised by ``min_inertia``.
    """

    name: str
    urdf: Path
    cables: Path
    report: Path
    cable_set: str
    caspr_index: tuple[int, ...]
    q_initial: FloatArray
    warnings: tuple[str, ...] = ()
    inertia_changes: tuple[InertiaChange, ...] = field(default=())

    def from_caspr(self, q_caspr: ArrayLike) -> FloatArray:
        """A configuration in CASPR's order → the URDF model's order."""
        q = as_vector("q_caspr", q_caspr, len(self.caspr_index))
        return np.asarray(q[list(self.caspr_index)])

    def to_caspr(self, q: ArrayLike) -> FloatArray:
        """A configuration in the URDF model's order → CASPR's order."""
        v = as_vector("q", q, len(self.caspr_index))
        out = np.empty_like(v)
        out[list(self.caspr_index)] = v
        return out


def _model_name(bodies: Path, name: str | None) -> str:
    if name is None:
        stem = bodies.stem
        name = stem[: -len("_bodies")] if stem.endswith("_bodies") else stem
    if not name or any(c in name for c in "/\\\0") or name in (".", ".."):
        raise InvalidArgument(f"model name {name!r} cannot be a file name; give another name")
    return name


def _check_loads(urdf: str, toml: str, name: str, cables_xml: Path) -> None:
    """Load the converted files as :func:`~cdrr_pin.load_robot` will, before writing them: a
    model the loader refuses (a cable of zero length at the neutral configuration, two of its
    points coinciding) is refused here, naming the CASPR cables file, and nothing is written."""
    from cdrr_pin.errors import CasprFileError, CdrrError
    from cdrr_pin.model.robot import load_robot

    with tempfile.TemporaryDirectory() as tmp:
        urdf_path, cables_path = Path(tmp, f"{name}.urdf"), Path(tmp, f"{name}.cables.toml")
        urdf_path.write_text(urdf, encoding="utf-8")
        cables_path.write_text(toml, encoding="utf-8")
        try:
            load_robot(urdf_path, cables_path)
        except CdrrError as exc:
            problem = str(exc).replace(tmp + os.sep, "")
            raise CasprFileError(
                cables_xml,
                None,
                f"the converted model would be refused when loaded ({problem}); change the "
                "cable's attachments here",
            ) from None


def import_caspr(
    bodies_xml: str | os.PathLike[str],
    cables_xml: str | os.PathLike[str],
    out: str | os.PathLike[str],
    cable_set: str | None = None,
    min_inertia: float | None = None,
    name: str | None = None,
) -> CasprImport:
    """Convert a CASPR model to ``out/NAME.urdf``, ``.cables.toml`` and ``.caspr.json``.

    Args:
        bodies_xml: CASPR's bodies file (``*_bodies.xml``).
        cables_xml: CASPR's cables file (``*_cables.xml``).
        out: The directory to write to (created if missing).
        cable_set: The cable set's ``id``; None converts the file's ``default_cable_set``.
        min_inertia: Raise every principal inertia below this value to it [kg m²] (and say
            so); None writes the inertias as CASPR gives them, warning about zero ones.
        name: The files' stem; None takes the bodies file's name without ``_bodies``.

    Returns:
        What was written, with the map between the URDF's q and CASPR's q.

    Raises:
        CasprFileError: A file is not a CASPR model file or holds a bad element (the message
            names the file, the element and its line).
        CasprUnsupported: A joint, cable model or attachment with no representation here.
        InvalidArgument: ``min_inertia`` or ``name`` is not usable.
        OutputError: ``out`` cannot be written.
    """
    bodies_path, cables_path, out_dir = Path(bodies_xml), Path(cables_xml), Path(out)
    minimum = check_min_inertia(min_inertia)
    model_name = _model_name(bodies_path, name)
    bodies = read_bodies(bodies_path)
    cables = read_cable_set(cables_path, bodies, cable_set)
    tensors, changes = inertias(bodies, minimum)
    header = (
        f"Converted by cdrr-pin import-caspr from the CASPR model files {bodies_path.name} and "
        f"{cables_path.name} (cable set {cables.id!r}).\n"
        "CASPR: darwinlau/CASPR, BSD-3-Clause licence, Copyright (c) 2017, Darwin Lau.\n"
        "Link frames are CASPR's (at each joint); joints <link>_q<i> drive CASPR's coordinate "
        "i.\nGravity: -9.81 m/s^2 along the base z axis (CASPR's and Pinocchio's default).\n"
        f"Sign convention: {SIGN_CONVENTION}."
    )
    if minimum is not None:
        header += f"\nPrincipal inertias below {minimum:g} kg m^2 raised to it (--min-inertia)."
    urdf = urdf_text(bodies, model_name, tensors, header)
    toml = cables_text(cables, bodies, header)
    _check_loads(urdf, toml, model_name, cables_path)
    check_output_dir(out_dir)
    urdf_path = atomic_write_text(out_dir / f"{model_name}.urdf", urdf)
    cables_out = atomic_write_text(out_dir / f"{model_name}.cables.toml", toml)

    model = pin.buildModelFromUrdf(str(urdf_path))
    order = {n: i for i, n in enumerate(joint_names(bodies))}
    caspr_index = tuple(order[str(n)] for n in list(model.names)[1:])
    q_caspr = np.concatenate([np.asarray(link.q_initial, dtype=float) for link in bodies.links])
    q_initial = q_caspr[list(caspr_index)]

    notes: list[str] = []
    if list(caspr_index) != list(range(bodies.nq)):
        notes.append(
            "the URDF's coordinates are not in CASPR's order (an S_FIXED_XYZ joint, whose URDF "
            "joints are z, y, x, or a link tree not numbered depth first): joint <link>_q<i> "
            "drives CASPR's coordinate i; CasprImport.from_caspr / to_caspr convert"
        )
    zero = [c for c in changes if c.after[0] <= ZERO_INERTIA]
    raised = [c for c in changes if c.after != c.before]
    if zero:
        data = model.createData()
        m = pin.crba(model, data, q_initial)
        smallest = float(np.linalg.eigvalsh(np.triu(m) + np.triu(m, 1).T)[0])
        notes.append(
            "zero principal inertia about the COM of "
            + ", ".join(
                f"link {c.link!r} (principal {np.round(c.before, 6).tolist()})" for c in zero
            )
            + f": imported as written, but M(q) is singular wherever a chain of such links can "
            f"turn about that axis alone (smallest eigenvalue of M at q_initial: "
            f"{smallest:.3g}); forward dynamics there divides by zero. Pass --min-inertia "
            "KG_M2 (e.g. 1e-6) to raise every principal inertia to at least that value"
        )
    for link, tensor in zip(bodies.links, tensors):
        if triangle_violation(tensor):
            notes.append(
                f"link {link.name!r} ({link.element}): principal inertias "
                f"{np.round(np.linalg.eigvalsh(tensor), 6).tolist()} kg m^2 break the triangle "
                "inequality (the largest must not exceed the sum of the other two) that every "
                "rigid body satisfies; imported as written (Pinocchio computes with it, MuJoCo "
                "refuses it): check CASPR's values"
            )
    for c in raised:
        notes.append(
            f"link {c.link!r}: principal inertias raised from {np.round(c.before, 9).tolist()} to "
            f"{np.round(c.after, 9).tolist()} kg m^2 (--min-inertia {minimum:g})"
        )
    for note in notes:
        warnings.warn(f"{bodies_path.name}: {note}", CasprImportWarning, stacklevel=2)
    report = {
        "name": model_name,
        "source": {
            "bodies": {"file": str(bodies_path), "sha256": file_sha256(bodies_path)},
            "cables": {"file": str(cables_path), "sha256": file_sha256(cables_path)},
            "licence": "CASPR (darwinlau/CASPR): BSD-3-Clause, Copyright (c) 2017, Darwin Lau",
        },
        "cable_set": cables.id,
        "cable_sets_in_file": list(cables.available),
        "hand_frame": HAND,
        "joints": [str(n) for n in list(model.names)[1:]],
        "caspr_index": list(caspr_index),
        "q_initial": q_initial.tolist(),
        "min_inertia": minimum,
        "sign_convention": SIGN_CONVENTION,
        "warnings": notes,
    }
    report_path = write_json(out_dir / f"{model_name}.caspr.json", report)
    return CasprImport(
        name=model_name,
        urdf=urdf_path,
        cables=cables_out,
        report=report_path,
        cable_set=cables.id,
        caspr_index=caspr_index,
        q_initial=q_initial,
        warnings=tuple(notes),
        inertia_changes=tuple(changes),
    )
