"""Step 3, boundary hyperplanes (graspregion/hyperplanes.py): the moments of the span vectors' forces."""

import numpy as np
import oracles as o
import pytest
from helpers import ORACLE_CASE_IDS, ORACLE_CASES, case_analysis, case_oracle, column_sets_equal, random_polygon
from oracles import whole as w

import graspregion as gr
from graspregion.cone import span_vectors
from graspregion.contact import contact_batch
from graspregion.hyperplanes import boundary_hyperplanes, boundary_hyperplanes_batch


@pytest.mark.parametrize("case", ORACLE_CASE_IDS)
def test_region_hyperplanes_are_moments_of_span_vectors(case):
    V, mu, n = ORACLE_CASES[case]
    for c in case_analysis(case).candidates:
        E = tuple(c.edges)
        H = np.asarray(c.span_vectors, dtype=float)
        A, b = np.asarray(c.region.moment_A, float), np.asarray(c.region.moment_b, float)
        assert A.shape == (n, H.shape[1]) and b.shape == (H.shape[1],)
        Am, bm = o.hyperplanes_from_span(V, E, mu, H)
        np.testing.assert_allclose(np.asarray(c.region.lengths, float), case_oracle(case, E)[3], rtol=1e-12)
        for j in range(H.shape[1]):
            theirs = np.append(A[:, j], b[j])
            mine = np.append(Am[:, j], bm[j])
            scale = theirs @ mine / (mine @ mine)
            assert scale > 0
            np.testing.assert_allclose(theirs, scale * mine, atol=1e-9 * np.abs(theirs).max())


def test_one_formula_for_the_hyperplanes(paper):
    """boundary_hyperplanes, the contact model's moment_hyperplanes, the candidate's and the region's agree."""
    candidate = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3))
    contacts = paper.contacts((0, 1, 3), 0.5)
    H = span_vectors(contacts.friction_matrix)
    A, b = boundary_hyperplanes(contacts, H)
    np.testing.assert_allclose(A, contacts.moment_hyperplanes(H)[0], atol=1e-12)
    np.testing.assert_allclose(b, contacts.moment_hyperplanes(H)[1], atol=1e-12)
    np.testing.assert_array_equal(candidate.hyperplanes[0], A)
    np.testing.assert_array_equal(candidate.hyperplanes[1], b)
    np.testing.assert_array_equal(candidate.region.moment_A, A)
    np.testing.assert_array_equal(candidate.region.moment_b, b)


def test_a_candidate_without_span_vectors_has_an_empty_region():
    """Tilted by 1e-8 with mu = 0, the bottom and top edges pass screening (margin 5e-9 <= SCREEN_TOL)
    but their normals are not antipodal within DIRECTION_TOL: no span vector, so no placement
    balances. Before the refactor the region was empty (volume 0, no pieces)."""
    polygon = gr.Polygon([(0, 0), (4, 0), (4, 2), (0, 2 + 4 * np.tan(1e-8))])
    candidate = gr.analyze(polygon, 2, 0.0).candidate((0, 2))
    assert candidate.span_vectors.shape == (4, 0)
    A, b = boundary_hyperplanes(candidate.contacts, candidate.span_vectors)
    assert A.shape == (2, 0) and b.shape == (0,)
    region = candidate.region
    assert region.volume == 0.0 and region.pieces == [] and not region.contains([1.0, 3.0])


def polygon_of(d, seed, convex=False):
    return random_polygon(np.random.default_rng(seed), d, convex=convex)


#: (vertices, fingers, mu): random polygons with 2 to 5 fingers, frictionless ones among them (each
#: cone's two edges coincide), and rectangles, whose parallel sides give antipodal pairs.
UNORDERED_CASES = {
    "star-9-n2": (polygon_of(9, 101), 2, 0.4),
    "convex-8-n3-mu0": (polygon_of(8, 102, convex=True), 3, 0.0),
    "star-8-n3": (polygon_of(8, 103), 3, 0.7),
    "star-7-n4": (polygon_of(7, 104), 4, 0.3),
    "star-6-n4-mu0": (polygon_of(6, 105), 4, 0.0),
    "convex-7-n5": (polygon_of(7, 106, convex=True), 5, 0.5),
    "star-6-n5-mu0": (polygon_of(6, 107), 5, 0.0),
    "rectangle-n2-mu0": (w.rectangle(4.0, 1.0), 2, 0.0),
    "rectangle-n3-mu0.2": (w.rectangle(4.0, 1.0), 3, 0.2),
    "rectangle-n4-mu0": (w.rectangle(3.0, 2.0), 4, 0.0),
    "rectangle-n4-mu0.5": (w.rectangle(3.0, 2.0), 4, 0.5),
}


@pytest.mark.parametrize("case", list(UNORDERED_CASES))
def test_the_unordered_batch_has_each_candidates_hyperplanes(case):
    """boundary_hyperplanes_batch(ordered=False) gives every candidate the span vectors of the
    brute-force oracle and, as sets of columns (h_j; A_j; b_j), those of span_vectors followed by
    boundary_hyperplanes, one candidate at a time: only their order differs."""
    V, n, mu = UNORDERED_CASES[case]
    polygon = gr.Polygon(V)
    combos = gr.screen(polygon, n, mu).array.astype(np.intp)
    assert len(combos) > 0
    fast = boundary_hyperplanes_batch(contact_batch(polygon, combos, mu), ordered=False)
    ordered = boundary_hyperplanes_batch(contact_batch(polygon, combos, mu))
    K, Jmax = fast.mask.shape
    assert fast.H.shape == (K, 2 * n, Jmax) and fast.A.shape == (K, n, Jmax) and fast.b.shape == (K, Jmax)
    np.testing.assert_array_equal(fast.J, ordered.J)
    np.testing.assert_array_equal(fast.mask, np.arange(Jmax) < fast.J[:, None])
    pairs = 0
    for k, edges in enumerate(combos.tolist()):
        J = int(fast.J[k])
        assert not fast.H[k, :, J:].any() and not fast.A[k, :, J:].any() and not fast.b[k, J:].any()
        contacts = polygon.contacts(edges, mu)
        H = span_vectors(contacts.friction_matrix)
        A, b = boundary_hyperplanes(contacts, H)
        assert H.shape[1] == J
        assert column_sets_equal(fast.H[k, :, :J], o.brute_force_span_vectors(o.force_matrix_E1(V, edges, mu)), 1e-9)
        assert column_sets_equal(fast.H[k, :, :J], H, 0.0), edges  # the same values
        got = np.vstack([fast.H[k, :, :J], fast.A[k, :, :J], fast.b[k, :J] / polygon.size])
        want = np.vstack([H, A, b / polygon.size])
        assert column_sets_equal(got, want, 1e-12), (edges, got.round(6), want.round(6))
        pairs += int(np.count_nonzero(np.count_nonzero(H, axis=0) == 2))
    if case.startswith("rectangle"):
        assert pairs > 0  # antipodal pairs were among the span vectors compared


# ------------------------------------------------------------------------------ deprecated names
def test_deprecated_boundary_hyperplanes_signature(paper):
    contacts = paper.contacts((0, 1, 3), 0.5)
    H = span_vectors(contacts.friction_matrix)
    new = boundary_hyperplanes(contacts, H)
    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match=r"boundary_hyperplanes\(polygon, edges, mu, H\) is deprecated"
    ):
        old = boundary_hyperplanes(paper, (0, 1, 3), 0.5, H)
    np.testing.assert_array_equal(old[0], new[0])
    np.testing.assert_array_equal(old[1], new[1])


def test_deprecated_finger_forces(paper, rng):
    from graspregion.hyperplanes import finger_forces

    k = rng.uniform(0, 1, 6)
    with pytest.warns(gr.GraspRegionDeprecationWarning, match="finger_forces is deprecated"):
        old = finger_forces(paper, (0, 1, 3), 0.5, k)
    np.testing.assert_array_equal(old, paper.contacts((0, 1, 3), 0.5).forces(k))
