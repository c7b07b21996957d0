"""Step 2: span vectors of the force polyhedral cone (paper Section 3, eq. 7-8).

The finger-force components that balance forces form the pointed polyhedral cone
``{k >= 0 : E1 k = 0}``; its extreme rays ``h_j`` are the span vectors, ``k = H alpha`` with
``alpha >= 0`` (eq. 7).
"""

from __future__ import annotations

import itertools
import math
from functools import cache

import numpy as np
from numpy.typing import NDArray

from ._linalg import cross2
from .exceptions import RequestTooLarge
from .tolerances import DIRECTION_TOL

__all__ = ["SUPPORT_LIMIT", "span_vectors", "span_vectors_batch"]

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
    pairs, triples = _supports(m)
    a, c = directions[:, pairs[:, 0]], directions[:, pairs[:, 1]]
    antipodal = (np.abs(cross2(a, c)) <= DIRECTION_TOL) & (np.sum(a * c, axis=2) < 0)
    p, q, r = (directions[:, triples[:, k]] for k in range(3))
    weights = np.stack([cross2(q, r), cross2(r, p), cross2(p, q)], axis=2)  # (K, T, 3)
    weights *= np.sign(weights[:, :, :1])
    positive = np.all(weights > DIRECTION_TOL, axis=2)

    owner_p, support_p = np.nonzero(antipodal)
    owner_t, support_t = np.nonzero(positive)
    rays_p = np.zeros((len(owner_p), m))
    rays_p[np.arange(len(owner_p))[:, None], pairs[support_p]] = 1.0
    w = weights[owner_t, support_t]
    rays_t = np.zeros((len(owner_t), m))
    rays_t[np.arange(len(owner_t))[:, None], triples[support_t]] = w / w.max(axis=1, keepdims=True)
    # Per candidate: pairs first, then triples, each in combination order (span_vectors' list).
    owner = np.concatenate([owner_p, owner_t])
    origin = np.concatenate([support_p, len(pairs) + support_t])
    rays = np.concatenate([rays_p, rays_t])
    first = np.lexsort((origin, owner))
    owner, rays = owner[first], rays[first]
    # As span_vectors: the first of rays equal to 12 decimals is kept, then lexicographic order.
    keys = np.round(rays, 12)
    order = np.lexsort(tuple(keys[:, i] for i in range(m - 1, -1, -1)) + (owner,))
    owner, rays, keys = owner[order], rays[order], keys[order]
    repeat = np.zeros(len(owner), dtype=bool)
    if len(owner) > 1:
        repeat[1:] = (owner[1:] == owner[:-1]) & np.all(keys[1:] == keys[:-1], axis=1)
    owner, rays = owner[~repeat], rays[~repeat]
    counts = np.bincount(owner, minlength=K)
    slot = np.arange(len(owner)) - np.repeat(np.cumsum(counts) - counts, counts)
    return owner.astype(np.intp), slot.astype(np.intp), rays
