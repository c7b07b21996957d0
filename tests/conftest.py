import os

import matplotlib
import numpy as np
import pytest
from hypothesis import HealthCheck, settings

matplotlib.use("Agg")  # headless: tests draw figures without a display

# Hypothesis profiles: "ci" (default) keeps the suite quick; run "long" by hand with
# HYPOTHESIS_PROFILE=long pytest.
settings.register_profile(
    "ci", max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("long", max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

import graspregion as gr  # noqa: E402

PAPER_VERTICES = [(2.0, 7.0), (2.0, 2.0), (13.0, 2.0), (8.0, 7.0)]


@pytest.fixture
def paper():
    return gr.Polygon(PAPER_VERTICES)


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


def random_convex_polygon(rng, d, *, radius=1.0):
    """d vertices on a circle at random angles: convex, counter-clockwise."""
    angles = np.sort(rng.uniform(0, 2 * np.pi, d))
    while np.min(np.diff(np.append(angles, angles[0] + 2 * np.pi))) < 0.05:
        angles = np.sort(rng.uniform(0, 2 * np.pi, d))
    return radius * np.column_stack([np.cos(angles), np.sin(angles)])


def random_star_polygon(rng, d, *, radius=1.0):
    """A star-shaped, generally nonconvex polygon: random radii at evenly jittered angles."""
    angles = (np.arange(d) + rng.uniform(0.1, 0.9, d)) * 2 * np.pi / d
    radii = radius * rng.uniform(0.35, 1.0, d)
    return np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])


def integrated_volume(A, b, lengths, samples=4000):
    """Region volume by integrating, over a midpoint grid of the first n-1 coordinates, the exact
    length of the graspable interval along the last coordinate.

    Along a line l = (x, t), each g_j is affine in t, so {t : all g_j > 0} and {t : all g_j < 0}
    are intervals computed in closed form; the graspable length is L - both (clipped to [0, L]).
    """
    A = np.asarray(A, float)
    b = np.asarray(b, float)
    n = len(lengths)
    per_axis = samples if n == 2 else int(round(samples ** (1 / (n - 1) * 1.0)))
    axes = [(np.arange(per_axis) + 0.5) / per_axis * L for L in lengths[:-1]]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, n - 1)
    slope = A[-1]  # (J,)
    offset = grid @ A[:-1] + b  # (m, J)
    L = lengths[-1]

    def interval(sign):
        lo = np.zeros(len(grid))
        hi = np.full(len(grid), L)
        s = sign * slope
        c = sign * offset
        with np.errstate(divide="ignore", invalid="ignore"):
            root = -c / s
        for j in range(len(slope)):
            if s[j] > 0:
                lo = np.maximum(lo, root[:, j])
            elif s[j] < 0:
                hi = np.minimum(hi, root[:, j])
            else:
                dead = c[:, j] <= 0
                hi = np.where(dead, lo, hi)
        return np.clip(hi - lo, 0, None)

    length = L - interval(1.0) - interval(-1.0)
    cell = np.prod([Lk / per_axis for Lk in lengths[:-1]])
    return float(np.sum(length) * cell)
