"""Cable-layout design: anchors placed to hold a therapy range with the largest margin.

:class:`LayoutProblem` precomputes the attachment points and Jacobians over the range;
:func:`optimise_layout` runs scipy's differential evolution (seeded) on the worst capacity
margin; :func:`cable_toml` writes the result as a cable-set file; :mod:`cdrr_pin.design.config`
reads ``cdrr-pin design`` files.
"""

from cdrr_pin.design.layout import (
    AnchorBox,
    CableSpec,
    DesignResult,
    LayoutProblem,
    cable_toml,
    optimise_layout,
)

__all__ = [
    "AnchorBox",
    "CableSpec",
    "DesignResult",
    "LayoutProblem",
    "cable_toml",
    "optimise_layout",
]
