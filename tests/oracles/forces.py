"""Force cones by brute force, minimum-norm forces by cvxpy, and residuals of a force solution."""

from __future__ import annotations

import numpy as np
from scipy.optimize import nnls

from .cones import brute_force_extreme_rays
from .equilibrium import in_box
from .geometry import contact_setup, cross2, force_matrix_E1, moment_row, object_scale, polygon_centroid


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
