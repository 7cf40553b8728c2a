"""Append-only results of a sweep: one JSON file per run, written atomically.

Layout of the output directory::

    DIR/sweep.json              the definition's digest, source and sample count
    DIR/runs/000012_lyapunov.json   one record per finished run (see task.run_task)
    DIR/summary.json, DIR/*.png     written by the summary

A record is written to a temporary file, flushed to disk (fsync) and renamed, so a reader (or
a rerun after a kill) sees either nothing or the whole record. A rerun skips the runs whose
record exists. Records carry the definition's digest; a directory that holds results of a
different definition is refused rather than mixed.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from cdrr_pin._io import atomic_write_text
from cdrr_pin.errors import OutputError
from cdrr_pin.sweep.config import Sweep

MANIFEST = "sweep.json"
RUNS = "runs"


def write_durable(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically and durably (temporary file, fsync, rename).

    Raises:
        OutputError: The directory is missing or not writable.
    """
    return atomic_write_text(path, text, durable=True)


class ResultStore:
    """The records of one sweep in ``out``; opening it checks that they belong to ``sweep``.

    Raises:
        OutputError: ``out`` cannot be created, is a file, or holds results of another sweep
            definition (its digest differs: use another directory or delete that one).
    """

    def __init__(self, out: str | os.PathLike[str], sweep: Sweep) -> None:
        self.out = Path(out)
        self.runs = self.out / RUNS
        self.digest = sweep.digest
        if self.out.exists() and not self.out.is_dir():
            raise OutputError(f"{self.out} exists and is not a directory")
        try:
            self.runs.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(f"cannot create {self.runs}: {exc.strerror or exc}") from None
        manifest = self.out / MANIFEST
        if manifest.exists():
            try:
                old = json.loads(manifest.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise OutputError(
                    f"{manifest} is unreadable ({exc}); delete it or use another --out"
                ) from None
            if old.get("digest") != sweep.digest:
                raise OutputError(
                    f"{self.out} holds results of a different sweep definition (digest "
                    f"{str(old.get('digest'))[:12]}, from {old.get('source')}; this one is "
                    f"{sweep.digest[:12]}): use another --out, or delete {self.out} to start "
                    "over"
                )
        write_durable(
            manifest,
            json.dumps(
                {
                    "digest": sweep.digest,
                    "source": sweep.source,
                    "name": sweep.name,
                    "samples": sweep.samples,
                    "controllers": list(sweep.controllers),
                },
                indent=2,
            ),
        )
        self._done = {p.stem for p in self.runs.glob("*.json")}

    def done(self) -> set[str]:
        """Keys of the runs that have a record."""
        return set(self._done)

    def write(self, record: dict[str, Any]) -> Path:
        """Store one finished run's record (atomically, durably).

        Raises:
            OutputError: The record belongs to another definition or cannot be written.
        """
        if record.get("sweep_digest") != self.digest:
            raise OutputError(f"record {record.get('key')} belongs to another sweep definition")
        path = write_durable(
            self.runs / f"{record['key']}.json", json.dumps(record, indent=1, allow_nan=True)
        )
        self._done.add(record["key"])
        return path

    def records(self) -> Iterator[dict[str, Any]]:
        """Every stored record, sorted by key (sample index, then controller)."""
        for p in sorted(self.runs.glob("*.json")):
            try:
                rec = json.loads(p.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise OutputError(
                    f"{p} is unreadable ({exc}); delete it to rerun that run"
                ) from None
            if rec.get("sweep_digest") != self.digest:
                raise OutputError(f"{p} belongs to another sweep definition; delete it")
            yield rec
