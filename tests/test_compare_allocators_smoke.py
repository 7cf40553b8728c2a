"""benchmarks/compare_allocators.py at a tiny size: it runs, prints and writes its report (no
timing checks)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "compare_allocators.py"


def test_compare_allocators_smoke(tmp_path):
    out = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick", "--samples", "4", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    for fam in ("paper-motion", "random-walk", "human-7", "human-10", "boundary", "rank-deficient"):
        assert f"### {fam} (" in out.stdout, fam
    assert "time against the number of cables" in out.stdout
    assert "samples" in out.stderr  # progress goes to stderr
    written = {p.name for p in tmp_path.iterdir()}
    assert {
        "compare_allocators.md",
        "compare_allocators.json",
        "time_ratio.png",
        "success.png",
        "time_vs_cables.png",
        "paper_motion_tensions.png",
    } <= written
    assert not [n for n in written if n.startswith(".") or n.endswith(".tmp")]  # no leftovers
    report = json.loads((tmp_path / "compare_allocators.json").read_text())
    paper = report["families"]["paper-motion"]
    # the exact default allocator succeeds on the paper's motion, with no gap to the optimum
    assert paper["OsqpAllocator"]["success"] == 1.0
    assert paper["OsqpAllocator"]["gap_max"] < 1e-9
    # the polygon needs two redundant cables: not applicable on 3×4, applicable on 5×7
    assert paper["polygon:centroid"] is None
    assert report["families"]["human-7"]["polygon:centroid"] is not None
    # the rank-deficient family's odd samples are off the range of A: the polygon (3-D null
    # space there) and the pseudo-inverse never succeed, the exact allocator always does
    rank = report["families"]["rank-deficient"]
    assert rank["polygon:min_norm"]["success"] == 0.0 and rank["OsqpAllocator"]["success"] == 1.0
