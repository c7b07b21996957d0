"""Independent contact regions (graspregion/independent.py and Candidate.independent_box), beyond the
paper: the largest boxes of placements, all graspable, against brute force over grids (tests/oracles).
"""

import numpy as np
import oracles as o
import pytest
from helpers import (
    BEYOND_CASES,
    BEYOND_THREE,
    BEYOND_TWO,
    candidate_for,
    case_id,
    friction_coefficients,
    sample_placements,
    simple_polygons,
)
from hypothesis import given
from hypothesis import strategies as st

import graspregion as gr


def grid_step(lengths, resolution):
    return np.asarray(lengths, dtype=float) / (resolution - 1)


def assert_box_inside(vertices, edges, mu, box, rng, *, closure=False):
    corners = np.array(np.meshgrid(*zip(box.lower, box.upper, strict=True))).reshape(len(edges), -1).T
    interior = box.lower + rng.uniform(0, 1, (200, len(edges))) * (box.upper - box.lower)
    points = np.vstack([corners, interior])
    if closure:
        assert all(o.closure_by_lp(vertices, edges, p, mu) for p in points)
    else:
        assert o.direct_graspable_batch(vertices, edges, points, mu).all()


@pytest.mark.parametrize("case", BEYOND_TWO, ids=case_id)
@pytest.mark.parametrize("objective", ["volume", "width"])
def test_largest_two_finger_box_matches_a_fine_grid(case, objective, rng):
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    box = candidate.independent_box(objective=objective)
    resolution = 60
    value, low, high = o.grid_largest_box(vertices, edges, mu, resolution, objective=objective)
    exact = box.volume if objective == "volume" else box.min_width
    # Every grid box is a box in the region, so the exact optimum is at least as good ...
    assert exact >= value * (1 - 1e-7)
    # ... and the grid points inside the exact box form a grid box almost as good.
    h = grid_step(candidate.region.lengths, resolution)
    shrunk = np.maximum(box.widths - 2 * h, 0)
    assert value >= (np.prod(shrunk) if objective == "volume" else shrunk.min()) - 1e-12
    assert_box_inside(vertices, edges, mu, box, rng)


@pytest.mark.parametrize("case", BEYOND_THREE, ids=case_id)
def test_largest_three_finger_box_matches_a_grid(case, rng):
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    box = candidate.independent_box()
    resolution = 14
    value, _, _ = o.grid_largest_box(vertices, edges, mu, resolution)
    assert box.volume >= value * (1 - 1e-7)
    h = grid_step(candidate.region.lengths, resolution)
    assert value >= np.prod(np.maximum(box.widths - 2 * h, 0)) - 1e-9
    assert_box_inside(vertices, edges, mu, box, rng)


@pytest.mark.parametrize("case", [BEYOND_CASES[0], BEYOND_CASES[3], BEYOND_CASES[5]], ids=case_id)
def test_largest_box_around_a_placement(case, rng):
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    points = sample_placements(vertices, edges, rng, 400)
    inside = o.direct_graspable_batch(vertices, edges, points, mu)
    point = points[np.flatnonzero(inside)[0]]
    box = candidate.independent_box(around=point)
    assert box.contains(point)
    assert_box_inside(vertices, edges, mu, box, rng)
    resolution = 40 if len(edges) == 2 else 12
    value, _, _ = o.grid_largest_box(vertices, edges, mu, resolution, containing_point=point)
    assert box.volume >= value * (1 - 1e-7)
    assert box.volume <= candidate.independent_box().volume * (1 + 1e-7)
    outside = points[np.flatnonzero(~o.in_box(vertices, edges, points) | ~inside)[0]]
    with pytest.raises(gr.NotGraspable):
        candidate.independent_box(around=outside)


@pytest.mark.parametrize("case", [BEYOND_CASES[0], BEYOND_CASES[3], BEYOND_CASES[6]], ids=case_id)
def test_force_closure_boxes_are_in_force_closure(case, rng):
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    box = candidate.independent_box(closure=True)
    assert_box_inside(vertices, edges, mu, box, rng, closure=True)
    # Force closure is the interior minus degenerate sets, so the best box loses no volume.
    assert box.volume == pytest.approx(candidate.independent_box().volume, rel=1e-6)


def test_the_paper_band_box_in_closed_form(paper):
    """Edges (1, 3) at mu 0.5: the region is the band 3.5 <= l_1 + l_3 <= 8.5 (within the box),
    so the widths of an inscribed box add up to at most 5: the largest is the 2.5 x 2.5 square."""
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    _, A, b = o.oracle_hyperplanes(o.PAPER_VERTICES, (1, 3), 0.5)
    lines = sorted(-b / A[0])  # l_1 + l_3 = c for each boundary (A's columns are parallel to (1, 1))
    assert np.allclose(A[0], A[1])
    box = candidate.independent_box()
    assert box.volume == pytest.approx(((lines[1] - lines[0]) / 2) ** 2, rel=1e-7)
    # The volume is flat at its maximum, so the widths are only determined to ~sqrt(1e-10).
    assert box.widths == pytest.approx([(lines[1] - lines[0]) / 2] * 2, rel=1e-4)
    widest = candidate.independent_box(objective="width")
    assert widest.min_width == pytest.approx((lines[1] - lines[0]) / 2, rel=1e-7)


def test_a_region_that_fills_its_box_gives_the_whole_box():
    """Hexagon edges (1, 5) at mu 0.8: every placement balances, so the box is the edge box."""
    candidate = gr.analyze(gr.Polygon(o.NONCONVEX_HEXAGON), 2, 0.8).candidate((1, 5))
    lengths = o.contact_setup(o.NONCONVEX_HEXAGON, (1, 5), 0.8)[2]
    grid = np.stack(np.meshgrid(*[np.linspace(0, L, 15) for L in lengths]), axis=-1).reshape(-1, 2)
    assert o.direct_graspable_batch(o.NONCONVEX_HEXAGON, (1, 5), grid, 0.8).all()
    box = candidate.independent_box()
    assert np.array_equal(box.lower, [0, 0]) and np.allclose(box.upper, lengths, rtol=1e-12)


def test_no_box_where_nothing_is_graspable():
    """mu = 0 on the rectangle: opposite fingers balance only on a line, so the box is flat."""
    candidate = gr.analyze(gr.Polygon(o.RECTANGLE), 2, 0.0).candidate((0, 2))
    box = candidate.independent_box(objective="width")
    assert box.volume == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(gr.NotGraspable):
        candidate.independent_box(closure=True)


# ------------------------------------------------------------------------------ property tests on random polygons (hypothesis)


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
        by_lp = np.array([o.closure_by_lp(vertices, edges, p, mu) for p in points[clear]])
        np.testing.assert_array_equal(candidate.force_closure(points[clear]), by_lp)
        try:
            box = candidate.independent_box()
        except gr.NotGraspable:
            assert region.volume == 0.0 or not o.direct_graspable_batch(vertices, edges, points, mu).any()
            continue
        assert_box_inside(vertices, edges, mu, box, rng)
        assert box.volume <= region.volume * (1 + 1e-7) + 1e-12 * region.box_volume


def test_the_box_itself(paper):
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    box = candidate.independent_box(objective="width")
    assert box.edges == (1, 3) and box.objective == "width" and not box.closure
    np.testing.assert_allclose(box.widths, box.upper - box.lower)
    assert box.volume == pytest.approx(float(np.prod(box.widths))) and box.min_width == pytest.approx(min(box.widths))
    corners = np.array([box.lower, box.upper, (box.lower + box.upper) / 2])
    assert box.contains(corners).all() and box.contains(box.lower) and not box.contains(box.upper + 1e-6)
    assert candidate.region.contains(corners).all()
    with pytest.raises(gr.InvalidInput, match="objective must be one of"):
        candidate.independent_box(objective="area")
    with pytest.raises(gr.InvalidInput, match="not installed"):
        candidate.independent_box(conic_solver="nosuch")
    widest = candidate.independent_box(objective="width", conic_solver="highs")
    assert widest.min_width == pytest.approx(box.min_width, rel=1e-7)


# ------------------------------------------------------------------------------ deprecated names


def test_deprecated_largest_box_solver_keyword(paper):
    from graspregion.independent import largest_box

    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    A, b = candidate.hyperplanes
    arguments = (A, b, candidate.contacts.lengths, candidate.edges)
    new = largest_box(*arguments, scale=paper.size, objective="width", conic_solver="highs")
    with pytest.warns(gr.GraspRegionDeprecationWarning):
        old = largest_box(*arguments, scale=paper.size, objective="width", solver="highs")
    np.testing.assert_array_equal(old.lower, new.lower)
