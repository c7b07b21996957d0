"""The solver layer (graspregion/solvers.py): every installed LP and QP backend gives the same
answers on the test polygons, failures are loud, and fallbacks are warned about and logged."""

import warnings

import numpy as np
import pytest
from helpers import PAPER_VERTICES, random_polygon

import graspregion as gr
from graspregion import solvers
from graspregion.solvers import solve_lp

LP_SOLVERS = gr.available_lp_solvers()


def known_quirk(solver, kind="lp"):
    """A backend's recorded weakness on this problem family: it may fail there, but only loudly."""
    return solvers.backend(solver).weaknesses.get(kind)


def polygons():
    rng = np.random.default_rng(5)
    return [
        ("paper", np.array(PAPER_VERTICES), 0.5),
        ("convex", random_polygon(rng, 6, convex=True, angles="sorted", radius=2.0), 0.3),
        ("star", random_polygon(rng, 7), 0.8),
    ]


@pytest.fixture(scope="module")
def reference():
    results = {}
    for name, vertices, mu in polygons():
        polygon = gr.Polygon(vertices)
        analysis = gr.analyze(polygon, 3, mu, lp_solver="clarabel")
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
    if not known_quirk(solver):
        assert failures == []


def compare_with_reference(solver, vertices, mu, expected):
    rng = np.random.default_rng(9)
    polygon = gr.Polygon(vertices)
    assert gr.screen(polygon, 2, mu, lp_solver=solver) == gr.screen(polygon, 2, mu)
    analysis = gr.analyze(polygon, 3, mu, lp_solver=solver)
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
        gr.screen(paper, 2, 0.5, lp_solver="nosuch")
    with pytest.raises(gr.InvalidInput, match="solver name"):
        gr.screen(paper, 2, 0.5, lp_solver=3)
    assert gr.screen(paper, 2, 0.5, lp_solver="CLARABEL") == gr.screen(paper, 2, 0.5)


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


# ------------------------------------------------------------------------------ statuses and fallbacks


@pytest.mark.parametrize(
    ("raw", "status"),
    [
        ("Solved", "optimal"),
        ("AlmostSolved", "inaccurate"),
        ("PrimalInfeasible", "infeasible"),
        ("DualInfeasible", "unbounded"),
        ("MaxIterations", "failed"),
        ("InsufficientProgress", "failed"),
        ("solved inaccurate", "inaccurate"),
        ("primal infeasible", "infeasible"),
        ("Status.PIQP_SOLVED", "optimal"),
        ("QPSolverOutput.PROXQP_PRIMAL_INFEASIBLE", "infeasible"),
        ("optimal", "optimal"),
        ("10", "inaccurate"),  # ECOS's exit flag (was "exitFlag 10 inaccurate")
        ("not found", "failed"),
        ("something new", "failed"),
    ],
)
def test_backend_statuses_map_onto_shared_ones(raw, status):
    assert solvers.shared_status(raw) == status


def broken(name, status):
    def fail(*args, **kwargs):
        raise gr.SolverError(name, status, "made to fail by the test")

    return fail


def test_unpinned_lp_falls_back_and_records_it(paper, monkeypatch):
    original = solvers._solve_lp_with

    def flaky(name, *args):
        if name == "clarabel":
            raise gr.SolverError("clarabel", "optimal_inaccurate", "made to fail by the test")
        return original(name, *args)

    monkeypatch.setattr(solvers, "_solve_lp_with", flaky)
    before = len(solvers.fallback_log())
    with pytest.warns(
        gr.SolverFallbackWarning, match=r"LP solved by highs after clarabel \(optimal_inaccurate\) failed"
    ):
        solution = solvers.solve_lp(np.ones(2), -np.eye(2), -np.ones(2))
    assert solution.solver == "highs" and solution.fallbacks == (("clarabel", "optimal_inaccurate"),)
    assert solution.objective == pytest.approx(2.0)
    assert len(solvers.fallback_log()) == min(before + 1, 1000)
    assert solvers.fallback_log()[-1].used == "highs"
    with pytest.raises(gr.SolverError) as info:  # pinned: no fallback
        solvers.solve_lp(np.ones(2), -np.eye(2), -np.ones(2), solver="clarabel")
    assert info.value.solver == "clarabel" and info.value.status == "optimal_inaccurate"


def test_every_backend_failing_is_one_solver_error(monkeypatch):
    monkeypatch.setattr(solvers, "_solve_lp_with", lambda name, *args: broken(name, "failed")())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(gr.SolverError, match="every fallback failed too") as info:
            solvers.solve_lp(np.ones(1), -np.eye(1), -np.ones(1))
    message = str(info.value)
    assert all(name in message for name in ("clarabel", "highs"))


# ------------------------------------------------------------------------------ the backend records
def test_known_quirks_are_data_in_the_records():
    """The quirks this file used to list itself are the records' "lp" weaknesses now."""
    old = {"osqp", "proxqp", "cvxopt", "daqp", "piqp", "scs"}
    assert old <= {name for name, record in solvers.BACKENDS.items() if "lp" in record.weaknesses}
    for name, record in solvers.BACKENDS.items():
        assert isinstance(record, solvers.Backend) and record.name == name
        assert set(record.ranks) <= {"lp", "qp", "conic"} and set(record.weaknesses) <= {"lp", "qp", "conic"}
        assert set(record.qp_status.values()) <= {"optimal", "infeasible", "unbounded", "inaccurate", "failed"}
    assert solvers.backend("nosuch") == solvers.Backend("nosuch")
    for name in gr.available_lp_solvers():  # the options cvxpy is given are the record's, a mapping
        assert isinstance(dict(solvers.backend(name).lp_options), dict)


def test_fallback_chains():
    """The chains are the old LP_FALLBACKS, QP_FALLBACKS and CONIC_FALLBACKS after the default."""
    old = {
        "lp": ("highs", "scipy", "scs", "ecos", "osqp"),
        "qp": ("highs", "piqp", "daqp", "quadprog", "cvxopt", "scs", "osqp", "ecos", "proxqp"),
        "conic": ("ecos", "scs"),
    }
    for kind, fallbacks in old.items():
        installed = gr.available_qp_solvers() if kind == "qp" else gr.available_lp_solvers()
        assert solvers.chain(kind, None) == ("clarabel",) + tuple(name for name in fallbacks if name in installed)
        assert solvers.chain(kind, "HIGHS") == ("highs",)
        assert solvers.chain(kind, None, prefer="highs")[0] == "highs"
    with pytest.raises(ValueError, match="unknown problem kind"):
        solvers.chain("milp", None)
    with pytest.raises(gr.InvalidInput, match="QP solver 'nosuch' is not installed"):
        solvers.chain("qp", "nosuch")
    assert (
        gr.available_lp_solvers() == tuple(sorted(gr.available_lp_solvers()))
        and "clarabel" in gr.available_lp_solvers()
    )
    assert "clarabel" in gr.available_qp_solvers()


def test_statuses_are_read_from_the_backends_record():
    assert solvers.shared_status("10", "ecos") == "inaccurate"
    assert solvers.shared_status("0", "ecos") == "optimal"
    assert solvers.shared_status("Solved", "ecos") == "failed"  # not ECOS's
    assert solvers.shared_status("Solved", "clarabel") == "optimal"
    assert solvers.shared_status("found", "highs") == "optimal"
    assert solvers.shared_status("anything", "nosuch") == "failed"


# ------------------------------------------------------------------------------ one fallback mechanism
def test_with_fallbacks_warns_logs_and_decides_once():
    seen, calls = [], []

    def attempt(name):
        calls.append(name)
        if name == "clarabel":
            raise gr.SolverError(name, "made-up status", "made to fail by the test")
        return f"answer from {name}"

    with pytest.warns(
        gr.SolverFallbackWarning, match=r"my problem solved by highs after clarabel \(made-up status\) failed"
    ):
        result, failed = solvers.with_fallbacks("lp", None, attempt, label="my problem", on_failure=seen.append)
    assert result == "answer from highs" and failed == (("clarabel", "made-up status"),)
    assert calls == ["clarabel", "highs"] and len(seen) == 1 and seen[0].solver == "clarabel"
    assert gr.fallback_log is solvers.fallback_log
    record = gr.fallback_log()[-1]
    assert record.kind == "my problem" and record.failed == (("clarabel", "made-up status"),) and record.used == "highs"
    with pytest.raises(gr.SolverError, match="made-up status"):  # pinned: no fallback
        solvers.with_fallbacks("lp", "clarabel", attempt)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no fallback, no warning
        assert solvers.with_fallbacks("qp", None, attempt, prefer="highs") == ("answer from highs", ())

    def infeasible(failure):
        raise gr.NotGraspable("decided by the caller")

    with pytest.raises(gr.NotGraspable):
        solvers.with_fallbacks("lp", None, attempt, on_failure=infeasible)


def test_solve_qp_returns_a_checked_solution():
    # min |x|^2 s.t. x0 + x1 >= 2: x = (1, 1).
    P, q = 2 * np.eye(2), np.zeros(2)
    G, h = -np.ones((1, 2)), -2 * np.ones(1)
    A, b = np.zeros((0, 2)), np.zeros(0)
    solution = solvers.solve_qp(P, q, G, h, A, b)
    assert isinstance(solution, solvers.QPSolution)
    np.testing.assert_allclose(solution.x, [1.0, 1.0], atol=1e-12)
    assert solution.objective == pytest.approx(2.0) and solution.solver == "clarabel"
    assert solution.raw_status == "Solved" and solution.solve_time > 0 and solution.fallbacks == ()
    assert solution.residuals.within(1e-9, 1.0)
    x, raw, seconds = solvers.run_qp("clarabel", P, q, G, h, A, b)
    np.testing.assert_allclose(x, [1.0, 1.0], atol=1e-7)
    assert raw == "Solved" and seconds > 0
    # An infeasible QP breaks solve_qp's contract: a SolverError naming the backend, not an empty answer.
    with pytest.raises(gr.SolverError) as info:
        solvers.solve_qp(P, q, np.vstack([G, np.ones((1, 2))]), np.array([-2.0, 1.0]), A, b, solver="clarabel")
    assert info.value.solver == "clarabel" and info.value.status == "PrimalInfeasible"
    with pytest.raises(gr.SolverError):
        solvers.run_qp("clarabel", P, q, np.vstack([G, np.ones((1, 2))]), np.array([-2.0, 1.0]), A, b)


def test_polish_and_feasibility_violation():
    P, q = 2 * np.eye(2), np.zeros(2)
    G, h = -np.ones((1, 2)), -2 * np.ones(1)
    A, b = np.zeros((0, 2)), np.zeros(0)
    rough = np.array([1.0 + 3e-8, 1.0 - 1e-8])
    np.testing.assert_allclose(solvers.polish(P, q, G, h, A, b, rough, 1.0), [1.0, 1.0], atol=1e-15)
    assert solvers.feasibility_violation(G, h, A, b) == pytest.approx(0.0, abs=1e-9)
    infeasible = solvers.feasibility_violation(np.vstack([G, np.ones((1, 2))]), np.array([-2.0, 1.0]), A, b)
    assert infeasible == pytest.approx(0.5, rel=1e-6)  # x0 + x1 = 1.5 misses both by 0.5


@pytest.mark.parametrize("name", ["ecos", "proxqp"])
def test_every_qp_failure_seen_is_a_recorded_weakness(paper, name):
    if name not in gr.available_qp_solvers():
        pytest.skip(f"{name} not installed")
    with pytest.raises(gr.SolverError) as info:
        gr.min_norm_forces(
            paper, (0, 1, 3), [1.099310497648895, 3.251574010940129, 5.205420697205674], 0.5, qp_solver=name
        )
    assert info.value.solver == name
    assert known_quirk(name, "qp")
