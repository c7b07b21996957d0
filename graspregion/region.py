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
from functools import cached_property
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
    box_vertices,
    distinct_box_vertices,
    polytope_from_halfspaces,
    same_points,
    vertices_of,
)
from .tolerances import IMPLICIT_RTOL, LENGTH_RTOL, SAME_DIRECTION_ATOL, VERTEX_RTOL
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

        The failing sets' volumes come from exact vertex enumeration and slicing or a
        triangulation in units of the object's size (:mod:`graspregion.volume`), whatever the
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
        found = _batched_pieces(self._unit_A, self._unit_b, self._lengths, self._scale, distinct)
        pieces = []
        for k, (q, r, side) in enumerate(zip(found.q.tolist(), found.r.tolist(), found.side.tolist(), strict=True)):
            vertices, A, b, defining_A, defining_b = found.piece(k)
            if not _reproduces(A, b, vertices, self._scale):
                # Near-degenerate slivers, where tolerances decide which rows are facets: the
                # LP reduction decides instead (as polytope_from_halfspaces does).
                polytope = polytope_from_halfspaces(defining_A, defining_b, scale=self._scale, reduction="lp")
                if polytope is None:
                    continue
                A, b = polytope.A_ub, polytope.b_ub
            pieces.append(
                Piece(
                    A_ub=_readonly(A),
                    b_ub=_readonly(b),
                    vertices=_readonly(vertices),
                    interior_point=_readonly(vertices.mean(axis=0)),
                    scale=self._scale,
                    defining_A_ub=_readonly(defining_A),
                    defining_b_ub=_readonly(defining_b),
                    q=q,
                    r=r,
                    side=side,
                )
            )
        return pieces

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
        same = np.max(np.abs(unit_A[:, :, None] - unit_A[:, None, :]), axis=0) <= SAME_DIRECTION_ATOL
        same &= np.abs(unit_b[:, None] - unit_b[None, :]) <= self._tol
        same &= np.tril(np.ones((J, J), dtype=bool), -1)
        return np.flatnonzero(~same.any(axis=1))

    def __repr__(self) -> str:
        return f"Region(fingers={self.fingers}, hyperplanes={self._A.shape[1]})"


class _PieceSet(NamedTuple):
    """The non-empty pieces of one region, found together (:func:`_batched_pieces`), in ``pieces`` order.

    ``vertices[p, :counts[p]]`` are piece ``p``'s vertices (snapped to the box); ``A[p]``, ``b[p]``
    every row of it (unit normals, ``[row of q, row of r, -e_1 .. -e_n, e_1 .. e_n]``, ``A x <=
    b``), ``irredundant[p]`` the rows kept (implicit equalities and facets).
    """

    q: NDArray[np.intp]
    r: NDArray[np.intp]
    side: NDArray[np.intp]
    vertices: NDArray[np.float64]
    counts: NDArray[np.intp]
    A: NDArray[np.float64]
    b: NDArray[np.float64]
    irredundant: NDArray[np.bool_]

    def piece(self, p: int) -> tuple[NDArray[np.float64], ...]:
        """``(vertices, A_ub, b_ub, defining_A_ub, defining_b_ub)`` of piece ``p``."""
        keep = self.irredundant[p]
        return self.vertices[p, : self.counts[p]], self.A[p][keep], self.b[p][keep], self.A[p], self.b[p]


def _batched_pieces(
    unit_A: NDArray[np.float64],
    unit_b: NDArray[np.float64],
    lengths: NDArray[np.float64],
    scale: float,
    distinct: NDArray[np.intp],
) -> _PieceSet:
    """Every non-empty piece ``V_qr^1``, ``V_qr^2`` of one region at once (eq. 22-23).

    Each piece is ``box ∩ {±g_q >= 0, ∓g_r >= 0}``: two rows and the box, so all of them go
    through one batched vertex enumeration (:func:`graspregion.polytope.box_vertices`, in units of
    the object's size), then the reduction rule of ``reduction="enumerate"``: rows active at
    every vertex are implicit equalities, and a row is a facet when its active vertices span a
    face of dimension ``dim - 1`` (affine dimensions by batched SVDs). When the distinct
    hyperplanes are one, the region is that hyperplane within the box: one piece, ``q == r``.
    """
    n = len(lengths)
    if len(distinct) == 1:
        q = r = distinct
        side = np.zeros(1, dtype=np.intp)
    else:
        pairs = np.array(list(itertools.combinations(distinct.tolist(), 2)), dtype=np.intp).reshape(-1, 2)
        q = np.repeat(pairs[:, 0], 2)
        r = np.repeat(pairs[:, 1], 2)
        side = np.tile(np.array([1, 2], dtype=np.intp), len(pairs))
    # side 1: -a_q . l <= c_q, a_r . l <= -c_r; side 2 the opposite; side 0: a_q . l = -c_q.
    sign = np.where(side == 2, -1.0, 1.0)
    rows = np.stack([-sign[:, None] * unit_A[:, q].T, sign[:, None] * unit_A[:, r].T], axis=1)  # (P, 2, n)
    offsets = np.stack([sign * unit_b[q], -sign * unit_b[r]], axis=1)
    if len(distinct) == 1:
        rows[:, 0], rows[:, 1] = unit_A[:, q].T, -unit_A[:, q].T
        offsets[:, 0], offsets[:, 1] = -unit_b[q], unit_b[q]
    P = len(q)
    box = np.ascontiguousarray(np.broadcast_to(lengths / scale, (P, n)))
    found = distinct_box_vertices(*box_vertices(rows, offsets / scale, box), rows, offsets / scale, box)
    count = found.counts
    V = max(int(count.max(initial=0)), 1)
    X = np.zeros((P, V, n))
    member = np.zeros((P, V), dtype=bool)
    X[found.owner, found.slot] = found.X * scale
    member[found.owner, found.slot] = True
    snapped = _snap(X, lengths, VERTEX_RTOL * scale)
    all_rows = np.concatenate(
        [rows, np.broadcast_to(-np.eye(n), (P, n, n)), np.broadcast_to(np.eye(n), (P, n, n))], axis=1
    )
    all_offsets = np.concatenate([offsets, np.zeros((P, n)), np.broadcast_to(lengths, (P, n))], axis=1)
    # The reduction of polytope_from_halfspaces(reduction="enumerate"), on the unsnapped vertices.
    slack = np.abs(all_offsets[:, None, :] - np.einsum("pvd,prd->pvr", X, all_rows))  # (P, V, m)
    slack = np.where(member[..., None], slack, 0.0)
    vertex_tol = VERTEX_RTOL * scale
    dim = affine_dimensions(X, member, vertex_tol)
    active = (slack <= vertex_tol) & member[..., None]
    implicit = np.all(np.where(member[..., None], slack <= IMPLICIT_RTOL * scale, True), axis=1) & (dim < n)[:, None]
    m = all_rows.shape[1]
    face_dims = affine_dimensions(
        np.repeat(X, m, axis=0), active.transpose(0, 2, 1).reshape(P * m, V), vertex_tol
    ).reshape(P, m)
    facets = active.any(axis=1) & ~implicit & (face_dims == dim[:, None] - 1)
    keep = count > 0
    vertices = np.where(member[..., None], snapped, np.nan)
    Vmax = int(count[keep].max(initial=0))
    return _PieceSet(
        q[keep],
        r[keep],
        side[keep],
        vertices[keep][:, :Vmax],
        count[keep],
        all_rows[keep],
        all_offsets[keep],
        (implicit | facets)[keep],
    )


#: Most vertex systems the pieces of one region may take (about 30 s): each piece is two rows and
#: the box, ``sum_k C(n, k) 2^(n - k) C(2, k)`` systems.
PIECE_WORK_LIMIT = 30_000_000


def _check_piece_work(distinct: int, n: int) -> None:
    pieces = max(1, distinct * (distinct - 1))
    systems = sum(math.comb(n, k) * 2 ** (n - k) * math.comb(2, k) for k in range(min(n, 2) + 1))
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
    """Vertices within ``near`` of a box face are put exactly on it (linear solves leave ~1e-14)."""
    snapped = np.clip(vertices, 0.0, lengths)
    snapped = np.where(snapped <= near, 0.0, snapped)
    return np.where(snapped >= lengths - near, lengths, snapped)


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
