"""The exception hierarchy (graspregion/exceptions.py): the shape ``except`` clauses need."""

import pickle

import pytest

import graspregion as gr
from graspregion.solvers import solve_lp


def test_exceptions():
    # The hierarchy changed on purpose: bad input is a ValueError, a failure is not. (It used to be
    # GraspRegionError itself that subclassed ValueError, so SolverError and NotGraspable were too.)
    assert issubclass(gr.GraspRegionError, Exception) and not issubclass(gr.GraspRegionError, ValueError)
    for exc in (gr.InvalidPolygon, gr.NotGraspable, gr.SolverError):
        assert issubclass(exc, Exception)
    with pytest.raises(gr.InvalidPolygon):
        gr.Polygon([(0.0, 0.0), (1.0, 0.0)])
    with pytest.raises(gr.InvalidPolygon):
        gr.Polygon([(0.0, 0.0), (2.0, 2.0), (2.0, 0.0), (0.0, 2.0)])  # bow-tie


@pytest.mark.parametrize("exc", [gr.InvalidInput, gr.InvalidPolygon, gr.RequestTooLarge])
def test_bad_input_is_a_value_error(exc):
    assert issubclass(exc, gr.GraspRegionError) and issubclass(exc, ValueError) and issubclass(exc, gr.InvalidInput)
    assert not issubclass(exc, RuntimeError)


def test_a_solver_failure_is_a_runtime_error_not_a_value_error():
    assert issubclass(gr.SolverError, gr.GraspRegionError) and issubclass(gr.SolverError, RuntimeError)
    assert not issubclass(gr.SolverError, ValueError)
    error = gr.SolverError("highs", "infeasible", "on a problem that is feasible")
    assert error.solver == "highs" and error.status == "infeasible" and error.detail == "on a problem that is feasible"
    assert str(error) == "solver 'highs' failed with status 'infeasible': on a problem that is feasible"
    assert str(gr.SolverError("scs", "failed")) == "solver 'scs' failed with status 'failed'"
    again = pickle.loads(pickle.dumps(error))  # e.g. from a worker process
    assert type(again) is gr.SolverError and (again.solver, again.status, again.detail) == (
        error.solver,
        error.status,
        error.detail,
    )


def test_not_graspable_is_neither():
    assert issubclass(gr.NotGraspable, gr.GraspRegionError)
    assert not issubclass(gr.NotGraspable, ValueError) and not issubclass(gr.NotGraspable, RuntimeError)


def test_warnings():
    assert issubclass(gr.GraspRegionDeprecationWarning, DeprecationWarning)
    assert issubclass(gr.SolverFallbackWarning, UserWarning)
    assert not issubclass(gr.SolverFallbackWarning, gr.GraspRegionError)


def test_what_each_kind_of_failure_raises(paper):
    try:
        gr.min_norm_forces(paper, (0, 1, 3), [1.0, 8.0, 5.0], 0.5)
    except ValueError:  # pragma: no cover - the point of the test
        pytest.fail("no forces is not bad input")
    except gr.NotGraspable:
        pass
    with pytest.raises(ValueError):
        gr.min_norm_forces(paper, (0, 1, 3), [1.0, 8.0, 50.0], 0.5)
    with pytest.raises(gr.SolverError) as info:
        solve_lp([1.0], [[1.0], [-1.0]], [-1.0, -1.0], solver="clarabel")  # infeasible
    assert not isinstance(info.value, ValueError)
