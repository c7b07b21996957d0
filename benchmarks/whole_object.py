"""Whole objects at once (issue 12): every candidate's volume, the command line, and pycddlib.

``python -m benchmarks whole-object`` writes ``results/whole_object.md``. Every time is a median
over repeats, and every baseline runs in the same process (or, for the command line, on the same
machine in the same run):

*Every candidate's volume.* ``gr.analyze(polygon, fingers, mu).volumes()``, the analysis
included, against building each candidate's region one at a time: ``candidate.region.volume`` on a
fresh candidate (span vectors, hyperplanes, region, volume) for a random sample of candidates,
scaled to all of them, plus one ``analyze``; the three are timed in turn within each of 7 repeats
(one after the other, a change of the shared machine's load between them moved the ratio by up to
40%). A second baseline builds each sampled region whole
(pieces, their vertices, volume: what "building one region" means in ``results/targets.md``).
The batched volumes are checked against the one-at-a-time ones on the sample, and a few of them
against exact rational arithmetic (``tests/oracles/exact.py``).

*The command line.* ``python -m graspregion ...`` in a fresh subprocess on a problem file in a
temporary directory: wall-clock time (interpreter start and imports included), the size of the
output, and the child's peak resident set size (``os.wait4``). A flag the command line does not
have yet makes the row say "not available".

*pycddlib.* One region's exact volume and its pieces' vertices against pycddlib's double
description method (floating point) plus ``scipy.spatial.ConvexHull`` on the same
H-representations: the failing sets' and pieces' ``defining_A_ub``/``defining_b_ub`` where
graspregion exposes them, else the same rows built from ``moment_A``/``moment_b`` by their
documented definitions (eq. 22-24). And a case where pycddlib is wrong, with an exact rational
reference.

*Independent boxes.* ``candidate.independent_box()`` on the largest 4-finger regions of a random
star 12-gon against the same J^2 pair problems written by hand in cvxpy (a fresh problem per
pair: the width LP, then the log-volume program where the width is not flat), the best volume
checked to agree.

Polygons are :func:`benchmarks.problems.random_star` with seed :data:`SEED`.
"""

from __future__ import annotations

import importlib.util
import itertools
import json
import math
import os
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

import graspregion as gr
from graspregion.paper import paper_polygon

from .machine import describe
from .problems import random_star
from .targets import median_time

ROOT = Path(__file__).resolve().parents[1]
SEED = 0
#: Candidates timed one at a time for the baselines (the issue asks for at least 300).
SAMPLE = 300
#: Sampled candidates whose volume is also checked in exact rational arithmetic.
EXACT_CHECKS = 3
#: Skip the exact check of a candidate with more n-subsets of constraints than this (it is slow).
EXACT_SUBSETS_MAX = 4000
#: Longest a command-line run may take before it is killed and reported as such.
CLI_TIMEOUT = 900.0
#: ``analyze --limit all --jsonl`` on the 100-gon writes every candidate's pieces: it runs once, and longer.
JSONL_TIMEOUT = 3000.0
#: Sampled candidates whose regions are also built whole (pieces, vertices) in quick mode.
QUICK_WHOLE_SAMPLE = 10
#: Peak RSS allowed for ``analyze --limit all --jsonl``.
JSONL_RSS_MAX = 1 << 30

# (polygon edges, fingers, mu, target seconds, target ratio); quick mode: smaller polygons.
VOLUME_CASES = ((100, 3, 0.5, 5.0, 50.0), (20, 4, 0.4, 10.0, 30.0), (1000, 2, 0.3, 5.0, 20.0))
QUICK_VOLUME_CASES = ((30, 3, 0.5, 5.0, 50.0), (8, 4, 0.4, 10.0, 30.0), (200, 2, 0.3, 5.0, 20.0))

# The shared case /work/shared/cases/cdd_drops_vertices.json, copied so the benchmark stands alone:
# a random convex hexagon where pycddlib (float) finds 5 of the 7 vertices of a failing set.
CDD_CASE_VERTICES = (
    (-3.8237439712152033, 4.677848301637299),
    (-3.9451952313329306, -4.968132293818829),
    (4.676979826868182, -4.560123079436029),
    (4.744818373184103, 1.051591654260359),
    (4.068400198646039, 1.7090431503582737),
    (0.6882814768911807, 4.605287609205547),
)
CDD_CASE_MU = 0.6
CDD_CASE_EDGES = (0, 1, 2)


@dataclass
class Row:
    """One line of the results table; ``met`` is None where there is no verdict (quick mode, a
    row that only reports, or a command-line flag that is not available); ``values`` are the
    numbers behind the text, for tests."""

    kind: str
    case: str
    target: str
    measured: str
    baseline: str
    ratio: str
    met: bool | None
    note: str = ""
    values: dict[str, Any] = field(default_factory=dict)


# ------------------------------------------------------------------------------ helpers
def exact_oracle() -> Any:
    """``tests/oracles/exact.py``, the exact rational oracle (it shares no code with graspregion)."""
    spec = importlib.util.spec_from_file_location("_exact_oracle", ROOT / "tests" / "oracles" / "exact.py")
    if spec is None or spec.loader is None:
        raise ImportError("tests/oracles/exact.py not found")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _fractions(A: np.ndarray, b: np.ndarray) -> tuple[list[list[Fraction]], list[Fraction]]:
    return [[Fraction(float(x)) for x in row] for row in A], [Fraction(float(x)) for x in b]


def cdd_version() -> str | None:
    """pycddlib's version, or None when it is not installed."""
    try:
        from importlib.metadata import version

        import cdd  # noqa: F401
    except ImportError:
        return None
    try:
        return version("pycddlib")
    except Exception:  # installed without metadata
        return "unknown version"


def cdd_vertices(A: np.ndarray, b: np.ndarray, exact: bool = False) -> np.ndarray:
    """Vertices of the bounded ``{x : A x <= b}`` by pycddlib (float, or GMP rationals with ``exact``).

    cdd's H-representation is ``[b, -A]``, each row ``b_i - A_i x >= 0``; pycddlib 3 builds it
    with ``matrix_from_array``, pycddlib 2 with ``Matrix``.
    """
    n = A.shape[1]
    if exact:
        import cdd.gmp as cdd_module
    else:
        import cdd as cdd_module
    if exact:
        A_rows, b_rows = _fractions(A, b)
        rows: Any = [[bi] + [-a for a in Ai] for Ai, bi in zip(A_rows, b_rows, strict=True)]
    else:
        rows = np.column_stack([b, -A])
    if hasattr(cdd_module, "matrix_from_array"):  # pycddlib 3
        if not exact:
            rows = rows.tolist()
        matrix = cdd_module.matrix_from_array(rows, rep_type=cdd_module.RepType.INEQUALITY)
        generators = cdd_module.copy_generators(cdd_module.polyhedron_from_matrix(matrix)).array
    else:  # pycddlib 2
        matrix = cdd_module.Matrix(rows if exact else rows.tolist(), number_type="fraction" if exact else "float")
        matrix.rep_type = cdd_module.RepType.INEQUALITY
        generators = cdd_module.Polyhedron(matrix).get_generators()
    points = [[float(x) for x in row[1:]] for row in generators]
    return np.array(points, dtype=float).reshape(-1, n)


def hull_volume(points: np.ndarray) -> float:
    """``scipy.spatial.ConvexHull(points).volume``; 0 for fewer than ``n + 1`` points or a flat set."""
    from scipy.spatial import ConvexHull, QhullError

    if len(points) <= points.shape[1]:
        return 0.0
    try:
        return float(ConvexHull(points).volume)
    except QhullError:
        return 0.0


def _box_rows(lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n = len(lengths)
    return np.vstack([-np.eye(n), np.eye(n)]), np.concatenate([np.zeros(n), lengths])


def _unit_hyperplanes(region: gr.Region) -> tuple[np.ndarray, np.ndarray]:
    norms = np.linalg.norm(region.moment_A, axis=0)
    return region.moment_A / norms, region.moment_b / norms


def failing_set_hreps(region: gr.Region) -> list[tuple[np.ndarray, np.ndarray]]:
    """The H-representations of the two failing sets (``{all g_j >= 0}``, ``{all g_j <= 0}``, in the box).

    ``Region.failing_sets[k].defining_A_ub``/``defining_b_ub`` where the set is not empty, else
    the same rows from their definition, ``-sign g_j(l) <= 0`` with unit normals, and the box.
    """
    box_A, box_b = _box_rows(region.lengths)
    unit_A, unit_b = _unit_hyperplanes(region)
    hreps = []
    for sign, polytope in zip((1.0, -1.0), region.failing_sets, strict=True):
        if polytope is not None:
            hreps.append((np.asarray(polytope.defining_A_ub), np.asarray(polytope.defining_b_ub)))
        else:
            hreps.append((np.vstack([-sign * unit_A.T, box_A]), np.concatenate([sign * unit_b, box_b])))
    return hreps


def piece_hreps(region: gr.Region) -> dict[tuple[int, int, int], tuple[np.ndarray, np.ndarray]]:
    """The H-representation of every candidate piece ``V_qr^side`` (eq. 22-23), empty ones included.

    A non-empty piece's ``defining_A_ub``/``defining_b_ub``; for the pieces graspregion found
    empty, the rows ``{g_q >= 0, g_r <= 0}`` (side 1) or ``{g_q <= 0, g_r >= 0}`` (side 2), with
    unit normals, and the box: cdd has to decide those are empty too.
    """
    box_A, box_b = _box_rows(region.lengths)
    unit_A, unit_b = _unit_hyperplanes(region)
    found = {(p.q, p.r, p.side): (np.asarray(p.defining_A_ub), np.asarray(p.defining_b_ub)) for p in region.pieces}
    hreps = dict(found)
    for q, r in itertools.combinations(range(unit_A.shape[1]), 2):
        for side, sign in ((1, 1.0), (2, -1.0)):
            if (q, r, side) not in hreps:
                rows = np.vstack([-sign * unit_A[:, q], sign * unit_A[:, r], box_A])
                rhs = np.concatenate([[sign * unit_b[q], -sign * unit_b[r]], box_b])
                hreps[(q, r, side)] = (rows, rhs)
    return hreps


def same_point_sets(first: np.ndarray, second: np.ndarray, tol: float) -> bool:
    """Every point of each set is within ``tol`` (max norm) of a point of the other."""
    if len(first) == 0 or len(second) == 0:
        return len(first) == len(second)
    gaps = np.max(np.abs(first[:, None, :] - second[None, :, :]), axis=2)
    return bool(gaps.min(axis=1).max() <= tol and gaps.min(axis=0).max() <= tol)


def fresh_region(region: gr.Region) -> gr.Region:
    """A new Region on the same data, so nothing is cached from an earlier call."""
    return gr.Region(region.moment_A, region.moment_b, region.lengths, scale=region.scale, edges=region.edges)


# ------------------------------------------------------------------------ every volume
def measure_volumes(n: int, fingers: int, mu: float, seconds: float, ratio: float, quick: bool) -> Row:
    """Every candidate's volume, batched, against one region at a time (see the module docstring)."""
    polygon = random_star(n, SEED)
    repeats = 2 if quick else 7
    analysis = gr.analyze(polygon, fingers, mu)
    m = len(analysis.candidates)
    rng = np.random.default_rng(SEED)
    sample = np.sort(rng.choice(m, min(m, 30 if quick else SAMPLE), replace=False))

    def one_at_a_time() -> np.ndarray:
        return np.array([candidate.region.volume for candidate in analysis.iter_candidates(sample)])

    whole_sample = sample[:QUICK_WHOLE_SAMPLE] if quick else sample

    def whole_regions() -> int:
        pieces = 0
        for candidate in analysis.iter_candidates(whole_sample):
            region = candidate.region
            pieces += sum(len(piece.vertices) > 0 for piece in region.pieces)
            _ = region.volume
        return pieces

    # Interleaved, so that the batch and its baseline see the same load on this shared machine
    # (measured one after the other, a change of load between them moved the ratio by 40%).
    batch_times, analyze_times, loop_times = [], [], []
    for _ in range(repeats):
        batch_time, volumes = median_time(lambda: gr.analyze(polygon, fingers, mu).volumes(), 1)
        analyze_time, _ = median_time(lambda: gr.analyze(polygon, fingers, mu), 1)
        loop_time, loop_volumes = median_time(one_at_a_time, 1)
        batch_times.append(batch_time)
        analyze_times.append(analyze_time)
        loop_times.append(loop_time)
    batch_time, analyze_time, loop_time = (
        float(np.median(times)) for times in (batch_times, analyze_times, loop_times)
    )
    build_time, _ = median_time(whole_regions, 1)
    scale_up = m / len(sample)
    baseline = analyze_time + loop_time * scale_up
    build_baseline = analyze_time + build_time * m / len(whole_sample)
    boxes = analysis.box_volumes()[sample]
    np_volumes = np.asarray(volumes)
    difference = float(np.max(np.abs(np_volumes[sample] - loop_volumes) / boxes)) if len(sample) else 0.0

    oracle = exact_oracle()
    exact_errors = []
    for k, candidate in enumerate(analysis.iter_candidates(sample)):
        if len(exact_errors) >= (2 if quick else EXACT_CHECKS):
            break
        J = candidate.span_vectors.shape[1]
        if math.comb(J + 2 * fingers, fingers) > EXACT_SUBSETS_MAX:
            continue  # the oracle solves every n-subset of the J + 2n rows in rationals: slow
        A, b = candidate.hyperplanes
        exact = oracle.exact_region_volume(A, b, candidate.contacts.lengths)
        exact_errors.append(abs(float(Fraction(float(np_volumes[sample[k]])) - exact)) / boxes[k])

    speedup = baseline / batch_time
    met = None if quick else bool(batch_time <= seconds and speedup >= ratio)
    return Row(
        "volumes",
        f"random star {n}-gon (seed {SEED}), {fingers} fingers, mu = {mu}: every candidate's volume "
        f"({m:,} candidates), `gr.analyze(...).volumes()` including the analyze",
        f"<= {seconds:g} s and >= {ratio:g}x",
        f"{batch_time:.3f} s",
        f"{baseline:.2f} s: `candidate.region.volume` one at a time ({1e3 * loop_time / len(sample):.3f} ms "
        f"per candidate over {len(sample)} sampled, x {m:,}, + analyze {1e3 * analyze_time:.0f} ms); "
        f"{build_baseline:,.0f} s building each region whole (pieces, vertices, volume; "
        f"{1e3 * build_time / len(whole_sample):.2f} ms each over {len(whole_sample)})",
        f"{speedup:,.1f}x ({build_baseline / batch_time:,.0f}x against whole regions)",
        met,
        f"sample agrees to {difference:.1e} of the box; {len(exact_errors)} checked in exact rationals, "
        f"within {max(exact_errors, default=0.0):.1e}",
        {
            "candidates": m,
            "sample": len(sample),
            "batched_seconds": batch_time,
            "baseline_seconds": baseline,
            "whole_region_baseline_seconds": build_baseline,
            "speedup": speedup,
            "max_sample_difference": difference,
            "exact_checked": len(exact_errors),
            "max_exact_difference": max(exact_errors, default=0.0),
        },
    )


# ------------------------------------------------------------------------ command line
@dataclass
class CliRun:
    seconds: float
    exit_code: int
    peak_rss_kib: int | None
    stdout_bytes: int
    stderr: str
    stdout_path: Path

    @property
    def error_line(self) -> str:
        lines = [line for line in self.stderr.splitlines() if line.startswith("error:")]
        return lines[-1] if lines else (self.stderr.strip().splitlines() or [""])[-1]

    @property
    def flag_missing(self) -> bool:
        """Exit 2 because argparse does not know a flag or value (not because of the input)."""
        line = self.error_line
        return self.exit_code == 2 and line.startswith(("error: unrecognized arguments", "error: argument --"))


def run_cli(arguments: list[str], workdir: Path, name: str, timeout: float = CLI_TIMEOUT) -> CliRun:
    """``python -m graspregion ARGS`` in a fresh child: wall time, exit code, peak RSS, stdout size.

    The peak RSS is that child's own (``os.wait4``; KiB on Linux, bytes on macOS), so earlier
    children do not count. A child still running after ``timeout`` seconds is killed.
    """
    stdout_path, stderr_path = workdir / f"{name}.out", workdir / f"{name}.err"
    with open(stdout_path, "wb") as stdout, open(stderr_path, "wb") as stderr:
        start = time.perf_counter()
        child = subprocess.Popen([sys.executable, "-m", "graspregion", *arguments], stdout=stdout, stderr=stderr)
        killer = threading.Timer(timeout, child.kill)
        killer.start()
        try:
            if hasattr(os, "wait4"):
                _, status, usage = os.wait4(child.pid, 0)
                child.returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen
                peak = int(usage.ru_maxrss // 1024 if sys.platform == "darwin" else usage.ru_maxrss)
            else:  # pragma: no cover - not on Linux or macOS
                child.wait()
                peak = None
        finally:
            killer.cancel()
        seconds = time.perf_counter() - start
    return CliRun(
        seconds,
        int(child.returncode),
        peak,
        stdout_path.stat().st_size,
        stderr_path.read_text(errors="replace"),
        stdout_path,
    )


def _median_run(
    arguments: list[str], workdir: Path, name: str, repeats: int, timeout: float = CLI_TIMEOUT
) -> tuple[CliRun, list[float]]:
    """The run of median wall time among ``repeats`` (fewer when the first fails or is missing a flag)."""
    runs = []
    for k in range(repeats):
        run = run_cli(arguments, workdir, f"{name}-{k}", timeout)
        runs.append(run)
        if run.exit_code != 0:
            break
    ordered = sorted(runs, key=lambda r: r.seconds)
    return ordered[(len(ordered) - 1) // 2], [r.seconds for r in runs]


def _write_problem(workdir: Path, n: int, mu: float) -> Path:
    path = workdir / f"star{n}.json"
    path.write_text(json.dumps({"vertices": random_star(n, SEED).vertices.tolist(), "mu": mu}))
    return path


def _mib(kib: int | None) -> str:
    return "-" if kib is None else f"{kib / 1024:,.0f} MiB"


def _unavailable(kind: str, case: str, target: str, run: CliRun) -> Row:
    return Row(
        kind,
        case,
        target,
        "not available",
        "-",
        "-",
        None,
        f"the command line refused the flags (exit 2: `{run.error_line}`)",
        {"available": False, "exit_code": run.exit_code},
    )


def _failed(kind: str, case: str, target: str, run: CliRun, timeout: float = CLI_TIMEOUT) -> Row:
    killed = run.exit_code < 0 and run.seconds >= timeout
    return Row(
        kind,
        case,
        target,
        f"killed after {run.seconds:.0f} s (timeout)" if killed else f"failed after {run.seconds:.1f} s",
        "-",
        "-",
        False,
        f"peak RSS {_mib(run.peak_rss_kib)} when killed" if killed else f"exit {run.exit_code}: `{run.error_line}`",
        {"available": True, "exit_code": run.exit_code, "seconds": run.seconds, "peak_rss_kib": run.peak_rss_kib},
    )


def measure_cli(quick: bool) -> list[Row]:
    """The command-line rows: ``plan --top 3``, ``analyze --json -`` and ``analyze --limit all --jsonl``."""
    repeats = 1 if quick else 3
    plan_n, json_n, jsonl_n = (12, 8, 12) if quick else (60, 12, 100)
    rows = []
    with tempfile.TemporaryDirectory(prefix="graspregion-bench-") as directory:
        workdir = Path(directory)
        startup, _ = _median_run(["--version"], workdir, "startup", repeats)
        startup_note = f"wall time includes {startup.seconds:.2f} s of interpreter start and imports (`--version`)"

        # plan on a 60-gon, 3 fingers, the best 3.
        problem = _write_problem(workdir, plan_n, 0.5)
        case = f"`graspregion plan --fingers 3 --top 3` on a random star {plan_n}-gon (seed {SEED}, mu = 0.5)"
        target = "<= 10 s (81 s before)"
        run, times = _median_run(["plan", str(problem), "--fingers", "3", "--top", "3"], workdir, "plan", repeats)
        if run.flag_missing:
            rows.append(_unavailable("cli-plan", case, target, run))
        elif run.exit_code != 0:
            rows.append(_failed("cli-plan", case, target, run))
        else:
            rows.append(
                Row(
                    "cli-plan",
                    case,
                    target,
                    f"{run.seconds:.2f} s",
                    f"runs: {', '.join(f'{t:.2f}' for t in times)} s",
                    "-",
                    None if quick else run.seconds <= 10.0,
                    f"peak RSS {_mib(run.peak_rss_kib)}, {run.stdout_bytes:,} bytes out; {startup_note}",
                    {"available": True, "exit_code": 0, "seconds": run.seconds, "peak_rss_kib": run.peak_rss_kib},
                )
            )

        # analyze --fingers 4 --json - on a 12-gon: a summary, not everything.
        problem = _write_problem(workdir, json_n, 0.5)
        case = f"`graspregion analyze --fingers 4 --json -` on a random star {json_n}-gon (seed {SEED}, mu = 0.5)"
        target = "a summary within 20 s and 3 MB (79 s and 78 MB before)"
        run, times = _median_run(["analyze", str(problem), "--fingers", "4", "--json", "-"], workdir, "json", repeats)
        if run.flag_missing:
            rows.append(_unavailable("cli-json", case, target, run))
        elif run.exit_code != 0:
            rows.append(_failed("cli-json", case, target, run))
        else:
            summary = json.loads(run.stdout_path.read_text())
            counts = {k: summary.get(k) for k in ("candidate_count", "rejected_count", "listed_count")}
            rows.append(
                Row(
                    "cli-json",
                    case,
                    target,
                    f"{run.seconds:.2f} s, {run.stdout_bytes / 1e6:.3f} MB",
                    f"runs: {', '.join(f'{t:.2f}' for t in times)} s",
                    "-",
                    None if quick else run.seconds <= 20.0 and run.stdout_bytes <= 3_000_000,
                    f"{counts['candidate_count']} candidates, {counts['listed_count']} listed, "
                    f"{counts['rejected_count']} rejected; peak RSS {_mib(run.peak_rss_kib)}; {startup_note}",
                    {
                        "available": True,
                        "exit_code": 0,
                        "seconds": run.seconds,
                        "bytes": run.stdout_bytes,
                        "edges": json_n,
                        **counts,
                    },
                )
            )

        # analyze --limit all --jsonl PATH on the 100-gon: every candidate, in bounded memory.
        problem = _write_problem(workdir, jsonl_n, 0.5)
        output = workdir / "all.jsonl"
        case = (
            f"`graspregion analyze --fingers 3 --limit all --jsonl PATH` on a random star {jsonl_n}-gon "
            f"(seed {SEED}, mu = 0.5)"
        )
        target = "peak RSS <= 1 GB; report the time"
        arguments = ["analyze", str(problem), "--fingers", "3", "--limit", "all", "--jsonl", str(output)]
        run, times = _median_run(arguments, workdir, "jsonl", 1, JSONL_TIMEOUT)  # minutes long: once
        if run.flag_missing:
            rows.append(_unavailable("cli-jsonl", case, target, run))
        elif run.exit_code != 0:
            rows.append(_failed("cli-jsonl", case, target, run, JSONL_TIMEOUT))
        else:
            size = output.stat().st_size if output.exists() else 0
            with open(output, "rb") if output.exists() else open(os.devnull, "rb") as lines:
                count = sum(1 for _ in lines)
            rows.append(
                Row(
                    "cli-jsonl",
                    case,
                    target,
                    f"peak RSS {_mib(run.peak_rss_kib)}, {run.seconds:.2f} s",
                    f"runs: {', '.join(f'{t:.2f}' for t in times)} s",
                    "-",
                    None if quick or run.peak_rss_kib is None else run.peak_rss_kib * 1024 <= JSONL_RSS_MAX,
                    f"{size / 1e6:,.1f} MB in {count:,} lines; {startup_note}",
                    {
                        "available": True,
                        "exit_code": 0,
                        "seconds": run.seconds,
                        "peak_rss_kib": run.peak_rss_kib,
                        "bytes": size,
                        "lines": count,
                    },
                )
            )
    return rows


# ---------------------------------------------------------------------------- pycddlib
def _cdd_region_volume(hreps: list[tuple[np.ndarray, np.ndarray]], box: float) -> float:
    return box - sum(hull_volume(cdd_vertices(A, b)) for A, b in hreps)


def compare_with_cdd(region: gr.Region, repeats: int) -> dict[str, Any]:
    """Times (s) and agreement of graspregion and pycddlib + ConvexHull on one region's volume and pieces."""
    hreps = failing_set_hreps(region)
    pieces = piece_hreps(region)
    box = region.box_volume
    ours_volume_time, ours_volume = median_time(lambda: fresh_region(region).volume, repeats)
    cdd_volume_time, cdd_volume = median_time(lambda: _cdd_region_volume(hreps, box), repeats)
    ours_pieces_time, ours_pieces = median_time(
        lambda: [(p.q, p.r, p.side, p.vertices) for p in fresh_region(region).pieces], repeats
    )
    cdd_pieces_time, cdd_pieces = median_time(lambda: {k: cdd_vertices(A, b) for k, (A, b) in pieces.items()}, repeats)
    tol = 1e-6 * region.scale
    matched = sum(same_point_sets(vertices, cdd_pieces[(q, r, side)], tol) for q, r, side, vertices in ours_pieces)
    cdd_nonempty = sum(len(v) > 0 for v in cdd_pieces.values())
    return {
        "J": region.moment_A.shape[1],
        "hreps": len(pieces),
        "ours_volume_seconds": ours_volume_time,
        "cdd_volume_seconds": cdd_volume_time,
        "ours_pieces_seconds": ours_pieces_time,
        "cdd_pieces_seconds": cdd_pieces_time,
        "volume_difference": abs(ours_volume - cdd_volume) / box,
        "pieces": len(ours_pieces),
        "cdd_nonempty": cdd_nonempty,
        "pieces_matched": matched,
    }


def _sampled_regions(n: int, fingers: int, mu: float, count: int) -> list[gr.Region]:
    """``count`` random candidates' regions of nonzero volume from the random star ``n``-gon."""
    analysis = gr.analyze(random_star(n, SEED), fingers, mu)
    volumes = analysis.volumes()
    rng = np.random.default_rng(SEED + 1)
    chosen = rng.permutation(np.flatnonzero(volumes > 0))[:count]
    return [analysis.candidates[int(i)].region for i in np.sort(chosen)]


def measure_cdd(quick: bool) -> list[Row]:
    """One region's volume and pieces' vertices against pycddlib + ConvexHull, 3 and 4 fingers."""
    version = cdd_version()
    repeats = 3 if quick else 15
    sampled = 3 if quick else 20
    rows = []
    polygon = paper_polygon()
    cases = (
        (3, (0, 1, 3), (100, 0.5) if not quick else (30, 0.5)),
        (4, (0, 1, 2, 3), (20, 0.4) if not quick else (8, 0.4)),
    )
    for fingers, edges, (star_n, star_mu) in cases:
        region = gr.analyze(polygon, fingers, 0.5).candidate(edges).region
        label = f"paper's object, edges {','.join(map(str, edges))}, mu = 0.5, J = {region.moment_A.shape[1]}"
        target = "at least as fast as pycddlib + scipy ConvexHull on the same H-representations"
        if version is None:
            ours_volume, _ = median_time(lambda region=region: fresh_region(region).volume, repeats)
            ours_pieces, _ = median_time(
                lambda region=region: [p.vertices for p in fresh_region(region).pieces], repeats
            )
            for what, seconds in (("exact volume", ours_volume), ("pieces' vertices", ours_pieces)):
                rows.append(
                    Row(
                        "cdd-speed",
                        f"one region's {what}, {fingers} fingers ({label})",
                        target,
                        f"{1e3 * seconds:.2f} ms",
                        "pycddlib not installed",
                        "-",
                        None,
                        "",
                        {"fingers": fingers, "cdd": False},
                    )
                )
            continue
        one = compare_with_cdd(region, repeats)
        others = [
            compare_with_cdd(r, max(1, repeats // 3)) for r in _sampled_regions(star_n, fingers, star_mu, sampled)
        ]
        for what, key, agreement in (
            ("exact volume", "volume", f"volumes agree to {one['volume_difference']:.1e} of the box"),
            (
                "pieces' vertices",
                "pieces",
                f"{one['pieces_matched']} of {one['pieces']} pieces have the same vertices in cdd "
                f"({one['hreps']} H-representations, {one['cdd_nonempty']} non-empty in cdd)",
            ),
        ):
            ours, theirs = one[f"ours_{key}_seconds"], one[f"cdd_{key}_seconds"]
            ratios = [o[f"cdd_{key}_seconds"] / o[f"ours_{key}_seconds"] for o in others]
            faster = sum(r >= 1.0 for r in ratios)
            if key == "volume":
                agree = sum(o["volume_difference"] <= 1e-9 for o in others)
            else:
                agree = sum(o["pieces_matched"] == o["pieces"] for o in others)
            rows.append(
                Row(
                    "cdd-speed",
                    f"one region's {what}, {fingers} fingers ({label})",
                    target,
                    f"{1e3 * ours:.2f} ms",
                    f"{1e3 * theirs:.2f} ms pycddlib {version} (float)" + (" + ConvexHull" if key == "volume" else ""),
                    f"{theirs / ours:.2f}x",
                    None if quick else ours <= theirs,
                    f"{agreement}. On {len(others)} sampled regions of the random star {star_n}-gon "
                    f"(mu = {star_mu}): graspregion at least as fast on {faster}, median cdd/graspregion "
                    f"{float(np.median(ratios)):.2f}x; {agree} agree",
                    {
                        "fingers": fingers,
                        "cdd": True,
                        "what": key,
                        "ours_seconds": ours,
                        "cdd_seconds": theirs,
                        "volume_difference": one["volume_difference"],
                        "pieces": one["pieces"],
                        "pieces_matched": one["pieces_matched"],
                        "sampled": len(others),
                        "sampled_agree": agree,
                        "sampled_ratios": ratios,
                    },
                )
            )
    return rows


def cdd_wrong_case() -> gr.Polygon:
    """The hexagon of the shared case ``cdd_drops_vertices.json``."""
    return gr.Polygon(np.array(CDD_CASE_VERTICES))


def measure_cdd_wrong() -> Row:
    """The failing set ``{all g_j >= 0}`` of the hexagon: pycddlib, graspregion, exact rationals."""
    region = gr.analyze(cdd_wrong_case(), len(CDD_CASE_EDGES), CDD_CASE_MU).candidate(CDD_CASE_EDGES).region
    A, b = failing_set_hreps(region)[0]
    ours_set = region.failing_sets[0]
    ours_vertices = 0 if ours_set is None else len(ours_set.vertices)
    ours_set_volume = 0.0 if ours_set is None else float(ours_set.volume)
    oracle = exact_oracle()
    A_exact, b_exact = _fractions(A, b)
    exact_points, _ = oracle.exact_vertices(A_exact, b_exact)
    exact_set_volume = float(oracle.exact_polytope_volume(A_exact, b_exact))
    # Exact vertices 1e-9 of the size apart are one vertex to every float method: count clusters.
    exact_distinct = len(_clusters(np.array(exact_points, dtype=float), 1e-9 * region.scale))
    exact_region = float(oracle.exact_region_volume(region.moment_A, region.moment_b, region.lengths))
    values: dict[str, Any] = {
        "ours_set_volume": ours_set_volume,
        "ours_vertices": ours_vertices,
        "exact_set_volume": exact_set_volume,
        "exact_vertices": len(exact_points),
        "exact_distinct_vertices": exact_distinct,
        "ours_region_volume": region.volume,
        "exact_region_volume": exact_region,
        "box_volume": region.box_volume,
        "cdd": cdd_version() is not None,
    }
    baseline = "pycddlib not installed"
    if values["cdd"]:
        cdd_points = cdd_vertices(A, b)
        values["cdd_vertices"] = len(cdd_points)
        values["cdd_set_volume"] = hull_volume(cdd_points)
        values["cdd_region_volume"] = _cdd_region_volume(failing_set_hreps(region), region.box_volume)
        baseline = (
            f"pycddlib (float) + ConvexHull: {values['cdd_vertices']} vertices, volume "
            f"{values['cdd_set_volume']:.6f}; region {values['cdd_region_volume']:.6f}"
        )
        try:
            gmp_points = cdd_vertices(A, b, exact=True)
            values["cdd_gmp_vertices"] = len(_clusters(gmp_points, 1e-9 * region.scale))
            values["cdd_gmp_set_volume"] = hull_volume(gmp_points)
        except ImportError:
            pass
    met = (
        abs(ours_set_volume - exact_set_volume) <= 1e-9 * region.box_volume
        and abs(region.volume - exact_region) <= 1e-9 * region.box_volume
    )
    gmp = (
        f"; pycddlib in GMP rationals (cdd.gmp) finds {values['cdd_gmp_vertices']} and {values['cdd_gmp_set_volume']:.6f}"
        if "cdd_gmp_vertices" in values
        else ""
    )
    return Row(
        "cdd-wrong",
        "a case where cdd is wrong: random convex hexagon (shared case `cdd_drops_vertices`), 3 fingers on "
        "edges 0,1,2, mu = 0.6, the failing set {all g_j >= 0} in the edge box",
        "exact where pycddlib is not",
        f"graspregion: {ours_vertices} vertices, volume {ours_set_volume:.6f}; region {region.volume:.6f}",
        baseline,
        "-",
        bool(met),
        f"exact rationals (tests/oracles/exact.py): {exact_distinct} vertices ({len(exact_points)} counting "
        f"ones < 1e-9 of the size apart), volume {exact_set_volume:.6f}; region {exact_region:.6f}{gmp}",
        values,
    )


def _clusters(points: np.ndarray, tol: float) -> list[np.ndarray]:
    """Points grouped greedily by max-norm distance ``tol``: one representative per group."""
    kept: list[np.ndarray] = []
    for point in points:
        if not any(np.max(np.abs(point - other)) <= tol for other in kept):
            kept.append(point)
    return kept


# ----------------------------------------------------------------------------- together
def hand_written_box_volume(candidate: Any) -> float:
    """The largest box's volume by the J^2 pair problems written directly in cvxpy (the baseline)."""
    import cvxpy as cp

    A, b = candidate.hyperplanes
    norms = np.linalg.norm(A, axis=0)
    sign = 1.0 if A.sum() >= 0 else -1.0
    G_A, G_b = sign * A / norms, sign * b / norms
    scale = candidate.polygon.size
    L = candidate.contacts.lengths / scale
    best = 0.0
    for j in range(A.shape[1]):
        for k in range(A.shape[1]):
            lower, upper = cp.Variable(len(L)), cp.Variable(len(L))
            constraints = [
                lower >= 0,
                upper <= L,
                upper >= lower,
                G_A[:, j] @ upper + G_b[j] / scale <= 0,
                G_A[:, k] @ lower + G_b[k] / scale >= 0,
            ]
            width = cp.Problem(cp.Maximize(cp.min(upper - lower)), constraints)
            width.solve(solver=cp.CLARABEL)
            if width.status != "optimal" or width.value <= 1e-6:
                continue
            volume = cp.Problem(cp.Maximize(cp.sum(cp.log(upper - lower))), constraints)
            volume.solve(solver=cp.CLARABEL)
            if volume.status == "optimal":
                best = max(best, float(np.exp(volume.value)) * scale ** len(L))
    return best


def measure_independent_box(quick: bool) -> Row:
    """One candidate's independent box, against the same pair problems written by hand in cvxpy."""
    polygon = random_star(12, SEED)
    analysis = gr.analyze(polygon, 4, 0.5)
    chosen = np.argsort(-analysis.volumes(), kind="stable")[: 1 if quick else 3]
    candidates = [analysis.candidates[int(k)] for k in chosen]
    candidates[0].independent_box()  # each thread compiles the pair problems once
    ours_time, boxes = median_time(lambda: [c.independent_box() for c in candidates], 1 if quick else 3)
    hand_time, hand = median_time(lambda: [hand_written_box_volume(c) for c in candidates], 1)
    ours = [float(np.prod(box.upper - box.lower)) for box in boxes]
    difference = max(abs(x - y) / y for x, y in zip(ours, hand, strict=True))
    J = [int(c.span_vectors.shape[1]) for c in candidates]
    ratio = hand_time / ours_time
    return Row(
        "independent",
        f"`candidate.independent_box()` on the {len(candidates)} largest 4-finger regions of a random star "
        f"12-gon (seed {SEED}, mu = 0.5; J = {', '.join(map(str, J))})",
        "faster than the same pair problems written by hand in cvxpy",
        f"{ours_time / len(candidates):.2f} s a candidate",
        f"{hand_time / len(candidates):.2f} s a candidate: a fresh cvxpy problem per pair (Clarabel)",
        f"{ratio:.1f}x",
        None if quick else ratio >= 1.0,
        f"largest box volumes agree to {difference:.1e} (relative)",
        {"ours_seconds": ours_time, "hand_seconds": hand_time, "difference": difference},
    )


def measure(quick: bool = False) -> list[Row]:
    """Every row; ``quick`` shrinks polygons, samples and repeats (a smoke run, no verdicts)."""
    rows = [measure_volumes(*case, quick=quick) for case in (QUICK_VOLUME_CASES if quick else VOLUME_CASES)]
    rows += measure_cli(quick)
    rows += measure_cdd(quick)
    rows.append(measure_cdd_wrong())
    rows.append(measure_independent_box(quick))
    return rows


def _verdict(met: bool | None) -> str:
    return "-" if met is None else ("yes" if met else "NO")


def markdown(rows: list[Row], command: str) -> str:
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "unknown"
    quick = "--quick" in command
    lines = [
        "# Whole objects at once (issue 12)",
        "",
        f"Command: `{command}`",
        "",
        f"Machine: {describe()}. Load average at the end of the run (1, 5, 15 min): {load}; the machine is "
        "shared with other jobs, so absolute times are inflated: the ratios, measured in the same run, are "
        "what count.",
        "",
        f"Polygons: `benchmarks.problems.random_star(n, seed={SEED})` (sorted jittered angles, radii "
        "5 x U(0.45, 1)). Medians over repeats; the volume rows time the batch, the analyze and the baseline "
        "in turn within each repeat, so that all three see the same load. Volume baselines: the candidates' "
        "regions built one at a "
        f"time on a random sample of {SAMPLE} (quick: 30), scaled to all candidates; command-line rows: a "
        "fresh `python -m graspregion` per run (`analyze --limit all --jsonl`, minutes long, once), peak RSS "
        "of that child. The volume rows' verdict uses the stricter baseline, `candidate.region.volume` one at "
        "a time (only what a volume needs); the ratio against building each region whole is given alongside. "
        "See `benchmarks/whole_object.py`.",
        "",
    ]
    if quick:
        lines += ["Quick mode: smaller polygons and samples, so no verdicts.", ""]
    lines += [
        "| case | target | measured | baseline | ratio | met | note |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    lines += [
        f"| {r.case} | {r.target} | {r.measured} | {r.baseline} | {r.ratio} | {_verdict(r.met)} | {r.note} |"
        for r in rows
    ]
    return "\n".join(lines) + "\n"
