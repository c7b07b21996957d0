"""The three screening methods agree on every combination, borderline ones included."""

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import friction_coefficients, simple_polygons

import graspregion as gr
from graspregion._combinations import all_combinations, combination_blocks
from graspregion.screening import equilibrium_margin, equilibrium_margins, friction_matrix


@given(st.integers(1, 12), st.integers(1, 6), st.integers(1, 50))
def test_combination_blocks_are_itertools_combinations(d, n, max_rows):
    if n > d:
        assert list(combination_blocks(d, n, max_rows)) == []
        return
    got = [tuple(row) for block in combination_blocks(d, n, max_rows) for row in block.tolist()]
    assert got == list(itertools.combinations(range(d), n))
    assert all(len(block) <= max(max_rows, d) for block in combination_blocks(d, n, max_rows))


def test_all_combinations_of_a_range():
    np.testing.assert_array_equal(all_combinations(2, 5, 2), [[2, 3], [2, 4], [3, 4]])
    assert all_combinations(0, 2, 3).shape == (0, 3)


@given(simple_polygons(max_vertices=7), friction_coefficients(), st.integers(2, 4))
def test_methods_agree_on_random_polygons(vertices, mu, fingers):
    polygon = gr.Polygon(vertices)
    if fingers > polygon.num_edges:
        return
    geometric = gr.screen(polygon, fingers, mu, method="geometric")
    assert gr.screen(polygon, fingers, mu, method="lp") == geometric
    assert gr.screen(polygon, fingers, mu) == geometric  # auto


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


@pytest.mark.parametrize("method", ["geometric", "lp", "lp-loop"])
def test_borderline_antipodal_mu_zero(method):
    """mu = 0 with exactly parallel opposite edges: the cones are single antipodal rays."""
    square = gr.Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])
    assert gr.screen(square, 2, 0.0, method=method) == [(0, 2), (1, 3)]
    assert gr.screen(rectangle_tilted(0.0), 2, 0.0, method=method) == [(0, 2), (1, 3)]
    assert (0, 2) not in gr.screen(rectangle_tilted(1e-3), 2, 0.0, method=method)
    assert (0, 2) in gr.screen(rectangle_tilted(1e-9), 2, 0.0, method=method)  # margin 5e-10: within tolerance


@pytest.mark.parametrize("method", ["geometric", "lp", "lp-loop"])
def test_borderline_touching_cones(method):
    """Perpendicular edges with mu = 1: the cones touch along one ray (half-angle 45 degrees)."""
    square = gr.Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])
    assert gr.screen(square, 2, 1.0, method=method) == [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]
    assert gr.screen(square, 2, 1.0 - 1e-3, method=method) == [(0, 2), (1, 3)]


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
    with pytest.raises(gr.InvalidInput, match="method must be one of"):
        gr.screen(paper, 2, 0.5, method="magic")


def test_auto_uses_the_lp_when_a_solver_is_named(paper, monkeypatch):
    import graspregion.screening as screening

    calls = []
    original = screening._batched_lp_margins
    monkeypatch.setattr(screening, "_batched_lp_margins", lambda *a: calls.append(a) or original(*a))
    gr.screen(paper, 2, 0.5)
    assert calls == []
    assert gr.screen(paper, 2, 0.5, solver="highs") == [(0, 2), (1, 2), (1, 3)]
    assert len(calls) == 1


def test_large_polygon_in_blocks():
    rng = np.random.default_rng(1)
    angles = np.sort(rng.uniform(0, 2 * np.pi, 80))
    polygon = gr.Polygon(np.column_stack([np.cos(angles), np.sin(angles)]))
    geometric = gr.screen(polygon, 3, 0.2, method="geometric")
    assert len(geometric) > 1000
    sample = np.array(geometric[::97])
    margins = [equilibrium_margin(friction_matrix(polygon, tuple(c), 0.2)) for c in sample]
    assert max(margins) <= 1e-7
    rejected = sorted(set(itertools.combinations(range(80), 3)) - set(geometric))[::997]
    assert min(equilibrium_margin(friction_matrix(polygon, c, 0.2)) for c in rejected) > 1e-7
