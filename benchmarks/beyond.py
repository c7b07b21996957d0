"""Force closure, independent boxes and optimal placement, each against the sampling baseline.

``python -m benchmarks beyond`` writes ``results/beyond.md``. Every time is a median over repeats,
and every baseline runs in the same process on the same object: the paper's quadrilateral at
mu = 0.5 (edges (1, 3) for 2 fingers, (0, 1, 3) for 3). The baselines are what a sampling tool
does: one strict-positivity LP per placement; the best box of grid points that are all graspable;
the best grid placement.
"""

from __future__ import annotations

import itertools
import time

import numpy as np

import graspregion as gr
from graspregion.paper import paper_polygon

from .machine import describe
from .targets import median_time

MU = 0.5


def grid_points(lengths: np.ndarray, resolution: int) -> tuple[list[np.ndarray], np.ndarray]:
    axes = [np.linspace(0.0, float(L), resolution) for L in lengths]
    return axes, np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(lengths))


def grid_box_volume(inside: np.ndarray, axes: list[np.ndarray]) -> float:
    """Largest box of grid points all inside, by prefix sums over every pair of corners."""
    n = inside.ndim
    table = np.pad(inside.astype(np.int64), [(1, 0)] * n)
    for axis in range(n):
        table = table.cumsum(axis=axis)
    best = 0.0
    shape = inside.shape
    for low in itertools.product(*[range(g) for g in shape]):
        highs = np.stack(np.meshgrid(*[np.arange(lo, g) for lo, g in zip(low, shape, strict=True)], indexing="ij"), -1)
        highs = highs.reshape(-1, n)
        count = np.zeros(len(highs), dtype=np.int64)
        for corner in itertools.product((0, 1), repeat=n):
            index = tuple(np.where(c, highs[:, i] + 1, low[i]) for i, c in enumerate(corner))
            count += (-1) ** (n - sum(corner)) * table[index]
        full = count == np.prod(highs - np.array(low) + 1, axis=1)
        if full.any():
            widths = np.stack([axes[i][highs[full, i]] - axes[i][low[i]] for i in range(n)], axis=1)
            best = max(best, float(np.prod(widths, axis=1).max()))
    return best


def measure(quick: bool = False) -> list[dict[str, str]]:
    polygon = paper_polygon()
    two = gr.analyze(polygon, 2, MU).candidate((1, 3))
    three = gr.analyze(polygon, 3, MU).candidate((0, 1, 3))
    rng = np.random.default_rng(6)
    repeats = 3 if quick else 7
    rows: list[dict[str, str]] = []

    # Force closure: the vectorised test against one LP per placement.
    points = rng.uniform(0, 1, (100_000, 3)) * three.region.lengths
    fast, closed = median_time(lambda: three.force_closure(points), repeats)
    sample = points[:60]
    per_lp = [median_time(lambda p=p: three.force_closure(p, test="lp"), 1)[0] for p in sample]
    agree = np.array_equal(three.force_closure(sample, test="lp"), np.asarray(closed)[:60])
    slow = float(np.median(per_lp)) * len(points)
    rows.append(
        {
            "what": "force closure at 10^5 placements, 3 fingers",
            "exact": f"{1e3 * fast:.1f} ms",
            "baseline": f"{slow:.0f} s (one LP per placement; median of 60, scaled)",
            "ratio": f"{slow / fast:,.0f}x",
            "note": f"same answers on the 60: {agree}",
        }
    )

    # Largest independent box: exact J^2 convex problems against grid brute force.
    for candidate, resolution in ((two, 60), (three, 12 if quick else 16)):
        exact_time, box = median_time(candidate.independent_box, repeats)
        axes, grid = grid_points(candidate.region.lengths, resolution)
        start = time.perf_counter()
        inside = np.asarray(candidate.region.contains(grid)).reshape([resolution] * len(axes))
        value = grid_box_volume(inside, axes)
        grid_time = time.perf_counter() - start
        rows.append(
            {
                "what": f"largest independent box, {candidate.region.fingers} fingers",
                "exact": f"{1e3 * exact_time:.0f} ms, volume {box.volume:.5g}",
                "baseline": f"{grid_time:.2f} s, volume {value:.5g} ({resolution}^{len(axes)} grid tested by Region.contains, every box)",
                "ratio": f"{grid_time / exact_time:,.0f}x",
                "note": f"grid short by {100 * (1 - value / box.volume):.1f}%",
            }
        )

    # Least grip force under gravity: one QP against the best of a grid of force QPs.
    cx = polygon.centroid[0]
    gravity = (0.0, -1.0, -cx)
    exact_time, best = median_time(lambda: gr.optimal_placement(three, wrench=gravity), repeats)
    _, grid = grid_points(three.region.lengths, 12)
    start = time.perf_counter()
    batch = gr.min_norm_forces_batch(polygon, three.edges, grid, MU, wrench=gravity)
    magnitudes = np.where(batch.held, np.linalg.norm(batch.forces.reshape(len(grid), -1), axis=1), np.inf)
    grid_time = time.perf_counter() - start
    rows.append(
        {
            "what": "least grip force against gravity, 3 fingers",
            "exact": f"{1e3 * exact_time:.0f} ms, ‖F‖ = {best.value:.6f} (global)",
            "baseline": f"{grid_time:.2f} s, ‖F‖ = {magnitudes.min():.6f} (12^3 grid, batched QPs)",
            "ratio": f"{grid_time / exact_time:,.0f}x",
            "note": f"grid worse by {100 * (magnitudes.min() / best.value - 1):.2f}%",
        }
    )

    # Largest epsilon: certified branch and bound against a grid with the same number of evaluations.
    exact_time, search = median_time(lambda: gr.optimal_placement(two, objective="epsilon-l1"), 1)
    side = int(np.sqrt(search.evaluations))
    _, grid = grid_points(two.region.lengths, side)
    start = time.perf_counter()
    grid_best = float(gr.grasp_quality(polygon, two.edges, grid, MU).max())
    grid_time = time.perf_counter() - start
    rows.append(
        {
            "what": "largest epsilon-l1, 2 fingers",
            "exact": f"{exact_time:.2f} s, {search.value:.5f} +- {search.certified_gap:.1g} "
            f"({search.evaluations} evaluations)",
            "baseline": f"{grid_time:.2f} s, {grid_best:.5f} ({side}^2 grid, no certificate)",
            "ratio": f"{grid_time / exact_time:.1f}x",
            "note": "the grid cannot say how far it is from the optimum",
        }
    )
    return rows


def markdown(rows: list[dict[str, str]], command: str) -> str:
    lines = [
        "# Beyond the paper: exact against sampling",
        "",
        f"Command: `{command}`. Machine: {describe()}. Medians over repeated runs in one process;",
        "the paper's object at mu = 0.5, edges (1, 3) and (0, 1, 3).",
        "",
        "| What | graspregion (exact) | sampling baseline | baseline / exact | note |",
        "| --- | --- | --- | --- | --- |",
    ]
    lines += [f"| {r['what']} | {r['exact']} | {r['baseline']} | {r['ratio']} | {r['note']} |" for r in rows]
    return "\n".join(lines) + "\n"
