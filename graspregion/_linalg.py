"""Small numerical helpers shared by the maths modules."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def cross2(u: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Planar cross product ``u_x v_y - u_y v_x`` over the last axis."""
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


# numpy reduces a short last axis element by element, several times slower than einsum's sums
# or than a loop of whole-column minima: these are for the (many, few) arrays of batched work.
def last_sums(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """Sums over the last axis."""
    return np.einsum("...k->...", x)


def last_counts(mask: NDArray[np.bool_]) -> NDArray[np.intp]:
    """Number of true entries along the last axis."""
    return np.einsum("...k->...", mask.view(np.uint8), dtype=np.intp)


def last_min(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """Minimum over the last (non-empty) axis."""
    out = x[..., 0].copy()
    for k in range(1, x.shape[-1]):
        np.minimum(out, x[..., k], out=out)
    return out


def last_max(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """Maximum over the last (non-empty) axis."""
    out = x[..., 0].copy()
    for k in range(1, x.shape[-1]):
        np.maximum(out, x[..., k], out=out)
    return out
