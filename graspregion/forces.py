"""Step 5: finger forces at a placement (paper Section 5, eq. 25-26 and 46).

At a placement ``l`` the balancing finger forces form the polyhedral cone
``F = E2 H alpha``, ``alpha >= 0``, ``sum_j alpha_j g_j(l) = 0`` (eq. 13, 25). Its generators come
from single hyperplanes through ``l`` (``g_j(l) = 0``) and from pairs of hyperplanes on either
side of it (``g_q(l) > 0 > g_r(l)``, ``alpha = -g_r e_q + g_q e_r``).

:func:`min_norm_forces` picks, among all forces that hold the object against an optional
external wrench, the ones of least total squared magnitude: a QP, solved exactly by graspregion's
own active-set method (:mod:`graspregion.force_qp`, :class:`ForceSolver` for control loops), or
by a named qpsolvers backend.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import nnls

from . import _validate
from ._deprecation import renamed_keywords
from .cone import span_vectors
from .contact import PlanarContacts
from .exceptions import InvalidInput, NotGraspable, RequestTooLarge, SolverError
from .force_qp import (
    STATUS_INFEASIBLE,
    STATUS_REFUSED,
    ForceBatch,
    ForceSolution,
    ForceSolver,
    raised_to_min_normal,
    solve_forces,
)
from .hyperplanes import boundary_hyperplanes
from .polygon import Polygon
from .solvers import feasibility_violation, resolve_lp_solver, resolve_qp_solver, solve_least_norm
from .tolerances import FORCE_RTOL, GENERATOR_ATOL, LENGTH_RTOL, LP_RTOL

#: Most candidate generators force_cone reduces to extreme rays (each test is an NNLS).
FORCE_CONE_LIMIT = 2_000

__all__ = [
    "FORCE_CONE_LIMIT",
    "ForceBatch",
    "ForceSolution",
    "ForceSolver",
    "balances",
    "force_cone",
    "force_problem",
    "force_residuals",
    "min_norm_forces",
    "min_norm_forces_batch",
]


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
    RequestTooLarge
        When there are more than :data:`FORCE_CONE_LIMIT` candidate generators to reduce.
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
    candidates = len(on) + len(above) * len(below)
    if candidates > FORCE_CONE_LIMIT:
        raise RequestTooLarge(
            f"the force cone at this placement has {candidates:,} candidate generators ({J} span vectors), more "
            f"than {FORCE_CONE_LIMIT:,} to reduce; use fewer fingers, or min_norm_forces for one force vector"
        )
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


def balances(polygon: Polygon, edges: Sequence[int], l: ArrayLike, mu: float, *, lp_solver: str | None = None) -> bool:
    """Whether some finger forces, not all zero, hold the object in equilibrium at ``l`` (eq. 25).

    One LP over the friction-cone components ``k >= 0`` with ``1'k = 1`` and force and torque
    balance (torque in units of the object's size), decided by its least violation against
    ``LP_RTOL``: the same answer as ``force_cone(...).shape[1] > 0`` without enumerating the
    cone, so it works for any number of fingers.
    """
    _validate.check_polygon(polygon)
    edge_tuple = _validate.check_edges(edges, polygon)
    placement = _validate.check_placement(l, edge_tuple, polygon)
    contacts = polygon.contacts(edge_tuple, mu)
    resolve_lp_solver(lp_solver)
    balance, _ = contacts.balance_rows(placement, np.zeros(3))
    cones = contacts.friction_matrix  # (2, 2n): F = E k, finger by finger
    m = cones.shape[1]
    E = np.zeros((2 * contacts.fingers, m))
    for i in range(contacts.fingers):
        E[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = cones[:, 2 * i : 2 * i + 2]
    A = np.vstack([balance @ E, np.ones((1, m))])
    b = np.concatenate([np.zeros(3), [1.0]])
    return feasibility_violation(-np.eye(m), np.zeros(m), A, b, lp_solver=lp_solver) <= LP_RTOL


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


def _min_norm_by_backend(
    contacts: PlanarContacts,
    placement: NDArray[np.float64],
    load: NDArray[np.float64],
    normal: float,
    qp_solver: str,
    lp_solver: str | None,
) -> NDArray[np.float64]:
    """The same QP through a named qpsolvers backend (polished and checked; infeasibility by LP)."""
    G, h, A, b = force_problem(contacts, placement, load, normal)
    forces = solve_least_norm(
        G,
        h,
        A,
        b,
        scale=_magnitude(contacts, load, normal),
        rtol=FORCE_RTOL,
        qp_solver=qp_solver,
        lp_solver=lp_solver,
        label="minimum-norm force QP",
        infeasible=lambda: NotGraspable(_not_held(contacts, placement, load, normal)),
    )
    forces = forces.reshape(contacts.fingers, 2)
    normals = np.sum(forces * contacts.normals, axis=1)
    scale = max(_magnitude(contacts, load, normal), float(np.abs(forces).max()))
    raised = raised_to_min_normal(normals, normal, scale)
    if raised is None:
        raise SolverError(
            qp_solver, "uncertified", f"a normal force {normals.min():.6g} is below min_normal {normal:g}"
        )
    return forces + (raised - normals)[:, None] * contacts.normals


def _not_held(contacts: PlanarContacts, placement: ArrayLike, load: NDArray[np.float64], normal: float) -> str:
    return (
        f"no finger forces on edges {contacts.edges} at l = {np.asarray(placement, dtype=float).tolist()} hold the "
        f"object with mu = {contacts.mu:g}, normal force >= {normal:g} and wrench {load.tolist()}"
    )


@renamed_keywords(solver="qp_solver")
def min_norm_forces(
    polygon: Polygon,
    edges: Sequence[int],
    l: ArrayLike,
    mu: float,
    *,
    wrench: ArrayLike = (0.0, 0.0, 0.0),
    gravity: ArrayLike | None = None,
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

    with ``r_i = r0_i + l_i t_i`` (eq. 9). By default with graspregion's own exact active-set
    method (:class:`ForceSolver`): its answer is certified by the KKT conditions, and
    "not graspable" by a Farkas certificate, never by a backend's status. For the certificate
    and residuals themselves, use :meth:`ForceSolver.solve`.

    Parameters
    ----------
    polygon, edges, l, mu
        As for :func:`force_cone`.
    wrench
        External wrench ``(w_x, w_y, w_tau)`` acting on the object, the torque about the origin.
        The problem is solved in units of the largest of ``min_normal``, ``|w_x|``, ``|w_y|`` and
        ``|w_tau|`` over the object's size, so any magnitude a float can hold works.
    gravity
        The object's weight, added to ``wrench`` at its centroid: a weight ``W`` pointing down,
        or the weight force ``(g_x, g_y)`` (:meth:`Polygon.weight_wrench`).
    min_normal
        Least normal force each finger must press with (force units), ``>= 0``. With the
        default wrench, forces can hold the object only if every finger can press, so this can
        raise :class:`NotGraspable` on parts of the region's boundary where some finger can
        carry no load.
    qp_solver
        None (default) for the exact active-set method, or a qpsolvers backend (lower case) to
        solve the same QP with it: its answer is polished and checked, and infeasibility decided
        by an LP.
    lp_solver
        cvxpy backend of the feasibility LP, when a ``qp_solver`` is named.

    Returns
    -------
    ``(n, 2)`` finger forces.

    Raises
    ------
    NotGraspable
        When no forces satisfy the constraints (proved by a Farkas certificate, or an LP).
    SolverError
        When a named backend fails on a feasible problem, or no method certifies an answer.
    InvalidInput
        For invalid inputs, or forces too large for a float.
    """
    if qp_solver is None:
        # solve_forces checks every input itself, cheaply: a control loop pays for one check.
        if lp_solver is not None:
            resolve_lp_solver(lp_solver)
        if gravity is not None:
            wrench = _validate.check_load(_validate.check_polygon(polygon), wrench, gravity)
        solution = solve_forces(polygon, edges, l, mu, wrench=wrench, min_normal=min_normal)
        if solution.held:
            return solution.forces
        edge_tuple = _validate.check_edges(edges, polygon)
        raise _unanswered_for(solution, polygon, edge_tuple, l, mu, _validate.check_wrench(wrench), min_normal)
    edge_tuple = _validate.check_edges(edges, _validate.check_polygon(polygon))
    wrench = _validate.check_load(polygon, wrench, gravity)
    placement = _validate.check_placement(l, edge_tuple, polygon)
    contacts = polygon.contacts(edge_tuple, mu)
    load = _validate.check_wrench(wrench)
    normal = _validate.check_nonnegative("min_normal", min_normal)
    resolve_qp_solver(qp_solver)
    resolve_lp_solver(lp_solver)
    return _min_norm_by_backend(contacts, placement, load, normal, qp_solver, lp_solver)


def _unanswered_for(
    solution: ForceSolution,
    polygon: Polygon,
    edges: tuple[int, ...],
    l: ArrayLike,
    mu: float,
    wrench: ArrayLike,
    min_normal: float,
) -> Exception:
    """The exception for a solution that holds nothing: not graspable, refused or uncertified."""
    if solution.status == STATUS_INFEASIBLE:
        contacts = polygon.contacts(edges, mu)
        return NotGraspable(_not_held(contacts, l, _validate.check_wrench(wrench), float(min_normal)))
    if solution.status == STATUS_REFUSED:
        return InvalidInput(solution.reason)
    return SolverError("active-set", solution.status, solution.reason)


@renamed_keywords(solver="qp_solver")
def min_norm_forces_batch(
    polygon: Polygon,
    edges: Sequence[int],
    placements: ArrayLike,
    mu: float,
    *,
    wrench: ArrayLike = (0.0, 0.0, 0.0),
    gravity: ArrayLike | None = None,
    min_normal: float = 1.0,
    qp_solver: str | None = None,
    lp_solver: str | None = None,
) -> ForceBatch:
    """:func:`min_norm_forces` at many placements at once.

    By default with the exact active-set method, vectorised over the placements in blocks
    (:meth:`ForceSolver.solve_batch`): each placement's answer is what it would be alone, there is
    no padding, and memory is bounded by the block size whatever the number of placements. With a
    named ``qp_solver``, one backend solve per placement.

    Parameters
    ----------
    placements
        ``(m, n)`` placements on ``edges``.
    polygon, edges, mu, wrench, gravity, min_normal, qp_solver, lp_solver
        As for :func:`min_norm_forces`.

    Returns
    -------
    ForceBatch
        Per placement: whether the object is held, the forces (NaN where not), ``|F|^2``, the KKT
        residuals (or the Farkas gap), the status, and whether the fallback was needed.

    Raises
    ------
    GraspRegionError
        For invalid inputs, including any placement off its edges.
    """
    _validate.check_polygon(polygon)
    edge_tuple = _validate.check_edges(edges, polygon)
    wrench = _validate.check_load(polygon, wrench, gravity)
    normal = _validate.check_nonnegative("min_normal", min_normal)
    resolve_lp_solver(lp_solver)
    if qp_solver is None:
        return ForceSolver(polygon, edge_tuple, mu, min_normal=normal).solve_batch(placements, wrench)
    name = resolve_qp_solver(qp_solver)
    contacts = polygon.contacts(edge_tuple, mu)
    rows = _validate.check_placement_array(placements, len(edge_tuple))
    if rows.ndim != 2:
        raise InvalidInput(f"placements must have shape (m, {len(edge_tuple)}), got {rows.shape}")
    rows = np.array([_validate.check_placement(row, edge_tuple, polygon) for row in rows]).reshape(rows.shape)
    load = _validate.check_wrench(wrench)
    count, n = np.shape(rows)
    forces = np.full((count, n, 2), np.nan)
    held = np.zeros(count, dtype=bool)
    status = np.full(count, STATUS_INFEASIBLE, dtype=object)
    for k, row in enumerate(rows):
        try:
            forces[k] = _min_norm_by_backend(contacts, row, load, normal, name, lp_solver)
        except NotGraspable:
            continue
        held[k] = True
        status[k] = "optimal"
    norm2 = np.where(held, np.sum(forces.reshape(count, -1) ** 2, axis=1), np.nan)
    return ForceBatch(
        held=held,
        forces=forces,
        norm2=norm2,
        residuals={},
        status=status.astype(str),
        fallback=np.zeros(count, dtype=bool),
        iterations=np.zeros(count, dtype=np.int64),
        solver=name,
    )
