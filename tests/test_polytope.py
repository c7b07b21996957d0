"""Convex polytopes from half-spaces (graspregion/polytope.py): both reductions, vertices, faces."""

import itertools
import warnings

import numpy as np
import oracles as o
import pytest

import graspregion as gr
from graspregion import polytope as polytope_module
from graspregion.polytope import REDUCTIONS, compute_polytope_vertices, polytope_from_halfspaces
from graspregion.tolerances import LENGTH_RTOL, VERTEX_RTOL


def point_set(points, digits=6):
    return sorted(tuple(np.round(p, digits) + 0.0) for p in np.asarray(points))


def box(lengths):
    n = len(lengths)
    return np.vstack([-np.eye(n), np.eye(n)]), np.concatenate([np.zeros(n), lengths])


def test_lower_dimensional_polytopes_keep_their_implicit_equalities():
    """A segment on the x-axis and a point, given by inequalities only."""
    segment = polytope_from_halfspaces(
        [[0, 1], [0, -1], [1, 0], [-1, 0], [1, 1]], [0, 0, 1, 0, 5], scale=1.0, reduction="enumerate"
    )
    assert segment.dim == 1
    assert point_set(segment.vertices) == [(0.0, 0.0), (1.0, 0.0)]
    assert len(segment.b_ub) == 4  # x + y <= 5 is never active
    assert segment.contains([0.5, 0.0]) and not segment.contains([0.5, 1e-3]) and not segment.contains([1.1, 0.0])
    point = polytope_from_halfspaces(
        [[0, -1], [1, 1], [-1, 1], [1, 0]], [0, 1, -1, 5], scale=1.0, reduction="enumerate"
    )
    assert point.dim == 0 and point_set(point.vertices) == [(1.0, 0.0)]
    grid = np.stack(np.meshgrid(np.linspace(0, 2, 21), np.linspace(-1, 1, 21)), -1).reshape(-1, 2)
    assert point_set(grid[point.contains(grid)]) == [(1.0, 0.0)]
    lp_point = polytope_from_halfspaces([[0, -1], [1, 1], [-1, 1], [1, 0]], [0, 1, -1, 5], scale=1.0, reduction="lp")
    np.testing.assert_array_equal(lp_point.contains(grid), point.contains(grid))


def test_empty_polytope_and_method_check():
    assert polytope_from_halfspaces([[1.0], [-1.0]], [0.0, -1.0], scale=1.0, reduction="enumerate") is None
    assert polytope_from_halfspaces([[1.0], [-1.0]], [0.0, -1.0], scale=1.0, reduction="lp") is None
    with pytest.raises(gr.InvalidInput):
        polytope_from_halfspaces([[1.0]], [1.0], scale=1.0, reduction="simplex")
    assert REDUCTIONS == ("lp", "enumerate")


def random_polytope(rng, n):
    """The box [0, 1]^n cut by a few random half-spaces through points of it."""
    box_A, box_b = box(np.ones(n))
    normals = rng.normal(size=(3, n))
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    through = rng.uniform(0.3, 0.7, (3, n))
    return np.vstack([box_A, normals]), np.concatenate([box_b, np.sum(normals * through, axis=1)])


@pytest.mark.parametrize("n", [2, 3])
def test_vertices_without_a_scale_match_the_oracle(n, rng):
    for _ in range(15):
        A, b = random_polytope(rng, n)
        for factor in (1e-3, 1.0, 1e3):  # no scale= needed: the tolerances follow the data
            vertices = compute_polytope_vertices(A, b * factor)
            reference = o.polytope_vertices_reference(A, b * factor)
            assert point_set(vertices / factor) == point_set(reference / factor)
        reduced = polytope_from_halfspaces(A, b)
        if reduced is None:
            assert len(compute_polytope_vertices(A, b)) == 0
            continue
        assert point_set(reduced.vertices) == point_set(compute_polytope_vertices(A, b))
    assert compute_polytope_vertices([[1.0, 0.0], [-1.0, 0.0]], [0.0, -1.0]).shape == (0, 2)
    with pytest.raises(gr.InvalidInput, match="finite"):
        compute_polytope_vertices([[1.0, np.nan]], [1.0])


def test_vertex_tolerance_is_passed_as_is():
    """``_vertices``' tolerance is the vertex tolerance itself (it used to be multiplied by 10)."""
    A = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0], [1.0, 1.0]])
    b = np.array([1.0, 1.0, 0.0, 0.0, 2.0 - 5e-9])  # the corner (1, 1) violates the last row by 5e-9
    kept = polytope_module._vertices(A, b, A, b, 1e-8)
    dropped = polytope_module._vertices(A, b, A, b, 1e-9)
    assert len(kept) == 4  # the corner is within 1e-8 of feasible: one vertex there
    assert len(dropped) == 5 and not np.any(np.all(dropped == 1.0, axis=1))  # cut off: two vertices instead


@pytest.mark.parametrize("reduction", REDUCTIONS)
def test_facets_and_outlines(reduction):
    cube = polytope_from_halfspaces(*box([1.0, 2.0, 3.0]), scale=3.0, reduction=reduction)
    faces = cube.facet_vertices()
    assert len(faces) == len(cube.A_ub) == 6
    for face, a, c in zip(faces, cube.A_ub, cube.b_ub, strict=True):
        assert len(face) == 4
        np.testing.assert_allclose(face @ a, c)
        # In order around the face: consecutive corners differ in one coordinate.
        for k in range(4):
            assert np.sum(~np.isclose(face[k], face[(k + 1) % 4])) == 1
    square = polytope_from_halfspaces(*box([2.0, 1.0]), scale=2.0, reduction=reduction)
    assert all(len(edge) == 2 for edge in square.facet_vertices())
    ring = square.outline()
    assert point_set(ring) == point_set([(0, 0), (2, 0), (2, 1), (0, 1)])
    x, y = ring[:, 0], ring[:, 1]
    assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) == pytest.approx(2.0)  # counter-clockwise
    # A square face of the cube as a polytope of its own (x = 1): 2-dimensional in 3-D.
    A, b = box([1.0, 2.0, 3.0])
    face = polytope_from_halfspaces(
        np.vstack([A, [[-1.0, 0.0, 0.0]]]), np.append(b, -1.0), scale=3.0, reduction=reduction
    )
    assert face.dim == 2 and face.ambient_dimension == 3 and face.volume == 0.0
    outline = face.outline()
    assert point_set(outline) == point_set([(1, 0, 0), (1, 2, 0), (1, 2, 3), (1, 0, 3)])
    for k in range(4):
        assert np.sum(~np.isclose(outline[k], outline[(k + 1) % 4])) == 1
    with pytest.raises(gr.InvalidInput, match="full-dimensional"):
        face.facet_vertices()
    with pytest.raises(gr.InvalidInput, match="2-dimensional"):
        cube.outline()


def test_membership_uses_every_defining_inequality():
    A, b = random_polytope(np.random.default_rng(4), 3)
    polytope = polytope_from_halfspaces(A, b, scale=1.0)
    assert polytope.tol == LENGTH_RTOL * polytope.scale
    assert len(polytope.defining_b_ub) == len(b) >= len(polytope.b_ub)
    np.testing.assert_allclose(np.linalg.norm(polytope.defining_A_ub, axis=1), 1.0)
    points = np.random.default_rng(5).uniform(-0.1, 1.1, (2000, 3))
    expected = np.all(points @ polytope.defining_A_ub.T <= polytope.defining_b_ub + polytope.tol, axis=1)
    np.testing.assert_array_equal(polytope.contains(points), expected)
    exact = np.all(points @ A.T <= b, axis=1)
    assert np.all(polytope.contains(points)[exact])
    assert polytope.dim == 3 and polytope.volume > 0
    assert VERTEX_RTOL == 10 * LENGTH_RTOL


# ------------------------------------------------------------------------------ deprecated names
def test_deprecated_A_and_b_properties():
    polytope = polytope_from_halfspaces(*box([1.0, 2.0]), scale=2.0)
    with pytest.warns(gr.GraspRegionDeprecationWarning, match="Polytope.A is deprecated; use Polytope.A_ub"):
        np.testing.assert_array_equal(polytope.A, polytope.A_ub)
    with pytest.warns(gr.GraspRegionDeprecationWarning, match="Polytope.b is deprecated; use Polytope.b_ub"):
        np.testing.assert_array_equal(polytope.b, polytope.b_ub)


def test_deprecated_method_and_solver_keywords():
    A, b = random_polytope(np.random.default_rng(6), 3)
    for old, new in (("lp", "lp"), ("enumerate", "enumerate")):
        expected = polytope_from_halfspaces(A, b, scale=1.0, reduction=new)
        with pytest.warns(gr.GraspRegionDeprecationWarning, match=r"polytope_from_halfspaces\(method=\.\.\.\)"):
            got = polytope_from_halfspaces(A, b, scale=1.0, method=old)
        assert point_set(got.vertices) == point_set(expected.vertices)
        np.testing.assert_array_equal(got.A_ub, expected.A_ub)
    expected = polytope_from_halfspaces(A, b, scale=1.0, lp_solver="highs")
    with pytest.warns(gr.GraspRegionDeprecationWarning, match=r"polytope_from_halfspaces\(solver=\.\.\.\)"):
        got = polytope_from_halfspaces(A, b, scale=1.0, solver="highs")
    assert point_set(got.vertices) == point_set(expected.vertices)


def test_deprecated_polytope_methods_name():
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        assert polytope_module.POLYTOPE_METHODS == REDUCTIONS
    assert any(issubclass(w.category, gr.GraspRegionDeprecationWarning) for w in record)


def test_every_subset_of_a_simplex():
    """Each n-subset of the simplex's rows meets in one point; only the feasible ones are vertices."""
    A = np.vstack([-np.eye(3), np.ones((1, 3))])
    b = np.array([0.0, 0.0, 0.0, 1.0])
    vertices = compute_polytope_vertices(A, b)
    assert point_set(vertices) == point_set(np.vstack([np.zeros(3), np.eye(3)]))
    assert len(list(itertools.combinations(range(4), 3))) == len(vertices)


def test_merging_near_points_matches_the_greedy_definition():
    """The windowed merge keeps exactly what the definition keeps: in lexicographic order, each
    point unless a kept point before it is within tol (infinity norm); checked by brute force."""
    from graspregion.polytope import _unique_points

    def brute_force(points, tol):
        kept = []
        for point in sorted(points.tolist()):
            if not any(max(abs(a - b) for a, b in zip(point, other, strict=True)) <= tol for other in kept):
                kept.append(point)
        return np.array(kept).reshape(-1, points.shape[1])

    rng = np.random.default_rng(7)
    for _ in range(200):
        count, dim = int(rng.integers(0, 50)), int(rng.integers(1, 5))
        base = rng.integers(0, 4, size=(count, dim)).astype(float)
        points = base + rng.normal(scale=rng.choice([0.0, 1e-10, 1e-3, 0.3]), size=base.shape)
        tol = float(rng.choice([1e-9, 1e-3, 0.5]))
        np.testing.assert_array_equal(_unique_points(points, tol), brute_force(points, tol))
