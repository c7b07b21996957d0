"""The direct contact-force LP at a placement, shared by the benchmarks."""

from __future__ import annotations

import numpy as np

import graspregion as gr


def contact_rows(polygon: gr.Polygon, edges: tuple[int, ...], l: np.ndarray, mu: float) -> np.ndarray:
    """The ``(3, 2n)`` rows of force and torque balance over ``k`` (torque divided by the size).

    Row 0 and 1: ``E1 k`` (eq. 4); row 2: the moment of ``E2 k`` about the origin at placement
    ``l`` (eq. 3), over the object's size.
    """
    E1 = polygon.contacts(edges, mu).friction_matrix
    points = polygon.contact_points(edges, l)
    directions = E1.T.reshape(-1, 2, 2)
    moment = points[:, None, 0] * directions[:, :, 1] - points[:, None, 1] * directions[:, :, 0]
    return np.vstack([E1, moment.reshape(1, -1) / polygon.size])


def margin_lp(rows: np.ndarray) -> dict[str, np.ndarray]:
    """``min s  s.t.  -s <= rows k <= s,  k >= 0,  1'k = 1`` over ``x = (k, s)``, as LP data."""
    m = rows.shape[1]
    ones = np.ones((len(rows), 1))
    A_ub = np.block([[rows, -ones], [-rows, -ones], [-np.eye(m), np.zeros((m, 1))]])
    c = np.zeros(m + 1)
    c[-1] = 1.0
    A_eq = np.concatenate([np.ones(m), [0.0]])[None, :]
    return {"c": c, "A_ub": A_ub, "b_ub": np.zeros(len(A_ub)), "A_eq": A_eq, "b_eq": np.ones(1)}
