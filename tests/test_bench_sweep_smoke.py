"""The sweep benchmark runs at a tiny size and prints its table (no timing checks)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_sweep.py"


def test_bench_sweep_quick_prints_table():
    out = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick"], capture_output=True, text=True, timeout=180
    )
    assert out.returncode == 0, out.stderr
    assert "workers  runs simulated [s]" in out.stdout
    rows = [line.split() for line in out.stdout.splitlines() if line[:7].strip() in ("1", "2")]
    assert [r[0] for r in rows] == ["1", "2"]
    assert all(r[1] == "4" for r in rows)  # 2 samples x 2 controllers each time
    assert "speed-up, 2 workers vs 1:" in out.stdout
    cost = [line for line in out.stdout.splitlines() if line.startswith("one task: ")]
    assert len(cost) == 1 and " kB pickled, " in cost[0] and "with its plan (" in cost[0]
    assert float(cost[0].split()[2]) > 0  # kB
