"""Small numerical helpers shared by the maths modules."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def cross2(u: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Planar cross product ``u_x v_y - u_y v_x`` over the last axis."""
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
