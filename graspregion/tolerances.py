"""Every numerical tolerance graspregion uses, in one place.

Lengths are compared relative to the object's size ``s`` (:attr:`Polygon.size`, the largest
distance from the polygon's area centroid to a vertex), so that scaling the object by any factor
gives the same answers. Friction-cone directions are unit vectors, so tolerances on them are
absolute. Forces are compared relative to the largest force involved.

=======================  ===========  ==========================================================
name                     value        meaning
=======================  ===========  ==========================================================
``LENGTH_RTOL``          1e-9         two positions closer than ``LENGTH_RTOL * s`` are equal; a
                                      placement within it of a boundary hyperplane or of the
                                      edge box counts as on it (the region is closed).
``EDGE_RTOL``            1e-9         an edge shorter than ``EDGE_RTOL * s`` is a zero-length
                                      edge (a repeated vertex).
``DIRECTION_TOL``        1e-9         two unit directions whose cross product is below this are
                                      parallel (or antipodal); a positive combination of unit
                                      directions shorter than this (infinity norm) is zero.
``SCREEN_TOL``           1e-7         force screening accepts a combination when the origin is
                                      within this (infinity norm) of the convex hull of its
                                      friction-edge directions. It is looser than
                                      ``DIRECTION_TOL`` because it is read off an LP solution,
                                      whose accuracy is about 1e-8.
``LP_RTOL``              1e-7         decisions read off an LP optimum (emptiness, redundancy)
                                      treat slacks below ``LP_RTOL * s`` as zero.
``FORCE_RTOL``           1e-6         force residuals (equilibrium, friction, minimum normal
                                      force) must be below ``FORCE_RTOL`` times the largest
                                      force, wrench or minimum normal force involved.
``MU_MAX``               1e6          larger friction coefficients are refused: the cones would
                                      be half-planes to within 1e-6 rad, and a cone's two edges
                                      nearly antipodal, so rounding would decide equilibrium.
=======================  ===========  ==========================================================
"""

from __future__ import annotations

__all__ = [
    "DIRECTION_TOL",
    "EDGE_RTOL",
    "FORCE_RTOL",
    "LENGTH_RTOL",
    "LP_RTOL",
    "MU_MAX",
    "SCREEN_TOL",
]

LENGTH_RTOL = 1e-9
EDGE_RTOL = 1e-9
DIRECTION_TOL = 1e-9
SCREEN_TOL = 1e-7
LP_RTOL = 1e-7
FORCE_RTOL = 1e-6
MU_MAX = 1e6
