"""Moved: the paper's reproduction is :mod:`cdrr_pin.paper.reproduce` (figures:
:mod:`cdrr_pin.paper.figures`; ``check_output_dir``: :mod:`cdrr_pin._io`).

This module only keeps the old import path working.
"""

from cdrr_pin._io import check_output_dir
from cdrr_pin.paper.figures import make_figures
from cdrr_pin.paper.reproduce import (
    BASELINE_CASES,
    PAPER_CASES,
    QUICK_DURATION,
    SENSITIVITY_ALLOCATOR,
    Variant,
    conclusions,
    improvement,
    paper_tables,
    reproduce,
    sensitivity_table,
    sensitivity_variants,
)

__all__ = [
    "BASELINE_CASES",
    "PAPER_CASES",
    "QUICK_DURATION",
    "SENSITIVITY_ALLOCATOR",
    "Variant",
    "check_output_dir",
    "conclusions",
    "improvement",
    "make_figures",
    "paper_tables",
    "reproduce",
    "sensitivity_table",
    "sensitivity_variants",
]
