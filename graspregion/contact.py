"""The physics of a contact: point fingers with Coulomb friction (paper Section 2).

This module is the seam between *the object* and *the method*. The method (screening, span
vectors, hyperplanes, regions, forces, closure, placement) asks a contact model only for the
quantities below; :class:`PlanarContacts` computes them for fingers on the edges of a
:class:`~graspregion.polygon.Polygon`. A 3-D object will provide a model with the same methods
(with 3-vectors, more cone edges per finger and 6-D wrenches).

Conventions. Finger ``i`` sits at ``r_i = r0_i + l_i t_i`` (eq. 9) on edge ``edges[i]``. Its
force is ``f_i = k_i1 e_i1 + k_i2 e_i2`` with ``k >= 0`` (eq. 1), where ``e_i1 = normalize(n_i +
mu t_i)`` and ``e_i2 = normalize(n_i - mu t_i)`` are the friction-cone edges (unit, pointing into
the object). Finger forces are stacked as ``F = [f_1x f_1y ... f_nx f_ny]`` (eq. 26). Torques are
taken about the polygon's reference point ``c`` (the vertices' mean): for balanced forces that
equals the paper's moment about the origin (eq. 3), and it stays exact for objects far from the
origin.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._linalg import cross2

if TYPE_CHECKING:
    from .polygon import Polygon

__all__ = ["ContactBatch", "PlanarContacts", "cone_edges", "contact_batch"]


def cone_edges(normals: NDArray[np.float64], tangents: NDArray[np.float64], mu: float) -> NDArray[np.float64]:
    """Friction-cone edges ``e_c = normalize(n +/- mu t)`` for unit normals and tangents, ``(..., 2, 2)``.

    ``[..., 0, :]`` is ``e_1 = normalize(n + mu t)`` and ``[..., 1, :]`` is ``e_2 =
    normalize(n - mu t)`` (Section 2, Fig. 1), which reproduces the paper's Section 6 values.
    """
    cone = np.stack([normals + mu * tangents, normals - mu * tangents], axis=-2)
    return cone / np.linalg.norm(cone, axis=-1, keepdims=True)


def _readonly(array: NDArray[np.float64]) -> NDArray[np.float64]:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


class PlanarContacts:
    """``n`` point contacts with Coulomb friction on distinct edges of a polygon.

    Parameters
    ----------
    polygon
        The object.
    edges
        The edge of each finger, in finger order (already validated).
    mu
        Coulomb friction coefficient, ``>= 0`` (already validated).
    """

    #: Coordinates of a contact point and of a force.
    dimension = 2
    #: Components of a wrench: force x, force y, torque.
    wrench_dimension = 3
    #: Friction-cone edges per finger.
    cone_size = 2

    def __init__(self, polygon: Polygon, edges: Sequence[int], mu: float) -> None:
        index = [int(e) for e in edges]
        self.polygon = polygon
        self.edges = tuple(index)
        self.mu = float(mu)
        self.starts = polygon.edge_starts[index]
        self.tangents = polygon.edge_directions[index]
        self.normals = polygon.inward_normals[index]
        self.lengths = polygon.edge_lengths[index]
        self.reference_point = polygon.reference_point
        self.size = polygon.size

    @property
    def fingers(self) -> int:
        """Number of contacts ``n``."""
        return len(self.edges)

    @cached_property
    def cone_edges(self) -> NDArray[np.float64]:
        """``(n, 2, 2)`` unit friction-cone edges: ``[i, 0]`` is ``e_i1``, ``[i, 1]`` is ``e_i2``."""
        return _readonly(cone_edges(self.normals, self.tangents, self.mu))

    @cached_property
    def friction_matrix(self) -> NDArray[np.float64]:
        """``E1 = [e_11 e_12 e_21 e_22 ... e_n1 e_n2]`` (eq. 5), ``(2, 2n)``."""
        return _readonly(self.cone_edges.reshape(-1, 2).T)

    def forces(self, k: ArrayLike) -> NDArray[np.float64]:
        """Finger forces ``F = E2 k`` (eq. 15, 25) from force components ``k`` (eq. 6).

        Parameters
        ----------
        k
            ``(2n,)`` components ``[k_11 k_12 ... k_n1 k_n2]``, or ``(2n, J)``: one vector per column.

        Returns
        -------
        ``(n, 2)`` finger forces, or ``(J, n, 2)``.
        """
        components = np.asarray(k, dtype=float)
        columns = components.reshape(self.fingers, 2, -1)  # (n, 2 cone edges, J)
        forces = np.einsum("icj,icx->jix", columns, self.cone_edges)
        return forces[0] if components.ndim == 1 else forces

    def points(self, placements: ArrayLike) -> NDArray[np.float64]:
        """Contact points ``r_i = r0_i + l_i t_i`` (eq. 9): ``(..., n, 2)`` for placements ``(..., n)``."""
        lengths = np.asarray(placements, dtype=float)
        return self.starts + lengths[..., None] * self.tangents

    def moment_hyperplanes(self, H: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The boundary hyperplanes of eq. 14 and 16 for span vectors ``H`` (``(2n, J)``).

        ``A[i, j] = [t_i x] E2_i h_j`` and ``b[j] = sum_i [r0_i x] E2_i h_j`` with ``[v x] = [-v_y
        v_x]`` (eq. 17-18): ``g_j(l) = A[:, j] . l + b[j]`` is the moment of span vector ``j``'s
        forces with the fingers at ``l``.

        A span vector's forces sum to zero, so their moment is the same about every point: taken
        about the reference point it equals eq. 16's moment about the origin, without the
        cancellation an object far from the origin would cause.

        Returns
        -------
        ``A`` of shape ``(n, J)`` and ``b`` of shape ``(J,)``.
        """
        forces = self.forces(np.asarray(H, dtype=float).reshape(2 * self.fingers, -1))  # (J, n, 2)
        A = cross2(self.tangents[None, :, :], forces).T
        b = cross2((self.starts - self.reference_point)[None, :, :], forces).sum(axis=1)
        return A, b

    @cached_property
    def base_torque_row(self) -> NDArray[np.float64]:
        """``(2n,)`` row ``m`` with ``m . F`` the torque of ``F`` about ``c`` when every ``l_i = 0``."""
        arms = self.starts - self.reference_point
        return _readonly(np.column_stack([-arms[:, 1], arms[:, 0]]).ravel())

    @cached_property
    def lever_rows(self) -> NDArray[np.float64]:
        """``(n, 2n)``: row ``i`` is the change of the torque row per unit of ``l_i`` (``t_i x f_i``)."""
        rows = np.zeros((self.fingers, 2 * self.fingers))
        for i, t in enumerate(self.tangents):
            rows[i, 2 * i : 2 * i + 2] = (-t[1], t[0])
        return _readonly(rows)

    def torque_rows(self, placements: ArrayLike) -> NDArray[np.float64]:
        """Rows ``m(l)`` with ``m(l) . F = sum_i (r_i - c) x f_i``: ``(..., 2n)`` for ``(..., n)`` placements."""
        return self.base_torque_row + np.asarray(placements, dtype=float) @ self.lever_rows

    @cached_property
    def normal_rows(self) -> NDArray[np.float64]:
        """``(n, 2n)``: row ``i`` gives finger ``i``'s normal force ``n_i . f_i``."""
        rows = np.zeros((self.fingers, 2 * self.fingers))
        for i, normal in enumerate(self.normals):
            rows[i, 2 * i : 2 * i + 2] = normal
        return _readonly(rows)

    @cached_property
    def tangent_rows(self) -> NDArray[np.float64]:
        """``(n, 2n)``: row ``i`` gives finger ``i``'s tangential force ``t_i . f_i``."""
        rows = np.zeros((self.fingers, 2 * self.fingers))
        for i, tangent in enumerate(self.tangents):
            rows[i, 2 * i : 2 * i + 2] = tangent
        return _readonly(rows)

    def torque_about_reference(self, wrench: NDArray[np.float64]) -> float:
        """An external wrench's torque about ``c``, from ``(w_x, w_y, w_tau)`` with ``w_tau`` about the origin."""
        c = self.reference_point
        with np.errstate(over="ignore", invalid="ignore"):  # inf or NaN: callers refuse the load
            return float(wrench[2] - (c[0] * wrench[1] - c[1] * wrench[0]))

    def cone_constraints(
        self, min_normal: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Friction cones and least normal forces as ``G F <= h``, ``A F = b``.

        ``|t_i . f_i| <= mu n_i . f_i`` as two half-planes with unit normals, and ``n_i . f_i >=
        min_normal``; for ``mu = 0`` the cone is a ray, ``t_i . f_i = 0`` (an equality).
        Rows are per finger, in finger order: the two cone rows (when ``mu > 0``), then the
        normal-force row.
        """
        n, mu = self.fingers, self.mu
        G_rows, h_values = [], []
        for i in range(n):
            if mu > 0:
                for sign in (1.0, -1.0):
                    G_rows.append((sign * self.tangent_rows[i] - mu * self.normal_rows[i]) / np.hypot(1.0, mu))
                    h_values.append(0.0)
            G_rows.append(-self.normal_rows[i])
            h_values.append(-min_normal)
        A_eq = np.array(self.tangent_rows) if mu == 0 else np.zeros((0, 2 * n))
        return np.array(G_rows), np.array(h_values), A_eq, np.zeros(len(A_eq))

    def balance_rows(
        self, placements: ArrayLike, wrench: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Force and torque balance against an external wrench: ``A F = b`` with ``A`` ``(..., 3, 2n)``.

        ``sum_i f_i + (w_x, w_y) = 0`` and ``sum_i (r_i - c) x f_i + tau_c = 0``; the torque row is
        divided by the object's size, so that every row is in force units.
        """
        torque = self.torque_rows(placements) / self.size  # (..., 2n)
        force = np.tile(np.eye(2), self.fingers)
        A = np.concatenate(
            [np.broadcast_to(force, (*torque.shape[:-1], 2, 2 * self.fingers)), torque[..., None, :]], axis=-2
        )
        b = np.array([-wrench[0], -wrench[1], -self.torque_about_reference(wrench) / self.size])
        return A, b

    def primitive_wrenches(self, placements: ArrayLike, *, torque_scale: float | None = None) -> NDArray[np.float64]:
        """The primitive contact wrenches at one or many placements (beyond the paper).

        Column ``2 i + c`` is ``(ê_ic, (r_i - o) x ê_ic / rho)``: the cone edge scaled to a unit
        normal component, ``ê_ic = e_ic sqrt(1 + mu^2)``, with its torque about the object's
        centroid ``o`` (its centre of mass) divided by the characteristic length ``rho``
        (``torque_scale``, default the object's size).

        Returns
        -------
        ``(3, 2n)`` for one ``(n,)`` placement, ``(m, 3, 2n)`` for ``(m, n)``.
        """
        rho = self.size if torque_scale is None else float(torque_scale)
        rows = np.asarray(placements, dtype=float)
        flat = np.atleast_2d(rows)
        cones = self.cone_edges * np.hypot(1.0, self.mu)  # (n, 2, 2) unit normal part
        arms = self.points(flat) - self.polygon.centroid  # (m, n, 2)
        torques = arms[:, :, None, 0] * cones[None, :, :, 1] - arms[:, :, None, 1] * cones[None, :, :, 0]
        forces = np.broadcast_to(cones.reshape(1, -1, 2), (len(flat), 2 * self.fingers, 2))
        wrenches = np.concatenate(
            [forces.transpose(0, 2, 1), torques.reshape(len(flat), 1, 2 * self.fingers) / rho], axis=1
        )
        return wrenches[0] if rows.ndim == 1 else wrenches


class ContactBatch(NamedTuple):
    """The contact data of many edge combinations at once (what batched steps need), by finger.

    Its fields:

    cone_edges
        ``(K, n, 2, 2)`` unit friction-cone edges (as :attr:`PlanarContacts.cone_edges`).
    tangents
        ``(K, n, 2)`` edge directions ``t_i``.
    arms
        ``(K, n, 2)`` edge start vertices relative to the reference point, ``r0_i - c``.
    lengths
        ``(K, n)`` edge lengths.
    """

    cone_edges: NDArray[np.float64]
    tangents: NDArray[np.float64]
    arms: NDArray[np.float64]
    lengths: NDArray[np.float64]


def contact_batch(polygon: Polygon, combinations: NDArray[np.integer], mu: float) -> ContactBatch:
    """:class:`ContactBatch` of the ``(K, n)`` edge combinations, with friction ``mu`` (validated)."""
    index = np.asarray(combinations, dtype=np.intp)
    return ContactBatch(
        cone_edges=polygon.friction_edges(mu)[index],
        tangents=polygon.edge_directions[index],
        arms=(polygon.edge_starts - polygon.reference_point)[index],
        lengths=polygon.edge_lengths[index],
    )
