"""The worked example of the paper's Section 6: a quadrilateral held with mu = 0.5."""

from __future__ import annotations

from .polygon import Polygon

__all__ = ["PAPER_MU", "PAPER_VERTICES", "paper_polygon"]

#: Vertices r_o1 .. r_o4 of Fig. 4, counter-clockwise. The paper's edge k is edge k - 1 here.
PAPER_VERTICES = ((2.0, 7.0), (2.0, 2.0), (13.0, 2.0), (8.0, 7.0))
#: Friction coefficient of Section 6.
PAPER_MU = 0.5


def paper_polygon() -> Polygon:
    """The object of the paper's Fig. 4."""
    return Polygon(PAPER_VERTICES)
