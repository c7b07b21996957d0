"""Convex polytopes in finger-position space, from inequalities (paper eq. 22-23).

A :class:`Polytope` is built from ``A x <= b`` by LP calls: one Chebyshev-centre LP decides
emptiness and gives an interior point, and one LP per inequality decides whether it is redundant.
Its vertices are then computed exactly: each vertex is the solution of ``n`` linearly independent
active inequalities, and every such solution that satisfies all inequalities is a vertex.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .solvers import solve_lp
from .tolerances import LENGTH_RTOL, LP_RTOL

__all__ = ["Polytope", "polytope_from_halfspaces"]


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
) -> tuple[Polytope | None, NDArray[np.bool_]]:
    """Reduce ``{x : A x <= b}`` by LP and enumerate its vertices.

    The set must be bounded (graspregion always includes the edge box ``0 <= l <= L``).

    Parameters
    ----------
    A, b
        ``(m, n)`` and ``(m,)`` inequalities.
    scale
        The problem's length scale; tolerances are ``LENGTH_RTOL * scale`` for vertices and
        membership, ``LP_RTOL * scale`` for decisions read off LP optima.
    solver
        cvxpy LP solver name; default ``"clarabel"``.

    Returns
    -------
    The polytope, or None when it is empty; and a boolean mask over the input rows marking those
    kept as irredundant.
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    m, n = A.shape
    tol = LENGTH_RTOL * scale
    lp_tol = LP_RTOL * scale
    norms = np.linalg.norm(A, axis=1)
    keep = np.zeros(m, dtype=bool)
    degenerate = norms <= 1e-14 * max(float(norms.max(initial=0.0)), 1.0)
    if np.any(b[degenerate] < -tol):
        return None, keep  # a row 0 . x <= negative number
    rows = np.flatnonzero(~degenerate)
    unit_A = A[rows] / norms[rows, None]
    unit_b = b[rows] / norms[rows]

    # Chebyshev centre with a free radius: always feasible, empty exactly when the radius < 0.
    cap = np.zeros((1, n + 1))
    cap[0, -1] = 1.0
    cheb = solve_lp(
        np.concatenate([np.zeros(n), [-1.0]]),
        np.vstack([np.hstack([unit_A, np.ones((len(rows), 1))]), cap]),
        np.concatenate([unit_b, [scale]]),
        solver=solver,
    )
    radius = -cheb.objective
    if radius < -lp_tol:
        return None, keep

    # Redundancy: a row is redundant when the others already keep a . x <= b.
    irredundant = np.ones(len(rows), dtype=bool)
    for i in range(len(rows)):
        others = irredundant.copy()
        others[i] = False
        A_ub = np.vstack([unit_A[others], unit_A[i : i + 1]])
        b_ub = np.concatenate([unit_b[others], [unit_b[i] + scale]])
        highest = -solve_lp(-unit_A[i], A_ub, b_ub, solver=solver).objective
        if highest <= unit_b[i] + lp_tol:
            irredundant[i] = False

    vertices = _vertices(unit_A[irredundant], unit_b[irredundant], unit_A, unit_b, tol)
    if not len(vertices):
        return None, keep
    interior = cheb.x[:n] if radius > lp_tol else vertices.mean(axis=0)
    keep[rows[irredundant]] = True
    polytope = Polytope(
        A=_readonly(unit_A[irredundant]),
        b=_readonly(unit_b[irredundant]),
        vertices=_readonly(vertices),
        interior_point=_readonly(np.asarray(interior, dtype=float)),
        tol=tol,
    )
    return polytope, keep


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
    subsets = np.array(list(itertools.combinations(range(m), n)), dtype=int)
    systems = A[subsets]  # (s, n, n)
    rhs = b[subsets]
    # Reject near-singular systems by their condition, not by a failed solve.
    singular = np.linalg.svd(systems, compute_uv=False)
    regular = singular[:, -1] > 1e-10 * singular[:, 0]
    points = np.linalg.solve(systems[regular], rhs[regular][..., None])[..., 0]
    feasible = np.all(points @ A_all.T <= b_all + 10 * tol, axis=1)
    return _unique_points(points[feasible], 10 * tol)


def _unique_points(points: NDArray[np.float64], tol: float) -> NDArray[np.float64]:
    """Merge points closer than ``tol`` (infinity norm), keeping the first of each cluster."""
    kept: list[NDArray[np.float64]] = []
    for point in points[np.lexsort(points.T[::-1])] if len(points) else points:
        if not any(np.max(np.abs(point - other)) <= tol for other in kept):
            kept.append(point)
    return np.array(kept).reshape(-1, points.shape[1])


def _affine_dimension(vertices: NDArray[np.float64], tol: float) -> int:
    if len(vertices) <= 1:
        return 0
    singular = np.linalg.svd(vertices - vertices.mean(axis=0), compute_uv=False)
    return int(np.sum(singular > 10 * tol * np.sqrt(len(vertices))))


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
