"""Which qpsolvers backend should ``min_norm_forces`` use by default?

For every installed backend, solve the raw minimum-norm force QP (before graspregion's active-set
polish) at graspable placements of several polygons, with and without a gravity wrench, and report
success rate, raw constraint residual (relative to the largest force or load), objective error
against the best polished objective, and median solve time.

Run: ``python -m benchmarks.qp_default [--placements N]``
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

import graspregion as gr
from graspregion.forces import force_problem
from graspregion.paper import PAPER_MU, paper_polygon
from graspregion.solvers import polish, run_qp


def _placements(rng: np.random.Generator, count: int):
    cases = [(paper_polygon(), 3, PAPER_MU)]
    for d, fingers, mu in ((6, 2, 0.4), (7, 3, 0.6), (8, 4, 0.5)):
        angles = np.sort(rng.uniform(0, 2 * np.pi, d))
        radii = rng.uniform(0.5, 1.0, d) * 3
        cases.append((gr.Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])), fingers, mu))
    out = []
    per_case = max(1, count // len(cases))
    for polygon, fingers, mu in cases:
        analysis = gr.analyze(polygon, fingers, mu)
        candidates = [c for c in analysis.candidates if c.region.volume > 0]
        found = 0
        while found < per_case and candidates:
            candidate = candidates[rng.integers(len(candidates))]
            l = rng.uniform(0, candidate.region.lengths)
            if candidate.region.contains(l):
                cx, _ = polygon.centroid
                for wrench in ((0.0, 0.0, 0.0), (0.0, -1.0, -cx)):
                    out.append((polygon, candidate.edges, l, mu, np.array(wrench)))
                found += 1
    return out


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--placements", type=int, default=200)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    problems = _placements(rng, args.placements // 2)
    built = []
    for polygon, edges, l, mu, wrench in problems:
        G, h, A, b = force_problem(polygon.contacts(edges, mu), l, wrench, 1.0)
        magnitude = max(1.0, float(np.abs(wrench[:2]).max()), abs(wrench[2]) / polygon.size)
        built.append((G, h, A, b, magnitude))
    results = {}
    for solver in gr.available_qp_solvers():
        rows = []
        for G, h, A, b, magnitude in built:
            n2 = G.shape[1]
            P, q = 2 * np.eye(n2), np.zeros(n2)
            start = time.perf_counter()
            try:  # the backend's own answer, unchecked and unpolished
                x, _, _ = run_qp(solver, P, q, G, h, A, b)
            except gr.SolverError:
                rows.append((False, np.nan, np.nan, time.perf_counter() - start))
                continue
            elapsed = time.perf_counter() - start
            scale = max(magnitude, float(np.abs(x).max()))
            residual = max(float(np.max(G @ x - h, initial=0.0)), float(np.abs(A @ x - b).max())) / scale
            polished = polish(P, q, G, h, A, b, x, magnitude)
            rows.append((True, residual, (float(x @ x), float(polished @ polished)), elapsed))
        results[solver] = rows
    best = [min(r[k][2][1] for r in results.values() if r[k][0]) for k in range(len(built))]
    print(f"machine: {platform.machine()}, {platform.processor() or 'unknown cpu'}, python {platform.python_version()}")
    print(f"{len(built)} QPs (placements x {{no wrench, gravity}})")
    print("| backend | success | median raw residual | max raw residual | median objective error | median time (ms) |")
    print("| --- | --- | --- | --- | --- | --- |")
    for solver, rows in results.items():
        ok = [k for k, r in enumerate(rows) if r[0]]
        residuals = np.array([rows[k][1] for k in ok])
        errors = np.array([abs(rows[k][2][0] - best[k]) / best[k] for k in ok])
        times = np.array([r[3] for r in rows]) * 1e3
        print(
            f"| {solver} | {len(ok)}/{len(rows)} | {np.median(residuals):.1e} | {residuals.max():.1e} | "
            f"{np.median(errors):.1e} | {np.median(times):.2f} |"
        )


if __name__ == "__main__":
    main()
