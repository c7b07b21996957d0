"""Step 3: one boundary hyperplane per span vector, in finger-position space (eq. 13-19).

Moment equilibrium (eq. 3) with ``k = H alpha`` (eq. 7) and ``r_i = r0_i + l_i t_i`` (eq. 9) is
``l' A alpha + b alpha = 0`` (eq. 13). Setting ``alpha`` to the ``j``-th unit vector gives the
hyperplane ``g_j(l) = A[:, j] . l + b[j] = 0`` (eq. 19): ``g_j(l)`` is the moment about the
origin of span vector ``j``'s finger forces when the fingers sit at ``l``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ._linalg import cross2
from .polygon import Polygon

__all__ = ["boundary_hyperplanes", "finger_forces"]


def finger_forces(polygon: Polygon, edges: Sequence[int], mu: float, k: NDArray[np.float64]) -> NDArray[np.float64]:
    """Finger forces ``F = E2 k`` (eq. 15, 25) for one or many force-component vectors.

    Parameters
    ----------
    k
        ``(2n,)`` or ``(2n, J)`` components ``[k_11 k_12 ... k_n1 k_n2]`` (eq. 6).

    Returns
    -------
    ``(n, 2)`` or ``(J, n, 2)`` finger forces.
    """
    cones = polygon.friction_edges(mu)[list(edges)]  # (n, 2 cone edges, 2 coordinates)
    components = np.asarray(k, dtype=float)
    columns = components.reshape(len(edges), 2, -1)  # (n, 2, J)
    forces = np.einsum("icj,icx->jix", columns, cones)
    return forces[0] if components.ndim == 1 else forces


def boundary_hyperplanes(
    polygon: Polygon, edges: Sequence[int], mu: float, H: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The boundary hyperplanes ``A`` and ``b`` of eq. 14 and 16.

    ``A[i, j] = [t_i x] E2_i h_j`` and ``b[j] = sum_i [r0_i x] E2_i h_j`` with
    ``[v x] = [-v_y  v_x]`` (eq. 17-18).

    Parameters
    ----------
    H
        ``(2n, J)`` span vectors (:func:`graspregion.cone.span_vectors`).

    Returns
    -------
    ``A`` of shape ``(n, J)`` and ``b`` of shape ``(J,)``.
    """
    index = list(edges)
    forces = finger_forces(polygon, edges, mu, np.asarray(H, dtype=float).reshape(2 * len(index), -1))
    A = cross2(polygon.edge_directions[index][None, :, :], forces).T
    # A span vector's forces sum to zero, so their moment is the same about every point: taken
    # about the polygon's reference point it equals eq. 16's moment about the origin, without the
    # cancellation that an object far from the origin would cause.
    arms = polygon.edge_starts[index] - polygon.reference_point
    b = cross2(arms[None, :, :], forces).sum(axis=1)
    return A, b
