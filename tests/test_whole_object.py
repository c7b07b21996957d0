"""Whole-object analysis (issue 12): batched volumes, fill fractions, box volumes and the table.

Checked against computations of our own (``oracles.whole``, written from the paper's equilibrium
conditions, never from graspregion): the per-candidate path, a direct contact-force LP (HiGHS) for
Monte Carlo estimates and single placements, an exact two-finger area (the graspable length along
``l_2`` is piecewise linear in ``l_1``), closed forms on rectangles, brute-force span vectors, a
force-closure LP and a cvxpy minimum-norm QP.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import random_polygon, seed_of
from oracles import whole as w

import graspregion as gr

#: Batched and per-candidate volumes agree to this, relative to the candidate's box volume.
VOLUME_RTOL = 1e-9
#: Placements closer than this (times the longest edge of the candidate) to a boundary
#: hyperplane or a face of the box are left out of membership comparisons.
BOUNDARY_MARGIN = 1e-6


def make_polygon(d, convex, seed, *, clockwise=False):
    vertices = random_polygon(np.random.default_rng(seed), d, convex=convex)
    return vertices[::-1].copy() if clockwise else vertices


def wilson_interval(hits, count, z=4.0):
    """The ``z``-sigma Wilson score interval of a binomial proportion (sound at 0 and 1 hits too)."""
    p = hits / count
    centre = (p + z * z / (2 * count)) / (1 + z * z / count)
    half = z * np.sqrt(p * (1 - p) / count + z * z / (4 * count * count)) / (1 + z * z / count)
    return centre - half, centre + half


def assert_close_to_box(got, want, box, rtol=VOLUME_RTOL, what="volume"):
    got, want, box = (np.asarray(x, dtype=float) for x in (got, want, box))
    bad = np.flatnonzero(~(np.abs(got - want) <= rtol * box))
    assert bad.size == 0, f"{what}: at rows {bad[:5].tolist()} got {got[bad[:5]]} want {want[bad[:5]]}"


# ------------------------------------------------------------------------------ the oracle itself
def test_the_oracle_on_cases_done_by_hand():
    # The two-finger exact area and the band closed form, on both pairs of a rectangle's sides.
    for W, H, mu in [(4.0, 1.0, 0.3), (2.0, 3.0, 0.5), (5.0, 2.0, 1.1), (4.0, 1.0, 7.0), (3.0, 3.0, 0.0)]:
        V = w.rectangle(W, H)
        assert w.two_finger_area(V, (0, 2), mu) == pytest.approx(w.opposite_edges_area(W, H, mu), abs=1e-12 * W * W)
        assert w.two_finger_area(V, (1, 3), mu) == pytest.approx(w.opposite_edges_area(H, W, mu), abs=1e-12 * H * H)
    assert w.opposite_edges_area(4.0, 1.0, 0.3) == pytest.approx(16 - 3.7**2)  # by hand: 2.31
    # The direct LP on the 4 x 1 rectangle's long sides: graspable iff |l_1 + l_2 - 4| <= 0.3.
    V = w.rectangle(4.0, 1.0)
    P = np.random.default_rng(1).uniform(0, 4, (600, 2))
    offset = np.abs(np.abs(P.sum(axis=1) - 4) - 0.3)
    P = P[offset > 1e-6]
    assert np.array_equal(w.graspable(V, (0, 2), 0.3, P), np.abs(P.sum(axis=1) - 4) <= 0.3)
    # Brute-force span vectors: two antiparallel cone edge pairs; four with mu = 0 (each cone's two
    # generators coincide, and the paper's k has a coordinate for each).
    assert w.span_rays(V, (0, 2), 0.3).shape == (4, 2)
    assert w.span_rays(V, (0, 2), 0.0).shape == (4, 4)
    # Support LP: the long sides squeezed at l = (2, 2) hold with any min normal force; at
    # l = (0, 0) (contacts 4 apart horizontally, 1 vertically) only with mu >= 4.
    assert w.support_residual(V, (0, 2), 0.3, [2.0, 2.0], min_normal=3.0)[0] <= w.SUPPORT_RTOL
    assert w.support_residual(V, (0, 2), 3.0, [0.0, 0.0])[0] > 1e-3
    # Minimum-norm forces: straight squeeze at l = (2, 2) is two unit forces, |F| = sqrt(2).
    assert w.min_force_norm(V, (0, 2), 0.3, [2.0, 2.0]) == pytest.approx(np.sqrt(2), rel=1e-7)


# ------------------------------------------------------------------------------ 1. batched = per-candidate
SMALL_CASES = {
    "convex-20-n2": (20, True, 2, 0.4, 11, False),
    "star-20-n2": (20, False, 2, 0.7, 12, False),
    "star-13-n2-cw": (13, False, 2, 0.25, 13, True),
    "convex-14-n3": (14, True, 3, 0.3, 14, False),
    "star-20-n3": (20, False, 3, 0.5, 15, False),
    "star-10-n3-cw": (10, False, 3, 1.2, 16, True),
    "convex-8-n4": (8, True, 4, 0.25, 17, False),
    "star-7-n4": (7, False, 4, 0.6, 18, False),
    "star-6-n4-mu0": (6, False, 4, 0.0, 19, False),
}


@pytest.mark.parametrize("case", list(SMALL_CASES))
def test_batched_volumes_equal_the_per_candidate_path_on_every_candidate(case):
    d, convex, n, mu, seed, clockwise = SMALL_CASES[case]
    vertices = make_polygon(d, convex, seed, clockwise=clockwise)
    polygon = gr.Polygon(vertices)
    batched = gr.analyze(polygon, n, mu)
    volumes, fills, boxes = batched.volumes(), batched.fill_fractions(), batched.box_volumes()
    # A fresh analysis for the per-candidate path, so no cache of the batched one is reused.
    single = gr.analyze(gr.Polygon(vertices), n, mu)
    edges = [c.edges for c in single.candidates]
    assert edges == [c.edges for c in batched.candidates] and len(edges) > 0
    m = len(edges)
    assert volumes.shape == fills.shape == boxes.shape == (m,)
    want_boxes = np.array([np.prod(polygon.edge_lengths[list(e)]) for e in edges])
    own_boxes = np.array([np.prod(w.edge_lengths(vertices, e)) for e in edges])
    np.testing.assert_allclose(boxes, want_boxes, rtol=1e-12, atol=0)
    np.testing.assert_allclose(boxes, own_boxes, rtol=1e-12, atol=0)
    per_volume = np.array([c.region.volume for c in single.candidates])
    per_fill = np.array([c.region.fill_fraction for c in single.candidates])
    assert_close_to_box(volumes, per_volume, boxes)
    assert_close_to_box(fills, per_fill, 1.0, what="fill")
    assert_close_to_box(fills * boxes, volumes, boxes, what="fill x box")
    assert np.all((volumes >= 0) & (volumes <= boxes * (1 + 1e-12)))
    assert np.all((fills >= 0) & (fills <= 1))
    assert np.count_nonzero(volumes > 0) >= m // 4  # many regions are not empty: the comparison is not all zeros
    if n == 2:  # and every two-finger volume against the exact area
        exact = np.array([w.two_finger_area(vertices, e, mu) for e in edges])
        assert_close_to_box(volumes, exact, boxes, what="exact area")


LARGE_CASES = {
    "star-100-n3": (100, False, 3, 0.4, 21, 40),
    "star-1000-n2": (1000, False, 2, 0.4, 22, 60),
    "convex-1000-n2": (1000, True, 2, 0.2, 23, 60),
}


@pytest.mark.parametrize("case", list(LARGE_CASES))
def test_batched_volumes_on_large_polygons_against_samples_of_candidates(case):
    d, convex, n, mu, seed, sample = LARGE_CASES[case]
    vertices = make_polygon(d, convex, seed)
    polygon = gr.Polygon(vertices)
    batched = gr.analyze(polygon, n, mu)
    volumes, fills, boxes = batched.volumes(), batched.fill_fractions(), batched.box_volumes()
    single = gr.analyze(gr.Polygon(vertices), n, mu)
    m = len(single.candidates)
    assert volumes.shape == fills.shape == boxes.shape == (m,) and m > 1000
    # half of the sample among the non-empty regions, so that the comparison is not all zeros
    rng = np.random.default_rng(seed)
    nonempty = np.flatnonzero(volumes > 0)
    assert nonempty.size > m // 10
    picks = np.unique(np.concatenate([rng.choice(m, sample // 2, replace=False), rng.choice(nonempty, sample // 2)]))
    edges = [single.candidates[int(i)].edges for i in picks]
    assert edges == [batched.candidates[int(i)].edges for i in picks]
    want_boxes = np.array([np.prod(polygon.edge_lengths[list(e)]) for e in edges])
    np.testing.assert_allclose(boxes[picks], want_boxes, rtol=1e-12, atol=0)
    per_volume = np.array([single.candidates[int(i)].region.volume for i in picks])
    per_fill = np.array([single.candidates[int(i)].region.fill_fraction for i in picks])
    assert_close_to_box(volumes[picks], per_volume, boxes[picks])
    assert_close_to_box(fills[picks], per_fill, 1.0, what="fill")
    if n == 2:
        exact = np.array([w.two_finger_area(vertices, e, mu) for e in edges])
        assert_close_to_box(volumes[picks], exact, boxes[picks], what="exact area")


# ------------------------------------------------------------------------------ 2. Monte Carlo, direct LP
#: (vertices, fingers, mu, how many candidates): candidates are picked with fill fractions spread
#: over (0.02, 0.98), where a Monte Carlo estimate says most.
MONTE_CARLO_CASES = {
    "paper-n2": (np.array([(2.0, 7.0), (2.0, 2.0), (13.0, 2.0), (8.0, 7.0)]), 2, 0.5, 1),
    "paper-n3": (np.array([(2.0, 7.0), (2.0, 2.0), (13.0, 2.0), (8.0, 7.0)]), 3, 0.5, 2),
    "star-7-n3": (make_polygon(7, False, 31), 3, 0.5, 2),
    "convex-6-n4": (make_polygon(6, True, 32), 4, 0.3, 1),
    "star-6-n4-mu0": (make_polygon(6, False, 19), 4, 0.0, 1),
    # Any number of fingers (issue 12): 5 on a 12-gon, every candidate's volume batched.
    "star-12-n5": (make_polygon(12, False, 33), 5, 0.4, 2),
}
MONTE_CARLO_SAMPLES = 3000


def spread_candidates(analysis, fills, count):
    """``count`` candidate indices with fill fractions in (0.02, 0.98), spread over that range."""
    inner = np.flatnonzero((fills > 0.02) & (fills < 0.98))
    assert inner.size >= count
    ordered = inner[np.argsort(fills[inner])]
    return ordered[np.linspace(0, len(ordered) - 1, count).round().astype(int)]


@pytest.mark.parametrize("case", list(MONTE_CARLO_CASES))
def test_fill_fractions_against_monte_carlo_with_the_direct_lp(case):
    vertices, n, mu, count = MONTE_CARLO_CASES[case]
    analysis = gr.analyze(gr.Polygon(vertices), n, mu)
    fills = analysis.fill_fractions()
    volumes = analysis.volumes()
    for index in spread_candidates(analysis, fills, count):
        edges = analysis.candidates[int(index)].edges
        L = w.edge_lengths(vertices, edges)
        rng = np.random.default_rng(seed_of(case, edges))
        P = rng.uniform(size=(MONTE_CARLO_SAMPLES, n)) * L
        hits = int(np.count_nonzero(w.graspable(vertices, edges, mu, P)))
        lo, hi = wilson_interval(hits, MONTE_CARLO_SAMPLES)
        assert lo <= fills[index] <= hi, f"{case} {edges}: exact fill {fills[index]}, Monte Carlo {hits}/{len(P)}"
        assert volumes[index] / np.prod(L) == pytest.approx(fills[index], rel=1e-9, abs=1e-12)


def near_boundary_placements(vertices, edges, mu, rng, per_plane=12, offsets=(1e-5, 1e-4, 1e-2)):
    """Placements on each of the oracle's boundary hyperplanes, moved off it by ``offsets`` (times the
    longest edge) on either side, inside the box."""
    A, b, _ = w.boundary_functions(vertices, edges, mu)
    L = w.edge_lengths(vertices, edges)
    out = []
    for j in range(A.shape[1]):
        a = A[:, j]
        if np.linalg.norm(a) < 1e-12:
            continue
        unit = a / np.linalg.norm(a)
        P = rng.uniform(size=(per_plane, len(L))) * L
        P = P - np.outer((P @ a + b[j]) / (a @ a), a)  # onto the hyperplane
        for offset in offsets:
            for sign in (1.0, -1.0):
                out.append(P + sign * offset * L.max() * unit)
    P = np.vstack(out)
    return P[np.all((P >= 0) & (P <= L), axis=1)]


CONTAINS_CASES = {
    "paper-n3": (np.array([(2.0, 7.0), (2.0, 2.0), (13.0, 2.0), (8.0, 7.0)]), 3, 0.5),
    "star-8-n2": (make_polygon(8, False, 41), 2, 0.6),
    "star-7-n3": (make_polygon(7, False, 31), 3, 0.5),
    "convex-6-n4": (make_polygon(6, True, 32), 4, 0.3),
    "star-6-n4-mu0": (make_polygon(6, False, 19), 4, 0.0),
}


@pytest.mark.parametrize("case", list(CONTAINS_CASES))
def test_contains_agrees_with_the_direct_lp_away_from_the_boundary(case):
    vertices, n, mu = CONTAINS_CASES[case]
    analysis = gr.analyze(gr.Polygon(vertices), n, mu)
    fills = analysis.fill_fractions()
    rng = np.random.default_rng(7)
    checked = near = 0
    for index in spread_candidates(analysis, fills, 2):
        candidate = analysis.candidates[int(index)]
        edges = candidate.edges
        L = w.edge_lengths(vertices, edges)
        close = near_boundary_placements(vertices, edges, mu, rng)
        P = np.vstack([rng.uniform(size=(150, n)) * L, close])
        clear = w.boundary_distance(vertices, edges, mu, P) > BOUNDARY_MARGIN * L.max()
        P = P[clear]
        got = np.asarray(candidate.region.contains(P))
        want = w.graspable(vertices, edges, mu, P)
        bad = np.flatnonzero(got != want)
        assert bad.size == 0, f"{case} {edges}: " + "; ".join(
            f"l={P[i].tolist()} contains={got[i]} direct LP={want[i]}" for i in bad[:5]
        )
        checked += len(P)
        near += int(np.count_nonzero(w.boundary_distance(vertices, edges, mu, P) < 1e-3 * L.max()))
        assert 0 < np.count_nonzero(want) < len(P)
    assert checked > 300 and near > 40


# ------------------------------------------------------------------------------ 3. degenerate candidates
def assert_same_everywhere(vertices, n, mu, edges, volume):
    """Batched, per-candidate and (two fingers) exact-area volumes of ``edges`` all equal ``volume``."""
    batched = gr.analyze(gr.Polygon(vertices), n, mu)
    index = [c.edges for c in batched.candidates].index(tuple(edges))
    box = np.prod(w.edge_lengths(vertices, edges))
    single = gr.analyze(gr.Polygon(vertices), n, mu).candidate(edges)
    assert batched.volumes()[index] == pytest.approx(volume, abs=1e-12 * box)
    assert batched.fill_fractions()[index] == pytest.approx(volume / box, abs=1e-12)
    assert single.region.volume == pytest.approx(volume, abs=1e-12 * box)
    assert batched.force_closure_volumes()[index] == pytest.approx(single.force_closure_volume, abs=1e-9 * box)
    if n == 2:
        assert w.two_finger_area(vertices, edges, mu) == pytest.approx(volume, abs=1e-12 * box)
    return single


#: A step: edges 0 (bottom, x in [0, 2]) and 2 (the step, x in [2, 4]) face up, 4 (the top, from
#: (4, 3) to (0, 3)) faces down, 1 and 3 face left, 5 faces right.
STEP = np.array([(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (4.0, 1.0), (4.0, 3.0), (0.0, 3.0)])

#: Edge 2 runs along (-3, -4) / 5: with mu = 0.5 (tan of the cones' full angle 2 atan(0.5) is 4/3)
#: the cones of edges 0 and 2 meet in a single line, the generators (-0.5, 1) and (0.5, -1).
TANGENT_CONES = np.array([(0.0, 0.0), (6.0, 0.0), (6.0, 6.0), (3.0, 2.0)])


def test_a_single_span_vector_gives_a_segment_of_volume_zero():
    V, mu, edges = TANGENT_CONES, 0.5, (0, 2)
    candidate = assert_same_everywhere(V, 2, mu, edges, 0.0)
    assert candidate.span_vectors.shape[1] == 1 == w.span_rays(V, edges, mu).shape[1]
    assert candidate.force_closure_volume == 0.0
    # The region is the segment where the contacts are joined along (-0.5, 1): on it both the
    # library and the direct LP say graspable, off it (by 1e-3 of the edge) both say not.
    A, b, _ = w.boundary_functions(V, edges, mu)
    L = w.edge_lengths(V, edges)
    l1 = np.linspace(0, L[0], 41)
    l2 = -(b[0] + A[0, 0] * l1) / A[1, 0]
    on = np.column_stack([l1, l2])[(l2 > 1e-3) & (l2 < L[1] - 1e-3)]
    assert len(on) > 5
    assert np.all(candidate.region.contains(on)) and np.all(w.graspable(V, edges, mu, on))
    for shift in (1e-3, -1e-3):
        off = on + [0.0, shift * L[1]]
        assert not np.any(candidate.region.contains(off)) and not np.any(w.graspable(V, edges, mu, off))
    samples = np.random.default_rng(3).uniform(size=(500, 2)) * L
    assert not np.any(w.graspable(V, edges, mu, samples))  # measure zero: no sample hits it


def test_frictionless_fingers_on_a_rectangle_closed_forms():
    W, H = 5.0, 2.0
    V = w.rectangle(W, H)
    # Two fingers on opposite sides, mu = 0: the normals must be collinear, l_1 = W - l_2 (a
    # segment); the paper's k has two coordinates per finger whose generators coincide: J = 4.
    for edges, length in (((0, 2), W), ((1, 3), H)):
        candidate = assert_same_everywhere(V, 2, 0.0, edges, 0.0)
        assert candidate.span_vectors.shape[1] == 4 == w.span_rays(V, edges, 0.0).shape[1]
        s = np.linspace(0.05, 0.95, 7) * length
        on = np.column_stack([s, length - s])
        assert np.all(candidate.region.contains(on)) and np.all(w.graspable(V, edges, 0.0, on))
        off = on + [0.0, 1e-3 * length]
        assert not np.any(candidate.region.contains(off)) and not np.any(w.graspable(V, edges, 0.0, off))
    # Three fingers, mu = 0: the side finger can carry nothing, so the other two must be
    # collinear: measure zero, on every candidate.
    analysis = gr.analyze(gr.Polygon(V), 3, 0.0)
    assert [c.edges for c in analysis.candidates] == [(0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)]
    np.testing.assert_array_equal(analysis.volumes(), 0.0)
    for edges in [c.edges for c in analysis.candidates]:
        assert_same_everywhere(V, 3, 0.0, edges, 0.0)
    candidate = analysis.candidate((0, 1, 2))
    s = np.linspace(0.1, 0.9, 5)
    on = np.column_stack([s * W, s[::-1] * H, W - s * W])  # bottom and top collinear, side anywhere
    assert np.all(candidate.region.contains(on)) and np.all(w.graspable(V, (0, 1, 2), 0.0, on))
    # Four fingers, mu = 0: equal normal forces a on the bottom and top, b on the sides; the
    # moment is a (l_1 + l_3 - W) + b (l_2 + l_4 - H), so the region is
    # {(l_1 + l_3 - W)(l_2 + l_4 - H) <= 0}: both factors are symmetric about 0 on the box,
    # independent, so the fill fraction is exactly 1/2.
    candidate = assert_same_everywhere(V, 4, 0.0, (0, 1, 2, 3), 0.5 * W * W * H * H)
    P = np.random.default_rng(5).uniform(size=(400, 4)) * [W, H, W, H]
    product = (P[:, 0] + P[:, 2] - W) * (P[:, 1] + P[:, 3] - H)
    P, product = P[np.abs(product) > 1e-6], product[np.abs(product) > 1e-6]
    np.testing.assert_array_equal(candidate.region.contains(P), product <= 0)
    np.testing.assert_array_equal(w.graspable(V, (0, 1, 2, 3), 0.0, P), product <= 0)


def test_frictionless_three_fingers_need_concurrent_normals():
    # Three frictionless fingers balance only when their normal lines meet in a point: a codimension
    # one condition, volume 0 on every candidate of a polygon without parallel sides; at the
    # midpoints of an equilateral triangle's sides the normals meet at the centre.
    triangle = np.array([(0.0, 0.0), (1.0, 0.0), (0.5, np.sqrt(3) / 2)])
    candidate = assert_same_everywhere(triangle, 3, 0.0, (0, 1, 2), 0.0)
    mid = [[0.5, 0.5, 0.5]]
    assert candidate.region.contains(mid[0]) and w.graspable(triangle, (0, 1, 2), 0.0, mid)[0]
    vertices = make_polygon(9, False, 5)
    analysis = gr.analyze(gr.Polygon(vertices), 3, 0.0)
    assert len(analysis.candidates) > 10
    np.testing.assert_array_equal(analysis.volumes(), 0.0)
    np.testing.assert_array_equal([c.region.volume for c in gr.analyze(gr.Polygon(vertices), 3, 0.0).candidates], 0.0)


def test_frictionless_fingers_on_parallel_sides_of_a_step():
    # Parallel normals meet at infinity: three vertical frictionless forces, up at x_1 = l_1 and
    # x_2 = 2 + l_2, down at x_4 = 4 - l_4, balance iff x_4 is between x_1 and x_2 (a convex
    # combination), so l_4 ranges over a length x_2 - x_1 = 2 + l_2 - l_1 and the volume is
    # int_0^2 int_0^2 (2 + l_2 - l_1) = 8 of the box's 16. Nothing pushes sideways: no force
    # closure. A fourth finger on edge 1 (facing left, nothing opposes it) must carry nothing and
    # may be anywhere on its edge of length 1: volume 8 again, of a box of 16.
    for edges in ((0, 2, 4), (0, 1, 2, 4)):
        candidate = assert_same_everywhere(STEP, len(edges), 0.0, edges, 8.0)
        assert candidate.force_closure_volume == 0.0
    P = np.random.default_rng(4).uniform(size=(400, 3)) * [2.0, 2.0, 4.0]
    x1, x2, x4 = P[:, 0], 2 + P[:, 1], 4 - P[:, 2]
    margin = np.minimum(np.abs(x4 - x1), np.abs(x4 - x2))
    P, inside = P[margin > 1e-6], ((x1 <= x4) & (x4 <= x2))[margin > 1e-6]
    candidate = gr.analyze(gr.Polygon(STEP), 3, 0.0).candidate((0, 2, 4))
    np.testing.assert_array_equal(candidate.region.contains(P), inside)
    np.testing.assert_array_equal(w.graspable(STEP, (0, 2, 4), 0.0, P), inside)


def test_empty_and_single_point_regions():
    # Antiparallel normals (so screening passes) but the sides are 4 apart horizontally and 1
    # vertically: |x_1 - x_2| >= 4 > mu * 1 everywhere: empty.
    slanted = np.array([(0.0, 0.0), (1.0, 0.0), (6.0, 1.0), (5.0, 1.0)])
    candidate = assert_same_everywhere(slanted, 2, 0.1, (0, 2), 0.0)
    assert candidate.region.is_empty and len(candidate.region.pieces) == 0
    P = np.random.default_rng(2).uniform(size=(300, 2))
    assert not np.any(candidate.region.contains(P)) and not np.any(w.graspable(slanted, (0, 2), 0.1, P))
    table = gr.analyze(gr.Polygon(slanted), 2, 0.1).table(columns=["edges", "volume", "placement", "value"])
    row = [tuple(e) for e in table["edges"]].index((0, 2))
    assert table["volume"][row] == 0.0 and np.isnan(table["value"][row]) and np.all(np.isnan(table["placement"][row]))
    with pytest.raises(gr.NotGraspable):
        gr.optimal_placement(candidate)
    # Top side from (2.5, 1) to (1.5, 1): the contacts are at least 0.5 apart horizontally, at
    # l = (1, 1) only, and mu * H = 0.5: the region is that one corner of the box.
    touching = np.array([(0.0, 0.0), (1.0, 0.0), (2.5, 1.0), (1.5, 1.0)])
    candidate = assert_same_everywhere(touching, 2, 0.5, (0, 2), 0.0)
    assert not candidate.region.is_empty
    assert candidate.region.contains([1.0, 1.0]) and w.graspable(touching, (0, 2), 0.5, [[1.0, 1.0]])[0]
    near = [[0.999, 0.999], [1.0, 0.99], [0.99, 1.0]]
    assert not np.any(candidate.region.contains(near)) and not np.any(w.graspable(touching, (0, 2), 0.5, near))


@pytest.mark.parametrize("fingers", [2, 3, 4])
def test_large_friction_fills_the_rectangle(fingers):
    # On the W x H rectangle's long sides two fingers hold iff |l_1 + l_2 - W| <= mu H; the left
    # side is at most W, so every placement holds once mu >= W / H. With more fingers on other
    # sides too, those can carry nothing while the long-side pair holds: fill 1 as well.
    W, H = 4.0, 1.0
    V = w.rectangle(W, H)
    threshold = W / H
    for mu in (threshold, 1.5 * threshold, 40.0):
        analysis = gr.analyze(gr.Polygon(V), fingers, mu)
        fills = analysis.fill_fractions()
        for index, candidate in enumerate(analysis.candidates):
            if {0, 2} <= set(candidate.edges):
                assert fills[index] == pytest.approx(1.0, abs=1e-12), (mu, candidate.edges)
                assert analysis.volumes()[index] == pytest.approx(analysis.box_volumes()[index], rel=1e-12)
    # Just below the threshold, two fingers miss the two corner triangles of legs W - mu H.
    mu = 0.975 * threshold
    analysis = gr.analyze(gr.Polygon(V), 2, mu)
    index = [c.edges for c in analysis.candidates].index((0, 2))
    assert analysis.fill_fractions()[index] == pytest.approx(1 - (1 - mu * H / W) ** 2, abs=1e-12) and (
        analysis.fill_fractions()[index] < 1
    )


# ------------------------------------------------------------------------------ 4. the closed form
@pytest.mark.parametrize(
    ("W", "H", "mu"),
    [
        (4.0, 1.0, 0.3),
        (4.0, 1.0, 0.999),
        (4.0, 1.0, 4.0),
        (4.0, 1.0, 25.0),
        (2.0, 3.0, 0.5),
        (7.5, 2.5, 1.2),
        (4e-3, 1e-3, 0.05),
        (3e3, 1e3, 0.01),
    ],
)
def test_two_fingers_on_opposite_sides_of_a_rectangle_closed_form(W, H, mu):
    # Finger 1 on the bottom at x_1 = l_1, finger 2 on the top, whose edge runs from (W, H) to
    # (0, H), at x_2 = W - l_2: the forces must lie along the joining line, inside both cones,
    # |x_1 - x_2| <= mu H, i.e. |l_1 + l_2 - W| <= mu H; the area is W^2 - (W - mu H)^2 (or W^2).
    # The same on the left and right sides with W and H swapped.
    V = w.rectangle(W, H)
    analysis = gr.analyze(gr.Polygon(V), 2, mu)
    volumes = analysis.volumes()
    fills = analysis.fill_fractions()
    edges = [c.edges for c in analysis.candidates]
    for pair, length, distance in (((0, 2), W, H), ((1, 3), H, W)):
        want = w.opposite_edges_area(length, distance, mu)
        index = edges.index(pair)
        assert volumes[index] == pytest.approx(want, rel=1e-12), (pair, volumes[index], want)
        assert fills[index] == pytest.approx(want / length**2, rel=1e-12)
        assert analysis.candidates[index].region.volume == pytest.approx(want, rel=1e-12)


# ------------------------------------------------------------------------------ 5. the table
ALL_COLUMNS = ("edges", "J", "volume", "box_volume", "fill", "force_closure_volume", "placement", "value")
TABLE_CASES = {
    "star-7-n3": (make_polygon(7, False, 51), 3, 0.4, {}),
    "star-9-n2": (make_polygon(9, False, 52), 2, 0.6, {}),
    "star-9-n2-gravity": (make_polygon(9, False, 52), 2, 0.6, {"wrench": "gravity", "min_normal": 0.5}),
    "rectangle-n3": (w.rectangle(4.0, 1.0), 3, 0.2, {}),
    # Frictionless on a step: regions of positive volume where nothing is in force closure.
    "step-n3-mu0": (STEP, 3, 0.0, {}),
}


def table_options(vertices, options):
    options = dict(options)
    if options.get("wrench") == "gravity":  # unit weight at the centroid; torque about the origin
        c = gr.Polygon(vertices).centroid
        options["wrench"] = (0.0, -1.0, -float(c[0]))
    return options


def deep_inside(vertices, edges, mu, rng, count, margin=1e-3):
    """Up to ``count`` graspable placements (by the direct LP) farther than ``margin`` (times the
    longest edge) from the boundary."""
    L = w.edge_lengths(vertices, edges)
    P = rng.uniform(size=(200, len(L))) * L
    P = P[w.boundary_distance(vertices, edges, mu, P) > margin * L.max()]
    return P[w.graspable(vertices, edges, mu, P)][:count]


@pytest.mark.parametrize("case", list(TABLE_CASES))
def test_table_columns_agree_with_the_per_candidate_methods(case):
    vertices, n, mu, options = TABLE_CASES[case]
    options = table_options(vertices, options)
    analysis = gr.analyze(gr.Polygon(vertices), n, mu)
    table = analysis.table(columns=ALL_COLUMNS, **options)
    single = gr.analyze(gr.Polygon(vertices), n, mu)
    m = len(single.candidates)
    assert set(table) == set(ALL_COLUMNS) and table.rows == m
    assert table["edges"].shape == table["placement"].shape == (m, n)
    np.testing.assert_array_equal(table["edges"], [c.edges for c in single.candidates])
    np.testing.assert_array_equal(table["J"], [c.span_vectors.shape[1] for c in single.candidates])
    np.testing.assert_array_equal(table["J"], [w.span_rays(vertices, c.edges, mu).shape[1] for c in single.candidates])
    boxes = np.array([np.prod(w.edge_lengths(vertices, c.edges)) for c in single.candidates])
    np.testing.assert_allclose(table["box_volume"], boxes, rtol=1e-12)
    assert_close_to_box(table["volume"], [c.region.volume for c in single.candidates], boxes)
    assert_close_to_box(table["fill"], [c.region.fill_fraction for c in single.candidates], 1.0, what="fill")
    closure = np.array([c.force_closure_volume for c in single.candidates])
    assert_close_to_box(table["force_closure_volume"], closure, boxes, what="force-closure volume")
    assert_close_to_box(analysis.force_closure_volumes(), closure, boxes, what="force-closure volume")
    rng = np.random.default_rng(9)
    wrench = options.get("wrench", (0.0, 0.0, 0.0))
    min_normal = options.get("min_normal", 1.0)
    placed = 0
    for row, candidate in enumerate(single.candidates):
        edges = candidate.edges
        # Force closure: the volume is the region's or 0; check it by the closure LP deep inside.
        deep = deep_inside(vertices, edges, mu, rng, 3)
        if table["volume"][row] > 0 and len(deep):
            margins, ranks = w.closure_margin(vertices, edges, mu, deep)
            in_closure = (margins > 1e-9) & (ranks == 3)
            assert np.all(in_closure == (closure[row] > 0)), (edges, margins, ranks, closure[row])
        value, placement = table["value"][row], table["placement"][row]
        if np.isnan(value):
            assert np.all(np.isnan(placement))
            with pytest.raises(gr.NotGraspable):
                gr.optimal_placement(candidate, **options)
            for l in deep:  # no forces with every normal force >= min_normal hold it
                residual, _ = w.support_residual(vertices, edges, mu, l, min_normal=min_normal, wrench=wrench)
                assert residual > 1e3 * w.SUPPORT_RTOL, (edges, l, residual)
            continue
        placed += 1
        L = w.edge_lengths(vertices, edges)
        assert np.all((placement >= -1e-9 * L) & (placement <= L * (1 + 1e-9))), (edges, placement)
        residual, _ = w.support_residual(vertices, edges, mu, placement, min_normal=min_normal, wrench=wrench)
        assert residual <= w.SUPPORT_RTOL, (edges, placement, residual)
        best = gr.optimal_placement(candidate, **options)
        assert value <= best.value * (1 + 1e-6), (edges, value, best.value)
        # The value is the least |F| at that placement (our own QP), and no better at our own
        # graspable placements (the optimum is global).
        assert min_force_norm_at(vertices, edges, mu, placement, min_normal, wrench) == pytest.approx(value, rel=1e-6)
        for l in deep[:2]:
            assert min_force_norm_at(vertices, edges, mu, l, min_normal, wrench) >= value * (1 - 1e-6), (edges, l)
    assert placed >= (2 if case == "step-n3-mu0" else m // 2)


def min_force_norm_at(vertices, edges, mu, l, min_normal, wrench):
    return w.min_force_norm(vertices, edges, mu, l, min_normal=min_normal, wrench=wrench)


SORT_COLUMN = {"volume": "volume", "fill": "fill", "closure": "force_closure_volume", "J": "J"}
NUMBER_COLUMNS = ("J", "volume", "box_volume", "fill", "force_closure_volume")


@pytest.mark.parametrize("sort", [None, "volume", "fill", "closure", "J"])
def test_table_sort_nonempty_and_limit_do_what_the_docstring_says(sort):
    vertices, n, mu = make_polygon(12, False, 61), 3, 0.3
    analysis = gr.analyze(gr.Polygon(vertices), n, mu)
    columns = ["edges", *NUMBER_COLUMNS]
    base = analysis.table(columns=columns)
    base_rows = {tuple(e): i for i, e in enumerate(base["edges"].tolist())}
    m = base.rows
    assert 0 < np.count_nonzero(base["volume"] == 0) < m  # some empty regions, to filter out
    for nonempty in (False, True):
        keep = base["volume"] > 0 if nonempty else np.ones(m, dtype=bool)
        for limit in (None, 7, 10**6):
            got = analysis.table(columns=columns, sort=sort, nonempty=nonempty, limit=limit)
            rows = [base_rows[tuple(e)] for e in got["edges"].tolist()]
            assert len(set(rows)) == len(rows)
            for name in NUMBER_COLUMNS:  # every row carries its own candidate's numbers
                np.testing.assert_array_equal(got[name], base[name][rows])
            expected_count = np.count_nonzero(keep) if limit is None else min(limit, np.count_nonzero(keep))
            assert got.rows == expected_count and all(keep[rows])
            if sort is None:  # candidate order, filtered, cut
                assert rows == np.flatnonzero(keep)[:expected_count].tolist()
            else:  # largest first; the cut keeps the largest keys
                key = base[SORT_COLUMN[sort]]
                assert np.all(np.diff(key[rows]) <= 0)
                np.testing.assert_array_equal(key[rows], -np.sort(-key[keep])[:expected_count])
            if limit is None:
                assert sorted(rows) == np.flatnonzero(keep).tolist()


def test_arrow_and_pandas_give_the_same_numbers():
    vertices = make_polygon(8, False, 71)
    analysis = gr.analyze(gr.Polygon(vertices), 3, 0.5)
    table = analysis.table(columns=ALL_COLUMNS, sort="volume", limit=12)
    n = table["edges"].shape[1]
    arrow = table.to_arrow()
    assert arrow.num_rows == table.rows and set(arrow.column_names) == set(table)
    for name in table:
        column = np.array(arrow.column(name).to_pylist(), dtype=table[name].dtype)
        np.testing.assert_array_equal(column, table[name], err_msg=name)
    frame = table.to_pandas()
    flat = table.flat()
    assert list(frame.columns) == list(flat) and len(frame) == table.rows
    for name in flat:
        np.testing.assert_array_equal(frame[name].to_numpy(), flat[name], err_msg=name)
    for i in range(n):
        np.testing.assert_array_equal(flat[f"edge_{i}"], table["edges"][:, i])
        np.testing.assert_array_equal(flat[f"l_{i}"], table["placement"][:, i])
    for name in ("J", "volume", "box_volume", "fill", "force_closure_volume", "value"):
        np.testing.assert_array_equal(flat[name], table[name])
    dicts = table.to_dicts()
    assert len(dicts) == table.rows
    for row, record in enumerate(dicts):
        assert tuple(record["edges"]) == tuple(table["edges"][row])
        assert record["volume"] == table["volume"][row] and record["J"] == table["J"][row]


# ------------------------------------------------------------------------------ 6. scale invariance
SCALE_CASES = {
    "star-9-n3": (make_polygon(9, False, 81), 3, 0.45),
    "convex-12-n2": (make_polygon(12, True, 82), 2, 0.3),
    "star-6-n4": (make_polygon(6, False, 83), 4, 0.5),
}


@pytest.mark.parametrize("scale", [1e-3, 1e3])
@pytest.mark.parametrize("case", list(SCALE_CASES))
def test_volumes_scale_as_s_to_the_n_and_fill_fractions_do_not_change(case, scale):
    vertices, n, mu = SCALE_CASES[case]
    base = gr.analyze(gr.Polygon(vertices), n, mu)
    angle = 0.7
    rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    moved = scale * (vertices @ rotation.T + [2.5, -1.75])
    other = gr.analyze(gr.Polygon(moved), n, mu)
    assert [c.edges for c in other.candidates] == [c.edges for c in base.candidates]
    boxes = base.box_volumes()
    assert np.any(base.volumes() > 0)
    np.testing.assert_allclose(other.box_volumes() / scale**n, boxes, rtol=1e-12)
    assert_close_to_box(other.volumes() / scale**n, base.volumes(), boxes)
    assert_close_to_box(other.fill_fractions(), base.fill_fractions(), 1.0, what="fill")
    assert_close_to_box(other.force_closure_volumes() / scale**n, base.force_closure_volumes(), boxes)
