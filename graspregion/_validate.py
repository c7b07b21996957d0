"""Argument checks shared by the public functions; each raises InvalidInput with a clear message."""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .exceptions import InvalidInput
from .polygon import Polygon
from .tolerances import LENGTH_RTOL, MU_MAX


def check_polygon(polygon: object) -> Polygon:
    if not isinstance(polygon, Polygon):
        raise InvalidInput(f"expected a graspregion.Polygon, got {type(polygon).__name__}")
    return polygon


def check_mu(mu: object) -> float:
    value = check_nonnegative("mu", mu)
    if value > MU_MAX:
        raise InvalidInput(
            f"mu = {value:g} is above {MU_MAX:g}: the friction cones are half-planes to within "
            f"{1 / MU_MAX:g} rad, and which forces balance would be decided by rounding"
        )
    return value


def check_fingers(fingers: object, polygon: Polygon) -> int:
    if isinstance(fingers, bool) or not isinstance(fingers, numbers.Integral):
        raise InvalidInput(f"fingers must be an integer, got {fingers!r}")
    count = int(fingers)
    if not 2 <= count <= polygon.num_edges:
        raise InvalidInput(f"fingers must be between 2 and the number of edges ({polygon.num_edges}), got {count}")
    return count


def check_edges(edges: object, polygon: Polygon) -> tuple[int, ...]:
    if isinstance(edges, (str, bytes)) or not isinstance(edges, Sequence | np.ndarray):
        raise InvalidInput(f"edges must be a sequence of edge indices, got {edges!r}")
    result = []
    for edge in edges:
        if isinstance(edge, bool) or not isinstance(edge, numbers.Integral):
            raise InvalidInput(f"edge indices must be integers, got {edge!r}")
        index = int(edge)
        if not 0 <= index < polygon.num_edges:
            raise InvalidInput(f"edge index {index} is out of range: the polygon has edges 0..{polygon.num_edges - 1}")
        result.append(index)
    if len(result) < 2:
        raise InvalidInput(f"a grasp needs at least 2 fingers, got edges {tuple(result)}")
    if len(set(result)) != len(result):
        raise InvalidInput(f"each finger must be on a different edge, got edges {tuple(result)}")
    return tuple(result)


def check_placement(placement: ArrayLike, edges: tuple[int, ...], polygon: Polygon) -> NDArray[np.float64]:
    """Validate one placement ``l`` on ``edges``; values within tolerance of an end are clipped."""
    try:
        values = np.array(placement, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInput(f"placement must be a sequence of numbers, got {placement!r}") from None
    if values.shape != (len(edges),):
        raise InvalidInput(f"placement must have {len(edges)} coordinates (one per finger), got shape {values.shape}")
    if not np.isfinite(values).all():
        raise InvalidInput(f"placement coordinates must be finite, got {values.tolist()}")
    lengths = polygon.edge_lengths[list(edges)]
    tol = LENGTH_RTOL * polygon.size
    outside = np.flatnonzero((values < -tol) | (values > lengths + tol))
    if outside.size:
        i = int(outside[0])
        raise InvalidInput(
            f"placement l[{i}] = {values[i]:g} is outside edge {edges[i]}, whose positions run from 0 to {lengths[i]:g}"
        )
    return np.clip(values, 0.0, lengths)


def check_wrench(wrench: ArrayLike) -> NDArray[np.float64]:
    try:
        values = np.array(wrench, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInput(f"wrench must be three numbers (fx, fy, torque), got {wrench!r}") from None
    if values.shape != (3,) or not np.isfinite(values).all():
        raise InvalidInput(f"wrench must be three finite numbers (fx, fy, torque), got {wrench!r}")
    return values


def check_gravity(gravity: object) -> NDArray[np.float64]:
    """The weight force ``(g_x, g_y)`` from a weight ``W >= 0`` (pointing down) or a 2-vector."""
    if isinstance(gravity, numbers.Real) and not isinstance(gravity, bool):
        weight = float(gravity)
        if not math.isfinite(weight) or weight < 0:
            raise InvalidInput(
                f"gravity must be a finite weight >= 0 (pointing down) or a force (gx, gy), got {gravity!r}"
            )
        return np.array([0.0, -weight])
    try:
        values = np.array(gravity, dtype=float)
    except (TypeError, ValueError):
        values = np.zeros(0)
    if values.shape != (2,) or not np.isfinite(values).all():
        raise InvalidInput(f"gravity must be a finite weight >= 0 (pointing down) or a force (gx, gy), got {gravity!r}")
    return values


def check_load(polygon: Polygon, wrench: ArrayLike, gravity: ArrayLike | None) -> NDArray[np.float64]:
    """The external wrench to hold against: ``wrench`` plus the object's weight when ``gravity`` is given."""
    load = check_wrench(wrench)
    if gravity is None:
        return load
    total = load + polygon.weight_wrench(gravity)
    if not np.isfinite(total).all():
        raise InvalidInput(f"the wrench {load.tolist()} plus the weight {gravity!r} is too large for a float")
    return total


def check_nonnegative(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidInput(f"{name} must be a real number, got {value!r}")
    result = float(value)
    if not math.isfinite(result) or result < 0:
        raise InvalidInput(f"{name} must be a finite number >= 0, got {value!r}")
    return result


def check_placement_array(placements: ArrayLike, fingers: int) -> NDArray[np.float64]:
    """One ``(n,)`` placement or ``(m, n)`` placements as finite floats (not checked against the box)."""
    try:
        values = np.array(placements, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise InvalidInput(f"placements must be numbers, of shape ({fingers},) or (m, {fingers})") from None
    if values.ndim not in (1, 2) or values.shape[-1] != fingers:
        raise InvalidInput(f"placements must have shape ({fingers},) or (m, {fingers}), got {values.shape}")
    if not np.isfinite(values).all():
        bad = np.argwhere(~np.isfinite(values.reshape(-1, fingers)))[0]
        raise InvalidInput(f"placement {int(bad[0])} has a coordinate that is not a finite number")
    return values


def check_positive(name: str, value: object) -> float:
    result = check_nonnegative(name, value)
    if result <= 0:
        raise InvalidInput(f"{name} must be a finite number > 0, got {value!r}")
    return result
