"""The direct contact-force LP (is a placement graspable?) and screening by angular gaps.

Tolerances
----------
* ``LP_TOL = 1e-9``: the direct LP works with a *scaled* wrench matrix whose force rows are unit
  vectors and whose torque row is divided by ``R`` (the largest vertex distance from the
  vertices' centroid, so every entry has magnitude <= 1) and with ``sum(k) = 1``.  A placement is
  declared graspable when the minimal L-infinity equilibrium residual is ``<= LP_TOL``.  The
  residual is recomputed from the returned ``k`` (clipped to ``k >= 0`` and renormalised), so
  solver feasibility tolerances cannot hide a violation.
* ``ANGLE_TOL = 1e-9`` rad for the angular-gap screening test.
* ``BOX_TOL = 1e-9``, relative to the longest edge, for the ``0 <= l <= L`` test.
"""

from __future__ import annotations

import itertools

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

from .geometry import contact_setup, cross2, force_matrix_E1

LP_TOL = 1e-9
ANGLE_TOL = 1e-9
BOX_TOL = 1e-9  # relative to the longest edge, for the 0 <= l <= L test


def _scaled_wrench_matrices(vertices, edges, points, mu):
    """Scaled wrench matrices G (N, 3, 2n): rows fx, fy, torque / R.

    The torque row is taken about the vertices' centroid and divided by R, the largest vertex
    distance from it. With the force rows it spans the same constraints as torques about the
    origin, but its residual is relative to the object's own size, so the decision tolerance
    means the same for an object far from the origin.
    """
    r0, t, _, dirs, _ = contact_setup(vertices, edges, mu)
    v = np.asarray(vertices, dtype=float)
    centre = v.mean(axis=0)
    R = float(max(np.max(np.hypot(*(v - centre).T)), 1e-300))
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    N, n = pts.shape
    r = r0[None, :, :] + pts[:, :, None] * t[None, :, :] - centre  # (N, n, 2)
    tau = cross2(r[:, :, None, :], dirs[None, :, :, :])  # (N, n, 2)
    G = np.empty((N, 3, 2 * n))
    G[:, 0, :] = dirs[:, :, 0].reshape(-1)[None, :]
    G[:, 1, :] = dirs[:, :, 1].reshape(-1)[None, :]
    G[:, 2, :] = tau.reshape(N, -1) / R
    return G


def batched_min_residual(G: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Solve ``min ||G_b k_b||_inf  s.t.  k_b >= 0, sum(k_b) = 1`` for all b.

    The blocks are stacked into ONE sparse LP (objective = sum of the block
    residual bounds).  Because the blocks share no variables, an optimum of
    the sum is an optimum of every block.  The residual is then *recomputed*
    from the returned ``k`` (clipped to >= 0 and renormalised).

    Parameters
    ----------
    G : (N, p, m) ndarray

    Returns
    -------
    residual : (N,) ndarray
    k : (N, m) ndarray
    """
    G = np.asarray(G, dtype=float)
    N, p, m = G.shape
    nv = m + 1  # k (m) and s (1) per block
    blk = np.arange(N)
    # inequality rows: +G k - s <= 0 and -G k - s <= 0 (2p rows per block)
    rows, cols, vals = [], [], []
    for sgn, off in ((1.0, 0), (-1.0, p)):
        rr = blk[:, None, None] * 2 * p + off + np.arange(p)[None, :, None]
        cc = blk[:, None, None] * nv + np.arange(m)[None, None, :]
        rows.append(np.broadcast_to(rr, (N, p, m)).ravel())
        cols.append(np.broadcast_to(cc, (N, p, m)).ravel())
        vals.append((sgn * G).ravel())
        rows.append((blk[:, None] * 2 * p + off + np.arange(p)[None, :]).ravel())
        cols.append(np.repeat(blk * nv + m, p))
        vals.append(-np.ones(N * p))
    A_ub = sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(2 * p * N, nv * N)
    )
    A_eq = sp.csr_matrix(
        (np.ones(N * m), (np.repeat(blk, m), (blk[:, None] * nv + np.arange(m)[None, :]).ravel())), shape=(N, nv * N)
    )
    c = np.zeros(nv * N)
    c[blk * nv + m] = 1.0
    res = linprog(
        c,
        A_ub=A_ub,
        b_ub=np.zeros(2 * p * N),
        A_eq=A_eq,
        b_eq=np.ones(N),
        bounds=(0, None),
        method="highs-ds",
        options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10},
    )
    if res.status != 0:  # pragma: no cover - always feasible (any k on simplex)
        raise RuntimeError(f"batched LP failed: {res.message}")
    k = np.clip(res.x.reshape(N, nv)[:, :m], 0.0, None)
    k /= k.sum(axis=1, keepdims=True)
    residual = np.max(np.abs(np.einsum("bpm,bm->bp", G, k)), axis=1)
    return residual, k


def direct_residual(vertices, edges, points, mu, chunk: int = 1500) -> np.ndarray:
    """Minimal scaled equilibrium residual at each placement (no box test)."""
    G = _scaled_wrench_matrices(vertices, edges, points, mu)
    out = np.empty(G.shape[0])
    for s in range(0, G.shape[0], chunk):
        out[s : s + chunk] = batched_min_residual(G[s : s + chunk])[0]
    return out


def in_box(vertices, edges, points, tol: float = BOX_TOL) -> np.ndarray:
    """``0 <= l <= L`` with an absolute slack ``tol * max(L)``."""
    _, _, L, _, _ = contact_setup(vertices, edges, 0.0)
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    eps = tol * L.max()
    return np.all((pts >= -eps) & (pts <= L + eps), axis=1)


def direct_graspable_batch(vertices, edges, points, mu) -> np.ndarray:
    """Vectorised :func:`direct_graspable` for an (m, n) array of placements."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    return in_box(vertices, edges, pts) & (direct_residual(vertices, edges, pts, mu) <= LP_TOL)


def direct_graspable(vertices, edges, l, mu) -> bool:
    """Is placement ``l`` graspable?  Direct LP on the contact forces ``k``.

    Decides ``exists k >= 0, sum k = 1 : sum f_i = 0, sum r_i x f_i = 0`` by
    minimising the L-infinity residual of the scaled equilibrium equations
    (force rows dimensionless, torque row divided by ``R = max_v |v|``) with
    HiGHS.  Graspable iff ``0 <= l <= L`` (slack ``1e-9 max L``) and the
    minimal residual is ``<= LP_TOL = 1e-9``.

    Parameters
    ----------
    vertices : (d, 2) array-like
    edges : tuple of int
    l : (n,) array-like
    mu : float

    Returns
    -------
    bool
    """
    return bool(direct_graspable_batch(vertices, edges, np.asarray(l, float)[None, :], mu)[0])


# ---------------------------------------------------------------------------
# Screening (force equilibrium only) by angular gaps
# ---------------------------------------------------------------------------
def origin_in_hull_of_directions(dirs: np.ndarray, tol: float = ANGLE_TOL) -> bool:
    """Is 0 a convex combination of the given planar unit vectors?

    True iff no open half-plane through the origin contains all of them,
    i.e. iff the largest cyclic gap between consecutive sorted angles is
    ``<= pi`` (a gap of exactly pi means two opposite vectors).
    """
    ang = np.sort(np.mod(np.arctan2(dirs[:, 1], dirs[:, 0]), 2 * np.pi))
    gaps = np.diff(np.concatenate([ang, [ang[0] + 2 * np.pi]]))
    return bool(gaps.max() <= np.pi + tol)


def direct_screen(vertices, fingers: int, mu) -> list[tuple]:
    """Edge tuples (increasing) for which ``E1 k = 0, k >= 0, 1'k = 1`` is feasible.

    Uses the angular-gap criterion of :func:`origin_in_hull_of_directions`
    (tolerance ``ANGLE_TOL = 1e-9`` rad) instead of an LP.
    """
    d = len(vertices)
    out = []
    for comb in itertools.combinations(range(d), fingers):
        E1 = force_matrix_E1(vertices, comb, mu)
        if origin_in_hull_of_directions(E1.T):
            out.append(tuple(comb))
    return out
