"""Polytope vertices and volumes by an independent method, and region volumes (exact, Monte Carlo)."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection

from .cones import oracle_hyperplanes
from .equilibrium import direct_graspable_batch
from .geometry import contact_setup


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
