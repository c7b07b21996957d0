"""Optimal placement (graspregion/placement.py), beyond the paper: the least grip force and the largest
epsilon, against grid searches (tests/oracles).
"""

import numpy as np
import oracles as o
import pytest
from helpers import (
    BEYOND_CASES,
    candidate_for,
    case_id,
    centroid_and_size,
)

import graspregion as gr


@pytest.mark.parametrize("case", [BEYOND_CASES[0], BEYOND_CASES[3], BEYOND_CASES[4], BEYOND_CASES[5]], ids=case_id)
@pytest.mark.parametrize("weight", [0.0, 0.5])
def test_least_force_placement_beats_every_grid_placement(case, weight):
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    wrench = o.gravity_wrench(vertices, weight) if weight else (0.0, 0.0, 0.0)
    best = gr.optimal_placement(candidate, wrench=wrench)
    assert best.certified_gap == 0.0
    resolution = 25 if len(edges) == 2 else 9
    value, placement = o.grid_min_force(vertices, edges, mu, resolution, wrench=wrench)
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
    best = gr.optimal_placement(candidate)
    assert best.value == pytest.approx(np.sqrt(2), rel=1e-9)


@pytest.mark.parametrize("case", [BEYOND_CASES[0], BEYOND_CASES[3], BEYOND_CASES[5]], ids=case_id)
@pytest.mark.parametrize("measure", ["epsilon-l1", "epsilon-linf"])
def test_best_epsilon_is_certified_against_a_grid(case, measure):
    _, vertices, mu, edges = case
    _, candidate = candidate_for(vertices, mu, edges)
    best = gr.optimal_placement(candidate, objective=measure, tolerance=1e-3)
    centre, size = centroid_and_size(vertices)
    bound = measure.split("-")[1]
    at_best = o.epsilon_bruteforce(vertices, edges, best.placement, mu, bound=bound, center=centre, rho=size)
    assert best.value == pytest.approx(at_best, rel=1e-9)
    resolution = 30 if len(edges) == 2 else 9
    value, _ = o.grid_max_epsilon(vertices, edges, mu, resolution, bound=bound, center=centre, rho=size)
    assert best.value + best.certified_gap >= value * (1 - 1e-9)
    assert best.certified_gap <= 1e-3 * best.value * (1 + 1e-9)
    assert best.value >= value * (1 - 1e-3)


def test_optimal_placement_rejects_bad_arguments(paper):
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    with pytest.raises(gr.InvalidInput):
        gr.optimal_placement(candidate, objective="fastest")
    with pytest.raises(gr.InvalidInput, match="candidate must be a graspregion Candidate"):
        gr.optimal_placement(candidate.region)
    with pytest.raises(gr.InvalidInput):
        gr.optimal_placement(candidate, objective="epsilon-l1", tolerance=0.0)
    with pytest.raises(gr.NotGraspable):
        frictionless = gr.analyze(paper, 2, 0.0).candidates[0]
        gr.optimal_placement(frictionless, objective="epsilon-l1")


def test_placement_solvers_have_their_own_keywords(paper):
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    best = gr.optimal_placement(candidate, qp_solver="highs", lp_solver="highs")
    assert best.value == pytest.approx(gr.optimal_placement(candidate).value, rel=1e-9)
    assert best.objective == "min-force" and best.evaluations == 1 and best.certified_gap == 0.0
    assert best.forces.shape == (2, 2) and best.placement.shape == (2,)
    with pytest.raises(gr.InvalidInput, match="not installed"):
        gr.optimal_placement(candidate, qp_solver="nosuch")


# ------------------------------------------------------------------------------ deprecated names
def test_deprecated_polygon_and_mu_arguments(paper):
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    new = gr.optimal_placement(candidate, wrench=(0.0, -1.0, -6.0))
    message = (
        r"optimal_placement\(polygon, candidate, mu, \.\.\.\) is deprecated; use optimal_placement\(candidate, \.\.\.\)"
    )
    for old_call in (
        lambda: gr.optimal_placement(paper, candidate, 0.5, wrench=(0.0, -1.0, -6.0)),
        lambda: gr.optimal_placement(paper, candidate, wrench=(0.0, -1.0, -6.0)),
        lambda: gr.optimal_placement(paper, candidate=candidate, mu=0.5, wrench=(0.0, -1.0, -6.0)),
    ):
        with pytest.warns(gr.GraspRegionDeprecationWarning, match=message):
            old = old_call()
        np.testing.assert_array_equal(old.placement, new.placement)
        assert old.value == new.value
    # The old arguments must agree with what the candidate knows.
    with (
        pytest.warns(gr.GraspRegionDeprecationWarning),
        pytest.raises(gr.InvalidInput, match="differs from the candidate's mu"),
    ):
        gr.optimal_placement(paper, candidate, mu=0.3)
    with (
        pytest.warns(gr.GraspRegionDeprecationWarning),
        pytest.raises(gr.InvalidInput, match="the candidate's polygon"),
    ):
        gr.optimal_placement(gr.Polygon(o.PAPER_VERTICES), candidate)


def test_deprecated_solver_keyword(paper):
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    new = gr.optimal_placement(candidate, qp_solver="highs")
    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match=r"optimal_placement\(solver=\.\.\.\) is deprecated; use qp_solver="
    ):
        old = gr.optimal_placement(candidate, solver="highs")
    np.testing.assert_array_equal(old.placement, new.placement)
    np.testing.assert_array_equal(old.forces, new.forces)
