"""Step 1: edge-candidate screening by force equilibrium (paper Section 3, eq. 4-6).

A combination of edges can only hold the object if its fingers' forces can balance:
``E1 k = 0`` with ``k >= 0`` and ``k != 0`` (eq. 4). Normalising ``1' k = 1`` makes that an LP
feasibility problem per combination.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from . import _validate
from .polygon import Polygon
from .solvers import solve_lp
from .tolerances import SCREEN_TOL

__all__ = ["friction_matrix", "screen", "equilibrium_margin"]


def friction_matrix(polygon: Polygon, edges: Sequence[int], mu: float) -> NDArray[np.float64]:
    """``E1 = [e_11 e_12 e_21 e_22 ... e_n1 e_n2]`` (eq. 5), a ``(2, 2n)`` array.

    Column ``2 i + c`` is friction-cone edge ``c`` of the finger on ``edges[i]``.
    """
    cones = polygon.friction_edges(mu)[list(edges)]
    return cones.reshape(-1, 2).T


def equilibrium_margin(E1: NDArray[np.float64], *, solver: str | None = None) -> float:
    """Infinity-norm distance from the origin to the convex hull of the columns of ``E1``.

    It is the optimum of the LP ``min s  s.t.  -s <= E1 k <= s,  k >= 0,  1' k = 1``, which is
    always feasible; force equilibrium (eq. 4) holds exactly when it is zero.
    """
    m = E1.shape[1]
    ones = np.ones((2, 1))
    A_ub = np.block([[E1, -ones], [-E1, -ones], [-np.eye(m), np.zeros((m, 1))]])
    b_ub = np.zeros(4 + m)
    A_eq = np.concatenate([np.ones(m), [0.0]])[None, :]
    c = np.zeros(m + 1)
    c[-1] = 1.0
    # The optimum is >= 0 by construction; a backend may land a rounding error below it.
    return max(0.0, solve_lp(c, A_ub, b_ub, A_eq, np.ones(1), solver=solver).objective)


def screen(polygon: Polygon, fingers: int, mu: float, *, solver: str | None = None) -> list[tuple[int, ...]]:
    """Edge combinations whose fingers can balance forces (eq. 4).

    One LP per combination of ``fingers`` distinct edges: the combination passes when
    ``E1 k = 0, k >= 0, 1' k = 1`` is feasible, decided as :func:`equilibrium_margin`
    ``<= SCREEN_TOL`` (:mod:`graspregion.tolerances`). This is necessary for a grasp, not
    sufficient: moment equilibrium is left to the region (Section 4).

    Parameters
    ----------
    polygon
        The object.
    fingers
        Number of fingers ``n``, ``2 <= n <= d``.
    mu
        Coulomb friction coefficient, ``>= 0``.
    solver
        cvxpy LP solver name (lower case); default ``"clarabel"``.

    Returns
    -------
    Sorted list of edge tuples, each with increasing indices.

    Raises
    ------
    GraspRegionError
        For a bad finger count, mu or solver name.
    """
    _validate.check_polygon(polygon)
    count = _validate.check_fingers(fingers, polygon)
    friction = _validate.check_mu(mu)
    return [
        edges
        for edges in itertools.combinations(range(polygon.num_edges), count)
        if equilibrium_margin(friction_matrix(polygon, edges, friction), solver=solver) <= SCREEN_TOL
    ]
