"""The LP and QP backends behind one small registry.

Every function that solves an LP takes ``solver=``: the lower-case name of an installed cvxpy
solver (``clarabel`` by default; also ``highs``, ``scs``, ``osqp``, ``scipy``, ``ecos``, ...). Every
function that solves a QP takes ``solver=``: the lower-case name of an installed qpsolvers
backend (``clarabel`` by default; see :data:`DEFAULT_QP_SOLVER`). Backends are imported on first
use, so importing graspregion never fails because an optional solver is missing.

Each backend's own statuses are mapped onto a few shared ones (:data:`OPTIMAL`,
:data:`INFEASIBLE`, :data:`UNBOUNDED`, :data:`INACCURATE`, :data:`FAILED`); callers branch on
those only. An "optimal" answer is trusted only after its residuals are checked.
"""

from __future__ import annotations

import contextlib
import os
import time
import warnings
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from functools import cache
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from .exceptions import InvalidInput, SolverError, SolverFallbackWarning
from .tolerances import LP_RTOL

T = TypeVar("T")

__all__ = [
    "DEFAULT_LP_SOLVER",
    "DEFAULT_QP_SOLVER",
    "LPSolution",
    "QPSolution",
    "available_lp_solvers",
    "available_qp_solvers",
    "fallback_log",
    "shared_status",
    "solve_lp",
    "solve_qp",
]

OPTIMAL = "optimal"
INFEASIBLE = "infeasible"
UNBOUNDED = "unbounded"
INACCURATE = "inaccurate"
FAILED = "failed"

DEFAULT_LP_SOLVER = "clarabel"
#: LP backends tried in turn, when no solver is pinned, after the default fails. HiGHS (simplex)
#: comes first: it returns basic solutions and copes with the degenerate, nearly parallel
#: constraints of thin pieces, where an interior-point method occasionally stalls.
LP_FALLBACKS = ("highs", "scipy", "scs", "ecos", "osqp")
#: The backends of :data:`LP_FALLBACKS` that also handle exponential and second-order cones.
CONIC_FALLBACKS = ("ecos", "scs")
#: Chosen by measurement (``python -m benchmarks.qp_default``, 200 force QPs from four polygons,
#: with and without gravity, settings below): Clarabel solved 200/200 with raw residuals at most
#: 2e-12 in 0.34 ms median; HiGHS 200/200, 2e-14, 1.15 ms; SCS 199/200, 0.59 ms; OSQP 197/200,
#: 0.71 ms. Clarabel is the fastest backend that never failed.
DEFAULT_QP_SOLVER = "clarabel"
#: QP backends tried in turn, when no solver is pinned, after the default fails: the ones that
#: were always correct in the solver benchmark first (benchmarks/results/solvers.md).
QP_FALLBACKS = ("highs", "piqp", "daqp", "quadprog", "cvxopt", "scs", "osqp", "ecos", "proxqp")

# Tight settings so that first-order and interior-point backends reach the accuracy our
# tolerances assume (graspregion.tolerances: LP decisions at 1e-7 relative).
_LP_OPTIONS: dict[str, dict[str, Any]] = {
    # Clarabel at its defaults (1e-8) meets the 1e-7 checks on every benchmark LP; tightened to
    # 1e-10 it stalls on the near-degenerate LPs of small mu, and hands over to a fallback.
    "osqp": {"eps_abs": 1e-9, "eps_rel": 1e-9, "polish": True, "max_iter": 1_000_000},
    "scs": {"eps_abs": 1e-9, "eps_rel": 1e-9, "max_iters": 200_000},
    # ECOS at its defaults (1e-8 / 1e-8) is accurate enough here, and stays so at 1e-10. CVXOPT is
    # left at its defaults: tightened to 1e-9 it fails half the screening LPs, while at its
    # defaults ~8% of redundancy optima are off by ~2e-7, which solve_lp's duality-gap check
    # turns into a SolverError rather than a wrong answer.
    "ecos": {"abstol": 1e-10, "reltol": 1e-10, "feastol": 1e-10},
    "proxqp": {"eps_abs": 1e-9, "eps_rel": 0.0},
    # PIQP at 1e-9 or tighter hits its iteration limit on piece LPs; its defaults pass the checks.
}
_QP_OPTIONS: dict[str, dict[str, Any]] = {
    "clarabel": {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10},
    "osqp": {"eps_abs": 1e-9, "eps_rel": 1e-9, "polish": True, "max_iter": 1_000_000},
    "scs": {"eps_abs": 1e-9, "eps_rel": 1e-9, "max_iters": 200_000},
    "proxqp": {"eps_abs": 1e-10, "eps_rel": 0.0},
    "piqp": {"eps_abs": 1e-10, "eps_rel": 1e-10},
}

# Primal residual, dual residual and duality gap (relative to the data's magnitude) above which an
# "optimal" LP answer is refused: the accuracy LP decisions assume (tolerances.LP_RTOL).
_LP_RESIDUAL_RTOL = LP_RTOL


@dataclass(frozen=True)
class LPSolution:
    """Result of :func:`solve_lp`.

    Attributes
    ----------
    x
        Optimal point.
    objective
        ``c @ x``.
    solver
        Backend that solved it.
    solve_time
        Seconds spent in the backend's solve call.
    fallbacks
        ``(solver, status)`` of each backend that failed before ``solver`` succeeded, when the
        caller did not pin a solver.
    """

    x: NDArray[np.float64]
    objective: float
    solver: str
    solve_time: float
    fallbacks: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class QPSolution:
    """Result of :func:`solve_qp`: ``x`` is None unless ``status`` is :data:`OPTIMAL`."""

    x: NDArray[np.float64] | None
    status: str
    raw_status: str
    solver: str
    solve_time: float


# ------------------------------------------------------------------------------------ registry
@cache
def available_lp_solvers() -> tuple[str, ...]:
    """Lower-case names of the installed cvxpy solvers that can solve LPs."""
    import cvxpy

    mixed_integer_only = {"ECOS_BB", "GLPK_MI"}
    return tuple(sorted(s.lower() for s in cvxpy.installed_solvers() if s not in mixed_integer_only))


@cache
def available_qp_solvers() -> tuple[str, ...]:
    """Lower-case names of the installed qpsolvers backends."""
    import qpsolvers

    return tuple(sorted(qpsolvers.available_solvers))


def resolve_lp_solver(solver: str | None) -> str:
    """Check an LP solver name; None means :data:`DEFAULT_LP_SOLVER`."""
    return _resolve(solver, DEFAULT_LP_SOLVER, available_lp_solvers(), "LP")


def resolve_qp_solver(solver: str | None) -> str:
    """Check a QP solver name; None means :data:`DEFAULT_QP_SOLVER`."""
    return _resolve(solver, DEFAULT_QP_SOLVER, available_qp_solvers(), "QP")


def _resolve(solver: str | None, default: str, installed: tuple[str, ...], kind: str) -> str:
    if solver is None:
        return default
    if not isinstance(solver, str):
        raise InvalidInput(f"solver must be a solver name (a string), got {solver!r}")
    name = solver.lower()
    if name not in installed:
        raise InvalidInput(
            f"{kind} solver {solver!r} is not installed; installed {kind} solvers: "
            f"{', '.join(installed)} (install another with pip install graspregion[{name}])"
        )
    return name


# ------------------------------------------------------------------------------------------ LP
_CVXPY_STATUS = {
    "optimal": OPTIMAL,
    "optimal_inaccurate": INACCURATE,
    "infeasible": INFEASIBLE,
    "infeasible_inaccurate": INACCURATE,
    "unbounded": UNBOUNDED,
    "unbounded_inaccurate": INACCURATE,
    "infeasible_or_unbounded": INFEASIBLE,
    "user_limit": FAILED,
    "solver_error": FAILED,
}


class _CachedLP:
    """A parametrised cvxpy LP of fixed shape, compiled once and re-solved with new data."""

    def __init__(self, n: int, m_ub: int, m_eq: int) -> None:
        import cvxpy as cp

        self.x = cp.Variable(n)
        self.c = cp.Parameter(n)
        constraints = []
        self.A_ub: Any = None
        self.b_ub: Any = None
        self.A_eq: Any = None
        self.b_eq: Any = None
        self.inequality: Any = None
        self.equality: Any = None
        if m_ub:
            self.A_ub, self.b_ub = cp.Parameter((m_ub, n)), cp.Parameter(m_ub)
            self.inequality = self.A_ub @ self.x <= self.b_ub
            constraints.append(self.inequality)
        if m_eq:
            self.A_eq, self.b_eq = cp.Parameter((m_eq, n)), cp.Parameter(m_eq)
            self.equality = self.A_eq @ self.x == self.b_eq
            constraints.append(self.equality)
        self.problem = cp.Problem(cp.Minimize(self.c @ self.x), constraints)


@cache
def _cached_lp(n: int, m_ub: int, m_eq: int, solver: str) -> _CachedLP:
    # One compiled problem per shape and backend: backends keep warm-start state in it.
    del solver
    return _CachedLP(n, m_ub, m_eq)


@cache
def _silence_highs_banner() -> None:
    """HiGHS prints a banner on stdout's file descriptor the first time it starts; swallow it."""
    try:
        import highspy
    except ImportError:  # pragma: no cover - cvxpy's HiGHS interface needs highspy
        return
    with _stdout_fd_silenced():
        highspy.Highs()


@contextlib.contextmanager
def _stdout_fd_silenced() -> Iterator[None]:
    saved = os.dup(1)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(null)
        os.close(saved)


def solve_lp(
    c: NDArray[np.float64],
    A_ub: NDArray[np.float64] | None = None,
    b_ub: NDArray[np.float64] | None = None,
    A_eq: NDArray[np.float64] | None = None,
    b_eq: NDArray[np.float64] | None = None,
    *,
    solver: str | None = None,
) -> LPSolution:
    """Solve ``min c @ x  s.t.  A_ub x <= b_ub,  A_eq x = b_eq`` through cvxpy.

    The LP must be feasible and bounded: graspregion only builds LPs that are, so any other
    outcome is a solver failure. With ``solver=None`` the default backend is tried first and, if
    it fails, the others of :data:`LP_FALLBACKS` in turn; the solution records the failed
    attempts in ``fallbacks``. A pinned solver is tried alone.

    Raises
    ------
    SolverError
        If the backend (every backend, when unpinned) fails, reports anything but an accurate
        optimum, or returns a point whose residuals exceed ``1e-7`` relative to the data. The
        message names each backend tried and its status.
    """
    solution, failures = with_fallbacks(solver, lambda name: _solve_lp_with(name, c, A_ub, b_ub, A_eq, b_eq))
    return replace(solution, fallbacks=failures) if failures else solution


def with_fallbacks(
    solver: str | None,
    attempt: Callable[[str], T],
    *,
    prefer: str = DEFAULT_LP_SOLVER,
    fallbacks: tuple[str, ...] = LP_FALLBACKS,
) -> tuple[T, tuple[tuple[str, str], ...]]:
    """Run ``attempt(name)`` with the pinned LP solver, or along the fallback chain when unpinned.

    Unpinned, ``prefer`` (default :data:`DEFAULT_LP_SOLVER`) is tried first, then
    ``fallbacks`` (default :data:`LP_FALLBACKS`) in order; pass :data:`CONIC_FALLBACKS` for
    problems with exponential or second-order cones.

    Returns
    -------
    The first successful result and the ``(solver, status)`` of each attempt that failed before it.

    Raises
    ------
    SolverError
        When the pinned solver fails, or every solver of the chain does.
    """
    if solver is not None:
        return attempt(resolve_lp_solver(solver)), ()
    installed = available_lp_solvers()
    first = prefer if prefer in installed else DEFAULT_LP_SOLVER
    chain = [first] + [name for name in (DEFAULT_LP_SOLVER, *fallbacks) if name in installed and name != first]
    failures: list[SolverError] = []
    for name in dict.fromkeys(chain):
        try:
            result = attempt(name)
        except SolverError as exn:
            failures.append(exn)
            continue
        failed = tuple((f.solver, f.status) for f in failures)
        if failed:
            note_fallback("LP", failed, name)
        return result, failed
    attempts = "; ".join(str(f) for f in failures)
    raise SolverError(failures[0].solver, failures[0].status, f"and every fallback failed too: {attempts}")


def run_cvxpy(problem: Any, name: str) -> float:
    """Solve a built cvxpy problem with backend ``name``; return the seconds the solve took.

    Raises
    ------
    SolverError
        Unless the backend reports an accurate optimum.
    """
    import cvxpy as cp

    if name == "highs":
        _silence_highs_banner()
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            # No warm start: cvxpy would update the previous backend object in place, and
            # Clarabel's updated solver keeps the old data's equilibration, which made answers
            # depend on what was solved before (seen as spurious "optimal_inaccurate").
            problem.solve(solver=name.upper(), warm_start=False, **_LP_OPTIONS.get(name, {}))
    except cp.error.SolverError as exn:
        raise SolverError(name, FAILED, str(exn)) from exn
    elapsed = time.perf_counter() - start
    raw = str(problem.status)
    if _CVXPY_STATUS.get(raw, FAILED) != OPTIMAL:
        raise SolverError(name, raw, "on an LP that is feasible and bounded by construction")
    return elapsed


def _solve_lp_with(
    name: str,
    c: NDArray[np.float64],
    A_ub: NDArray[np.float64] | None,
    b_ub: NDArray[np.float64] | None,
    A_eq: NDArray[np.float64] | None,
    b_eq: NDArray[np.float64] | None,
) -> LPSolution:
    c = np.asarray(c, dtype=float)
    A_ub_ = np.zeros((0, c.size)) if A_ub is None else np.asarray(A_ub, dtype=float)
    b_ub_ = np.zeros(0) if b_ub is None else np.asarray(b_ub, dtype=float)
    A_eq_ = np.zeros((0, c.size)) if A_eq is None else np.asarray(A_eq, dtype=float)
    b_eq_ = np.zeros(0) if b_eq is None else np.asarray(b_eq, dtype=float)
    lp = _cached_lp(c.size, len(b_ub_), len(b_eq_), name)
    lp.c.value = c
    if lp.A_ub is not None:
        lp.A_ub.value, lp.b_ub.value = A_ub_, b_ub_
    if lp.A_eq is not None:
        lp.A_eq.value, lp.b_eq.value = A_eq_, b_eq_
    elapsed = run_cvxpy(lp.problem, name)
    if lp.x.value is None:
        raise SolverError(name, FAILED, "reported optimal without a solution")
    x = np.asarray(lp.x.value, dtype=float)
    residual = max(
        float(np.max(A_ub_ @ x - b_ub_, initial=0.0)),
        float(np.max(np.abs(A_eq_ @ x - b_eq_), initial=0.0)),
    )
    magnitude = 1.0 + max(float(np.max(np.abs(b_ub_), initial=0.0)), float(np.max(np.abs(b_eq_), initial=0.0)))
    if residual > _LP_RESIDUAL_RTOL * magnitude:
        raise SolverError(name, INACCURATE, f"reported optimal with primal residual {residual:.3g}")
    gap = _duality_gap(lp, c, A_ub_, b_ub_, A_eq_, b_eq_, x)
    if gap is not None and gap > _LP_RESIDUAL_RTOL * (magnitude + abs(float(c @ x))):
        raise SolverError(name, INACCURATE, f"reported optimal with a duality gap or dual residual of {gap:.3g}")
    return LPSolution(x=x, objective=float(c @ x), solver=name, solve_time=elapsed)


def _duality_gap(
    lp: _CachedLP,
    c: NDArray[np.float64],
    A_ub: NDArray[np.float64],
    b_ub: NDArray[np.float64],
    A_eq: NDArray[np.float64],
    b_eq: NDArray[np.float64],
    x: NDArray[np.float64],
) -> float | None:
    """The larger of the duality gap and the dual residual, from the backend's multipliers.

    For ``min c x  s.t.  A_ub x <= b_ub (y >= 0),  A_eq x = b_eq (z)`` an optimum has
    ``c + A_ub' y + A_eq' z = 0`` and ``c x + b_ub y + b_eq z = 0``. None when the backend gives
    no multipliers.
    """
    y = np.zeros(len(b_ub)) if lp.inequality is None else lp.inequality.dual_value
    z = np.zeros(len(b_eq)) if lp.equality is None else lp.equality.dual_value
    if y is None or z is None:
        return None
    y = np.maximum(np.asarray(y, dtype=float).reshape(-1), 0.0)
    z = np.asarray(z, dtype=float).reshape(-1)
    dual_residual = float(np.max(np.abs(c + A_ub.T @ y + A_eq.T @ z), initial=0.0))
    gap = abs(float(c @ x + b_ub @ y + b_eq @ z))
    return max(dual_residual, gap)


# ------------------------------------------------------------------------------------------ QP
def solve_qp(
    P: Any,
    q: NDArray[np.float64],
    G: Any,
    h: NDArray[np.float64] | None,
    A: Any,
    b: NDArray[np.float64] | None,
    *,
    solver: str | None = None,
) -> QPSolution:
    """Solve ``min 1/2 x' P x + q' x  s.t.  G x <= h,  A x = b`` through qpsolvers.

    Returns a :class:`QPSolution`: ``status`` is one of the shared statuses (:data:`OPTIMAL`,
    :data:`INFEASIBLE`, :data:`UNBOUNDED`, :data:`INACCURATE`, :data:`FAILED`) mapped from the
    backend's own, which is kept in ``raw_status``; ``x`` is set only for :data:`OPTIMAL`.
    Callers decide infeasibility independently: a first-order backend's infeasibility report is
    not trusted on its own.

    Raises
    ------
    SolverError
        When the backend raises.
    """
    import qpsolvers

    name = resolve_qp_solver(solver)
    if name == "highs":
        _silence_highs_banner()
    problem = qpsolvers.Problem(P, q, G, h, A, b)
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            solution = qpsolvers.solve_problem(problem, solver=name, **_QP_OPTIONS.get(name, {}))
    except Exception as exn:  # backends raise many kinds; all mean the same to the caller
        raise SolverError(name, FAILED, f"{type(exn).__name__}: {exn}") from exn
    elapsed = time.perf_counter() - start
    raw = _raw_qp_status(solution)
    usable = solution.found and solution.x is not None and np.isfinite(solution.x).all()
    status = OPTIMAL if usable else shared_status(raw)
    if status == OPTIMAL and not usable:
        status = FAILED
    x = np.asarray(solution.x, dtype=float) if status == OPTIMAL else None
    return QPSolution(x=x, status=status, raw_status=raw, solver=name, solve_time=elapsed)


def _raw_qp_status(solution: Any) -> str:
    """The backend's own status, wherever qpsolvers keeps it for that backend."""
    extras = solution.extras or {}
    if "status" in extras:
        return str(extras["status"])
    info = extras.get("info")
    if info is not None and hasattr(info, "status"):
        return str(info.status)
    if "exitFlag" in extras:  # ECOS: 0 optimal, 1 primal infeasible, 2 dual infeasible, 10+ inaccurate
        return {0: "optimal", 1: "primal infeasible", 2: "dual infeasible"}.get(
            int(extras["exitFlag"]), f"exitFlag {extras['exitFlag']} inaccurate"
        )
    return "found" if solution.found else "not found"


# Words in backends' status strings, checked in order, and the shared status each means.
_STATUS_WORDS = (
    ("inaccurate", INACCURATE),
    ("almost", INACCURATE),
    ("dual infeasible", UNBOUNDED),
    ("dual_infeasible", UNBOUNDED),
    ("dualinfeasible", UNBOUNDED),
    ("unbounded", UNBOUNDED),
    ("infeasible", INFEASIBLE),
    ("not found", FAILED),
    ("solved", OPTIMAL),
    ("optimal", OPTIMAL),
    ("found", OPTIMAL),
)


def shared_status(raw: str) -> str:
    """Map a backend's status string onto the shared statuses; anything unknown is :data:`FAILED`.

    Examples: Clarabel ``Solved`` and ``AlmostSolved``, OSQP ``solved inaccurate`` and
    ``primal infeasible``, SCS ``infeasible``, PIQP ``Status.PIQP_SOLVED``, ProxQP
    ``QPSolverOutput.PROXQP_PRIMAL_INFEASIBLE``, CVXOPT ``optimal``, ECOS exit flags.
    """
    text = raw.lower().replace("_", " ")
    for word, status in _STATUS_WORDS:
        if word.replace("_", " ") in text:
            return status
    return FAILED


# ----------------------------------------------------------------------------- fallback records
_FALLBACK_LOG: deque[Fallback] = deque(maxlen=1000)


@dataclass(frozen=True)
class Fallback:
    """One time a backend failed and another, unpinned, took over."""

    kind: str
    failed: tuple[tuple[str, str], ...]
    used: str


def note_fallback(kind: str, failed: tuple[tuple[str, str], ...], used: str) -> None:
    """Record that ``used`` answered after ``failed`` did not: in :func:`fallback_log` and as a warning."""
    record = Fallback(kind, failed, used)
    _FALLBACK_LOG.append(record)
    attempts = ", ".join(f"{name} ({status})" for name, status in failed)
    warnings.warn(f"{kind} solved by {used} after {attempts} failed", SolverFallbackWarning, stacklevel=3)


def fallback_log() -> list[Fallback]:
    """The most recent (up to 1000) fallbacks from one backend to another, oldest first."""
    return list(_FALLBACK_LOG)
