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

Dimensionless thresholds of the linear algebra, used internally:

=======================  ===========  ==========================================================
``SAME_DIRECTION_ATOL``  1e-12        unit inequality rows (or hyperplane normals) closer than
                                      this are the same direction (duplicates are merged).
``SINGULAR_RTOL``        1e-10        an active set whose smallest singular value is below this
                                      fraction of its largest is singular (no vertex).
``ZERO_ROW_RTOL``        1e-14        an inequality row shorter than this fraction of the
                                      longest is a zero row.
``GENERATOR_ATOL``       1e-9         unit force-cone generators closer than this are one; a
                                      generator within this of the cone of the others (NNLS) is
                                      redundant.
``POLISH_ACTIVE_RTOL``   1e-6         the QP polish treats constraints within this (relative to
                                      the forces) of binding as active ...
``KKT_RTOL``             1e-9         ... and keeps the polished point when stationarity and the
                                      multipliers' signs hold to this, and its constraints to
                                      ``1e-3 * KKT_RTOL``.
``VOLUME_ZERO_RTOL``     1e-12        a region volume below this fraction of the box volume is 0.
=======================  ===========  ==========================================================
"""

from __future__ import annotations

__all__ = [
    "DIRECTION_TOL",
    "EDGE_RTOL",
    "FORCE_RTOL",
    "GENERATOR_ATOL",
    "KKT_RTOL",
    "LENGTH_RTOL",
    "LP_RTOL",
    "MU_MAX",
    "POLISH_ACTIVE_RTOL",
    "SAME_DIRECTION_ATOL",
    "SCREEN_TOL",
    "SINGULAR_RTOL",
    "VOLUME_ZERO_RTOL",
    "ZERO_ROW_RTOL",
]

LENGTH_RTOL = 1e-9
EDGE_RTOL = 1e-9
DIRECTION_TOL = 1e-9
SCREEN_TOL = 1e-7
LP_RTOL = 1e-7
FORCE_RTOL = 1e-6
MU_MAX = 1e6

SAME_DIRECTION_ATOL = 1e-12
SINGULAR_RTOL = 1e-10
ZERO_ROW_RTOL = 1e-14
GENERATOR_ATOL = 1e-9
POLISH_ACTIVE_RTOL = 1e-6
KKT_RTOL = 1e-9
VOLUME_ZERO_RTOL = 1e-12
