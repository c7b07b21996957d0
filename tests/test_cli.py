"""The command line (graspregion/cli.py), run as a subprocess exactly as a user would."""

import json
import re
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from helpers import PAPER_FILE, assert_exit_2, assert_real_png, random_polygon
from helpers import run_cli as run

import graspregion as gr


def assert_bad_input(result, fragment):
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ")
    assert fragment in lines[0]
    assert "Traceback" not in result.stderr
    assert result.stdout == ""


@pytest.fixture
def write(tmp_path):
    def _write(text, name="problem.json"):
        path = tmp_path / name
        path.write_text(text if isinstance(text, str) else json.dumps(text))
        return path

    return _write


def test_example_file_is_the_papers_object():
    from graspregion.paper import PAPER_MU, PAPER_VERTICES

    data = json.loads(PAPER_FILE.read_text())
    assert data["vertices"] == [list(v) for v in PAPER_VERTICES]
    assert data["mu"] == PAPER_MU


def test_analyze_prints_the_candidates_table():
    result = run("analyze", PAPER_FILE, "--fingers", "2")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert "3 of 6 edge combinations pass force screening" in result.stdout
    row = next(line for line in lines if line.strip().startswith("1,3"))
    assert row.split() == ["1,3", "2", "26.875", "66", "40.72%"]
    assert "rejected: 0,1 0,3 2,3" in result.stdout


def test_analyze_json_pieces_to_stdout_has_the_full_result():
    result = run("analyze", PAPER_FILE, "--fingers", "3", "--json", "-", "--pieces")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["input"]["fingers"] == 3 and data["input"]["mu"] == 0.5
    assert data["input"]["vertices"] == [[2, 7], [2, 2], [13, 2], [8, 7]]
    assert data["rejected"] == []
    candidate = next(c for c in data["candidates"] if c["edges"] == [0, 1, 3])
    assert np.array(candidate["span_vectors"]).shape == (6, 4)
    assert np.array(candidate["hyperplanes"]["A"]).shape == (3, 4)
    assert candidate["volume"] == pytest.approx(147.55104166666666, rel=1e-9)
    pieces = {p["label"]: p for p in candidate["pieces"]}
    assert len(pieces["V_34^2"]["vertices"]) == 8
    assert np.array(pieces["V_34^1"]["vertices"]).shape == (4, 3)
    assert data["polygon"]["edges"][2]["length"] == pytest.approx(5 * np.sqrt(2))


def test_analyze_json_to_a_file(tmp_path):
    out = tmp_path / "result.json"
    result = run("analyze", PAPER_FILE, "--fingers", "2", "--mu", "0.3", "--json", out)
    assert result.returncode == 0, result.stderr
    data = json.loads(out.read_text())
    assert data["input"]["mu"] == 0.3
    assert [c["edges"] for c in data["candidates"]] == [[1, 3]]  # 2 x atan(0.3) < 45 degrees
    assert list(tmp_path.iterdir()) == [out]  # no temporary file left behind


def test_check_graspable_placement():
    result = run("check", PAPER_FILE, "--edges", "0,1,3", "--at", "2.015625,6.19166666667,1.3")
    assert result.returncode == 0, result.stderr
    assert "graspable: yes (4 force-cone generators)" in result.stdout
    printed = float(result.stdout.split("sum of |f|^2 = ")[1].split()[0])
    polygon = gr.Polygon(json.loads(PAPER_FILE.read_text())["vertices"])
    forces = gr.min_norm_forces(polygon, (0, 1, 3), [2.015625, 6.19166666667, 1.3], 0.5)
    assert printed == pytest.approx(float(np.sum(forces**2)), rel=1e-5)


def test_check_ungraspable_placement_and_wrench():
    result = run("check", PAPER_FILE, "--edges", "0,1,3", "--at", "1,8,5")
    assert result.returncode == 0, result.stderr
    assert "graspable: no" in result.stdout
    assert "minimum-norm forces: none" in result.stdout
    # Not graspable without a load, but the object's weight (100 at the centroid, x = 6.3725)
    # can rest on a bottom finger right under the centroid.
    result = run(
        "check",
        PAPER_FILE,
        "--edges",
        "0,1,3",
        "--at",
        "1,4.3725,5",
        "--wrench",
        "0,-100,-637.25",
        "--min-normal",
        "0.1",
    )
    assert result.returncode == 0, result.stderr
    assert "graspable: no" in result.stdout
    assert "minimum-norm forces (normal force >= 0.1, wrench (0, -100, -637.25))" in result.stdout


def test_console_script_is_installed():
    script = shutil.which("graspregion")
    if script is None:
        pytest.skip("graspregion console script not on PATH")
    result = subprocess.run([script, "--version"], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0 and result.stdout.startswith("graspregion ")


BAD_FILES = [
    ("{not json", "not valid JSON"),
    ("", "is empty"),
    ("[1, 2, 3]", "JSON object"),
    ({"mu": 0.5}, "missing key 'vertices'"),
    ({"vertices": "abc", "mu": 0.5}, "list of [x, y] pairs"),
    ({"vertices": [[0, 0], [1, 0], [0]], "mu": 0.5}, "vertex 2 must be a list"),
    ({"vertices": [[0, 0], [1, "x"], [0, 1]], "mu": 0.5}, "must contain numbers"),
    ({"vertices": [[0, 0], [1, True], [0, 1]], "mu": 0.5}, "must contain numbers"),
    ('{"vertices": [[0, 0], [1, NaN], [0, 1]], "mu": 0.5}', "NaN is not allowed"),
    ('{"vertices": [[0, 0], [1, 1e400], [0, 1]], "mu": 0.5}', "too large"),
    ({"vertices": [[0, 0], [1, 0], [0, 1]], "mu": -1}, "'mu' must be >= 0"),
    ({"vertices": [[0, 0], [1, 0], [0, 1]], "mu": "high"}, "'mu' must contain numbers"),
    ({"vertices": [[0, 0], [1, 0], [0, 1]], "Mu": 0.5}, "unknown key 'Mu'"),
    ({"vertices": [[0, 0], [1, 1], [1, 0], [0, 1]], "mu": 0.5}, "self-intersecting"),
    ({"vertices": [[0, 0], [1, 0]], "mu": 0.5}, "at least 3 vertices"),
    ({"vertices": [[0, 0], [1, 0], [0, 1]]}, "no 'mu'"),
    ("[" * 100000 + "]" * 100000, "nested too deeply"),
]


@pytest.mark.parametrize(("content", "fragment"), BAD_FILES)
def test_bad_files_exit_2_with_one_line(write, content, fragment):
    path = write(content)
    assert_bad_input(run("analyze", path, "--fingers", "2"), fragment)


def test_missing_file_and_directory(tmp_path):
    assert_bad_input(run("analyze", tmp_path / "nope.json", "--fingers", "2"), "no such file")
    assert_bad_input(run("analyze", tmp_path, "--fingers", "2"), "is a directory")


def test_binary_file(write, tmp_path):
    path = tmp_path / "binary.json"
    path.write_bytes(b"\xff\xfe\x00\x81garbage")
    assert_bad_input(run("analyze", path, "--fingers", "2"), "not a UTF-8")


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["analyze", PAPER_FILE, "--fingers", "5"], "fingers must be between 2 and the number of edges (4)"),
        (["analyze", PAPER_FILE, "--fingers", "1"], "fingers must be between 2"),
        (["analyze", PAPER_FILE, "--fingers", "two"], "invalid int value"),
        (["analyze", PAPER_FILE], "--fingers"),
        (["analyze", PAPER_FILE, "--fingers", "2", "--mu", "-0.5"], "mu must be >= 0"),
        (["analyze", PAPER_FILE, "--fingers", "2", "--mu", "nan"], "finite"),
        (["analyze", PAPER_FILE, "--fingers", "2", "--lp-solver", "nosuch"], "not installed"),
        (["check", PAPER_FILE, "--edges", "0,1,9", "--at", "1,1,1"], "edge index 9 is out of range"),
        (["check", PAPER_FILE, "--edges", "0,1,3", "--at", "1,1,7"], "outside edge 3"),
        (["check", PAPER_FILE, "--edges", "0,1,3", "--at", "1,1"], "3 coordinates"),
        (["check", PAPER_FILE, "--edges", "0,1,3", "--at", "1,x,1"], "comma-separated floats"),
        (["check", PAPER_FILE, "--edges", "0,0,3", "--at", "1,1,1"], "different edge"),
        (["check", PAPER_FILE, "--edges", "0,1,3", "--at", "1,1,1", "--wrench", "0,1"], "three numbers"),
        (["check", PAPER_FILE, "--edges", "a,b", "--at", "1,1"], "comma-separated ints"),
        (["bogus"], "invalid choice"),
        ([], "choose a command"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(args, fragment):
    assert_bad_input(run(*args), fragment)


def test_json_to_missing_directory(tmp_path):
    assert_bad_input(
        run("analyze", PAPER_FILE, "--fingers", "2", "--json", tmp_path / "no" / "out.json"), "does not exist"
    )


def test_analyze_closure_reports_force_closure_volumes():
    result = run("analyze", PAPER_FILE, "--fingers", "2", "--mu", "0.5", "--closure")
    assert result.returncode == 0, result.stderr
    assert "force closure" in result.stdout
    assert "yes, volume 26.875" in result.stdout  # the (1, 3) band: 66 - 2 * 19.5625
    data = json.loads(run("analyze", PAPER_FILE, "--fingers", "2", "--mu", "0.5", "--closure", "--json", "-").stdout)
    volumes = {tuple(c["edges"]): c["force_closure_volume"] for c in data["candidates"]}
    assert volumes[(1, 3)] == pytest.approx(26.875, rel=1e-9)
    frictionless = run("analyze", PAPER_FILE, "--fingers", "3", "--mu", "0", "--closure").stdout
    assert frictionless.count(" no\n") == 3


def test_plan_prints_the_best_placements_and_boxes():
    result = run("plan", PAPER_FILE, "--fingers", "2", "--mu", "0.5")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].startswith("3 of 3 candidates considered; best 3 by region volume (without a load")
    assert "1.41421" in result.stdout  # the unit-normal squeeze of the opposed edges 1 and 3
    # The 2.5 x 2.5 square in the band 3.5 <= l_1 + l_3 <= 8.5 (where it slides along is not unique).
    row = next(line for line in lines if line.split()[0] == "1,3")
    intervals = [tuple(map(float, pair.split(","))) for pair in re.findall(r"\[([^]]+)\]", row)]
    assert [round(high - low, 1) for low, high in intervals] == [2.5, 2.5]


def test_plan_json_matches_the_python_api(tmp_path):
    out = tmp_path / "plan.json"
    result = run(
        "plan", PAPER_FILE, "--fingers", "3", "--mu", "0.5", "--objective", "epsilon-l1", "--closure",
        "--top", "2", "--json", out,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    data = json.loads(out.read_text())
    assert len(data["plans"]) == 2
    polygon = gr.Polygon(json.loads(PAPER_FILE.read_text())["vertices"])
    analysis = gr.analyze(polygon, 3, 0.5)
    values = []
    for plan in data["plans"]:
        candidate = analysis.candidate(tuple(plan["edges"]))
        quality = gr.grasp_quality(polygon, candidate.edges, plan["placement"], 0.5)[0]
        assert plan["value"] == pytest.approx(quality, rel=1e-9)
        box = plan["independent_region"]
        assert candidate.force_closure(np.array([box["lower"], box["upper"]])).all()
        values.append(plan["value"])
    assert values == sorted(values, reverse=True)


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["plan", PAPER_FILE, "--fingers", "1"], "fingers"),
        (["plan", PAPER_FILE, "--fingers", "2", "--objective", "fastest"], "objective"),
        (["plan", PAPER_FILE, "--fingers", "2", "--top", "0"], "top"),
        (["plan", PAPER_FILE, "--fingers", "2", "--wrench", "0,1"], "wrench"),
        (["plan", PAPER_FILE, "--fingers", "2", "--mu", "-1"], "mu"),
    ],
)
def test_plan_bad_arguments_exit_2(args, fragment):
    assert_bad_input(run(*args), fragment)


# ------------------------------------------------------------------------------ large requests, interruption, failures


def big_polygon(d, seed=0):
    return random_polygon(np.random.default_rng(seed), d, angles="sorted", min_gap=0.0, radii=(0.9, 1.0))


def test_astronomical_request_from_the_command_line(tmp_path):
    path = tmp_path / "big.json"
    path.write_text(json.dumps({"vertices": big_polygon(2000).tolist(), "mu": 0.5}))
    assert_exit_2(run("analyze", path, "--fingers", "4"), "C(2000, 4) = 664,668,499,500")


def test_command_line_lists_a_bounded_number_of_candidates(tmp_path):
    path = tmp_path / "many.json"
    path.write_text(json.dumps({"vertices": big_polygon(60).tolist(), "mu": 0.5}))
    result = run("analyze", path, "--fingers", "2", "--limit", "5", "--json", tmp_path / "out.json")
    assert result.returncode == 0, result.stderr
    assert "showing 5 of" in result.stdout and "more" in result.stdout
    data = json.loads((tmp_path / "out.json").read_text())
    assert data["truncated"] is True and len(data["candidates"]) == 5 and len(data["rejected"]) == 5
    assert data["candidate_count"] + data["rejected_count"] == 60 * 59 // 2


def test_ctrl_c_exits_cleanly_and_leaves_no_partial_file(tmp_path):
    path = tmp_path / "long.json"
    path.write_text(json.dumps({"vertices": big_polygon(3000).tolist(), "mu": 0.5}))
    out = tmp_path / "result.json"
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "graspregion",
            "analyze",
            str(path),
            "--fingers",
            "2",
            "--limit",
            "100000",
            "--pieces",  # minutes of work: without pieces the run now ends in about 5 s
            "--json",
            str(out),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(6)  # past start-up and screening, into the regions
    assert process.poll() is None, process.communicate()
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    assert stderr.strip() == "error: interrupted"
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [path]  # no temporary file either


def test_cli_reports_solver_failures_with_exit_1(tmp_path):
    """A pinned solver that fails is an internal failure: exit 1, one line naming it.

    (The pieces in the JSON are reduced by LP when an LP solver is named; ProxQP fails there.)
    """
    out = tmp_path / "out.json"
    result = run("analyze", PAPER_FILE, "--fingers", "3", "--lp-solver", "proxqp", "--json", out, "--pieces")
    if "proxqp" not in gr.available_lp_solvers():
        pytest.skip("proxqp not installed")
    assert result.returncode == 1, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: solver 'proxqp' failed with status")


# ------------------------------------------------------------------------------ figures


def test_cli_plots(tmp_path):
    paper_file = PAPER_FILE
    for args, name in (
        (["analyze", paper_file, "--fingers", "2"], "analyze.png"),
        (["check", paper_file, "--edges", "0,1,3", "--at", "2,6,1.3"], "check.png"),
        (["check", paper_file, "--edges", "0,1,3", "--at", "1,8,5"], "check_not.png"),
    ):
        target = tmp_path / name
        result = subprocess.run(
            [sys.executable, "-m", "graspregion", *map(str, args), "--plot", str(target)],
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert result.returncode == 0, result.stderr
        assert_real_png(target)
    svg = tmp_path / "analyze.svg"
    result = subprocess.run(
        [sys.executable, "-m", "graspregion", "analyze", str(paper_file), "--fingers", "2", "--plot", str(svg)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0 and svg.read_text().lstrip().startswith("<?xml")
    bad = subprocess.run(
        [
            sys.executable,
            "-m",
            "graspregion",
            "analyze",
            str(paper_file),
            "--fingers",
            "2",
            "--plot",
            str(tmp_path / "x.nope"),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert bad.returncode == 2 and bad.stderr.startswith("error: ")
    assert not list(tmp_path.glob(".*tmp"))


# ------------------------------------------------------------------------------ solver options
def test_analyze_lp_solver():
    pinned = run("analyze", PAPER_FILE, "--fingers", "3", "--lp-solver", "highs", "--json", "-")
    assert pinned.returncode == 0 and pinned.stderr == "", pinned.stderr
    data = json.loads(pinned.stdout)
    assert data["input"]["solver"] == "highs"
    default = json.loads(run("analyze", PAPER_FILE, "--fingers", "3", "--json", "-").stdout)
    for ours, theirs in zip(data["candidates"], default["candidates"], strict=True):
        assert ours["edges"] == theirs["edges"] and ours["volume"] == pytest.approx(theirs["volume"], rel=1e-9)


def test_check_qp_and_lp_solvers():
    at = ("--edges", "0,1,3", "--at", "2.015625,6.19166666667,1.3")
    default = run("check", PAPER_FILE, *at)
    pinned = run("check", PAPER_FILE, *at, "--qp-solver", "highs", "--lp-solver", "highs")
    assert pinned.returncode == 0 and pinned.stderr == "", pinned.stderr
    assert pinned.stdout == default.stdout
    bad = run("check", PAPER_FILE, *at, "--qp-solver", "nosuch")
    assert bad.returncode == 2 and bad.stderr.splitlines() == [bad.stderr.strip()]
    assert bad.stderr.startswith("error: QP solver 'nosuch' is not installed")


def test_check_refuses_a_bad_qp_solver_before_printing_anything():
    at = ("--edges", "0,1,3", "--at", "2.015625,6.19166666667,1.3")
    assert_bad_input(run("check", PAPER_FILE, *at, "--qp-solver", "nosuch"), "QP solver 'nosuch' is not installed")


def test_check_refuses_a_bad_lp_solver():
    at = ("--edges", "0,1,3", "--at", "2.015625,6.19166666667,1.3")
    assert_bad_input(run("check", PAPER_FILE, *at, "--lp-solver", "nosuch"), "LP solver 'nosuch' is not installed")


def test_plan_qp_and_lp_solvers():
    default = run("plan", PAPER_FILE, "--fingers", "2", "--json", "-")
    pinned = run("plan", PAPER_FILE, "--fingers", "2", "--qp-solver", "highs", "--lp-solver", "highs", "--json", "-")
    assert pinned.returncode == 0, pinned.stderr
    ours, theirs = json.loads(pinned.stdout)["plans"], json.loads(default.stdout)["plans"]
    assert [p["edges"] for p in ours] == [p["edges"] for p in theirs]
    for a, b in zip(ours, theirs, strict=True):
        assert a["value"] == pytest.approx(b["value"], rel=1e-7)
    assert_bad_input(run("plan", PAPER_FILE, "--fingers", "2", "--lp-solver", "nosuch"), "not installed")


# ------------------------------------------------------------------------------ deprecated options
def test_deprecated_solver_option_of_analyze():
    old = run("analyze", PAPER_FILE, "--fingers", "2", "--solver", "highs")
    new = run("analyze", PAPER_FILE, "--fingers", "2", "--lp-solver", "highs")
    assert old.returncode == new.returncode == 0, old.stderr
    assert old.stderr.splitlines() == ["warning: --solver is deprecated; use --lp-solver"]
    assert old.stdout == new.stdout


def test_deprecated_solver_option_warns_before_the_error():
    # It used to be one line, the error; the deprecated option now prints a one-line warning first.
    result = run("analyze", PAPER_FILE, "--fingers", "2", "--solver", "nosuch")
    assert result.returncode == 2 and result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 2 and "Traceback" not in result.stderr
    assert lines[0] == "warning: --solver is deprecated; use --lp-solver"
    assert lines[1].startswith("error: ") and "not installed" in lines[1]


def test_deprecated_solver_option_of_check_is_the_qp_solver():
    at = ("--edges", "0,1,3", "--at", "2.015625,6.19166666667,1.3")
    old = run("check", PAPER_FILE, *at, "--solver", "highs")
    new = run("check", PAPER_FILE, *at, "--qp-solver", "highs")
    assert old.returncode == new.returncode == 0, old.stderr
    assert old.stderr.splitlines() == ["warning: --solver is deprecated; use --qp-solver"]
    assert old.stdout == new.stdout
    bad = run("check", PAPER_FILE, *at, "--solver", "nosuch")
    assert bad.returncode == 2
    assert bad.stderr.splitlines()[0] == "warning: --solver is deprecated; use --qp-solver"
    assert "QP solver 'nosuch' is not installed" in bad.stderr.splitlines()[1]


# ------------------------------------------------------------------ whole objects on the command line
@pytest.fixture(scope="module")
def star_file(tmp_path_factory):
    """A random nonconvex 14-gon (3 fingers: a few hundred candidates, about half with a region)."""
    path = tmp_path_factory.mktemp("star") / "star.json"
    vertices = random_polygon(np.random.default_rng(21), 14, convex=False)
    path.write_text(json.dumps({"vertices": np.asarray(vertices).tolist(), "mu": 0.4}))
    return path


def _star_analysis(star_file, fingers=3):
    data = json.loads(star_file.read_text())
    return gr.analyze(gr.Polygon(data["vertices"]), fingers, data["mu"])


def _table_rows(stdout):
    """(edges, volume) of each row of the analyze report's table."""
    rows = []
    for line in stdout.splitlines():
        parts = line.split()
        if len(parts) >= 5 and re.fullmatch(r"\d+(,\d+)+", parts[0]):
            rows.append((tuple(int(e) for e in parts[0].split(",")), float(parts[2])))
    return rows


def test_analyze_lists_the_largest_regions_first_and_says_so(star_file):
    result = run("analyze", star_file, "--fingers", "3", "--limit", "all")
    assert result.returncode == 0, result.stderr
    assert "candidates by region volume:" in result.stdout
    rows = _table_rows(result.stdout)
    analysis = _star_analysis(star_file)
    assert len(rows) == len(analysis.candidates)
    volumes = [volume for _, volume in rows]
    assert volumes == sorted(volumes, reverse=True)
    # Each printed volume is the per-candidate region's volume (to the 6 digits printed).
    for edges, volume in rows[:10]:
        assert volume == pytest.approx(analysis.candidate(edges).region.volume, rel=1e-5)
    by_edges = _table_rows(run("analyze", star_file, "--fingers", "3", "--limit", "all", "--sort", "edges").stdout)
    assert [edges for edges, _ in by_edges] == sorted(edges for edges, _ in rows)


def test_analyze_nonempty_and_sort_by_fill(star_file):
    result = run(
        "analyze", star_file, "--fingers", "3", "--nonempty", "--sort", "fill", "--json", "-", "--limit", "all"
    )
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    analysis = _star_analysis(star_file)
    expected = sorted((c for c in analysis.candidates if c.region.volume > 0), key=lambda c: -c.region.fill_fraction)
    assert [c["edges"] for c in data["candidates"]][:5] == [list(c.edges) for c in expected[:5]]
    assert data["matching_count"] == len(expected) < data["candidate_count"] == len(analysis.candidates)
    assert all(c["volume"] > 0 for c in data["candidates"])
    fills = [c["fill_fraction"] for c in data["candidates"]]
    assert fills == sorted(fills, reverse=True)
    assert data["sort"] == "fill" and data["nonempty"] is True and data["truncated"] is False


def test_analyze_json_is_a_summary_unless_pieces_are_asked_for(star_file, tmp_path):
    summary, full = tmp_path / "summary.json", tmp_path / "full.json"
    assert run("analyze", star_file, "--fingers", "3", "--json", summary, "--limit", "all").returncode == 0
    assert run("analyze", star_file, "--fingers", "3", "--json", full, "--pieces", "--limit", "all").returncode == 0
    short, long = json.loads(summary.read_text()), json.loads(full.read_text())
    assert set(short["candidates"][0]) == {"edges", "J", "volume", "box_volume", "fill_fraction"}
    assert {"span_vectors", "hyperplanes", "pieces"} <= set(long["candidates"][0])
    assert summary.stat().st_size * 5 < full.stat().st_size
    analysis = _star_analysis(star_file)
    for entry in long["candidates"][:8]:
        region = analysis.candidate(entry["edges"]).region
        assert entry["volume"] == pytest.approx(region.volume, rel=1e-9, abs=1e-12)
        assert sum(len(p["vertices"]) for p in entry["pieces"]) == sum(len(p.vertices) for p in region.pieces)
    assert [c["edges"] for c in short["candidates"]] == [c["edges"] for c in long["candidates"]]


def test_analyze_jsonl_streams_every_candidate_with_its_pieces(star_file, tmp_path):
    out = tmp_path / "all.jsonl"
    result = run("analyze", star_file, "--fingers", "3", "--limit", "all", "--jsonl", out, "--sort", "edges")
    assert result.returncode == 0, result.stderr
    lines = out.read_text().splitlines()
    analysis = _star_analysis(star_file)
    assert len(lines) == len(analysis.candidates)
    records = [json.loads(line) for line in lines]
    assert [r["edges"] for r in records] == [list(c.edges) for c in analysis.candidates]
    for record in records[::17]:
        candidate = analysis.candidate(record["edges"])
        assert record["J"] == candidate.span_vectors.shape[1]
        assert record["volume"] == pytest.approx(candidate.region.volume, rel=1e-9, abs=1e-12)
        assert len(record["pieces"]) == len(candidate.region.pieces)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["all.jsonl"]
    limited = run("analyze", star_file, "--fingers", "3", "--limit", "3", "--jsonl", "-", "--quiet")
    assert [json.loads(line)["volume"] for line in limited.stdout.splitlines()] == sorted(
        (r["volume"] for r in records), reverse=True
    )[:3]


def test_analyze_says_when_the_json_is_truncated(star_file):
    data = json.loads(run("analyze", star_file, "--fingers", "3", "--limit", "4", "--json", "-").stdout)
    assert data["truncated"] is True and data["listed_count"] == 4 == len(data["candidates"])
    assert data["candidate_count"] == len(_star_analysis(star_file).candidates) > 4


def test_analyze_quiet_prints_nothing_and_pipes_get_no_progress_bar(star_file, tmp_path):
    quiet = run("analyze", star_file, "--fingers", "3", "--quiet", "--json", tmp_path / "q.json")
    assert quiet.returncode == 0 and quiet.stdout == "" and quiet.stderr == ""
    assert json.loads((tmp_path / "q.json").read_text())["candidate_count"] > 0
    piped = run("analyze", star_file, "--fingers", "3")
    assert piped.returncode == 0 and piped.stderr == ""


def _run_with_terminal_stderr(*args):
    """Run the command line with stderr on a pseudo-terminal; returns (code, stdout, what the terminal got)."""
    import os
    import pty

    leader, follower = pty.openpty()
    try:
        process = subprocess.Popen(
            [sys.executable, "-m", "graspregion", *map(str, args)], stdout=subprocess.PIPE, stderr=follower, text=True
        )
        os.close(follower)
        chunks = []
        while True:
            try:
                chunk = os.read(leader, 4096)
            except OSError:  # the terminal closed
                break
            if not chunk:
                break
            chunks.append(chunk)
        stdout = process.stdout.read()
        code = process.wait(timeout=120)
    finally:
        os.close(leader)
    return code, stdout, b"".join(chunks).decode(errors="replace")


def test_analyze_shows_a_progress_bar_on_a_terminal(star_file):
    code, stdout, terminal = _run_with_terminal_stderr("analyze", star_file, "--fingers", "3")
    assert code == 0 and "pass force screening" in stdout
    assert "regions" in terminal and "candidates" in terminal
    code, _, terminal = _run_with_terminal_stderr("analyze", star_file, "--fingers", "3", "--quiet")
    assert code == 0 and terminal == ""


def test_analyze_plot_draws_the_best_candidates(star_file, tmp_path):
    out = tmp_path / "best.png"
    result = run("analyze", star_file, "--fingers", "3", "--plot", out, "--limit", "2")
    assert result.returncode == 0, result.stderr
    assert_real_png(out)


def test_analyze_refuses_colliding_outputs(star_file, tmp_path):
    same = tmp_path / "same.json"
    assert_bad_input(run("analyze", star_file, "--fingers", "3", "--json", same, "--jsonl", same), "are the same file")
    assert_bad_input(run("analyze", star_file, "--fingers", "3", "--json", "-", "--jsonl", "-"), "stdout")
    assert_bad_input(run("analyze", star_file, "--fingers", "3", "--pieces"), "--pieces")
    assert_bad_input(run("analyze", star_file, "--fingers", "3", "--limit", "none"), "positive integer")
    assert not same.exists()


def _weight_wrench_by_hand(vertices, weight):
    """The weight (0, -W) at the area centroid (shoelace formula), torque about the origin."""
    x, y = np.asarray(vertices, dtype=float).T
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = cross.sum() / 2
    cx = ((x + xn) * cross).sum() / (6 * area)
    return [0.0, -weight, float(cx * -weight)]


def test_check_gravity_is_the_weight_at_the_centroid():
    vertices = json.loads(PAPER_FILE.read_text())["vertices"]
    wrench = _weight_wrench_by_hand(vertices, 100.0)
    at = ("--edges", "0,1,3", "--at", "1,4.3725,5", "--min-normal", "0.1")
    by_gravity = run("check", PAPER_FILE, *at, "--gravity", "100")
    by_hand = run("check", PAPER_FILE, *at, "--wrench", ",".join(repr(w) for w in wrench))
    assert by_gravity.returncode == by_hand.returncode == 0, by_gravity.stderr
    forces = [line for line in by_gravity.stdout.splitlines() if line.strip().startswith("f")]
    assert forces and forces == [line for line in by_hand.stdout.splitlines() if line.strip().startswith("f")]
    assert_bad_input(run("check", PAPER_FILE, *at, "--gravity", "-1"), "--gravity")
    assert_bad_input(run("check", PAPER_FILE, *at, "--gravity", "1,2,3"), "--gravity")


def test_plan_explains_its_ranking_and_ranks_by_force_under_gravity(star_file):
    unloaded = json.loads(run("plan", star_file, "--fingers", "3", "--top", "4", "--json", "-").stdout)
    assert unloaded["ranked_by"] == "volume" and "sqrt(n)" in unloaded["ranking_reason"]
    volumes = [plan["volume"] for plan in unloaded["plans"]]
    analysis = _star_analysis(star_file)
    assert volumes == pytest.approx(sorted(analysis.volumes(), reverse=True)[:4], rel=1e-9)
    loaded = json.loads(run("plan", star_file, "--fingers", "3", "--top", "4", "--gravity", "2", "--json", "-").stdout)
    assert loaded["ranked_by"] == "objective" and loaded["considered_count"] == len(analysis.candidates)
    values = [plan["value"] for plan in loaded["plans"]]
    assert values == sorted(values)
    polygon = analysis.polygon
    wrench = _weight_wrench_by_hand(polygon.vertices, 2.0)
    assert loaded["input"]["wrench"] == pytest.approx(wrench, rel=1e-12, abs=1e-12)
    for plan in loaded["plans"]:
        # The printed forces hold the object against its weight (checked by hand here).
        edges, l, forces = plan["edges"], np.array(plan["placement"]), np.array(plan["forces"])
        points = polygon.contact_points(edges, l)
        assert forces.sum(axis=0) + wrench[:2] == pytest.approx([0, 0], abs=1e-6)
        torque = np.sum(points[:, 0] * forces[:, 1] - points[:, 1] * forces[:, 0]) + wrench[2]
        assert torque == pytest.approx(0, abs=1e-6)
        assert np.linalg.norm(forces) == pytest.approx(plan["value"], rel=1e-9)
    # The best plan is the best of all candidates (each solved alone).
    best = min(
        (gr.optimal_placement(c, gravity=2.0).value for c in analysis.candidates if _has_placement(c, 2.0)),
        default=None,
    )
    assert values[0] == pytest.approx(best, rel=1e-7)
    capped = json.loads(
        run("plan", star_file, "--fingers", "3", "--gravity", "2", "--max-candidates", "5", "--json", "-").stdout
    )
    assert capped["considered_count"] == 5


def _has_placement(candidate, gravity):
    try:
        gr.optimal_placement(candidate, gravity=gravity)
    except gr.NotGraspable:
        return False
    return True


def test_a_ctrl_c_landing_in_a_finalizer_still_interrupts():
    """Python drops an exception raised in ``__del__`` ("Exception ignored", and the program
    carries on): a Ctrl-C landing while Dask's futures are collected was lost. The command line's
    hook delivers it again; without the hook (the control) it is lost."""
    program = """
import sys, time
from graspregion.cli import _redeliver_interrupts_from_finalizers
if sys.argv[1] == "hook":
    _redeliver_interrupts_from_finalizers()
class Finalized:
    def __del__(self):
        raise KeyboardInterrupt
try:
    Finalized()
    for _ in range(200):
        time.sleep(0.01)
    print("not interrupted")
except KeyboardInterrupt:
    print("interrupted")
"""
    runs = {
        mode: subprocess.run([sys.executable, "-c", program, mode], capture_output=True, text=True, timeout=120)
        for mode in ("hook", "control")
    }
    assert runs["hook"].stdout.strip() == "interrupted" and "Exception ignored" not in runs["hook"].stderr
    assert runs["control"].stdout.strip() == "not interrupted" and "Exception ignored" in runs["control"].stderr
