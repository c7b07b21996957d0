"""Step 1, force screening: the screening methods agree on every combination, borderline ones included."""

import itertools
import time

import numpy as np
import oracles as o
import pytest
from helpers import ORACLE_CASE_IDS, ORACLE_CASES, case_polygon, friction_coefficients, random_polygon, simple_polygons
from hypothesis import given
from hypothesis import strategies as st

import graspregion as gr
from graspregion.screening import equilibrium_margin, equilibrium_margins, resolve_screening


def friction_matrix(polygon, edges, mu):
    return polygon.contacts(edges, mu).friction_matrix


@given(simple_polygons(max_vertices=7), friction_coefficients(), st.integers(2, 4))
def test_methods_agree_on_random_polygons(vertices, mu, fingers):
    polygon = gr.Polygon(vertices)
    if fingers > polygon.num_edges:
        return
    closed_form = gr.screen(polygon, fingers, mu, screening="closed-form")
    assert gr.screen(polygon, fingers, mu, screening="lp") == closed_form
    assert gr.screen(polygon, fingers, mu) == closed_form  # auto


@given(simple_polygons(max_vertices=6), friction_coefficients())
def test_closed_form_margins_equal_the_lp_optimum(vertices, mu):
    polygon = gr.Polygon(vertices)
    combos = np.array(
        list(itertools.combinations(range(polygon.num_edges), 2))
        + list(itertools.combinations(range(polygon.num_edges), 3)),
        dtype=object,
    )
    for combo in combos:
        closed = equilibrium_margins(polygon, np.array([combo]), mu)[0]
        lp = equilibrium_margin(friction_matrix(polygon, combo, mu))
        assert closed == pytest.approx(lp, abs=5e-8)  # the LP backend is accurate to ~1e-8


def rectangle_tilted(delta):
    """Rectangle whose top edge is tilted by delta: with mu = 0 the bottom and top normals miss
    being antipodal by delta."""
    return gr.Polygon([(0, 0), (4, 0), (4, 2), (0, 2 + 4 * np.tan(delta))])


@pytest.mark.parametrize("screening", ["closed-form", "lp", "lp-loop"])
def test_borderline_antipodal_mu_zero(screening):
    """mu = 0 with exactly parallel opposite edges: the cones are single antipodal rays."""
    square = gr.Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])
    assert gr.screen(square, 2, 0.0, screening=screening) == [(0, 2), (1, 3)]
    assert gr.screen(rectangle_tilted(0.0), 2, 0.0, screening=screening) == [(0, 2), (1, 3)]
    assert (0, 2) not in gr.screen(rectangle_tilted(1e-3), 2, 0.0, screening=screening)
    assert (0, 2) in gr.screen(rectangle_tilted(1e-9), 2, 0.0, screening=screening)  # margin 5e-10: within tolerance


@pytest.mark.parametrize("screening", ["closed-form", "lp", "lp-loop"])
def test_borderline_touching_cones(screening):
    """Perpendicular edges with mu = 1: the cones touch along one ray (half-angle 45 degrees)."""
    square = gr.Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])
    assert gr.screen(square, 2, 1.0, screening=screening) == [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]
    assert gr.screen(square, 2, 1.0 - 1e-3, screening=screening) == [(0, 2), (1, 3)]


def test_margin_closed_form_values():
    """Exact margins: tilted rectangle with mu = 0 misses by delta, margin ~ sin(delta / 2) along
    the chord's normal, measured in the infinity norm."""
    for delta in (1e-2, 1e-4, 1e-6):
        polygon = rectangle_tilted(delta)
        closed = equilibrium_margins(polygon, np.array([[0, 2]]), 0.0)[0]
        lp = equilibrium_margin(friction_matrix(polygon, (0, 2), 0.0))
        # On the chord (t sin d, 1 - t (1 + cos d)) from (0, 1) to (sin d, -cos d), the infinity
        # norm is least where the two coordinates have equal size: sin d / (1 + sin d + cos d).
        expected = np.sin(delta) / (1 + np.sin(delta) + np.cos(delta))
        assert closed == pytest.approx(expected, rel=1e-6)
        assert lp == pytest.approx(expected, rel=1e-3, abs=1e-9)


def test_screening_rejects_bad_method(paper):
    # The keyword is screening= now, and the message names it (it said "method must be one of").
    with pytest.raises(gr.InvalidInput, match="screening must be one of"):
        gr.screen(paper, 2, 0.5, screening="magic")


def test_auto_uses_the_lp_when_a_solver_is_named(paper, monkeypatch):
    import graspregion.screening as screening

    calls = []
    original = screening._batched_lp_margins
    monkeypatch.setattr(screening, "_batched_lp_margins", lambda *a: calls.append(a) or original(*a))
    gr.screen(paper, 2, 0.5)
    assert calls == []
    assert gr.screen(paper, 2, 0.5, lp_solver="highs") == [(0, 2), (1, 2), (1, 3)]
    assert len(calls) == 1


def test_resolve_screening():
    assert resolve_screening("auto", None) == "closed-form"
    assert resolve_screening("auto", "highs") == "lp"
    for name in ("closed-form", "lp", "lp-loop"):
        assert resolve_screening(name, None) == resolve_screening(name, "highs") == name
    with pytest.raises(gr.InvalidInput, match="screening must be one of auto, closed-form, lp, lp-loop"):
        resolve_screening("simplex", None)


def test_large_polygon_in_blocks():
    rng = np.random.default_rng(1)
    polygon = gr.Polygon(random_polygon(rng, 80, convex=True, angles="sorted", min_gap=0.0))
    closed_form = gr.screen(polygon, 3, 0.2, screening="closed-form")
    assert len(closed_form) > 1000
    sample = np.array(closed_form[::97])
    margins = [equilibrium_margin(friction_matrix(polygon, tuple(c), 0.2)) for c in sample]
    assert max(margins) <= 1e-7
    rejected = sorted(set(itertools.combinations(range(80), 3)) - set(closed_form))[::997]
    assert min(equilibrium_margin(friction_matrix(polygon, c, 0.2)) for c in rejected) > 1e-7


@pytest.mark.parametrize("case", ORACLE_CASE_IDS)
def test_screen_matches_direct_screen(case):
    V, mu, n = ORACLE_CASES[case]
    got = [tuple(int(i) for i in e) for e in gr.screen(case_polygon(case), n, mu)]
    assert got == o.direct_screen(V, n, mu)


def test_parallel_edges_with_the_same_normal_never_balance():
    """Two top edges of a U-shape both face down: their forces all point down, at any mu."""
    u_shape = gr.Polygon([(0, 0), (5, 0), (5, 3), (4, 3), (4, 1), (1, 1), (1, 3), (0, 3)])
    tops = (2, 6)  # (5,3)->(4,3) and (1,3)->(0,3)
    np.testing.assert_allclose(u_shape.inward_normals[2], u_shape.inward_normals[6])
    for mu in (0.0, 0.5, 10.0, 1e6):
        assert tops not in gr.screen(u_shape, 2, mu)
        assert tops not in gr.screen(u_shape, 2, mu, screening="lp")
    # The antiparallel inner walls of the U (normals facing each other) balance with mu = 0.
    walls = (3, 5)
    np.testing.assert_allclose(u_shape.inward_normals[3], -u_shape.inward_normals[5])
    assert walls in gr.screen(u_shape, 2, 0.0)


@pytest.mark.parametrize("nudge", [-1e-12, 0.0, 1e-12])
def test_touching_cones_are_stable(nudge):
    """Perpendicular edges with mu = 1 have cones that just touch; turning one edge by 1e-12 rad
    either way must not change the candidates, and the region stays of measure ~0."""
    c, s = np.cos(nudge), np.sin(nudge)
    square = gr.Polygon([(0, 0), (1, 0), (1 + s, c), (s, c)])  # top and right edges turned by nudge
    analysis = gr.analyze(square, 2, 1.0)
    assert (0, 1) in [cand.edges for cand in analysis.candidates]
    assert analysis.candidate((0, 1)).region.volume <= 1e-9


def big_polygon(d, seed=0):
    return random_polygon(np.random.default_rng(seed), d, angles="sorted", min_gap=0.0, radii=(0.9, 1.0))


def test_astronomical_requests_are_refused_up_front():
    polygon = gr.Polygon(big_polygon(10_000))
    start = time.perf_counter()
    with pytest.raises(gr.RequestTooLarge) as info:
        gr.analyze(polygon, 4, 0.5)
    assert time.perf_counter() - start < 2
    message = str(info.value)
    assert "C(10000, 4) = 416,416,712,497,500" in message and "fewer fingers" in message
    assert isinstance(info.value, gr.InvalidInput)
    # The message names the screening= keyword now (it said "for method 'lp'").
    with pytest.raises(gr.RequestTooLarge, match="limit of 2,000,000 for screening 'lp'"):
        gr.screen(polygon, 2, 0.5, screening="lp")
    small = gr.Polygon(big_polygon(30))
    with pytest.raises(gr.RequestTooLarge):
        gr.screen(small, 3, 0.5, max_combinations=100)
    assert len(gr.screen(small, 3, 0.5, max_combinations=10_000)) > 0


# ------------------------------------------------------------------------------ deprecated names
# Each old name or keyword still works for one release: it warns with GraspRegionDeprecationWarning
# and gives the same answer as the new one.
def test_deprecated_method_keyword_and_geometric_value(paper):
    new = gr.screen(paper, 3, 0.5, screening="closed-form")
    with pytest.warns(gr.GraspRegionDeprecationWarning, match=r"screen\(method=\.\.\.\) is deprecated; use screening="):
        assert gr.screen(paper, 3, 0.5, method="closed-form") == new
    with pytest.warns(gr.GraspRegionDeprecationWarning, match="screening='geometric' is deprecated"):
        assert gr.screen(paper, 3, 0.5, screening="geometric") == new
    with pytest.warns(gr.GraspRegionDeprecationWarning) as record:
        assert gr.screen(paper, 3, 0.5, method="geometric") == new
    assert len(record) == 2  # the keyword and the value
    with pytest.warns(gr.GraspRegionDeprecationWarning):
        assert gr.screen(paper, 3, 0.5, method="lp") == gr.screen(paper, 3, 0.5, screening="lp")
    assert issubclass(gr.GraspRegionDeprecationWarning, DeprecationWarning)


def test_deprecated_solver_keyword(paper):
    with pytest.warns(gr.GraspRegionDeprecationWarning, match=r"screen\(solver=\.\.\.\) is deprecated; use lp_solver="):
        assert gr.screen(paper, 2, 0.5, solver="highs") == gr.screen(paper, 2, 0.5, lp_solver="highs")
    with pytest.raises(gr.InvalidInput, match="got both solver="):
        gr.screen(paper, 2, 0.5, solver="highs", lp_solver="clarabel")
    E1 = paper.contacts((0, 1, 3), 0.5).friction_matrix
    with pytest.warns(gr.GraspRegionDeprecationWarning, match=r"equilibrium_margin\(solver=\.\.\.\)"):
        old = equilibrium_margin(E1, solver="highs")
    assert old == equilibrium_margin(E1, lp_solver="highs")


def test_deprecated_friction_matrix(paper):
    from graspregion.screening import friction_matrix as old_friction_matrix

    with pytest.warns(gr.GraspRegionDeprecationWarning, match="friction_matrix is deprecated"):
        old = old_friction_matrix(paper, (0, 1, 3), 0.5)
    np.testing.assert_array_equal(old, paper.contacts((0, 1, 3), 0.5).friction_matrix)


@pytest.mark.parametrize("function", ["screen", "analyze"])
def test_the_geometric_warning_points_at_the_caller(paper, function):
    with pytest.warns(gr.GraspRegionDeprecationWarning, match="screening='geometric'") as record:
        getattr(gr, function)(paper, 2, 0.5, screening="geometric")
    assert [w.filename for w in record] == [__file__]


@pytest.mark.parametrize("n", [2, 3, 4, 5])
def test_short_rows_sort_like_numpy(n):
    """The screening's sorting network gives numpy's sort, ties and infinities included."""
    from graspregion.screening import _sorted_rows

    values = np.random.default_rng(n).normal(size=(500, n))
    values[::7, 0] = values[::7, -1]
    values[::11, 1] = np.inf
    assert np.array_equal(_sorted_rows(values), np.sort(values, axis=1))
