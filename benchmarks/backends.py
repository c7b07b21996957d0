"""Benchmark backends: every installed cvxpy LP solver, direct Clarabel and HiGHS calls without
cvxpy, and every installed qpsolvers backend.

Each backend returns a :class:`Outcome`. Settings are graspregion's (tight tolerances, see
:mod:`graspregion.solvers`), so that the comparison is of the backends as graspregion uses them.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from graspregion import solvers


@dataclass
class Outcome:
    success: bool
    status: str
    objective: float
    build_time: float
    solve_time: float

    @property
    def total_time(self) -> float:
        return self.build_time + self.solve_time


def _dense(data: dict[str, Any], key: str, width: int) -> np.ndarray:
    value = data.get(key)
    if value is None:
        return np.zeros((0, width)) if key.startswith("A") else np.zeros(0)
    return np.asarray(value, dtype=float)


def lp_backends() -> dict[str, Callable[[dict[str, Any]], Outcome]]:
    backends: dict[str, Callable[[dict[str, Any]], Outcome]] = {}
    for name in solvers.available_lp_solvers():
        backends[f"cvxpy-{name}"] = _cvxpy_lp(name)
    try:
        import clarabel  # noqa: F401

        backends["clarabel-direct"] = _clarabel_lp
    except ImportError:  # pragma: no cover
        pass
    try:
        import highspy  # noqa: F401

        backends["highs-direct"] = _highs_lp
    except ImportError:  # pragma: no cover
        pass
    return backends


def qp_backends() -> dict[str, Callable[[dict[str, Any]], Outcome]]:
    return {f"qpsolvers-{name}": _qpsolvers_qp(name) for name in solvers.available_qp_solvers()}


def _cvxpy_lp(name: str) -> Callable[[dict[str, Any]], Outcome]:
    def run(data: dict[str, Any]) -> Outcome:
        import cvxpy as cp

        c = np.asarray(data["c"], dtype=float)
        start = time.perf_counter()
        x = cp.Variable(c.size)
        constraints = [cp.Constant(_dense(data, "A_ub", c.size)) @ x <= _dense(data, "b_ub", c.size)]
        if data.get("A_eq") is not None:
            constraints.append(cp.Constant(_dense(data, "A_eq", c.size)) @ x == _dense(data, "b_eq", c.size))
        problem = cp.Problem(cp.Minimize(c @ x), constraints)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                problem.solve(solver=name.upper(), **solvers.backend(name).lp_options)
        except Exception as exn:  # a failure of the backend is a data point, not an error
            return Outcome(False, f"error: {type(exn).__name__}", np.nan, time.perf_counter() - start, 0.0)
        total = time.perf_counter() - start
        solve = problem.solver_stats.solve_time if problem.solver_stats and problem.solver_stats.solve_time else np.nan
        solve = float(solve) if np.isfinite(solve) and solve < total else total - problem.compilation_time
        status = str(problem.status)
        value = float(problem.value) if status == "optimal" and problem.value is not None else np.nan
        return Outcome(status == "optimal", status, value, total - solve, solve)

    return run


def _clarabel_lp(data: dict[str, Any]) -> Outcome:
    import clarabel
    import scipy.sparse as sparse

    c = np.asarray(data["c"], dtype=float)
    start = time.perf_counter()
    A_eq, b_eq = _dense(data, "A_eq", c.size), _dense(data, "b_eq", c.size)
    A_ub, b_ub = _dense(data, "A_ub", c.size), _dense(data, "b_ub", c.size)
    A = sparse.csc_matrix(np.vstack([A_eq, A_ub]))
    cones = ([clarabel.ZeroConeT(len(b_eq))] if len(b_eq) else []) + [clarabel.NonnegativeConeT(len(b_ub))]
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    for key, value in solvers.backend("clarabel").lp_options.items():
        setattr(settings, key, value)
    solver = clarabel.DefaultSolver(
        sparse.csc_matrix((c.size, c.size)), c, A, np.concatenate([b_eq, b_ub]), cones, settings
    )
    built = time.perf_counter()
    solution = solver.solve()
    done = time.perf_counter()
    ok = str(solution.status) == "Solved"
    return Outcome(ok, str(solution.status), float(solution.obj_val) if ok else np.nan, built - start, done - built)


def _highs_lp(data: dict[str, Any]) -> Outcome:
    import highspy

    solvers._silence_highs_banner()
    c = np.asarray(data["c"], dtype=float)
    start = time.perf_counter()
    A_eq, b_eq = _dense(data, "A_eq", c.size), _dense(data, "b_eq", c.size)
    A_ub, b_ub = _dense(data, "A_ub", c.size), _dense(data, "b_ub", c.size)
    highs = highspy.Highs()
    highs.setOptionValue("output_flag", False)
    inf = highspy.kHighsInf
    highs.addVars(c.size, np.full(c.size, -inf), np.full(c.size, inf))
    highs.changeColsCost(c.size, np.arange(c.size, dtype=np.int32), c)
    import scipy.sparse as sparse

    rows = sparse.csr_matrix(np.vstack([A_ub, A_eq]))
    lower = np.concatenate([np.full(len(b_ub), -inf), b_eq])
    upper = np.concatenate([b_ub, b_eq])
    highs.addRows(
        rows.shape[0],
        lower,
        upper,
        rows.nnz,
        rows.indptr[:-1].astype(np.int32),
        rows.indices.astype(np.int32),
        rows.data,
    )
    built = time.perf_counter()
    highs.run()
    done = time.perf_counter()
    status = highs.modelStatusToString(highs.getModelStatus())
    ok = status == "Optimal"
    return Outcome(
        ok, status, float(highs.getInfo().objective_function_value) if ok else np.nan, built - start, done - built
    )


def _qpsolvers_qp(name: str) -> Callable[[dict[str, Any]], Outcome]:
    def run(data: dict[str, Any]) -> Outcome:
        import qpsolvers

        G, h, A, b = (np.asarray(data[k], dtype=float) for k in ("G", "h", "A", "b"))
        width = G.shape[1]
        start = time.perf_counter()
        problem = qpsolvers.Problem(2 * np.eye(width), np.zeros(width), G, h, A, b)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                solution = qpsolvers.solve_problem(problem, solver=name, **solvers.backend(name).qp_options)
        except Exception as exn:  # a failure of the backend is a data point, not an error
            return Outcome(False, f"error: {type(exn).__name__}", np.nan, time.perf_counter() - start, 0.0)
        total = time.perf_counter() - start
        if not solution.found or solution.x is None:
            return Outcome(False, str(solution.extras.get("status", "not found")), np.nan, total, 0.0)
        x = solution.x
        residual = max(float(np.max(G @ x - h, initial=0.0)), float(np.abs(A @ x - b).max()))
        solve = getattr(solution, "solve_time", None)
        build = getattr(solution, "build_time", None)
        if solve is None or build is None or not np.isfinite(solve + build):
            build, solve = 0.0, total
        ok = residual <= 1e-6 * max(1.0, float(np.abs(x).max()))
        return Outcome(ok, "optimal" if ok else f"residual {residual:.1e}", float(x @ x), float(build), float(solve))

    return run
