"""Exact volumes of the failing sets, for one region or many at once (paper eq. 24).

A region's volume is ``prod(L) - vol(P+) - vol(P-)`` (:attr:`graspregion.region.Region.volume`),
where ``P+`` and ``P-`` are the placements at which every boundary function has one strict sign.
Every boundary function is monotone along every edge, with one sign ``s`` for the whole polygon
(``s A[i, j] >= 0``), so both failing sets become, after ``l -> L - l`` for one of them, sets of
one kind,

    D = {y in [0, L] : a_j . y <= c_j},   a_j >= 0,

down-closed: non-empty exactly when every ``c_j >= 0``, and then the corner ``0`` is a vertex.

1. *Pruning, exact and cheap.* ``c_j < 0`` for some ``j``: ``D`` is empty. ``c_j >= a_j . L``:
   the row never cuts the box and is dropped; when none is left ``D`` is the box. A row is then
   dropped when another row ``k`` already implies it within the box: the maximum of ``a_j . y``
   over ``box ∩ {a_k . y <= c_k}`` is a fractional knapsack, solved in closed form by LP duality,
   and ``j`` goes when that maximum is below ``c_j`` by ``IMPLIED_RTOL`` (size units), or when it
   repeats ``k``. Strict implication cannot be mutual, so no needed row is ever dropped. This
   leaves the one to three rows that matter in most failing sets. A coordinate that no row left
   uses adds its whole length and nothing to the fraction, so each set is measured in the
   coordinates its rows use (a 4-finger set is often 3-D, a 3-finger one 2-D). One row left: in
   closed form, nested exact quadrature (:func:`_one_row_fractions`); 2 coordinates: trapezoids
   on every breakpoint (:func:`_down_closed_areas`).
2. *3 dimensions: the facet formula*, ``vol = (1/3) sum_F dist(0, F) area(F)``, every term
   nonnegative, each facet's area a polygon's in closed form (:func:`_facet_fractions`), when the
   rows are at a sine of at least ``FACET_SINE`` from each other. Nearly parallel rows are
   sliced instead: ``vol_d(D) = integral of vol_(d-1)(D ∩ {y_d = t}) dt``. Between consecutive
   vertex heights the slice volume is a polynomial of degree ``d - 1`` in ``t``, so
   Gauss-Legendre quadrature with ``ceil(d / 2)`` nodes per segment is exact there, recursing down
   to intervals in closed form. No decision depends on a tolerance except which system solutions
   may be vertex heights, and an extra breakpoint costs time, never accuracy: the result is
   continuous in the data, whatever the degeneracy.
3. *4 dimensions: the edge formula*, the facet formula applied three times about the centre of
   the cube, ``vol = (1/24) sum_E W_E len(E)`` over the edges, each edge on a line of three
   constraints whose weight ``W_E`` is a closed form in them (:func:`_edge_fractions`): every
   candidate line is clipped in closed form, edges in more than three constraints are counted by
   a symbolic perturbation of the offsets, and a set with an ill-conditioned line or crossing
   (the ``EDGE_*`` tolerances) goes to the triangulation below.
4. *5 or more dimensions, and what the edge formula leaves: a pulling triangulation.* Vertices
   come from batched exact enumeration (:func:`graspregion.polytope.box_vertices`), refined in
   double-double precision where their systems are ill-conditioned so that incidences are exact;
   a face is the bit mask of the vertices on it; the simplices ``(w_D, w_F1, ..., last vertex)``
   of the complete chains of faces, each pulled from its first vertex, triangulate ``D``.
   Pulling from the corner ``0`` skips its lower box faces at once. Floating point decides only
   what it can: a slack beyond ``INCIDENCE_CLEAR_RTOL`` has the sign of its float value. In a
   *narrow* failing set (two constraint normals at a sine below ``NARROW_SINE``, as at small
   ``mu``) every closer one (floating point cannot tell ``0`` from ``1e-16``), and everywhere
   every possible vertex of a system with condition above ``CONDITION_MAX`` or a slack between
   ``INCIDENCE_TIGHT_RTOL`` and ``INCIDENCE_CLEAR_RTOL``, is decided in exact rational
   arithmetic on the float data; in a wide one, a slack within ``INCIDENCE_TIGHT_RTOL`` is
   rounding (a vertex where more than ``n`` constraints meet, split into a cluster ~1e-16 wide:
   one vertex again).

5. *One region* (:func:`region_fill_fraction`, ``Region.volume``): with 2 or 3 edges the unit
   cube's oriented boundary is clipped by the rows (each cut point shared by its two faces, so the
   boundary stays closed whatever a rounded sign decides) and the signed volume taken; with 4, a
   plain-float clipping of the cube with the rows pushed out by ``CLIP_PUSH_RTOL`` so that
   degenerate vertices split, certified vertex by vertex, and Lawrence's formula evaluated back at
   the data. Anything the certificate cannot vouch for (narrow failing sets at small ``mu``,
   ill-conditioned vertices) goes through the enumeration above.

No convex-hull code is called (no Qhull failure on flat sets) and nothing is sampled. Everything
is computed in units of the object's size, so the answer is the same at every scale; only the
final volume multiplies by ``prod(L)``.

Why not tolerance-based vertex incidence everywhere: at small ``mu`` the failing sets have
clusters of distinct vertices about 1e-9 of the size apart, and a triangulation whose incidences
are decided within ``VERTEX_RTOL`` was off by up to 20% of the box there (found against exact
rational arithmetic, ``tests/oracles/exact.py``). Nor within a far smaller tolerance where
hyperplanes meet at angles of about ``mu = 1e-8``: they put vertices 1e-8 apart along constraints
they are not on, at slacks of about 1e-16; counting those as incidences (as ``1e-12`` did
everywhere) gave a failing set twice its volume (issue 11). Why not exact incidences everywhere:
a cluster split by rounding is only consistent with every near-singular system of its set decided
exactly too, 180,000 of them for 5 fingers on a 12-gon (``mu = 0.4``); clusters are what wide sets
have, and the narrow sets' close slacks are what rounding cannot decide.
"""

from __future__ import annotations

import itertools
import math
import sys
from collections.abc import Iterator
from functools import cache
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._linalg import last_counts, last_max, last_min, last_sums
from .exceptions import InvalidInput
from .polytope import BoxVertices, box_systems, solve_small_det
from .tolerances import (
    CLIP_CONDITION_MAX,
    CLIP_PUSH_RTOL,
    CLIP_TYPE_CHANGE_MAX,
    CONDITION_MAX,
    EDGE_CONTAINS_RTOL,
    EDGE_CROSSING_SINE,
    EDGE_DECIDED_RTOL,
    EDGE_DEPENDENT_SINE,
    EDGE_LINE_SINE,
    EDGE_PERTURBATION_SURE,
    EDGE_PERTURBATION_ZERO,
    EXACT_SYSTEMS_MAX,
    FACET_SINE,
    HEIGHT_RTOL,
    IMPLIED_RTOL,
    IMPLIED_UNIT_RTOL,
    INCIDENCE_CLEAR_RTOL,
    INCIDENCE_TIGHT_RTOL,
    LAWRENCE_ERROR_RTOL,
    NARROW_SINE,
    REFINE_CONDITION,
    SAME_DIRECTION_ATOL,
    SIGN_RTOL,
    SYSTEM_CUT_RTOL,
    VOLUME_ZERO_RTOL,
)

__all__ = [
    "batched_fill_fractions",
    "failing_volumes",
    "polytope_volumes",
    "region_fill_fraction",
    "region_volume",
    "region_volumes",
    "representable_box_volume",
    "scaled_volume",
    "slice_volumes",
]

#: Working-set budget for one block of arrays (bytes): bounds peak memory whatever ``K`` is.
_BLOCK_BYTES = 48 << 20


# ============================================================================ volumes
def region_volumes(
    A: ArrayLike,
    b: ArrayLike,
    mask: ArrayLike,
    lengths: ArrayLike,
    scale: ArrayLike,
    *,
    fractions: bool = False,
) -> NDArray[np.float64]:
    """Exact region volumes ``prod(L) - vol(P+) - vol(P-)`` of many candidates (eq. 24).

    Parameters
    ----------
    A, b
        ``(K, n, Jmax)`` and ``(K, Jmax)`` hyperplanes, padded (:func:`batched_hyperplanes`).
        Every valid entry of ``A`` has one sign per candidate (as for any polygon's candidates).
    mask
        ``(K, Jmax)`` bool, the valid columns.
    lengths
        ``(K, n)`` edge lengths ``L``.
    scale
        The object's size (scalar or ``(K,)``): lengths are compared in its units.
    fractions
        Return ``volume / prod(L)`` instead of the volume (no overflow at extreme scales).

    Returns
    -------
    ``(K,)`` volumes (or fill fractions); 0 where below ``VOLUME_ZERO_RTOL`` of the box, and
    for candidates without hyperplanes.

    Raises
    ------
    ValueError
        When a candidate's ``A`` has entries of both signs (not a polygon's hyperplanes).
    """
    rows = np.asarray(A, dtype=float).transpose(0, 2, 1)
    fraction = batched_fill_fractions(rows, b, mask, lengths, scale)
    return fraction if fractions else fraction * _box_products(lengths)


def _box_products(lengths: ArrayLike) -> NDArray[np.float64]:
    """``prod(L)`` of each ``(K, n)`` row; beyond ~1e308 it overflows to inf, as Region.box_volume does."""
    with np.errstate(over="ignore"):
        return np.prod(np.asarray(lengths, dtype=float), axis=1)


def batched_fill_fractions(
    rows: ArrayLike, b: ArrayLike, mask: ArrayLike, lengths: ArrayLike, scale: ArrayLike
) -> NDArray[np.float64]:
    """:func:`region_volumes` as fill fractions, with the hyperplanes as rows: ``(K, Jmax, n)``.

    The layout of :func:`graspregion.hyperplanes.hyperplane_rows_batch` (``A[k, j]`` is
    hyperplane ``j``'s coefficients), which the whole-object path passes without transposing.
    """
    down, up = _failing_fractions(rows, b, mask, lengths, scale)
    fraction = 1.0 - (down + up)
    J = last_counts(np.ascontiguousarray(mask, dtype=bool))
    return np.where((fraction <= VOLUME_ZERO_RTOL) | (J == 0), 0.0, fraction)


def failing_volumes(
    A: ArrayLike, b: ArrayLike, mask: ArrayLike, lengths: ArrayLike, scale: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Volumes of the two failing sets as fractions of the box, and the box volume.

    Returns
    -------
    ``(down, up, box)``: ``down[k]`` is ``vol{s g_j <= 0 for all j} / prod(L)``, ``up[k]`` is
    ``vol{s g_j >= 0 for all j} / prod(L)`` (``s`` the orientation sign), ``box = prod(L)``.
    """
    down, up = _failing_fractions(np.asarray(A, dtype=float).transpose(0, 2, 1), b, mask, lengths, scale)
    return down, up, _box_products(lengths)


def _failing_fractions(
    rows: ArrayLike, b: ArrayLike, mask: ArrayLike, lengths: ArrayLike, scale: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Both failing sets' fractions of the box, for hyperplanes as ``(K, Jmax, n)`` rows."""
    rows = np.asarray(rows, dtype=float)
    b = np.asarray(b, dtype=float)
    mask = np.asarray(mask, dtype=bool)
    lengths = np.asarray(lengths, dtype=float)
    K, Jm, n = rows.shape
    scale = np.broadcast_to(np.asarray(scale, dtype=float), (K,))
    if K == 0 or Jm == 0:
        return np.zeros(K), np.zeros(K)
    a, c_down, c_up, L, reach = _down_closed_frame(rows, b, mask, lengths, scale)
    frac = _down_closed_fractions(a, np.concatenate([c_down, c_up]), L, reach)
    return frac[:K], frac[K:]


def _down_closed_frame(
    rows: NDArray[np.float64],
    b: NDArray[np.float64],
    mask: NDArray[np.bool_],
    lengths: NDArray[np.float64],
    scale: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Unit rows ``a >= 0`` (``(K, Jm, n)``), offsets of both failing sets, ``L`` in size units, and ``a . L``.

    With ``G_j = s g_j = a_j . l + s b_j`` nondecreasing: ``{G <= 0} = {a . l <= -s b}`` and
    ``{G >= 0}`` is, in ``y = L - l``, ``{a . y <= a . L + s b}``.
    """
    a = np.where(mask[:, :, None], rows, 0.0)
    s = np.where(np.einsum("kjn->k", a) < 0, -1.0, 1.0)
    a *= s[:, None, None]
    if a.min() < 0:  # rounding, or mixed signs: only then per candidate (two slow reductions)
        lowest = a.min(axis=(1, 2))
        if np.any(lowest < -SIGN_RTOL * np.maximum(a.max(axis=(1, 2)), -lowest)):
            raise ValueError("hyperplane coefficients of one candidate must all have one sign (eq. 14)")
    np.maximum(a, 0.0, out=a)
    norms = np.sqrt(np.einsum("kjn,kjn->kj", a, a))
    safe = np.where(mask & (norms > 0), norms, 1.0)
    a /= safe[:, :, None]
    L = lengths / scale[:, None]
    # A row of zeros is the constant b: it empties one failing set (0 <= -s b, or 0 <= s b, fails),
    # or neither, exactly as in the float data.
    sb = np.where(mask, s[:, None] * b / (safe * scale[:, None]), 0.0)
    reach = np.einsum("kjn,kn->kj", a, L)
    return a, -sb, reach + sb, L, reach


#: How the 3- and 4-finger failing sets drop implied rows before the facet and edge formulas, which
#: need no pairwise pass (an implied row adds a facet of area 0, or edges of length 0) and whose
#: cost grows with the rows left: measured on random_star(100, 0) with 3 fingers and
#: random_star(20, 0) with 4 (python -m benchmarks whole-object).
_FORMULA_PRUNING = {"pivots": 3, "pairs_from": 99}


def _down_closed_fractions(
    a: NDArray[np.float64], c: NDArray[np.float64], L: NDArray[np.float64], reach: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``vol{y in [0, L] : a_j . y <= c_j} / prod(L)`` for ``(K, Jm, n)`` rows ``a >= 0``.

    ``c`` is ``(P, Jm)`` with ``P`` a multiple of ``K``: set ``p`` has the rows and ``L`` of
    ``p % K`` (both failing sets share their rows; only the few sets with rows left to measure
    copy theirs). Padding rows are ``0 <= 0``. ``reach`` is ``(K, Jm)`` ``a . L``.
    """
    K, Jm, n = a.shape
    P = len(c)
    offsets = c.reshape(P // K, K, Jm)
    empty = (last_min(offsets) < 0).reshape(P)
    cuts = (offsets < reach).reshape(P, Jm) & ~empty[:, None]
    frac = np.where(empty, 0.0, 1.0)
    # Polytopes with the same number of rows left go through one call, whatever they started
    # with: fewer, larger batches (each call has a fixed cost, in rational arithmetic too).
    by_size: dict[int, list[tuple[NDArray[np.intp], NDArray[np.intp]]]] = {}
    for group, index in _by_count(cuts):  # index: each set's cutting rows, in order
        rows, offs = a[(group % K)[:, None], index], c[group[:, None], index]
        # The facet and edge formulas need no pairwise pass: a row other rows imply costs them one
        # more line per facet or a few more lines, less than the pass with two or more rows left.
        kept = _drop_implied(rows, offs, L[group % K], **(_FORMULA_PRUNING if n in (3, 4) else {}))
        for sub, columns in _by_count(kept):
            by_size.setdefault(columns.shape[1], []).append((group[sub], np.take_along_axis(index[sub], columns, 1)))
    deferred: list[_Sets] = []
    for parts in by_size.values():
        which = np.concatenate([part[0] for part in parts])
        index = np.concatenate([part[1] for part in parts])  # the rows each set keeps
        measured = _Sets(which, a[(which % K)[:, None], index], c[which[:, None], index], L[which % K])
        frac[which] = _fractions_by_dimension(measured, deferred)
    if deferred:
        frac[np.concatenate([sets.which for sets in deferred])] = _deferred_fractions(deferred)
    return frac


class _Sets(NamedTuple):
    """Down-closed sets ``{y in [0, L] : a_j . y <= c_j}``: their places ``which``, rows, offsets and boxes."""

    which: NDArray[np.intp]
    a: NDArray[np.float64]
    c: NDArray[np.float64]
    L: NDArray[np.float64]

    def take(self, index: NDArray[np.intp]) -> _Sets:
        return _Sets(self.which[index], self.a[index], self.c[index], self.L[index])


def _fractions_by_dimension(sets: _Sets, deferred: list[_Sets]) -> NDArray[np.float64]:
    """Fill fractions of down-closed sets of ``h`` cutting rows each (``(N, h, n)``), by the coordinates they use.

    A coordinate no row of a set uses contributes its whole length to the volume and nothing to
    the fraction, so each set is measured in the coordinates its rows use (a hyperplane of a
    span vector supported on two fingers has a zero coefficient at the others): 4-finger sets
    that are 3-D go through the facet formula, 3-D ones that are 2-D through trapezoids. The
    narrow 3-D sets, and the 4-D ones the edge formula cannot vouch for, are appended to
    ``deferred`` (NaN here), for one exact :func:`_deferred_fractions` per dimension.
    """
    N, h, n = sets.a.shape
    out = np.ones(N)
    for sub, index in _by_count(np.any(sets.a > 0, axis=1)):  # index: the coordinates used
        part = sets.take(sub)
        if index.shape[1] < n:
            part = part._replace(
                a=np.take_along_axis(part.a, index[:, None, :], axis=2), L=np.take_along_axis(part.L, index, axis=1)
            )
        out[sub] = _fractions_in(part, deferred)
    return out


def _fractions_in(sets: _Sets, deferred: list[_Sets]) -> NDArray[np.float64]:
    """Fill fractions of down-closed sets whose ``h`` rows cut the box and use every coordinate."""
    a, c, L = sets.a, sets.c, sets.L
    N, h, d = a.shape
    if h == 1 and d <= 4:  # nested quadrature grows like 2^(d^2 / 2)
        return _one_row_fractions(a[:, 0], c[:, 0], L)
    if d == 2:
        return _down_closed_areas(a, c, L) / np.prod(L, axis=1)
    if d == 4:
        out, trusted = _edge_fractions(a * L[:, None, :], c)
        doubtful = np.flatnonzero(~trusted)
        if len(doubtful):
            deferred.append(sets.take(doubtful))
            out[doubtful] = np.nan
        return out
    if d != 3:
        return polytope_volumes(a, c, L) / np.prod(L, axis=1)
    out = np.full(N, np.nan)
    w = a * L[:, None, :]  # in unit-cube coordinates, where the facet formula works
    wide = ~_narrow(w, FACET_SINE, axes=False)
    out[wide] = _facet_fractions(w[wide], c[wide])
    narrow = np.flatnonzero(~wide)
    if not len(narrow):
        return out
    # Most nearly parallel rows are a row and a farther copy of it, which every pair's test drops.
    for chosen, index in _by_count(_drop_implied_pairs(a[narrow], c[narrow], L[narrow])):
        sub = narrow[chosen]
        if index.shape[1] == h:  # nothing implied: sliced, with the other blocks' (NaN until then)
            deferred.append(sets.take(sub))
            continue
        rows, offsets = _rows_at(a[sub], c[sub], index)
        out[sub] = _fractions_in(_Sets(sets.which[sub], rows, offsets, L[sub]), deferred)
    return out


def _deferred_fractions(parts: list[_Sets]) -> NDArray[np.float64]:
    """Fill fractions of sets left for the exact methods: one call per dimension, padded with rows ``0 <= 1``.

    The narrow 3-D sets are sliced, the 4-D ones enumerated (:func:`polytope_volumes`); in the
    order of ``parts``.
    """
    out = [np.empty(len(part.which)) for part in parts]
    for d in sorted({part.a.shape[2] for part in parts}):
        chosen = [k for k, part in enumerate(parts) if part.a.shape[2] == d]
        values = _padded_exact_fractions([parts[k] for k in chosen])
        bounds = np.cumsum([0] + [len(parts[k].which) for k in chosen])
        for k, start, stop in zip(chosen, bounds[:-1], bounds[1:], strict=True):
            out[k] = values[start:stop]
    return np.concatenate(out)


def _padded_exact_fractions(parts: list[_Sets]) -> NDArray[np.float64]:
    """Fill fractions of sets of one dimension and any numbers of rows: padded, then by rows left.

    The 4-D ones are few (what the edge formula could not vouch for) and their enumeration has a
    high fixed cost, so they go through one call, padding and all.
    """
    h = max(part.a.shape[1] for part in parts)
    rows = np.concatenate([np.pad(part.a, ((0, 0), (0, h - part.a.shape[1]), (0, 0))) for part in parts])
    offsets = np.concatenate(
        [np.pad(part.c, ((0, 0), (0, h - part.c.shape[1])), constant_values=1.0) for part in parts]
    )
    L = np.concatenate([part.L for part in parts])
    if rows.shape[2] == 4:
        return polytope_volumes(rows, offsets, L) / np.prod(L, axis=1)  # padding rows cut no face
    kept = _drop_implied_pairs(rows, offsets, L)  # and the padding: 0 <= 1 is implied by anything
    out = np.empty(len(rows))
    for sub, index in _by_count(kept):
        sub_rows, sub_offs = _rows_at(rows[sub], offsets[sub], index)
        out[sub] = polytope_volumes(sub_rows, sub_offs, L[sub]) / np.prod(L[sub], axis=1)
    return out


#: For each coordinate of a 3-D set, the other two, in order.
_OTHER_TWO = np.array([[1, 2], [0, 2], [0, 1]])


def _facet_fractions(w: NDArray[np.float64], c: NDArray[np.float64]) -> NDArray[np.float64]:
    """``vol{u in [0, 1]^3 : w_j . u <= c_j}`` for ``(N, h, 3)`` rows ``w >= 0``, ``c >= 0``, by its facets.

    A polytope's volume is ``(1/3) sum_F dist(0, F) area(F)`` over its facets (the cones from
    the origin over them tile it). The facets on ``u_i = 0`` pass through the origin and add
    nothing; the top faces ``u_i = 1`` are down-closed polygons, at distance 1
    (:func:`_down_closed_areas`); row ``j``'s facet, at distance ``c_j / |w_j|``, projects onto
    the coordinates other than its largest ``k`` with area factor ``w_jk / |w_j|``, so it adds
    ``c_j area_k(F_j) / w_jk``, the projection a polygon in the unit square
    (:func:`_polygon_areas`). Every term is nonnegative, so nothing cancels. A row that other
    rows imply adds a facet of area 0.

    Rounding moves a projected facet's edge by about ``eps / sine`` where two rows are at that
    sine (the edge comes from eliminating ``u_k`` between them; the other edges are the data),
    so callers pass only sets whose rows are at a sine of at least ``FACET_SINE`` (the rest are
    sliced).
    """
    N, h, _ = w.shape
    offsets = np.concatenate([c - w[:, :, i] for i in range(3)])  # (3 N, h): on the top faces
    face = np.flatnonzero(last_min(offsets) >= 0)  # the others are empty (most, at small failing sets)
    top = np.zeros(3 * N)
    rows = np.concatenate([w[:, :, _OTHER_TWO[i]] for i in range(3)])[face]
    top[face] = _down_closed_areas(rows, offsets[face], np.ones((len(face), 2)))
    k = np.argmax(w, axis=2)  # (N, h): facet j is projected along its row's largest coordinate
    p, q = _OTHER_TWO[k, 0], _OTHER_TWO[k, 1]
    facet = np.arange(h)
    others = _other_rows(h)  # (h, h - 1)
    poly, row = np.arange(N)[:, None, None], others[None]
    # [n, j, l]: row others[j, l]'s coefficients along facet j's axes k, p, q.
    along_k, along_p, along_q = (w[poly, row, axis[:, :, None]] for axis in (k, p, q))
    wk, wp, wq = (w[np.arange(N)[:, None], facet, axis] for axis in (k, p, q))
    ratio = along_k / wk[:, :, None]
    # On facet j, u_k = (c_j - w_jp x - w_jq y) / w_jk: 0 <= u_k <= 1, and every other row.
    alpha = np.concatenate([wp[..., None], -wp[..., None], along_p - ratio * wp[:, :, None]], axis=2)
    beta = np.concatenate([wq[..., None], -wq[..., None], along_q - ratio * wq[:, :, None]], axis=2)
    gamma = np.concatenate([c[..., None], (wk - c)[..., None], c[:, others] - ratio * c[:, :, None]], axis=2)
    areas = _polygon_areas(*(x.reshape(N * h, h + 1) for x in (alpha, beta, gamma))).reshape(N, h)
    return (top.reshape(3, N).sum(axis=0) + last_sums(c * areas / wk)) / 3.0


@cache
def _other_rows(h: int) -> NDArray[np.intp]:
    """``(h, h - 1)``: row ``j``'s others, in order (read-only, shared)."""
    table = np.array([[row for row in range(h) if row != j] for j in range(h)], dtype=np.intp).reshape(h, h - 1)
    table.setflags(write=False)
    return table


def _polygon_areas(
    alpha: NDArray[np.float64], beta: NDArray[np.float64], gamma: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Areas of ``{(x, y) in [0, 1]^2 : alpha_l x + beta_l y <= gamma_l for all l}`` for ``(M, m)`` lines.

    Over ``x`` the polygon's height ``max(0, min(1, upper lines) - max(0, lower lines))`` is
    piecewise linear, with its kinks among the points where two lines, or a line and
    ``y = 0`` or ``y = 1``, cross: the trapezoid rule on all of them is exact. A line with
    ``|beta| <= 2^-50 |alpha|`` is taken as vertical (it moves by at most ``2^-50`` in ``x``).
    """
    M, m = alpha.shape
    upright = np.abs(beta) <= 2.0**-50 * np.abs(alpha)
    i, j = np.triu_indices(m, 1)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        bound = gamma / alpha
        high = np.minimum(1.0, last_min(np.where(upright & (alpha > 0), bound, np.inf)))
        low = np.maximum(0.0, last_max(np.where(upright & (alpha < 0), bound, -np.inf)))
        never = (last_counts(upright & (alpha == 0) & (gamma < 0)) > 0) | ~(high > low)
        safe = np.where(upright, 1.0, beta)
        start, slope = gamma / safe, alpha / safe  # y = start - slope x
        x = np.concatenate(
            [
                low[:, None],
                high[:, None],
                start / slope,
                (start - 1.0) / slope,
                (start[:, i] - start[:, j]) / (slope[:, i] - slope[:, j]),
            ],
            axis=1,
        )
        x = np.sort(np.clip(np.where(np.isnan(x), low[:, None], x), low[:, None], high[:, None]), axis=1)
        top = np.ones_like(x)
        bottom = np.zeros_like(x)
        upper = (beta > 0) & ~upright
        lower = (beta < 0) & ~upright
        for line in range(m):  # one (M, P) array at a time: the (m, M, P) one falls out of cache
            y = start[:, line, None] - slope[:, line, None] * x
            np.fmin(top, y, out=top, where=upper[:, line, None])
            np.fmax(bottom, y, out=bottom, where=lower[:, line, None])
    height = np.maximum(top - bottom, 0.0)
    area = 0.5 * last_sums((height[:, 1:] + height[:, :-1]) * np.diff(x, axis=1))
    return np.where(never, 0.0, area)


def _one_row_fractions(a: NDArray[np.float64], c: NDArray[np.float64], L: NDArray[np.float64]) -> NDArray[np.float64]:
    """``vol{y in [0, L] : a . y <= c} / prod(L)`` for one row ``a >= 0`` per set (``(N, n)``, ``c >= 0``).

    Most failing sets keep one row. In coordinates ``u_i = y_i / L_i`` the row is
    ``sum_i w_i u_i <= c`` with ``w_i = a_i L_i``, ordered increasing; the measure is integrated
    exactly over the largest coordinate, ``int_0^1 f(c - w_n t) dt``, between the breakpoints
    where ``c - w_n t`` is a sum of a subset of the others' ``w`` (there the integrand, a
    polynomial of degree ``n - 1``, changes), by Gauss-Legendre with ``ceil(n / 2)`` nodes per
    segment, down to two coordinates in closed form (:func:`_unit_square_fraction`). No
    inclusion-exclusion, whose terms cancel when a ``w_i`` is small: every step adds
    nonnegative terms.
    """
    w = np.sort(a * L, axis=1)
    return _unit_box_fraction(w, c)


def _unit_box_fraction(w: NDArray[np.float64], c: NDArray[np.float64]) -> NDArray[np.float64]:
    """``vol{u in [0, 1]^n : w . u <= c}`` for ``(M, n)`` sorted ``w >= 0`` (the largest positive)."""
    M, n = w.shape
    if n == 1:
        return _unit_interval_fraction(w[:, 0], c)
    if n == 2:
        return _unit_square_fraction(w[:, 0], w[:, 1], c)
    last = w[:, -1]
    rest = w[:, :-1]
    subsets = np.array(list(itertools.product((0.0, 1.0), repeat=n - 1))).T  # (n - 1, 2^(n-1))
    sums = rest @ subsets  # (M, 2^(n-1))
    positive = last > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        breaks = np.where(positive[:, None], (c[:, None] - sums) / np.where(positive, last, 1.0)[:, None], 0.0)
    points = np.sort(np.concatenate([np.zeros((M, 1)), np.ones((M, 1)), np.clip(breaks, 0.0, 1.0)], axis=1), axis=1)
    width = np.diff(points, axis=1)  # (M, S)
    nodes, weights = _GAUSS[(n + 1) // 2]
    t = points[:, :-1, None] + width[:, :, None] * nodes  # (M, S, g)
    inner_c = (c[:, None, None] - last[:, None, None] * t).reshape(-1)
    inner_w = np.repeat(rest, t.shape[1] * t.shape[2], axis=0)
    values = _unit_box_fraction(inner_w, inner_c).reshape(t.shape)
    return np.einsum("ms,msg->m", width, weights * values)


def _unit_interval_fraction(w: NDArray[np.float64], c: NDArray[np.float64]) -> NDArray[np.float64]:
    """``|{u in [0, 1] : w u <= c}|``."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(w > 0, np.clip(c / np.where(w > 0, w, 1.0), 0.0, 1.0), np.where(c >= 0, 1.0, 0.0))


def _unit_square_fraction(
    w1: NDArray[np.float64], w2: NDArray[np.float64], c: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Area of ``{u in [0, 1]^2 : w1 u1 + w2 u2 <= c}`` for ``0 <= w1 <= w2``, in closed form.

    ``int_0^1 clip((c - w1 u1) / w2, 0, 1) du1``: 1 up to ``p = (c - w2) / w1``, the line down to
    ``q = c / w1``, 0 beyond (each clipped to ``[0, 1]``). The line's part is its width times its
    mean height ``(c - w1 (p + q) / 2) / w2``, which lies in ``[0, 1]``: the cancellation in it is
    at most the rounding of ``c <= w1 + w2 <= 2 w2``, relative to 1.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        steep = w1 > 0
        safe1 = np.where(steep, w1, 1.0)
        p = np.where(steep, np.clip((c - w2) / safe1, 0.0, 1.0), 0.0)
        q = np.where(steep, np.clip(c / safe1, 0.0, 1.0), 1.0)
        safe2 = np.where(w2 > 0, w2, 1.0)
        mean = np.where(steep, (c - 0.5 * w1 * (p + q)) / safe2, c / safe2)
        flat = np.where(w2 > 0, np.clip(mean, 0.0, 1.0), np.where(c >= 0, 1.0, 0.0))
        return np.where(steep, p + (q - p) * np.clip(mean, 0.0, 1.0), flat)


def _rows_at(
    a: NDArray[np.float64], c: NDArray[np.float64], index: NDArray[np.intp]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Each polytope's rows ``index`` (``(N, k)``) of ``(N, h, n)`` rows and ``(N, h)`` offsets."""
    return np.take_along_axis(a, index[:, :, None], axis=1), np.take_along_axis(c, index, axis=1)


def _by_count(mask: NDArray[np.bool_], least: int = 1) -> Iterator[tuple[NDArray[np.intp], NDArray[np.intp]]]:
    """The rows of ``(N, h)`` ``mask`` grouped by their number ``k >= least`` of true entries, increasing.

    Yields ``(rows, columns)``: the rows with ``k``, and ``(len(rows), k)`` the columns of their
    true entries, in order.
    """
    counts = last_counts(mask)
    for count in np.unique(counts[counts >= least]).tolist():
        rows = np.flatnonzero(counts == count)
        yield rows, np.nonzero(mask[rows])[1].reshape(len(rows), count)  # row-major: each row's, in order


def _drop_implied(
    a: NDArray[np.float64], c: NDArray[np.float64], L: NDArray[np.float64], *, pivots: int = 1, pairs_from: int = 2
) -> NDArray[np.bool_]:
    """Which of the ``h`` cutting rows (``(N, h, n)``, ``a >= 0``, ``c >= 0``) are still needed.

    Row ``j`` is implied by row ``k`` when ``max{a_j . y : 0 <= y <= L, a_k . y <= c_k} < c_j``.
    That LP is a fractional knapsack; by duality its optimum is
    ``min over lambda >= 0 of lambda c_k + sum_i L_i max(0, a_ji - lambda a_ki)``, a convex
    piecewise-linear function whose minimum is at ``0`` or at a breakpoint ``a_ji / a_ki``.

    Most sets keep one row: first every row is tested against one pivot per set, the row that
    leaves the least of the box's diagonal (``c_k / a_k . L`` smallest), then, up to ``pivots``
    rounds, the rows left against the next such row, in the sets with more than two rows left.
    Only the sets with at least ``pairs_from`` rows left go through every pair
    (:func:`_drop_implied_pairs`). A row a pivot drops is implied by it, and a pivot is never
    dropped but by the pairs, by a kept row: every dropped row is implied by a kept one.
    """
    N, h, n = a.shape
    if h == 1:
        return np.ones((N, 1), dtype=bool)
    reach = np.einsum("phn,pn->ph", a, L)
    order = c / np.where(reach > 0, reach, 1.0)
    kept = np.ones((N, h), dtype=bool)
    chosen = np.zeros((N, h), dtype=bool)
    sets = np.arange(N)
    by_coordinate = np.ascontiguousarray(a.transpose(2, 0, 1))  # (n, N, h)
    by_coordinate_L = np.ascontiguousarray(L.T)[:, :, None]  # (n, N, 1)
    for step in range(pivots):
        if step:
            sets = sets[last_counts(kept[sets]) > 2]
            if not len(sets):
                break
        pivot = np.argmin(np.where(kept[sets] & ~chosen[sets], order[sets], np.inf), axis=1)
        chosen[sets, pivot] = True
        rows_j, lengths = (
            (by_coordinate, by_coordinate_L) if not step else (by_coordinate[:, sets], by_coordinate_L[:, sets])
        )
        beaten = _implied_by_coordinate(
            rows_j, by_coordinate[:, sets, pivot][:, :, None], c[sets], c[sets, pivot][:, None], lengths
        )  # (S, h)
        kept[sets] &= ~beaten | chosen[sets]
    for group, index in list(_by_count(kept, least=max(2, pairs_from))):  # listed first: the loop rewrites kept
        rows, offsets = _rows_at(a[group], c[group], index)
        still = _drop_implied_pairs(rows, offsets, L[group])
        sub = kept[group]
        np.put_along_axis(sub, index, still, axis=1)
        kept[group] = sub
    return kept


def _implied(
    aj: NDArray[np.float64],
    ak: NDArray[np.float64],
    cj: NDArray[np.float64],
    ck: NDArray[np.float64],
    L: NDArray[np.float64],
) -> NDArray[np.bool_]:
    """Whether row ``j`` is implied by row ``k`` (or repeats it), broadcast: rows ``(..., n)``, offsets ``(...)``."""
    # One contiguous array per coordinate: strided views are several times slower to combine.
    rows_j, rows_k, lengths = (np.ascontiguousarray(np.moveaxis(x, -1, 0)) for x in (aj, ak, L))
    return _implied_by_coordinate(rows_j, rows_k, cj, ck, lengths)


def _implied_by_coordinate(
    rows_j: NDArray[np.float64],
    rows_k: NDArray[np.float64],
    cj: NDArray[np.float64],
    ck: NDArray[np.float64],
    lengths: NDArray[np.float64],
) -> NDArray[np.bool_]:
    """:func:`_implied` with the rows and lengths coordinate first: ``(n, ...)``."""
    n = len(rows_j)
    positive = rows_k > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        breaks = np.where(positive, rows_j / np.where(positive, rows_k, 1.0), 0.0)
    # The dual at lam = 0 (the reach of row j) and at each breakpoint a_jm / a_km (a_km > 0),
    # where coordinate m's own term is 0 (up to a rounding far below IMPLIED_RTOL).
    best = sum(lengths[i] * rows_j[i] for i in range(n))
    # Every breakpoint m at once, coordinate by coordinate: dual[m] = lam_m c_k + sum over i != m
    # of L_i max(0, a_ji - lam_m a_ki), summed in the order of i (the i = m term is set to 0).
    dual = breaks * ck
    term = np.empty(np.broadcast_shapes(breaks.shape, rows_k.shape[1:]))
    for i in range(n):
        np.multiply(breaks, rows_k[i], out=term)
        np.subtract(rows_j[i], term, out=term)
        np.maximum(term, 0.0, out=term)
        term *= lengths[i]
        term[i] = 0.0
        dual += term
    for m in range(n):
        best = np.minimum(best, np.where(positive[m], dual[m], np.inf))
    implied = best < cj - IMPLIED_RTOL
    same = np.max(np.abs(rows_j - rows_k), axis=0) <= SAME_DIRECTION_ATOL
    return np.asarray(implied | (same & (np.abs(ck - cj) <= IMPLIED_RTOL)))


def _drop_implied_pairs(a: NDArray[np.float64], c: NDArray[np.float64], L: NDArray[np.float64]) -> NDArray[np.bool_]:
    """:func:`_drop_implied` by every pair of rows."""
    N, h, n = a.shape
    beaten = _implied(a[:, :, None, :], a[:, None, :, :], c[:, :, None], c[:, None, :], L[:, None, None, :])
    beaten &= ~np.eye(h, dtype=bool)[None]  # [p, j, k]: k makes j redundant
    # A row goes only when a row that nothing beats makes it redundant: every dropped row is
    # then implied by a kept one, whatever rounding does to the pairwise tests (a cycle of
    # mutual "implications" keeps all its rows). Implication is transitive, so a row beaten
    # through a chain is also beaten by the chain's unbeaten end.
    unbeaten: NDArray[np.bool_] = ~np.any(beaten, axis=2)
    return ~np.any(beaten & unbeaten[:, None, :], axis=2)


def _masks(vertices: BoxVertices, N: int) -> tuple[NDArray[np.uint64], NDArray[np.uint64]]:
    """Bit masks of the vertices on each constraint (``(N, m, W)``) and of all vertices (``(N, W)``)."""
    m = vertices.active.shape[1]
    W = max(1, -(-int(vertices.counts.max(initial=0)) // 64))
    word = vertices.slot // 64
    bit = np.left_shift(np.uint64(1), (vertices.slot % 64).astype(np.uint64))
    everything = np.zeros(N * W, dtype=np.uint64)
    np.bitwise_or.at(everything, vertices.owner * W + word, bit)
    g, r = np.nonzero(vertices.active)
    incidence = np.zeros(N * m * W, dtype=np.uint64)
    np.bitwise_or.at(incidence, (vertices.owner[g] * m + r) * W + word[g], bit[g])
    return incidence.reshape(N, m, W), everything.reshape(N, W)


def _lowest_bit(words: NDArray[np.uint64]) -> NDArray[np.intp]:
    """Index of the lowest set bit of each multiword mask (``(..., W)``, non-zero)."""
    W = words.shape[-1]
    if W == 1:
        w = words[..., 0]
        return np.bitwise_count((w & (~w + np.uint64(1))) - np.uint64(1)).astype(np.intp)
    first = np.argmax(words != 0, axis=-1)
    w = np.take_along_axis(words, first[..., None], axis=-1)[..., 0]
    return 64 * first + np.bitwise_count((w & (~w + np.uint64(1))) - np.uint64(1)).astype(np.intp)


def _has_bit(words: NDArray[np.uint64], index: NDArray[np.intp]) -> NDArray[np.bool_]:
    """Whether bit ``index`` (broadcast over the leading axes) is set in ``words`` (``(..., W)``)."""
    if words.shape[-1] == 1:
        word = words[..., 0]
    else:
        word = np.take_along_axis(words, np.broadcast_to((index // 64)[..., None], words.shape[:-1] + (1,)), axis=-1)[
            ..., 0
        ]
    return ((word >> (index % 64).astype(np.uint64)) & np.uint64(1)).astype(bool)


def _popcount(words: NDArray[np.uint64]) -> NDArray[np.intp]:
    if words.shape[-1] == 1:
        return np.bitwise_count(words[..., 0]).astype(np.intp)
    return np.bitwise_count(words).sum(axis=-1, dtype=np.intp)


def _distinct_children(
    children: NDArray[np.uint64], ok: NDArray[np.bool_]
) -> tuple[NDArray[np.intp], NDArray[np.uint64]]:
    """Parent index and mask of each distinct valid child (``children`` is ``(F, m, W)``)."""
    F, m, W = children.shape
    if W == 1:
        masks = np.where(ok, children[..., 0], np.uint64(0))
        masks = np.sort(masks, axis=1)
        first = masks != 0
        first[:, 1:] &= masks[:, 1:] != masks[:, :-1]
        parent, slot = np.nonzero(first)
        return parent, masks[parent, slot][:, None]
    same = np.all(children[:, :, None, :] == children[:, None, :, :], axis=3)
    same &= ok[:, None, :] & np.tril(np.ones((m, m), dtype=bool), -1)[None]
    first = ok & ~same.any(axis=2)
    parent, slot = np.nonzero(first)
    return parent, children[parent, slot]


def _pulling_volumes(vertices: BoxVertices, N: int, n: int) -> NDArray[np.float64]:
    """Volumes of ``N`` polytopes from their vertices and incidences: the pulling triangulation.

    One level of faces at a time: a face is a vertex mask with its chain of pulled vertices;
    its children are its intersections with the constraints that leave out its pulled (first)
    vertex, with at least ``n - level + 1`` vertices (fewer cannot span a face of that
    dimension, and would only add flat simplices), each distinct mask once.
    """
    inc, everything = _masks(vertices, N)
    faces_poly = np.flatnonzero(vertices.counts > 0)
    masks = everything[faces_poly]  # (F, W)
    pulled = _lowest_bit(masks)
    chain = pulled[:, None]
    count = _popcount(masks)
    for level in range(1, n):
        children = masks[:, None, :] & inc[faces_poly]  # (F, m, W)
        sizes = _popcount(children)
        ok = (sizes >= n - level + 1) & (sizes < count[:, None]) & ~_has_bit(children, pulled[:, None])
        parent, masks = _distinct_children(children, ok)
        faces_poly = faces_poly[parent]
        pulled = _lowest_bit(masks)
        chain = np.column_stack([chain[parent], pulled])
        count = _popcount(masks)
    # Edges: the last vertex is the one that is not pulled (a true edge has exactly two).
    parent = np.arange(len(masks))
    rest = masks.copy()
    rows = np.arange(len(masks))
    rest[rows, pulled // 64] &= ~np.left_shift(np.uint64(1), (pulled % 64).astype(np.uint64))
    odd = np.flatnonzero(count > 2)
    if len(odd):
        # Rounding left a third vertex on an edge: split it by the constraints, as above.
        children = masks[odd][:, None, :] & inc[faces_poly[odd]]
        sizes = _popcount(children)
        ok = (sizes >= 1) & (sizes < count[odd][:, None]) & ~_has_bit(children, pulled[odd][:, None])
        sub_parent, sub_masks = _distinct_children(children, ok)
        regular = np.flatnonzero(count <= 2)
        parent = np.concatenate([regular, odd[sub_parent]])
        rest = np.concatenate([rest[regular], sub_masks])
    alive = _popcount(rest) > 0
    parent, rest = parent[alive], rest[alive]
    simplices = np.column_stack([chain[parent], _lowest_bit(rest)])  # (S, n + 1)
    poly = faces_poly[parent]
    corners = vertices.X[vertices.first[poly][:, None] + simplices]  # (S, n + 1, n)
    edges = corners[:, 1:, :] - corners[:, :1, :]
    return np.bincount(poly, weights=np.abs(_det(edges)), minlength=N) / math.factorial(n)


def _det(M: NDArray[np.float64]) -> NDArray[np.float64]:
    n = M.shape[-1]
    if n == 1:
        return M[..., 0, 0]
    if n == 2:
        return M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] * M[..., 1, 0]
    if n == 3:
        return (
            M[..., 0, 0] * (M[..., 1, 1] * M[..., 2, 2] - M[..., 1, 2] * M[..., 2, 1])
            + M[..., 0, 1] * (M[..., 1, 2] * M[..., 2, 0] - M[..., 1, 0] * M[..., 2, 2])
            + M[..., 0, 2] * (M[..., 1, 0] * M[..., 2, 1] - M[..., 1, 1] * M[..., 2, 0])
        )
    return np.linalg.det(M)


#: Gauss-Legendre nodes and weights on [0, 1], by number of points.
_GAUSS = {
    1: (np.array([0.5]), np.array([1.0])),
    2: (np.array([0.5 - 0.5 / math.sqrt(3.0), 0.5 + 0.5 / math.sqrt(3.0)]), np.array([0.5, 0.5])),
    3: (
        np.array([0.5 - 0.5 * math.sqrt(0.6), 0.5, 0.5 + 0.5 * math.sqrt(0.6)]),
        np.array([5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0]),
    ),
}


def _heights(a: NDArray[np.float64], c: NDArray[np.float64], L: NDArray[np.float64]) -> NDArray[np.float64]:
    """Sorted last coordinates of the possible vertices of ``N`` polytopes, with ``0`` and ``L_d``.

    Every regular system whose free coordinates include the last one contributes its
    solution's last coordinate when the solution nearly meets every constraint (generous
    allowance: an extra breakpoint is harmless, a missing one is not). Unused slots hold 0.
    """
    N, h, d = a.shape
    at = a.transpose(0, 2, 1)
    out = [np.zeros((N, 1)), L[:, -1:]]
    for free, fixed, top, rows in box_systems(d, h):
        T, k = free.shape
        if k == 0:
            continue
        keep = free[:, -1] == d - 1  # the last coordinate is free
        if not keep.any():
            continue
        free, fixed, top, rows = free[keep], fixed[keep], top[keep], rows[keep]
        T = len(free)
        values = top[None] * L[:, fixed]
        M = a[:, rows[:, :, None], free[:, None, :]]
        fixed_part = a[:, rows[:, :, None], fixed[:, None, :]]
        rhs = c[:, rows] - np.einsum("ntkf,ntf->ntk", fixed_part, values)
        x, regular, condition = _solve_any(M, rhs)
        y = np.empty((N, T, d))
        t_index = np.arange(T)[:, None]
        y[:, t_index, fixed] = values
        y[:, t_index, free] = x
        allowance = HEIGHT_RTOL + 1e-14 * condition
        slack = np.concatenate([y, L[:, None, :] - y, c[:, None, :] - np.matmul(y, at)], axis=2)
        ok = regular & (slack.min(axis=2) >= -allowance)
        out.append(np.where(ok, np.clip(x[..., -1], 0.0, L[:, -1:]), 0.0))
    return np.sort(np.concatenate(out, axis=1), axis=1)


def _solve_any(
    M: NDArray[np.float64], r: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.bool_], NDArray[np.float64]]:
    """:func:`graspregion.polytope.solve_small_det` accepting every nonsingular system, with a condition estimate.

    The estimate is ``prod(row norms) / |det M|`` (``>= 1``); a system is singular only when
    its determinant underflows to nothing against its rows.
    """
    rows = np.prod(np.sqrt(np.sum(M * M, axis=-1)), axis=-1)
    # Solved with this very threshold: a fixed one (SINGULAR_RTOL) would return det(M) x, a
    # point anywhere, for the regular systems with a small determinant (small mu).
    x, regular, det = solve_small_det(M, r, 1e-300 + 1e-15 * rows)
    condition = np.where(regular, rows / np.abs(np.where(regular, det, 1.0)), np.inf)
    return x, regular, condition


def _interval_lengths(a: NDArray[np.float64], c: NDArray[np.float64], L: NDArray[np.float64]) -> NDArray[np.float64]:
    """Length of ``{y in [0, L] : a_j y <= c_j}`` for ``(N, h, 1)`` rows: exact, in closed form."""
    a1 = a[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = c / a1
    upper = np.minimum(L[:, 0], np.min(np.where(a1 > 0, ratio, np.inf), axis=1))
    lower = np.maximum(0.0, np.max(np.where(a1 < 0, ratio, -np.inf), axis=1))
    possible = np.all((a1 != 0) | (c >= 0), axis=1)
    return np.where(possible, np.maximum(upper - lower, 0.0), 0.0)


def slice_volumes(a: ArrayLike, c: ArrayLike, L: ArrayLike) -> NDArray[np.float64]:
    """Exact volumes of ``N`` polytopes ``{y in [0, L] : a_j . y <= c_j}`` by slicing.

    ``vol_d(D) = integral over t of vol_(d-1)(D ∩ {y_d = t})``. Between two consecutive vertex
    heights the slice volume is a polynomial of degree ``d - 1`` in ``t``, so Gauss-Legendre
    quadrature with ``ceil(d / 2)`` nodes per segment is exact there; the slices at the nodes
    are polytopes one dimension lower, down to intervals (closed form). Nothing is decided by a
    tolerance except which system solutions may be vertices, and there an extra breakpoint
    costs time, never accuracy: the result is continuous in the data, whatever the degeneracy
    (coincident or nearly coincident rows, flat sets, single points).

    Parameters
    ----------
    a, c, L
        ``(N, h, d)`` rows (any signs), ``(N, h)`` offsets and ``(N, d)`` box lengths, in
        units of the object's size.

    Returns
    -------
    ``(N,)`` volumes.
    """
    a = np.asarray(a, dtype=float)
    c = np.asarray(c, dtype=float)
    L = np.asarray(L, dtype=float)
    N, h, d = a.shape
    if N == 0:
        return np.zeros(0)
    if d == 1:
        return _interval_lengths(a, c, L)
    out = np.zeros(N)
    # Blocks bound the sub-problems' memory.
    systems = sum(len(t[0]) for t in box_systems(d, h))
    block = max(1, _BLOCK_BYTES // (8 * (systems + 4) * (2 * d + h + 4) * max(1, d - 1)))
    nodes, weights = _GAUSS[(d + 1) // 2]
    for start in range(0, N, block):
        sl = slice(start, start + block)
        heights = _heights(a[sl], c[sl], L[sl])
        width = np.diff(heights, axis=1)  # (n, B - 1)
        poly, segment = np.nonzero(width > 0)
        if not len(poly):
            continue
        t = heights[poly, segment][:, None] + width[poly, segment][:, None] * nodes  # (S, g)
        w = width[poly, segment][:, None] * weights
        owner = np.repeat(poly, len(nodes))
        sub_c = c[sl][owner] - a[sl][owner, :, d - 1] * t.reshape(-1)[:, None]
        sub_v = polytope_volumes(a[sl][owner, :, : d - 1], sub_c, L[sl][owner, : d - 1])
        out[start : start + len(heights)] = np.bincount(owner, weights=w.reshape(-1) * sub_v, minlength=len(heights))
    return out


def _down_closed_areas(a: NDArray[np.float64], c: NDArray[np.float64], L: NDArray[np.float64]) -> NDArray[np.float64]:
    """Exact areas of ``N`` down-closed polygons ``{y in [0, L] : a_j . y <= c_j}``, ``a >= 0``, ``(N, h, 2)``.

    The slices of 3-D failing sets. ``f(y_1) = clip(min_j (c_j - a_j1 y_1) / a_j2, 0, L_2)`` over
    ``[0, U]`` (``U`` the bound of the rows with ``a_j2 = 0``) is piecewise linear, with its
    breakpoints among the points where a row meets ``0`` or ``L_2`` and where two rows meet: the
    trapezoid rule on all of them, sorted, is exact.
    """
    N, h, _ = a.shape
    a1, a2 = a[..., 0], a[..., 1]
    steep = a1 > 0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        bound = np.where((a2 == 0) & steep, c / np.where(steep, a1, 1.0), np.inf)
        bound = np.where((a2 == 0) & ~steep & (c < 0), -np.inf, bound)  # 0 <= c_j fails: empty
        U = np.clip(last_min(bound) if h else np.full(N, np.inf), 0.0, L[:, 0])
        safe1 = np.where(steep, a1, 1.0)
        meet_top = np.where(steep, (c - a2 * L[:, 1:]) / safe1, 0.0)
        meet_zero = np.where(steep, c / safe1, 0.0)
        j, k = np.triu_indices(h, 1)
        det = a1[:, j] * a2[:, k] - a2[:, j] * a1[:, k]
        cross = np.where(det != 0, (c[:, j] * a2[:, k] - a2[:, j] * c[:, k]) / np.where(det != 0, det, 1.0), 0.0)
    points = np.concatenate([np.zeros((N, 1)), U[:, None], meet_top, meet_zero, cross], axis=1)
    points = np.sort(np.clip(np.nan_to_num(points), 0.0, U[:, None]), axis=1)  # (N, P)
    sloped = a2 > 0
    safe2 = np.where(sloped, a2, 1.0)
    f = np.repeat(L[:, 1:], points.shape[1], axis=1)
    for row in range(h):  # one (N, P) array at a time, not a small last axis to reduce
        line = (c[:, row, None] - a1[:, row, None] * points) / safe2[:, row, None]
        np.minimum(f, line, out=f, where=sloped[:, row, None])
    f = np.maximum(f, 0.0)
    return last_sums(0.5 * (f[:, 1:] + f[:, :-1]) * np.diff(points, axis=1))


def _two_sum(x: NDArray[np.float64], y: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``x + y`` as an unevaluated pair ``s + e`` (Knuth's TwoSum, exact)."""
    s = x + y
    z = s - x
    return s, (x - (s - z)) + (y - z)


def _two_prod(x: NDArray[np.float64], y: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``x * y`` as ``p + e`` (Dekker's TwoProduct with Veltkamp splitting, exact for |x|, |y| << 1e150)."""
    p = x * y
    t = 134217729.0 * x
    xh = t - (t - x)
    xl = x - xh
    t = 134217729.0 * y
    yh = t - (t - y)
    yl = y - yh
    return p, ((xh * yh - p) + xh * yl + xl * yh) + xl * yl


def _refine(
    rows: NDArray[np.float64],
    offsets: NDArray[np.float64],
    y: NDArray[np.float64],
    free: NDArray[np.intp],
    M: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Iterative refinement of system solutions with residuals in double-double precision.

    ``rows`` ``(S, k, n)``, ``offsets`` ``(S, k)``: the system's constraints; ``y`` ``(S, n)``
    the points (fixed coordinates exact); ``free`` ``(S, k)``; ``M`` ``(S, k, k)`` the rows on
    the free coordinates. Each step solves ``M d = c - rows . y`` with the residual computed
    (nearly) exactly from the original data, so the error shrinks by about ``condition * 1e-16``
    per step: two steps give the vertex to rounding for any condition up to ~1e12.
    """
    S, k, n = rows.shape
    index = np.arange(S)[:, None]
    for _ in range(2):
        total, error = offsets.copy(), np.zeros((S, k))
        for j in range(n):
            p, pe = _two_prod(rows[:, :, j], y[:, j][:, None])
            total, se = _two_sum(total, -p)
            error += se - pe
        step, _, _ = solve_small_det(M, total + error, 0.0)  # the systems are regular (_solve_any)
        y[index, free] += step
    return y


class _Systems(NamedTuple):
    """Vertex systems with ``k`` free coordinates, one per entry (see :func:`_candidate_systems`)."""

    poly: NDArray[np.intp]  # (S,) the polytope
    free: NDArray[np.intp]  # (S, k) the free coordinates
    fixed: NDArray[np.intp]  # (S, n - k) the others ...
    top: NDArray[np.float64]  # (S, n - k) ... held at 0 (0.) or at L_i (1.)
    rows: NDArray[np.intp]  # (S, k) the rows solved for

    def take(self, index: NDArray[np.intp] | slice) -> _Systems:
        return _Systems(*(np.asarray(part)[index] for part in self))  # type: ignore[arg-type]

    def own(self, n: int, m: int) -> NDArray[np.bool_]:
        """``(S, m)``: the constraints each solution is on by construction."""
        S = len(self.poly)
        own = np.zeros((S, m), dtype=bool)
        index = np.arange(S)[:, None]
        own[index, self.fixed + n * self.top.astype(np.intp)] = True  # y_i >= 0 is i, y_i <= L_i is n + i
        own[index, 2 * n + self.rows] = True
        return own


@cache
def _box_faces(n: int, k: int) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.float64]]:
    """The ``C(n, k) 2^(n - k)`` faces of dimension ``k`` of an ``n``-box: free and fixed coordinates, at top."""
    free, fixed, top = [], [], []
    for face in itertools.combinations(range(n), k):
        others = [i for i in range(n) if i not in face]
        for pattern in itertools.product((0.0, 1.0), repeat=n - k):
            free.append(face)
            fixed.append(others)
            top.append(pattern)
    F = len(free)
    tables = (
        np.array(free, dtype=np.intp).reshape(F, k),
        np.array(fixed, dtype=np.intp).reshape(F, n - k),
        np.array(top, dtype=float).reshape(F, n - k),
    )
    for table in tables:
        table.setflags(write=False)
    return tables


@cache
def _row_sets(h: int, k: int) -> NDArray[np.intp]:
    """``(C(h, k), k)``: the ``k``-subsets of ``h`` rows."""
    count = math.comb(h, k)
    table = np.fromiter(
        itertools.chain.from_iterable(itertools.combinations(range(h), k)), dtype=np.intp, count=count * k
    )
    table = table.reshape(count, k)
    table.setflags(write=False)
    return table


def _candidate_systems(
    a: NDArray[np.float64], c: NDArray[np.float64], L: NDArray[np.float64], k: int
) -> Iterator[_Systems]:
    """The systems with ``k`` free coordinates that may give a vertex, in blocks of bounded size.

    A vertex lies in the relative interior of one face of the box (its free coordinates strictly
    inside ``(0, L_i)``), on ``k`` rows that cut that face, so a system is needed only when its
    face meets every row's half-space (``min over the face of a_j . y <= c_j``) and each of its
    rows cuts the face (``min < c_j < max``); a vertex on the boundary of a face is found on a
    smaller face. Both tests are closed-form and loosened by ``ROUNDING_ATOL``-sized margins
    (1e-12, size units), so rounding can only keep a system. This leaves about a third of the
    systems of :func:`graspregion.polytope.box_systems` on failing sets.
    """
    N, h, n = a.shape
    free, fixed, top = _box_faces(n, k)
    row_sets = _row_sets(h, k)
    F, R = len(free), len(row_sets)
    margin = SYSTEM_CUT_RTOL
    per_polytope = F * (h * (n + 4) * 8 + R * max(k, 1))
    block = max(1, _BLOCK_BYTES // max(per_polytope, 1))
    for start in range(0, N, block):
        sl = slice(start, start + block)
        aL = a[sl] * L[sl][:, None, :]  # (B, h, n)
        base = np.einsum("bhfi,fi->bfh", aL[:, :, fixed], top) if n > k else np.zeros((len(aL), F, h))
        if k:
            part = aL[:, :, free]  # (B, h, F, k)
            low = base + np.einsum("bhfi->bfh", np.minimum(part, 0.0))
            high = base + np.einsum("bhfi->bfh", np.maximum(part, 0.0))
        else:
            low = high = base
        cs = c[sl][:, None, :]
        feasible = np.all(cs >= low - margin, axis=2)  # (B, F)
        if k == 0:
            p, f = np.nonzero(feasible)
            r = np.zeros(len(p), dtype=np.intp)
        else:
            cut = (cs > low - margin) & (cs < high + margin)  # (B, F, h)
            ok = feasible[:, :, None] & cut[:, :, row_sets].all(axis=3)  # (B, F, R)
            p, f, r = np.nonzero(ok)
        yield _Systems(p + start, free[f], fixed[f], top[f], row_sets[r] if k else np.zeros((len(p), 0), np.intp))


def _system_count(a: NDArray[np.float64], c: NDArray[np.float64], L: NDArray[np.float64]) -> int:
    """How many vertex systems :func:`_classified_vertices` will solve for these polytopes."""
    N, h, n = a.shape
    return sum(len(s.poly) for k in range(min(n, h) + 1) for s in _candidate_systems(a, c, L, k))


def _float_solutions(
    a: NDArray[np.float64], c: NDArray[np.float64], L: NDArray[np.float64], s: _Systems
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_], NDArray[np.float64]]:
    """Float solutions ``(S, n)`` of the systems, their slacks ``(S, m)``, regularity and conditions.

    Refined in double-double where ill-conditioned.
    """
    S, k = s.free.shape
    n = a.shape[2]
    index = np.arange(S)[:, None]
    y = np.empty((S, n))
    y[index, s.fixed] = s.top * L[s.poly[:, None], s.fixed]
    rows = a[s.poly[:, None], s.rows]  # (S, k, n)
    if k == 0:
        regular = np.ones(S, dtype=bool)
        condition = np.ones(S)
    else:
        M = np.take_along_axis(rows, np.broadcast_to(s.free[:, None, :], (S, k, k)), axis=2)
        fixed_part = np.take_along_axis(rows, np.broadcast_to(s.fixed[:, None, :], (S, k, n - k)), axis=2)
        rhs = c[s.poly[:, None], s.rows] - np.einsum("skf,sf->sk", fixed_part, y[index, s.fixed])
        x, regular, condition = _solve_any(M, rhs)
        y[index, s.free] = x
    slack = _slacks(a, c, L, s.poly, y)
    if k:
        lowest = slack.min(axis=1)
        refine = np.flatnonzero(
            regular & (condition > REFINE_CONDITION) & (lowest >= -(INCIDENCE_CLEAR_RTOL + 1e-13 * condition))
        )
        if len(refine):
            y[refine] = _refine(
                rows[refine], c[s.poly[refine, None], s.rows[refine]], y[refine], s.free[refine], M[refine]
            )
            slack[refine] = _slacks(a, c, L, s.poly[refine], y[refine])
    return y, slack, regular, condition


def _slacks(
    a: NDArray[np.float64],
    c: NDArray[np.float64],
    L: NDArray[np.float64],
    poly: NDArray[np.intp],
    y: NDArray[np.float64],
) -> NDArray[np.float64]:
    """``(S, m)`` slacks of points ``y`` in their polytope's constraints: ``y_i``, ``L_i - y_i``, ``c_j - a_j . y``."""
    return np.concatenate([y, L[poly] - y, c[poly] - np.einsum("sd,shd->sh", y, a[poly])], axis=1)


def _narrow(a: NDArray[np.float64], sine: float = NARROW_SINE, *, axes: bool = True) -> NDArray[np.bool_]:
    """``(N,)``: polytopes with two constraint normals (rows, or box axes with ``axes``) at a sine below ``sine``.

    Only there can distinct vertices lie within ``INCIDENCE_TIGHT_RTOL`` of each other's
    constraints while far apart (about slack / sine): at small ``mu`` the hyperplanes come in
    pairs about ``mu`` apart in angle. Elsewhere such slacks are rounding, and a cluster of
    vertices it splits is one vertex of the unrounded data.
    """
    N, h, n = a.shape
    norms = np.sqrt(np.sum(a * a, axis=2))
    unit = a / np.where(norms > 0, norms, 1.0)[:, :, None]
    cosines = np.abs(np.einsum("phn,pgn->phg", unit, unit))
    if axes:
        cosines = np.concatenate([cosines, np.abs(unit)], axis=2)  # rows x (rows, axes)
    cosines[:, np.arange(h), np.arange(h)] = 0.0
    cosines = np.where((norms > 0)[:, :, None], cosines, 0.0)
    cosine_max = 1.0 - 0.5 * sine * sine
    return last_counts((cosines >= cosine_max).reshape(N, -1)) > 0


def _classified_vertices(
    a: NDArray[np.float64], c: NDArray[np.float64], L: NDArray[np.float64], resolved: NDArray[np.intp] | None = None
) -> tuple[NDArray[np.float64], NDArray[np.intp], NDArray[np.bool_], NDArray[np.bool_]]:
    """Vertices of ``N`` polytopes ``{y in [0, L] : a_j . y <= c_j}`` with their incidences.

    The systems of :func:`_candidate_systems` are solved in floating point (refined in
    double-double above ``REFINE_CONDITION``); a solution is on its system's own constraints by
    construction (checked: one off them by ``INCIDENCE_CLEAR_RTOL`` is not trusted), and a slack
    beyond ``INCIDENCE_CLEAR_RTOL`` in absolute value has the sign of its float value (solutions
    of systems with condition up to ``CONDITION_MAX`` are accurate to about 1e-13 of the size).
    Below that, in a *narrow* polytope (:func:`_narrow`), no slack is decided in floating point,
    however small: at small ``mu``, distinct vertices 1e-8 apart lie about 1e-16 off each other's
    constraints, as close as rounding.

    - A polytope with a *doubtful* decision (a slack between ``INCIDENCE_TIGHT_RTOL`` and
      ``INCIDENCE_CLEAR_RTOL`` in absolute value, any slack below ``INCIDENCE_CLEAR_RTOL`` if it is
      narrow, or a possible vertex of a system with condition above ``CONDITION_MAX``) is resolved
      in exact rational arithmetic (:func:`_exact_decisions`): every such slack, every slack at a
      possible vertex of an ill-conditioned system, and every system that is singular in floating
      point but not structurally (rounding turns rows that meet in a line into vertices along it).
      Its vertices and incidences are those of the exact polytope of the float data.
    - In any other polytope every slack is below ``INCIDENCE_TIGHT_RTOL`` or beyond
      ``INCIDENCE_CLEAR_RTOL`` (a gap of 1000): the constraints within ``INCIDENCE_TIGHT_RTOL``
      of a vertex are on it, which merges each cluster of vertices that rounding splits apart
      back into the vertex of the unrounded data, consistently.

    Parameters
    ----------
    a, c, L
        ``(N, h, n)`` rows, ``(N, h)`` offsets and ``(N, n)`` box lengths, in size units.
    resolved
        Optional ``(N,)`` counter, incremented by the number of (system, constraint)
        decisions made in rational arithmetic for each polytope.

    Returns
    -------
    The vertices ``(Q, n)`` (a vertex where more than ``n`` constraints meet comes once per
    system through it), their polytope ``(Q,)`` and the constraints each is on (``(Q, m)``:
    ``y_i >= 0``, ``y_i <= L_i``, then the rows); and ``(N,)`` the polytopes to slice instead
    (more than ``_EXACT_SYSTEMS_PER_POLYTOPE`` doubtful systems, or the most of them when all of
    them need more than ``EXACT_SYSTEMS_MAX``; none of their vertices are returned).

    """
    N, h, n = a.shape
    m = 2 * n + h
    points, owners, tights = [], [], []
    doubtful = np.zeros(N, dtype=bool)
    # Decided once it is known which polytopes are doubtful: the systems with a close slack or
    # ill-conditioned (with the constraints to decide exactly), and the systems singular in
    # floating point, by size k.
    exact_sets: list[tuple[_Systems, NDArray[np.bool_]]] = []
    singular: list[_Systems] = []
    close: list[tuple[_Systems, NDArray[np.bool_], NDArray[np.float64], NDArray[np.bool_]]] = []
    narrow = _narrow(a)
    for k in range(min(n, h) + 1):
        for block in _candidate_systems(a, c, L, k):
            for start in range(0, len(block.poly), _SOLVE_CHUNK):
                s = block.take(slice(start, start + _SOLVE_CHUNK))
                y, slack, regular, condition = _float_solutions(a, c, L, s)
                own = s.own(n, m)
                lowest = slack.min(axis=1)
                magnitude = np.abs(slack)
                # A solution off its own constraints by more than rounding (an unrefined one far
                # outside, or a failed solve) is no vertex to trust: if it may be one, decide it exactly.
                solved = ~np.any(own & (magnitude >= INCIDENCE_CLEAR_RTOL), axis=1)
                good = regular & (condition <= CONDITION_MAX) & solved
                near = good & (lowest >= -INCIDENCE_CLEAR_RTOL)
                ill = regular & ~good & (lowest >= -(INCIDENCE_CLEAR_RTOL + 1e-14 * condition))
                # Every other slack below INCIDENCE_CLEAR_RTOL, however small, is decided exactly: at
                # small mu distinct vertices lie ~1e-8 apart, ~1e-16 off each other's constraints,
                # which floating point cannot tell from a vertex on them (issue 11).
                small = ~own & near[:, None] & (magnitude < INCIDENCE_CLEAR_RTOL)
                # Every close slack of a narrow polytope is decided exactly (at small mu distinct
                # vertices lie ~1e-8 apart, ~1e-16 off each other's constraints: issue 11); in a
                # wide one a slack within INCIDENCE_TIGHT_RTOL is rounding (see the docstring).
                gray = small & (narrow[s.poly][:, None] | (magnitude > INCIDENCE_TIGHT_RTOL))
                doubtful[s.poly[gray.any(axis=1) | ill]] = True
                has_small = small.any(axis=1)
                clear = np.flatnonzero(near & ~has_small)  # every other slack is beyond +INCIDENCE_CLEAR_RTOL
                points.append(y[clear])
                owners.append(s.poly[clear])
                tights.append(own[clear])
                later = np.flatnonzero(has_small | ill)
                if len(later):
                    exact = np.where(ill[later, None], ~own[later], small[later])
                    close.append((s.take(later), exact, y[later], own[later] | small[later]))
                if k:
                    singular.append(s.take(np.flatnonzero(~regular)))
    for s, exact, y, tight in close:
        clear = ~doubtful[s.poly]
        points.append(y[clear])  # within INCIDENCE_TIGHT_RTOL of every close constraint
        owners.append(s.poly[clear])
        tights.append(tight[clear])
        exact_sets.append((s.take(np.flatnonzero(~clear)), exact[~clear]))
    for s in singular:
        s = s.take(np.flatnonzero(doubtful[s.poly]))
        if len(s.poly):
            pattern = a[s.poly[:, None, None], s.rows[:, :, None], s.free[:, None, :]] != 0
            s = s.take(np.flatnonzero(_structurally_regular(pattern)))
            exact_sets.append((s, np.ones((len(s.poly), m), dtype=bool)))
    # A failing set with many doubtful systems (exact degeneracy: mu = 0, coincident rows) is
    # sliced instead: slicing is exact whatever the degeneracy, and cheaper than that many
    # systems in rational arithmetic.
    per_polytope = np.zeros(N, dtype=np.intp)
    for s, _ in exact_sets:
        np.add.at(per_polytope, s.poly, 1)
    sliced = per_polytope > _EXACT_SYSTEMS_PER_POLYTOPE
    if per_polytope[~sliced].sum() > EXACT_SYSTEMS_MAX:
        # Bounded time and memory: the sets with the most systems are sliced too.
        order = np.argsort(np.where(sliced, 0, per_polytope), kind="stable")
        sliced[order[np.cumsum(np.where(sliced, 0, per_polytope)[order]) > EXACT_SYSTEMS_MAX]] = True
    if sliced.any():
        for index, owner_part in enumerate(owners):
            keep = ~sliced[owner_part]
            points[index], owners[index], tights[index] = points[index][keep], owner_part[keep], tights[index][keep]
        exact_sets = [(s.take(np.flatnonzero(~sliced[s.poly])), exact[~sliced[s.poly]]) for s, exact in exact_sets]
    for s, exact in exact_sets:
        if not len(s.poly):
            continue
        X, owner, tight, decided = _exact_decisions(a, c, L, s, exact)
        if resolved is not None:
            np.add.at(resolved, s.poly, decided)
        points.append(X)
        owners.append(owner)
        tights.append(tight)
    X = np.concatenate(points) if points else np.zeros((0, n))
    owner = np.concatenate(owners) if owners else np.zeros(0, dtype=np.intp)
    tight = np.concatenate(tights) if tights else np.zeros((0, m), dtype=bool)
    return np.clip(X, 0.0, L[owner]), owner, tight, sliced


#: Systems solved at once in floating point, and in rational arithmetic (bounded memory).
_SOLVE_CHUNK = 1 << 16
_EXACT_CHUNK = 4096
#: Doubtful systems of one failing set above which it is sliced instead. Rational arithmetic
#: decides about 60,000 systems a second; slicing one 4-D set costs from about as much as 3,000 of
#: them (mu = 0, 0.4 s for the 24 sets of a hexagon) to many times more where hyperplanes nearly
#: coincide (mu = 1e-8: every vertex height is a breakpoint; 4.8 s against 0.04 s exactly).
_EXACT_SYSTEMS_PER_POLYTOPE = 3000


def _structurally_regular(pattern: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """Whether ``(S, k, k)`` nonzero patterns admit a nonzero term of the determinant (a perfect matching).

    A matrix without one is singular whatever its values; the others may be regular however
    small their determinant. Up to ``k = 7`` every permutation is tried; above, every pattern
    counts as regular (the exact elimination decides).
    """
    S, k, _ = pattern.shape
    if k > 7:
        return np.ones(S, dtype=bool)
    perms = _permutations(k)  # (k!, k)
    out = np.zeros(S, dtype=bool)
    step = max(1, (1 << 22) // (len(perms) * k))
    for start in range(0, S, step):
        block: NDArray[np.bool_] = pattern[start : start + step]
        terms: NDArray[np.bool_] = np.all(block[:, np.arange(k), perms], axis=2)
        out[start : start + step] = terms.any(axis=1)
    return out


@cache
def _permutations(k: int) -> NDArray[np.intp]:
    perms = np.array(list(itertools.permutations(range(k))), dtype=np.intp).reshape(-1, k)
    perms.setflags(write=False)
    return perms


def _exact_decisions(
    a: NDArray[np.float64], c: NDArray[np.float64], L: NDArray[np.float64], systems: _Systems, doubt: NDArray[np.bool_]
) -> tuple[NDArray[np.float64], NDArray[np.intp], NDArray[np.bool_], NDArray[np.intp]]:
    """The doubtful decisions of systems of one size ``k``, in exact rational arithmetic on the float data.

    The float data are exact binary fractions: scaled by ``2**E_p`` (one power of two per
    polytope) every entry of ``a``, ``c`` and ``L`` is an integer. Each system's solution is
    recomputed exactly, as integers ``P / D`` (fraction-free Gauss-Jordan elimination, all the
    systems at once on arrays of Python integers), and the slack of every constraint flagged in
    ``doubt`` (``(S, m)``; a system's own constraints are on it by construction) is evaluated
    exactly, times ``|D|``. The solution is a vertex when the system is regular and every such
    slack is ``>= 0`` (the others are clearly positive); it is on the constraints whose slack
    is ``0``, and on its own.

    Returns
    -------
    The vertices (the exact coordinates, correctly rounded to float), their polytope and exact
    incidences, as :func:`_classified_vertices`; and how many decisions each system took
    (``(S,)``: its flagged constraints other than its own).
    """
    N, h, n = a.shape
    m = 2 * n + h
    k = systems.free.shape[1]
    scale = _binary_exponents(a, c, L)  # (N,) E_p
    points, owners, tights = [], [], []
    decided = np.zeros(len(systems.poly), dtype=np.intp)
    for start in range(0, len(systems.poly), _EXACT_CHUNK):
        s = systems.take(slice(start, start + _EXACT_CHUNK))
        p = s.poly
        S = len(p)
        E = scale[p]
        # Each polytope's data converted once (many systems share one), then shared by reference.
        polys, inverse = np.unique(p, return_inverse=True)
        E_p = scale[polys]
        A = _as_integers(a[polys], E_p[:, None, None])[inverse]  # (S, h, n): a 2^E
        C = _as_integers(c[polys], 2 * E_p[:, None])[inverse]  # (S, h): c 2^2E
        Lh = _as_integers(L[polys], E_p[:, None])[inverse]  # (S, n): L 2^E
        index = np.arange(S)[:, None]
        V = np.where(s.top > 0, Lh[index, s.fixed], 0).astype(object)  # (S, n - k): fixed Y = y 2^E
        if k:
            # sum_f A_rf Y_f = C_r - sum_fixed A_ri V_i: the system times 2^2E, in integers.
            Ar = A[index, s.rows]  # (S, k, n)
            R = np.empty((S, k, k + 1), dtype=object)
            R[:, :, :k] = np.take_along_axis(Ar, np.broadcast_to(s.free[:, None, :], (S, k, k)), axis=2)
            rhs = C[index, s.rows]
            fixed_columns = np.take_along_axis(Ar, np.broadcast_to(s.fixed[:, None, :], (S, k, n - k)), axis=2)
            for i in range(n - k):
                rhs = rhs - fixed_columns[:, :, i] * V[:, i : i + 1]
            R[:, :, k] = rhs
            regular, D, P_free = _fraction_free_solve(R)
        else:
            regular = np.ones(S, dtype=bool)
            D = np.ones(S, dtype=object)
            P_free = np.zeros((S, 0), dtype=object)
        P = np.empty((S, n), dtype=object)  # Y_i = P_i / D
        P[index, s.fixed] = V * D[:, None]
        P[index, s.free] = P_free
        own = s.own(n, m)
        flags = doubt[start : start + S] & ~own
        decided[start : start + S] = flags.sum(axis=1)
        # Exact slacks times D (and a power of two), of the flagged constraints only.
        si, sj = np.nonzero(flags)
        slack: NDArray[np.object_] = np.empty(len(si), dtype=object)
        lower = sj < n
        slack[lower] = P[si[lower], sj[lower]]
        upper = (sj >= n) & (sj < 2 * n)
        iu, ju = si[upper], sj[upper] - n
        slack[upper] = Lh[iu, ju] * D[iu] - P[iu, ju]
        row = sj >= 2 * n
        ir, jr = si[row], sj[row] - 2 * n
        part = C[ir, jr] * D[ir]
        for q in range(n):
            part = part - A[ir, jr, q] * P[ir, q]
        slack[row] = part
        positive_D = np.greater(D[si], 0).astype(bool)
        negative = np.zeros((S, m), dtype=bool)
        negative[si, sj] = np.where(positive_D, np.less(slack, 0), np.greater(slack, 0)).astype(bool)
        zero = np.zeros((S, m), dtype=bool)
        zero[si, sj] = np.equal(slack, 0).astype(bool)
        kept = np.flatnonzero(regular & ~negative.any(axis=1))
        if not len(kept):
            continue
        denominator = D[kept] * np.array([1 << e for e in E[kept].tolist()], dtype=object)
        points.append((P[kept] / denominator[:, None]).astype(float))  # int / int rounds correctly
        owners.append(p[kept])
        tights.append(own[kept] | zero[kept])
    if not points:
        return np.zeros((0, n)), np.zeros(0, dtype=np.intp), np.zeros((0, m), dtype=bool), decided
    return np.concatenate(points), np.concatenate(owners), np.concatenate(tights), decided


def _binary_exponents(a: NDArray[np.float64], c: NDArray[np.float64], L: NDArray[np.float64]) -> NDArray[np.intp]:
    """``(N,)`` the least ``E >= 0`` with every entry of a polytope's ``a``, ``c``, ``L`` times ``2**E`` whole."""
    N = len(a)
    values = np.concatenate([a.reshape(N, -1), c.reshape(N, -1), L.reshape(N, -1)], axis=1)
    _, e = np.frexp(values)
    need = np.where(values != 0, 53 - e, 0)  # values = (m 2^53) 2^(e - 53), m 2^53 an integer
    return np.maximum(need.max(axis=1), 0).astype(np.intp)


def _as_integers(x: NDArray[np.float64], E: NDArray[np.intp]) -> NDArray[np.object_]:
    """``x * 2**E`` as Python integers (exact: ``E`` is at least the binary exponent of every entry)."""
    mantissa, e = np.frexp(x)
    whole = (mantissa * 2.0**53).astype(np.int64).astype(object)
    shift = (e - 53 + E).astype(object)  # >= 0 for the scales of _binary_exponents (2E for products)
    return np.asarray(np.left_shift(whole, shift), dtype=object)


def _fraction_free_solve(
    R: NDArray[np.object_],
) -> tuple[NDArray[np.bool_], NDArray[np.object_], NDArray[np.object_]]:
    """Exact solutions of integer systems ``[M | r]`` (``(S, k, k + 1)`` Python integers).

    Fraction-free Gauss-Jordan elimination (Bareiss): after step ``j`` every entry is a
    ``(j + 1)``-minor, so the divisions by the previous pivot are exact; at the end each
    diagonal entry is ``D = ±det M`` and the last column is ``D x``.

    Returns
    -------
    Whether each system is regular, ``D`` ``(S,)`` and ``D x`` ``(S, k)`` (garbage when singular).
    """
    S, k, _ = R.shape
    R = R.copy()
    index = np.arange(S)
    regular = np.ones(S, dtype=bool)
    previous = np.ones(S, dtype=object)
    for col in range(k):
        nonzero = R[:, col:, col] != 0
        has = nonzero.any(axis=1)
        regular &= has
        pivot = col + np.argmax(nonzero, axis=1)
        swap = pivot != col
        if swap.any():
            s = index[swap]
            head = R[s, pivot[swap]].copy()
            R[s, pivot[swap]] = R[s, col]
            R[s, col] = head
        R[~has, col, col] = 1  # a singular system: any pivot, its answer is discarded
        piv = R[:, col, col]
        head = R[:, col, :]
        for i in range(k):
            if i == col:
                continue
            factor = R[:, i, col]
            R[:, i, :] = (piv[:, None] * R[:, i, :] - factor[:, None] * head) // previous[:, None]
        previous = piv.copy()
    return regular, R[:, k - 1, k - 1], R[:, :, k]


def _merged_by_incidence(
    X: NDArray[np.float64], owner: NDArray[np.intp], tight: NDArray[np.bool_], N: int
) -> BoxVertices:
    """One vertex per (polytope, set of constraints it is on).

    Repeats of a degenerate vertex (one per system through it) have the same exact incidences;
    distinct vertices do not.
    """
    m = tight.shape[1]
    words = -(-m // 64)
    padded = np.zeros((len(X), words * 64), dtype=np.uint64)
    padded[:, :m] = tight
    keys = np.asarray(
        np.sum(padded.reshape(len(X), words, 64) << np.arange(64, dtype=np.uint64), axis=2, dtype=np.uint64)
    )
    order = np.lexsort(tuple(keys[:, w] for w in range(words - 1, -1, -1)) + (owner,))
    X, owner, keys, tight = X[order], owner[order], keys[order], tight[order]
    repeat = np.zeros(len(X), dtype=bool)
    if len(X) > 1:
        repeat[1:] = (owner[1:] == owner[:-1]) & np.all(keys[1:] == keys[:-1], axis=1)
    first_of = np.flatnonzero(~repeat)
    X, owner, tight = X[first_of], owner[first_of], tight[first_of]
    count = np.bincount(owner, minlength=N).astype(np.intp)
    first = (np.cumsum(count) - count).astype(np.intp)
    return BoxVertices(X, owner, first, count, np.arange(len(X)) - first[owner], tight)


def polytope_volumes(
    a: ArrayLike, c: ArrayLike, L: ArrayLike, *, resolved: NDArray[np.intp] | None = None
) -> NDArray[np.float64]:
    """Exact volumes of ``N`` polytopes ``{y in [0, L] : a_j . y <= c_j}`` with unit rows.

    Slicing (:func:`slice_volumes`) in up to 3 dimensions; above, the pulling triangulation
    of the vertices, with every incidence and feasibility decision that rounding could flip
    made in rational arithmetic (:func:`_classified_vertices`).

    Parameters
    ----------
    a
        ``(N, h, n)`` unit rows, ``h >= 1``.
    c
        ``(N, h)`` offsets.
    L
        ``(N, n)`` box lengths, in units of the object's size.
    resolved
        Optional ``(N,)`` integer counter (4 or more dimensions): incremented by the number of
        decisions made in rational arithmetic for each polytope.

    Returns
    -------
    ``(N,)`` volumes (0 for empty or flat polytopes). Failing sets whose doubtful decisions would
    take too many systems in rational arithmetic are sliced instead (exact too).
    """
    a = np.asarray(a, dtype=float)
    c = np.asarray(c, dtype=float)
    L = np.asarray(L, dtype=float)
    N, h, n = a.shape
    if n == 2 and np.all(a >= 0):
        return _down_closed_areas(a, c, L)
    if n <= 3:
        return slice_volumes(a, c, L)
    X, owner, tight, sliced = _classified_vertices(a, c, L, resolved)
    volumes = _pulling_volumes(_merged_by_incidence(X, owner, tight, N), N, n)
    if sliced.any():
        volumes[sliced] = slice_volumes(a[sliced], c[sliced], L[sliced])
    return volumes


# ============================================================================ 4-D: the edge formula
class _EdgeLines(NamedTuple):
    """Every line where three constraints of a 4-D set of ``h`` rows may meet in an edge (:func:`_edge_lines`).

    A line is a ``k``-face of the cube (``4 - k`` coordinates fixed at 0 or 1, ``k = 1 .. 4``) and
    ``k - 1`` rows. Constraints are numbered ``u_i >= 0`` as ``i``, ``u_i <= 1`` as ``4 + i``,
    row ``j`` as ``8 + j``.
    """

    constraints: NDArray[np.intp]  # (t, 3) the three constraints of each line
    face: NDArray[np.intp]  # (t,) its face of the cube, a column of low and high
    rows: NDArray[np.intp]  # (t, 3) its rows, padded with h
    low: NDArray[np.float64]  # (4, F) 1 where a face fixes the coordinate at 1
    high: NDArray[np.float64]  # (4, F) 1 where it fixes it at 1 or leaves it free
    fixed: NDArray[np.bool_]  # (4, t) the coordinates a line's face fixes
    own_rows: NDArray[np.bool_]  # (h, t) the rows through a line


@cache
def _edge_lines(h: int) -> _EdgeLines:
    n = 4
    constraints: list[list[int]] = []
    face_of: list[int] = []
    rows_of: list[list[int]] = []
    lows: list[NDArray[np.float64]] = []
    highs: list[NDArray[np.float64]] = []
    for k in range(1, n + 1):
        free, fixed, top = _box_faces(n, k)
        row_sets = _row_sets(h, k - 1)
        base = len(lows)
        for f in range(len(free)):
            faces = (fixed[f] + n * top[f].astype(np.intp)).tolist()  # u_i = 0 is i, u_i = 1 is n + i
            for rows in row_sets.tolist():
                constraints.append(faces + [2 * n + j for j in rows])
                face_of.append(base + f)
                rows_of.append(rows + [h] * (3 - len(rows)))
            low = np.zeros(n)
            low[fixed[f]] = top[f]
            high = low.copy()
            high[free[f]] = 1.0
            lows.append(low)
            highs.append(high)
    low, high = np.array(lows).T, np.array(highs).T
    table = np.array(constraints, dtype=np.intp).reshape(-1, 3)
    t = len(table)
    fixed_mask, own_rows = np.zeros((n, t), dtype=bool), np.zeros((h, t), dtype=bool)
    for k in range(3):
        box = np.flatnonzero(table[:, k] < 2 * n)
        fixed_mask[table[box, k] % n, box] = True
        row = np.flatnonzero(table[:, k] >= 2 * n)
        own_rows[table[row, k] - 2 * n, row] = True
    lines = _EdgeLines(
        table,
        np.array(face_of, dtype=np.intp),
        np.array(rows_of, dtype=np.intp).reshape(-1, 3),
        low,
        high,
        fixed_mask,
        own_rows,
    )
    for array in lines:
        array.setflags(write=False)  # shared by every caller, on every thread
    return lines


def _edge_candidates(
    w: NDArray[np.float64], c: NDArray[np.float64], lines: _EdgeLines
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """``(set, line)`` of the lines that may hold an edge: the face meets every row's half-space, its rows cut it.

    The tests of :func:`_candidate_systems`, loosened by ``SYSTEM_CUT_RTOL`` so that rounding can
    only keep a line (one that holds no edge has length 0).
    """
    N, h, n = w.shape
    F = lines.low.shape[1]
    flat = w.reshape(N * h, n)
    low = (flat @ lines.low).reshape(N, h, F)
    high = (flat @ lines.high).reshape(N, h, F)
    low -= SYSTEM_CUT_RTOL
    high += SYSTEM_CUT_RTOL
    offsets = c[:, :, None]
    meets = np.logical_and.reduce(offsets >= low, axis=1)  # (N, F)
    cuts = np.ones((N, h + 1, F), dtype=bool)  # row index h stands for no row: it passes the test
    np.logical_and(offsets > low, offsets < high, out=cuts[:, :h])
    keep = meets[:, lines.face]
    for k in range(3):
        keep &= cuts[:, lines.rows[:, k], lines.face]
    poly, kind = np.nonzero(keep)
    return poly, kind


#: Cosines between the normals -e_i and e_i of the 4-cube's faces (constraints i and 4 + i).
_BOX_COSINES = np.block([[np.eye(4), -np.eye(4)], [-np.eye(4), np.eye(4)]])
_BOX_COSINES.setflags(write=False)


def _constraint_cosines(unit: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    """``(N, m, m)`` cosines, ``1 - cosine`` and ``sine^2`` between the constraint normals of 4-D sets.

    The box's normals ``-e_i`` (constraints ``i``) and ``e_i`` (``4 + i``) exactly; a row and an
    axis from the other coordinates' squares (``sin^2 = 1 - w_i^2`` is their sum); two rows from
    ``|a - b|^2`` and ``|a + b|^2`` (``1 - cos = |a - b|^2 / 2``, ``sin^2 = |a - b|^2 |a + b|^2 / 4``):
    accurate where normals are nearly parallel, where ``1 - cos^2`` would lose every digit.
    """
    N, h, n = unit.shape
    m = 2 * n + h
    box = _BOX_COSINES
    cosine = np.empty((N, m, m))
    one_minus = np.empty((N, m, m))
    sine2 = np.empty((N, m, m))
    cosine[:, : 2 * n, : 2 * n] = box
    one_minus[:, : 2 * n, : 2 * n] = 1.0 - box
    sine2[:, : 2 * n, : 2 * n] = 1.0 - box * box
    squares = unit * unit
    others = np.maximum(last_sums(squares)[:, :, None] - squares, 0.0)  # (N, h, n)
    rows = slice(2 * n, m)
    for faces, sign in ((slice(0, n), -1.0), (slice(n, 2 * n), 1.0)):
        along = sign * unit
        # 1 - cos where cos ~ 1 (a row along an axis): (1 - cos^2) / (1 + cos), without cancelling.
        close = np.where(along > 0, others / np.maximum(1.0 + along, 1.0), 1.0 - along)
        for table, value in ((cosine, along), (one_minus, close), (sine2, others)):
            table[:, rows, faces] = value
            table[:, faces, rows] = value.transpose(0, 2, 1)
    minus = unit[:, :, None, :] - unit[:, None, :, :]
    plus = unit[:, :, None, :] + unit[:, None, :, :]
    minus2, plus2 = np.einsum("nabi,nabi->nab", minus, minus), np.einsum("nabi,nabi->nab", plus, plus)
    cosine[:, rows, rows] = 0.25 * (plus2 - minus2)
    one_minus[:, rows, rows] = 0.5 * minus2
    sine2[:, rows, rows] = 0.25 * minus2 * plus2
    return cosine, one_minus, sine2


def _dot4(U: list[NDArray[np.float64]], V: list[NDArray[np.float64]]) -> NDArray[np.float64]:
    return U[0] * V[0] + U[1] * V[1] + U[2] * V[2] + U[3] * V[3]


def _cofactors(
    X: list[NDArray[np.float64]], Y: list[NDArray[np.float64]], Z: list[NDArray[np.float64]]
) -> list[NDArray[np.float64]]:
    """``d`` with ``det[X; Y; Z; v] = d . v`` (the 4-D cross product), for vectors as lists of coordinates."""

    def minor(i: int, j: int, k: int) -> NDArray[np.float64]:
        return (
            X[i] * (Y[j] * Z[k] - Y[k] * Z[j]) - X[j] * (Y[i] * Z[k] - Y[k] * Z[i]) + X[k] * (Y[i] * Z[j] - Y[j] * Z[i])
        )

    return [-minor(1, 2, 3), minor(0, 2, 3), -minor(0, 1, 3), minor(0, 1, 2)]


#: The pairs of a line's three constraints, each with the one left.
_EDGE_PAIRS = (((0, 1), 2), ((0, 2), 1), ((1, 2), 0))


def _edge_weights(
    e: list[NDArray[np.float64]],
    cosine: dict[tuple[int, int], NDArray[np.float64]],
    one_minus: dict[tuple[int, int], NDArray[np.float64]],
    sine2: dict[tuple[int, int], NDArray[np.float64]],
) -> NDArray[np.float64]:
    """``W_E`` times the 3-volume of the normals: the sum over a line's six flags of ``h_F h_FG h_GE``.

    For the 2-face ``G`` of constraints ``(a, b)`` (unit normals at cosine ``g``, offsets
    ``e_a, e_b`` from the apex) its two flags add
    ``e_a (e_b - g e_a) / sin + e_b (e_a - g e_b) / sin = ((1 - g)(e_a^2 + e_b^2) - (e_a - e_b)^2) / sin``;
    the edge lies at ``(e_x - n_x . p_G) sin / vol3`` from ``G``'s foot of the apex
    ``p_G = alpha n_a + beta n_b`` within ``G``, so the sines cancel.
    """
    W = np.zeros_like(e[0])
    for (a, b), x in _EDGE_PAIRS:
        g = cosine[a, b]
        s2 = np.where(sine2[a, b] > 0, sine2[a, b], 1.0)
        flags = one_minus[a, b] * (e[a] * e[a] + e[b] * e[b]) - (e[a] - e[b]) ** 2
        foot = ((e[a] - g * e[b]) * _pair(cosine, a, x) + (e[b] - g * e[a]) * _pair(cosine, b, x)) / s2
        W += flags * (e[x] - foot)
    return W


def _pair(table: dict[tuple[int, int], NDArray[np.float64]], a: int, b: int) -> NDArray[np.float64]:
    return table[(a, b) if a < b else (b, a)]


#: Lines whose normals' 3-volume is below this get their foot of the centre refined once (the
#: Gram system's condition is the square of theirs).
_REFINE_BELOW = 0.1
#: A line this close to meeting a set (in unit-cube lengths) counts as meeting it, for the doubts.
_LIVE_MARGIN = 1e-6


def _edge_fractions(w: NDArray[np.float64], c: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """``vol{u in [0, 1]^4 : w_j . u <= c_j}`` for ``(N, h, 4)`` rows ``w >= 0``, from the lengths of its edges.

    The facet formula ``vol_d(P) = (1/d) sum_F h_F vol_(d-1)(F)`` (``h_F`` the signed distance
    from an apex to facet ``F``'s hyperplane), applied three times with the apex projected onto
    each face in turn, is a sum over the flags *facet ⊃ 2-face ⊃ edge*:
    ``vol(P) = (1/24) sum_E W_E len(E)``. An edge lies on a line where three constraints meet
    (box faces and rows), and ``W_E`` is a closed form in those three constraints alone
    (:func:`_edge_weights`): no vertex enumeration, no triangulation. Every line that may hold an
    edge (:func:`_edge_candidates`) is clipped by the other constraints in closed form. The apex is
    the centre of the cube, so every distance that counts is at most 1 (a face whose hyperplane
    misses the cube has no edge) and the terms cannot cancel beyond rounding.

    The sum counts an edge once per triple of constraints through it: right when exactly three
    contain it. Where more do (the row hyperplanes of a 4-finger candidate often share a line),
    a symbolic perturbation of the offsets decides, for every line alike, whether a constraint
    that contains it keeps it or cuts it off (:func:`_perturbed_keeps`), so the sum is the volume
    of the perturbed polytope in the limit, the data's.

    Floating point decides only what it can: a line's three normals have a 3-volume of at least
    ``EDGE_LINE_SINE`` (below ``EDGE_DEPENDENT_SINE`` they meet in no line); another constraint
    crosses it at a 4-volume of at least ``EDGE_CROSSING_SINE``, or contains it to
    ``EDGE_CONTAINS_RTOL``, or misses it, parallel or beyond the cube, by ``EDGE_DECIDED_RTOL``.
    A set with anything in between on a line that may meet it is returned untrusted, for the
    caller to enumerate.

    Returns
    -------
    ``(fractions, trusted)``, both ``(N,)``.
    """
    N, h, _ = w.shape
    step = max(1, _EDGE_ENTRIES // len(_edge_lines(h).constraints))  # bounded memory: (sets, lines) arrays
    if N <= step:
        return _edge_block(w, c)
    parts = [_edge_block(w[start : start + step], c[start : start + step]) for start in range(0, N, step)]
    return np.concatenate([part[0] for part in parts]), np.concatenate([part[1] for part in parts])


#: Entries of the (sets, possible lines) arrays of one block of :func:`_edge_fractions`.
_EDGE_ENTRIES = 1 << 20


def _edge_block(w: NDArray[np.float64], c: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """:func:`_edge_fractions` of one block of sets."""
    N, h, n = w.shape
    m = 2 * n + h
    lines = _edge_lines(h)
    norms = np.sqrt(np.einsum("nhi,nhi->nh", w, w))
    unit = w / norms[:, :, None]
    normals = np.zeros((N, m, n))  # u_i >= 0 has normal -e_i, u_i <= 1 has e_i, then the rows'
    normals[:, :n] = -np.eye(n)
    normals[:, n : 2 * n] = np.eye(n)
    normals[:, 2 * n :] = unit
    offsets = np.full((N, m), 0.5)  # from the centre of the cube
    offsets[:, 2 * n :] = (c - 0.5 * last_sums(w)) / norms
    poly, kind = _edge_candidates(w, c, lines)
    through = lines.constraints[kind]  # (D, 3)
    at = poly[:, None] * m + through  # each constraint's place in (N, m) arrays
    by_coordinate = [np.ascontiguousarray(normals[:, :, i]).reshape(-1) for i in range(n)]
    X, Y, Z = ([np.take(coordinate, at[:, k]) for coordinate in by_coordinate] for k in range(3))
    e = [np.take(offsets.reshape(-1), at[:, k]) for k in range(3)]
    tables = _constraint_cosines(unit)
    cosine, one_minus, sine2 = (
        {pair: np.take(table.reshape(-1), at[:, pair[0]] * m + through[:, pair[1]]) for pair, _ in _EDGE_PAIRS}
        for table in tables
    )
    d = _cofactors(X, Y, Z)
    volume3 = np.sqrt(_dot4(d, d))
    line = volume3 >= EDGE_LINE_SINE
    nearly = (volume3 > EDGE_DEPENDENT_SINE) & ~line
    safe = np.where(line, volume3, 1.0)
    gram = _gram_inverse(cosine, sine2, safe * safe)
    x0 = gram.foot((X, Y, Z), e, line & (volume3 < _REFINE_BELOW))
    W = _edge_weights(e, cosine, one_minus, sine2) / safe
    direction = [component / safe for component in d]
    upper, lower, weak = _clipped(
        direction, x0, unit, offsets, poly, kind, lines, np.where(line, EDGE_CROSSING_SINE / safe, 0.0)
    )
    cut_off = ~line
    doubtful = np.zeros(len(poly), dtype=bool)
    if weak is not None:
        q, on, s, r = weak
        # Both scaled by the 3-volume are the 4-volume of the four normals and the consistency
        # determinant: symmetric in the four constraints, the same decision from each of their lines.
        S4, R4 = np.abs(s) * volume3[on], np.abs(r) * volume3[on]
        contains = (S4 <= EDGE_CONTAINS_RTOL) & (R4 <= EDGE_CONTAINS_RTOL)
        away = ~contains & (np.abs(r) > 1.5 * np.abs(s)) & (R4 >= EDGE_DECIDED_RTOL)  # |t| <= 1 in the cube
        doubtful[on[~contains & ~away]] = True
        cut_off[on[away & (r < 0)]] = True
        inside = np.flatnonzero(contains)
        if len(inside):
            q, on = q[inside], on[inside]
            toward = [np.take(tables[0].reshape(-1), at[on, k] * m + q) for k in range(3)]
            keeps, sure = _perturbed_keeps(through[on], q, gram.take(on).solve(toward))
            cut_off[on[~keeps]] = True
            doubtful[on[~sure]] = True
    span = upper - lower
    length = np.where(cut_off, 0.0, np.maximum(span, 0.0))
    doubt = (doubtful & ~cut_off & (span > -_LIVE_MARGIN)) | nearly
    trusted = np.bincount(poly, weights=doubt, minlength=N) == 0
    return np.bincount(poly, weights=W * length, minlength=N) / 24.0, trusted


class _GramInverse(NamedTuple):
    """The inverses of lines' ``3 x 3`` Gram matrices of unit normals, as adjugates over determinants."""

    adjugate: tuple[tuple[NDArray[np.float64], ...], ...]
    det: NDArray[np.float64]

    def take(self, index: NDArray[np.intp]) -> _GramInverse:
        return _GramInverse(tuple(tuple(entry[index] for entry in row) for row in self.adjugate), self.det[index])

    def solve(self, rhs: list[NDArray[np.float64]]) -> list[NDArray[np.float64]]:
        return [(row[0] * rhs[0] + row[1] * rhs[1] + row[2] * rhs[2]) / self.det for row in self.adjugate]

    def foot(
        self, V: tuple[list[NDArray[np.float64]], ...], e: list[NDArray[np.float64]], refine: NDArray[np.bool_]
    ) -> list[NDArray[np.float64]]:
        """The point of each line nearest the apex, ``V^T G^-1 e``, refined once where ``refine``."""
        lam = self.solve(e)
        x0 = [lam[0] * V[0][i] + lam[1] * V[1][i] + lam[2] * V[2][i] for i in range(4)]
        again = np.flatnonzero(refine)
        if len(again):
            part = [[coordinate[again] for coordinate in vector] for vector in V]
            near = [coordinate[again] for coordinate in x0]
            step = self.take(again).solve([e[k][again] - _dot4(part[k], near) for k in range(3)])
            for i in range(4):
                x0[i][again] += step[0] * part[0][i] + step[1] * part[1][i] + step[2] * part[2][i]
        return x0


def _gram_inverse(
    cosine: dict[tuple[int, int], NDArray[np.float64]],
    sine2: dict[tuple[int, int], NDArray[np.float64]],
    det: NDArray[np.float64],
) -> _GramInverse:
    """``[[1, g01, g02], [g01, 1, g12], [g02, g12, 1]]^-1``; the diagonal minors are the accurate ``sine^2``."""
    g01, g02, g12 = cosine[0, 1], cosine[0, 2], cosine[1, 2]
    a01, a02, a12 = g02 * g12 - g01, g01 * g12 - g02, g01 * g02 - g12
    return _GramInverse(((sine2[1, 2], a01, a02), (a01, sine2[0, 2], a12), (a02, a12, sine2[0, 1])), det)


def _clipped(
    direction: list[NDArray[np.float64]],
    x0: list[NDArray[np.float64]],
    unit: NDArray[np.float64],
    offsets: NDArray[np.float64],
    poly: NDArray[np.intp],
    kind: NDArray[np.intp],
    lines: _EdgeLines,
    crossing: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], tuple[NDArray[Any], ...] | None]:
    """Each line ``x0 + t direction`` clipped by the constraints not through it: ``t`` in ``[lower, upper]``.

    A constraint crossing the line with ``|s| >= crossing`` (``s`` its normal along the
    direction) bounds ``t`` by ``r / s`` (``r`` its slack at ``x0``); the others, nearly parallel,
    are returned as ``(constraint, line, s, r)`` for the caller to decide. Of a coordinate the
    line's face fixes, one face is through the line and the other parallel, a unit away. One
    ``(D,)`` array at a time: ``(h, D)`` ones are slower to gather and fall out of cache.
    """
    n = 4
    D = len(poly)
    upper, lower = np.full(D, np.inf), np.full(D, -np.inf)
    line = crossing > 0
    weak: list[tuple[NDArray[Any], ...]] = []
    with np.errstate(divide="ignore", invalid="ignore"):
        for i in range(n):  # 0 <= u_i <= 1, about the centre: |x0_i + t d_i| <= 1/2
            d, x = direction[i], x0[i]
            free = ~lines.fixed[i][kind]
            strong = (np.abs(d) >= crossing) & free
            inverse = 1.0 / d
            centre, half = -x * inverse, 0.5 * np.abs(inverse)
            np.minimum(upper, np.where(strong, centre + half, np.inf), out=upper)
            np.maximum(lower, np.where(strong, centre - half, -np.inf), out=lower)
            parallel = np.flatnonzero(free & ~strong & line)
            if len(parallel):
                for q, sign in ((i, -1.0), (n + i, 1.0)):
                    weak.append((np.full(len(parallel), q), parallel, sign * d[parallel], 0.5 - sign * x[parallel]))
        by_row = np.ascontiguousarray(unit.transpose(1, 2, 0))  # (h, n, N)
        for j in range(unit.shape[1]):
            row = [np.take(by_row[j, i], poly) for i in range(n)]
            s = _dot4(row, direction)
            r = np.take(offsets[:, 2 * n + j], poly) - _dot4(row, x0)
            other = ~lines.own_rows[j][kind]
            crosses = (np.abs(s) >= crossing) & other
            ratio = r / s
            np.minimum(upper, np.where(crosses & (s > 0), ratio, np.inf), out=upper)
            np.maximum(lower, np.where(crosses & (s < 0), ratio, -np.inf), out=lower)
            parallel = np.flatnonzero(other & ~crosses & line)
            if len(parallel):
                weak.append((np.full(len(parallel), 2 * n + j), parallel, s[parallel], r[parallel]))
    if not weak:
        return upper, lower, None
    return upper, lower, tuple(np.concatenate(part) for part in zip(*weak, strict=True))


def _perturbed_keeps(
    through: NDArray[np.intp], q: NDArray[np.intp], lam: list[NDArray[np.float64]]
) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """Whether constraint ``q``, containing the line of constraints ``through``, keeps it under the perturbation.

    Offsets ``e_k`` become ``e_k + eps^(k + 1)``. With ``n_q = sum lam_k n_k`` over the line's
    constraints, ``q``'s slack on the moved line is ``eps^(q+1) - sum lam_k eps^(k+1)``: its sign is
    that of the coefficient of the lowest-numbered constraint with one (``q``'s is 1).
    Coefficients within ``EDGE_PERTURBATION_ZERO`` are structural zeros; between it and
    ``EDGE_PERTURBATION_SURE``, ``sure`` is False.
    """
    K = len(q)
    coefficient = np.stack([-lam[0], -lam[1], -lam[2], np.ones(K)], axis=1)
    index = np.concatenate([through, q[:, None]], axis=1)
    size = np.abs(coefficient)
    sure = ~np.any((size > EDGE_PERTURBATION_ZERO) & (size < EDGE_PERTURBATION_SURE), axis=1)
    coefficient = np.where(size <= EDGE_PERTURBATION_ZERO, 0.0, coefficient)
    ordered = np.take_along_axis(coefficient, np.argsort(index, axis=1), axis=1)
    leading = ordered[np.arange(K), np.argmax(ordered != 0, axis=1)]
    return leading > 0, sure


# ============================================================================ one candidate
def representable_box_volume(lengths: ArrayLike, scale: float) -> float:
    """``prod(L)``, or an :class:`InvalidInput` saying why it cannot be represented as a float.

    Edge lengths lie between ``EDGE_RTOL * scale`` and ``2 * scale``, so the partial products stay
    within the range of the result: the product is exact to rounding whenever it is a normal float.
    """
    L = np.asarray(lengths, dtype=float)
    with np.errstate(over="ignore", under="ignore"):
        volume = float(np.prod(L))
    if not math.isfinite(volume) or volume < sys.float_info.min:
        exponent = float(np.sum(np.log10(L)))
        raise InvalidInput(
            f"the edge box's volume, about 1e{exponent:.0f} ({len(L)} edges of the object's size "
            f"{scale:.3g}), is outside the range of a float; use fill_fraction, which is, or express "
            "the coordinates in other units"
        )
    return volume


def region_fill_fraction(A: ArrayLike, b: ArrayLike, lengths: ArrayLike, scale: float) -> float:
    """Exact ``volume / prod(L)`` of one region: the fast path for ``Region.fill_fraction``.

    With 2 to 4 edges the failing sets are clipped out of the unit cube in plain floats
    (:func:`_clipped_fill_fraction`): with 2 or 3 their oriented boundaries, exact to rounding by
    construction; with 4 a polytope whose vertices and volume (Lawrence's formula, with a bound on
    its rounding) are then certified. What the certificate cannot vouch for (narrow failing sets at
    small ``mu``, ill-conditioned vertices), and more edges, go through the enumeration of
    :func:`region_volumes` (same pruning, vertices and slicing or triangulation, arranged for one
    candidate). Both are exact to rounding, in units in which the answer does not depend on
    ``scale``.

    Parameters
    ----------
    A, b
        ``(n, J)`` and ``(J,)`` hyperplanes of one candidate (one sign in ``A``).
    lengths
        ``(n,)`` edge lengths.
    scale
        The object's size.

    Returns
    -------
    The fraction of the box that is graspable, 0 below ``VOLUME_ZERO_RTOL``.

    Raises
    ------
    ValueError
        When ``A`` has entries of both signs.
    """
    fraction = _clipped_fill_fraction(A, b, lengths)
    if fraction is not None:
        return fraction
    return _enumerated_fill_fraction(A, b, lengths, scale)


def _enumerated_fill_fraction(A: ArrayLike, b: ArrayLike, lengths: ArrayLike, scale: float) -> float:
    """:func:`region_fill_fraction` by the enumeration of :func:`region_volumes`, for one candidate.

    The same pruning, vertices and slicing or triangulation, arranged for one candidate: both
    failing sets go through the enumeration together, padded to one number of rows (a padding row
    ``0 . y <= 1`` is never active and makes its systems singular), and the implied-row test runs
    only when there are enough rows to pay for it. Everything is in units of ``scale``, so the
    answer does not depend on it.
    """
    A = np.asarray(A, dtype=float)
    n, J = A.shape
    if J == 0:
        return 0.0
    s = -1.0 if A.sum() < 0.0 else 1.0
    a = A.T * s
    if a.min() < -SIGN_RTOL * np.abs(a).max():
        raise ValueError("hyperplane coefficients of one candidate must all have one sign (eq. 14)")
    np.maximum(a, 0.0, out=a)
    norms = np.sqrt(np.einsum("jn,jn->j", a, a))
    norms = np.where(norms > 0, norms, 1.0)  # a row of zeros: the constant b (see _down_closed_frame)
    a /= norms[:, None]
    Lu = np.asarray(lengths, dtype=float) / scale
    sb = (s / scale) * np.asarray(b, dtype=float) / norms
    reach = a @ Lu
    sets = []
    for c in (-sb, reach + sb):
        if c.min() < 0.0:
            continue  # empty
        cut = c < reach
        if not cut.any():
            return 0.0  # every placement fails
        sets.append((a[cut], c[cut]))
    if not sets:
        return 1.0
    h = max(len(c) for _, c in sets)
    rows = np.zeros((len(sets), h, n))
    offs = np.ones((len(sets), h))
    for i, (r, c) in enumerate(sets):
        rows[i, : len(c)] = r
        offs[i, : len(c)] = c
    boxes = np.broadcast_to(Lu, (len(sets), n))
    if h > _LEAN_ROWS.get(n, 1):
        kept = _drop_implied(rows, offs, boxes)
        h = int(kept.sum(axis=1).max())
        index = np.argsort(~kept, axis=1, kind="stable")[:, :h]
        rows = np.take_along_axis(rows, index[:, :, None], axis=1)
        offs = np.where(np.take_along_axis(kept, index, axis=1), np.take_along_axis(offs, index, axis=1), 1.0)
        rows *= np.take_along_axis(kept, index, axis=1)[:, :, None]
    if n <= 3:
        failing = _lean_down_closed_volumes(rows, offs, Lu).sum()
    else:
        failing = polytope_volumes(rows, offs, np.ascontiguousarray(boxes)).sum()
    fraction = 1.0 - failing / np.prod(Lu)
    return 0.0 if fraction <= VOLUME_ZERO_RTOL else float(fraction)


def scaled_volume(units: float, scale: float, n: int) -> float:
    """A volume computed in units of ``scale``, in length units: ``units * scale**n``, if representable."""
    with np.errstate(over="ignore", under="ignore"):
        volume = float(units) * float(scale) ** n
    if units and (not math.isfinite(volume) or volume < sys.float_info.min):
        raise InvalidInput(
            f"a volume of about 1e{math.log10(units) + n * math.log10(scale):.0f} is outside the range of a "
            "float; express the coordinates in other units"
        )
    return volume


def region_volume(A: ArrayLike, b: ArrayLike, lengths: ArrayLike, scale: float) -> float:
    """Exact volume of one region, ``fill fraction * prod(L)`` (:func:`region_fill_fraction`)."""
    return region_fill_fraction(A, b, lengths, scale) * representable_box_volume(lengths, scale)


#: Rows per failing set up to which :func:`region_volume` skips the implied-row test (below
#: it, the test costs more than the systems it saves).
_LEAN_ROWS = {2: 4, 3: 3}


@cache
def _lean_tables(n: int, h: int) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Constraint-index tables for :func:`_lean_down_closed_volumes` (``n`` = 2 or 3).

    Constraints are numbered ``y_i >= 0`` (``i``), ``y_i <= L_i`` (``n + i``), rows (``2n + j``).
    Returns the ``n``-subsets with the last coordinate free (their last coordinate is a
    vertex height) and, for ``n = 3``, the pairs of constraints not on ``y_3`` (their lines
    cross a slice ``y_3 = t`` at its possible vertices).
    """
    m = 2 * n + h
    systems = [
        s for s in itertools.combinations(range(m), n)
        if not any(i in s and n + i in s for i in range(n)) and n - 1 not in s and 2 * n - 1 not in s
    ]  # fmt: skip
    # Pairs of a y_1 bound or a row with a row (two box faces, or a y_2 bound with anything,
    # fix y_2 at an end of its range, already a breakpoint).
    pairs = [(i, r) for i in (0, n) for r in range(2 * n, m)] + list(itertools.combinations(range(2 * n, m), 2))
    tables = (np.array(systems, dtype=np.intp).reshape(-1, n), np.array(pairs, dtype=np.intp).reshape(-1, 2))
    for t in tables:
        t.setflags(write=False)
    return tables


def _lean_down_closed_volumes(
    a: NDArray[np.float64], c: NDArray[np.float64], L: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Volumes of a few down-closed polytopes (``a >= 0``, 2 or 3 dimensions, one box ``L``).

    The slicing of :func:`slice_volumes`, arranged for few polytopes and few numpy calls:
    the heights are the last coordinates of every regular system (no feasibility test: a
    superset of the vertex heights is exact too); in 3 dimensions the slice at ``y_3 = t`` has
    its possible vertices on the lines of pairs of constraints, at ``y_2 = alpha + beta t``;
    the innermost lengths are ``min(L_1, min_j (c_j - ...) / a_j1)`` (down-closed sets).
    """
    N, h, n = a.shape
    systems, pairs = _lean_tables(n, h)
    R = np.empty((N, 2 * n + h, n))
    R[:, :n] = -np.eye(n)
    R[:, n : 2 * n] = np.eye(n)
    R[:, 2 * n :] = a
    o = np.empty((N, 2 * n + h))
    o[:, :n] = 0.0
    o[:, n : 2 * n] = L
    o[:, 2 * n :] = c
    M = R[:, systems]  # (N, T, n, n)
    r = o[:, systems]  # (N, T, n)
    # Cramer's rule for the last coordinate only: det(M with its last column replaced by r) /
    # det(M), both expanded along that column with the same cofactors.
    if n == 2:
        cof = np.stack([M[..., 1, 0], -M[..., 0, 0]], axis=-1)
    else:
        i, j = [1, 2, 0], [2, 0, 1]
        cof = M[..., i, 0] * M[..., j, 1] - M[..., i, 1] * M[..., j, 0]
    det = np.einsum("nti,nti->nt", M[..., n - 1], cof)
    regular = np.abs(det) > 1e-300
    t = np.einsum("nti,nti->nt", r, cof) / np.where(regular, det, 1.0)
    top = L[n - 1]
    inside = regular & (t > 0.0) & (t < top)
    S = int(inside.sum(axis=1).max()) + 1
    # Distinct heights of each polytope, then padding with the top (zero-width segments).
    heights = np.sort(np.where(inside, t, top), axis=1)[:, : S - 1]
    heights = np.concatenate([np.zeros((N, 1)), heights, np.full((N, 1), top)], axis=1)
    width = np.diff(heights, axis=1)  # (N, S)
    a1 = a[..., 0]
    positive = a1 > 0
    every = bool(positive.all())
    inv_a1 = np.where(positive, 1.0 / np.where(positive, a1, 1.0), 0.0)

    def lengths(rem: NDArray[np.float64]) -> NDArray[np.float64]:
        # rem (..., h): c_j minus the other coordinates' terms; length of y_1 in [0, L_1].
        shape = (N,) + (1,) * (rem.ndim - 2) + (h,)
        if every:
            bound = rem * inv_a1.reshape(shape)
        else:
            bound = np.where(positive.reshape(shape), rem * inv_a1.reshape(shape), np.where(rem >= 0, np.inf, -np.inf))
        return np.maximum(np.minimum(bound.min(axis=-1), L[0]), 0.0)

    if n == 2:
        mid = heights[:, :-1] + 0.5 * width  # (N, S): the length is linear on each segment
        rem = c[:, None, :] - a[:, None, :, 1] * mid[..., None]
        return np.sum(width * lengths(rem), axis=1)
    nodes, weights = _GAUSS[2]
    tn = heights[:, :-1, None] + width[..., None] * nodes  # (N, S, 2)
    P = R[:, pairs][..., :2]  # (N, Q, 2, 2) rows on (y_1, y_2)
    po = o[:, pairs]  # (N, Q, 2)
    p3 = R[:, pairs][..., 2]  # (N, Q, 2)
    det2 = P[..., 0, 0] * P[..., 1, 1] - P[..., 0, 1] * P[..., 1, 0]
    ok2 = np.abs(det2) > 1e-300
    inv = np.where(ok2, 1.0 / np.where(ok2, det2, 1.0), 0.0)
    alpha = (P[..., 0, 0] * po[..., 1] - P[..., 1, 0] * po[..., 0]) * inv
    beta = (P[..., 1, 0] * p3[..., 0] - P[..., 0, 0] * p3[..., 1]) * inv
    y2 = np.clip(alpha[:, None, None, :] + beta[:, None, None, :] * tn[..., None], 0.0, L[1])
    y2 = np.where(ok2[:, None, None, :], y2, 0.0)
    y2 = np.sort(np.concatenate([y2, np.full(y2.shape[:-1] + (1,), L[1])], axis=-1), axis=-1)
    step = np.diff(y2, axis=-1, prepend=0.0)  # (N, S, 2, B)
    mid = y2 - 0.5 * step
    rem = (
        c[:, None, None, None, :]
        - a[:, None, None, None, :, 1] * mid[..., None]
        - a[:, None, None, None, :, 2] * tn[..., None, None]
    )
    area = np.sum(step * lengths(rem), axis=-1)  # (N, S, 2)
    return np.sum(width * np.sum(weights * area, axis=-1), axis=1)


# ---------------------------------------------------------------------------- certified clipping
# One region at a time, plain floats beat numpy's call overhead on sets this small. Floats decide
# on which side of a row each vertex lies, and cannot always tell (issue 11); what they decide
# must not matter. In 2 and 3 dimensions the clipping keeps the set's oriented boundary (faces as
# vertex cycles, each cut edge's new vertex shared by its two faces, the cap chained from the cut
# edges), so it stays a closed surface whatever the signs, and whatever a sign or an interpolation
# gets wrong lies within rounding of the cutting row: the signed volume is exact to rounding (no
# tolerance, no certificate). In 4 dimensions the clipping only proposes a polytope (keyed by
# constraints, cheaper than a boundary of 3-D faces) and a certificate, one batch of array
# operations for both failing sets, proves it is the failing set's: every proposed vertex is
# within its conditioning of the vertex of its own constraints, which clears every other
# constraint; each of its edges leads to another proposed vertex, so (the graph of a polytope
# being connected) none is missing. Its rows are first pushed out by ~1e-11 (by different
# amounts), which makes the polytope simple and splits a vertex where more than ``n`` constraints
# of the data meet into a cluster the certificate can tell apart; the volume is evaluated back at
# the data's rows by Lawrence's formula (a polynomial in the push). What the certificate cannot
# vouch for (narrow failing sets at small ``mu``, ill-conditioned vertices) returns None, for the
# enumeration.

#: Numbers of edges whose regions are clipped (with more edges: the enumeration).
_CLIPPED_DIMENSIONS = (2, 3, 4)
#: Rows are pushed out by ``CLIP_PUSH_RTOL * (1 + w_j)`` (``w_j`` in ``[0, 1)``, distinct) before
#: clipping (the certificate needs the pushed polytope's vertices ``>> rounding * condition`` apart,
#: and the push small enough for the polynomial back to the data to be short); the ``w_j`` are
#: ``j * g mod 1`` (``j = 1, 2, ...``), for one of these ``g``, and the other when the first leaves
#: a degenerate vertex of the data unsplit.
_CLIP_PUSH_STEPS = ((math.sqrt(5.0) - 1.0) / 2.0, math.sqrt(2.0) - 1.0)
#: Generic directions tried in Lawrence's formula (the one with the smallest bound is used).
_LAWRENCE_DIRECTIONS = 12
#: Vertex budget of one clipping (beyond: the enumeration).
_CLIP_VERTICES_MAX = 4000
#: Up to this many hyperplanes the rows are made in plain floats (beyond: arrays are faster).
_PLAIN_ROWS_MAX = 6
#: The unit roundoff of a float.
_UNIT_ROUNDOFF = 2.0**-53
#: Two-point Gauss-Legendre nodes on [0, 1] (weights 1/2) as plain floats: ``_GAUSS[2]``'s.
_GAUSS_2 = tuple(float(node) for node in _GAUSS[2][0])

#: Rows of a failing set in unit-cube coordinates: unit normal ``a >= 0`` and offset ``c >= 0``.
_Rows = list[tuple[tuple[float, ...], float]]
#: The same with ``a . (1, ..., 1)``, the most the row's left side takes in the cube.
_CubeRows = list[tuple[tuple[float, ...], float, float]]


class _Uncertified(Exception):
    """A clipping, or its volume, that the certificate cannot vouch for (other pushes may do)."""


class _IllConditioned(_Uncertified):
    """A vertex system too ill-conditioned for the certificate, whatever the push."""


def _clipped_fill_fraction(A: ArrayLike, b: ArrayLike, lengths: ArrayLike) -> float | None:
    """:func:`region_fill_fraction` by clipping, or None where it defers to the enumeration.

    In coordinates ``z = l / L`` (and ``z = 1 - l / L`` for ``{s g >= 0}``) both failing sets are
    ``{z in [0, 1]^n : a_j . z <= c_j}`` with unit ``a_j >= 0``, and their volumes are fractions of
    the box. Rows implied by the pivot are dropped; a set of one row in up to 3 dimensions has a
    closed form (:func:`_one_row_fraction`), the others are clipped: in 2 and 3 dimensions exactly
    (:func:`_clipped_area`, :func:`_clipped_volume`), in 4 certified (:func:`_clip_cube`,
    :func:`_certified_volumes`).
    """
    A = np.asarray(A, dtype=float)
    if A.ndim != 2:
        return None
    n, J = A.shape
    if n not in _CLIPPED_DIMENSIONS or J == 0:
        return None
    both = _unit_cube_rows(A, b, lengths)
    if both is None:
        return None
    down, up = both
    failing = 0.0
    clipped: list[_Rows] = []
    for rows in (down, up):
        if min([c for _, c, _ in rows]) < 0.0:
            continue  # empty
        cutting = [row for row in rows if row[1] < row[2]]
        if not cutting:
            return 0.0  # every placement fails
        if len(cutting) > 1 and n <= 3:
            cutting = _without_implied(cutting)  # for the closed form
        if len(cutting) == 1 and n <= 3:
            a, c, _ = cutting[0]
            failing += _one_row_fraction(sorted(a), c)
            continue
        deepest: dict[tuple[float, ...], float] = {}  # rows of one normal: the smallest offset
        for a, c, _ in cutting:
            if c < deepest.get(a, math.inf):
                deepest[a] = c
        ordered = sorted(deepest.items(), key=lambda row: row[1])  # deep cuts first
        if n == 2:
            failing += _clipped_area(ordered)
        elif n == 3:
            try:
                failing += _clipped_volume(ordered)
            except _Uncertified:
                return None
        else:
            clipped.append(ordered)
    for step in _CLIP_PUSH_STEPS if clipped else (0.0,):
        try:
            sets = [(rows, *_clip_cube(rows, n, step)) for rows in clipped]
            total = failing + (float(_certified_volumes(sets, n).sum()) if sets else 0.0)
        except _IllConditioned:
            return None
        except _Uncertified:
            continue
        fraction = 1.0 - total
        return 0.0 if fraction <= VOLUME_ZERO_RTOL else fraction
    return None


def _unit_cube_rows(A: NDArray[np.float64], b: ArrayLike, lengths: ArrayLike) -> tuple[_CubeRows, _CubeRows] | None:
    """Both failing sets' rows ``(a, c, a . 1)`` in unit-cube coordinates, or None (non-finite data, zero rows).

    ``{s g < 0} = {a . z < -sb}``; ``{s g > 0}`` is, in ``z -> 1 - z``, ``{a . z < a . 1 + sb}``, with
    ``a = s A_j * L / |s A_j * L|`` and ``sb = s b_j / |s A_j * L|``. Plain floats for a few rows,
    arrays for more (the same operations, the same numbers).

    Raises
    ------
    ValueError
        When ``A`` has entries of both signs.
    """
    n, J = A.shape
    if J <= _PLAIN_ROWS_MAX:
        columns = A.T.tolist()
        L = np.asarray(lengths, dtype=float).ravel().tolist()
        offsets = np.asarray(b, dtype=float).ravel().tolist()
        if len(L) != n or len(offsets) != J:
            return None
        biggest = max([max(map(abs, column)) for column in columns])
        if not (math.isfinite(biggest) and all(map(math.isfinite, L)) and all(map(math.isfinite, offsets))):
            return None
        s = -1.0 if sum(map(sum, columns)) < 0.0 else 1.0
        down: _CubeRows = []
        up: _CubeRows = []
        for column, offset in zip(columns, offsets, strict=True):
            row = [s * x for x in column]
            if min(row) < -SIGN_RTOL * biggest:
                raise ValueError("hyperplane coefficients of one candidate must all have one sign (eq. 14)")
            row = [x * length if x > 0.0 else 0.0 for x, length in zip(row, L, strict=True)]
            norm = math.sqrt(sum([x * x for x in row]))
            if not norm > 0.0:
                return None
            a = tuple([x / norm for x in row])
            reach = sum(a)
            sb = s * offset / norm
            down.append((a, -sb, reach))
            up.append((a, reach + sb, reach))
        return down, up
    L_ = np.asarray(lengths, dtype=float).ravel()
    b_ = np.asarray(b, dtype=float).ravel()
    if (
        L_.shape != (n,)
        or b_.shape != (J,)
        or not (np.isfinite(A).all() and np.isfinite(L_).all() and np.isfinite(b_).all())
    ):
        return None
    s = -1.0 if A.sum() < 0.0 else 1.0
    rows_ = A.T * s
    if rows_.min() < -SIGN_RTOL * np.abs(rows_).max():
        raise ValueError("hyperplane coefficients of one candidate must all have one sign (eq. 14)")
    rows_ = np.maximum(rows_, 0.0) * L_
    norms = np.sqrt(np.einsum("jn,jn->j", rows_, rows_))
    if not norms.min() > 0.0:
        return None
    rows_ /= norms[:, None]
    reaches = rows_.sum(axis=1)
    sb_ = s * b_ / norms
    normals = list(map(tuple, rows_.tolist()))
    reach_list = reaches.tolist()
    return (
        list(zip(normals, (-sb_).tolist(), reach_list, strict=True)),
        list(zip(normals, (reaches + sb_).tolist(), reach_list, strict=True)),
    )


def _without_implied(rows: _CubeRows) -> _CubeRows:
    """The rows ``(a, c, a . 1)`` not implied by the pivot, the row leaving the least of the diagonal.

    Row ``j`` goes when ``max{a_j . z : z in [0, 1]^n, a_k . z <= c_k}`` (a fractional knapsack,
    filled greedily by ``a_ji / a_ki``) is below ``c_j`` by ``IMPLIED_UNIT_RTOL``: it cuts nothing.
    """
    pivot = min(rows, key=lambda row: row[1] / row[2])
    ak, ck, _ = pivot
    free = [i for i, x in enumerate(ak) if x <= 0.0]
    kept = [pivot]
    for row in rows:
        if row is pivot:
            continue
        aj, cj, _ = row
        best = sum([aj[i] for i in free])
        room = ck
        for ratio, i in sorted([(aj[i] / ak[i], i) for i in range(len(ak)) if ak[i] > 0.0], reverse=True):
            if ratio <= 0.0 or room <= 0.0:
                break
            take = min(1.0, room / ak[i])
            best += take * aj[i]
            room -= take * ak[i]
        if not best < cj - IMPLIED_UNIT_RTOL:
            kept.append(row)
    return kept


def _square_fraction(w1: float, w2: float, c: float) -> float:
    """Area of ``{u in [0, 1]^2 : w1 u1 + w2 u2 <= c}`` for ``0 <= w1 <= w2`` (:func:`_unit_square_fraction`)."""
    if w1 > 0.0:
        p = min(max((c - w2) / w1, 0.0), 1.0)
        q = min(max(c / w1, 0.0), 1.0)
        return p + (q - p) * min(max((c - 0.5 * w1 * (p + q)) / w2, 0.0), 1.0)
    if w2 > 0.0:
        return min(max(c / w2, 0.0), 1.0)
    return 1.0 if c >= 0.0 else 0.0


def _one_row_fraction(w: list[float], c: float) -> float:
    """``vol{u in [0, 1]^n : w . u <= c}`` for sorted ``w >= 0``, ``n`` = 2 or 3 (:func:`_unit_box_fraction`).

    In 3 dimensions the area over ``u_3 = t`` is quadratic between the breakpoints where
    ``c - w_3 t`` is a subset sum of ``w_1, w_2``: two Gauss-Legendre nodes per segment are exact,
    and every term is nonnegative (no inclusion-exclusion).
    """
    if len(w) == 2:
        return _square_fraction(w[0], w[1], c)
    w1, w2, w3 = w
    points = sorted([0.0, 1.0] + [min(max((c - s) / w3, 0.0), 1.0) for s in (0.0, w1, w2, w1 + w2)])
    g1, g2 = _GAUSS_2
    total = 0.0
    for lo, hi in itertools.pairwise(points):
        width = hi - lo
        if width > 0.0:
            first = _square_fraction(w1, w2, c - w3 * (lo + g1 * width))
            total += 0.5 * width * (first + _square_fraction(w1, w2, c - w3 * (lo + g2 * width)))
    return total


def _clipped_area(rows: _Rows) -> float:
    """``area{z in [0, 1]^2 : a_j . z <= c_j}`` by clipping the square's counterclockwise boundary.

    Each row keeps the vertices on its side and puts one new vertex on each edge it crosses; the
    area is the shoelace sum. Whatever a rounded sign decides moves the boundary only within
    rounding of the row, so the area is exact to rounding.
    """
    polygon = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    for (a0, a1), c in rows:
        slacks = [a0 * p + a1 * q - c for p, q in polygon]
        if max(slacks) <= 0.0:
            continue
        clipped = []
        previous, sp = polygon[-1], slacks[-1]
        for point, sv in zip(polygon, slacks, strict=True):
            if (sp > 0.0) != (sv > 0.0):
                t = sp / (sp - sv)
                clipped.append((previous[0] + t * (point[0] - previous[0]), previous[1] + t * (point[1] - previous[1])))
            if sv <= 0.0:
                clipped.append(point)
            previous, sp = point, sv
        if not clipped:
            return 0.0
        polygon = clipped
    total = 0.0
    x0, y0 = polygon[-1]
    for x1, y1 in polygon:
        total += x0 * y1 - x1 * y0
        x0, y0 = x1, y1
    return 0.5 * total


#: The unit cube's vertices (``x + 2 y + 4 z``) and faces, each a counterclockwise cycle seen from
#: outside, labelled by its constraint (``z_i >= 0``: ``i``, ``z_i <= 1``: ``3 + i``).
_CUBE_VERTICES = tuple((float(c & 1), float((c >> 1) & 1), float((c >> 2) & 1)) for c in range(8))
_CUBE_FACES = (
    (0, (0, 4, 6, 2)),
    (3, (1, 3, 7, 5)),
    (1, (0, 1, 5, 4)),
    (4, (2, 6, 7, 3)),
    (2, (0, 2, 3, 1)),
    (5, (4, 5, 7, 6)),
)


def _clipped_volume(rows: _Rows) -> float:
    """``vol{z in [0, 1]^3 : a_j . z <= c_j}`` by clipping the cube's oriented boundary.

    Each row classifies every vertex once by the sign of its slack; every face keeps its vertices
    on the row's side and, on each edge it crosses, the edge's new vertex (shared with the other
    face of that edge). A face's cut leaves it on an exit and resumes on an entry; the cap runs
    each entry to its exit, so every point is entered and left once and the caps close into
    cycles: the boundary stays closed and oriented whatever the signs were. Anything a rounded
    sign or interpolation gets wrong lies within rounding of that row, so the signed volume
    ``sum det(p, q, r) / 6`` over the faces' fans (faces through the corner 0 add nothing) is exact
    to rounding, however narrow the set.

    Raises
    ------
    _Uncertified
        Beyond ``_CLIP_VERTICES_MAX`` vertices (or if a cap did not close).
    """
    X = list(_CUBE_VERTICES)
    faces: list[tuple[int, tuple[int, ...]]] = list(_CUBE_FACES)
    alive = list(range(8))
    for label, ((a0, a1, a2), c) in enumerate(rows, start=6):
        slack = {}
        for v in alive:
            x, y, z = X[v]
            slack[v] = a0 * x + a1 * y + a2 * z - c
        if max(slack.values()) <= 0.0:
            continue
        cut: dict[tuple[int, int], int] = {}
        kept: list[tuple[int, tuple[int, ...]]] = []
        cap: dict[int, int] = {}
        for face, cycle in faces:
            outside = [slack[v] > 0.0 for v in cycle]
            if not any(outside):
                kept.append((face, cycle))
                continue
            if all(outside):
                continue
            clipped: list[int] = []
            exits = []
            previous = cycle[-1]
            sp = slack[previous]
            for v in cycle:
                sv = slack[v]
                if (sp > 0.0) != (sv > 0.0):
                    key = (previous, v) if previous < v else (v, previous)
                    w = cut.get(key)
                    if w is None:
                        t = sp / (sp - sv)
                        xp, xv = X[previous], X[v]
                        w = len(X)
                        X.append(
                            (xp[0] + t * (xv[0] - xp[0]), xp[1] + t * (xv[1] - xp[1]), xp[2] + t * (xv[2] - xp[2]))
                        )
                        cut[key] = w
                    if sv > 0.0:
                        exits.append(len(clipped))
                    clipped.append(w)
                if sv <= 0.0:
                    clipped.append(v)
                previous, sp = v, sv
            for i in exits:
                cap[clipped[(i + 1) % len(clipped)]] = clipped[i]  # from the next entry back to this exit
            kept.append((face, tuple(clipped)))
        if not kept:
            return 0.0
        while cap:
            start, following = cap.popitem()
            ring = [start]
            while following != start:
                ring.append(following)
                following = cap.pop(following, -1)
                if following < 0:
                    raise _Uncertified  # cannot happen: every cut point is entered and left once
            kept.append((label, tuple(ring)))
        faces = kept
        alive = [v for v in alive if slack[v] <= 0.0] + list(cut.values())
        if len(X) > _CLIP_VERTICES_MAX:
            raise _Uncertified
    total = 0.0
    for face, cycle in faces:
        if face < 3:
            continue  # on z_i = 0, through the corner
        p = X[cycle[0]]
        q = X[cycle[1]]
        for v in cycle[2:]:
            r = X[v]
            total += (
                p[0] * (q[1] * r[2] - q[2] * r[1])
                - p[1] * (q[0] * r[2] - q[2] * r[0])
                + p[2] * (q[0] * r[1] - q[1] * r[0])
            )
            q = r
    return total / 6.0


@cache
def _unit_cube(
    n: int,
) -> tuple[
    tuple[tuple[float, ...], ...], tuple[int, ...], tuple[tuple[int, ...], ...], tuple[tuple[int, tuple[int, int]], ...]
]:
    """The unit cube as a simple polytope: vertices, constraint masks, constraints and edges.

    Constraint ``i`` is ``z_i >= 0``, ``n + i`` is ``z_i <= 1``. An edge is keyed by the mask of its
    ``n - 1`` constraints and holds its two vertices.
    """
    X, masks, tight = [], [], []
    for corner in range(1 << n):
        X.append(tuple(float((corner >> i) & 1) for i in range(n)))
        constraints = tuple(i + n * ((corner >> i) & 1) for i in range(n))
        tight.append(constraints)
        masks.append(sum(1 << i for i in constraints))
    ends: dict[int, list[int]] = {}
    for v, constraints in enumerate(tight):
        for i in constraints:
            ends.setdefault(masks[v] - (1 << i), []).append(v)
    edges = tuple((key, (pair[0], pair[1])) for key, pair in ends.items())
    return tuple(X), tuple(masks), tuple(tight), edges


@cache
def _box_table(n: int) -> tuple[tuple[float, ...], ...]:
    """The cube's constraints as rows ``(normal, offset, pushed offset)``: ``-z_i <= 0``, ``z_i <= 1``."""
    lower = [tuple(-1.0 if k == i else 0.0 for k in range(n)) + (0.0, 0.0) for i in range(n)]
    return tuple(lower + [tuple(1.0 if k == i else 0.0 for k in range(n)) + (1.0, 1.0) for i in range(n)])


@cache
def _lawrence_directions(n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Fixed random unit directions ``xi`` (columns) and ``<xi, (1/2, ..., 1/2)>``, read-only."""
    Z = np.random.default_rng(20240611 + n).standard_normal((n, _LAWRENCE_DIRECTIONS))
    Z /= np.linalg.norm(Z, axis=0)
    center = 0.5 * Z.sum(axis=0)
    Z.setflags(write=False)
    center.setflags(write=False)
    return Z, center


def _clip_cube(rows: _Rows, n: int, step: float) -> tuple[list[tuple[float, ...]], list[tuple[int, ...]], list[float]]:
    """Double description of the unit cube cut by the pushed rows, in plain floats (used for 4-D).

    Row ``j`` (constraint ``2n + j``), pushed out by ``CLIP_PUSH_RTOL * (1 + (j + 1) * step mod 1)``,
    classifies every vertex once by the sign of its slack; each edge from a kept vertex ``u`` to a
    cut one ``v`` gets the new vertex ``u + t (v - u)`` on the row, whose constraints are the edge's
    and the row's. The polytope stays simple, so edges are keyed by their ``n - 1`` constraints; a
    new key must close on exactly two new vertices (else, a slack's sign was rounding: refused).

    Returns
    -------
    The vertices, the constraints of each (``n`` indices) and the push of each row.

    Raises
    ------
    _Uncertified
        When the clipping is not a simple polytope, or has more than ``_CLIP_VERTICES_MAX`` vertices.
    """
    X0, masks0, tight0, edges0 = _unit_cube(n)
    X = list(X0)
    masks = list(masks0)
    tight = list(tight0)
    edges = dict(edges0)
    alive = list(range(len(X)))
    points: list[tuple[float, ...]] | tuple[tuple[float, ...], ...] = X0
    slack = [0.0] * len(X)  # by vertex, of the current row (for the alive ones)
    pushes = []
    k = 2 * n
    for j, (a, c) in enumerate(rows):
        push = CLIP_PUSH_RTOL * (1.0 + ((j + 1) * step) % 1.0)
        pushes.append(push)
        cp = c + push
        if n == 4:
            a0, a1, a2, a3 = a
            slacks = [a0 * p + a1 * q + a2 * r + a3 * w - cp for p, q, r, w in points]
        else:
            slacks = [sum([x * y for x, y in zip(a, point, strict=True)]) - cp for point in points]
        if max(slacks) > 0.0:
            for v, value in zip(alive, slacks, strict=True):
                slack[v] = value
            keep = []
            created: dict[int, int] = {}  # new key -> its first vertex, -1 once closed
            bit = 1 << k
            first_new = len(X)
            for v, sv in zip(alive, slacks, strict=True):
                if sv <= 0.0:
                    keep.append(v)
                    continue
                mv = masks[v]
                tv = tight[v]
                xv = X[v]
                for position, i in enumerate(tv):
                    key = mv - (1 << i)
                    first, second = edges[key]
                    u = second if first == v else first
                    su = slack[u]
                    if su > 0.0:
                        continue  # both ends cut: the edge goes
                    t = su / (su - sv)
                    w = len(X)
                    xu = X[u]
                    if n == 4:
                        p0, p1, p2, p3 = xu
                        X.append(
                            (p0 + t * (xv[0] - p0), p1 + t * (xv[1] - p1), p2 + t * (xv[2] - p2), p3 + t * (xv[3] - p3))
                        )
                    else:
                        X.append(tuple([p + t * (q - p) for p, q in zip(xu, xv, strict=True)]))
                    base = key + bit
                    masks.append(base)
                    others = tv[:position] + tv[position + 1 :]
                    tight.append(others + (k,))
                    edges[key] = (u, w)
                    for x in others:
                        new = base - (1 << x)
                        partner = created.get(new)
                        if partner is None:
                            created[new] = w
                        elif partner >= 0:
                            edges[new] = (partner, w)
                            created[new] = -1
                        else:
                            raise _Uncertified  # a third vertex on one edge
            if max(created.values()) >= 0:
                raise _Uncertified  # an edge with one vertex
            slack.extend([0.0] * (len(X) - first_new))
            keep.extend(range(first_new, len(X)))
            alive = keep
            if len(alive) > _CLIP_VERTICES_MAX:
                raise _Uncertified
            points = [X[v] for v in alive]
        k += 1
    return list(points), [tight[v] for v in alive], pushes


def _certified_volumes(
    sets: list[tuple[_Rows, list[tuple[float, ...]], list[tuple[int, ...]], list[float]]], n: int
) -> NDArray[np.float64]:
    """Certified volumes of one or two clipped failing sets ``(rows, vertices, constraints, pushes)``.

    For vertex ``v`` with system ``A_v z = c_v`` (its ``n`` constraints, pushed) and
    ``kappa_v = ||A_v^-1||_F``: the clipped point is within ``kappa_v sqrt(n) r`` of the system's
    solution (``r`` its largest residual, with rounding), so that solution is a vertex of the
    pushed set when every other constraint of the set clears the point by more; with each edge of
    every vertex leading to another (:func:`_clip_cube`), these are all the vertices. The data's
    set has the same combinatorics (vertices moved back by ``A_v^-1`` times the pushes), up to
    changes confined within ``CLIP_TYPE_CHANGE_MAX`` (else checked at the data). Its volume is
    Lawrence's sum over the vertices, for a generic direction ``xi``,

        vol = sum_v <xi, x_v - m>^n / (n! |det A_v| prod_i y_vi),   y_v = A_v^-T xi,

    for the direction of the smallest first-order rounding bound, which must be below
    ``LAWRENCE_ERROR_RTOL``.

    Raises
    ------
    _IllConditioned
        When a vertex system is singular or beyond ``CLIP_CONDITION_MAX``.
    _Uncertified
        When another check fails.
    """
    box = _box_table(n)
    table: list[tuple[float, ...]] = []
    points: list[tuple[float, ...]] = []
    constraints: list[tuple[int, ...]] = []
    starts = []
    spans = []
    for rows, X, tight, pushes in sets:
        spans.append(len(table))
        starts.append(len(points))
        table += box
        table += [a + (c, c + push) for (a, c), push in zip(rows, pushes, strict=True)]
        points += X
        constraints += tight
    V = len(points)
    data = np.array(table)
    R = data[:, :n]
    P = np.fromiter(itertools.chain.from_iterable(points), float, V * n).reshape(V, n)
    index = np.fromiter(itertools.chain.from_iterable(constraints), np.intp, V * n).reshape(V, n)
    if len(sets) == 2:
        index[starts[1] :] += spans[1]
    A = R[index]
    try:
        W = np.linalg.inv(A)
    except np.linalg.LinAlgError:
        raise _IllConditioned from None
    kappa = np.sqrt(np.einsum("vij,vij->v", W, W))
    worst = kappa.max()
    if not worst <= CLIP_CONDITION_MAX:  # also NaN
        raise _IllConditioned
    # A slack a . z - c: n products and n sums of terms at most 2 (unit a, z in the cube).
    rounding = 4.0 * (n + 2) * _UNIT_ROUNDOFF
    S = P @ R.T - data[:, n + 1]
    at = np.arange(V)[:, None]
    residual = np.abs(S[at, index]).max()
    S[at, index] = -np.inf
    if len(sets) == 2:
        first, second = starts[1], spans[1]
        S[:first, second:] = -np.inf
        S[first:, :second] = -np.inf
    if not (S.max(axis=1) < kappa * (-math.sqrt(n) * (residual + rounding)) - rounding).all():
        raise _Uncertified
    moved = (W @ (data[:, n + 1] - data[:, n])[index][:, :, None])[:, :, 0]
    x0 = P - moved
    if worst * np.abs(moved).max() > CLIP_TYPE_CHANGE_MAX:
        S0 = x0 @ R.T - data[:, n]
        S0[at, index] = -np.inf
        if len(sets) == 2:
            S0[:first, second:] = -np.inf
            S0[first:, :second] = -np.inf
        if not (S0.max(axis=1) <= kappa * rounding).all():
            raise _Uncertified
    Xi, center = _lawrence_directions(n)
    Y = W.transpose(0, 2, 1) @ Xi  # (V, n, K): -<xi, edge direction i> = y_i
    H = x0 @ Xi - center  # <xi, x_v - (1/2, ..., 1/2)>
    y = [Y[:, i] for i in range(n)]
    size = [np.abs(yi) for yi in y]
    product, small, big, power = y[0] * y[1], np.minimum(size[0], size[1]), np.maximum(size[0], size[1]), H
    for i in range(2, n):
        product = product * y[i]
        small = np.minimum(small, size[i])
        big = np.maximum(big, size[i])
        power = power * H
    quotient = power / (np.abs(np.linalg.det(A))[:, None] * product)  # <xi, x - m>^(n-1) / (|det A| prod y)
    terms = np.add.reduceat(quotient * H, starts, axis=0)
    # Relative rounding of a term: of <xi, x - m> (n times), of each y_i and of det A, each about
    # (kappa + n) units, the y_i relative to the largest.
    relative = n * (1.0 + math.sqrt(n)) + np.abs(H) * (n * big / small + 2 * n)
    error = np.abs(quotient) * ((kappa + n)[:, None] * relative)
    errors = np.add.reduceat(error, starts, axis=0)
    best = np.argmin(errors, axis=1)
    picked = np.arange(len(starts))
    factorial = math.factorial(n)
    if not errors[picked, best].max() * (_UNIT_ROUNDOFF / factorial) <= LAWRENCE_ERROR_RTOL:
        raise _Uncertified
    return terms[picked, best] / factorial
