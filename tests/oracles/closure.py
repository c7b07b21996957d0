"""Force closure, two independent ways, and Nguyen's two-finger criterion.

Written from the issue and the paper alone, without reading ``graspregion``.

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

Tolerances (each documented where it is used)
----------------------------------------------
* ``ANGLE_TOL = 1e-9`` rad: Nguyen's strict cone test.
* ``RANK_RTOL = 1e-9``: numerical rank of the wrench matrix (singular values relative to the
  largest).
* ``CLOSURE_TOL = 1e-9``: the strict-positivity LP's margin ``t`` (with ``sum k = 1``).
* ``HULL_RTOL = 1e-9``: facet offsets / one-side tests relative to the largest point norm.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

from .geometry import contact_setup

ANGLE_TOL = 1e-9
RANK_RTOL = 1e-9
CLOSURE_TOL = 1e-9
HULL_RTOL = 1e-9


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
