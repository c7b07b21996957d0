"""Hostile inputs to the Python API (issue 11, rounds one and two): one row per case.

Each row is a call (a small Python snippet) and what must come of it: a
:class:`~graspregion.GraspRegionError` subclass and a fragment of its message, or an answer that
the row checks on its values. Every row runs in its own interpreter under ``ulimit -v 1500000``
(``RLIMIT_AS``), so that the combinatorial and large cases end with a refusal or an answer and
never with ``MemoryError`` or a crash. The time bound (5 s unless the row says otherwise) is
measured from the moment the call starts, after the interpreter has started and imported
graspregion: on a loaded machine start-up alone can take seconds, and it is not what the issue
is about. A call that runs past its bound is killed.

At the end, hypothesis draws magnitudes from 1e-300 to 1e300 (wrench components of both signs,
``min_normal``, ``mu``, coordinate scales) for :func:`graspregion.min_norm_forces`,
:func:`graspregion.grasp_quality`, :func:`graspregion.optimal_placement` and the region volumes:
every answer is either a result whose residuals pass, checked here from the polygon's vertices
alone, or a ``GraspRegionError``.
"""

from __future__ import annotations

import functools
import json
import math
import queue
import resource
import signal
import subprocess
import sys
import textwrap
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from helpers import PAPER_VERTICES, integrated_volume
from hypothesis import event, given
from hypothesis import strategies as st
from scipy.optimize import linprog

import graspregion as gr

TESTS = Path(__file__).resolve().parent
#: The address-space limit every row runs under (bytes; ``ulimit -v 1500000`` is in KiB).
MEMORY_LIMIT = 1_500_000 * 1024
#: Default bound of a call (seconds).
BOUND = 5.0
#: How long an interpreter may take to start and import graspregion on a loaded machine.
STARTUP = 120.0
#: Rows run this many at a time.
WORKERS = 2
#: l_a of the paper's example, on edges (0, 1, 3).
LA = (2.016, 6.192, 1.3)

# ------------------------------------------------------------------------------ the child
#: Run in each interpreter: for each case (given as JSON on the command line) set up, say READY,
#: run the call, check its result, and report as one JSON line.
CHILD = """
import json, sys, time, traceback
sys.path.insert(0, TESTS)
import numpy as np
import graspregion as gr
from helpers import random_polygon

BASE = {"np": np, "gr": gr, "random_polygon": random_polygon, "rng": np.random.default_rng,
        "paper": gr.Polygon(PAPER), "LA": LA}


def failure(exn):
    return {"class": type(exn).__name__, "classes": [cls.__name__ for cls in type(exn).__mro__],
            "ours": isinstance(exn, gr.GraspRegionError), "message": str(exn),
            "traceback": traceback.format_exc()[-1500:]}


for case in json.loads(sys.argv[1]):
    namespace = dict(BASE)
    print("SETUP " + case["id"], flush=True)
    try:
        exec(case["setup"], namespace)
        exec(case["functions"], namespace)
    except BaseException as exn:
        print("REPORT " + json.dumps({"id": case["id"], "outcome": "setup failed", **failure(exn)}), flush=True)
        continue
    print("READY " + case["id"], flush=True)
    started = time.perf_counter()
    report = {"id": case["id"]}
    try:
        result = namespace["call"]()
        report["seconds"] = time.perf_counter() - started
        report["outcome"] = "returned"
        try:
            namespace["check"](result)
        except BaseException as exn:
            report["check"] = failure(exn)
    except BaseException as exn:
        report["seconds"] = time.perf_counter() - started
        report.update(outcome="raised", **failure(exn))
    print("REPORT " + json.dumps(report), flush=True)
"""


@dataclass(frozen=True)
class Case:
    """One call and what must come of it.

    ``raises`` is the expected ``GraspRegionError`` subclass (by name), ``"answer"`` (the call
    returns and ``check`` passes), ``"answer-or-refusal"`` (an answer that passes ``check``, or
    any ``GraspRegionError`` whose message has ``fragment``) or ``"answer-or-interrupt"`` (SIGINT
    arrives ``interrupt_after`` seconds into the call: it stops promptly, or had finished).
    ``setup`` runs before the clock starts; ``call`` is the body of a function returning the
    result (or one expression); ``check`` asserts on ``result``. Rows whose time or memory is
    the point run ``alone``, in an interpreter of their own; the others share one, in turn.
    """

    id: str
    call: str
    raises: str
    fragment: str = ""
    setup: str = ""
    check: str = "pass"
    bound: float = BOUND
    interrupt_after: float | None = None
    alone: bool = False
    xfail: str | None = None


def _body(code: str) -> str:
    return textwrap.indent(textwrap.dedent(code).strip() or "pass", "    ")


def _functions(case: Case) -> str:
    call = case.call if "return" in case.call else f"return {case.call.strip()}"
    return f"def call():\n{_body(call)}\ndef check(result):\n{_body(case.check)}\n"


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def _interpreter(cases: list[Case]) -> tuple[dict[str, dict[str, Any]], str]:
    """Run ``cases`` in turn in one interpreter under the memory limit; the reports by row id.

    Start-up and each setup may take :data:`STARTUP`; each call its bound (plus 5 s of grace,
    then the interpreter is killed, the row is reported as timed out and the rest are left to
    the caller). SIGINT goes to an ``interrupt_after`` row at its time.
    """
    payload = [{"id": case.id, "setup": textwrap.dedent(case.setup), "functions": _functions(case)} for case in cases]
    prelude = f"TESTS = {str(TESTS)!r}\nPAPER = {[list(v) for v in PAPER_VERTICES]!r}\nLA = {LA!r}\n"
    process = subprocess.Popen(
        [sys.executable, "-c", prelude + CHILD, json.dumps(payload)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_limit_memory,
    )
    lines: queue.Queue[str | None] = queue.Queue()

    def read(stream: Any, sink: Any) -> None:
        for line in stream:
            sink(line)
        if sink == lines.put:  # the end of the report stream
            lines.put(None)

    errors: list[str] = []
    readers = [
        threading.Thread(target=read, args=(process.stdout, lines.put), daemon=True),
        threading.Thread(target=read, args=(process.stderr, errors.append), daemon=True),
    ]
    for reader in readers:
        reader.start()
    by_id = {case.id: case for case in cases}
    reports: dict[str, dict[str, Any]] = {}
    waiting_for, deadline, current = "SETUP", time.monotonic() + STARTUP, None
    pending: str | None = None  # a line read while waiting to interrupt
    while True:
        try:
            line = pending if pending is not None else lines.get(timeout=max(0.0, deadline - time.monotonic()))
            pending = None
        except queue.Empty:
            if current is not None:
                reports[current] = {"id": current, "timed_out": True, "waiting_for": waiting_for}
            process.kill()
            break
        if line is None:
            break
        kind, _, rest = line.rstrip("\n").partition(" ")
        if kind == "SETUP":
            current, waiting_for, deadline = rest, "READY", time.monotonic() + STARTUP
        elif kind == "READY":
            case = by_id[rest]
            waiting_for, deadline = "REPORT", time.monotonic() + case.bound + 5.0
            if case.interrupt_after is not None:
                # Only into this row: one that finished first must not pass SIGINT on to the next.
                try:
                    pending = lines.get(timeout=case.interrupt_after)
                except queue.Empty:
                    if process.poll() is None:
                        process.send_signal(signal.SIGINT)
        elif kind == "REPORT":
            report = json.loads(rest)
            reports[report["id"]] = report
            current, waiting_for, deadline = None, "SETUP", time.monotonic() + STARTUP
    process.wait()
    for reader in readers:
        reader.join(timeout=10)
    stderr = "".join(errors)
    if current is not None and current not in reports:  # it died during this row
        reports[current] = {"id": current, "timed_out": False, "returncode": process.returncode}
    for report in reports.values():
        report.setdefault("returncode", 0)  # it reported: the interpreter was alive and well
        report.setdefault("timed_out", False)
        report["stderr"] = stderr
    return reports, stderr


def _run_all(cases: list[Case]) -> dict[str, dict[str, Any]]:
    """Reports of every case: the shared ones in one interpreter (a new one after a row that
    hung or crashed), each ``alone`` one in its own, :data:`WORKERS` interpreters at a time."""
    outcomes: dict[str, dict[str, Any]] = {}

    def run(group: list[Case]) -> None:
        while group:
            reports, stderr = _interpreter(group)
            outcomes.update(reports)
            missing = [case for case in group if case.id not in reports]
            if len(missing) == len(group):  # the interpreter died before the first row
                for case in group:
                    outcomes[case.id] = {"id": case.id, "timed_out": False, "returncode": None, "stderr": stderr}
                return
            group = missing

    shared = [case for case in cases if not case.alone]
    groups = [shared[k::WORKERS] for k in range(WORKERS)] + [[case] for case in cases if case.alone]
    with ThreadPoolExecutor(max_workers=WORKERS) as pool:
        list(pool.map(run, [group for group in groups if group]))
    return outcomes


def _assert_case(case: Case, report: dict[str, Any]) -> None:
    where = f"{case.id}: {json.dumps({k: v for k, v in report.items() if k != 'stderr'})[:1500]}"
    where += f"; stderr: {report['stderr'][-800:]!r}"
    assert not report["timed_out"], f"ran past {case.bound:g} s: {where}"
    code = report["returncode"]
    assert code == 0, f"the interpreter crashed (exit {code}): {where}"
    assert "outcome" in report, where
    assert report["seconds"] <= case.bound, f"took {report['seconds']:.1f} s, more than {case.bound:g} s: {where}"
    assert report.get("class") != "MemoryError", where
    if case.raises == "answer":
        assert report["outcome"] == "returned", where
        assert "check" not in report, where
    elif case.raises == "answer-or-refusal":
        if report["outcome"] == "returned":
            assert "check" not in report, where
        else:
            assert report["ours"], f"a foreign exception: {where}"
            assert case.fragment in report["message"], f"{case.fragment!r} not in the message: {where}"
    elif case.raises == "answer-or-interrupt":
        if report["outcome"] == "returned":
            assert "check" not in report, where
        else:
            assert report["class"] == "KeyboardInterrupt", where
            assert case.interrupt_after is not None
            assert report["seconds"] <= case.interrupt_after + BOUND, where
    else:
        assert report["outcome"] == "raised", f"expected {case.raises}: {where}"
        assert report["ours"] and case.raises in report["classes"], f"expected {case.raises}: {where}"
        assert case.fragment in report["message"], f"{case.fragment!r} not in the message: {where}"


# ------------------------------------------------------------------------------ checks run in the child
#: Forces on the paper's edges (0, 1, 3) at l_a: in the cones, balancing the wrench, pressing
#: with min_normal; computed from the vertices alone, in units of the largest magnitude so that
#: forces of 1e300 are checked without overflow. ``W`` and ``MIN_NORMAL`` are set by the row.
FORCES_CHECK = """
V = np.array(paper.vertices, float)
edges, l, mu = (0, 1, 3), np.array(LA), 0.5
F = np.asarray(result, float)
assert F.shape == (3, 2) and np.all(np.isfinite(F)), F
w = np.array(W, float)
unit = max(np.max(np.abs(F)), np.max(np.abs(w)), MIN_NORMAL)
f, w = F / unit, w / unit
start, end = V[list(edges)], V[[(e + 1) % len(V) for e in edges]]
t = (end - start) / np.linalg.norm(end - start, axis=1)[:, None]
n = np.column_stack([-t[:, 1], t[:, 0]])  # inward: the paper's object is counter-clockwise
r = start + l[:, None] * t
normal, tangential = np.sum(f * n, axis=1), np.sum(f * t, axis=1)
size = np.max(np.linalg.norm(r, axis=1))
assert np.all(np.abs(tangential) <= mu * normal + 1e-7), (tangential, normal)
assert np.linalg.norm(f.sum(axis=0) + w[:2]) <= 1e-7, f.sum(axis=0) + w[:2]
assert abs(np.sum(r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0]) + w[2]) <= 1e-7 * size
assert np.all(normal * unit >= MIN_NORMAL * (1 - 1e-7)), normal * unit
"""


def _forces_row(id: str, wrench: tuple[float, float, float], min_normal: float, **extra: Any) -> Case:
    return Case(
        id,
        f"gr.min_norm_forces(paper, (0, 1, 3), LA, 0.5, wrench={wrench!r}, min_normal={min_normal!r})",
        "answer",
        setup=f"W, MIN_NORMAL = {wrench!r}, {min_normal!r}",
        check=FORCES_CHECK,
        **extra,
    )


#: The issue's nonconvex cases for volumes (4 fingers, mu = 1e-8): each candidate's volume
#: against an independent integral of the graspable interval along the last coordinate, over the
#: library's own hyperplanes (``helpers.integrated_volume``), to 1e-3 of the box.
VOLUME_CHECK = """
from helpers import integrated_volume
for candidate, volume in zip(analysis.candidates, result):
    A, b = candidate.hyperplanes
    lengths = np.asarray(candidate.region.lengths)
    box = float(np.prod(lengths))
    reference = integrated_volume(A, b, lengths, samples=8000)
    assert abs(volume - reference) <= 1e-3 * box, (candidate.edges, volume, reference, box)
"""


def _volumes_row(id: str, vertices: str, **extra: Any) -> Case:
    return Case(
        id,
        "[float(c.region.volume) for c in analysis.candidates]",
        "answer",
        setup=f"analysis = gr.analyze(gr.Polygon({vertices}), 4, 1e-8)",
        check=VOLUME_CHECK,
        **extra,
    )


def _every_edge(name: str, d: int, fingers: int) -> str:
    """Setup: ``polygon`` (a random convex ``d``-gon), ``edges`` (the first ``fingers`` edges) and
    ``middle`` (each finger at its edge's middle)."""
    return (
        f"polygon = gr.Polygon(random_polygon(rng({d}), {d}, convex=True))\n"
        f"edges = tuple(range({fingers}))\n"
        "middle = np.asarray(polygon.edge_lengths)[list(edges)] / 2"
    )


#: An answer from analyze on a large request: every volume within its box.
VOLUMES_WITHIN_BOXES = """
analysis, volumes = result
assert len(volumes) == len(analysis.candidates)
assert np.all(volumes >= 0) and np.all(volumes <= analysis.box_volumes() * (1 + 1e-9)), volumes
"""

#: Forces on every edge of ``polygon`` (one finger per edge, at its middle): an answer balances.
FORCES_ON_EVERY_EDGE = """
F = np.asarray(result, float)
V = np.asarray(polygon.vertices, float)
start, end = V[list(edges)], V[[(e + 1) % len(V) for e in edges]]
t = (end - start) / np.linalg.norm(end - start, axis=1)[:, None]
n = np.column_stack([-t[:, 1], t[:, 0]])
r = start + middle[:, None] * t
unit = np.max(np.abs(F))
assert np.linalg.norm(F.sum(axis=0)) <= 1e-7 * unit
assert abs(np.sum(r[:, 0] * F[:, 1] - r[:, 1] * F[:, 0])) <= 1e-7 * unit * np.max(np.linalg.norm(r, axis=1))
assert np.all(np.sum(F * n, axis=1) >= 1 - 1e-7)
"""

# ------------------------------------------------------------------------------ rows
PAPER3 = "analysis = gr.analyze(paper, 3, 0.5)\ncandidate = analysis.candidate((0, 1, 3))"

CASES = [
    # The Python API (issue 11): a builtin exception or a hang before, a GraspRegionError now.
    Case("polygon-int-too-large", "gr.Polygon([[0, 0], [10**400, 0], [0, 1]])", "InvalidPolygon", "too large"),
    Case("polygon-int-too-large-both", "gr.Polygon([[0, 0], [2**1100, 0], [0, 2**1100]])", "InvalidPolygon", "float"),
    Case("polygon-size-1e-150", "gr.Polygon(np.array(paper.vertices) * 1e-150)", "InvalidPolygon", "1e-100"),
    Case("polygon-size-1e154", "gr.Polygon(np.array(paper.vertices) * 1e154)", "InvalidPolygon", "1e+100"),
    Case("polygon-size-1e-200", "gr.Polygon(np.array(paper.vertices) * 1e-200)", "InvalidPolygon", "outside the range"),
    # Wrong volumes at extreme scales: right at every size in 1e-100..1e100, or refused with a true message.
    Case(
        "volumes-size-1e-81.5",
        "gr.analyze(gr.Polygon(np.array(paper.vertices) * 10**-81.5), 3, 0.5).volumes() / 10 ** (-81.5 * 3)",
        "answer",
        check="assert np.allclose(result, [274.389, 147.551, 18.481, 294.746], rtol=0, atol=1e-3), result",
    ),
    Case(
        "volumes-size-1e80",
        "gr.analyze(gr.Polygon(np.array(paper.vertices) * 1e80), 3, 0.5).volumes() / 1e240",
        "answer",
        check="assert np.allclose(result, [274.389, 147.551, 18.481, 294.746], rtol=0, atol=1e-3), result",
    ),
    Case(
        "volume-beyond-a-float",
        "gr.analyze(gr.Polygon(np.array(paper.vertices) * 1e80), 4, 0.5).volumes()",
        "InvalidInput",
        "range of a float",
    ),
    Case(
        "fill-fraction-when-the-volume-is-beyond-a-float",
        "gr.analyze(gr.Polygon(np.array(paper.vertices) * 1e80), 4, 0.5).fill_fractions()",
        "answer",
        setup="unscaled = gr.analyze(paper, 4, 0.5).fill_fractions()",
        check="assert result.shape == (1,) and abs(result[0] - unscaled[0]) <= 1e-9 and 0 < result[0] < 1",
    ),
    Case(
        "fill-fraction-size-1e-99",
        "gr.analyze(gr.Polygon(np.array(paper.vertices) * 1e-99), 3, 0.5).fill_fractions()",
        "answer",
        setup="unscaled = gr.analyze(paper, 3, 0.5).fill_fractions()",
        check="assert np.allclose(result, unscaled, rtol=1e-9, atol=0)",
    ),
    Case(
        "analyze-max-combinations-string",
        "gr.analyze(paper, 2, 0.5, max_combinations='x')",
        "InvalidInput",
        "max_combinations",
    ),
    Case(
        "analyze-max-combinations-fraction",
        "gr.analyze(paper, 2, 0.5, max_combinations=1.5)",
        "InvalidInput",
        "max_combinations",
    ),
    Case(
        "analyze-max-combinations-negative",
        "gr.analyze(paper, 2, 0.5, max_combinations=-1)",
        "InvalidInput",
        "max_combinations",
    ),
    Case("candidate-none", "analysis.candidate(None)", "InvalidInput", "sequence of edge indices", setup=PAPER3),
    Case("candidate-string", "analysis.candidate('013')", "InvalidInput", "sequence of edge indices", setup=PAPER3),
    Case("candidate-strings", "analysis.candidate(('0', '1', '3'))", "InvalidInput", "integers, got '0'", setup=PAPER3),
    Case(
        "candidate-integral-floats",
        "analysis.candidate((0.0, 1.0, 3.0))",
        "InvalidInput",
        "integers, got 0.0",
        setup=PAPER3,
    ),
    Case("candidate-one-float", "analysis.candidate((0, 1.0, 3))", "InvalidInput", "integers, got 1.0", setup=PAPER3),
    Case(
        "candidate-fractions", "analysis.candidate((0.9, 1.2, 3.7))", "InvalidInput", "integers, got 0.9", setup=PAPER3
    ),
    Case(
        "candidate-numpy-floats",
        "analysis.candidate(np.array([0.0, 1.0, 3.0]))",
        "InvalidInput",
        "integers",
        setup=PAPER3,
    ),
    Case("candidate-bools", "analysis.candidate((True, False, 3))", "InvalidInput", "integers, got True", setup=PAPER3),
    Case(
        "candidate-none-inside", "analysis.candidate((0, None, 3))", "InvalidInput", "integers, got None", setup=PAPER3
    ),
    Case(
        "candidate-numpy-integers",
        "analysis.candidate((np.int64(3), np.int32(1), 0))",
        "answer",
        setup=PAPER3,
        check="assert result.edges == (0, 1, 3) and result is analysis.candidate([0, 1, 3])",
    ),
    Case(
        "candidate-numpy-integer-array",
        "analysis.candidate(np.array([3, 0, 1], dtype=np.uint8))",
        "answer",
        setup=PAPER3,
        check="assert result.edges == (0, 1, 3)",
    ),
    Case("candidate-wrong-count", "analysis.candidate((0, 1))", "InvalidInput", "not a candidate", setup=PAPER3),
    Case(
        "force-cone-integral-floats",
        "gr.force_cone(paper, (0.0, 1.0, 3.0), LA, 0.5)",
        "InvalidInput",
        "integers, got 0.0",
    ),
    Case("force-cone-fractions", "gr.force_cone(paper, (0.9, 1.2, 3.7), LA, 0.5)", "InvalidInput", "integers, got 0.9"),
    Case(
        "forces-integral-float-edges", "gr.min_norm_forces(paper, (0.0, 1.0, 3.0), LA, 0.5)", "InvalidInput", "integers"
    ),
    # Wrong answers at large wrenches: infeasibility decided in scaled units, never by a status.
    _forces_row("forces-wrench-1e7", (1e7, 0.0, 0.0), 1.0),
    _forces_row("forces-wrench-1e8", (1e8, 0.0, 0.0), 1.0),
    _forces_row("forces-wrench-1e9", (1e9, 0.0, 0.0), 1.0),
    _forces_row("forces-wrench-1e10", (1e10, 0.0, 0.0), 1.0),
    _forces_row("forces-wrench-1e20", (1e20, 0.0, 0.0), 1.0),
    _forces_row("forces-wrench-1e300", (1e300, 0.0, 0.0), 1.0),
    _forces_row("forces-wrench-minus-1e300", (0.0, -1e300, 3e300), 1.0),
    _forces_row("forces-min-normal-1e15", (0.0, 0.0, 0.0), 1e15),
    _forces_row("forces-min-normal-1e308", (0.0, 0.0, 0.0), 1e308),
    _forces_row("forces-min-normal-1e-300", (0.0, -1.0, 0.0), 1e-300),
    Case(
        "forces-wrench-1e308-everywhere",
        "gr.min_norm_forces(paper, (0, 1, 3), LA, 0.5, wrench=(1e308, 1e308, 1e308))",
        "InvalidInput",
        "overflow",
    ),
    Case(
        "forces-at-1e8-agree-with-a-direct-lp",
        """
        forces = gr.min_norm_forces(paper, (0, 1, 3), LA, 0.5, wrench=(1e8, 0, 0))
        unit = gr.min_norm_forces(paper, (0, 1, 3), LA, 0.5, wrench=(1.0, 0, 0), min_normal=1e-8)
        return forces, unit
        """,
        "answer",
        # Least-norm forces scale with the load: the 1e8 answer is 1e8 times the unit one.
        check="assert np.allclose(result[0], 1e8 * result[1], rtol=1e-6, atol=1e-6 * 1e8), result",
    ),
    Case(
        "forces-tiny-mu-large-load-at-vertices",
        "gr.min_norm_forces(paper, (0, 1, 3), (0, 0, 0), 1e-7, wrench=(0, -1e6, 0), min_normal=1.0)",
        "answer-or-refusal",
        "no finger forces",
        setup="W, MIN_NORMAL, LA = (0.0, -1e6, 0.0), 1.0, (0.0, 0.0, 0.0)",
        check=FORCES_CHECK.replace("mu = (0, 1, 3), np.array(LA), 0.5", "mu = (0, 1, 3), np.array(LA), 1e-7"),
    ),
    Case(
        "placement-tiny-mu-large-load",
        "gr.optimal_placement(gr.analyze(paper, 3, 1e-7).candidate((0, 1, 3)), wrench=(0, -1e6, 0), min_normal=1.0)",
        "answer-or-refusal",
        "",
        setup="W, MIN_NORMAL = (0.0, -1e6, 0.0), 1.0",
        check="LA = tuple(result.placement)\nresult = result.forces\n"
        + FORCES_CHECK.replace("mu = (0, 1, 3), np.array(LA), 0.5", "mu = (0, 1, 3), np.array(LA), 1e-7"),
    ),
    Case(
        "quality-min-force-wrench-1e300",
        "gr.grasp_quality(paper, (0, 1, 3), [LA], 0.5, measure='min-force', wrench=(1e300, 0, 0))",
        "answer",
        setup="forces = gr.min_norm_forces(paper, (0, 1, 3), LA, 0.5, wrench=(1e300, 0, 0))",
        check="assert result.shape == (1,) and np.isclose(result[0], 1e300 * np.linalg.norm(forces / 1e300), rtol=1e-9)",
    ),
    Case(
        "quality-min-force-min-normal-1e15",
        "gr.grasp_quality(paper, (0, 1, 3), [LA], 0.5, measure='min-force', min_normal=1e15)",
        "answer",
        setup="forces = gr.min_norm_forces(paper, (0, 1, 3), LA, 0.5, min_normal=1e15)",
        check="assert result.shape == (1,) and np.isclose(result[0], np.linalg.norm(forces), rtol=1e-9)",
    ),
    Case(
        "placement-wrench-1e300",
        "gr.optimal_placement(candidate, wrench=(1e300, 0, 0))",
        "answer",
        setup=PAPER3 + "\nW, MIN_NORMAL = (1e300, 0.0, 0.0), 1.0",
        check=textwrap.dedent(
            """
            lengths = np.asarray(candidate.region.lengths)
            assert np.all(result.placement >= 0) and np.all(result.placement <= lengths)
            LA = tuple(result.placement)
            result = result.forces
            """
        )
        + FORCES_CHECK,
    ),
    Case(
        "placement-min-normal-1e15",
        "gr.optimal_placement(candidate, min_normal=1e15)",
        "answer",
        setup=PAPER3 + "\nW, MIN_NORMAL = (0.0, 0.0, 0.0), 1e15",
        check="LA = tuple(result.placement)\nresult = result.forces\n" + FORCES_CHECK,
    ),
    Case(
        "quality-empty-array",
        "gr.grasp_quality(paper, (0, 1, 3), np.zeros((0, 3)), 0.5)",
        "answer",
        check="assert result.shape == (0,)",
    ),
    Case(
        "quality-empty-list",
        "gr.grasp_quality(paper, (0, 1, 3), [], 0.5)",
        "answer",
        check="assert result.shape == (0,)",
    ),
    Case(
        "quality-empty-min-force",
        "gr.grasp_quality(paper, (0, 1, 3), np.zeros((0, 3)), 0.5, measure='min-force')",
        "answer",
        check="assert result.shape == (0,)",
    ),
    Case(
        "forces-batch-empty",
        "gr.min_norm_forces_batch(paper, (0, 1, 3), np.zeros((0, 3)), 0.5)",
        "answer",
        check="assert len(result.held) == 0 and result.forces.shape[0] == 0",
    ),
    Case(
        "contains-empty",
        "candidate.region.contains(np.zeros((0, 3)))",
        "answer",
        setup=PAPER3,
        check="assert result.shape == (0,)",
    ),
    Case("contains-string", "candidate.region.contains('abc')", "InvalidInput", "must be numbers", setup=PAPER3),
    Case(
        "contains-strings",
        "candidate.region.contains(['a', 'b', 'c'])",
        "InvalidInput",
        "must be numbers",
        setup=PAPER3,
    ),
    Case(
        "contains-nan", "candidate.region.contains([np.nan, 1, 1])", "InvalidInput", "not a finite number", setup=PAPER3
    ),
    Case(
        "contains-inf",
        "candidate.region.contains([[1, 1, 1], [1, np.inf, 1]])",
        "InvalidInput",
        "placement 1",
        setup=PAPER3,
    ),
    Case(
        "force-closure-nan",
        "candidate.force_closure([np.nan, 1, 1])",
        "InvalidInput",
        "not a finite number",
        setup=PAPER3,
    ),
    Case(
        "force-closure-inf",
        "candidate.force_closure([1, -np.inf, 1])",
        "InvalidInput",
        "not a finite number",
        setup=PAPER3,
    ),
    Case("placement-candidate-none", "gr.optimal_placement(None)", "InvalidInput", "Candidate, got NoneType"),
    Case("placement-candidate-tuple", "gr.optimal_placement((0, 1, 3))", "InvalidInput", "Candidate, got tuple"),
    Case(
        "placement-torque-scale-0-epsilon",
        "gr.optimal_placement(candidate, objective='epsilon-l1', torque_scale=0)",
        "InvalidInput",
        "torque_scale",
        setup=PAPER3,
    ),
    Case(
        "placement-torque-scale-0",
        "gr.optimal_placement(candidate, torque_scale=0)",
        "InvalidInput",
        "torque_scale",
        setup=PAPER3,
    ),
    Case(
        "quality-torque-scale-0",
        "gr.grasp_quality(paper, (0, 1, 3), [LA], 0.5, torque_scale=0)",
        "InvalidInput",
        "torque_scale",
    ),
    Case(
        "placement-max-evaluations-1e12",
        "gr.optimal_placement(candidate, objective='epsilon-l1', max_evaluations=1e12)",
        "InvalidInput",
        "max_evaluations",
        setup=PAPER3,
    ),
    Case(
        "placement-max-evaluations-10-to-12",
        "gr.optimal_placement(candidate, objective='epsilon-linf', max_evaluations=10**12)",
        "InvalidInput",
        "max_evaluations",
        setup=PAPER3,
    ),
    Case(
        "placement-max-evaluations-0",
        "gr.optimal_placement(candidate, objective='epsilon-l1', max_evaluations=0)",
        "InvalidInput",
        "max_evaluations",
        setup=PAPER3,
    ),
    Case(
        "placement-max-evaluations-minus-5",
        "gr.optimal_placement(candidate, objective='epsilon-l1', max_evaluations=-5)",
        "InvalidInput",
        "max_evaluations",
        setup=PAPER3,
    ),
    Case(
        "placement-max-evaluations-1e12-min-force",
        "gr.optimal_placement(candidate, max_evaluations=1e12)",
        "InvalidInput",
        "max_evaluations",
        setup=PAPER3,
    ),
    Case(
        "placement-epsilon-largest-budget",
        "gr.optimal_placement(candidate, objective='epsilon-l1', max_evaluations=300_000)",
        "answer",
        setup=PAPER3,
        bound=60.0,  # the documented budget is "about a minute of search"
        check="assert candidate.region.contains(result.placement)",
    ),
    Case(
        "duplicate-json-key",
        "gr.io.load_problem(path)",
        "InvalidInput",
        "'mu' appears more than once",
        setup="""
        import graspregion.io, tempfile, os
        path = os.path.join(tempfile.mkdtemp(), "p.json")
        open(path, "w").write('{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": 0.5, "mu": 5e7}')
        """,
    ),
    Case(
        "duplicate-json-key-nested",
        "gr.io.load_problem(path)",
        "InvalidInput",
        "more than once",
        setup="""
        import graspregion.io, tempfile, os
        path = os.path.join(tempfile.mkdtemp(), "p.json")
        open(path, "w").write('{"vertices": [[0, 0], [1, 0], [0, 1]], "vertices": [[0, 0], [2, 0], [0, 2]], "mu": 0.5}')
        """,
    ),
    Case(
        "forces-batch-200000-interruptible",
        "gr.min_norm_forces_batch(paper, (0, 1, 3), placements, 0.5)",
        "answer-or-interrupt",
        setup="""
        lengths = np.asarray(paper.edge_lengths)[[0, 1, 3]]
        placements = rng(0).uniform(0, 1, (200_000, 3)) * lengths
        """,
        # Memory-bounded (under the limit) and interruptible: SIGINT 2 s in stops it within 5 s.
        interrupt_after=2.0,
        bound=7.0,
        check="assert len(result.held) == 200_000",
    ),
    # Region.volume used to raise QhullError here; now it must give the right number.
    _volumes_row("volume-pentagon-mu-1e-8", "random_polygon(rng(3), 5)"),
    _volumes_row("volume-pentagon-mu-1e-8-scaled-1e3-right", "random_polygon(rng(3), 5) * 1e3"),
    _volumes_row("volume-pentagon-mu-1e-8-empty", "random_polygon(rng(1), 5)"),
    _volumes_row("volume-pentagon-mu-1e-8-scaled-1e3", "random_polygon(rng(0), 5) * 1e3"),
    _volumes_row("volume-pentagon-mu-1e-8-scaled-1e-3", "random_polygon(rng(0), 5) * 1e-3"),
    _volumes_row("volume-pentagon-mu-1e-8-unscaled", "random_polygon(rng(0), 5)"),
    _volumes_row("volume-heptagon-mu-1e-8", "random_polygon(rng(2), 7)"),
    _volumes_row("volume-heptagon-mu-1e-8-reversed", "random_polygon(rng(2), 7)[::-1]"),
    # Round one: bad arguments anywhere in the API.
    Case("polygon-two-vertices", "gr.Polygon([[0, 0], [1, 0]])", "InvalidPolygon", "at least 3"),
    Case("polygon-bow-tie", "gr.Polygon([[0, 0], [2, 2], [2, 0], [0, 2]])", "InvalidPolygon", "self-intersecting"),
    Case("polygon-nan", "gr.Polygon([[0, 0], [1, np.nan], [0, 1]])", "InvalidPolygon", "finite"),
    Case(
        "polygon-strings",
        "gr.Polygon([[0, 0], ['1', 0], [0, 1]])",
        "InvalidPolygon",
        "must be numbers, got '1'",
    ),
    Case("polygon-not-pairs", "gr.Polygon([[0, 0, 0], [1, 0, 0], [0, 1, 0]])", "InvalidPolygon", ""),
    Case("polygon-zero-area", "gr.Polygon([[0, 0], [1, 0], [2, 0]])", "InvalidPolygon", ""),
    Case(
        "analyze-too-many-fingers", "gr.analyze(paper, 5, 0.5)", "InvalidInput", "between 2 and the number of edges (4)"
    ),
    Case("analyze-one-finger", "gr.analyze(paper, 1, 0.5)", "InvalidInput", "between 2"),
    Case("analyze-fingers-float", "gr.analyze(paper, 2.0, 0.5)", "InvalidInput", "fingers must be an integer"),
    Case("analyze-fingers-string", "gr.analyze(paper, '2', 0.5)", "InvalidInput", "fingers must be an integer"),
    Case("analyze-mu-negative", "gr.analyze(paper, 2, -0.5)", "InvalidInput", "mu"),
    Case("analyze-mu-nan", "gr.analyze(paper, 2, float('nan'))", "InvalidInput", "mu"),
    Case("analyze-mu-string", "gr.analyze(paper, 2, 'high')", "InvalidInput", "mu"),
    Case("analyze-mu-too-large", "gr.analyze(paper, 2, 1e300)", "InvalidInput", "mu"),
    Case("analyze-not-a-polygon", "gr.analyze([[0, 0], [1, 0], [0, 1]], 2, 0.5)", "InvalidInput", "Polygon"),
    Case("analyze-unknown-solver", "gr.analyze(paper, 2, 0.5, lp_solver='nosuch')", "InvalidInput", "nosuch"),
    Case("analyze-unknown-screening", "gr.analyze(paper, 2, 0.5, screening='fast')", "InvalidInput", "screening"),
    Case(
        "forces-edge-out-of-range",
        "gr.min_norm_forces(paper, (0, 1, 9), LA, 0.5)",
        "InvalidInput",
        "edge index 9 is out of range",
    ),
    Case("forces-same-edge-twice", "gr.min_norm_forces(paper, (0, 0, 3), LA, 0.5)", "InvalidInput", "different edge"),
    Case(
        "forces-placement-outside-edge",
        "gr.min_norm_forces(paper, (0, 1, 3), (1, 1, 7), 0.5)",
        "InvalidInput",
        "outside",
    ),
    Case(
        "forces-placement-too-short",
        "gr.min_norm_forces(paper, (0, 1, 3), (1, 1), 0.5)",
        "InvalidInput",
        "3 coordinates",
    ),
    Case("forces-placement-nan", "gr.min_norm_forces(paper, (0, 1, 3), (1, np.nan, 1), 0.5)", "InvalidInput", "finite"),
    Case(
        "forces-wrench-two-numbers",
        "gr.min_norm_forces(paper, (0, 1, 3), LA, 0.5, wrench=(0, 1))",
        "InvalidInput",
        "three",
    ),
    Case(
        "forces-wrench-inf",
        "gr.min_norm_forces(paper, (0, 1, 3), LA, 0.5, wrench=(np.inf, 0, 0))",
        "InvalidInput",
        "finite",
    ),
    Case(
        "forces-min-normal-negative",
        "gr.min_norm_forces(paper, (0, 1, 3), LA, 0.5, min_normal=-1)",
        "InvalidInput",
        "min_normal",
    ),
    Case(
        "forces-min-normal-nan",
        "gr.min_norm_forces(paper, (0, 1, 3), LA, 0.5, min_normal=np.nan)",
        "InvalidInput",
        "min_normal",
    ),
    Case(
        "forces-unknown-qp-solver",
        "gr.min_norm_forces(paper, (0, 1, 3), LA, 0.5, qp_solver='nosuch')",
        "InvalidInput",
        "nosuch",
    ),
    Case(
        "forces-not-graspable",
        "gr.min_norm_forces(paper, (0, 1, 3), (1, 8, 5), 0.5)",
        "NotGraspable",
        "no finger forces",
    ),
    Case(
        "quality-unknown-measure",
        "gr.grasp_quality(paper, (0, 1, 3), [LA], 0.5, measure='best')",
        "InvalidInput",
        "measure",
    ),
    Case("quality-wrong-width", "gr.grasp_quality(paper, (0, 1, 3), [[1, 1]], 0.5)", "InvalidInput", "placements"),
    Case(
        "placement-unknown-objective",
        "gr.optimal_placement(candidate, objective='fastest')",
        "InvalidInput",
        "objective",
        setup=PAPER3,
    ),
    Case("contains-wrong-width", "candidate.region.contains([1, 1])", "InvalidInput", "shape", setup=PAPER3),
    Case(
        "unknown-json-key",
        "gr.io.load_problem(path)",
        "InvalidInput",
        "unknown key 'Mu'",
        setup="""
        import graspregion.io, tempfile, os
        path = os.path.join(tempfile.mkdtemp(), "p.json")
        open(path, "w").write('{"vertices": [[0, 0], [1, 0], [0, 1]], "Mu": 0.5}')
        """,
    ),
]

LARGE = [
    # Combinatorial and large cases, under the memory limit: a refusal with the count, or an answer.
    Case(
        "analyze-8-fingers-random-10-gon-volumes",
        "analysis = gr.analyze(gr.Polygon(random_polygon(rng(110), 10)), 8, 0.5)\nreturn analysis, analysis.volumes()",
        "answer-or-refusal",
        "fewer",
        check=VOLUMES_WITHIN_BOXES,
    ),
    Case(
        "analyze-8-fingers-convex-10-gon-volumes",
        "analysis = gr.analyze(gr.Polygon(random_polygon(rng(10), 10, convex=True)), 8, 0.5)\n"
        "return analysis, analysis.volumes()",
        "answer-or-refusal",
        "fewer",
        check=VOLUMES_WITHIN_BOXES,
    ),
    Case(
        "analyze-19-fingers-20-gon-volumes",
        "analysis = gr.analyze(gr.Polygon(random_polygon(rng(20), 20, convex=True)), 19, 0.5)\n"
        "return analysis, analysis.volumes()",
        "answer-or-refusal",
        "fewer",
        check=VOLUMES_WITHIN_BOXES,
    ),
    Case(
        "analyze-30-fingers-30-gon-volumes",
        "analysis = gr.analyze(gr.Polygon(random_polygon(rng(30), 30, convex=True)), 30, 0.5)\n"
        "return analysis, analysis.volumes()",
        "answer-or-refusal",
        "fewer",
        check=VOLUMES_WITHIN_BOXES,
    ),
    Case(
        "analyze-4-fingers-2000-gon",
        "gr.analyze(polygon, 4, 0.5)",
        "RequestTooLarge",
        "C(2000, 4) = 664,668,499,500",
        setup="polygon = gr.Polygon(random_polygon(rng(0), 2000, angles='sorted', min_gap=0.0, radii=(0.9, 1.0)))",
    ),
    Case(
        "forces-20-fingers-20-gon",
        "gr.min_norm_forces(polygon, edges, middle, 0.5)",
        "answer-or-refusal",
        "fewer",
        setup=_every_edge("convex20", 20, 20),
        check=FORCES_ON_EVERY_EDGE,
    ),
    Case(
        "force-cone-20-fingers-20-gon",
        "gr.force_cone(polygon, edges, middle, 0.5)",
        "answer-or-refusal",
        "fewer",
        setup=_every_edge("convex20", 20, 20),
        check="assert result.shape[0] == 40 and result.shape[1] >= 1",
    ),
    Case(
        "force-cone-50-fingers-50-gon",
        "gr.force_cone(polygon, edges, middle, 0.5)",
        "answer-or-refusal",
        "fewer",
        setup=_every_edge("convex50", 50, 50),
        check="assert result.shape[0] == 100 and result.shape[1] >= 1",
    ),
    Case(
        "forces-200-fingers-200-gon",
        "gr.min_norm_forces(polygon, edges, middle, 0.5)",
        "answer-or-refusal",
        "fewer",
        setup=_every_edge("convex200", 200, 200),
        check=FORCES_ON_EVERY_EDGE,
    ),
    Case(
        "placement-6-fingers-8-gon",
        "[gr.optimal_placement(c) for c in analysis.candidates]",
        "answer-or-refusal",
        "fewer",
        setup="analysis = gr.analyze(gr.Polygon(random_polygon(rng(8), 8, convex=True)), 6, 0.5)",
        bound=10.0,  # 28 candidates, each a 6-finger placement QP; plan ran past 60 s
        check="assert all(c.region.contains(p.placement) for c, p in zip(analysis.candidates, result))",
    ),
    Case(
        "placement-12-fingers-12-gon",
        "[gr.optimal_placement(c) for c in analysis.candidates]",
        "answer-or-refusal",
        "fewer",
        setup="analysis = gr.analyze(gr.Polygon(random_polygon(rng(12), 12, convex=True)), 12, 0.5)",
        check="assert all(c.region.contains(p.placement) for c, p in zip(analysis.candidates, result))",
    ),
    # Huge polygons: the simple-polygon check is O(d log d).
    Case(
        "polygon-40k-vertex-star",
        "gr.Polygon(vertices)",
        "answer",
        setup="vertices = random_polygon(rng(40), 40_000)",
        check="assert result.num_edges == 40_000",
    ),
    Case(
        "polygon-100k-vertex-star",
        "gr.Polygon(vertices)",
        "answer",
        setup="vertices = random_polygon(rng(100), 100_000)",
        check="assert result.num_edges == 100_000",
        bound=15.0,  # checking 100,000 vertices (the case ran past 120 s) on a loaded 2-core machine
    ),
    Case(
        "polygon-100k-vertex-self-intersecting",
        "gr.Polygon(vertices)",
        "InvalidPolygon",
        "self-intersecting",
        setup="vertices = random_polygon(rng(100), 100_000); vertices[10] = -0.5 * vertices[50_000]",
        bound=15.0,
    ),
]
# Each in an interpreter of its own: what one of them allocates is not charged to another.
CASES += [replace(case, alone=True) for case in LARGE]
assert len({case.id for case in CASES}) == len(CASES)


@pytest.fixture(scope="module")
def reports(request: pytest.FixtureRequest) -> dict[str, Any]:
    """The report of every selected row, all run before the first test looks."""
    selected = {
        item.callspec.params["case"].id
        for item in request.session.items
        if hasattr(item, "callspec") and isinstance(item.callspec.params.get("case"), Case)
    }
    return _run_all([case for case in CASES if case.id in selected])


def _param(case: Case) -> Any:
    marks = [pytest.mark.xfail(strict=True, reason=case.xfail)] if case.xfail else []
    return pytest.param(case, id=case.id, marks=marks)


@pytest.mark.parametrize("case", [_param(case) for case in CASES])
def test_hostile_call(case: Case, reports: dict[str, Any]) -> None:
    _assert_case(case, reports[case.id])


# ------------------------------------------------------------------------------ hypothesis over magnitudes
def _log_uniform(low: int = -300, high: int = 300) -> st.SearchStrategy[float]:
    return st.floats(low, high).map(lambda exponent: 10.0**exponent)


def _signed() -> st.SearchStrategy[float]:
    return st.tuples(st.sampled_from([-1.0, 1.0]), _log_uniform()).map(lambda pair: pair[0] * pair[1])


#: Coordinate scales: half of them where the polygon is accepted (1e-100..1e100), half anywhere.
SCALES = st.one_of(_log_uniform(-100, 100), _log_uniform())
WRENCHES = st.tuples(*[st.one_of(st.just(0.0), _signed())] * 3)
EDGES = (0, 1, 3)


def _contacts(vertices: np.ndarray, edges: tuple[int, ...], l: np.ndarray) -> tuple[np.ndarray, ...]:
    """Contact points, unit tangents and inward normals, from the vertices alone (counter-clockwise)."""
    start = vertices[list(edges)]
    end = vertices[[(e + 1) % len(vertices) for e in edges]]
    t = (end - start) / np.linalg.norm(end - start, axis=1)[:, None]
    return start + l[:, None] * t, t, np.column_stack([-t[:, 1], t[:, 0]])


def _assert_holds(vertices, edges, l, mu, forces, wrench, min_normal):
    """Forces in the cones (1e-7 relative), in equilibrium with the wrench (1e-7 of the largest of
    the wrench and the forces), pressing with ``min_normal * (1 - 1e-7)``; in units of the largest
    magnitude and of the object's size, so that nothing overflows."""
    forces = np.asarray(forces, float)
    assert forces.shape == (len(edges), 2) and np.all(np.isfinite(forces)), forces
    size = float(np.max(np.linalg.norm(vertices - vertices.mean(axis=0), axis=1)))
    w = np.asarray(wrench, float)
    unit = max(float(np.max(np.abs(forces))), abs(w[0]), abs(w[1]), abs(w[2]) / size, min_normal)
    f = forces / unit
    r, t, n = _contacts(vertices / size, edges, np.asarray(l, float) / size)
    normal, tangential = np.sum(f * n, axis=1), np.sum(f * t, axis=1)
    # In the cones to 1e-7 of the largest magnitude (the scale rounding works at, as for equilibrium).
    assert np.all(np.abs(tangential) <= mu * normal + 1e-7), (tangential, normal, mu)
    assert np.linalg.norm(f.sum(axis=0) + w[:2] / unit) <= 1e-7, (f.sum(axis=0), w, unit)
    torque = np.sum(r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0]) + w[2] / (unit * size)
    assert abs(torque) <= 1e-7 * max(1.0, float(np.max(np.linalg.norm(r, axis=1)))), torque
    assert np.all(normal >= (min_normal / unit) * (1 - 1e-7)), (normal * unit, min_normal)


def _robustly_held(vertices, edges, l, mu, wrench, min_normal) -> bool:
    """Do forces exist with a margin (normals 1e-6 above ``min_normal``, friction 1e-6 inside the
    cone)? A direct LP (HiGHS) in units of the load and of the object's size: if so, "not
    graspable" is a wrong answer."""
    size = float(np.max(np.linalg.norm(vertices - vertices.mean(axis=0), axis=1)))
    w = np.asarray(wrench, float)
    unit = max(abs(w[0]), abs(w[1]), abs(w[2]) / size, min_normal)
    if not np.isfinite(unit):  # a torque beyond a float in units of the size: forces could not be either
        return False
    r, t, n = _contacts(vertices / size, edges, np.asarray(l, float) / size)
    k = len(edges)
    friction = mu * (1 - 1e-6)
    equalities = np.zeros((3, 2 * k))
    upper = []
    for i in range(k):
        equalities[0, 2 * i], equalities[1, 2 * i + 1] = 1.0, 1.0
        equalities[2, 2 * i : 2 * i + 2] = [-r[i, 1], r[i, 0]]
        for sign in (1.0, -1.0):  # sign t.f - mu n.f <= 0
            row = np.zeros(2 * k)
            row[2 * i : 2 * i + 2] = sign * t[i] - friction * n[i]
            upper.append((row, 0.0))
        row = np.zeros(2 * k)
        row[2 * i : 2 * i + 2] = -n[i]
        upper.append((row, -(min_normal / unit) * (1 + 1e-6) - 1e-9))
    rhs = -np.array([w[0] / unit, w[1] / unit, w[2] / (unit * size)])
    answer = linprog(
        np.zeros(2 * k),
        A_ub=np.array([row for row, _ in upper]),
        b_ub=np.array([bound for _, bound in upper]),
        A_eq=equalities,
        b_eq=rhs,
        bounds=[(None, None)] * (2 * k),
        method="highs",
    )
    return bool(answer.status == 0)


@pytest.mark.filterwarnings("ignore::graspregion.SolverFallbackWarning")  # a fallback is allowed; its answer is checked
@given(scale=SCALES, wrench=WRENCHES, min_normal=_log_uniform(), mu=_log_uniform(-300, 7))
def test_forces_at_any_magnitude_are_right_or_refused(scale, wrench, min_normal, mu):
    """``min_norm_forces`` and ``grasp_quality(measure="min-force")`` at l_a of the paper's
    object scaled by ``scale``: forces whose residuals pass, or a GraspRegionError; never "not
    graspable" where a direct LP holds the object with a margin."""
    vertices = np.array(PAPER_VERTICES, float) * scale
    l = np.array(LA) * scale
    try:
        polygon = gr.Polygon(vertices)
    except gr.InvalidPolygon as exn:
        event("polygon refused")
        with np.errstate(over="ignore"):  # the size of a polygon refused for overflowing it
            size = float(np.max(np.linalg.norm(vertices - vertices.mean(axis=0), axis=1)))
        assert not 1e-100 <= size <= 1e100, exn
        return
    try:
        forces = gr.min_norm_forces(polygon, EDGES, l, mu, wrench=wrench, min_normal=min_normal)
    except gr.NotGraspable:
        event("not graspable")
        forces = None
        if mu <= 1e6:
            assert not _robustly_held(vertices, EDGES, l, mu, wrench, min_normal), (scale, wrench, min_normal, mu)
    except gr.GraspRegionError as exn:
        event(f"refused: {type(exn).__name__}")
        forces = "refused"
    else:
        event("forces")
        _assert_holds(vertices, EDGES, l, mu, forces, wrench, min_normal)
    try:
        quality = gr.grasp_quality(polygon, EDGES, [l], mu, measure="min-force", wrench=wrench, min_normal=min_normal)
    except gr.GraspRegionError:
        return
    assert quality.shape == (1,)
    if forces is None:
        assert quality[0] == np.inf
    elif not isinstance(forces, str):
        largest = float(np.max(np.abs(forces)))
        assert np.isclose(quality[0] / largest, np.linalg.norm(forces / largest), rtol=1e-6), (quality, forces)


@pytest.mark.filterwarnings("ignore::graspregion.SolverFallbackWarning", "ignore::UserWarning")
@given(scale=SCALES, wrench=WRENCHES, min_normal=_log_uniform(), mu=_log_uniform(-300, 7))
def test_optimal_placement_at_any_magnitude_is_right_or_refused(scale, wrench, min_normal, mu):
    """``optimal_placement(objective="min-force")`` on the paper's (0, 1, 3) scaled by ``scale``:
    a placement in the box whose forces pass their residuals and are no larger than those at
    l_a (a placement it could have chosen), or a GraspRegionError."""
    vertices = np.array(PAPER_VERTICES, float) * scale
    try:
        polygon = gr.Polygon(vertices)
        candidate = gr.analyze(polygon, 3, mu).candidate(EDGES)
        best = gr.optimal_placement(candidate, objective="min-force", wrench=wrench, min_normal=min_normal)
    except gr.GraspRegionError:
        return
    lengths = np.asarray(polygon.edge_lengths)[list(EDGES)]
    assert np.all(best.placement >= 0) and np.all(best.placement <= lengths * (1 + 1e-9)), best.placement
    _assert_holds(vertices, EDGES, best.placement, mu, best.forces, wrench, min_normal)
    try:
        at_la = gr.min_norm_forces(polygon, EDGES, np.array(LA) * scale, mu, wrench=wrench, min_normal=min_normal)
    except gr.GraspRegionError:
        return
    largest = max(float(np.max(np.abs(at_la))), float(np.max(np.abs(best.forces))))
    assert np.linalg.norm(best.forces / largest) <= np.linalg.norm(at_la / largest) * (1 + 1e-6)


@functools.cache
def _unscaled(fingers: int, mu: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Volumes and fill fractions of the paper's object itself (size 5.59)."""
    analysis = gr.analyze(gr.Polygon(PAPER_VERTICES), fingers, mu)
    return tuple(analysis.volumes()), tuple(analysis.fill_fractions())


def test_the_unscaled_volumes_are_the_papers():
    """The reference the scaled volumes are compared with, against the CLI docs' table (the
    paper's three-finger example) and an independent integral."""
    volumes, fills = _unscaled(3, 0.5)
    np.testing.assert_allclose(volumes, [274.389, 147.551, 18.481, 294.746], atol=1e-3)
    analysis = gr.analyze(gr.Polygon(PAPER_VERTICES), 3, 0.5)
    for candidate, volume in zip(analysis.candidates, volumes, strict=True):
        A, b = candidate.hyperplanes
        lengths = np.asarray(candidate.region.lengths)
        assert abs(integrated_volume(A, b, lengths, samples=40_000) - volume) <= 1e-3 * np.prod(lengths)


@given(scale=SCALES, mu=st.one_of(st.just(0.5), _log_uniform(-300, 7)), fingers=st.sampled_from([2, 3]))
def test_volumes_at_any_scale_are_the_unscaled_ones_scaled_or_refused(scale, mu, fingers):
    """Region volumes of the paper's object scaled by ``scale``: the unscaled volumes times
    ``scale**n`` (1e-9 relative), fill fractions unchanged; or a GraspRegionError (a size
    outside 1e-100..1e100, a volume outside the range of a float, mu above MU_MAX)."""
    try:
        reference, fills = _unscaled(fingers, mu)
    except gr.GraspRegionError:
        with pytest.raises(gr.GraspRegionError):
            gr.analyze(gr.Polygon(np.array(PAPER_VERTICES) * scale), fingers, mu).volumes()
        return
    try:
        analysis = gr.analyze(gr.Polygon(np.array(PAPER_VERTICES) * scale), fingers, mu)
        fill = analysis.fill_fractions()
    except gr.GraspRegionError:
        assert not 1e-100 <= 5.5901699437494745 * scale <= 1e100 or mu > 1e6
        return
    np.testing.assert_allclose(fill, fills, rtol=1e-9, atol=1e-12)
    try:
        volumes = analysis.volumes()
    except gr.GraspRegionError as exn:
        event("volume refused")
        assert "range of a float" in str(exn)
        magnitude = fingers * math.log10(scale) + math.log10(max(max(reference), 1e-300))
        assert not -300 <= magnitude <= 300, (scale, reference)
        return
    event("volumes")
    for got, want, box in zip(volumes, reference, analysis.box_volumes() / scale**fingers, strict=True):
        assert abs(got / scale**fingers - want) <= 1e-9 * max(want, 1e-3 * box), (got, want, scale)
