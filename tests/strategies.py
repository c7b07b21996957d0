"""Hypothesis strategies for random simple polygons, in both orientations."""

import numpy as np
from hypothesis import strategies as st


@st.composite
def simple_polygons(draw, min_vertices=3, max_vertices=9, convex=None):
    """Star-shaped polygons about the origin (always simple), convex or not, either orientation,
    rotated, scaled and translated."""
    d = draw(st.integers(min_vertices, max_vertices))
    is_convex = draw(st.booleans()) if convex is None else convex
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    angles = (np.arange(d) + rng.uniform(0.15, 0.85, d)) * 2 * np.pi / d
    radii = np.ones(d) if is_convex else rng.uniform(0.3, 1.0, d)
    points = np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])
    scale = draw(st.sampled_from([1e-3, 1.0, 7.5, 1e3]))
    rotation = draw(st.floats(0, 2 * np.pi))
    c, s = np.cos(rotation), np.sin(rotation)
    points = points @ np.array([[c, -s], [s, c]]).T * scale + draw(st.sampled_from([0.0, 3.0, -1e3])) * scale
    if draw(st.booleans()):
        points = points[::-1]
    return points


def friction_coefficients():
    return st.one_of(st.just(0.0), st.floats(0.0, 1.5), st.sampled_from([0.1, 0.5, 1.0]))
