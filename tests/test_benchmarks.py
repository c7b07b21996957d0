"""CI runs a seconds-long benchmark: the harness works and the fast paths agree with the LP path."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_benchmark_smoke_run():
    result = subprocess.run(
        [sys.executable, "-m", "benchmarks", "smoke"], cwd=ROOT, capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert "benchmark solves correct; fast paths agree with the LP path" in result.stdout


def test_exact_answers_of_the_force_problems():
    """The benchmark's exact QP answers (active-set enumeration) equal graspregion's forces."""
    import qpsolvers

    sys.path.insert(0, str(ROOT))
    from benchmarks.problems import build

    problems = build(("forces",), per_set=6)
    assert len(problems) == 6
    for problem in problems:
        G, h, A, b = (problem.data[k] for k in ("G", "h", "A", "b"))
        x = qpsolvers.solve_qp(2 * np.eye(G.shape[1]), np.zeros(G.shape[1]), G, h, A, b, solver="clarabel")
        assert float(x @ x) == pytest.approx(problem.exact, rel=1e-7)


def test_shifted_geometric_mean():
    sys.path.insert(0, str(ROOT))
    from benchmarks.suite import shifted_geometric_mean

    assert shifted_geometric_mean(np.array([10.0, 10.0])) == pytest.approx(10.0)
    assert shifted_geometric_mean(np.array([0.0, 30.0]), shift=10.0) == pytest.approx(np.sqrt(10 * 40) - 10)


def test_grid_box_baseline_finds_a_planted_box():
    """The beyond benchmark's brute-force box search, on a grid with a known best box."""
    sys.path.insert(0, str(ROOT))
    from benchmarks.beyond import grid_box_volume

    inside = np.zeros((8, 9), dtype=bool)
    inside[2:6, 1:8] = True  # 4 x 7 points: a 3 x 6 box in grid units
    inside[0, 0] = True
    axes = [np.arange(8.0), 0.5 * np.arange(9.0)]
    assert grid_box_volume(inside, axes) == pytest.approx(3 * 3.0)
    cube = np.ones((4, 4, 4), dtype=bool)
    cube[3, 3, 3] = False
    assert grid_box_volume(cube, [np.arange(4.0)] * 3) == pytest.approx(3 * 3 * 2)


def test_the_scanning_benchmarks_nonconvex_heptagon_is_nonconvex():
    """Its area is below its convex hull's (computed here, independently, by the shoelace formula)."""
    from scipy.spatial import ConvexHull

    sys.path.insert(0, str(ROOT))
    from benchmarks.scanning import CASES, star

    vertices = star().vertices
    x, y = vertices[:, 0], vertices[:, 1]
    area = 0.5 * abs(float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))
    hull = ConvexHull(vertices).volume
    assert len(vertices) == 7
    assert area < hull - 1.0  # 34.741 against 37.074
    assert any(case.startswith("nonconvex heptagon") and shape is star for case, shape, *_ in CASES)
