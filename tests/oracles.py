"""Independent reference computations ("oracles") for testing ``graspregion``.

Everything here is derived from the raw vertex list with numpy / scipy /
cvxpy only; this module never imports ``graspregion``.

Conventions (identical to the package specification)
----------------------------------------------------
* Edge ``i`` runs from ``v_i`` to ``v_{(i+1) mod d}``; ``t_i`` is its unit
  direction, ``L_i`` its length and ``n_i`` its *inward* unit normal.  The
  orientation is obtained from the shoelace signed area: counter-clockwise
  polygons use ``n = rot(+90 deg) t``, clockwise ones ``n = rot(-90 deg) t``.
* Finger ``i`` on edge ``e_i`` sits at ``r_i = v_{e_i} + l_i t_{e_i}``.
* Friction-cone edge directions ``e_i1 = normalize(n + mu t)``,
  ``e_i2 = normalize(n - mu t)``; contact-force coordinates are ordered
  ``k11, k12, k21, k22, ...``.
* Torques are 2-D cross products ``r_x f_y - r_y f_x`` about the frame
  origin.

Tolerances (all documented at the functions that use them)
----------------------------------------------------------
* ``LP_TOL = 1e-9``: the direct LP works with a *scaled* wrench matrix whose
  force rows are unit vectors and whose torque row is divided by
  ``R = max_v |v|`` (so every entry has magnitude <= 1) and with ``sum(k) = 1``.
  A placement is declared graspable when the minimal L-infinity equilibrium
  residual is ``<= LP_TOL``.  The residual is recomputed from the returned
  ``k`` (clipped to ``k >= 0`` and renormalised), so solver feasibility
  tolerances cannot hide a violation.
* ``ANGLE_TOL = 1e-9`` rad for the angular-gap screening test.
"""

from __future__ import annotations

import itertools

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog, nnls
from scipy.spatial import ConvexHull, HalfspaceIntersection

LP_TOL = 1e-9
ANGLE_TOL = 1e-9
BOX_TOL = 1e-9  # relative to the longest edge, for the 0 <= l <= L test


# ---------------------------------------------------------------------------
# Geometry from the raw vertex list
# ---------------------------------------------------------------------------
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


# ---------------------------------------------------------------------------
# Direct LP on contact forces
# ---------------------------------------------------------------------------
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


# ---------------------------------------------------------------------------
# Extreme rays by brute force over supports
# ---------------------------------------------------------------------------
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


# ---------------------------------------------------------------------------
# Polytopes
# ---------------------------------------------------------------------------
def _lp(c, A_ub, b_ub, A_eq=None, b_eq=None, bounds=(None, None)):
    return linprog(
        c,
        A_ub=A_ub,
        b_ub=b_ub,
        A_eq=A_eq,
        b_eq=b_eq,
        bounds=bounds,
        method="highs",
        options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10},
    )


def _dedupe_points(P: np.ndarray, tol: float) -> np.ndarray:
    out: list[np.ndarray] = []
    for x in P:
        if not any(np.max(np.abs(x - y)) <= tol for y in out):
            out.append(x)
    return np.array(out).reshape(len(out), P.shape[1])


def _chebyshev(A, b):
    """Chebyshev centre of {A x <= b} (rows unit-norm); radius capped at 1e3."""
    m, n = A.shape
    c = np.zeros(n + 1)
    c[-1] = -1.0
    res = _lp(c, np.hstack([A, np.ones((m, 1))]), b, bounds=[(None, None)] * n + [(0, 1e3)])
    if res.status == 2:
        return None, -np.inf
    if res.status != 0:
        raise RuntimeError(res.message)
    return res.x[:n], res.x[-1]


def polytope_vertices_reference(A, b, tol: float = 1e-8) -> np.ndarray:
    """Vertices of the bounded polytope ``{x : A x <= b}`` (independent method).

    Full-dimensional case: a Chebyshev-centre LP gives an interior point and
    ``scipy.spatial.HalfspaceIntersection`` the vertices.  Lower-dimensional
    case (radius ``<= tol * scale``): implicit equalities are detected by one
    LP per row (max slack ``<= tol * scale``), the problem is restricted to
    the affine hull (null-space parametrisation) and solved recursively
    (intervals in 1-D, a point in 0-D).  Duplicates closer than
    ``1e-7 * scale`` are merged.

    Returns
    -------
    (k, n) ndarray (k = 0 when empty)
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    m, n = A.shape
    norms = np.linalg.norm(A, axis=1)
    zero = norms <= 1e-14
    if np.any(b[zero] < -tol):
        return np.zeros((0, n))
    A, b = A[~zero] / norms[~zero, None], b[~zero] / norms[~zero]
    # Tolerances follow the polytope's own size (a 1e-3-sized object must not merge vertices).
    largest = float(np.max(np.abs(b))) if len(b) else 0.0
    scale = largest if largest > 0 else 1.0
    return _vertices_rec(A, b, tol * scale, scale)


def _vertices_rec(A, b, tol, scale):
    m, n = A.shape
    if n == 0:
        return np.zeros((1, 0)) if np.all(b >= -tol) else np.zeros((0, 0))
    x0, r = _chebyshev(A, b)
    if x0 is None or r < -tol:
        return np.zeros((0, n))
    if r > tol:
        if n == 1:
            a = A[:, 0]
            lo = np.max(b[a < 0] / a[a < 0])
            hi = np.min(b[a > 0] / a[a > 0])
            return _dedupe_points(np.array([[lo], [hi]]), 1e-7 * scale)
        hs = HalfspaceIntersection(np.hstack([A, -b[:, None]]), x0)
        return _dedupe_points(hs.intersections, 1e-7 * scale)
    # lower-dimensional: find implicit equalities
    eq = np.zeros(m, dtype=bool)
    for i in range(m):
        res = _lp(A[i], A, b)  # min A_i x  -> max slack
        if res.status != 0:
            raise RuntimeError(res.message)
        eq[i] = b[i] - res.fun <= tol
    E, f = A[eq], b[eq]
    x0, *_ = np.linalg.lstsq(E, f, rcond=None)
    U, s, Vt = np.linalg.svd(E)
    rank = int(np.sum(s > 1e-10 * max(1.0, s[0] if len(s) else 1.0)))
    N = Vt[rank:].T  # (n, n - rank)
    if N.shape[1] == 0:
        ok = np.all(A @ x0 <= b + 10 * tol)
        return x0[None, :] if ok else np.zeros((0, n))
    Ar, br = A[~eq] @ N, b[~eq] - A[~eq] @ x0
    rn = np.linalg.norm(Ar, axis=1)
    keep = rn > 1e-12
    Ar, br = Ar[keep] / rn[keep, None], br[keep] / rn[keep]
    Y = _vertices_rec(Ar, br, tol, scale)
    return _dedupe_points(x0[None, :] + Y @ N.T, 1e-7 * scale)


def polytope_volume_reference(A, b) -> float:
    """n-dimensional volume of ``{A x <= b}`` (0 if empty or lower-dimensional)."""
    A = np.asarray(A, dtype=float)
    n = A.shape[1]
    V = polytope_vertices_reference(A, b)
    if len(V) <= n:
        return 0.0
    centred = V - V.mean(axis=0)
    if np.linalg.matrix_rank(centred, tol=1e-9 * (1 + np.abs(V).max())) < n:
        return 0.0
    return float(ConvexHull(V).volume)


def box_halfspaces(L):
    """``0 <= l <= L`` as ``A l <= b``."""
    L = np.asarray(L, dtype=float)
    n = len(L)
    return np.vstack([-np.eye(n), np.eye(n)]), np.concatenate([np.zeros(n), L])


def exact_volume_reference(vertices, edges, mu) -> float:
    """Exact measure of the graspable set, via its complement.

    With brute-force span vectors and ``g_j`` from :func:`hyperplanes_from_span`,
    ``box \\ region = {g_j > 0 for all j} U {g_j < 0 for all j}`` (both
    intersected with the box).  These are two disjoint convex polytopes, so
    ``vol = vol(box) - vol(P+) - vol(P-)`` with ``P+- = box & {+-g_j >= 0}``.
    """
    _, _, L, _, _ = contact_setup(vertices, edges, mu)
    H, A, b = oracle_hyperplanes(vertices, edges, mu)
    if H.shape[1] == 0:
        return 0.0
    Ab, bb = box_halfspaces(L)
    vol = float(np.prod(L))
    for sgn in (1.0, -1.0):
        # sgn * g_j(l) >= 0  <=>  -sgn A_j . l <= sgn b_j
        Ah = np.vstack([Ab, -sgn * A.T])
        bh = np.concatenate([bb, sgn * b])
        vol -= polytope_volume_reference(Ah, bh)
    return max(vol, 0.0)


def monte_carlo_volume(vertices, edges, mu, n_samples: int, rng):
    """Monte Carlo estimate of the graspable volume with the direct LP.

    Samples are uniform in the box ``0 <= l <= L``; each is labelled by the
    batched direct LP (:func:`direct_graspable_batch`, no hyperplanes).  The
    standard error uses the Laplace-smoothed proportion
    ``p~ = (hits + 1) / (N + 2)`` so it is never zero.

    Returns
    -------
    estimate, standard_error : float
    """
    _, _, L, _, _ = contact_setup(vertices, edges, mu)
    pts = rng.uniform(0.0, 1.0, size=(n_samples, len(edges))) * L
    hits = int(direct_graspable_batch(vertices, edges, pts, mu).sum())
    box = float(np.prod(L))
    p_hat = hits / n_samples
    p_s = (hits + 1) / (n_samples + 2)
    return box * p_hat, box * np.sqrt(p_s * (1 - p_s) / n_samples)


# ---------------------------------------------------------------------------
# Force cone and minimum-norm forces
# ---------------------------------------------------------------------------
def reference_force_cone(vertices, edges, l, mu) -> np.ndarray:
    """Generators (2n x m) of all equilibrium finger-force vectors at ``l``.

    Brute-force extreme rays of ``{k >= 0 : E1 k = 0, m(l) . k = 0}``
    (torque row divided by ``R``), mapped to forces ``f_i = k_i1 e_i1 +
    k_i2 e_i2``, each scaled to max |entry| 1, duplicates removed.  Empty
    (2n, 0) when ``l`` is outside the box or no ray exists.
    """
    n = len(edges)
    l = np.asarray(l, dtype=float)
    if not in_box(vertices, edges, l[None, :])[0]:
        return np.zeros((2 * n, 0))
    _, _, _, dirs, _ = contact_setup(vertices, edges, mu)
    M = np.vstack(
        [force_matrix_E1(vertices, edges, mu), moment_row(vertices, edges, l, mu)[None, :] / object_scale(vertices)]
    )
    K = brute_force_extreme_rays(M)
    if K.shape[1] == 0:
        return np.zeros((2 * n, 0))
    F = np.einsum("icx,icj->ixj", dirs, K.reshape(n, 2, -1)).reshape(2 * n, -1)
    F = F / np.abs(F).max(axis=0)
    cols: list[np.ndarray] = []
    for c in F.T:
        if not any(np.max(np.abs(c - d)) <= 1e-9 for d in cols):
            cols.append(c)
    return np.array(cols).T


def in_cone(G: np.ndarray, x: np.ndarray, rtol: float = 1e-7) -> bool:
    """Is ``x`` a non-negative combination of the columns of ``G`` (NNLS)?"""
    x = np.asarray(x, dtype=float)
    if G.shape[1] == 0:
        return bool(np.linalg.norm(x) <= rtol)
    _, rnorm = nnls(np.asarray(G, dtype=float), x)
    return bool(rnorm <= rtol * max(1.0, np.linalg.norm(x)))


def reference_min_norm_forces(vertices, edges, l, mu, wrench=(0.0, 0.0, 0.0), min_normal: float = 1.0):
    """cvxpy model of the minimum-norm grasp-force QP.

    ``min sum |f_i|^2`` s.t. ``sum f_i + (wx, wy) = 0``,
    ``sum r_i x f_i + w_tau = 0``, ``|t_i . f_i| <= mu n_i . f_i`` (friction
    cone in inequality form, not the e1/e2 parametrisation) and
    ``n_i . f_i >= min_normal``.  Solved with Clarabel.

    Returns
    -------
    (forces (n, 2), objective) or None when infeasible.
    """
    import cvxpy as cp

    r0, t, _, _, nn = contact_setup(vertices, edges, mu)
    r = r0 + np.asarray(l, dtype=float)[:, None] * t
    n = len(edges)
    w = np.asarray(wrench, dtype=float)
    F = cp.Variable((n, 2))
    tf = cp.sum(cp.multiply(F, t), axis=1)
    nf = cp.sum(cp.multiply(F, nn), axis=1)
    torque = cp.sum(cp.multiply(r[:, 0], F[:, 1]) - cp.multiply(r[:, 1], F[:, 0]))
    cons = [cp.sum(F, axis=0) + w[:2] == 0, torque + w[2] == 0, tf <= mu * nf, -tf <= mu * nf, nf >= min_normal]
    prob = cp.Problem(cp.Minimize(cp.sum_squares(F)), cons)
    prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-10, tol_gap_rel=1e-10, tol_feas=1e-10)
    if prob.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        return None
    if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise RuntimeError(f"cvxpy status {prob.status}")
    Fv = np.asarray(F.value)
    return Fv, float(np.sum(Fv**2))


def gravity_wrench(vertices, weight: float = 1.0) -> tuple[float, float, float]:
    """External wrench of a downward force ``weight`` applied at the centroid."""
    c = polygon_centroid(vertices)
    f = np.array([0.0, -weight])
    return float(f[0]), float(f[1]), float(cross2(c, f))


def equilibrium_residuals(vertices, edges, l, mu, forces, wrench=(0.0, 0.0, 0.0)):
    """Residuals of a force solution.

    Returns
    -------
    force_res : float, ``|sum f + w_f|``
    torque_res : float, ``|sum r x f + w_tau|``
    cone_viol : float, ``max_i (|t_i.f_i| - mu n_i.f_i)``
    min_normal : float, ``min_i n_i.f_i``
    """
    r0, t, _, _, nn = contact_setup(vertices, edges, mu)
    r = r0 + np.asarray(l, dtype=float)[:, None] * t
    F = np.asarray(forces, dtype=float).reshape(len(edges), 2)
    w = np.asarray(wrench, dtype=float)
    fr = float(np.linalg.norm(F.sum(axis=0) + w[:2]))
    tr = float(abs(cross2(r, F).sum() + w[2]))
    tf = np.sum(F * t, axis=1)
    nf = np.sum(F * nn, axis=1)
    return fr, tr, float(np.max(np.abs(tf) - mu * nf)), float(nf.min())


# ---------------------------------------------------------------------------
# Test polygons (raw vertex lists)
# ---------------------------------------------------------------------------
#: The paper's object (counter-clockwise), mu = 0.5 in the paper.
PAPER_VERTICES = [(2.0, 7.0), (2.0, 2.0), (13.0, 2.0), (8.0, 7.0)]
#: The paper's object with reversed (clockwise) vertex order.
PAPER_CW_VERTICES = PAPER_VERTICES[::-1]
#: An irregular convex pentagon (counter-clockwise).
CONVEX_PENTAGON = [(0.0, 0.0), (6.0, -1.0), (8.0, 3.0), (4.0, 6.0), (-1.0, 3.5)]
#: A simple nonconvex hexagon with a reflex vertex at (5, 3.5) (counter-clockwise).
NONCONVEX_HEXAGON = [(0.0, 0.0), (9.0, 1.0), (8.0, 6.0), (5.0, 3.5), (2.0, 6.0), (-0.5, 5.0)]
#: An axis-aligned 6 x 4 rectangle (counter-clockwise).
RECTANGLE = [(0.0, 0.0), (6.0, 0.0), (6.0, 4.0), (0.0, 4.0)]
