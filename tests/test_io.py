"""Problem files in, results out (graspregion/io.py): hostile files are refused with one clear line,
results are written atomically with ordinary permissions."""

import json
import os
import stat
from pathlib import Path

import numpy as np
import pytest
from helpers import PAPER_FILE, assert_exit_2, run_cli

import graspregion as gr
from graspregion.io import Problem, analysis_to_dict, load_problem, write_atomically, write_json

HOSTILE = [
    ('{"vertices": [[0, 0], [1, 0], [0, ' + "9" * 5000 + "]]}", "not valid JSON"),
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
    ('{"vertices": [[0, 0], [1, 0], [0, 1]], "mu": 0.5, "mu": 5e7}', "key 'mu' appears more than once"),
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
    path = tmp_path / "secret.json"
    path.write_text("{}")

    def denied(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr("builtins.open", denied)
    with pytest.raises(gr.InvalidInput, match="cannot read .*Permission denied"):
        load_problem(path)


def test_output_files_get_ordinary_permissions(tmp_path):
    out = tmp_path / "result.json"
    assert run_cli("analyze", PAPER_FILE, "--fingers", "2", "--json", out).returncode == 0
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~umask


def test_a_problem_file_is_read_and_checked(tmp_path):
    problem = load_problem(PAPER_FILE)
    assert isinstance(problem, Problem) and problem.mu == 0.5
    assert problem.vertices == [[2.0, 7.0], [2.0, 2.0], [13.0, 2.0], [8.0, 7.0]]
    path = tmp_path / "named.json"
    path.write_text(json.dumps({"vertices": [[0, 0], [1, 0], [0, 1]], "name": "triangle"}))
    assert load_problem(path) == Problem(vertices=[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], mu=None, name="triangle")
    with pytest.raises(gr.InvalidInput, match="no such file"):
        load_problem(tmp_path / "missing.json")


def test_analysis_to_dict(paper):
    analysis = gr.analyze(paper, 3, 0.5, lp_solver="highs")
    data = analysis_to_dict(analysis, lp_solver="highs", closure=True, pieces=True)
    assert data["input"]["solver"] == "highs" and data["input"]["fingers"] == 3
    assert data["candidate_count"] == 4 and data["rejected_count"] == 0 and data["truncated"] is False
    candidate = next(c for c in data["candidates"] if c["edges"] == [0, 1, 3])
    region = analysis.candidate((0, 1, 3)).region
    np.testing.assert_array_equal(candidate["hyperplanes"]["A"], region.moment_A)
    np.testing.assert_array_equal(candidate["hyperplanes"]["b"], region.moment_b)
    assert candidate["force_closure_volume"] == pytest.approx(region.volume)
    for piece, drawn in zip(region.pieces, candidate["pieces"], strict=True):
        assert drawn["label"] == piece.label and drawn["dimension"] == piece.dim
        np.testing.assert_array_equal(drawn["A"], piece.A_ub)  # the reduced rows
        np.testing.assert_array_equal(drawn["b"], piece.b_ub)
    json.dumps(data, allow_nan=False)
    short = analysis_to_dict(analysis, limit=1)
    assert short["truncated"] is True and len(short["candidates"]) == 1 and short["input"]["solver"] is None


def test_deprecated_solver_keyword(paper):
    analysis = gr.analyze(paper, 2, 0.5)
    with pytest.warns(gr.GraspRegionDeprecationWarning):
        old = analysis_to_dict(analysis, solver="highs")
    assert old == analysis_to_dict(analysis, lp_solver="highs")


def test_writing_is_atomic_and_leaves_the_umask_alone(tmp_path, monkeypatch):
    def no_umask(*args):
        raise AssertionError("io must not change the process-wide umask")

    monkeypatch.setattr(os, "umask", no_umask)
    target = tmp_path / "out.json"
    write_json({"a": [1, 2]}, target)
    write_atomically(tmp_path / "raw.bin", b"\x00\x01")
    assert json.loads(target.read_text()) == {"a": [1, 2]} and (tmp_path / "raw.bin").read_bytes() == b"\x00\x01"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json", "raw.bin"]  # no temporary file left
    with pytest.raises(ValueError):
        write_json({"a": float("nan")}, target)  # not JSON: nothing written
    assert json.loads(target.read_text()) == {"a": [1, 2]}
    with pytest.raises(gr.InvalidInput, match="does not exist"):
        write_json({}, tmp_path / "no" / "out.json")
    with pytest.raises(gr.InvalidInput, match="is a directory"):
        write_atomically(tmp_path, b"")
    assert Path(target).stat().st_mode & stat.S_IFREG
