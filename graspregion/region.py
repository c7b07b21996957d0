"""Step 4: the Graspable Finger Position Region (paper Section 4, eq. 20-24).

For a placement ``l`` in the edge box ``0 <= l <= L``, the fingers can hold the object exactly
when some ``alpha >= 0, alpha != 0`` makes the moment ``sum_j alpha_j g_j(l)`` vanish (eq. 13),
that is, when

    min_j g_j(l) <= 0 <= max_j g_j(l).

The set of such ``l`` is the union of the pieces ``V_qr^1 = {g_q >= 0, g_r <= 0}`` and
``V_qr^2 = {g_q <= 0, g_r >= 0}`` over pairs of hyperplanes, cut by the box (eq. 22-24).
A placement fails exactly when every ``g_j(l) > 0`` or every ``g_j(l) < 0``: the failing
placements are two disjoint open convex polytopes, which makes membership one sign test per
hyperplane and the volume exact (box minus the two failing polytopes).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from ._combinations import ComplementCombinations
from .closure import GraspGeometry, check_geometry, validated_placements
from .cone import span_vectors
from .exceptions import InvalidInput, NotGraspable
from .hyperplanes import boundary_hyperplanes
from .independent import IndependentBox, largest_box
from .polygon import Polygon
from .polytope import POLYTOPE_METHODS, Polytope, polytope_from_halfspaces
from .screening import EdgeCombinations, friction_matrix, screen
from .tolerances import LENGTH_RTOL, SAME_DIRECTION_ATOL, VOLUME_ZERO_RTOL

__all__ = ["Analysis", "Candidate", "CandidateList", "Piece", "Region", "analyze"]

# Placements per chunk in Region.contains: bounds the (chunk, J) distance array to a few MB.
_CONTAINS_CHUNK = 1 << 16


@dataclass(frozen=True, eq=False)
class Piece(Polytope):
    """One non-empty piece ``V_qr^side`` of eq. 22-23 (0-based ``q < r``, ``side`` 1 or 2).

    ``side`` 1 is ``{g_q >= 0, g_r <= 0}`` and 2 is ``{g_q <= 0, g_r >= 0}``. When all hyperplanes
    coincide (``J = 1``, or ``mu = 0`` with one line of action) the region is the hyperplane
    itself and the single piece has ``q == r`` and ``side`` 0.
    """

    q: int = 0
    r: int = 0
    side: int = 0

    @property
    def label(self) -> str:
        """The paper's name for the piece, 1-based: ``V_12^2`` is ``q=0, r=1, side=2``."""
        return f"V_{self.q + 1}{self.r + 1}^{self.side}" if self.side else f"V_{self.q + 1}"

    @property
    def tex_label(self) -> str:
        """:attr:`label` as matplotlib mathtext, e.g. ``$V_{12}^{2}$``."""
        return f"$V_{{{self.q + 1}{self.r + 1}}}^{{{self.side}}}$" if self.side else f"$V_{{{self.q + 1}}}$"


class Region:
    """The graspable finger positions ``V_l`` of one edge combination (eq. 24).

    Parameters
    ----------
    A, b
        ``(n, J)`` and ``(J,)`` boundary hyperplanes ``g_j(l) = A[:, j] . l + b[j]`` (eq. 14-19).
    lengths
        ``(n,)`` edge lengths ``L`` bounding the box ``0 <= l <= L`` (eq. 11-12).
    scale
        Length scale for tolerances (the object's :attr:`Polygon.size`).
    solver
        cvxpy LP solver for the pieces and the failing polytopes (``method="lp"``).
    method
        How pieces and failing polytopes are reduced: ``"enumerate"`` (exact vertex enumeration,
        no LP; the default), or ``"lp"``, the paper-faithful reference with LP calls for
        emptiness, interior points and redundancy. See :func:`polytope_from_halfspaces`.
    edges
        The edges the fingers are on, for labels (optional).
    geometry
        The object, edges, mu and span vectors (set by :class:`Candidate`), needed for
        :meth:`force_closure`.

    Notes
    -----
    The region is closed: a placement within ``LENGTH_RTOL * scale`` of the box or of a boundary
    hyperplane (in distance) counts as on it.
    """

    def __init__(
        self,
        A: ArrayLike,
        b: ArrayLike,
        lengths: ArrayLike,
        *,
        scale: float,
        solver: str | None = None,
        edges: tuple[int, ...] | None = None,
        method: str = "enumerate",
        geometry: GraspGeometry | None = None,
    ) -> None:
        if method not in POLYTOPE_METHODS:
            raise InvalidInput(f"method must be one of {', '.join(POLYTOPE_METHODS)}; got {method!r}")
        self._method = method
        self._edges = edges
        self._geometry = geometry
        self._A = _readonly(A)
        self._b = _readonly(b)
        self._lengths = _readonly(lengths)
        self._scale = float(scale)
        self._solver = solver
        self._tol = LENGTH_RTOL * self._scale
        norms = np.linalg.norm(self._A, axis=0)
        self._unit_A = self._A / norms
        self._unit_b = self._b / norms

    @property
    def A(self) -> NDArray[np.float64]:
        """``(n, J)`` hyperplane coefficients (eq. 14)."""
        return self._A

    @property
    def b(self) -> NDArray[np.float64]:
        """``(J,)`` hyperplane offsets (eq. 16)."""
        return self._b

    @property
    def method(self) -> str:
        """How pieces are reduced: ``"enumerate"`` or ``"lp"``."""
        return self._method

    @property
    def edges(self) -> tuple[int, ...] | None:
        """The edges of the combination, when known (for labels)."""
        return self._edges

    @property
    def lengths(self) -> NDArray[np.float64]:
        """``(n,)`` edge lengths: the box is ``0 <= l <= lengths``."""
        return self._lengths

    @property
    def fingers(self) -> int:
        """Dimension ``n`` of finger-position space."""
        return len(self._lengths)

    @property
    def tol(self) -> float:
        """Absolute membership tolerance, ``LENGTH_RTOL * scale``."""
        return self._tol

    @property
    def box_volume(self) -> float:
        """Volume of the edge box, ``prod(L)``."""
        return float(np.prod(self._lengths))

    def signed_distances(self, points: ArrayLike) -> NDArray[np.float64]:
        """Signed distance from each point to each boundary hyperplane, ``(..., J)``."""
        return np.asarray(points, dtype=float) @ self._unit_A + self._unit_b

    def contains(self, points: ArrayLike) -> bool | NDArray[np.bool_]:
        """Whether each placement is graspable.

        Parameters
        ----------
        points
            One ``(n,)`` placement or an ``(m, n)`` array of them.

        Returns
        -------
        A bool for one placement, else an ``(m,)`` bool array.
        """
        x = np.asarray(points, dtype=float)
        if x.ndim not in (1, 2) or x.shape[-1] != self.fingers:
            raise InvalidInput(f"points must have shape ({self.fingers},) or (m, {self.fingers}), got {x.shape}")
        rows = x.reshape(-1, self.fingers)
        inside = np.zeros(len(rows), dtype=bool)
        if self._A.shape[1]:
            for start in range(0, len(rows), _CONTAINS_CHUNK):
                inside[start : start + _CONTAINS_CHUNK] = self._contains_chunk(rows[start : start + _CONTAINS_CHUNK])
        return bool(inside[0]) if x.ndim == 1 else inside

    def _contains_chunk(self, rows: NDArray[np.float64]) -> NDArray[np.bool_]:
        """The sign test on contiguous coordinate columns, with running min and max over hyperplanes.

        Column-wise arithmetic is several times faster than reducing an ``(m, J)`` array along its
        short axis.
        """
        columns = np.ascontiguousarray(rows.T)
        inside = np.ones(len(rows), dtype=bool)
        for column, length in zip(columns, self._lengths, strict=True):
            inside &= column >= -self._tol
            inside &= column <= length + self._tol
        lowest = np.full(len(rows), np.inf)
        highest = np.full(len(rows), -np.inf)
        for j in range(self._unit_A.shape[1]):
            distance = np.full(len(rows), self._unit_b[j])
            for column, coefficient in zip(columns, self._unit_A[:, j], strict=True):
                distance += coefficient * column
            np.minimum(lowest, distance, out=lowest)
            np.maximum(highest, distance, out=highest)
        return inside & (lowest <= self._tol) & (highest >= -self._tol)

    def force_closure(self, points: ArrayLike, *, method: str = "auto") -> bool | NDArray[np.bool_]:
        """Whether each placement is a force-closure grasp (beyond the paper).

        The contact wrenches positively span the plane's wrench space: the origin is strictly
        inside the convex hull of the primitive wrenches. That is the interior of the region,
        minus degenerate sets (see :mod:`graspregion.closure`).

        Parameters
        ----------
        points
            One ``(n,)`` placement or an ``(m, n)`` array.
        method
            ``"auto"``: the characterisation by hyperplane signs and a rank test, vectorised;
            ``"lp"``: one LP per placement (``max t s.t. W k = 0, k >= t, 1'k = 1``) and the
            rank test, the reference.

        Returns
        -------
        A bool for one placement, else an ``(m,)`` bool array.
        """
        geometry = check_geometry(self._geometry)
        rows = validated_placements(geometry, points)
        if method not in ("auto", "lp"):
            raise InvalidInput(f"method must be 'auto' or 'lp', got {method!r}")
        if method == "lp":
            closed = geometry.force_closure_lp(rows.reshape(-1, self.fingers), solver=self._solver)
        else:
            closed = np.zeros(len(rows.reshape(-1, self.fingers)), dtype=bool)
            flat = rows.reshape(-1, self.fingers)
            for start in range(0, len(flat), _CONTAINS_CHUNK):
                closed[start : start + _CONTAINS_CHUNK] = geometry.force_closure(flat[start : start + _CONTAINS_CHUNK])
        return bool(closed[0]) if rows.ndim == 1 else closed

    @cached_property
    def force_closure_volume(self) -> float:
        """Measure of the force-closure placements (beyond the paper).

        The force-closure set is the region's interior minus sets of measure zero, or nothing
        (see :mod:`graspregion.closure`): so its measure is :attr:`volume` when the interior
        point of some full-dimensional piece is in force closure, and 0 otherwise.
        """
        if self.volume == 0.0 or self._geometry is None or not self._geometry.every_edge_in_play:
            return 0.0
        centres = [piece.interior_point for piece in self.pieces if piece.dim == self.fingers]
        return self.volume if centres and bool(np.any(self.force_closure(np.array(centres)))) else 0.0

    @property
    def geometry(self) -> GraspGeometry | None:
        """The object, edges, mu and span vectors behind the region, when known."""
        return self._geometry

    @cached_property
    def failing_sets(self) -> tuple[Polytope | None, Polytope | None]:
        """The closures of the two convex sets of failing placements in the box.

        ``{g_j(l) >= 0 for all j}`` and ``{g_j(l) <= 0 for all j}``, or None where empty. A
        placement in the box fails exactly when it lies in the interior of one of them (relative
        to the box), so they meet the region only on its boundary.
        """
        box_A, box_b = self._box()
        results = []
        for sign in (1.0, -1.0):
            A = np.vstack([-sign * self._unit_A.T, box_A])
            b = np.concatenate([sign * self._unit_b, box_b])
            results.append(polytope_from_halfspaces(A, b, scale=self._scale, solver=self._solver, method=self._method))
        return results[0], results[1]

    @cached_property
    def volume(self) -> float:
        """Exact ``n``-dimensional measure of ``V_l`` (eq. 24): box minus the failing sets."""
        if self._A.shape[1] == 0:
            return 0.0
        failing = sum(p.volume for p in self.failing_sets if p is not None)
        volume = self.box_volume - failing
        # Cancellation leaves ~1e-16 relative when the region has measure zero.
        return 0.0 if volume <= VOLUME_ZERO_RTOL * self.box_volume else float(volume)

    @property
    def fill_fraction(self) -> float:
        """Fraction of the edge box that is graspable, ``volume / prod(L)``."""
        return self.volume / self.box_volume

    @cached_property
    def pieces(self) -> list[Piece]:
        """The non-empty convex pieces ``V_qr^1`` and ``V_qr^2`` (eq. 22-23), for ``q < r``.

        Hyperplanes that coincide (``mu = 0`` often gives several span vectors with one line of
        action) are taken once, by their first index; when only one distinct hyperplane remains,
        the region is that hyperplane within the box and is returned as a single piece.
        """
        box_A, box_b = self._box()
        distinct = self._distinct_hyperplanes()
        if not distinct:
            return []
        halfspaces: list[tuple[NDArray[np.float64], NDArray[np.float64], int, int, int]] = []
        if len(distinct) == 1:
            (q,) = distinct
            a, c = self._unit_A[:, q], self._unit_b[q]
            halfspaces.append((np.vstack([a, -a]), np.array([-c, c]), q, q, 0))
        for q, r in itertools.combinations(distinct, 2):
            a_q, a_r = self._unit_A[:, q], self._unit_A[:, r]
            c_q, c_r = self._unit_b[q], self._unit_b[r]
            halfspaces.append((np.vstack([-a_q, a_r]), np.array([c_q, -c_r]), q, r, 1))
            halfspaces.append((np.vstack([a_q, -a_r]), np.array([-c_q, c_r]), q, r, 2))
        pieces = []
        for A, b, q, r, side in halfspaces:
            polytope = polytope_from_halfspaces(
                np.vstack([A, box_A]),
                np.concatenate([b, box_b]),
                scale=self._scale,
                solver=self._solver,
                method=self._method,
            )
            if polytope is not None:
                pieces.append(
                    Piece(
                        A=polytope.A,
                        b=polytope.b,
                        vertices=self._snap_to_box(polytope.vertices),
                        interior_point=polytope.interior_point,
                        tol=polytope.tol,
                        q=q,
                        r=r,
                        side=side,
                    )
                )
        return pieces

    def finger_intervals(self) -> list[list[tuple[float, float]]]:
        """Where each finger can be in some graspable placement: the projection of ``V_l`` on each ``l_i``.

        The projection of a convex piece on an axis is the interval between its extreme vertices;
        the projection of the region is the union of those intervals, merged where they overlap.

        Returns
        -------
        One list per finger of disjoint, increasing ``(low, high)`` intervals (empty when the region
        is empty).
        """
        result: list[list[tuple[float, float]]] = []
        for i in range(self.fingers):
            spans = sorted((float(p.vertices[:, i].min()), float(p.vertices[:, i].max())) for p in self.pieces)
            merged: list[tuple[float, float]] = []
            for low, high in spans:
                if merged and low <= merged[-1][1] + self._tol:
                    merged[-1] = (merged[-1][0], max(merged[-1][1], high))
                else:
                    merged.append((low, high))
            result.append(merged)
        return result

    @property
    def is_empty(self) -> bool:
        """Whether no placement in the box balances the object."""
        return not self.pieces

    def _snap_to_box(self, vertices: NDArray[np.float64]) -> NDArray[np.float64]:
        """Vertices within tolerance of a box face are put exactly on it (linear solves leave ~1e-14)."""
        snapped = np.clip(vertices, 0.0, self._lengths)
        snapped = np.where(snapped <= 10 * self._tol, 0.0, snapped)
        snapped = np.where(snapped >= self._lengths - 10 * self._tol, self._lengths, snapped)
        return _readonly(snapped)

    def _box(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        n = self.fingers
        return np.vstack([-np.eye(n), np.eye(n)]), np.concatenate([np.zeros(n), self._lengths])

    def _distinct_hyperplanes(self) -> list[int]:
        distinct: list[int] = []
        for j in range(self._A.shape[1]):
            if not any(
                np.max(np.abs(self._unit_A[:, j] - self._unit_A[:, k])) <= SAME_DIRECTION_ATOL
                and abs(self._unit_b[j] - self._unit_b[k]) <= self._tol
                for k in distinct
            ):
                distinct.append(j)
        return distinct

    def __repr__(self) -> str:
        return f"Region(fingers={self.fingers}, hyperplanes={self._A.shape[1]})"


@dataclass(frozen=True, eq=False)
class Candidate:
    """An edge combination that passes force screening (Section 3).

    Attributes
    ----------
    polygon, edges, mu, solver
        The object, the edges (increasing), the friction coefficient and the LP solver.
    method
        The region's reduction method (see :class:`Region`).
    """

    polygon: Polygon
    edges: tuple[int, ...]
    mu: float
    solver: str | None = field(default=None, repr=False)
    method: str = field(default="enumerate", repr=False)

    @cached_property
    def span_vectors(self) -> NDArray[np.float64]:
        """``H``, the ``(2n, J)`` span vectors of the force cone (eq. 7), max entry 1 per column."""
        return _readonly(span_vectors(friction_matrix(self.polygon, self.edges, self.mu)))

    def independent_regions(
        self, *, around: ArrayLike | None = None, objective: str = "volume", closure: bool = False
    ) -> IndependentBox:
        """The largest box of placements, all graspable: one interval per finger (beyond the paper).

        Each finger may then be anywhere in its interval, independently of the others. Exact for
        any number of fingers (the method is in :mod:`graspregion.independent`): every boundary
        function is monotone along the edges, so a box is inside the region exactly when its top
        corner avoids the upper failing set and its bottom corner the lower one; that is ``J^2``
        small convex problems, one per pair of span vectors.

        Parameters
        ----------
        around
            A placement the box must contain (the largest box *around* it); default anywhere.
        objective
            ``"volume"`` (largest product of interval lengths) or ``"width"`` (largest shortest
            interval).
        closure
            Require force closure in the whole box, not only equilibrium.

        Raises
        ------
        NotGraspable
            When no such box exists (for instance ``around`` outside the region, or no force
            closure anywhere).
        """
        region = self.region
        if closure and not (region.geometry is not None and region.geometry.every_edge_in_play):
            raise NotGraspable(
                f"edges {self.edges}: some friction-cone edge never balances, so no grasp is in force closure"
            )
        if around is not None:
            around = _validate.check_placement(around, self.edges, self.polygon)
        return largest_box(
            region.A,
            region.b,
            region.lengths,
            self.edges,
            scale=self.polygon.size,
            around=around,
            objective=objective,
            closure=closure,
            solver=self.solver,
        )

    @cached_property
    def region(self) -> Region:
        """The graspable finger position region, built on first access (eq. 24)."""
        A, b = boundary_hyperplanes(self.polygon, self.edges, self.mu, self.span_vectors)
        return Region(
            A,
            b,
            self.polygon.edge_lengths[list(self.edges)],
            scale=self.polygon.size,
            solver=self.solver,
            edges=self.edges,
            method=self.method,
            geometry=GraspGeometry(self.polygon, self.edges, self.mu, self.span_vectors),
        )


class CandidateList(Sequence[Candidate]):
    """The candidates of an analysis, in edge order, made when first looked at.

    Only the edge combinations are stored (:attr:`combinations`); a :class:`Candidate` is created
    the first time it is indexed or iterated over and kept, so each one's region is built once.
    """

    def __init__(
        self, polygon: Polygon, combinations: EdgeCombinations, mu: float, solver: str | None, method: str
    ) -> None:
        self._polygon, self._combinations = polygon, combinations
        self._mu, self._solver, self._method = mu, solver, method
        self._made: dict[int, Candidate] = {}

    @property
    def combinations(self) -> EdgeCombinations:
        """The candidates' edge tuples."""
        return self._combinations

    def __len__(self) -> int:
        return len(self._combinations)

    @overload
    def __getitem__(self, index: int) -> Candidate: ...

    @overload
    def __getitem__(self, index: slice) -> list[Candidate]: ...

    def __getitem__(self, index: int | slice) -> Candidate | list[Candidate]:
        if isinstance(index, slice):
            return [self[k] for k in range(*index.indices(len(self)))]
        if index < 0:
            index += len(self)
        if not 0 <= index < len(self):
            raise IndexError("candidate index out of range")
        if index not in self._made:
            self._made[index] = Candidate(
                self._polygon, self._combinations[index], self._mu, self._solver, self._method
            )
        return self._made[index]

    def __iter__(self) -> Iterator[Candidate]:
        return (self[k] for k in range(len(self)))

    def __repr__(self) -> str:
        return f"CandidateList({len(self)} candidates)"


@dataclass(frozen=True, eq=False)
class Analysis:
    """Result of :func:`analyze`.

    Attributes
    ----------
    polygon, fingers, mu
        The inputs.
    candidates
        :class:`Candidate` objects, sorted by edges (a :class:`CandidateList`: each made when first
        looked at).
    rejected
        Edge tuples that fail force screening, sorted (generated lazily from the candidates).
    """

    polygon: Polygon
    fingers: int
    mu: float
    candidates: CandidateList
    rejected: ComplementCombinations

    def candidate(self, edges: Sequence[int]) -> Candidate:
        """The candidate on these edges (in any order)."""
        key = tuple(sorted(int(e) for e in edges))
        index = self.candidates.combinations.index_of(key)
        if index is None:
            raise InvalidInput(f"edges {key} are not a candidate (rejected or not {self.fingers} edges)")
        return self.candidates[index]


def analyze(
    polygon: Polygon,
    fingers: int,
    mu: float,
    *,
    solver: str | None = None,
    method: str = "auto",
    max_combinations: int | None = None,
) -> Analysis:
    """Screen every edge combination and set up the candidates' regions (Sections 3-4).

    Screening runs now; span vectors, hyperplanes and regions are computed when first asked for.

    Parameters
    ----------
    polygon
        The object.
    fingers
        Number of fingers, ``2 <= fingers <= polygon.num_edges``.
    mu
        Coulomb friction coefficient, ``>= 0``.
    solver
        cvxpy LP solver (lower case) for screening and regions; default ``"clarabel"``.
    method
        ``"auto"`` (default): closed-form screening and exact vertex enumeration for regions, or
        LPs for both when a solver is named. ``"lp"`` (batched) and ``"lp-loop"``: the paper's
        LP method for screening and regions. ``"geometric"``: closed forms for both. All give
        the same answers (:func:`screen`, :class:`Region`).
    max_combinations
        Refuse larger requests up front (see :func:`screen`).

    Returns
    -------
    Analysis

    Raises
    ------
    RequestTooLarge
        When there are too many edge combinations to screen.
    """
    friction = _validate.check_mu(mu)
    accepted = screen(polygon, fingers, friction, solver=solver, method=method, max_combinations=max_combinations)
    region_method = "lp" if method in ("lp", "lp-loop") or (method == "auto" and solver is not None) else "enumerate"
    count = int(fingers)
    return Analysis(
        polygon,
        count,
        friction,
        CandidateList(polygon, accepted, friction, solver, region_method),
        ComplementCombinations(polygon.num_edges, count, accepted),
    )


def _readonly(values: ArrayLike) -> NDArray[np.float64]:
    array = np.array(values, dtype=float)
    array.setflags(write=False)
    return array
