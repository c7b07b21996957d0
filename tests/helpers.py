"""What the tests share: the paper's object, the one random-polygon generator, hypothesis
strategies built on it, an independent volume integral, a command-line runner, and the cases the
cross-checks against the oracles (``tests/oracles``) run on.

Test modules import from here, never from ``conftest`` (which holds only fixtures, the hypothesis
profiles and the Agg backend). ``tests/`` is on ``sys.path`` because pytest's default
("prepend") import mode inserts the directory of a test module that is not in a package.
``graspregion`` is imported only by the functions that need it, so that the oracles' self-tests
can use the polygon generator without it.
"""

from __future__ import annotations

import functools
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import oracles as o
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[1]
#: The paper's object (Fig. 4), counter-clockwise; the oracles' own copy, so there is one.
PAPER_VERTICES = o.PAPER_VERTICES
PAPER_FILE = ROOT / "examples" / "paper_quadrilateral.json"


# ------------------------------------------------------------------------------ random polygons
def random_polygon(
    rng, d, *, convex=False, radius=1.0, angles="sectors", jitter=(0.1, 0.9), radii=(0.35, 1.0), min_gap=0.05
):
    """``d`` random vertices about the origin, counter-clockwise: a simple polygon.

    Angles (drawn first):

    ``angles="sectors"`` (default)
        Vertex ``k`` at angle ``(k + U(jitter)) 2 pi / d``, one per sector: the polygon is
        star-shaped about the origin, hence simple, convex or not.
    ``angles="sorted"``
        ``d`` uniform angles in ``[0, 2 pi)``, sorted, drawn again until no two consecutive ones
        are closer than ``min_gap`` (``min_gap=0`` for no condition).

    Radii (drawn next): every vertex on the circle of ``radius`` when ``convex``, else at
    ``radius * U(radii)`` (a star, generally nonconvex).

    The defaults are the old ``random_star_polygon``; ``convex=True, angles="sorted"`` is the old
    ``random_convex_polygon``: seeded tests see exactly the polygons they saw before.
    """
    if angles == "sectors":
        theta = (np.arange(d) + rng.uniform(*jitter, d)) * 2 * np.pi / d
    elif angles == "sorted":
        theta = np.sort(rng.uniform(0, 2 * np.pi, d))
        while np.min(np.diff(np.append(theta, theta[0] + 2 * np.pi))) < min_gap:
            theta = np.sort(rng.uniform(0, 2 * np.pi, d))
    else:
        raise ValueError(f"angles must be 'sectors' or 'sorted', got {angles!r}")
    r = radius * (np.ones(d) if convex else rng.uniform(*radii, d))
    return np.column_stack([r * np.cos(theta), r * np.sin(theta)])


@st.composite
def simple_polygons(draw, min_vertices=3, max_vertices=9, convex=None):
    """Star-shaped polygons about the origin (always simple, :func:`random_polygon`), convex or
    not, either orientation, rotated, scaled and translated."""
    d = draw(st.integers(min_vertices, max_vertices))
    is_convex = draw(st.booleans()) if convex is None else convex
    seed = draw(st.integers(0, 2**32 - 1))
    points = random_polygon(np.random.default_rng(seed), d, convex=is_convex, jitter=(0.15, 0.85), radii=(0.3, 1.0))
    scale = draw(st.sampled_from([1e-3, 1.0, 7.5, 1e3]))
    rotation = draw(st.floats(0, 2 * np.pi))
    c, s = np.cos(rotation), np.sin(rotation)
    points = points @ np.array([[c, -s], [s, c]]).T * scale + draw(st.sampled_from([0.0, 3.0, -1e3])) * scale
    if draw(st.booleans()):
        points = points[::-1]
    return points


def friction_coefficients():
    return st.one_of(st.just(0.0), st.floats(0.0, 1.5), st.sampled_from([0.1, 0.5, 1.0]))


# ------------------------------------------------------------------------------ volume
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


# ------------------------------------------------------------------------------ command line
def run_cli(*args, **kwargs):
    """``python -m graspregion ARGS``, as a user would run it."""
    kwargs.setdefault("timeout", 300)
    return subprocess.run(
        [sys.executable, "-m", "graspregion", *map(str, args)], capture_output=True, text=True, **kwargs
    )


def assert_real_png(path):
    """A PNG file of a drawn figure: big enough, not blank, in several colours."""
    from matplotlib.image import imread

    data = Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    image = imread(path)
    assert image.ndim == 3 and image.shape[0] > 200 and image.shape[1] > 200
    pixels = image[..., :3].reshape(-1, 3)
    assert pixels.std() > 0.05  # not blank
    assert len(np.unique(np.round(pixels, 2), axis=0)) > 20  # drawn with several colours
    return image


def assert_exit_2(result, fragment):
    """Bad input: exit code 2 and one line ``error: ...`` containing ``fragment``, no traceback."""
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and fragment in lines[0], result.stderr
    assert "Traceback" not in result.stderr


# ------------------------------------------------------------------------------ oracle cases
#: Cross-checks of graspregion against the oracles (screening, span vectors, hyperplanes,
#: membership, volume, pieces, force cones and minimum-norm forces) run on these.
#:
#: Tolerances
#: * ``DELTA_REL = 1e-6`` (times ``max(L)``): placements closer than this to any oracle
#:   hyperplane ``g_j = 0`` or box face are excluded from strict membership comparisons (the
#:   region boundary lies in the union of those sets, so points farther away have unambiguous
#:   membership). Empirically the direct LP residual outside the region is >= ~0.015 * distance,
#:   far above the oracle's ``LP_TOL = 1e-9`` at distance ``DELTA``.
#: * Near-boundary probes sit at ``+-EPS_OFFSET_REL = 1e-4`` (times ``max(L)``, and 10x that)
#:   along segments bisected to the boundary.
#: * Sets of span vectors / force-cone directions / vertices are compared with max-abs
#:   tolerances 1e-9 / NNLS rtol 1e-7 / 1e-6 * (1 + max L).
ORACLE_CASES = {
    "paper-mu0.5-n2": (o.PAPER_VERTICES, 0.5, 2),
    "paper-mu0.5-n3": (o.PAPER_VERTICES, 0.5, 3),
    "paper-mu0.5-n4": (o.PAPER_VERTICES, 0.5, 4),
    "paper-mu0-n2": (o.PAPER_VERTICES, 0.0, 2),
    "paper-mu0-n3": (o.PAPER_VERTICES, 0.0, 3),
    "paper-mu1-n2": (o.PAPER_VERTICES, 1.0, 2),
    "paper-mu1-n3": (o.PAPER_VERTICES, 1.0, 3),
    "paperCW-mu0.5-n2": (o.PAPER_CW_VERTICES, 0.5, 2),
    "paperCW-mu0.5-n3": (o.PAPER_CW_VERTICES, 0.5, 3),
    "pentagon-mu0.3-n2": (o.CONVEX_PENTAGON, 0.3, 2),
    "pentagon-mu0.3-n3": (o.CONVEX_PENTAGON, 0.3, 3),
    "pentagon-mu0.3-n4": (o.CONVEX_PENTAGON, 0.3, 4),
    "hexagon-mu0.8-n2": (o.NONCONVEX_HEXAGON, 0.8, 2),
    "hexagon-mu0.8-n3": (o.NONCONVEX_HEXAGON, 0.8, 3),
    "hexagon-mu0.3-n4": (o.NONCONVEX_HEXAGON, 0.3, 4),
    "rectangle-mu0-n4": (o.RECTANGLE, 0.0, 4),
    "rectangle-mu0.2-n3": (o.RECTANGLE, 0.2, 3),
}
ORACLE_CASE_IDS = list(ORACLE_CASES)
DELTA_REL = 1e-6
EPS_OFFSET_REL = 1e-4
MAX_CANDIDATES = 4  # per case, for the expensive per-candidate checks
MAX_PIECES = 60  # per candidate, for the polytope-vertex comparison


def seed_of(*parts) -> int:
    return zlib.crc32(repr(parts).encode())


@functools.cache
def case_polygon(case):
    import graspregion as gr

    return gr.Polygon(np.asarray(ORACLE_CASES[case][0], dtype=float))


@functools.cache
def case_analysis(case):
    import graspregion as gr

    _, mu, n = ORACLE_CASES[case]
    return gr.analyze(case_polygon(case), n, mu)


def selected_candidates(case, k=MAX_CANDIDATES):
    cands = list(case_analysis(case).candidates)
    step = max(1, len(cands) // k)
    return cands[::step][:k]


@functools.cache
def case_oracle(case, edges):
    """Oracle span vectors, hyperplanes and lengths for an edge tuple."""
    V, mu, _ = ORACLE_CASES[case]
    H, A, b = o.oracle_hyperplanes(V, edges, mu)
    L = o.contact_setup(V, edges, mu)[2]
    return H, A, b, L


def robust_mask(case, edges, P):
    _, A, b, L = case_oracle(case, edges)
    return o.boundary_distance(P, A, b, L) > DELTA_REL * L.max()


def contains_many(region, P):
    got = np.asarray(region.contains(np.asarray(P, dtype=float)))
    assert got.shape == (len(P),)
    assert got.dtype == bool
    return got


def column_sets_equal(X, Y, tol):
    X = np.asarray(X, float)
    Y = np.asarray(Y, float)
    if X.shape != Y.shape:
        return False
    if X.shape[1] == 0:
        return True
    d = np.max(np.abs(X[:, :, None] - Y[:, None, :]), axis=0)
    return bool(np.all(d.min(axis=1) <= tol) and np.all(d.min(axis=0) <= tol))


def row_sets_equal(X, Y, tol):
    return column_sets_equal(np.atleast_2d(X).T, np.atleast_2d(Y).T, tol)


def mismatch_report(P, got, want, k=5):
    bad = np.flatnonzero(got != want)[:k]
    return "; ".join(f"l={P[i].round(6).tolist()} contains={got[i]} direct={want[i]}" for i in bad)


def deep_placements(case, edges, graspable, k, margin_rel=1e-2, seed=0):
    """Up to k placements whose label is `graspable`, at distance > margin from the boundary."""
    V, mu, _ = ORACLE_CASES[case]
    _, A, b, L = case_oracle(case, edges)
    rng = np.random.default_rng(seed_of(case, edges, graspable, seed))
    P = rng.uniform(size=(400, len(L))) * L
    far = o.boundary_distance(P, A, b, L) > margin_rel * L.max()
    lab = o.direct_graspable_batch(V, edges, P[far], mu)
    return P[far][lab == graspable][:k]


# ------------------------------------------------------------------------------ beyond cases
#: Force closure, quality, boxes and placement are checked on these (name, vertices, mu, edges):
#: the paper's object and the nonconvex hexagon, 2 and 3 fingers.
BEYOND_CASES = [
    ("paper-13", o.PAPER_VERTICES, 0.5, (1, 3)),
    ("paper-12-wedge", o.PAPER_VERTICES, 0.5, (1, 2)),
    ("paper-cw-13", o.PAPER_CW_VERTICES, 0.5, (0, 2)),
    ("hexagon-02", o.NONCONVEX_HEXAGON, 0.8, (0, 2)),
    ("hexagon-03", o.NONCONVEX_HEXAGON, 0.8, (0, 3)),
    ("paper-013", o.PAPER_VERTICES, 0.5, (0, 1, 3)),
    ("paper-123", o.PAPER_VERTICES, 0.5, (1, 2, 3)),
    ("hexagon-023", o.NONCONVEX_HEXAGON, 0.8, (0, 2, 3)),
    ("hexagon-135", o.NONCONVEX_HEXAGON, 0.8, (1, 3, 5)),
]
BEYOND_TWO = [case for case in BEYOND_CASES if len(case[3]) == 2]
BEYOND_THREE = [case for case in BEYOND_CASES if len(case[3]) == 3]


def case_id(case):
    return case[0]


def candidate_for(vertices, mu, edges):
    import graspregion as gr

    polygon = gr.Polygon(vertices)
    return polygon, gr.analyze(polygon, len(edges), mu).candidate(edges)


def sample_placements(vertices, edges, rng, count):
    """Uniform random placements in the edge-length box."""
    _, _, lengths, _, _ = o.contact_setup(vertices, edges, 0.0)
    return rng.uniform(0, 1, (count, len(edges))) * lengths


def sample_mixed(vertices, edges, mu, rng, count):
    """Half uniform in the box, half graspable (by the direct LP), for regions that fill little of it."""
    uniform = sample_placements(vertices, edges, rng, 40 * count)
    inside = uniform[o.direct_graspable_batch(vertices, edges, uniform, mu)]
    return np.vstack([uniform[: count - count // 2], inside[: count // 2]])


def centroid_and_size(vertices):
    v = np.asarray(vertices, dtype=float)
    return o.polygon_centroid(v), float(np.max(np.linalg.norm(v - v.mean(axis=0), axis=1)))


def clear_of_boundary(vertices, edges, mu, points, margin=1e-6):
    """Placements farther than ``margin`` from every oracle hyperplane and box face."""
    _, A, b = o.oracle_hyperplanes(vertices, edges, mu)
    return o.boundary_distance(points, A, b, o.contact_setup(vertices, edges, mu)[2]) > margin
