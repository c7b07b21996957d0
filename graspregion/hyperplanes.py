"""Step 3: one boundary hyperplane per span vector, in finger-position space (eq. 13-19).

Moment equilibrium (eq. 3) with ``k = H alpha`` (eq. 7) and ``r_i = r0_i + l_i t_i`` (eq. 9) is
``l' A alpha + b alpha = 0`` (eq. 13). Setting ``alpha`` to the ``j``-th unit vector gives the
hyperplane ``g_j(l) = A[:, j] . l + b[j] = 0`` (eq. 19): ``g_j(l)`` is the moment of span vector
``j``'s finger forces when the fingers sit at ``l``.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._deprecation import warn_deprecated
from ._linalg import cross2
from .cone import flat_cone_edges, span_vector_supports, span_vectors_batch
from .contact import ContactBatch, PlanarContacts

__all__ = [
    "HyperplaneBatch",
    "HyperplaneRows",
    "boundary_hyperplanes",
    "boundary_hyperplanes_batch",
    "hyperplane_rows_batch",
]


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


class HyperplaneBatch(NamedTuple):
    """Span vectors and boundary hyperplanes of ``K`` candidates, padded to ``Jmax`` columns.

    Its fields:

    J
        ``(K,)`` number of span vectors of each candidate.
    H
        ``(K, 2n, Jmax)`` span vectors (eq. 7), zero in padding columns.
    A
        ``(K, n, Jmax)`` hyperplane coefficients (eq. 14), zero in padding columns.
    b
        ``(K, Jmax)`` hyperplane offsets (eq. 16), torques about the polygon's reference point.
    mask
        ``(K, Jmax)`` bool: column ``j < J[k]`` of candidate ``k``.
    """

    J: NDArray[np.intp]
    H: NDArray[np.float64]
    A: NDArray[np.float64]
    b: NDArray[np.float64]
    mask: NDArray[np.bool_]


def boundary_hyperplanes_batch(contacts: ContactBatch, *, ordered: bool = True) -> HyperplaneBatch:
    """Span vectors and hyperplanes of many candidates at once (eq. 7, 14-19), vectorised.

    By default the same rays, values and column order as :func:`graspregion.cone.span_vectors`
    followed by :func:`boundary_hyperplanes` for each candidate (the same floating-point
    operations), without a loop over candidates. Callers bound the memory by passing blocks of
    candidates.

    Parameters
    ----------
    contacts
        The candidates' contact data (:func:`graspregion.contact.contact_batch`).
    ordered
        ``False``: each candidate's columns in the order of the span vectors' supports
        (:func:`graspregion.cone.span_vector_supports`), not in lexicographic order; the same
        span vectors, and hyperplanes equal to rounding (``A[i, j] = sum_c h_j[2i + c] (t_i x e_ic)``
        from the moment of each cone edge, computed once). About three times faster, for callers
        to whom the order does not matter (volumes, fill fractions, force-closure flags).
    """
    if not ordered:
        return _unordered_hyperplanes(contacts)
    K, n = contacts.lengths.shape
    owner, slot, rays = span_vectors_batch(contacts.cone_edges.reshape(K, 2 * n, 2))
    counts = np.bincount(owner, minlength=K).astype(np.intp)
    Jmax = int(counts.max(initial=0))
    # Forces f_i = k_i1 e_i1 + k_i2 e_i2; A_ij = t_i x f_i; b_j = sum_i (r0_i - c) x f_i.
    cones = contacts.cone_edges[owner]  # (R, n, 2, 2)
    forces = rays[:, 0::2, None] * cones[:, :, 0, :] + rays[:, 1::2, None] * cones[:, :, 1, :]
    H = np.zeros((K, 2 * n, Jmax))
    A = np.zeros((K, n, Jmax))
    b = np.zeros((K, Jmax))
    H[owner, :, slot] = rays
    A[owner, :, slot] = cross2(contacts.tangents[owner], forces)
    b[owner, slot] = cross2(contacts.arms[owner], forces).sum(axis=-1)
    return HyperplaneBatch(counts, H, A, b, np.arange(Jmax)[None, :] < counts[:, None])


def _unordered_hyperplanes(contacts: ContactBatch) -> HyperplaneBatch:
    """:func:`boundary_hyperplanes_batch` with ``ordered=False``, from :func:`hyperplane_rows_batch`."""
    K, n = contacts.lengths.shape
    m = 2 * n
    rows = hyperplane_rows_batch(contacts)
    _, _, Jmax = rows.entries.shape
    # H[k, c, j] is the sum of entries[t, k, j] with directions[t, k, j] = c (a pair's zero entry
    # shares its first direction): np.bincount adds them, into a fresh contiguous array.
    place = flat_cone_edges(rows.directions, m) * Jmax + np.arange(Jmax)  # (k m + c) Jmax + j
    sums = np.bincount(place.reshape(-1), rows.entries.reshape(-1), minlength=K * m * Jmax)
    H = sums.astype(np.float64, copy=False).reshape(K, m, Jmax)  # float64 already (weighted counts)
    return HyperplaneBatch(rows.J, H, rows.A.transpose(0, 2, 1).copy(), rows.b, rows.mask)


class HyperplaneRows(NamedTuple):
    """The hyperplanes of ``K`` candidates as rows, padded to ``Jmax`` (:func:`hyperplane_rows_batch`).

    Its fields:

    J
        ``(K,)`` number of span vectors of each candidate.
    A
        ``(K, Jmax, n)``: ``A[k, j]`` is hyperplane ``j``'s coefficients (eq. 14), zero in padding.
    b
        ``(K, Jmax)`` hyperplane offsets (eq. 16), torques about the polygon's reference point.
    mask
        ``(K, Jmax)`` bool: row ``j < J[k]`` of candidate ``k``.
    directions, entries
        ``(3, K, Jmax)``: the span vectors by their supports (:class:`graspregion.cone.SupportBatch`).
    """

    J: NDArray[np.intp]
    A: NDArray[np.float64]
    b: NDArray[np.float64]
    mask: NDArray[np.bool_]
    directions: NDArray[np.intp]
    entries: NDArray[np.float64]


def hyperplane_rows_batch(contacts: ContactBatch) -> HyperplaneRows:
    """The boundary hyperplanes of many candidates as rows, straight from the span vectors' supports.

    ``A[k, j, i] = sum_c h_j[c] (t_i x e_c)`` over finger ``i``'s two cone edges ``c`` and
    ``b[k, j] = sum_c h_j[c] ((r0_i - c) x e_c)`` (eq. 14, 16), from the three entries of each
    span vector (:func:`graspregion.cone.span_vector_supports`), without building ``H``: the
    layout the whole-object volumes read (:func:`graspregion.volume.batched_fill_fractions`). The
    columns are in the order of the supports, as ``boundary_hyperplanes_batch(ordered=False)``.
    """
    K, n = contacts.lengths.shape
    m = 2 * n
    supports = span_vector_supports(contacts.cone_edges.reshape(K, m, 2))
    _, _, Jmax = supports.entries.shape
    # The moments of a unit force along cone edge c of finger i: per unit of l_i, t_i x e_ic, and
    # with the finger at its edge's start, (r0_i - c) x e_ic. A span vector's are their sums.
    lever = cross2(contacts.tangents[:, :, None, :], contacts.cone_edges).reshape(K * m)
    base = cross2(contacts.arms[:, :, None, :], contacts.cone_edges).reshape(K * m)
    edge = flat_cone_edges(supports.directions, m)
    # A[k, j, i] adds the moments of span vector j's entries at finger i's cone edges (2i, 2i + 1),
    # entry by entry: one entry of each span vector at a time, so no place is written twice.
    place = (np.arange(K * Jmax).reshape(K, Jmax) * n)[None] + supports.directions // 2
    A = np.zeros(K * Jmax * n)
    b = np.zeros((K, Jmax))
    for t in range(3):
        A[place[t]] += supports.entries[t] * lever[edge[t]]
        b += supports.entries[t] * base[edge[t]]
    A = A.reshape(K, Jmax, n)
    mask = np.arange(Jmax)[None, :] < supports.J[:, None]
    return HyperplaneRows(supports.J, A, b, mask, supports.directions, supports.entries)


def finger_forces(polygon: Any, edges: Any, mu: float, k: ArrayLike) -> NDArray[np.float64]:
    """Finger forces ``F = E2 k``; deprecated: use ``polygon.contacts(edges, mu).forces(k)``."""
    warn_deprecated("graspregion.hyperplanes.finger_forces is deprecated; use polygon.contacts(edges, mu).forces(k)")
    return polygon.contacts(edges, mu).forces(k)
