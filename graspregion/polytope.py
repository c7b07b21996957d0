"""Convex polytopes in finger-position space, from inequalities (paper eq. 22-23).

Half-spaces are written ``A_ub x <= b_ub``, one row per half-space (the convention of
``scipy.optimize.linprog``). A :class:`Polytope` is reduced from them in one of two ways (the
``reduction=`` keyword):

``"enumerate"`` (exact, no LP)
    Every vertex is the solution of ``n`` linearly independent inequalities that satisfies all of
    them, so the vertices are the feasible solutions of every nonsingular ``n``-subset; the
    polytope is empty when there are none; an inequality is irredundant when its active vertices
    span a facet.
``"lp"`` (the paper's LP method)
    One Chebyshev-centre LP decides emptiness and gives an interior point, one LP per inequality
    decides whether it is redundant, and the vertices are again the feasible solutions of ``n``
    active inequalities.

:func:`compute_polytope_vertices` is the plain "half-spaces to vertices" function.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from functools import cache, cached_property
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._combinations import all_combinations
from ._deprecation import renamed_keywords, warn_deprecated
from .exceptions import InvalidInput
from .solvers import solve_lp
from .tolerances import (
    IMPLICIT_RTOL,
    LENGTH_RTOL,
    LP_RTOL,
    SAME_DIRECTION_ATOL,
    SINGULAR_RTOL,
    VERTEX_RTOL,
    ZERO_ROW_RTOL,
)

__all__ = [
    "ENUMERATION_LIMIT",
    "REDUCTIONS",
    "BoxVertices",
    "Polytope",
    "affine_dimensions",
    "box_vertices",
    "compute_polytope_vertices",
    "distinct_box_vertices",
    "polytope_from_halfspaces",
    "same_points",
    "vertices_of",
]


@dataclass(frozen=True, eq=False)
class Polytope:
    """A non-empty bounded convex polytope ``{x : A_ub x <= b_ub}``.

    Attributes
    ----------
    A_ub, b_ub
        The *reduced* H-representation: irredundant inequalities, each row of ``A_ub`` of unit
        length (so ``b_ub - A_ub x`` is the distance to each facet's hyperplane). An implicit
        equality appears as a pair of opposite rows. A row is dropped when it is redundant to
        within the tolerances, so near a corner these rows alone may accept points up to about
        ``LP_RTOL * scale`` outside the defining ones: test membership with :meth:`contains`,
        or use :attr:`defining_A_ub` and :attr:`defining_b_ub`.
    vertices
        ``(k, n)`` vertices.
    interior_point
        A point of the relative interior: the Chebyshev centre when the polytope is
        full-dimensional (LP reduction), else the mean of the vertices.
    scale
        The length scale of the tolerances: membership within ``LENGTH_RTOL * scale``, vertex
        tests within ``VERTEX_RTOL * scale``.
    defining_A_ub, defining_b_ub
        Every inequality the polytope was built from (unit rows, zero rows and exact duplicates
        dropped): the full H-representation, box rows included.
    """

    A_ub: NDArray[np.float64]
    b_ub: NDArray[np.float64]
    vertices: NDArray[np.float64]
    interior_point: NDArray[np.float64]
    scale: float = field(repr=False)
    defining_A_ub: NDArray[np.float64] = field(repr=False)
    defining_b_ub: NDArray[np.float64] = field(repr=False)

    @property
    def tol(self) -> float:
        """Absolute membership tolerance, ``LENGTH_RTOL * scale`` (length units)."""
        return LENGTH_RTOL * self.scale

    @property
    def A(self) -> NDArray[np.float64]:
        """Deprecated: :attr:`A_ub`."""
        warn_deprecated("Polytope.A is deprecated; use Polytope.A_ub (rows are half-spaces A_ub x <= b_ub)")
        return self.A_ub

    @property
    def b(self) -> NDArray[np.float64]:
        """Deprecated: :attr:`b_ub`."""
        warn_deprecated("Polytope.b is deprecated; use Polytope.b_ub (rows are half-spaces A_ub x <= b_ub)")
        return self.b_ub

    @property
    def ambient_dimension(self) -> int:
        """``n``, the dimension of the space the polytope lives in."""
        return int(self.vertices.shape[1])

    @cached_property
    def dim(self) -> int:
        """Affine dimension (``n`` when full-dimensional, 0 for a single point)."""
        return _affine_dimension(self.vertices, VERTEX_RTOL * self.scale)

    @cached_property
    def volume(self) -> float:
        """``n``-dimensional measure, exact (:func:`graspregion.volume.polytope_volumes`); 0 when lower-dimensional.

        Computed in units of :attr:`scale` from the defining inequalities within the vertices'
        bounding box: no convex-hull code, so flat polytopes are no failure.
        """
        if self.dim < self.ambient_dimension:
            return 0.0
        from .volume import polytope_volumes, scaled_volume

        low, high = self.vertices.min(axis=0), self.vertices.max(axis=0)
        rows = self.defining_A_ub
        offsets = (self.defining_b_ub - rows @ low) / self.scale
        units = polytope_volumes(rows[None], offsets[None], ((high - low) / self.scale)[None])[0]
        return scaled_volume(units, self.scale, self.ambient_dimension)

    def contains(self, points: ArrayLike) -> bool | NDArray[np.bool_]:
        """Whether every defining inequality holds within :attr:`tol`, for an ``(n,)`` point or ``(m, n)`` array."""
        x = np.asarray(points, dtype=float)
        inside = np.all(x @ self.defining_A_ub.T <= self.defining_b_ub + self.tol, axis=-1)
        return bool(inside) if x.ndim == 1 else inside

    def facet_vertices(self) -> list[NDArray[np.float64]]:
        """The vertices on each facet (each row of :attr:`A_ub`, in order), for a full-dimensional polytope.

        In 3-D each facet's vertices come in order around it (ready to draw as a polygon); in 2-D
        a facet is an edge and its two vertices come in order along it.
        """
        if self.dim != self.ambient_dimension:
            raise InvalidInput(f"facets are defined for a full-dimensional polytope; this one has dimension {self.dim}")
        tol = VERTEX_RTOL * self.scale
        faces = []
        for a, c in zip(self.A_ub, self.b_ub, strict=True):
            on = self.vertices[np.abs(self.vertices @ a - c) <= tol]
            faces.append(_cyclic_order(on) if len(on) > 2 else on)
        return faces

    def outline(self) -> NDArray[np.float64]:
        """The vertices of a 2-dimensional polytope (in any ambient dimension) in order around it.

        In the plane the order is counter-clockwise.
        """
        if self.dim != 2:
            raise InvalidInput(f"an outline is defined for a 2-dimensional polytope; this one has dimension {self.dim}")
        ordered = _cyclic_order(self.vertices)
        if self.ambient_dimension == 2 and _signed_area(ordered) < 0:
            ordered = ordered[::-1]
        return ordered


def _cyclic_order(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Points of a convex polygon lying in a plane (of any ambient space), in order around it."""
    centred = points - points.mean(axis=0)
    basis = np.linalg.svd(centred, full_matrices=False)[2][:2]
    planar = centred @ basis.T
    return points[np.argsort(np.arctan2(planar[:, 1], planar[:, 0]))]


def _signed_area(ring: NDArray[np.float64]) -> float:
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def compute_polytope_vertices(A_ub: ArrayLike, b_ub: ArrayLike) -> NDArray[np.float64]:
    """The vertices of the bounded polytope ``{x : A_ub x <= b_ub}``, exactly, without an LP.

    Every nonsingular ``n``-subset of the inequalities is solved, and the solutions that satisfy
    every inequality (within ``VERTEX_RTOL`` of the polytope's extent, measured as the largest
    ``|b_ub|`` of the unit rows) are the vertices, duplicates merged.

    Parameters
    ----------
    A_ub, b_ub
        ``(m, n)`` and ``(m,)``; the set must be bounded.

    Returns
    -------
    ``(k, n)`` vertices in lexicographic order, ``(0, n)`` when the set is empty.
    """
    A = np.atleast_2d(np.asarray(A_ub, dtype=float))
    b = np.asarray(b_ub, dtype=float).reshape(-1)
    if A.ndim != 2 or len(A) != len(b) or not np.isfinite(A).all() or not np.isfinite(b).all():
        raise InvalidInput(f"A_ub and b_ub must be finite (m, n) and (m,) arrays, got shapes {A.shape} and {b.shape}")
    scale = _data_scale(A, b)
    rows = _unit_rows(A, b, LENGTH_RTOL * scale)
    if rows is None:
        return np.zeros((0, A.shape[1]))
    unit_A, unit_b = rows
    if math.comb(len(unit_b), unit_A.shape[1]) > ENUMERATION_LIMIT * 50:
        raise InvalidInput(f"{len(unit_b)} inequalities in {unit_A.shape[1]} dimensions are too many to enumerate")
    return _vertices(unit_A, unit_b, unit_A, unit_b, VERTEX_RTOL * scale)


def vertices_of(A_ub: NDArray[np.float64], b_ub: NDArray[np.float64], scale: float) -> NDArray[np.float64]:
    """The vertices of ``{x : A_ub x <= b_ub}`` (unit rows) by enumeration, within ``VERTEX_RTOL * scale``."""
    return _vertices(A_ub, b_ub, A_ub, b_ub, VERTEX_RTOL * scale)


def _data_scale(A: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    """A length scale for tolerances from the data alone: the largest distance of a facet's plane from 0."""
    norms = np.linalg.norm(A, axis=1)
    usable = norms > 0
    if not usable.any():
        return 1.0
    extent = float(np.max(np.abs(b[usable]) / norms[usable]))
    return extent if extent > 0 else 1.0


@renamed_keywords(method="reduction", solver="lp_solver")
def polytope_from_halfspaces(
    A_ub: ArrayLike,
    b_ub: ArrayLike,
    *,
    scale: float | None = None,
    lp_solver: str | None = None,
    reduction: str = "lp",
) -> Polytope | None:
    """Reduce ``{x : A_ub x <= b_ub}`` to irredundant form and compute its vertices.

    The set must be bounded (graspregion always includes the edge box ``0 <= l <= L``).

    Parameters
    ----------
    A_ub, b_ub
        ``(m, n)`` and ``(m,)`` inequalities.
    scale
        The problem's length scale; tolerances are ``LENGTH_RTOL * scale`` for membership,
        ``VERTEX_RTOL * scale`` for vertices and ``LP_RTOL * scale`` for decisions read off LP
        optima. Default: the largest distance of a facet's plane from the origin.
    lp_solver
        cvxpy LP solver name for the ``"lp"`` reduction; default ``"clarabel"``.
    reduction
        ``"lp"`` (default, the reference) or ``"enumerate"``; see the module docstring. With
        ``"lp"`` the vertices come from every ``n``-subset of the rows when there are at most
        :data:`ENUMERATION_LIMIT` subsets (else from the irredundant ones), which keeps them exact
        where an LP decision within tolerance dropped a row that still meets the polytope (small
        mu). ``"enumerate"`` keeps, for a lower-dimensional polytope, its implicit equalities (the
        rows active at every vertex; possibly more than a minimal description needs) and its
        relative facets, and falls back to ``"lp"`` beyond :data:`ENUMERATION_LIMIT` subsets or
        where tolerances would decide which rows are facets.

    Returns
    -------
    The polytope, or None when it is empty.
    """
    if reduction not in REDUCTIONS:
        raise InvalidInput(f"reduction must be one of {', '.join(REDUCTIONS)}; got {reduction!r}")
    A = np.asarray(A_ub, dtype=float)
    b = np.asarray(b_ub, dtype=float)
    size = _data_scale(A, b) if scale is None else float(scale)
    rows = _unit_rows(A, b, LENGTH_RTOL * size)
    if rows is None:
        return None
    unit_A, unit_b = _distinct_rows(*rows)
    if reduction == "enumerate":
        result = _by_enumeration(unit_A, unit_b, size)
        if result is not _UNDECIDED:
            return result  # type: ignore[return-value]
    return _by_lp(unit_A, unit_b, size, lp_solver)


REDUCTIONS = ("lp", "enumerate")
#: Largest number of ``n``-subsets of inequalities the ``"enumerate"`` reduction will solve.
ENUMERATION_LIMIT = 20_000
_UNDECIDED = object()


def _unit_rows(
    A: NDArray[np.float64], b: NDArray[np.float64], tol: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """Rows scaled to unit normals, zero rows dropped; None when a zero row is infeasible."""
    norms = np.linalg.norm(A, axis=1)
    degenerate = norms <= ZERO_ROW_RTOL * max(float(norms.max(initial=0.0)), 1.0)
    if np.any(b[degenerate] < -tol):
        return None  # a row 0 . x <= negative number
    rows = np.flatnonzero(~degenerate)
    return A[rows] / norms[rows, None], b[rows] / norms[rows]


def _by_lp(
    unit_A: NDArray[np.float64], unit_b: NDArray[np.float64], scale: float, solver: str | None
) -> Polytope | None:
    n = unit_A.shape[1]
    lp_tol = LP_RTOL * scale
    # The LPs are solved in units of ``scale``, so that their data are of order 1 whatever the
    # object's size and the backends' absolute tolerances mean the same thing at every scale.
    scaled_b = unit_b / scale
    # Chebyshev centre with a free radius: always feasible, empty exactly when the radius < 0.
    cap = np.zeros((1, n + 1))
    cap[0, -1] = 1.0
    cheb = solve_lp(
        np.concatenate([np.zeros(n), [-1.0]]),
        np.vstack([np.hstack([unit_A, np.ones((len(unit_b), 1))]), cap]),
        np.concatenate([scaled_b, [1.0]]),
        solver=solver,
    )
    radius = -cheb.objective * scale
    if radius < -lp_tol:
        return None
    if radius < lp_tol:
        # Within tolerance of empty or flat: loosen every row by the shortfall and the LP
        # tolerance, so that the redundancy LPs below are feasible whatever the rounding; the
        # vertices are still those of the original rows.
        scaled_b = scaled_b + (max(0.0, -radius) + lp_tol) / scale

    # Redundancy: a row is redundant when the others already keep a . x <= b.
    irredundant = np.ones(len(unit_b), dtype=bool)
    for i in range(len(unit_b)):
        others = irredundant.copy()
        others[i] = False
        A_ub = np.vstack([unit_A[others], unit_A[i : i + 1]])
        b_ub = np.concatenate([scaled_b[others], [scaled_b[i] + 1.0]])
        highest = -solve_lp(-unit_A[i], A_ub, b_ub, solver=solver).objective * scale
        if highest <= unit_b[i] + lp_tol:
            irredundant[i] = False

    # Vertices from every row when that is affordable: then they are exact even where an LP
    # decision within tolerance dropped a row that still meets the polytope (small mu).
    source = np.ones(len(unit_b), dtype=bool) if math.comb(len(unit_b), n) <= ENUMERATION_LIMIT else irredundant
    vertices = _vertices(unit_A[source], unit_b[source], unit_A, unit_b, VERTEX_RTOL * scale)
    if not len(vertices):
        return None
    interior = cheb.x[:n] * scale if radius > lp_tol else vertices.mean(axis=0)
    return _polytope(unit_A[irredundant], unit_b[irredundant], vertices, interior, scale, unit_A, unit_b)


def _by_enumeration(unit_A: NDArray[np.float64], unit_b: NDArray[np.float64], scale: float) -> object:
    """The polytope, None when empty, or ``_UNDECIDED`` when there are too many subsets.

    Rows never active at a vertex are redundant. For a ``k``-dimensional polytope, the rows
    active at every vertex (its implicit equalities) cut out its affine hull, and of the others
    exactly those whose active vertices span a ``(k - 1)``-dimensional face (a facet, relative to
    the hull) are needed.
    """
    n = unit_A.shape[1]
    if math.comb(len(unit_b), n) > ENUMERATION_LIMIT:
        return _UNDECIDED
    vertex_tol = VERTEX_RTOL * scale
    vertices = _vertices(unit_A, unit_b, unit_A, unit_b, vertex_tol)
    if not len(vertices):
        return None
    dim = _affine_dimension(vertices, vertex_tol)
    slack = np.abs(unit_b[None, :] - vertices @ unit_A.T)  # (vertices, rows)
    active = slack <= vertex_tol
    # Vertices lie within VERTEX_RTOL of the affine hull, so an implicit equality can be up to
    # twice that from tight at some of them (IMPLICIT_RTOL).
    implicit = (slack <= IMPLICIT_RTOL * scale).all(axis=0) if dim < n else np.zeros(len(unit_b), dtype=bool)
    facets = np.array(
        [
            active[:, i].any() and not implicit[i] and _affine_dimension(vertices[active[:, i]], vertex_tol) == dim - 1
            for i in range(len(unit_b))
        ],
        dtype=bool,
    )
    kept = implicit | facets
    # The kept rows must cut out the same polytope: the same vertices. Near-degenerate slivers,
    # where tolerances decide, go to the LP reduction instead.
    again = _vertices(unit_A[kept], unit_b[kept], unit_A[kept], unit_b[kept], vertex_tol)
    if not same_points(again, vertices, vertex_tol):
        return _UNDECIDED
    return _polytope(unit_A[kept], unit_b[kept], vertices, vertices.mean(axis=0), scale, unit_A, unit_b)


def same_points(first: NDArray[np.float64], second: NDArray[np.float64], tol: float) -> bool:
    """Whether two point sets are the same within ``tol`` (infinity norm), each point matched."""
    if first.shape != second.shape:
        return False
    if not len(first):
        return True
    gaps = np.max(np.abs(first[:, None, :] - second[None, :, :]), axis=2)
    return bool(np.all(gaps.min(axis=1) <= tol) and np.all(gaps.min(axis=0) <= tol))


def _distinct_rows(
    unit_A: NDArray[np.float64], unit_b: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Drop rows that repeat an earlier row's direction, keeping the tighter of a pair, in the original order."""
    keep: list[int] = []
    for i in np.argsort(unit_b, kind="stable"):
        if not any(np.max(np.abs(unit_A[i] - unit_A[k])) <= SAME_DIRECTION_ATOL for k in keep):
            keep.append(int(i))
    order = sorted(keep)
    return unit_A[order], unit_b[order]


def _polytope(
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    vertices: NDArray[np.float64],
    interior: ArrayLike,
    scale: float,
    defining_A: NDArray[np.float64],
    defining_b: NDArray[np.float64],
) -> Polytope:
    return Polytope(
        A_ub=_readonly(A),
        b_ub=_readonly(b),
        vertices=_readonly(vertices),
        interior_point=_readonly(np.asarray(interior, dtype=float)),
        scale=scale,
        defining_A_ub=_readonly(defining_A),
        defining_b_ub=_readonly(defining_b),
    )


def _vertices(
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    A_all: NDArray[np.float64],
    b_all: NDArray[np.float64],
    tol: float,
) -> NDArray[np.float64]:
    """Solutions of every nonsingular ``n``-subset of ``A x = b`` that satisfy ``A_all x <= b_all + tol``.

    Solutions closer than ``tol`` are merged.
    """
    m, n = A.shape
    if m < n:
        return np.zeros((0, n))
    subsets = _subsets(m, n)
    systems = A[subsets]  # (s, n, n)
    rhs = b[subsets]
    # Reject near-singular systems by their condition, not by a failed solve.
    singular = np.linalg.svd(systems, compute_uv=False)
    regular = singular[:, -1] > SINGULAR_RTOL * singular[:, 0]
    points = np.asarray(np.linalg.solve(systems[regular], rhs[regular][..., None])[..., 0], dtype=np.float64)
    feasible = np.all(points @ A_all.T <= b_all + tol, axis=1)
    return _unique_points(points[feasible], tol)


@cache
def _subsets(m: int, n: int) -> NDArray[np.intp]:
    subsets = all_combinations(0, m, n)
    subsets.setflags(write=False)  # shared by every caller, on every thread
    return subsets


def _unique_points(points: NDArray[np.float64], tol: float) -> NDArray[np.float64]:
    """Merge points closer than ``tol`` (infinity norm), keeping the first of each cluster.

    In lexicographic order, a point is kept unless a kept point before it is within ``tol``.
    Sorted by the first coordinate, those can only lie in a window ``x - tol <= x_j``, so only
    the points with an earlier one in their window (the duplicates, few) are looked at.
    """
    if len(points) == 0:
        return points.reshape(0, points.shape[-1]) + 0.0
    ordered = points[np.lexsort(points.T[::-1])]
    first = np.searchsorted(ordered[:, 0], ordered[:, 0] - tol, side="left")
    kept = np.ones(len(ordered), dtype=bool)
    for i in np.flatnonzero(first < np.arange(len(ordered))).tolist():
        window = slice(int(first[i]), i)
        near = np.max(np.abs(ordered[window] - ordered[i]), axis=1) <= tol
        kept[i] = not bool(np.any(near & kept[window]))
    return ordered[kept] + 0.0  # no negative zeros


def _affine_dimension(vertices: NDArray[np.float64], tol: float) -> int:
    """Dimension of the points' affine hull, to within ``tol``: -1 for no points, 0 for one.

    The smallest ``k`` such that every point lies within ``tol`` of the best-fitting
    ``k``-dimensional affine subspace (the span of the leading singular directions).
    """
    if len(vertices) <= 1:
        return len(vertices) - 1
    centred = vertices - vertices.mean(axis=0)
    directions = np.linalg.svd(centred, full_matrices=False)[2]
    for k in range(len(directions) + 1):
        residual = centred - (centred @ directions[:k].T) @ directions[:k]
        if np.max(np.abs(residual)) <= tol:
            return k
    return vertices.shape[1]


# ------------------------------------------------------------------ batched, in a box
# Many small polytopes {y in [0, L] : a_j . y <= c_j} at once, in units of the object's size:
# the kernel behind the failing sets' volumes (graspregion.volume) and the regions' pieces.


@cache
def box_systems(
    n: int, h: int
) -> tuple[tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.float64], NDArray[np.intp]], ...]:
    """Index tables of the vertex systems, one entry per number ``k`` of free coordinates.

    Each is ``(free (T, k), fixed (T, n - k), at_top (T, n - k) in {0., 1.}, rows (T, k))``.
    """
    tables = []
    for k in range(0, min(n, h) + 1):
        free_sets = list(itertools.combinations(range(n), k))
        row_sets = list(itertools.combinations(range(h), k))
        patterns = list(itertools.product((0.0, 1.0), repeat=n - k))
        free, fixed, top, rows = [], [], [], []
        for F in free_sets:
            others = [i for i in range(n) if i not in F]
            for pattern in patterns:
                for R in row_sets:
                    free.append(F)
                    fixed.append(others)
                    top.append(pattern)
                    rows.append(R)
        T = len(free)
        entry = (
            np.array(free, dtype=np.intp).reshape(T, k),
            np.array(fixed, dtype=np.intp).reshape(T, n - k),
            np.array(top, dtype=float).reshape(T, n - k),
            np.array(rows, dtype=np.intp).reshape(T, k),
        )
        for array in entry:
            array.setflags(write=False)
        tables.append(entry)
    return tuple(tables)


def solve_small(M: NDArray[np.float64], r: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Solve ``M x = r`` for stacks of ``k x k`` systems; also whether each is regular.

    Rows of ``M`` have length at most 1 (parts of unit rows), so ``|det M| <= 1``; a system is
    singular when ``|det M| <= SINGULAR_RTOL``, and its solution is garbage (discard it).
    """
    x, regular, _ = solve_small_det(M, r, SINGULAR_RTOL)
    return x, regular


def solve_small_det(
    M: NDArray[np.float64], r: NDArray[np.float64], singular: float | NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.bool_], NDArray[np.float64]]:
    """Solve ``M x = r`` for stacks of ``k x k`` systems, regular when ``|det M| > singular``.

    ``singular`` is a scalar or an array broadcasting to the stack: every system the caller
    counts as regular must be solved, however small its determinant (a solution scaled by
    ``det M`` instead, as a fixed threshold here would give, is a point anywhere). Returns the
    solutions (garbage where singular), which are regular, and the determinants.
    """
    k = M.shape[-1]
    if k == 1:
        det = M[..., 0, 0]
        regular = np.abs(det) > singular
        with np.errstate(divide="ignore", invalid="ignore"):
            x = r / np.where(regular, det, 1.0)[..., None]
        return x, regular, det
    if k == 2:
        m00, m01, m10, m11 = M[..., 0, 0], M[..., 0, 1], M[..., 1, 0], M[..., 1, 1]
        det = m00 * m11 - m01 * m10
        regular = np.abs(det) > singular
        inv = 1.0 / np.where(regular, det, 1.0)
        r0, r1 = r[..., 0], r[..., 1]
        x = np.stack([(r0 * m11 - m01 * r1) * inv, (m00 * r1 - r0 * m10) * inv], axis=-1)
        return x, regular, det
    if k == 3:
        c00 = M[..., 1, 1] * M[..., 2, 2] - M[..., 1, 2] * M[..., 2, 1]
        c01 = M[..., 1, 2] * M[..., 2, 0] - M[..., 1, 0] * M[..., 2, 2]
        c02 = M[..., 1, 0] * M[..., 2, 1] - M[..., 1, 1] * M[..., 2, 0]
        det = M[..., 0, 0] * c00 + M[..., 0, 1] * c01 + M[..., 0, 2] * c02
        regular = np.abs(det) > singular
        c10 = M[..., 0, 2] * M[..., 2, 1] - M[..., 0, 1] * M[..., 2, 2]
        c11 = M[..., 0, 0] * M[..., 2, 2] - M[..., 0, 2] * M[..., 2, 0]
        c12 = M[..., 0, 1] * M[..., 2, 0] - M[..., 0, 0] * M[..., 2, 1]
        c20 = M[..., 0, 1] * M[..., 1, 2] - M[..., 0, 2] * M[..., 1, 1]
        c21 = M[..., 0, 2] * M[..., 1, 0] - M[..., 0, 0] * M[..., 1, 2]
        c22 = M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] * M[..., 1, 0]
        inv = 1.0 / np.where(regular, det, 1.0)
        r0, r1, r2 = r[..., 0], r[..., 1], r[..., 2]
        x = np.stack(
            [
                (c00 * r0 + c10 * r1 + c20 * r2) * inv,
                (c01 * r0 + c11 * r1 + c21 * r2) * inv,
                (c02 * r0 + c12 * r1 + c22 * r2) * inv,
            ],
            axis=-1,
        )
        return x, regular, det
    det = np.linalg.det(M)
    regular = np.abs(det) > singular
    safe = np.where(regular[..., None, None], M, np.eye(k))
    return np.asarray(np.linalg.solve(safe, r[..., None])[..., 0], dtype=np.float64), regular, det


def box_vertices(
    a: NDArray[np.float64], c: NDArray[np.float64], L: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.intp]]:
    """Vertex solutions of ``{y in [0, L] : a_j . y <= c_j}`` for ``N`` polytopes of ``h`` rows, batched.

    Everything is in units of the object's size. A vertex lies on ``n`` independent
    constraints, and a coordinate can be held at ``0`` or at ``L_i`` but not both, so the
    systems are: a set of ``k`` free coordinates, ``0`` or ``L_i`` for each other one, and ``k``
    of the ``h`` rows (:func:`box_systems`; fewer than the ``C(h + 2n, n)`` subsets of all rows).
    Returns the regular solutions that meet every constraint within ``VERTEX_RTOL``
    (``(Q, n)``, clipped to the box), and their polytope (``(Q,)``). A vertex where more than
    ``n`` constraints meet comes once per system through it.
    """
    N, h, n = a.shape
    at = a.transpose(0, 2, 1)
    points, owners = [], []
    for free, fixed, top, rows in box_systems(n, h):
        T, k = free.shape
        values = top[None] * L[:, fixed]  # (N, T, n - k)
        y = np.empty((N, T, n))
        t_index = np.arange(T)[:, None]
        y[:, t_index, fixed] = values
        if k == 0:
            ok = np.ones((N, T), dtype=bool)
        else:
            M = a[:, rows[:, :, None], free[:, None, :]]  # (N, T, k, k)
            fixed_part = a[:, rows[:, :, None], fixed[:, None, :]]  # (N, T, k, n - k)
            rhs = c[:, rows] - np.einsum("ntkf,ntf->ntk", fixed_part, values)
            x, ok = solve_small(M, rhs)
            ok &= np.all((x >= -VERTEX_RTOL) & (x <= L[:, free] + VERTEX_RTOL), axis=2)
            y[:, t_index, free] = x
        ok &= np.all(np.matmul(y, at) <= c[:, None, :] + VERTEX_RTOL, axis=2)
        owner, system = np.nonzero(ok)
        points.append(y[owner, system])
        owners.append(owner)
    X = np.concatenate(points)
    owner = np.concatenate(owners)
    return np.clip(X, 0.0, L[owner]), owner


class BoxVertices(NamedTuple):
    """Distinct vertices of ``N`` polytopes, stored flat, polytope by polytope.

    ``X`` ``(G, n)`` coordinates; ``owner`` ``(G,)`` polytope; ``first``/``counts`` ``(N,)``
    where each polytope's vertices start and how many; ``slot`` ``(G,)`` index within its
    polytope; ``active`` ``(G, m)`` the constraints each lies on (``y_i >= 0``, ``y_i <= L_i``,
    then the rows).
    """

    X: NDArray[np.float64]
    owner: NDArray[np.intp]
    first: NDArray[np.intp]
    counts: NDArray[np.intp]
    slot: NDArray[np.intp]
    active: NDArray[np.bool_]


def distinct_box_vertices(
    X: NDArray[np.float64],
    owner: NDArray[np.intp],
    a: NDArray[np.float64],
    c: NDArray[np.float64],
    L: NDArray[np.float64],
) -> BoxVertices:
    """Merge repeated solutions (within ``VERTEX_RTOL``, infinity norm) and find each vertex's constraints.

    Solutions are sorted by polytope and by coordinates rounded to 1e-10 (size units), so that
    repeats of one vertex (which differ by rounding only) are neighbours; a merged vertex lies
    on every constraint any of its repeats lies on. A repeat whose rounded coordinates straddle a
    grid line is not a neighbour of its twin: those few are merged by :func:`_close_repeats`.
    """
    N, h, n = a.shape
    keys = np.round(X * 1e10)
    order = np.lexsort(tuple(keys[:, i] for i in range(n - 1, -1, -1)) + (owner,))
    X, owner = X[order], owner[order]
    repeat = np.zeros(len(X), dtype=bool)
    if len(X) > 1:
        repeat[1:] = (owner[1:] == owner[:-1]) & (np.max(np.abs(X[1:] - X[:-1]), axis=1) <= VERTEX_RTOL)
    rows = a[owner]  # (Q, h, n)
    slack = np.concatenate([X, L[owner] - X, c[owner] - np.einsum("qd,qhd->qh", X, rows)], axis=1)
    active = slack <= VERTEX_RTOL
    starts = np.flatnonzero(~repeat)
    if len(starts):
        active = np.logical_or.reduceat(active, starts, axis=0)
    X, owner = X[starts], owner[starts]
    twin = _close_repeats(X, owner, VERTEX_RTOL)
    again = np.flatnonzero(twin >= 0)
    if len(again):
        np.logical_or.at(active, twin[again], active[again])
        kept = twin < 0
        X, owner, active = X[kept], owner[kept], active[kept]
    count = np.bincount(owner, minlength=N).astype(np.intp)
    first = (np.cumsum(count) - count).astype(np.intp)
    slot = np.arange(len(X)) - first[owner]
    return BoxVertices(X, owner, first, count, slot, active)


def _close_repeats(X: NDArray[np.float64], owner: NDArray[np.intp], tol: float) -> NDArray[np.intp]:
    """``(Q,)``: for each point, the earlier point of its polytope it repeats (within ``tol``, max norm), or -1.

    ``owner`` is sorted. A point repeats the first kept point before it within ``tol``; points
    that repeat nothing are kept, so a chain of points each within ``tol`` of the next keeps every
    other one, as a merge in order would. Pairwise within each polytope, in blocks of bounded size.
    """
    twin = np.full(len(X), -1, dtype=np.intp)
    if len(X) < 2:
        return twin
    counts = np.bincount(owner)
    first = np.cumsum(counts) - counts
    V = int(counts.max())
    slot = np.arange(len(X)) - first[owner]
    padded = np.full((len(counts), V, X.shape[1]), np.nan)
    padded[owner, slot] = X
    earlier = np.tri(V, k=-1, dtype=bool)
    block = max(1, (1 << 22) // (V * V))
    for start in range(0, len(counts), block):
        part = padded[start : start + block]
        gaps = np.zeros((len(part), V, V))
        for coordinate in np.moveaxis(part, 2, 0):
            np.maximum(gaps, np.abs(coordinate[:, :, None] - coordinate[:, None, :]), out=gaps)
        near = (gaps <= tol) & earlier  # NaN gaps (padding) compare False
        for p in (start + np.flatnonzero(near.any(axis=(1, 2)))).tolist():
            kept: list[int] = []
            for v in range(int(counts[p])):
                repeated = [w for w in kept if near[p - start, v, w]]
                if repeated:
                    twin[first[p] + v] = first[p] + repeated[0]
                else:
                    kept.append(v)
    return twin


def affine_dimensions(points: NDArray[np.float64], member: NDArray[np.bool_], tol: float) -> NDArray[np.intp]:
    """Affine dimension of each masked point set (``(B, V, n)``, ``(B, V)``), batched.

    The smallest ``k`` such that every member lies within ``tol`` of the best-fitting
    ``k``-dimensional affine subspace (as :attr:`Polytope.dim`); -1 for no point.
    """
    B, V, n = points.shape
    size = member.sum(axis=1)
    mean = np.sum(np.where(member[..., None], points, 0.0), axis=1) / np.maximum(size, 1)[:, None]
    centred = np.where(member[..., None], points - mean[:, None, :], 0.0)
    if V < n:
        centred = np.concatenate([centred, np.zeros((B, n - V, n))], axis=1)
    directions = np.linalg.svd(centred, full_matrices=False)[2]  # (B, n, n)
    dims = np.full(B, n, dtype=np.intp)
    found = np.zeros(B, dtype=bool)
    for k in range(n + 1):
        basis = directions[:, :k, :]
        residual = centred - np.einsum("bvk,bkd->bvd", np.einsum("bvd,bkd->bvk", centred, basis), basis)
        fits = np.max(np.abs(residual), axis=(1, 2)) <= tol
        dims = np.where(fits & ~found, k, dims)
        found |= fits
    return np.where(size <= 1, size - 1, dims)


def _readonly(array: ArrayLike) -> NDArray[np.float64]:
    result = np.array(array, dtype=float)
    result.setflags(write=False)
    return result


def __getattr__(name: str) -> object:
    if name == "POLYTOPE_METHODS":
        warn_deprecated("graspregion.polytope.POLYTOPE_METHODS is deprecated; use graspregion.polytope.REDUCTIONS")
        return REDUCTIONS
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
