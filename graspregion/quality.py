"""Grasp quality over many placements (beyond the paper).

Measures
--------
``"epsilon-l1"``
    Ferrari-Canny epsilon with the L1 bound: the radius of the largest ball about the origin of
    wrench space inside the convex hull of the primitive wrenches (:mod:`graspregion.closure`),
    i.e. the smallest disturbance wrench, in every direction, that fingers whose normal forces sum
    to 1 can resist.
``"epsilon-linf"``
    Ferrari-Canny epsilon with the L-infinity bound: the same radius for the Minkowski sum of the
    fingers' wrench sets ``conv{0, w_i1, w_i2}``, i.e. each finger's normal force at most 1.
``"min-force"``
    The magnitude ``|F|`` of the minimum-norm forces that hold the object against ``wrench`` with
    every normal force at least ``min_normal`` (:func:`graspregion.min_norm_forces`); ``inf``
    where none do. Smaller is better.

Wrenches are ``(f_x, f_y, torque / rho)``: torques about the object's centroid (its centre of
mass) divided by the characteristic length ``rho`` (``torque_scale``, default the object's size,
:attr:`Polygon.size`), so that a unit of torque weighs like a unit of force applied at distance
``rho``. Forces are scaled to unit normal components. The epsilons are 0 where the grasp is not in force closure.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull, QhullError

from . import _validate
from ._deprecation import renamed_keywords
from .exceptions import InvalidInput
from .forces import min_norm_forces_batch
from .polygon import Polygon

if TYPE_CHECKING:
    from .analysis import Candidate

__all__ = ["QUALITY_MEASURES", "epsilon", "grasp_quality"]

QUALITY_MEASURES = ("epsilon-l1", "epsilon-linf", "min-force")


def epsilon(wrenches: NDArray[np.float64], bound: str = "l1") -> float:
    """Radius of the largest origin-centred ball inside a grasp wrench set.

    Parameters
    ----------
    wrenches
        ``(3, 2n)`` primitive wrenches, two per finger (columns ``2 i``, ``2 i + 1``).
    bound
        ``"l1"``: the set is the convex hull of the primitive wrenches. ``"linf"``: the
        Minkowski sum of each finger's ``conv{0, w_i1, w_i2}``.

    Returns
    -------
    The radius, or 0 when the origin is not strictly inside the set.
    """
    columns = np.asarray(wrenches, dtype=float).T
    if bound == "l1":
        points = columns
    elif bound == "linf":
        fingers = [np.vstack([np.zeros(3), columns[2 * i], columns[2 * i + 1]]) for i in range(len(columns) // 2)]
        points = np.array([np.sum(choice, axis=0) for choice in itertools.product(*fingers)])
    else:
        raise InvalidInput(f"bound must be 'l1' or 'linf', got {bound!r}")
    try:
        hull = ConvexHull(points)
    except QhullError:  # the points lie in a plane: no ball fits
        return 0.0
    # Facet planes are normal . x + offset <= 0 inside, with unit normals: -offset is the
    # distance from the origin, positive for every facet exactly when the origin is inside.
    return max(0.0, float(np.min(-hull.equations[:, -1])))


@renamed_keywords(solver="qp_solver")
def grasp_quality(
    polygon: Polygon,
    edges: Sequence[int],
    placements: ArrayLike,
    mu: float,
    *,
    measure: str = "epsilon-l1",
    wrench: ArrayLike = (0.0, 0.0, 0.0),
    gravity: ArrayLike | None = None,
    min_normal: float = 1.0,
    torque_scale: float | None = None,
    qp_solver: str | None = None,
    lp_solver: str | None = None,
) -> NDArray[np.float64]:
    """A quality measure at each placement (see the module docstring).

    Parameters
    ----------
    polygon, edges, mu
        As for :func:`graspregion.force_cone`.
    placements
        ``(m, n)`` placements (or one ``(n,)``); an empty ``(0, n)`` array gives an empty result.
    measure
        ``"epsilon-l1"`` (default), ``"epsilon-linf"`` or ``"min-force"``.
    wrench, gravity, min_normal, qp_solver, lp_solver
        For ``"min-force"``, as for :func:`graspregion.min_norm_forces`.
    torque_scale
        ``rho`` for the epsilons; default :attr:`Polygon.size`.

    Returns
    -------
    ``(m,)`` values (a 1-element array for one placement).
    """
    from .analysis import Candidate

    _validate.check_polygon(polygon)
    edge_tuple = _validate.check_edges(edges, polygon)
    friction = _validate.check_mu(mu)
    if measure not in QUALITY_MEASURES:
        raise InvalidInput(f"measure must be one of {', '.join(QUALITY_MEASURES)}; got {measure!r}")
    if np.size(placements) == 0:
        return np.zeros(0)
    rows = np.atleast_2d(_validate.check_placement_array(placements, len(edge_tuple)))
    rows = np.array([_validate.check_placement(row, edge_tuple, polygon) for row in rows]).reshape(rows.shape)
    if measure == "min-force":
        batch = min_norm_forces_batch(
            polygon,
            edge_tuple,
            rows,
            friction,
            wrench=wrench,
            gravity=gravity,
            min_normal=min_normal,
            qp_solver=qp_solver,
            lp_solver=lp_solver,
        )
        largest = np.nanmax(np.abs(batch.forces.reshape(len(rows), -1)), axis=1, initial=0.0)
        safe = np.where(largest > 0, largest, 1.0)  # |F| without overflow at any magnitude
        magnitudes = safe * np.linalg.norm(batch.forces.reshape(len(rows), -1) / safe[:, None], axis=1)
        return np.where(batch.held, magnitudes, np.inf)
    rho = polygon.size if torque_scale is None else _validate.check_positive("torque_scale", torque_scale)
    return epsilons(Candidate(polygon, edge_tuple, friction), rows, "l1" if measure == "epsilon-l1" else "linf", rho)


def epsilons(candidate: Candidate, placements: NDArray[np.float64], bound: str, rho: float) -> NDArray[np.float64]:
    """:func:`epsilon` at each of ``(m, n)`` placements (0 outside force closure), unvalidated."""
    values = np.zeros(len(placements))
    if not len(placements):
        return values
    closed = np.flatnonzero(candidate.force_closure(placements))
    if len(closed):
        wrenches = candidate.contacts.primitive_wrenches(placements[closed], torque_scale=rho)
        values[closed] = [epsilon(w, bound) for w in wrenches]
    return values
