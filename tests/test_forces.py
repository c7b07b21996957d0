import itertools

import numpy as np
import pytest
from conftest import random_star_polygon
from scipy.optimize import nnls

import graspregion as gr

MU = 0.5
EDGES = (0, 1, 3)
L_A = np.array([2.015625, 49.5333333333333 / 8, 1.3])


def equilibrium(polygon, edges, l, forces):
    points = polygon.contact_points(edges, l)
    forces = np.asarray(forces).reshape(len(edges), 2)
    return forces.sum(axis=0), float(np.sum(points[:, 0] * forces[:, 1] - points[:, 1] * forces[:, 0]))


def in_friction_cones(polygon, edges, forces, mu, tol=1e-9):
    forces = np.asarray(forces).reshape(len(edges), 2)
    normal = np.einsum("ix,ix->i", forces, polygon.inward_normals[list(edges)])
    tangential = np.einsum("ix,ix->i", forces, polygon.edge_directions[list(edges)])
    return bool(np.all(normal >= -tol) and np.all(np.abs(tangential) <= mu * normal + tol))


def brute_force_min_norm(polygon, edges, l, mu, wrench, min_normal):
    """Minimum of sum |f|^2 by enumerating active sets of the inequalities: for each subset solve
    the equality-constrained least-norm problem and keep feasible points with non-negative
    multipliers. Written without graspregion's constraint builder."""
    n = len(edges)
    points = polygon.contact_points(edges, l)
    normals = polygon.inward_normals[list(edges)]
    tangents = polygon.edge_directions[list(edges)]
    rows_eq = [np.tile([1.0, 0.0], n), np.tile([0.0, 1.0], n), np.ravel(np.column_stack([-points[:, 1], points[:, 0]]))]
    rhs_eq = [-wrench[0], -wrench[1], -wrench[2]]
    G, h = [], []
    for i in range(n):
        for row, bound in (
            ((tangents[i] - mu * normals[i]), 0.0),
            ((-tangents[i] - mu * normals[i]), 0.0),
            (-normals[i], -min_normal),
        ):
            full = np.zeros(2 * n)
            full[2 * i : 2 * i + 2] = row
            G.append(full)
            h.append(bound)
    G, h = np.array(G), np.array(h)
    best = None
    for size in range(0, 2 * n):
        for active in itertools.combinations(range(len(h)), size):
            M = np.vstack([rows_eq, G[list(active)]]) if active else np.array(rows_eq)
            c = np.concatenate([rhs_eq, h[list(active)]])
            x, *_ = np.linalg.lstsq(M, c, rcond=None)
            if np.abs(M @ x - c).max() > 1e-9 or np.max(G @ x - h) > 1e-9:
                continue
            value = float(x @ x)
            if best is None or value < best[0] - 1e-12:
                best = (value, x)
    return best


def test_min_norm_forces_at_l_a_match_brute_force_over_active_sets(paper):
    forces = gr.min_norm_forces(paper, EDGES, L_A, MU)
    value, reference = brute_force_min_norm(paper, EDGES, L_A, MU, (0, 0, 0), 1.0)
    assert float(np.sum(forces**2)) == pytest.approx(value, rel=1e-9)
    np.testing.assert_allclose(forces.ravel(), reference, atol=1e-8)
    total, torque = equilibrium(paper, EDGES, L_A, forces)
    assert np.abs(total).max() < 1e-12 and abs(torque) < 1e-12
    assert in_friction_cones(paper, EDGES, forces, MU)
    normal = np.einsum("ix,ix->i", forces, paper.inward_normals[list(EDGES)])
    assert normal.min() == pytest.approx(1.0, abs=1e-12)


def test_min_norm_forces_against_gravity(paper):
    cx, cy = paper.centroid
    wrench = (0.0, -2.0, -2.0 * cx)  # weight 2 at the centroid
    forces = gr.min_norm_forces(paper, EDGES, L_A, MU, wrench=wrench, min_normal=0.5)
    total, torque = equilibrium(paper, EDGES, L_A, forces)
    np.testing.assert_allclose(total, [0.0, 2.0], atol=1e-12)
    assert torque == pytest.approx(2.0 * cx, abs=1e-11)
    value, _ = brute_force_min_norm(paper, EDGES, L_A, MU, wrench, 0.5)
    assert float(np.sum(forces**2)) == pytest.approx(value, rel=1e-9)
    residuals = gr.force_residuals(paper, EDGES, L_A, MU, forces, wrench=wrench, min_normal=0.5)
    assert max(residuals.values()) < 1e-10


def test_min_norm_forces_scale_with_min_normal(paper):
    one = gr.min_norm_forces(paper, EDGES, L_A, MU, min_normal=1.0)
    three = gr.min_norm_forces(paper, EDGES, L_A, MU, min_normal=3.0)
    np.testing.assert_allclose(three, 3 * one, rtol=1e-9, atol=1e-12)


def test_min_norm_forces_lie_in_the_force_cone(paper, rng):
    region = gr.analyze(paper, 3, MU).candidate(EDGES).region
    checked = 0
    for l in rng.uniform(0, region.lengths, size=(60, 3)):
        if not region.contains(l):
            continue
        cone = gr.force_cone(paper, EDGES, l, MU)
        forces = gr.min_norm_forces(paper, EDGES, l, MU)
        residual = nnls(cone, forces.ravel())[1]
        assert residual <= 1e-8 * np.linalg.norm(forces)
        checked += 1
    assert checked >= 10


def test_not_graspable_at_l_b(paper):
    with pytest.raises(gr.NotGraspable, match="no finger forces"):
        gr.min_norm_forces(paper, EDGES, [1.0, 8.0, 5.0], MU)
    assert gr.force_cone(paper, EDGES, [1.0, 8.0, 5.0], MU).shape == (6, 0)


# QP backends that may fail on some force QPs (benchmarks/results/solvers.md); they must then raise
# SolverError naming themselves. Everywhere they answer, they must agree.
QP_QUIRKS = {
    "ecos": "a conic method: 3-8% of the force QPs end inaccurate",
    "proxqp": "6-8% of the force QPs end inaccurate",
    "osqp": "first-order: about 1% of the force QPs do not converge",
    "scs": "first-order: about 1% of the force QPs with a wrench do not converge",
    "cvxopt": "about 1% of the force QPs with a wrench end inaccurate",
}


@pytest.mark.parametrize("solver", gr.available_qp_solvers())
def test_every_qp_backend_gives_the_same_forces(paper, solver, rng):
    region = gr.analyze(paper, 3, MU).candidate(EDGES).region
    placements = [L_A] + [l for l in rng.uniform(0, region.lengths, size=(60, 3)) if region.contains(l)][:8]
    failures = 0
    for l in placements:
        for wrench in ((0.0, 0.0, 0.0), (0.3, -1.0, 0.5)):
            reference = gr.min_norm_forces(paper, EDGES, l, MU, wrench=wrench)
            try:
                forces = gr.min_norm_forces(paper, EDGES, l, MU, wrench=wrench, solver=solver)
            except gr.SolverError as exn:
                assert exn.solver == solver
                failures += 1
                continue
            np.testing.assert_allclose(forces, reference, atol=1e-6 * np.abs(reference).max())
    if solver not in QP_QUIRKS:
        assert failures == 0


def test_force_cone_generators_hold_the_object(rng):
    polygon = gr.Polygon(random_star_polygon(rng, 7, radius=2.0))
    for mu in (0.0, 0.3, 0.9):
        for candidate in gr.analyze(polygon, 3, mu).candidates[:5]:
            region = candidate.region
            for l in rng.uniform(0, region.lengths, size=(25, 3)):
                cone = gr.force_cone(polygon, candidate.edges, l, mu)
                assert (cone.shape[1] > 0) == region.contains(l)
                for column in cone.T:
                    total, torque = equilibrium(polygon, candidate.edges, l, column)
                    assert np.abs(total).max() < 1e-9 and abs(torque) < 1e-8 * polygon.size
                    assert in_friction_cones(polygon, candidate.edges, column, mu)
                    assert np.linalg.norm(column) == pytest.approx(1.0)


def test_force_cone_has_no_redundant_generators(paper):
    cone = gr.force_cone(paper, EDGES, L_A, MU)
    for k in range(cone.shape[1]):
        others = np.delete(cone, k, axis=1)
        assert nnls(others, cone[:, k])[1] > 1e-6


def test_force_cone_accepts_edges_in_any_order(paper):
    cone = gr.force_cone(paper, EDGES, L_A, MU)
    permuted = gr.force_cone(paper, (3, 0, 1), L_A[[2, 0, 1]], MU)
    reordered = permuted.reshape(3, 2, -1)[[1, 2, 0]].reshape(6, -1)
    assert sorted(map(tuple, np.round(cone.T, 9))) == sorted(map(tuple, np.round(reordered.T, 9)))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"edges": (0, 0, 1)}, "different edge"),
        ({"edges": (0, 1, 7)}, "out of range"),
        ({"edges": (0, 1.5, 3)}, "integers"),
        ({"l": [1.0, 2.0]}, "3 coordinates"),
        ({"l": [1.0, 2.0, 7.0]}, "outside edge 3"),
        ({"l": [-0.5, 2.0, 1.0]}, "outside edge 0"),
        ({"l": [np.nan, 2.0, 1.0]}, "finite"),
        ({"mu": -0.1}, "mu"),
        ({"mu": float("nan")}, "mu"),
        ({"wrench": (0, 1)}, "wrench"),
        ({"min_normal": -1.0}, "min_normal"),
        ({"solver": "nosuchsolver"}, "not installed"),
    ],
)
def test_bad_force_inputs_are_refused(paper, kwargs, message):
    arguments = {"edges": EDGES, "l": L_A, "mu": MU}
    arguments.update(kwargs)
    extra = {k: arguments.pop(k) for k in ("wrench", "min_normal", "solver") if k in arguments}
    with pytest.raises(gr.InvalidInput, match=message):
        gr.min_norm_forces(paper, arguments["edges"], arguments["l"], arguments["mu"], **extra)


def test_placement_at_edge_ends_is_valid(paper):
    cone = gr.force_cone(paper, (1, 3), [8.5, 0.0], MU)  # a vertex of eq. 35
    assert cone.shape[1] >= 1
    cone = gr.force_cone(paper, (1, 3), [8.5 + 1e-12, -1e-12], MU)  # within tolerance of the end
    assert cone.shape[1] >= 1
