"""Step 3: one boundary hyperplane per span vector, in finger-position space (eq. 13-19).

Moment equilibrium (eq. 3) with ``k = H alpha`` (eq. 7) and ``r_i = r0_i + l_i t_i`` (eq. 9) is
``l' A alpha + b alpha = 0`` (eq. 13). Setting ``alpha`` to the ``j``-th unit vector gives the
hyperplane ``g_j(l) = A[:, j] . l + b[j] = 0`` (eq. 19): ``g_j(l)`` is the moment of span vector
``j``'s finger forces when the fingers sit at ``l``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._deprecation import warn_deprecated
from .contact import PlanarContacts

__all__ = ["boundary_hyperplanes"]


def boundary_hyperplanes(contacts: Any, H: ArrayLike, *old: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The boundary hyperplanes ``A`` and ``b`` of eq. 14 and 16.

    ``A[i, j] = [t_i x] E2_i h_j`` (eq. 14, 17): the moment of span vector ``j``'s forces per unit
    of ``l_i``; ``b[j] = sum_i [r0_i x] E2_i h_j`` (eq. 16, 18): their moment with every finger at
    its edge's start vertex. Moments are taken about the polygon's reference point; span vectors'
    forces balance, so that equals the paper's moment about the origin.

    Parameters
    ----------
    contacts
        The contact model (:meth:`Polygon.contacts`).
    H
        ``(2n, J)`` span vectors (:func:`graspregion.cone.span_vectors`).

    Returns
    -------
    ``A`` of shape ``(n, J)`` and ``b`` of shape ``(J,)``.
    """
    if not isinstance(contacts, PlanarContacts):  # the old signature (polygon, edges, mu, H)
        new = "boundary_hyperplanes(polygon.contacts(edges, mu), H)"
        warn_deprecated(f"boundary_hyperplanes(polygon, edges, mu, H) is deprecated; use {new}")
        contacts, H = contacts.contacts(H, old[0]), old[1]
    span = np.asarray(H, dtype=float).reshape(2 * contacts.fingers, -1)
    if span.shape[1] == 0:
        return np.zeros((contacts.fingers, 0)), np.zeros(0)
    forces = contacts.forces(span).reshape(span.shape[1], -1)  # (J, 2n): F_j = E2 h_j
    return contacts.lever_rows @ forces.T, forces @ contacts.base_torque_row


def finger_forces(polygon: Any, edges: Any, mu: float, k: ArrayLike) -> NDArray[np.float64]:
    """Finger forces ``F = E2 k``; deprecated: use ``polygon.contacts(edges, mu).forces(k)``."""
    warn_deprecated("graspregion.hyperplanes.finger_forces is deprecated; use polygon.contacts(edges, mu).forces(k)")
    return polygon.contacts(edges, mu).forces(k)
