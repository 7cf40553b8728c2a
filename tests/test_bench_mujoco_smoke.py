"""Smoke test: the MuJoCo benchmark runs at a tiny size and prints its table (no timings)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_mujoco.py"


def test_bench_mujoco_runs_and_prints_the_table() -> None:
    pytest.importorskip("mujoco", reason="mujoco is not installed: pip install '.[mujoco]'")
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick", "--duration", "0.05"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("plant"))
    rows = [line.split() for line in lines[header + 1 : header + 5]]
    assert [(r[0], r[1]) for r in rows] == [
        ("pinocchio", "hold"),
        ("mujoco", "hold"),
        ("pinocchio", "stage"),
        ("mujoco", "stage"),
    ]
    assert all(float(r[-1]) < 1e-6 for r in rows)  # the MuJoCo runs follow the Pinocchio ones
    assert "page of a 0.5 s run (5001 samples)" in proc.stdout
