"""The plot package (graspregion/plot): what the figures draw, checked against the numbers they are
meant to show.

Stretches on the object are checked against projections computed independently, by LP over the
oracle's own hyperplanes (tests/oracles), not the package's pieces.
"""

import itertools
import json
import subprocess
import sys

import matplotlib.pyplot as plt
import numpy as np
import oracles
import pytest
from helpers import random_polygon
from scipy.optimize import linprog

import graspregion as gr
from graspregion import plot

MU = 0.5


L_A = np.array([2.015625, 49.5333333333333 / 8, 1.3])


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def as_point_set(points, digits=7):
    return sorted(tuple(np.round(p, digits) + 0.0) for p in np.asarray(points))


def test_polygon_figure_draws_the_edges_normals_and_cones(paper):
    fig, ax = plt.subplots()
    drawn = plot.plot_polygon(paper, ax, mu=MU)
    assert drawn["ax"] is ax
    np.testing.assert_allclose(drawn["polygon"].get_xy()[:4], paper.vertices)
    assert [t.get_text() for t in drawn["labels"]] == ["0", "1", "2", "3"]
    np.testing.assert_allclose(np.column_stack([drawn["normals"].U, drawn["normals"].V]), paper.inward_normals)
    cones = paper.friction_edges(MU)
    for i, patch in enumerate(drawn["cones"]):
        apex, a, b = patch.get_xy()[:3]
        np.testing.assert_allclose((a - apex) / np.linalg.norm(a - apex), cones[i, 0], atol=1e-12)
        np.testing.assert_allclose((b - apex) / np.linalg.norm(b - apex), cones[i, 1], atol=1e-12)
    assert ax.get_aspect() == 1.0
    assert ax.get_xlabel() and ax.get_ylabel() and ax.get_title()


def test_current_axes_are_used_when_ax_is_none(paper):
    fig, ax = plt.subplots()
    assert plot.plot_polygon(paper)["ax"] is ax


def test_two_finger_region_patches_are_the_pieces(paper):
    region = gr.analyze(paper, 2, MU).candidate((1, 3)).region
    fig, ax = plt.subplots()
    drawn = plot.plot_region(region, ax)
    (patch,) = drawn["pieces"]
    assert as_point_set(patch.get_xy()[:-1]) == as_point_set([(8.5, 0), (2.5, 6), (0, 6), (0, 3.5), (3.5, 0)])
    assert len(drawn["hyperplanes"]) == 2
    for line, j in zip(drawn["hyperplanes"], range(2)):
        ends = np.column_stack(line.get_data())
        np.testing.assert_allclose(ends @ region.moment_A[:, j] + region.moment_b[j], 0, atol=1e-9)
    assert drawn["box"].get_width() == 11 and drawn["box"].get_height() == 6
    assert "l_{1}" in ax.get_xlabel() and "l_{3}" in ax.get_ylabel()
    assert ax.get_legend() is not None


@pytest.mark.parametrize("edges", [(0, 2), (1, 2)])
def test_every_piece_is_drawn_with_its_vertices(paper, edges):
    region = gr.analyze(paper, 2, MU).candidate(edges).region
    fig, ax = plt.subplots()
    drawn = plot.plot_region(region, ax)
    assert len(drawn["pieces"]) == len(region.pieces)
    for artist, piece in zip(drawn["pieces"], region.pieces):
        if len(piece.vertices) >= 3:
            assert as_point_set(artist.get_xy()[:-1]) == as_point_set(piece.vertices)
        else:
            assert as_point_set(np.column_stack(artist.get_data())) == as_point_set(piece.vertices)


def test_three_finger_faces_are_the_pieces_boundaries(paper):
    region = gr.analyze(paper, 3, MU).candidate((0, 1, 3)).region
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    drawn = plot.plot_region(region, ax)
    solid = [p for p in region.pieces if p.dim >= 2]
    assert len(drawn["pieces"]) == len(solid)
    for faces, piece in zip(drawn["faces"], solid):
        corners = np.vstack(faces)
        assert as_point_set(np.unique(np.round(corners, 9), axis=0)) == as_point_set(piece.vertices)
        for face in faces:  # each face is planar and lies on the piece's boundary
            centred = face - face.mean(axis=0)
            assert np.linalg.svd(centred, compute_uv=False)[-1] < 1e-9
            slack = piece.b_ub - face @ piece.A_ub.T
            assert np.any(np.all(np.abs(slack) < 1e-9, axis=0))
        if piece.dim == 3:  # Euler: V - E + F = 2 for a convex polyhedron
            edges = {
                tuple(sorted((tuple(np.round(f[k], 9)), tuple(np.round(f[(k + 1) % len(f)], 9)))))
                for f in faces
                for k in range(len(f))
            }
            assert len(piece.vertices) - len(edges) + len(faces) == 2


def test_three_finger_region_needs_3d_axes(paper):
    region = gr.analyze(paper, 3, MU).candidate((0, 1, 3)).region
    fig, ax = plt.subplots()
    with pytest.raises(gr.InvalidInput, match="3-D axes"):
        plot.plot_region(region, ax)
    assert plot.plot_region(region)["ax"].name == "3d"


def test_four_finger_region_is_refused(paper):
    region = gr.analyze(paper, 4, MU).candidates[0].region
    with pytest.raises(gr.InvalidInput, match="plot_on_object"):
        plot.plot_region(region)


def projection_by_lp(vertices, edges, mu, finger):
    """Union over ordered pairs (q, r) of [min, max] of l_finger over {g_q >= 0, g_r <= 0, box},
    with the oracle's hyperplanes and scipy's LP: the region's projection on l_finger."""
    _, A, b = oracles.oracle_hyperplanes(vertices, edges, mu)
    L = oracles.contact_setup(vertices, edges, mu)[2]
    J = A.shape[1]
    spans = []
    pairs = [(j, j) for j in range(J)] if J == 1 else list(itertools.permutations(range(J), 2))
    for q, r in pairs:
        A_ub = np.array([-A[:, q], A[:, r]])
        b_ub = np.array([b[q], -b[r]])
        if q == r:
            A_ub, b_ub = np.array([-A[:, q], A[:, q]]), np.array([b[q], -b[q]])
        c = np.zeros(len(edges))
        c[finger] = 1.0
        low = linprog(c, A_ub=A_ub, b_ub=b_ub, bounds=list(zip(np.zeros_like(L), L)), method="highs")
        if low.status != 0:
            continue
        high = linprog(-c, A_ub=A_ub, b_ub=b_ub, bounds=list(zip(np.zeros_like(L), L)), method="highs")
        spans.append((low.fun, -high.fun))
    merged = []
    for lo, hi in sorted(spans):
        if merged and lo <= merged[-1][1] + 1e-9:
            merged[-1] = (merged[-1][0], max(merged[-1][1], hi))
        else:
            merged.append((lo, hi))
    return merged


@pytest.mark.parametrize(("fingers", "edges"), [(2, (1, 3)), (2, (0, 2)), (3, (0, 1, 3)), (3, (0, 2, 3))])
def test_stretches_on_the_object_are_the_regions_projections(paper, fingers, edges):
    candidate = gr.analyze(paper, fingers, MU).candidate(edges)
    fig, ax = plt.subplots()
    drawn = plot.plot_on_object(candidate, ax)
    vertices = oracles.PAPER_VERTICES
    segments = iter(drawn["segments"])
    for finger, edge in enumerate(edges):
        expected = projection_by_lp(vertices, edges, MU, finger)
        np.testing.assert_allclose(np.array(drawn["stretches"][finger]), np.array(expected), atol=1e-7)
        for low, high in expected:
            ends = np.column_stack(next(segments).get_data())
            np.testing.assert_allclose(ends, paper.contact_points((edge, edge), [low, high]), atol=1e-7)
    if fingers == 2:
        assert 1 <= len(drawn["chords"]) <= 7
        region = candidate.region
        for chord in drawn["chords"]:  # each chord joins the contacts of a graspable placement
            ends = np.column_stack(chord.get_data())
            l = [(ends[k] - paper.edge_starts[e]) @ paper.edge_directions[e] for k, e in enumerate(edges)]
            assert oracles.direct_graspable(vertices, edges, l, MU)
            assert region.contains(l)


def test_grasp_arrows_are_the_minimum_norm_forces(paper):
    fig, ax = plt.subplots()
    drawn = plot.plot_grasp(paper, (0, 1, 3), L_A, MU, ax)
    assert drawn["graspable"]
    forces = gr.min_norm_forces(paper, (0, 1, 3), L_A, MU)
    (arrows,) = drawn["arrows"]
    np.testing.assert_allclose(np.column_stack([arrows.U, arrows.V]), forces, atol=1e-12)
    np.testing.assert_allclose(arrows.get_offsets(), paper.contact_points((0, 1, 3), L_A))
    assert arrows.scale == pytest.approx(1 / drawn["force_scale"])
    assert "NOT" not in ax.get_title()


def test_grasp_with_cone_generators_and_given_forces(paper):
    fig, ax = plt.subplots()
    drawn = plot.plot_grasp(paper, (0, 1, 3), L_A, MU, ax, forces="cone")
    cone = gr.force_cone(paper, (0, 1, 3), L_A, MU)
    assert len(drawn["arrows"]) == cone.shape[1] == 4
    for arrows, column in zip(drawn["arrows"], cone.T):
        np.testing.assert_allclose(np.column_stack([arrows.U, arrows.V]).ravel(), column)
    given = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    drawn = plot.plot_grasp(paper, (0, 1, 3), L_A, MU, plt.subplots()[1], forces=given)
    np.testing.assert_allclose(np.column_stack([drawn["arrows"][0].U, drawn["arrows"][0].V]), given)
    with pytest.raises(gr.InvalidInput):
        plot.plot_grasp(paper, (0, 1, 3), L_A, MU, forces="biggest")


def test_ungraspable_placement_is_marked(paper):
    fig, ax = plt.subplots()
    drawn = plot.plot_grasp(paper, (0, 1, 3), [1.0, 8.0, 5.0], MU, ax)
    assert not drawn["graspable"]
    assert drawn["arrows"] == []
    assert ax.get_title().startswith("NOT graspable")
    assert any(t.get_text() == "not graspable" for t in ax.texts)


def test_force_map_values_are_minimum_norm_magnitudes(paper):
    candidate = gr.analyze(paper, 2, MU).candidate((1, 3))
    fig, ax = plt.subplots()
    drawn = plot.plot_force_map(candidate, ax, resolution=12)
    values = drawn["values"]
    assert values.shape == (12, 12)
    inside = candidate.region.contains(np.stack(np.meshgrid(drawn["l0"], drawn["l1"]), axis=-1).reshape(-1, 2)).reshape(
        12, 12
    )
    assert np.all(np.isnan(values[~inside]))
    rng = np.random.default_rng(0)
    for j, i in zip(*np.nonzero(inside)):
        if rng.random() < 0.3:
            forces = gr.min_norm_forces(paper, (1, 3), [drawn["l0"][i], drawn["l1"][j]], MU)
            assert values[j, i] == pytest.approx(np.linalg.norm(forces), rel=1e-9)
    # Two fingers facing each other across the 5-high gap need |f| = sqrt(2) at least; leaning
    # (l1 + l3 away from 6) needs more.
    assert np.nanmin(values) >= np.sqrt(2) - 1e-9
    assert "force units" in drawn["colorbar"].ax.get_ylabel()
    np.testing.assert_array_equal(np.ma.getdata(drawn["mesh"].get_array()).reshape(12, 12)[inside], values[inside])


def test_force_map_with_gravity_reaches_outside_the_region(paper):
    candidate = gr.analyze(paper, 2, MU).candidate((1, 3))
    cx, _ = paper.centroid
    drawn = plot.plot_force_map(candidate, wrench=(0, -1, -cx), min_normal=0.1, resolution=8)
    grid = np.stack(np.meshgrid(drawn["l0"], drawn["l1"]), axis=-1).reshape(-1, 2)
    outside = ~candidate.region.contains(grid).reshape(8, 8)
    assert np.any(np.isfinite(drawn["values"][outside]))


def test_quality_map_values_are_epsilons_and_zero_outside_force_closure(paper):
    candidate = gr.analyze(paper, 2, MU).candidate((1, 3))
    fig, ax = plt.subplots()
    drawn = plot.plot_quality_map(candidate, ax=ax, measure="epsilon-l1", resolution=10)
    values, (l0, l1) = drawn["values"], drawn["axes"]
    grid = np.stack(np.meshgrid(l0, l1), axis=-1)
    centre = oracles.polygon_centroid(oracles.PAPER_VERTICES)
    size = max(np.linalg.norm(np.asarray(oracles.PAPER_VERTICES) - np.mean(oracles.PAPER_VERTICES, axis=0), axis=1))
    for j in range(10):
        for i in range(10):
            expected = oracles.epsilon_bruteforce(
                oracles.PAPER_VERTICES, (1, 3), grid[j, i], MU, bound="l1", center=centre, rho=size
            )
            assert values[j, i] == pytest.approx(expected, rel=1e-9, abs=1e-12)
    shown = np.ma.getdata(drawn["mesh"].get_array()).reshape(10, 10)
    positive = values > 0
    np.testing.assert_array_equal(shown[positive], values[positive])
    assert positive.sum() >= 10 and (~positive).sum() >= 10
    assert "wrench units" in drawn["colorbar"].ax.get_ylabel()


def test_quality_map_slices_three_fingers_and_maps_min_force(paper):
    candidate = gr.analyze(paper, 3, MU).candidate((0, 1, 3))
    drawn = plot.plot_quality_map(candidate, measure="min-force", slice_at=(1, 6.0), resolution=6)
    assert drawn["fixed"] == (1, 6.0)
    l0, l2 = drawn["axes"]
    for j in range(6):
        for i in range(6):
            expected = oracles.reference_min_norm_forces(oracles.PAPER_VERTICES, (0, 1, 3), [l0[i], 6.0, l2[j]], MU)
            value = drawn["values"][j, i]
            assert value == np.inf if expected is None else value == pytest.approx(np.sqrt(expected[1]), rel=1e-6)
    with pytest.raises(gr.InvalidInput):
        plot.plot_quality_map(candidate, slice_at=(3, 1.0))
    with pytest.raises(gr.InvalidInput):
        plot.plot_quality_map(candidate, resolution=1)


def test_box_plots_draw_the_box_and_its_intervals(paper):
    candidate = gr.analyze(paper, 2, MU).candidate((1, 3))
    box = candidate.independent_box()
    fig, (left, right) = plt.subplots(1, 2)
    patch = plot.plot_box(candidate.region, box, ax=left)["box"]
    assert patch.get_xy() == pytest.approx(tuple(box.lower))
    assert (patch.get_width(), patch.get_height()) == pytest.approx(tuple(box.widths))
    segments = plot.plot_box_on_object(paper, box, ax=right)["segments"]
    for finger, (line, edge) in enumerate(zip(segments, box.edges, strict=True)):
        ends = oracles.contact_points(oracles.PAPER_VERTICES, (edge, edge), [box.lower[finger], box.upper[finger]])
        np.testing.assert_allclose(np.column_stack(line.get_data()), ends, atol=1e-12)
    cuboid = gr.analyze(paper, 3, MU).candidate((0, 1, 3))
    ax3 = plt.figure().add_subplot(projection="3d")
    lines = plot.plot_box(cuboid.region, cuboid.independent_box(), ax=ax3)["box"]
    assert len(lines) == 12


def test_plot_analysis_grid(paper):
    drawn = plot.plot_analysis(gr.analyze(paper, 3, MU))
    assert len(drawn["axes"]) == 5
    assert [a.name for a in drawn["axes"]] == ["rectilinear", "3d", "3d", "3d", "3d"]


def test_maths_modules_do_not_import_matplotlib():
    code = "import sys, graspregion; import graspregion.demo, graspregion.io; print(json.dumps(sorted(m for m in sys.modules if m.startswith('matplotlib'))))"
    result = subprocess.run([sys.executable, "-c", "import json;" + code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout) == []


# ------------------------------------------------------------------------------ axes of the right kind
def test_a_2d_plot_after_a_3d_one_draws_on_new_2d_axes(paper):
    """ax=None picked up the current 3-D axes, and plot_grasp crashed in Axes3D.quiver (issue 10)."""
    three = gr.analyze(paper, 3, MU).candidate((0, 1, 3))
    region_ax = plot.plot_region(three.region)["ax"]
    assert region_ax.name == "3d"
    drawn = plot.plot_grasp(paper, (0, 1, 3), L_A, MU)
    assert drawn["ax"].name == "rectilinear" and drawn["ax"] is not region_ax
    assert drawn["graspable"] and len(drawn["arrows"]) == 1
    assert plt.gca() is drawn["ax"]
    # ... and the reverse: a 3-D plot after a 2-D one gets new 3-D axes.
    assert plot.plot_region(three.region)["ax"].name == "3d"
    # A 2-D plot on the current 2-D axes of the same figure keeps using them.
    fig, ax = plt.subplots()
    assert plot.plot_on_object(three)["ax"] is ax


def test_explicit_axes_of_the_wrong_kind_are_refused(paper):
    two = gr.analyze(paper, 2, MU).candidate((1, 3))
    three = gr.analyze(paper, 3, MU).candidate((0, 1, 3))
    ax3 = plt.figure().add_subplot(projection="3d")
    with pytest.raises(gr.InvalidInput, match="draws on 2-D axes, got 3-D axes"):
        plot.plot_region(two.region, ax=ax3)
    fig, ax2 = plt.subplots()
    with pytest.raises(gr.InvalidInput, match="draws on 3-D axes, got 2-D axes"):
        plot.plot_region(three.region, ax=ax2)
    for draw in (
        lambda: plot.plot_polygon(paper, ax3),
        lambda: plot.plot_grasp(paper, (0, 1, 3), L_A, MU, ax3),
        lambda: plot.plot_on_object(two, ax3),
        lambda: plot.plot_force_map(two, ax3, resolution=4),
        lambda: plot.plot_quality_map(two, ax3, resolution=4),
    ):
        with pytest.raises(gr.InvalidInput, match="2-D axes"):
            draw()
    with pytest.raises(gr.InvalidInput, match="matplotlib axes"):
        plot.plot_polygon(paper, "not axes")


def test_the_public_names():
    import inspect

    from graspregion.plot import maps, space
    from graspregion.plot import object as on_object

    public = {
        name
        for module in (maps, on_object, space)
        for name, value in vars(module).items()
        if inspect.isfunction(value) and name.startswith("plot_") and value.__module__ == module.__name__
    }
    assert public <= set(plot.__all__)
    assert all(hasattr(plot, name) for name in plot.__all__)
    assert "quality_map" not in plot.__all__ and len(plot.OKABE_ITO) == 7


# ------------------------------------------------------------------------------ deprecated names
def test_deprecated_quality_map(paper):
    candidate = gr.analyze(paper, 2, MU).candidate((1, 3))
    new = plot.plot_quality_map(candidate, resolution=5)
    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match="graspregion.plot.quality_map is deprecated; use plot_quality_map"
    ):
        old = plot.quality_map(paper, candidate, MU, resolution=5)
    np.testing.assert_array_equal(old["values"], new["values"])
    with (
        pytest.warns(gr.GraspRegionDeprecationWarning),
        pytest.raises(gr.InvalidInput, match="differs from the candidate's mu"),
    ):
        plot.quality_map(paper, candidate, 0.3)


def test_deprecated_polygon_and_mu_arguments_of_the_maps(paper):
    candidate = gr.analyze(paper, 2, MU).candidate((1, 3))
    new = plot.plot_force_map(candidate, resolution=5)
    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match=r"plot_force_map\(polygon, candidate, mu, \.\.\.\) is deprecated"
    ):
        old = plot.plot_force_map(paper, candidate, MU, resolution=5)
    np.testing.assert_array_equal(old["values"], new["values"])
    fig, ax = plt.subplots()
    with pytest.warns(gr.GraspRegionDeprecationWarning, match=r"plot_force_map\(polygon, candidate, mu"):
        assert plot.plot_force_map(paper, candidate, MU, ax, resolution=5)["ax"] is ax
    with (
        pytest.warns(gr.GraspRegionDeprecationWarning),
        pytest.raises(gr.InvalidInput, match="the candidate's polygon"),
    ):
        plot.plot_force_map(gr.Polygon(oracles.PAPER_VERTICES), candidate, MU, resolution=5)


def test_deprecated_polygon_argument_of_plot_on_object(paper):
    candidate = gr.analyze(paper, 3, MU).candidate((0, 1, 3))
    new = plot.plot_on_object(candidate)
    fig, ax = plt.subplots()
    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match=r"plot_on_object\(polygon, candidate, \.\.\.\) is deprecated"
    ):
        old = plot.plot_on_object(paper, candidate, ax)
    assert old["ax"] is ax and old["stretches"] == new["stretches"]


def test_plot_analysis_draws_the_candidates_it_is_given_in_that_order():
    polygon = gr.Polygon(random_polygon(np.random.default_rng(21), 14, convex=False))
    analysis = gr.analyze(polygon, 3, 0.4)
    best = analysis.table(["index"], sort="volume", limit=3)["index"]
    drawn = plot.plot_analysis(analysis, order=best, ranking="by region volume", max_candidates=2)
    titles = [ax.get_title() for ax in drawn["axes"][1:]]
    expected = [analysis.candidates[int(k)] for k in best[:2]]
    assert len(titles) == 2
    for title, candidate in zip(titles, expected):
        assert f"edges {', '.join(map(str, candidate.edges))}:" in title
        assert f"{candidate.region.volume:.4g}" in title
    assert "best 2 by region volume" in drawn["figure"].get_suptitle()
    plt.close(drawn["figure"])
