"""Step 2: span vectors of the force polyhedral cone (paper Section 3, eq. 7-8).

The finger-force components that balance forces form the pointed polyhedral cone
``{k >= 0 : E1 k = 0}``; its extreme rays ``h_j`` are the span vectors, ``k = H alpha`` with
``alpha >= 0`` (eq. 7).
"""

from __future__ import annotations

import itertools

import numpy as np
from numpy.typing import NDArray

from ._linalg import cross2
from .tolerances import DIRECTION_TOL

__all__ = ["span_vectors"]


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
    rays: list[NDArray[np.float64]] = []

    pairs = np.array(list(itertools.combinations(range(m), 2)), dtype=int).reshape(-1, 2)
    a, b = directions[pairs[:, 0]], directions[pairs[:, 1]]
    cross = cross2(a, b)
    antipodal = (np.abs(cross) <= DIRECTION_TOL) & (np.sum(a * b, axis=1) < 0)
    for i, j in pairs[antipodal]:
        ray = np.zeros(m)
        ray[[i, j]] = 1.0
        rays.append(ray)

    triples = np.array(list(itertools.combinations(range(m), 3)), dtype=int).reshape(-1, 3)
    if len(triples):
        p, q, r = (directions[triples[:, k]] for k in range(3))
        weights = np.column_stack([cross2(q, r), cross2(r, p), cross2(p, q)])
        weights *= np.sign(weights[:, :1])
        positive = np.all(weights > DIRECTION_TOL, axis=1)
        for (i, j, k), w in zip(triples[positive], weights[positive], strict=True):
            ray = np.zeros(m)
            ray[[i, j, k]] = w / w.max()
            rays.append(ray)

    if not rays:
        return np.zeros((m, 0))
    H = np.array(rays)
    # Rounding only to make equal rays compare equal; the stored values are unrounded.
    keys = np.round(H, 12)
    _, first = np.unique(keys, axis=0, return_index=True)
    H, keys = H[first], keys[first]
    order = np.lexsort(keys.T[::-1])
    return H[order].T
