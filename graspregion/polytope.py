"""Convex polytopes in finger-position space, from inequalities (paper eq. 22-23).

A :class:`Polytope` is built from ``A x <= b`` by LP calls: one Chebyshev-centre LP decides
emptiness and gives an interior point, and one LP per inequality decides whether it is redundant.
Its vertices are then computed exactly: each vertex is the solution of ``n`` linearly independent
active inequalities, and every such solution that satisfies all inequalities is a vertex.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache, cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._combinations import all_combinations
from .exceptions import InvalidInput
from .solvers import solve_lp
from .tolerances import LENGTH_RTOL, LP_RTOL, SAME_DIRECTION_ATOL, SINGULAR_RTOL, ZERO_ROW_RTOL

__all__ = ["ENUMERATION_LIMIT", "POLYTOPE_METHODS", "Polytope", "polytope_from_halfspaces"]


@dataclass(frozen=True, eq=False)
class Polytope:
    """A non-empty bounded convex polytope ``{x : A x <= b}``.

    Attributes
    ----------
    A, b
        Irredundant inequalities, each row of ``A`` of unit length (so ``b - A x`` is the
        distance to each facet's hyperplane). An implicit equality appears as a pair of opposite
        rows.
    vertices
        ``(k, n)`` vertices.
    interior_point
        A point of the relative interior: the Chebyshev centre when the polytope is
        full-dimensional, else the mean of the vertices.
    tol
        Absolute tolerance (length units) used for membership and vertex tests.
    """

    A: NDArray[np.float64]
    b: NDArray[np.float64]
    vertices: NDArray[np.float64]
    interior_point: NDArray[np.float64]
    tol: float = field(repr=False)

    @cached_property
    def dim(self) -> int:
        """Affine dimension (``n`` when full-dimensional, 0 for a single point)."""
        return _affine_dimension(self.vertices, self.tol)

    @cached_property
    def volume(self) -> float:
        """``n``-dimensional measure; 0 for a lower-dimensional polytope."""
        return _hull_volume(self.vertices, self.dim)

    def contains(self, points: ArrayLike) -> bool | NDArray[np.bool_]:
        """Whether ``A x <= b`` holds within :attr:`tol`, for an ``(n,)`` point or ``(m, n)`` array."""
        x = np.asarray(points, dtype=float)
        inside = np.all(x @ self.A.T <= self.b + self.tol, axis=-1)
        return bool(inside) if x.ndim == 1 else inside


def polytope_from_halfspaces(
    A: ArrayLike,
    b: ArrayLike,
    *,
    scale: float,
    solver: str | None = None,
    method: str = "lp",
) -> Polytope | None:
    """Reduce ``{x : A x <= b}`` to irredundant form and compute its vertices.

    The set must be bounded (graspregion always includes the edge box ``0 <= l <= L``).

    Parameters
    ----------
    A, b
        ``(m, n)`` and ``(m,)`` inequalities.
    scale
        The problem's length scale; tolerances are ``LENGTH_RTOL * scale`` for vertices and
        membership, ``LP_RTOL * scale`` for decisions read off LP optima.
    solver
        cvxpy LP solver name for the ``"lp"`` method; default ``"clarabel"``.
    method
        ``"lp"`` (the reference): a Chebyshev-centre LP decides emptiness and gives an interior
        point, one LP per inequality decides redundancy, and the vertices are the feasible
        solutions of ``n`` active inequalities (of all of them when there are at most
        ``ENUMERATION_LIMIT`` subsets, else of the irredundant ones).
        ``"enumerate"`` (exact, no LP): the vertices are the feasible solutions of every
        nonsingular ``n``-subset of the inequalities; the polytope is empty when there are none;
        an inequality is irredundant when its active vertices span a facet (affine dimension
        ``n - 1``); the interior point is the vertices' mean. A lower-dimensional polytope keeps
        its implicit equalities (the rows active at every vertex; possibly more of them than a
        minimal description needs) and its relative facets. It falls back to ``"lp"`` when there
        are more than ``ENUMERATION_LIMIT`` subsets.

    Returns
    -------
    The polytope, or None when it is empty.
    """
    if method not in POLYTOPE_METHODS:
        raise InvalidInput(f"method must be one of {', '.join(POLYTOPE_METHODS)}; got {method!r}")
    tol = LENGTH_RTOL * scale
    rows = _unit_rows(np.asarray(A, dtype=float), np.asarray(b, dtype=float), tol)
    if rows is None:
        return None
    unit_A, unit_b = rows
    if method == "enumerate":
        result = _by_enumeration(unit_A, unit_b, tol)
        if result is not _UNDECIDED:
            return result  # type: ignore[return-value]
    return _by_lp(unit_A, unit_b, scale, solver)


POLYTOPE_METHODS = ("lp", "enumerate")
#: Largest number of ``n``-subsets of inequalities the ``"enumerate"`` method will solve.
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
    tol = LENGTH_RTOL * scale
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
    vertices = _vertices(unit_A[source], unit_b[source], unit_A, unit_b, tol)
    if not len(vertices):
        return None
    interior = cheb.x[:n] * scale if radius > lp_tol else vertices.mean(axis=0)
    return _polytope(unit_A[irredundant], unit_b[irredundant], vertices, interior, tol)


def _by_enumeration(unit_A: NDArray[np.float64], unit_b: NDArray[np.float64], tol: float) -> object:
    """The polytope, None when empty, or ``_UNDECIDED`` when there are too many subsets.

    Rows never active at a vertex are redundant. For a ``k``-dimensional polytope, the rows
    active at every vertex (its implicit equalities) cut out its affine hull, and of the others
    exactly those whose active vertices span a ``(k - 1)``-dimensional face (a facet, relative to
    the hull) are needed.
    """
    n = unit_A.shape[1]
    unit_A, unit_b = _distinct_rows(unit_A, unit_b, tol)
    if math.comb(len(unit_b), n) > ENUMERATION_LIMIT:
        return _UNDECIDED
    vertices = _vertices(unit_A, unit_b, unit_A, unit_b, tol)
    if not len(vertices):
        return None
    dim = _affine_dimension(vertices, tol)
    slack = np.abs(unit_b[None, :] - vertices @ unit_A.T)  # (vertices, rows)
    active = slack <= 10 * tol
    # Vertices lie within 10 tol of the affine hull, so an implicit equality can be up to twice
    # that from tight at some of them.
    implicit = (slack <= 30 * tol).all(axis=0) if dim < n else np.zeros(len(unit_b), dtype=bool)
    facets = np.array(
        [
            active[:, i].any() and not implicit[i] and _affine_dimension(vertices[active[:, i]], tol) == dim - 1
            for i in range(len(unit_b))
        ],
        dtype=bool,
    )
    kept = implicit | facets
    # The kept rows must cut out the same polytope: the same vertices. Near-degenerate slivers,
    # where tolerances decide, go to the LP method instead.
    again = _vertices(unit_A[kept], unit_b[kept], unit_A[kept], unit_b[kept], tol)
    if not _same_points(again, vertices, 10 * tol):
        return _UNDECIDED
    return _polytope(unit_A[kept], unit_b[kept], vertices, vertices.mean(axis=0), tol)


def _same_points(first: NDArray[np.float64], second: NDArray[np.float64], tol: float) -> bool:
    if first.shape != second.shape:
        return False
    if not len(first):
        return True
    gaps = np.max(np.abs(first[:, None, :] - second[None, :, :]), axis=2)
    return bool(np.all(gaps.min(axis=1) <= tol) and np.all(gaps.min(axis=0) <= tol))


def _distinct_rows(
    unit_A: NDArray[np.float64], unit_b: NDArray[np.float64], tol: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Drop rows that repeat an earlier row's half-space, keeping the tighter of a pair."""
    keep: list[int] = []
    for i in np.argsort(unit_b, kind="stable"):
        if not any(np.max(np.abs(unit_A[i] - unit_A[k])) <= SAME_DIRECTION_ATOL for k in keep):
            keep.append(int(i))
    order = sorted(keep)
    return unit_A[order], unit_b[order]


def _polytope(
    A: NDArray[np.float64], b: NDArray[np.float64], vertices: NDArray[np.float64], interior: ArrayLike, tol: float
) -> Polytope:
    return Polytope(
        A=_readonly(A),
        b=_readonly(b),
        vertices=_readonly(vertices),
        interior_point=_readonly(np.asarray(interior, dtype=float)),
        tol=tol,
    )


def _vertices(
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    A_all: NDArray[np.float64],
    b_all: NDArray[np.float64],
    tol: float,
) -> NDArray[np.float64]:
    """Solutions of every nonsingular ``n``-subset of ``A x = b`` that satisfy all of ``A_all x <= b_all``."""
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
    feasible = np.all(points @ A_all.T <= b_all + 10 * tol, axis=1)
    return _unique_points(points[feasible], 10 * tol)


@cache
def _subsets(m: int, n: int) -> NDArray[np.intp]:
    return all_combinations(0, m, n)


def _unique_points(points: NDArray[np.float64], tol: float) -> NDArray[np.float64]:
    """Merge points closer than ``tol`` (infinity norm), keeping the first of each cluster."""
    kept: list[NDArray[np.float64]] = []
    for point in points[np.lexsort(points.T[::-1])] if len(points) else points:
        if not any(np.max(np.abs(point - other)) <= tol for other in kept):
            kept.append(point)
    return np.array(kept).reshape(-1, points.shape[1]) + 0.0  # no negative zeros


def _affine_dimension(vertices: NDArray[np.float64], tol: float) -> int:
    """Dimension of the points' affine hull, to within ``10 tol``: -1 for no points, 0 for one.

    The smallest ``k`` such that every point lies within ``10 tol`` of the best-fitting
    ``k``-dimensional affine subspace (the span of the leading singular directions).
    """
    if len(vertices) <= 1:
        return len(vertices) - 1
    centred = vertices - vertices.mean(axis=0)
    directions = np.linalg.svd(centred, full_matrices=False)[2]
    for k in range(len(directions) + 1):
        residual = centred - (centred @ directions[:k].T) @ directions[:k]
        if np.max(np.abs(residual)) <= 10 * tol:
            return k
    return vertices.shape[1]


def _hull_volume(vertices: NDArray[np.float64], dim: int) -> float:
    n = vertices.shape[1]
    if dim < n:
        return 0.0
    if n == 1:
        return float(vertices.max() - vertices.min())
    from scipy.spatial import ConvexHull

    return float(ConvexHull(vertices).volume)


def _readonly(array: NDArray[np.float64]) -> NDArray[np.float64]:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array
