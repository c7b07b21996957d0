"""Every numerical tolerance graspregion uses, in one place.

Lengths are compared relative to the object's size ``s`` (:attr:`Polygon.size`: the largest
distance from the vertices' mean to a vertex), so that scaling, rotating or translating the
object gives the same answers. Friction-cone directions are unit vectors, so tolerances on them
are absolute. Forces are compared relative to the largest force, wrench or minimum normal force
involved. Dimensionless thresholds of the linear algebra are relative to the largest entry of
what they compare.

:data:`TOLERANCES` lists every constant with what it is relative to and what it decides; the
documentation's table is generated from it, so the two cannot drift.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "EPSILON_TABLE_RTOL",
    "FARKAS_RECESSION_RTOL",
    "FARKAS_GAP_FLOOR",
    "ACTIVE_SET_SINGULAR_RTOL",
    "ACTIVE_SET_DEPENDENT_RTOL",
    "ACTIVE_SET_ADD_RTOL",
    "REFINE_CONDITION",
    "CONDITION_MAX",
    "EXACT_SYSTEMS_MAX",
    "INCIDENCE_CLEAR_RTOL",
    "INCIDENCE_TIGHT_RTOL",
    "NARROW_SINE",
    "FACET_SINE",
    "CLIP_PUSH_RTOL",
    "CLIP_CONDITION_MAX",
    "CLIP_TYPE_CHANGE_MAX",
    "LAWRENCE_ERROR_RTOL",
    "IMPLIED_UNIT_RTOL",
    "HEIGHT_RTOL",
    "IMPLIED_RTOL",
    "CLOSURE_MARGIN_RTOL",
    "DIRECTION_TOL",
    "DISPLAY_RTOL",
    "EDGE_CONTAINS_RTOL",
    "EDGE_CROSSING_SINE",
    "EDGE_DECIDED_RTOL",
    "EDGE_DEPENDENT_SINE",
    "EDGE_LINE_SINE",
    "EDGE_PERTURBATION_SURE",
    "EDGE_PERTURBATION_ZERO",
    "EDGE_RTOL",
    "FLAT_RTOL",
    "FORCE_RTOL",
    "NORMAL_SNAP_RTOL",
    "GENERATOR_ATOL",
    "IMPLICIT_RTOL",
    "KKT_RTOL",
    "LENGTH_RTOL",
    "LP_RTOL",
    "MU_MAX",
    "POLISH_ACTIVE_RTOL",
    "RANK_RTOL",
    "ROUNDING_ATOL",
    "SAME_DIRECTION_ATOL",
    "SCREEN_TOL",
    "SIGN_RTOL",
    "SINGULAR_RTOL",
    "SYSTEM_CUT_RTOL",
    "TIE_RTOL",
    "TOLERANCES",
    "Tolerance",
    "VERTEX_RTOL",
    "VOLUME_ZERO_RTOL",
    "ZERO_ROW_RTOL",
]

LENGTH_RTOL = 1e-9
EDGE_RTOL = 1e-9
VERTEX_RTOL = 1e-8
IMPLICIT_RTOL = 3e-8
CLOSURE_MARGIN_RTOL = 1e-8
DIRECTION_TOL = 1e-9
SCREEN_TOL = 1e-7
LP_RTOL = 1e-7
FORCE_RTOL = 1e-6
NORMAL_SNAP_RTOL = 1e-12
MU_MAX = 1e6
FLAT_RTOL = 1e-4
DISPLAY_RTOL = 1e-5
EPSILON_TABLE_RTOL = 1e-2

IMPLIED_RTOL = 1e-12
HEIGHT_RTOL = 1e-6
INCIDENCE_CLEAR_RTOL = 1e-9
INCIDENCE_TIGHT_RTOL = 1e-12
NARROW_SINE = 1e-4
FACET_SINE = 1e-3
EDGE_DEPENDENT_SINE = 1e-13
EDGE_LINE_SINE = 1e-5
EDGE_CROSSING_SINE = 1e-6
EDGE_CONTAINS_RTOL = 1e-12
EDGE_DECIDED_RTOL = 1e-9
EDGE_PERTURBATION_ZERO = 1e-9
EDGE_PERTURBATION_SURE = 1e-6
CLIP_PUSH_RTOL = 1e-11
CLIP_CONDITION_MAX = 1e5
CLIP_TYPE_CHANGE_MAX = 1e-7
LAWRENCE_ERROR_RTOL = 1e-13
IMPLIED_UNIT_RTOL = 1e-12
CONDITION_MAX = 1e10
EXACT_SYSTEMS_MAX = 1e6
SYSTEM_CUT_RTOL = 1e-12
REFINE_CONDITION = 100.0

ACTIVE_SET_ADD_RTOL = 1e-13
ACTIVE_SET_DEPENDENT_RTOL = 1e-14
ACTIVE_SET_SINGULAR_RTOL = 1e-14
FARKAS_RECESSION_RTOL = 1e-12
FARKAS_GAP_FLOOR = 1e-12

SAME_DIRECTION_ATOL = 1e-12
SINGULAR_RTOL = 1e-10
ZERO_ROW_RTOL = 1e-14
GENERATOR_ATOL = 1e-9
POLISH_ACTIVE_RTOL = 1e-6
KKT_RTOL = 1e-9
VOLUME_ZERO_RTOL = 1e-12
RANK_RTOL = 1e-9
SIGN_RTOL = 1e-12
TIE_RTOL = 1e-12
ROUNDING_ATOL = 1e-15


@dataclass(frozen=True)
class Tolerance:
    """One tolerance: its name, value, what it is relative to, and what it decides."""

    name: str
    value: float
    relative_to: str
    meaning: str


_SIZE = "object size s"

#: Every tolerance, in the order of the documentation's table.
TOLERANCES: tuple[Tolerance, ...] = (
    Tolerance(
        "LENGTH_RTOL",
        LENGTH_RTOL,
        _SIZE,
        "two positions closer than this are equal; a placement within it of a boundary hyperplane or of "
        "the edge box counts as on it (the region is closed); edge ends within it are clipped",
    ),
    Tolerance("EDGE_RTOL", EDGE_RTOL, _SIZE, "an edge shorter than this is a zero-length edge (a repeated vertex)"),
    Tolerance(
        "VERTEX_RTOL",
        VERTEX_RTOL,
        _SIZE,
        "a solution of n active inequalities that satisfies every inequality within this is a vertex; "
        "vertices closer than it are one; an inequality within it of tight at a vertex is active there; "
        "vertices within it of a box face are put on the face",
    ),
    Tolerance(
        "IMPLICIT_RTOL",
        IMPLICIT_RTOL,
        _SIZE,
        "an inequality within this of tight at every vertex of a lower-dimensional polytope is one of its "
        "implicit equalities (vertices lie within VERTEX_RTOL of the affine hull, so up to twice that off)",
    ),
    Tolerance(
        "CLOSURE_MARGIN_RTOL",
        CLOSURE_MARGIN_RTOL,
        _SIZE,
        "independent boxes in force closure keep this distance from every boundary hyperplane, strictly "
        "beyond the membership tolerance LENGTH_RTOL",
    ),
    Tolerance(
        "DIRECTION_TOL",
        DIRECTION_TOL,
        "unit directions",
        "two unit directions whose cross product is below this are parallel (or antipodal); a positive "
        "combination of unit directions shorter than this (infinity norm) is zero",
    ),
    Tolerance(
        "SCREEN_TOL",
        SCREEN_TOL,
        "unit directions",
        "force screening accepts a combination when the origin is within this (infinity norm) of the "
        "convex hull of its friction-edge directions; looser than DIRECTION_TOL because the LP method "
        "reads it off an LP optimum, accurate to about 1e-8",
    ),
    Tolerance(
        "LP_RTOL",
        LP_RTOL,
        _SIZE,
        "decisions read off an LP optimum (emptiness, redundancy, force closure) treat slacks below this "
        "as zero; an LP answer whose primal residual, dual residual or duality gap exceeds it (relative to "
        "the data) is refused",
    ),
    Tolerance(
        "FORCE_RTOL",
        FORCE_RTOL,
        "largest force, wrench or min_normal",
        "force residuals (equilibrium, friction, minimum normal force) and KKT residuals of the force QP "
        "must be below this",
    ),
    Tolerance(
        "NORMAL_SNAP_RTOL",
        NORMAL_SNAP_RTOL,
        "largest force, wrench or min_normal",
        "a backend's normal force short of min_normal by at most this (rounding) is raised to min_normal; "
        "by more, the answer is not accepted: checked on its own, because a min_normal far below the load "
        "would hide within FORCE_RTOL of the load",
    ),
    Tolerance(
        "MU_MAX",
        MU_MAX,
        "(a bound on mu)",
        "larger friction coefficients are refused: the cones would be half-planes to within 1e-6 rad and "
        "which forces balance would be decided by rounding",
    ),
    Tolerance(
        "FLAT_RTOL",
        FLAT_RTOL,
        _SIZE,
        "a pair of span vectors whose widest independent box is thinner than this is scored by that box, "
        "not by a log-volume solve (interior-point backends are inaccurate there)",
    ),
    Tolerance(
        "DISPLAY_RTOL",
        DISPLAY_RTOL,
        _SIZE,
        "the command line rounds printed box corners to this, so that a corner 2e-8 from an edge's end "
        "prints as the end",
    ),
    Tolerance(
        "EPSILON_TABLE_RTOL",
        EPSILON_TABLE_RTOL,
        "the best epsilon",
        "the epsilon column of Analysis.table (and analyze --sort epsilon) is certified to within this, "
        "relative: one coarse branch-and-bound search per candidate in force closure",
    ),
    Tolerance(
        "IMPLIED_RTOL",
        IMPLIED_RTOL,
        _SIZE,
        "a row of a failing set is dropped as implied by another when its largest value over the box and "
        "that row is below its offset by more than this (graspregion.volume)",
    ),
    Tolerance(
        "HEIGHT_RTOL",
        HEIGHT_RTOL,
        _SIZE,
        "when slicing a failing set, a system solution within this of every constraint counts as a possible "
        "vertex height; an extra breakpoint costs time, never accuracy",
    ),
    Tolerance(
        "INCIDENCE_CLEAR_RTOL",
        INCIDENCE_CLEAR_RTOL,
        _SIZE,
        "in the volume triangulation (4 or more fingers), a possible vertex farther than this from a constraint "
        "(other than its system's own) is off it, on the side of its float slack",
    ),
    Tolerance(
        "INCIDENCE_TIGHT_RTOL",
        INCIDENCE_TIGHT_RTOL,
        _SIZE,
        "in the volume triangulation, a possible vertex within this of a constraint of a wide failing set is on it "
        "(rounding splits a vertex of the unrounded data into a cluster ~1e-16 wide, one vertex again); in a "
        "narrow one, or beyond this, the slack is decided in rational arithmetic",
    ),
    Tolerance(
        "NARROW_SINE",
        NARROW_SINE,
        "(a sine)",
        "a failing set with two constraint normals at a sine below this is narrow: there distinct vertices lie "
        "~1e-16 off each other's constraints (small mu), and every slack below INCIDENCE_CLEAR_RTOL is decided "
        "in rational arithmetic",
    ),
    Tolerance(
        "FACET_SINE",
        FACET_SINE,
        "(a sine)",
        "a 3-D failing set (3 fingers, or 4 with one coordinate unused) whose rows, in unit-cube coordinates, are "
        "all at a sine of at least this is measured by the facet formula, whose rounding grows like 4e-17 / sine "
        "(measured against rational arithmetic: below 1e-13 of the box); the others are sliced, after every "
        "pair's implication test",
    ),
    Tolerance(
        "EDGE_DEPENDENT_SINE",
        EDGE_DEPENDENT_SINE,
        "(a 3-volume of unit normals)",
        "4-D failing sets by the edge formula: three constraints whose unit normals span at most this 3-volume "
        "meet in no line (dependent; under the perturbation of the offsets, not at all)",
    ),
    Tolerance(
        "EDGE_LINE_SINE",
        EDGE_LINE_SINE,
        "(a 3-volume of unit normals)",
        "edge formula: a line of three constraints whose normals span less than this (and more than "
        "EDGE_DEPENDENT_SINE) is too ill-conditioned to place: its set is enumerated instead",
    ),
    Tolerance(
        "EDGE_CROSSING_SINE",
        EDGE_CROSSING_SINE,
        "(a 4-volume of unit normals)",
        "edge formula: a constraint crossing a line with the four normals spanning at least this bounds it in "
        "floating point (the crossing moves by about 1e-16 / this); below, it must contain the line, miss it, or "
        "the set is enumerated",
    ),
    Tolerance(
        "EDGE_CONTAINS_RTOL",
        EDGE_CONTAINS_RTOL,
        "(unit-cube coordinates, times the 3-volume)",
        "edge formula: a constraint whose 4-volume with a line's three and whose consistency determinant are "
        "both within this contains the line; a symbolic perturbation of the offsets then decides whether it "
        "keeps it, the same way from every line through that edge",
    ),
    Tolerance(
        "EDGE_DECIDED_RTOL",
        EDGE_DECIDED_RTOL,
        "(unit-cube coordinates, times the 3-volume)",
        "edge formula: a nearly parallel constraint whose consistency determinant with a line is beyond this, "
        "and which crosses it outside the cube, keeps or cuts off the whole line by the sign of its slack",
    ),
    Tolerance(
        "EDGE_PERTURBATION_ZERO",
        EDGE_PERTURBATION_ZERO,
        "(a coefficient of unit normals)",
        "edge formula: a coefficient of a containing constraint's normal in the line's three within this is a "
        "structural zero in the symbolic perturbation",
    ),
    Tolerance(
        "EDGE_PERTURBATION_SURE",
        EDGE_PERTURBATION_SURE,
        "(a coefficient of unit normals)",
        "edge formula: coefficients between EDGE_PERTURBATION_ZERO and this are neither zero nor sure: the set "
        "is enumerated instead",
    ),
    Tolerance(
        "CLIP_PUSH_RTOL",
        CLIP_PUSH_RTOL,
        "(unit-cube coordinates)",
        "one region's volume with 4 fingers: rows are pushed out by this times (1 + w_j), w_j distinct in [0, 1), "
        "so that degenerate vertices split before the cube is clipped; the volume is then evaluated back at the "
        "data (Lawrence's formula, a polynomial in the push)",
    ),
    Tolerance(
        "CLIP_CONDITION_MAX",
        CLIP_CONDITION_MAX,
        "(a norm of an inverse)",
        "largest ||A_v^-1||_F of a vertex system the clipping certificate accepts (beyond: the enumeration)",
    ),
    Tolerance(
        "CLIP_TYPE_CHANGE_MAX",
        CLIP_TYPE_CHANGE_MAX,
        "(unit-cube coordinates)",
        "largest condition times the move from the pushed to the data's vertex for which a change of the "
        "polytope's combinatorics between them is too small to matter; beyond it, checked",
    ),
    Tolerance(
        "LAWRENCE_ERROR_RTOL",
        LAWRENCE_ERROR_RTOL,
        "(a fraction of the box)",
        "largest first-order rounding bound of the Lawrence sum accepted for one region's 4-finger volume; "
        "a larger one tries other push weights, then the enumeration",
    ),
    Tolerance(
        "IMPLIED_UNIT_RTOL",
        IMPLIED_UNIT_RTOL,
        "(unit-cube coordinates)",
        "one region's volume: a row is implied by the pivot row when its maximum over the pivot's part of the "
        "unit cube is below its offset by this (IMPLIED_RTOL's counterpart, far above the maximum's rounding)",
    ),
    Tolerance(
        "CONDITION_MAX",
        CONDITION_MAX,
        "(a condition number)",
        "a vertex system better conditioned than this gives its vertex to about 1e-11 of the size; a worse one "
        "that may be a vertex is decided in rational arithmetic",
    ),
    Tolerance(
        "EXACT_SYSTEMS_MAX",
        EXACT_SYSTEMS_MAX,
        "(a count)",
        "most vertex systems of one block of failing sets whose doubtful decisions the volume triangulation "
        "makes in rational arithmetic (about 20 s); beyond it the sets with the most are sliced instead (exact too)",
    ),
    Tolerance(
        "SYSTEM_CUT_RTOL",
        SYSTEM_CUT_RTOL,
        _SIZE,
        "the volume triangulation solves a vertex system only when its face of the box meets every row's "
        "half-space and each of its rows cuts the face, both tested within this (rounding can only keep a system)",
    ),
    Tolerance(
        "REFINE_CONDITION",
        REFINE_CONDITION,
        "(a condition number)",
        "vertex systems worse conditioned than this are refined with double-double residuals",
    ),
    Tolerance(
        "ACTIVE_SET_ADD_RTOL",
        ACTIVE_SET_ADD_RTOL,
        "largest force, wrench or min_normal",
        "the exact force QP (graspregion.force_qp) adds a half-plane to its active set only when violated "
        "by more than this",
    ),
    Tolerance(
        "ACTIVE_SET_DEPENDENT_RTOL",
        ACTIVE_SET_DEPENDENT_RTOL,
        "unit normals",
        "a half-plane normal whose projection off the active set is shorter than this (squared) depends on it",
    ),
    Tolerance(
        "ACTIVE_SET_SINGULAR_RTOL",
        ACTIVE_SET_SINGULAR_RTOL,
        "(largest entry)^3",
        "a 3 x 3 face system whose determinant is below this is singular: the active set is degenerate",
    ),
    Tolerance(
        "FARKAS_RECESSION_RTOL",
        FARKAS_RECESSION_RTOL,
        "|y|_1",
        "a Farkas vector y proves that no forces hold the object when each finger's term is at most this and "
        "the gap exceeds FORCE_RTOL (of the load, or of the minimum normal force's part of it)",
    ),
    Tolerance(
        "FARKAS_GAP_FLOOR",
        FARKAS_GAP_FLOOR,
        "|y|_1 (load units)",
        "a Farkas gap decided relative to the minimum normal force's part must also exceed this, above rounding",
    ),
    Tolerance(
        "SAME_DIRECTION_ATOL",
        SAME_DIRECTION_ATOL,
        "unit rows",
        "unit inequality rows (or hyperplane normals) closer than this are the same direction; duplicates are merged",
    ),
    Tolerance(
        "SINGULAR_RTOL",
        SINGULAR_RTOL,
        "largest singular value",
        "an active set whose smallest singular value is below this fraction of its largest is singular (no vertex)",
    ),
    Tolerance("ZERO_ROW_RTOL", ZERO_ROW_RTOL, "longest row", "an inequality row shorter than this is a zero row"),
    Tolerance(
        "GENERATOR_ATOL",
        GENERATOR_ATOL,
        "unit generators",
        "unit force-cone generators closer than this are one; a generator within this of the cone of the "
        "others (NNLS) is redundant",
    ),
    Tolerance(
        "POLISH_ACTIVE_RTOL",
        POLISH_ACTIVE_RTOL,
        "largest force",
        "the QP polish treats constraints within this of binding as active",
    ),
    Tolerance(
        "KKT_RTOL",
        KKT_RTOL,
        "largest force",
        "the polished QP point is kept when stationarity and the multipliers' signs hold to this, and its "
        "constraints to 1e-3 of it",
    ),
    Tolerance(
        "VOLUME_ZERO_RTOL",
        VOLUME_ZERO_RTOL,
        "box volume",
        "a region volume below this fraction of the box volume is 0 (cancellation in box minus failing sets)",
    ),
    Tolerance(
        "RANK_RTOL",
        RANK_RTOL,
        "torque row",
        "primitive wrenches have rank 3 when the torque row's part orthogonal to the force rows is longer than this",
    ),
    Tolerance(
        "SIGN_RTOL",
        SIGN_RTOL,
        "largest |A| entry",
        "hyperplane coefficients within this of zero do not count against A's single sign (monotone "
        "boundary functions)",
    ),
    Tolerance(
        "TIE_RTOL",
        TIE_RTOL,
        "the values compared",
        "a candidate box must beat the best so far by more than this (relative) to replace it; box corners "
        "that cross by less than this (in units of the object's size) after a solve are rounding; in "
        "Region.pieces a slack within this of zero is rounding, and a piece with a slack between it and "
        "max(IMPLICIT_RTOL, (2 + 2n)(2 sqrt(n) VERTEX_RTOL + TIE_RTOL)) is reduced the slow way (SVD ranks)",
    ),
    Tolerance(
        "ROUNDING_ATOL",
        ROUNDING_ATOL,
        "dimensionless data of order 1",
        "guard against rounding in quick infeasibility tests and stopping rules of problems posed in units "
        "of the object's size",
    ),
)
