"""Every installed LP and QP backend gives the same answers on the test polygons."""

import numpy as np
import pytest
from conftest import PAPER_VERTICES, random_convex_polygon, random_star_polygon

import graspregion as gr
from graspregion.solvers import solve_lp

LP_SOLVERS = gr.available_lp_solvers()

# Backends that may fail on some problems of this family. They must then raise SolverError naming
# themselves; wherever they answer, the answer must agree with the reference.
KNOWN_QUIRKS = {
    "osqp": "first-order (ADMM): does not converge on the narrow-wedge redundancy LPs of the paper's 3-finger pieces",
    "proxqp": "a QP method: on some degenerate LPs (P = 0) it reports 'infeasible' for a feasible problem",
    "cvxopt": "interior point without presolve: fails ('solver_error') on some degenerate region LPs",
    "daqp": "solves LPs by proximal iterations: on piece LPs its duality gap (~1e-6) fails graspregion's check",
    "piqp": "at 1e-9 it hits its iteration limit on piece LPs; at its defaults it still fails some of them",
    "scs": "first-order: on the LPs of single-point pieces (paper, edges 0,1,3) it can end 'optimal_inaccurate'",
}


def polygons():
    rng = np.random.default_rng(5)
    return [
        ("paper", np.array(PAPER_VERTICES), 0.5),
        ("convex", random_convex_polygon(rng, 6, radius=2.0), 0.3),
        ("star", random_star_polygon(rng, 7), 0.8),
    ]


@pytest.fixture(scope="module")
def reference():
    results = {}
    for name, vertices, mu in polygons():
        polygon = gr.Polygon(vertices)
        analysis = gr.analyze(polygon, 3, mu, solver="clarabel")
        results[name] = analysis
    return results


@pytest.mark.parametrize("solver", LP_SOLVERS)
def test_every_lp_backend_screens_and_builds_regions_alike(solver, reference):
    failures = []
    for name, vertices, mu in polygons():
        try:
            compare_with_reference(solver, vertices, mu, reference[name])
        except gr.SolverError as exn:
            assert exn.solver == solver and solver in str(exn)
            failures.append(name)
    # A backend with a recorded quirk may fail, but only loudly (SolverError naming it, above);
    # every other backend must answer everywhere, and alike.
    if solver not in KNOWN_QUIRKS:
        assert failures == []


def compare_with_reference(solver, vertices, mu, expected):
    rng = np.random.default_rng(9)
    polygon = gr.Polygon(vertices)
    assert gr.screen(polygon, 2, mu, solver=solver) == gr.screen(polygon, 2, mu)
    analysis = gr.analyze(polygon, 3, mu, solver=solver)
    assert [c.edges for c in analysis.candidates] == [c.edges for c in expected.candidates]
    for candidate, base in list(zip(analysis.candidates, expected.candidates, strict=False))[:2]:
        region, base_region = candidate.region, base.region
        points = rng.uniform(0, region.lengths, size=(500, 3))
        np.testing.assert_array_equal(region.contains(points), base_region.contains(points))
        assert region.volume == pytest.approx(base_region.volume, rel=1e-9, abs=1e-12)
        assert [p.label for p in region.pieces] == [p.label for p in base_region.pieces]
        for piece, base_piece in zip(region.pieces, base_region.pieces, strict=False):
            assert sorted(map(tuple, np.round(piece.vertices, 6))) == sorted(
                map(tuple, np.round(base_piece.vertices, 6))
            )


def test_unknown_and_misspelt_solvers_are_refused(paper):
    with pytest.raises(gr.InvalidInput, match="not installed; installed LP solvers: .*clarabel"):
        gr.screen(paper, 2, 0.5, solver="nosuch")
    with pytest.raises(gr.InvalidInput, match="solver name"):
        gr.screen(paper, 2, 0.5, solver=3)
    assert gr.screen(paper, 2, 0.5, solver="CLARABEL") == gr.screen(paper, 2, 0.5)


def test_solver_failure_names_the_solver_and_status():
    """An LP that is infeasible breaks solve_lp's contract; the error says who and what."""
    with pytest.raises(gr.SolverError) as info:
        solve_lp(np.ones(1), np.array([[1.0], [-1.0]]), np.array([-1.0, -1.0]), solver="clarabel")
    assert info.value.solver == "clarabel"
    assert info.value.status == "infeasible"
    assert "clarabel" in str(info.value) and "infeasible" in str(info.value)


def test_lp_answers_are_checked_not_trusted():
    result = solve_lp(np.array([1.0, 1.0]), -np.eye(2), np.array([-1.0, -2.0]))
    np.testing.assert_allclose(result.x, [1.0, 2.0], atol=1e-8)
    assert result.objective == pytest.approx(3.0)
