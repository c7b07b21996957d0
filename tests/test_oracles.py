"""Self-tests of the reference oracles (tests/oracles), without graspregion.

Expected values are derived by hand / in closed form, mostly for the paper's object
``(2,7), (2,2), (13,2), (8,7)`` with mu = 0.5 (0-based edges: 0 left, 1 bottom, 2 slanted, 3 top).
Two-finger grasps with contacts ``r1, r2`` are in equilibrium iff the common force line is
``r2 - r1`` and it lies in cone 1 and in minus cone 2; this gives the closed-form regions below.

For force closure and quality, the unit square ``(0,0), (1,0), (1,1), (0,1)`` (counter-clockwise):
edge 0 is the bottom (t = (1, 0), n = (0, 1)), edge 2 the top, running from (1, 1) to (0, 1)
(t = (-1, 0), n = (0, -1)). A bottom finger at ``l0 = x`` and a top finger at ``l2 = 1 - x`` are
directly opposed.
"""

import ast
import itertools
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import oracles as o
import pytest
from helpers import random_polygon
from oracles.equilibrium import _scaled_wrench_matrices
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

V = o.PAPER_VERTICES
MU = 0.5
SQ2 = math.sqrt(2.0)
SQ5 = math.sqrt(5.0)


def test_the_oracles_never_import_graspregion():
    modules = sorted(p.stem for p in (Path(o.__file__).parent).glob("*.py") if p.stem != "__init__")
    assert {"geometry", "equilibrium", "cones", "polytopes", "forces", "closure", "quality", "grids"} <= set(modules)
    code = (
        "import importlib, sys\n"
        f"for name in {modules!r}:\n    importlib.import_module('oracles.' + name)\n"
        "from helpers import random_polygon\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'graspregion'))"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=Path(o.__file__).parents[1]
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"
    for path in Path(o.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                assert not any(alias.name.split(".")[0] == "graspregion" for alias in node.names), path.name
            if isinstance(node, ast.ImportFrom):
                assert (node.module or "").split(".")[0] != "graspregion", path.name


# ===========================================================================
# Equilibrium, screening, span vectors, hyperplanes, polytopes, volumes and forces
# ===========================================================================


def point_in_polygon(p, verts) -> bool:
    """Even-odd ray casting."""
    x, y = p
    inside = False
    vv = np.asarray(verts, dtype=float)
    for (x1, y1), (x2, y2) in zip(vv, np.roll(vv, -1, axis=0), strict=False):
        if (y1 > y) != (y2 > y):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            if xc > x:
                inside = not inside
    return inside


def closed_form_13(P, slack=0.0):
    """Edges (1, 3): |6 - l0 - l1| <= 2.5  <=>  3.5 <= l0 + l1 <= 8.5."""
    s = P[:, 0] + P[:, 1]
    return (s >= 3.5 - slack) & (s <= 8.5 + slack)


def closed_form_12(P, slack=0.0):
    """Edges (1, 2), the 45-degree wedge at v2 = (13, 2).

    With u = 11 - l0 (distance of finger 0 from v2) and a = l1 / sqrt2, the
    line r2 - r1 = (u - a, a) must have slope in [tan 63.43, tan 71.57] =
    [2, 3] (cone of the bottom edge intersected with minus cone of the
    slanted edge), i.e. (4/3) a <= u <= (3/2) a.
    """
    u = 11.0 - P[:, 0]
    a = P[:, 1] / SQ2
    return (u >= 4.0 / 3.0 * a - slack) & (u <= 1.5 * a + slack)


def closed_form_02(P, slack=0.0):
    """Edges (0, 2): r2 - r0 = (11 - a, a - 5 + l0), a = l1 / sqrt2.

    Slope must be in [tan 18.43, tan 26.57] = [1/3, 1/2] (dx > 0 always).
    """
    a = P[:, 1] / SQ2
    dx, dy = 11.0 - a, a - 5.0 + P[:, 0]
    return (dy >= dx / 3.0 - slack) & (dy <= dx / 2.0 + slack)


def box_samples(L, m, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(size=(m, len(L))) * np.asarray(L)


def lengths(verts, edges):
    return o.contact_setup(verts, edges, 0.0)[2]


def test_paper_geometry_matches_printed_values():
    _, t, L, n = o.edge_geometry(V)
    np.testing.assert_allclose(t, [[0, -1], [1, 0], [-0.707, 0.707], [-1, 0]], atol=1e-3)
    np.testing.assert_allclose(L, [5, 11, 7.071, 6], atol=1e-3)
    np.testing.assert_allclose(n, [[1, 0], [0, 1], [-SQ2 / 2, -SQ2 / 2], [0, -1]], atol=1e-12)
    printed = [
        [0.894, -0.447],
        [0.894, 0.447],
        [0.447, 0.894],
        [-0.447, 0.894],
        [-0.949, -0.316],
        [-0.316, -0.949],
        [-0.447, -0.894],
        [0.447, -0.894],
    ]
    np.testing.assert_allclose(o.force_matrix_E1(V, (0, 1, 2, 3), MU).T, printed, atol=1e-3)
    assert o.signed_area(V) == pytest.approx(42.5)
    assert o.signed_area(o.PAPER_CW_VERTICES) == pytest.approx(-42.5)


@pytest.mark.parametrize(
    "verts", [o.PAPER_VERTICES, o.PAPER_CW_VERTICES, o.CONVEX_PENTAGON, o.NONCONVEX_HEXAGON, o.RECTANGLE]
)
def test_normals_point_inward(verts):
    start, t, L, n = o.edge_geometry(verts)
    mid = start + 0.5 * L[:, None] * t
    assert all(point_in_polygon(m + 1e-3 * nn, verts) for m, nn in zip(mid, n, strict=False))
    assert not any(point_in_polygon(m - 1e-3 * nn, verts) for m, nn in zip(mid, n, strict=False))


def test_centroid_and_gravity_wrench():
    np.testing.assert_allclose(o.polygon_centroid(o.RECTANGLE), [3.0, 2.0])
    # trapezoid: centroid height above y=2 is h (b + 2a) / (3 (a + b)), a=6 top, b=11 bottom
    c = o.polygon_centroid(V)
    assert c[1] == pytest.approx(2 + 5 * (11 + 12) / (3 * 17))
    assert o.polygon_centroid(o.PAPER_CW_VERTICES) == pytest.approx(c)
    assert o.gravity_wrench(V) == pytest.approx((0.0, -1.0, -c[0]))


@pytest.mark.parametrize("edges, rule", [((1, 3), closed_form_13), ((1, 2), closed_form_12), ((0, 2), closed_form_02)])
def test_direct_graspable_matches_two_finger_closed_forms(edges, rule):
    L = lengths(V, edges)
    P = box_samples(L, 600, seed=11)
    if edges != (1, 3):  # concentrate samples near the thin regions as well
        P = np.vstack([P, box_samples(L, 400, 12) * [0.3, 1.0] + [L[0] * 0.7, 0.0]])
    eps = 1e-6
    robust = rule(P, eps) == rule(P, -eps)
    got = o.direct_graspable_batch(V, edges, P, MU)
    want = rule(P)
    assert robust.sum() > 0.95 * len(P)
    assert want[robust].sum() > 20 and (~want[robust]).sum() > 20
    np.testing.assert_array_equal(got[robust], want[robust])


def test_direct_graspable_boundary_points_of_edges_1_3():
    # the region is closed: points exactly on l0 + l1 = 3.5 / 8.5 are graspable
    for p in [(1.5, 2.0), (8.5, 0.0), (2.5, 6.0), (0.0, 3.5), (3.5, 0.0), (4.0, 4.5)]:
        assert o.direct_graspable(V, (1, 3), p, MU)
    for p in [(1.5, 2.0 - 1e-4), (8.5 + 1e-4, 0.0), (4.0, 4.5 + 1e-4), (0.0, 3.4)]:
        assert not o.direct_graspable(V, (1, 3), p, MU)
    # outside the box
    assert not o.direct_graspable(V, (1, 3), (-0.01, 5.0), MU)
    assert not o.direct_graspable(V, (1, 3), (5.0, 6.01), MU)


def test_paper_lb_not_graspable_and_la_graspable():
    edges = (0, 1, 3)
    assert not o.direct_graspable(V, edges, (1.0, 8.0, 5.0), MU)
    assert o.direct_residual(V, edges, [(1.0, 8.0, 5.0)], MU)[0] > 1e-3
    assert o.direct_graspable(V, edges, (2.016, 6.191, 1.300), MU)
    # l_b: every boundary function has the same (positive) sign
    _, A, b = o.oracle_hyperplanes(V, edges, MU)
    assert np.all(np.array([1.0, 8.0, 5.0]) @ A + b > 0)


def test_wedge_pair_is_physically_graspable():
    """Paper claims only edges 1-3 and 2-4 (ours (0,2), (1,3)) pass screening.

    Edges 1 and 2 (paper 2-3) form a 45-degree wedge at (13, 2); the friction
    angle atan(0.5) = 26.57 deg exceeds 45/2 deg, so the wedge can be
    pinched: contacts at equal distance 4 from the apex give a force line at
    22.5 deg from both normals.
    """
    l = (11.0 - 4.0, 4.0)
    assert o.direct_graspable(V, (1, 2), l, MU)
    r = o.contact_points(V, (1, 2), l)
    d = (r[1] - r[0]) / np.linalg.norm(r[1] - r[0])
    n = o.edge_geometry(V)[3]
    assert math.degrees(math.acos(d @ n[1])) == pytest.approx(22.5)
    assert math.degrees(math.acos(-d @ n[2])) == pytest.approx(22.5)


def test_direct_screen_paper_object():
    assert o.direct_screen(V, 2, MU) == [(0, 2), (1, 2), (1, 3)]
    assert o.direct_screen(V, 3, MU) == [(0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)]
    assert o.direct_screen(V, 4, MU) == [(0, 1, 2, 3)]
    # mu = 0: only the parallel opposite edges 1 and 3 balance
    assert o.direct_screen(V, 2, 0.0) == [(1, 3)]
    # mu = 1: friction angle 45 deg; the 90-degree corners (0,1), (0,3) balance exactly
    assert o.direct_screen(V, 2, 1.0) == [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3)]


def test_origin_in_hull_of_directions():
    ang = np.radians([0.0, 100.0, 200.0])
    assert o.origin_in_hull_of_directions(np.column_stack([np.cos(ang), np.sin(ang)]))
    ang = np.radians([0.0, 90.0, 179.0])
    assert not o.origin_in_hull_of_directions(np.column_stack([np.cos(ang), np.sin(ang)]))
    assert o.origin_in_hull_of_directions(np.array([[0.0, 1.0], [0.0, -1.0]]))
    assert not o.origin_in_hull_of_directions(np.array([[0.0, 1.0], [0.0, 1.0]]))


def _random_polygon_off_the_origin(rng, d):
    return random_polygon(rng, d, angles="sorted", min_gap=0.0, radii=(2.0, 5.0)) + rng.uniform(-3, 3, 2)


def test_direct_screen_agrees_with_lp():
    rng = np.random.default_rng(5)
    compared = 0
    for _ in range(12):
        verts = _random_polygon_off_the_origin(rng, int(rng.integers(4, 7)))
        mu = float(rng.uniform(0.05, 1.0))
        for n in (2, 3):
            screened = set(o.direct_screen(verts, n, mu))
            for comb in itertools.combinations(range(len(verts)), n):
                E1 = o.force_matrix_E1(verts, comb, mu)
                ang = np.sort(np.mod(np.arctan2(E1[1], E1[0]), 2 * np.pi))
                gap = np.diff(np.concatenate([ang, [ang[0] + 2 * np.pi]])).max()
                if abs(gap - np.pi) < 1e-6:
                    continue  # numerically borderline; decided by tolerance
                res = linprog(
                    np.zeros(2 * n),
                    A_eq=np.vstack([E1, np.ones(2 * n)]),
                    b_eq=[0, 0, 1],
                    bounds=(0, None),
                    method="highs",
                )
                assert (res.status == 0) == (comb in screened)
                compared += 1
    assert compared > 150


def _as_column_set_equal(X, Y, tol):
    if X.shape != Y.shape:
        return False
    return all(np.min(np.max(np.abs(Y - x[:, None]), axis=0)) <= tol for x in X.T) and all(
        np.min(np.max(np.abs(X - y[:, None]), axis=0)) <= tol for y in Y.T
    )


def test_span_vectors_paper_two_and_three_fingers():
    H13 = o.brute_force_span_vectors(o.force_matrix_E1(V, (1, 3), MU))
    assert _as_column_set_equal(H13, np.array([[0, 1], [1, 0], [0, 1], [1, 0]], float), 1e-12)
    H = o.brute_force_span_vectors(o.force_matrix_E1(V, (0, 1, 3), MU))
    # exact: e12 = (2,1)/sqrt5, e22 = (-1,2)/sqrt5, e41 = (-1,-2)/sqrt5, ...
    exact = np.array([[0, 0, 0, 1, 0, 1], [0, 0, 1, 0, 1, 0], [0, 0.8, 0, 0.6, 1, 0], [0.8, 0, 0, 1, 0.6, 0]], float).T
    assert _as_column_set_equal(H, exact, 1e-12)
    # the paper's printed eq. (29), columns rescaled to max entry 1
    printed = np.array([[0, 0, 0, 1.333], [0, 0, 0.8, 0], [0, 1, 0, 0], [1, 0, 0.6, 1.667], [0, 1, 1, 1], [1, 0, 0, 0]])
    assert _as_column_set_equal(H, printed / printed.max(axis=0), 2e-3)


def test_span_vectors_mu_zero_duplicates():
    # mu = 0: e_i1 = e_i2 = n_i; the 4 extreme rays pair either copy of n_1 with either copy of n_3
    H = o.brute_force_span_vectors(o.force_matrix_E1(V, (1, 3), 0.0))
    want = np.array([[1, 0, 1, 0], [1, 0, 0, 1], [0, 1, 1, 0], [0, 1, 0, 1]], float).T
    assert _as_column_set_equal(H, want, 1e-12)


@pytest.mark.parametrize(
    "verts, mu, n",
    [
        (o.PAPER_VERTICES, 0.5, 3),
        (o.PAPER_VERTICES, 0.5, 4),
        (o.CONVEX_PENTAGON, 0.3, 3),
        (o.NONCONVEX_HEXAGON, 0.8, 4),
        (o.RECTANGLE, 0.0, 4),
    ],
)
def test_span_vectors_are_extreme_and_complete(verts, mu, n):
    rng = np.random.default_rng(3)
    for comb in o.direct_screen(verts, n, mu)[:4]:
        E1 = o.force_matrix_E1(verts, comb, mu)
        H = o.brute_force_span_vectors(E1)
        assert H.shape[1] >= 1
        np.testing.assert_allclose(E1 @ H, 0, atol=1e-12)
        assert H.min() >= 0 and np.allclose(H.max(axis=0), 1.0)
        for h in H.T:  # extreme: the support columns have a 1-dimensional null space
            S = h > 1e-12
            assert np.linalg.matrix_rank(E1[:, S]) == S.sum() - 1
        Hs = H / H.sum(axis=0)
        for _ in range(10):  # complete: LP optimum over the slice is attained at a column
            c = rng.normal(size=2 * n)
            res = linprog(c, A_eq=np.vstack([E1, np.ones(2 * n)]), b_eq=[0, 0, 1], bounds=(0, None), method="highs")
            assert res.status == 0
            assert res.fun == pytest.approx(np.min(c @ Hs), abs=1e-9)


def test_hyperplanes_match_paper_eq_33_to_39():
    H, A, b = o.oracle_hyperplanes(V, (0, 1, 3), MU)
    printed = np.array(
        [
            [0, 0.894, 0.894, -7.602],
            [0, 0.894, 0.894, -3.130],
            [0.716, 0.537, 0.894, -6.708],
            [1.192, 1.491, 0.894, -9.091],
        ]
    )
    mine = np.vstack([A, b[None, :]]).T
    mine = mine * (0.894 / mine[:, 2])[:, None]  # positive rescaling
    assert _as_column_set_equal(mine.T, printed.T, 3e-3)
    # exact forms: sqrt5 g = 1.6 l1 + 1.2 l2 + 2 l4 - 15 for h3 = (0, .8, 0, .6, 1, 0) and
    # sqrt5 g = 1.6 l1 + 2 l2 + 1.2 l4 - 12.2 for h4 = (.8, 0, 0, 1, .6, 0)
    # (= 0.6 * (8/3, 10/3, 2, -61/3): the paper's 9.091 and 1.192 are rounded from 9.0927, 1.1926)
    for h, coef in [(H3, [1.6, 1.2, 2.0, -15.0]), (H4, [1.6, 2.0, 1.2, -12.2])]:
        j = int(np.argmin(np.max(np.abs(H - np.asarray(h)[:, None]), axis=0)))
        np.testing.assert_allclose(np.append(A[:, j], b[j]) * SQ5, coef, atol=1e-12)
    _, A2, b2 = o.oracle_hyperplanes(V, (1, 3), MU)
    np.testing.assert_allclose(np.sort(-b2 / A2[0]), [3.5, 8.5], rtol=1e-12)
    np.testing.assert_allclose(A2[0], A2[1], rtol=1e-12)


CRITERION_CASES = [
    (o.PAPER_VERTICES, 0.5, 2),
    (o.PAPER_VERTICES, 0.5, 3),
    (o.PAPER_VERTICES, 0.5, 4),
    (o.PAPER_CW_VERTICES, 0.5, 3),
    (o.CONVEX_PENTAGON, 0.3, 3),
    (o.NONCONVEX_HEXAGON, 0.8, 2),
    (o.NONCONVEX_HEXAGON, 0.8, 4),
    (o.RECTANGLE, 0.0, 4),
]


@pytest.mark.parametrize("verts, mu, n", CRITERION_CASES)
def test_hyperplane_criterion_equals_direct_lp(verts, mu, n):
    """The sign criterion (basis of exact_volume_reference and of the boundary
    exclusion in the crosschecks) agrees with the direct LP."""
    both = 0
    for i, comb in enumerate(o.direct_screen(verts, n, mu)[:5]):
        _, A, b = o.oracle_hyperplanes(verts, comb, mu)
        L = lengths(verts, comb)
        P = box_samples(L, 300, seed=100 + i)
        keep = o.boundary_distance(P, A, b, L) > 1e-6 * L.max()
        got = o.direct_graspable_batch(verts, comb, P[keep], mu)
        np.testing.assert_array_equal(got, o.hyperplane_criterion(P[keep], A, b))
        both += got.any() and not got.all()
    assert both >= 1


def test_non_candidate_is_never_graspable():
    P = box_samples(lengths(V, (0, 1)), 200, seed=4)
    assert not o.direct_graspable_batch(V, (0, 1), P, MU).any()
    assert o.brute_force_span_vectors(o.force_matrix_E1(V, (0, 1), MU)).shape == (4, 0)


def test_exact_volumes_closed_form():
    # (1,3): box 66 minus triangle l0+l1<3.5 (6.125) minus the part l0+l1>8.5 (33)
    assert o.exact_volume_reference(V, (1, 3), MU) == pytest.approx(66 - 6.125 - 33, rel=1e-12)
    # paper eq. (35) pentagon (8.5,0),(2.5,6),(0,6),(0,3.5),(3.5,0) has that area too
    assert o.exact_volume_reference(V, (1, 3), MU) == pytest.approx(26.875)
    # (1,2): int_0^{L} (3/2 - 4/3) a dl1 with a = l1/sqrt2, L = 5 sqrt2
    assert o.exact_volume_reference(V, (1, 2), MU) == pytest.approx(25 / (6 * SQ2), rel=1e-10)
    # (0,2): sqrt2 * [int_{11/4}^{11/3} (4a-11)/3 da + int_{11/3}^{5} (11-a)/6 da] = sqrt2 * 49/24
    assert o.exact_volume_reference(V, (0, 2), MU) == pytest.approx(49 * SQ2 / 24, rel=1e-10)
    assert o.exact_volume_reference(V, (0, 1), MU) == 0.0
    assert o.exact_volume_reference(V, (1, 3), 0.0) == 0.0  # the line l0 + l1 = 6
    # rectangle, mu = 0, 4 fingers: graspable iff (l0+l2-6)(l1+l3-4) <= 0 -> half the box
    assert o.exact_volume_reference(o.RECTANGLE, (0, 1, 2, 3), 0.0) == pytest.approx(288.0, rel=1e-10)


def test_rectangle_mu0_closed_form_membership():
    edges = (0, 1, 2, 3)
    L = lengths(o.RECTANGLE, edges)
    P = box_samples(L, 300, seed=8)
    s = (P[:, 0] + P[:, 2] - 6) * (P[:, 1] + P[:, 3] - 4)
    keep = np.abs(s) > 1e-4
    got = o.direct_graspable_batch(o.RECTANGLE, edges, P[keep], 0.0)
    np.testing.assert_array_equal(got, s[keep] < 0)


@pytest.mark.parametrize(
    "verts, mu, edges",
    [
        (o.PAPER_VERTICES, 0.5, (1, 3)),
        (o.PAPER_VERTICES, 0.5, (0, 1, 3)),
        (o.CONVEX_PENTAGON, 0.3, (0, 2, 3)),
        (o.NONCONVEX_HEXAGON, 0.8, (0, 2, 3, 4)),
    ],
)
def test_monte_carlo_volume_agrees_with_exact(verts, mu, edges):
    est, se = o.monte_carlo_volume(verts, edges, mu, 3000, np.random.default_rng(21))
    exact = o.exact_volume_reference(verts, edges, mu)
    assert 0 < exact < np.prod(lengths(verts, edges))
    assert se > 0
    assert abs(est - exact) <= 4 * se


def test_clockwise_reversal_invariance():
    """Reversing the vertex order maps new edge j to old edge (2 - j) mod 4
    and l_new = L - l_old; graspability is a property of the contact points."""
    W = o.PAPER_CW_VERTICES
    emap = {j: (2 - j) % 4 for j in range(4)}
    for n in (2, 3):
        mapped = sorted(tuple(sorted(emap[j] for j in c)) for c in o.direct_screen(W, n, MU))
        assert mapped == o.direct_screen(V, n, MU)
    new_edges = (0, 2, 3)  # old edges (2, 0, 3)
    old_edges = tuple(emap[j] for j in new_edges)
    Lnew = lengths(W, new_edges)
    P = box_samples(Lnew, 200, seed=9)
    Pold = Lnew - P
    np.testing.assert_array_equal(
        o.direct_graspable_batch(W, new_edges, P, MU), o.direct_graspable_batch(V, old_edges, Pold, MU)
    )
    assert o.exact_volume_reference(W, new_edges, MU) == pytest.approx(
        o.exact_volume_reference(V, (0, 2, 3), MU), rel=1e-9
    )


def _set_equal_rows(X, Y, tol=1e-7):
    X, Y = np.atleast_2d(X), np.atleast_2d(Y)
    return _as_column_set_equal(X.T, Y.T, tol)


def test_polytope_vertices_basic_cases():
    Ab, bb = o.box_halfspaces([1.0, 2.0, 3.0])
    cube = np.array(list(itertools.product([0, 1], [0, 2], [0, 3])), float)
    assert _set_equal_rows(o.polytope_vertices_reference(Ab, bb), cube)
    # simplex with a redundant constraint
    A = np.array([[-1, 0], [0, -1], [1, 1], [1, 0]], float)
    assert _set_equal_rows(o.polytope_vertices_reference(A, [0, 0, 1, 5]), [[0, 0], [1, 0], [0, 1]])
    # segment (lower-dimensional: l0 + l1 = 6 in [0,11] x [0,6])
    Ab2, bb2 = o.box_halfspaces([11.0, 6.0])
    A = np.vstack([Ab2, [[1, 1], [-1, -1]]])
    assert _set_equal_rows(o.polytope_vertices_reference(A, np.concatenate([bb2, [6, -6]])), [[0, 6], [6, 0]])
    # a single point and an empty set
    A = np.array([[1, 0], [-1, 0], [0, 1], [0, -1]], float)
    assert _set_equal_rows(o.polytope_vertices_reference(A, [1, -1, 2, -2]), [[1, 2]])
    assert o.polytope_vertices_reference(A, [1, -2, 2, -2]).shape == (0, 2)
    # a square face of a cube in 3-D (x = 1)
    Ab3, bb3 = o.box_halfspaces([1.0, 2.0, 3.0])
    V3 = o.polytope_vertices_reference(np.vstack([Ab3, [[-1, 0, 0]]]), np.concatenate([bb3, [-1]]))
    assert _set_equal_rows(V3, [[1, 0, 0], [1, 2, 0], [1, 0, 3], [1, 2, 3]])
    assert o.polytope_volume_reference(Ab3, bb3) == pytest.approx(6.0)


H1, H2 = (0, 0, 0, 1, 0, 1), (0, 0, 1, 0, 1, 0)
H3, H4 = (0, 0.8, 0, 0.6, 1, 0), (0.8, 0, 0, 1, 0.6, 0)


def _paper_piece(q_ge, r_le):
    """{g_q >= 0, g_r <= 0, box} on edges (0,1,3) with hyperplanes given by span vectors."""
    H, A, b = o.oracle_hyperplanes(V, (0, 1, 3), MU)
    Ab, bb = o.box_halfspaces(lengths(V, (0, 1, 3)))

    def col(target):
        return int(np.argmin(np.max(np.abs(H - np.asarray(target, float)[:, None]), axis=0)))

    q, r = col(q_ge), col(r_le)
    return np.vstack([Ab, -A[:, q], A[:, r]]), np.concatenate([bb, [b[q], -b[r]]])


def test_paper_pieces_eq_40_to_43():
    assert o.polytope_vertices_reference(*_paper_piece(H1, H2)).shape[0] == 0  # (40)
    v12 = o.polytope_vertices_reference(*_paper_piece(H2, H1))  # (41)
    pent = [(3.5, 0), (8.5, 0), (2.5, 6), (0, 6), (0, 3.5)]
    assert _set_equal_rows(v12, [(l1, a, c) for l1 in (0, 5) for a, c in pent])  # 10 vertices
    v34a = o.polytope_vertices_reference(*_paper_piece(H3, H4))  # (42)
    assert _set_equal_rows(v34a, [(0, 2.5, 6), (5, 0, 3.5), (3.125, 0, 6), (1.875, 0, 6)])
    v34b = o.polytope_vertices_reference(*_paper_piece(H4, H3))  # (43)
    exact = [
        (0, 2.5, 6),
        (5, 0, 3.5),
        (1.125, 11, 0),
        (0, 6.1, 0),
        (5, 2.1, 0),
        (5, 35 / 6, 0),
        (0, 11, 0.9),
        (0, 11, 0),
    ]
    assert _set_equal_rows(v34b, exact)
    # l_a (45) is the mean of these 8 vertices (paper prints 6.191; exact 6.19167)
    np.testing.assert_allclose(v34b.mean(axis=0), [2.015625, 49.5333333333 / 8, 1.3], rtol=1e-9)
    np.testing.assert_allclose(v34b.mean(axis=0), [2.016, 6.191, 1.300], atol=1e-3)


def test_force_cone_paper_eq_46():
    la = (2.016, 6.191, 1.300)
    F = o.reference_force_cone(V, (0, 1, 3), la, MU)
    printed = np.array(
        [
            [0.967, 0.290, 3.272, 0.000],
            [0.232, -0.145, 1.636, 0.000],
            [-0.425, -0.629, -0.780, -0.334],
            [0.851, 1.257, 3.349, 1.120],
            [-0.541, 0.338, -2.492, 0.334],
            [-1.083, -1.112, -4.985, -1.120],
        ]
    )
    assert F.shape == (6, 4)
    assert _as_column_set_equal(F, printed / np.abs(printed).max(axis=0), 2e-3)
    r = o.contact_points(V, (0, 1, 3), la)
    for f in F.T:
        ff = f.reshape(3, 2)
        assert np.allclose(ff.sum(axis=0), 0, atol=1e-12)
        assert abs(o.cross2(r, ff).sum()) < 1e-11
    assert o.reference_force_cone(V, (0, 1, 3), (1.0, 8.0, 5.0), MU).shape == (6, 0)


def test_force_cone_two_finger_vertical_line():
    F = o.reference_force_cone(V, (1, 3), (3.0, 3.0), MU)  # contacts (5,2) and (5,7)
    np.testing.assert_allclose(F, [[0], [1], [0], [-1]], atol=1e-12)
    assert o.in_cone(F, np.array([0, 2.0, 0, -2.0]))
    assert not o.in_cone(F, np.array([0.1, 2.0, -0.1, -2.0]))


def test_min_norm_closed_forms():
    F, obj = o.reference_min_norm_forces(V, (1, 3), (3.0, 3.0), MU)
    np.testing.assert_allclose(F, [[0, 1], [0, -1]], atol=1e-7)
    assert obj == pytest.approx(2.0, rel=1e-7)
    # contacts (4,2), (6,7): f1 = c (2,5) with 5c = 1 -> |f|^2 = 2 * 0.04 * 29
    F, obj = o.reference_min_norm_forces(V, (1, 3), (2.0, 2.0), MU)
    np.testing.assert_allclose(F, [[0.4, 1.0], [-0.4, -1.0]], atol=1e-7)
    assert obj == pytest.approx(2.32, rel=1e-7)
    F, obj = o.reference_min_norm_forces(V, (1, 3), (2.0, 2.0), MU, min_normal=3.0)
    assert obj == pytest.approx(9 * 2.32, rel=1e-7)
    assert o.reference_min_norm_forces(V, (0, 1, 3), (1.0, 8.0, 5.0), MU) is None
    assert o.reference_min_norm_forces(V, (1, 3), (0.0, 1.0), MU) is None


def _min_norm_via_k(verts, edges, l, mu, wrench, min_normal):
    """Same QP in the e1/e2 parametrisation (different model of the cone)."""
    import cvxpy as cp

    n = len(edges)
    r0, t, _, dirs, nn = o.contact_setup(verts, edges, mu)
    G = _scaled_wrench_matrices(verts, edges, np.asarray(l, float)[None, :], mu)[0]
    r = r0 + np.asarray(l, float)[:, None] * t  # torques about the origin, as the wrench's
    G[2] = o.cross2(r[:, None, :], dirs).reshape(-1)
    E2 = np.zeros((2 * n, 2 * n))
    for i in range(n):
        E2[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = dirs[i].T
    k = cp.Variable(2 * n, nonneg=True)
    f = E2 @ k
    cons = [G @ k + np.asarray(wrench, float) == 0]
    cons += [nn[i] @ f[2 * i : 2 * i + 2] >= min_normal for i in range(n)]
    prob = cp.Problem(cp.Minimize(cp.sum_squares(f)), cons)
    prob.solve(solver=cp.CLARABEL)
    return prob.value


@pytest.mark.parametrize(
    "verts, mu, edges, l",
    [
        (o.PAPER_VERTICES, 0.5, (0, 1, 3), (2.015625, 6.191666666666667, 1.3)),
        (o.PAPER_VERTICES, 0.5, (1, 3), (2.0, 4.0)),
        (o.CONVEX_PENTAGON, 0.3, (0, 2, 3), None),
    ],
)
def test_min_norm_two_formulations_agree(verts, mu, edges, l):
    if l is None:
        L = lengths(verts, edges)
        P = box_samples(L, 200, 17)
        _, A, b = o.oracle_hyperplanes(verts, edges, mu)
        ok = o.hyperplane_criterion(P, A, b) & (o.boundary_distance(P, A, b, L) > 0.2)
        l = P[np.argmax(ok)]
        assert ok.any()
    for w in [(0.0, 0.0, 0.0), o.gravity_wrench(verts)]:
        out = o.reference_min_norm_forces(verts, edges, l, mu, wrench=w)
        assert out is not None
        F, obj = out
        assert obj == pytest.approx(_min_norm_via_k(verts, edges, l, mu, w, 1.0), rel=1e-6)
        fr, tr, cv, mn = o.equilibrium_residuals(verts, edges, l, mu, F, w)
        assert fr < 1e-7 and tr < 1e-6 and cv < 1e-7 and mn > 1 - 1e-7


# ===========================================================================
# Force closure, epsilons, grid boxes and grid placements
# ===========================================================================


SQUARE = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]


POLYGONS = [o.PAPER_VERTICES, o.PAPER_CW_VERTICES, o.CONVEX_PENTAGON, o.NONCONVEX_HEXAGON, o.RECTANGLE]


def random_placement(rng, vertices, n):
    d = len(vertices)
    edges = tuple(int(e) for e in sorted(rng.choice(d, n, replace=False)))
    _, _, L, _ = o.edge_geometry(vertices)
    return edges, rng.uniform(0.0, 1.0, n) * L[list(edges)]


@pytest.mark.parametrize("mu", [1e-3, 0.1, 0.5, 2.0])
@pytest.mark.parametrize("x", [0.0, 0.2, 0.5, 0.9, 1.0])
def test_square_opposed_is_closure_for_any_positive_mu(mu, x):
    l = [x, 1.0 - x]
    assert o.nguyen_two_finger_closure(SQUARE, (0, 2), l, mu)
    assert o.closure_by_lp(SQUARE, (0, 2), l, mu)
    assert o.closure_by_hull(SQUARE, (0, 2), l, mu)


@pytest.mark.parametrize("x", [0.0, 0.3, 1.0])
def test_square_mu_zero_is_not_closure(x):
    l = [x, 1.0 - x]
    assert not o.nguyen_two_finger_closure(SQUARE, (0, 2), l, 0.0)
    assert not o.closure_by_lp(SQUARE, (0, 2), l, 0.0)
    assert not o.closure_by_hull(SQUARE, (0, 2), l, 0.0)


@pytest.mark.parametrize("mu", [0.1, 0.3, 0.6])
def test_square_offset_threshold_is_mu_times_width(mu):
    # top finger shifted by delta: r2 - r1 = (delta, 1), angle atan|delta| vs atan(mu) -> |delta| < mu
    x = 0.2
    for delta, expected in [(0.5 * mu, True), (0.99 * mu, True), (1.01 * mu, False), (2 * mu, False)]:
        for sgn in (1.0, -1.0):
            l = [x, 1.0 - x - sgn * delta]
            if not 0.0 <= l[1] <= 1.0:
                continue
            assert o.nguyen_two_finger_closure(SQUARE, (0, 2), l, mu) is expected
            assert o.closure_by_lp(SQUARE, (0, 2), l, mu) is expected
            assert o.closure_by_hull(SQUARE, (0, 2), l, mu) is expected


def test_adjacent_edges_of_square_never_closure():
    # the normals (0, 1) and (-1, 0) of edges 0 and 1 leave every cone pair without an opposed line
    rng = np.random.default_rng(3)
    for l in rng.uniform(0, 1, (30, 2)):
        assert not o.nguyen_two_finger_closure(SQUARE, (0, 1), l, 0.5)
        assert not o.closure_by_lp(SQUARE, (0, 1), l, 0.5)
        assert not o.closure_by_hull(SQUARE, (0, 1), l, 0.5)


def test_coincident_contacts_not_closure():
    # edges 0 and 1 of the square meet at (1, 0): l = (1, 0) puts both fingers there
    assert not o.nguyen_two_finger_closure(SQUARE, (0, 1), [1.0, 0.0], 5.0)


def closure_verdicts(seed, fingers, mus, per_polygon):
    """(polygon, edges, l, mu, LP verdict, hull verdict) for random placements on every test polygon."""
    rng = np.random.default_rng(seed)
    for V in POLYGONS:
        for _ in range(per_polygon):
            edges, l = random_placement(rng, V, fingers)
            mu = float(rng.choice(mus))
            yield V, edges, l, mu, o.closure_by_lp(V, edges, l, mu), o.closure_by_hull(V, edges, l, mu)


def test_nguyen_lp_hull_agree_on_random_two_finger_placements():
    counts = {True: 0, False: 0}
    for V, edges, l, mu, by_lp, by_hull in closure_verdicts(11, 2, [0.2, 0.5, 1.0], 60):
        nguyen = o.nguyen_two_finger_closure(V, edges, l, mu)
        assert nguyen == by_lp == by_hull, (V, edges, l, mu, nguyen, by_lp, by_hull)
        counts[nguyen] += 1
    assert counts[True] >= 20 and counts[False] >= 20, counts


def test_lp_and_hull_agree_on_random_three_finger_placements():
    counts = {True: 0, False: 0}
    for V, edges, l, mu, by_lp, by_hull in closure_verdicts(12, 3, [0.1, 0.4, 0.8], 40):
        assert by_lp == by_hull, (V, edges, l, mu)
        if by_lp:  # a strictly positive equilibrium k is in particular an equilibrium
            assert o.direct_graspable(V, edges, l, mu)
        counts[by_lp] += 1
    assert counts[True] >= 20 and counts[False] >= 20, counts


def test_paper_band_closure_is_open_interior_of_graspable_band():
    # paper object, edges (1, 3), mu = 0.5: graspable iff 3.5 <= l0 + l1 <= 8.5 (closed band); force
    # closure needs the contact line strictly inside both cones, i.e. 3.5 < l0 + l1 < 8.5.
    V = o.PAPER_VERTICES
    rng = np.random.default_rng(13)
    P = rng.uniform(0, 1, (80, 2)) * [11.0, 6.0]
    s = P.sum(axis=1)
    P = P[np.abs(s - 3.5) > 1e-6]
    P = P[np.abs(P.sum(axis=1) - 8.5) > 1e-6]
    for l in P:
        expected = bool(3.5 < l.sum() < 8.5)
        assert o.nguyen_two_finger_closure(V, (1, 3), l, 0.5) is expected
        assert o.closure_by_lp(V, (1, 3), l, 0.5) is expected
    for l in ([1.0, 2.5], [0.0, 3.5], [3.5, 5.0], [8.5, 0.0]):  # on the band's boundary lines
        assert o.direct_graspable(V, (1, 3), l, 0.5)
        assert not o.nguyen_two_finger_closure(V, (1, 3), l, 0.5)
        assert not o.closure_by_lp(V, (1, 3), l, 0.5)
        assert not o.closure_by_hull(V, (1, 3), l, 0.5)
        assert o.epsilon_bruteforce(V, (1, 3), l, 0.5, bound="l1") == 0.0


def test_primitive_wrenches_closed_form_and_centre_independence():
    mu = 0.5
    W = o.primitive_wrenches_ref(SQUARE, (0, 2), [0.5, 0.5], mu)
    k = mu / math.sqrt(2.0)  # torque 0.5 mu divided by rho = sqrt(0.5)
    expected = np.array([[mu, -mu, -mu, mu], [1.0, 1.0, -1.0, -1.0], [k, -k, k, -k]])
    np.testing.assert_allclose(W, expected, atol=1e-14)
    # closure (origin strictly inside the hull) does not depend on centre or scale
    rng = np.random.default_rng(5)
    for _ in range(30):
        V = POLYGONS[int(rng.integers(len(POLYGONS)))]
        edges, l = random_placement(rng, V, 3)
        ref = o.closure_by_lp(V, edges, l, 0.5)
        P = o.primitive_wrenches_ref(V, edges, l, 0.5, center=rng.normal(size=2) * 5, rho=rng.uniform(0.5, 20)).T
        assert (o.epsilon_of_points(P) > 0) == ref


def hull_epsilon(P):
    eq = ConvexHull(P).equations
    return float(np.min(-eq[:, -1])) if np.all(eq[:, -1] < 0) else 0.0


def test_epsilon_of_points_matches_qhull_on_random_sets():
    rng = np.random.default_rng(21)
    inside = 0
    for _ in range(60):
        m = int(rng.integers(4, 25))
        P = rng.normal(size=(m, 3)) * rng.uniform(0.1, 10) + rng.normal(size=3) * rng.uniform(0, 1.5)
        got, ref = o.epsilon_of_points(P), hull_epsilon(P)
        assert got == pytest.approx(ref, abs=1e-10 * np.abs(P).max())
        inside += ref > 0
    assert 10 <= inside <= 55


def test_epsilon_of_flat_set_is_zero():
    P = np.array([[1.0, 0, 0], [-1, 1, 0], [-1, -1, 0], [0.5, 0.5, 0]])
    assert o.epsilon_of_points(P) == 0.0


@pytest.mark.parametrize("mu", [0.3, 0.5, 1.0, 2.0])
def test_epsilon_symmetric_square_closed_form(mu):
    # Opposed fingers at the middle of the bottom and top edges of the unit square, centre (0.5, 0.5),
    # rho = sqrt(0.5).  With k = 0.5 mu / rho = mu / sqrt(2) the primitive wrenches are
    #   A = (mu, 1, k), B = (-mu, 1, -k), C = (-mu, -1, k), D = (mu, -1, -k)
    # (finger 0 at r - c = (0, -0.5): torque -(-0.5)(+-mu) = +-0.5 mu; finger 1 at (0, 0.5) with
    # f = (-+mu, -1): torque -(0.5)(-+mu) = +-0.5 mu).  In the scaled coordinates (x/mu, y, z/k) these
    # are the four vertices of {-1,1}^3 with product +1, a tetrahedron whose facets are
    # s1 X + s2 Y + s3 Z = 1 with s1 s2 s3 = -1; in wrench coordinates their distance from 0 is
    #   eps_l1 = 1 / sqrt(1/mu^2 + 1 + 1/k^2) = 1 / sqrt(1 + 3/mu^2) = mu / sqrt(mu^2 + 3).
    # L-infinity: wrench space T1 + T2 with T1 = conv{0, A, B}, T2 = conv{0, C, D}, support function
    # h(u) = max(0, u.A, u.B) + max(0, u.C, u.D), minimised over the facet-normal candidates (cross
    # products of edges of T1, T2).  The minimum comes from u = A x (C - D) = (2k, -4 mu k, 2 mu):
    # u.A = 0, u.B = -8 mu k, u.C = u.D = 4 mu k, |u| = 2 sqrt(k^2 + 4 mu^2 k^2 + mu^2), so
    # h(u) / |u| = 2 mu k / sqrt(k^2 + 4 mu^2 k^2 + mu^2) = 2 mu / sqrt(3 + 4 mu^2) (using k^2 = mu^2/2);
    # -u gives 8 mu k / |u|, and B x (C - D), (A - B) x C, (A - B) x D are its mirror images.
    # The other candidates give larger values: plane of T1 or T2: 2 mu / sqrt(3); A x C, B x D:
    # 2 mu / sqrt(1 + mu^2); A x D, B x C: 2k / sqrt(1 + k^2); (A - B) x (C - D) ~ y axis: 1.
    l = [0.5, 0.5]
    k = mu / math.sqrt(2.0)
    l1 = mu / math.sqrt(mu * mu + 3.0)
    linf = 2.0 * mu / math.sqrt(3.0 + 4.0 * mu * mu)
    others = [2 * mu / math.sqrt(3.0), 2 * mu / math.sqrt(1 + mu * mu), 2 * k / math.sqrt(1 + k * k), 1.0]
    assert linf <= min(others) + 1e-15
    assert o.epsilon_bruteforce(SQUARE, (0, 2), l, mu, bound="l1") == pytest.approx(l1, rel=1e-12)
    assert o.epsilon_bruteforce(SQUARE, (0, 2), l, mu, bound="linf") == pytest.approx(linf, rel=1e-12)
    assert o.epsilon_linf_by_normals(SQUARE, (0, 2), l, mu) == pytest.approx(linf, rel=1e-12)


def test_epsilon_scales_with_rho():
    # torque row divided by rho: eps_l1 = 1/sqrt(1 + 1/mu^2 + 1/k^2) with k = 0.5 mu / rho
    mu, rho = 0.5, 2.0
    k = 0.5 * mu / rho
    got = o.epsilon_bruteforce(SQUARE, (0, 2), [0.5, 0.5], mu, bound="l1", center=(0.5, 0.5), rho=rho)
    assert got == pytest.approx(1.0 / math.sqrt(1.0 + 1.0 / mu**2 + 1.0 / k**2), rel=1e-12)


def test_epsilon_zero_iff_not_closure_and_directions_upper_bound():
    rng = np.random.default_rng(31)
    positive = 0
    for V in POLYGONS:
        for _ in range(8):
            edges, l = random_placement(rng, V, 3)
            mu = 0.6
            closure = o.closure_by_lp(V, edges, l, mu)
            for bound in ("l1", "linf"):
                eps = o.epsilon_bruteforce(V, edges, l, mu, bound=bound)
                assert (eps > 0) == closure
                ub = o.epsilon_by_directions(V, edges, l, mu, bound=bound, samples=50000)
                scale = np.linalg.norm(o.quality_points(V, edges, l, mu, bound=bound), axis=1).max()
                assert ub >= eps - 1e-12
                assert ub - eps <= 0.02 * scale
                if bound == "linf":
                    assert o.epsilon_linf_by_normals(V, edges, l, mu) == pytest.approx(eps, rel=1e-9, abs=1e-12)
                positive += eps > 0
    assert positive >= 10


def test_directions_converge_on_symmetric_case():
    mu = 0.5
    exact = 2 * mu / math.sqrt(3 + 4 * mu * mu)
    gaps = [
        o.epsilon_by_directions(SQUARE, (0, 2), [0.5, 0.5], mu, bound="linf", samples=s) - exact for s in (500, 200000)
    ]
    assert all(g >= -1e-12 for g in gaps)
    assert gaps[1] < 0.01 * exact and gaps[1] < gaps[0]


def test_four_finger_linf_epsilon_three_methods():
    rng = np.random.default_rng(41)
    V = o.CONVEX_PENTAGON
    edges = (0, 1, 2, 3)
    _, _, L, _ = o.edge_geometry(V)
    l = rng.uniform(0.2, 0.8, 4) * L[:4]
    eps = o.epsilon_bruteforce(V, edges, l, 0.5, bound="linf")
    assert eps > 0
    assert o.epsilon_linf_by_normals(V, edges, l, 0.5) == pytest.approx(eps, rel=1e-9)
    assert hull_epsilon(o.quality_points(V, edges, l, 0.5, bound="linf")) == pytest.approx(eps, rel=1e-9)


def naive_box_2d(inside, objective="volume", containing=None):
    g1, g2 = inside.shape
    best = None
    for a0, a1, b0, b1 in itertools.product(range(g1), range(g1), range(g2), range(g2)):
        if a1 < a0 or b1 < b0 or not inside[a0 : a1 + 1, b0 : b1 + 1].all():
            continue
        if containing is not None and not (a0 <= containing[0] <= a1 and b0 <= containing[1] <= b1):
            continue
        val = (a1 - a0) * (b1 - b0) if objective == "volume" else min(a1 - a0, b1 - b0)
        best = val if best is None else max(best, val)
    return best


def naive_box_3d(inside):
    best = None
    ranges = [[(a, b) for a in range(g) for b in range(a, g)] for g in inside.shape]
    for (a0, a1), (b0, b1), (c0, c1) in itertools.product(*ranges):
        if inside[a0 : a1 + 1, b0 : b1 + 1, c0 : c1 + 1].all():
            val = (a1 - a0) * (b1 - b0) * (c1 - c0)
            best = val if best is None else max(best, val)
    return best


def test_planted_rectangle_2d_60x60():
    rng = np.random.default_rng(51)
    inside = rng.random((60, 60)) < 0.3
    inside[5:41, 10:51] = True  # indices 5..40, 10..50: 35 x 40 cells
    inside[4, :] = inside[41, :] = False
    inside[:, 9] = inside[:, 51] = False
    vol, lo, hi = o.largest_grid_box(inside)
    assert vol == 35 * 40
    assert lo.tolist() == [5, 10] and hi.tolist() == [40, 50]
    w, lo, hi = o.largest_grid_box_width(inside)
    assert w == 35 and lo.tolist() == [5, 10] and hi.tolist() == [40, 50]


def test_planted_box_3d_14():
    inside = np.zeros((14, 14, 14), dtype=bool)
    inside[1:6, 2:10, 4:13] = True
    vol, lo, hi = o.largest_grid_box(inside)
    assert vol == 4 * 7 * 8 and lo.tolist() == [1, 2, 4] and hi.tolist() == [5, 9, 12]
    w, _, _ = o.largest_grid_box_width(inside)
    assert w == 4
    rng = np.random.default_rng(52)
    dense = rng.random((14, 14, 14)) < 0.97  # speed on a full-size grid, result verified by scanning
    vol, lo, hi = o.largest_grid_box(dense)
    assert dense[lo[0] : hi[0] + 1, lo[1] : hi[1] + 1, lo[2] : hi[2] + 1].all()
    assert vol == np.prod(hi - lo)


def test_l_shape():
    i, j = np.meshgrid(np.arange(10), np.arange(10), indexing="ij")
    inside = ((i <= 8) & (j <= 3)) | ((i <= 3) & (j <= 8))
    vol, lo, hi = o.largest_grid_box(inside)
    assert vol == 24 and (hi - lo).tolist() in ([8, 3], [3, 8])
    w, lo, hi = o.largest_grid_box_width(inside)
    assert w == 3 and np.prod(hi - lo) == 24  # ties on width broken by volume
    vol, lo, hi = o.largest_grid_box(inside, containing=(6, 1))
    assert vol == 24 and lo.tolist() == [0, 0] and hi.tolist() == [8, 3]
    vol, lo, hi = o.largest_grid_box(inside, containing=(1, 6))
    assert vol == 24 and lo.tolist() == [0, 0] and hi.tolist() == [3, 8]
    vol, lo, hi = o.largest_grid_box(inside, containing=(6, 6))
    assert vol == 0.0 and lo is None and hi is None
    assert o.largest_grid_box(np.zeros((5, 5), dtype=bool)) == (0.0, None, None)


def test_against_naive_loops():
    rng = np.random.default_rng(53)
    for _ in range(15):
        g = rng.integers(2, 8, 2)
        inside = rng.random(g) < rng.uniform(0.5, 0.95)
        if not inside.any():
            continue
        assert o.largest_grid_box(inside)[0] == naive_box_2d(inside)
        assert o.largest_grid_box_width(inside)[0] == naive_box_2d(inside, "width")
        c = tuple(int(x) for x in np.argwhere(inside)[0])
        assert o.largest_grid_box(inside, containing=c)[0] == naive_box_2d(inside, containing=c)
        assert o.largest_grid_box_width(inside, containing=c)[0] == naive_box_2d(inside, "width", containing=c)
    for _ in range(5):
        inside = rng.random(tuple(rng.integers(2, 6, 3))) < 0.85
        if inside.any():
            assert o.largest_grid_box(inside)[0] == naive_box_3d(inside)


def test_spacing_in_width_objective():
    inside = np.ones((5, 9), dtype=bool)  # 4 x 8 cells
    assert o.largest_grid_box_width(inside, spacing=(2.0, 1.0))[0] == 8.0
    assert o.largest_grid_box(inside, spacing=(2.0, 0.5))[0] == 32.0  # (4 * 2) * (8 * 0.5)


def test_grid_largest_box_paper_band():
    # paper object, edges (1, 3): graspable iff 3.5 <= l0 + l1 <= 8.5 (see closed_form_13 above),
    # box [0, 11] x [0, 6].  A rectangle [a, a+w] x [b, b+h] fits iff a + b >= 3.5 and
    # a + b + w + h <= 8.5, so w + h <= 5: max area 2.5^2 = 6.25 and max smallest side 2.5, both
    # attained on the grid of spacing 0.5 (resolution 23 x 13), e.g. [1, 3.5] x [2.5, 5].
    V = o.PAPER_VERTICES
    val, lo, hi = o.grid_largest_box(V, (1, 3), 0.5, (23, 13))
    assert val == pytest.approx(6.25, rel=1e-12)
    assert lo.sum() == pytest.approx(3.5) and hi.sum() == pytest.approx(8.5)
    val, lo, hi = o.grid_largest_box(V, (1, 3), 0.5, (23, 13), objective="width")
    assert val == pytest.approx(2.5, rel=1e-12)
    np.testing.assert_allclose(hi - lo, [2.5, 2.5])
    # a coarser grid can only do worse
    assert o.grid_largest_box(V, (1, 3), 0.5, (12, 7))[0] <= 6.25 + 1e-12


def test_grid_largest_box_custom_inside_and_containing_point():
    big = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]

    def l_shape(P):
        return ((P[:, 0] <= 8 + 1e-9) & (P[:, 1] <= 3 + 1e-9)) | ((P[:, 0] <= 3 + 1e-9) & (P[:, 1] <= 8 + 1e-9))

    val, lo, hi = o.grid_largest_box(big, (0, 1), 0.5, 11, containing_point=(6.0, 1.0), inside_fn=l_shape)
    assert val == pytest.approx(24.0) and np.allclose(lo, [0, 0]) and np.allclose(hi, [8, 3])
    val, lo, hi = o.grid_largest_box(big, (0, 1), 0.5, 11, containing_point=(1.5, 6.5), inside_fn=l_shape)
    assert val == pytest.approx(24.0) and np.allclose(lo, [0, 0]) and np.allclose(hi, [3, 8])
    assert o.grid_largest_box(big, (0, 1), 0.5, 11, containing_point=(6.0, 6.0), inside_fn=l_shape)[1] is None


def test_grid_min_force_square_opposed():
    # n_i . f_i >= 1 forces |f_i| >= 1, so the stacked norm is >= sqrt(2); opposed unit normal forces
    # (0, 1) at (x, 0) and (0, -1) at (x, 1) are in equilibrium (torques x - x = 0) and attain it.
    val, p = o.grid_min_force(SQUARE, (0, 2), 0.5, 5)
    assert val == pytest.approx(math.sqrt(2.0), rel=1e-6)
    assert p[0] + p[1] == pytest.approx(1.0)


def test_grid_max_epsilon_square():
    # over a 5 x 5 grid of the square's opposite edges the centred opposed placement is best
    # (any offset adds a torque bias); its value is the closed form of the symmetric test.
    mu = 0.5
    val, p = o.grid_max_epsilon(SQUARE, (0, 2), mu, 5, "l1")
    assert val == pytest.approx(mu / math.sqrt(mu * mu + 3), rel=1e-12)
    np.testing.assert_allclose(p, [0.5, 0.5])
    val, p = o.grid_max_epsilon(SQUARE, (0, 2), mu, 5, "linf")
    assert val == pytest.approx(2 * mu / math.sqrt(3 + 4 * mu * mu), rel=1e-12)
    np.testing.assert_allclose(p, [0.5, 0.5])
    assert o.grid_max_epsilon(SQUARE, (0, 1), mu, 4, "l1") == (0.0, None)
