"""Ferrari-Canny epsilon, three independent ways (facet enumeration, support functions, normals).

Conventions (same as :mod:`oracles.geometry`)
---------------------------------------------
* Edge ``i`` runs from ``v_i`` to ``v_{(i+1) mod d}``, unit direction ``t_i``, length ``L_i``,
  inward unit normal ``n_i`` (from the shoelace orientation).  Finger ``i`` sits on edge
  ``edges[i]`` at ``r_i = v_{edges[i]} + l_i t``.
* Friction-cone edges here are the UNnormalised ``n + mu t`` (c = 0) and ``n - mu t`` (c = 1),
  i.e. the forces with unit normal component.  (:mod:`oracles.geometry` uses normalised ones
  for the equilibrium LP; closure does not care, quality measures do.)
* Primitive wrench of finger ``i``, edge ``c``: column ``2 i + c`` of a (3, 2n) matrix,
  ``(f_x, f_y, ((r_i - center) x f) / rho)``; by default ``center`` is the mean of the vertices
  and ``rho`` the largest vertex distance from it.
* 2-D cross product ``a x b = a_x b_y - a_y b_x``.

Tolerances
----------
* ``HULL_RTOL = 1e-9`` (:mod:`oracles.closure`): one-side tests relative to the largest point norm.
* ``DEGENERATE_RTOL = 1e-12``: triples (or edge pairs) spanning less than this (relative to the
  squared scale) span no plane.
"""

from __future__ import annotations

import itertools

import numpy as np

from .closure import HULL_RTOL, primitive_wrenches_ref

DEGENERATE_RTOL = 1e-12


def quality_points(vertices, edges, l, mu, *, bound, center=None, rho=None) -> np.ndarray:
    """Points whose convex hull is the grasp wrench space.

    ``bound="l1"``: the 2n primitive wrenches (sum of normal forces <= 1).  ``bound="linf"``: all
    ``3^n`` sums of one choice per finger from ``{0, w_i1, w_i2}`` (the Minkowski sum of the
    triangles ``conv{0, w_i1, w_i2}``; every normal force <= 1).

    Returns
    -------
    (m, 3) ndarray
    """
    W = primitive_wrenches_ref(vertices, edges, l, mu, center, rho)
    n = len(edges)
    if bound == "l1":
        return W.T.copy()
    if bound == "linf":
        choices = [np.column_stack([np.zeros(3), W[:, 2 * i], W[:, 2 * i + 1]]) for i in range(n)]
        pts = [sum(ch[:, j] for ch, j in zip(choices, pick)) for pick in itertools.product(range(3), repeat=n)]
        return np.array(pts)
    raise ValueError(f"unknown bound {bound!r}")


def epsilon_of_points(points) -> float:
    """Distance from the origin to the boundary of ``conv(points)`` (0 if not strictly inside), no Qhull.

    Every triple of points spans a candidate plane; triples with ``|(b - a) x (c - a)| <=
    DEGENERATE_RTOL * scale^2`` (``1e-12``, ``scale`` the largest point norm) are skipped.  A plane is
    kept when all points lie on one side within ``HULL_RTOL * scale`` (``1e-9``); a kept plane contains
    three non-collinear hull points and supports the hull, so it is a facet plane.  The outward offset
    of each kept plane is the origin's distance to it; the result is their minimum if every offset
    exceeds ``HULL_RTOL * scale`` (origin strictly inside), else 0.  A flat point set (numerical rank
    of the centred points < 3) gives 0.

    Parameters
    ----------
    points : (m, 3) array-like

    Returns
    -------
    float
    """
    P = np.asarray(points, dtype=float)
    scale = float(np.max(np.linalg.norm(P, axis=1))) if len(P) else 0.0
    if len(P) < 4 or scale == 0:
        return 0.0
    sv = np.linalg.svd(P - P.mean(axis=0), compute_uv=False)
    if sv[-1] <= 1e-10 * sv[0]:
        return 0.0
    tol = HULL_RTOL * scale
    offsets = []
    triples = np.array(list(itertools.combinations(range(len(P)), 3)))
    for s in range(0, len(triples), 20000):
        T = triples[s : s + 20000]
        a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
        nrm = np.cross(b - a, c - a)
        size = np.linalg.norm(nrm, axis=1)
        ok = size > DEGENERATE_RTOL * scale**2
        nrm = nrm[ok] / size[ok, None]
        off = np.einsum("ij,ij->i", nrm, a[ok])
        side = P @ nrm.T - off[None, :]  # (m, k)
        below = side.max(axis=0) <= tol  # outward normal already
        above = side.min(axis=0) >= -tol  # flip it
        offsets.append(off[below])
        offsets.append(-off[above & ~below])
    off = np.concatenate(offsets)
    if len(off) == 0 or np.min(off) <= tol:
        return 0.0
    return float(np.min(off))


def epsilon_bruteforce(vertices, edges, l, mu, *, bound, center=None, rho=None) -> float:
    """Ferrari-Canny epsilon by brute-force facet enumeration (no ConvexHull).

    The grasp wrench space is ``conv`` of :func:`quality_points` (``bound="l1"`` or ``"linf"``) built
    from :func:`primitive_wrenches_ref` (default centre = vertex mean, ``rho`` = max vertex distance
    from it); epsilon is the radius of the largest origin-centred ball inside it, 0 when the origin
    is not strictly inside.  Tolerances as in :func:`epsilon_of_points` (relative 1e-9 one-side test,
    1e-12 degeneracy).

    Returns
    -------
    float
    """
    return epsilon_of_points(quality_points(vertices, edges, l, mu, bound=bound, center=center, rho=rho))


def fibonacci_sphere(samples: int) -> np.ndarray:
    """``samples`` nearly uniform unit vectors (golden-angle spiral), shape (samples, 3)."""
    i = np.arange(samples) + 0.5
    z = 1.0 - 2.0 * i / samples
    r = np.sqrt(np.clip(1.0 - z * z, 0.0, None))
    phi = np.pi * (3.0 - np.sqrt(5.0)) * np.arange(samples)
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def support_min_of_points(points, samples: int) -> float:
    """``max(0, min_u max_p u . p)`` over a Fibonacci sphere of ``samples`` directions.

    For a convex body K with the origin inside, the largest origin-centred ball in K has radius
    ``min_{|u|=1} h_K(u)`` (support function), so the minimum over any finite set of directions is
    an upper bound of epsilon; when the origin is outside, the true value is 0 and the clipped
    minimum is still >= 0.  No tolerance: an exact upper bound up to rounding.
    """
    P = np.asarray(points, dtype=float)
    U = fibonacci_sphere(samples)
    best = np.inf
    for s in range(0, samples, 20000):
        best = min(best, float(np.min(np.max(U[s : s + 20000] @ P.T, axis=1))))
    return max(best, 0.0)


def epsilon_by_directions(vertices, edges, l, mu, *, bound, samples: int, center=None, rho=None) -> float:
    """Upper bound of the Ferrari-Canny epsilon from sampled support functions.

    ``min`` over ``samples`` Fibonacci-sphere unit directions ``u`` of ``max_p u . p`` (points from
    :func:`quality_points`), clipped at 0.  Always ``>= epsilon`` and converges to it (error roughly
    ``diameter * sqrt(4 pi / samples)`` at worst, usually much smaller).

    Returns
    -------
    float
    """
    return support_min_of_points(quality_points(vertices, edges, l, mu, bound=bound, center=center, rho=rho), samples)


def epsilon_linf_by_normals(vertices, edges, l, mu, center=None, rho=None) -> float:
    """L-infinity epsilon from the facet normals of a Minkowski sum of triangles (a third method).

    The wrench space is ``sum_i T_i`` with ``T_i = conv{0, w_i1, w_i2}``.  Every facet normal of a
    Minkowski sum of 3-D polytopes is parallel to a cross product of two edge vectors of the summands
    (two edges of one triangle give that triangle's normal), and the support function is
    ``h(u) = sum_i max(0, u.w_i1, u.w_i2)``.  So epsilon = ``max(0, min h(u))`` over the normalised
    cross products of all pairs of edge vectors ``{w_i1, w_i2, w_i1 - w_i2}`` (both signs); pairs with
    cross product ``<= 1e-12 scale^2`` are skipped.  Returns 0 when the minimum is ``<= 1e-9 scale``.
    """
    W = primitive_wrenches_ref(vertices, edges, l, mu, center, rho)
    n = len(edges)
    E = []
    for i in range(n):
        a, b = W[:, 2 * i], W[:, 2 * i + 1]
        E += [a, b, a - b]
    E = np.array(E)
    scale = float(np.max(np.linalg.norm(W, axis=0)))
    I, J = np.triu_indices(len(E), 1)
    U = np.cross(E[I], E[J])
    size = np.linalg.norm(U, axis=1)
    U = U[size > DEGENERATE_RTOL * scale**2] / size[size > DEGENERATE_RTOL * scale**2, None]
    U = np.vstack([U, -U])
    h = np.zeros(len(U))
    for i in range(n):
        h += np.maximum(0.0, np.maximum(U @ W[:, 2 * i], U @ W[:, 2 * i + 1]))
    val = float(h.min())
    return val if val > HULL_RTOL * scale else 0.0
