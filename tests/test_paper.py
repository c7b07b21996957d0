"""The paper's Section 6, number by number (graspregion/paper.py and where the paper differs).

Each expected value is derived here in closed form (exact arithmetic with sqrt(5), the geometry
of the quadrilateral), not copied from the paper, and the paper's printed value is compared with
it at the paper's printing precision. Where the paper is wrong, the test encodes the truth and
says why; the README's "Where the paper differs" lists the same points.
"""

import itertools

import numpy as np
import oracles as o
import pytest
from helpers import case_analysis, column_sets_equal

import graspregion as gr
from graspregion.paper import PAPER_MU, PAPER_VERTICES, paper_polygon

S5 = np.sqrt(5.0)
MU = 0.5


def columns_as_set(matrix, digits=9):
    return sorted(tuple(np.round(c, digits)) for c in np.asarray(matrix).T)


def unit_columns(matrix):
    matrix = np.asarray(matrix, dtype=float)
    return matrix / np.linalg.norm(matrix, axis=0)


# ------------------------------------------------------------------------------ geometry
def test_edges_match_section_6(paper):
    np.testing.assert_allclose(
        paper.edge_directions, [[0, -1], [1, 0], [-1 / np.sqrt(2), 1 / np.sqrt(2)], [-1, 0]], atol=1e-15
    )
    np.testing.assert_allclose(paper.edge_lengths, [5, 11, 5 * np.sqrt(2), 6])
    # Printed: L3 = 7.071; t3 = (-0.707, 0.707).
    assert round(paper.edge_lengths[2], 3) == 7.071
    np.testing.assert_allclose(
        paper.inward_normals, [[1, 0], [0, 1], [-1 / np.sqrt(2), -1 / np.sqrt(2)], [0, -1]], atol=1e-15
    )


def test_friction_edges_match_section_6(paper):
    """e_i1 = normalize(n_i + mu t_i), e_i2 = normalize(n_i - mu t_i) reproduces every printed e."""
    printed = {
        (0, 0): (0.894, -0.447),
        (0, 1): (0.894, 0.447),
        (1, 0): (0.447, 0.894),
        (1, 1): (-0.447, 0.894),
        (2, 0): (-0.949, -0.316),
        (2, 1): (-0.316, -0.949),
        (3, 0): (-0.447, -0.894),
        (3, 1): (0.447, -0.894),
    }
    cones = paper.friction_edges(MU)
    for (i, c), value in printed.items():
        np.testing.assert_allclose(np.round(cones[i, c], 3), value, atol=1e-12)
    # Exact: edge 2 (paper edge 2) has e = (+-1, 2)/sqrt(5).
    np.testing.assert_allclose(cones[1], [[1 / S5, 2 / S5], [-1 / S5, 2 / S5]], atol=1e-15)


# ------------------------------------------------------------------------------ screening
def test_two_finger_candidates_include_edges_2_3_which_the_paper_misses(paper):
    """The paper (Section 6.1.1) lists only 1-3 and 2-4. Edges 2-3 (ours 1, 2) also balance.

    Edge 1 (y = 2) and edge 2 (from (13, 2) to (8, 7)) meet at 45 degrees. A pinch across that
    corner along a line at 22.5 degrees from each inward normal is inside both friction cones
    (friction angle atan(0.5) = 26.57 degrees), so force screening must accept the pair: shown
    here with explicit forces, by hand, without an LP.
    """
    p = np.array([12.0, 2.0])  # on edge 1, l = 10
    q = np.array([13.0, 2.0]) + 1.0 * np.array([-1, 1]) / np.sqrt(2)  # on edge 2, l = 1
    f_p = (q - p) / np.linalg.norm(q - p)  # finger on edge 1 pushes towards the other finger
    f_q = -f_p
    for force, normal in ((f_p, paper.inward_normals[1]), (f_q, paper.inward_normals[2])):
        angle = np.degrees(np.arccos(force @ normal))
        assert angle == pytest.approx(22.5, abs=1e-9)
        assert angle < np.degrees(np.arctan(MU))
    torque = p[0] * f_p[1] - p[1] * f_p[0] + q[0] * f_q[1] - q[1] * f_q[0]
    assert abs(torque) < 1e-12

    assert gr.screen(paper, 2, MU) == [(0, 2), (1, 2), (1, 3)]
    region = gr.analyze(paper, 2, MU).candidate((1, 2)).region
    assert region.contains([10.0, 1.0])
    assert region.volume > 2.0


def test_three_finger_candidates_are_all_four(paper):
    assert gr.screen(paper, 3, MU) == list(itertools.combinations(range(4), 3))


def test_rejected_pairs_cannot_balance(paper):
    """1-2, 1-4, 3-4 (ours 0-1, 0-3, 2-3): inward normals 90, 90, 135 degrees from opposite,
    more than 2 x 26.57 degrees, so no two cone directions can be antipodal."""
    analysis = gr.analyze(paper, 2, MU)
    assert analysis.rejected == [(0, 1), (0, 3), (2, 3)]
    normals = paper.inward_normals
    for i, j in analysis.rejected:
        gap = np.degrees(np.arccos(np.clip(-normals[i] @ normals[j], -1, 1)))
        assert gap > 2 * np.degrees(np.arctan(MU))


# ------------------------------------------------------------------------------ span vectors
def test_span_vectors_eq_27(paper):
    H = gr.analyze(paper, 2, MU).candidate((1, 3)).span_vectors
    np.testing.assert_allclose(H, [[0, 1], [1, 0], [0, 1], [1, 0]], atol=1e-12)


def test_span_vectors_eq_29_up_to_the_papers_scaling(paper):
    """Eq. 29's 4th column (1.333, 0, 0, 1.667, 1, 0) has largest entry 1.667; the same ray
    scaled to a largest entry of 1 is (0.8, 0, 0, 1, 0.6, 0). Exactly: 0.8 e11 + e22 + 0.6 e41 = 0."""
    H = gr.analyze(paper, 3, MU).candidate((0, 1, 3)).span_vectors
    printed = np.array(
        [
            [0.000, 0.000, 0.000, 1.333],
            [0.000, 0.000, 0.800, 0.000],
            [0.000, 1.000, 0.000, 0.000],
            [1.000, 0.000, 0.600, 1.667],
            [0.000, 1.000, 1.000, 1.000],
            [1.000, 0.000, 0.000, 0.000],
        ]
    )
    exact = np.array(
        [
            [0, 0, 0, 0.8],
            [0, 0, 0.8, 0],
            [0, 1, 0, 0],
            [1, 0, 0.6, 1],
            [0, 1, 1, 0.6],
            [1, 0, 0, 0],
        ]
    )
    np.testing.assert_allclose(H, exact, atol=1e-12)
    np.testing.assert_allclose(printed / printed.max(axis=0), exact, atol=1e-3)
    assert printed[:, 3].max() == pytest.approx(1.667)  # the paper does not scale to max 1


# ------------------------------------------------------------------------------ hyperplanes
# Exact hyperplanes for edges 0,1,3 (paper 1-2-4), in units of 1/sqrt(5); coefficients of l1, l2, l4.
EXACT_124 = [
    ((0.0, 2.0, 2.0), -17.0),  # eq. 36: h1 = e22 + e42
    ((0.0, 2.0, 2.0), -7.0),  # eq. 37: h2 = e21 + e41
    ((1.6, 1.2, 2.0), -15.0),  # eq. 38: h3 = 0.8 e12 + 0.6 e22 + e41
    ((1.6, 2.0, 1.2), -12.2),  # eq. 39: h4 = 0.8 e11 + e22 + 0.6 e41
]


def test_hyperplanes_eq_33_34(paper):
    region = gr.analyze(paper, 2, MU).candidate((1, 3)).region
    np.testing.assert_allclose(region.moment_A, np.array([[2.0, 2.0], [2.0, 2.0]]) / S5, atol=1e-12)
    np.testing.assert_allclose(region.moment_b, np.array([-17.0, -7.0]) / S5, atol=1e-12)
    # Printed: 0.894 l2 + 0.894 l4 = 7.602 and = 3.130. 17/sqrt(5) = 7.6026: the paper truncates.
    assert abs(-region.moment_b[0] - 7.602) < 1e-3 and abs(-region.moment_b[1] - 3.130) < 1e-3


def test_hyperplanes_eq_36_to_39(paper):
    region = gr.analyze(paper, 3, MU).candidate((0, 1, 3)).region
    for j, (a, b) in enumerate(EXACT_124):
        np.testing.assert_allclose(region.moment_A[:, j], np.array(a) / S5, atol=1e-12)
        assert region.moment_b[j] == pytest.approx(b / S5, abs=1e-12)
    printed = [
        ((0.0, 0.894, 0.894), -7.602),
        ((0.0, 0.894, 0.894), -3.130),
        ((0.716, 0.537, 0.894), -6.708),
        ((1.192, 1.491, 0.894), -9.091),
    ]
    for j, (a, b) in enumerate(printed[:3]):  # h1..h3 are printed at our scale
        np.testing.assert_allclose(region.moment_A[:, j], a, atol=1e-3)
        assert abs(region.moment_b[j] - b) < 1e-3
    # Eq. 39 is h4 at the paper's scale 5/3: coefficients 1.192, 1.491, 0.894 are right, but the
    # constant is (5/3)(12.2/sqrt(5)) = 9.0933, not the printed 9.091.
    a4, b4 = np.array(EXACT_124[3][0]) / S5 * 5 / 3, EXACT_124[3][1] / S5 * 5 / 3
    np.testing.assert_allclose(a4, printed[3][0], atol=1e-3)
    assert -b4 == pytest.approx(9.0933, abs=1e-4)
    assert abs(-b4 - 9.091) > 2e-3


def test_hyperplanes_are_the_moment_of_each_span_vector(paper):
    """g_j(l) is the torque about the origin of span vector j's forces at l (eq. 3, 13)."""
    candidate = gr.analyze(paper, 3, MU).candidate((0, 1, 3))
    cones = paper.friction_edges(MU)[[0, 1, 3]]
    rng = np.random.default_rng(1)
    for _ in range(20):
        l = rng.uniform(0, candidate.region.lengths)
        points = paper.contact_points(candidate.edges, l)
        for j, h in enumerate(candidate.span_vectors.T):
            forces = h.reshape(3, 2, 1) * cones
            forces = forces.sum(axis=1)
            torque = np.sum(points[:, 0] * forces[:, 1] - points[:, 1] * forces[:, 0])
            assert candidate.region.moment_A[:, j] @ l + candidate.region.moment_b[j] == pytest.approx(
                torque, abs=1e-12
            )


# ------------------------------------------------------------------------------ regions
def test_two_finger_region_eq_35(paper):
    """Edges 2-4 (ours 1, 3): the band 3.5 <= l2 + l4 <= 8.5 in the box [0, 11] x [0, 6]."""
    region = gr.analyze(paper, 2, MU).candidate((1, 3)).region
    (piece,) = region.pieces
    expected = [(8.5, 0.0), (2.5, 6.0), (0.0, 6.0), (0.0, 3.5), (3.5, 0.0)]
    assert columns_as_set(piece.vertices.T, 9) == columns_as_set(np.array(expected).T, 9)
    # {l2 + l4 <= 8.5} in the box is a trapezoid of area (8.5 + 2.5) / 2 * 6; remove the triangle
    # {l2 + l4 < 3.5} of area 3.5^2 / 2.
    assert region.volume == pytest.approx((8.5 + 2.5) / 2 * 6 - 3.5**2 / 2, abs=1e-9)
    assert region.fill_fraction == pytest.approx(26.875 / 66, abs=1e-12)


def pieces_by_label(paper):
    region = gr.analyze(paper, 3, MU).candidate((0, 1, 3)).region
    return region, {p.label: p for p in region.pieces}


def test_v12_1_is_empty_eq_40(paper):
    _, pieces = pieces_by_label(paper)
    assert "V_12^1" not in pieces  # {l2 + l4 >= 8.5} and {l2 + l4 <= 3.5}


def test_v12_2_has_ten_vertices_eq_41(paper):
    """The paper's eq. 41 says beta_1..beta_8, but V_12^2 = {3.5 <= l2 + l4 <= 8.5} x [0, 5] is a
    prism over the pentagon of eq. 35: 10 vertices. Read row-interleaved (rows 1, 4 are l1; 2, 5
    are l2; 3, 6 are l4), the garbled 6 x 5 matrix holds exactly these 10."""
    _, pieces = pieces_by_label(paper)
    pentagon = [(8.5, 0.0), (2.5, 6.0), (0.0, 6.0), (0.0, 3.5), (3.5, 0.0)]
    expected = [(l1, l2, l4) for l1 in (0.0, 5.0) for l2, l4 in pentagon]
    garbled = np.array(
        [
            [0.000, 5.000, 0.000, 5.000, 0.000],
            [3.500, 3.500, 0.000, 0.000, 8.500],
            [0.000, 0.000, 3.500, 3.500, 0.000],
            [5.000, 0.000, 5.000, 0.000, 5.000],
            [8.500, 2.500, 2.500, 0.000, 0.000],
            [0.000, 6.000, 6.000, 6.000, 6.000],
        ]
    )
    degarbled = np.vstack([np.concatenate([garbled[k], garbled[k + 3]]) for k in range(3)])
    assert columns_as_set(degarbled, 6) == columns_as_set(np.array(expected).T, 6)
    assert columns_as_set(pieces["V_12^2"].vertices.T, 9) == columns_as_set(np.array(expected).T, 9)


def test_v34_1_eq_42(paper):
    _, pieces = pieces_by_label(paper)
    expected = np.array([[0.0, 2.5, 6.0], [5.0, 0.0, 3.5], [3.125, 0.0, 6.0], [1.875, 0.0, 6.0]])
    for vertex in expected:  # each is where g3 or g4 (exact forms above) vanish on box faces
        g3 = np.dot(EXACT_124[2][0], vertex) + EXACT_124[2][1]
        g4 = np.dot(EXACT_124[3][0], vertex) + EXACT_124[3][1]
        assert g3 >= -1e-12 and g4 <= 1e-12
    assert columns_as_set(pieces["V_34^1"].vertices.T, 9) == columns_as_set(expected.T, 9)


# The 8 vertices of V_34^2 in exact form; the paper prints 6.098 and 2.099 for 6.1 and 2.1 because
# of the constant 9.091 in eq. 39 (true: 9.0933): g4 = 0 at l1 = l4 = 0 gives l2 = 12.2 / 2.
V34_2 = np.array(
    [
        [0.0, 2.5, 6.0],
        [5.0, 0.0, 3.5],
        [1.125, 11.0, 0.0],
        [0.0, 6.1, 0.0],
        [5.0, 2.1, 0.0],
        [5.0, 7.0 / 1.2, 0.0],
        [0.0, 11.0, 0.9],
        [0.0, 11.0, 0.0],
    ]
)


def test_v34_2_eq_43_degarbled(paper):
    """Eq. 43's 6 x 4 matrix is two 3 x 4 blocks (rows 1-3, rows 4-6) side by side: 8 vertices."""
    _, pieces = pieces_by_label(paper)
    garbled = np.array(
        [
            [0.000, 5.000, 1.125, 0.000],
            [2.500, 0.000, 11.000, 6.098],
            [6.000, 3.500, 0.000, 0.000],
            [5.000, 5.000, 0.000, 0.000],
            [2.099, 5.833, 11.000, 11.000],
            [0.000, 0.000, 0.900, 0.000],
        ]
    )
    degarbled = np.hstack([garbled[:3], garbled[3:]])
    assert columns_as_set(degarbled, 1) == columns_as_set(V34_2.T, 1)
    assert np.abs(np.sort(degarbled.ravel()) - np.sort(V34_2.T.ravel())).max() == pytest.approx(0.002, abs=1e-9)
    assert columns_as_set(pieces["V_34^2"].vertices.T, 9) == columns_as_set(V34_2.T, 9)


def test_l_a_eq_45_and_l_b_eq_47(paper):
    """l_a is the mean of V_34^2's 8 vertices: (2.016, 6.192, 1.300); the paper prints l2 = 6.191
    because it averages its rounded 6.098 and 2.099. l_b = (1, 8, 5) has every g_j > 0."""
    region, _ = pieces_by_label(paper)
    l_a = V34_2.mean(axis=0)
    np.testing.assert_allclose(l_a, [2.015625, 49.5333333333 / 8, 1.3], atol=1e-9)
    assert abs(l_a[1] - 6.191) > 5e-4 and round(l_a[1], 3) == 6.192
    assert region.contains(l_a)
    l_b = np.array([1.0, 8.0, 5.0])
    assert all(np.dot(a, l_b) + b > 0 for a, b in EXACT_124)
    assert not region.contains(l_b)


def test_force_cone_eq_46(paper):
    """The 4 columns of eq. 46 are the force cone's extreme rays at l_a, at other scales.

    Each printed column is checked for equilibrium by hand (sum of forces, torque about the
    origin) and compared with ours as a direction.
    """
    l_a = V34_2.mean(axis=0)
    printed = np.array(
        [
            [0.967, 0.290, 3.272, 0.000],
            [0.232, -0.145, 1.636, 0.000],
            [-0.425, -0.629, -0.780, -0.334],
            [0.851, 1.257, 3.349, 1.120],
            [-0.541, 0.338, -2.492, 0.334],
            [-1.083, -1.112, -4.985, -1.120],
        ]
    )
    points = paper.contact_points((0, 1, 3), l_a)
    for column in printed.T:
        forces = column.reshape(3, 2)
        assert np.abs(forces.sum(axis=0)).max() < 5e-3 * np.abs(forces).max()
        torque = np.sum(points[:, 0] * forces[:, 1] - points[:, 1] * forces[:, 0])
        assert abs(torque) < 1e-2 * np.abs(forces).max() * 10
    cone = gr.force_cone(paper, (0, 1, 3), l_a, MU)
    assert cone.shape == (6, 4)
    assert columns_as_set(unit_columns(cone), 2) == columns_as_set(unit_columns(printed), 2)


# ------------------------------------------------------------------------------ graspregion.paper
def test_the_paper_module():
    polygon = paper_polygon()
    assert PAPER_VERTICES == tuple(map(tuple, o.PAPER_VERTICES)) and PAPER_MU == 0.5
    np.testing.assert_array_equal(polygon.vertices, PAPER_VERTICES)
    assert polygon.is_counterclockwise and polygon.area == pytest.approx(42.5)


# ------------------------------------------------------------------------------ against the oracles
def test_paper_two_finger_candidates_include_the_wedge():
    """The paper lists only its edges 1-3 and 2-4; edges 2-3 (ours (1,2)) also pass."""
    an = case_analysis("paper-mu0.5-n2")
    assert [tuple(c.edges) for c in an.candidates] == [(0, 2), (1, 2), (1, 3)]
    reg = {tuple(c.edges): c.region for c in an.candidates}[(1, 2)]
    assert reg.contains(np.array([7.0, 4.0]))
    assert reg.volume == pytest.approx(25 / (6 * np.sqrt(2)), rel=1e-9)


def test_paper_three_finger_span_vectors_and_points():
    c = {tuple(x.edges): x for x in case_analysis("paper-mu0.5-n3").candidates}[(0, 1, 3)]
    exact = np.array([[0, 0, 0, 1, 0, 1], [0, 0, 1, 0, 1, 0], [0, 0.8, 0, 0.6, 1, 0], [0.8, 0, 0, 1, 0.6, 0]], float).T
    assert column_sets_equal(c.span_vectors, exact, 1e-9)
    assert not c.region.contains(np.array([1.0, 8.0, 5.0]))  # l_b, eq. (47)
    assert c.region.contains(np.array([2.016, 6.191, 1.300]))  # l_a, eq. (45)
