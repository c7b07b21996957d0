"""Step 5, finger forces (graspregion/forces.py): force cones and minimum-norm forces.

References: brute force over active sets and independent equilibrium checks written here, and the
oracles' brute-force force cones and cvxpy force QP (tests/oracles).
"""

import itertools

import numpy as np
import oracles as o
import pytest
from helpers import ORACLE_CASES, case_polygon, deep_placements, random_polygon, selected_candidates
from scipy.optimize import nnls

import graspregion as gr
from graspregion import solvers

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
# SolverError naming themselves. Everywhere they answer, they must agree. (The backend records,
# graspregion.solvers.BACKENDS, should list these as "qp" weaknesses: test_solvers.py checks that.)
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
                forces = gr.min_norm_forces(paper, EDGES, l, MU, wrench=wrench, qp_solver=solver)
            except gr.SolverError as exn:
                assert exn.solver == solver
                failures += 1
                continue
            np.testing.assert_allclose(forces, reference, atol=1e-6 * np.abs(reference).max())
    if solver not in QP_QUIRKS:
        assert failures == 0


def test_force_cone_generators_hold_the_object(rng):
    polygon = gr.Polygon(random_polygon(rng, 7, radius=2.0))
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
        ({"qp_solver": "nosuchsolver"}, "not installed"),
    ],
)
def test_bad_force_inputs_are_refused(paper, kwargs, message):
    arguments = {"edges": EDGES, "l": L_A, "mu": MU}
    arguments.update(kwargs)
    extra = {k: arguments.pop(k) for k in ("wrench", "min_normal", "qp_solver") if k in arguments}
    with pytest.raises(gr.InvalidInput, match=message):
        gr.min_norm_forces(paper, arguments["edges"], arguments["l"], arguments["mu"], **extra)


def test_placement_at_edge_ends_is_valid(paper):
    cone = gr.force_cone(paper, (1, 3), [8.5, 0.0], MU)  # a vertex of eq. 35
    assert cone.shape[1] >= 1
    cone = gr.force_cone(paper, (1, 3), [8.5 + 1e-12, -1e-12], MU)  # within tolerance of the end
    assert cone.shape[1] >= 1


# ------------------------------------------------------------------------------ degenerate cases


RECTANGLE = [(0, 0), (4, 0), (4, 2), (0, 2)]


def test_mu_zero_two_fingers_one_squeeze():
    """Rays instead of cones: four distinct span vectors share one line of action; the fingers
    must face each other (l0 + l2 = 4), and the only balancing forces are the squeeze."""
    polygon = gr.Polygon(RECTANGLE)
    candidate = gr.analyze(polygon, 2, 0.0).candidate((0, 2))
    H = candidate.span_vectors
    assert H.shape == (4, 4) and len({tuple(c) for c in np.round(H.T, 12)}) == 4
    region = candidate.region
    assert region.volume == 0.0 and len(region.pieces) == 1
    assert region.contains([1.0, 3.0]) and not region.contains([1.0, 2.0])
    cone = gr.force_cone(polygon, (0, 2), [1.0, 3.0], 0.0)
    np.testing.assert_allclose(cone, np.array([[0.0], [1.0], [0.0], [-1.0]]) / np.sqrt(2), atol=1e-12)
    forces = gr.min_norm_forces(polygon, (0, 2), [1.0, 3.0], 0.0)
    np.testing.assert_allclose(forces, [[0, 1], [0, -1]], atol=1e-12)


def test_mu_zero_three_fingers_with_an_idle_finger():
    """Bottom, right and top edges with mu = 0: the right finger's force cannot be balanced
    horizontally, so it must carry nothing; the others face each other (l0 + l2 = 4) wherever the
    right finger is. A 2-dimensional region of volume 0."""
    polygon = gr.Polygon(RECTANGLE)
    region = gr.analyze(polygon, 3, 0.0).candidate((0, 1, 2)).region
    assert region.volume == 0.0
    for l1 in (0.0, 0.7, 2.0):
        assert region.contains([1.0, l1, 3.0])
        assert not region.contains([1.0, l1, 2.5])
    # Every finger must press with >= 1: impossible for the idle one.
    with pytest.raises(gr.NotGraspable):
        gr.min_norm_forces(polygon, (0, 1, 2), [1.0, 0.7, 3.0], 0.0)
    forces = gr.min_norm_forces(polygon, (0, 1, 2), [1.0, 0.7, 3.0], 0.0, min_normal=0.0, wrench=(0, -1, -1.0))
    np.testing.assert_allclose(forces, [[0, 1], [0, 0], [0, 0]], atol=1e-9)


def test_fingers_exactly_at_edge_ends(paper):
    region = gr.analyze(paper, 2, 0.5).candidate((1, 2)).region
    corner = np.array([11.0, 0.0])  # both fingers at vertex (13, 2)
    assert region.contains(corner)
    cone = gr.force_cone(paper, (1, 2), corner, 0.5)
    assert cone.shape[1] >= 1  # two fingers at one point balance through their common cones
    for column in cone.T:
        forces = column.reshape(2, 2)
        np.testing.assert_allclose(forces.sum(axis=0), 0, atol=1e-12)
    assert gr.force_cone(paper, (1, 2), [11.0 + 1e-12, 0.0], 0.5).shape == cone.shape  # within tolerance
    with pytest.raises(gr.InvalidInput, match="outside edge 1"):
        gr.force_cone(paper, (1, 2), [11.0 + 1e-6, 0.0], 0.5)


# ------------------------------------------------------------------------------ against the oracles


def check_force_generators(V, E, l, mu, F):
    r = o.contact_points(V, E, l)
    _, t, _, _, nn = o.contact_setup(V, E, mu)
    R = o.object_scale(V)
    for f in F.T:
        ff = f.reshape(len(E), 2)
        s = np.abs(f).max()
        assert s > 0
        assert np.linalg.norm(ff.sum(axis=0)) <= 1e-9 * s
        assert abs(o.cross2(r, ff).sum()) <= 1e-9 * s * R
        assert np.all(np.abs((ff * t).sum(axis=1)) <= mu * (ff * nn).sum(axis=1) + 1e-9 * s)


@pytest.mark.parametrize("case", [k for k in ORACLE_CASES if ORACLE_CASES[k][1] > 0])
def test_force_cone_against_reference(case):
    V, mu, n = ORACLE_CASES[case]
    checked = 0
    for c in selected_candidates(case, 3):
        E = tuple(c.edges)
        for l in deep_placements(case, E, True, 2):
            F = np.asarray(gr.force_cone(case_polygon(case), E, l, mu), float)
            assert F.ndim == 2 and F.shape[0] == 2 * n and F.shape[1] >= 1
            check_force_generators(V, E, l, mu, F)
            Rf = o.reference_force_cone(V, E, l, mu)
            assert all(o.in_cone(Rf, f) for f in F.T), (E, l)
            assert all(o.in_cone(F, g) for g in Rf.T), (E, l)
            checked += 1
        for l in deep_placements(case, E, False, 2):
            F = np.asarray(gr.force_cone(case_polygon(case), E, l, mu))
            assert F.shape == (2 * n, 0), (E, l)
            checked += 1
    assert checked >= 4


def test_force_cone_paper_la():
    la = np.array([2.015625, 49.5333333333333 / 8, 1.3])
    F = np.asarray(gr.force_cone(case_polygon("paper-mu0.5-n3"), (0, 1, 3), la, 0.5), float)
    Rf = o.reference_force_cone(o.PAPER_VERTICES, (0, 1, 3), la, 0.5)
    assert Rf.shape[1] == 4
    assert all(o.in_cone(Rf, f) for f in F.T) and all(o.in_cone(F, g) for g in Rf.T)
    Fb = np.asarray(gr.force_cone(case_polygon("paper-mu0.5-n3"), (0, 1, 3), np.array([1.0, 8.0, 5.0]), 0.5))
    assert Fb.shape == (6, 0)


MIN_NORM_CASES = [
    "paper-mu0.5-n2",
    "paper-mu0.5-n3",
    "paperCW-mu0.5-n3",
    "pentagon-mu0.3-n3",
    "hexagon-mu0.8-n2",
    "rectangle-mu0.2-n3",
]


def _check_min_norm(case, E, l, wrench, min_normal):
    V, mu, n = ORACLE_CASES[case]
    ref = o.reference_min_norm_forces(V, E, l, mu, wrench=wrench, min_normal=min_normal)
    if ref is None:
        with pytest.raises(gr.NotGraspable):
            gr.min_norm_forces(case_polygon(case), E, l, mu, wrench=wrench, min_normal=min_normal)
        return False
    F = np.asarray(gr.min_norm_forces(case_polygon(case), E, l, mu, wrench=wrench, min_normal=min_normal), float)
    assert F.shape == (n, 2)
    assert np.sum(F**2) == pytest.approx(ref[1], rel=1e-6), (E, l, wrench)
    fr, tr, cv, mn = o.equilibrium_residuals(V, E, l, mu, F, wrench)
    size = 1.0 + np.abs(F).sum()
    assert fr <= 1e-6 * size
    assert tr <= 1e-6 * size * o.object_scale(V)
    assert cv <= 1e-6 * size
    assert mn >= min_normal * (1 - 1e-6)
    return True


@pytest.mark.parametrize("case", MIN_NORM_CASES)
def test_min_norm_forces_against_cvxpy(case):
    V, mu, _ = ORACLE_CASES[case]
    solved = 0
    for c in selected_candidates(case, 2):
        E = tuple(c.edges)
        for l in deep_placements(case, E, True, 2, margin_rel=5e-2):
            for w in [(0.0, 0.0, 0.0), o.gravity_wrench(V)]:
                for mn in (1.0, 2.5):
                    solved += _check_min_norm(case, E, l, w, mn)
        for l in deep_placements(case, E, False, 1):
            with pytest.raises(gr.NotGraspable):
                gr.min_norm_forces(case_polygon(case), E, l, mu)
    assert solved >= 4


def test_min_norm_forces_paper_points():
    case = "paper-mu0.5-n3"
    la = np.array([2.015625, 49.5333333333333 / 8, 1.3])
    assert _check_min_norm(case, (0, 1, 3), la, (0.0, 0.0, 0.0), 1.0)
    assert _check_min_norm(case, (0, 1, 3), la, o.gravity_wrench(o.PAPER_VERTICES), 1.0)
    with pytest.raises(gr.NotGraspable):
        gr.min_norm_forces(case_polygon(case), (0, 1, 3), np.array([1.0, 8.0, 5.0]), 0.5)
    # closed form: contacts (5,2), (5,7) -> f = (0, 1), (0, -1)
    F = np.asarray(gr.min_norm_forces(case_polygon(case), (1, 3), np.array([3.0, 3.0]), 0.5), float)
    np.testing.assert_allclose(F, [[0, 1], [0, -1]], atol=1e-6)


# ------------------------------------------------------------------------------ many placements at once


@pytest.mark.parametrize("wrench", [(0.0, 0.0, 0.0), "gravity"])
def test_batched_forces_equal_one_at_a_time(paper, rng, wrench):
    if wrench == "gravity":
        wrench = (0.0, -1.0, -paper.centroid[0])
    region = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3)).region
    placements = rng.uniform(0, region.lengths, size=(293, 3))
    batch = gr.min_norm_forces_batch(paper, (0, 1, 3), placements, 0.5, wrench=wrench, min_normal=0.5)
    assert batch.forces.shape == (len(placements), 3, 2)
    assert 0 < batch.held.sum() < len(placements)
    for k in range(0, len(placements), 7):
        try:
            single = gr.min_norm_forces(paper, (0, 1, 3), placements[k], 0.5, wrench=wrench, min_normal=0.5)
        except gr.NotGraspable:
            assert not batch.held[k] and np.isnan(batch.forces[k]).all()
            continue
        assert batch.held[k]
        np.testing.assert_allclose(batch.forces[k], single, atol=1e-9 * np.abs(single).max())


def test_batched_forces_validate_their_input(paper):
    with pytest.raises(gr.InvalidInput, match="shape"):
        gr.min_norm_forces_batch(paper, (0, 1, 3), [[1.0, 2.0]], 0.5)
    with pytest.raises(gr.InvalidInput, match="outside edge"):
        gr.min_norm_forces_batch(paper, (0, 1, 3), [[1.0, 2.0, 1.0], [9.0, 1.0, 1.0]], 0.5)
    empty = gr.min_norm_forces_batch(paper, (0, 1, 3), np.zeros((0, 3)), 0.5)
    assert empty.forces.shape == (0, 3, 2) and empty.held.shape == (0,)


def test_force_problem_is_the_contact_models_constraints(paper):
    from graspregion.forces import force_problem

    contacts = paper.contacts(EDGES, MU)
    wrench = np.array([0.3, -1.0, 0.5])
    G, h, A, b = force_problem(contacts, L_A, wrench, 2.0)
    G_cone, h_cone, A_cone, b_cone = contacts.cone_constraints(2.0)
    balance_A, balance_b = contacts.balance_rows(L_A, wrench)
    np.testing.assert_array_equal(G, G_cone)
    np.testing.assert_array_equal(h, h_cone)
    np.testing.assert_array_equal(A, np.vstack([balance_A, A_cone]))
    np.testing.assert_array_equal(b, np.concatenate([balance_b, b_cone]))
    # The minimum-norm forces meet them, and nothing with a smaller norm does (brute force above).
    forces = gr.min_norm_forces(paper, EDGES, L_A, MU, wrench=wrench, min_normal=2.0).ravel()
    assert np.all(G @ forces <= h + 1e-9) and np.allclose(A @ forces, b, atol=1e-9)
    value, _ = brute_force_min_norm(paper, EDGES, L_A, MU, wrench, 2.0)
    assert forces @ forces == pytest.approx(value, rel=1e-9)


def test_an_uncertified_answer_falls_back_through_the_qp_chain_pinned_qp_raises(paper, monkeypatch):
    """When the active-set method cannot certify (forced here), the QP chain answers, recorded and
    warned; a pinned backend that fails raises, naming it."""
    import graspregion.force_qp as force_qp

    original = force_qp.run_qp

    def flaky(name, *args):
        if name == "clarabel":  # what run_qp raises when Clarabel reports AlmostSolved
            raise gr.SolverError("clarabel", "AlmostSolved", "(inaccurate)")
        return original(name, *args)

    l_a = [2.015625, 6.19166666667, 1.3]
    exact = gr.min_norm_forces(paper, (0, 1, 3), l_a, 0.5)
    monkeypatch.setattr(force_qp, "_gi_scalar", lambda *args, **kwargs: (3, 0, None))
    monkeypatch.setattr(force_qp, "run_qp", flaky)
    with pytest.warns(gr.SolverFallbackWarning) as record:
        fallback = gr.min_norm_forces(paper, (0, 1, 3), l_a, 0.5)
    messages = [str(w.message) for w in record]
    assert "minimum-norm force QP solved by highs after clarabel (AlmostSolved) failed" in messages
    assert "minimum-norm force QP solved by highs after active-set (uncertified) failed" in messages
    np.testing.assert_allclose(fallback, exact, atol=1e-9)
    assert gr.fallback_log()[-1].used == "highs" and gr.fallback_log()[-1].kind == "minimum-norm force QP"
    # Infeasible stays NotGraspable, whatever the backends say: the Farkas LP decides.
    with pytest.raises(gr.NotGraspable):
        gr.min_norm_forces(paper, (0, 1, 3), [1.0, 8.0, 5.0], 0.5)
    monkeypatch.setattr(solvers, "run_qp", flaky)
    with pytest.raises(gr.SolverError) as info:
        gr.min_norm_forces(paper, (0, 1, 3), l_a, 0.5, qp_solver="clarabel")
    assert info.value.solver == "clarabel" and "AlmostSolved" in str(info.value)


def test_the_feasibility_lp_has_its_own_solver(paper):
    forces = gr.min_norm_forces(paper, EDGES, L_A, MU, qp_solver="highs", lp_solver="highs")
    np.testing.assert_allclose(forces, gr.min_norm_forces(paper, EDGES, L_A, MU), atol=1e-9)
    with pytest.raises(gr.NotGraspable):
        gr.min_norm_forces(paper, EDGES, [1.0, 8.0, 5.0], MU, lp_solver="highs")
    with pytest.raises(gr.InvalidInput, match="LP solver 'nosuch' is not installed"):
        gr.min_norm_forces(paper, EDGES, [1.0, 8.0, 5.0], MU, lp_solver="nosuch")


def test_a_bad_lp_solver_name_is_refused_up_front(paper):
    with pytest.raises(gr.InvalidInput, match="LP solver 'nosuch' is not installed"):
        gr.min_norm_forces(paper, EDGES, L_A, MU, lp_solver="nosuch")


# ------------------------------------------------------------------------------ deprecated names
def test_deprecated_solver_keyword(paper, rng):
    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match=r"min_norm_forces\(solver=\.\.\.\) is deprecated; use qp_solver="
    ):
        old = gr.min_norm_forces(paper, EDGES, L_A, MU, solver="highs")
    np.testing.assert_array_equal(old, gr.min_norm_forces(paper, EDGES, L_A, MU, qp_solver="highs"))
    placements = rng.uniform(0, paper.edge_lengths[list(EDGES)], (12, 3))
    with pytest.warns(gr.GraspRegionDeprecationWarning, match=r"min_norm_forces_batch\(solver=\.\.\.\)"):
        old = gr.min_norm_forces_batch(paper, EDGES, placements, MU, solver="highs")
    new = gr.min_norm_forces_batch(paper, EDGES, placements, MU, qp_solver="highs")
    np.testing.assert_array_equal(old.held, new.held)
    np.testing.assert_array_equal(old.forces, new.forces)
    assert old.solver == new.solver == "highs"
