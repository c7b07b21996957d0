"""Geometry from the raw vertex list: orientation, edges, normals, contacts, friction-cone edges.

Conventions (identical to the package specification)
----------------------------------------------------
* Edge ``i`` runs from ``v_i`` to ``v_{(i+1) mod d}``; ``t_i`` is its unit direction, ``L_i`` its
  length and ``n_i`` its *inward* unit normal.  The orientation is obtained from the shoelace
  signed area: counter-clockwise polygons use ``n = rot(+90 deg) t``, clockwise ones
  ``n = rot(-90 deg) t``.
* Finger ``i`` on edge ``e_i`` sits at ``r_i = v_{e_i} + l_i t_{e_i}``.
* Friction-cone edge directions ``e_i1 = normalize(n + mu t)``, ``e_i2 = normalize(n - mu t)``;
  contact-force coordinates are ordered ``k11, k12, k21, k22, ...``.
* Torques are 2-D cross products ``r_x f_y - r_y f_x`` about the frame origin.
"""

from __future__ import annotations

import numpy as np


def signed_area(vertices) -> float:
    """Shoelace signed area (positive for counter-clockwise vertex order)."""
    v = np.asarray(vertices, dtype=float)
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def polygon_centroid(vertices) -> np.ndarray:
    """Area centroid of a simple polygon (shoelace formula)."""
    v = np.asarray(vertices, dtype=float)
    x, y = v[:, 0], v[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y1 - x1 * y
    a = 0.5 * cross.sum()
    cx = ((x + x1) * cross).sum() / (6.0 * a)
    cy = ((y + y1) * cross).sum() / (6.0 * a)
    return np.array([cx, cy])


def edge_geometry(vertices):
    """Per-edge start point, unit direction, length and inward unit normal.

    Returns
    -------
    start : (d, 2) ndarray
    t : (d, 2) ndarray
    L : (d,) ndarray
    n : (d, 2) ndarray
        Inward normals (``rot(+90) t`` for CCW, ``rot(-90) t`` for CW).
    """
    v = np.asarray(vertices, dtype=float)
    vec = np.roll(v, -1, axis=0) - v
    L = np.hypot(vec[:, 0], vec[:, 1])
    t = vec / L[:, None]
    left = np.column_stack([-t[:, 1], t[:, 0]])  # rot(+90) t
    sign = 1.0 if signed_area(v) > 0 else -1.0
    return v.copy(), t, L, sign * left


def object_scale(vertices) -> float:
    """Max vertex distance from the frame origin: bounds |r x f| / |f|."""
    v = np.asarray(vertices, dtype=float)
    return float(max(np.max(np.hypot(v[:, 0], v[:, 1])), 1e-300))


def contact_setup(vertices, edges, mu):
    """Contact data for an edge tuple.

    Returns
    -------
    r0 : (n, 2) edge start points
    t : (n, 2) edge unit directions
    L : (n,) edge lengths
    dirs : (n, 2, 2) ``dirs[i, j]`` = friction-cone edge direction ``e_i(j+1)``
    normals : (n, 2) inward normals
    """
    start, t_all, L_all, n_all = edge_geometry(vertices)
    idx = np.asarray(edges, dtype=int)
    t = t_all[idx]
    nn = n_all[idx]
    e1 = nn + mu * t
    e2 = nn - mu * t
    e1 /= np.linalg.norm(e1, axis=1)[:, None]
    e2 /= np.linalg.norm(e2, axis=1)[:, None]
    dirs = np.stack([e1, e2], axis=1)
    return start[idx], t, L_all[idx], dirs, nn


def force_matrix_E1(vertices, edges, mu) -> np.ndarray:
    """``E1 = [e11 e12 e21 e22 ...]`` (2 x 2n)."""
    _, _, _, dirs, _ = contact_setup(vertices, edges, mu)
    return dirs.reshape(-1, 2).T.copy()


def cross2(a, b):
    """2-D cross product ``a_x b_y - a_y b_x`` (broadcasting)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def contact_points(vertices, edges, l) -> np.ndarray:
    """Contact positions ``r_i = v_{e_i} + l_i t_{e_i}`` (n, 2)."""
    r0, t, _, _, _ = contact_setup(vertices, edges, 0.0)
    return r0 + np.asarray(l, dtype=float)[:, None] * t


def moment_row(vertices, edges, l, mu) -> np.ndarray:
    """Torque of each unit friction-edge force at placement ``l`` (2n,)."""
    r0, t, _, dirs, _ = contact_setup(vertices, edges, mu)
    r = r0 + np.asarray(l, dtype=float)[:, None] * t
    return cross2(r[:, None, :], dirs).reshape(-1)
