"""The speed targets of graspregion's fast paths, each measured against a baseline in the same run.

Every figure is a median over repeated runs. The baselines are what one would write without the
fast paths: a fresh cvxpy problem per combination or per placement (``naive_*`` below, Clarabel,
graspregion's tolerances), graspregion's own cached per-combination LP loop, its LP reference path
for regions, and its one-at-a-time force QP. Where a baseline would take minutes it is timed on a
random sample and its per-item median is used; the table says so.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

import graspregion as gr
from graspregion.paper import paper_polygon
from graspregion.solvers import backend

from .contact import contact_rows
from .machine import describe


def naive_margin(E1: np.ndarray) -> float:
    """The margin LP of one combination as a fresh cvxpy problem (the baseline for screening)."""
    import cvxpy as cp

    k = cp.Variable(E1.shape[1], nonneg=True)
    s = cp.Variable()
    problem = cp.Problem(cp.Minimize(s), [cp.abs(E1 @ k) <= s, cp.sum(k) == 1])
    problem.solve(solver="CLARABEL", **backend("clarabel").lp_options)
    return float(problem.value)


def naive_graspable(polygon: gr.Polygon, edges: tuple[int, ...], l: np.ndarray, mu: float) -> bool:
    """The direct contact-force LP at one placement as a fresh cvxpy problem (membership baseline)."""
    import cvxpy as cp

    rows = contact_rows(polygon, edges, l, mu)
    k = cp.Variable(rows.shape[1], nonneg=True)
    s = cp.Variable()
    problem = cp.Problem(cp.Minimize(s), [cp.abs(rows @ k) <= s, cp.sum(k) == 1])
    problem.solve(solver="CLARABEL", **backend("clarabel").lp_options)
    return float(problem.value) <= 1e-7


def median_time(function: Callable[[], object], repeats: int) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return float(np.median(times)), result


def convex_polygon(d: int, seed: int) -> gr.Polygon:
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, d))
    return gr.Polygon(np.column_stack([np.cos(angles), np.sin(angles)]))


@dataclass
class Row:
    what: str
    target: str
    measured: str
    baseline: str
    ratio: str
    met: bool


def measure(quick: bool = False) -> list[Row]:
    """Measure every target; ``quick`` shrinks samples and repeats (for a smoke run)."""
    repeats = 2 if quick else 7
    sample = 20 if quick else 300
    rng = np.random.default_rng(0)
    rows = []

    # 1. Screening a random convex 60-gon, 3 fingers.
    polygon = convex_polygon(60, 1)
    mu = 0.3
    fast_time, fast = median_time(lambda: gr.screen(polygon, 3, mu, screening="closed-form"), repeats)
    combos = list(itertools.combinations(range(60), 3))
    picks = [combos[i] for i in rng.choice(len(combos), sample, replace=False)]
    times = []
    accepted = set(fast)
    for combo in picks:
        start = time.perf_counter()
        margin = naive_margin(polygon.contacts(combo, mu).friction_matrix)
        times.append(time.perf_counter() - start)
        assert (margin <= 1e-7) == (combo in accepted), combo
    baseline = float(np.median(times)) * len(combos)
    ratio = baseline / fast_time
    rows.append(
        Row(
            "Screening every 3-edge combination of a random convex 60-gon (34,220)",
            ">= 5000x faster than one cvxpy problem per combination",
            f"{1e3 * fast_time:.1f} ms",
            f"{baseline:.1f} s (median of {sample} combinations x 34,220)",
            f"{ratio:,.0f}x",
            ratio >= 5000,
        )
    )

    # 2. All C(200, 3) combinations.
    polygon = convex_polygon(200, 2)
    big_time, big = median_time(lambda: gr.screen(polygon, 3, mu, screening="closed-form"), max(2, repeats // 2))
    rows.append(
        Row(
            "Screening all C(200, 3) = 1,313,400 combinations",
            "within 1 s",
            f"{big_time:.3f} s ({len(big):,} pass)",
            "-",
            "-",
            big_time <= 1.0,
        )
    )

    # 3. Batched LP on a 25-gon.
    polygon = convex_polygon(25, 3)
    batched_time, batched = median_time(lambda: gr.screen(polygon, 3, mu, screening="lp"), max(2, repeats // 2))
    combos = list(itertools.combinations(range(25), 3))
    if quick:
        combos = combos[:: len(combos) // sample]
    start = time.perf_counter()
    naive = [c for c in combos if naive_margin(polygon.contacts(c, mu).friction_matrix) <= 1e-7]
    naive_time = time.perf_counter() - start
    if quick:
        naive_time *= 2300 / len(combos)
        identical = set(naive) == set(batched) & set(combos)
    else:
        identical = naive == batched
    loop_time, loop = median_time(lambda: gr.screen(polygon, 3, mu, screening="lp-loop"), 1)
    ratio = naive_time / batched_time
    rows.append(
        Row(
            'screening="lp" batched on a 25-gon (2,300 combinations)',
            ">= 20x faster than one cvxpy problem per combination, identical answers",
            f"{batched_time:.3f} s",
            f"{naive_time:.2f} s fresh cvxpy problems; {loop_time:.2f} s cached per-combination loop",
            f"{ratio:.0f}x ({loop_time / batched_time:.1f}x vs the cached loop); identical: {identical and loop == batched}",
            ratio >= 20 and identical and loop == batched,
        )
    )

    # 4. Region.contains on 10^6 points of a 3-finger region.
    paper = paper_polygon()
    region = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3)).region
    points = rng.uniform(0, region.lengths, size=(1_000_000, 3))
    region.contains(points[:10])
    contains_time, inside = median_time(lambda: region.contains(points), repeats)
    times = []
    for l in points[:sample]:
        start = time.perf_counter()
        graspable = naive_graspable(paper, (0, 1, 3), l, 0.5)
        times.append(time.perf_counter() - start)
        assert graspable == bool(region.contains(l)) or np.min(np.abs(region.signed_distances(l))) < 1e-6
    per_point = float(np.median(times))
    ratio = per_point / (contains_time / len(points))
    rows.append(
        Row(
            "Region.contains on 10^6 points of a 3-finger region",
            "within 50 ms, >= 30000x faster than one direct LP per point",
            f"{1e3 * contains_time:.1f} ms",
            f"{1e3 * per_point:.2f} ms per point (median of {sample})",
            f"{ratio:,.0f}x",
            contains_time <= 0.05 and ratio >= 30000,
        )
    )

    # 5. Building one 3-finger region.
    def build(reduction: str) -> float:
        candidate = gr.Candidate(paper, (0, 1, 3), 0.5, None, reduction)
        region = candidate.region
        _ = [p.vertices for p in region.pieces]
        return region.volume

    build_time, volume = median_time(lambda: build("enumerate"), 5 if quick else 25)
    lp_time, lp_volume = median_time(lambda: build("lp"), 2 if quick else 5)
    assert abs(volume - lp_volume) <= 1e-9 * volume
    rows.append(
        Row(
            "Building one 3-finger region (paper, edges 0,1,3: pieces, vertices, volume)",
            "within 20 ms median",
            f"{1e3 * build_time:.1f} ms",
            f"{1e3 * lp_time:.0f} ms with LP calls (reduction='lp')",
            f"{lp_time / build_time:.1f}x",
            build_time <= 0.02,
        )
    )

    # 6. Batched minimum-norm forces.
    placements = rng.uniform(0, region.lengths, size=(2000, 3))
    placements = placements[region.contains(placements)]
    gr.min_norm_forces_batch(paper, (0, 1, 3), placements[:5], 0.5)
    batch_time, batch = median_time(
        lambda: gr.min_norm_forces_batch(paper, (0, 1, 3), placements, 0.5), max(2, repeats // 2)
    )
    rate = len(placements) / batch_time
    times = []
    for l in placements[: sample // 3]:
        start = time.perf_counter()
        try:
            gr.min_norm_forces(paper, (0, 1, 3), l, 0.5)
        except gr.NotGraspable:
            pass
        times.append(time.perf_counter() - start)
    single_rate = 1.0 / float(np.median(times))
    rows.append(
        Row(
            f"min_norm_forces batched ({len(placements)} graspable placements)",
            ">= 2000 placements/s",
            f"{rate:,.0f} placements/s",
            f"{single_rate:,.0f}/s one at a time",
            f"{rate / single_rate:.1f}x",
            rate >= 2000,
        )
    )
    return rows


def markdown(rows: list[Row], command: str) -> str:
    lines = [
        "# Speed targets",
        "",
        f"Command: `{command}`",
        "",
        f"Machine: {describe()}",
        "",
        "Medians of repeated runs; baselines measured in the same process (see benchmarks/targets.py).",
        "",
        "| what | target | measured | baseline | ratio | met |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    lines += [
        f"| {r.what} | {r.target} | {r.measured} | {r.baseline} | {r.ratio} | {'yes' if r.met else 'NO'} |"
        for r in rows
    ]
    return "\n".join(lines) + "\n"
