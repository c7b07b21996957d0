"""Brute force over grids: the largest box of graspable placements, the best grid placement."""

from __future__ import annotations

import itertools
import math

import numpy as np

from .closure import closure_by_lp
from .equilibrium import direct_graspable_batch
from .forces import reference_min_norm_forces
from .geometry import edge_geometry
from .quality import epsilon_bruteforce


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
