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
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._deprecation import renamed_keywords, warn_deprecated
from ._validate import check_placement_array
from .exceptions import InvalidInput
from .polytope import REDUCTIONS, Polytope, polytope_from_halfspaces
from .tolerances import LENGTH_RTOL, SAME_DIRECTION_ATOL, VERTEX_RTOL, VOLUME_ZERO_RTOL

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
        """Volume of the edge box, ``prod(L)``."""
        return float(np.prod(self._lengths))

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

        Their union is the region. Pieces may be lower-dimensional (points or segments of volume 0
        where hyperplanes meet on the box's boundary); pieces overlap, so their volumes do not add
        up to :attr:`volume`. Hyperplanes that coincide (``mu = 0`` often gives several span
        vectors with one line of action) are taken once, by their first index; when only one
        distinct hyperplane remains, the region is that hyperplane within the box and is returned
        as a single piece.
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
                lp_solver=self._lp_solver,
                reduction=self._reduction,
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
        """Vertices within ``VERTEX_RTOL`` of a box face are put exactly on it (linear solves leave ~1e-14)."""
        near = VERTEX_RTOL * self._scale
        snapped = np.clip(vertices, 0.0, self._lengths)
        snapped = np.where(snapped <= near, 0.0, snapped)
        snapped = np.where(snapped >= self._lengths - near, self._lengths, snapped)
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
