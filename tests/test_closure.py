"""Force closure (graspregion/closure.py and Candidate.force_closure), beyond the paper, against
Nguyen's criterion, a strict-positivity LP and a convex hull (tests/oracles).
"""

import numpy as np
import oracles as o
import pytest
from helpers import (
    BEYOND_CASES,
    BEYOND_TWO,
    candidate_for,
    case_id,
    clear_of_boundary,
    sample_placements,
)

import graspregion as gr


@pytest.mark.parametrize("case", BEYOND_TWO, ids=case_id)
def test_two_finger_force_closure_is_nguyens_criterion(case, rng):
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    points = sample_placements(vertices, edges, rng, 600)
    ours = candidate.force_closure(points)
    nguyen = np.array([o.nguyen_two_finger_closure(vertices, edges, p, mu) for p in points])
    # Placements within 1e-6 of the boundary are left out: there either answer is right.
    clear = clear_of_boundary(vertices, edges, mu, points)
    assert clear.sum() > 500
    assert np.array_equal(ours[clear], nguyen[clear])
    assert nguyen.sum() >= 10 and (~nguyen).sum() >= 10  # both answers occur


@pytest.mark.parametrize("case", BEYOND_CASES, ids=case_id)
def test_force_closure_matches_a_strict_positivity_lp_and_the_hull(case, rng):
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    points = sample_placements(vertices, edges, rng, 150)
    by_lp = np.array([o.closure_by_lp(vertices, edges, p, mu) for p in points])
    by_hull = np.array([o.closure_by_hull(vertices, edges, p, mu) for p in points])
    clear = clear_of_boundary(vertices, edges, mu, points)
    assert np.array_equal(by_lp[clear], by_hull[clear])
    assert np.array_equal(candidate.force_closure(points)[clear], by_lp[clear])
    assert np.array_equal(candidate.force_closure(points, test="lp")[clear], by_lp[clear])
    assert by_lp.any()


@pytest.mark.parametrize("case", BEYOND_CASES, ids=case_id)
def test_force_closure_is_the_interior_minus_degenerate_sets(case, rng):
    """FC is inside the region; a region point not in FC is on the boundary or rank-deficient."""
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    region = candidate.region
    points = sample_placements(vertices, edges, rng, 3000)
    closed = candidate.force_closure(points)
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
    assert abs(candidate.force_closure_volume - estimate) <= error
    assert candidate.force_closure_volume == region.volume


def test_fingers_meeting_at_a_vertex_balance_but_are_not_force_closure(paper):
    """The wedge corner (13, 2): both fingers at one point; all lines of action meet there."""
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 2))
    corner = [paper.edge_lengths[1], 0.0]
    assert candidate.region.contains(corner)
    assert not candidate.force_closure(corner)
    assert not o.closure_by_lp(o.PAPER_VERTICES, (1, 2), corner, 0.5)
    assert not o.nguyen_two_finger_closure(o.PAPER_VERTICES, (1, 2), corner, 0.5)
    near = [paper.edge_lengths[1] - 0.05, 0.05]
    assert candidate.force_closure(near) and o.closure_by_lp(o.PAPER_VERTICES, (1, 2), near, 0.5)


def test_frictionless_grasps_are_never_force_closure_with_fewer_than_four_fingers(paper, rng):
    for fingers in (2, 3):
        for candidate in gr.analyze(paper, fingers, 0.0).candidates:
            points = rng.uniform(0, 1, (200, fingers)) * candidate.region.lengths
            assert not candidate.force_closure(points).any()
            assert candidate.force_closure_volume == 0.0


def test_frictionless_four_finger_force_closure_matches_the_lp(rng):
    """Four frictionless fingers on a rectangle can be in force closure (the plane needs four)."""
    candidate = gr.analyze(gr.Polygon(o.RECTANGLE), 4, 0.0).candidate((0, 1, 2, 3))
    points = rng.uniform(0, 1, (300, 4)) * candidate.region.lengths
    ours = candidate.force_closure(points)
    theirs = np.array([o.closure_by_lp(o.RECTANGLE, (0, 1, 2, 3), p, 0.0) for p in points])
    assert np.array_equal(ours, theirs)


def test_force_closure_rejects_bad_points(paper):
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    with pytest.raises(gr.InvalidInput):
        candidate.force_closure([1.0, 2.0, 3.0])
    with pytest.raises(gr.InvalidInput):
        candidate.force_closure([1.0, 2.0], test="hull")


def test_the_closure_functions_behind_the_candidate(paper, rng):
    from graspregion import closure

    candidate = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3))
    points = rng.uniform(0, 1, (200, 3)) * candidate.region.lengths
    A, b = candidate.hyperplanes
    signs = closure.force_closure(candidate.contacts, candidate.span_vectors, A, b, points)
    np.testing.assert_array_equal(signs, candidate.force_closure(points))
    np.testing.assert_array_equal(
        closure.force_closure_lp(candidate.contacts, points[:40], lp_solver="highs"),
        candidate.force_closure(points[:40], test="lp"),
    )
    assert closure.spans_wrench_space(candidate.contacts, points).all()
    assert closure.every_cone_edge_in_play(candidate.span_vectors)
    assert not closure.every_cone_edge_in_play(np.zeros((6, 0)))
    # Two fingers at one point (the wedge corner), or frictionless opposed fingers: rank 2 only.
    wedge = paper.contacts((1, 2), 0.5)
    assert not closure.spans_wrench_space(wedge, np.array([[paper.edge_lengths[1], 0.0]]))[0]
    assert not closure.spans_wrench_space(paper.contacts((1, 3), 0.0), np.array([[3.0, 3.0]]))[0]
    outside = points[:5] + candidate.region.lengths  # beyond the edge box: never force closure
    assert not closure.force_closure(candidate.contacts, candidate.span_vectors, A, b, outside).any()
    assert not closure.force_closure_lp(candidate.contacts, outside).any()
