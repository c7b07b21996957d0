"""The paper's claim, measured: the analytic region against scanning sample placements.

The scanning method puts a regular grid of ``k`` sample positions on each edge (cell centres) and
runs one direct LP per sample placement (the contact-force LP: forces and torque balanced with
``k >= 0``, ``1'k = 1``, through graspregion's cached cvxpy LP, the fastest per-LP path it has).
The graspable fraction of samples times the box volume estimates the region's volume. The exact
method is ``analyze`` plus ``region.volume`` for the same combination.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

import graspregion as gr
from graspregion.paper import paper_polygon
from graspregion.solvers import solve_lp

from .contact import contact_rows, margin_lp
from .machine import describe


def direct_lp_graspable(polygon: gr.Polygon, edges: tuple[int, ...], l: np.ndarray, mu: float) -> bool:
    data = margin_lp(contact_rows(polygon, edges, l, mu))
    return solve_lp(data["c"], data["A_ub"], data["b_ub"], data["A_eq"], data["b_eq"]).objective <= 1e-7


FLOOR = 1e-5  # relative volume errors below this are drawn at it on the log scale


@dataclass
class Scan:
    case: str
    k: int
    samples: int
    seconds: float
    error: float


def exact_time(
    polygon: gr.Polygon, fingers: int, edges: tuple[int, ...], mu: float, repeats: int = 5
) -> tuple[float, float]:
    times, volume = [], 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        volume = gr.analyze(polygon, fingers, mu).candidate(edges).region.volume
        times.append(time.perf_counter() - start)
    return float(np.median(times)), volume


def scan(polygon: gr.Polygon, edges: tuple[int, ...], mu: float, k: int, exact: float) -> tuple[float, float, int]:
    lengths = polygon.edge_lengths[list(edges)]
    axes = [(np.arange(k) + 0.5) / k * L for L in lengths]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(edges))
    start = time.perf_counter()
    hits = sum(direct_lp_graspable(polygon, edges, l, mu) for l in grid)
    seconds = time.perf_counter() - start
    estimate = hits / len(grid) * float(np.prod(lengths))
    return seconds, abs(estimate - exact) / exact, len(grid)


def star() -> gr.Polygon:
    """A fixed nonconvex heptagon: its area, 34.741, is below its convex hull's, 37.074.

    (The heptagon used before, from seed 7, was convex: its area equalled its hull's, 34.975.)
    """
    rng = np.random.default_rng(14)
    angles = (np.arange(7) + rng.uniform(0.2, 0.8, 7)) * 2 * np.pi / 7
    radii = rng.uniform(0.35, 1.0, 7) * 5
    return gr.Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))


def hull_area(polygon: gr.Polygon) -> float:
    """Area of the polygon's convex hull: equal to its area exactly when it is convex."""
    from scipy.spatial import ConvexHull

    return float(ConvexHull(polygon.vertices).volume)


CASES = (
    ("paper, 2 fingers, edges 1,3", paper_polygon, 2, (1, 3), (4, 8, 16, 32, 64, 128)),
    ("paper, 2 fingers, edges 1,2 (the corner pinch)", paper_polygon, 2, (1, 2), (4, 8, 16, 32, 64, 128, 256)),
    ("paper, 3 fingers, edges 0,1,3", paper_polygon, 3, (0, 1, 3), (4, 8, 12, 16, 24, 32)),
    ("nonconvex heptagon, 3 fingers, edges 0,1,3", star, 3, (0, 1, 3), (4, 8, 12, 16, 24, 32)),
)


def measure(quick: bool = False) -> tuple[list[Scan], dict[str, tuple[float, float]]]:
    scans, exact = [], {}
    direct_lp_graspable(paper_polygon(), (1, 3), np.array([1.0, 1.0]), 0.5)  # compile the LP once
    for case, shape, fingers, edges, ks in CASES:
        polygon = shape()
        if edges not in gr.screen(polygon, fingers, 0.5):
            raise AssertionError(f"{case}: edges {edges} are not a candidate")
        exact[case] = exact_time(polygon, fingers, edges, 0.5)
        for k in ks[:2] if quick else ks:
            seconds, error, samples = scan(polygon, edges, 0.5, k, exact[case][1])
            scans.append(Scan(case, k, samples, seconds, error))
    return scans, exact


def markdown(scans: list[Scan], exact: dict[str, tuple[float, float]], command: str) -> str:
    lines = [
        "# Analytic region against scanning (the paper's claim)",
        "",
        f"Command: `{command}`",
        "",
        f"Machine: {describe()}",
        "",
        "Scanning: a k-point grid on each edge, one direct contact-force LP per sample placement.",
        "Exact: `analyze` then `region.volume` for the same combination (screening included).",
        "",
        "| case | k per edge | samples | scanning time (s) | volume error | exact time (s) | exact is faster by |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for s in scans:
        seconds, _ = exact[s.case]
        lines.append(
            f"| {s.case} | {s.k} | {s.samples} | {s.seconds:.3f} | {100 * s.error:.2f}% | {seconds:.4f} | {s.seconds / seconds:,.0f}x |"
        )
    lines += [
        "",
        "## At equal accuracy (1% volume error)",
        "",
        "| case | coarsest grid within 1% (and every finer one) | scanning time (s) | exact time (s) | ratio |",
        "| --- | --- | --- | --- | --- |",
    ]
    for case in exact:
        mine = [s for s in scans if s.case == case]
        good = [s for k, s in enumerate(mine) if all(t.error <= 0.01 for t in mine[k:])]
        if good:
            s = good[0]
            lines.append(
                f"| {case} | k = {s.k} ({s.samples} samples, error {100 * s.error:.2f}%) | {s.seconds:.2f} | {exact[case][0]:.4f} | {s.seconds / exact[case][0]:,.0f}x |"
            )
        else:
            lines.append(f"| {case} | not reached in this run | - | {exact[case][0]:.4f} | - |")
    lines += ["", "![scanning](scanning.png)", ""]
    return "\n".join(lines)


def plot(scans: list[Scan], exact: dict[str, tuple[float, float]], path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, ax = plt.subplots(figsize=(10, 4.8), layout="constrained")
    colours = ("#0072B2", "#D55E00", "#009E73", "#CC79A7")
    for colour, case in zip(colours, exact, strict=False):
        mine = [s for s in scans if s.case == case]
        errors = [100 * max(s.error, FLOOR) for s in mine]
        ax.plot([s.seconds for s in mine], errors, "o-", color=colour, label=f"scanning: {case}")
        for s, error in zip(mine, errors, strict=True):
            ax.annotate(f"k={s.k}", (s.seconds, error), textcoords="offset points", xytext=(4, 4), fontsize=7)
        ax.axvline(exact[case][0], color=colour, ls="--", label=f"exact (error 0): {case}")
    ax.axhline(1.0, color="black", lw=0.8, ls=":", label="1% volume error")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"volume error (%; zero drawn at {100 * FLOOR:g}%)")
    ax.set_title("Scanning sample placements against the exact region")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    figure.savefig(path, dpi=110)
    plt.close(figure)
