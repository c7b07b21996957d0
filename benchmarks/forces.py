"""Minimum-norm forces at controller rate (issue 13), each figure against a baseline in the same run.

The baseline is the same QP written by hand from the placement in plain numpy, about fifteen lines
(:func:`handwritten_qp`: world-frame forces, torques about the origin, ``P = 2 I``), solved by
``qpsolvers.solve_qp(..., solver="daqp")``; nothing of graspregion is used in it but the polygon's
vertex data. Every installed qpsolvers backend is timed through the same function.

Timing: every figure is a median of single calls timed with ``time.perf_counter``; a method and
its baseline are timed *interleaved* (baseline call, method call, baseline call, ...) over the
same placements, so that the load of this shared machine falls on both alike. Throughputs are
medians of repeated whole runs (a batch, or a Python loop of baseline calls).

Cases: the paper's object with edges (0, 1, 3) (the targets), the best-volume candidate of the
paper's object with 2 and 4 fingers and of a hexagon with 5 fingers (as screened by
:func:`graspregion.analyze`), ``mu = 0.5``, ``min_normal = 1`` and gravity ``(0, -1)`` acting at the
centroid, at placements sampled inside the candidate's region where the object is held.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

import graspregion as gr

from .machine import describe

MU = 0.5
MIN_NORMAL = 1.0


def handwritten_qp(
    polygon: gr.Polygon, edges: Sequence[int], l: Any, mu: float, w: Any, min_normal: float, solver: str
) -> Any:
    """The minimum-norm force QP written by hand and solved by one qpsolvers backend (the baseline)."""
    import qpsolvers

    idx = list(edges)
    n = len(idx)
    r = polygon.edge_starts[idx] + np.asarray(l)[:, None] * polygon.edge_directions[idx]
    nn = polygon.inward_normals[idx]
    t = polygon.edge_directions[idx]
    A = np.zeros((3, 2 * n))
    A[0, 0::2] = 1.0
    A[1, 1::2] = 1.0
    A[2, 0::2] = -r[:, 1]
    A[2, 1::2] = r[:, 0]
    b = -np.asarray(w, dtype=float)
    G = np.zeros((3 * n, 2 * n))
    h = np.zeros(3 * n)
    for i in range(n):
        G[3 * i, 2 * i : 2 * i + 2] = t[i] - mu * nn[i]
        G[3 * i + 1, 2 * i : 2 * i + 2] = -t[i] - mu * nn[i]
        G[3 * i + 2, 2 * i : 2 * i + 2] = -nn[i]
        h[3 * i + 2] = -min_normal
    return qpsolvers.solve_qp(2.0 * np.eye(2 * n), np.zeros(2 * n), G, h, A, b, solver=solver)


def gravity(polygon: gr.Polygon, angle: float = 0.0) -> tuple[float, float, float]:
    """A unit weight acting at the centroid, tilted by ``angle`` (torque about the origin)."""
    cx, cy = (float(v) for v in polygon.centroid)
    fx, fy = math.sin(angle), -math.cos(angle)
    return fx, fy, cx * fy - cy * fx


def _paper() -> gr.Polygon:
    return gr.Polygon([(2, 7), (2, 2), (13, 2), (8, 7)])


def _hexagon() -> gr.Polygon:
    angles = np.linspace(0, 2 * np.pi, 7)[:-1] + 0.3
    return gr.Polygon([(np.cos(a) * 5 + 1, np.sin(a) * 4 + 2) for a in angles])


def cases() -> list[tuple[str, gr.Polygon, tuple[int, ...], Any]]:
    """``(label, polygon, edges, region)`` for 3 (the targets), 2, 4 and 5 fingers."""
    out = []
    for name, polygon, fingers in (
        ("paper", _paper(), 3),
        ("paper", _paper(), 2),
        ("paper", _paper(), 4),
        ("hexagon", _hexagon(), 5),
    ):
        analysis = gr.analyze(polygon, fingers, MU)
        if fingers == 3:
            candidate = analysis.candidate((0, 1, 3))
        else:
            candidate = max(analysis.candidates, key=lambda c: c.region.volume)
        edges = tuple(int(e) for e in candidate.edges)
        out.append((f"{name}, {fingers} fingers, edges {edges}", polygon, edges, candidate.region))
    return out


def held_placements(polygon: gr.Polygon, edges: tuple[int, ...], region: Any, count: int, seed: int) -> np.ndarray:
    """``count`` placements inside the region where gravity is held (by both methods)."""
    rng = np.random.default_rng(seed)
    w = gravity(polygon)
    found: list[np.ndarray] = []
    total = 0
    while total < count:
        pts = rng.uniform(0, 1, (max(4 * count, 1000), len(edges))) * region.lengths
        pts = pts[region.contains(pts)]
        pts = pts[gr.min_norm_forces_batch(polygon, edges, pts, MU, wrench=w, min_normal=MIN_NORMAL).held]
        found.append(pts)
        total += len(pts)
    return np.concatenate(found)[:count]


def smooth_path(
    polygon: gr.Polygon, edges: tuple[int, ...], region: Any, steps: int, seed: int
) -> list[tuple[list[float], tuple[float, float, float]]]:
    """A control loop's inputs: placements along a smooth path inside the region, a slowly tilting weight."""
    waypoints = held_placements(polygon, edges, region, 12, seed)
    t = np.linspace(0.0, len(waypoints) - 1.0, 4 * steps)
    k = np.minimum(t.astype(int), len(waypoints) - 2)
    f = (t - k)[:, None]
    # a smooth (C1) interpolation between waypoints
    f = f * f * (3.0 - 2.0 * f)
    path = waypoints[k] * (1.0 - f) + waypoints[k + 1] * f
    angles = 0.15 * np.sin(np.linspace(0.0, 4.0 * np.pi, len(path)))
    inputs = []
    for p, a in zip(path, angles, strict=True):
        w = gravity(polygon, float(a))
        if region.contains(p):
            inputs.append((p.tolist(), w))
    solver = gr.ForceSolver(polygon, edges, MU, min_normal=MIN_NORMAL)
    inputs = [(p, w) for p, w in inputs if solver.solve(p, w, warm_start=False).held]
    return inputs[:steps]


def interleaved(functions: Sequence[Callable[[Any], object]], items: Sequence[Any], repeats: int) -> list[float]:
    """Median seconds per call of each function over ``items``, the calls interleaved."""
    times: list[list[float]] = [[] for _ in functions]
    for function in functions:  # warm up
        function(items[0])
    clock = time.perf_counter
    for _ in range(repeats):
        for item in items:
            for j, function in enumerate(functions):
                start = clock()
                function(item)
                times[j].append(clock() - start)
    return [float(np.median(t)) for t in times]


def rates(functions: Sequence[Callable[[], object]], counts: Sequence[int], repeats: int) -> list[float]:
    """Median items per second of each ``function()`` (handling ``count`` items), the runs interleaved."""
    times: list[list[float]] = [[] for _ in functions]
    for function in functions:  # warm up
        function()
    for _ in range(repeats):
        for j, function in enumerate(functions):
            start = time.perf_counter()
            function()
            times[j].append(time.perf_counter() - start)
    return [count / float(np.median(t)) for count, t in zip(counts, times, strict=True)]


def _us(seconds: float) -> str:
    return f"{1e6 * seconds:.1f} µs"


def _row(section: str, what: str, target: str, measured: str, baseline: str, ratio: str, met: bool | None) -> dict:
    return {
        "section": section,
        "what": what,
        "target": target,
        "measured": measured,
        "baseline": baseline,
        "ratio": ratio,
        "met": met,
    }


def _check_agreement(polygon: gr.Polygon, edges: tuple[int, ...], placements: np.ndarray) -> None:
    """The benchmark's sanity check: graspregion's forces are DAQP's, to the backends' accuracy."""
    w = gravity(polygon)
    for l in placements[:20]:
        ours = gr.min_norm_forces(polygon, edges, l, MU, wrench=w, min_normal=MIN_NORMAL).ravel()
        theirs = handwritten_qp(polygon, edges, l, MU, w, MIN_NORMAL, "daqp")
        assert theirs is not None and np.abs(ours - theirs).max() <= 1e-6 * max(1.0, np.abs(theirs).max()), l


def measure(quick: bool = False) -> list[dict]:
    """Measure the targets and the other figures; ``quick`` shrinks samples and repeats (a smoke run).

    Returns
    -------
    list of dict
        One per table row: ``section``, ``what``, ``target``, ``measured``, ``baseline``,
        ``ratio`` and ``met`` (None where there is no target).
    """
    import qpsolvers

    warnings.simplefilter("ignore")  # backends' accuracy warnings are not under test here
    singles = 60 if quick else 300  # placements timed per figure
    repeats = 2 if quick else 5  # passes over them
    batch_size = 10_000 if quick else 100_000
    loop_size = 200 if quick else 1000
    rows: list[dict] = []
    for index, (label, polygon, edges, region) in enumerate(cases()):
        n = len(edges)
        w = gravity(polygon)
        placements = held_placements(polygon, edges, region, max(singles, batch_size), index)
        if index == 0:
            _check_agreement(polygon, edges, placements)
        sample = [p.tolist() for p in placements[:singles]]
        solver = gr.ForceSolver(polygon, edges, MU, min_normal=MIN_NORMAL)

        def daqp(l: Any, polygon: gr.Polygon = polygon, edges: tuple[int, ...] = edges, w: Any = w) -> object:
            return handwritten_qp(polygon, edges, l, MU, w, MIN_NORMAL, "daqp")

        def single(l: Any, polygon: gr.Polygon = polygon, edges: tuple[int, ...] = edges, w: Any = w) -> object:
            return gr.min_norm_forces(polygon, edges, l, MU, wrench=w, min_normal=MIN_NORMAL)

        base, one = interleaved([daqp, single], sample, repeats)
        # the control loop: consecutive placements along a path, the weight tilting slowly
        path = smooth_path(polygon, edges, region, singles, 100 + index)

        def daqp_step(item: Any, polygon: gr.Polygon = polygon, edges: tuple[int, ...] = edges) -> object:
            return handwritten_qp(polygon, edges, item[0], MU, item[1], MIN_NORMAL, "daqp")

        def warm(item: Any, solver: gr.ForceSolver = solver) -> object:
            return solver.solve(item[0], item[1])

        def cold(item: Any, solver: gr.ForceSolver = solver) -> object:
            return solver.solve(item[0], item[1], warm_start=False)

        # interleaved by step, the warm calls in path order (each warm-starts from the previous)
        base_path, warm_time, cold_time = interleaved([daqp_step, warm, cold], path, repeats)
        warm_share = np.mean([solver.solve(p, q).method == "warm-start" for p, q in path])
        batch = placements[:batch_size]
        loop = list(placements[:loop_size])

        def run_batch(
            batch: np.ndarray = batch, polygon: gr.Polygon = polygon, edges: tuple[int, ...] = edges, w: Any = w
        ) -> object:
            return gr.min_norm_forces_batch(polygon, edges, batch, MU, wrench=w, min_normal=MIN_NORMAL)

        def run_loop(loop: list = loop, daqp: Callable[[Any], object] = daqp) -> object:
            return [daqp(p) for p in loop]

        batch_rate, loop_rate = rates([run_batch, run_loop], [len(batch), len(loop)], 3 if quick else 7)
        held = gr.min_norm_forces_batch(polygon, edges, batch, MU, wrench=w, min_normal=MIN_NORMAL)
        assert held.held.all() and not held.fallback.any(), label

        if n == 3:
            section = "targets"
            rows.append(
                _row(
                    section,
                    f"one `min_norm_forces` call with gravity ({label}; {len(sample)} placements)",
                    "<= 1.5x the hand-written DAQP call (aim 1.2x)",
                    _us(one),
                    _us(base) + " hand-written DAQP",
                    f"{one / base:.2f}x",
                    one / base <= 1.5,
                )
            )
            rows.append(
                _row(
                    section,
                    f"`ForceSolver.solve`, one placement, warm start along a path, weight tilting ({label}; {len(path)} steps, {100 * warm_share:.0f}% warm-started)",
                    "<= 0.5x the hand-written DAQP call (aim 0.4x)",
                    _us(warm_time),
                    _us(base_path) + " hand-written DAQP",
                    f"{warm_time / base_path:.2f}x",
                    warm_time / base_path <= 0.5,
                )
            )
            rows.append(
                _row(
                    section,
                    f"`ForceSolver.solve`, cold (`warm_start=False`), same path ({label})",
                    "-",
                    _us(cold_time),
                    _us(base_path) + " hand-written DAQP",
                    f"{cold_time / base_path:.2f}x",
                    None,
                )
            )
            rows.append(
                _row(
                    section,
                    f"`min_norm_forces_batch` ({label}; {len(batch):,} placements)",
                    ">= 100,000 placements/s and >= 10x a loop of hand-written DAQP calls (aim 13x)",
                    f"{batch_rate:,.0f} placements/s",
                    f"{loop_rate:,.0f} placements/s, a loop of hand-written DAQP calls",
                    f"{batch_rate / loop_rate:.1f}x",
                    batch_rate >= 100_000 and batch_rate / loop_rate >= 10,
                )
            )
            # every installed backend, written by hand the same way
            for name in qpsolvers.available_solvers:
                if name == "daqp":
                    continue
                few = sample[: max(10, len(sample) // 10)]

                def backend(
                    l: Any, name: str = name, polygon: gr.Polygon = polygon, edges: tuple[int, ...] = edges, w: Any = w
                ) -> object:
                    return handwritten_qp(polygon, edges, l, MU, w, MIN_NORMAL, name)

                try:
                    base_b, other = interleaved([daqp, backend], few, repeats)
                except Exception as exn:  # noqa: BLE001 - a backend's failure is a figure too
                    rows.append(
                        _row(
                            "backends",
                            f"hand-written qpsolvers `{name}`, one call ({label})",
                            "-",
                            type(exn).__name__,
                            "-",
                            "-",
                            None,
                        )
                    )
                    continue
                rows.append(
                    _row(
                        "backends",
                        f"hand-written qpsolvers `{name}`, one call ({label})",
                        "-",
                        _us(other),
                        _us(base_b) + " hand-written DAQP",
                        f"{other / base_b:.2f}x",
                        None,
                    )
                )
            few = sample[: max(10, len(sample) // 10)]

            def clarabel(l: Any, polygon: gr.Polygon = polygon, edges: tuple[int, ...] = edges, w: Any = w) -> object:
                return gr.min_norm_forces(polygon, edges, l, MU, wrench=w, min_normal=MIN_NORMAL, qp_solver="clarabel")

            base_c, reference = interleaved([daqp, clarabel], few, repeats)
            rows.append(
                _row(
                    "backends",
                    f'`gr.min_norm_forces(..., qp_solver="clarabel")`, one call ({label}; the path before the exact method)',
                    "-",
                    _us(reference),
                    _us(base_c) + " hand-written DAQP",
                    f"{reference / base_c:.2f}x",
                    None,
                )
            )
        else:
            section = "fingers"
            rows.append(
                _row(
                    section,
                    f"one `min_norm_forces` call ({label})",
                    "-",
                    _us(one),
                    _us(base) + " hand-written DAQP",
                    f"{one / base:.2f}x",
                    None,
                )
            )
            rows.append(
                _row(
                    section,
                    f"`ForceSolver.solve`, warm start along a path ({label}; {100 * warm_share:.0f}% warm-started)",
                    "-",
                    _us(warm_time),
                    _us(base_path) + " hand-written DAQP",
                    f"{warm_time / base_path:.2f}x",
                    None,
                )
            )
            rows.append(
                _row(
                    section,
                    f"`ForceSolver.solve`, cold ({label})",
                    "-",
                    _us(cold_time),
                    _us(base_path) + " hand-written DAQP",
                    f"{cold_time / base_path:.2f}x",
                    None,
                )
            )
            rows.append(
                _row(
                    section,
                    f"`min_norm_forces_batch` ({label}; {len(batch):,} placements)",
                    "-",
                    f"{batch_rate:,.0f} placements/s",
                    f"{loop_rate:,.0f} placements/s, a loop of hand-written DAQP calls",
                    f"{batch_rate / loop_rate:.1f}x",
                    None,
                )
            )
    order = {"targets": 0, "fingers": 1, "backends": 2}
    rows.sort(key=lambda r: order[r["section"]])
    return rows


def markdown(rows: list[dict], command: str) -> str:
    """The results page: command, machine, and one table (targets, finger counts, backends)."""
    lines = [
        "# Minimum-norm forces at controller rate",
        "",
        f"Command: `{command}`",
        "",
        f"Machine: {describe()}",
        "",
        "Medians of single calls, each timed interleaved with its baseline in the same run (see "
        "benchmarks/forces.py); the baseline is the same QP written by hand in numpy and solved by "
        '`qpsolvers.solve_qp(..., solver="daqp")`. Gravity at the centroid, mu = 0.5, min_normal = 1, '
        "placements inside the region where the object is held.",
        "",
        "| what | target | measured | baseline | ratio | met |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        met = "-" if r["met"] is None else ("yes" if r["met"] else "NO")
        lines.append(f"| {r['what']} | {r['target']} | {r['measured']} | {r['baseline']} | {r['ratio']} | {met} |")
    return "\n".join(lines) + "\n"
