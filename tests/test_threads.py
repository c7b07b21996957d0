"""Any call may run on any thread, at the same time as any other, and give the same answer as if alone.

Many objects go through every path (LP and closed-form screening, both region reductions, forces
one at a time and batched, both force-closure tests, independent boxes and optimal placement) on
a thread pool, in shuffled order and twice over, and each answer must equal the same
object's answer from a serial run.
"""

import os
import random
import stat
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from helpers import random_polygon

import graspregion as gr
from graspregion import io


def polygons():
    rng = np.random.default_rng(3)
    shapes = []
    for k in range(8):
        vertices = random_polygon(rng, 6 + k % 3, convex=k % 2 == 0, radius=1.0 + k)
        shapes.append((k, vertices, 0.3 + 0.05 * k))
    return shapes


def work(item):
    """Every path on one object; returns plain values to compare."""
    index, vertices, mu = item
    polygon = gr.Polygon(vertices)
    by_lp = gr.analyze(polygon, 3, mu, screening="lp", lp_solver="clarabel")
    closed_form = gr.analyze(polygon, 3, mu)
    result = {
        "lp": [c.edges for c in by_lp.candidates],
        "closed-form": [c.edges for c in closed_form.candidates],
        "two": [c.edges for c in gr.analyze(polygon, 2, mu, screening="lp", lp_solver="clarabel").candidates],
    }
    rng = np.random.default_rng(index)
    for candidate, lp_candidate in list(zip(closed_form.candidates, by_lp.candidates))[:2]:
        region, lp_region = candidate.region, lp_candidate.region
        placements = rng.uniform(0, region.lengths, size=(200, 3))
        inside = placements[region.contains(placements)][:6]
        result[candidate.edges] = {
            "volume": region.volume,
            "lp volume": lp_region.volume,
            "pieces": sorted(p.label for p in region.pieces),
            "lp pieces": sorted(p.label for p in lp_region.pieces),
            "vertices": sorted(np.round(np.vstack([p.vertices for p in region.pieces]), 9).tolist()),
            "contains": region.contains(placements).tolist(),
            "closure": candidate.force_closure(placements[:20]).tolist(),
            "closure lp": candidate.force_closure(placements[:5], test="lp").tolist(),
        }
        if len(inside):
            forces = []
            for l in inside[:3]:
                try:
                    forces.append(gr.min_norm_forces(polygon, candidate.edges, l, mu).tolist())
                except gr.NotGraspable:
                    forces.append(None)
            batch = gr.min_norm_forces_batch(polygon, candidate.edges, inside, mu, min_normal=0.5)
            result[candidate.edges]["forces"] = forces
            result[candidate.edges]["batch"] = [batch.held.tolist(), np.nan_to_num(batch.forces, nan=-1.0).tolist()]
    pair = next((c for c in gr.analyze(polygon, 2, mu).candidates if c.region.volume > 0), None)
    if pair is not None:
        try:
            best = gr.optimal_placement(pair)
            result["placement"] = (best.placement.tolist(), best.value)
        except gr.NotGraspable:
            result["placement"] = None
        try:
            box = pair.independent_box(objective="width")
            result["box"] = (box.lower.tolist(), box.upper.tolist())
        except gr.NotGraspable:
            result["box"] = None
    return index, result


def same(first, second, path="result"):
    """Equal, floats to 1e-9 relative (backends are deterministic; this only absorbs printing)."""
    if isinstance(first, dict):
        assert first.keys() == second.keys(), path
        for key in first:
            same(first[key], second[key], f"{path}[{key!r}]")
    elif isinstance(first, list | tuple):
        assert len(first) == len(second), path
        for k, (a, b) in enumerate(zip(first, second)):
            same(a, b, f"{path}[{k}]")
    elif isinstance(first, float):
        assert first == pytest.approx(second, rel=1e-9, abs=1e-12), path
    else:
        assert first == second, path


def test_every_path_gives_the_same_answers_on_a_thread_pool():
    items = polygons()
    serial = dict(work(item) for item in items)
    shuffled = items * 2
    random.Random(7).shuffle(shuffled)
    with ThreadPoolExecutor(max_workers=6) as pool:
        for index, result in pool.map(work, shuffled):
            same(result, serial[index], f"object {index}")


def test_writing_a_file_leaves_the_process_umask_alone(tmp_path, monkeypatch):
    old = os.umask(0o027)
    try:
        calls = []
        real = os.umask
        monkeypatch.setattr(os, "umask", lambda mask: calls.append(mask) or real(mask))
        io.write_json({"a": 1}, tmp_path / "out.json")
        assert calls == []  # never read by changing it: that races with other threads
        mode = stat.S_IMODE((tmp_path / "out.json").stat().st_mode)
        assert mode == 0o640  # 0666 under the umask 027, as a plain open() would give
    finally:
        os.umask(old)


def test_concurrent_writes_never_share_a_temporary_file(tmp_path):
    targets = [tmp_path / f"out{k}.json" for k in range(40)]
    with ThreadPoolExecutor(max_workers=8) as pool:
        list(pool.map(lambda k: io.write_json({"k": k}, targets[k % 4]), range(40)))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out0.json", "out1.json", "out2.json", "out3.json"]
