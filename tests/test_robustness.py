"""Robustness: invariances, degenerate geometry with known answers, stability, property tests.

Independent references come from tests/oracles.py (direct contact-force LP, Monte Carlo, exact
volume from the oracle's own hyperplanes) and from closed forms derived here.
"""

import numpy as np
import oracles
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.optimize import lsq_linear
from scipy.stats import binomtest
from strategies import friction_coefficients, simple_polygons

import graspregion as gr
from graspregion.screening import SCREEN_TOL, equilibrium_margins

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


# ------------------------------------------------------------------------------ invariances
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


# ------------------------------------------------------------------------------ degenerate cases
RECTANGLE = [(0, 0), (4, 0), (4, 2), (0, 2)]


def test_mu_zero_two_fingers_one_squeeze():
    """Rays instead of cones: four distinct span vectors share one line of action; the fingers
    must face each other (l0 + l2 = 4), and the only balancing forces are the squeeze."""
    polygon = gr.Polygon(RECTANGLE)
    candidate = gr.analyze(polygon, 2, 0.0).candidate((0, 2))
    H = candidate.span_vectors
    assert H.shape == (4, 4) and len({tuple(c) for c in np.round(H.T, 12)}) == 4
    region = candidate.region
    assert region.volume == 0.0 and len(region.pieces) == 1
    assert region.contains([1.0, 3.0]) and not region.contains([1.0, 2.0])
    cone = gr.force_cone(polygon, (0, 2), [1.0, 3.0], 0.0)
    np.testing.assert_allclose(cone, np.array([[0.0], [1.0], [0.0], [-1.0]]) / np.sqrt(2), atol=1e-12)
    forces = gr.min_norm_forces(polygon, (0, 2), [1.0, 3.0], 0.0)
    np.testing.assert_allclose(forces, [[0, 1], [0, -1]], atol=1e-12)


def test_mu_zero_three_fingers_with_an_idle_finger():
    """Bottom, right and top edges with mu = 0: the right finger's force cannot be balanced
    horizontally, so it must carry nothing; the others face each other (l0 + l2 = 4) wherever the
    right finger is. A 2-dimensional region of volume 0."""
    polygon = gr.Polygon(RECTANGLE)
    region = gr.analyze(polygon, 3, 0.0).candidate((0, 1, 2)).region
    assert region.volume == 0.0
    for l1 in (0.0, 0.7, 2.0):
        assert region.contains([1.0, l1, 3.0])
        assert not region.contains([1.0, l1, 2.5])
    # Every finger must press with >= 1: impossible for the idle one.
    with pytest.raises(gr.NotGraspable):
        gr.min_norm_forces(polygon, (0, 1, 2), [1.0, 0.7, 3.0], 0.0)
    forces = gr.min_norm_forces(polygon, (0, 1, 2), [1.0, 0.7, 3.0], 0.0, min_normal=0.0, wrench=(0, -1, -1.0))
    np.testing.assert_allclose(forces, [[0, 1], [0, 0], [0, 0]], atol=1e-9)


def test_parallel_edges_with_the_same_normal_never_balance():
    """Two top edges of a U-shape both face down: their forces all point down, at any mu."""
    u_shape = gr.Polygon([(0, 0), (5, 0), (5, 3), (4, 3), (4, 1), (1, 1), (1, 3), (0, 3)])
    tops = (2, 6)  # (5,3)->(4,3) and (1,3)->(0,3)
    np.testing.assert_allclose(u_shape.inward_normals[2], u_shape.inward_normals[6])
    for mu in (0.0, 0.5, 10.0, 1e6):
        assert tops not in gr.screen(u_shape, 2, mu)
        assert tops not in gr.screen(u_shape, 2, mu, method="lp")
    # The antiparallel inner walls of the U (normals facing each other) balance with mu = 0.
    walls = (3, 5)
    np.testing.assert_allclose(u_shape.inward_normals[3], -u_shape.inward_normals[5])
    assert walls in gr.screen(u_shape, 2, 0.0)


def test_single_span_vector_is_decided_within_tolerance():
    square = gr.Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])
    region = gr.analyze(square, 2, 1.0).candidate((0, 1)).region
    tol = region.tol
    normal = region.A[:, 0] / np.linalg.norm(region.A[:, 0])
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
            direct = oracles.direct_graspable_batch(vertices, candidate.edges, points[keep], 0.5)
            np.testing.assert_array_equal(region.contains(points[keep]), direct)
            reference = oracles.exact_volume_reference(vertices, candidate.edges, 0.5)
            assert region.volume == pytest.approx(reference, rel=1e-6, abs=1e-9 * region.box_volume)


def test_fingers_exactly_at_edge_ends(paper):
    region = gr.analyze(paper, 2, 0.5).candidate((1, 2)).region
    corner = np.array([11.0, 0.0])  # both fingers at vertex (13, 2)
    assert region.contains(corner)
    cone = gr.force_cone(paper, (1, 2), corner, 0.5)
    assert cone.shape[1] >= 1  # two fingers at one point balance through their common cones
    for column in cone.T:
        forces = column.reshape(2, 2)
        np.testing.assert_allclose(forces.sum(axis=0), 0, atol=1e-12)
    assert gr.force_cone(paper, (1, 2), [11.0 + 1e-12, 0.0], 0.5).shape == cone.shape  # within tolerance
    with pytest.raises(gr.InvalidInput, match="outside edge 1"):
        gr.force_cone(paper, (1, 2), [11.0 + 1e-6, 0.0], 0.5)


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


# ------------------------------------------------------------------------------ stability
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


@pytest.mark.parametrize("nudge", [-1e-12, 0.0, 1e-12])
def test_touching_cones_are_stable(nudge):
    """Perpendicular edges with mu = 1 have cones that just touch; turning one edge by 1e-12 rad
    either way must not change the candidates, and the region stays of measure ~0."""
    c, s = np.cos(nudge), np.sin(nudge)
    square = gr.Polygon([(0, 0), (1, 0), (1 + s, c), (s, c)])  # top and right edges turned by nudge
    analysis = gr.analyze(square, 2, 1.0)
    assert (0, 1) in [cand.edges for cand in analysis.candidates]
    assert analysis.candidate((0, 1)).region.volume <= 1e-9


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
    direct = oracles.direct_graspable_batch(polygon.vertices, candidate.edges, points[keep], mu)
    np.testing.assert_array_equal(region.contains(points[keep]), direct)

    reference = oracles.exact_volume_reference(polygon.vertices, candidate.edges, mu)
    assert region.volume == pytest.approx(reference, rel=1e-6, abs=volume_atol(mu) * region.box_volume)
    if fingers <= 3:
        # Monte Carlo: the hit count must be plausible for a binomial with p = volume / box (an
        # exact two-sided test, since p may be tiny).
        estimate, _ = oracles.monte_carlo_volume(polygon.vertices, candidate.edges, mu, 400, rng)
        hits = int(round(estimate / region.box_volume * 400))
        assert binomtest(hits, 400, min(max(region.fill_fraction, 1e-12), 1 - 1e-12)).pvalue > 1e-6

    for l in points[keep][direct][:3]:
        cone = gr.force_cone(polygon, candidate.edges, l, mu)
        assert cone.shape[1] > 0
        for column in cone.T:
            forces = column.reshape(fingers, 2)
            fr, tr, cv, _ = oracles.equilibrium_residuals(polygon.vertices, candidate.edges, l, mu, forces)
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
    orientation = 1.0 if oracles.signed_area(vertices) > 0 else -1.0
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
