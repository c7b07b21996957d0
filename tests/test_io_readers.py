"""Reading GeoJSON, WKT and datasets (graspregion/io.py): the same polygon whichever way it is written,
a clear one-line refusal for every bad variant, and a dataset whose unreadable objects are entries
saying why."""

import json

import numpy as np
import pytest
from helpers import PAPER_VERTICES, assert_exit_2, run_cli

import graspregion as gr
import graspregion.io as gio
from graspregion.io import DatasetEntry, Problem, load_problem, problem_from_geojson, problem_from_wkt, read_dataset

#: The paper's object (Fig. 4) and its 3-finger region volumes as the command line prints them
#: (docs/cli.md, from the paper's Section 6 example): an answer not computed by this test.
PAPER_VOLUMES = {(0, 1, 2): 274.389, (0, 1, 3): 147.551, (0, 2, 3): 18.481, (1, 2, 3): 294.746}
CLOSED = [list(map(float, v)) for v in PAPER_VERTICES] + [list(map(float, PAPER_VERTICES[0]))]
POLYGON = {"type": "Polygon", "coordinates": [CLOSED]}


def feature(geometry=POLYGON, **properties):
    return {"type": "Feature", "geometry": geometry, "properties": properties}


def write(tmp_path, name, content):
    path = tmp_path / name
    path.write_text(content if isinstance(content, str) else json.dumps(content), encoding="utf-8")
    return path


def assert_paper(problem):
    """The polygon read is the paper's object: its regions have the paper's volumes."""
    analysis = gr.analyze(gr.Polygon(problem.vertices), 3, 0.5 if problem.mu is None else problem.mu)
    table = analysis.table()
    assert {tuple(e): v for e, v in zip(table["edges"].tolist(), table["volume"])} == pytest.approx(
        PAPER_VOLUMES, abs=1e-3
    )


# ------------------------------------------------------------------------------ GeoJSON
@pytest.mark.parametrize(
    "data",
    [
        POLYGON,
        {"type": "Polygon", "coordinates": [CLOSED[:-1]]},  # an open ring
        feature(),
        {"type": "FeatureCollection", "features": [feature()]},
    ],
    ids=["polygon-closed", "polygon-open", "feature", "collection-of-one"],
)
def test_geojson_polygon_feature_and_collection_read_the_same_object(tmp_path, data):
    problem = load_problem(write(tmp_path, "paper.geojson", data))
    assert problem.vertices[:4] == [list(map(float, v)) for v in PAPER_VERTICES]
    assert_paper(problem)


def test_geojson_properties_give_id_mu_and_name_and_others_are_ignored():
    problem = problem_from_geojson(feature(id="paper", mu=0.5, name="quadrilateral", colour="red"))
    assert (problem.id, problem.mu, problem.name) == ("paper", 0.5, "quadrilateral")
    assert problem_from_geojson({**feature(), "id": 17}).id == "17"  # the Feature's own id member
    assert problem_from_geojson({**feature(id="inner"), "id": "outer"}).id == "inner"
    assert problem_from_geojson({**feature(), "properties": None}).mu is None
    assert problem_from_geojson({**POLYGON, "bbox": [2, 2, 13, 7]}).id is None


@pytest.mark.parametrize(
    ("data", "fragment"),
    [
        ({"type": "MultiPolygon", "coordinates": [[CLOSED]]}, "MultiPolygon is not supported"),
        ({"type": "Polygon", "coordinates": [CLOSED, [[3, 3], [4, 3], [4, 4], [3, 3]]]}, "1 hole"),
        ({"type": "Polygon"}, "no 'coordinates'"),
        ({"type": "Polygon", "coordinates": []}, "no ring"),
        ({"type": "Polygon", "coordinates": [[[0, 0, 1], [1, 0, 1], [0, 1, 1]]]}, "3 coordinates"),
        ({"type": "Polygon", "coordinates": [[[0, 0], [1, "0"], [0, 1]]]}, "must contain numbers"),
        ({"type": "Polygon", "coordinates": [[[0, 0], [1], [0, 1]]]}, "position 1 must be [x, y]"),
        ({"type": "Polygon", "coordinates": "[[0, 0]]"}, "list of rings"),
        ({"type": "LineString", "coordinates": [[0, 0], [1, 1]]}, "LineString is not a polygon"),
        ({"type": "Circle"}, "unknown GeoJSON type"),
        (feature(geometry=None), "no geometry"),
        (feature(mu=-1), "property 'mu' must be >= 0"),
        (feature(mu="0.5"), "property 'mu' must contain numbers"),
        (feature(name=3), "property 'name' must be a string"),
        (feature(id=True), "property 'id' must be a string or an integer"),
        ({**feature(), "properties": [1]}, "'properties' must be an object"),
        ({"type": "FeatureCollection", "features": [feature(), feature()]}, "2 features is a dataset"),
        ({"type": "FeatureCollection"}, "'features' list"),
        ({"vertices": CLOSED}, "expected a GeoJSON object"),  # not GeoJSON, in a .geojson file
    ],
)
def test_bad_geojson_is_refused_with_the_reason(tmp_path, data, fragment):
    path = write(tmp_path, "bad.geojson", data)
    with pytest.raises(gr.InvalidInput) as caught:
        load_problem(path)
    message = str(caught.value)
    assert fragment in message and str(path) in message and "\n" not in message


def test_every_command_reads_geojson_like_json(tmp_path):
    geojson = write(tmp_path, "paper.geojson", feature(mu=0.5))
    from_geojson = run_cli("analyze", geojson, "--fingers", "3")
    from_json = run_cli(
        "analyze", write(tmp_path, "paper.json", {"vertices": CLOSED[:-1], "mu": 0.5}), "--fingers", "3"
    )
    assert from_geojson.returncode == 0, from_geojson.stderr
    assert from_geojson.stdout == from_json.stdout
    for volume in PAPER_VOLUMES.values():
        assert f"{volume:g}" in from_geojson.stdout
    checked = run_cli("check", geojson, "--edges", "0,1,3", "--at", "2.016,6.192,1.3")
    assert checked.returncode == 0 and "graspable: yes" in checked.stdout, checked.stderr
    assert_exit_2(
        run_cli(
            "analyze",
            write(tmp_path, "holes.geojson", {**POLYGON, "coordinates": [CLOSED] * 2}),
            "--fingers",
            "3",
            "--mu",
            "0.5",
        ),
        "hole",
    )


def test_json_problem_files_accept_closed_rings_and_an_id(tmp_path):
    path = write(tmp_path, "closed.json", {"vertices": CLOSED, "mu": 0.5, "id": 7})
    problem = load_problem(path)
    assert problem.id == "7" and len(problem.vertices) == 5
    assert gr.Polygon(problem.vertices).num_edges == 4
    assert_paper(problem)


# ------------------------------------------------------------------------------ WKT
def test_wkt_polygon_reads_the_same_object(tmp_path):
    text = "POLYGON ((" + ", ".join(f"{x} {y}" for x, y in CLOSED) + "))"
    problem = problem_from_wkt(text)
    assert problem.vertices == CLOSED and problem.mu is None
    assert load_problem(write(tmp_path, "paper.wkt", "  polygon((2 7,2 2, 13 2,8 7))\n")).vertices == CLOSED[:-1]
    assert problem_from_wkt("POLYGON ((0 0, 1e1 0, 1.5E+1 .5, -2 +3))").vertices == [
        [0.0, 0.0],
        [10.0, 0.0],
        [15.0, 0.5],
        [-2.0, 3.0],
    ]
    assert_paper(problem)
    result = run_cli("analyze", write(tmp_path, "cli.wkt", text), "--fingers", "3", "--mu", "0.5")
    assert result.returncode == 0 and "294.746" in result.stdout, result.stderr


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("MULTIPOLYGON (((0 0, 1 0, 0 1, 0 0)))", "MULTIPOLYGON is not supported"),
        ("POLYGON ((0 0, 4 0, 0 4, 0 0), (1 1, 2 1, 1 2, 1 1))", "1 hole"),
        ("POLYGON Z ((0 0 0, 1 0 0, 0 1 0))", "POLYGON Z has 3-D"),
        ("POLYGON EMPTY", "no vertices"),
        ("POLYGON ((0 0, 1 0, 0 1 2))", "has 3 coordinates"),
        ("POLYGON ((0 0, 1 0, 0))", "has 1 coordinate:"),
        ("POLYGON ((0 0, 1 0, 0 nan))", "expected a number"),
        ("POLYGON ((0 0, 1 0, 0 1e999))", "too large"),
        ("POLYGON ((0 0, 1 0, 0 1)", "ends early"),
        ("POLYGON ((0 0, 1 0, 0 1)) extra", "after the polygon"),
        ("POLYGON (0 0, 1 0, 0 1)", "expected '('"),
        ("SRID=4326;POLYGON ((0 0, 1 0, 0 1))", "SRID"),
        ("POINT (1 2)", "POINT is not a polygon"),
        ('{"vertices": [[0, 0], [1, 0], [0, 1]]}', "expected WKT POLYGON"),
        ("   ", "empty"),
    ],
)
def test_bad_wkt_is_refused_with_the_reason(tmp_path, text, fragment):
    with pytest.raises(gr.InvalidInput) as caught:
        problem_from_wkt(text)
    assert fragment in str(caught.value) and "\n" not in str(caught.value)
    path = write(tmp_path, "bad.wkt", text)
    with pytest.raises(gr.InvalidInput, match=str(path)):
        load_problem(path)


def test_bad_wkt_on_the_command_line_is_one_line_and_exit_2(tmp_path):
    path = write(tmp_path, "bad.wkt", "POLYGON ((0 0, 4 0, 0 4, 0 0), (1 1, 2 1, 1 2, 1 1))")
    assert_exit_2(run_cli("analyze", path, "--fingers", "3", "--mu", "0.5"), "1 hole")


# ------------------------------------------------------------------------------ datasets
def test_a_directory_dataset_reads_problem_files_in_name_order(tmp_path):
    write(tmp_path, "b.geojson", feature(id="from-b", mu=0.3))
    write(tmp_path, "a.json", {"vertices": CLOSED, "mu": 0.5})
    write(tmp_path, "c.wkt", "POLYGON ((0 0, 1 0, 0 1))")
    write(tmp_path, "d.json", {"vertices": [[0, 0], [1, 0]], "mu": "x"})
    write(tmp_path, "README.md", "not a problem")
    write(tmp_path, ".hidden.json", "{")
    (tmp_path / "sub").mkdir()
    write(tmp_path / "sub", "e.json", {"vertices": CLOSED})
    entries = read_dataset(tmp_path)
    assert [(e.id, e.source) for e in entries] == [
        ("a", "a.json"),
        ("from-b", "b.geojson"),
        ("c", "c.wkt"),
        ("d", "d.json"),
    ]
    assert entries[0].problem.mu == 0.5 and entries[1].problem.mu == 0.3 and entries[2].problem.mu is None
    assert entries[3].problem is None and "'mu' must contain numbers" in entries[3].error
    assert read_dataset(tmp_path / "sub")[0].id == "e"
    empty = tmp_path / "empty"
    empty.mkdir()
    assert read_dataset(empty) == []


def test_a_json_lines_dataset_keeps_going_past_bad_lines(tmp_path):
    lines = [
        json.dumps({"id": "paper", "vertices": CLOSED, "mu": 0.5}),
        "",
        "{not json",
        json.dumps({"vertices": CLOSED}),
        json.dumps({"id": 12, "vertices": [[0, 0], [1, 0], [0, 1]], "mu": 0.2, "name": "tri"}),
        json.dumps({"id": "bad", "vertices": [[0, 0], [1, 0], [0, "1"]]}),
        json.dumps(feature(id="feat", mu=0.4)),
        json.dumps({"id": ["list"], "vertices": CLOSED}),
        "   ",
    ]
    entries = read_dataset(write(tmp_path, "data.jsonl", "\n".join(lines) + "\n"))
    assert [e.id for e in entries] == ["paper", "line-3", "line-4", "12", "bad", "feat", "line-8"]
    by_id = {e.id: e for e in entries}
    assert_paper(by_id["paper"].problem)
    assert by_id["12"].problem == Problem([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], 0.2, "tri", id="12")
    assert by_id["feat"].problem.mu == 0.4
    assert "line 3 is not valid JSON" in by_id["line-3"].error
    assert "line 4 has no 'id'" in by_id["line-4"].error
    assert "line 6: vertex 2 must contain numbers" in by_id["bad"].error
    assert "must be a string or an integer" in by_id["line-8"].error
    assert all(e.error is None for e in entries if e.problem is not None)
    assert all("\n" not in e.error for e in entries if e.error)


def test_an_over_long_json_lines_line_is_an_entry_and_the_next_lines_are_read(tmp_path, monkeypatch):
    monkeypatch.setattr(gio, "MAX_FILE_BYTES", 200)
    good = json.dumps({"id": "ok", "vertices": [[0, 0], [1, 0], [0, 1]]})
    long = json.dumps({"id": "long", "vertices": [[k, k] for k in range(100)]})
    entries = read_dataset(write(tmp_path, "data.jsonl", f"{good}\n{long}\n{good.replace('ok', 'after')}\n"))
    assert [(e.id, e.error is None) for e in entries] == [("ok", True), ("line-2", False), ("after", True)]
    assert "longer than" in entries[1].error


def test_a_feature_collection_dataset(tmp_path):
    collection = {
        "type": "FeatureCollection",
        "features": [
            feature(id="first", mu=0.5),
            {**feature(), "id": "member-id"},
            feature(),
            feature(geometry={"type": "MultiPolygon", "coordinates": [[CLOSED]]}, id="multi"),
            feature(geometry=None),
            "not a feature",
        ],
    }
    entries = read_dataset(write(tmp_path, "shapes.geojson", collection))
    assert [e.id for e in entries] == ["first", "member-id", "feature-2", "multi", "feature-4", "feature-5"]
    assert [e.error is None for e in entries] == [True, True, True, False, False, False]
    assert "feature 3: a MultiPolygon is not supported" in entries[3].error
    assert "no geometry" in entries[4].error
    assert_paper(entries[0].problem)


def test_a_single_problem_file_is_a_dataset_of_one_and_bad_datasets_are_refused(tmp_path):
    assert read_dataset(write(tmp_path, "one.json", {"vertices": CLOSED, "mu": 0.5})) == [
        DatasetEntry(id="one", source="one.json", problem=load_problem(tmp_path / "one.json"))
    ]
    (bad,) = read_dataset(write(tmp_path, "bad.json", {"vertices": 3}))
    assert bad.id == "bad" and "list of [x, y] pairs" in bad.error
    with pytest.raises(gr.InvalidInput, match="no such file"):
        read_dataset(tmp_path / "missing")
    with pytest.raises(gr.InvalidInput, match="needs a name ending in .jsonl"):
        read_dataset(write(tmp_path, "lines.json", '{"id": 1}\n{"id": 2}\n'))
    with pytest.raises(gr.InvalidInput, match="JSON Lines dataset, not a problem file"):
        load_problem(write(tmp_path, "data.jsonl", "{}"))
    with pytest.raises(gr.InvalidInput, match="'features' list"):
        read_dataset(write(tmp_path, "broken.geojson", {"type": "FeatureCollection", "features": 3}))


def test_wkt_numbers_are_read_exactly():
    """Coordinates written with repr come back bit for bit."""
    rng = np.random.default_rng(5)
    points = rng.uniform(-1, 1, (3, 2)).tolist()
    problem = problem_from_wkt("POLYGON ((" + ", ".join(f"{x!r} {y!r}" for x, y in points) + "))")
    assert problem.vertices == points  # repr round-trips floats exactly
