"""Optimal placement: where on the edges to put the fingers (beyond the paper).

``objective="min-force"`` (global, exact)
    Find the placement and forces of least ``sum |f_i|^2`` that hold the object against
    ``wrench``, every normal force at least ``min_normal``. Jointly in placement and forces the
    problem looks nonconvex (torques are products ``l_i x f_i``), but it is not: with
    ``r_i = r0_i + l_i t_i`` the torque of finger ``i`` is ``(r0_i - c) x f_i + l_i s N_i``, where
    ``N_i = n_i . f_i`` is its normal force and ``s = t_i x n_i`` is +1 (counter-clockwise) or -1.
    So torque balance asks for ``sum_i l_i N_i = T(F)``, with ``T`` affine in the forces, and
    since ``N_i >= 0`` and ``0 <= l_i <= L_i`` such placements exist exactly when
    ``0 <= T(F) <= sum_i L_i N_i``, two linear inequalities. The problem over the forces is then
    one convex QP, whose optimum is the global one; a second, small LP picks, among the placements
    that realise it, the one farthest from the edges' ends (relative to their lengths). With no
    wrench the optimum lies in the equilibrium region; with one, among all placements where the
    forces can hold against it.

``objective="epsilon-l1"`` or ``"epsilon-linf"`` (global, certified to a tolerance)
    Maximise the Ferrari-Canny quality (:mod:`graspregion.quality`). It is not concave, but it
    is Lipschitz: moving the fingers by at most ``d`` along their edges moves every primitive
    wrench by at most ``d / rho`` (torque over the characteristic length), so the L1 epsilon
    changes by at most ``d / rho`` and the L-infinity one by at most ``n d / rho``. A branch and
    bound over boxes of placements evaluates the quality at each box's centre and bounds it on
    the box by the centre's value plus the Lipschitz constant times the box's half-width; boxes
    whose bound cannot beat the best value found are discarded. It stops when no box can beat
    the best by more than ``tolerance`` (relative), and reports the certified gap.
"""

from __future__ import annotations

import heapq
import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from ._deprecation import dropped_polygon_argument, renamed_keywords
from ._progress import ProgressCallback
from .analysis import Candidate
from .closure import every_cone_edge_in_play
from .contact import PlanarContacts
from .exceptions import InvalidInput, NotGraspable, SolverError
from .forces import min_norm_forces
from .quality import epsilons
from .solvers import (
    polish,
    polish_least_norm_batch,
    qp_residuals,
    resolve_lp_solver,
    resolve_qp_solver,
    run_qp,
    solve_least_norm,
)
from .tolerances import FORCE_RTOL, ROUNDING_ATOL

__all__ = ["OptimalPlacement", "PlacementBatch", "optimal_placement", "optimal_placements"]

OBJECTIVES = ("min-force", "epsilon-l1", "epsilon-linf")
#: Most quality evaluations the epsilon search may be given (about a minute on 2 cores).
MAX_EVALUATIONS = 300_000
# Boxes split together in the epsilon search, so that their children's qualities are one batch.
_BATCH = 32


@dataclass(frozen=True)
class OptimalPlacement:
    """Result of :func:`optimal_placement`.

    Attributes
    ----------
    placement
        ``(n,)`` positions ``l`` on the candidate's edges.
    forces
        ``(n, 2)`` the minimum-norm forces at that placement (with the given wrench).
    value
        The objective: ``|F|`` for ``"min-force"``, epsilon for the others.
    objective
        Which objective.
    certified_gap
        No placement is better by more than this (0 for ``"min-force"``, an exact optimum).
    evaluations
        Quality evaluations made by the search (1 for ``"min-force"``).
    method
        One sentence on how the optimum was found.
    """

    placement: NDArray[np.float64]
    forces: NDArray[np.float64]
    value: float
    objective: str
    certified_gap: float
    evaluations: int
    method: str


@dropped_polygon_argument(with_mu=True)
@renamed_keywords(solver="qp_solver")
def optimal_placement(
    candidate: Candidate,
    *,
    wrench: ArrayLike = (0.0, 0.0, 0.0),
    gravity: ArrayLike | None = None,
    objective: str = "min-force",
    min_normal: float = 1.0,
    tolerance: float = 1e-3,
    max_evaluations: int = 20_000,
    torque_scale: float | None = None,
    qp_solver: str | None = None,
    lp_solver: str | None = None,
) -> OptimalPlacement:
    """The best placement on a candidate's edges (see the module docstring for the methods).

    Parameters
    ----------
    candidate
        The edge combination (it knows its polygon and mu).
    wrench
        External wrench to hold against (torque about the origin).
    gravity
        The object's weight, added to ``wrench`` at its centroid: a weight ``W`` pointing down,
        or the weight force ``(g_x, g_y)`` (:meth:`Polygon.weight_wrench`).
    objective
        ``"min-force"`` (default; global and exact), ``"epsilon-l1"`` or ``"epsilon-linf"``
        (global to within ``tolerance``, relative, by a certified search).
    min_normal
        Least normal force per finger for the forces (and for ``"min-force"``).
    tolerance
        Relative optimality gap at which the epsilon search stops.
    max_evaluations
        Budget of quality evaluations for the epsilon search; when it runs out the result
        reports the gap it could certify.
    torque_scale
        ``rho`` for the epsilons; default the object's size.
    qp_solver
        qpsolvers backend for the forces and the min-force QP.
    lp_solver
        cvxpy backend for the feasibility and centring LPs.

    Raises
    ------
    NotGraspable
        When no placement works (no forces hold the object, or no force closure anywhere).

    Notes
    -----
    The old call ``optimal_placement(polygon, candidate, mu, ..., solver=...)`` still works, with a
    deprecation warning.
    """
    if not isinstance(candidate, Candidate):
        raise InvalidInput(f"candidate must be a graspregion Candidate, got {type(candidate).__name__}")
    normal, search = _check_settings(
        objective, min_normal, tolerance, max_evaluations, torque_scale, qp_solver, lp_solver
    )
    load = _validate.check_load(candidate.polygon, wrench, gravity)
    if objective == "min-force":
        return _least_force(candidate, load, normal, qp_solver, lp_solver)
    return _best_epsilon(candidate, objective, load, normal, *search, qp_solver)


def _check_settings(
    objective: object,
    min_normal: object,
    tolerance: object,
    max_evaluations: object,
    torque_scale: object,
    qp_solver: object,
    lp_solver: object,
) -> tuple[float, tuple[float, int, float | None]]:
    """``(min_normal, search settings)``, validated for one placement or many.

    The search settings are checked whatever the objective: a bad setting is a mistake even
    where it is not used.
    """
    if objective not in OBJECTIVES:
        raise InvalidInput(f"objective must be one of {', '.join(OBJECTIVES)}; got {objective!r}")
    normal = _validate.check_nonnegative("min_normal", min_normal)
    resolve_qp_solver(qp_solver)
    resolve_lp_solver(lp_solver)
    return normal, _check_search(tolerance, max_evaluations, torque_scale)


def _check_search(tolerance: object, max_evaluations: object, torque_scale: object) -> tuple[float, int, float | None]:
    """The epsilon search's settings, validated."""
    if isinstance(tolerance, bool) or not isinstance(tolerance, numbers.Real) or not 0 < float(tolerance) < 1:
        raise InvalidInput(f"tolerance must be a number between 0 and 1, got {tolerance!r}")
    if (
        isinstance(max_evaluations, bool)
        or not isinstance(max_evaluations, numbers.Integral)
        or not 1 <= int(max_evaluations) <= MAX_EVALUATIONS
    ):
        raise InvalidInput(
            f"max_evaluations must be a whole number from 1 to {MAX_EVALUATIONS:,} (about a minute of search), "
            f"got {max_evaluations!r}"
        )
    rho = None if torque_scale is None else _validate.check_positive("torque_scale", torque_scale)
    return float(tolerance), int(max_evaluations), rho


@dataclass(frozen=True)
class PlacementBatch:
    """Result of :func:`optimal_placements`: one row per candidate, NaN where none exists.

    Attributes
    ----------
    placements
        ``(m, n)`` optimal placements.
    forces
        ``(m, n, 2)`` the minimum-norm forces there.
    values
        ``(m,)`` the objective (``|F|`` or epsilon).
    found
        ``(m,)`` whether the candidate has a placement (False: :class:`NotGraspable` alone).
    certified_gaps
        ``(m,)`` as :attr:`OptimalPlacement.certified_gap` (0 for ``"min-force"``).
    objective
        Which objective.
    batched
        How many candidates were solved by the batched QP; the others one at a time (see
        :func:`optimal_placements`).
    """

    placements: NDArray[np.float64]
    forces: NDArray[np.float64]
    values: NDArray[np.float64]
    found: NDArray[np.bool_]
    certified_gaps: NDArray[np.float64]
    objective: str
    batched: int

    def __len__(self) -> int:
        return len(self.values)

    def __getitem__(self, index: int) -> OptimalPlacement | None:
        """Row ``index`` as an :class:`OptimalPlacement`, or None where there is no placement."""
        if not self.found[index]:
            return None
        return OptimalPlacement(
            placement=self.placements[index],
            forces=self.forces[index],
            value=float(self.values[index]),
            objective=self.objective,
            certified_gap=float(self.certified_gaps[index]),
            evaluations=1,
            method=_MIN_FORCE_METHOD if self.objective == "min-force" else "Lipschitz branch and bound",
        )


def optimal_placements(
    candidates: Sequence[Candidate],
    *,
    wrench: ArrayLike = (0.0, 0.0, 0.0),
    gravity: ArrayLike | None = None,
    objective: str = "min-force",
    min_normal: float = 1.0,
    tolerance: float = 1e-3,
    max_evaluations: int = 20_000,
    torque_scale: float | None = None,
    qp_solver: str | None = None,
    lp_solver: str | None = None,
    progress: ProgressCallback | None = None,
) -> PlacementBatch:
    """:func:`optimal_placement` of many candidates at once; candidates with none get NaN rows.

    For ``"min-force"`` (with the default ``qp_solver=None``) the candidates' QPs are solved
    together, a block of them per solver call: one sparse block-diagonal QP in which each
    candidate's force and torque balance may be violated at a cost (an exact penalty, so that a
    candidate without a placement does not make the whole block infeasible). Each candidate whose
    penalty terms come out zero is polished and certified on its own QP by the KKT conditions;
    the rest (no placement, or not certified) are solved one at a time by
    :func:`optimal_placement`, which decides infeasibility by an LP. The epsilon objectives, and
    a named ``qp_solver``, are one search per candidate.

    Parameters
    ----------
    candidates
        Candidates (of any polygons), e.g. ``analysis.candidates`` or a slice of it.
    wrench, gravity, objective, min_normal, tolerance, max_evaluations, torque_scale, qp_solver, lp_solver
        As for :func:`optimal_placement`; the same for every candidate (``gravity`` is each
        candidate's own object's weight).
    progress
        ``progress(done, total)``, called as candidates are finished.

    Returns
    -------
    PlacementBatch
    """
    rows = list(candidates)
    for candidate in rows:
        if not isinstance(candidate, Candidate):
            raise InvalidInput(f"candidates must be graspregion Candidates, got {type(candidate).__name__}")
    normal, search = _check_settings(
        objective, min_normal, tolerance, max_evaluations, torque_scale, qp_solver, lp_solver
    )
    _validate.check_wrench(wrench)
    if gravity is not None:
        _validate.check_gravity(gravity)
    count = len(rows)
    fingers = {c.fingers for c in rows}
    if len(fingers) > 1:
        raise InvalidInput(f"candidates must all have the same number of fingers, got {sorted(fingers)}")
    n = fingers.pop() if fingers else 0
    out = PlacementBatch(
        placements=np.full((count, n), np.nan),
        forces=np.full((count, n, 2), np.nan),
        values=np.full(count, np.nan),
        found=np.zeros(count, dtype=bool),
        certified_gaps=np.full(count, np.nan),
        objective=objective,
        batched=0,
    )
    by_polygon: dict[int, NDArray[np.float64]] = {}  # the weight's wrench, once per object
    for candidate in rows:
        if id(candidate.polygon) not in by_polygon:
            by_polygon[id(candidate.polygon)] = _validate.check_load(candidate.polygon, wrench, gravity)
    loads = [by_polygon[id(c.polygon)] for c in rows]
    pending = list(range(count))
    done = 0
    batched = 0
    if objective == "min-force" and qp_solver is None:
        pending = []
        for start in range(0, count, _QP_BLOCK):
            block = list(range(start, min(start + _QP_BLOCK, count)))
            solved = _least_force_block([rows[k] for k in block], [loads[k] for k in block], normal)
            for k, result in zip(block, solved, strict=True):
                if result is None:
                    pending.append(k)
                    continue
                if result is not _INFEASIBLE:
                    _store(out, k, result)
                batched += 1
            done += len(block) - sum(result is None for result in solved)
            if progress is not None:
                progress(done, count)
    for k in pending:
        try:
            if objective == "min-force":
                result = _least_force(rows[k], loads[k], normal, qp_solver, lp_solver)
            else:
                result = _best_epsilon(rows[k], objective, loads[k], normal, *search, qp_solver)
        except NotGraspable:
            result = None
        if result is not None:
            _store(out, k, result)
        done += 1
        if progress is not None:
            progress(done, count)
    if progress is not None and count == 0:
        progress(0, 0)
    return replace(out, batched=batched)


def _store(out: PlacementBatch, k: int, result: OptimalPlacement) -> None:
    out.placements[k] = result.placement
    out.forces[k] = result.forces
    out.values[k] = result.value
    out.found[k] = True
    out.certified_gaps[k] = result.certified_gap


# Candidates per batched QP: large enough to amortise a solver call, small enough to keep its
# factorisation cheap and memory bounded.
_QP_BLOCK = 512
# Cost per unit of violated balance in the batched QP (in units of the load, where the forces and
# their multipliers are of order 1): above every multiplier, so feasible candidates pay nothing.
_PENALTY = 1e4
#: Marks a candidate of the batched QP proved to have no placement.
_INFEASIBLE = OptimalPlacement(np.zeros(0), np.zeros((0, 2)), np.nan, "min-force", 0.0, 0, "no placement")


def _block_diagonal(blocks: NDArray[np.float64]) -> Any:
    """The sparse block-diagonal matrix of ``(K, r, c)`` equal-shaped dense blocks."""
    import scipy.sparse as sparse

    K, r, c = blocks.shape
    k, i, j = np.nonzero(blocks)
    return sparse.csc_matrix((blocks[k, i, j], (k * r + i, k * c + j)), shape=(K * r, K * c))


def _least_force_block(
    candidates: list[Candidate], loads: list[NDArray[np.float64]], min_normal: float
) -> list[OptimalPlacement | None]:
    """The min-force placements of a block of candidates by one sparse QP; None where not decided.

    Candidates whose penalised balance is violated get a batched feasibility LP (the largest
    violation of their constraints, minimised, as :func:`graspregion.solvers.feasibility_violation`):
    above ``FORCE_RTOL`` in units of the load they have no placement (a row of NaN, marked by
    :data:`_INFEASIBLE`); the rest are left to the one-at-a-time path.
    """
    problems = [_placement_qp(c.contacts, load, min_normal) for c, load in zip(candidates, loads, strict=True)]
    G = np.stack([problem.G for problem in problems])  # same shapes: same fingers and mu
    h = np.stack([problem.h for problem in problems])
    A = np.stack([problem.A for problem in problems])
    b = np.stack([problem.b for problem in problems])
    K, rows_G, m = G.shape
    rows_A = A.shape[1]
    balance, torque = 2, 2
    slack = 2 * balance + torque
    # Variables per candidate: F (m), s+ and s- (force balance), sigma (torque range), slacks >= 0.
    width = m + slack
    G_pen = np.zeros((K, rows_G + slack, width))
    G_pen[:, :rows_G, :m] = G
    G_pen[:, rows_G - torque : rows_G, m + 2 * balance :] = -np.eye(torque)
    G_pen[:, rows_G:, m:] = -np.eye(slack)
    A_pen = np.zeros((K, rows_A, width))
    A_pen[:, :, :m] = A
    A_pen[:, :balance, m : m + balance] = -np.eye(balance)
    A_pen[:, :balance, m + balance : m + 2 * balance] = np.eye(balance)
    P = np.zeros((K, width, width))
    P[:, np.arange(m), np.arange(m)] = 2.0
    q = np.tile(np.concatenate([np.zeros(m), np.full(slack, _PENALTY)]), K)
    h_pen = np.concatenate([h, np.zeros((K, slack))], axis=1).ravel()
    try:
        x, _, _ = run_qp(
            "clarabel", _block_diagonal(P), q, _block_diagonal(G_pen), h_pen, _block_diagonal(A_pen), b.ravel()
        )
    except SolverError:
        return [None] * K
    x = x.reshape(K, width)
    balanced = np.max(x[:, m:], axis=1) <= FORCE_RTOL
    polished, accepted = polish_least_norm_batch(G, h, A, b, x[:, :m])
    results: list[OptimalPlacement | None] = [None] * K
    for k in np.flatnonzero(balanced).tolist():
        results[k] = _certified_block(
            candidates[k], loads[k], min_normal, problems[k], polished[k] if accepted[k] else x[k, :m], accepted[k]
        )
    violated = np.flatnonzero(~balanced).tolist()
    if violated:
        violations = _feasibility_violations(G[violated], h[violated], A[violated], b[violated])
        for k, violation in zip(violated, violations, strict=True):
            if violation > FORCE_RTOL:
                results[k] = _INFEASIBLE
    return results


def _feasibility_violations(
    G: NDArray[np.float64], h: NDArray[np.float64], A: NDArray[np.float64], b: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Per block, the least largest violation ``min t  s.t.  G x - h <= t,  |A x - b| <= t``: one sparse LP.

    NaN where the LP fails (left undecided).
    """
    K, rows_G, m = G.shape
    rows_A = A.shape[1]
    width = m + 1
    blocks = np.zeros((K, rows_G + 2 * rows_A + 1, width))
    blocks[:, :rows_G, :m] = G
    blocks[:, rows_G : rows_G + rows_A, :m] = A
    blocks[:, rows_G + rows_A : rows_G + 2 * rows_A, :m] = -A
    blocks[:, : rows_G + 2 * rows_A, m] = -1.0
    blocks[:, -1, m] = -1.0
    rhs = np.concatenate([h, b, -b, np.zeros((K, 1))], axis=1).ravel()
    c = np.tile(np.concatenate([np.zeros(m), [1.0]]), K)
    no_equalities = np.zeros((0, K * width))
    try:
        x, _, _ = run_qp(
            "clarabel",
            _block_diagonal(np.zeros((K, width, width))),
            c,
            _block_diagonal(blocks),
            rhs,
            no_equalities,
            np.zeros(0),
        )
    except SolverError:
        return np.full(K, np.nan)
    return np.maximum(x.reshape(K, width)[:, m], 0.0)


def _certified_block(
    candidate: Candidate,
    load: NDArray[np.float64],
    min_normal: float,
    problem: _PlacementQP,
    scaled: NDArray[np.float64],
    polished: bool,
) -> OptimalPlacement | None:
    """One candidate's answer from the batched QP, if its own QP's KKT conditions certify it.

    ``polished``: ``scaled`` was already polished and certified by :func:`polish_least_norm_batch`.
    """
    if not polished:
        m = len(scaled)
        P, q = 2.0 * np.eye(m), np.zeros(m)
        scaled = polish(P, q, problem.G, problem.h, problem.A, problem.b, scaled, 1.0)
        size = max(1.0, float(np.abs(scaled).max(initial=0.0)))
        if not qp_residuals(P, q, problem.G, problem.h, problem.A, problem.b, scaled).within(FORCE_RTOL, size):
            return None
    contacts = candidate.contacts
    placement = _placement_of(contacts, problem, scaled)
    with np.errstate(over="ignore"):  # forces beyond a float: not certified here, refused by the single path
        forces = scaled.reshape(-1, 2) * problem.unit
    if not np.isfinite(forces).all():
        return None
    balance_A, balance_b = contacts.balance_rows(placement, load)
    scale = max(float(np.abs(forces).max(initial=0.0)), float(np.abs(balance_b).max()), min_normal)
    if np.max(np.abs(balance_A @ forces.ravel() - balance_b)) > FORCE_RTOL * scale:
        return None
    return _min_force_result(placement, forces)


class _PlacementQP(NamedTuple):
    """The min-force placement problem of one candidate, in units of the load (module docstring).

    ``min |F|^2  s.t.  G F <= h,  A F = b``; the last two rows of ``G`` are the torque-range
    inequalities ``0 <= T(F) <= sum L_i N_i`` (divided by the object's size), the first two rows of
    ``A`` the force balance.
    """

    G: NDArray[np.float64]
    h: NDArray[np.float64]
    A: NDArray[np.float64]
    b: NDArray[np.float64]
    unit: float
    T_row: NDArray[np.float64]
    T_const: float


def _placement_qp(contacts: PlanarContacts, wrench: NDArray[np.float64], min_normal: float) -> _PlacementQP:
    n, size = contacts.fingers, contacts.size
    sign = 1.0 if contacts.polygon.is_counterclockwise else -1.0
    # Torque balance: base . F + s sum l_i N_i + tau_c = 0 (t_i x f_i = s N_i), so sum l_i N_i =
    # T(F) with T(F) = -s (base . F + tau_c); feasible l exist iff 0 <= T <= sum L_i N_i.
    # The QP is solved in units of the load (the largest of min_normal, |w_x|, |w_y| and |tau| / s),
    # so that its data are of order 1 whatever the magnitudes.
    torque = contacts.torque_about_reference(wrench)
    unit = max(min_normal, float(np.abs(wrench[:2]).max()), abs(torque) / size)
    if not (unit < math.inf and abs(torque) < math.inf):  # NaN too
        raise InvalidInput(
            f"the wrench {wrench.tolist()} with min_normal {min_normal:g} overflows double precision (its torque "
            "about the object, or the forces it needs): use smaller units"
        )
    unit = unit if unit > 0 else 1.0
    T_row, T_const = -sign * contacts.base_torque_row, -sign * torque / unit
    G_cone, h_cone, A_cone, b_cone = contacts.cone_constraints(min_normal / unit)
    G = np.vstack([G_cone, -T_row / size, (T_row - contacts.lengths @ contacts.normal_rows) / size])
    h = np.concatenate([h_cone, [T_const / size, -T_const / size]])
    A = np.vstack([np.tile(np.eye(2), n), A_cone])
    b = np.concatenate([-wrench[:2] / unit, b_cone])
    return _PlacementQP(G, h, A, b, unit, T_row, T_const)


def _placement_of(contacts: PlanarContacts, problem: _PlacementQP, scaled: NDArray[np.float64]) -> NDArray[np.float64]:
    """The placement that realises the optimal scaled forces' torque target, centred (see below)."""
    N = contacts.normal_rows @ scaled
    target = float(np.clip(problem.T_row @ scaled + problem.T_const, 0.0, contacts.lengths @ N))
    return _central_placement(N, target, contacts.lengths)


def _least_force(
    candidate: Candidate,
    wrench: NDArray[np.float64],
    min_normal: float,
    qp_solver: str | None,
    lp_solver: str | None,
) -> OptimalPlacement:
    polygon, edges = candidate.polygon, candidate.edges
    contacts = candidate.contacts
    problem = _placement_qp(contacts, wrench, min_normal)
    scaled = solve_least_norm(
        problem.G,
        problem.h,
        problem.A,
        problem.b,
        scale=1.0,
        rtol=FORCE_RTOL,
        qp_solver=qp_solver,
        lp_solver=lp_solver,
        label="optimal-placement QP",
        infeasible=lambda: NotGraspable(
            f"no placement on edges {edges} holds the object against wrench {wrench.tolist()}"
        ),
    )
    placement = _placement_of(contacts, problem, scaled)
    # The forces at that placement, polished and checked by min_norm_forces (the same optimum).
    held = min_norm_forces(
        polygon, edges, placement, candidate.mu, wrench=wrench, min_normal=min_normal, qp_solver=qp_solver
    )
    return _min_force_result(placement, held)


def _min_force_result(placement: NDArray[np.float64], forces: NDArray[np.float64]) -> OptimalPlacement:
    return OptimalPlacement(
        placement=placement,
        forces=forces,
        value=_magnitude(forces),
        objective="min-force",
        certified_gap=0.0,
        evaluations=1,
        method=_MIN_FORCE_METHOD,
    )


_MIN_FORCE_METHOD = (
    "one convex QP over the forces (torque balance turned into two linear inequalities), exact and global"
)


def _magnitude(forces: NDArray[np.float64]) -> float:
    """``|F|``, computed without overflow for forces of any size a float holds."""
    largest = float(np.abs(forces).max(initial=0.0))
    return largest * float(np.linalg.norm(forces / largest)) if largest > 0 else 0.0


def _central_placement(N: NDArray[np.float64], target: float, lengths: NDArray[np.float64]) -> NDArray[np.float64]:
    """The placement realising a torque target that stays farthest from the edges' ends.

    Among ``l`` in ``[0, L]`` with ``sum_i w_i u_i = target`` (``u = l / L``, ``w_i = N_i L_i >= 0``),
    the one whose nearest edge end is farthest relative to the edge lengths, ``max min_i
    min(u_i, 1 - u_i)``. Any such ``u`` has ``t W <= target <= (1 - t) W`` (``W = sum w``), so the
    margin ``t`` is at most ``min(target / W, 1 - target / W)``, and the same fraction on every
    edge, ``u_i = target / W``, attains it: a closed form (fingers with no normal force, ``w_i =
    0``, sit at their edges' midpoints).
    """
    weights = np.maximum(N, 0.0) * lengths
    largest = float(weights.max(initial=0.0))
    if largest == 0.0:
        return lengths / 2
    relative = weights / largest  # of order 1 whatever the forces' magnitude
    fraction = float(np.clip(target / largest / relative.sum(), 0.0, 1.0))
    return np.where(relative > 0, fraction, 0.5) * lengths


def _best_epsilon(
    candidate: Candidate,
    objective: str,
    wrench: NDArray[np.float64],
    min_normal: float,
    tolerance: float,
    max_evaluations: int,
    torque_scale: float | None,
    qp_solver: str | None,
) -> OptimalPlacement:
    polygon, edges, mu = candidate.polygon, candidate.edges, candidate.mu
    if not every_cone_edge_in_play(candidate.span_vectors):
        raise NotGraspable(f"edges {edges}: some friction-cone edge never balances, so no grasp is in force closure")
    rho = polygon.size if torque_scale is None else float(torque_scale)
    bound = "l1" if objective == "epsilon-l1" else "linf"
    n = len(edges)
    lipschitz = (1.0 if bound == "l1" else float(n)) / rho
    lengths = candidate.contacts.lengths

    def radius(low: NDArray[np.float64], high: NDArray[np.float64]) -> float:
        return lipschitz * float(np.max(high - low)) / 2

    low, high = np.zeros(n), lengths.copy()
    centre = (low + high) / 2
    best_value = float(epsilons(candidate, centre[None, :], bound, rho)[0])
    best_point, evaluations = centre, 1
    # Max-heap on the upper bound: (-bound, counter, low, high).
    heap = [(-(best_value + radius(low, high)), 0, low, high)]
    counter = 1
    pruned = best_value
    while heap and evaluations < max_evaluations:
        # Split the most promising boxes in a batch, so that their children are evaluated in one
        # vectorised call. The search ends when no box can beat the best by the tolerance.
        batch: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = []
        while heap and len(batch) < _BATCH and -heap[0][0] > best_value * (1 + tolerance) + ROUNDING_ATOL:
            entry = heapq.heappop(heap)
            batch.append((entry[2], entry[3]))
        children = []
        for box_low, box_high in batch:
            axis = int(np.argmax(box_high - box_low))
            middle = (box_low[axis] + box_high[axis]) / 2
            first_high, second_low = box_high.copy(), box_low.copy()
            first_high[axis] = second_low[axis] = middle
            children += [(box_low, first_high), (second_low, box_high)]
        if not children:
            break
        points = np.array([(a + b) / 2 for a, b in children])
        values = epsilons(candidate, points, bound, rho)
        evaluations += len(children)
        if values.max() > best_value:
            best_value, best_point = float(values.max()), points[int(np.argmax(values))]
        for (part_low, part_high), value in zip(children, values, strict=True):
            bound_value = float(value) + radius(part_low, part_high)
            if bound_value > best_value * (1 + tolerance):
                heapq.heappush(heap, (-bound_value, counter, part_low, part_high))
                counter += 1
            else:
                pruned = max(pruned, bound_value)
    # Discarded boxes are bounded too (within the tolerance of the best): they count in the gap.
    remaining = max((-entry[0] for entry in heap), default=pruned)
    gap = max(0.0, max(remaining, pruned) - best_value)
    if best_value <= 0:
        raise NotGraspable(f"no placement on edges {edges} found in force closure ({evaluations} evaluations)")
    forces = min_norm_forces(polygon, edges, best_point, mu, wrench=wrench, min_normal=min_normal, qp_solver=qp_solver)
    return OptimalPlacement(
        placement=best_point,
        forces=forces,
        value=best_value,
        objective=objective,
        certified_gap=gap,
        evaluations=evaluations,
        method=f"Lipschitz branch and bound (constant {lipschitz:.3g}), global within the certified gap",
    )
