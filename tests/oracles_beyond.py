"""Independent reference computations beyond equilibrium: force closure, grasp quality, boxes, placement.

Everything here is derived from the raw vertex list with numpy / scipy / cvxpy (and the earlier
oracles in ``oracles.py``); this module never imports ``graspregion`` and was written without
reading it.

Conventions (same as ``oracles.py``)
------------------------------------
* Edge ``i`` runs from ``v_i`` to ``v_{(i+1) mod d}``, unit direction ``t_i``, length ``L_i``, inward
  unit normal ``n_i`` (from the shoelace orientation).  Finger ``i`` sits on edge ``edges[i]`` at
  ``r_i = v_{edges[i]} + l_i t``.
* Friction-cone edges here are the UNnormalised ``n + mu t`` (c = 0) and ``n - mu t`` (c = 1), i.e.
  the forces with unit normal component.  (``oracles.py`` uses normalised ones for the equilibrium
  LP; closure does not care, quality measures do.)
* Primitive wrench of finger ``i``, edge ``c``: column ``2 i + c`` of a (3, 2n) matrix,
  ``(f_x, f_y, ((r_i - center) x f) / rho)``; by default ``center`` is the mean of the vertices and
  ``rho`` the largest vertex distance from it.
* 2-D cross product ``a x b = a_x b_y - a_y b_x``.

Tolerances (each documented where it is used)
----------------------------------------------
* ``ANGLE_TOL = 1e-9`` rad: Nguyen's strict cone test.
* ``RANK_RTOL = 1e-9``: numerical rank of the wrench matrix (singular values relative to the largest).
* ``CLOSURE_TOL = 1e-9``: the strict-positivity LP's margin ``t`` (with ``sum k = 1``).
* ``HULL_RTOL = 1e-9``: facet offsets / one-side tests relative to the largest point norm.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from oracles import contact_setup, direct_graspable_batch, edge_geometry, reference_min_norm_forces
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

ANGLE_TOL = 1e-9
RANK_RTOL = 1e-9
CLOSURE_TOL = 1e-9
HULL_RTOL = 1e-9
DEGENERATE_RTOL = 1e-12


# ---------------------------------------------------------------------------
# Shared geometry
# ---------------------------------------------------------------------------
def default_center_rho(vertices):
    """Mean of the vertices and the largest vertex distance from it.

    Returns
    -------
    center : (2,) ndarray
    rho : float
    """
    v = np.asarray(vertices, dtype=float)
    c = v.mean(axis=0)
    rho = float(np.max(np.hypot(*(v - c).T)))
    return c, max(rho, 1e-300)


def _contacts(vertices, edges, l, mu):
    """Contact points, unit tangents and inward normals for a placement.

    Returns
    -------
    r : (n, 2) ndarray
    t : (n, 2) ndarray
    nn : (n, 2) ndarray
    """
    r0, t, _, _, nn = contact_setup(vertices, edges, mu)
    r = r0 + np.asarray(l, dtype=float)[:, None] * t
    return r, t, nn


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


# ---------------------------------------------------------------------------
# 1. Nguyen's two-finger criterion
# ---------------------------------------------------------------------------
def nguyen_two_finger_closure(vertices, edges, l, mu) -> bool:
    """Nguyen's criterion for a two-finger frictional grasp.

    Force closure iff the segment joining the contacts lies strictly inside both friction cones:
    the angle between ``r2 - r1`` and ``n1`` and the angle between ``r1 - r2`` and ``n2`` are both
    ``< atan(mu)``.  Angles are computed as ``atan2(|n x d|, n . d)`` (accurate near 0) and compared
    strictly with a margin: ``angle < atan(mu) - ANGLE_TOL`` (``ANGLE_TOL = 1e-9`` rad), so placements
    within 1e-9 rad of the cone boundary count as *not* force closure (the boundary itself is not
    force closure).  ``mu <= 0`` and coincident contacts (``|r2 - r1| <= 1e-12 * rho``, ``rho`` the
    object's size) are not force closure.

    Parameters
    ----------
    vertices : (d, 2) array-like
    edges : length-2 sequence of int
    l : length-2 array-like
    mu : float

    Returns
    -------
    bool
    """
    if len(edges) != 2:
        raise ValueError("Nguyen's criterion is for exactly two fingers")
    if mu <= 0:
        return False
    r, _, nn = _contacts(vertices, edges, l, mu)
    _, rho = default_center_rho(vertices)
    d = r[1] - r[0]
    if np.hypot(*d) <= 1e-12 * rho:
        return False
    half = math.atan(mu)
    for normal, direction in ((nn[0], d), (nn[1], -d)):
        ang = math.atan2(abs(float(_cross(normal, direction))), float(normal @ direction))
        if not ang < half - ANGLE_TOL:
            return False
    return True


# ---------------------------------------------------------------------------
# 2. Primitive wrenches
# ---------------------------------------------------------------------------
def primitive_wrenches_ref(vertices, edges, l, mu, center=None, rho=None) -> np.ndarray:
    """Primitive contact wrenches (exact arithmetic, no tolerance).

    Column ``2 i + c`` is ``(f_x, f_y, ((r_i - center) x f) / rho)`` with ``f = n_i + mu t_i``
    (``c = 0``) or ``f = n_i - mu t_i`` (``c = 1``), i.e. cone edges scaled to unit normal component.
    ``center`` / ``rho`` default to the mean of the vertices and the largest vertex distance from it.

    Returns
    -------
    (3, 2n) ndarray
    """
    if center is None or rho is None:
        c0, r0 = default_center_rho(vertices)
        center = c0 if center is None else center
        rho = r0 if rho is None else rho
    center = np.asarray(center, dtype=float)
    r, t, nn = _contacts(vertices, edges, l, mu)
    n = len(edges)
    W = np.empty((3, 2 * n))
    for i in range(n):
        for c, s in enumerate((1.0, -1.0)):
            f = nn[i] + s * mu * t[i]
            W[0, 2 * i + c] = f[0]
            W[1, 2 * i + c] = f[1]
            W[2, 2 * i + c] = float(_cross(r[i] - center, f)) / float(rho)
    return W


# ---------------------------------------------------------------------------
# 3. / 4. Force closure, two different ways
# ---------------------------------------------------------------------------
def closure_by_lp(vertices, edges, l, mu) -> bool:
    """Force closure by a strict-positivity LP plus a rank test.

    The primitive wrenches ``W`` (3 x 2n) positively span R^3 iff ``rank W = 3`` and some ``k > 0``
    (every entry strictly positive) has ``W k = 0``.  Solved as ``max t  s.t.  W k = 0, sum k = 1,
    k_j >= t, k >= 0, t <= 1`` with HiGHS (feasibility tolerances 1e-10).  Force closure iff the
    numerical rank is 3 (smallest singular value ``> RANK_RTOL * largest``, ``RANK_RTOL = 1e-9``) and
    the optimal ``t > CLOSURE_TOL = 1e-9``.  Since ``sum k = 1`` and all entries of ``W`` are O(1)
    (unit normal components, torque divided by the object's size), ``t`` is a dimensionless margin;
    1e-9 sits well above the 1e-10 solver tolerance.  The centre and scale used for the torque row
    are the vertex mean and max vertex distance; closure does not depend on them (changing the
    torque reference point adds a multiple of the force rows to the torque row and rescaling
    multiplies it, neither changes the positive span being all of R^3).

    Returns
    -------
    bool
    """
    if mu < 0:
        raise ValueError("mu must be >= 0")
    W = primitive_wrenches_ref(vertices, edges, l, mu)
    s = np.linalg.svd(W, compute_uv=False)
    if len(s) < 3 or s[2] <= RANK_RTOL * s[0]:
        return False
    m = W.shape[1]
    c = np.zeros(m + 1)
    c[-1] = -1.0
    A_eq = np.vstack([np.hstack([W, np.zeros((3, 1))]), np.concatenate([np.ones(m), [0.0]])[None, :]])
    b_eq = np.array([0.0, 0.0, 0.0, 1.0])
    A_ub = np.hstack([-np.eye(m), np.ones((m, 1))])  # t - k_j <= 0
    # HiGHS's dual simplex at 1e-10 can end with status "unknown" on near-degenerate data (mu ~ 1e-9:
    # each finger's two wrenches almost coincide); then retry with the other HiGHS algorithms.
    for method, tol in (("highs", 1e-10), ("highs-ds", 1e-9), ("highs-ipm", 1e-9), ("highs", 1e-7)):
        res = linprog(
            c,
            A_ub=A_ub,
            b_ub=np.zeros(m),
            A_eq=A_eq,
            b_eq=b_eq,
            bounds=[(0, None)] * m + [(None, 1.0)],
            method=method,
            options={"primal_feasibility_tolerance": tol, "dual_feasibility_tolerance": tol},
        )
        if res.status == 2:
            return False
        if res.status == 0:
            return bool(res.x[-1] > CLOSURE_TOL)
    # Every HiGHS algorithm failed (seen only for mu ~ 1e-6 on a 1e-3-sized object): decide by the
    # convex-hull test instead, which shares nothing with the LP.
    return closure_by_hull(vertices, edges, l, mu)


def closure_by_hull(vertices, edges, l, mu) -> bool:
    """Force closure as "the origin is strictly inside the convex hull of the primitive wrenches".

    Uses ``scipy.spatial.ConvexHull`` (Qhull) facet equations ``a . x + b <= 0`` (``|a| = 1``): the
    origin is strictly inside iff every offset ``b < -HULL_RTOL * scale`` with ``scale`` the largest
    wrench norm and ``HULL_RTOL = 1e-9``.  A hull that cannot be built (fewer than 4 points, flat
    input raising ``QhullError``) or whose volume is ``<= 1e-12 scale^3`` is treated as flat: not
    force closure.  Same default centre / scale as :func:`closure_by_lp` (closure does not depend on
    them).

    Returns
    -------
    bool
    """
    P = primitive_wrenches_ref(vertices, edges, l, mu).T
    scale = float(np.max(np.linalg.norm(P, axis=1)))
    if len(P) < 4 or scale == 0:
        return False
    try:
        hull = ConvexHull(P)
    except QhullError:
        return False
    if hull.volume <= 1e-12 * scale**3:
        return False
    return bool(np.all(hull.equations[:, -1] < -HULL_RTOL * scale))


# ---------------------------------------------------------------------------
# 5. Ferrari-Canny epsilon
# ---------------------------------------------------------------------------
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


# ---------------------------------------------------------------------------
# 6. Largest box on a grid
# ---------------------------------------------------------------------------
def _prefix_sums(inside: np.ndarray) -> np.ndarray:
    """n-D summed-area table with a zero border: ``S[i1..in] = sum inside[:i1, ..., :in]``."""
    S = np.asarray(inside, dtype=np.int64)
    for ax in range(S.ndim):
        S = np.cumsum(S, axis=ax)
    return np.pad(S, [(1, 0)] * S.ndim)


def _intervals(g: int, keep=None):
    lo, hi = np.triu_indices(g)  # lo <= hi
    if keep is not None:
        m = keep(lo, hi)
        lo, hi = lo[m], hi[m]
    return lo, hi


def _best_grid_box(inside, objective, spacing, keeps):
    """Brute force over all index boxes; lexicographic (primary, secondary) objective."""
    inside = np.asarray(inside, dtype=bool)
    nd = inside.ndim
    spacing = np.ones(nd) if spacing is None else np.broadcast_to(np.asarray(spacing, dtype=float), (nd,))
    S = _prefix_sums(inside)
    ivs = [_intervals(inside.shape[a], keeps[a]) for a in range(nd)]
    if any(len(lo) == 0 for lo, _ in ivs):
        return 0.0, None, None
    widths = [spacing[a] * (hi - lo) for a, (lo, hi) in enumerate(ivs)]
    best = None  # (primary, secondary, index tuple)
    lo0, hi0 = ivs[0]
    chunk = max(1, int(4_000_000 // max(1, np.prod([len(lo) for lo, _ in ivs[1:]]))))
    for s in range(0, len(lo0), chunk):
        sub = [(lo0[s : s + chunk], hi0[s : s + chunk])] + ivs[1:]
        count = np.zeros([len(lo) for lo, _ in sub], dtype=np.int64)
        for corner in itertools.product((0, 1), repeat=nd):
            idx = [hi + 1 if c else lo for c, (lo, hi) in zip(corner, sub)]
            sign = (-1) ** (nd - sum(corner))
            count += sign * S[np.ix_(*idx)]
        size = np.ones(count.shape, dtype=np.int64)
        vol = np.ones(count.shape)
        mins = np.full(count.shape, np.inf)
        for a, (lo, hi) in enumerate(sub):
            shape = [1] * nd
            shape[a] = -1
            size = size * (hi - lo + 1).reshape(shape)
            w = (widths[a][s : s + chunk] if a == 0 else widths[a]).reshape(shape)
            vol = vol * w
            mins = np.minimum(mins, w)
        full = count == size
        if not full.any():
            continue
        prim, sec = (vol, mins) if objective == "volume" else (mins, vol)
        pmax = prim[full].max()
        cand = full & (prim >= pmax * (1 - 1e-12))
        sec_c = np.where(cand, sec, -np.inf)
        flat = int(np.argmax(sec_c))
        key = (float(pmax), float(sec_c.flat[flat]))
        if best is None or key[0] > best[0] * (1 + 1e-12) or (key[0] >= best[0] * (1 - 1e-12) and key[1] > best[1]):
            ij = np.unravel_index(flat, count.shape)
            best = (key[0], key[1], [(int(sub[a][0][ij[a]]), int(sub[a][1][ij[a]])) for a in range(nd)])
    if best is None:
        return 0.0, None, None
    lower = np.array([p[0] for p in best[2]])
    upper = np.array([p[1] for p in best[2]])
    return best[0], lower, upper


def _containing_keeps(shape, containing):
    if containing is None:
        return [None] * len(shape)
    c = [int(x) for x in containing]
    return [lambda lo, hi, ci=ci: (lo <= ci) & (hi >= ci) for ci in c]


def largest_grid_box(inside, containing=None, spacing=None):
    """Largest all-True box of grid points, exact brute force with an n-D summed-area table.

    A box is a product of inclusive index ranges ``[lo_a, hi_a]``; it is admissible when every grid
    point in it is True (count from the prefix sums == number of points: integer arithmetic, no
    tolerance).  Its volume is ``prod_a spacing_a * (hi_a - lo_a)`` (the continuous box spanned by the
    grid points; a box one point thick has volume 0).  All pairs of corners are enumerated
    (vectorised, chunked over the first axis).  Ties on volume (relative 1e-12) are broken by the
    larger smallest side, then by the first in index order.

    Parameters
    ----------
    inside : (g1, ..., gn) bool ndarray
    containing : optional length-n index; only boxes with ``lo <= containing <= hi`` are considered
    spacing : optional per-axis cell size (default 1: volume in cells)

    Returns
    -------
    volume : float
    lower, upper : (n,) int ndarray, inclusive index corners; ``(0.0, None, None)`` if no admissible
        box exists (no True point, or none in a box containing ``containing``).
    """
    inside = np.asarray(inside, dtype=bool)
    return _best_grid_box(inside, "volume", spacing, _containing_keeps(inside.shape, containing))


def largest_grid_box_width(inside, containing=None, spacing=None):
    """As :func:`largest_grid_box` but maximising the smallest side ``min_a spacing_a (hi_a - lo_a)``.

    Ties (relative 1e-12) are broken by the larger volume, then by index order.

    Returns
    -------
    width : float
    lower, upper : (n,) int ndarray or None (see :func:`largest_grid_box`)
    """
    inside = np.asarray(inside, dtype=bool)
    return _best_grid_box(inside, "width", spacing, _containing_keeps(inside.shape, containing))


def placement_grid(vertices, edges, resolution):
    """Per-axis grids ``linspace(0, L_i, res_i)`` and all their points.

    Returns
    -------
    axes : list of (res_i,) ndarray
    points : (prod res_i, n) ndarray, C order (last axis fastest)
    """
    _, _, L_all, _ = edge_geometry(vertices)
    L = L_all[np.asarray(edges, dtype=int)]
    n = len(edges)
    res = np.broadcast_to(np.asarray(resolution, dtype=int), (n,))
    axes = [np.linspace(0.0, L[i], int(res[i])) for i in range(n)]
    mesh = np.meshgrid(*axes, indexing="ij")
    return axes, np.column_stack([m.ravel() for m in mesh])


def grid_largest_box(
    vertices, edges, mu, resolution, *, objective="volume", containing_point=None, inside_fn=None
) -> tuple:
    """Largest axis-aligned box of graspable grid placements, in length units.

    Builds ``linspace(0, L_i, resolution_i)`` per finger (``resolution`` an int or one per finger),
    labels every grid point with ``inside_fn(points) -> bool array`` (default: the direct contact
    force LP :func:`oracles.direct_graspable_batch`, tolerance 1e-9 documented there) and runs the
    exact grid brute force (:func:`largest_grid_box`, spacing ``L_i / (res_i - 1)``).  Only the grid
    points of the returned box are checked; for a convex region (or a box whose corners all lie in
    one convex piece) the whole continuous box is inside, so the value is then a lower bound of the
    continuous optimum that converges as the grid is refined.

    Parameters
    ----------
    objective : "volume" (product of widths) or "width" (smallest width)
    containing_point : optional (n,) placement; only boxes with ``lower <= p <= upper`` (in length
        units, exact comparison) are considered.

    Returns
    -------
    value : float
    lower, upper : (n,) ndarray in length units, or ``(0.0, None, None)`` if no box qualifies.
    """
    axes, pts = placement_grid(vertices, edges, resolution)
    shape = tuple(len(a) for a in axes)
    if inside_fn is None:

        def inside_fn(P):
            return direct_graspable_batch(vertices, edges, P, mu)

    inside = np.asarray(inside_fn(pts), dtype=bool).reshape(shape)
    spacing = np.array([a[1] - a[0] if len(a) > 1 else 0.0 for a in axes])
    if containing_point is None:
        keeps = [None] * len(shape)
    else:
        p = np.asarray(containing_point, dtype=float)
        keeps = [lambda lo, hi, ax=ax, pa=pa: (ax[lo] <= pa) & (ax[hi] >= pa) for ax, pa in zip(axes, p)]
    value, lo, hi = _best_grid_box(inside, objective, spacing, keeps)
    if lo is None:
        return 0.0, None, None
    lower = np.array([axes[a][lo[a]] for a in range(len(shape))])
    upper = np.array([axes[a][hi[a]] for a in range(len(shape))])
    return value, lower, upper


# ---------------------------------------------------------------------------
# 7. Optimal placement by grid search
# ---------------------------------------------------------------------------
def grid_min_force(vertices, edges, mu, resolution, wrench=(0.0, 0.0, 0.0), min_normal=1.0) -> tuple:
    """Grid search for the placement with the smallest minimum-norm finger forces.

    For every grid placement (``linspace(0, L_i, resolution)``) solves
    :func:`oracles.reference_min_norm_forces` (cvxpy / Clarabel, gap and feasibility tolerances
    1e-10; returns ``(forces, sum |f_i|^2)`` or None when infeasible) and takes the norm of the
    stacked forces ``sqrt(sum |f_i|^2)``.  Infeasible placements are skipped.

    Returns
    -------
    value : float (``inf`` if no placement is feasible)
    placement : (n,) ndarray or None
    """
    _, pts = placement_grid(vertices, edges, resolution)
    best, arg = np.inf, None
    for p in pts:
        out = reference_min_norm_forces(vertices, edges, p, mu, wrench=wrench, min_normal=min_normal)
        if out is None:
            continue
        val = math.sqrt(float(np.sum(np.asarray(out[0]) ** 2)))
        if val < best:
            best, arg = val, p.copy()
    return best, arg


def grid_max_epsilon(vertices, edges, mu, resolution, bound, *, center=None, rho=None) -> tuple:
    """Grid search for the placement with the largest Ferrari-Canny epsilon.

    Only force-closure placements (:func:`closure_by_lp`) are evaluated, with
    :func:`epsilon_bruteforce` (``center`` and ``rho`` as there; default centre / scale).

    Returns
    -------
    value : float (0.0 if no grid placement is force closure)
    placement : (n,) ndarray or None
    """
    _, pts = placement_grid(vertices, edges, resolution)
    best, arg = 0.0, None
    for p in pts:
        if not closure_by_lp(vertices, edges, p, mu):
            continue
        val = epsilon_bruteforce(vertices, edges, p, mu, bound=bound, center=center, rho=rho)
        if arg is None or val > best:
            best, arg = val, p.copy()
    return best, arg
