import numpy as np
import oracles as o
import pytest
from helpers import random_polygon

import graspregion as gr

SQUARE = [(0, 0), (1, 0), (1, 1), (0, 1)]


def test_counterclockwise_and_clockwise_give_the_same_physics():
    ccw = gr.Polygon(SQUARE)
    cw = gr.Polygon(SQUARE[::-1])
    assert ccw.is_counterclockwise and not cw.is_counterclockwise
    # Bottom edge of the ccw square is edge 0; in the cw list it runs (1,0) -> (0,0), edge 2.
    np.testing.assert_allclose(ccw.inward_normals[0], [0, 1])
    np.testing.assert_allclose(cw.inward_normals[2], [0, 1])
    # Every inward normal points into the square: the edge midpoint plus a small step is inside.
    for polygon in (ccw, cw):
        mid = (polygon.vertices + np.roll(polygon.vertices, -1, axis=0)) / 2
        probe = mid + 0.1 * polygon.inward_normals
        assert np.all((probe > 0) & (probe < 1))


def test_order_is_kept():
    vertices = [(3, 1), (0, 0), (1, -2)]
    polygon = gr.Polygon(vertices)
    np.testing.assert_array_equal(polygon.vertices, vertices)
    np.testing.assert_allclose(polygon.edge_starts[1], [0, 0])
    np.testing.assert_allclose(polygon.edge_directions[1], np.array([1, -2]) / np.sqrt(5))


def test_edge_geometry():
    polygon = gr.Polygon([(0, 0), (4, 0), (4, 3)])
    np.testing.assert_allclose(polygon.edge_lengths, [4, 3, 5])
    np.testing.assert_allclose(polygon.edge_directions[2], [-0.8, -0.6])
    np.testing.assert_allclose(polygon.inward_normals[2], [0.6, -0.8])
    assert polygon.area == pytest.approx(6.0)
    np.testing.assert_allclose(polygon.centroid, [8 / 3, 1.0])
    np.testing.assert_allclose(polygon.contact_points((0, 2), [1.0, 2.5]), [[1, 0], [2, 1.5]])


def test_friction_edges_are_unit_and_at_the_friction_angle():
    polygon = gr.Polygon([(0, 0), (4, 0), (4, 3), (1, 2)])
    for mu in (0.0, 0.3, 1.0, 7.5):
        cones = polygon.friction_edges(mu)
        np.testing.assert_allclose(np.linalg.norm(cones, axis=2), 1.0)
        cosines = np.einsum("icx,ix->ic", cones, polygon.inward_normals)
        np.testing.assert_allclose(cosines, 1 / np.sqrt(1 + mu**2))
        tangential = np.einsum("icx,ix->ic", cones, polygon.edge_directions)
        np.testing.assert_allclose(tangential[:, 0], mu / np.sqrt(1 + mu**2))
        np.testing.assert_allclose(tangential[:, 1], -mu / np.sqrt(1 + mu**2))


def test_nonconvex_simple_polygons_are_valid():
    arrow = gr.Polygon([(0, 0), (4, 2), (0, 4), (1, 2)])
    assert arrow.area == pytest.approx(6.0)
    comb = gr.Polygon([(0, 0), (5, 0), (5, 3), (4, 3), (4, 1), (3, 1), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)])
    assert comb.num_edges == 12


def test_collinear_consecutive_vertices_are_accepted():
    polygon = gr.Polygon([(0, 0), (1, 0), (2, 0), (2, 1), (0, 1)])
    np.testing.assert_allclose(polygon.edge_directions[0], polygon.edge_directions[1])
    assert polygon.area == pytest.approx(2.0)


def test_thin_sliver_is_accepted():
    polygon = gr.Polygon([(0, 0), (1, 0), (0.5, 1e-6)])
    assert polygon.area == pytest.approx(0.5e-6)


@pytest.mark.parametrize(
    ("vertices", "message"),
    [
        ([(0, 0), (1, 0)], "at least 3 vertices"),
        ([], "shape"),
        ([(0, 0, 0), (1, 0, 0), (0, 1, 0)], "shape (d, 2)"),
        ([(0, 0), (1, float("nan")), (0, 1)], "vertex 1 is not a finite number"),
        ([(0, 0), (1, float("inf")), (0, 1)], "vertex 1 is not a finite number"),
        ([(0, 0), ("a", 0), (0, 1)], "must be numbers, got 'a'"),
        ([(0, 0), (1, 0), (1, 0), (0, 1)], "edge 1 has zero length"),
        ([(0, 0), (1, 1), (2, 2)], "zero area"),
        ([(0, 0), (1, 0), (2, 0), (3, 0)], "zero area"),
        ([(0, 0), (1, 1), (1, 0), (0, 1)], "self-intersecting: edges 0 and 2"),
        ([(0, 0), (2, 0), (1, 0), (1, 1)], "overlap"),
        ([(0, 0), (4, 0), (4, 4), (2, 0), (0, 4)], "self-intersecting"),  # touches edge 0 at (2, 0)
    ],
)
def test_invalid_polygons_are_refused_with_a_message(vertices, message):
    with pytest.raises(gr.InvalidPolygon, match=None) as info:
        gr.Polygon(vertices)
    assert message in str(info.value)
    assert isinstance(info.value, gr.GraspRegionError) and isinstance(info.value, ValueError)


def test_self_intersection_found_in_a_large_star():
    rng = np.random.default_rng(3)
    star = random_polygon(rng, 3000, angles="sorted", min_gap=0.0, radii=(1, 2))
    gr.Polygon(star)  # star-shaped about the origin: simple
    swapped = star.copy()
    swapped[[10, 1500]] = swapped[[1500, 10]]
    with pytest.raises(gr.InvalidPolygon, match="self-intersecting"):
        gr.Polygon(swapped)


def test_validation_is_scale_invariant():
    base = np.array([(0, 0), (1, 0), (0.5, 1e-6)])
    for scale in (1e-3, 1.0, 1e3):
        assert gr.Polygon(base * scale).area == pytest.approx(0.5e-6 * scale**2)
        with pytest.raises(gr.InvalidPolygon):
            gr.Polygon(np.array([(0, 0), (1, 0), (2, 1e-12)]) * scale)


def test_arrays_are_read_only():
    polygon = gr.Polygon(SQUARE)
    with pytest.raises(ValueError):
        polygon.vertices[0, 0] = 5.0


@pytest.mark.parametrize("vertices", [o.PAPER_VERTICES, o.PAPER_CW_VERTICES, o.CONVEX_PENTAGON, o.NONCONVEX_HEXAGON])
def test_geometry_matches_the_oracle(vertices):
    polygon = gr.Polygon(vertices)
    starts, t, L, n = o.edge_geometry(vertices)
    np.testing.assert_array_equal(polygon.edge_starts, starts)
    np.testing.assert_allclose(polygon.edge_directions, t, atol=1e-15)
    np.testing.assert_allclose(polygon.edge_lengths, L, rtol=1e-15)
    np.testing.assert_allclose(polygon.inward_normals, n, atol=1e-15)
    assert polygon.area == pytest.approx(abs(o.signed_area(vertices)), rel=1e-14)
    assert polygon.is_counterclockwise == (o.signed_area(vertices) > 0)
    np.testing.assert_allclose(polygon.centroid, o.polygon_centroid(vertices), rtol=1e-13)
    # The size tolerances are relative to: the largest distance from the vertices' mean.
    mean = np.mean(np.asarray(vertices, dtype=float), axis=0)
    np.testing.assert_allclose(polygon.reference_point, mean, rtol=1e-15)
    assert polygon.size == pytest.approx(max(np.linalg.norm(np.asarray(vertices) - mean, axis=1)), rel=1e-15)
    assert len(polygon) == polygon.num_edges == len(vertices)
    assert repr(polygon).startswith(f"Polygon({len(vertices)} vertices, ")


def test_a_closed_ring_is_the_same_polygon_as_the_open_one():
    """shapely, scikit-image and trimesh repeat the first vertex at the end; the repeat is dropped."""
    ring = gr.Polygon([(0, 0), (4, 0), (4, 3), (0, 0)])
    open_ = gr.Polygon([(0, 0), (4, 0), (4, 3)])
    assert ring.num_edges == 3
    np.testing.assert_array_equal(ring.vertices, open_.vertices)
    assert ring.area == pytest.approx(6.0)
