"""CI runs a seconds-long benchmark: the harness works and the fast paths agree with the LP path."""

import math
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


def test_whole_object_benchmark_quick_run():
    """The whole-object benchmark in quick mode: its numbers agree with independent computations.

    Batched volumes against one region at a time and against exact rational arithmetic; the
    command line's candidate count against C(8, 4); pycddlib + Qhull (when installed) against
    graspregion's volumes and pieces; the case where cdd is wrong against exact rationals.
    """
    sys.path.insert(0, str(ROOT))
    from benchmarks.whole_object import markdown, measure

    rows = measure(quick=True)
    kinds = [row.kind for row in rows]
    assert kinds.count("volumes") == 3
    for row in rows:
        values = row.values
        if row.kind == "volumes":
            assert values["sample"] == min(30, values["candidates"])
            assert values["max_sample_difference"] <= 1e-10  # relative to the box volume
            assert values["exact_checked"] >= 1
            assert values["max_exact_difference"] <= 1e-10
            assert values["batched_seconds"] > 0 and values["baseline_seconds"] > 0
        elif row.kind.startswith("cli-") and values["available"]:
            assert values["exit_code"] == 0, row.note
            if row.kind == "cli-json":
                assert values["candidate_count"] + values["rejected_count"] == math.comb(values["edges"], 4)
                assert values["bytes"] <= 3_000_000
            if row.kind == "cli-jsonl":
                assert values["lines"] >= 1 and values["peak_rss_kib"] * 1024 <= 1 << 30
        elif row.kind == "cdd-speed" and values["cdd"]:
            assert values["volume_difference"] <= 1e-9
            assert values["pieces_matched"] == values["pieces"] > 0
            assert values["sampled_agree"] == values["sampled"] == 3
        elif row.kind == "cdd-wrong":
            box = values["box_volume"]
            assert values["ours_set_volume"] == pytest.approx(values["exact_set_volume"], abs=1e-9 * box)
            assert values["ours_region_volume"] == pytest.approx(values["exact_region_volume"], abs=1e-9 * box)
            assert values["ours_vertices"] == values["exact_distinct_vertices"] == 7
            if "cdd_gmp_set_volume" in values:  # cdd in exact arithmetic agrees with the rational oracle
                assert values["cdd_gmp_set_volume"] == pytest.approx(values["exact_set_volume"], rel=1e-9)
            assert row.met
    assert {"cli-plan", "cli-json", "cli-jsonl", "cdd-speed", "cdd-wrong"} <= set(kinds)
    text = markdown(rows, "python -m benchmarks whole-object --quick")
    assert "Quick mode" in text and "Load average" in text
    assert all(row.case in text for row in rows)
