"""Cross-checks of ``graspregion`` against the independent oracles in ``oracles.py``.

Tolerances
----------
* ``DELTA = 1e-6 * max(L)``: placements closer than this to any oracle
  hyperplane ``g_j = 0`` or box face are excluded from strict membership
  comparisons (the region boundary lies in the union of those sets, so
  points farther away have unambiguous membership).  Empirically the direct
  LP residual outside the region is >= ~0.015 * distance, far above
  ``oracles.LP_TOL = 1e-9`` at distance ``DELTA``.
* Near-boundary probes sit at ``+-EPS_OFFSET = 1e-4 * max(L)`` (and 10x
  that) along segments bisected to the boundary.
* Sets of span vectors / force-cone directions / vertices are compared with
  max-abs tolerances 1e-9 / NNLS rtol 1e-7 / 1e-6 * (1 + max L).
"""

import functools
import itertools
import pathlib
import sys
import zlib

import numpy as np
import pytest

try:
    import graspregion as gr
except ModuleNotFoundError:  # running from a checkout without installing the package
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
    import graspregion as gr
import oracles as o

DELTA_REL = 1e-6
EPS_OFFSET_REL = 1e-4

CASES = {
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
CASE_IDS = list(CASES)
MAX_CANDIDATES = 4  # per case, for the expensive per-candidate checks
MAX_PIECES = 60  # per candidate, for the polytope-vertex comparison


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------
def seed_of(*parts) -> int:
    return zlib.crc32(repr(parts).encode())


@functools.cache
def polygon(case):
    return gr.Polygon(np.asarray(CASES[case][0], dtype=float))


@functools.cache
def analysis(case):
    _, mu, n = CASES[case]
    return gr.analyze(polygon(case), n, mu)


def selected_candidates(case, k=MAX_CANDIDATES):
    cands = list(analysis(case).candidates)
    step = max(1, len(cands) // k)
    return cands[::step][:k]


@functools.cache
def oracle(case, edges):
    """Oracle span vectors, hyperplanes and lengths for an edge tuple."""
    V, mu, _ = CASES[case]
    H, A, b = o.oracle_hyperplanes(V, edges, mu)
    L = o.contact_setup(V, edges, mu)[2]
    return H, A, b, L


def robust_mask(case, edges, P):
    _, A, b, L = oracle(case, edges)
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
    V, mu, _ = CASES[case]
    _, A, b, L = oracle(case, edges)
    rng = np.random.default_rng(seed_of(case, edges, graspable, seed))
    P = rng.uniform(size=(400, len(L))) * L
    far = o.boundary_distance(P, A, b, L) > margin_rel * L.max()
    lab = o.direct_graspable_batch(V, edges, P[far], mu)
    return P[far][lab == graspable][:k]


# ---------------------------------------------------------------------------
# screening and analysis bookkeeping
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("case", CASE_IDS)
def test_screen_matches_direct_screen(case):
    V, mu, n = CASES[case]
    got = [tuple(int(i) for i in e) for e in gr.screen(polygon(case), n, mu)]
    assert got == o.direct_screen(V, n, mu)


@pytest.mark.parametrize("case", CASE_IDS)
def test_analyze_partitions_combinations(case):
    V, mu, n = CASES[case]
    an = analysis(case)
    cand = [tuple(int(i) for i in c.edges) for c in an.candidates]
    rej = {tuple(int(i) for i in e) for e in an.rejected}
    expected = o.direct_screen(V, n, mu)
    assert cand == expected
    assert rej == set(itertools.combinations(range(len(V)), n)) - set(expected)


def test_paper_two_finger_candidates_include_the_wedge():
    """The paper lists only its edges 1-3 and 2-4; edges 2-3 (ours (1,2)) also pass."""
    an = analysis("paper-mu0.5-n2")
    assert [tuple(c.edges) for c in an.candidates] == [(0, 2), (1, 2), (1, 3)]
    reg = {tuple(c.edges): c.region for c in an.candidates}[(1, 2)]
    assert reg.contains(np.array([7.0, 4.0]))
    assert reg.volume == pytest.approx(25 / (6 * np.sqrt(2)), rel=1e-9)


# ---------------------------------------------------------------------------
# span vectors and hyperplanes
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("case", CASE_IDS)
def test_span_vectors_equal_brute_force(case):
    V, mu, n = CASES[case]
    for c in analysis(case).candidates:
        H = np.asarray(c.span_vectors, dtype=float)
        Hb = oracle(case, tuple(c.edges))[0]
        assert H.ndim == 2 and H.shape[0] == 2 * n
        assert H.min() >= -1e-12
        np.testing.assert_allclose(H.max(axis=0), 1.0, atol=1e-12)
        E1 = o.force_matrix_E1(V, tuple(c.edges), mu)
        np.testing.assert_allclose(E1 @ H, 0.0, atol=1e-9)
        if H.shape[1] > 1:  # no duplicate columns
            d = np.max(np.abs(H[:, :, None] - H[:, None, :]), axis=0)
            assert d[np.triu_indices(H.shape[1], 1)].min() > 1e-9
        assert column_sets_equal(H, Hb, 1e-9), (c.edges, H.round(4), Hb.round(4))


@pytest.mark.parametrize("case", CASE_IDS)
def test_region_hyperplanes_are_moments_of_span_vectors(case):
    V, mu, n = CASES[case]
    for c in analysis(case).candidates:
        E = tuple(c.edges)
        H = np.asarray(c.span_vectors, dtype=float)
        A, b = np.asarray(c.region.A, float), np.asarray(c.region.b, float)
        assert A.shape == (n, H.shape[1]) and b.shape == (H.shape[1],)
        Am, bm = o.hyperplanes_from_span(V, E, mu, H)
        np.testing.assert_allclose(np.asarray(c.region.lengths, float), oracle(case, E)[3], rtol=1e-12)
        for j in range(H.shape[1]):
            theirs = np.append(A[:, j], b[j])
            mine = np.append(Am[:, j], bm[j])
            scale = theirs @ mine / (mine @ mine)
            assert scale > 0
            np.testing.assert_allclose(theirs, scale * mine, atol=1e-9 * np.abs(theirs).max())


def test_paper_three_finger_span_vectors_and_points():
    c = {tuple(x.edges): x for x in analysis("paper-mu0.5-n3").candidates}[(0, 1, 3)]
    exact = np.array([[0, 0, 0, 1, 0, 1], [0, 0, 1, 0, 1, 0], [0, 0.8, 0, 0.6, 1, 0], [0.8, 0, 0, 1, 0.6, 0]], float).T
    assert column_sets_equal(c.span_vectors, exact, 1e-9)
    assert not c.region.contains(np.array([1.0, 8.0, 5.0]))  # l_b, eq. (47)
    assert c.region.contains(np.array([2.016, 6.191, 1.300]))  # l_a, eq. (45)


# ---------------------------------------------------------------------------
# region membership
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("case", CASE_IDS)
def test_membership_random_placements(case):
    V, mu, _ = CASES[case]
    compared = 0
    for c in selected_candidates(case):
        E = tuple(c.edges)
        L = oracle(case, E)[3]
        rng = np.random.default_rng(seed_of(case, E, "random"))
        P = rng.uniform(size=(250, len(E))) * L
        want = o.direct_graspable_batch(V, E, P, mu)
        got = contains_many(c.region, P)
        keep = robust_mask(case, E, P)
        assert keep.sum() >= 200
        assert np.array_equal(got[keep], want[keep]), (E, mismatch_report(P[keep], got[keep], want[keep]))
        single = c.region.contains(P[0])
        assert isinstance(single, (bool, np.bool_)) and (not keep[0] or bool(single) == want[0])
        compared += keep.sum()
    assert compared >= 200


@pytest.mark.parametrize("case", [k for k in CASE_IDS if CASES[k][1] > 0 or k.startswith("rect")])
def test_membership_near_boundary(case):
    """Segments from graspable to ungraspable placements are bisected to the
    boundary with the direct LP (batched); probes at +-1e-4 and +-1e-3 max(L)
    along the segment are labelled by the direct LP."""
    V, mu, _ = CASES[case]
    probes_inside = probes_outside = 0
    for c in selected_candidates(case, 3):
        E = tuple(c.edges)
        L = oracle(case, E)[3]
        rng = np.random.default_rng(seed_of(case, E, "bisect"))
        P = rng.uniform(size=(300, len(E))) * L
        lab = o.direct_graspable_batch(V, E, P, mu)
        if lab.all() or not lab.any():
            continue
        a = P[lab][rng.integers(0, lab.sum(), 12)]
        b = P[~lab][rng.integers(0, (~lab).sum(), 12)]
        lo, hi = a.copy(), b.copy()
        for _ in range(28):
            mid = 0.5 * (lo + hi)
            m = o.direct_graspable_batch(V, E, mid, mu)
            lo[m], hi[~m] = mid[m], mid[~m]
        p = 0.5 * (lo + hi)
        u = (b - a) / np.linalg.norm(b - a, axis=1)[:, None]
        eps = EPS_OFFSET_REL * L.max()
        Q = np.vstack([p + s * eps * u for s in (-10, -1, 1, 10)])
        want = o.direct_graspable_batch(V, E, Q, mu)
        got = contains_many(c.region, Q)
        keep = robust_mask(case, E, Q)
        assert np.array_equal(got[keep], want[keep]), (E, mismatch_report(Q[keep], got[keep], want[keep]))
        probes_inside += (want & keep).sum()
        probes_outside += (~want & keep).sum()
    assert probes_inside >= 10 and probes_outside >= 10


@pytest.mark.parametrize("case", ["paper-mu0.5-n3", "pentagon-mu0.3-n2", "hexagon-mu0.8-n3"])
def test_membership_outside_box_is_false(case):
    V, mu, _ = CASES[case]
    for c in selected_candidates(case, 2):
        E = tuple(c.edges)
        L = oracle(case, E)[3]
        inside = deep_placements(case, E, True, 5)
        assert len(inside)
        out = []
        for p in inside:
            for i in range(len(E)):
                q = p.copy()
                q[i] = -0.01 * L[i]
                out.append(q)
                q = p.copy()
                q[i] = 1.01 * L[i]
                out.append(q)
        out = np.array(out)
        assert not o.direct_graspable_batch(V, E, out, mu).any()
        assert not contains_many(c.region, out).any()
        assert contains_many(c.region, inside).all()


@pytest.mark.parametrize(
    "case, edges, on_line",
    [
        # mu = 0, parallel opposite edges: graspable iff the normals are collinear, l0 + l1 = 6
        ("paper-mu0-n2", (1, 3), lambda s: np.array([s, 6.0 - s])),
        # mu = 1, 90-degree corner: the single span vector gives the line l0 + l1 = 5
        ("paper-mu1-n2", (0, 1), lambda s: np.array([s, 5.0 - s])),
    ],
)
def test_measure_zero_regions_are_closed(case, edges, on_line):
    V, mu, _ = CASES[case]
    c = {tuple(x.edges): x for x in analysis(case).candidates}[edges]
    on = np.array([on_line(s) for s in (0.5, 1.0, 2.0, 2.5, 4.0)])
    off = np.vstack([on + [0.0, 1e-3], on - [0.0, 1e-3]])
    assert o.direct_graspable_batch(V, edges, on, mu).all()
    assert not o.direct_graspable_batch(V, edges, off, mu).any()
    assert contains_many(c.region, on).all()
    assert not contains_many(c.region, off).any()
    assert c.region.volume == pytest.approx(0.0, abs=1e-9)
    for p in on[:2]:
        F = np.asarray(gr.force_cone(polygon(case), edges, p, mu), float)
        assert F.shape[0] == 4 and F.shape[1] >= 1
        R = o.reference_force_cone(V, edges, p, mu)
        assert all(o.in_cone(R, f) for f in F.T) and all(o.in_cone(F, r) for r in R.T)


# ---------------------------------------------------------------------------
# volume
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("case", CASE_IDS)
def test_volume_matches_exact_reference(case):
    V, mu, _ = CASES[case]
    for c in analysis(case).candidates:
        E = tuple(c.edges)
        box = float(np.prod(oracle(case, E)[3]))
        ref = o.exact_volume_reference(V, E, mu)
        assert c.region.volume == pytest.approx(ref, rel=1e-6, abs=1e-9 * box), E


@pytest.mark.parametrize("case", [k for k in CASE_IDS if CASES[k][1] > 0])
def test_volume_matches_monte_carlo(case):
    V, mu, _ = CASES[case]
    for c in selected_candidates(case, 2):
        E = tuple(c.edges)
        est, se = o.monte_carlo_volume(V, E, mu, 1500, np.random.default_rng(seed_of(case, E, "mc")))
        assert abs(c.region.volume - est) <= 4 * se, (E, c.region.volume, est, se)


@pytest.mark.parametrize(
    "case, edges, volume",
    [
        ("paper-mu0.5-n2", (1, 3), 66 - 3.5**2 / 2 - 33.0),  # 3.5 <= l0 + l1 <= 8.5
        ("paper-mu0.5-n2", (1, 2), 25 / (6 * np.sqrt(2))),
        ("paper-mu0.5-n2", (0, 2), 49 * np.sqrt(2) / 24),
        ("paper-mu0-n2", (1, 3), 0.0),
        ("rectangle-mu0-n4", (0, 1, 2, 3), 288.0),  # (l0+l2-6)(l1+l3-4) <= 0
    ],
)
def test_volume_closed_forms(case, edges, volume):
    c = {tuple(x.edges): x for x in analysis(case).candidates}[edges]
    assert c.region.volume == pytest.approx(volume, rel=1e-9, abs=1e-9)


# ---------------------------------------------------------------------------
# pieces
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("case", CASE_IDS)
def test_pieces(case):
    V, mu, n = CASES[case]
    for c in selected_candidates(case, 2 if n >= 4 else MAX_CANDIDATES):
        E = tuple(c.edges)
        L = oracle(case, E)[3]
        tol = 1e-6 * (1 + L.max())
        rng = np.random.default_rng(seed_of(case, E, "pieces"))
        pieces = list(c.region.pieces)
        if np.asarray(c.span_vectors).shape[1] >= 2:
            assert len(pieces) >= 1
        all_vertices, interior = [], []
        # vertex checks on at most MAX_PIECES pieces (seeded choice); the union check uses all
        chosen = rng.permutation(len(pieces))[:MAX_PIECES]
        for pc in (pieces[i] for i in chosen):
            A, b = np.asarray(pc.A, float), np.asarray(pc.b, float)
            Vt = np.asarray(pc.vertices, float)
            assert Vt.ndim == 2 and Vt.shape[1] == n and len(Vt) >= 1
            ref = o.polytope_vertices_reference(A, b)
            assert row_sets_equal(Vt, ref, tol), (E, Vt.round(4), ref.round(4))
            assert np.all(Vt >= -tol) and np.all(Vt <= L + tol)
            all_vertices.append(Vt)
            w = rng.dirichlet(np.ones(len(Vt)), size=5)
            interior.append(w @ Vt)
        if not pieces:
            continue
        Vall, Iall = np.vstack(all_vertices), np.vstack(interior)
        assert o.direct_graspable_batch(V, E, Vall, mu).all(), E
        assert o.direct_graspable_batch(V, E, Iall, mu).all(), E
        assert contains_many(c.region, Vall).all(), E  # closed region

        P = rng.uniform(size=(200, n)) * L

        def in_union(X, pieces=pieces):
            out = np.zeros(len(X), dtype=bool)
            for pc in pieces:
                A, b = np.asarray(pc.A, float), np.asarray(pc.b, float)
                slack = 1e-9 * (np.linalg.norm(A, axis=1) * (1 + np.abs(X).max()) + np.abs(b))
                out |= np.all(X @ A.T <= b + slack, axis=1)
            return out

        keep = robust_mask(case, E, P)
        uni, got = in_union(P), contains_many(c.region, P)
        want = o.direct_graspable_batch(V, E, P, mu)
        assert np.array_equal(uni[keep], got[keep]), (E, mismatch_report(P[keep], uni[keep], got[keep]))
        assert np.array_equal(uni[keep], want[keep]), E


# ---------------------------------------------------------------------------
# force cone
# ---------------------------------------------------------------------------
def check_force_generators(V, E, l, mu, F):
    r = o.contact_points(V, E, l)
    _, t, _, _, nn = o.contact_setup(V, E, mu)
    R = o.object_scale(V)
    for f in F.T:
        ff = f.reshape(len(E), 2)
        s = np.abs(f).max()
        assert s > 0
        assert np.linalg.norm(ff.sum(axis=0)) <= 1e-9 * s
        assert abs(o.cross2(r, ff).sum()) <= 1e-9 * s * R
        assert np.all(np.abs((ff * t).sum(axis=1)) <= mu * (ff * nn).sum(axis=1) + 1e-9 * s)


@pytest.mark.parametrize("case", [k for k in CASE_IDS if CASES[k][1] > 0])
def test_force_cone_against_reference(case):
    V, mu, n = CASES[case]
    checked = 0
    for c in selected_candidates(case, 3):
        E = tuple(c.edges)
        for l in deep_placements(case, E, True, 2):
            F = np.asarray(gr.force_cone(polygon(case), E, l, mu), float)
            assert F.ndim == 2 and F.shape[0] == 2 * n and F.shape[1] >= 1
            check_force_generators(V, E, l, mu, F)
            Rf = o.reference_force_cone(V, E, l, mu)
            assert all(o.in_cone(Rf, f) for f in F.T), (E, l)
            assert all(o.in_cone(F, g) for g in Rf.T), (E, l)
            checked += 1
        for l in deep_placements(case, E, False, 2):
            F = np.asarray(gr.force_cone(polygon(case), E, l, mu))
            assert F.shape == (2 * n, 0), (E, l)
            checked += 1
    assert checked >= 4


def test_force_cone_paper_la():
    la = np.array([2.015625, 49.5333333333333 / 8, 1.3])
    F = np.asarray(gr.force_cone(polygon("paper-mu0.5-n3"), (0, 1, 3), la, 0.5), float)
    Rf = o.reference_force_cone(o.PAPER_VERTICES, (0, 1, 3), la, 0.5)
    assert Rf.shape[1] == 4
    assert all(o.in_cone(Rf, f) for f in F.T) and all(o.in_cone(F, g) for g in Rf.T)
    Fb = np.asarray(gr.force_cone(polygon("paper-mu0.5-n3"), (0, 1, 3), np.array([1.0, 8.0, 5.0]), 0.5))
    assert Fb.shape == (6, 0)


# ---------------------------------------------------------------------------
# minimum-norm forces
# ---------------------------------------------------------------------------
MIN_NORM_CASES = [
    "paper-mu0.5-n2",
    "paper-mu0.5-n3",
    "paperCW-mu0.5-n3",
    "pentagon-mu0.3-n3",
    "hexagon-mu0.8-n2",
    "rectangle-mu0.2-n3",
]


def _check_min_norm(case, E, l, wrench, min_normal):
    V, mu, n = CASES[case]
    ref = o.reference_min_norm_forces(V, E, l, mu, wrench=wrench, min_normal=min_normal)
    if ref is None:
        with pytest.raises(gr.NotGraspable):
            gr.min_norm_forces(polygon(case), E, l, mu, wrench=wrench, min_normal=min_normal)
        return False
    F = np.asarray(gr.min_norm_forces(polygon(case), E, l, mu, wrench=wrench, min_normal=min_normal), float)
    assert F.shape == (n, 2)
    assert np.sum(F**2) == pytest.approx(ref[1], rel=1e-6), (E, l, wrench)
    fr, tr, cv, mn = o.equilibrium_residuals(V, E, l, mu, F, wrench)
    size = 1.0 + np.abs(F).sum()
    assert fr <= 1e-6 * size
    assert tr <= 1e-6 * size * o.object_scale(V)
    assert cv <= 1e-6 * size
    assert mn >= min_normal * (1 - 1e-6)
    return True


@pytest.mark.parametrize("case", MIN_NORM_CASES)
def test_min_norm_forces_against_cvxpy(case):
    V, mu, _ = CASES[case]
    solved = 0
    for c in selected_candidates(case, 2):
        E = tuple(c.edges)
        for l in deep_placements(case, E, True, 2, margin_rel=5e-2):
            for w in [(0.0, 0.0, 0.0), o.gravity_wrench(V)]:
                for mn in (1.0, 2.5):
                    solved += _check_min_norm(case, E, l, w, mn)
        for l in deep_placements(case, E, False, 1):
            with pytest.raises(gr.NotGraspable):
                gr.min_norm_forces(polygon(case), E, l, mu)
    assert solved >= 4


def test_min_norm_forces_paper_points():
    case = "paper-mu0.5-n3"
    la = np.array([2.015625, 49.5333333333333 / 8, 1.3])
    assert _check_min_norm(case, (0, 1, 3), la, (0.0, 0.0, 0.0), 1.0)
    assert _check_min_norm(case, (0, 1, 3), la, o.gravity_wrench(o.PAPER_VERTICES), 1.0)
    with pytest.raises(gr.NotGraspable):
        gr.min_norm_forces(polygon(case), (0, 1, 3), np.array([1.0, 8.0, 5.0]), 0.5)
    # closed form: contacts (5,2), (5,7) -> f = (0, 1), (0, -1)
    F = np.asarray(gr.min_norm_forces(polygon(case), (1, 3), np.array([3.0, 3.0]), 0.5), float)
    np.testing.assert_allclose(F, [[0, 1], [0, -1]], atol=1e-6)


# ---------------------------------------------------------------------------
# exceptions
# ---------------------------------------------------------------------------
def test_exceptions():
    assert issubclass(gr.GraspRegionError, ValueError)
    for exc in (gr.InvalidPolygon, gr.NotGraspable, gr.SolverError):
        assert issubclass(exc, Exception)
    with pytest.raises(gr.InvalidPolygon):
        gr.Polygon([(0.0, 0.0), (1.0, 0.0)])
    with pytest.raises(gr.InvalidPolygon):
        gr.Polygon([(0.0, 0.0), (2.0, 2.0), (2.0, 0.0), (0.0, 2.0)])  # bow-tie
