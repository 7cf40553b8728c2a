"""A run's output folder describes one run: a manifest, staged results, one commit.

``OUT/run.json`` (the manifest) says which run the folder holds: the command, the scenario
file (absolute path and SHA-256), the simulated duration and the allocator, and for each case
its ``.npz`` and that file's SHA-256. A call that asks for a different run (another scenario
or scenario content, another ``--duration``, another allocator) is refused before anything
runs, naming what differs; nothing is overwritten or removed. A call for the same run (for
instance ``run --case X`` in a folder holding the whole study) updates the cases it ran and
keeps the others: ``metrics.json`` is merged per case, not replaced.

The cases are simulated into a staging folder inside ``OUT``; only when all of them are done
are they moved in (each rename atomic), with Ctrl-C and SIGTERM held back for those few
renames, and the manifest and ``metrics.json`` rewritten. An interrupted call leaves the folder
as it was. A folder that holds results but no manifest (``metrics.json`` or ``.npz`` files
written by something else, or by a version of cdrr-pin before manifests) is refused too.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from cdrr_pin._interrupts import signals_held
from cdrr_pin._io import file_sha256, remove_staging, staging_dir, write_json
from cdrr_pin.errors import OutputError

MANIFEST = "run.json"
METRICS = "metrics.json"
FORMAT = "cdrr-pin run folder 1"
#: What must agree for two calls to write into one folder.
DEFINITION_KEYS = ("command", "scenario", "scenario_sha256", "duration", "allocator")


def run_definition(
    command: str, scenario_file: str | os.PathLike[str], duration: float, allocator: str
) -> dict[str, Any]:
    """What identifies a run: the command, the scenario file (absolute path, SHA-256), the
    simulated duration [s] and the allocator's name."""
    path = Path(scenario_file).resolve()
    try:
        digest = file_sha256(path)
    except OSError:  # not a file (a scenario built in Python): its name alone
        digest = None
    return {
        "command": command,
        "scenario": str(path),
        "scenario_sha256": digest,
        "duration": float(duration),
        "allocator": str(allocator),
    }


class RunFolder:
    """The output folder ``out`` of one run (see the module docstring); the caller holds its
    :class:`~cdrr_pin._lock.FolderLock`.

    Raises:
        OutputError: ``out`` holds another run (the message names what differs), results
            without a manifest, or a manifest or ``metrics.json`` that cannot be read.
    """

    def __init__(self, out: str | os.PathLike[str], definition: Mapping[str, Any]) -> None:
        self.out = Path(out)
        self.definition = dict(definition)
        self.cases: dict[str, dict[str, Any]] = {}
        self.metrics: dict[str, Any] = {}
        self.staging: Path | None = None
        path = self.out / MANIFEST
        if not path.exists():
            found = sorted(p.name for p in self.out.glob("*.npz"))
            if (self.out / METRICS).exists():
                found.insert(0, METRICS)
            if found:
                shown = ", ".join(found[:4]) + (", ..." if len(found) > 4 else "")
                raise OutputError(
                    f"{self.out} holds results without a run manifest ({shown}): they may be "
                    "of another run, and mixing them would describe neither; use another "
                    f"--out, or move them away"
                )
            return
        old = self._read(path)
        if not isinstance(old, dict) or old.get("format") != FORMAT:
            raise OutputError(
                f"{path} is not a cdrr-pin run manifest; use another --out, or move it away"
            )
        differs = [
            f"{k} {old.get(k)!r} there, {self.definition.get(k)!r} here"
            for k in DEFINITION_KEYS
            if old.get(k) != self.definition.get(k)
        ]
        if differs:
            raise OutputError(
                f"{self.out} holds another run ({'; '.join(differs)}): one folder holds one "
                "run; use another --out, or delete that folder's results to start over"
            )
        self.cases = dict(old.get("cases") or {})
        if self.cases:
            metrics = self._read(self.out / METRICS)
            if not isinstance(metrics, dict):
                raise OutputError(f"{self.out / METRICS} is not a JSON object of cases")
            self.metrics = metrics

    @staticmethod
    def _read(path: Path) -> Any:
        try:
            return json.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, ValueError) as exc:
            raise OutputError(
                f"cannot read {path} ({exc}); use another --out, or move it away"
            ) from None

    def stage(self) -> Path:
        """The staging folder the cases are simulated into (made on first call)."""
        if self.staging is None:
            self.staging = staging_dir(self.out)
        return self.staging

    def commit(
        self,
        metrics: Mapping[str, Mapping[str, Any]],
        extra: Mapping[str, Any] | None = None,
        also: Sequence[str] = (),
    ) -> dict[str, Any]:
        """Move the staged ``.npz`` files in and :meth:`record` ``metrics`` (case -> metrics
        with an ``npz`` file name or None); returns the folder's merged metrics.

        Args:
            metrics: Case -> metrics; ``npz`` names the case's staged file.
            extra: More keys for the manifest (see :meth:`record`).
            also: Names of more staged files moved in with them (e.g. ``tables.txt``).

        SIGINT and SIGTERM are held while the files are moved and the manifest written, so an
        interruption leaves the folder either as it was or with all of this run's files.
        """
        staged = self.stage()
        files = sorted({str(m["npz"]) for m in metrics.values() if m.get("npz")})
        with signals_held():
            for name in [*files, *also]:  # one file for a case and its same_as twins
                os.replace(staged / name, self.out / name)
            merged = self.record(metrics, extra)
        self.discard()
        return merged

    def record(
        self, metrics: Mapping[str, Mapping[str, Any]], extra: Mapping[str, Any] | None = None
    ) -> dict[str, Any]:
        """Write the manifest (the cases' files hashed where they are now, in the folder) and
        ``metrics.json``, both merged per case with what the folder held; returns the merged
        metrics. ``extra``: more keys for the manifest (a wall time, a time step)."""
        cases = dict(self.cases)
        for name, m in metrics.items():
            npz = m.get("npz")
            cases[name] = {"npz": npz, "sha256": file_sha256(self.out / npz) if npz else None}
        merged = {**self.metrics, **{n: dict(m) for n, m in metrics.items()}}
        manifest = {
            "format": FORMAT,
            **self.definition,
            **(extra or {}),
            "cases": dict(sorted(cases.items())),
        }
        write_json(self.out / MANIFEST, manifest)
        write_json(self.out / METRICS, merged)
        self.cases, self.metrics = cases, merged
        return merged

    def discard(self) -> None:
        """Remove the staging folder and what it holds (the folder is as it was)."""
        if self.staging is not None:
            remove_staging(self.staging)
            self.staging = None
