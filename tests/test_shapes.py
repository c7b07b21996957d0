"""Real shapes in: shapely conversion, simplification, outlines of masks, sections of meshes, the example dataset.

Every claim is checked against something written differently: shapely's own area, validity and
Hausdorff distance, a dense sampling of the boundaries, closed forms for rectangles, disks and
planar cuts of boxes, and the box's surface equations for points mapped back to 3-D.
"""

import json
import math
import subprocess
import sys
import textwrap
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from helpers import ROOT, random_polygon

import graspregion as gr
from graspregion.io import load_problem
from graspregion.shapes import MeshSection, from_mask, from_mesh_section, simplify

shapely = pytest.importorskip("shapely")
trimesh = pytest.importorskip("trimesh")
skimage_data = pytest.importorskip("skimage.data")

SHAPES_DIR = ROOT / "examples" / "shapes"
EXTRA = 'pip install "graspregion[shapes]"'


# ------------------------------------------------------------------------------------ oracles
def sampled_hausdorff(first, second, spacing):
    """Hausdorff distance between two closed polylines, from points every ``spacing`` along each
    to the other's segments (exact point-to-segment distances): a lower bound within ``spacing / 2``."""

    def samples(vertices):
        starts, ends = vertices, np.roll(vertices, -1, axis=0)
        pieces = []
        for a, b in zip(starts, ends):
            count = max(1, math.ceil(np.hypot(*(b - a)) / spacing))
            t = np.arange(count)[:, None] / count
            pieces.append(a + t * (b - a))
        return np.vstack(pieces)

    def directed(points, vertices):
        a, b = vertices, np.roll(vertices, -1, axis=0)
        best = np.full(len(points), np.inf)
        for lo in range(0, len(a), 256):
            sa, sb = a[lo : lo + 256], b[lo : lo + 256]
            ab = sb - sa
            ap = points[:, None, :] - sa[None]
            s = np.clip(np.sum(ap * ab, axis=2) / np.sum(ab * ab, axis=1), 0, 1)
            d = np.linalg.norm(ap - s[..., None] * ab, axis=2)
            best = np.minimum(best, d.min(axis=1))
        return best.max()

    return max(directed(samples(first), second), directed(samples(second), first))


def is_simple(vertices):
    """shapely's own judgement: the ring does not touch or cross itself and encloses area."""
    return shapely.LinearRing(vertices).is_simple and shapely.Polygon(vertices).is_valid


def is_cyclic_subsequence(subset, vertices):
    """Each vertex of ``subset`` is a vertex of ``vertices``, met in the same cyclic order."""
    index = {tuple(v): i for i, v in enumerate(vertices.tolist())}
    positions = [index.get(tuple(v)) for v in subset.tolist()]
    if None in positions:
        return False
    steps = np.diff(positions + positions[:1]) % len(vertices)
    return int(np.sum(steps)) == len(vertices) and bool(np.all(steps > 0))


def perimeter(polygon):
    return float(polygon.edge_lengths.sum())


@pytest.fixture(scope="module")
def horse():
    return from_mask(~skimage_data.horse())


def star(seed, d, clockwise=False):
    points = random_polygon(np.random.default_rng(seed), d, radii=(0.6, 1.0))
    return gr.Polygon(points[::-1] if clockwise else points)


def spiral(d, turns=3.0, width=0.35):
    """A thin spiral strip: plain Douglas-Peucker makes its arms cross."""
    t = np.linspace(0.3, 2 * np.pi * turns, d)
    r = 1 + t / (2 * np.pi)
    outer = np.column_stack([r * np.cos(t), r * np.sin(t)])
    inner = np.column_stack([(r - width) * np.cos(t), (r - width) * np.sin(t)])
    return gr.Polygon(np.vstack([outer, inner[::-1]]))


# ------------------------------------------------------------------------------------ shapely
@pytest.mark.parametrize("clockwise", [False, True])
def test_shapely_round_trip_keeps_vertices_and_orientation(clockwise):
    vertices = np.array([[2.0, 7.0], [2.0, 2.0], [13.0, 2.0], [8.0, 7.0]])
    polygon = gr.Polygon(vertices[::-1] if clockwise else vertices)
    geometry = polygon.to_shapely()
    assert isinstance(geometry, shapely.Polygon)
    # shapely closes the ring; its own area and orientation agree with the closed form
    assert np.array_equal(np.asarray(geometry.exterior.coords)[:-1], polygon.vertices)
    assert geometry.area == pytest.approx(0.5 * (11 + 6) * 5)
    assert geometry.exterior.is_ccw == (not clockwise)
    back = gr.Polygon.from_shapely(geometry)
    assert np.array_equal(back.vertices, polygon.vertices)
    assert back.is_counterclockwise == (not clockwise)
    # the closed ring itself, as shapely gives it, is accepted too: the repeat is dropped
    assert np.array_equal(gr.Polygon(geometry.exterior.coords).vertices, polygon.vertices)


def test_from_shapely_takes_shapelys_own_polygons():
    disk = shapely.Point(1.0, 2.0).buffer(3.0, quad_segs=16)
    polygon = gr.Polygon.from_shapely(disk)
    assert polygon.num_edges == len(disk.exterior.coords) - 1 == 64
    assert polygon.area == pytest.approx(disk.area, rel=1e-12)
    assert polygon.area == pytest.approx(0.5 * 64 * 9 * math.sin(2 * math.pi / 64), rel=1e-9)


def holed():
    return shapely.Polygon([(0, 0), (4, 0), (4, 4), (0, 4)], holes=[[(1, 1), (2, 1), (2, 2), (1, 2)]])


@pytest.mark.parametrize(
    ("geometry", "advice"),
    [
        (holed(), "geom.exterior"),
        (
            shapely.MultiPolygon([shapely.box(0, 0, 1, 1), shapely.box(2, 0, 5, 3)]),
            "max(geom.geoms, key=lambda g: g.area)",
        ),
        (shapely.Polygon([(0, 0), (2, 2), (2, 0), (0, 2)]), "shapely.make_valid"),  # a bow tie
        (shapely.Polygon(), "empty"),
        (shapely.MultiPolygon(), "empty"),
        (shapely.LineString([(0, 0), (1, 0), (1, 1)]), "shapely.Polygon(geom)"),
        (shapely.Point(0, 0), "expected a shapely Polygon"),
        (shapely.Polygon([(0, 0, 1), (1, 0, 1), (0, 1, 1)]), "shapely.force_2d"),
        (shapely.Polygon([(0, 0), (1, 0), (1, 0), (1, 1)]), "shapely.remove_repeated_points"),
        ([[0, 0], [1, 0], [0, 1]], "graspregion.Polygon(vertices)"),
    ],
    ids=["holes", "multipolygon", "bowtie", "empty", "empty-multi", "linestring", "point", "3d", "repeat", "list"],
)
def test_from_shapely_refuses_what_is_not_one_simple_polygon_and_says_what_to_do(geometry, advice):
    with pytest.raises(gr.InvalidPolygon) as caught:
        gr.Polygon.from_shapely(geometry)
    assert advice in str(caught.value)


def test_the_advice_of_from_shapely_works():
    exterior = gr.Polygon.from_shapely(shapely.Polygon(holed().exterior))
    assert exterior.area == pytest.approx(16.0)
    multi = shapely.MultiPolygon([shapely.box(0, 0, 1, 1), shapely.box(2, 0, 5, 3)])
    assert gr.Polygon.from_shapely(max(multi.geoms, key=lambda g: g.area)).area == pytest.approx(9.0)
    repaired = shapely.make_valid(shapely.Polygon([(0, 0), (2, 2), (2, 0), (0, 2)]))
    largest = max(repaired.geoms, key=lambda g: g.area)
    assert gr.Polygon.from_shapely(largest).area == pytest.approx(1.0)  # each half of the bow tie


# ------------------------------------------------------------------------------------ simplified
@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({}, "max_edges, tolerance or both"),
        ({"max_edges": 2}, "at least 3"),
        ({"max_edges": 4.0}, "integer"),
        ({"max_edges": True}, "integer"),
        ({"tolerance": -1.0}, ">= 0"),
        ({"tolerance": float("nan")}, ">= 0"),
        ({"tolerance": "1"}, "number"),
        ({"max_edges": 3, "tolerance": -0.1}, ">= 0"),
    ],
)
def test_simplified_refuses_bad_arguments(kwargs, message):
    with pytest.raises(gr.InvalidInput, match=message):
        star(1, 50).simplified(**kwargs)


@pytest.mark.parametrize("max_edges", [12, 20, 40, 80])
def test_simplified_horse_to_an_edge_budget(horse, max_edges):
    result = simplify(horse, max_edges=max_edges)
    simplified = result.polygon
    assert simplified.num_edges == max_edges
    assert is_simple(simplified.vertices)
    assert simplified.is_counterclockwise == horse.is_counterclockwise
    assert is_cyclic_subsequence(simplified.vertices, horse.vertices)
    assert np.array_equal(horse.vertices[result.kept], simplified.vertices)
    # the reported deviation bounds the Hausdorff distance (shapely's, and a dense sampling)
    distance = shapely.hausdorff_distance(
        shapely.LinearRing(simplified.vertices), shapely.LinearRing(horse.vertices), densify=0.1
    )
    assert distance <= result.deviation * (1 + 1e-12)
    assert sampled_hausdorff(simplified.vertices, horse.vertices, 1.0) <= result.deviation * (1 + 1e-12)
    # and the area bounds, through shapely's symmetric difference
    difference = simplified.to_shapely().symmetric_difference(horse.to_shapely()).area
    assert abs(simplified.area - horse.area) <= difference * (1 + 1e-12) + 1e-9
    assert difference <= result.area_bound * (1 + 1e-9)
    assert result.area_bound <= result.deviation * perimeter(horse) * (1 + 1e-12)
    assert result.area_change == pytest.approx(simplified.area - horse.area)


def test_simplified_horse_gets_closer_with_more_edges(horse):
    deviations = [simplify(horse, max_edges=k).deviation for k in (12, 20, 40, 80)]
    assert deviations == sorted(deviations, reverse=True) and deviations[-1] < deviations[0] / 4


@pytest.mark.parametrize("tolerance", [0.5, 2.0, 8.0])
def test_simplified_horse_within_a_tolerance(horse, tolerance):
    simplified = horse.simplified(tolerance=tolerance)
    assert simplified.num_edges < horse.num_edges
    assert is_simple(simplified.vertices) and is_cyclic_subsequence(simplified.vertices, horse.vertices)
    sampled = sampled_hausdorff(simplified.vertices, horse.vertices, 0.25)
    assert sampled <= tolerance * (1 + 1e-12)
    assert abs(simplified.area - horse.area) <= tolerance * perimeter(horse)
    difference = simplified.to_shapely().symmetric_difference(horse.to_shapely()).area
    assert difference <= tolerance * perimeter(horse)


def test_simplified_with_both_constraints_meets_both_or_refuses(horse):
    both = simplify(horse, max_edges=60, tolerance=6.0)
    assert both.polygon.num_edges <= 60 and both.deviation <= 6.0
    assert sampled_hausdorff(both.polygon.vertices, horse.vertices, 0.5) <= 6.0
    assert is_simple(both.polygon.vertices)
    # the tolerance alone needs more edges than 12: asking for both is refused, with what to change
    assert horse.simplified(tolerance=2.0).num_edges > 12
    with pytest.raises(gr.InvalidInput, match="raise max_edges or tolerance"):
        horse.simplified(max_edges=12, tolerance=2.0)


@pytest.mark.parametrize(("seed", "d", "clockwise"), [(1, 3000, False), (2, 6000, True), (3, 10000, False)])
def test_simplified_random_stars_with_thousands_of_vertices(seed, d, clockwise):
    polygon = star(seed, d, clockwise)
    for kwargs in ({"max_edges": 60}, {"tolerance": 0.2}, {"max_edges": 200, "tolerance": 0.4}):
        result = simplify(polygon, **kwargs)
        simplified = result.polygon
        assert simplified.num_edges <= kwargs.get("max_edges", d)
        assert is_simple(simplified.vertices)
        assert simplified.is_counterclockwise == (not clockwise)
        assert is_cyclic_subsequence(simplified.vertices, polygon.vertices)
        distance = shapely.hausdorff_distance(
            shapely.LinearRing(simplified.vertices), shapely.LinearRing(polygon.vertices), densify=0.2
        )
        assert distance <= result.deviation * (1 + 1e-12)
        if "tolerance" in kwargs:
            assert result.deviation <= kwargs["tolerance"]
        difference = simplified.to_shapely().symmetric_difference(polygon.to_shapely()).area
        assert difference <= result.area_bound * (1 + 1e-9) + 1e-12


@pytest.mark.parametrize("max_edges", [8, 12, 30, 60])
def test_simplified_never_returns_a_self_intersecting_polygon(max_edges):
    polygon = spiral(3000)
    simplified = polygon.simplified(max_edges=max_edges)
    assert simplified.num_edges <= max_edges
    assert is_simple(simplified.vertices)
    assert simplified.is_counterclockwise == polygon.is_counterclockwise
    assert is_cyclic_subsequence(simplified.vertices, polygon.vertices)


def plain_douglas_peucker(vertices, count):
    """Textbook greedy Douglas-Peucker to ``count`` vertices, with no guard: the farthest vertex from its chord first."""
    kept = [0, len(vertices) // 2]
    while len(kept) < count:
        best = (-1.0, None)
        for a, b in zip(kept, kept[1:] + [kept[0] + len(vertices)]):
            inner = np.arange(a + 1, b) % len(vertices)
            if not inner.size:
                continue
            pa, pb = vertices[a % len(vertices)], vertices[b % len(vertices)]
            ab = pb - pa
            s = np.clip((vertices[inner] - pa) @ ab / (ab @ ab), 0, 1)
            d = np.linalg.norm(vertices[inner] - pa - s[:, None] * ab, axis=1)
            if d.max() > best[0]:
                best = (d.max(), int(inner[np.argmax(d)]))
        kept = sorted(kept + [best[1]])
    return vertices[kept]


def test_the_spiral_needs_the_guard():
    vertices = spiral(3000).vertices
    assert not all(is_simple(plain_douglas_peucker(vertices, count)) for count in (8, 12, 30))


def test_simplified_is_fast_on_a_real_sized_contour():
    polygon = star(7, 10000)
    start = time.perf_counter()
    simplified = polygon.simplified(max_edges=60)
    elapsed = time.perf_counter() - start
    assert simplified.num_edges == 60
    assert elapsed < 1.0, elapsed


def test_simplified_edge_cases():
    square = gr.Polygon([(0, 0), (1, 0), (2, 0), (2, 1), (2, 2), (1, 2), (0, 2), (0, 1)])
    # tolerance 0 drops exactly the vertices on straight sides, and nothing else moves
    corners = square.simplified(tolerance=0.0)
    assert corners.vertices.tolist() == [[0, 0], [2, 0], [2, 2], [0, 2]]
    assert corners.area == square.area == 4.0
    # an edge budget it already meets returns the polygon itself
    assert square.simplified(max_edges=8) is square
    assert square.simplified(max_edges=3).num_edges == 3
    with pytest.raises(gr.InvalidInput):
        simplify(square.vertices, max_edges=4)


def test_simplify_is_the_same_on_every_thread():
    polygon = star(11, 4000)
    with ThreadPoolExecutor(4) as pool:
        kept = list(pool.map(lambda _: simplify(polygon, max_edges=50).kept, range(8)))
    assert all(np.array_equal(k, kept[0]) for k in kept)


# ------------------------------------------------------------------------------------ from_mask
def test_from_mask_filled_rectangle():
    mask = np.zeros((20, 30), dtype=bool)
    mask[5:15, 3:20] = True  # 10 rows, 17 columns
    polygon = from_mask(mask, pixel_size=0.5)
    x, y = polygon.vertices.T
    # half-way between pixel centres inside and outside, y up from the bottom row's centres
    assert (x.min(), x.max()) == (0.5 * 2.5, 0.5 * 19.5)
    assert (y.min(), y.max()) == (0.5 * (19 - 14.5), 0.5 * (19 - 4.5))
    # marching squares cuts each corner by half a pixel: area w h - 4 (1/2 * 1/2 * 1/2)
    assert polygon.num_edges == 8
    assert polygon.area == pytest.approx(0.25 * (17 * 10 - 0.5), abs=1e-12)
    assert polygon.is_counterclockwise


def test_from_mask_disk_area_and_radius():
    r = 40
    rows, cols = np.mgrid[:101, :121]
    mask = (rows - 50) ** 2 + (cols - 60) ** 2 <= r * r
    polygon = from_mask(mask)
    assert polygon.area == pytest.approx(math.pi * r * r, rel=0.01)
    radii = np.hypot(polygon.vertices[:, 0] - 60, polygon.vertices[:, 1] - 50)
    assert np.all(np.abs(radii - r) <= 1.0)
    # the same disk as 0/255 bytes, and simplified through from_mask
    assert np.array_equal(from_mask(mask.astype(np.uint8) * 255).vertices, polygon.vertices)
    octagon = from_mask(mask, max_edges=8)
    assert octagon.num_edges == 8 and is_cyclic_subsequence(octagon.vertices, polygon.vertices)
    assert sampled_hausdorff(from_mask(mask, tolerance=0.5).vertices, polygon.vertices, 0.1) <= 0.5


def test_from_mask_takes_the_largest_component_and_ignores_holes():
    mask = np.zeros((60, 60), dtype=bool)
    mask[2:8, 2:8] = True  # 36 pixels
    mask[20:50, 10:40] = True  # 900 pixels, with a hole
    mask[30:40, 20:30] = False
    polygon = from_mask(mask)
    x, y = polygon.vertices.T
    assert (x.min(), x.max(), y.min(), y.max()) == (9.5, 39.5, 59 - 49.5, 59 - 19.5)
    assert polygon.area == pytest.approx(30 * 30 - 0.5)  # filled: the hole is ignored


def test_from_mask_joins_pixels_touching_at_a_corner():
    mask = np.zeros((12, 12), dtype=bool)
    mask[2:5, 2:5] = True
    mask[5:8, 5:8] = True  # meets the first block at one corner
    polygon = from_mask(mask)
    assert is_simple(polygon.vertices)
    x, y = polygon.vertices.T
    assert (x.min(), x.max()) == (1.5, 7.5)
    # two 3 x 3 blocks, each with two outer corners cut (1/8), joined at the saddle by two cut triangles
    assert polygon.area == pytest.approx(9 + 9 - 4 / 8 - 2 / 8 + 2 * 1 / 8)


def test_from_mask_y_is_up():
    mask = np.zeros((50, 10), dtype=bool)
    mask[0:4, 0:4] = True  # the top rows of the image
    assert from_mask(mask).vertices[:, 1].min() >= 49 - 4


@pytest.mark.parametrize(
    ("mask", "error", "message"),
    [
        (np.zeros((5, 5), dtype=bool), gr.InvalidInput, "empty"),
        (np.ones((3, 3, 3), dtype=bool), gr.InvalidInput, "2-D"),
        (np.ones(9, dtype=bool), gr.InvalidInput, "2-D"),
        (np.arange(25.0).reshape(5, 5), gr.InvalidInput, "threshold"),
        (np.array([[np.nan, 1.0], [1.0, 1.0]]), gr.InvalidInput, "finite"),
        (np.array([["a", "b"], ["c", "d"]]), gr.InvalidInput, "booleans or numbers"),
        (np.pad(np.ones((1, 1), dtype=bool), 3), gr.InvalidPolygon, "dot or a curve one pixel thick"),
        (np.pad(np.ones((1, 9), dtype=bool), 3), gr.InvalidPolygon, "dot or a curve one pixel thick"),
        (np.pad(np.eye(9, dtype=bool), 3), gr.InvalidPolygon, "dot or a curve one pixel thick"),
    ],
    ids=["empty", "3d", "1d", "greyscale", "nan", "strings", "pixel", "line", "diagonal"],
)
def test_from_mask_refuses(mask, error, message):
    with pytest.raises(error, match=message):
        from_mask(mask)


@pytest.mark.parametrize("pixel_size", [0, -1.0, float("nan"), float("inf"), "1"])
def test_from_mask_refuses_bad_pixel_size(pixel_size):
    with pytest.raises(gr.InvalidInput, match="pixel_size"):
        from_mask(np.ones((4, 4), dtype=bool), pixel_size=pixel_size)


# ------------------------------------------------------------------------------------ from_mesh_section
HALF = np.array([1.0, 1.5, 2.0])  # the half-extents of the 2 x 3 x 4 box


def box():
    return trimesh.creation.box(extents=2 * HALF)


def on_box_surface(points, tol=1e-9):
    """Inside the closed box and on at least one of its faces: the box's own equations, not trimesh's."""
    scaled = np.abs(points) / HALF
    return np.all(scaled <= 1 + tol, axis=-1) & np.any(np.abs(scaled - 1) <= tol, axis=-1)


def check_frame(section, normal):
    axes = np.array([section.x_axis, section.y_axis, section.normal])
    assert np.allclose(axes @ axes.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(axes) == pytest.approx(1.0)
    assert np.allclose(section.normal, np.asarray(normal) / np.linalg.norm(normal), atol=1e-12)


def test_from_mesh_section_of_a_box_across_an_axis():
    section = from_mesh_section(box(), [0.0, 0.0, 0.5], [0.0, 0.0, 1.0])
    assert isinstance(section, MeshSection)
    check_frame(section, [0, 0, 1])
    polygon = section.polygon
    assert polygon.num_edges == 4 and polygon.is_counterclockwise
    assert polygon.area == pytest.approx(2 * 3)
    assert sorted(np.round(polygon.edge_lengths, 9)) == [2, 2, 3, 3]
    corners = section.to_3d(polygon.vertices)
    assert np.allclose(corners[:, 2], 0.5, atol=1e-12)  # on the plane
    assert on_box_surface(corners).all()
    assert np.allclose(np.abs(corners[:, :2]), HALF[:2], atol=1e-12)  # the box's vertical edges
    assert np.allclose(section.to_2d(corners), polygon.vertices, atol=1e-12)


def test_from_mesh_section_of_a_box_by_an_oblique_plane(tmp_path):
    normal = [0.0, 1.0, 1.0]
    section = from_mesh_section(box(), [0.0, 0.0, 0.0], normal)
    check_frame(section, normal)
    polygon = section.polygon
    # the plane y + z = 0 cuts the full width 2 and the y-z diagonal from y = -1.5 to 1.5: 2 x 3 sqrt(2)
    assert polygon.num_edges == 4
    assert polygon.area == pytest.approx(2 * 3 * math.sqrt(2))
    # vertices and points along the edges map onto the plane and onto the box's surface
    t = np.linspace(0, 1, 11)[:, None, None]
    along = (polygon.vertices + t * (np.roll(polygon.vertices, -1, axis=0) - polygon.vertices)).reshape(-1, 2)
    points = section.to_3d(along)
    assert np.allclose(points @ np.array(normal), 0.0, atol=1e-12)
    assert on_box_surface(points).all()
    # the same mesh from a file
    path = tmp_path / "box.stl"
    box().export(path)
    assert from_mesh_section(str(path), [0, 0, 0], normal).polygon.area == pytest.approx(polygon.area)
    assert from_mesh_section(path, [0, 0, 0], normal).polygon.area == pytest.approx(polygon.area)


def test_from_mesh_section_of_a_cube_across_its_diagonal_is_a_regular_hexagon():
    section = from_mesh_section(trimesh.creation.box(extents=[1, 1, 1]), [0, 0, 0], [1, 1, 1])
    assert section.polygon.num_edges == 6
    assert np.allclose(section.polygon.edge_lengths, math.sqrt(2) / 2)
    assert section.polygon.area == pytest.approx(3 * math.sqrt(3) / 4)  # side sqrt(2)/2


def test_from_mesh_section_keeps_the_outer_boundary_of_an_annulus():
    major, minor, sections = 2.0, 0.5, 32
    torus = trimesh.creation.torus(major_radius=major, minor_radius=minor, major_sections=sections)
    section = from_mesh_section(torus, [0, 0, 0], [0, 0, 1])
    outer = 0.5 * sections * (major + minor) ** 2 * math.sin(2 * math.pi / sections)  # a regular 32-gon
    assert section.polygon.area == pytest.approx(outer, rel=1e-9)
    assert section.polygon.num_edges == sections
    simplified = from_mesh_section(torus, [0, 0, 0], [0, 0, 1], max_edges=8)
    assert simplified.polygon.num_edges == 8


@pytest.mark.parametrize(
    ("mesh", "origin", "normal", "message"),
    [
        (None, [0, 0, 5], [0, 0, 1], "misses the mesh"),
        (None, [0, 0, 2], [0, 0, 1], "only touches"),
        (None, [0, 0, 0], [0, 0, 0], "zero vector"),
        (None, [0, 0], [0, 0, 1], "origin must be 3 finite numbers"),
        (None, [0, 0, 0], [0, float("nan"), 1], "normal must be 3 finite numbers"),
        (42, [0, 0, 0], [0, 0, 1], "trimesh.Trimesh or the path"),
        ("/nonexistent/mesh.stl", [0, 0, 0], [0, 0, 1], "does not exist"),
    ],
    ids=["misses", "touches", "zero-normal", "origin", "normal", "not-a-mesh", "no-file"],
)
def test_from_mesh_section_refuses(mesh, origin, normal, message):
    with pytest.raises(gr.InvalidInput, match=message):
        from_mesh_section(box() if mesh is None else mesh, origin, normal)


def test_from_mesh_section_refuses_a_mesh_with_a_hole_and_the_advice_works():
    holed_box = box()
    side = np.flatnonzero(np.all(np.isclose(holed_box.triangles_center[:, :1], -HALF[0]), axis=1))
    assert len(side) == 2  # the two triangles of the face x = -1
    holed_box.update_faces(np.setdiff1d(np.arange(len(holed_box.faces)), side))
    assert not holed_box.is_watertight
    with pytest.raises(gr.InvalidInput, match=r"open curves only.*trimesh\.repair\.fill_holes"):
        from_mesh_section(holed_box, [0, 0, 0], [0, 0, 1])
    trimesh.repair.fill_holes(holed_box)
    assert from_mesh_section(holed_box, [0, 0, 0], [0, 0, 1]).polygon.area == pytest.approx(2 * 3)


def test_from_mesh_section_refuses_a_plane_between_the_parts_of_a_mesh():
    parts = trimesh.util.concatenate([box(), box().apply_translation([0, 0, 10])])
    with pytest.raises(gr.InvalidInput, match="passes between its parts"):
        from_mesh_section(parts, [0, 0, 5], [0, 0, 1])
    # each part is still cut: the upper box gives its own 2 x 3 rectangle
    assert from_mesh_section(parts, [0, 0, 10], [0, 0, 1]).polygon.area == pytest.approx(2 * 3)


def test_from_mesh_section_refuses_a_file_that_is_not_a_mesh(tmp_path):
    path = tmp_path / "nonsense.stl"
    path.write_text("this is not a mesh")
    with pytest.raises(gr.InvalidInput, match="nonsense.stl"):
        from_mesh_section(path, [0, 0, 0], [0, 0, 1])


# ------------------------------------------------------------------------------------ without the extra
@pytest.mark.parametrize(
    ("module", "call"),
    [
        ("shapely", lambda: star(1, 10).to_shapely()),
        ("shapely", lambda: gr.Polygon.from_shapely(None)),
        ("skimage.measure", lambda: from_mask(np.ones((4, 4), dtype=bool))),
        ("trimesh", lambda: from_mesh_section(None, [0, 0, 0], [0, 0, 1])),
    ],
)
def test_a_missing_extra_is_named(monkeypatch, module, call):
    monkeypatch.setitem(sys.modules, module, None)  # what Python does for a module that failed to import
    with pytest.raises(gr.InvalidInput) as caught:
        call()
    assert EXTRA in str(caught.value)


def test_graspregion_imports_and_simplifies_without_the_extra():
    code = textwrap.dedent(
        """
        import importlib.abc, sys

        class Missing(importlib.abc.MetaPathFinder):
            def find_spec(self, name, path=None, target=None):
                if name.split(".")[0] in ("shapely", "skimage", "trimesh"):
                    raise ImportError(f"No module named {name!r}")

        sys.meta_path.insert(0, Missing())
        import graspregion as gr
        import graspregion.shapes

        square = gr.Polygon([(0, 0), (1, 0), (2, 0), (2, 2), (0, 2)])
        print(square.simplified(max_edges=4).num_edges)
        try:
            square.to_shapely()
        except gr.InvalidInput as exn:
            print(exn)
        """
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0] == "4"
    assert EXTRA in lines[1] and "shapely" in lines[1]


# ------------------------------------------------------------------------------------ the dataset
def dataset_files():
    return sorted(SHAPES_DIR.glob("*.json"))


def test_the_dataset_is_small_and_every_file_is_a_problem_analyze_accepts():
    files = dataset_files()
    assert 10 <= len(files) <= 20
    assert sum(path.stat().st_size for path in files) < 200_000
    for path in files:
        problem = load_problem(path)
        assert set(json.loads(path.read_text())) == {"name", "mu", "vertices"}
        polygon = gr.Polygon(problem.vertices)
        assert is_simple(polygon.vertices)
        analysis = gr.analyze(polygon, 3, problem.mu)
        assert len(analysis.candidates) > 0, path.name
    # the horse at the sizes the names give
    for size in (12, 20, 40, 80):
        assert len(load_problem(SHAPES_DIR / f"horse_{size}.json").vertices) == size


def test_the_dataset_is_reproduced_byte_for_byte(tmp_path):
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "make_shapes.py"), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    made = sorted(path.name for path in tmp_path.glob("*.json"))
    assert made == [path.name for path in dataset_files()]
    for name in made:
        assert (tmp_path / name).read_bytes() == (SHAPES_DIR / name).read_bytes(), name


def test_the_docs_page_lists_every_file_of_the_dataset():
    page = (ROOT / "docs" / "shapes.md").read_text()
    for path in dataset_files():
        assert f"`{path.name}`" in page, path.name
        edges = len(load_problem(path).vertices)
        row = next(line for line in page.splitlines() if f"`{path.name}`" in line)
        assert str(edges) in row.split("|")[2], (path.name, edges)


@pytest.mark.parametrize("normal", [[0, 0, 1], [1, 1, 1], [1, 2, 0]])
def test_a_section_across_subdivided_faces_has_only_the_shapes_vertices(normal):
    """Subdivided faces put many vertices of the section in the middle of its sides (where the plane
    crosses the edges between coplanar triangles); they are the mesh's, not the shape's, and go."""
    plain = from_mesh_section(trimesh.creation.box(extents=[2, 2, 2]), [0, 0, 0], normal)
    fine = trimesh.creation.box(extents=[2, 2, 2]).subdivide().subdivide()
    section = fine.section(plane_origin=[0, 0, 0], plane_normal=normal)
    assert len(section.discrete[0]) - 1 > plain.polygon.num_edges  # the raw section has the extra ones
    got = from_mesh_section(fine, [0, 0, 0], normal)
    assert got.polygon.num_edges == plain.polygon.num_edges == (6 if normal == [1, 1, 1] else 4)
    assert got.polygon.area == pytest.approx(plain.polygon.area, rel=1e-12)
