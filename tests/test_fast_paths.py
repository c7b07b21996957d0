"""Every fast path is exact: it agrees with the LP reference path."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import friction_coefficients, simple_polygons

import graspregion as gr
from graspregion.polytope import polytope_from_halfspaces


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
            facets = [row for row in np.column_stack([q.A, q.b]) if facet_dimension(q, row) == fast.fingers - 1]
            assert point_set(np.column_stack([p.A, p.b])) == point_set(facets), p.label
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
        *_hyperplanes(polygon, edges, mu), polygon.edge_lengths[list(edges)], scale=polygon.size, method="enumerate"
    )
    reference = gr.Region(
        *_hyperplanes(polygon, edges, mu), polygon.edge_lengths[list(edges)], scale=polygon.size, method="lp"
    )
    return fast, reference


def _hyperplanes(polygon, edges, mu):
    from graspregion.cone import span_vectors
    from graspregion.hyperplanes import boundary_hyperplanes
    from graspregion.screening import friction_matrix

    return boundary_hyperplanes(polygon, edges, mu, span_vectors(friction_matrix(polygon, edges, mu)))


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


def test_lower_dimensional_polytopes_keep_their_implicit_equalities():
    """A segment on the x-axis and a point, given by inequalities only."""
    segment = polytope_from_halfspaces(
        [[0, 1], [0, -1], [1, 0], [-1, 0], [1, 1]], [0, 0, 1, 0, 5], scale=1.0, method="enumerate"
    )
    assert segment.dim == 1
    assert point_set(segment.vertices) == [(0.0, 0.0), (1.0, 0.0)]
    assert len(segment.b) == 4  # x + y <= 5 is never active
    assert segment.contains([0.5, 0.0]) and not segment.contains([0.5, 1e-3]) and not segment.contains([1.1, 0.0])
    point = polytope_from_halfspaces([[0, -1], [1, 1], [-1, 1], [1, 0]], [0, 1, -1, 5], scale=1.0, method="enumerate")
    assert point.dim == 0 and point_set(point.vertices) == [(1.0, 0.0)]
    grid = np.stack(np.meshgrid(np.linspace(0, 2, 21), np.linspace(-1, 1, 21)), -1).reshape(-1, 2)
    assert point_set(grid[point.contains(grid)]) == [(1.0, 0.0)]
    lp_point = polytope_from_halfspaces([[0, -1], [1, 1], [-1, 1], [1, 0]], [0, 1, -1, 5], scale=1.0, method="lp")
    np.testing.assert_array_equal(lp_point.contains(grid), point.contains(grid))


def test_empty_polytope_and_method_check():
    assert polytope_from_halfspaces([[1.0], [-1.0]], [0.0, -1.0], scale=1.0, method="enumerate") is None
    assert polytope_from_halfspaces([[1.0], [-1.0]], [0.0, -1.0], scale=1.0, method="lp") is None
    with pytest.raises(gr.InvalidInput):
        polytope_from_halfspaces([[1.0]], [1.0], scale=1.0, method="simplex")


def test_analyze_picks_the_lp_path_when_a_solver_is_named(paper):
    assert gr.analyze(paper, 3, 0.5).candidates[0].region.method == "enumerate"
    assert gr.analyze(paper, 3, 0.5, solver="highs").candidates[0].region.method == "lp"
    assert gr.analyze(paper, 3, 0.5, method="lp").candidates[0].region.method == "lp"
    assert gr.analyze(paper, 3, 0.5, method="geometric").candidates[0].region.method == "enumerate"


def test_contains_in_chunks_equals_the_direct_sign_test(paper, rng):
    import graspregion.region as region_module

    region = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3)).region
    points = rng.uniform(-0.5, 1.1, size=(200_003, 3)) * region.lengths  # not a multiple of the chunk
    g = points @ region.A + region.b
    in_box = np.all((points >= 0) & (points <= region.lengths), axis=1)
    expected = in_box & ~(np.all(g > 0, axis=1) | np.all(g < 0, axis=1))
    assert len(points) > 3 * region_module._CONTAINS_CHUNK
    np.testing.assert_array_equal(region.contains(points), expected)


@pytest.mark.parametrize("wrench", [(0.0, 0.0, 0.0), "gravity"])
def test_batched_forces_equal_one_at_a_time(paper, rng, wrench):
    from graspregion.forces import FORCE_BATCH

    if wrench == "gravity":
        wrench = (0.0, -1.0, -paper.centroid[0])
    region = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3)).region
    placements = rng.uniform(0, region.lengths, size=(FORCE_BATCH + 37, 3))
    batch = gr.min_norm_forces_batch(paper, (0, 1, 3), placements, 0.5, wrench=wrench, min_normal=0.5)
    assert batch.forces.shape == (len(placements), 3, 2)
    assert 0 < batch.held.sum() < len(placements)
    for k in range(0, len(placements), 7):
        try:
            single = gr.min_norm_forces(paper, (0, 1, 3), placements[k], 0.5, wrench=wrench, min_normal=0.5)
        except gr.NotGraspable:
            assert not batch.held[k] and np.isnan(batch.forces[k]).all()
            continue
        assert batch.held[k]
        np.testing.assert_allclose(batch.forces[k], single, atol=1e-9 * np.abs(single).max())


def test_batched_forces_validate_their_input(paper):
    with pytest.raises(gr.InvalidInput, match="shape"):
        gr.min_norm_forces_batch(paper, (0, 1, 3), [[1.0, 2.0]], 0.5)
    with pytest.raises(gr.InvalidInput, match="outside edge"):
        gr.min_norm_forces_batch(paper, (0, 1, 3), [[1.0, 2.0, 1.0], [9.0, 1.0, 1.0]], 0.5)
    empty = gr.min_norm_forces_batch(paper, (0, 1, 3), np.zeros((0, 3)), 0.5)
    assert empty.forces.shape == (0, 3, 2) and empty.held.shape == (0,)
