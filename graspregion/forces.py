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
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import nnls

from . import _validate
from ._deprecation import renamed_keywords
from .cone import span_vectors
from .contact import PlanarContacts
from .exceptions import InvalidInput, NotGraspable, SolverError
from .hyperplanes import boundary_hyperplanes
from .polygon import Polygon
from .solvers import (
    compiled,
    polish,
    resolve_lp_solver,
    resolve_qp_solver,
    run_cvxpy,
    run_qp,
    solve_least_norm,
    with_fallbacks,
)
from .tolerances import FORCE_RTOL, GENERATOR_ATOL, LENGTH_RTOL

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
    contacts = polygon.contacts(edge_tuple, mu)
    n = len(edge_tuple)
    H = span_vectors(contacts.friction_matrix)
    if H.shape[1] == 0:
        return np.zeros((2 * n, 0))
    A, b = boundary_hyperplanes(contacts, H)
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
    generators = contacts.forces(H @ np.array(alphas).T)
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


def force_problem(
    contacts: PlanarContacts, placement: NDArray[np.float64], wrench: NDArray[np.float64], min_normal: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``G F <= h`` (friction cones, least normal force) and ``A F = b`` (balance) over ``F``.

    The balance rows come first (force x, force y, torque over the object's size), then the cone
    equalities of ``mu = 0`` (:meth:`PlanarContacts.cone_constraints`).
    """
    G, h, cone_A, cone_b = contacts.cone_constraints(min_normal)
    balance_A, balance_b = contacts.balance_rows(placement, wrench)
    return G, h, np.vstack([balance_A, cone_A]), np.concatenate([balance_b, cone_b])


def _magnitude(contacts: PlanarContacts, wrench: NDArray[np.float64], min_normal: float) -> float:
    """The forces' natural magnitude: residuals are relative to it."""
    torque = abs(contacts.torque_about_reference(wrench)) / contacts.size
    return max(min_normal, float(np.abs(wrench[:2]).max()), torque, 1e-300)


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
    _validate.check_polygon(polygon)
    edge_tuple = _validate.check_edges(edges, polygon)
    contacts = polygon.contacts(edge_tuple, mu)
    F = np.asarray(forces, dtype=float).reshape(-1)
    G, h, A, b = force_problem(contacts, np.asarray(l, dtype=float), _validate.check_wrench(wrench), float(min_normal))
    equality = np.abs(A @ F - b)
    inequality = np.maximum(G @ F - h, 0.0)
    n = len(edge_tuple)
    per_finger = 3 if contacts.mu > 0 else 1
    normal_rows = np.arange(n) * per_finger + per_finger - 1
    friction = np.delete(inequality, normal_rows) if contacts.mu > 0 else equality[3:]
    return {
        "force": float(equality[:2].max()),
        "torque": float(equality[2]),
        "friction": float(friction.max(initial=0.0)),
        "normal": float(inequality[normal_rows].max(initial=0.0)),
    }


@renamed_keywords(solver="qp_solver")
def min_norm_forces(
    polygon: Polygon,
    edges: Sequence[int],
    l: ArrayLike,
    mu: float,
    *,
    wrench: ArrayLike = (0.0, 0.0, 0.0),
    min_normal: float = 1.0,
    qp_solver: str | None = None,
    lp_solver: str | None = None,
) -> NDArray[np.float64]:
    """Finger forces of least total squared magnitude that hold the object.

    Solves the QP::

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
    qp_solver
        qpsolvers backend (lower case); default :data:`~graspregion.solvers.DEFAULT_QP_SOLVER`,
        with fallbacks when not pinned.
    lp_solver
        cvxpy backend of the feasibility LP that decides :class:`NotGraspable`.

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
    contacts = polygon.contacts(edge_tuple, mu)
    load = _validate.check_wrench(wrench)
    normal = _validate.check_nonnegative("min_normal", min_normal)
    resolve_qp_solver(qp_solver)
    resolve_lp_solver(lp_solver)
    G, h, A, b = force_problem(contacts, placement, load, normal)
    magnitude = _magnitude(contacts, load, normal)

    forces = solve_least_norm(
        G,
        h,
        A,
        b,
        scale=magnitude,
        rtol=FORCE_RTOL,
        qp_solver=qp_solver,
        lp_solver=lp_solver,
        label="minimum-norm force QP",
        infeasible=lambda: NotGraspable(
            f"no finger forces on edges {edge_tuple} at l = {placement.tolist()} hold the object "
            f"with mu = {contacts.mu:g}, normal force >= {normal:g} and wrench {load.tolist()}"
        ),
    )
    return forces.reshape(len(edge_tuple), 2)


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


@renamed_keywords(solver="qp_solver")
def min_norm_forces_batch(
    polygon: Polygon,
    edges: Sequence[int],
    placements: ArrayLike,
    mu: float,
    *,
    wrench: ArrayLike = (0.0, 0.0, 0.0),
    min_normal: float = 1.0,
    qp_solver: str | None = None,
    lp_solver: str | None = None,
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
    polygon, edges, mu, wrench, min_normal, qp_solver, lp_solver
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
    contacts = polygon.contacts(edge_tuple, mu)
    load = _validate.check_wrench(wrench)
    normal = _validate.check_nonnegative("min_normal", min_normal)
    name = resolve_qp_solver(qp_solver)
    resolve_lp_solver(lp_solver)
    n = len(edge_tuple)
    forces = np.full((len(rows), n, 2), np.nan)
    held = np.zeros(len(rows), dtype=bool)
    G, h, A, b = force_problem(contacts, np.zeros(n), load, normal)
    magnitude = _magnitude(contacts, load, normal)
    for start in range(0, len(rows), FORCE_BATCH):
        batch = rows[start : start + FORCE_BATCH]
        torque = contacts.torque_rows(batch) / contacts.size
        feasible = _feasible_blocks(G, h, A, b, torque, magnitude, lp_solver)
        index = np.flatnonzero(feasible)
        if index.size:
            try:
                solved = _solve_blocks(G, h, A, b, torque[index], magnitude, name)
            except SolverError:
                if qp_solver is not None:
                    raise
                solved = [None] * len(index)  # each block alone, with the fallback chain
            for k, block_forces in zip(index, solved, strict=True):
                if block_forces is None:  # the block failed its check: solve it alone
                    try:
                        block_forces = min_norm_forces(
                            polygon,
                            edge_tuple,
                            batch[k],
                            contacts.mu,
                            wrench=load,
                            min_normal=normal,
                            qp_solver=qp_solver,
                            lp_solver=lp_solver,
                        ).ravel()
                    except NotGraspable:  # feasible only within the batch LP's tolerance
                        continue
                forces[start + k] = block_forces.reshape(n, 2)
                held[start + k] = True
    return ForceBatch(forces=forces, held=held, solver=name)


#: Placements per LP and QP in :func:`min_norm_forces_batch`.
FORCE_BATCH = 256


def _feasible_blocks(
    G: NDArray[np.float64],
    h: NDArray[np.float64],
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    torque: NDArray[np.float64],
    magnitude: float,
    lp_solver: str | None,
) -> NDArray[np.bool_]:
    """Which blocks have forces meeting every constraint.

    One LP minimises the sum of each block's largest violation; the blocks are independent, so
    each block's violation is its own minimum.
    """
    count = len(torque)
    padded = np.concatenate([torque, np.repeat(torque[:1], FORCE_BATCH - count, axis=0)])

    def attempt(name: str) -> NDArray[np.float64]:
        lp = compiled(
            ("force-feasibility", G.shape[0], A.shape[0], G.shape[1], name),
            lambda: _FeasibilityLP(G.shape[0], A.shape[0], G.shape[1]),
        )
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
    violation, _ = with_fallbacks("lp", lp_solver, attempt, prefer="highs", label="force feasibility LP")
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
        constraints: list[Any] = [
            forces @ self.G.T - np.ones((FORCE_BATCH, 1)) @ cp.reshape(self.h, (1, inequalities), order="C")
            <= column @ np.ones((1, inequalities)),
            cp.abs(residual) <= column @ np.ones((1, equalities - 1)),
            cp.abs(moment) <= self.violation,
        ]
        self.problem = cp.Problem(cp.Minimize(cp.sum(self.violation)), constraints)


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
    x, _, _ = run_qp(
        solver,
        2.0 * sparse.identity(count * width, format="csc"),
        np.zeros(count * width),
        big_G,
        big_h,
        big_A,
        big_b,
    )
    results: list[NDArray[np.float64] | None] = []
    P, q = 2.0 * np.eye(width), np.zeros(width)
    for k, block in enumerate(x.reshape(count, width)):
        A_k = A.copy()
        A_k[2] = torque[k]
        F = polish(P, q, G, h, A_k, b, block, magnitude)
        scale = max(magnitude, float(np.abs(F).max()))
        violation = max(float(np.max(G @ F - h, initial=0.0)), float(np.max(np.abs(A_k @ F - b))))
        results.append(F if violation <= FORCE_RTOL * scale else None)
    return results
