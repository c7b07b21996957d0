import itertools

import numpy as np
import pytest
from conftest import PAPER_VERTICES, integrated_volume, random_convex_polygon, random_star_polygon

import graspregion as gr


def region_of(vertices, edges, mu):
    polygon = gr.Polygon(vertices)
    analysis = gr.analyze(polygon, len(edges), mu)
    return analysis.candidate(tuple(edges)).region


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
    assert np.allclose(region.A / np.linalg.norm(region.A, axis=0), region.A[:, :1] / np.linalg.norm(region.A[:, 0]))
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


# ------------------------------------------------------------------------------ volume
def polygons():
    rng = np.random.default_rng(7)
    yield "paper", np.array(PAPER_VERTICES)
    yield "paper-cw", np.array(PAPER_VERTICES)[::-1]
    yield "convex", random_convex_polygon(rng, 7, radius=3.0)
    yield "star", random_star_polygon(rng, 8, radius=2.0)


@pytest.mark.parametrize(("name", "vertices"), list(polygons()))
@pytest.mark.parametrize("fingers", [2, 3])
def test_volume_matches_integrated_slices(name, vertices, fingers):
    polygon = gr.Polygon(vertices)
    analysis = gr.analyze(polygon, fingers, 0.4)
    checked = 0
    for candidate in analysis.candidates[:6]:
        region = candidate.region
        expected = integrated_volume(region.A, region.b, region.lengths, samples=20000 if fingers == 2 else 250000)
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
    g = points @ region.A + region.b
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
            slack = piece.b - piece.vertices @ piece.A.T
            assert slack.min() >= -1e-9
            for vertex_slack in slack:
                active = piece.A[np.abs(vertex_slack) <= 1e-9]
                assert np.linalg.matrix_rank(active, tol=1e-9) == 3  # n independent active facets
            assert region.contains(piece.vertices).all()
            np.testing.assert_allclose(np.linalg.norm(piece.A, axis=1), 1.0)
            assert piece.contains(piece.interior_point)


def test_pieces_are_irredundant(paper):
    """Dropping any inequality of a piece lets an LP go strictly beyond it."""
    from scipy.optimize import linprog

    region = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3)).region
    for piece in region.pieces:
        for i in range(len(piece.b)):
            others = np.delete(np.arange(len(piece.b)), i)
            result = linprog(
                -piece.A[i], A_ub=piece.A[others], b_ub=piece.b[others], bounds=(None, None), method="highs"
            )
            assert result.status in (0, 3)
            if result.status == 0:
                assert -result.fun > piece.b[i] + 1e-9


def test_four_fingers_on_a_ten_gon_is_quick_and_lazy():
    rng = np.random.default_rng(11)
    polygon = gr.Polygon(random_convex_polygon(rng, 10, radius=5.0))
    analysis = gr.analyze(polygon, 4, 0.5)
    assert len(analysis.candidates) + len(analysis.rejected) == 210
    assert len(analysis.candidates) > 0
    assert all("region" not in vars(c) for c in analysis.candidates)  # nothing built yet
    candidate = analysis.candidates[0]
    assert candidate.region.volume > 0
    assert "region" in vars(candidate)


def test_analysis_lookup_and_ordering(paper):
    analysis = gr.analyze(paper, 2, 0.5)
    assert [c.edges for c in analysis.candidates] == sorted(c.edges for c in analysis.candidates)
    assert analysis.candidate((3, 1)).edges == (1, 3)
    with pytest.raises(gr.GraspRegionError, match="not a candidate"):
        analysis.candidate((0, 1))
    combos = {c.edges for c in analysis.candidates} | set(analysis.rejected)
    assert combos == set(itertools.combinations(range(4), 2))


def test_failure_lemma_against_the_direct_lp(rng):
    """A placement l in the box fails exactly when every g_j(l) > 0 or every g_j(l) < 0.

    Proof: l is graspable iff some k >= 0, k != 0 balances forces and moment. Forces balance iff
    k = H alpha with alpha >= 0 (the span vectors generate the cone, eq. 7), and k != 0 iff
    alpha != 0. The moment of H alpha at l is sum_j alpha_j g_j(l) (eq. 13). A non-negative,
    non-zero alpha makes that sum zero iff the g_j(l) are not all of one strict sign: if some
    g_q >= 0 >= g_r, take alpha = -g_r e_q + g_q e_r (or e_q alone when g_q = 0); if all are
    strictly positive (negative), every such sum is too. So the failing set is the union of the
    two open convex polytopes {all g_j > 0} and {all g_j < 0} (within the box).

    Checked here against the direct contact-force LP (tests/oracles.py), with the package's
    hyperplanes only, including points pushed just off each hyperplane.
    """
    import oracles

    polygon_vertices = random_star_polygon(rng, 7, radius=2.0)
    polygon = gr.Polygon(polygon_vertices)
    checked = 0
    for fingers in (2, 3, 4):
        for candidate in gr.analyze(polygon, fingers, 0.5).candidates[:3]:
            region = candidate.region
            points = rng.uniform(0, region.lengths, size=(150, fingers))
            # Points on each hyperplane, nudged to either side by 1e-4 of the object's size.
            unit = region.A / np.linalg.norm(region.A, axis=0)
            offsets = (points[:20] @ region.A + region.b) / np.linalg.norm(region.A, axis=0)
            for j in range(region.A.shape[1]):
                on = points[:20] - offsets[:, j : j + 1] * unit[:, j]
                for side in (-1e-4, 1e-4):
                    nudged = on + side * polygon.size * unit[:, j]
                    points = np.vstack([points, nudged[np.all((nudged >= 0) & (nudged <= region.lengths), axis=1)]])
            g = points @ region.A + region.b
            fails = np.all(g > 0, axis=1) | np.all(g < 0, axis=1)
            graspable = oracles.direct_graspable_batch(polygon_vertices, candidate.edges, points, 0.5)
            distance = np.min(np.abs(g) / np.linalg.norm(region.A, axis=0), axis=1)
            decided = distance > 1e-6 * polygon.size
            np.testing.assert_array_equal(graspable[decided], ~fails[decided])
            checked += int(decided.sum())
    assert checked > 2000
