"""Datasets on Dask (:mod:`graspregion.batch`): speed-up from 1 to 2 workers, overhead, memory.

The dataset: 1,000 random star polygons (:func:`benchmarks.problems.random_star`) of 10 to 40
edges, mu = 0.5, 3 fingers, every candidate's volume (``Analysis.table()``'s default columns).

- *plain loop*: ``gr.analyze(polygon, 3, 0.5).table()`` for every object, one after the other,
  in this process (the baseline: what one writes without graspregion.batch);
- *batch, K workers*: :func:`graspregion.batch.analyze_dataset` on the ``LocalCluster`` of K
  single-threaded worker processes that ``graspregion batch --workers K`` starts
  (:func:`graspregion.batch.dask_client`), writing both Parquet tables to a temporary directory. The
  cluster is started (and warmed by a tiny run, so that the workers have imported graspregion)
  before the clock starts: the figure is the run, not the cluster's start-up (a few seconds,
  once per session).

Every figure is a median over repeats. The speed-up is ``t(1 worker) / t(2 workers)``; the
overhead ``t(1 worker) / t(plain loop) - 1``; the peak memory of each worker is its peak
resident set size (``VmHWM``, read in the worker with ``client.run``).
The batch's tables are checked against the loop's, object by object, candidate by candidate.
"""

from __future__ import annotations

import resource
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

import graspregion as gr
from graspregion.batch import analyze_dataset, dask_client
from graspregion.io import Problem

from .machine import describe
from .problems import random_star

FINGERS = 3
MU = 0.5
#: The targets of issue 14.
SPEEDUP_TARGET = 1.6
OVERHEAD_TARGET = 0.15


def dataset(count: int, seed: int = 14) -> list[Problem]:
    """``count`` random star polygons of 10 to 40 edges (the same for the same seed)."""
    rng = np.random.default_rng(seed)
    sizes = rng.integers(10, 41, count)
    return [
        Problem(random_star(int(d), seed=seed * 100_000 + k).vertices.tolist(), MU, None, id=f"star-{k:04d}")
        for k, d in enumerate(sizes)
    ]


def plain_loop(problems: list[Problem]) -> dict[str, Any]:
    """The baseline: one ``analyze(...).table()`` after the other, in this process."""
    return {p.id: gr.analyze(gr.Polygon(np.array(p.vertices)), FINGERS, p.mu).table() for p in problems}


def _peak_rss_mib() -> float:
    """This process's peak resident set size, in MiB.

    ``VmHWM`` of ``/proc/self/status`` where there is one: ``getrusage``'s ``ru_maxrss`` survives
    ``exec`` on Linux, so a worker process spawned by a client holding 1 GiB would report 1 GiB.
    """
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024  # kB
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux


def _cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _batch_seconds(client: Any, problems: list[Problem], repeats: int) -> tuple[float, float, Any]:
    """Median wall-clock seconds, median CPU seconds of all workers together, and the last tables."""
    times, cpu, result = [], [], None
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as directory:
            before = client.run(_cpu_seconds)
            start = time.perf_counter()
            run = analyze_dataset(problems, FINGERS, client=client, out=Path(directory) / "out")
            objects, candidates = run.objects, run.candidates  # read back while the parts exist
            times.append(time.perf_counter() - start)
            after = client.run(_cpu_seconds)
            cpu.append(sum(after[worker] - before[worker] for worker in after))
            result = (objects, candidates)
    return float(np.median(times)), float(np.median(cpu)), result


def _check(reference: dict[str, Any], tables: tuple[Any, Any]) -> float:
    """The largest relative volume difference between the batch's candidates and the loop's (must be ~0)."""
    objects, candidates = tables
    if set(objects.column("status").to_pylist()) != {"ok"}:
        raise AssertionError("the benchmark's batch has error rows")
    ids = np.asarray(candidates.column("id").to_pylist(), dtype=object)
    volumes = candidates.column("volume").to_numpy()
    edges = np.asarray(candidates.column("edges").to_pylist())
    start, worst = 0, 0.0
    for identifier, table in reference.items():
        stop = start + table.rows
        if not (ids[start:stop] == identifier).all() or not np.array_equal(edges[start:stop], table["edges"]):
            raise AssertionError(f"the batch's candidates of {identifier} differ from the loop's")
        scale = np.maximum(np.abs(table["volume"]), np.finfo(float).tiny)
        if table.rows:
            worst = max(worst, float(np.max(np.abs(volumes[start:stop] - table["volume"]) / scale)))
        start = stop
    if start != len(ids):
        raise AssertionError("the batch has more candidates than the loop")
    return worst


def measure(quick: bool = False) -> list[dict[str, Any]]:
    """One row per configuration: plain loop, 1 worker, 2 workers (``quick``: 60 objects, one repeat)."""
    count, repeats = (60, 1) if quick else (1000, 3)
    problems = dataset(count)
    edges = [len(p.vertices) for p in problems]
    times, cpu = [], []
    reference: dict[str, Any] = {}
    for _ in range(repeats):
        start, cpu_start = time.perf_counter(), time.process_time()
        reference = plain_loop(problems)
        times.append(time.perf_counter() - start)
        cpu.append(time.process_time() - cpu_start)
    loop_seconds = float(np.median(times))
    candidates = sum(table.rows for table in reference.values())
    rows: list[dict[str, Any]] = [
        {
            "what": "plain loop, this process",
            "workers": 1,
            "seconds": loop_seconds,
            "cpu": float(np.median(cpu)),
            "peak_mib": [_peak_rss_mib()],
            "objects": count,
            "candidates": candidates,
            "edges": (min(edges), max(edges)),
            "repeats": repeats,
            "worst_rel": 0.0,
        }
    ]
    for workers in (1, 2):
        with dask_client(workers=workers) as client:  # the local cluster graspregion batch --workers K starts
            analyze_dataset(problems[:4], FINGERS, client=client)  # warm: graspregion imported in the workers
            seconds, cpu_seconds, tables = _batch_seconds(client, problems, repeats)
            peaks = client.run(_peak_rss_mib)
        rows.append(
            {
                "what": f"graspregion.batch, {workers} worker{'s' if workers > 1 else ''}",
                "workers": workers,
                "seconds": seconds,
                "cpu": cpu_seconds,
                "peak_mib": sorted(peaks.values()),
                "objects": count,
                "candidates": tables[1].num_rows,
                "edges": (min(edges), max(edges)),
                "repeats": repeats,
                "worst_rel": _check(reference, tables),
            }
        )
    return rows


def markdown(rows: list[dict[str, Any]], command: str) -> str:
    loop, one, two = rows[0], rows[1], rows[2]
    speedup = one["seconds"] / two["seconds"]
    overhead = one["seconds"] / loop["seconds"] - 1
    low, high = loop["edges"]
    lines = [
        "# Datasets on Dask: graspregion.batch",
        "",
        f"Command: `{command}`. Machine: {describe()}.",
        f"{loop['objects']:,} random star polygons of {low} to {high} edges, mu = {MU}, {FINGERS} fingers, every "
        f"candidate's volume ({loop['candidates']:,} candidates); medians over {loop['repeats']} repeats. "
        "Batch runs write both Parquet tables; the cluster is started and warmed before the clock starts.",
        "",
        "| Run | seconds | objects / s | CPU seconds (workers) | peak memory per process (MiB) "
        "| batch = loop (worst relative volume difference) |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for row in rows:
        peaks = ", ".join(f"{value:.0f}" for value in row["peak_mib"])
        lines.append(
            f"| {row['what']} | {row['seconds']:.2f} | {row['objects'] / row['seconds']:.1f} | {row['cpu']:.2f} | {peaks} | "
            f"{row['worst_rel']:.1e} |"
        )
    lines += [
        "",
        "| Target | measured | met |",
        "| --- | --- | --- |",
        f"| speed-up from 1 to 2 workers >= {SPEEDUP_TARGET}x | {speedup:.2f}x | "
        f"{'yes' if speedup >= SPEEDUP_TARGET else 'no'} |",
        f"| overhead of 1 worker against the plain loop <= {100 * OVERHEAD_TARGET:.0f}% | {100 * overhead:+.1f}% | "
        f"{'yes' if overhead <= OVERHEAD_TARGET else 'no'} |",
        "",
        "The machine has 2 cores; when it is shared with other work the 2-worker figure is the first to",
        "suffer (the second core is not free). Peak memory is each worker process's peak resident set size,",
        "graspregion, numpy, scipy and Dask's worker included. CPU seconds are those of the loop's process, or",
        "of all workers together (the client's, which writes the Parquet parts, are not counted): their ratio",
        "is the overhead the work itself pays, whatever else the machine is doing.",
    ]
    return "\n".join(lines) + "\n"
