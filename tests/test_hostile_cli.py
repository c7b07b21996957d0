"""Hostile inputs on the command line (issue 11, rounds one and two): one row per case.

Each row is a command line, run as a user runs it (``python -m graspregion ...``, a few through
the ``graspregion`` script) in a subprocess, under ``ulimit -v 1500000`` and with a timeout. Each
row asserts:

- the exit code, and for a refusal that stderr is exactly one line ``error: ...`` containing a
  fragment of the expected message (for a solver failure, one line that is not "internal
  failure"); never a crash (a signal, exit code 137 or 139), a traceback or an out-of-memory
  ending;
- a wall-clock bound: 5 s, or the bound the issue gives;
- that nothing in the row's own sandbox directory was damaged or left behind: device nodes
  (made with ``mknod``, never the machine's own ``/dev`` files) stay character devices, a FIFO
  stays a FIFO, a read-only file keeps its mode and content, a symbolic link keeps pointing
  where it did, the input file is unchanged, and no ``.*.tmp`` file remains.

Rows whose time is not the point run two at a time, up front; rows whose time is the point run
alone. The signal tests (SIGTERM and SIGINT during ``analyze --json PATH``) are at the end.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import queue
import shutil
import signal
import stat
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from helpers import PAPER_FILE, random_polygon

import graspregion as gr

#: The address-space limit every row runs under (KiB, as ``ulimit -v`` takes it).
MEMORY_LIMIT_KB = 1_500_000
#: Default wall-clock bound of a row (seconds).
BOUND = 5.0
#: Rows whose time is not the point run this many at a time.
WORKERS = 2
#: Lines on stderr that show a foreign failure or a wrong number leaking out.
FOREIGN = ("Traceback", "internal failure", "out of memory", "MemoryError", "RuntimeWarning", "overflow encountered")


# ------------------------------------------------------------------------------ input polygons
def _rng(seed: int) -> np.random.Generator:
    return np.random.default_rng(seed)


def _self_intersecting(vertices: np.ndarray) -> np.ndarray:
    """A star whose vertex 10 is moved across the object, so that its two edges cross many."""
    moved = vertices.copy()
    moved[10] = -0.5 * vertices[len(vertices) // 2]
    return moved


#: Polygons the combinatorial and large rows run on (name -> vertices), made on first use.
POLYGONS: dict[str, Callable[[], np.ndarray]] = {
    "convex8": lambda: random_polygon(_rng(8), 8, convex=True),
    "convex10": lambda: random_polygon(_rng(10), 10, convex=True),
    "star10": lambda: random_polygon(_rng(110), 10),
    "star12": lambda: random_polygon(_rng(112), 12),
    "convex12": lambda: random_polygon(_rng(12), 12, convex=True),
    "convex20": lambda: random_polygon(_rng(20), 20, convex=True),
    "convex30": lambda: random_polygon(_rng(30), 30, convex=True),
    "convex50": lambda: random_polygon(_rng(50), 50, convex=True),
    "convex150": lambda: random_polygon(_rng(150), 150, convex=True),
    "convex200": lambda: random_polygon(_rng(200), 200, convex=True),
    "big2000": lambda: random_polygon(_rng(0), 2000, angles="sorted", min_gap=0.0, radii=(0.9, 1.0)),
    "star40k": lambda: random_polygon(_rng(40), 40_000),
    "star100k": lambda: random_polygon(_rng(100), 100_000),
    "crossed100k": lambda: _self_intersecting(random_polygon(_rng(100), 100_000)),
    "paper-1e-81.5": lambda: np.array([[2, 7], [2, 2], [13, 2], [8, 7]], float) * 10**-81.5,
    "paper-1e80": lambda: np.array([[2, 7], [2, 2], [13, 2], [8, 7]], float) * 1e80,
    "paper-1e-150": lambda: np.array([[2, 7], [2, 2], [13, 2], [8, 7]], float) * 1e-150,
    "paper-1e154": lambda: np.array([[2, 7], [2, 2], [13, 2], [8, 7]], float) * 1e154,
    "paper-1e-200": lambda: np.array([[2, 7], [2, 2], [13, 2], [8, 7]], float) * 1e-200,
}


def _edge_lengths(vertices: np.ndarray) -> np.ndarray:
    return np.hypot(*(np.roll(vertices, -1, axis=0) - vertices).T)


def _every_edge_at_its_middle(name: str) -> tuple[str, ...]:
    """``--edges 0,...,d-1 --at`` each edge's midpoint: a finger on every edge of polygon ``name``."""
    lengths = _edge_lengths(POLYGONS[name]())
    edges = ",".join(str(i) for i in range(len(lengths)))
    return ("--edges", edges, "--at", ",".join(f"{length / 2:.17g}" for length in lengths))


# ------------------------------------------------------------------------------ rows
@dataclass(frozen=True)
class Row:
    """One command line and what must come of it.

    ``args`` may name ``{in}`` (the sandbox's copy of the paper's problem file), ``{sb}`` (the
    sandbox directory) and ``{inputs}`` (the directory of :data:`POLYGONS` files). ``expect`` is
    one of ``"ok"`` (exit 0, nothing on stderr but ``allowed`` lines), ``"bad"`` (exit 2, one
    line), ``"write"`` (exit 1, one line: the write failed on the way), ``"refuse-or-answer"``
    (exit 0, or exit 2 with one line containing every fragment) and ``"solver"`` (exit 0, or
    exit 1 with one line naming the solver and its status).
    """

    id: str
    args: tuple[str, ...]
    expect: str
    fragments: tuple[str, ...] = ()
    bound: float = BOUND
    writes: tuple[str, ...] = ()  # sandbox entries the row may create or change (its outputs)
    content: Any = None  # written to {sb}/problem.json first (str, bytes or JSON data)
    stdout_to: str | None = None  # sandbox node that receives the standard output
    allowed: tuple[str, ...] = ()  # stderr lines an "ok" row may print (prefixes)
    alone: bool = False  # its time is the point: run it by itself
    immutable_dir: bool = False  # make {sb}/locked, a directory even root cannot write in
    fifo_reader: bool = False  # a thread reads {sb}/fifo while the row runs
    script: bool = False  # run the installed ``graspregion`` script
    xfail: str | None = None
    check: Callable[[Result, Path], None] | None = None
    lp_solver: str | None = None  # an optional LP backend the row needs (skipped where it is not installed)


@dataclass
class Result:
    returncode: int | None
    stdout: str
    stderr: str
    seconds: float
    timed_out: bool = False
    read_from_fifo: bytes | None = None
    notes: dict[str, Any] = field(default_factory=dict)


def _paper(*args: str, command: str = "analyze") -> tuple[str, ...]:
    return (command, "{in}", *args)


AT_LA = ("--edges", "0,1,3", "--at", "2.016,6.192,1.3")


def _json_file(name: str) -> Callable[[Result, Path], None]:
    def check(result: Result, sandbox: Path) -> None:
        data = json.loads((sandbox / name).read_text())
        assert data["input"]["vertices"] == [[2, 7], [2, 2], [13, 2], [8, 7]]

    return check


def _fifo_got_json(result: Result, sandbox: Path) -> None:
    assert result.read_from_fifo is not None
    assert json.loads(result.read_from_fifo.decode())["input"]["fingers"] == 2


#: The paper's three-finger volumes (docs/cli.md), by edges.
PAPER_VOLUMES = {(0, 1, 2): 274.389, (0, 1, 3): 147.551, (0, 2, 3): 18.481, (1, 2, 3): 294.746}


def _paper_volumes_scaled_by(scale: float) -> Callable[[Result, Path], None]:
    """The JSON's volumes are the paper's times ``scale**3`` and its fill fractions the paper's."""

    def check(result: Result, sandbox: Path) -> None:
        data = json.loads((sandbox / "out.json").read_text())
        volumes = {tuple(c["edges"]): c["volume"] / scale**3 for c in data["candidates"]}
        assert volumes.keys() == PAPER_VOLUMES.keys()
        for edges, volume in volumes.items():
            assert abs(volume - PAPER_VOLUMES[edges]) <= 1e-3, (edges, volume)
            candidate = next(c for c in data["candidates"] if tuple(c["edges"]) == edges)
            assert abs(candidate["fill_fraction"] - PAPER_VOLUMES[edges] / (candidate["box_volume"] / scale**3)) <= 1e-5

    return check


def _finite_forces_printed(result: Result, sandbox: Path) -> None:
    # Forces of order 1e300 are finite: neither a force nor its magnitude may print as inf.
    assert "inf" not in result.stdout.replace("info", ""), result.stdout
    assert "minimum-norm forces (" in result.stdout


OUTPUTS = [
    # --json, --plot and stdout destinations (issue 11: "--json destroys what it points at").
    Row("json-to-null-device", _paper("--fingers", "2", "--json", "{sb}/null"), "ok"),
    Row("json-to-full-device", _paper("--fingers", "2", "--json", "{sb}/full"), "write", ("No space left on device",)),
    Row("json-to-fifo-without-reader", _paper("--fingers", "2", "--json", "{sb}/fifo"), "bad", ("fifo",)),
    Row(
        "json-to-fifo-with-reader",
        _paper("--fingers", "2", "--json", "{sb}/fifo"),
        "ok",
        fifo_reader=True,
        check=_fifo_got_json,
    ),
    Row("json-to-read-only-file", _paper("--fingers", "2", "--json", "{sb}/readonly.json"), "bad", ("read-only",)),
    Row(
        "json-through-symlink",
        _paper("--fingers", "2", "--json", "{sb}/link.json"),
        "ok",
        writes=("target.json",),
        check=_json_file("target.json"),
    ),
    Row(
        "json-over-existing-file-keeps-mode",
        _paper("--fingers", "2", "--json", "{sb}/private.json"),
        "ok",
        writes=("private.json",),
        check=lambda result, sandbox: _assert_mode(sandbox / "private.json", 0o600),
    ),
    Row("json-over-input-file", _paper("--fingers", "2", "--json", "{in}"), "bad", ("input file",)),
    Row(
        "json-over-input-file-plan", _paper("--fingers", "2", "--json", "{in}", command="plan"), "bad", ("input file",)
    ),
    Row("json-over-input-through-symlink", _paper("--fingers", "2", "--json", "{sb}/in-link.json"), "bad", ("input",)),
    Row("plot-over-input-file-check", _paper(*AT_LA, "--plot", "{in}", command="check"), "bad", ("input file",)),
    Row("json-to-proc-version", _paper("--fingers", "2", "--json", "/proc/version"), "bad", ("/proc/version",)),
    Row("json-name-too-long", _paper("--fingers", "2", "--json", "{sb}/" + "x" * 300 + ".json"), "bad", ("too long",)),
    Row(
        "json-to-missing-directory", _paper("--fingers", "2", "--json", "{sb}/no/out.json"), "bad", ("does not exist",)
    ),
    Row("json-to-a-directory", _paper("--fingers", "2", "--json", "{sb}"), "bad", ("directory",)),
    Row(
        "json-in-unwritable-directory",
        _paper("--fingers", "2", "--json", "{sb}/locked/out.json"),
        "bad",
        ("cannot write",),
        immutable_dir=True,
    ),
    Row("plot-dir-unwritable", ("demo", "--plot-dir", "{sb}/locked"), "bad", ("locked",), immutable_dir=True),
    Row("plot-to-null-device", _paper("--fingers", "2", "--plot", "{sb}/null"), "ok", bound=10.0),
    Row("plot-to-full-device", _paper(*AT_LA, "--plot", "{sb}/full", command="check"), "write", ("No space left",)),
    Row(
        "json-and-plot-on-one-path",
        _paper("--fingers", "2", "--json", "{sb}/out.png", "--plot", "{sb}/out.png"),
        "bad",
        ("the same file",),
    ),
    Row("plot-bad-extension", _paper("--fingers", "2", "--plot", "{sb}/x.nope"), "bad", ("x.nope",)),
    Row("stdout-full-analyze", _paper("--fingers", "2"), "write", ("No space left on device",), stdout_to="full"),
    Row(
        "stdout-full-json-dash", _paper("--fingers", "2", "--json", "-"), "write", ("No space left",), stdout_to="full"
    ),
    Row("stdout-full-plan", _paper("--fingers", "2", command="plan"), "write", ("No space left",), stdout_to="full"),
    Row("stdout-full-check", _paper(*AT_LA, command="check"), "write", ("No space left",), stdout_to="full"),
    Row("stdout-full-demo", ("demo",), "write", ("No space left on device",), stdout_to="full"),
    Row("stdout-full-script", _paper("--fingers", "2"), "write", ("No space left",), stdout_to="full", script=True),
]

READS = [
    # "Reads that never end": what is not a regular file is refused before it is read.
    Row("read-zero-device", ("analyze", "{sb}/zero", "--fingers", "2"), "bad", ("not a regular file",)),
    Row("read-urandom-device", ("analyze", "{sb}/urandom", "--fingers", "2"), "bad", ("not a regular file",)),
    Row("read-fifo-without-writer", ("analyze", "{sb}/fifo", "--fingers", "2"), "bad", ("FIFO",)),
    Row("read-symlink-to-zero-device", ("analyze", "{sb}/zero-link.json", "--fingers", "2"), "bad", ("regular file",)),
    Row("read-null-device-plan", ("plan", "{sb}/null", "--fingers", "2"), "bad", ("not a regular file",)),
    Row("read-sparse-65-mib", ("analyze", "{sb}/sparse.json", "--fingers", "2"), "bad", ("larger than 64 MiB",)),
]

MAGNITUDES = [
    # "Enormous magnitudes": solved in scaled units, or refused with a reason; never a wrong number.
    Row("check-wrench-1e8", _paper(*AT_LA, "--wrench", "1e8,0,0", command="check"), "ok"),
    Row(
        "check-wrench-1e300",
        _paper(*AT_LA, "--wrench", "1e300,0,0", command="check"),
        "ok",
        check=_finite_forces_printed,
    ),
    Row(
        "check-wrench-1e308-everywhere",
        _paper(*AT_LA, "--wrench", "1e308,1e308,1e308", command="check"),
        "refuse-or-answer",
        ("overflow",),
    ),
    Row(
        "check-min-normal-1e308",
        _paper(*AT_LA, "--min-normal", "1e308", command="check"),
        "refuse-or-answer",
        ("1e+308",),
    ),
    Row("plan-wrench-1e300", _paper("--fingers", "3", "--wrench", "1e300,0,0", command="plan"), "ok", bound=10.0),
    Row(
        "plan-wrench-1e308-everywhere",
        _paper("--fingers", "3", "--wrench", "1e308,1e308,1e308", command="plan"),
        "refuse-or-answer",
        ("overflow",),
        bound=10.0,
    ),
    Row(
        "plan-min-normal-1e308",
        _paper("--fingers", "3", "--min-normal", "1e308", command="plan"),
        "refuse-or-answer",
        ("overflow",),
        bound=10.0,
    ),
    # "Wrong volumes at extreme scales": 10^-81.5 was wrong by up to 68%, 1e76..1e150 raised QhullError.
    Row(
        "analyze-size-1e-81.5",
        ("analyze", "{inputs}/paper-1e-81.5.json", "--fingers", "3", "--json", "{sb}/out.json"),
        "ok",
        writes=("out.json",),
        check=_paper_volumes_scaled_by(10**-81.5),
    ),
    Row(
        "analyze-size-1e80",
        ("analyze", "{inputs}/paper-1e80.json", "--fingers", "3", "--json", "{sb}/out.json"),
        "ok",
        writes=("out.json",),
        check=_paper_volumes_scaled_by(1e80),
    ),
    Row(
        "analyze-size-1e-150", ("analyze", "{inputs}/paper-1e-150.json", "--fingers", "3"), "bad", ("1e-100", "1e+100")
    ),
    Row("analyze-size-1e154", ("analyze", "{inputs}/paper-1e154.json", "--fingers", "3"), "bad", ("1e-100", "1e+100")),
    Row(
        "analyze-size-1e-200",
        ("analyze", "{inputs}/paper-1e-200.json", "--fingers", "2"),
        "bad",
        ("outside the range",),
    ),
]

#: The one warning an answer may carry: a backend failed and another answered (SolverFallbackWarning).
FALLBACK = ("warning: LP solved by ",)
COUNT_AND_WAY_OUT = ("fewer",)  # a refusal gives the count and the way out ("use fewer fingers, ...")


def _on(name: str, command: str, *args: str) -> tuple[str, ...]:
    return (command, f"{{inputs}}/{name}.json", *args)


EXPLOSIONS = [
    # "Combinatorial explosions that are not refused": refused at once with the count and the way
    # out, or answered within seconds; under the memory limit never a MemoryError or a kill.
    Row(
        "check-20-fingers-20-gon",
        _on("convex20", "check", *_every_edge_at_its_middle("convex20")),
        "refuse-or-answer",
        COUNT_AND_WAY_OUT,
        allowed=FALLBACK,
        alone=True,
    ),
    Row(
        "check-50-fingers-50-gon",
        _on("convex50", "check", *_every_edge_at_its_middle("convex50")),
        "refuse-or-answer",
        COUNT_AND_WAY_OUT,
        allowed=FALLBACK,
        alone=True,
    ),
    Row(
        "check-200-fingers-200-gon",
        _on("convex200", "check", *_every_edge_at_its_middle("convex200")),
        "refuse-or-answer",
        COUNT_AND_WAY_OUT,
        allowed=FALLBACK,
        alone=True,
    ),
    Row(
        "analyze-19-fingers-20-gon",
        _on("convex20", "analyze", "--fingers", "19"),
        "refuse-or-answer",
        COUNT_AND_WAY_OUT,
        alone=True,
    ),
    Row(
        "analyze-30-fingers-30-gon",
        _on("convex30", "analyze", "--fingers", "30"),
        "refuse-or-answer",
        COUNT_AND_WAY_OUT,
        alone=True,
    ),
    Row(
        "analyze-8-fingers-random-10-gon",
        _on("star10", "analyze", "--fingers", "8"),
        "refuse-or-answer",
        COUNT_AND_WAY_OUT,
        alone=True,
    ),
    Row(
        "analyze-8-fingers-convex-10-gon",
        _on("convex10", "analyze", "--fingers", "8", "--json", "{sb}/out.json"),
        "refuse-or-answer",
        COUNT_AND_WAY_OUT,
        writes=("out.json",),
        alone=True,
    ),
    Row(
        "analyze-4-fingers-random-12-gon",
        _on("star12", "analyze", "--fingers", "4"),
        "refuse-or-answer",
        COUNT_AND_WAY_OUT,
        alone=True,
    ),
    Row(
        "plan-3-fingers-150-gon",
        _on("convex150", "plan", "--fingers", "3", "--top", "3"),
        "refuse-or-answer",
        COUNT_AND_WAY_OUT,
        bound=20.0,  # the issue: analyze takes 5 s here; 4x that on a loaded 2-core machine
        alone=True,
    ),
    Row(
        "plan-6-fingers-8-gon",
        _on("convex8", "plan", "--fingers", "6"),
        "refuse-or-answer",
        COUNT_AND_WAY_OUT,
        alone=True,
    ),
    Row(
        "plan-12-fingers-12-gon",
        _on("convex12", "plan", "--fingers", "12"),
        "refuse-or-answer",
        COUNT_AND_WAY_OUT,
        alone=True,
    ),
    Row(
        "analyze-4-fingers-2000-gon",
        _on("big2000", "analyze", "--fingers", "4"),
        "bad",
        ("C(2000, 4) = 664,668,499,500",),
        alone=True,
    ),
    # "Huge polygons": the simple-polygon check must be O(d log d), or the request refused at once.
    Row(
        "analyze-40k-vertex-star",
        _on("star40k", "analyze", "--fingers", "2"),
        "refuse-or-answer",
        ("C(40000, 2)",),
        alone=True,
    ),
    Row(
        "analyze-100k-vertex-star",
        _on("star100k", "analyze", "--fingers", "2"),
        "refuse-or-answer",
        ("C(100000, 2)",),
        bound=15.0,  # reading and checking 100,000 vertices; the case ran past 120 s
        alone=True,
    ),
    Row(
        "analyze-100k-vertex-self-intersecting",
        _on("crossed100k", "analyze", "--fingers", "2"),
        "bad",
        ("self-intersecting",),
        bound=15.0,
        alone=True,
    ),
]

SOLVERS = [
    # "--solver osqp on the default analyze fails with user_limit": solved, or one line naming it.
    Row(
        "analyze-lp-solver-osqp",
        _paper("--fingers", "3", "--lp-solver", "osqp", "--json", "{sb}/out.json"),
        "solver",
        ("osqp",),
        bound=15.0,
        writes=("out.json",),
    ),
    Row(
        "analyze-deprecated-solver-osqp",
        _paper("--fingers", "3", "--solver", "osqp"),
        "solver",
        ("osqp",),
        bound=15.0,
        allowed=("warning: --solver is deprecated",),
    ),
    Row("check-qp-solver-osqp", _paper(*AT_LA, "--qp-solver", "osqp", command="check"), "solver", ("osqp",)),
    Row(
        "analyze-lp-solver-proxqp",
        _paper("--fingers", "3", "--lp-solver", "proxqp", "--json", "{sb}/out.json"),
        "solver",
        ("proxqp",),
        bound=15.0,
        writes=("out.json",),
        lp_solver="proxqp",
    ),
]

# Round one (tests/test_cli.py and tests/test_io.py): bad files and bad arguments, exit 2.
ROUND_ONE_FILES = [
    ("{not json", ("not valid JSON",)),
    ("", ("is empty",)),
    ("[1, 2, 3]", ("JSON object",)),
    ({"mu": 0.5}, ("missing key 'vertices'",)),
    ({"vertices": "abc", "mu": 0.5}, ("list of [x, y] pairs",)),
    ({"vertices": [[0, 0], [1, 0], [0]], "mu": 0.5}, ("vertex 2 must be a list",)),
    ({"vertices": [[0, 0], [1, "x"], [0, 1]], "mu": 0.5}, ("must contain numbers",)),
    ({"vertices": [[0, 0], [1, True], [0, 1]], "mu": 0.5}, ("must contain numbers",)),
    ('{"vertices": [[0, 0], [1, NaN], [0, 1]], "mu": 0.5}', ("NaN is not allowed",)),
    ('{"vertices": [[0, 0], [1, 1e400], [0, 1]], "mu": 0.5}', ("too large",)),
    ({"vertices": [[0, 0], [1, 0], [0, 1]], "mu": -1}, ("'mu' must be >= 0",)),
    ({"vertices": [[0, 0], [1, 0], [0, 1]], "mu": "high"}, ("'mu' must contain numbers",)),
    ({"vertices": [[0, 0], [1, 0], [0, 1]], "Mu": 0.5}, ("unknown key 'Mu'",)),
    ({"vertices": [[0, 0], [1, 1], [1, 0], [0, 1]], "mu": 0.5}, ("self-intersecting",)),
    ({"vertices": [[0, 0], [1, 0]], "mu": 0.5}, ("at least 3 vertices",)),
    ({"vertices": [[0, 0], [1, 0], [0, 1]]}, ("no 'mu'",)),
    ("[" * 100000 + "]" * 100000, ("nested too deeply",)),
    ('{"vertices": [[0, 0], [1, 0], [0, ' + "9" * 5000 + "]]}", ("not valid JSON",)),
    ('{"vertices": [[0, 0], [1, 0], [0, Infinity]], "mu": 0.5}', ("Infinity is not allowed",)),
    ('{"vertices": [[0, 0], [1, 0], [0, -Infinity]], "mu": 0.5}', ("-Infinity is not allowed",)),
    ('{"vertices": [[0, 0], [1, 0], [0, 1e308]], "mu": 1e400}', ("too large",)),
    ('{"vertices": {"a": 1}, "mu": 0.5}', ("list of [x, y] pairs",)),
    ('{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": [0.5]}', ("'mu' must contain numbers",)),
    ('{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": "0.5"}', ("'mu' must contain numbers",)),
    ('{"vertices": [["0", 0], [1, 0], [0, 1]], "mu": 0.5}', ("must contain numbers",)),
    ('{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": null}', ("no 'mu'",)),
    ('"just a string"', ("JSON object",)),
    ("42", ("JSON object",)),
    ("null", ("JSON object",)),
    ('{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": 0.5} trailing', ("not valid JSON",)),
    ('{"a": ' * 50000 + "1" + "}" * 50000, ("nested too deeply",)),
    ("\ufeff" + '{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": 0.5}', ("not valid JSON",)),
    ('{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": 0.5, "name": 7}', ("'name' must be a string",)),
    (b"\xff\xfe\x00\x81garbage", ("not a UTF-8",)),
    # Round two: a repeated key is refused, as an unknown key is (the last value used to win).
    ('{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": 0.5, "mu": 5e7}', ("'mu' appears more than once",)),
    ('{"vertices": [[0, 0], [1, 0], [0, 1]], "vertices": [[0, 0], [2, 0], [0, 2]], "mu": 0.5}', ("more than once",)),
    ('{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": 0.5, "name": "a", "name": "a"}', ("more than once",)),
]

ROUND_ONE_ARGUMENTS = [
    (_paper("--fingers", "5"), ("fingers must be between 2 and the number of edges (4)",)),
    (_paper("--fingers", "1"), ("fingers must be between 2",)),
    (_paper("--fingers", "two"), ("invalid int value",)),
    (_paper(), ("--fingers",)),
    (_paper("--fingers", "2", "--mu", "-0.5"), ("mu must be >= 0",)),
    (_paper("--fingers", "2", "--mu", "nan"), ("finite",)),
    (_paper("--fingers", "2", "--lp-solver", "nosuch"), ("not installed",)),
    (_paper("--edges", "0,1,9", "--at", "1,1,1", command="check"), ("edge index 9 is out of range",)),
    (_paper("--edges", "0,1,3", "--at", "1,1,7", command="check"), ("outside edge 3",)),
    (_paper("--edges", "0,1,3", "--at", "1,1", command="check"), ("3 coordinates",)),
    (_paper("--edges", "0,1,3", "--at", "1,x,1", command="check"), ("comma-separated floats",)),
    (_paper("--edges", "0,0,3", "--at", "1,1,1", command="check"), ("different edge",)),
    (_paper("--edges", "0,1,3", "--at", "1,1,1", "--wrench", "0,1", command="check"), ("three numbers",)),
    (_paper("--edges", "a,b", "--at", "1,1", command="check"), ("comma-separated ints",)),
    (_paper(*AT_LA, "--qp-solver", "nosuch", command="check"), ("QP solver 'nosuch' is not installed",)),
    (_paper(*AT_LA, "--lp-solver", "nosuch", command="check"), ("LP solver 'nosuch' is not installed",)),
    (_paper(*AT_LA, "--wrench", "inf,0,0", command="check"), ("finite",)),
    (_paper(*AT_LA, "--min-normal", "-1", command="check"), ("min",)),
    (("bogus",), ("invalid choice",)),
    ((), ("choose a command",)),
    (_paper("--fingers", "1", command="plan"), ("fingers",)),
    (_paper("--fingers", "2", "--objective", "fastest", command="plan"), ("objective",)),
    (_paper("--fingers", "2", "--top", "0", command="plan"), ("top",)),
    (_paper("--fingers", "2", "--wrench", "0,1", command="plan"), ("wrench",)),
    (_paper("--fingers", "2", "--mu", "-1", command="plan"), ("mu",)),
    (_paper("--fingers", "2", "--lp-solver", "nosuch", command="plan"), ("not installed",)),
    (("analyze", "{sb}/nope.json", "--fingers", "2"), ("no such file",)),
    (("analyze", "{sb}", "--fingers", "2"), ("is a directory",)),
]

ROUND_ONE = [
    Row(f"file-{i:02d}", ("analyze", "{sb}/problem.json", "--fingers", "2"), "bad", fragments, content=content)
    for i, (content, fragments) in enumerate(ROUND_ONE_FILES)
] + [
    Row(f"argument-{i:02d}", args, "bad", fragments, script=i % 7 == 0)  # a few through the installed script
    for i, (args, fragments) in enumerate(ROUND_ONE_ARGUMENTS)
]

ROWS = OUTPUTS + READS + MAGNITUDES + EXPLOSIONS + SOLVERS + ROUND_ONE
assert len({row.id for row in ROWS}) == len(ROWS)


def _param(row: Row) -> Any:
    marks = [pytest.mark.xfail(strict=True, reason=row.xfail)] if row.xfail else []
    if row.lp_solver is not None and row.lp_solver not in gr.available_lp_solvers():
        marks.append(pytest.mark.skip(reason=f"{row.lp_solver} not installed (the test extra does not need it)"))
    return pytest.param(row, id=row.id, marks=marks)


# ------------------------------------------------------------------------------ sandboxes
def _assert_mode(path: Path, mode: int) -> None:
    assert stat.S_IMODE(path.stat().st_mode) == mode, oct(path.stat().st_mode)


def _make_sandbox(directory: Path, row: Row) -> None:
    """The row's own files: a copy of the paper's problem, device nodes, a FIFO, links and files."""
    directory.mkdir(parents=True)
    shutil.copyfile(PAPER_FILE, directory / "in.json")
    for name, minor in (("null", 3), ("zero", 5), ("full", 7), ("urandom", 9)):
        os.mknod(directory / name, stat.S_IFCHR | 0o666, os.makedev(1, minor))
    os.mkfifo(directory / "fifo")
    (directory / "readonly.json").write_text('{"old": true}\n')
    os.chmod(directory / "readonly.json", 0o444)
    (directory / "private.json").write_text('{"old": true}\n')
    os.chmod(directory / "private.json", 0o600)
    (directory / "target.json").write_text('{"old": true}\n')
    os.symlink("target.json", directory / "link.json")
    os.symlink("in.json", directory / "in-link.json")
    os.symlink("zero", directory / "zero-link.json")
    with (directory / "sparse.json").open("wb") as stream:
        stream.seek(65 * 1024 * 1024)
        stream.write(b"\n")
    if row.content is not None:
        content = row.content
        if isinstance(content, str):
            (directory / "problem.json").write_text(content, encoding="utf-8")
        elif isinstance(content, bytes):
            (directory / "problem.json").write_bytes(content)
        else:
            (directory / "problem.json").write_text(json.dumps(content))
    if row.immutable_dir:
        (directory / "locked").mkdir()
        # Root writes anywhere a mode allows nothing; an immutable directory it cannot write in.
        done = subprocess.run(["chattr", "+i", str(directory / "locked")], capture_output=True, timeout=30)
        if done.returncode != 0:
            pytest.skip(f"chattr +i is not supported here: {done.stderr.decode().strip()}")


def _release_sandbox(directory: Path) -> None:
    locked = directory / "locked"
    if locked.exists():
        subprocess.run(["chattr", "-i", str(locked)], capture_output=True, timeout=30)


def _snapshot(directory: Path) -> dict[str, tuple[Any, ...]]:
    """What each entry is: its kind and what identifies it (device number, link target, mode and content)."""
    entries: dict[str, tuple[Any, ...]] = {}
    for path in sorted(directory.rglob("*")):
        info = path.lstat()
        name = str(path.relative_to(directory))
        if stat.S_ISLNK(info.st_mode):
            entries[name] = ("symlink", os.readlink(path))
        elif stat.S_ISCHR(info.st_mode):
            entries[name] = ("character device", info.st_rdev, stat.S_IMODE(info.st_mode))
        elif stat.S_ISFIFO(info.st_mode):
            entries[name] = ("fifo", stat.S_IMODE(info.st_mode))
        elif stat.S_ISDIR(info.st_mode):
            entries[name] = ("directory", stat.S_IMODE(info.st_mode))
        elif info.st_size > 1024 * 1024:  # the sparse file: its size says enough
            entries[name] = ("file", stat.S_IMODE(info.st_mode), info.st_size)
        else:
            digest = hashlib.sha256(path.read_bytes()).hexdigest()
            entries[name] = ("file", stat.S_IMODE(info.st_mode), digest)
    return entries


def _assert_nothing_damaged(before: dict[str, Any], after: dict[str, Any], row: Row) -> None:
    leftovers = [name for name in after if Path(name).name.startswith(".") and name.endswith(".tmp")]
    assert not leftovers, f"temporary files left behind: {leftovers}"
    for name, was in before.items():
        if name in row.writes:
            assert name in after and after[name][0] == was[0], f"{name} was {was}, is now {after.get(name)}"
            continue
        assert after.get(name) == was, f"{name} was {was}, is now {after.get(name)}"
    new = sorted(set(after) - set(before) - set(row.writes))
    assert not new, f"left behind: {new}"


# ------------------------------------------------------------------------------ running
#: A process that has imported graspregion once and forks a fresh child for each row: the child
#: sets the memory limit, points its standard streams where the row says and runs
#: ``python -m graspregion`` exactly (``runpy``, as ``-m`` does), so exit codes, stderr and the
#: final flush are those of a real run, while the clock measures the row and not the interpreter's
#: start-up (seconds on a loaded machine, and not what the issue is about).
FORK_SERVER = r"""
import json, os, resource, runpy, sys
import graspregion.cli

requests, replies = os.fdopen(0, "r"), os.fdopen(os.dup(1), "w")
for line in requests:
    request = json.loads(line)
    replies.flush()
    pid = os.fork()
    if pid == 0:
        requests.close()
        replies.close()
        limit = request["memory_limit"]
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        streams = [os.open(os.devnull, os.O_RDONLY),
                   os.open(request["stdout"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600),
                   os.open(request["stderr"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)]
        for target, fd in enumerate(streams):
            os.dup2(fd, target)
            os.close(fd)
        sys.argv = [graspregion.cli.__file__, *request["argv"]]
        runpy.run_module("graspregion", run_name="__main__", alter_sys=True)
        sys.exit(0)
    replies.write(json.dumps({"pid": pid}) + "\n")
    replies.flush()
    _, status, usage = os.wait4(pid, 0)
    code = os.waitstatus_to_exitcode(status)
    replies.write(json.dumps({"returncode": code, "cpu": usage.ru_utime + usage.ru_stime}) + "\n")
    replies.flush()
"""


class ForkServer:
    """One :data:`FORK_SERVER` process; :meth:`run` runs one command line in a fresh fork of it."""

    def __init__(self) -> None:
        self.process = subprocess.Popen(
            [sys.executable, "-c", FORK_SERVER], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
        )
        self.lock = threading.Lock()

    def run(self, args: list[str], stdout: Path, stderr: Path, timeout: float) -> tuple[int | None, float]:
        """The exit code (None when killed after ``timeout`` s) and the wall-clock seconds."""
        assert self.process.stdin is not None and self.process.stdout is not None
        with self.lock:
            request = {
                "argv": args,
                "stdout": str(stdout),
                "stderr": str(stderr),
                "memory_limit": MEMORY_LIMIT_KB * 1024,
            }
            self.process.stdin.write(json.dumps(request) + "\n")
            self.process.stdin.flush()
            pid = json.loads(self.process.stdout.readline())["pid"]
            started = time.perf_counter()
            timer = threading.Timer(timeout, lambda: os.kill(pid, signal.SIGKILL))
            timer.start()
            try:
                reply = json.loads(self.process.stdout.readline())
            finally:
                timer.cancel()
            seconds = time.perf_counter() - started
            killed = reply["returncode"] == -signal.SIGKILL and seconds >= timeout
            return (None if killed else reply["returncode"]), seconds

    def close(self) -> None:
        assert self.process.stdin is not None
        self.process.stdin.close()
        self.process.wait(timeout=30)


def _arguments(row: Row, sandbox: Path, inputs: Path) -> list[str]:
    args = [arg.replace("{in}", str(sandbox / "in.json")).replace("{sb}", str(sandbox)) for arg in row.args]
    return [arg.replace("{inputs}", str(inputs)) for arg in args]


def _command(row: Row, sandbox: Path, inputs: Path) -> list[str]:
    """The installed ``graspregion`` script, under the memory limit (for ``script`` rows)."""
    script = shutil.which("graspregion")
    if script is None:
        pytest.skip("the graspregion console script is not on PATH")
    # The limit applies to the command alone: bash sets it, then becomes the command.
    return ["bash", "-c", f'ulimit -v {MEMORY_LIMIT_KB}; exec "$0" "$@"', script, *_arguments(row, sandbox, inputs)]


@contextlib.contextmanager
def _reading(fifo: Path, result_box: dict[str, bytes]) -> Iterator[None]:
    """A reader of ``fifo`` for as long as the block runs (released at the end whatever happened)."""

    def read() -> None:
        with open(fifo, "rb") as stream:  # blocks until a writer opens it
            result_box["data"] = stream.read()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    time.sleep(0.05)  # the reader is waiting in open(): a writer may now open the FIFO
    try:
        yield
    finally:
        if reader.is_alive():
            with contextlib.suppress(OSError):  # no writer came: open one ourselves to release it
                os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
        reader.join(timeout=10)


#: Start-up allowance of a ``script`` row, which runs as a whole new process (seconds).
SCRIPT_STARTUP = 20.0


def _run(
    row: Row, sandbox: Path, inputs: Path, server: ForkServer, streams: Path
) -> tuple[Result, dict[str, Any], dict[str, Any]]:
    """Run the row (a fork of ``server``, or the installed script), its streams captured in ``streams``."""
    before = _snapshot(sandbox)
    box: dict[str, bytes] = {}
    streams.mkdir(parents=True, exist_ok=True)
    out = sandbox / row.stdout_to if row.stdout_to else streams / "stdout"
    err = streams / "stderr"
    timeout = row.bound + (1.0 if row.xfail else 10.0)  # a known hang costs its bound, not more
    with _reading(sandbox / "fifo", box) if row.fifo_reader else contextlib.nullcontext():
        if row.script:
            bound = row.bound + SCRIPT_STARTUP
            started = time.perf_counter()
            with out.open("wb") as stdout, err.open("wb") as stderr:
                try:
                    code: int | None = subprocess.run(
                        _command(row, sandbox, inputs), stdout=stdout, stderr=stderr, timeout=timeout + SCRIPT_STARTUP
                    ).returncode
                except subprocess.TimeoutExpired:
                    code = None
            seconds = max(0.0, time.perf_counter() - started - (bound - row.bound))
        else:
            code, seconds = server.run(_arguments(row, sandbox, inputs), out, err, timeout)
    result = Result(
        code,
        "" if row.stdout_to else out.read_text(errors="replace"),
        err.read_text(errors="replace"),
        seconds,
        timed_out=code is None,
    )
    result.read_from_fifo = box.get("data")
    after = _snapshot(sandbox)
    return result, before, after


def _assert_row(row: Row, result: Result, before: dict[str, Any], after: dict[str, Any], sandbox: Path) -> None:
    where = f"{row.id}: exit {result.returncode} after {result.seconds:.1f} s; stderr: {result.stderr.strip()[:600]!r}"
    assert not result.timed_out, f"ran past {row.bound:g} s: {where}"
    code = result.returncode
    assert code is not None and code >= 0 and code not in (137, 139), f"crashed: {where}"
    lines = result.stderr.strip().splitlines()
    for marker in FOREIGN:
        assert marker not in result.stderr, f"{marker!r} on stderr: {where}"
    if row.expect == "ok":
        assert code == 0, where
        unexpected = [line for line in lines if not line.startswith(row.allowed or ("\0",))]
        assert not unexpected, where
    elif row.expect in ("bad", "write"):
        assert code == (2 if row.expect == "bad" else 1), where
        assert len(lines) == 1 and lines[0].startswith("error: "), where
        if row.expect == "write":
            assert lines[0].startswith("error: cannot write "), where
        for fragment in row.fragments:
            assert fragment in lines[0], f"{fragment!r} not in the message: {where}"
    elif row.expect == "refuse-or-answer":
        assert code in (0, 2), where
        if code == 2:
            assert len(lines) == 1 and lines[0].startswith("error: "), where
            for fragment in row.fragments:
                assert fragment in lines[0], f"{fragment!r} not in the refusal: {where}"
        else:
            unexpected = [line for line in lines if not line.startswith(row.allowed or ("\0",))]
            assert not unexpected, where
    elif row.expect == "solver":
        errors = [line for line in lines if not line.startswith(row.allowed or ("\0",))]
        assert code in (0, 1), where
        if code == 1:
            assert len(errors) == 1 and errors[0].startswith("error: solver "), where
            assert all(fragment in errors[0] for fragment in row.fragments) and "status" in errors[0], where
        else:
            assert not errors, where
    else:  # pragma: no cover
        raise AssertionError(f"unknown expectation {row.expect!r}")
    assert result.seconds <= row.bound, f"took {result.seconds:.1f} s, more than {row.bound:g} s: {where}"
    _assert_nothing_damaged(before, after, row)
    if row.check is not None:
        row.check(result, sandbox)


@pytest.fixture(scope="module")
def inputs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The polygon files of :data:`POLYGONS`, written once."""
    directory = tmp_path_factory.mktemp("hostile-inputs")
    for name, make in POLYGONS.items():
        (directory / f"{name}.json").write_text(json.dumps({"vertices": make().tolist(), "mu": 0.5}))
    return directory


@pytest.fixture(scope="module")
def servers() -> Iterator[queue.Queue[ForkServer]]:
    """:data:`WORKERS` fork servers, each used by one row at a time."""
    pool: queue.Queue[ForkServer] = queue.Queue()
    started = [ForkServer() for _ in range(WORKERS)]
    for server in started:
        pool.put(server)
    yield pool
    for server in started:
        server.close()


def _run_in_sandbox(row: Row, base: Path, inputs: Path, servers: queue.Queue[ForkServer]) -> Any:
    sandbox = base / row.id
    server = servers.get()
    try:
        _make_sandbox(sandbox, row)
        return _run(row, sandbox, inputs, server, base / f"{row.id}.streams"), sandbox
    finally:
        servers.put(server)
        _release_sandbox(sandbox)


@pytest.fixture(scope="module")
def pooled(
    request: pytest.FixtureRequest,
    tmp_path_factory: pytest.TempPathFactory,
    inputs: Path,
    servers: queue.Queue[ForkServer],
) -> dict[str, Any]:
    """The selected rows whose time is not the point, run :data:`WORKERS` at a time before their tests look."""
    base = tmp_path_factory.mktemp("hostile-pool")
    selected = {
        item.callspec.params["row"].id
        for item in request.session.items
        if hasattr(item, "callspec") and isinstance(item.callspec.params.get("row"), Row)
    }
    rows = [row for row in ROWS if not row.alone and row.id in selected]
    outcomes: dict[str, Any] = {}

    def run(row: Row) -> None:
        try:
            outcomes[row.id] = _run_in_sandbox(row, base, inputs, servers)
        except BaseException as exn:  # a skip (no chattr, no script) or a failure: the row's test says so
            outcomes[row.id] = exn

    with ThreadPoolExecutor(max_workers=WORKERS) as pool:
        list(pool.map(run, rows))
    return outcomes


@pytest.mark.parametrize("row", [_param(row) for row in ROWS])
def test_hostile_command_line(
    row: Row, pooled: dict[str, Any], inputs: Path, tmp_path: Path, servers: queue.Queue[ForkServer]
) -> None:
    outcome = _run_in_sandbox(row, tmp_path, inputs, servers) if row.alone else pooled[row.id]
    if isinstance(outcome, BaseException):
        raise outcome
    (result, before, after), where = outcome
    _assert_row(row, result, before, after, where)


# ------------------------------------------------------------------------------ signals
def _long_analysis(tmp_path: Path) -> tuple[Path, Path]:
    """A problem whose analysis takes several seconds (3000 edges, 2 fingers), and an existing output."""
    problem = tmp_path / "long.json"
    vertices = random_polygon(_rng(0), 3000, angles="sorted", min_gap=0.0, radii=(0.9, 1.0))
    problem.write_text(json.dumps({"vertices": vertices.tolist(), "mu": 0.5}))
    out = tmp_path / "result.json"
    out.write_text('{"old": true}\n')
    return problem, out


def _start(problem: Path, out: Path, *extra: str) -> subprocess.Popen[str]:
    command = [
        sys.executable,
        "-m",
        "graspregion",
        "analyze",
        str(problem),
        "--fingers",
        "2",
        *extra,
        "--json",
        str(out),
    ]
    return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


@pytest.mark.parametrize(
    ("signum", "code", "message"), [(signal.SIGTERM, 143, "terminated"), (signal.SIGINT, 130, "interrupted")]
)
def test_a_signal_during_the_analysis_leaves_the_output_alone(tmp_path, signum, code, message):
    """SIGTERM (exit 143) and SIGINT (exit 130) in the middle of ``analyze --json PATH``."""
    problem, out = _long_analysis(tmp_path)
    process = _start(problem, out, "--limit", "100000", "--pieces")  # minutes; without pieces about 3 s
    time.sleep(3.0)  # past start-up and reading, into screening and regions
    assert process.poll() is None, "the analysis ended before the signal: pick a longer problem"
    process.send_signal(signum)
    started = time.perf_counter()
    _, stderr = process.communicate(timeout=30)
    assert time.perf_counter() - started < BOUND, "the signal was not acted on promptly"
    assert process.returncode == code, stderr
    assert stderr.strip().splitlines() == [f"error: {message}"]
    assert out.read_text() == '{"old": true}\n'  # the existing output is untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long.json", "result.json"]  # no .result.json.*.tmp


def test_sigterm_while_the_temporary_file_exists_removes_it(tmp_path):
    """SIGTERM in the very window where ``.PATH.*.tmp`` exists (the process is frozen there by SIGSTOP).

    The window lasts milliseconds, so the test polls for the temporary file, stops the process as
    soon as it sees one, and only then sends SIGTERM and lets it go on. Up to three tries.
    """
    problem = tmp_path / "problem.json"
    vertices = random_polygon(_rng(1), 1000, angles="sorted", min_gap=0.0, radii=(0.9, 1.0))
    problem.write_text(json.dumps({"vertices": vertices.tolist(), "mu": 0.5}))
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    out = out_dir / "result.json"
    for _ in range(3):
        out.write_text('{"old": true}\n')
        process = _start(problem, out, "--limit", "3000")
        caught: list[str] = []
        terminated = False
        while process.poll() is None:
            names = os.listdir(out_dir)
            if any(name.endswith(".tmp") for name in names):
                process.send_signal(signal.SIGSTOP)
                caught = os.listdir(out_dir)
                process.send_signal(signal.SIGTERM)
                process.send_signal(signal.SIGCONT)
                terminated = True
                break
        _, stderr = process.communicate(timeout=60)
        assert os.listdir(out_dir) == ["result.json"], stderr  # never a temporary file left behind
        if not any(name.endswith(".tmp") for name in caught):
            # The window was missed (the run ended, or renamed before SIGSTOP took hold): try again.
            assert process.returncode == (143 if terminated else 0), stderr
            continue
        assert process.returncode == 143 and stderr.strip().splitlines() == ["error: terminated"], stderr
        text = out.read_text()
        # Stopped before the rename: the old file; after it: the whole new one. Never a part.
        assert text == '{"old": true}\n' or json.loads(text)["input"]["fingers"] == 2
        return
    pytest.skip("the temporary file's window was never caught in three runs")
