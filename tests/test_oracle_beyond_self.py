"""Self-tests of ``oracles_beyond`` (no ``graspregion`` import): closed forms and cross-checks.

Unit square ``(0,0), (1,0), (1,1), (0,1)`` (counter-clockwise): edge 0 is the bottom (t = (1, 0),
n = (0, 1)), edge 2 the top, running from (1, 1) to (0, 1) (t = (-1, 0), n = (0, -1)).  A bottom
finger at ``l0 = x`` and a top finger at ``l2 = 1 - x`` are directly opposed.
"""

import itertools
import math

import numpy as np
import oracles as o
import oracles_beyond as ob
import pytest
from scipy.spatial import ConvexHull

SQUARE = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
POLYGONS = [o.PAPER_VERTICES, o.PAPER_CW_VERTICES, o.CONVEX_PENTAGON, o.NONCONVEX_HEXAGON, o.RECTANGLE]


def random_placement(rng, vertices, n):
    d = len(vertices)
    edges = tuple(int(e) for e in sorted(rng.choice(d, n, replace=False)))
    _, _, L, _ = o.edge_geometry(vertices)
    return edges, rng.uniform(0.0, 1.0, n) * L[list(edges)]


# ---------------------------------------------------------------------------
# Nguyen and the two closure tests
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("mu", [1e-3, 0.1, 0.5, 2.0])
@pytest.mark.parametrize("x", [0.0, 0.2, 0.5, 0.9, 1.0])
def test_square_opposed_is_closure_for_any_positive_mu(mu, x):
    l = [x, 1.0 - x]
    assert ob.nguyen_two_finger_closure(SQUARE, (0, 2), l, mu)
    assert ob.closure_by_lp(SQUARE, (0, 2), l, mu)
    assert ob.closure_by_hull(SQUARE, (0, 2), l, mu)


@pytest.mark.parametrize("x", [0.0, 0.3, 1.0])
def test_square_mu_zero_is_not_closure(x):
    l = [x, 1.0 - x]
    assert not ob.nguyen_two_finger_closure(SQUARE, (0, 2), l, 0.0)
    assert not ob.closure_by_lp(SQUARE, (0, 2), l, 0.0)
    assert not ob.closure_by_hull(SQUARE, (0, 2), l, 0.0)


@pytest.mark.parametrize("mu", [0.1, 0.3, 0.6])
def test_square_offset_threshold_is_mu_times_width(mu):
    # top finger shifted by delta: r2 - r1 = (delta, 1), angle atan|delta| vs atan(mu) -> |delta| < mu
    x = 0.2
    for delta, expected in [(0.5 * mu, True), (0.99 * mu, True), (1.01 * mu, False), (2 * mu, False)]:
        for sgn in (1.0, -1.0):
            l = [x, 1.0 - x - sgn * delta]
            if not 0.0 <= l[1] <= 1.0:
                continue
            assert ob.nguyen_two_finger_closure(SQUARE, (0, 2), l, mu) is expected
            assert ob.closure_by_lp(SQUARE, (0, 2), l, mu) is expected
            assert ob.closure_by_hull(SQUARE, (0, 2), l, mu) is expected


def test_adjacent_edges_of_square_never_closure():
    # the normals (0, 1) and (-1, 0) of edges 0 and 1 leave every cone pair without an opposed line
    rng = np.random.default_rng(3)
    for l in rng.uniform(0, 1, (30, 2)):
        assert not ob.nguyen_two_finger_closure(SQUARE, (0, 1), l, 0.5)
        assert not ob.closure_by_lp(SQUARE, (0, 1), l, 0.5)
        assert not ob.closure_by_hull(SQUARE, (0, 1), l, 0.5)


def test_coincident_contacts_not_closure():
    # edges 0 and 1 of the square meet at (1, 0): l = (1, 0) puts both fingers there
    assert not ob.nguyen_two_finger_closure(SQUARE, (0, 1), [1.0, 0.0], 5.0)


def closure_verdicts(seed, fingers, mus, per_polygon):
    """(polygon, edges, l, mu, LP verdict, hull verdict) for random placements on every test polygon."""
    rng = np.random.default_rng(seed)
    for V in POLYGONS:
        for _ in range(per_polygon):
            edges, l = random_placement(rng, V, fingers)
            mu = float(rng.choice(mus))
            yield V, edges, l, mu, ob.closure_by_lp(V, edges, l, mu), ob.closure_by_hull(V, edges, l, mu)


def test_nguyen_lp_hull_agree_on_random_two_finger_placements():
    counts = {True: 0, False: 0}
    for V, edges, l, mu, by_lp, by_hull in closure_verdicts(11, 2, [0.2, 0.5, 1.0], 60):
        nguyen = ob.nguyen_two_finger_closure(V, edges, l, mu)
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
        assert ob.nguyen_two_finger_closure(V, (1, 3), l, 0.5) is expected
        assert ob.closure_by_lp(V, (1, 3), l, 0.5) is expected
    for l in ([1.0, 2.5], [0.0, 3.5], [3.5, 5.0], [8.5, 0.0]):  # on the band's boundary lines
        assert o.direct_graspable(V, (1, 3), l, 0.5)
        assert not ob.nguyen_two_finger_closure(V, (1, 3), l, 0.5)
        assert not ob.closure_by_lp(V, (1, 3), l, 0.5)
        assert not ob.closure_by_hull(V, (1, 3), l, 0.5)
        assert ob.epsilon_bruteforce(V, (1, 3), l, 0.5, bound="l1") == 0.0


def test_primitive_wrenches_closed_form_and_centre_independence():
    mu = 0.5
    W = ob.primitive_wrenches_ref(SQUARE, (0, 2), [0.5, 0.5], mu)
    k = mu / math.sqrt(2.0)  # torque 0.5 mu divided by rho = sqrt(0.5)
    expected = np.array([[mu, -mu, -mu, mu], [1.0, 1.0, -1.0, -1.0], [k, -k, k, -k]])
    np.testing.assert_allclose(W, expected, atol=1e-14)
    # closure (origin strictly inside the hull) does not depend on centre or scale
    rng = np.random.default_rng(5)
    for _ in range(30):
        V = POLYGONS[int(rng.integers(len(POLYGONS)))]
        edges, l = random_placement(rng, V, 3)
        ref = ob.closure_by_lp(V, edges, l, 0.5)
        P = ob.primitive_wrenches_ref(V, edges, l, 0.5, center=rng.normal(size=2) * 5, rho=rng.uniform(0.5, 20)).T
        assert (ob.epsilon_of_points(P) > 0) == ref


# ---------------------------------------------------------------------------
# Epsilon
# ---------------------------------------------------------------------------
def hull_epsilon(P):
    eq = ConvexHull(P).equations
    return float(np.min(-eq[:, -1])) if np.all(eq[:, -1] < 0) else 0.0


def test_epsilon_of_points_matches_qhull_on_random_sets():
    rng = np.random.default_rng(21)
    inside = 0
    for _ in range(60):
        m = int(rng.integers(4, 25))
        P = rng.normal(size=(m, 3)) * rng.uniform(0.1, 10) + rng.normal(size=3) * rng.uniform(0, 1.5)
        got, ref = ob.epsilon_of_points(P), hull_epsilon(P)
        assert got == pytest.approx(ref, abs=1e-10 * np.abs(P).max())
        inside += ref > 0
    assert 10 <= inside <= 55


def test_epsilon_of_flat_set_is_zero():
    P = np.array([[1.0, 0, 0], [-1, 1, 0], [-1, -1, 0], [0.5, 0.5, 0]])
    assert ob.epsilon_of_points(P) == 0.0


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
    assert ob.epsilon_bruteforce(SQUARE, (0, 2), l, mu, bound="l1") == pytest.approx(l1, rel=1e-12)
    assert ob.epsilon_bruteforce(SQUARE, (0, 2), l, mu, bound="linf") == pytest.approx(linf, rel=1e-12)
    assert ob.epsilon_linf_by_normals(SQUARE, (0, 2), l, mu) == pytest.approx(linf, rel=1e-12)


def test_epsilon_scales_with_rho():
    # torque row divided by rho: eps_l1 = 1/sqrt(1 + 1/mu^2 + 1/k^2) with k = 0.5 mu / rho
    mu, rho = 0.5, 2.0
    k = 0.5 * mu / rho
    got = ob.epsilon_bruteforce(SQUARE, (0, 2), [0.5, 0.5], mu, bound="l1", center=(0.5, 0.5), rho=rho)
    assert got == pytest.approx(1.0 / math.sqrt(1.0 + 1.0 / mu**2 + 1.0 / k**2), rel=1e-12)


def test_epsilon_zero_iff_not_closure_and_directions_upper_bound():
    rng = np.random.default_rng(31)
    positive = 0
    for V in POLYGONS:
        for _ in range(8):
            edges, l = random_placement(rng, V, 3)
            mu = 0.6
            closure = ob.closure_by_lp(V, edges, l, mu)
            for bound in ("l1", "linf"):
                eps = ob.epsilon_bruteforce(V, edges, l, mu, bound=bound)
                assert (eps > 0) == closure
                ub = ob.epsilon_by_directions(V, edges, l, mu, bound=bound, samples=50000)
                scale = np.linalg.norm(ob.quality_points(V, edges, l, mu, bound=bound), axis=1).max()
                assert ub >= eps - 1e-12
                assert ub - eps <= 0.02 * scale
                if bound == "linf":
                    assert ob.epsilon_linf_by_normals(V, edges, l, mu) == pytest.approx(eps, rel=1e-9, abs=1e-12)
                positive += eps > 0
    assert positive >= 10


def test_directions_converge_on_symmetric_case():
    mu = 0.5
    exact = 2 * mu / math.sqrt(3 + 4 * mu * mu)
    gaps = [
        ob.epsilon_by_directions(SQUARE, (0, 2), [0.5, 0.5], mu, bound="linf", samples=s) - exact for s in (500, 200000)
    ]
    assert all(g >= -1e-12 for g in gaps)
    assert gaps[1] < 0.01 * exact and gaps[1] < gaps[0]


def test_four_finger_linf_epsilon_three_methods():
    rng = np.random.default_rng(41)
    V = o.CONVEX_PENTAGON
    edges = (0, 1, 2, 3)
    _, _, L, _ = o.edge_geometry(V)
    l = rng.uniform(0.2, 0.8, 4) * L[:4]
    eps = ob.epsilon_bruteforce(V, edges, l, 0.5, bound="linf")
    assert eps > 0
    assert ob.epsilon_linf_by_normals(V, edges, l, 0.5) == pytest.approx(eps, rel=1e-9)
    assert hull_epsilon(ob.quality_points(V, edges, l, 0.5, bound="linf")) == pytest.approx(eps, rel=1e-9)


# ---------------------------------------------------------------------------
# Largest grid box
# ---------------------------------------------------------------------------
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
    vol, lo, hi = ob.largest_grid_box(inside)
    assert vol == 35 * 40
    assert lo.tolist() == [5, 10] and hi.tolist() == [40, 50]
    w, lo, hi = ob.largest_grid_box_width(inside)
    assert w == 35 and lo.tolist() == [5, 10] and hi.tolist() == [40, 50]


def test_planted_box_3d_14():
    inside = np.zeros((14, 14, 14), dtype=bool)
    inside[1:6, 2:10, 4:13] = True
    vol, lo, hi = ob.largest_grid_box(inside)
    assert vol == 4 * 7 * 8 and lo.tolist() == [1, 2, 4] and hi.tolist() == [5, 9, 12]
    w, _, _ = ob.largest_grid_box_width(inside)
    assert w == 4
    rng = np.random.default_rng(52)
    dense = rng.random((14, 14, 14)) < 0.97  # speed on a full-size grid, result verified by scanning
    vol, lo, hi = ob.largest_grid_box(dense)
    assert dense[lo[0] : hi[0] + 1, lo[1] : hi[1] + 1, lo[2] : hi[2] + 1].all()
    assert vol == np.prod(hi - lo)


def test_l_shape():
    i, j = np.meshgrid(np.arange(10), np.arange(10), indexing="ij")
    inside = ((i <= 8) & (j <= 3)) | ((i <= 3) & (j <= 8))
    vol, lo, hi = ob.largest_grid_box(inside)
    assert vol == 24 and (hi - lo).tolist() in ([8, 3], [3, 8])
    w, lo, hi = ob.largest_grid_box_width(inside)
    assert w == 3 and np.prod(hi - lo) == 24  # ties on width broken by volume
    vol, lo, hi = ob.largest_grid_box(inside, containing=(6, 1))
    assert vol == 24 and lo.tolist() == [0, 0] and hi.tolist() == [8, 3]
    vol, lo, hi = ob.largest_grid_box(inside, containing=(1, 6))
    assert vol == 24 and lo.tolist() == [0, 0] and hi.tolist() == [3, 8]
    vol, lo, hi = ob.largest_grid_box(inside, containing=(6, 6))
    assert vol == 0.0 and lo is None and hi is None
    assert ob.largest_grid_box(np.zeros((5, 5), dtype=bool)) == (0.0, None, None)


def test_against_naive_loops():
    rng = np.random.default_rng(53)
    for _ in range(15):
        g = rng.integers(2, 8, 2)
        inside = rng.random(g) < rng.uniform(0.5, 0.95)
        if not inside.any():
            continue
        assert ob.largest_grid_box(inside)[0] == naive_box_2d(inside)
        assert ob.largest_grid_box_width(inside)[0] == naive_box_2d(inside, "width")
        c = tuple(int(x) for x in np.argwhere(inside)[0])
        assert ob.largest_grid_box(inside, containing=c)[0] == naive_box_2d(inside, containing=c)
        assert ob.largest_grid_box_width(inside, containing=c)[0] == naive_box_2d(inside, "width", containing=c)
    for _ in range(5):
        inside = rng.random(tuple(rng.integers(2, 6, 3))) < 0.85
        if inside.any():
            assert ob.largest_grid_box(inside)[0] == naive_box_3d(inside)


def test_spacing_in_width_objective():
    inside = np.ones((5, 9), dtype=bool)  # 4 x 8 cells
    assert ob.largest_grid_box_width(inside, spacing=(2.0, 1.0))[0] == 8.0
    assert ob.largest_grid_box(inside, spacing=(2.0, 0.5))[0] == 32.0  # (4 * 2) * (8 * 0.5)


def test_grid_largest_box_paper_band():
    # paper object, edges (1, 3): graspable iff 3.5 <= l0 + l1 <= 8.5 (see test_oracle_self.closed_form_13),
    # box [0, 11] x [0, 6].  A rectangle [a, a+w] x [b, b+h] fits iff a + b >= 3.5 and
    # a + b + w + h <= 8.5, so w + h <= 5: max area 2.5^2 = 6.25 and max smallest side 2.5, both
    # attained on the grid of spacing 0.5 (resolution 23 x 13), e.g. [1, 3.5] x [2.5, 5].
    V = o.PAPER_VERTICES
    val, lo, hi = ob.grid_largest_box(V, (1, 3), 0.5, (23, 13))
    assert val == pytest.approx(6.25, rel=1e-12)
    assert lo.sum() == pytest.approx(3.5) and hi.sum() == pytest.approx(8.5)
    val, lo, hi = ob.grid_largest_box(V, (1, 3), 0.5, (23, 13), objective="width")
    assert val == pytest.approx(2.5, rel=1e-12)
    np.testing.assert_allclose(hi - lo, [2.5, 2.5])
    # a coarser grid can only do worse
    assert ob.grid_largest_box(V, (1, 3), 0.5, (12, 7))[0] <= 6.25 + 1e-12


def test_grid_largest_box_custom_inside_and_containing_point():
    big = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]

    def l_shape(P):
        return ((P[:, 0] <= 8 + 1e-9) & (P[:, 1] <= 3 + 1e-9)) | ((P[:, 0] <= 3 + 1e-9) & (P[:, 1] <= 8 + 1e-9))

    val, lo, hi = ob.grid_largest_box(big, (0, 1), 0.5, 11, containing_point=(6.0, 1.0), inside_fn=l_shape)
    assert val == pytest.approx(24.0) and np.allclose(lo, [0, 0]) and np.allclose(hi, [8, 3])
    val, lo, hi = ob.grid_largest_box(big, (0, 1), 0.5, 11, containing_point=(1.5, 6.5), inside_fn=l_shape)
    assert val == pytest.approx(24.0) and np.allclose(lo, [0, 0]) and np.allclose(hi, [3, 8])
    assert ob.grid_largest_box(big, (0, 1), 0.5, 11, containing_point=(6.0, 6.0), inside_fn=l_shape)[1] is None


# ---------------------------------------------------------------------------
# Placement by grid
# ---------------------------------------------------------------------------
def test_grid_min_force_square_opposed():
    # n_i . f_i >= 1 forces |f_i| >= 1, so the stacked norm is >= sqrt(2); opposed unit normal forces
    # (0, 1) at (x, 0) and (0, -1) at (x, 1) are in equilibrium (torques x - x = 0) and attain it.
    val, p = ob.grid_min_force(SQUARE, (0, 2), 0.5, 5)
    assert val == pytest.approx(math.sqrt(2.0), rel=1e-6)
    assert p[0] + p[1] == pytest.approx(1.0)


def test_grid_max_epsilon_square():
    # over a 5 x 5 grid of the square's opposite edges the centred opposed placement is best
    # (any offset adds a torque bias); its value is the closed form of the symmetric test.
    mu = 0.5
    val, p = ob.grid_max_epsilon(SQUARE, (0, 2), mu, 5, "l1")
    assert val == pytest.approx(mu / math.sqrt(mu * mu + 3), rel=1e-12)
    np.testing.assert_allclose(p, [0.5, 0.5])
    val, p = ob.grid_max_epsilon(SQUARE, (0, 2), mu, 5, "linf")
    assert val == pytest.approx(2 * mu / math.sqrt(3 + 4 * mu * mu), rel=1e-12)
    np.testing.assert_allclose(p, [0.5, 0.5])
    assert ob.grid_max_epsilon(SQUARE, (0, 1), mu, 4, "l1") == (0.0, None)
