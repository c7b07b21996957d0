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
from .exceptions import InvalidInput, NotGraspable, SolverError
from .forces import contact_rows, min_norm_forces
from .quality import epsilons
from .region import Candidate
from .solvers import available_qp_solvers, resolve_qp_solver, solve_lp, solve_qp
from .tolerances import FORCE_RTOL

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


def optimal_placement(
    polygon: object,
    candidate: Candidate,
    mu: float | None = None,
    *,
    wrench: ArrayLike = (0.0, 0.0, 0.0),
    objective: str = "min-force",
    min_normal: float = 1.0,
    tolerance: float = 1e-3,
    max_evaluations: int = 20_000,
    torque_scale: float | None = None,
    solver: str | None = None,
) -> OptimalPlacement:
    """The best placement on a candidate's edges (see the module docstring for the methods).

    Parameters
    ----------
    polygon
        The object (must be the candidate's).
    candidate
        The edge combination.
    mu
        Friction coefficient; default the candidate's (must match it when given).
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
    solver
        qpsolvers backend for the forces.

    Raises
    ------
    NotGraspable
        When no placement works (no forces hold the object, or no force closure anywhere).
    """
    if polygon is not candidate.polygon:
        raise InvalidInput("polygon must be the candidate's polygon")
    friction = candidate.mu if mu is None else _validate.check_mu(mu)
    if abs(friction - candidate.mu) > 1e-15:
        raise InvalidInput(f"mu = {friction:g} differs from the candidate's mu = {candidate.mu:g}")
    if objective not in OBJECTIVES:
        raise InvalidInput(f"objective must be one of {', '.join(OBJECTIVES)}; got {objective!r}")
    load = _validate.check_wrench(wrench)
    normal = _validate.check_nonnegative("min_normal", min_normal)
    if objective == "min-force":
        return _least_force(candidate, load, normal, solver)
    if not 0 < tolerance < 1:
        raise InvalidInput(f"tolerance must be between 0 and 1, got {tolerance!r}")
    return _best_epsilon(candidate, objective, load, normal, tolerance, int(max_evaluations), torque_scale, solver)


def _least_force(
    candidate: Candidate, wrench: NDArray[np.float64], min_normal: float, solver: str | None
) -> OptimalPlacement:
    polygon, edges, mu = candidate.polygon, candidate.edges, candidate.mu
    n = len(edges)
    index = list(edges)
    normals = polygon.inward_normals[index]
    tangents = polygon.edge_directions[index]
    lengths = polygon.edge_lengths[index]
    c = polygon.reference_point
    size = polygon.size
    sign = 1.0 if polygon.is_counterclockwise else -1.0
    arms = polygon.edge_starts[index] - c
    torque_c = wrench[2] - (c[0] * wrench[1] - c[1] * wrench[0])

    # Rows over F = [f_1x f_1y ... f_nx f_ny].
    normal_rows = np.zeros((n, 2 * n))
    for i in range(n):
        normal_rows[i, 2 * i : 2 * i + 2] = normals[i]
    base_torque = np.ravel(np.column_stack([-arms[:, 1], arms[:, 0]]))  # sum (r0_i - c) x f_i
    # Torque balance: base_torque . F + s sum l_i N_i + torque_c = 0, so sum l_i N_i = T(F) with
    # T(F) = -s (base_torque . F + torque_c); feasible l exist iff 0 <= T <= sum L_i N_i.
    T_row, T_const = -sign * base_torque, -sign * torque_c
    G_rows, h_values, A_rows, b_values = contact_rows(normals, tangents, mu, min_normal)
    A_rows.insert(0, np.tile(np.eye(2), n))
    b_values.insert(0, -wrench[:2])
    G_rows.append(-T_row / size)  # T >= 0
    h_values.append(T_const / size)
    G_rows.append((T_row - lengths @ normal_rows) / size)  # T <= sum L_i N_i
    h_values.append(-T_const / size)
    G, h = np.array(G_rows), np.array(h_values)
    A, b = np.vstack(A_rows), np.concatenate(b_values)

    name = resolve_qp_solver(solver)
    chain = [name] if solver is not None else [name, *(s for s in available_qp_solvers() if s != name)]
    forces = None
    for backend in chain:
        solution = solve_qp(2.0 * np.eye(2 * n), np.zeros(2 * n), G, h, A, b, solver=backend)
        if solution.x is not None:
            forces = solution.x
            break
    if forces is None:
        # Decide infeasibility by LP (largest violation), as min_norm_forces does.
        m = 2 * n
        A_ub = np.block([[G, -np.ones((len(h), 1))], [A, -np.ones((len(b), 1))], [-A, -np.ones((len(b), 1))]])
        cost = np.zeros(m + 1)
        cost[-1] = 1.0
        cap = np.zeros((1, m + 1))
        cap[0, -1] = -1.0
        violation = solve_lp(cost, np.vstack([A_ub, cap]), np.concatenate([h, b, -b, [0.0]])).objective
        if violation <= FORCE_RTOL * max(1.0, min_normal):
            raise SolverError(name, "failed", "on a feasible optimal-placement QP")
        raise NotGraspable(f"no placement on edges {edges} holds the object against wrench {wrench.tolist()}")

    N = normal_rows @ forces
    target = float(np.clip(T_row @ forces + T_const, 0.0, lengths @ N))
    placement = _central_placement(N, target, lengths)
    # The forces at that placement, polished and checked by min_norm_forces (the same optimum).
    held = min_norm_forces(polygon, edges, placement, mu, wrench=wrench, min_normal=min_normal, solver=solver)
    return OptimalPlacement(
        placement=placement,
        forces=held,
        value=float(np.linalg.norm(held)),
        objective="min-force",
        certified_gap=0.0,
        evaluations=1,
        method="one convex QP over the forces (torque balance turned into two linear inequalities), exact and global",
    )


def _central_placement(N: NDArray[np.float64], target: float, lengths: NDArray[np.float64]) -> NDArray[np.float64]:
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
    solver: str | None,
) -> OptimalPlacement:
    polygon, edges, mu = candidate.polygon, candidate.edges, candidate.mu
    region = candidate.region
    if region.geometry is None or not region.geometry.every_edge_in_play:
        raise NotGraspable(f"edges {edges}: some friction-cone edge never balances, so no grasp is in force closure")
    rho = polygon.size if torque_scale is None else float(torque_scale)
    bound = "l1" if objective == "epsilon-l1" else "linf"
    n = len(edges)
    lipschitz = (1.0 if bound == "l1" else float(n)) / rho
    lengths = region.lengths

    geometry = region.geometry

    def radius(low: NDArray[np.float64], high: NDArray[np.float64]) -> float:
        return lipschitz * float(np.max(high - low)) / 2

    low, high = np.zeros(n), lengths.copy()
    centre = (low + high) / 2
    best_value = float(epsilons(geometry, centre[None, :], bound, rho)[0])
    best_point, evaluations = centre, 1
    # Max-heap on the upper bound: (-bound, counter, low, high).
    heap = [(-(best_value + radius(low, high)), 0, low, high)]
    counter = 1
    pruned = best_value
    while heap and evaluations < max_evaluations:
        # Split the most promising boxes in a batch, so that their children are evaluated in one
        # vectorised call. The search ends when no box can beat the best by the tolerance.
        batch: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = []
        while heap and len(batch) < _BATCH and -heap[0][0] > best_value * (1 + tolerance) + 1e-15:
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
        values = epsilons(geometry, points, bound, rho)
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
    forces = min_norm_forces(polygon, edges, best_point, mu, wrench=wrench, min_normal=min_normal, solver=solver)
    return OptimalPlacement(
        placement=best_point,
        forces=forces,
        value=best_value,
        objective=objective,
        certified_gap=gap,
        evaluations=evaluations,
        method=f"Lipschitz branch and bound (constant {lipschitz:.3g}), global within the certified gap",
    )
