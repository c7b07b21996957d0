"""Step 2, span vectors of the force cone (graspregion/cone.py), against brute force over supports."""

import itertools

import numpy as np
import oracles as o
import pytest
from helpers import ORACLE_CASE_IDS, ORACLE_CASES, case_analysis, case_oracle, column_sets_equal, random_polygon
from oracles import whole as w

import graspregion as gr
from graspregion.cone import cone_edges_in_play, span_vector_supports, span_vectors


@pytest.mark.parametrize("case", ORACLE_CASE_IDS)
def test_span_vectors_equal_brute_force(case):
    V, mu, n = ORACLE_CASES[case]
    for c in case_analysis(case).candidates:
        H = np.asarray(c.span_vectors, dtype=float)
        Hb = case_oracle(case, tuple(c.edges))[0]
        assert H.ndim == 2 and H.shape[0] == 2 * n
        assert H.min() >= -1e-12
        np.testing.assert_allclose(H.max(axis=0), 1.0, atol=1e-12)
        E1 = o.force_matrix_E1(V, tuple(c.edges), mu)
        np.testing.assert_allclose(E1 @ H, 0.0, atol=1e-9)
        if H.shape[1] > 1:  # no duplicate columns
            d = np.max(np.abs(H[:, :, None] - H[:, None, :]), axis=0)
            assert d[np.triu_indices(H.shape[1], 1)].min() > 1e-9
        assert column_sets_equal(H, Hb, 1e-9), (c.edges, H.round(4), Hb.round(4))


def test_span_vectors_of_a_combination_that_cannot_balance_are_none(paper):
    E1 = paper.contacts((0, 1), 0.5).friction_matrix  # rejected by screening
    assert span_vectors(E1).shape == (4, 0)
    assert o.brute_force_span_vectors(E1).shape == (4, 0)


def test_span_vectors_are_in_lexicographic_order(paper):
    H = span_vectors(paper.contacts((0, 1, 3), 0.5).friction_matrix)
    keys = [tuple(np.round(column, 12)) for column in H.T]
    assert keys == sorted(keys)


def test_frictionless_rectangle_keeps_every_ray_of_coinciding_cone_edges():
    """With mu = 0 each finger's two cone edges coincide, so span vectors come in groups equal but
    for which of the two carries the force: none of them is dropped as a duplicate. Four fingers,
    one on each side of a 3 x 2 rectangle: each side pairs with the opposite one, 2 x 2 ways each."""
    V = w.rectangle(3.0, 2.0)
    contacts = gr.Polygon(V).contacts((0, 1, 2, 3), 0.0)
    H = span_vectors(contacts.friction_matrix)
    brute = o.brute_force_span_vectors(o.force_matrix_E1(V, (0, 1, 2, 3), 0.0))
    assert H.shape == brute.shape == (8, 8)
    assert column_sets_equal(H, brute, 1e-12)
    for column in H.T:  # k_a = k_b = 1 on one cone edge of each of two opposite sides
        a, c = np.flatnonzero(column)
        assert column[a] == column[c] == 1.0 and (c // 2 - a // 2) == 2


def test_span_vector_supports_are_span_vectors_in_support_order(paper):
    """span_vector_supports builds each candidate's span vectors, in the order of their supports
    (pairs, then triples, each in combination order), with the values of span_vectors."""
    combos = [(0, 1, 3), (0, 2, 3), (1, 2, 3)]
    directions = np.stack([paper.contacts(edges, 0.5).friction_matrix.T for edges in combos])
    supports = span_vector_supports(directions)
    for k, edges in enumerate(combos):
        J = supports.J[k]
        H = np.zeros((6, J))
        for t in range(3):
            np.add.at(H, (supports.directions[t, k, :J], np.arange(J)), supports.entries[t, k, :J])
        assert not supports.entries[:, k, J:].any()
        want = span_vectors(paper.contacts(edges, 0.5).friction_matrix)
        assert column_sets_equal(H, want, 0.0)
        assert column_sets_equal(H, o.brute_force_span_vectors(o.force_matrix_E1(o.PAPER_VERTICES, edges, 0.5)), 1e-9)
        sizes = np.count_nonzero(H, axis=0)
        supports_of = [tuple(np.flatnonzero(column)) for column in H.T]
        assert list(sizes) == sorted(sizes) and supports_of == sorted(supports_of, key=lambda s: (len(s), s))


@pytest.mark.parametrize("mu", [0.0, 0.2, 1.0])
def test_cone_edges_in_play_against_the_brute_force_rays(mu):
    """cone_edges_in_play says, per candidate, that every friction-cone edge carries some extreme
    ray: against the brute-force oracle's rays (a vertex enumeration on the oracle's own E1, not
    the supports), on every 3-finger combination of a random polygon."""
    vertices = random_polygon(np.random.default_rng(5), 7, convex=True)
    polygon = gr.Polygon(vertices)
    combos = list(itertools.combinations(range(7), 3))
    directions = np.stack([polygon.contacts(edges, mu).friction_matrix.T for edges in combos])
    got = cone_edges_in_play(span_vector_supports(directions), 6)
    want = []
    for edges in combos:
        rays = o.brute_force_span_vectors(o.force_matrix_E1(vertices, edges, mu))
        want.append(rays.shape[1] > 0 and bool(np.all(rays.max(axis=1) > 1e-9)))
    assert got.tolist() == want
    assert any(want) and (mu == 0.0 or not all(want))


def test_cone_edges_in_play_on_random_direction_sets():
    """Random sets of 6 unit directions, some clustered, some frictionless with a finger that
    cannot take part: cone_edges_in_play against the brute-force rays, all three outcomes (no
    rays, some directions idle, every direction in play) present."""
    rng = np.random.default_rng(6)
    angles = rng.uniform(0.0, 2 * np.pi, (300, 6))
    angles[::3, 2:] = rng.uniform(0.0, 0.6, (100, 4))  # four directions within 0.6 rad
    # Frictionless: two facing fingers balance, a third on a perpendicular edge cannot take part.
    turn = rng.uniform(0.0, 2 * np.pi, (20, 1))
    angles[1:40:2] = turn + np.array([0.0, 0.0, np.pi, np.pi, np.pi / 2, np.pi / 2])
    directions = np.stack([np.cos(angles), np.sin(angles)], axis=2)
    got = cone_edges_in_play(span_vector_supports(directions), 6)
    outcomes = []
    for k in range(len(angles)):
        rays = o.brute_force_span_vectors(directions[k].T)
        outcomes.append("none" if rays.shape[1] == 0 else "all" if np.all(rays.max(axis=1) > 1e-9) else "some")
        assert got[k] == (outcomes[-1] == "all"), k
    assert {"none", "some", "all"} <= set(outcomes)
