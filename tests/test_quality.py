"""Grasp quality (graspregion/quality.py), beyond the paper: Ferrari-Canny epsilons against brute-force
facet enumeration, and the least grip force against the oracles' force QP (tests/oracles).
"""

import numpy as np
import oracles as o
import pytest
from helpers import (
    BEYOND_CASES,
    candidate_for,
    case_id,
    centroid_and_size,
    sample_mixed,
)

import graspregion as gr


@pytest.mark.parametrize("case", BEYOND_CASES, ids=case_id)
@pytest.mark.parametrize("measure", ["epsilon-l1", "epsilon-linf"])
def test_epsilon_matches_brute_force_facet_enumeration(case, measure, rng):
    _, vertices, mu, edges = case
    polygon, candidate = candidate_for(vertices, mu, edges)
    points = sample_mixed(vertices, edges, mu, rng, 40)
    ours = gr.grasp_quality(polygon, edges, points, mu, measure=measure)
    centre, size = centroid_and_size(vertices)
    bound = measure.split("-")[1]
    theirs = np.array(
        [o.epsilon_bruteforce(vertices, edges, p, mu, bound=bound, center=centre, rho=size) for p in points]
    )
    assert np.allclose(ours, theirs, rtol=1e-9, atol=1e-12)
    assert (ours > 0).sum() >= 5
    # Zero exactly outside force closure.
    assert np.array_equal(ours > 0, candidate.force_closure(points))


def test_epsilon_uses_the_stated_torque_scale_and_is_scale_free(paper):
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    l = np.array([4.0, 2.0])
    centre, _ = centroid_and_size(o.PAPER_VERTICES)
    for rho in (1.0, 3.0, 20.0):
        ours = gr.grasp_quality(paper, (1, 3), l, 0.5, torque_scale=rho)[0]
        assert ours == pytest.approx(
            o.epsilon_bruteforce(o.PAPER_VERTICES, (1, 3), l, 0.5, bound="l1", center=centre, rho=rho), rel=1e-9
        )
    big = gr.Polygon(1e3 * np.asarray(o.PAPER_VERTICES))
    assert gr.grasp_quality(big, (1, 3), 1e3 * l, 0.5)[0] == pytest.approx(
        gr.grasp_quality(paper, (1, 3), l, 0.5)[0], rel=1e-9
    )
    assert candidate.force_closure(l)


@pytest.mark.parametrize("case", [BEYOND_CASES[0], BEYOND_CASES[3], BEYOND_CASES[5], BEYOND_CASES[7]], ids=case_id)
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


def test_epsilon_of_a_wrench_set(paper):
    from graspregion.quality import epsilon

    wrenches = paper.contacts((1, 3), 0.5).primitive_wrenches(np.array([4.0, 2.0]))
    centre, size = centroid_and_size(o.PAPER_VERTICES)
    for bound in ("l1", "linf"):
        expected = o.epsilon_bruteforce(o.PAPER_VERTICES, (1, 3), [4.0, 2.0], 0.5, bound=bound, center=centre, rho=size)
        assert epsilon(wrenches, bound) == pytest.approx(expected, rel=1e-9)
    assert epsilon(wrenches[:, :2], "l1") == 0.0  # one finger: flat, no ball fits
    with pytest.raises(gr.InvalidInput, match="bound must be"):
        epsilon(wrenches, "l2")
    assert gr.grasp_quality(paper, (1, 3), np.zeros((0, 2)), 0.5).shape == (0,)


# ------------------------------------------------------------------------------ deprecated names
def test_deprecated_solver_keyword(paper):
    points = np.array([[4.0, 2.0], [0.5, 0.5], [3.0, 3.0]])
    new = gr.grasp_quality(paper, (1, 3), points, 0.5, measure="min-force", qp_solver="highs")
    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match=r"grasp_quality\(solver=\.\.\.\) is deprecated; use qp_solver="
    ):
        old = gr.grasp_quality(paper, (1, 3), points, 0.5, measure="min-force", solver="highs")
    np.testing.assert_array_equal(old, new)
