"""The contact model (graspregion/contact.py), quantity by quantity, against the oracles' geometry
(tests/oracles) and torque sums written out here by hand."""

import numpy as np
import oracles as o
import pytest

import graspregion as gr
from graspregion.contact import cone_edges

FAR = [(x + 1e3, y - 2e3) for x, y in o.NONCONVEX_HEXAGON]  # torques about the origin cancel badly here
CASES = [
    ("paper-013", o.PAPER_VERTICES, (0, 1, 3), 0.5),
    ("paper-cw-20", o.PAPER_CW_VERTICES, (2, 0), 0.3),
    ("pentagon-0234", o.CONVEX_PENTAGON, (0, 2, 3, 4), 1.0),
    ("hexagon-135", o.NONCONVEX_HEXAGON, (1, 3, 5), 0.8),
    ("hexagon-mu0-03", o.NONCONVEX_HEXAGON, (0, 3), 0.0),
    ("far-hexagon-023", FAR, (0, 2, 3), 0.4),
]
IDS = [case[0] for case in CASES]


def contacts_of(vertices, edges, mu):
    return gr.Polygon(vertices).contacts(edges, mu)


def random_placements(vertices, edges, rng, count):
    lengths = o.contact_setup(vertices, edges, 0.0)[2]
    return rng.uniform(0, 1, (count, len(edges))) * lengths


def reference_point_and_size(vertices):
    v = np.asarray(vertices, dtype=float)
    c = v.mean(axis=0)
    return c, float(np.max(np.linalg.norm(v - c, axis=1)))


def torque_about(points, forces, centre):
    """sum_i (r_i - c) x f_i, written out: (m, n, 2) points and (n, 2) or (m, n, 2) forces."""
    arms = points - centre
    return np.sum(arms[..., 0] * forces[..., 1] - arms[..., 1] * forces[..., 0], axis=-1)


@pytest.mark.parametrize(("name", "vertices", "edges", "mu"), CASES, ids=IDS)
def test_edges_normals_and_friction_edges_are_the_oracles(name, vertices, edges, mu):
    contacts = contacts_of(vertices, edges, mu)
    r0, t, L, dirs, normals = o.contact_setup(vertices, edges, mu)
    assert isinstance(contacts, gr.PlanarContacts)
    assert contacts.edges == edges and contacts.fingers == len(edges) and contacts.mu == mu
    np.testing.assert_allclose(contacts.starts, r0, rtol=0, atol=0)
    np.testing.assert_allclose(contacts.tangents, t, atol=1e-15)
    np.testing.assert_allclose(contacts.lengths, L, rtol=1e-15)
    np.testing.assert_allclose(contacts.normals, normals, atol=1e-15)
    assert contacts.cone_edges.shape == (len(edges), 2, 2)
    np.testing.assert_allclose(contacts.cone_edges, dirs, atol=1e-15)
    assert contacts.friction_matrix.shape == (2, 2 * len(edges))
    np.testing.assert_allclose(contacts.friction_matrix, o.force_matrix_E1(vertices, edges, mu), atol=1e-15)
    centre, size = reference_point_and_size(vertices)
    np.testing.assert_allclose(contacts.reference_point, centre, rtol=1e-15)
    assert contacts.size == pytest.approx(size, rel=1e-15)
    for array in (contacts.cone_edges, contacts.friction_matrix, contacts.lever_rows, contacts.normal_rows):
        assert not array.flags.writeable
    # The module function is the same formula, for every edge of the polygon.
    polygon = gr.Polygon(vertices)
    np.testing.assert_array_equal(
        cone_edges(polygon.inward_normals, polygon.edge_directions, mu), polygon.friction_edges(mu)
    )


@pytest.mark.parametrize(("name", "vertices", "edges", "mu"), CASES, ids=IDS)
def test_forces_and_contact_points(name, vertices, edges, mu, rng):
    contacts = contacts_of(vertices, edges, mu)
    _, _, _, dirs, _ = o.contact_setup(vertices, edges, mu)
    n = len(edges)
    k = rng.uniform(0, 2, 2 * n)
    expected = np.einsum("ic,icx->ix", k.reshape(n, 2), dirs)  # f_i = k_i1 e_i1 + k_i2 e_i2 (eq. 1)
    np.testing.assert_allclose(contacts.forces(k), expected, atol=1e-14)
    many = rng.uniform(0, 2, (2 * n, 5))
    forces = contacts.forces(many)
    assert forces.shape == (5, n, 2)
    for j in range(5):
        np.testing.assert_allclose(forces[j], contacts.forces(many[:, j]), atol=1e-14)
    placements = random_placements(vertices, edges, rng, 7)
    np.testing.assert_allclose(contacts.points(placements[0]), o.contact_points(vertices, edges, placements[0]))
    points = contacts.points(placements)
    assert points.shape == (7, n, 2)
    for l, p in zip(placements, points, strict=True):
        np.testing.assert_allclose(p, o.contact_points(vertices, edges, l), rtol=1e-15, atol=1e-12)


@pytest.mark.parametrize(("name", "vertices", "edges", "mu"), CASES, ids=IDS)
def test_torque_rows_are_torques_about_the_reference_point(name, vertices, edges, mu, rng):
    contacts = contacts_of(vertices, edges, mu)
    n = len(edges)
    centre, _ = reference_point_and_size(vertices)
    placements = random_placements(vertices, edges, rng, 20)
    F = rng.normal(size=(20, n, 2))
    points = np.array([o.contact_points(vertices, edges, l) for l in placements])
    rows = contacts.torque_rows(placements)
    assert rows.shape == (20, 2 * n)
    scale = np.abs(points - centre).max() * np.abs(F).max()
    np.testing.assert_allclose(
        np.einsum("mk,mk->m", rows, F.reshape(20, -1)), torque_about(points, F, centre), atol=1e-12 * scale
    )
    np.testing.assert_allclose(contacts.torque_rows(placements[0]), rows[0])
    # With every l_i = 0, and per unit of l_i: t_i x f_i.
    np.testing.assert_allclose(contacts.base_torque_row, contacts.torque_rows(np.zeros(n)))
    for i in range(n):
        step = np.zeros(n)
        step[i] = 1.0
        change = contacts.torque_rows(step) - contacts.base_torque_row
        np.testing.assert_allclose(contacts.lever_rows[i], change, atol=1e-12 * np.abs(change).max(initial=1.0))
    # Balanced forces (a span vector's, eq. 7) have the same torque about the origin (the oracle's
    # moment_row, eq. 3) and about the reference point.
    H = o.brute_force_span_vectors(o.force_matrix_E1(vertices, edges, mu))
    for l in placements[:3]:
        for h in H.T:
            about_origin = o.moment_row(vertices, edges, l, mu) @ h
            about_centre = contacts.torque_rows(l) @ contacts.forces(h).ravel()
            assert about_centre == pytest.approx(
                about_origin, abs=1e-9 * (1 + np.abs(o.contact_points(vertices, edges, l)).max())
            )


@pytest.mark.parametrize(("name", "vertices", "edges", "mu"), CASES, ids=IDS)
def test_normal_and_tangent_rows(name, vertices, edges, mu, rng):
    contacts = contacts_of(vertices, edges, mu)
    _, t, _, _, normals = o.contact_setup(vertices, edges, mu)
    F = rng.normal(size=(len(edges), 2))
    np.testing.assert_allclose(contacts.normal_rows @ F.ravel(), np.sum(F * normals, axis=1), atol=1e-14)
    np.testing.assert_allclose(contacts.tangent_rows @ F.ravel(), np.sum(F * t, axis=1), atol=1e-14)


@pytest.mark.parametrize(("name", "vertices", "edges", "mu"), CASES, ids=IDS)
def test_cone_constraints_are_the_friction_cones(name, vertices, edges, mu, rng):
    contacts = contacts_of(vertices, edges, mu)
    _, t, _, dirs, normals = o.contact_setup(vertices, edges, mu)
    n = len(edges)
    G, h, A_eq, b_eq = contacts.cone_constraints(0.5)
    assert G.shape == ((3 if mu > 0 else 1) * n, 2 * n) and h.shape == (len(G),)
    assert A_eq.shape == ((0 if mu > 0 else n), 2 * n) and b_eq.shape == (len(A_eq),)
    np.testing.assert_allclose(np.linalg.norm(G, axis=1), 1.0)
    # Inside the cones (positive combinations of the oracle's cone edges) with normal force >= 0.5 ...
    k = rng.uniform(0.3, 2.0, (200, n, 2))
    inside = np.einsum("mic,icx->mix", k, dirs)
    inside *= np.maximum(1.0, 0.6 / np.min(np.sum(inside * normals, axis=2), axis=1))[:, None, None]
    for F in inside:
        assert np.all(G @ F.ravel() <= h + 1e-12) and np.allclose(A_eq @ F.ravel(), b_eq, atol=1e-12)
    # ... and random forces are feasible exactly when |t.f| <= mu n.f and n.f >= 0.5 for every finger.
    outcomes = []
    for F in np.vstack([inside, rng.normal(size=(300, n, 2)) * 2]):
        normal, tangential = np.sum(F * normals, axis=1), np.sum(F * t, axis=1)
        margin = np.minimum(mu * normal - np.abs(tangential), normal - 0.5)
        if mu == 0 or np.min(np.abs(margin)) < 1e-9:
            continue
        assert np.all(G @ F.ravel() <= h) == bool(np.all(margin > 0))
        outcomes.append(bool(np.all(margin > 0)))
    assert mu == 0 or (sum(outcomes) >= 100 and outcomes.count(False) >= 100)
    if mu == 0:
        np.testing.assert_allclose(A_eq, contacts.tangent_rows)
        np.testing.assert_allclose(G, -contacts.normal_rows)
        np.testing.assert_allclose(h, -0.5)


@pytest.mark.parametrize(("name", "vertices", "edges", "mu"), CASES, ids=IDS)
def test_balance_rows_against_a_torque_sum_at_random_placements(name, vertices, edges, mu, rng):
    contacts = contacts_of(vertices, edges, mu)
    n = len(edges)
    centre, size = reference_point_and_size(vertices)
    placements = random_placements(vertices, edges, rng, 25)
    wrench = rng.normal(size=3) * [1.0, 1.0, 10.0]
    A, b = contacts.balance_rows(placements, wrench)
    assert A.shape == (25, 3, 2 * n) and b.shape == (3,)
    for l, rows in zip(placements, A, strict=True):
        F = rng.normal(size=(n, 2))
        points = o.contact_points(vertices, edges, l)
        total = F.sum(axis=0) + wrench[:2]
        # sum_i r_i x f_i + tau (about the origin) moved to the reference point c.
        torque = o.cross2(points, F).sum() + wrench[2] - o.cross2(centre, total)
        expected = np.concatenate([total, [torque / size]])
        scale = (1 + np.abs(points).max()) * (1 + np.abs(F).max() + np.abs(wrench).max()) / size
        np.testing.assert_allclose(rows @ F.ravel() - b, expected, atol=1e-12 * scale)
    one, b_one = contacts.balance_rows(placements[0], wrench)
    np.testing.assert_allclose(one, A[0])
    np.testing.assert_array_equal(b_one, b)
    assert contacts.torque_about_reference(wrench) == pytest.approx(wrench[2] - o.cross2(centre, wrench[:2]))


@pytest.mark.parametrize(("name", "vertices", "edges", "mu"), CASES, ids=IDS)
def test_primitive_wrenches_are_the_oracles(name, vertices, edges, mu, rng):
    contacts = contacts_of(vertices, edges, mu)
    centroid = o.polygon_centroid(vertices)
    _, size = reference_point_and_size(vertices)
    placements = random_placements(vertices, edges, rng, 4)
    W = contacts.primitive_wrenches(placements)
    assert W.shape == (4, 3, 2 * len(edges))
    for l, got in zip(placements, W, strict=True):
        expected = o.primitive_wrenches_ref(vertices, edges, l, mu, center=centroid, rho=size)
        np.testing.assert_allclose(got, expected, atol=1e-12 * (1 + np.abs(expected).max()))
    single = contacts.primitive_wrenches(placements[0], torque_scale=2.5)
    expected = o.primitive_wrenches_ref(vertices, edges, placements[0], mu, center=centroid, rho=2.5)
    assert single.shape == (3, 2 * len(edges))
    np.testing.assert_allclose(single, expected, atol=1e-12 * (1 + np.abs(expected).max()))
    np.testing.assert_allclose(gr.primitive_wrenches(gr.Polygon(vertices), edges, placements, mu), W, rtol=0, atol=0)


@pytest.mark.parametrize(("name", "vertices", "edges", "mu"), CASES, ids=IDS)
def test_moment_hyperplanes_are_the_oracles(name, vertices, edges, mu):
    contacts = contacts_of(vertices, edges, mu)
    H = o.brute_force_span_vectors(o.force_matrix_E1(vertices, edges, mu))
    A, b = contacts.moment_hyperplanes(H)
    A_ref, b_ref = o.hyperplanes_from_span(vertices, edges, mu, H)
    assert A.shape == (len(edges), H.shape[1]) and b.shape == (H.shape[1],)
    np.testing.assert_allclose(A, A_ref, atol=1e-12)
    np.testing.assert_allclose(b, b_ref, atol=1e-9 * (1 + np.abs(np.asarray(vertices)).max()))


def test_contacts_are_validated(paper):
    with pytest.raises(gr.InvalidInput, match="different edge"):
        paper.contacts((1, 1), 0.5)
    with pytest.raises(gr.InvalidInput, match="out of range"):
        paper.contacts((1, 4), 0.5)
    with pytest.raises(gr.InvalidInput, match="mu"):
        paper.contacts((1, 3), -0.5)
    assert paper.contacts([3, 1], 1).edges == (3, 1)  # finger order is kept
