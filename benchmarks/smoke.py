"""A seconds-long benchmark run for CI: the harness works, and every fast path agrees with the
LP path on a sample."""

from __future__ import annotations

import itertools
import tempfile
from pathlib import Path

import numpy as np

import graspregion as gr
from graspregion.paper import paper_polygon

from . import suite


def smoke() -> int:
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder)
        rows = suite.run(
            ("screening", "membership", "redundancy", "forces"),
            ["cvxpy-clarabel", "clarabel-direct", "highs-direct", "qpsolvers-clarabel"],
            per_set=6,
            output=out / "smoke.csv",
            progress=False,
        )
        summary = suite.summarise(suite.read(out / "smoke.csv"))
        report = suite.report(rows, out, command="smoke")
        assert report.is_file() and (out / "solvers_runtimes.png").is_file()
    assert rows and all(row["correct"] for row in rows), [r for r in rows if not r["correct"]]
    assert {t["set"] for t in summary} == {"screening", "membership", "redundancy", "forces"}

    polygon = gr.Polygon(np.column_stack([np.cos(np.linspace(0, 6, 14)), np.sin(np.linspace(0, 6, 14))]))
    for fingers in (2, 3):
        closed_form = gr.screen(polygon, fingers, 0.3, screening="closed-form")
        assert (
            closed_form
            == gr.screen(polygon, fingers, 0.3, screening="lp")
            == gr.screen(polygon, fingers, 0.3, screening="lp-loop")
        )
    paper = paper_polygon()
    for candidate in gr.analyze(paper, 3, 0.5).candidates:
        fast = candidate.region
        slow = gr.Candidate(paper, candidate.edges, 0.5, None, "lp").region
        assert abs(fast.volume - slow.volume) <= 1e-9 * fast.box_volume
        assert [p.label for p in fast.pieces] == [p.label for p in slow.pieces]
    region = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3)).region
    points = np.random.default_rng(0).uniform(0, region.lengths, (50, 3))
    batch = gr.min_norm_forces_batch(paper, (0, 1, 3), points, 0.5)
    for l, forces, held in itertools.islice(zip(points, batch.forces, batch.held, strict=True), 10):
        if held:
            np.testing.assert_allclose(forces, gr.min_norm_forces(paper, (0, 1, 3), l, 0.5), atol=1e-8)
    print(f"smoke: {len(rows)} benchmark solves correct; fast paths agree with the LP path")
    return 0
