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
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from ._deprecation import dropped_polygon_argument, renamed_keywords
from .analysis import Candidate
from .closure import every_cone_edge_in_play
from .exceptions import InvalidInput, NotGraspable
from .forces import min_norm_forces
from .quality import epsilons
from .solvers import resolve_lp_solver, resolve_qp_solver, solve_least_norm, solve_lp
from .tolerances import FORCE_RTOL, ROUNDING_ATOL

__all__ = ["OptimalPlacement", "optimal_placement"]

OBJECTIVES = ("min-force", "epsilon-l1", "epsilon-linf")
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
    if objective not in OBJECTIVES:
        raise InvalidInput(f"objective must be one of {', '.join(OBJECTIVES)}; got {objective!r}")
    load = _validate.check_wrench(wrench)
    normal = _validate.check_nonnegative("min_normal", min_normal)
    resolve_qp_solver(qp_solver)
    resolve_lp_solver(lp_solver)
    if objective == "min-force":
        return _least_force(candidate, load, normal, qp_solver, lp_solver)
    if not 0 < tolerance < 1:
        raise InvalidInput(f"tolerance must be between 0 and 1, got {tolerance!r}")
    rho = None if torque_scale is None else _validate.check_positive("torque_scale", torque_scale)
    return _best_epsilon(candidate, objective, load, normal, tolerance, int(max_evaluations), rho, qp_solver)


def _least_force(
    candidate: Candidate,
    wrench: NDArray[np.float64],
    min_normal: float,
    qp_solver: str | None,
    lp_solver: str | None,
) -> OptimalPlacement:
    polygon, edges = candidate.polygon, candidate.edges
    contacts = candidate.contacts
    n = contacts.fingers
    size = contacts.size
    sign = 1.0 if polygon.is_counterclockwise else -1.0
    # Torque balance: base . F + s sum l_i N_i + tau_c = 0 (t_i x f_i = s N_i), so sum l_i N_i =
    # T(F) with T(F) = -s (base . F + tau_c); feasible l exist iff 0 <= T <= sum L_i N_i.
    T_row, T_const = -sign * contacts.base_torque_row, -sign * contacts.torque_about_reference(wrench)
    G_cone, h_cone, A_cone, b_cone = contacts.cone_constraints(min_normal)
    G = np.vstack([G_cone, -T_row / size, (T_row - contacts.lengths @ contacts.normal_rows) / size])
    h = np.concatenate([h_cone, [T_const / size, -T_const / size]])
    A = np.vstack([np.tile(np.eye(2), n), A_cone])
    b = np.concatenate([-wrench[:2], b_cone])

    forces = solve_least_norm(
        G,
        h,
        A,
        b,
        scale=max(1.0, min_normal),
        rtol=FORCE_RTOL,
        qp_solver=qp_solver,
        lp_solver=lp_solver,
        label="optimal-placement QP",
        infeasible=lambda: NotGraspable(
            f"no placement on edges {edges} holds the object against wrench {wrench.tolist()}"
        ),
    )
    N = contacts.normal_rows @ forces
    target = float(np.clip(T_row @ forces + T_const, 0.0, contacts.lengths @ N))
    placement = _central_placement(N, target, contacts.lengths, lp_solver)
    # The forces at that placement, polished and checked by min_norm_forces (the same optimum).
    held = min_norm_forces(
        polygon, edges, placement, candidate.mu, wrench=wrench, min_normal=min_normal, qp_solver=qp_solver
    )
    return OptimalPlacement(
        placement=placement,
        forces=held,
        value=float(np.linalg.norm(held)),
        objective="min-force",
        certified_gap=0.0,
        evaluations=1,
        method="one convex QP over the forces (torque balance turned into two linear inequalities), exact and global",
    )


def _central_placement(
    N: NDArray[np.float64], target: float, lengths: NDArray[np.float64], lp_solver: str | None
) -> NDArray[np.float64]:
    """The placement realising a torque target that stays farthest from the edges' ends.

    Among ``l`` in ``[0, L]`` with ``sum N_i l_i = target``, the one whose nearest edge end is
    farthest, relative to the edge lengths: an LP over ``(l, t)``.
    """
    n = len(N)
    c = np.zeros(n + 1)
    c[-1] = -1.0
    rows, rhs = [], []
    for i in range(n):
        lower = np.zeros(n + 1)
        lower[i], lower[-1] = -1.0, lengths[i]  # t L_i <= l_i
        upper = np.zeros(n + 1)
        upper[i], upper[-1] = 1.0, lengths[i]  # l_i <= L_i (1 - t)
        rows += [lower, upper]
        rhs += [0.0, lengths[i]]
    bounds = np.zeros((1, n + 1))
    bounds[0, -1] = -1.0  # t >= 0
    solution = solve_lp(
        c,
        np.vstack([np.array(rows), bounds]),
        np.concatenate([rhs, [0.0]]),
        np.concatenate([N, [0.0]])[None, :],
        np.array([target]),
        solver=lp_solver,
    )
    return np.clip(solution.x[:n], 0.0, lengths)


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
