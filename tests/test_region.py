"""Step 4, the graspable finger position region (graspregion/region.py): membership, volume, pieces.

Independent references: the direct contact-force LP, exact volumes from the oracle's own
hyperplanes and Monte Carlo (tests/oracles), an integral over slices (tests/helpers.py), and
closed forms derived here. Both reductions (vertex enumeration and the paper's LP method) give the
same regions.
"""

import subprocess
import sys
from fractions import Fraction

import numpy as np
import oracles as o
import pytest
from helpers import (
    EPS_OFFSET_REL,
    MAX_CANDIDATES,
    MAX_PIECES,
    ORACLE_CASE_IDS,
    ORACLE_CASES,
    PAPER_VERTICES,
    case_analysis,
    case_oracle,
    case_polygon,
    contains_many,
    deep_placements,
    friction_coefficients,
    integrated_volume,
    mismatch_report,
    random_polygon,
    robust_mask,
    row_sets_equal,
    seed_of,
    selected_candidates,
    simple_polygons,
)
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.optimize import lsq_linear
from scipy.stats import binomtest

import graspregion as gr
from graspregion.cone import span_vectors
from graspregion.hyperplanes import boundary_hyperplanes
from graspregion.screening import SCREEN_TOL, equilibrium_margins
from graspregion.tolerances import LP_RTOL, VERTEX_RTOL

# ------------------------------------------------------------------------------ degenerate cases


def test_single_span_vector_gives_a_measure_zero_segment():
    """Unit square, mu = 1, bottom and right edges: the cones touch along 45 degrees only, J = 1.

    The fingers balance only when the line between them is at 45 degrees: (1, l1) - (l0, 0) is
    parallel to (1, 1), i.e. l0 + l1 = 1.
    """
    polygon = gr.Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])
    candidate = gr.analyze(polygon, 2, 1.0).candidate((0, 1))
    assert candidate.span_vectors.shape == (4, 1)
    region = candidate.region
    assert region.volume == 0.0
    (piece,) = region.pieces
    assert piece.dim == 1 and piece.side == 0
    np.testing.assert_allclose(sorted(map(tuple, piece.vertices)), [(0, 1), (1, 0)], atol=1e-9)
    t = np.linspace(0, 1, 11)
    on_line = np.column_stack([t, 1 - t])
    assert region.contains(on_line).all()
    assert not region.contains(on_line + [1e-4, 0]).any()
    assert not region.contains(on_line - [1e-4, 0])[1:].any()
    assert region.contains([0.3 + 1e-11, 0.7])  # within the closed-region tolerance


def test_mu_zero_antiparallel_edges_give_the_facing_line():
    """Rectangle, mu = 0: the fingers must face each other across it: x0 = 4 - l2, l0 + l2 = 4."""
    polygon = gr.Polygon([(0, 0), (4, 0), (4, 2), (0, 2)])
    candidate = gr.analyze(polygon, 2, 0.0).candidate((0, 2))
    assert candidate.span_vectors.shape == (4, 4)  # k11 = k21 etc.: four rays, one line of action
    region = candidate.region
    assert np.allclose(
        region.moment_A / np.linalg.norm(region.moment_A, axis=0),
        region.moment_A[:, :1] / np.linalg.norm(region.moment_A[:, 0]),
    )
    assert region.volume == 0.0
    (piece,) = region.pieces
    assert piece.dim == 1
    assert region.contains([[1, 3], [3, 1], [0, 4]]).all()
    assert not region.contains([[1, 2.9], [2, 2.1]]).any()


def test_candidate_with_empty_region():
    """Opposite parallel edges that do not face each other: forces balance (screening passes) but
    no placement balances the moment. Bottom edge x in [0, 1] at y = 0, top edge x in [10, 11] at
    y = 1; with mu = 0.1 the line between fingers may lean 0.1 per unit height, the offset is >= 9."""
    polygon = gr.Polygon([(0, 0), (1, 0), (11, 1), (10, 1)])
    analysis = gr.analyze(polygon, 2, 0.1)
    candidate = analysis.candidate((0, 2))
    region = candidate.region
    assert region.pieces == [] and region.is_empty
    assert region.volume == 0.0
    grid = np.stack(np.meshgrid(np.linspace(0, 1, 30), np.linspace(0, 1, 30)), axis=-1).reshape(-1, 2)
    assert not region.contains(grid).any()
    assert gr.force_cone(polygon, (0, 2), [0.5, 0.5], 0.1).shape == (4, 0)
    with pytest.raises(gr.NotGraspable):
        gr.min_norm_forces(polygon, (0, 2), [0.5, 0.5], 0.1)


def test_contains_shapes_and_errors(paper):
    region = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3)).region
    assert region.contains([2.016, 6.192, 1.3]) is True
    result = region.contains(np.array([[2.016, 6.192, 1.3], [1, 8, 5]]))
    assert result.dtype == bool and result.tolist() == [True, False]
    assert region.contains(np.zeros((0, 3))).shape == (0,)
    assert not region.contains([-0.1, 6.0, 1.0])  # outside the edge box
    with pytest.raises(gr.GraspRegionError, match="shape"):
        region.contains([1.0, 2.0])


def test_region_is_closed_at_box_faces_and_hyperplanes(paper):
    region = gr.analyze(paper, 2, 0.5).candidate((1, 3)).region
    # Vertices of eq. 35 lie on box faces and boundary lines; all are in the closed region.
    assert region.contains(np.array([(8.5, 0.0), (2.5, 6.0), (0.0, 6.0), (0.0, 3.5), (3.5, 0.0)])).all()
    assert not region.contains([8.5 + 1e-6, 0.0])
    assert not region.contains([3.5 - 1e-6, 0.0])


RECTANGLE = [(0, 0), (4, 0), (4, 2), (0, 2)]


def test_single_span_vector_is_decided_within_tolerance():
    square = gr.Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])
    region = gr.analyze(square, 2, 1.0).candidate((0, 1)).region
    tol = region.tol
    normal = region.moment_A[:, 0] / np.linalg.norm(region.moment_A[:, 0])
    on = np.array([0.4, 0.6])
    assert region.contains(on + 0.5 * tol * normal) and region.contains(on - 0.5 * tol * normal)
    assert not region.contains(on + 3 * tol * normal) and not region.contains(on - 3 * tol * normal)


def test_collinear_consecutive_vertices_make_separate_edges():
    """Bottom split at (1, 0) into edges 0 and 1, top edge 3, mu = 0: forces are vertical, so the
    top finger must sit between the two bottom ones, x0 <= x3 <= x1, i.e. l0 <= 2 - l3 <= 1 + l1.
    The graspable volume is the integral of (1 + l1 - l0) over the unit square: exactly 1."""
    polygon = gr.Polygon([(0, 0), (1, 0), (2, 0), (2, 1), (0, 1)])
    assert (0, 1) not in gr.screen(polygon, 2, 0.5)  # same normal
    region = gr.analyze(polygon, 3, 0.0).candidate((0, 1, 3)).region
    assert region.volume == pytest.approx(1.0, abs=1e-12)
    assert region.contains([1.0, 0.0, 1.0])  # all three at x = 1: the shared vertex and above it
    assert region.contains([0.2, 0.3, 1.0]) and not region.contains([0.2, 0.3, 1.9])


def test_thin_sliver_matches_the_direct_lp(rng):
    vertices = np.array([(0.0, 0.0), (1.0, 0.0), (0.5, 1e-5)])
    polygon = gr.Polygon(vertices)
    for fingers in (2, 3):
        for candidate in gr.analyze(polygon, fingers, 0.5).candidates:
            region = candidate.region
            points = rng.uniform(0, region.lengths, size=(300, fingers))
            keep = far_from_boundary(region, points, polygon, margin=1e-5)
            direct = o.direct_graspable_batch(vertices, candidate.edges, points[keep], 0.5)
            np.testing.assert_array_equal(region.contains(points[keep]), direct)
            reference = o.exact_volume_reference(vertices, candidate.edges, 0.5)
            assert region.volume == pytest.approx(reference, rel=1e-6, abs=1e-9 * region.box_volume)


def test_very_large_friction_makes_almost_everything_graspable(paper):
    """With mu = 1e6 the cones are half-planes to within 1e-6 rad: every pair of edges of the
    convex quadrilateral passes screening, and almost every placement is graspable (the chord
    between two contacts of a convex object points into it at both ends)."""
    analysis = gr.analyze(paper, 2, 1e6)
    assert len(analysis.candidates) == 6
    for candidate in analysis.candidates:
        assert candidate.region.fill_fraction > 0.9999
    with pytest.raises(gr.InvalidInput, match="above 1e"):
        gr.screen(paper, 2, 1e7)


# ------------------------------------------------------------------------------ volume


def polygons():
    rng = np.random.default_rng(7)
    yield "paper", np.array(PAPER_VERTICES)
    yield "paper-cw", np.array(PAPER_VERTICES)[::-1]
    yield "convex", random_polygon(rng, 7, convex=True, angles="sorted", radius=3.0)
    yield "star", random_polygon(rng, 8, radius=2.0)


@pytest.mark.parametrize(("name", "vertices"), list(polygons()))
@pytest.mark.parametrize("fingers", [2, 3])
def test_volume_matches_integrated_slices(name, vertices, fingers):
    polygon = gr.Polygon(vertices)
    analysis = gr.analyze(polygon, fingers, 0.4)
    checked = 0
    for candidate in analysis.candidates[:6]:
        region = candidate.region
        expected = integrated_volume(
            region.moment_A, region.moment_b, region.lengths, samples=20000 if fingers == 2 else 250000
        )
        assert region.volume == pytest.approx(expected, rel=2e-4, abs=2e-5 * region.box_volume)
        checked += 1
    assert checked > 0


def test_volume_of_failing_sets_and_region_partition_the_box(paper):
    for candidate in gr.analyze(paper, 3, 0.5).candidates:
        region = candidate.region
        failing = [p.volume for p in region.failing_sets if p is not None]
        assert region.volume + sum(failing) == pytest.approx(region.box_volume, rel=1e-12)
        assert 0 < region.volume < region.box_volume


def test_failing_sets_are_where_all_hyperplanes_share_a_sign(paper, rng):
    region = gr.analyze(paper, 3, 0.5).candidate((0, 2, 3)).region
    above, below = region.failing_sets
    points = rng.uniform(0, region.lengths, size=(4000, 3))
    g = points @ region.moment_A + region.moment_b
    strictly_above = np.all(g > 1e-6, axis=1)
    strictly_below = np.all(g < -1e-6, axis=1)
    assert strictly_above.any() and strictly_below.any()
    if above is not None:
        np.testing.assert_array_equal(above.contains(points[strictly_above]), True)
    if below is not None:
        np.testing.assert_array_equal(below.contains(points[strictly_below]), True)
    inside = region.contains(points)
    assert not np.any(inside & (strictly_above | strictly_below))
    assert np.all(inside | np.all(g > -1e-9, axis=1) | np.all(g < 1e-9, axis=1))


@pytest.mark.parametrize("case", ORACLE_CASE_IDS)
def test_volume_matches_exact_reference(case):
    V, mu, _ = ORACLE_CASES[case]
    for c in case_analysis(case).candidates:
        E = tuple(c.edges)
        box = float(np.prod(case_oracle(case, E)[3]))
        ref = o.exact_volume_reference(V, E, mu)
        assert c.region.volume == pytest.approx(ref, rel=1e-6, abs=1e-9 * box), E


@pytest.mark.parametrize("case", [k for k in ORACLE_CASE_IDS if ORACLE_CASES[k][1] > 0])
def test_volume_matches_monte_carlo(case):
    V, mu, _ = ORACLE_CASES[case]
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
    c = {tuple(x.edges): x for x in case_analysis(case).candidates}[edges]
    assert c.region.volume == pytest.approx(volume, rel=1e-9, abs=1e-9)


# ------------------------------------------------------------------------------ pieces


@pytest.mark.parametrize(("name", "vertices"), list(polygons()))
def test_union_of_pieces_is_the_region(name, vertices, rng):
    polygon = gr.Polygon(vertices)
    for candidate in gr.analyze(polygon, 3, 0.6).candidates[:4]:
        region = candidate.region
        points = rng.uniform(0, region.lengths, size=(3000, 3))
        union = np.zeros(len(points), dtype=bool)
        for piece in region.pieces:
            union |= piece.contains(points)
        np.testing.assert_array_equal(union, region.contains(points))


def test_piece_vertices_are_basic_feasible_points(paper):
    for candidate in gr.analyze(paper, 3, 0.5).candidates:
        region = candidate.region
        for piece in region.pieces:
            slack = piece.b_ub - piece.vertices @ piece.A_ub.T
            assert slack.min() >= -1e-9
            for vertex_slack in slack:
                active = piece.A_ub[np.abs(vertex_slack) <= 1e-9]
                assert np.linalg.matrix_rank(active, tol=1e-9) == 3  # n independent active facets
            assert region.contains(piece.vertices).all()
            np.testing.assert_allclose(np.linalg.norm(piece.A_ub, axis=1), 1.0)
            assert piece.contains(piece.interior_point)


def test_pieces_are_irredundant(paper):
    """Dropping any inequality of a piece lets an LP go strictly beyond it."""
    from scipy.optimize import linprog

    region = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3)).region
    for piece in region.pieces:
        for i in range(len(piece.b_ub)):
            others = np.delete(np.arange(len(piece.b_ub)), i)
            result = linprog(
                -piece.A_ub[i], A_ub=piece.A_ub[others], b_ub=piece.b_ub[others], bounds=(None, None), method="highs"
            )
            assert result.status in (0, 3)
            if result.status == 0:
                assert -result.fun > piece.b_ub[i] + 1e-9


@pytest.mark.parametrize("case", ORACLE_CASE_IDS)
def test_pieces(case):
    V, mu, n = ORACLE_CASES[case]
    for c in selected_candidates(case, 2 if n >= 4 else MAX_CANDIDATES):
        E = tuple(c.edges)
        L = case_oracle(case, E)[3]
        tol = 1e-6 * (1 + L.max())
        rng = np.random.default_rng(seed_of(case, E, "pieces"))
        pieces = list(c.region.pieces)
        if np.asarray(c.span_vectors).shape[1] >= 2:
            assert len(pieces) >= 1
        all_vertices, interior = [], []
        # vertex checks on at most MAX_PIECES pieces (seeded choice); the union check uses all
        chosen = rng.permutation(len(pieces))[:MAX_PIECES]
        for pc in (pieces[i] for i in chosen):
            A, b = np.asarray(pc.A_ub, float), np.asarray(pc.b_ub, float)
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
                A, b = np.asarray(pc.A_ub, float), np.asarray(pc.b_ub, float)
                slack = 1e-9 * (np.linalg.norm(A, axis=1) * (1 + np.abs(X).max()) + np.abs(b))
                out |= np.all(X @ A.T <= b + slack, axis=1)
            return out

        keep = robust_mask(case, E, P)
        uni, got = in_union(P), contains_many(c.region, P)
        want = o.direct_graspable_batch(V, E, P, mu)
        assert np.array_equal(uni[keep], got[keep]), (E, mismatch_report(P[keep], uni[keep], got[keep]))
        assert np.array_equal(uni[keep], want[keep]), E


# ------------------------------------------------------------------------------ membership


@pytest.mark.parametrize("case", ORACLE_CASE_IDS)
def test_membership_random_placements(case):
    V, mu, _ = ORACLE_CASES[case]
    compared = 0
    for c in selected_candidates(case):
        E = tuple(c.edges)
        L = case_oracle(case, E)[3]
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


@pytest.mark.parametrize("case", [k for k in ORACLE_CASE_IDS if ORACLE_CASES[k][1] > 0 or k.startswith("rect")])
def test_membership_near_boundary(case):
    """Segments from graspable to ungraspable placements are bisected to the
    boundary with the direct LP (batched); probes at +-1e-4 and +-1e-3 max(L)
    along the segment are labelled by the direct LP."""
    V, mu, _ = ORACLE_CASES[case]
    probes_inside = probes_outside = 0
    for c in selected_candidates(case, 3):
        E = tuple(c.edges)
        L = case_oracle(case, E)[3]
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
    V, mu, _ = ORACLE_CASES[case]
    for c in selected_candidates(case, 2):
        E = tuple(c.edges)
        L = case_oracle(case, E)[3]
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
    V, mu, _ = ORACLE_CASES[case]
    c = {tuple(x.edges): x for x in case_analysis(case).candidates}[edges]
    on = np.array([on_line(s) for s in (0.5, 1.0, 2.0, 2.5, 4.0)])
    off = np.vstack([on + [0.0, 1e-3], on - [0.0, 1e-3]])
    assert o.direct_graspable_batch(V, edges, on, mu).all()
    assert not o.direct_graspable_batch(V, edges, off, mu).any()
    assert contains_many(c.region, on).all()
    assert not contains_many(c.region, off).any()
    assert c.region.volume == pytest.approx(0.0, abs=1e-9)
    for p in on[:2]:
        F = np.asarray(gr.force_cone(case_polygon(case), edges, p, mu), float)
        assert F.shape[0] == 4 and F.shape[1] >= 1
        R = o.reference_force_cone(V, edges, p, mu)
        assert all(o.in_cone(R, f) for f in F.T) and all(o.in_cone(F, r) for r in R.T)


def test_failure_lemma_against_the_direct_lp(rng):
    """A placement l in the box fails exactly when every g_j(l) > 0 or every g_j(l) < 0.

    Proof: l is graspable iff some k >= 0, k != 0 balances forces and moment. Forces balance iff
    k = H alpha with alpha >= 0 (the span vectors generate the cone, eq. 7), and k != 0 iff
    alpha != 0. The moment of H alpha at l is sum_j alpha_j g_j(l) (eq. 13). A non-negative,
    non-zero alpha makes that sum zero iff the g_j(l) are not all of one strict sign: if some
    g_q >= 0 >= g_r, take alpha = -g_r e_q + g_q e_r (or e_q alone when g_q = 0); if all are
    strictly positive (negative), every such sum is too. So the failing set is the union of the
    two open convex polytopes {all g_j > 0} and {all g_j < 0} (within the box).

    Checked here against the direct contact-force LP (tests/oracles), with the package's
    hyperplanes only, including points pushed just off each hyperplane.
    """
    polygon_vertices = random_polygon(rng, 7, radius=2.0)
    polygon = gr.Polygon(polygon_vertices)
    checked = 0
    for fingers in (2, 3, 4):
        for candidate in gr.analyze(polygon, fingers, 0.5).candidates[:3]:
            region = candidate.region
            points = rng.uniform(0, region.lengths, size=(150, fingers))
            # Points on each hyperplane, nudged to either side by 1e-4 of the object's size.
            unit = region.moment_A / np.linalg.norm(region.moment_A, axis=0)
            offsets = (points[:20] @ region.moment_A + region.moment_b) / np.linalg.norm(region.moment_A, axis=0)
            for j in range(region.moment_A.shape[1]):
                on = points[:20] - offsets[:, j : j + 1] * unit[:, j]
                for side in (-1e-4, 1e-4):
                    nudged = on + side * polygon.size * unit[:, j]
                    points = np.vstack([points, nudged[np.all((nudged >= 0) & (nudged <= region.lengths), axis=1)]])
            g = points @ region.moment_A + region.moment_b
            fails = np.all(g > 0, axis=1) | np.all(g < 0, axis=1)
            graspable = o.direct_graspable_batch(polygon_vertices, candidate.edges, points, 0.5)
            distance = np.min(np.abs(g) / np.linalg.norm(region.moment_A, axis=0), axis=1)
            decided = distance > 1e-6 * polygon.size
            np.testing.assert_array_equal(graspable[decided], ~fails[decided])
            checked += int(decided.sum())
    assert checked > 2000


def test_contains_in_chunks_equals_the_direct_sign_test(paper, rng):
    import graspregion.region as region_module

    region = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3)).region
    points = rng.uniform(-0.5, 1.1, size=(200_003, 3)) * region.lengths  # not a multiple of the chunk
    g = points @ region.moment_A + region.moment_b
    in_box = np.all((points >= 0) & (points <= region.lengths), axis=1)
    expected = in_box & ~(np.all(g > 0, axis=1) | np.all(g < 0, axis=1))
    assert len(points) > 3 * region_module._CONTAINS_CHUNK
    np.testing.assert_array_equal(region.contains(points), expected)


# ------------------------------------------------------------------------------ both reductions


def point_set(points, digits=6):
    return sorted(tuple(np.round(p, digits) + 0.0) for p in np.asarray(points))


def assert_same_region(fast, reference, rng, compare_facets=True):
    assert [p.label for p in fast.pieces] == [p.label for p in reference.pieces]
    for p, q in zip(fast.pieces, reference.pieces):
        assert point_set(p.vertices) == point_set(q.vertices), p.label
        assert p.dim == q.dim
        centred = p.vertices - p.vertices.mean(axis=0)
        thickness = (
            np.linalg.svd(centred, compute_uv=False)[-1] / np.sqrt(len(p.vertices)) if len(p.vertices) > 1 else 0.0
        )
        if compare_facets and p.dim == fast.fingers and thickness > 1e-4 * fast.lengths.max():
            # Full-dimensional and not a sliver: the facets are unique. The LP path may also keep
            # a row that only touches the piece (its optimum within LP_RTOL of the bound), which
            # changes nothing; so compare the LP's rows that really bound a facet.
            facets = [row for row in np.column_stack([q.A_ub, q.b_ub]) if facet_dimension(q, row) == fast.fingers - 1]
            assert point_set(np.column_stack([p.A_ub, p.b_ub])) == point_set(facets), p.label
        # Same set: agree on points around the piece (vertices, their mixtures, nudges).
        mixes = rng.dirichlet(np.ones(len(p.vertices)), size=30) @ p.vertices
        probes = np.vstack([p.vertices, mixes, mixes + rng.normal(scale=1e-3 * fast.lengths.max(), size=mixes.shape)])
        np.testing.assert_array_equal(p.contains(probes), q.contains(probes))
    assert fast.volume == pytest.approx(reference.volume, rel=1e-9, abs=1e-10 * fast.box_volume)


def facet_dimension(polytope, row):
    """Affine dimension of the vertices on the hyperplane of one row."""
    on = polytope.vertices[np.abs(polytope.vertices @ row[:-1] - row[-1]) <= 1e-9 * (1 + abs(row[-1]))]
    if len(on) <= 1:
        return len(on) - 1
    return int(np.linalg.matrix_rank(on - on.mean(axis=0), tol=1e-9 * (1 + np.abs(on).max())))


def regions(polygon, fingers, mu, edges):
    fast = gr.Region(
        *_hyperplanes(polygon, edges, mu), polygon.edge_lengths[list(edges)], scale=polygon.size, reduction="enumerate"
    )
    reference = gr.Region(
        *_hyperplanes(polygon, edges, mu), polygon.edge_lengths[list(edges)], scale=polygon.size, reduction="lp"
    )
    return fast, reference


def _hyperplanes(polygon, edges, mu):
    contacts = polygon.contacts(edges, mu)
    return boundary_hyperplanes(contacts, span_vectors(contacts.friction_matrix))


@pytest.mark.parametrize("mu", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("fingers", [2, 3])
def test_enumeration_matches_lp_on_the_paper(paper, fingers, mu, rng):
    for candidate in gr.analyze(paper, fingers, mu).candidates:
        fast, reference = regions(paper, fingers, mu, candidate.edges)
        assert_same_region(fast, reference, rng)


@given(simple_polygons(max_vertices=6), friction_coefficients(), st.integers(2, 3), st.integers(0, 2**31))
def test_enumeration_matches_lp_on_random_polygons(vertices, mu, fingers, seed):
    polygon = gr.Polygon(vertices)
    candidates = gr.analyze(polygon, fingers, mu).candidates
    rng = np.random.default_rng(seed)
    for candidate in candidates[:: max(1, len(candidates) // 2)][:2]:
        fast, reference = regions(polygon, fingers, mu, candidate.edges)
        # With mu below ~1e-3 the hyperplanes nearly coincide and facets can be slivers that stick out
        # by less than the LP decisions' tolerance: the LP may call them redundant. Vertices and
        # membership must still agree.
        assert_same_region(fast, reference, rng, compare_facets=mu >= 1e-3)


# ------------------------------------------------------------------------------ invariances and stability


# Volume is box minus the two failing polytopes. Hyperplanes of one finger pair meet at an angle
# of about mu, so for small mu the vertices where they cross, and hence the difference, are
# accurate to about 1e-15 / mu of the box volume (README, "Numerics and tolerances").
VOLUME_ATOL = 1e-8


def volume_atol(mu):
    return max(1e-9, 1e-15 / max(mu, 1e-300))


def transform(vertices, scale, angle, shift):
    c, s = np.cos(angle), np.sin(angle)
    return np.asarray(vertices) @ np.array([[c, -s], [s, c]]).T * scale + np.asarray(shift)


def far_from_boundary(region, points, polygon, margin=1e-6):
    """Placements whose membership no rounding can flip: away from every hyperplane and box face."""
    distances = np.abs(region.signed_distances(points)).min(axis=1)
    box = np.minimum(points, region.lengths - points).min(axis=1)
    return (distances > margin * polygon.size) & (np.abs(box) > margin * polygon.size)


@given(
    simple_polygons(max_vertices=7),
    friction_coefficients(),
    st.integers(2, 3),
    st.sampled_from([1e-3, 1.0, 1e3]),
    st.floats(0, 2 * np.pi),
    st.tuples(st.floats(-100, 100), st.floats(-100, 100)),
    st.integers(0, 2**31),
)
def test_results_are_invariant_under_similarity_transforms(vertices, mu, fingers, scale, angle, shift, seed):
    base = gr.Polygon(vertices)
    moved = gr.Polygon(transform(vertices, scale, angle, np.array(shift) * scale))
    assert gr.screen(moved, fingers, mu) == gr.screen(base, fingers, mu)
    rng = np.random.default_rng(seed)
    rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    for candidate in gr.analyze(base, fingers, mu).candidates[:3]:
        region = candidate.region
        twin = gr.analyze(moved, fingers, mu).candidate(candidate.edges).region
        # Volumes are box minus two polytopes: rounding leaves ~1e-9 of the box (VOLUME_ATOL).
        assert twin.volume == pytest.approx(
            region.volume * scale**fingers, rel=1e-7, abs=max(VOLUME_ATOL, volume_atol(mu)) * twin.box_volume
        )
        points = rng.uniform(0, region.lengths, size=(200, fingers))
        keep = far_from_boundary(region, points, base)
        np.testing.assert_array_equal(twin.contains(points[keep] * scale), region.contains(points[keep]))
        inside = points[keep][region.contains(points[keep])]
        for l in inside[:2]:
            try:
                forces = gr.min_norm_forces(base, candidate.edges, l, mu)
            except gr.NotGraspable:
                with pytest.raises(gr.NotGraspable):
                    gr.min_norm_forces(moved, candidate.edges, l * scale, mu)
                continue
            # Geometry scales out (no wrench): the same forces, turned with the object.
            turned = gr.min_norm_forces(moved, candidate.edges, l * scale, mu)
            np.testing.assert_allclose(turned, forces @ rotation.T, atol=1e-7 * np.abs(forces).max())


def reversed_edge(d, k):
    """Reversing the vertex list turns edge k (v_k -> v_k+1) into edge d - 2 - k (mod d)."""
    return (d - 2 - k) % d


@given(simple_polygons(max_vertices=7), friction_coefficients(), st.integers(2, 3), st.integers(0, 2**31))
def test_reversing_the_vertex_order_relabels_edges(vertices, mu, fingers, seed):
    base = gr.Polygon(vertices)
    flipped = gr.Polygon(np.asarray(vertices)[::-1])
    d = base.num_edges
    mapped = sorted(tuple(sorted(reversed_edge(d, k) for k in combo)) for combo in gr.screen(base, fingers, mu))
    assert gr.screen(flipped, fingers, mu) == mapped
    rng = np.random.default_rng(seed)
    for candidate in gr.analyze(base, fingers, mu).candidates[:3]:
        region = candidate.region
        new_edges = [reversed_edge(d, k) for k in candidate.edges]
        order = np.argsort(new_edges)
        twin = gr.analyze(flipped, fingers, mu).candidate(tuple(sorted(new_edges))).region
        assert twin.volume == pytest.approx(
            region.volume, rel=1e-7, abs=max(VOLUME_ATOL, volume_atol(mu)) * region.box_volume
        )
        points = rng.uniform(0, region.lengths, size=(200, fingers))
        keep = far_from_boundary(region, points, base)
        # A finger at distance l from the old start is at L - l from the new one.
        moved = (region.lengths - points[keep])[:, order]
        np.testing.assert_array_equal(twin.contains(moved), region.contains(points[keep]))


@given(simple_polygons(max_vertices=6), friction_coefficients(), st.integers(2, 3), st.integers(0, 2**31))
def test_tiny_perturbations_change_nothing_gross(vertices, mu, fingers, seed):
    rng = np.random.default_rng(seed)
    base = gr.Polygon(vertices)
    size = base.size
    nudged = gr.Polygon(np.asarray(vertices) + rng.normal(scale=1e-12 * size, size=np.shape(vertices)))
    before, after = set(gr.screen(base, fingers, mu)), set(gr.screen(nudged, fingers, mu))
    for combo in before ^ after:  # only combinations balanced on a knife's edge may flip
        margin = equilibrium_margins(base, np.array([combo]), mu)[0]
        assert abs(margin - SCREEN_TOL) < 1e-9
    for combo in sorted(before & after)[:3]:
        region = gr.analyze(base, fingers, mu).candidate(combo).region
        twin = gr.analyze(nudged, fingers, mu).candidate(combo).region
        assert abs(twin.volume - region.volume) <= 1e-6 * region.box_volume
        points = rng.uniform(0, region.lengths, size=(100, fingers))
        keep = far_from_boundary(region, points, base, margin=1e-8)
        np.testing.assert_array_equal(twin.contains(points[keep]), region.contains(points[keep]))


# ------------------------------------------------------------------------------ property tests


@given(simple_polygons(max_vertices=6), friction_coefficients(), st.integers(2, 4), st.integers(0, 2**31))
def test_membership_volume_and_forces_against_independent_references(vertices, mu, fingers, seed):
    polygon = gr.Polygon(vertices)
    assume(fingers <= polygon.num_edges)
    candidates = gr.analyze(polygon, fingers, mu).candidates
    assume(len(candidates) > 0)
    rng = np.random.default_rng(seed)
    candidate = candidates[int(rng.integers(len(candidates)))]
    region = candidate.region
    points = rng.uniform(0, region.lengths, size=(120, fingers))
    keep = far_from_boundary(region, points, polygon)
    direct = o.direct_graspable_batch(polygon.vertices, candidate.edges, points[keep], mu)
    np.testing.assert_array_equal(region.contains(points[keep]), direct)

    reference = o.exact_volume_reference(polygon.vertices, candidate.edges, mu)
    assert region.volume == pytest.approx(reference, rel=1e-6, abs=volume_atol(mu) * region.box_volume)
    if fingers <= 3:
        # Monte Carlo: the hit count must be plausible for a binomial with p = volume / box (an
        # exact two-sided test, since p may be tiny).
        estimate, _ = o.monte_carlo_volume(polygon.vertices, candidate.edges, mu, 400, rng)
        hits = int(round(estimate / region.box_volume * 400))
        assert binomtest(hits, 400, min(max(region.fill_fraction, 1e-12), 1 - 1e-12)).pvalue > 1e-6

    for l in points[keep][direct][:3]:
        cone = gr.force_cone(polygon, candidate.edges, l, mu)
        assert cone.shape[1] > 0
        for column in cone.T:
            forces = column.reshape(fingers, 2)
            fr, tr, cv, _ = o.equilibrium_residuals(polygon.vertices, candidate.edges, l, mu, forces)
            assert fr <= 1e-9 and tr <= 1e-9 * polygon.size and cv <= 1e-9
        try:
            forces = gr.min_norm_forces(polygon, candidate.edges, l, mu)
        except gr.NotGraspable:
            continue
        assert_kkt(polygon, candidate.edges, l, mu, forces, min_normal=1.0)


def assert_kkt(polygon, edges, l, mu, forces, min_normal):
    """The minimum-norm forces satisfy the KKT conditions of min |F|^2, with the constraints built
    here from the raw geometry and the multipliers found by bounded least squares."""
    n = len(edges)
    vertices = polygon.vertices
    starts = vertices[list(edges)]
    ends = vertices[[(e + 1) % len(vertices) for e in edges]]
    t = (ends - starts) / np.linalg.norm(ends - starts, axis=1)[:, None]
    orientation = 1.0 if o.signed_area(vertices) > 0 else -1.0
    normal = orientation * np.column_stack([-t[:, 1], t[:, 0]])
    points = starts + np.asarray(l)[:, None] * t
    # Torques about the first contact: the same constraint set as about the origin (the rows differ
    # by a multiple of the force rows), and well scaled when the object is far from the origin.
    arms = points - points[0]
    F = np.asarray(forces).reshape(-1)
    equalities = [
        np.tile([1.0, 0.0], n),
        np.tile([0.0, 1.0], n),
        np.ravel(np.column_stack([-arms[:, 1], arms[:, 0]])) / polygon.size,
    ]
    inequalities, bounds = [], []
    for i in range(n):
        for row, bound in ((t[i] - mu * normal[i], 0.0), (-t[i] - mu * normal[i], 0.0), (-normal[i], -min_normal)):
            full = np.zeros(2 * n)
            full[2 * i : 2 * i + 2] = row
            inequalities.append(full)
            bounds.append(bound)
    G, h, A = np.array(inequalities), np.array(bounds), np.array(equalities)
    scale = max(1.0, np.abs(F).max())
    assert np.max(G @ F - h) <= 1e-6 * scale
    assert np.abs(A @ F - np.zeros(3)).max() <= 1e-6 * scale * polygon.size
    active = G @ F - h >= -1e-7 * scale
    M = np.vstack([A, G[active]]).T  # columns: multipliers nu (free), lambda (>= 0)
    lower = np.concatenate([np.full(3, -np.inf), np.zeros(active.sum())])
    result = lsq_linear(M, -2 * F, bounds=(lower, np.full(M.shape[1], np.inf)))
    assert np.abs(M @ result.x + 2 * F).max() <= 1e-6 * scale


# ------------------------------------------------------------------------------ the region's data
def test_region_needs_only_hyperplanes_and_the_box(paper):
    candidate = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3))
    A, b = candidate.hyperplanes
    region = gr.Region(A, b, candidate.contacts.lengths, scale=paper.size, edges=(0, 1, 3))
    assert region.reduction == "enumerate" and region.fingers == 3 and region.edges == (0, 1, 3)
    assert region.scale == paper.size and region.tol == pytest.approx(1e-9 * paper.size)
    assert region.volume == pytest.approx(candidate.region.volume, rel=1e-12)
    assert [p.label for p in region.pieces] == [p.label for p in candidate.region.pieces]
    assert repr(region) == "Region(fingers=3, hyperplanes=4)"
    with pytest.raises(gr.InvalidInput, match="reduction must be one of"):
        gr.Region(A, b, candidate.contacts.lengths, scale=paper.size, reduction="geometric")


def test_moments_are_the_boundary_functions(paper, rng):
    region = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3)).region
    placements = rng.uniform(0, region.lengths, (50, 3))
    g = region.moments(placements)
    assert g.shape == (50, 4)
    np.testing.assert_allclose(g, placements @ region.moment_A + region.moment_b)
    np.testing.assert_allclose(region.moments(placements[0]), g[0])
    np.testing.assert_allclose(region.signed_distances(placements), g / np.linalg.norm(region.moment_A, axis=0))
    fails = np.all(g > 0, axis=1) | np.all(g < 0, axis=1)
    np.testing.assert_array_equal(region.contains(placements), ~fails)  # almost surely off every boundary


def test_pieces_give_their_full_h_representation(paper):
    """A piece's reduced rows may drop box rows; its defining rows are all of them, box included."""
    region = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3)).region
    box = np.vstack([-np.eye(3), np.eye(3)])
    for piece in region.pieces:
        assert len(piece.defining_b_ub) >= len(piece.b_ub)
        for row in box:
            assert np.any(np.all(np.isclose(piece.defining_A_ub, row), axis=1)), piece.label
        assert piece.contains(piece.vertices).all()
        assert piece.tol == region.tol


# ------------------------------------------------------------------------------ pieces, exactly
# Every piece against exact rational vertex enumeration of its defining H-representation: every
# n-subset of the rows solved in fractions (tests/oracles/exact.py), or, in 4 dimensions and where
# it is installed, pycddlib's GMP rationals (the same answer, 10 times sooner). The vertices, and
# that the kept rows cut out the same bounded polytope. The float data are taken as exact, with
# every row loosened by LOOSEN_RTOL: where hyperplanes meet on the box's boundary, rounding the
# data can leave a point piece empty by 1e-16 (the region is closed to within LENGTH_RTOL).
LOOSEN_RTOL = 1e-13


def _exact_vertices(A, b):
    """``(k, n)`` floats: the vertices of the bounded ``{x : A x <= b}``, found in exact arithmetic."""
    A_exact = [[Fraction(float(x)) for x in row] for row in A]
    b_exact = [Fraction(float(x)) for x in b]
    n = len(A_exact[0])
    try:
        import cdd.gmp as cdd_gmp
    except ImportError:
        cdd_gmp = None
    if n >= 4 and cdd_gmp is not None:
        rows = [[offset] + [-x for x in row] for row, offset in zip(A_exact, b_exact, strict=True)]
        matrix = cdd_gmp.matrix_from_array(rows, rep_type=cdd_gmp.RepType.INEQUALITY)
        generators = cdd_gmp.copy_generators(cdd_gmp.polyhedron_from_matrix(matrix)).array
        assert all(row[0] == 1 for row in generators)  # vertices, no rays: bounded
        points = [row[1:] for row in generators]
    else:
        from oracles.exact import exact_vertices

        points, _ = exact_vertices(A_exact, b_exact)
    return np.array([[float(x) for x in point] for point in points], dtype=float).reshape(-1, n)


def _assert_same_points(ours, exact, tol, label):
    """Every point of each set within ``tol`` of one of the other (max norm); ours distinct."""
    assert len(ours) and len(exact), (label, ours, exact)
    gaps = np.max(np.abs(ours[:, None, :] - exact[None, :, :]), axis=2)
    assert gaps.min(axis=0).max() <= tol and gaps.min(axis=1).max() <= tol, (label, ours, exact)
    apart = np.max(np.abs(ours[:, None, :] - ours[None, :, :]), axis=2) + np.eye(len(ours)) * tol
    assert apart.min() > tol / 2, (label, ours)


def _near_hull(point, vertices, tol):
    """Whether ``point`` is within ``tol`` of the convex hull of ``vertices``.

    Non-negative least squares for ``vertices^T lambda = point`` with ``sum lambda = 1`` as a
    heavily weighted extra row (an LP at this tolerance is refused by HiGHS's own).
    """
    from scipy.optimize import nnls

    weight = 1e6 * max(1.0, float(np.abs(vertices).max()))
    M = np.vstack([vertices.T, weight * np.ones(len(vertices))])
    coefficients, _ = nnls(M, np.concatenate([point, [weight]]))
    return bool(np.max(np.abs(vertices.T @ coefficients - point)) <= tol and abs(coefficients.sum() - 1) <= 1e-9)


def _rank(points, tol):
    """Affine dimension of the points (-1 for none), to within ``tol``."""
    if len(points) <= 1:
        return len(points) - 1
    return int(np.linalg.matrix_rank(points - points.mean(axis=0), tol=tol * np.sqrt(len(points))))


def _bounded(A):
    """Whether ``{x : A x <= b}`` is bounded: some lambda >= 1 has A^T lambda = 0, and A has rank n (Stiemke)."""
    from scipy.optimize import linprog

    if np.linalg.matrix_rank(A) < A.shape[1]:
        return False
    result = linprog(np.zeros(len(A)), A_eq=A.T, b_eq=np.zeros(A.shape[1]), bounds=(1, None), method="highs")
    return result.status == 0


def _piece_rows(region, q, r, side):
    """The defining rows of V_qr^side from their definition (eq. 22-23), unit normals, and the box."""
    norms = np.linalg.norm(region.moment_A, axis=0)
    a, c = region.moment_A / norms, region.moment_b / norms
    n = region.fingers
    sign = 1.0 if side == 1 else -1.0
    A = np.vstack([-sign * a[:, q], sign * a[:, r], -np.eye(n), np.eye(n)])
    b = np.concatenate([[sign * c[q], -sign * c[r]], np.zeros(n), region.lengths])
    return A, b


def _check_pieces_exactly(region, loosen_rtol=LOOSEN_RTOL, strict=True):
    """Each piece against exact enumeration; ``strict=False`` where tolerances decide (nearly parallel hyperplanes).

    Then only what the tolerances promise is checked, on the data as they are (loosening moves
    vertices along slivers between nearly parallel rows by as much as it divided by their angle):
    every exact vertex is within reach of the piece (of the convex hull of its vertices; along
    such a sliver, positions are only defined to VERTEX_RTOL divided by the angle), every vertex
    given meets the rows within VERTEX_RTOL, and the kept rows admit no point more than LP_RTOL
    outside the defining ones (Polytope.A_ub).
    """
    scale = region.scale
    tol = 2 * VERTEX_RTOL * scale  # snapped to the box within VERTEX_RTOL
    loosen = loosen_rtol * scale if strict else 0.0
    pieces = region.pieces
    for piece in pieces:
        A, b = piece.defining_A_ub, piece.defining_b_ub
        exact = _exact_vertices(A, b + loosen)
        if strict:
            _assert_same_points(piece.vertices, exact, tol, piece.label)
        else:
            assert all(_near_hull(point, piece.vertices, tol) for point in exact), (piece.label, piece.vertices, exact)
            assert np.all(piece.vertices @ A.T <= b + VERTEX_RTOL * scale), piece.label
        # The kept rows are defining rows (to rounding: the LP reduction normalises them again), bound
        # a polytope, and that polytope has the same vertices.
        for row, offset in zip(piece.A_ub, piece.b_ub, strict=True):
            same = np.all(np.abs(A - row) <= 1e-12, axis=1)
            assert np.any(same & (np.abs(b - offset) <= 1e-12 * scale)), piece.label
        assert _bounded(piece.A_ub), piece.label
        kept = _exact_vertices(piece.A_ub, piece.b_ub + loosen)
        if strict:
            _assert_same_points(piece.vertices, kept, tol, piece.label)
            # Irredundant: a kept row not tight at every vertex is tight on a facet (rank dim - 1).
            dim = _rank(exact, tol)
            for row, offset in zip(piece.A_ub, piece.b_ub, strict=True):
                on = np.abs(exact @ row - offset) <= tol
                assert on.all() or _rank(exact[on], tol) == dim - 1, (piece.label, row, offset)
        else:
            assert np.all(kept @ A.T <= b + 2 * LP_RTOL * scale), piece.label
    # No piece is missing: each left-out side of a pair of distinct hyperplanes is empty, loosened too.
    unit = np.vstack([region.moment_A, region.moment_b]) / np.linalg.norm(region.moment_A, axis=0)
    J = unit.shape[1]
    distinct = all(np.max(np.abs(unit[:, i] - unit[:, j])) > 1e-6 for i in range(J) for j in range(i))
    if distinct and J >= 2:
        labels = {(p.q, p.r, p.side) for p in pieces}
        for q in range(J):
            for r in range(q + 1, J):
                for side in (1, 2):
                    if (q, r, side) not in labels:
                        A, b = _piece_rows(region, q, r, side)
                        assert not len(_exact_vertices(A, b + loosen)), (q, r, side)
    return pieces


def _star(seed, sides):
    return gr.Polygon(random_polygon(np.random.default_rng(seed), sides, radius=3.0))


@pytest.mark.parametrize(
    ("name", "fingers", "mu", "count"),
    [("paper", 3, 0.5, None), ("paper", 3, 0.0, None), ("paper", 4, 0.5, 1), ("star", 3, 0.5, 3), ("star", 4, 0.4, 1)],
)
def test_pieces_match_exact_vertex_enumeration(name, fingers, mu, count):
    polygon = gr.Polygon(PAPER_VERTICES) if name == "paper" else _star(11, 7)
    candidates = gr.analyze(polygon, fingers, mu).candidates
    if fingers == 4 and name == "paper":
        candidates = [gr.analyze(polygon, 4, mu).candidate((0, 1, 2, 3))]
    checked = 0
    for candidate in candidates[: count or len(candidates)]:
        checked += len(_check_pieces_exactly(candidate.region))
    assert checked >= (1 if mu == 0 else 10)


@pytest.mark.parametrize("case", ["nearly parallel", "nudged"])
def test_near_degenerate_pieces_match_exact_vertex_enumeration(case, paper, monkeypatch):
    """Hyperplanes within 1e-12 of box corners, or nearly parallel (mu = 1e-4): slacks near the tolerances.

    Such pieces go the slow way (affine ranks, then _reproduces and the LP reduction). Nudged by
    1e-12, a point piece is 3e-12 outside in exact arithmetic (within VERTEX_RTOL, so it is one):
    the reference loosens by 1e-10, and the vertices must match. Between nearly parallel
    hyperplanes a point piece 1e-9 outside is, loosened, a sliver 0.4 long: there no vertex may be
    missing, and those given must be within the tolerances.
    """
    import graspregion.region as region_module

    slow = []
    by_rank = region_module._pieces_by_rank

    def counted(*args):
        slow.append(len(args[4]))
        return by_rank(*args)

    monkeypatch.setattr(region_module, "_pieces_by_rank", counted)
    if case == "nudged":
        nudged = gr.Polygon(np.asarray(PAPER_VERTICES) * (1 + 1e-12 * np.arange(1, 9).reshape(4, 2)))
        for candidate in gr.analyze(nudged, 3, 0.5).candidates:
            _check_pieces_exactly(candidate.region, 1e-10)
    else:
        for polygon, mu in ((paper, 1e-4), (_star(3, 8), 1e-4), (_star(5, 7), 1e-3)):
            for candidate in gr.analyze(polygon, 3, mu).candidates[:2]:
                _check_pieces_exactly(candidate.region, strict=False)
    assert sum(slow) > 0  # the test reaches the slow way


def test_pieces_by_either_way_agree(paper):
    """The clear-cut batch and the rank-based reduction (each piece checked by _reproduces) give the same pieces."""
    import graspregion.region as region_module

    for fingers, edges in ((3, (0, 1, 3)), (4, (0, 1, 2, 3))):
        region = gr.analyze(paper, fingers, 0.5).candidate(edges).region
        distinct = region._distinct_hyperplanes()
        q, r = np.triu_indices(len(distinct), 1)
        q, r, side = np.repeat(distinct[q], 2), np.repeat(distinct[r], 2), np.tile([1, 2], len(q))
        args = (region._unit_A, region._unit_b, region.lengths, region.scale)
        slow = region_module._pieces_by_rank(*args, q, r, side, np.arange(len(q))).pieces(region.scale)
        fast = region.pieces
        assert [p.label for p in fast] == [p.label for _, p in slow]
        for p, (_, s) in zip(fast, slow, strict=True):
            np.testing.assert_allclose(p.vertices, s.vertices, rtol=0, atol=1e-12 * region.scale)
            np.testing.assert_array_equal(p.A_ub, s.A_ub)
            np.testing.assert_array_equal(p.b_ub, s.b_ub)
            np.testing.assert_array_equal(p.defining_A_ub, s.defining_A_ub)
            assert not p.vertices.flags.writeable and not p.A_ub.flags.writeable


# ------------------------------------------------------------------------------ deprecated names
def test_deprecated_hyperplane_and_method_names(paper):
    region = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3)).region
    with pytest.warns(gr.GraspRegionDeprecationWarning, match="Region.A is deprecated; use Region.moment_A"):
        np.testing.assert_array_equal(region.A, region.moment_A)
    with pytest.warns(gr.GraspRegionDeprecationWarning, match="Region.b is deprecated; use Region.moment_b"):
        np.testing.assert_array_equal(region.b, region.moment_b)
    with pytest.warns(gr.GraspRegionDeprecationWarning, match="Region.method is deprecated; use Region.reduction"):
        assert region.method == region.reduction == "enumerate"
    piece = region.pieces[0]
    with pytest.warns(gr.GraspRegionDeprecationWarning, match="Polytope.A is deprecated"):
        np.testing.assert_array_equal(piece.A, piece.A_ub)
    with pytest.warns(gr.GraspRegionDeprecationWarning, match="Polytope.b is deprecated"):
        np.testing.assert_array_equal(piece.b, piece.b_ub)


def test_deprecated_constructor_keywords(paper):
    candidate = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3))
    A, b = candidate.hyperplanes
    lengths = candidate.contacts.lengths
    new = gr.Region(A, b, lengths, scale=paper.size, lp_solver="highs", reduction="lp")
    with pytest.warns(gr.GraspRegionDeprecationWarning) as record:
        old = gr.Region(A, b, lengths, scale=paper.size, solver="highs", method="lp")
    messages = sorted(str(w.message) for w in record)
    assert len(messages) == 2 and "(method=...) is deprecated; use reduction=" in messages[0]
    assert "(solver=...) is deprecated; use lp_solver=" in messages[1]
    assert old.reduction == "lp"
    assert old.volume == new.volume
    assert [p.label for p in old.pieces] == [p.label for p in new.pieces]


def test_deprecated_points_keyword(paper, rng):
    region = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3)).region
    placements = rng.uniform(0, region.lengths, (20, 3))
    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match=r"contains\(points=\.\.\.\) is deprecated; use placements="
    ):
        np.testing.assert_array_equal(region.contains(points=placements), region.contains(placements=placements))
    with pytest.warns(gr.GraspRegionDeprecationWarning, match=r"signed_distances\(points=\.\.\.\)"):
        old = region.signed_distances(points=placements)
    np.testing.assert_array_equal(old, region.signed_distances(placements=placements))


def test_deprecated_region_closure_methods(paper, rng):
    candidate = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3))
    region = candidate.region
    points = rng.uniform(0, 1, (100, 3)) * region.lengths
    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match="Region.force_closure is deprecated; use Candidate.force_closure"
    ):
        old = region.force_closure(points)
    np.testing.assert_array_equal(old, candidate.force_closure(points))
    with pytest.warns(gr.GraspRegionDeprecationWarning) as record:
        old = region.force_closure(points[:20], method="lp")
    assert len(record) == 2  # the method and the keyword
    np.testing.assert_array_equal(old, candidate.force_closure(points[:20], test="lp"))
    with pytest.warns(gr.GraspRegionDeprecationWarning, match="Region.force_closure_volume is deprecated"):
        assert region.force_closure_volume == candidate.force_closure_volume
    # A region made from hyperplanes alone has no candidate to ask.
    bare = gr.Region(*candidate.hyperplanes, region.lengths, scale=paper.size)
    with (
        pytest.warns(gr.GraspRegionDeprecationWarning),
        pytest.raises(gr.InvalidInput, match="use Candidate.force_closure"),
    ):
        bare.force_closure(points)


@pytest.mark.parametrize("name", ["Analysis", "Candidate", "CandidateList", "analyze"])
def test_pipeline_names_moved_out_of_region(name):
    import graspregion.analysis
    import graspregion.region

    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match=f"graspregion.region.{name} is deprecated; use graspregion.analysis"
    ):
        moved = getattr(graspregion.region, name)
    assert moved is getattr(graspregion.analysis, name) is getattr(gr, name)
    with pytest.raises(AttributeError):
        graspregion.region.no_such_name  # noqa: B018


def test_importing_a_moved_name_warns():
    code = (
        "import warnings; warnings.simplefilter('error')\n"
        "try:\n    from graspregion.region import Candidate\nexcept DeprecationWarning as w:\n    print('warned:', w)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "warned: graspregion.region.Candidate is deprecated" in result.stdout
