"""The LP, QP and conic backends behind one registry and one fallback mechanism.

LPs and conic programs (the exponential-cone volume problems of independent boxes) go through
cvxpy; keywords ``lp_solver=`` and ``conic_solver=`` take the lower-case name of an installed cvxpy
solver (``clarabel`` by default; also ``highs``, ``scs``, ``osqp``, ``scipy``, ``ecos``, ...). QPs go
through qpsolvers; ``qp_solver=`` takes the lower-case name of an installed qpsolvers backend
(``clarabel`` by default). Backends are imported on first use, so importing graspregion never
fails, or prints anything, because an optional solver is missing.

Every backend has one record, a :class:`Backend` in :data:`BACKENDS`, as cvxpy keeps one
interface per solver: its options for LPs and QPs, the map from its own QP statuses onto the
shared ones (:data:`OPTIMAL`, :data:`INFEASIBLE`, :data:`UNBOUNDED`, :data:`INACCURATE`,
:data:`FAILED`), its place in each fallback chain, the pip extra that installs it, and its known
weaknesses on this problem family. Callers branch on the shared statuses only.

Every solve goes through :func:`with_fallbacks`: a pinned solver is tried alone and its failure
raises :class:`SolverError` naming it and its status; unpinned, the default backend is tried
first and then the others in their chain's order, and a success after a failure is recorded in
:func:`fallback_log` and warned about with :class:`SolverFallbackWarning`. An "optimal" answer is
trusted only after one residual check (:func:`kkt_residuals`: primal and dual residuals and the
duality gap, from the backend's multipliers). Infeasibility is decided by one feasibility LP
(:func:`feasibility_violation`), never by a backend's status alone.

Thread safety: compiled cvxpy problems are cached per thread (:func:`compiled`), so concurrent
calls never share a problem whose parameters another call is setting; the fallback log is guarded
by a lock. Nothing here changes process-wide warning filters.
"""

from __future__ import annotations

import contextlib
import os
import threading
import time
import warnings
from collections import deque
from collections.abc import Callable, Hashable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from functools import cache
from types import MappingProxyType
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from ._deprecation import external_stacklevel
from .exceptions import InvalidInput, SolverError, SolverFallbackWarning
from .tolerances import KKT_RTOL, LP_RTOL, POLISH_ACTIVE_RTOL

T = TypeVar("T")

__all__ = [
    "BACKENDS",
    "DEFAULT_LP_SOLVER",
    "DEFAULT_QP_SOLVER",
    "FAILED",
    "INACCURATE",
    "INFEASIBLE",
    "OPTIMAL",
    "UNBOUNDED",
    "Backend",
    "Fallback",
    "LPSolution",
    "QPSolution",
    "Residuals",
    "available_lp_solvers",
    "available_qp_solvers",
    "fallback_log",
    "feasibility_violation",
    "run_qp",
    "kkt_residuals",
    "shared_status",
    "solve_least_norm",
    "solve_lp",
    "solve_qp",
    "with_fallbacks",
]

OPTIMAL = "optimal"
INFEASIBLE = "infeasible"
UNBOUNDED = "unbounded"
INACCURATE = "inaccurate"
FAILED = "failed"

DEFAULT_LP_SOLVER = "clarabel"
#: Chosen by measurement (``python -m benchmarks qp-default``, 200 force QPs from four polygons,
#: with and without gravity): Clarabel solved 200/200 with raw residuals at most 2e-12 in 0.34 ms
#: median; HiGHS 200/200, 1.15 ms; SCS 199/200, 0.59 ms; OSQP 197/200, 0.71 ms.
DEFAULT_QP_SOLVER = "clarabel"

KINDS = ("lp", "qp", "conic")


@dataclass(frozen=True)
class Backend:
    """What graspregion knows about one backend.

    Attributes
    ----------
    name
        Lower-case name, as cvxpy and qpsolvers spell it.
    lp_options
        Keywords for cvxpy's ``solve`` on LPs and conic programs.
    qp_options
        Keywords for qpsolvers on QPs.
    qp_status
        The backend's own QP statuses (as qpsolvers reports them, see :func:`raw_qp_status`) and
        the shared status each means; anything else is :data:`FAILED`.
    ranks
        Place in each fallback chain (``"lp"``, ``"qp"``, ``"conic"``; 0 is the default); a kind
        missing here is never tried unpinned.
    qp_sparse
        Whether qpsolvers wants its matrices sparse (CSC) for this backend.
    extra
        The pip extra that installs it (``pip install graspregion[extra]``), or None when it comes
        with graspregion.
    weaknesses
        Known weaknesses on this problem family, by problem kind: the backend may fail there, and
        then says so with a :class:`SolverError`; it never returns a wrong answer.
    """

    name: str
    lp_options: Mapping[str, Any] = field(default_factory=dict)
    qp_options: Mapping[str, Any] = field(default_factory=dict)
    qp_status: Mapping[str, str] = field(default_factory=dict)
    ranks: Mapping[str, int] = field(default_factory=dict)
    qp_sparse: bool = False
    extra: str | None = None
    weaknesses: Mapping[str, str] = field(default_factory=dict)


_FOUND = {"found": OPTIMAL, "not found": FAILED}

#: Every backend graspregion has a record of. Backends installed but not listed get a plain
#: record (default options, no fallback rank).
BACKENDS: Mapping[str, Backend] = MappingProxyType(
    {
        "clarabel": Backend(
            "clarabel",
            # At its defaults (1e-8) Clarabel meets the 1e-7 LP checks on every benchmark LP;
            # tightened to 1e-10 it stalls on the near-degenerate LPs of small mu.
            qp_options={"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10},
            qp_status={
                "Solved": OPTIMAL,
                "AlmostSolved": INACCURATE,
                "PrimalInfeasible": INFEASIBLE,
                "AlmostPrimalInfeasible": INACCURATE,
                "DualInfeasible": UNBOUNDED,
                "AlmostDualInfeasible": INACCURATE,
            },
            ranks={"lp": 0, "qp": 0, "conic": 0},
            qp_sparse=True,
            weaknesses={"qp": "reports PrimalInfeasible on some feasible force QPs with an edge ~1e-5 of the object"},
        ),
        "highs": Backend(
            "highs",
            qp_status=_FOUND,
            # Simplex returns basic solutions and copes with the degenerate, nearly parallel
            # constraints of thin pieces, where an interior-point method occasionally stalls.
            ranks={"lp": 1, "qp": 1},
            qp_sparse=True,
            extra="highs",
        ),
        "scipy": Backend("scipy", ranks={"lp": 2}),
        "scs": Backend(
            "scs",
            lp_options={"eps_abs": 1e-9, "eps_rel": 1e-9, "max_iters": 200_000},
            qp_options={"eps_abs": 1e-9, "eps_rel": 1e-9, "max_iters": 200_000},
            qp_status={
                "solved": OPTIMAL,
                "solved (inaccurate - reached max_iters)": INACCURATE,
                "solved_inaccurate": INACCURATE,
                "infeasible": INFEASIBLE,
                "unbounded": UNBOUNDED,
            },
            ranks={"lp": 3, "qp": 6, "conic": 2},
            qp_sparse=True,
            weaknesses={"lp": "first-order: on the LPs of single-point pieces it can end optimal_inaccurate"},
        ),
        "ecos": Backend(
            "ecos",
            # ECOS at its defaults (1e-8) is accurate enough here, and stays so at 1e-10.
            lp_options={"abstol": 1e-10, "reltol": 1e-10, "feastol": 1e-10},
            qp_status={"0": OPTIMAL, "1": INFEASIBLE, "2": UNBOUNDED, "10": INACCURATE, "11": INACCURATE},
            ranks={"lp": 4, "qp": 8, "conic": 1},
            extra="ecos",
            weaknesses={"qp": "ends inaccurate (exit flags 10, 11) on some feasible force QPs"},
        ),
        "osqp": Backend(
            "osqp",
            lp_options={"eps_abs": 1e-9, "eps_rel": 1e-9, "polishing": True, "max_iter": 1_000_000},
            qp_options={
                "eps_abs": 1e-9,
                "eps_rel": 1e-9,
                "polishing": True,
                "max_iter": 1_000_000,
                "raise_error": False,
            },
            qp_status={
                "solved": OPTIMAL,
                "solved inaccurate": INACCURATE,
                "primal infeasible": INFEASIBLE,
                "primal infeasible inaccurate": INACCURATE,
                "dual infeasible": UNBOUNDED,
                "dual infeasible inaccurate": INACCURATE,
            },
            ranks={"lp": 5, "qp": 7},
            qp_sparse=True,
            weaknesses={
                "lp": "first-order (ADMM): does not converge on the narrow-wedge redundancy LPs of 3-finger pieces",
            },
        ),
        "piqp": Backend(
            "piqp",
            # PIQP at 1e-9 or tighter hits its iteration limit on piece LPs; its LP defaults pass.
            qp_options={"eps_abs": 1e-10, "eps_rel": 1e-10},
            qp_status={
                "Status.PIQP_SOLVED": OPTIMAL,
                "Status.PIQP_PRIMAL_INFEASIBLE": INFEASIBLE,
                "Status.PIQP_DUAL_INFEASIBLE": UNBOUNDED,
            },
            ranks={"qp": 2},
            extra="piqp",
            weaknesses={"lp": "at its defaults it fails some piece LPs (iteration limit)"},
        ),
        "daqp": Backend(
            "daqp",
            qp_status=_FOUND,
            ranks={"qp": 3},
            extra="daqp",
            weaknesses={
                "lp": "solves LPs by proximal iterations: on piece LPs its duality gap (~1e-6) fails the check"
            },
        ),
        "quadprog": Backend("quadprog", qp_status=_FOUND, ranks={"qp": 4}, extra="quadprog"),
        "cvxopt": Backend(
            "cvxopt",
            # Tightened to 1e-9 CVXOPT fails half the screening LPs; at its defaults ~8% of
            # redundancy optima are off by ~2e-7, which the duality-gap check refuses.
            qp_status={"optimal": OPTIMAL, "primal infeasible": INFEASIBLE, "dual infeasible": UNBOUNDED},
            ranks={"qp": 5},
            extra="cvxopt",
            weaknesses={"lp": "interior point without presolve: fails (solver_error) on some degenerate region LPs"},
        ),
        "glpk": Backend("glpk", extra="glpk"),
        "proxqp": Backend(
            "proxqp",
            lp_options={"eps_abs": 1e-9, "eps_rel": 0.0},
            qp_options={"eps_abs": 1e-10, "eps_rel": 0.0},
            qp_status={
                "QPSolverOutput.PROXQP_SOLVED": OPTIMAL,
                "QPSolverOutput.PROXQP_PRIMAL_INFEASIBLE": INFEASIBLE,
                "QPSolverOutput.PROXQP_DUAL_INFEASIBLE": UNBOUNDED,
                "QPSolverOutput.PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE": INACCURATE,
            },
            ranks={"qp": 9},
            extra="proxqp",
            weaknesses={
                "lp": "a QP method: on some degenerate LPs (P = 0) it reports infeasible for a feasible problem",
                "qp": "reports PRIMAL_INFEASIBLE on some feasible force QPs",
            },
        ),
    }
)


def backend(name: str) -> Backend:
    """The record of backend ``name`` (a plain one for a backend graspregion has no record of)."""
    return BACKENDS.get(name, Backend(name))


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


def _installed(kind: str) -> tuple[str, ...]:
    return available_qp_solvers() if kind == "qp" else available_lp_solvers()


def resolve_solver(kind: str, solver: object) -> str:
    """Check a solver name for ``kind`` (``"lp"``, ``"qp"`` or ``"conic"``); None means the default."""
    default = DEFAULT_QP_SOLVER if kind == "qp" else DEFAULT_LP_SOLVER
    if solver is None:
        return default
    keyword = f"{kind}_solver"
    if not isinstance(solver, str):
        raise InvalidInput(f"{keyword} must be a solver name (a string), got {solver!r}")
    name = solver.lower()
    installed = _installed(kind)
    if name not in installed:
        label = kind.upper() if kind != "conic" else "conic"
        extra = backend(name).extra or name
        raise InvalidInput(
            f"{label} solver {solver!r} is not installed; installed {label} solvers: "
            f"{', '.join(installed)} (install another with pip install graspregion[{extra}])"
        )
    return name


def resolve_lp_solver(solver: object) -> str:
    """:func:`resolve_solver` for LPs."""
    return resolve_solver("lp", solver)


def resolve_qp_solver(solver: object) -> str:
    """:func:`resolve_solver` for QPs."""
    return resolve_solver("qp", solver)


def chain(kind: str, solver: str | None, *, prefer: str | None = None) -> tuple[str, ...]:
    """The backends :func:`with_fallbacks` tries, in order: the pinned one alone, or the chain.

    Unpinned, ``prefer`` (or the default) comes first, then every installed backend with a rank
    for ``kind``, by rank.
    """
    if kind not in KINDS:
        raise ValueError(f"unknown problem kind {kind!r}")
    if solver is not None:
        return (resolve_solver(kind, solver),)
    installed = _installed(kind)
    ranked = sorted((record.ranks[kind], name) for name, record in BACKENDS.items() if kind in record.ranks)
    first = prefer if prefer in installed else resolve_solver(kind, None)
    return tuple(dict.fromkeys([first] + [name for _, name in ranked if name in installed]))


# ----------------------------------------------------------------------------------- fallbacks
@dataclass(frozen=True)
class Fallback:
    """One time a backend failed and another, unpinned, took over."""

    kind: str
    failed: tuple[tuple[str, str], ...]
    used: str


_FALLBACK_LOG: deque[Fallback] = deque(maxlen=1000)
_FALLBACK_LOCK = threading.Lock()


def note_fallback(kind: str, failed: tuple[tuple[str, str], ...], used: str) -> None:
    """Record that ``used`` answered after ``failed`` did not: in :func:`fallback_log` and as a warning."""
    record = Fallback(kind, failed, used)
    with _FALLBACK_LOCK:
        _FALLBACK_LOG.append(record)
    attempts = ", ".join(f"{name} ({status})" for name, status in failed)
    warnings.warn(
        f"{kind} solved by {used} after {attempts} failed", SolverFallbackWarning, stacklevel=external_stacklevel()
    )


def fallback_log() -> list[Fallback]:
    """The most recent (up to 1000) fallbacks from one backend to another, oldest first, from every thread."""
    with _FALLBACK_LOCK:
        return list(_FALLBACK_LOG)


_LABELS = {"lp": "LP", "qp": "QP", "conic": "conic program"}


def with_fallbacks(
    kind: str,
    solver: str | None,
    attempt: Callable[[str], T],
    *,
    prefer: str | None = None,
    label: str | None = None,
    on_failure: Callable[[SolverError], None] | None = None,
) -> tuple[T, tuple[tuple[str, str], ...]]:
    """Run ``attempt(name)`` with the pinned backend, or along ``kind``'s fallback chain.

    Parameters
    ----------
    kind
        ``"lp"``, ``"qp"`` or ``"conic"``: which names ``solver`` may take and which chain to follow.
    solver
        A pinned backend, or None for the chain (see :func:`chain`).
    attempt
        Solves with one backend; raises :class:`SolverError` when that backend fails.
    prefer
        Backend to try first when unpinned (default: the kind's default).
    label
        What the warning calls the problem (default ``"LP"``, ``"QP"`` or ``"conic program"``).
    on_failure
        Called with the first failure; it may raise to end the chain (for instance
        :class:`NotGraspable`, once a feasibility LP shows that the problem has no solution).

    Returns
    -------
    The first successful result and the ``(solver, status)`` of each attempt that failed before it.

    Raises
    ------
    SolverError
        When the pinned backend fails, or every backend of the chain does; the message names each
        backend tried and its status.
    """
    names = chain(kind, solver, prefer=prefer)
    failures: list[SolverError] = []
    for name in names:
        try:
            result = attempt(name)
        except SolverError as exn:
            if not failures and on_failure is not None:
                on_failure(exn)
            failures.append(exn)
            continue
        failed = tuple((f.solver, f.status) for f in failures)
        if failed:
            note_fallback(label or _LABELS[kind], failed, name)
        return result, failed
    if len(failures) == 1:
        raise failures[0]
    attempts = "; ".join(str(f) for f in failures)
    raise SolverError(failures[0].solver, failures[0].status, f"and every fallback failed too: {attempts}")


# ------------------------------------------------------------------------------ residual check
@dataclass(frozen=True)
class Residuals:
    """How far a point and its multipliers are from the optimum of an LP or QP.

    For ``min 1/2 x' P x + q' x  s.t.  G x <= h (z >= 0),  A x = b (y)``: ``primal`` is the largest
    constraint violation, ``dual`` the largest entry of ``P x + q + G' z + A' y`` together with any
    negative ``z``, and ``gap`` the largest complementarity product ``|z_i (h - G x)_i|``.
    """

    primal: float
    dual: float
    gap: float

    def within(self, rtol: float, scale: float) -> bool:
        """Whether the residuals are small for data of magnitude ``scale``.

        The primal and dual residuals are in the units of ``x`` and of the gradient, so they are
        compared with ``rtol * scale``; complementarity products with ``rtol * scale**2``.
        """
        return max(self.primal, self.dual) <= rtol * scale and self.gap <= rtol * scale * scale


def kkt_residuals(
    P: Any,
    q: NDArray[np.float64],
    G: Any,
    h: NDArray[np.float64],
    A: Any,
    b: NDArray[np.float64],
    x: NDArray[np.float64],
    z: NDArray[np.float64] | None,
    y: NDArray[np.float64] | None,
) -> Residuals:
    """The KKT residuals of ``x`` with multipliers ``z`` (inequalities) and ``y`` (equalities).

    ``P`` may be None (an LP). Without multipliers the dual residual and gap are infinite.
    """
    slack = h - G @ x
    primal = max(float(np.max(-slack, initial=0.0)), float(np.max(np.abs(A @ x - b), initial=0.0)))
    if z is None or y is None:
        return Residuals(primal, np.inf, np.inf)
    gradient = np.asarray(q, dtype=float) + (0.0 if P is None else P @ x)
    stationarity = gradient + G.T @ z + A.T @ y
    dual = max(float(np.max(np.abs(stationarity), initial=0.0)), float(np.max(-z, initial=0.0)))
    gap = float(np.max(np.abs(z * slack), initial=0.0))
    return Residuals(primal, dual, gap)


def feasibility_violation(
    G: NDArray[np.float64],
    h: NDArray[np.float64],
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    *,
    lp_solver: str | None = None,
) -> float:
    """The least possible largest violation of ``G x <= h, A x = b``: 0 exactly when it is feasible.

    One LP, ``min t  s.t.  G x - h <= t,  -t <= A x - b <= t,  t >= 0``, always feasible and
    bounded; every infeasibility decision in graspregion reads it (against a tolerance relative to
    the data), never a backend's status.
    """
    m = G.shape[1]
    ones_G = np.ones((len(h), 1))
    ones_A = np.ones((len(b), 1))
    A_ub = np.block([[G, -ones_G], [A, -ones_A], [-A, -ones_A], [np.zeros((1, m)), -np.ones((1, 1))]])
    b_ub = np.concatenate([h, b, -b, [0.0]])
    c = np.zeros(m + 1)
    c[-1] = 1.0
    return max(0.0, solve_lp(c, A_ub, b_ub, solver=lp_solver).objective)


# ------------------------------------------------------------------------------------------ LP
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

_LOCAL = threading.local()


def compiled(key: Hashable, build: Callable[[], T]) -> T:
    """A compiled problem for ``key``, built once per thread with ``build()``.

    cvxpy problems are re-solved with new parameter values, so a problem must never be shared
    between threads: each thread gets its own.
    """
    cache_ = getattr(_LOCAL, "problems", None)
    if cache_ is None:
        cache_ = _LOCAL.problems = {}
    if key not in cache_:
        cache_[key] = build()
    return cache_[key]


class _ParametrizedLP:
    """``min c x  s.t.  A_ub x <= b_ub,  A_eq x = b_eq`` of a fixed shape, parametrised by its data."""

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


_HIGHS_LOCK = threading.Lock()
_HIGHS_QUIET = threading.Event()


def _silence_highs_banner() -> None:
    """HiGHS prints a banner on stdout's file descriptor the first time it starts; swallow it, once."""
    if _HIGHS_QUIET.is_set():
        return
    with _HIGHS_LOCK:
        if _HIGHS_QUIET.is_set():
            return
        try:
            import highspy
        except ImportError:  # pragma: no cover - cvxpy's and qpsolvers' HiGHS interfaces need highspy
            _HIGHS_QUIET.set()
            return
        with _stdout_fd_silenced():
            highspy.Highs()
        _HIGHS_QUIET.set()


@contextlib.contextmanager
def _stdout_fd_silenced() -> Iterator[None]:
    import sys

    with contextlib.suppress(Exception):
        sys.stdout.flush()
    saved = os.dup(1)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(null)
        os.close(saved)


def run_cvxpy(problem: Any, name: str) -> float:
    """Solve a built cvxpy problem with backend ``name``; return the seconds the solve took.

    The problem is compiled with ``get_problem_data`` and solved with ``solve_via_data``; its
    status is read before the solution is unpacked, so that cvxpy never warns about an inaccurate
    answer that graspregion refuses anyway (and no warning filter is touched).

    Raises
    ------
    SolverError
        Unless the backend reports an accurate optimum.
    """
    import cvxpy as cp

    if name == "highs":
        _silence_highs_banner()
    options = dict(backend(name).lp_options)
    start = time.perf_counter()
    try:
        # cvxpy's bound propagation multiplies infinite bounds by zero coefficients; numpy's error
        # state is per thread (a context variable), so this silences only that, only here.
        with np.errstate(invalid="ignore"):
            data, solving_chain, inverse = problem.get_problem_data(name.upper(), solver_opts=options)
        # No warm start: cvxpy would update the previous backend object in place, and Clarabel's
        # updated solver keeps the old data's equilibration, which made answers depend on what was
        # solved before (seen as spurious "optimal_inaccurate").
        raw = solving_chain.solve_via_data(problem, data, warm_start=False, verbose=False, solver_opts=options)
        status = str(solving_chain.invert(raw, inverse).status)
    except cp.error.SolverError as exn:
        raise SolverError(name, FAILED, str(exn)) from exn
    except (ValueError, ArithmeticError) as exn:  # backends refuse data they cannot represent
        raise SolverError(name, FAILED, f"{type(exn).__name__}: {exn}") from exn
    elapsed = time.perf_counter() - start
    if _CVXPY_STATUS.get(status, FAILED) != OPTIMAL:
        raise SolverError(name, status, "on a problem that is feasible and bounded by construction")
    problem.unpack_results(raw, solving_chain, inverse)
    return elapsed


def solve_lp(
    c: NDArray[np.float64],
    A_ub: NDArray[np.float64] | None = None,
    b_ub: NDArray[np.float64] | None = None,
    A_eq: NDArray[np.float64] | None = None,
    b_eq: NDArray[np.float64] | None = None,
    *,
    solver: str | None = None,
    prefer: str | None = None,
) -> LPSolution:
    """Solve ``min c @ x  s.t.  A_ub x <= b_ub,  A_eq x = b_eq`` through cvxpy.

    The LP must be feasible and bounded: graspregion only builds LPs that are, so any other
    outcome is a solver failure. The answer is checked (:func:`kkt_residuals`: primal residual,
    dual residual and duality gap below ``LP_RTOL`` relative to the data) before it is returned.
    Unpinned, the chain of :func:`with_fallbacks` is followed, from ``prefer`` (default the
    default backend; ``"highs"`` when a vertex, basic, solution is wanted).

    Raises
    ------
    SolverError
        If the backend (every backend, when unpinned) fails, reports anything but an accurate
        optimum, or returns a point whose residuals exceed the check.
    """
    c = np.asarray(c, dtype=float)
    A_ub_ = np.zeros((0, c.size)) if A_ub is None else np.asarray(A_ub, dtype=float)
    b_ub_ = np.zeros(0) if b_ub is None else np.asarray(b_ub, dtype=float)
    A_eq_ = np.zeros((0, c.size)) if A_eq is None else np.asarray(A_eq, dtype=float)
    b_eq_ = np.zeros(0) if b_eq is None else np.asarray(b_eq, dtype=float)
    solution, failures = with_fallbacks(
        "lp", solver, lambda name: _solve_lp_with(name, c, A_ub_, b_ub_, A_eq_, b_eq_), prefer=prefer
    )
    return replace(solution, fallbacks=failures) if failures else solution


def _solve_lp_with(
    name: str,
    c: NDArray[np.float64],
    A_ub: NDArray[np.float64],
    b_ub: NDArray[np.float64],
    A_eq: NDArray[np.float64],
    b_eq: NDArray[np.float64],
) -> LPSolution:
    lp = compiled(("lp", c.size, len(b_ub), len(b_eq), name), lambda: _ParametrizedLP(c.size, len(b_ub), len(b_eq)))
    lp.c.value = c
    if lp.A_ub is not None:
        lp.A_ub.value, lp.b_ub.value = A_ub, b_ub
    if lp.A_eq is not None:
        lp.A_eq.value, lp.b_eq.value = A_eq, b_eq
    elapsed = run_cvxpy(lp.problem, name)
    if lp.x.value is None:
        raise SolverError(name, FAILED, "reported optimal without a solution")
    x = np.asarray(lp.x.value, dtype=float)
    z, y = _multipliers(lp.inequality), _multipliers(lp.equality)
    residuals = kkt_residuals(None, c, A_ub, b_ub, A_eq, b_eq, x, z, y)
    magnitude = 1.0 + max(float(np.max(np.abs(b_ub), initial=0.0)), float(np.max(np.abs(b_eq), initial=0.0)))
    if residuals.primal > LP_RTOL * magnitude:
        raise SolverError(name, INACCURATE, f"reported optimal with primal residual {residuals.primal:.3g}")
    objective = float(c @ x)
    # Without multipliers (some backends give none) only the point's feasibility is checked.
    if z is not None and y is not None:
        duality = max(residuals.dual, abs(objective + float(b_ub @ z) + float(b_eq @ y)))
        if duality > LP_RTOL * (magnitude + abs(objective)):
            raise SolverError(
                name, INACCURATE, f"reported optimal with a duality gap or dual residual of {duality:.3g}"
            )
    return LPSolution(x=x, objective=objective, solver=name, solve_time=elapsed)


def _multipliers(constraint: Any) -> NDArray[np.float64] | None:
    """A constraint's multipliers from the backend (empty for no constraint, None when missing)."""
    if constraint is None:
        return np.zeros(0)
    value = constraint.dual_value
    return None if value is None else np.asarray(value, dtype=float).reshape(-1)


# ------------------------------------------------------------------------------------------ QP
@dataclass(frozen=True)
class QPSolution:
    """Result of :func:`solve_qp`: a point that passed the residual check.

    Attributes
    ----------
    x
        The polished optimum.
    objective
        ``1/2 x' P x + q' x``.
    residuals
        Its :class:`Residuals`.
    solver
        Backend that solved it.
    raw_status
        That backend's own status.
    solve_time
        Seconds spent in the backend's solve call.
    fallbacks
        ``(solver, status)`` of each backend that failed before ``solver`` succeeded.
    """

    x: NDArray[np.float64]
    objective: float
    residuals: Residuals
    solver: str
    raw_status: str
    solve_time: float
    fallbacks: tuple[tuple[str, str], ...] = ()


def raw_qp_status(solution: Any) -> str:
    """The backend's own status, wherever qpsolvers keeps it for that backend."""
    extras = solution.extras or {}
    if "status" in extras:
        return str(extras["status"])
    info = extras.get("info")
    if info is not None and hasattr(info, "status"):
        return str(info.status)
    if "exitFlag" in extras:
        return str(int(extras["exitFlag"]))
    return "found" if solution.found else "not found"


def shared_status(raw: str, solver: str | None = None) -> str:
    """Map a backend's own QP status onto the shared statuses; anything unknown is :data:`FAILED`.

    With ``solver``, its record's map (:attr:`Backend.qp_status`) is used; without, every
    record's map is searched (statuses of different backends do not collide).
    """
    if solver is not None:
        return backend(solver).qp_status.get(raw, FAILED)
    for record in BACKENDS.values():
        if raw in record.qp_status:
            return record.qp_status[raw]
    return FAILED


def solve_qp(
    P: Any,
    q: NDArray[np.float64],
    G: NDArray[np.float64],
    h: NDArray[np.float64],
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    *,
    solver: str | None = None,
    scale: float = 1.0,
    rtol: float = 1e-6,
    label: str = "QP",
    on_failure: Callable[[SolverError], None] | None = None,
) -> QPSolution:
    """Solve ``min 1/2 x' P x + q' x  s.t.  G x <= h,  A x = b`` (``P`` positive definite) through qpsolvers.

    A backend's "optimal" answer is polished (its active constraints solved exactly as equalities,
    kept when the KKT conditions hold) and then checked: :func:`kkt_residuals` below
    ``rtol * max(scale, |x|)``. Unpinned, the chain of :func:`with_fallbacks` is followed.

    Parameters
    ----------
    P, q, G, h, A, b
        Dense arrays.
    solver
        qpsolvers backend, or None for the chain.
    scale
        Magnitude of the data (for instance the largest force or wrench): residuals are relative
        to it.
    rtol
        Relative residual target.
    label
        What warnings and errors call the problem.
    on_failure
        Called with the first failure, see :func:`with_fallbacks` (callers decide infeasibility
        there, by :func:`feasibility_violation`).

    Raises
    ------
    SolverError
        When the pinned backend, or every backend, fails or misses the residual target.
    """
    solution, failures = with_fallbacks(
        "qp",
        solver,
        lambda name: _solve_qp_with(name, P, q, G, h, A, b, scale, rtol),
        label=label,
        on_failure=on_failure,
    )
    return replace(solution, fallbacks=failures) if failures else solution


def solve_least_norm(
    G: NDArray[np.float64],
    h: NDArray[np.float64],
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    *,
    scale: float,
    rtol: float,
    qp_solver: str | None,
    lp_solver: str | None,
    label: str,
    infeasible: Callable[[], Exception],
) -> NDArray[np.float64]:
    """The point of least norm ``min |x|^2  s.t.  G x <= h,  A x = b``, by :func:`solve_qp`.

    Infeasibility is decided, at the first backend failure, by :func:`feasibility_violation`
    against ``rtol * scale``: then ``infeasible()`` is raised instead of trying other backends.
    """
    m = G.shape[1]

    def decide(failure: SolverError) -> None:
        if feasibility_violation(G, h, A, b, lp_solver=lp_solver) > rtol * scale:
            raise infeasible() from failure

    solution = solve_qp(
        2.0 * np.eye(m),
        np.zeros(m),
        G,
        h,
        A,
        b,
        solver=qp_solver,
        scale=scale,
        rtol=rtol,
        label=label,
        on_failure=decide,
    )
    return solution.x


def run_qp(
    name: str,
    P: Any,
    q: NDArray[np.float64],
    G: Any,
    h: NDArray[np.float64],
    A: Any,
    b: NDArray[np.float64],
) -> tuple[NDArray[np.float64], str, float]:
    """One backend's raw answer to a QP: ``(x, raw status, seconds)``, unchecked.

    Raises
    ------
    SolverError
        When the backend raises, or its status (mapped by its record) is not :data:`OPTIMAL` with
        a finite ``x``.
    """
    import qpsolvers
    import scipy.sparse as sparse

    record = backend(name)
    if name == "highs":
        _silence_highs_banner()
    matrices = [P, G, A]
    if record.qp_sparse:
        matrices = [sparse.csc_matrix(m) for m in matrices]
    elif any(sparse.issparse(m) for m in matrices):
        matrices = [m.toarray() if sparse.issparse(m) else m for m in matrices]
    problem = qpsolvers.Problem(matrices[0], q, matrices[1], h, matrices[2], b)
    start = time.perf_counter()
    try:
        result = qpsolvers.solve_problem(problem, solver=name, **record.qp_options)
    except Exception as exn:  # backends raise many kinds; all mean the same to the caller
        raise SolverError(name, FAILED, f"{type(exn).__name__}: {exn}") from exn
    elapsed = time.perf_counter() - start
    raw = raw_qp_status(result)
    status = shared_status(raw, name)
    if status != OPTIMAL or not result.found or result.x is None or not np.isfinite(result.x).all():
        detail = f"({status})" if status != OPTIMAL else "(optimal without a finite solution)"
        raise SolverError(name, raw, detail)
    return np.asarray(result.x, dtype=float), raw, elapsed


def _solve_qp_with(
    name: str,
    P: NDArray[np.float64],
    q: NDArray[np.float64],
    G: NDArray[np.float64],
    h: NDArray[np.float64],
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    scale: float,
    rtol: float,
) -> QPSolution:
    raw_x, raw, elapsed = run_qp(name, P, q, G, h, A, b)
    x = polish(P, q, G, h, A, b, raw_x, scale)
    size = max(scale, float(np.abs(x).max(initial=0.0)))
    residuals = qp_residuals(P, q, G, h, A, b, x)
    if not residuals.within(rtol, size):
        raise SolverError(
            name, f"{INACCURATE} (residuals {residuals.primal:.2g}, {residuals.dual:.2g}, {residuals.gap:.2g})"
        )
    return QPSolution(
        x=x,
        objective=float(0.5 * x @ P @ x + q @ x),
        residuals=residuals,
        solver=name,
        raw_status=raw,
        solve_time=elapsed,
    )


def _active_multipliers(
    P: NDArray[np.float64],
    q: NDArray[np.float64],
    G: NDArray[np.float64],
    A: NDArray[np.float64],
    x: NDArray[np.float64],
    active: NDArray[np.bool_],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Multipliers ``(z, y)`` that best satisfy stationarity with ``active`` inequalities, ``z >= 0``.

    A bounded least-squares problem, so that a degenerate active set (more active constraints
    than needed) cannot make a true optimum look dual-infeasible.
    """
    from scipy.optimize import lsq_linear

    M = np.vstack([A, G[active]])
    target = -(P @ x + q)
    z = np.zeros(len(G))
    if not len(M):
        return z, np.zeros(0)
    lower = np.concatenate([np.full(len(A), -np.inf), np.zeros(int(active.sum()))])
    multipliers = lsq_linear(M.T, target, bounds=(lower, np.full(len(M), np.inf)), method="bvls").x
    z[active] = multipliers[len(A) :]
    return z, multipliers[: len(A)]


def polish_least_norm_batch(
    G: NDArray[np.float64],
    h: NDArray[np.float64],
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    x: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """:func:`polish` for many least-norm QPs ``min |x|^2  s.t.  G_k x <= h_k,  A_k x = b_k`` at once.

    ``G`` is ``(K, r, m)``, ``A`` ``(K, p, m)``, ``x`` ``(K, m)`` approximate optima. Each block's
    KKT system, with its active inequalities as equalities and the others' multipliers zero, is
    solved in the least-squares sense; the polished point is accepted where stationarity, the
    multipliers' signs (to ``KKT_RTOL``) and the constraints (to ``1e-3 KKT_RTOL``), relative to
    ``max(1, |x|)``, hold, exactly as :func:`polish` accepts it. Returns the polished points and
    which were accepted; the others are left for :func:`polish` and :func:`qp_residuals` one by one.
    """
    K, r, m = G.shape
    p = A.shape[1]
    size = np.maximum(1.0, np.abs(x).max(axis=1, initial=0.0))
    active = np.einsum("krm,km->kr", G, x) - h >= -POLISH_ACTIVE_RTOL * size[:, None]
    N = m + p + r
    system = np.zeros((K, N, N))
    system[:, np.arange(m), np.arange(m)] = 2.0
    system[:, :m, m : m + p] = A.transpose(0, 2, 1)
    system[:, :m, m + p :] = G.transpose(0, 2, 1)
    system[:, m : m + p, :m] = A
    system[:, m + p :, :m] = np.where(active[:, :, None], G, 0.0)
    inactive_rows = np.where(~active, 1.0, 0.0)
    system[:, np.arange(m + p, N), np.arange(m + p, N)] = inactive_rows
    rhs = np.concatenate([np.zeros((K, m)), b, np.where(active, h, 0.0)], axis=1)
    solution = np.einsum("kij,kj->ki", np.linalg.pinv(system), rhs)
    polished, y, z = solution[:, :m], solution[:, m : m + p], solution[:, m + p :]
    stationarity = 2.0 * polished + np.einsum("kpm,kp->km", A, y) + np.einsum("krm,kr->km", G, z)
    tolerance = KKT_RTOL * size
    feasibility = 1e-3 * tolerance
    accepted = (
        (np.abs(stationarity).max(axis=1, initial=0.0) <= tolerance)
        & (z.min(axis=1, initial=0.0) >= -tolerance)
        & ((np.einsum("krm,km->kr", G, polished) - h).max(axis=1, initial=0.0) <= feasibility)
        & (np.abs(np.einsum("kpm,km->kp", A, polished) - b).max(axis=1, initial=0.0) <= feasibility)
        & np.isfinite(polished).all(axis=1)
    )
    return polished, accepted


def qp_residuals(
    P: NDArray[np.float64],
    q: NDArray[np.float64],
    G: NDArray[np.float64],
    h: NDArray[np.float64],
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    x: NDArray[np.float64],
) -> Residuals:
    """:func:`kkt_residuals` of ``x`` with least-squares multipliers on its active constraints."""
    size = max(1.0, float(np.abs(x).max(initial=0.0)))
    active = G @ x - h >= -POLISH_ACTIVE_RTOL * size
    z, y = _active_multipliers(P, q, G, A, x, active)
    return kkt_residuals(P, q, G, h, A, b, x, z, y)


def polish(
    P: NDArray[np.float64],
    q: NDArray[np.float64],
    G: NDArray[np.float64],
    h: NDArray[np.float64],
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    x: NDArray[np.float64],
    scale: float,
) -> NDArray[np.float64]:
    """Re-solve the KKT system with ``x``'s active constraints as equalities; keep it if optimal.

    Returns the polished point when stationarity, the multipliers' signs (to ``KKT_RTOL``) and
    the constraints (to ``1e-3 KKT_RTOL``, relative to ``max(scale, |x|)``) hold, else ``x``.
    """
    size = max(scale, float(np.abs(x).max(initial=0.0)))
    active = G @ x - h >= -POLISH_ACTIVE_RTOL * size
    M = np.vstack([A, G[active]])
    rhs = np.concatenate([b, h[active]])
    k = len(M)
    system = np.block([[P, M.T], [M, np.zeros((k, k))]])
    solution = np.linalg.lstsq(system, np.concatenate([-q, rhs]), rcond=None)[0]
    polished, multipliers = solution[: len(x)], solution[len(x) :]
    stationary = np.max(np.abs(P @ polished + q + M.T @ multipliers), initial=0.0) <= KKT_RTOL * size
    dual_feasible = np.all(multipliers[len(b) :] >= -KKT_RTOL * size)
    feasibility = 1e-3 * KKT_RTOL * size
    primal_feasible = (
        np.all(G @ polished - h <= feasibility) and np.max(np.abs(A @ polished - b), initial=0.0) <= feasibility
    )
    return polished if stationary and dual_feasible and primal_feasible else x
