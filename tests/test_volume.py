"""graspregion.volume: exact failing-set volumes, one region or many, against independent oracles.

The oracles never import graspregion: exact rational arithmetic on the oracle's own hyperplanes
(``oracles.exact`` on ``oracles.cones``), scipy's HalfspaceIntersection and ConvexHull, and a Monte
Carlo estimate labelled by the direct contact-force LP.
"""

import json
from fractions import Fraction
from pathlib import Path

import numpy as np
import oracles as o
import pytest
from helpers import PAPER_VERTICES, integrated_volume, random_polygon
from oracles.exact import exact_polytope_volume
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection

import graspregion as gr
from graspregion.contact import contact_batch
from graspregion.hyperplanes import boundary_hyperplanes_batch
from graspregion.polytope import solve_small, solve_small_det
from graspregion.volume import (
    _implied,
    _polygon_areas,
    failing_volumes,
    polytope_volumes,
    region_fill_fraction,
    region_volume,
    region_volumes,
)

CASES = Path("/work/shared/cases")


def polygon(kind, d, seed, *, clockwise=False, scale=1.0):
    vertices = random_polygon(
        np.random.default_rng(seed), d, convex=kind == "convex", angles="sorted" if kind == "convex" else "sectors"
    )
    return gr.Polygon(scale * (vertices[::-1] if clockwise else vertices))


def candidates(shape, n, mu, sample=None, seed=0):
    combos = gr.screen(shape, n, mu).array.astype(np.intp)
    if sample is not None and len(combos) > sample:
        combos = combos[np.sort(np.random.default_rng(seed).choice(len(combos), sample, replace=False))]
    return combos


def batched(shape, combos, mu):
    batch = boundary_hyperplanes_batch(contact_batch(shape, combos, mu))
    lengths = shape.edge_lengths[combos]
    return batch, lengths, region_volumes(batch.A, batch.b, batch.mask, lengths, shape.size)


def exact_volume(shape, edges, mu):
    """Exact rational volume from the oracle's own span vectors and hyperplanes."""
    H, A, b = o.oracle_hyperplanes(shape.vertices, tuple(int(e) for e in edges), mu)
    lengths = shape.edge_lengths[list(edges)]
    if H.shape[1] == 0:
        return 0.0, float(np.prod(lengths))
    return float(o.exact_region_volume(A, b, lengths)), float(np.prod(lengths))


@pytest.mark.parametrize(
    ("kind", "d", "n", "mu"), [("star", 6, 2, 0.5), ("convex", 6, 3, 0.4), ("star", 6, 3, 0.0), ("star", 7, 3, 1.5)]
)
def test_volumes_equal_exact_rational_arithmetic(kind, d, n, mu):
    shape = polygon(kind, d, 5)
    combos = candidates(shape, n, mu, sample=8)
    _, _, volumes = batched(shape, combos, mu)
    for k, edges in enumerate(combos):
        exact, box = exact_volume(shape, edges, mu)
        exact = 0.0 if exact <= 1e-12 * box else exact
        assert abs(volumes[k] - exact) <= 1e-12 * box, tuple(edges)
        region = gr.Candidate(shape, tuple(int(e) for e in edges), mu).region
        assert abs(region.volume - exact) <= 1e-12 * box


@pytest.mark.parametrize("mu", [1e-4, 1e-6, 1e-8])
def test_small_mu_against_exact(mu):
    """Every hyperplane within O(mu) of one surface, vertices in clusters ~1e-9 of the size wide:
    the old Qhull volumes were off by 1e-9 to 3e-8 of the box here."""
    shape = gr.Polygon(random_polygon(np.random.default_rng(11), 5, convex=True, angles="sorted") * 1e3)
    for edges in candidates(shape, 3, mu):
        exact, box = exact_volume(shape, edges, mu)
        got = gr.Candidate(shape, tuple(int(e) for e in edges), mu).region.volume
        assert abs(got - exact) <= 1e-10 * box


def test_four_fingers_at_tiny_mu_where_qhull_failed():
    """4 fingers, mu = 1e-8, a random pentagon scaled by 1e3: Qhull raised on the flat failing sets."""
    shape = gr.Polygon(random_polygon(np.random.default_rng(11), 5, convex=True, angles="sorted") * 1e3)
    combos = candidates(shape, 4, 1e-8)
    _, _, volumes = batched(shape, combos, 1e-8)
    for k in range(min(2, len(combos))):  # exact 4-D enumeration is slow
        exact, box = exact_volume(shape, combos[k], 1e-8)
        assert abs(volumes[k] - exact) <= 1e-10 * box


@pytest.mark.parametrize(
    ("seed", "d", "scale", "edges"),
    [(1, 5, 1.0, (0, 1, 2, 3)), (0, 5, 1e3, (0, 2, 3, 4)), (2, 7, 1.0, (1, 3, 4, 6))],
    ids=["pentagon-1-was-zero", "pentagon-0-scaled-1e3", "heptagon-2"],
)
def test_four_fingers_at_mu_1e_8_against_exact(seed, d, scale, edges):
    """Issue 11: at mu = 1e-8 distinct vertices of a failing set lie 1e-8 apart and ~1e-16 off each
    other's constraints (once counted as incidences: a failing set of 1.14 boxes, a volume of 0), and
    systems with determinants below 1e-10 were "solved" to det * x (vertices near the corner). The
    volumes were 0.0, 0.314-0.377 and 0.1129 where the exact ones are 0.1142, 0.41835 and 0.1421."""
    shape = gr.Polygon(random_polygon(np.random.default_rng(seed), d) * scale)
    exact, box = exact_volume(shape, edges, 1e-8)
    assert exact > 0.3 * box  # the sets that went wrong are far from empty or full
    assert abs(gr.Candidate(shape, edges, 1e-8).region.volume - exact) <= 1e-10 * box
    combos = np.array([edges])
    _, _, volumes = batched(shape, combos, 1e-8)
    assert abs(volumes[0] - exact) <= 1e-10 * box
    analysis = gr.analyze(shape, 4, 1e-8)
    index = [tuple(c.edges) for c in analysis.candidates].index(edges)
    assert abs(analysis.volumes()[index] - exact) <= 1e-10 * box


def test_four_fingers_at_mu_1e_8_reversed_heptagon_against_integral():
    """Issue 11, the same heptagon clockwise: every candidate's volume (batched and one by one)
    against the integral over its own hyperplanes (candidate (1, 2, 4, 6) gave 0.1144 for 0.1421)."""
    shape = gr.Polygon(random_polygon(np.random.default_rng(2), 7)[::-1])
    analysis = gr.analyze(shape, 4, 1e-8)
    assert (1, 2, 4, 6) in [tuple(c.edges) for c in analysis.candidates]
    for candidate, volume in zip(analysis.candidates, analysis.volumes(), strict=True):
        A, b = candidate.hyperplanes
        lengths = np.asarray(candidate.region.lengths)
        box = float(np.prod(lengths))
        reference = integrated_volume(A, b, lengths, samples=8000)
        assert abs(volume - reference) <= 1e-3 * box, candidate.edges
        assert abs(candidate.region.volume - volume) <= 1e-12 * box


def test_a_regular_system_with_a_tiny_determinant_is_solved():
    """A 3x3 vertex system of the heptagon's failing set at mu = 1e-8 (two rows 2e-10 apart,
    determinant 7e-11 < SINGULAR_RTOL): solved with the caller's threshold it is the exact
    solution to its condition (7e9) times rounding, not det * x; with SINGULAR_RTOL it is singular."""
    M = np.array(
        [
            [0.02030874434454808, 0.7106270329157915, 0.0],
            [0.7181765506402528, 0.1823635442405066, 0.6715400061370204],
            [0.020308744502155494, 0.7106270331302552, 0.0],
        ]
    )
    r = np.array([0.0689610112494875, 0.9241301336580262, 0.06896101127029963])
    F = [[Fraction(float(v)) for v in row] for row in M]

    def det3(rows):  # cyclic cofactor expansion along the first row, in fractions
        return sum(
            rows[0][k] * (rows[1][(k + 1) % 3] * rows[2][(k + 2) % 3] - rows[1][(k + 2) % 3] * rows[2][(k + 1) % 3])
            for k in range(3)
        )

    D = det3(F)
    exact = np.array(
        [float(det3([[Fraction(float(r[i])) if j == col else F[i][j] for j in range(3)] for i in range(3)]) / D)
         for col in range(3)]
    )  # fmt: skip
    x, regular, det = solve_small_det(M[None], r[None], 1e-15)
    assert regular[0] and abs(det[0] - float(D)) <= 1e-15  # rounding of products of order 1
    assert np.max(np.abs(x[0] - exact)) <= 7e9 * 1e-15 * np.max(np.abs(exact))
    assert not solve_small(M[None], r[None])[1][0]


@pytest.mark.parametrize("n", [2, 3, 4])
def test_failing_sets_of_one_row_against_exact_rationals(n):
    """A failing set that keeps one row has its own closed-form path (nested exact quadrature over
    the unit box); against exact rational arithmetic on rows with zero, tiny and ordinary
    coefficients, both sides of the hyperplane, cutting the box anywhere."""
    rng = np.random.default_rng(100 + n)
    cases = []
    for trial in range(12 if n < 4 else 8):
        a = rng.uniform(0.05, 1.0, n)
        if trial % 3 == 1:
            a[rng.integers(n)] = 0.0
        if trial % 3 == 2:
            a[rng.integers(n)] = 1e-9
        L = rng.uniform(0.3, 2.0, n)
        b = -rng.uniform(0.02, 0.98) * float(a @ L)
        cases.append((a, b, L))
    A = np.array([a[:, None] for a, _, _ in cases])  # (K, n, 1)
    b = np.array([[b] for _, b, _ in cases])
    lengths = np.array([L for _, _, L in cases])
    down, up, box = failing_volumes(A, b, np.ones((len(cases), 1), dtype=bool), lengths, 1.0)
    for k, (a, offset, L) in enumerate(cases):
        box_rows = [[Fraction(-1 if j == i else 0) for j in range(n)] for i in range(n)]
        box_rows += [[Fraction(1 if j == i else 0) for j in range(n)] for i in range(n)]
        box_offsets = [Fraction(0)] * n + [Fraction(float(x)) for x in L]
        row = [Fraction(float(x)) for x in a]
        below = exact_polytope_volume(box_rows + [row], box_offsets + [-Fraction(float(offset))])
        above = exact_polytope_volume(box_rows + [[-x for x in row]], box_offsets + [Fraction(float(offset))])
        assert abs(down[k] * box[k] - float(below)) <= 1e-12 * box[k], (k, a, offset, L)
        assert abs(up[k] * box[k] - float(above)) <= 1e-12 * box[k], (k, a, offset, L)


def test_down_closed_polygons_against_exact_rationals():
    """The 2-D slices of 3-D failing sets have their own exact path (trapezoids on every
    breakpoint); against exact rational arithmetic with up to 5 rows, rows parallel to an axis or
    to each other, duplicated rows, negative offsets (empty) and rows that do not cut."""
    rng = np.random.default_rng(7)
    polygons = []
    for trial in range(60):
        h = 1 + trial % 5
        a = rng.uniform(0.0, 1.0, (h, 2))
        L = rng.uniform(0.5, 2.0, 2)
        c = rng.uniform(0.05, 1.0, h) * (a @ L) * 1.1
        kind = trial % 6
        if kind == 1:
            a[0, 1] = 0.0  # a bound on y_1 alone
        elif kind == 2:
            a[0, 0] = 0.0  # on y_2 alone
        elif kind == 3 and h > 1:
            a[1], c[1] = 2.0 * a[0], 2.0 * c[0] * 1.01  # parallel
        elif kind == 4 and h > 1:
            a[1], c[1] = a[0], c[0]  # duplicated
        elif kind == 5:
            c[0] = -0.1  # empty
        polygons.append((a, c, L))
    for h in range(1, 6):
        group = [p for p in polygons if len(p[0]) == h]
        a = np.array([p[0] for p in group])
        c = np.array([p[1] for p in group])
        L = np.array([p[2] for p in group])
        areas = polytope_volumes(a, c, L)
        for k, (rows, offsets, lengths) in enumerate(group):
            A = [
                [Fraction(-1), Fraction(0)],
                [Fraction(0), Fraction(-1)],
                [Fraction(1), Fraction(0)],
                [Fraction(0), Fraction(1)],
            ]
            b = [Fraction(0), Fraction(0), Fraction(float(lengths[0])), Fraction(float(lengths[1]))]
            A += [[Fraction(float(x)) for x in row] for row in rows]
            b += [Fraction(float(x)) for x in offsets]
            exact = float(exact_polytope_volume(A, b))
            assert abs(areas[k] - exact) <= 1e-13 * float(np.prod(lengths)), (h, k, rows, offsets, lengths)


def exact_down_closed(rows, offsets, lengths, sign=1):
    """``vol{0 <= y <= L : sign a_j . y <= sign c_j}`` in rational arithmetic, from the float data."""
    n = len(lengths)
    A = [[Fraction(-1 if j == i else 0) for j in range(n)] for i in range(n)]
    A += [[Fraction(1 if j == i else 0) for j in range(n)] for i in range(n)]
    b = [Fraction(0)] * n + [Fraction(float(x)) for x in lengths]
    A += [[sign * Fraction(float(x)) for x in row] for row in rows]
    b += [sign * Fraction(float(x)) for x in offsets]
    return float(exact_polytope_volume(A, b))


def check_failing_sets(cases, rtol):
    """Both failing sets of each case (rows ``(h, n)`` >= 0, offsets, lengths), batched, against exact rationals.

    ``failing_volumes`` on ``A = rows.T`` and ``b = -c`` measures ``{a . l <= c}`` and ``{a . l >= c}``.
    """
    h = max(len(rows) for rows, _, _ in cases)
    n = len(cases[0][2])
    K = len(cases)
    A, b, mask = np.zeros((K, n, h)), np.zeros((K, h)), np.zeros((K, h), dtype=bool)
    for k, (rows, offsets, _) in enumerate(cases):
        A[k, :, : len(rows)] = np.asarray(rows).T
        b[k, : len(rows)] = -np.asarray(offsets)
        mask[k, : len(rows)] = True
    lengths = np.array([L for _, _, L in cases])
    down, up, box = failing_volumes(A, b, mask, lengths, 1.0)
    for k, (rows, offsets, L) in enumerate(cases):
        for got, sign in ((down[k], 1), (up[k], -1)):
            exact = exact_down_closed(rows, offsets, L, sign)
            assert abs(got * box[k] - exact) <= rtol * box[k], (k, sign, rows, offsets, L, got * box[k], exact)


def three_dimensional_sets(rng, count):
    """Failing sets in 3 dimensions of every kind the batched paths tell apart (see the test)."""
    cases = []
    for trial in range(count):
        h = 2 + trial % 5
        rows = rng.uniform(0.0, 1.0, (h, 3))
        L = rng.uniform(0.4, 2.0, 3)
        offsets = rng.uniform(0.1, 0.9, h) * (rows @ L)
        kind = trial % 8
        if kind == 1:
            rows[:, 2] = 0.0  # no row uses y_3: a polygon times L_3
        elif kind == 2:
            rows[0, 1:] = 0.0  # a bound on y_1 alone
            rows[1, 0] = 0.0  # a row of a span vector on two fingers
        elif kind == 3:
            rows[1], offsets[1] = rows[0], offsets[0]  # duplicated
        elif kind == 4:
            rows[1], offsets[1] = 3.0 * rows[0], 3.0 * offsets[0] * 1.05  # a farther parallel copy
        elif kind == 5:
            turn = rng.normal(size=3)
            rows[1] = np.abs(rows[0] + 1e-5 * turn / np.linalg.norm(turn))  # nearly parallel, sine ~1e-5
            offsets[1] = rows[1] @ (0.5 * L)
        elif kind == 6:
            offsets[0] = rows[0] @ (L * np.array([1.0, 0.0, 1.0]))  # through a vertex of the box
        elif kind == 7:
            rows[1] = np.abs(rows[0] + 3e-3 * rng.normal(size=3))  # at a sine just above FACET_SINE
            offsets[1] = offsets[0] * 1.001
        cases.append((rows, offsets, L))
    return cases


def test_three_dimensional_failing_sets_against_exact_rationals():
    """3-D failing sets with 2 to 6 rows (3 fingers): wide ones by the facet formula, nearly
    parallel ones (duplicated, parallel copies, sine 1e-5) after every pair's implication test by
    slicing, ones no row of which uses a coordinate by trapezoids; through box vertices too."""
    rng = np.random.default_rng(31)
    check_failing_sets(three_dimensional_sets(rng, 48), 1e-13)


def test_four_dimensional_sets_with_an_unused_coordinate_against_exact_rationals():
    """4-finger failing sets whose rows leave a coordinate unused (common: span vectors on two or
    three fingers) are measured in 3 dimensions (the facet formula); the rest by triangulation."""
    rng = np.random.default_rng(32)
    cases = []
    for trial in range(16):
        h = 2 + trial % 3
        rows = rng.uniform(0.0, 1.0, (h, 4))
        if trial % 2 == 0:
            rows[:, trial % 4] = 0.0
        L = rng.uniform(0.4, 2.0, 4)
        cases.append((rows, rng.uniform(0.15, 0.85, h) * (rows @ L), L))
    check_failing_sets(cases, 1e-12)


def test_polygon_areas_against_exact_rationals():
    """The projected facets' areas: half-planes of every sign in the unit square, with parallel,
    vertical, horizontal, nearly vertical and redundant lines, and empty polygons."""
    rng = np.random.default_rng(33)
    M, m = 40, 5
    alpha, beta = rng.normal(size=(M, m)), rng.normal(size=(M, m))
    gamma = rng.uniform(-0.2, 1.0, (M, m))
    beta[1::5, 0] = 0.0  # vertical
    alpha[2::5, 1] = 0.0  # horizontal
    alpha[3::5, 2], beta[3::5, 2] = 1.0, 1e-17  # nearly vertical: taken as vertical
    alpha[4::5, 3], beta[4::5, 3], gamma[4::5, 3] = 2 * alpha[4::5, 4], 2 * beta[4::5, 4], 3 * gamma[4::5, 4]
    gamma[7, :] = -5.0  # empty
    areas = _polygon_areas(alpha, beta, gamma)
    for k in range(M):
        A = [
            [Fraction(-1), Fraction(0)],
            [Fraction(0), Fraction(-1)],
            [Fraction(1), Fraction(0)],
            [Fraction(0), Fraction(1)],
        ]
        b = [Fraction(0), Fraction(0), Fraction(1), Fraction(1)]
        A += [[Fraction(float(x)), Fraction(float(y))] for x, y in zip(alpha[k], beta[k])]
        b += [Fraction(float(g)) for g in gamma[k]]
        assert abs(areas[k] - float(exact_polytope_volume(A, b))) <= 1e-14, k
    assert areas[7] == 0.0 and (areas > 0).sum() >= M // 2  # the cases are not all empty


def test_implied_rows_against_linear_programming():
    """A row is dropped as implied by another only when the LP max{a_j . y : 0 <= y <= L,
    a_k . y <= c_k} (scipy's HiGHS) is below c_j, and is dropped whenever it is clearly below."""
    rng = np.random.default_rng(34)
    for n in (2, 3, 4):
        N = 60
        aj, ak = rng.uniform(0.0, 1.0, (N, n)), rng.uniform(0.0, 1.0, (N, n))
        ak[::4, rng.integers(n)] = 0.0
        aj[1::4, rng.integers(n)] = 0.0
        L = rng.uniform(0.3, 2.0, (N, n))
        ck = rng.uniform(0.1, 1.0, N) * np.sum(ak * L, axis=1)
        cj = rng.uniform(0.1, 1.0, N) * np.sum(aj * L, axis=1)
        implied = _implied(aj, ak, cj, ck, L)
        for k in range(N):
            best = -linprog(-aj[k], A_ub=ak[k][None], b_ub=[ck[k]], bounds=list(zip(np.zeros(n), L[k]))).fun
            if implied[k]:
                assert best < cj[k] + 1e-9, (n, k)
            elif best < cj[k] - 1e-9:
                raise AssertionError(f"row not dropped though implied: n={n}, k={k}, {best} < {cj[k]}")
        assert 0 < implied.sum() < N, n  # both outcomes are exercised


def scipy_failing_volume(A, b, L, sign):
    """vol({sign g_j >= 0} ∩ box) by HalfspaceIntersection + ConvexHull; None when too thin for Qhull."""
    n = len(L)
    rows = np.vstack([-sign * A.T, -np.eye(n), np.eye(n)])
    offsets = np.concatenate([sign * b, np.zeros(n), L])
    norms = np.linalg.norm(rows, axis=1)
    rows, offsets = rows / norms[:, None], offsets / norms
    centre = linprog(
        np.r_[np.zeros(n), -1.0], A_ub=np.hstack([rows, np.ones((len(rows), 1))]), b_ub=offsets,
        bounds=[(None, None)] * n + [(0, None)],
    )  # fmt: skip
    if centre.status != 0 or centre.x[-1] < 1e-6 * max(L):
        return None
    points = HalfspaceIntersection(np.hstack([rows, -offsets[:, None]]), centre.x[:n]).intersections
    return ConvexHull(points).volume


def test_failing_sets_against_scipy_halfspace_intersection():
    shape = polygon("star", 10, 4)
    sign = 1.0 if shape.is_counterclockwise else -1.0
    checked = 0
    for n, mu in [(3, 0.5), (3, 1.5), (4, 0.4)]:
        combos = candidates(shape, n, mu, sample=25)
        batch, lengths, _ = batched(shape, combos, mu)
        down, up, box = failing_volumes(batch.A, batch.b, batch.mask, lengths, shape.size)
        for k in range(len(combos)):
            _, A, b = o.oracle_hyperplanes(shape.vertices, tuple(int(e) for e in combos[k]), mu)
            for fraction, direction in ((down[k], -sign), (up[k], sign)):
                reference = scipy_failing_volume(A, b, lengths[k], direction)
                if reference is not None:
                    assert abs(fraction * box[k] - reference) <= 1e-9 * box[k]
                    checked += 1
    assert checked > 10


def test_monte_carlo_with_the_direct_contact_force_lp():
    shape = gr.Polygon(PAPER_VERTICES)
    rng = np.random.default_rng(4)
    combos = candidates(shape, 3, 0.5)
    _, _, volumes = batched(shape, combos, 0.5)
    for k in np.argsort(-volumes)[:2]:
        estimate, error = o.monte_carlo_volume(shape.vertices, tuple(int(e) for e in combos[k]), 0.5, 3000, rng)
        assert abs(estimate - volumes[k]) <= 4.5 * error + 1e-9


def test_the_case_where_cdd_drops_vertices():
    """pycddlib (float) finds 5 of the 7 vertices of {all g_j >= 0} and a volume of 1.474; it is 3.893."""
    case = json.loads((CASES / "cdd_drops_vertices.json").read_text())
    shape = gr.Polygon(case["vertices"])
    edges = tuple(case["edges"])
    _, A, b = o.oracle_hyperplanes(shape.vertices, edges, case["mu"])
    lengths = shape.edge_lengths[list(edges)]
    reference = scipy_failing_volume(A, b, lengths, 1.0)
    batch, L, _ = batched(shape, np.array([edges]), case["mu"])
    down, up, box = failing_volumes(batch.A, batch.b, batch.mask, L, shape.size)
    assert shape.is_counterclockwise
    assert abs(up[0] * box[0] - reference) < 1e-9 and abs(reference - 3.893146447190899) < 1e-6
    exact, box = exact_volume(shape, edges, case["mu"])
    assert abs(gr.Candidate(shape, edges, case["mu"]).region.volume - exact) < 1e-9 * box


@pytest.mark.parametrize(("d", "n", "mu"), [(100, 3, 0.5), (1000, 2, 0.3), (20, 4, 0.4), (12, 5, 0.4)])
def test_batched_and_one_at_a_time_agree_on_large_objects(d, n, mu):
    shape = gr.Polygon(random_polygon(np.random.default_rng(0), d))
    combos = candidates(shape, n, mu, sample=120 if n < 4 else 30, seed=3)
    batch, lengths, volumes = batched(shape, combos, mu)
    for k in range(len(combos)):
        J = batch.J[k]
        one = region_volume(batch.A[k, :, :J], batch.b[k, :J], lengths[k], shape.size)
        assert abs(one - volumes[k]) <= 1e-12 * np.prod(lengths[k])
    for k in range(min(4, len(combos))):  # and the oracle, on a few
        if n <= 3:
            exact, box = exact_volume(shape, combos[k], mu)
            assert abs(volumes[k] - exact) <= 1e-10 * box


def test_degenerate_regions():
    L = np.array([1.0, 2.0, 0.5])
    A = np.array([[0.3], [0.5], [0.2]])
    for b in (-0.4, 0.0, -0.95, 1.0, -2.0):  # J = 1: a plane, or nothing, in the box
        assert region_volume(A, np.array([b]), L, 1.0) == 0.0
        assert region_volumes(A[None], np.array([[b]]), np.ones((1, 1), bool), L[None], 1.0)[0] == 0.0
    A2, L2 = np.array([[1.0, 1.0], [1.0, 2.0]]), np.array([1.0, 1.0])
    for b in (np.array([-5.0, -5.0]), np.array([5.0, 5.0])):  # every placement fails
        assert region_volume(A2, b, L2, 1.0) == 0.0
    # g_1 = x + y - 1 and g_2 = x + 2y - 1.5 in the unit square, by hand: the lines cross at
    # (0.5, 0.5); below both is 0.3125 + 0.125, above both 0.125 + 0.3125, so 1 - 0.875 = 1/8.
    b = np.array([-1.0, -1.5])
    assert region_volume(A2, b, L2, 1.0) == pytest.approx(0.125, abs=1e-15)
    # Two hyperplanes through the box's corner 0: the failing set {g <= 0} is a point, measure zero.
    A3 = np.array([[1.0, 2.0], [1.0, 1.0], [1.0, 3.0]])
    assert region_volume(A3, np.zeros(2), np.ones(3), 1.0) == 0.0
    # Identical hyperplanes (as mu = 0 gives): the region is one plane, measure zero.
    A4 = np.array([[1.0, 1.0, 1.0], [2.0, 2.0, 2.0], [0.5, 0.5, 0.5]])
    assert region_volume(A4, np.array([-1.0, -1.0, -1.0]), np.ones(3), 1.0) == 0.0


def test_mixed_signs_are_refused():
    with pytest.raises(ValueError):
        region_volumes(
            np.array([[[1.0, -1.0], [1.0, 1.0]]]), np.zeros((1, 2)), np.ones((1, 2), bool), np.ones((1, 2)), 1.0
        )


@pytest.mark.parametrize("scale", [2e-100, 1e-30, 1e30, 1e100])  # sizes within 1e-100..1e100
def test_fill_fractions_do_not_depend_on_scale(scale):
    unit = polygon("star", 10, 9)
    big = polygon("star", 10, 9, scale=scale)
    for n in (3, 4):
        combos = candidates(unit, n, 0.5, sample=40)
        assert np.array_equal(combos, candidates(big, n, 0.5, sample=40))
        fractions = []
        for shape in (unit, big):
            batch = boundary_hyperplanes_batch(contact_batch(shape, combos, 0.5))
            lengths = shape.edge_lengths[combos]
            fractions.append(region_volumes(batch.A, batch.b, batch.mask, lengths, shape.size, fractions=True))
            one = [
                region_fill_fraction(batch.A[k, :, : batch.J[k]], batch.b[k, : batch.J[k]], lengths[k], shape.size)
                for k in range(len(combos))
            ]
            assert np.max(np.abs(np.array(one) - fractions[-1])) <= 1e-12
        assert np.max(np.abs(fractions[0] - fractions[1])) <= 1e-12


def test_an_unrepresentable_volume_is_refused_not_wrong():
    """At a scale of 2e-100 (sizes below 1e-100 are refused) a 4-finger region's volume is about
    1e-400: no float holds it, but its fill fraction is exact."""
    shape = polygon("star", 8, 9, scale=2e-100)
    candidate = gr.analyze(shape, 4, 0.5).candidates[0]
    unit = gr.Candidate(polygon("star", 8, 9), candidate.edges, 0.5)
    assert candidate.region.fill_fraction == pytest.approx(unit.region.fill_fraction, abs=1e-12)
    with pytest.raises(gr.InvalidInput, match="outside the range of a float"):
        _ = candidate.region.volume
    with pytest.raises(gr.InvalidInput, match="outside the range of a float"):
        _ = candidate.region.box_volume


def test_the_exact_oracle_on_a_closed_form():
    """The unit cube cut by x + y + z <= 1 is the simplex of volume 1/6."""
    F = Fraction
    A = [[F(1), F(1), F(1)]] + [[F(-int(i == j)) for j in range(3)] for i in range(3)]
    A += [[F(int(i == j)) for j in range(3)] for i in range(3)]
    b = [F(1)] + [F(0)] * 3 + [F(1)] * 3
    assert o.exact_polytope_volume(A, b) == F(1, 6)


# ============================================================================ one region, clipped (issue 12)
# region_fill_fraction first clips the failing sets in plain floats: with 2 or 3 edges along the
# sets' oriented boundaries (exact by construction), with 4 under a certificate (when it cannot
# vouch, the enumeration answers). Every check below is against exact rational arithmetic, on the
# oracle's own hyperplanes or on the float data as given (oracles.exact), never graspregion's
# enumeration; _clipped_fill_fraction is the clipping alone (None where it defers).


def clipped(A, b, L):
    from graspregion.volume import _clipped_fill_fraction

    return _clipped_fill_fraction(A, b, L)


def exact_fraction(A, b, L):
    """Exact rational fill fraction of the float data (A, b, L) as given."""
    return float(o.exact_region_volume(A, b, L) / Fraction(float(np.prod(L))))


@pytest.mark.parametrize("edges", [(0, 1, 3), (0, 1, 2, 3)])
def test_clipped_volume_of_the_papers_object_is_exact(edges):
    """The benchmark's cases (issue 12): the paper's object, mu = 0.5, 3 and 4 fingers (J = 15)."""
    shape = gr.Polygon(PAPER_VERTICES)
    region = gr.Candidate(shape, edges, 0.5).region
    fraction = clipped(region.moment_A, region.moment_b, region.lengths)
    assert fraction is not None  # the clipping answers, without the enumeration
    exact, box = exact_volume(shape, edges, 0.5)
    assert abs(fraction * box - exact) <= 1e-12 * box
    assert abs(region.volume - exact) <= 1e-12 * box


@pytest.mark.parametrize(
    ("kind", "d", "n", "mu"),
    [
        ("convex", 6, 2, 0.4), ("star", 7, 2, 1.3), ("convex", 7, 3, 0.0), ("star", 7, 3, 0.25),
        ("convex", 6, 3, 1.0), ("star", 6, 3, 2.0), ("convex", 5, 4, 0.3), ("star", 6, 4, 1.2),
    ],
)  # fmt: skip
def test_clipped_volumes_of_random_polygons_are_exact(kind, d, n, mu):
    """Random convex and star polygons, 2-4 fingers, mu from 0 to 2, against the oracle's exact
    volumes (4 fingers: the two candidates with the fewest hyperplanes, rational enumeration is slow)."""
    shape = polygon(kind, d, 20 + d + n)
    chosen = [tuple(int(e) for e in edges) for edges in candidates(shape, n, mu, sample=10, seed=1)]
    if n == 4:
        chosen = sorted(chosen, key=lambda edges: gr.Candidate(shape, edges, mu).region.moment_A.shape[1])[:2]
    answered = 0
    for edges in chosen:
        region = gr.Candidate(shape, edges, mu).region
        exact, box = exact_volume(shape, edges, mu)
        fraction = clipped(region.moment_A, region.moment_b, region.lengths)
        if n <= 3:
            assert fraction is not None
        if fraction is not None:
            answered += 1
            assert abs(fraction * box - exact) <= 1e-12 * box, edges
        assert abs(region.volume - exact) <= 1e-12 * box, edges
    assert answered >= min(3, len(chosen))


@pytest.mark.parametrize("mu", [1e-8, 1e-6, 1e-4])
def test_clipped_narrow_sets_at_tiny_mu_are_exact(mu):
    """Issue 11's narrow sets (hyperplanes within O(mu) of one surface, vertices ~1e-9 apart): with
    3 fingers the clipping answers at every mu, exact to rounding on its own float data and within
    the oracle's own rounding of the hyperplanes."""
    shape = gr.Polygon(random_polygon(np.random.default_rng(11), 5, convex=True, angles="sorted") * 1e3)
    for edges in candidates(shape, 3, mu):
        edges = tuple(int(e) for e in edges)
        region = gr.Candidate(shape, edges, mu).region
        fraction = clipped(region.moment_A, region.moment_b, region.lengths)
        assert fraction is not None
        assert abs(fraction - exact_fraction(region.moment_A, region.moment_b, region.lengths)) <= 1e-12
        exact, box = exact_volume(shape, edges, mu)
        assert abs(region.volume - exact) <= 1e-10 * box


def degenerate_hyperplanes(n, rng, J):
    """One-signed hyperplanes in a box, made degenerate on purpose: through box corners, repeated,
    rescaled copies, axis-parallel, with tiny coefficients, or through the corner 0."""
    L = rng.uniform(0.3, 2.0, n)
    A = rng.uniform(0.05, 1.0, (n, J))
    corners = np.array(list(np.ndindex(*(2,) * n)), dtype=float) * L
    b = -rng.uniform(0.1, 0.9, J) * (A.T @ L)
    for j in range(J):
        kind = rng.integers(7)
        if kind == 0:  # through a corner of the box
            b[j] = -A[:, j] @ corners[rng.integers(len(corners))]
        elif kind == 1 and j:  # a repeat, or a rescaled copy, of an earlier one
            scale = (1.0, 2.5)[rng.integers(2)]
            A[:, j], b[j] = scale * A[:, j - 1], scale * b[j - 1]
        elif kind == 2:  # parallel to an axis
            A[rng.integers(n), j] = 0.0
        elif kind == 3:  # a tiny coefficient
            A[rng.integers(n), j] = (1e-9, 1e-13)[rng.integers(2)]
        elif kind == 4:  # through the corner 0: that failing set is flat
            b[j] = 0.0
    return A, b, L


@pytest.mark.parametrize("n", [2, 3, 4])
def test_clipped_degenerate_sets_against_exact_rationals(n):
    """Hyperplanes through box corners, repeated or rescaled, axis-parallel, with 1e-9 and 1e-13
    coefficients, through the corner 0 (flat sets), J = 1 to 5: the fill fraction against exact
    rational arithmetic on the same float data."""
    rng = np.random.default_rng(300 + n)
    answered = 0
    for trial in range(40 if n < 4 else 12):
        J = 1 + trial % (5 if n < 4 else 4)
        A, b, L = degenerate_hyperplanes(n, rng, J)
        if rng.random() < 0.5:
            A, b = -A, -b  # the same hyperplanes, the other orientation
        exact = exact_fraction(A, b, L)
        exact = 0.0 if exact <= 1e-12 else exact
        fraction = clipped(A, b, L)
        if n <= 3:
            assert fraction is not None
        if fraction is not None:
            answered += 1
            assert abs(fraction - exact) <= 1e-12, (trial, A, b, L)
        assert abs(region_fill_fraction(A, b, L, 1.0) - exact) <= 1e-12, (trial, A, b, L)
    assert answered >= 6


def test_clipped_regions_with_one_hyperplane_or_no_failing_set():
    """J = 1 (the region is the plane: measure 0), and failing sets that are both empty (some
    g_j >= 0 on the whole box, some g_k <= 0): the region is the box."""
    L = np.array([1.0, 2.0, 0.5])
    for b in (-0.4, 0.0, -0.95):
        A = np.array([[0.3], [0.5], [0.2]])
        assert clipped(A, np.array([b]), L) == 0.0
        assert float(o.exact_region_volume(A, np.array([b]), L)) == 0.0
    A = np.array([[0.3, 0.4], [0.5, 0.1], [0.2, 0.7]])
    b = np.array([0.05, -(0.4 * 1.0 + 0.1 * 2.0 + 0.7 * 0.5) - 0.01])
    assert clipped(A, b, L) == 1.0
    assert o.exact_region_volume(A, b, L) == Fraction(1.0) * np.prod([Fraction(x) for x in L])


def test_clipped_mixed_signs_are_refused():
    with pytest.raises(ValueError, match="one sign"):
        region_fill_fraction(np.array([[1.0, -1.0], [1.0, 1.0], [0.5, 0.5]]), np.zeros(2), np.ones(3), 1.0)


def test_clipped_volumes_on_concurrent_threads():
    """No shared state: the same regions' fractions from 8 threads at once equal the sequential ones."""
    from concurrent.futures import ThreadPoolExecutor

    shape = polygon("star", 9, 5)
    regions = []
    for n in (2, 3, 4):
        for edges in candidates(shape, n, 0.5, sample=6):
            regions.append(gr.Candidate(shape, tuple(int(e) for e in edges), 0.5).region)
    data = [(r.moment_A, r.moment_b, r.lengths, r.scale) for r in regions]
    sequential = [region_fill_fraction(*args) for args in data]
    with ThreadPoolExecutor(8) as pool:
        for _ in range(3):
            assert list(pool.map(lambda args: region_fill_fraction(*args), data)) == sequential


def test_last_axis_reductions_equal_numpys():
    """The einsum and column-loop reductions the batched paths use equal numpy's own."""
    from graspregion._linalg import last_counts, last_max, last_min, last_sums

    rng = np.random.default_rng(35)
    x = rng.normal(size=(50, 7, 9))
    x[::5, :, 3] = -np.inf
    assert np.array_equal(last_min(x), x.min(axis=-1)) and np.array_equal(last_max(x), x.max(axis=-1))
    finite = np.nan_to_num(x, neginf=0.0)
    assert np.allclose(last_sums(finite), finite.sum(axis=-1), rtol=1e-14, atol=1e-13)
    mask = x > 0.3
    assert np.array_equal(last_counts(mask), mask.sum(axis=-1))
    assert np.array_equal(last_counts(np.ones((3, 300), dtype=bool)), np.full(3, 300))  # no uint8 overflow


def degenerate_four_dimensional_sets(rng):
    """4-D down-closed sets in the unit cube, ``(rows, offsets)``, with dyadic data (exact in floats).

    Four rows containing one line (as the row hyperplanes of 4-finger candidates often do), three
    containing one 2-plane, two-finger rows through corners and edges of the box, duplicated and
    parallel rows, rows through the centre and through one point, and generic ones.
    """
    cases = []
    point = np.array([0.5, 0.25, 0.25, 0.5])
    for trial in range(6):
        # Rows orthogonal to (0, 0, 1, -1) (and to (1, -1, 0, 0) for the last two) contain the line through point.
        p, q, r = rng.integers(1, 8, 3) / 8.0
        rows = [np.array([p, q, r, r]), np.array([q, p, r / 2, r / 2]), np.array([r, r, p, p]), np.array([p, p, q, q])]
        cases.append((np.array(rows[: 3 + trial % 2]), np.array([row @ point for row in rows[: 3 + trial % 2]])))
    for corner in ([1.0, 0.0], [0.0, 1.0], [0.5, 1.0]):
        # A two-finger row through a corner (or an edge's midpoint) of the (u_0, u_1) square: its
        # hyperplane holds a 2-face of the cube, three constraints through one 2-plane.
        rows = np.array([[1.0, 1.0, 0.0, 0.0], [0.25, 0.5, 0.75, 0.5], [0.0, 0.5, 0.5, 1.0]])
        cases.append((rows, np.array([rows[0, :2] @ corner, 0.75, 0.875])))
    rows = np.array([[0.5, 0.25, 0.75, 0.5], [0.5, 0.25, 0.75, 0.5], [0.25, 0.75, 0.0, 0.5]])
    cases.append((rows, np.array([0.75, 0.75, 0.5])))  # duplicated
    cases.append(
        (np.array([[0.5, 0.25, 0.75, 0.5], [1.0, 0.5, 1.5, 1.0], [0.25, 0.75, 0.0, 0.5]]), np.array([0.75, 1.25, 0.5]))
    )
    centre = np.full(4, 0.5)
    rows = rng.integers(0, 5, (5, 4)) / 4.0
    rows[rows.sum(axis=1) == 0, 0] = 0.5
    cases.append((rows, rows @ centre))  # five rows through the centre
    cases.append((rows[:4], rows[:4] @ np.array([0.25, 0.5, 0.75, 0.25])))  # four through one point
    for _ in range(4):
        rows = rng.integers(0, 9, (4, 4)) / 8.0
        rows[rng.integers(0, 4, 4), np.arange(4)] = 0.0  # rows on two or three coordinates
        rows[rows.sum(axis=1) == 0, 1] = 0.5
        cases.append((rows, np.round(rng.uniform(0.2, 0.8, 4) * rows.sum(axis=1) * 64) / 64))
    return cases


def test_edge_formula_against_exact_rationals(monkeypatch):
    """The 4-D edge formula on degenerate sets equals exact rational arithmetic wherever it vouches
    for its answer; and the symbolic perturbation is what makes it right where edges lie on more
    than three constraints (counting every such line kills the agreement)."""
    from graspregion import volume

    cases = degenerate_four_dimensional_sets(np.random.default_rng(41))
    exact = np.array([exact_down_closed(rows, offsets, np.ones(4)) for rows, offsets in cases])

    def batched():
        h = max(len(rows) for rows, _ in cases)
        w = np.zeros((len(cases), h, 4))
        c = np.zeros((len(cases), h))
        out, trusted = np.zeros(len(cases)), np.zeros(len(cases), dtype=bool)
        for size in sorted({len(rows) for rows, _ in cases}):
            chosen = [k for k, (rows, _) in enumerate(cases) if len(rows) == size]
            w = np.array([cases[k][0] for k in chosen])
            c = np.array([cases[k][1] for k in chosen])
            out[chosen], trusted[chosen] = volume._edge_fractions(w, c)
        return out, trusted

    got, trusted = batched()
    assert trusted.sum() >= len(cases) - 2, trusted
    assert np.max(np.abs(got - exact)[trusted]) <= 1e-14
    monkeypatch.setattr(volume, "_perturbed_keeps", lambda through, q, lam: (np.ones(len(q), bool),) * 2)
    careless, _ = batched()
    assert np.max(np.abs(careless - exact)) > 1e-3


def test_four_dimensional_degenerate_sets_batched_against_exact_rationals():
    """The same sets through the whole batched path (both failing sets, box lengths not 1)."""
    rng = np.random.default_rng(42)
    cases = []
    for rows, offsets in degenerate_four_dimensional_sets(rng):
        L = rng.integers(2, 9, 4) / 4.0
        cases.append((rows / L, offsets, L))  # the same set, in a box of lengths L
    check_failing_sets(cases, 1e-12)


@pytest.mark.parametrize("n", [2, 3, 4])
@pytest.mark.parametrize("offset", [-1.0, 0.0, 0.5])
def test_a_row_of_zeros_is_a_constant_boundary_function(n, offset):
    """``g_j = b_j`` everywhere: it empties one failing set or none (found by the independent
    4-finger test; it used to be ignored). One candidate and batched, against exact rationals."""
    from oracles.exact import exact_region_volume

    A = np.zeros((n, 3))
    A[:2, 1] = [1.0, 1.0]
    A[1:, 2] = 0.5
    b = np.array([offset, -1.0, -0.25])
    L = np.ones(n)
    exact = float(exact_region_volume(A, b, L))
    assert abs(region_fill_fraction(A, b, L, 1.0) - exact) <= 1e-14
    assert abs(region_volumes(A[None], b[None], np.ones((1, 3), bool), L[None], 1.0)[0] - exact) <= 1e-14
    if offset:
        ignored = float(exact_region_volume(A[:, 1:], b[1:], L))
        assert abs(ignored - exact) > 0.01  # so the test sees a row that is ignored
