"""Step 5: finger forces at a placement (paper Section 5, eq. 25-26 and 46).

At a placement ``l`` the balancing finger forces form the polyhedral cone
``F = E2 H alpha``, ``alpha >= 0``, ``sum_j alpha_j g_j(l) = 0`` (eq. 13, 25). Its generators come
from single hyperplanes through ``l`` (``g_j(l) = 0``) and from pairs of hyperplanes on either
side of it (``g_q(l) > 0 > g_r(l)``, ``alpha = -g_r e_q + g_q e_r``).

:func:`min_norm_forces` picks, among all forces that hold the object against an optional
external wrench, the ones of least total squared magnitude: a QP through qpsolvers.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import nnls

from . import _validate
from .cone import span_vectors
from .exceptions import InvalidInput, NotGraspable, SolverError
from .hyperplanes import boundary_hyperplanes, finger_forces
from .polygon import Polygon
from .screening import friction_matrix
from .solvers import (
    INACCURATE,
    QP_FALLBACKS,
    available_qp_solvers,
    note_fallback,
    resolve_qp_solver,
    run_cvxpy,
    solve_lp,
    solve_qp,
    with_fallbacks,
)
from .tolerances import FORCE_RTOL, GENERATOR_ATOL, KKT_RTOL, LENGTH_RTOL, POLISH_ACTIVE_RTOL

__all__ = ["FORCE_BATCH", "ForceBatch", "force_cone", "force_residuals", "min_norm_forces", "min_norm_forces_batch"]


def force_cone(polygon: Polygon, edges: Sequence[int], l: ArrayLike, mu: float) -> NDArray[np.float64]:
    """Generators of every equilibrium finger-force vector at placement ``l`` (eq. 25, 46).

    Parameters
    ----------
    polygon
        The object.
    edges
        The fingers' edges, one per finger, distinct, in any order.
    l
        ``(n,)`` placement: ``l[i]`` is the distance of finger ``i`` from the start vertex of
        ``edges[i]`` (eq. 9), ``0 <= l[i] <= L``.
    mu
        Coulomb friction coefficient, ``>= 0``.

    Returns
    -------
    ``(2n, m)`` array whose columns ``[f1x f1y f2x f2y ...]`` are the cone's extreme rays, each
    of unit Euclidean norm: every balancing force vector is a non-negative combination of them.
    ``(2n, 0)`` when ``l`` is not graspable.

    Raises
    ------
    GraspRegionError
        For invalid edges, placement or mu.
    """
    _validate.check_polygon(polygon)
    edge_tuple = _validate.check_edges(edges, polygon)
    placement = _validate.check_placement(l, edge_tuple, polygon)
    friction = _validate.check_mu(mu)
    n = len(edge_tuple)
    H = span_vectors(friction_matrix(polygon, edge_tuple, friction))
    if H.shape[1] == 0:
        return np.zeros((2 * n, 0))
    A, b = boundary_hyperplanes(polygon, edge_tuple, friction, H)
    moments = placement @ A + b
    distances = moments / np.linalg.norm(A, axis=0)
    tol = LENGTH_RTOL * polygon.size
    on = np.flatnonzero(np.abs(distances) <= tol)
    above = np.flatnonzero(distances > tol)
    below = np.flatnonzero(distances < -tol)

    J = H.shape[1]
    alphas = [np.eye(J)[j] for j in on]
    for q in above:
        for r in below:
            alpha = np.zeros(J)
            alpha[q], alpha[r] = -moments[r], moments[q]
            alphas.append(alpha)
    if not alphas:
        return np.zeros((2 * n, 0))
    generators = finger_forces(polygon, edge_tuple, friction, H @ np.array(alphas).T)
    columns = generators.reshape(len(alphas), 2 * n).T
    return _extreme_columns(columns / np.linalg.norm(columns, axis=0))


def _extreme_columns(columns: NDArray[np.float64]) -> NDArray[np.float64]:
    """Drop duplicate columns and columns that are non-negative combinations of the others."""
    unique: list[NDArray[np.float64]] = []
    for column in columns.T:
        if not any(np.max(np.abs(column - other)) <= GENERATOR_ATOL for other in unique):
            unique.append(column)
    kept = list(range(len(unique)))
    for i in range(len(unique)):
        others = [k for k in kept if k != i]
        if not others:
            continue
        residual = nnls(np.array([unique[k] for k in others]).T, unique[i])[1]
        if residual <= GENERATOR_ATOL:
            kept.remove(i)
    return np.array([unique[k] for k in kept]).T.reshape(columns.shape[0], -1)


def _constraints(
    polygon: Polygon,
    edges: tuple[int, ...],
    placement: NDArray[np.float64],
    mu: float,
    wrench: NDArray[np.float64],
    min_normal: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``G F <= h`` (friction, minimum normal force) and ``A F = b`` (equilibrium) over ``F``.

    Torque rows are divided by the object's size so that all rows are in force units.
    """
    n = len(edges)
    index = list(edges)
    points = polygon.contact_points(edges, placement)
    normals = polygon.inward_normals[index]
    tangents = polygon.edge_directions[index]
    size = polygon.size

    # Torque balance about the reference point c, equivalent to eq. 3's about the origin:
    # sum (r_i - c) x f_i + (tau - c x w) = 0, given sum f_i = -w.
    c = polygon.reference_point
    arms = points - c
    torque_about_c = wrench[2] - (c[0] * wrench[1] - c[1] * wrench[0])
    A_rows = [np.tile(np.eye(2), n), np.column_stack([-arms[:, 1], arms[:, 0]]).reshape(1, -1) / size]
    b_values: list[NDArray[np.float64]] = [-wrench[:2], np.array([-torque_about_c / size])]
    G_rows, h_values, friction_A, friction_b = contact_rows(normals, tangents, mu, min_normal)
    return (
        np.array(G_rows),
        np.array(h_values),
        np.vstack(A_rows + friction_A),
        np.concatenate(b_values + friction_b),
    )


def contact_rows(
    normals: NDArray[np.float64], tangents: NDArray[np.float64], mu: float, min_normal: float
) -> tuple[list[NDArray[np.float64]], list[float], list[NDArray[np.float64]], list[NDArray[np.float64]]]:
    """Each finger's friction cone and least normal force, as rows over ``F = [f_1x f_1y ...]``.

    Returns ``G`` rows and ``h`` values (``G F <= h``: ``|t_i . f_i| <= mu n_i . f_i`` as two
    half-planes with unit normals, and ``n_i . f_i >= min_normal``), and the ``A`` rows and ``b``
    values of equalities (``t_i . f_i = 0`` when ``mu = 0``, where the cone is a ray).
    """
    n = len(normals)
    G_rows: list[NDArray[np.float64]] = []
    h_values: list[float] = []
    A_rows: list[NDArray[np.float64]] = []
    b_values: list[NDArray[np.float64]] = []
    for i in range(n):
        block = slice(2 * i, 2 * i + 2)
        if mu == 0:
            row = np.zeros(2 * n)
            row[block] = tangents[i]
            A_rows.append(row[None, :])
            b_values.append(np.zeros(1))
        else:
            for sign in (1.0, -1.0):
                row = np.zeros(2 * n)
                row[block] = (sign * tangents[i] - mu * normals[i]) / np.hypot(1.0, mu)
                G_rows.append(row)
                h_values.append(0.0)
        row = np.zeros(2 * n)
        row[block] = -normals[i]
        G_rows.append(row)
        h_values.append(-min_normal)
    return G_rows, h_values, A_rows, b_values


def force_residuals(
    polygon: Polygon,
    edges: Sequence[int],
    l: ArrayLike,
    mu: float,
    forces: ArrayLike,
    *,
    wrench: ArrayLike = (0.0, 0.0, 0.0),
    min_normal: float = 0.0,
) -> dict[str, float]:
    """How far finger forces are from holding the object, each residual in force units.

    Returns
    -------
    ``{"force": ..., "torque": ..., "friction": ..., "normal": ...}``: the largest violation of
    force balance, of torque balance (about :attr:`Polygon.reference_point`, which equals the
    balance about the origin once forces balance, divided by the object's size), of the friction
    cones, and of
    the minimum normal force. All are zero for forces that hold the object exactly.
    """
    edge_tuple = tuple(int(e) for e in edges)
    F = np.asarray(forces, dtype=float).reshape(-1)
    G, h, A, b = _constraints(
        polygon, edge_tuple, np.asarray(l, dtype=float), float(mu), np.asarray(wrench, dtype=float), float(min_normal)
    )
    equality = np.abs(A @ F - b)
    inequality = np.maximum(G @ F - h, 0.0)
    n = len(edge_tuple)
    friction_rows = 2 * n if mu > 0 else 0
    per_finger = 3 if mu > 0 else 1
    normal_rows = np.arange(n) * per_finger + per_finger - 1
    friction = np.delete(inequality, normal_rows) if friction_rows else equality[3:]
    return {
        "force": float(equality[:2].max()),
        "torque": float(equality[2]),
        "friction": float(friction.max(initial=0.0)),
        "normal": float(inequality[normal_rows].max(initial=0.0)),
    }


def min_norm_forces(
    polygon: Polygon,
    edges: Sequence[int],
    l: ArrayLike,
    mu: float,
    *,
    wrench: ArrayLike = (0.0, 0.0, 0.0),
    min_normal: float = 1.0,
    solver: str | None = None,
) -> NDArray[np.float64]:
    """Finger forces of least total squared magnitude that hold the object.

    Solves the QP

        min  sum_i |f_i|^2
        s.t. sum_i f_i + (w_x, w_y) = 0,
             sum_i r_i x f_i + w_tau = 0        (torques about the origin, eq. 3),
             f_i in its friction cone            (|t_i . f_i| <= mu n_i . f_i),
             n_i . f_i >= min_normal,

    with ``r_i = r0_i + l_i t_i`` (eq. 9). The backend's answer is then polished: its active
    constraints are solved exactly as equalities and the result is kept when it satisfies the
    KKT conditions, so residuals are at rounding level whatever the backend.

    Parameters
    ----------
    polygon, edges, l, mu
        As for :func:`force_cone`.
    wrench
        External wrench ``(w_x, w_y, w_tau)`` acting on the object, the torque about the origin.
    min_normal
        Least normal force each finger must press with (force units), ``>= 0``. With the
        default wrench, forces can hold the object only if every finger can press, so this can
        raise :class:`NotGraspable` on parts of the region's boundary where some finger can
        carry no load.
    solver
        qpsolvers backend (lower case). The default, ``"clarabel"``, was chosen by measurement
        (``python -m benchmarks.qp_default``): on 200 force QPs it never failed, its raw residuals
        were at most 2e-12 relative, and it was the fastest backend (0.34 ms median; HiGHS
        1.15 ms, SCS 0.59 ms with 1 failure, OSQP 0.71 ms with 3 failures).

    Returns
    -------
    ``(n, 2)`` finger forces.

    Raises
    ------
    NotGraspable
        When no forces satisfy the constraints (decided by an LP, not by the QP's status).
    SolverError
        When the backend fails on a feasible problem, or its answer misses the residual target
        ``FORCE_RTOL`` relative to the largest force, wrench or minimum normal force.
    GraspRegionError
        For invalid inputs.
    """
    _validate.check_polygon(polygon)
    edge_tuple = _validate.check_edges(edges, polygon)
    placement = _validate.check_placement(l, edge_tuple, polygon)
    friction = _validate.check_mu(mu)
    load = _validate.check_wrench(wrench)
    normal = _validate.check_nonnegative("min_normal", min_normal)
    name = resolve_qp_solver(solver)
    n = len(edge_tuple)
    G, h, A, b = _constraints(polygon, edge_tuple, placement, friction, load, normal)
    magnitude = max(normal, float(np.abs(load[:2]).max()), abs(load[2]) / polygon.size, 1e-300)

    chain = (
        [name]
        if solver is not None
        else [name, *(s for s in QP_FALLBACKS if s in available_qp_solvers() and s != name)]
    )
    failures: list[tuple[str, str]] = []
    for backend in chain:
        solution = solve_qp(2.0 * np.eye(2 * n), np.zeros(2 * n), G, h, A, b, solver=backend)
        if solution.x is None:
            if not failures and not _feasible(G, h, A, b, magnitude):
                raise NotGraspable(
                    f"no finger forces on edges {edge_tuple} at l = {placement.tolist()} hold the object "
                    f"with mu = {friction:g}, normal force >= {normal:g} and wrench {load.tolist()}"
                )
            failures.append((backend, solution.raw_status))
            continue
        F = _polish(solution.x, G, h, A, b, magnitude)
        scale = max(magnitude, float(np.abs(F).max()))
        violation = max(float(np.max(G @ F - h, initial=0.0)), float(np.max(np.abs(A @ F - b))))
        if violation > FORCE_RTOL * scale:
            failures.append((backend, f"{INACCURATE} (residual {violation:.3g})"))
            continue
        if failures:
            note_fallback("minimum-norm force QP", tuple(failures), backend)
        return F.reshape(n, 2)
    attempts = "; ".join(f"{s}: {status}" for s, status in failures)
    raise SolverError(failures[0][0], failures[0][1], f"on a QP that has feasible forces (tried {attempts})")


def _feasible(
    G: NDArray[np.float64], h: NDArray[np.float64], A: NDArray[np.float64], b: NDArray[np.float64], magnitude: float
) -> bool:
    """Whether ``G F <= h, A F = b`` has a solution: an LP minimising the largest violation."""
    m = G.shape[1]
    ones_G = np.ones((len(h), 1))
    ones_A = np.ones((len(b), 1))
    A_ub = np.block([[G, -ones_G], [A, -ones_A], [-A, -ones_A], [np.zeros((1, m)), -np.ones((1, 1))]])
    b_ub = np.concatenate([h, b, -b, [0.0]])
    c = np.zeros(m + 1)
    c[-1] = 1.0
    violation = solve_lp(c, A_ub, b_ub).objective
    return violation <= FORCE_RTOL * magnitude


def _polish(
    F: NDArray[np.float64],
    G: NDArray[np.float64],
    h: NDArray[np.float64],
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    magnitude: float,
) -> NDArray[np.float64]:
    """Re-solve with the backend's active constraints as equalities; keep it if it is KKT-optimal."""
    scale = max(magnitude, float(np.abs(F).max()))
    active = G @ F - h >= -POLISH_ACTIVE_RTOL * scale
    M = np.vstack([A, G[active]])
    rhs = np.concatenate([b, h[active]])
    polished = np.linalg.lstsq(M, rhs, rcond=None)[0]
    # Stationarity 2 F + A' nu + G_act' lambda = 0 with lambda >= 0.
    multipliers, *_ = np.linalg.lstsq(M.T, -2.0 * polished, rcond=None)
    stationary = np.max(np.abs(M.T @ multipliers + 2.0 * polished)) <= KKT_RTOL * scale
    dual_feasible = np.all(multipliers[len(b) :] >= -KKT_RTOL * scale)
    feasibility = 1e-3 * KKT_RTOL * scale
    primal_feasible = np.all(G @ polished - h <= feasibility) and np.max(np.abs(A @ polished - b)) <= feasibility
    if stationary and dual_feasible and primal_feasible:
        return polished
    return F


@dataclass(frozen=True)
class ForceBatch:
    """Result of :func:`min_norm_forces_batch`.

    Attributes
    ----------
    forces
        ``(m, n, 2)`` minimum-norm finger forces, NaN where no forces hold the object.
    held
        ``(m,)`` whether forces exist at each placement.
    solver
        The QP backend used.
    """

    forces: NDArray[np.float64]
    held: NDArray[np.bool_]
    solver: str


def min_norm_forces_batch(
    polygon: Polygon,
    edges: Sequence[int],
    placements: ArrayLike,
    mu: float,
    *,
    wrench: ArrayLike = (0.0, 0.0, 0.0),
    min_normal: float = 1.0,
    solver: str | None = None,
) -> ForceBatch:
    """:func:`min_norm_forces` at many placements at once.

    The placements are solved in batches of :data:`FORCE_BATCH`: one LP decides which
    placements have feasible forces (each with its own violation variable, the objective their
    sum), then one block-diagonal QP through qpsolvers solves all feasible ones, and each block is
    polished and checked as in :func:`min_norm_forces`. A block whose check fails is re-solved on
    its own.

    Parameters
    ----------
    placements
        ``(m, n)`` placements on ``edges``.
    polygon, edges, mu, wrench, min_normal, solver
        As for :func:`min_norm_forces`.

    Returns
    -------
    ForceBatch

    Raises
    ------
    SolverError
        When a backend fails (the LP after every fallback, or the QP on a feasible block).
    GraspRegionError
        For invalid inputs, including any placement off its edges.
    """
    _validate.check_polygon(polygon)
    edge_tuple = _validate.check_edges(edges, polygon)
    rows = np.asarray(placements, dtype=float)
    if rows.ndim != 2 or rows.shape[1] != len(edge_tuple):
        raise InvalidInput(f"placements must have shape (m, {len(edge_tuple)}), got {rows.shape}")
    rows = np.array([_validate.check_placement(row, edge_tuple, polygon) for row in rows]).reshape(rows.shape)
    friction = _validate.check_mu(mu)
    load = _validate.check_wrench(wrench)
    normal = _validate.check_nonnegative("min_normal", min_normal)
    name = resolve_qp_solver(solver)
    n = len(edge_tuple)
    forces = np.full((len(rows), n, 2), np.nan)
    held = np.zeros(len(rows), dtype=bool)
    G, h, A, b = _constraints(polygon, edge_tuple, np.zeros(n), friction, load, normal)
    magnitude = max(normal, float(np.abs(load[:2]).max()), abs(load[2]) / polygon.size, 1e-300)
    for start in range(0, len(rows), FORCE_BATCH):
        batch = rows[start : start + FORCE_BATCH]
        torque = _torque_rows(polygon, edge_tuple, batch)
        feasible = _feasible_blocks(G, h, A, b, torque, magnitude)
        index = np.flatnonzero(feasible)
        if index.size:
            try:
                solved = _solve_blocks(G, h, A, b, torque[index], magnitude, name)
            except SolverError:
                if solver is not None:
                    raise
                solved = [None] * len(index)  # each block alone, with the fallback chain
            for k, block_forces in zip(index, solved, strict=True):
                if block_forces is None:  # the block failed its check: solve it alone
                    try:
                        block_forces = min_norm_forces(
                            polygon, edge_tuple, batch[k], friction, wrench=load, min_normal=normal, solver=solver
                        ).ravel()
                    except NotGraspable:  # feasible only within the batch LP's tolerance
                        continue
                forces[start + k] = block_forces.reshape(n, 2)
                held[start + k] = True
    return ForceBatch(forces=forces, held=held, solver=name)


#: Placements per LP and QP in :func:`min_norm_forces_batch`.
FORCE_BATCH = 256


def _torque_rows(polygon: Polygon, edges: tuple[int, ...], placements: NDArray[np.float64]) -> NDArray[np.float64]:
    """The torque row of ``A`` (row 2 of :func:`_constraints`) for each placement, ``(m, 2n)``."""
    arms = polygon.contact_points(edges, placements) - polygon.reference_point  # (m, n, 2)
    return np.stack([-arms[..., 1], arms[..., 0]], axis=-1).reshape(len(placements), -1) / polygon.size


def _feasible_blocks(
    G: NDArray[np.float64],
    h: NDArray[np.float64],
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    torque: NDArray[np.float64],
    magnitude: float,
) -> NDArray[np.bool_]:
    """Which blocks have forces meeting every constraint.

    One LP minimises the sum of each block's largest violation; the blocks are independent, so
    each block's violation is its own minimum.
    """
    count = len(torque)
    padded = np.concatenate([torque, np.repeat(torque[:1], FORCE_BATCH - count, axis=0)])

    def attempt(name: str) -> NDArray[np.float64]:
        lp = _feasibility_lp(G.shape[0], A.shape[0], G.shape[1], name)
        lp.G.value, lp.h.value, lp.A.value, lp.b.value, lp.torque.value = (
            G,
            h,
            np.delete(A, 2, axis=0),
            np.delete(b, 2),
            padded,
        )
        lp.torque_b.value = b[2]
        run_cvxpy(lp.problem, name)
        return np.asarray(lp.violation.value, dtype=float)[:count]

    # Simplex suits this LP: most blocks are feasible, so the optimum is highly degenerate.
    violation, _ = with_fallbacks(None, attempt, prefer="highs")
    return violation <= FORCE_RTOL * magnitude


class _FeasibilityLP:
    """The batched feasibility LP of :func:`_feasible_blocks`, parametrised by its data."""

    def __init__(self, inequalities: int, equalities: int, width: int) -> None:
        import cvxpy as cp

        self.G = cp.Parameter((inequalities, width))
        self.h = cp.Parameter(inequalities)
        self.A = cp.Parameter((equalities - 1, width))
        self.b = cp.Parameter(equalities - 1)
        self.torque = cp.Parameter((FORCE_BATCH, width))
        self.torque_b = cp.Parameter()
        forces = cp.Variable((FORCE_BATCH, width))
        self.violation = cp.Variable(FORCE_BATCH, nonneg=True)
        column = cp.reshape(self.violation, (FORCE_BATCH, 1), order="C")
        residual = forces @ self.A.T - np.ones((FORCE_BATCH, 1)) @ cp.reshape(self.b, (1, equalities - 1), order="C")
        moment = cp.sum(cp.multiply(self.torque, forces), axis=1) - self.torque_b
        constraints = [
            forces @ self.G.T - np.ones((FORCE_BATCH, 1)) @ cp.reshape(self.h, (1, inequalities), order="C")
            <= column @ np.ones((1, inequalities)),
            cp.abs(residual) <= column @ np.ones((1, equalities - 1)),
            cp.abs(moment) <= self.violation,
        ]
        self.problem = cp.Problem(cp.Minimize(cp.sum(self.violation)), constraints)


@cache
def _feasibility_lp(inequalities: int, equalities: int, width: int, solver: str) -> _FeasibilityLP:
    del solver  # one compiled problem per backend
    return _FeasibilityLP(inequalities, equalities, width)


def _solve_blocks(
    G: NDArray[np.float64],
    h: NDArray[np.float64],
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    torque: NDArray[np.float64],
    magnitude: float,
    solver: str,
) -> list[NDArray[np.float64] | None]:
    """One block-diagonal QP for feasible blocks; each block polished and checked (None if it fails)."""
    import scipy.sparse as sparse

    count, width = torque.shape
    identity = sparse.identity(count, format="csr")
    constant_A = np.delete(A, 2, axis=0)
    torque_block = sparse.csr_matrix(
        (torque.ravel(), (np.repeat(np.arange(count), width), np.arange(count * width))), shape=(count, count * width)
    )
    big_A = sparse.vstack([sparse.kron(identity, constant_A), torque_block], format="csc")
    big_b = np.concatenate([np.tile(np.delete(b, 2), count), np.full(count, b[2])])
    big_G = sparse.kron(identity, G, format="csc")
    big_h = np.tile(h, count)
    solution = solve_qp(
        2.0 * sparse.identity(count * width, format="csc"),
        np.zeros(count * width),
        big_G,
        big_h,
        big_A,
        big_b,
        solver=solver,
    )
    if solution.x is None:
        raise SolverError(solver, solution.raw_status, "on a batch of QPs that all have feasible forces")
    results: list[NDArray[np.float64] | None] = []
    for k, block in enumerate(solution.x.reshape(count, width)):
        A_k = A.copy()
        A_k[2] = torque[k]
        F = _polish(block, G, h, A_k, b, magnitude)
        scale = max(magnitude, float(np.abs(F).max()))
        violation = max(float(np.max(G @ F - h, initial=0.0)), float(np.max(np.abs(A_k @ F - b))))
        results.append(F if violation <= FORCE_RTOL * scale else None)
    return results
