"""Step 4: the Graspable Finger Position Region (paper Section 4, eq. 20-24).

For a placement ``l`` in the edge box ``0 <= l <= L``, the fingers can hold the object exactly
when some ``alpha >= 0, alpha != 0`` makes the moment ``sum_j alpha_j g_j(l)`` vanish (eq. 13),
that is, when

    min_j g_j(l) <= 0 <= max_j g_j(l).

The set of such ``l`` is the union of the pieces ``V_qr^1 = {g_q >= 0, g_r <= 0}`` and
``V_qr^2 = {g_q <= 0, g_r >= 0}`` over pairs of hyperplanes, cut by the box (eq. 22-24).
A placement fails exactly when every ``g_j(l) > 0`` or every ``g_j(l) < 0``: the failing
placements are two disjoint open convex polytopes (:attr:`Region.failing_sets`), which makes
membership one sign test per hyperplane and the volume exact (box minus the two failing sets).

A :class:`Region` needs only the hyperplanes and the box; the object, its edges and friction are
the :class:`~graspregion.analysis.Candidate`'s.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import cache, cached_property, lru_cache
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._deprecation import renamed_keywords, warn_deprecated
from ._validate import check_placement_array
from .exceptions import InvalidInput, RequestTooLarge
from .polytope import (
    REDUCTIONS,
    Polytope,
    affine_dimensions,
    box_systems,
    box_vertices,
    distinct_box_vertices,
    polytope_from_halfspaces,
    same_points,
    solve_small,
    vertices_of,
)
from .tolerances import IMPLICIT_RTOL, LENGTH_RTOL, SAME_DIRECTION_ATOL, SINGULAR_RTOL, TIE_RTOL, VERTEX_RTOL
from .volume import region_fill_fraction, representable_box_volume

__all__ = ["Piece", "Region"]

# Placements per chunk in Region.contains: bounds the (chunk, J) distance array to a few MB.
_CONTAINS_CHUNK = 1 << 16


@dataclass(frozen=True, eq=False)
class Piece(Polytope):
    """One non-empty piece ``V_qr^side`` of eq. 22-23 (0-based ``q < r``, ``side`` 1 or 2).

    ``side`` 1 is ``{g_q >= 0, g_r <= 0}`` and 2 is ``{g_q <= 0, g_r >= 0}``, each within the edge
    box. When all hyperplanes coincide (``J = 1``, or ``mu = 0`` with one line of action) the
    region is the hyperplane itself and the single piece has ``q == r`` and ``side`` 0.

    A piece may be lower-dimensional: a point or a segment where two hyperplanes meet on the
    box's boundary, of volume 0 (:attr:`dim` says which). Its :attr:`A_ub`, :attr:`b_ub` are the
    reduced inequalities; :attr:`defining_A_ub`, :attr:`defining_b_ub` are all of them, box rows
    included.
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
    moment_A, moment_b
        ``(n, J)`` and ``(J,)``: the boundary functions ``g_j(l) = moment_A[:, j] . l +
        moment_b[j]`` (the paper's ``A`` and ``b`` of eq. 14-19), one hyperplane per column,
        compared with 0.
    lengths
        ``(n,)`` edge lengths ``L`` bounding the box ``0 <= l <= L`` (eq. 11-12).
    scale
        Length scale for tolerances (the object's :attr:`Polygon.size`).
    lp_solver
        cvxpy LP solver for the ``"lp"`` reduction.
    reduction
        How pieces and failing sets are reduced: ``"enumerate"`` (exact vertex enumeration, no LP;
        the default) or ``"lp"``, the paper's LP method (LP calls for emptiness, interior points
        and redundancy). See :func:`~graspregion.polytope.polytope_from_halfspaces`.
    edges
        The edges the fingers are on, for labels (optional).

    Notes
    -----
    The region is closed: a placement within ``LENGTH_RTOL * scale`` of the box or of a boundary
    hyperplane (in distance) counts as on it.
    """

    @renamed_keywords(solver="lp_solver", method="reduction")
    def __init__(
        self,
        moment_A: ArrayLike,
        moment_b: ArrayLike,
        lengths: ArrayLike,
        *,
        scale: float,
        lp_solver: str | None = None,
        reduction: str = "enumerate",
        edges: tuple[int, ...] | None = None,
    ) -> None:
        if reduction not in REDUCTIONS:
            raise InvalidInput(f"reduction must be one of {', '.join(REDUCTIONS)}; got {reduction!r}")
        self._reduction = reduction
        self._edges = edges
        self._A = _readonly(moment_A)
        self._b = _readonly(moment_b)
        self._lengths = _readonly(lengths)
        self._scale = float(scale)
        self._lp_solver = lp_solver
        self._tol = LENGTH_RTOL * self._scale
        norms = np.linalg.norm(self._A, axis=0)
        self._unit_A = self._A / norms
        self._unit_b = self._b / norms
        self._candidate: Any = None  # set by Candidate, only for the deprecated closure methods

    # ------------------------------------------------------------------------------- data
    @property
    def moment_A(self) -> NDArray[np.float64]:
        """``(n, J)`` hyperplane coefficients (eq. 14): column ``j`` is the normal of ``g_j``."""
        return self._A

    @property
    def moment_b(self) -> NDArray[np.float64]:
        """``(J,)`` hyperplane offsets (eq. 16)."""
        return self._b

    @property
    def A(self) -> NDArray[np.float64]:
        """Deprecated: :attr:`moment_A`."""
        warn_deprecated("Region.A is deprecated; use Region.moment_A (one hyperplane per column)")
        return self._A

    @property
    def b(self) -> NDArray[np.float64]:
        """Deprecated: :attr:`moment_b`."""
        warn_deprecated("Region.b is deprecated; use Region.moment_b")
        return self._b

    @property
    def reduction(self) -> str:
        """How pieces are reduced: ``"enumerate"`` or ``"lp"``."""
        return self._reduction

    @property
    def method(self) -> str:
        """Deprecated: :attr:`reduction`."""
        warn_deprecated("Region.method is deprecated; use Region.reduction")
        return self._reduction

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
    def scale(self) -> float:
        """The length scale of the tolerances (the object's size)."""
        return self._scale

    @property
    def tol(self) -> float:
        """Absolute membership tolerance, ``LENGTH_RTOL * scale``."""
        return self._tol

    @property
    def box_volume(self) -> float:
        """Volume of the edge box, ``prod(L)``.

        Raises
        ------
        InvalidInput
            When it is outside the range of a float (``size**n`` beyond about 1e308 or below
            about 1e-308): it cannot be represented, and no wrong number is given.
        """
        return representable_box_volume(self._lengths, self._scale)

    # ------------------------------------------------------------------------- membership
    def moments(self, placements: ArrayLike) -> NDArray[np.float64]:
        """The boundary functions ``g_j`` at each placement (eq. 19), ``(..., J)`` for ``(..., n)``."""
        return np.asarray(placements, dtype=float) @ self._A + self._b

    @renamed_keywords(points="placements")
    def signed_distances(self, placements: ArrayLike) -> NDArray[np.float64]:
        """Signed distance from each placement to each boundary hyperplane, ``(..., J)``."""
        return np.asarray(placements, dtype=float) @ self._unit_A + self._unit_b

    @renamed_keywords(points="placements")
    def contains(self, placements: ArrayLike) -> bool | NDArray[np.bool_]:
        """Whether each placement is graspable.

        Parameters
        ----------
        placements
            One ``(n,)`` placement or an ``(m, n)`` array of them.

        Returns
        -------
        A bool for one placement, else an ``(m,)`` bool array.

        Raises
        ------
        InvalidInput
            For a wrong shape, or coordinates that are not finite numbers.
        """
        x = check_placement_array(placements, self.fingers)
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

    # ------------------------------------------------------------------------ polytopes
    @cached_property
    def failing_sets(self) -> tuple[Polytope | None, Polytope | None]:
        """The closures of the two convex sets of failing placements in the box.

        ``({g_j(l) >= 0 for all j}, {g_j(l) <= 0 for all j})`` within the box, each None where
        empty. A placement in the box fails exactly when it lies in the interior of one of them
        (relative to the box), so they meet the region only on its boundary; the region's volume
        is the box's minus theirs.
        """
        box_A, box_b = self._box()
        results = []
        for sign in (1.0, -1.0):
            A = np.vstack([-sign * self._unit_A.T, box_A])
            b = np.concatenate([sign * self._unit_b, box_b])
            results.append(
                polytope_from_halfspaces(A, b, scale=self._scale, lp_solver=self._lp_solver, reduction=self._reduction)
            )
        return results[0], results[1]

    @cached_property
    def fill_fraction(self) -> float:
        """Fraction of the edge box that is graspable, ``volume / prod(L)``, exact.

        Computed in units of the object's size (:func:`graspregion.volume.region_volume`), so it
        is the same at every scale; 0 below ``VOLUME_ZERO_RTOL``.
        """
        return region_fill_fraction(self._A, self._b, self._lengths, self._scale)

    @cached_property
    def volume(self) -> float:
        """Exact ``n``-dimensional measure of ``V_l`` (eq. 24): box minus the failing sets.

        The failing sets' volumes come from a clipping of the unit cube (up to 4 edges; certified,
        with the enumeration as fallback) or exact vertex enumeration and slicing or a
        triangulation, in units of the object's size (:mod:`graspregion.volume`), whatever the
        :attr:`reduction`; no convex-hull code and no sampling.

        Raises
        ------
        InvalidInput
            When the volume, of order ``size**n``, is outside the range of a float (use
            :attr:`fill_fraction`, which is not).
        """
        return self.fill_fraction * self.box_volume

    @cached_property
    def pieces(self) -> list[Piece]:
        """The non-empty convex pieces ``V_qr^1`` and ``V_qr^2`` (eq. 22-23), for ``q < r``.

        Their union is the region. Pieces may be lower-dimensional (points or segments of volume 0
        where hyperplanes meet on the box's boundary); pieces overlap, so their volumes do not add
        up to :attr:`volume`. Hyperplanes that coincide (``mu = 0`` often gives several span
        vectors with one line of action) are taken once, by their first index; when only one
        distinct hyperplane remains, the region is that hyperplane within the box and is returned
        as a single piece.
        """
        if self._reduction == "lp":
            return self._pieces_by_lp()
        distinct = self._distinct_hyperplanes()
        if not len(distinct):
            return []
        _check_piece_work(len(distinct), self.fingers)
        return _batched_pieces(self._unit_A, self._unit_b, self._lengths, self._scale, distinct)

    def _pieces_by_lp(self) -> list[Piece]:
        """The pieces with the paper's LP reduction, one piece at a time."""
        box_A, box_b = self._box()
        distinct = self._distinct_hyperplanes().tolist()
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
                lp_solver=self._lp_solver,
                reduction="lp",
            )
            if polytope is not None:
                pieces.append(
                    Piece(
                        A_ub=polytope.A_ub,
                        b_ub=polytope.b_ub,
                        vertices=self._snap_to_box(polytope.vertices),
                        interior_point=polytope.interior_point,
                        scale=polytope.scale,
                        defining_A_ub=polytope.defining_A_ub,
                        defining_b_ub=polytope.defining_b_ub,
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

    # ------------------------------------------------------------- deprecated closure methods
    def _closure_candidate(self, name: str) -> Any:
        warn_deprecated(f"Region.{name} is deprecated; use Candidate.{name}")
        if self._candidate is None:
            raise InvalidInput(f"this region was built from hyperplanes alone; use Candidate.{name}")
        return self._candidate

    def force_closure(self, placements: ArrayLike, **options: Any) -> bool | NDArray[np.bool_]:
        """Deprecated: :meth:`Candidate.force_closure`."""
        return self._closure_candidate("force_closure").force_closure(placements, **options)

    @property
    def force_closure_volume(self) -> float:
        """Deprecated: :attr:`Candidate.force_closure_volume`."""
        return float(self._closure_candidate("force_closure_volume").force_closure_volume)

    # -------------------------------------------------------------------------- helpers
    def _snap_to_box(self, vertices: NDArray[np.float64]) -> NDArray[np.float64]:
        return _readonly(_snap(vertices, self._lengths, VERTEX_RTOL * self._scale))

    def _box(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        n = self.fingers
        return np.vstack([-np.eye(n), np.eye(n)]), np.concatenate([np.zeros(n), self._lengths])

    def _distinct_hyperplanes(self) -> NDArray[np.intp]:
        """Hyperplanes that do not repeat an earlier one (same unit normal, offset within ``tol``)."""
        J = self._A.shape[1]
        if J == 0:
            return np.zeros(0, dtype=np.intp)
        unit_A, unit_b = self._unit_A, self._unit_b
        same = np.abs(unit_A[:, :, None] - unit_A[:, None, :]).max(axis=0) <= SAME_DIRECTION_ATOL
        same &= np.abs(unit_b[:, None] - unit_b[None, :]) <= self._tol
        same &= np.tri(J, k=-1, dtype=bool)
        return (~same.any(axis=1)).nonzero()[0]

    def __repr__(self) -> str:
        return f"Region(fingers={self.fingers}, hyperplanes={self._A.shape[1]})"


class _PieceSet(NamedTuple):
    """Pieces of one region stored flat; those to make are ``chosen``, in ``pieces`` order.

    Piece ``p`` has the vertices ``vertices[vertex_bounds[p]:vertex_bounds[p + 1]]`` (snapped to
    the box) and every row ``rows[p]``, ``offsets[p]`` (unit normals, ``[row of q, row of r, -e_1
    .. -e_n, e_1 .. e_n]``, ``A x <= b``). For the chosen ones, in order: their index among all the
    region's pieces ``order``, their labels ``q``, ``r``, ``side``, their kept rows (implicit
    equalities and facets) ``kept_rows[kept_bounds[p]:kept_bounds[p + 1]]``, and ``interior``
    points. Every array is read-only: the pieces share them as views. ``checked`` says that the
    kept rows are known to cut out the polytope of the vertices; when False, :func:`_reproduces`
    decides, and the LP reduction where it fails.
    """

    chosen: NDArray[np.intp]
    order: NDArray[np.intp]
    q: NDArray[np.intp]
    r: NDArray[np.intp]
    side: NDArray[np.intp]
    vertices: NDArray[np.float64]
    vertex_bounds: NDArray[np.intp]
    rows: NDArray[np.float64]
    offsets: NDArray[np.float64]
    kept_rows: NDArray[np.float64]
    kept_offsets: NDArray[np.float64]
    kept_bounds: NDArray[np.intp]
    interior: NDArray[np.float64]
    checked: bool

    def pieces(self, scale: float) -> list[tuple[int, Piece]]:
        """``(order, piece)`` for every chosen piece (the LP reduction may still find one empty)."""
        vertices, kept_rows, kept_offsets, rows, offsets = (
            self.vertices,
            self.kept_rows,
            self.kept_offsets,
            self.rows,
            self.offsets,
        )
        vertex_bounds, kept_bounds = self.vertex_bounds.tolist(), self.kept_bounds.tolist()
        result = []
        for p, k, q, r, side, interior in zip(
            self.chosen.tolist(),
            self.order.tolist(),
            self.q.tolist(),
            self.r.tolist(),
            self.side.tolist(),
            self.interior,
            strict=True,
        ):
            own = vertices[vertex_bounds[p] : vertex_bounds[p + 1]]
            A, b = kept_rows[kept_bounds[p] : kept_bounds[p + 1]], kept_offsets[kept_bounds[p] : kept_bounds[p + 1]]
            if not self.checked and not _reproduces(A, b, own, scale):
                # Near-degenerate slivers, where tolerances decide which rows are facets: the
                # LP reduction decides instead (as polytope_from_halfspaces does).
                polytope = polytope_from_halfspaces(rows[p], offsets[p], scale=scale, reduction="lp")
                if polytope is None:
                    continue
                A, b = polytope.A_ub, polytope.b_ub
            piece = _new(Piece)
            # Piece(A_ub=A, ...) without the frozen dataclass's object.__setattr__ for each field
            # (a region may have thousands of pieces); the same instance.
            piece.__dict__.update(
                A_ub=A,
                b_ub=b,
                vertices=own,
                interior_point=interior,
                scale=scale,
                defining_A_ub=rows[p],
                defining_b_ub=offsets[p],
                q=q,
                r=r,
                side=side,
            )
            result.append((k, piece))
        return result


def _piece_set(
    good: NDArray[np.bool_],
    order: NDArray[np.intp],
    q: NDArray[np.intp],
    r: NDArray[np.intp],
    side: NDArray[np.intp],
    vertices: NDArray[np.float64],
    counts: NDArray[np.intp],
    rows: NDArray[np.float64],
    offsets: NDArray[np.float64],
    kept: NDArray[np.bool_],
    checked: bool,
) -> _PieceSet:
    """Pack pieces: ``good`` ``(P,)`` those to make (non-empty), ``vertices`` ``(G, n)`` piece by piece.

    ``order``, ``q``, ``r``, ``side`` are the good pieces'; ``counts``, ``rows``, ``offsets``,
    ``kept`` all pieces'. The arrays passed are the caller's own (not views of anyone else's): they are made
    read-only in place.
    """
    vertex_bounds = np.zeros(len(counts) + 1, dtype=np.intp)
    np.cumsum(counts, out=vertex_bounds[1:])
    kept &= good[:, None]
    kept_bounds = np.zeros(len(counts) + 1, dtype=np.intp)
    np.cumsum(kept.sum(axis=1), out=kept_bounds[1:])
    chosen = good.nonzero()[0]
    nonempty = counts > 0
    if len(chosen) == np.count_nonzero(nonempty):  # (no piece with vertices is left out)
        interior = np.add.reduceat(vertices, vertex_bounds[chosen], axis=0) / counts[chosen, None]
    else:
        means = np.add.reduceat(vertices, vertex_bounds[:-1][nonempty], axis=0) / counts[nonempty, None]
        interior = means[(nonempty.cumsum() - 1)[chosen]]
    arrays = (vertices, rows, offsets, rows[kept], offsets[kept], interior)
    for array in arrays:
        array.setflags(write=False)
    vertices, rows, offsets, kept_rows, kept_offsets, interior = arrays
    return _PieceSet(
        chosen,
        order,
        q,
        r,
        side,
        vertices,
        vertex_bounds,
        rows,
        offsets,
        kept_rows,
        kept_offsets,
        kept_bounds,
        interior,
        checked,
    )


class _Systems(NamedTuple):
    """The vertex systems of a piece ``box ∩ {row 0} ∩ {row 1}`` in ``n`` dimensions, by kind.

    Coordinates that a system holds at ``0`` or at ``L_i`` are ``top`` ``0.`` or ``1.`` (``0.``
    for a free one too). ``corner_top`` ``(2^n, n)``: no free coordinate. ``edge_free`` ``(E,)``,
    ``edge_top`` ``(E, n)``: one free coordinate and one row. ``face_free`` ``(F, 2)``,
    ``face_top`` ``(F, n)``: two free coordinates and both rows. ``rows`` ``(C,)``: bit masks of
    the rows each candidate's system is made of (bit 0 row 0, bit 1 row 1, bit ``2 + i``
    ``-e_i``, bit ``2 + n + i`` ``e_i``), candidates in the order corners, edges on row 0, edges
    on row 1, faces. ``box_rows`` ``(2n, n)``: ``-e_1 .. -e_n, e_1 .. e_n``. The rest are
    constants kept for speed: ``top`` is the three ``top`` tables one after the other;
    ``edge_index`` and ``face_index`` are ``arange(E)`` and ``arange(F)[:, None]``;
    ``corner_valid`` is all True; ``bit`` the ``2 + 2n`` row numbers and ``weights`` ``2 ** bit``.
    """

    corner_top: NDArray[np.float64]
    edge_free: NDArray[np.intp]
    edge_top: NDArray[np.float64]
    face_free: NDArray[np.intp]
    face_top: NDArray[np.float64]
    rows: NDArray[np.int64]
    box_rows: NDArray[np.float64]
    top: NDArray[np.float64]
    edge_index: NDArray[np.intp]
    face_index: NDArray[np.intp]
    corner_valid: NDArray[np.bool_]
    bit: NDArray[np.int64]
    weights: NDArray[np.int64]


@cache
def _piece_systems(n: int) -> _Systems:
    def held(fixed: NDArray[np.intp], top: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        full = np.zeros((len(fixed), n))
        full[np.arange(len(fixed))[:, None], fixed] = top
        bits = np.left_shift(np.int64(1), 2 + fixed + n * top.astype(np.intp))
        return full, np.bitwise_or.reduce(bits, axis=1) if fixed.shape[1] else np.zeros(len(fixed), dtype=np.int64)

    _, corner_fixed, corner_at_top, _ = box_systems(n, 1)[0]
    edge_free, edge_fixed, edge_at_top, _ = box_systems(n, 1)[1]
    corner_top, corner_rows = held(corner_fixed, corner_at_top)
    edge_top, edge_rows = held(edge_fixed, edge_at_top)
    if n >= 2:
        face_free, face_fixed, face_at_top, _ = box_systems(n, 2)[2]
        face_top, face_rows = held(face_fixed, face_at_top)
    else:
        face_free, face_top, face_rows = np.zeros((0, 2), dtype=np.intp), np.zeros((0, n)), np.zeros(0, np.int64)
    rows = np.concatenate([corner_rows, edge_rows | 1, edge_rows | 2, face_rows | 3])
    box_rows = np.concatenate([-np.eye(n), np.eye(n)])
    bit = np.arange(2 + 2 * n, dtype=np.int64)
    systems = _Systems(
        corner_top,
        edge_free[:, 0].copy(),
        edge_top,
        face_free.copy(),
        face_top,
        rows,
        box_rows,
        np.concatenate([corner_top, edge_top, face_top]),
        np.arange(len(edge_top)),
        np.arange(len(face_top))[:, None],
        np.ones(len(corner_top), dtype=bool),
        bit,
        np.left_shift(np.int64(1), bit),
    )
    for array in systems:
        array.setflags(write=False)  # shared by every caller, on every thread
    return systems


#: Regions with at most this many candidates (pairs times candidates per pair) keep their index
#: tables in a small cache (16 regions' shapes, 8 MB at most): for them, building the tables is a
#: good part of the time.
_CACHED_CANDIDATES = 1 << 16


def _pairs(count: int) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """``(q, r)`` for ``q < r < count``, in the order of ``itertools.combinations`` (read-only)."""
    return _cached_pairs(count) if count <= 64 else _pair_indices(count)


@lru_cache(maxsize=64)
def _cached_pairs(count: int) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    return _pair_indices(count)


def _pair_indices(count: int) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    q, r = (np.asarray(index, dtype=np.intp) for index in np.triu_indices(count, 1))
    q.setflags(write=False)  # shared by every caller, on every thread
    r.setflags(write=False)
    return q, r


def _pair_tables(n: int, count: int, start: int, stop: int) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """For the pairs ``start:stop`` of ``count`` hyperplanes (one: the pair ``(0, 0)``), in ``n`` dimensions.

    ``(K, 2)`` the pairs, and ``(K, C)`` each candidate's row in :func:`_clear_pieces`' table of
    points: the box corners, then ``E`` crossings per hyperplane, then ``F`` 2-face points per pair.
    Read-only.
    """
    pairs = max(1, count * (count - 1) // 2)
    if start == 0 and stop >= pairs and pairs * _systems_per_piece(n) <= _CACHED_CANDIDATES:
        return _cached_pair_tables(n, count)
    return _build_pair_tables(n, count, start, stop)


@lru_cache(maxsize=16)
def _cached_pair_tables(n: int, count: int) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    return _build_pair_tables(n, count, 0, max(1, count * (count - 1) // 2))


def _build_pair_tables(n: int, count: int, start: int, stop: int) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    systems = _piece_systems(n)
    corner_count, E, F = len(systems.corner_top), len(systems.edge_top), len(systems.face_top)
    qs, rs = _pairs(count) if count > 1 else (np.zeros(1, dtype=np.intp), np.zeros(1, dtype=np.intp))
    qs, rs = qs[start:stop], rs[start:stop]
    K = len(qs)
    index = np.empty((K, corner_count + 2 * E + F), dtype=np.intp)
    index[:, :corner_count] = np.arange(corner_count)
    index[:, corner_count : corner_count + E] = (E * qs + corner_count)[:, None] + np.arange(E)
    index[:, corner_count + E : corner_count + 2 * E] = (E * rs + corner_count)[:, None] + np.arange(E)
    index[:, corner_count + 2 * E :] = (corner_count + E * count + F * np.arange(K))[:, None] + np.arange(F)
    both = np.column_stack([qs, rs])
    for array in (both, index):
        array.setflags(write=False)  # shared by every caller, on every thread
    return both, index


_new = object.__new__


#: Candidates per block of pairs in :func:`_clear_pieces` (bounds its arrays to tens of MB).
_PIECE_CHUNK = 1 << 20
_SIDES = np.array([1, 2], dtype=np.intp)
_SIDES.setflags(write=False)
_HYPERPLANE_SIDE = np.zeros(1, dtype=np.intp)
_HYPERPLANE_SIDE.setflags(write=False)


@cache
def _tight_and_clear(n: int) -> NDArray[np.float64]:
    """``(2, 1)``: slacks within the first are rounding (``TIE_RTOL``), beyond the second clear.

    The second is ``max(IMPLICIT_RTOL, (2 + 2n)(2 sqrt(n) VERTEX_RTOL + TIE_RTOL))`` (see
    :func:`_clear_pieces`).
    """
    clear = max(IMPLICIT_RTOL, (2 + 2 * n) * (2 * math.sqrt(n) * VERTEX_RTOL + TIE_RTOL))
    value = np.array([[TIE_RTOL], [clear]])
    value.setflags(write=False)  # shared by every caller, on every thread
    return value


#: By side (0, 1, 2): the signs of (g_q, g_r) in the slacks of rows 0 and 1.
_SIGNS = np.array([[-1.0, 1.0], [1.0, -1.0], [-1.0, 1.0]])
_SIGNS.setflags(write=False)
_SIDE_SIGNS = _SIGNS[_SIDES]
_SIDE_SIGNS.setflags(write=False)
_HYPERPLANE_SIGNS = _SIGNS[_HYPERPLANE_SIDE]
_HYPERPLANE_SIGNS.setflags(write=False)


def _batched_pieces(
    unit_A: NDArray[np.float64],
    unit_b: NDArray[np.float64],
    lengths: NDArray[np.float64],
    scale: float,
    distinct: NDArray[np.intp],
) -> list[Piece]:
    """Every non-empty piece ``V_qr^1``, ``V_qr^2`` of one region at once (eq. 22-23), in ``pieces`` order.

    Pieces whose decisions are clear-cut come from :func:`_clear_pieces`, checked; the others
    (slacks near the tolerances) from :func:`_pieces_by_rank`, the reduction rule of
    ``reduction="enumerate"``, checked by :func:`_reproduces`. When the distinct hyperplanes are
    one, the region is that hyperplane within the box: one piece, ``q == r``, side 0.
    """
    if len(distinct) == 1:
        pair_q = pair_r = np.zeros(1, dtype=np.intp)
        sides = _HYPERPLANE_SIDE
    else:
        pair_q, pair_r = _pairs(len(distinct))
        sides = _SIDES
    clear, doubtful = _clear_pieces(unit_A, unit_b, lengths, scale, distinct, pair_q, pair_r, sides)
    pieces = clear.pieces(scale)
    if len(doubtful):
        pair, side = np.divmod(doubtful, len(sides))
        q, r = distinct[pair_q[pair]], distinct[pair_r[pair]]
        pieces += _pieces_by_rank(unit_A, unit_b, lengths, scale, q, r, sides[side], doubtful).pieces(scale)
        pieces.sort(key=lambda entry: entry[0])
    return [piece for _, piece in pieces]


def _clear_pieces(
    unit_A: NDArray[np.float64],
    unit_b: NDArray[np.float64],
    lengths: NDArray[np.float64],
    scale: float,
    distinct: NDArray[np.intp],
    pair_q: NDArray[np.intp],
    pair_r: NDArray[np.intp],
    sides: NDArray[np.intp],
) -> tuple[_PieceSet, NDArray[np.intp]]:
    """The pieces of the pairs ``(distinct[pair_q], distinct[pair_r])`` whose decisions are clear-cut.

    Each piece is ``box ∩ {row 0} ∩ {row 1}``, and its vertices are solutions of three kinds of
    systems (:class:`_Systems`): box corners, crossings of one hyperplane with a box edge, and
    crossings of both with a 2-face of the box. The second kind are solved once per hyperplane
    and the third once per pair, for both sides. A candidate is a vertex of a piece when it meets
    every row within ``VERTEX_RTOL``, and a row is active at it within ``VERTEX_RTOL``, as in
    ``reduction="enumerate"``. Everything is in units of the object's size.

    A piece is *clear-cut* when every slack at its vertices is within ``TIE_RTOL`` of zero
    (rounding) or beyond ``clear = max(IMPLICIT_RTOL, (2 + 2n)(2 sqrt(n) VERTEX_RTOL + TIE_RTOL))``
    (about 3e-7 for 3 fingers), so that no tolerance decides anything. Then:

    - vertices are told apart by their active rows: two with the same ones are one point (checked),
      and two with different ones differ by more than ``clear`` in some slack, so lie farther
      apart than ``VERTEX_RTOL``;
    - the piece is lower-dimensional exactly when some row is active at every vertex (its implicit
      equalities): were all vertices within ``VERTEX_RTOL`` of a hyperplane with normal ``u``
      without one, ``u`` would be a positive combination of the rows active at the vertex
      farthest along it, and the heaviest of those would have every slack below ``clear``, some
      of them above ``TIE_RTOL``;
    - a row is a facet (relative to the affine hull) exactly when its set of active vertices is
      not inside another row's: every proper face lies in a facet, and two faces of the same
      dimension are not nested. Up to 3 dimensions, counting the vertices is enough. No rank is
      computed.

    The kept rows must then cut out the same polytope: no candidate system of kept rows that meets
    the kept rows misses a dropped one, and every vertex is the solution of such a system (what
    :func:`_reproduces` checks, for all pieces at once). A piece that is not clear-cut, or fails
    that, is left to :func:`_pieces_by_rank`.

    Returns the clear pieces and the indices (into all pieces, pair by pair, side by side) of the
    others.
    """
    n = len(lengths)
    m = 2 + 2 * n
    systems = _piece_systems(n)
    tol = VERTEX_RTOL
    weights = systems.weights
    # Rows 0 and 1 have the slacks signs * (g_q, g_r): side 1 is {g_q >= 0, g_r <= 0}; side 2,
    # and side 0 (r == q: the hyperplane itself), the opposite.
    signs = _SIDE_SIGNS if len(sides) == 2 else _HYPERPLANE_SIGNS  # (S, 2)
    S = len(sides)
    a = unit_A[:, distinct]
    c = unit_b[distinct] / scale
    box = lengths / scale
    # The table shared by all pairs: box corners, then each hyperplane's crossings with the box edges
    # (one coefficient each: the 1 x 1 case of solve_small, regular when |coefficient| > SINGULAR_RTOL).
    corner_count, E, F = len(systems.corner_top), len(systems.edge_top), len(systems.face_top)
    bases = systems.top * box  # corners, then the edges' and 2-faces' points with free coordinates 0
    base_g = bases @ a + c
    corners, edge_base, face_base = bases[:corner_count], bases[corner_count : -F or None], bases[len(bases) - F :]
    coefficient = a[systems.edge_free].T  # (d, E)
    regular = np.abs(coefficient) > SINGULAR_RTOL
    x = base_g[corner_count : corner_count + E].T / np.where(regular, -coefficient, -1.0)
    crossing_valid = regular & (x >= -tol) & (x <= box[systems.edge_free] + tol)
    crossings = np.repeat(edge_base[None], len(distinct), axis=0)  # (d, E, n)
    crossings[:, systems.edge_index, systems.edge_free] = np.where(crossing_valid, x, 0.0)
    shared_points = np.concatenate([corners, crossings.reshape(-1, n)])
    shared_g = shared_points @ a + c
    shared_valid = np.concatenate([systems.corner_valid, crossing_valid.ravel()])
    # Per hyperplane and 2-face: the coefficients of the face's free coordinates, and -g at its base.
    face_system = np.concatenate([a[systems.face_free].transpose(2, 0, 1), -base_g[len(bases) - F :].T[..., None]], 2)
    face_upper = box[systems.face_free] + tol
    C = corner_count + 2 * E + F
    block = max(1, _PIECE_CHUNK // (S * C))
    parts: list[tuple[NDArray[Any], ...]] = []
    doubtful_parts = []
    for start in range(0, len(pair_q), block):
        qs, rs = pair_q[start : start + block], pair_r[start : start + block]
        K = len(qs)
        P = K * S
        both, index = _pair_tables(n, len(distinct), start, start + block)
        # Both hyperplanes' crossings with each 2-face of the box, shared by the pair's sides.
        system = face_system[both].transpose(0, 2, 1, 3)  # (K, F, row, 3)
        y, regular = solve_small(system[..., :2], system[..., 2])
        face_valid = regular & ((y >= -tol) & (y <= face_upper)).all(axis=2)
        face_points = np.repeat(face_base[None], K, axis=0)
        face_points[:, systems.face_index, systems.face_free] = np.where(face_valid[..., None], y, 0.0)
        table = np.concatenate([shared_points, face_points.reshape(-1, n)])
        # g_q, g_r at the candidates (at the 2-face ones, zero by construction).
        g = np.zeros((K, C, 2))
        g[:, : C - F, 0] = shared_g[index[:, : C - F], qs[:, None]]
        g[:, : C - F, 1] = shared_g[index[:, : C - F], rs[:, None]]
        valid = np.concatenate([shared_valid[index[:, : C - F]], face_valid], axis=1)  # (K, C)
        slack = (g[:, None] * signs[None, :, None, :]).reshape(P, C, 2)
        # A valid candidate is within VERTEX_RTOL of the box by construction: only rows 0 and 1 can
        # fail. Which of them do, as one number per candidate (0 for none; the same encoding as
        # that of the kept rows below, whatever the byte order).
        failing = (slack < -tol).view(np.uint16)[..., 0]
        valid = np.repeat(valid, S, axis=0)
        feasible = valid & (failing == 0)
        owner, candidate = feasible.nonzero()
        found = table[index[owner // S, candidate]]
        magnitude = np.abs(np.concatenate([slack[owner, candidate], found, box - found], axis=1))  # (Q, m)
        # The rows active at each candidate; a slack between TIE_RTOL and `clear` makes its piece doubtful
        # (so in a clear piece these are the rows within VERTEX_RTOL of tight, as elsewhere).
        masks, loose = ((magnitude[:, None, :] <= _tight_and_clear(n)) @ weights).T
        doubtful = np.zeros(P, dtype=bool)
        doubtful[owner[masks != loose]] = True

        # Vertices: feasible candidates, one per piece and set of active rows. The repeats of one
        # must agree within VERTEX_RTOL, each with the one before (as in distinct_box_vertices).
        keys = (owner << m) | masks
        ranked = keys.argsort(kind="stable")
        keys, owner, candidate, found = keys[ranked], owner[ranked], candidate[ranked], found[ranked]
        new = np.ones(len(keys), dtype=bool)
        new[1:] = keys[1:] != keys[:-1]
        apart = np.abs(found[1:] - found[:-1]).max(axis=1, initial=0.0) > tol
        doubtful[owner[1:][apart & ~new[1:]]] = True
        first = new.nonzero()[0]  # a candidate of each vertex
        X, vertex_owner, vertex_mask = found[first], owner[first], keys[first] & ((1 << m) - 1)
        # In each piece, in lexicographic order of coordinates rounded to 1e-10 (as distinct_box_vertices).
        # (Not clipped to the box: a clear vertex is within TIE_RTOL of it, and snapped below.)
        rounded = np.rint(X * 1e10)
        order = np.lexsort((*(rounded[:, i] for i in range(n - 1, -1, -1)), vertex_owner))
        X, vertex_owner, vertex_mask = X[order], vertex_owner[order], vertex_mask[order]
        counts = np.bincount(vertex_owner, minlength=P)
        starts = counts.cumsum() - counts
        nonempty = counts > 0
        active = (vertex_mask[:, None] & weights) != 0  # (G, m)
        if n <= 3:
            # Up to 3 dimensions, a face with 3 or more vertices has dimension 2 or more (no three
            # vertices are collinear), one with 2 dimension 1 or more: a proper face of a
            # k-dimensional piece is a facet exactly when it has k vertices or more. k is n, or
            # for a lower-dimensional piece one less than its number of vertices, at most n - 1.
            size = np.zeros((P, m), dtype=np.intp)
            if len(X):
                size[nonempty] = np.add.reduceat(active, starts[nonempty], axis=0, dtype=np.intp)
            implicit = (size == counts[:, None]) & nonempty[:, None]  # active at every vertex
            k = np.where(implicit.any(axis=1), np.minimum(counts - 1, n - 1), n)
            kept = implicit | ((size >= np.maximum(k, 1)[:, None]) & ~implicit)
        else:
            incidence = np.zeros((P, int(counts.max(initial=1)), m))
            incidence[vertex_owner, np.arange(len(X)) - starts[vertex_owner]] = active
            shared = incidence.transpose(0, 2, 1) @ incidence  # (P, m, m): vertices active on both rows
            size = shared[:, systems.bit, systems.bit]
            implicit = (size == counts[:, None]) & nonempty[:, None]  # active at every vertex
            row = (size > 0) & ~implicit
            inside = (shared == size[:, :, None]) & (size[:, None, :] > size[:, :, None]) & row[:, None, :]
            kept = implicit | (row & ~inside.any(axis=2))

        # The kept rows cut out the same polytope (what _reproduces checks), for every piece at once:
        # no system of kept rows that meets the kept rows misses a dropped one (only rows 0 and 1
        # can be missed), and every vertex is a solution of a system of kept rows.
        of_kept = (systems.rows & ~(kept @ weights)[:, None]) == 0  # (P, C)
        kept_pair = np.ascontiguousarray(kept[:, :2]).view(np.uint16)  # (P, 1): rows 0 and 1 kept
        doubtful |= (valid & of_kept & (failing != 0) & ((failing & kept_pair) == 0)).any(axis=1)
        if len(first):
            reached = np.logical_or.reduceat(of_kept[owner, candidate], first)[order]
            doubtful[vertex_owner[~reached]] = True

        good = nonempty & ~doubtful
        chosen = good.nonzero()[0]
        pair, side = np.divmod(chosen, S)
        # Every row of every piece: rows 0 and 1 are -signs * (a_q, a_r), their offsets signs * (b_q, b_r).
        rows = np.empty((K, S, m, n))
        rows[:, :, :2] = -signs[None, :, :, None] * a.T[both][:, None]
        rows[:, :, 2:] = systems.box_rows
        offsets = np.empty((K, S, m))
        offsets[:, :, :2] = signs * unit_b[distinct][both][:, None]
        offsets[:, :, 2 : 2 + n] = 0.0
        offsets[:, :, 2 + n :] = lengths
        # Snap what is within VERTEX_RTOL of a box face onto it (as _snap; this clips too).
        vertices = X * scale
        near = VERTEX_RTOL * scale
        vertices = np.where(vertices <= near, 0.0, np.where(vertices >= lengths - near, lengths, vertices))
        parts.append(
            (
                good,
                chosen + start * S,
                distinct[qs[pair]],
                distinct[rs[pair]],
                sides[side],
                vertices,
                counts,
                rows.reshape(P, m, n),
                offsets.reshape(P, m),
                kept,
            )
        )
        doubtful_parts.append(doubtful.nonzero()[0] + start * S if start else doubtful.nonzero()[0])
    arrays: tuple[NDArray[Any], ...]
    if len(parts) == 1:
        arrays, doubtful_all = parts[0], doubtful_parts[0]
    else:
        arrays = tuple(np.concatenate(column) for column in zip(*parts, strict=True))
        doubtful_all = np.concatenate(doubtful_parts)
    good_all, order_all, q_all, r_all, side_all, vertices_all, counts_all, rows_all, offsets_all, kept_all = arrays
    clear_set = _piece_set(
        good_all, order_all, q_all, r_all, side_all, vertices_all, counts_all, rows_all, offsets_all, kept_all, True
    )
    return clear_set, doubtful_all


def _pieces_by_rank(
    unit_A: NDArray[np.float64],
    unit_b: NDArray[np.float64],
    lengths: NDArray[np.float64],
    scale: float,
    q: NDArray[np.intp],
    r: NDArray[np.intp],
    side: NDArray[np.intp],
    order: NDArray[np.intp],
) -> _PieceSet:
    """The pieces ``(q, r, side)`` by batched vertex enumeration and affine ranks (the ``"enumerate"`` rule).

    Each piece is ``box ∩ {±g_q >= 0, ∓g_r >= 0}`` (side 0: ``g_q = 0``): two rows and the box,
    through one batched vertex enumeration (:func:`graspregion.polytope.box_vertices`, in units
    of the object's size); rows active at every vertex are implicit equalities, and a row is a
    facet when its active vertices span a face of dimension ``dim - 1`` (affine dimensions by
    batched SVDs). The kept rows are not checked (:func:`_reproduces` does that).
    """
    n = len(lengths)
    sign = np.where(side == 2, -1.0, 1.0)
    rows = np.stack([-sign[:, None] * unit_A[:, q].T, sign[:, None] * unit_A[:, r].T], axis=1)  # (P, 2, n)
    offsets = np.stack([sign * unit_b[q], -sign * unit_b[r]], axis=1)
    single = side == 0
    rows[single, 0], rows[single, 1] = unit_A[:, q[single]].T, -unit_A[:, q[single]].T
    offsets[single, 0], offsets[single, 1] = -unit_b[q[single]], unit_b[q[single]]
    P = len(q)
    box = np.ascontiguousarray(np.broadcast_to(lengths / scale, (P, n)))
    found = distinct_box_vertices(*box_vertices(rows, offsets / scale, box), rows, offsets / scale, box)
    count = found.counts
    V = max(int(count.max(initial=0)), 1)
    X = np.zeros((P, V, n))
    member = np.zeros((P, V), dtype=bool)
    X[found.owner, found.slot] = found.X * scale
    member[found.owner, found.slot] = True
    vertex_tol = VERTEX_RTOL * scale
    all_rows = np.concatenate(
        [rows, np.broadcast_to(-np.eye(n), (P, n, n)), np.broadcast_to(np.eye(n), (P, n, n))], axis=1
    )
    all_offsets = np.concatenate([offsets, np.zeros((P, n)), np.broadcast_to(lengths, (P, n))], axis=1)
    # The reduction of polytope_from_halfspaces(reduction="enumerate"), on the unsnapped vertices.
    slack = np.abs(all_offsets[:, None, :] - np.einsum("pvd,prd->pvr", X, all_rows))  # (P, V, m)
    slack = np.where(member[..., None], slack, 0.0)
    dim = affine_dimensions(X, member, vertex_tol)
    active = (slack <= vertex_tol) & member[..., None]
    implicit = np.all(np.where(member[..., None], slack <= IMPLICIT_RTOL * scale, True), axis=1) & (dim < n)[:, None]
    m = all_rows.shape[1]
    face_dims = affine_dimensions(
        np.repeat(X, m, axis=0), active.transpose(0, 2, 1).reshape(P * m, V), vertex_tol
    ).reshape(P, m)
    facets = active.any(axis=1) & ~implicit & (face_dims == dim[:, None] - 1)
    keep = count > 0
    return _piece_set(
        keep,
        order[keep],
        q[keep],
        r[keep],
        side[keep],
        _snap(X[member], lengths, vertex_tol),
        count,
        np.ascontiguousarray(all_rows),
        all_offsets,
        implicit | facets,
        checked=False,
    )


#: Most vertex systems the pieces of one region may take (about 30 s): each piece is two rows and
#: the box, ``sum_k C(n, k) 2^(n - k) C(2, k)`` systems.
PIECE_WORK_LIMIT = 30_000_000


@cache
def _systems_per_piece(n: int) -> int:
    return sum(math.comb(n, k) * 2 ** (n - k) * math.comb(2, k) for k in range(min(n, 2) + 1))


def _check_piece_work(distinct: int, n: int) -> None:
    pieces = max(1, distinct * (distinct - 1))
    systems = _systems_per_piece(n)
    if pieces * systems > PIECE_WORK_LIMIT:
        raise RequestTooLarge(
            f"the region has {distinct} distinct hyperplanes: its {pieces:,} pieces in {n} dimensions need "
            f"about {pieces * systems:.3g} vertex systems (limit {PIECE_WORK_LIMIT:.3g}); use fewer fingers "
            "(volumes, membership and forces need no pieces)"
        )


def _reproduces(A: NDArray[np.float64], b: NDArray[np.float64], vertices: NDArray[np.float64], scale: float) -> bool:
    """Whether the kept rows cut out the same polytope: the same vertices, within ``VERTEX_RTOL``."""
    return same_points(vertices_of(A, b, scale), vertices, VERTEX_RTOL * scale)


def _snap(vertices: NDArray[np.float64], lengths: NDArray[np.float64], near: float) -> NDArray[np.float64]:
    """Vertices within ``near`` of a box face are put exactly on it (linear solves leave ~1e-14); a new array."""
    snapped = np.minimum(np.maximum(vertices, 0.0), lengths)
    snapped[snapped <= near] = 0.0
    np.copyto(snapped, lengths, where=snapped >= lengths - near)
    return snapped


def _readonly(values: ArrayLike) -> NDArray[np.float64]:
    array = np.array(values, dtype=float)
    array.setflags(write=False)
    return array


from ._deprecation import moved_names  # noqa: E402

__getattr__ = moved_names(
    __name__,
    {
        "Analysis": "graspregion.analysis:Analysis",
        "Candidate": "graspregion.analysis:Candidate",
        "CandidateList": "graspregion.analysis:CandidateList",
        "analyze": "graspregion.analysis:analyze",
    },
)
