"""Span vectors by brute force over supports, and the boundary hyperplanes they give."""

from __future__ import annotations

import itertools

import numpy as np

from .geometry import contact_setup, cross2, force_matrix_E1


def brute_force_extreme_rays(M: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    """Extreme rays of ``{k >= 0 : M k = 0}`` by enumerating supports.

    A point of ``P = {k >= 0, M k = 0, 1'k = 1}`` is a vertex iff the columns
    of ``[M; 1']`` on its support are linearly independent; hence supports
    have size ``<= rank([M; 1'])``.  For every such support ``S`` the system
    ``[M; 1']_S k_S = (0, 1)`` is solved; solutions that are exact
    (residual ``<= 1e-9``) and non-negative (``>= -tol``) are vertices.  Each
    vertex is scaled to max entry 1 and duplicates (max-abs difference
    ``<= 1e-9``) are removed.  Columns are returned in lexicographic order.

    Parameters
    ----------
    M : (p, m) ndarray

    Returns
    -------
    (m, J) ndarray
    """
    M = np.asarray(M, dtype=float)
    p, m = M.shape
    Maug = np.vstack([M, np.ones((1, m))])
    rhs = np.zeros(p + 1)
    rhs[-1] = 1.0
    rmax = np.linalg.matrix_rank(Maug)
    found = []
    for size in range(1, min(m, rmax) + 1):
        for S in itertools.combinations(range(m), size):
            B = Maug[:, S]
            sv = np.linalg.svd(B, compute_uv=False)
            if sv[-1] <= 1e-10 * max(1.0, sv[0]):
                continue
            x, *_ = np.linalg.lstsq(B, rhs, rcond=None)
            if np.max(np.abs(B @ x - rhs)) > 1e-9 or np.min(x) < -tol:
                continue
            k = np.zeros(m)
            k[list(S)] = np.clip(x, 0.0, None)
            found.append(k / k.max())
    cols: list[np.ndarray] = []
    for k in found:
        if not any(np.max(np.abs(k - c)) <= 1e-9 for c in cols):
            cols.append(k)
    cols.sort(key=lambda c: tuple(np.round(-c, 12)))
    return np.array(cols).T.reshape(m, len(cols))


def brute_force_span_vectors(E1: np.ndarray) -> np.ndarray:
    """Span vectors (extreme rays) of ``{k >= 0 : E1 k = 0}``, max entry 1 (2n x J)."""
    return brute_force_extreme_rays(np.asarray(E1, dtype=float))


def hyperplanes_from_span(vertices, edges, mu, H: np.ndarray):
    """Moment of span vector ``j``'s forces as an affine function of ``l``.

    ``g_j(l) = sum_i (r0_i + l_i t_i) x f_i^j`` with ``f_i^j`` the finger-i
    force of column j.  Returns ``A`` (n x J) and ``b`` (J,) with
    ``g_j(l) = A[:, j] . l + b[j]``.
    """
    r0, t, _, dirs, _ = contact_setup(vertices, edges, mu)
    n = len(edges)
    H = np.asarray(H, dtype=float).reshape(2 * n, -1)
    f = np.einsum("icx,icj->ijx", dirs, H.reshape(n, 2, -1))  # (n, J, 2)
    A = cross2(t[:, None, :], f)
    b = cross2(r0[:, None, :], f).sum(axis=0)
    return A, b


def hyperplane_criterion(points, A, b, tol: float = 0.0) -> np.ndarray:
    """``min_j g_j <= tol`` and ``max_j g_j >= -tol`` (graspable iff, for J >= 1).

    Justification: graspable iff ``sum_j alpha_j g_j(l) = 0`` for some
    ``alpha >= 0, alpha != 0`` (k = H alpha), which holds iff the ``g_j(l)``
    do not all have the same strict sign.  No box test here.
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    if A.shape[1] == 0:
        return np.zeros(len(pts), dtype=bool)
    g = pts @ A + b
    return (g.min(axis=1) <= tol) & (g.max(axis=1) >= -tol)


def boundary_distance(points, A, b, L) -> np.ndarray:
    """Distance from each placement to the nearest hyperplane ``g_j = 0`` or box face.

    The region boundary is contained in the union of these sets, so a point
    whose distance exceeds ``delta`` has robust membership under any
    perturbation smaller than ``delta``.  Hyperplanes with ``|A_j| ~ 0``
    (constant g_j) contribute no boundary.
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    L = np.asarray(L, dtype=float)
    dist = np.minimum(np.abs(pts), np.abs(pts - L)).min(axis=1)
    if A.shape[1]:
        norms = np.linalg.norm(A, axis=0)
        ok = norms > 1e-12 * max(1.0, norms.max())
        if ok.any():
            dh = np.abs(pts @ A[:, ok] + b[ok]) / norms[ok]
            dist = np.minimum(dist, dh.min(axis=1))
    return dist


def oracle_hyperplanes(vertices, edges, mu):
    """Brute-force span vectors and their hyperplanes for an edge tuple."""
    H = brute_force_span_vectors(force_matrix_E1(vertices, edges, mu))
    A, b = hyperplanes_from_span(vertices, edges, mu, H)
    return H, A, b
