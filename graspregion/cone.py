"""Step 2: span vectors of the force polyhedral cone (paper Section 3, eq. 7-8).

The finger-force components that balance forces form the pointed polyhedral cone
``{k >= 0 : E1 k = 0}``; its extreme rays ``h_j`` are the span vectors, ``k = H alpha`` with
``alpha >= 0`` (eq. 7).
"""

from __future__ import annotations

import itertools
import math
from functools import cache
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from .exceptions import RequestTooLarge
from .tolerances import DIRECTION_TOL

__all__ = [
    "SUPPORT_LIMIT",
    "SupportBatch",
    "cone_edges_in_play",
    "flat_cone_edges",
    "span_vector_supports",
    "span_vectors",
    "span_vectors_batch",
]

#: Most triples of friction-cone directions (possible supports of a span vector) examined: about
#: 80 fingers, a few seconds and a few hundred MB.
SUPPORT_LIMIT = 100_000


def span_vectors(E1: NDArray[np.float64]) -> NDArray[np.float64]:
    """Extreme rays of ``{k >= 0 : E1 k = 0}`` for unit friction directions in the plane.

    In the plane ``E1`` has rank at most 2, so an extreme ray is supported on a minimal set of
    positively dependent directions: an antipodal pair (``k_a = k_b``), or three directions no two
    of them antipodal with the origin strictly inside their triangle, where
    ``(k_a, k_b, k_c) = (e_b x e_c, e_c x e_a, e_a x e_b)`` (all of one sign). Directions whose
    cross product is below ``DIRECTION_TOL`` count as parallel.

    Parameters
    ----------
    E1
        ``(2, 2n)`` matrix of unit friction-cone directions (eq. 5).

    Returns
    -------
    ``H``, a ``(2n, J)`` array: one span vector per column, each scaled to a largest entry of 1,
    without duplicates, in increasing lexicographic order (the order of the paper's eq. 27, 29).
    """
    directions = np.asarray(E1, dtype=float).T
    m = len(directions)
    supports = math.comb(m, 3)
    if supports > SUPPORT_LIMIT:
        raise RequestTooLarge(
            f"{m // 2} fingers have C({m}, 3) = {supports:,} possible supports of span vectors, more than "
            f"{SUPPORT_LIMIT:,}; use fewer fingers"
        )
    _, _, rays = span_vectors_batch(directions[None])
    return rays.T.copy() if len(rays) else np.zeros((m, 0))


@cache
def _supports(m: int) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Every pair and every triple of ``m`` directions: the possible supports of an extreme ray."""
    pairs = np.array(list(itertools.combinations(range(m), 2)), dtype=np.intp).reshape(-1, 2)
    triples = np.array(list(itertools.combinations(range(m), 3)), dtype=np.intp).reshape(-1, 3)
    pairs.setflags(write=False)  # shared by every caller, on every thread
    triples.setflags(write=False)
    return pairs, triples


class _SupportTable(NamedTuple):
    """Index tables of the ``S = P + T`` possible supports of ``m`` directions (pairs, then triples).

    A span vector has three entries ``(t = 0, 1, 2)`` at ``directions[s]``: ``w_t / scale`` with
    ``w_t = +/- cross[sides[s, t]]`` (the sign is ``-`` for ``t = 1``), over the rows of
    :func:`_cross_products`, and ``scale`` the ``w_t`` farthest from 0 (signed). A triple
    ``(p, q, r)`` has ``w = (q x r, r x p, p x q)``, where ``r x p = -(p x r)`` exactly; a pair
    ``(a, c)`` the entries ``(0, 1, 1)`` at ``(a, a, c)``, written in that order so that its 1 at
    ``a`` stays; the padding support ``S`` zeros.
    """

    pairs: NDArray[np.intp]  # (P, 2) the directions of each pair
    triples: NDArray[np.intp]  # (T, 3) the pairs (q, r), (p, r), (p, q) of each triple (p, q, r)
    sides: NDArray[np.intp]  # (S + 1, 3) rows of _cross_products
    directions: NDArray[np.intp]  # (S + 1, 3)


@cache
def _support_table(m: int) -> _SupportTable:
    pairs, triples = _supports(m)
    P = len(pairs)
    pair_index = {(int(a), int(c)): k for k, (a, c) in enumerate(pairs)}
    sides_of_triples = np.array(
        [[pair_index[q, r], pair_index[p, r], pair_index[p, q]] for p, q, r in triples.tolist()], dtype=np.intp
    ).reshape(-1, 3)
    one, minus_one, zero = P, P + 1, P + 2  # the constant rows of _cross_products
    pair_sides = np.tile(np.array([zero, minus_one, one], dtype=np.intp), (P, 1))
    sides = np.concatenate([pair_sides, sides_of_triples, np.full((1, 3), zero, dtype=np.intp)])
    directions = np.concatenate([pairs[:, [0, 0, 1]], triples, np.zeros((1, 3), dtype=np.intp)])
    for array in (sides_of_triples, sides, directions):
        array.setflags(write=False)  # shared by every caller, on every thread
    return _SupportTable(pairs, sides_of_triples, sides, directions)


def _cross_products(directions: NDArray[np.float64]) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
    """Every pair's cross product, and which supports carry an extreme ray, for ``(K, m, 2)`` directions.

    Returns
    -------
    ``(balanced, cross)``: ``balanced[s, k]`` (``(S, K)``) says support ``s`` carries an extreme
    ray of candidate ``k``; ``cross`` (``(P + 3, K)``) holds every pair's cross product, then rows
    of 1, -1 and 0 (:class:`_SupportTable`). Arrays have one row per support or pair, so that
    each test runs on contiguous rows, and each cross product is computed once.
    """
    K, m, _ = directions.shape
    table = _support_table(m)
    P, T = len(table.pairs), len(table.triples)
    x = np.ascontiguousarray(directions[:, :, 0].T)  # (m, K)
    y = np.ascontiguousarray(directions[:, :, 1].T)
    cross = np.empty((P + 3, K))
    for row, (p, q) in enumerate(table.pairs.tolist()):  # row by row: no gathered copies of x and y
        np.subtract(x[p] * y[q], y[p] * x[q], out=cross[row])
    cross[P:] = [[1.0], [-1.0], [0.0]]
    balanced = np.empty((P + T, K), dtype=bool)
    np.less_equal(np.abs(cross[:P]), DIRECTION_TOL, out=balanced[:P])
    pair, k = np.nonzero(balanced[:P])  # parallel: balanced when antipodal (rare, so tested only there)
    a, c = table.pairs[pair, 0], table.pairs[pair, 1]
    balanced[pair, k] = x[a, k] * x[c, k] + y[a, k] * y[c, k] < 0
    # A triple when its (q x r, -(p x r), p x q) are all above DIRECTION_TOL, or all below -DIRECTION_TOL.
    above, below = cross[:P] > DIRECTION_TOL, cross[:P] < -DIRECTION_TOL
    qr, pr, pq = table.triples.T
    positive = balanced[P:]
    np.logical_and(above[qr], below[pr], out=positive)
    positive &= above[pq]
    positive |= below[qr] & above[pr] & below[pq]
    return balanced, cross


def _entries(cross: NDArray[np.float64], sides: NDArray[np.intp], owner: NDArray[np.intp]) -> NDArray[np.float64]:
    """The ``(3, ...)`` entries of span vectors: candidates ``owner``'s, on supports of ``(3, ...)`` ``sides``."""
    flat, K = cross.reshape(-1), cross.shape[1]
    w0, w1, w2 = flat[sides[0] * K + owner], -flat[sides[1] * K + owner], flat[sides[2] * K + owner]
    high = np.maximum(np.maximum(w0, w1), w2)
    low = np.minimum(np.minimum(w0, w1), w2)
    # The largest entry is 1, as span_vectors' (w s) / max(w s) for the common sign s; padding 0.
    scale = np.where(high > 0.0, high, np.where(low < 0.0, low, 1.0))
    entries = np.empty((3, *scale.shape))
    for t, w in enumerate((w0, w1, w2)):
        np.divide(w, scale, out=entries[t])
    return entries


def span_vectors_batch(
    directions: NDArray[np.float64],
) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.float64]]:
    """:func:`span_vectors` of many candidates at once, without a loop over candidates.

    For ``n`` fingers the possible supports are the fixed index sets of pairs and triples of the
    ``2n`` directions, so every candidate's test is one array operation, with the same formulas
    and floating-point operations as :func:`span_vectors`: the rays, values and order are equal.

    Parameters
    ----------
    directions
        ``(K, 2n, 2)`` unit friction-cone directions, the columns of each candidate's ``E1``.

    Returns
    -------
    ``(owner, slot, rays)``: ray ``r`` (a ``(2n,)`` row of ``rays``) is column ``slot[r]`` of
    candidate ``owner[r]``'s ``H``; rays come grouped by candidate, in each candidate's order.
    """
    K, m, _ = directions.shape
    table = _support_table(m)
    balanced, cross = _cross_products(np.asarray(directions, dtype=float))
    owner, support = np.nonzero(balanced.T)
    entries = _entries(cross, table.sides[support].T, owner)
    places = table.directions[support]
    rays = np.zeros((len(owner), m))
    rows = np.arange(len(owner))
    for t in range(3):  # in this order: a pair's zero entry at its first direction is overwritten
        rays[rows, places[:, t]] = entries[t]
    # No two rays of a candidate are equal, even to 12 decimals, so none is dropped as a duplicate:
    # their supports differ (each support is tested once), and a ray is 0 off its support and at
    # least DIRECTION_TOL on it (a pair's entries are 1; a triple's are cross products of unit
    # vectors, above DIRECTION_TOL and at most 1, over the largest), which rounds to a non-zero
    # key as long as DIRECTION_TOL (1e-9) is above 5e-13. The keys are therefore distinct, and one
    # lexicographic sort gives span_vectors' order, whatever order the rays come in.
    keys = np.round(rays, 12)
    order = np.lexsort(tuple(keys[:, i] for i in range(m - 1, -1, -1)) + (owner,))
    owner, rays = owner[order], rays[order]
    counts = np.bincount(owner, minlength=K)
    slot = np.arange(len(owner)) - np.repeat(np.cumsum(counts) - counts, counts)
    return owner.astype(np.intp), slot.astype(np.intp), rays


class SupportBatch(NamedTuple):
    """The span vectors of ``K`` candidates by their supports, padded to ``Jmax`` (:func:`span_vector_supports`).

    Its fields:

    J
        ``(K,)`` number of span vectors of each candidate.
    directions
        ``(3, K, Jmax)`` the directions (indices ``0 .. 2n-1``) of span vector ``j``'s entries.
    entries
        ``(3, K, Jmax)`` its values there (a pair's first entry is a 0 at its first direction;
        padding columns are all 0): ``H[k, directions[t, k, j], j] += entries[t, k, j]`` builds
        each candidate's ``H``.
    """

    J: NDArray[np.intp]
    directions: NDArray[np.intp]
    entries: NDArray[np.float64]


def flat_cone_edges(directions: NDArray[np.intp], m: int) -> NDArray[np.intp]:
    """``k m + c`` for the cone edge ``c`` of each entry of candidate ``k`` (``(3, K, Jmax)`` ``directions``).

    An index into per-candidate ``(K, m)`` arrays flattened, for gathering and ``np.bincount``.
    """
    return directions + (m * np.arange(directions.shape[1]))[:, None]


def cone_edges_in_play(supports: SupportBatch, m: int) -> NDArray[np.bool_]:
    """``(K,)``: each of the ``m`` friction-cone edges has a positive entry in some span vector, and ``J > 0``.

    :func:`graspregion.closure.every_cone_edge_in_play` for each candidate of a :class:`SupportBatch`.
    """
    _, K, _ = supports.entries.shape
    used = np.bincount(flat_cone_edges(supports.directions, m)[supports.entries > 0], minlength=K * m) > 0
    used = used.reshape(K, m)
    return np.asarray(used.all(axis=1) & (supports.J > 0))


def span_vector_supports(directions: NDArray[np.float64]) -> SupportBatch:
    """The span vectors of :func:`span_vectors_batch`, by their supports, without sorting them.

    The same rays, with the same values, but each candidate's in the order of their supports
    (pairs, then triples, in combination order) instead of lexicographic order: for callers to
    whom the order of the columns of ``H`` does not matter (a region's volume, its fill fraction,
    which cone edges are in play); that saves sorting every ray by its ``2n`` entries.

    Parameters
    ----------
    directions
        ``(K, 2n, 2)`` unit friction-cone directions, the columns of each candidate's ``E1``.
    """
    K, m, _ = directions.shape
    table = _support_table(m)
    balanced, cross = _cross_products(np.asarray(directions, dtype=float))
    counts = balanced.sum(axis=0)
    Jmax = int(counts.max(initial=0))
    # Column j of candidate k is its j-th balanced support; padding columns the support S.
    owner, support = np.nonzero(balanced.T)
    slot = np.arange(len(owner)) - np.repeat(np.cumsum(counts) - counts, counts)
    source = np.full((K, Jmax), len(balanced), dtype=np.intp)
    source[owner, slot] = support
    entries = _entries(cross, table.sides.T[:, source], np.arange(K)[:, None])
    return SupportBatch(counts.astype(np.intp), table.directions.T[:, source], entries)
