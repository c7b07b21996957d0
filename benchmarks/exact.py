"""Exact answers for the benchmark problems, computed without any LP or QP solver."""

from __future__ import annotations

import itertools

import numpy as np


def min_norm_by_active_sets(G, h, A, b):
    """Minimum of |x|^2 subject to G x <= h, A x = b, by enumerating active sets.

    For each subset S of the inequalities (with [A; G_S] of full row rank), the least-norm point of
    {A x = b, G_S x = h_S} is a candidate; the optimum is the feasible candidate whose multipliers
    for S are non-negative (the KKT point of a convex QP), i.e. the feasible candidate of least norm.
    Returns (objective, x), or None when no candidate is feasible.
    """
    best = None
    width = G.shape[1]
    for size in range(0, width - A.shape[0] + 1):
        for subset in itertools.combinations(range(len(h)), size):
            M = np.vstack([A, G[list(subset)]]) if subset else A
            if np.linalg.matrix_rank(M) < M.shape[0]:
                continue
            rhs = np.concatenate([b, h[list(subset)]])
            x = M.T @ np.linalg.solve(M @ M.T, rhs)
            scale = 1.0 + np.abs(x).max()
            if np.max(G @ x - h, initial=0.0) > 1e-10 * scale:
                continue
            value = float(x @ x)
            if best is None or value < best[0]:
                best = (value, x)
    return best
