"""Force closure, grasp quality, independent boxes and optimal placement, each against an
independent computation from ``oracles_beyond`` (written from the issue and the paper alone).
"""

import numpy as np
import oracles as o
import oracles_beyond as ob
import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import friction_coefficients, simple_polygons

import graspregion as gr

# (name, vertices, mu, edges): the paper's object and the nonconvex hexagon, 2 and 3 fingers.
CASES = [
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
TWO = [case for case in CASES if len(case[3]) == 2]
THREE = [case for case in CASES if len(case[3]) == 3]


def candidate_for(vertices, mu, edges):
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


# --- force closure ------------------------------------------------------------------------------


@pytest.mark.parametrize("case", TWO, ids=[c[0] for c in TWO])
def test_two_finger_force_closure_is_nguyens_criterion(case, rng):
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    points = sample_placements(vertices, edges, rng, 600)
    ours = candidate.region.force_closure(points)
    nguyen = np.array([ob.nguyen_two_finger_closure(vertices, edges, p, mu) for p in points])
    # Placements within 1e-6 of the boundary are left out: there either answer is right.
    _, A, b = o.oracle_hyperplanes(vertices, edges, mu)
    clear = o.boundary_distance(points, A, b, o.contact_setup(vertices, edges, mu)[2]) > 1e-6
    assert clear.sum() > 500
    assert np.array_equal(ours[clear], nguyen[clear])
    assert nguyen.sum() >= 10 and (~nguyen).sum() >= 10  # both answers occur


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_force_closure_matches_a_strict_positivity_lp_and_the_hull(case, rng):
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    points = sample_placements(vertices, edges, rng, 150)
    by_lp = np.array([ob.closure_by_lp(vertices, edges, p, mu) for p in points])
    by_hull = np.array([ob.closure_by_hull(vertices, edges, p, mu) for p in points])
    _, A, b = o.oracle_hyperplanes(vertices, edges, mu)
    clear = o.boundary_distance(points, A, b, o.contact_setup(vertices, edges, mu)[2]) > 1e-6
    assert np.array_equal(by_lp[clear], by_hull[clear])
    assert np.array_equal(candidate.region.force_closure(points)[clear], by_lp[clear])
    assert np.array_equal(candidate.region.force_closure(points, method="lp")[clear], by_lp[clear])
    assert by_lp.any()


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_force_closure_is_the_interior_minus_degenerate_sets(case, rng):
    """FC is inside the region; a region point not in FC is on the boundary or rank-deficient."""
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    region = candidate.region
    points = sample_placements(vertices, edges, rng, 3000)
    closed = region.force_closure(points)
    inside = o.direct_graspable_batch(vertices, edges, points, mu)
    assert not np.any(closed & ~inside)
    _, A, b = o.oracle_hyperplanes(vertices, edges, mu)
    distance = o.boundary_distance(points, A, b, o.contact_setup(vertices, edges, mu)[2])
    open_only = inside & ~closed
    assert np.all(distance[open_only] < 1e-6)
    # And the measure of FC is the region's volume (Monte Carlo, 3 standard errors).
    box = np.prod(o.contact_setup(vertices, edges, mu)[2])
    estimate = closed.mean() * box
    error = 3 * box * np.sqrt(closed.mean() * (1 - closed.mean()) / len(points))
    assert abs(region.force_closure_volume - estimate) <= error
    assert region.force_closure_volume == region.volume


def test_fingers_meeting_at_a_vertex_balance_but_are_not_force_closure(paper):
    """The wedge corner (13, 2): both fingers at one point; all lines of action meet there."""
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 2))
    corner = [paper.edge_lengths[1], 0.0]
    assert candidate.region.contains(corner)
    assert not candidate.region.force_closure(corner)
    assert not ob.closure_by_lp(o.PAPER_VERTICES, (1, 2), corner, 0.5)
    assert not ob.nguyen_two_finger_closure(o.PAPER_VERTICES, (1, 2), corner, 0.5)
    near = [paper.edge_lengths[1] - 0.05, 0.05]
    assert candidate.region.force_closure(near) and ob.closure_by_lp(o.PAPER_VERTICES, (1, 2), near, 0.5)


def test_frictionless_grasps_are_never_force_closure_with_fewer_than_four_fingers(paper, rng):
    for fingers in (2, 3):
        for candidate in gr.analyze(paper, fingers, 0.0).candidates:
            points = rng.uniform(0, 1, (200, fingers)) * candidate.region.lengths
            assert not candidate.region.force_closure(points).any()
            assert candidate.region.force_closure_volume == 0.0


def test_frictionless_four_finger_force_closure_matches_the_lp(rng):
    """Four frictionless fingers on a rectangle can be in force closure (the plane needs four)."""
    candidate = gr.analyze(gr.Polygon(o.RECTANGLE), 4, 0.0).candidate((0, 1, 2, 3))
    points = rng.uniform(0, 1, (300, 4)) * candidate.region.lengths
    ours = candidate.region.force_closure(points)
    theirs = np.array([ob.closure_by_lp(o.RECTANGLE, (0, 1, 2, 3), p, 0.0) for p in points])
    assert np.array_equal(ours, theirs)


def test_force_closure_rejects_bad_points(paper):
    region = gr.analyze(paper, 2, 0.5).candidate((1, 3)).region
    with pytest.raises(gr.InvalidInput):
        region.force_closure([1.0, 2.0, 3.0])
    with pytest.raises(gr.InvalidInput):
        region.force_closure([1.0, 2.0], method="hull")


# --- grasp quality ------------------------------------------------------------------------------


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
@pytest.mark.parametrize("measure", ["epsilon-l1", "epsilon-linf"])
def test_epsilon_matches_brute_force_facet_enumeration(case, measure, rng):
    _, vertices, mu, edges = case
    polygon, candidate = candidate_for(vertices, mu, edges)
    points = sample_mixed(vertices, edges, mu, rng, 40)
    ours = gr.grasp_quality(polygon, edges, points, mu, measure=measure)
    centre, size = centroid_and_size(vertices)
    bound = measure.split("-")[1]
    theirs = np.array(
        [ob.epsilon_bruteforce(vertices, edges, p, mu, bound=bound, center=centre, rho=size) for p in points]
    )
    assert np.allclose(ours, theirs, rtol=1e-9, atol=1e-12)
    assert (ours > 0).sum() >= 5
    # Zero exactly outside force closure.
    assert np.array_equal(ours > 0, candidate.region.force_closure(points))


def test_epsilon_uses_the_stated_torque_scale_and_is_scale_free(paper):
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    l = np.array([4.0, 2.0])
    centre, _ = centroid_and_size(o.PAPER_VERTICES)
    for rho in (1.0, 3.0, 20.0):
        ours = gr.grasp_quality(paper, (1, 3), l, 0.5, torque_scale=rho)[0]
        assert ours == pytest.approx(
            ob.epsilon_bruteforce(o.PAPER_VERTICES, (1, 3), l, 0.5, bound="l1", center=centre, rho=rho), rel=1e-9
        )
    big = gr.Polygon(1e3 * np.asarray(o.PAPER_VERTICES))
    assert gr.grasp_quality(big, (1, 3), 1e3 * l, 0.5)[0] == pytest.approx(
        gr.grasp_quality(paper, (1, 3), l, 0.5)[0], rel=1e-9
    )
    assert candidate.region.force_closure(l)


@pytest.mark.parametrize("case", [CASES[0], CASES[3], CASES[5], CASES[7]], ids=lambda c: c[0])
def test_min_force_quality_is_the_minimum_norm_force_magnitude(case, rng):
    _, vertices, mu, edges = case
    polygon, _ = candidate_for(vertices, mu, edges)
    gravity = o.gravity_wrench(vertices, weight=0.5)
    points = sample_mixed(vertices, edges, mu, rng, 30)
    ours = gr.grasp_quality(polygon, edges, points, mu, measure="min-force", wrench=gravity)
    for value, p in zip(ours, points, strict=True):
        reference = o.reference_min_norm_forces(vertices, edges, p, mu, wrench=gravity)
        if reference is None:
            assert value == np.inf
        else:
            assert value == pytest.approx(np.sqrt(reference[1]), rel=1e-6)
    assert np.isfinite(ours).sum() >= 3


def test_min_force_quality_is_infinite_where_nothing_holds(paper):
    outside = [0.5, 0.5]  # below the band 3.5 <= l_1 + l_3 <= 8.5
    assert o.reference_min_norm_forces(o.PAPER_VERTICES, (1, 3), outside, 0.5) is None
    assert gr.grasp_quality(paper, (1, 3), [outside], 0.5, measure="min-force")[0] == np.inf


def test_quality_rejects_bad_arguments(paper):
    with pytest.raises(gr.InvalidInput):
        gr.grasp_quality(paper, (1, 3), [1.0, 1.0], 0.5, measure="epsilon-l2")
    with pytest.raises(gr.InvalidInput):
        gr.grasp_quality(paper, (1, 3), [[1.0, 1.0, 1.0]], 0.5)
    with pytest.raises(gr.InvalidInput):
        gr.grasp_quality(paper, (1, 3), [1.0, 1.0], 0.5, torque_scale=0.0)
    with pytest.raises(gr.InvalidInput):
        gr.grasp_quality(paper, (1, 3), [100.0, 1.0], 0.5)


# --- independent contact regions ----------------------------------------------------------------


def grid_step(lengths, resolution):
    return np.asarray(lengths, dtype=float) / (resolution - 1)


def assert_box_inside(vertices, edges, mu, box, rng, *, closure=False):
    corners = np.array(np.meshgrid(*zip(box.lower, box.upper, strict=True))).reshape(len(edges), -1).T
    interior = box.lower + rng.uniform(0, 1, (200, len(edges))) * (box.upper - box.lower)
    points = np.vstack([corners, interior])
    if closure:
        assert all(ob.closure_by_lp(vertices, edges, p, mu) for p in points)
    else:
        assert o.direct_graspable_batch(vertices, edges, points, mu).all()


@pytest.mark.parametrize("case", TWO, ids=[c[0] for c in TWO])
@pytest.mark.parametrize("objective", ["volume", "width"])
def test_largest_two_finger_box_matches_a_fine_grid(case, objective, rng):
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    box = candidate.independent_regions(objective=objective)
    resolution = 60
    value, low, high = ob.grid_largest_box(vertices, edges, mu, resolution, objective=objective)
    exact = box.volume if objective == "volume" else box.min_width
    # Every grid box is a box in the region, so the exact optimum is at least as good ...
    assert exact >= value * (1 - 1e-7)
    # ... and the grid points inside the exact box form a grid box almost as good.
    h = grid_step(candidate.region.lengths, resolution)
    shrunk = np.maximum(box.widths - 2 * h, 0)
    assert value >= (np.prod(shrunk) if objective == "volume" else shrunk.min()) - 1e-12
    assert_box_inside(vertices, edges, mu, box, rng)


@pytest.mark.parametrize("case", THREE, ids=[c[0] for c in THREE])
def test_largest_three_finger_box_matches_a_grid(case, rng):
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    box = candidate.independent_regions()
    resolution = 14
    value, _, _ = ob.grid_largest_box(vertices, edges, mu, resolution)
    assert box.volume >= value * (1 - 1e-7)
    h = grid_step(candidate.region.lengths, resolution)
    assert value >= np.prod(np.maximum(box.widths - 2 * h, 0)) - 1e-9
    assert_box_inside(vertices, edges, mu, box, rng)


@pytest.mark.parametrize("case", [CASES[0], CASES[3], CASES[5]], ids=lambda c: c[0])
def test_largest_box_around_a_placement(case, rng):
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    points = sample_placements(vertices, edges, rng, 400)
    inside = o.direct_graspable_batch(vertices, edges, points, mu)
    point = points[np.flatnonzero(inside)[0]]
    box = candidate.independent_regions(around=point)
    assert box.contains(point)
    assert_box_inside(vertices, edges, mu, box, rng)
    resolution = 40 if len(edges) == 2 else 12
    value, _, _ = ob.grid_largest_box(vertices, edges, mu, resolution, containing_point=point)
    assert box.volume >= value * (1 - 1e-7)
    assert box.volume <= candidate.independent_regions().volume * (1 + 1e-7)
    outside = points[np.flatnonzero(~o.in_box(vertices, edges, points) | ~inside)[0]]
    with pytest.raises(gr.NotGraspable):
        candidate.independent_regions(around=outside)


@pytest.mark.parametrize("case", [CASES[0], CASES[3], CASES[6]], ids=lambda c: c[0])
def test_force_closure_boxes_are_in_force_closure(case, rng):
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    box = candidate.independent_regions(closure=True)
    assert_box_inside(vertices, edges, mu, box, rng, closure=True)
    # Force closure is the interior minus degenerate sets, so the best box loses no volume.
    assert box.volume == pytest.approx(candidate.independent_regions().volume, rel=1e-6)


def test_the_paper_band_box_in_closed_form(paper):
    """Edges (1, 3) at mu 0.5: the region is the band 3.5 <= l_1 + l_3 <= 8.5 (within the box),
    so the widths of an inscribed box add up to at most 5: the largest is the 2.5 x 2.5 square."""
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    _, A, b = o.oracle_hyperplanes(o.PAPER_VERTICES, (1, 3), 0.5)
    lines = sorted(-b / A[0])  # l_1 + l_3 = c for each boundary (A's columns are parallel to (1, 1))
    assert np.allclose(A[0], A[1])
    box = candidate.independent_regions()
    assert box.volume == pytest.approx(((lines[1] - lines[0]) / 2) ** 2, rel=1e-7)
    # The volume is flat at its maximum, so the widths are only determined to ~sqrt(1e-10).
    assert box.widths == pytest.approx([(lines[1] - lines[0]) / 2] * 2, rel=1e-4)
    widest = candidate.independent_regions(objective="width")
    assert widest.min_width == pytest.approx((lines[1] - lines[0]) / 2, rel=1e-7)


def test_a_region_that_fills_its_box_gives_the_whole_box():
    """Hexagon edges (1, 5) at mu 0.8: every placement balances, so the box is the edge box."""
    candidate = gr.analyze(gr.Polygon(o.NONCONVEX_HEXAGON), 2, 0.8).candidate((1, 5))
    lengths = o.contact_setup(o.NONCONVEX_HEXAGON, (1, 5), 0.8)[2]
    grid = np.stack(np.meshgrid(*[np.linspace(0, L, 15) for L in lengths]), axis=-1).reshape(-1, 2)
    assert o.direct_graspable_batch(o.NONCONVEX_HEXAGON, (1, 5), grid, 0.8).all()
    box = candidate.independent_regions()
    assert np.array_equal(box.lower, [0, 0]) and np.allclose(box.upper, lengths, rtol=1e-12)


def test_no_box_where_nothing_is_graspable():
    """mu = 0 on the rectangle: opposite fingers balance only on a line, so the box is flat."""
    candidate = gr.analyze(gr.Polygon(o.RECTANGLE), 2, 0.0).candidate((0, 2))
    box = candidate.independent_regions(objective="width")
    assert box.volume == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(gr.NotGraspable):
        candidate.independent_regions(closure=True)


# --- optimal placement --------------------------------------------------------------------------


@pytest.mark.parametrize("case", [CASES[0], CASES[3], CASES[4], CASES[5]], ids=lambda c: c[0])
@pytest.mark.parametrize("weight", [0.0, 0.5])
def test_least_force_placement_beats_every_grid_placement(case, weight):
    _, vertices, mu, edges = case
    polygon, candidate = candidate_for(vertices, mu, edges)
    wrench = o.gravity_wrench(vertices, weight) if weight else (0.0, 0.0, 0.0)
    best = gr.optimal_placement(polygon, candidate, wrench=wrench)
    assert best.certified_gap == 0.0
    resolution = 25 if len(edges) == 2 else 9
    value, placement = ob.grid_min_force(vertices, edges, mu, resolution, wrench=wrench)
    assert best.value <= value * (1 + 1e-7)
    # The forces hold the object there, and are the minimum-norm forces of that placement.
    force, torque, cone, normal = o.equilibrium_residuals(vertices, edges, best.placement, mu, best.forces, wrench)
    size = centroid_and_size(vertices)[1]
    assert force < 1e-7 and torque < 1e-7 * size and cone < 1e-7 and normal >= 1 - 1e-7
    reference = o.reference_min_norm_forces(vertices, edges, best.placement, mu, wrench=wrench)
    assert np.sqrt(reference[1]) == pytest.approx(best.value, rel=1e-6)
    if weight == 0.0:
        assert o.direct_graspable(vertices, edges, best.placement, mu)


def test_least_force_without_load_is_the_squeeze_of_unit_normals(paper):
    """With no wrench, two opposed fingers need exactly unit normal forces: |F| = sqrt(2)."""
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    best = gr.optimal_placement(paper, candidate)
    assert best.value == pytest.approx(np.sqrt(2), rel=1e-9)


@pytest.mark.parametrize("case", [CASES[0], CASES[3], CASES[5]], ids=lambda c: c[0])
@pytest.mark.parametrize("measure", ["epsilon-l1", "epsilon-linf"])
def test_best_epsilon_is_certified_against_a_grid(case, measure):
    _, vertices, mu, edges = case
    polygon, candidate = candidate_for(vertices, mu, edges)
    best = gr.optimal_placement(polygon, candidate, objective=measure, tolerance=1e-3)
    centre, size = centroid_and_size(vertices)
    bound = measure.split("-")[1]
    at_best = ob.epsilon_bruteforce(vertices, edges, best.placement, mu, bound=bound, center=centre, rho=size)
    assert best.value == pytest.approx(at_best, rel=1e-9)
    resolution = 30 if len(edges) == 2 else 9
    value, _ = ob.grid_max_epsilon(vertices, edges, mu, resolution, bound=bound, center=centre, rho=size)
    assert best.value + best.certified_gap >= value * (1 - 1e-9)
    assert best.certified_gap <= 1e-3 * best.value * (1 + 1e-9)
    assert best.value >= value * (1 - 1e-3)


def test_optimal_placement_rejects_bad_arguments(paper):
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    with pytest.raises(gr.InvalidInput):
        gr.optimal_placement(paper, candidate, objective="fastest")
    with pytest.raises(gr.InvalidInput):
        gr.optimal_placement(paper, candidate, mu=0.3)
    with pytest.raises(gr.InvalidInput):
        gr.optimal_placement(gr.Polygon(o.PAPER_VERTICES), candidate)
    with pytest.raises(gr.InvalidInput):
        gr.optimal_placement(paper, candidate, objective="epsilon-l1", tolerance=0.0)
    with pytest.raises(gr.NotGraspable):
        frictionless = gr.analyze(paper, 2, 0.0).candidates[0]
        gr.optimal_placement(paper, frictionless, objective="epsilon-l1")


# --- property tests on random polygons (hypothesis) ---------------------------------------------


@given(simple_polygons(max_vertices=6), friction_coefficients(), st.integers(2, 3), st.integers(0, 2**31))
def test_force_closure_and_boxes_on_random_polygons(vertices, mu, fingers, seed):
    """On random simple polygons (convex or not, any scale and orientation): force closure agrees
    with the strict-positivity LP away from the boundary, and every box is inside the region."""
    polygon = gr.Polygon(vertices)
    rng = np.random.default_rng(seed)
    for candidate in gr.analyze(polygon, fingers, mu).candidates[:2]:
        edges = candidate.edges
        region = candidate.region
        points = rng.uniform(0, 1, (30, fingers)) * region.lengths
        H, A, b = o.oracle_hyperplanes(vertices, edges, mu)
        # The monotonicity the exact boxes rest on: A[i, j] = s (k_i1 + k_i2) / sqrt(1 + mu^2),
        # s = +1 counter-clockwise and -1 clockwise (independent span vectors and hyperplanes).
        s = 1.0 if o.signed_area(vertices) > 0 else -1.0
        weights = H.reshape(fingers, 2, -1).sum(axis=1) / np.hypot(1.0, mu)
        np.testing.assert_allclose(A, s * weights, atol=1e-9 * np.abs(A).max())
        clear = o.boundary_distance(points, A, b, region.lengths) > 1e-6 * polygon.size
        by_lp = np.array([ob.closure_by_lp(vertices, edges, p, mu) for p in points[clear]])
        np.testing.assert_array_equal(region.force_closure(points[clear]), by_lp)
        try:
            box = candidate.independent_regions()
        except gr.NotGraspable:
            assert region.volume == 0.0 or not o.direct_graspable_batch(vertices, edges, points, mu).any()
            continue
        assert_box_inside(vertices, edges, mu, box, rng)
        assert box.volume <= region.volume * (1 + 1e-7) + 1e-12 * region.box_volume
