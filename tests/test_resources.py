"""Inputs and resources: hostile files, huge polygons and requests, solver failures, Ctrl-C."""

import json
import resource
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import graspregion as gr
from graspregion import solvers

ROOT = Path(__file__).resolve().parents[1]


def run_cli(*args, **kwargs):
    return subprocess.run(
        [sys.executable, "-m", "graspregion", *map(str, args)], capture_output=True, text=True, timeout=300, **kwargs
    )


def assert_exit_2(result, fragment):
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and fragment in lines[0], result.stderr
    assert "Traceback" not in result.stderr


# ------------------------------------------------------------------------------ hostile input
HOSTILE = [
    ('{"vertices": [[0, 0], [1, 0], [0, ' + "9" * 5000 + "]]}", "not a valid problem file"),
    ('{"vertices": [[0, 0], [1, 0], [0, Infinity]], "mu": 0.5}', "Infinity is not allowed"),
    ('{"vertices": [[0, 0], [1, 0], [0, -Infinity]], "mu": 0.5}', "-Infinity is not allowed"),
    ('{"vertices": [[0, 0], [1, 0], [0, 1e308]], "mu": 1e400}', "too large"),
    ('{"vertices": {"a": 1}, "mu": 0.5}', "list of [x, y] pairs"),
    ('{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": [0.5]}', "'mu' must contain numbers"),
    ('{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": "0.5"}', "'mu' must contain numbers"),
    ('{"vertices": [["0", 0], [1, 0], [0, 1]], "mu": 0.5}', "must contain numbers"),
    ('{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": null}', "no 'mu'"),
    ('"just a string"', "JSON object"),
    ("42", "JSON object"),
    ("null", "JSON object"),
    ('{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": 0.5} trailing', "not valid JSON"),
    ('{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": 0.5, "mu": 5e7}', "above 1e+06"),
    ('{"a": ' * 50000 + "1" + "}" * 50000, "nested too deeply"),
    ("\ufeff" + '{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": 0.5}', "not valid JSON"),
    ('{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": 0.5, "name": 7}', "'name' must be a string"),
]


@pytest.mark.parametrize(("text", "fragment"), HOSTILE)
def test_hostile_files_exit_2(tmp_path, text, fragment):
    path = tmp_path / "hostile.json"
    path.write_text(text, encoding="utf-8")
    assert_exit_2(run_cli("analyze", path, "--fingers", "2"), fragment)


def test_oversized_file_is_refused_without_reading_it(tmp_path):
    path = tmp_path / "big.json"
    with path.open("wb") as stream:
        stream.seek(65 * 1024 * 1024)
        stream.write(b"\n")
    assert_exit_2(run_cli("analyze", path, "--fingers", "2"), "larger than 64 MiB")


def test_unreadable_file(tmp_path, monkeypatch):
    """Root can read anything, so the permission error is simulated in-process."""
    from graspregion.io import load_problem

    path = tmp_path / "secret.json"
    path.write_text("{}")

    def denied(self, *args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(Path, "read_text", denied)
    with pytest.raises(gr.InvalidInput, match="cannot read .*Permission denied"):
        load_problem(path)


# ------------------------------------------------------------------------------ scale
def big_polygon(d, seed=0):
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, d))
    radii = rng.uniform(0.9, 1.0, d)
    return np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])


def test_ten_thousand_vertices_two_fingers_in_bounded_memory(tmp_path):
    """Screening C(10000, 2) ~ 5e7 combinations: seconds, and a few hundred MB at most, because
    combinations are screened in blocks and stored as a small integer array."""
    path = tmp_path / "big.npy"
    np.save(path, big_polygon(10_000))
    code = f"""
import resource, time, numpy as np, graspregion as gr
polygon = gr.Polygon(np.load({str(path)!r}))
start = time.perf_counter()
analysis = gr.analyze(polygon, 2, 0.5)
seconds = time.perf_counter() - start
candidate = analysis.candidates[len(analysis.candidates) // 2]
volume = candidate.region.volume
print(len(analysis.candidates), len(analysis.rejected), seconds, volume, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    candidates, rejected, seconds, volume, peak_kb = result.stdout.split()
    assert int(candidates) + int(rejected) == 10_000 * 9_999 // 2
    assert int(candidates) > 1_000_000
    assert float(volume) >= 0
    assert int(peak_kb) < 1_500_000  # well under the memory a list of millions of tuples would need
    assert float(seconds) < 120


def test_astronomical_requests_are_refused_up_front():
    polygon = gr.Polygon(big_polygon(10_000))
    start = time.perf_counter()
    with pytest.raises(gr.RequestTooLarge) as info:
        gr.analyze(polygon, 4, 0.5)
    assert time.perf_counter() - start < 2
    message = str(info.value)
    assert "C(10000, 4) = 416,416,712,497,500" in message and "fewer fingers" in message
    assert isinstance(info.value, gr.InvalidInput)
    with pytest.raises(gr.RequestTooLarge, match="limit of 2,000,000 for method 'lp'"):
        gr.screen(polygon, 2, 0.5, method="lp")
    small = gr.Polygon(big_polygon(30))
    with pytest.raises(gr.RequestTooLarge):
        gr.screen(small, 3, 0.5, max_combinations=100)
    assert len(gr.screen(small, 3, 0.5, max_combinations=10_000)) > 0


def test_astronomical_request_from_the_command_line(tmp_path):
    path = tmp_path / "big.json"
    path.write_text(json.dumps({"vertices": big_polygon(2000).tolist(), "mu": 0.5}))
    assert_exit_2(run_cli("analyze", path, "--fingers", "4"), "C(2000, 4) = 664,668,499,500")


def test_command_line_lists_a_bounded_number_of_candidates(tmp_path):
    path = tmp_path / "many.json"
    path.write_text(json.dumps({"vertices": big_polygon(60).tolist(), "mu": 0.5}))
    result = run_cli("analyze", path, "--fingers", "2", "--limit", "5", "--json", tmp_path / "out.json")
    assert result.returncode == 0, result.stderr
    assert "showing the first 5 of" in result.stdout and "more" in result.stdout
    data = json.loads((tmp_path / "out.json").read_text())
    assert data["truncated"] is True and len(data["candidates"]) == 5 and len(data["rejected"]) == 5
    assert data["candidate_count"] + data["rejected_count"] == 60 * 59 // 2


# ------------------------------------------------------------------------------ interruption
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


# ------------------------------------------------------------------------------ solver statuses
@pytest.mark.parametrize(
    ("raw", "status"),
    [
        ("Solved", "optimal"),
        ("AlmostSolved", "inaccurate"),
        ("PrimalInfeasible", "infeasible"),
        ("DualInfeasible", "unbounded"),
        ("MaxIterations", "failed"),
        ("InsufficientProgress", "failed"),
        ("solved inaccurate", "inaccurate"),
        ("primal infeasible", "infeasible"),
        ("Status.PIQP_SOLVED", "optimal"),
        ("QPSolverOutput.PROXQP_PRIMAL_INFEASIBLE", "infeasible"),
        ("optimal", "optimal"),
        ("exitFlag 10 inaccurate", "inaccurate"),
        ("not found", "failed"),
        ("something new", "failed"),
    ],
)
def test_backend_statuses_map_onto_shared_ones(raw, status):
    assert solvers.shared_status(raw) == status


def broken(name, status):
    def fail(*args, **kwargs):
        raise gr.SolverError(name, status, "made to fail by the test")

    return fail


def test_unpinned_lp_falls_back_and_records_it(paper, monkeypatch):
    original = solvers._solve_lp_with

    def flaky(name, *args):
        if name == "clarabel":
            raise gr.SolverError("clarabel", "optimal_inaccurate", "made to fail by the test")
        return original(name, *args)

    monkeypatch.setattr(solvers, "_solve_lp_with", flaky)
    before = len(solvers.fallback_log())
    with pytest.warns(gr.SolverFallbackWarning, match="solved by highs after clarabel"):
        solution = solvers.solve_lp(np.ones(2), -np.eye(2), -np.ones(2))
    assert solution.solver == "highs" and solution.fallbacks == (("clarabel", "optimal_inaccurate"),)
    assert solution.objective == pytest.approx(2.0)
    assert len(solvers.fallback_log()) == min(before + 1, 1000)
    assert solvers.fallback_log()[-1].used == "highs"
    with pytest.raises(gr.SolverError) as info:  # pinned: no fallback
        solvers.solve_lp(np.ones(2), -np.eye(2), -np.ones(2), solver="clarabel")
    assert info.value.solver == "clarabel" and info.value.status == "optimal_inaccurate"


def test_unpinned_qp_falls_back_pinned_qp_raises(paper, monkeypatch):
    original = solvers.solve_qp

    def flaky(*args, solver=None):
        if solver == "clarabel":
            return solvers.QPSolution(
                x=None, status="inaccurate", raw_status="AlmostSolved", solver="clarabel", solve_time=0.0
            )
        return original(*args, solver=solver)

    import graspregion.forces as forces

    monkeypatch.setattr(forces, "solve_qp", flaky)
    l_a = [2.015625, 6.19166666667, 1.3]
    with pytest.warns(gr.SolverFallbackWarning, match="solved by highs after clarabel"):
        fallback = gr.min_norm_forces(paper, (0, 1, 3), l_a, 0.5)
    monkeypatch.setattr(forces, "solve_qp", original)
    np.testing.assert_allclose(fallback, gr.min_norm_forces(paper, (0, 1, 3), l_a, 0.5), atol=1e-9)
    monkeypatch.setattr(forces, "solve_qp", flaky)
    with pytest.raises(gr.SolverError) as info:
        gr.min_norm_forces(paper, (0, 1, 3), l_a, 0.5, solver="clarabel")
    assert info.value.solver == "clarabel" and "AlmostSolved" in str(info.value)
    # Infeasible stays NotGraspable, whatever the backend says.
    with pytest.raises(gr.NotGraspable):
        gr.min_norm_forces(paper, (0, 1, 3), [1.0, 8.0, 5.0], 0.5)


def test_every_backend_failing_is_one_solver_error(monkeypatch):
    monkeypatch.setattr(solvers, "_solve_lp_with", lambda name, *args: broken(name, "failed")())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(gr.SolverError, match="every fallback failed too") as info:
            solvers.solve_lp(np.ones(1), -np.eye(1), -np.ones(1))
    message = str(info.value)
    assert all(name in message for name in ("clarabel", "highs"))


def test_cli_reports_solver_failures_with_exit_1(tmp_path):
    """A pinned solver that fails is an internal failure: exit 1, one line naming it."""
    path = ROOT / "examples" / "paper_quadrilateral.json"
    result = run_cli("analyze", path, "--fingers", "3", "--solver", "proxqp")
    if "proxqp" not in gr.available_lp_solvers():
        pytest.skip("proxqp not installed")
    assert result.returncode == 1, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: solver 'proxqp' failed with status")


def test_resource_module_is_available():
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss > 0
