"""Test polygons, as raw vertex lists (no ``graspregion``)."""

from __future__ import annotations

#: The paper's object (counter-clockwise), mu = 0.5 in the paper.
PAPER_VERTICES = [(2.0, 7.0), (2.0, 2.0), (13.0, 2.0), (8.0, 7.0)]
#: The paper's object with reversed (clockwise) vertex order.
PAPER_CW_VERTICES = PAPER_VERTICES[::-1]
#: An irregular convex pentagon (counter-clockwise).
CONVEX_PENTAGON = [(0.0, 0.0), (6.0, -1.0), (8.0, 3.0), (4.0, 6.0), (-1.0, 3.5)]
#: A simple nonconvex hexagon with a reflex vertex at (5, 3.5) (counter-clockwise).
NONCONVEX_HEXAGON = [(0.0, 0.0), (9.0, 1.0), (8.0, 6.0), (5.0, 3.5), (2.0, 6.0), (-0.5, 5.0)]
#: An axis-aligned 6 x 4 rectangle (counter-clockwise).
RECTANGLE = [(0.0, 0.0), (6.0, 0.0), (6.0, 4.0), (0.0, 4.0)]
