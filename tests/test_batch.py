"""Datasets on Dask (graspregion/batch.py, ``graspregion batch``): the same numbers as the serial API,
object by object and candidate by candidate, on a local cluster and on an external one of real
``dask scheduler`` and ``dask worker --nthreads 2`` processes; nothing lost when a worker is killed;
a resumed run computes only what is missing; every hostile dataset has a defined answer.

The reference is the serial API, ``gr.analyze(gr.Polygon(v), n, mu).table(...)``, object by object,
and for the paper's object the volumes the paper's example gives (docs/cli.md).
"""

import functools
import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from helpers import PAPER_VERTICES, ROOT, assert_exit_2, random_polygon, run_cli

import graspregion as gr

pytest.importorskip("distributed")
pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

from graspregion.batch import analyze_dataset, candidates_schema, objects_schema  # noqa: E402
from graspregion.io import Problem, read_dataset  # noqa: E402

FINGERS = 3
PAPER_VOLUMES = {(0, 1, 2): 274.389, (0, 1, 3): 147.551, (0, 2, 3): 18.481, (1, 2, 3): 294.746}
RTOL = 1e-9


def star_dataset(count, low, high, seed):
    """``count`` random star polygons of ``low``..``high`` edges, each with its own mu; the paper's object first."""
    rng = np.random.default_rng(seed)
    problems = [Problem([list(map(float, v)) for v in PAPER_VERTICES], 0.5, "paper", id="paper")]
    for k in range(count):
        vertices = random_polygon(rng, int(rng.integers(low, high + 1)))
        problems.append(Problem(vertices.tolist(), round(float(rng.uniform(0.2, 0.8)), 3), None, id=f"star-{k:02d}"))
    return problems


DATASET = star_dataset(16, 5, 16, seed=14)


@functools.cache
def serial(vertices, mu, columns=("edges", "J", "volume", "box_volume", "fill")):
    """The serial API's table for one object (the reference), cached across tests."""
    return gr.analyze(gr.Polygon(np.array(vertices)), FINGERS, mu).table(columns=columns)


def key(problem):
    return tuple(map(tuple, problem.vertices)), problem.mu


def assert_equals_serial(problems, objects, candidates, columns=("edges", "J", "volume", "box_volume", "fill")):
    """Every object present once and ok, and its candidates those of the serial API, row by row."""
    ids = objects.column("id").to_pylist()
    assert sorted(ids) == sorted(p.id for p in problems) and len(set(ids)) == len(ids)
    assert set(objects.column("status").to_pylist()) == {"ok"}
    rows = candidates.to_pydict()
    by_id = {}
    for index, identifier in enumerate(rows["id"]):
        by_id.setdefault(identifier, []).append(index)
    counts = dict(zip(ids, objects.column("candidates").to_pylist()))
    for problem in problems:
        want = serial(*key(problem), columns=columns)
        got = by_id.get(problem.id, [])
        assert len(got) == want.rows == counts[problem.id], problem.id
        assert [rows["edges"][k] for k in got] == want["edges"].tolist()
        assert [rows["J"][k] for k in got] == want["J"].tolist()
        for name in columns:
            if name in ("edges", "J"):
                continue
            values = np.array([rows[name][k] for k in got], dtype=float)
            expected = np.asarray(want[name], dtype=float)
            np.testing.assert_allclose(values, expected, rtol=RTOL, atol=0, equal_nan=True, err_msg=problem.id)
    paper = [k for k in by_id.get("paper", [])]
    if paper:
        volumes = {tuple(rows["edges"][k]): rows["volume"][k] for k in paper}
        assert volumes == pytest.approx(PAPER_VOLUMES, abs=1e-3)


def write_jsonl(path, problems, extra=()):
    with open(path, "w") as stream:
        for problem in problems:
            stream.write(json.dumps({"id": problem.id, "vertices": problem.vertices, "mu": problem.mu}) + "\n")
        for line in extra:
            stream.write(line + "\n")
    return path


# ------------------------------------------------------------------------------ clusters
@pytest.fixture(scope="module")
def local_client():
    """A LocalCluster of 2 processes with 2 threads each (multi-threaded workers)."""
    import distributed

    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=2, dashboard_address=":0", silence_logs=40)
    client = distributed.Client(cluster, set_as_default=False)
    yield client
    client.close()
    cluster.close()


@pytest.fixture(scope="module")
def external(tmp_path_factory):
    """A real ``dask scheduler`` and two ``dask worker --nthreads 2`` processes on 127.0.0.1, on free ports."""
    directory = tmp_path_factory.mktemp("cluster")
    scheduler_file = directory / "scheduler.json"
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    worker = [sys.executable, "-m", "distributed.cli.dask_worker"]
    log = open(directory / "cluster.log", "w")
    processes = [
        subprocess.Popen(
            [*dask, "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file", str(scheduler_file)],
            stdout=log,
            stderr=log,
        )
    ]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        address = json.loads(scheduler_file.read_text())["address"]
        for _ in range(2):
            processes.append(
                subprocess.Popen(
                    [*worker, address, "--nthreads", "2", "--host", "127.0.0.1", "--no-dashboard"],
                    stdout=log,
                    stderr=log,
                )
            )
        import distributed

        with distributed.Client(address, set_as_default=False, timeout=30) as client:
            client.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for process in processes[::-1]:
            process.terminate()
        for process in processes:
            try:
                process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                process.kill()
        log.close()


def external_client(address):
    import distributed

    return distributed.Client(address, set_as_default=False, timeout=30)


# ------------------------------------------------------------------------------ equal to the serial API
def test_batch_equals_serial_on_a_local_cluster_and_parquet_reads_back(local_client, tmp_path):
    result = analyze_dataset(DATASET, FINGERS, client=local_client, out=tmp_path / "out", partition_cost=400)
    objects, candidates = result
    assert result.partitions > 3 and result.computed == result.partitions and result.skipped == 0
    assert objects.schema.equals(objects_schema()) and candidates.schema.equals(candidates_schema())
    assert objects.column("id").to_pylist() == [p.id for p in DATASET]  # input order
    assert objects.column("edges").to_pylist() == [len(p.vertices) for p in DATASET]
    assert objects.column("mu").to_pylist() == [p.mu for p in DATASET]
    assert all(s >= 0 for s in objects.column("seconds").to_pylist())
    assert_equals_serial(DATASET, objects, candidates)
    # Directories of parts, read back as one table each, equal what was returned.
    assert (tmp_path / "out" / "objects.parquet").is_dir()
    assert pq.read_table(tmp_path / "out" / "objects.parquet").equals(objects)
    assert pq.read_table(tmp_path / "out" / "candidates.parquet").equals(candidates.combine_chunks())
    parts = sorted((tmp_path / "out" / "objects.parquet").glob("part-*.parquet"))
    assert len(parts) == result.partitions and sum(pq.read_table(p).num_rows for p in parts) == len(DATASET)


def test_big_objects_split_over_candidate_blocks_give_the_same_rows(local_client):
    """With a low split cost, every object of 9+ edges is screened once and its candidates go out in blocks of 20."""
    big = [p for p in DATASET if len(p.vertices) >= 9]
    assert len(big) >= 5
    result = analyze_dataset(DATASET, FINGERS, client=local_client, split_cost=80, block_candidates=20, closure=True)
    columns = ("edges", "J", "volume", "box_volume", "fill", "force_closure_volume")
    assert result.partitions >= len(big) + 1
    assert max(serial(*key(p)).rows for p in big) > 3 * 20  # some are split into several blocks
    assert_equals_serial(DATASET, result.objects, result.candidates, columns=columns)


def test_batch_on_an_external_cluster_of_multithreaded_workers(external):
    problems = DATASET[:10]
    with external_client(external) as client:
        assert set(client.nthreads().values()) == {2}
        result = analyze_dataset(problems, FINGERS, client=client, partition_cost=300)
    assert_equals_serial(problems, result.objects, result.candidates)
    # The address alone works too (the client is made and closed by the run).
    again = analyze_dataset(problems[:3], FINGERS, client=external)
    assert_equals_serial(problems[:3], again.objects, again.candidates)


def test_plan_columns_equal_the_serial_placements(external):
    problems = [p for p in DATASET if len(p.vertices) <= 5][:3]
    assert problems
    columns = ("edges", "J", "volume", "box_volume", "fill", "placement", "value")
    result = analyze_dataset(problems, FINGERS, client=external, plan="min-force")
    assert result.candidates.schema.equals(candidates_schema(plan="min-force"))
    rows = result.candidates.to_pydict()
    for problem in problems:
        want = serial(*key(problem), columns=columns)
        got = [k for k, identifier in enumerate(rows["id"]) if identifier == problem.id]
        placements = np.array([rows["placement"][k] for k in got], dtype=float)
        np.testing.assert_allclose(placements, want["placement"], rtol=1e-6, atol=1e-9, equal_nan=True)
        values = np.array([rows["value"][k] for k in got], dtype=float)
        np.testing.assert_allclose(values, want["value"], rtol=1e-6, equal_nan=True)


# ------------------------------------------------------------------------------ faults
def test_killing_a_worker_mid_run_loses_nothing(external, tmp_path):
    """SIGKILL one worker process while tasks are in flight: every object is present exactly once."""
    problems = star_dataset(24, 10, 18, seed=3)
    with external_client(external) as client:
        before = client.run(os.getpid)
        victim = sorted(before.values())[0]
        killed = []

        def progress(done, total, errors):
            if done and not killed:
                os.kill(victim, signal.SIGKILL)
                killed.append(done)

        result = analyze_dataset(
            problems, FINGERS, client=client, out=tmp_path / "out", partition_cost=600, progress=progress
        )
        assert killed and killed[0] < len(problems)
        client.wait_for_workers(2, timeout=60)  # the nanny restarts it, for the tests after this one
        assert victim not in client.run(os.getpid).values()
    assert_equals_serial(problems, result.objects, result.candidates)
    assert pq.read_table(tmp_path / "out" / "objects.parquet").num_rows == len(problems)


def test_resume_computes_only_the_missing_partitions(local_client, tmp_path):
    out = tmp_path / "out"
    first = analyze_dataset(DATASET, FINGERS, client=local_client, out=out, partition_cost=400)
    parts = {kind: sorted((out / kind).glob("part-*.parquet")) for kind in ("objects.parquet", "candidates.parquet")}
    assert len(parts["objects.parquet"]) == first.partitions >= 4
    parts["objects.parquet"][0].unlink()
    parts["objects.parquet"][2].unlink()
    parts["candidates.parquet"][3].unlink()  # its objects part stays: still not done
    kept = {p: p.stat().st_mtime_ns for p in parts["objects.parquet"][4:]}
    with pytest.raises(gr.InvalidInput, match="pass --resume"):
        analyze_dataset(DATASET, FINGERS, client=local_client, out=out, partition_cost=400)
    with pytest.raises(gr.InvalidInput, match="another dataset or other options"):
        analyze_dataset(DATASET, FINGERS, client=local_client, out=out, partition_cost=400, resume=True, closure=True)
    with pytest.raises(gr.InvalidInput, match="another dataset or other options"):
        analyze_dataset(DATASET[:-1], FINGERS, client=local_client, out=out, partition_cost=400, resume=True)
    second = analyze_dataset(DATASET, FINGERS, client=local_client, out=out, partition_cost=400, resume=True)
    assert (second.computed, second.skipped) == (3, first.partitions - 3)
    assert {p: p.stat().st_mtime_ns for p in kept} == kept  # finished parts are not rewritten
    assert second.objects.drop(["seconds"]).equals(first.objects.drop(["seconds"]))
    assert second.candidates.equals(first.candidates)
    third = analyze_dataset(DATASET, FINGERS, client=local_client, out=out, partition_cost=400, resume=True)
    assert (third.computed, third.skipped) == (0, first.partitions)


def test_single_file_tables_read_back_as_files(local_client, tmp_path):
    out = tmp_path / "out"
    result = analyze_dataset(DATASET[:6], FINGERS, client=local_client, out=out, partition_cost=100, single_file=True)
    assert (out / "objects.parquet").is_file() and (out / "candidates.parquet").is_file()
    assert pq.read_table(out / "objects.parquet").equals(result.objects)
    assert pq.read_table(out / "candidates.parquet").num_rows == sum(result.objects.column("candidates").to_pylist())
    assert_equals_serial(DATASET[:6], pq.read_table(out / "objects.parquet"), pq.read_table(out / "candidates.parquet"))
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]  # no temporaries left
    again = analyze_dataset(DATASET[:6], FINGERS, client=local_client, out=out, partition_cost=100, resume=True)
    assert again.computed == 0 and again.objects.equals(result.objects)


# ------------------------------------------------------------------------------ hostile datasets
def test_hostile_objects_are_error_rows_and_the_rest_go_on(local_client, tmp_path):
    theta = np.linspace(0, 2 * np.pi, 100_000, endpoint=False)
    circle = np.column_stack([np.cos(theta), np.sin(theta)]).tolist()
    good = DATASET[1:4]
    path = write_jsonl(
        tmp_path / "hostile.jsonl",
        good,
        extra=[
            "{this is not json",
            json.dumps({"id": "bowtie", "vertices": [[0, 0], [1, 1], [1, 0], [0, 1]], "mu": 0.5}),
            json.dumps({"id": "huge", "vertices": circle, "mu": 0.5}),
            json.dumps({"id": "no-mu", "vertices": [[0, 0], [1, 0], [0, 1]]}),
            json.dumps({"id": "triangle", "vertices": [[0, 0], [1, 0], [0, 1]], "mu": 0.5}),
            json.dumps({"vertices": [[0, 0], [1, 0], [0, 1]], "mu": 0.5}),
            json.dumps({"id": "square", "vertices": [[0, 0], [1, 0], [1, 1], [0, 1]], "mu": 0.5}),
        ],
    )
    start = time.perf_counter()
    result = analyze_dataset(path, FINGERS, client=local_client)
    elapsed = time.perf_counter() - start
    rows = {row["id"]: row for row in result.objects.to_pylist()}
    assert list(rows) == [p.id for p in good] + ["line-4", "bowtie", "huge", "no-mu", "triangle", "line-9", "square"]
    errors = {identifier: row["error"] for identifier, row in rows.items() if row["status"] == "error"}
    assert set(errors) == {"line-4", "bowtie", "huge", "no-mu", "line-9"}
    assert errors["line-4"].startswith("unreadable: line 4 is not valid JSON")
    assert errors["bowtie"].startswith("InvalidPolygon:")
    assert errors["huge"].startswith("RequestTooLarge: 100000 edges and 3 fingers")
    assert errors["no-mu"].startswith("InvalidInput: no mu")
    assert errors["line-9"] == "unreadable: line 9 has no 'id' (every line of a dataset needs one)"
    assert all("\n" not in reason for reason in errors.values())
    assert rows["huge"]["edges"] == 100_000 and rows["huge"]["seconds"] < 0.5  # refused before building it
    assert rows["line-4"]["edges"] is None and rows["bowtie"]["candidates"] is None
    assert elapsed < 60
    assert result.errors == 5
    ok = [p for p in good] + [
        Problem([[0, 0], [1, 0], [0, 1]], 0.5, None, id="triangle"),
        Problem([[0, 0], [1, 0], [1, 1], [0, 1]], 0.5, None, id="square"),
    ]
    candidates = result.candidates
    assert set(candidates.column("id").to_pylist()) <= {p.id for p in ok}
    keep = [row["status"] == "ok" for row in result.objects.to_pylist()]
    assert_equals_serial(ok, result.objects.filter(pa.array(keep)), candidates)


def test_duplicate_ids_are_refused_before_any_work(tmp_path):
    problems = [DATASET[1], Problem(DATASET[2].vertices, 0.5, None, id=DATASET[1].id)]
    with pytest.raises(gr.InvalidInput, match="duplicate id 'star-00' \\(item 0 and item 1\\)"):
        analyze_dataset(problems, FINGERS, client="tcp://127.0.0.1:1")  # never contacted
    path = write_jsonl(tmp_path / "dup.jsonl", problems)
    assert_exit_2(
        run_cli("batch", path, "--fingers", "3", "--out", tmp_path / "out"),
        "duplicate id 'star-00' (line 1 and line 2)",
    )
    assert not (tmp_path / "out").exists()


def test_empty_inputs_give_empty_tables(tmp_path):
    (tmp_path / "empty-dir").mkdir()
    (tmp_path / "empty.jsonl").write_text("\n\n")
    (tmp_path / "empty.geojson").write_text(json.dumps({"type": "FeatureCollection", "features": []}))
    for name in ("empty-dir", "empty.jsonl", "empty.geojson"):
        out = tmp_path / f"out-{name}"
        result = analyze_dataset(tmp_path / name, FINGERS, out=out, client="tcp://127.0.0.1:1")  # no cluster needed
        assert result.objects.num_rows == 0 and result.candidates.num_rows == 0
        assert pq.read_table(out / "objects.parquet").schema.equals(objects_schema())
        assert pq.read_table(out / "candidates.parquet").schema.equals(candidates_schema())
    result = run_cli("batch", tmp_path / "empty.jsonl", "--fingers", "3", "--out", tmp_path / "cli-out")
    assert result.returncode == 0, result.stderr
    assert "0 objects: 0 ok, 0 errors" in result.stdout and "holds no objects" in result.stderr


# ------------------------------------------------------------------------------ the command line
def batch_cli(*args, **kwargs):
    return run_cli("batch", *args, **kwargs)


def test_exit_codes_0_3_and_2(external, tmp_path):
    clean = write_jsonl(tmp_path / "clean.jsonl", DATASET[:4])
    ok = batch_cli(clean, "--fingers", "3", "--out", tmp_path / "a", "--scheduler", external)
    assert ok.returncode == 0, ok.stderr
    assert "4 objects: 4 ok, 0 errors" in ok.stdout and ok.stderr == ""  # no bar, no dashboard in a pipe
    assert_equals_serial(
        DATASET[:4], pq.read_table(tmp_path / "a/objects.parquet"), pq.read_table(tmp_path / "a/candidates.parquet")
    )
    bad = write_jsonl(
        tmp_path / "bad.jsonl", DATASET[:2], extra=['{"id": "x", "vertices": [[0, 0], [1, 1], [1, 0], [0, 1]]}']
    )
    some = batch_cli(bad, "--fingers", "3", "--mu", "0.5", "--out", tmp_path / "b", "--scheduler", external)
    assert some.returncode == 3 and "3 objects: 2 ok, 1 errors" in some.stdout, some.stderr
    for arguments, fragment in [
        (["--fingers", "1"], "--fingers must be at least 2"),
        (["--fingers", "3", "--workers", "2", "--scheduler", external], "not allowed with argument"),
        (["--fingers", "3", "--workers", "0"], "expected a positive integer"),
        (["--fingers", "3", "--plan", "fastest"], "invalid choice"),
        (["--fingers", "3", "--mu", "nan"], "expected a finite number"),
        (["--fingers", "3", "--mu", "-1"], "mu must be a finite number between 0"),
        (["--fingers", "3", "--scheduler", "nonsense://x"], "unknown address scheme"),
        (["--fingers", "3", "--out", tmp_path / "a"], "already holds batch results"),
    ]:
        if "--out" not in arguments:
            arguments = [*arguments, "--out", tmp_path / "c"]
        assert_exit_2(batch_cli(clean, *arguments), fragment)
    assert_exit_2(batch_cli(tmp_path / "missing.jsonl", "--fingers", "3", "--out", tmp_path / "d"), "no such file")
    assert_exit_2(batch_cli(clean, "--fingers", "3"), "--out")


def test_ctrl_c_then_resume_finishes_the_job(external, tmp_path):
    # Enough partitions that work is left when the first one is written: the batched volumes
    # made each so fast that 20 objects were sometimes all written before the interrupt landed.
    problems = star_dataset(40, 10, 16, seed=8)
    data = write_jsonl(tmp_path / "data.jsonl", problems)
    out = tmp_path / "out"
    arguments = [sys.executable, "-m", "graspregion", "batch", data, "--fingers", "3", "--out", out]
    arguments += ["--scheduler", external, "--partition-cost", "500"]
    process = subprocess.Popen(arguments, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not list((out / "objects.parquet").glob("part-*.parquet")) and time.monotonic() < deadline:
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 130, stderr
    assert stderr.strip().splitlines()[-1].startswith("error: interrupted") and "Traceback" not in stderr, stderr
    written = len(list((out / "objects.parquet").glob("part-*.parquet")))
    resumed = batch_cli(
        data, "--fingers", "3", "--out", out, "--scheduler", external, "--partition-cost", "500", "--resume"
    )
    assert resumed.returncode == 0, resumed.stderr
    done, partitions, computed = map(
        int, re.search(r"resumed: (\d+) of (\d+) partitions were done, (\d+) computed", resumed.stdout).groups()
    )
    assert done >= written >= 1 and computed >= 1 and done + computed == partitions
    assert_equals_serial(problems, pq.read_table(out / "objects.parquet"), pq.read_table(out / "candidates.parquet"))


def test_a_progress_bar_on_a_terminal_and_none_under_quiet(external, tmp_path):
    import pty

    data = write_jsonl(tmp_path / "data.jsonl", DATASET[:6])
    outputs = {}
    for flag in ("", "--quiet"):
        primary, secondary = pty.openpty()
        arguments = [
            sys.executable,
            "-m",
            "graspregion",
            "batch",
            data,
            "--fingers",
            "3",
            "--out",
            tmp_path / f"o{flag}",
        ]
        arguments += ["--scheduler", external, "--partition-cost", "200"] + ([flag] if flag else [])
        process = subprocess.Popen(arguments, stdout=subprocess.PIPE, stderr=secondary, text=True)
        os.close(secondary)
        chunks = []
        while True:
            try:
                chunk = os.read(primary, 4096)
            except OSError:  # the terminal closed with the process
                break
            if not chunk:
                break
            chunks.append(chunk)
        process.wait(timeout=120)
        os.close(primary)
        assert process.returncode == 0
        outputs[flag] = b"".join(chunks).decode(errors="replace")
    assert "batch" in outputs[""] and "obj" in outputs[""] and "errors=0" in outputs[""] and "6/6" in outputs[""]
    assert outputs["--quiet"] == ""


def test_the_quickstart_runs_on_a_local_cluster(tmp_path):
    """``graspregion batch DIR --fingers 3 --out results``: a directory of JSON, GeoJSON and WKT files."""
    shapes = ROOT / "examples" / "shapes"
    source = tmp_path / "shapes"
    source.mkdir()
    problems = DATASET[:3]
    (source / "paper.json").write_text(json.dumps({"vertices": problems[0].vertices, "mu": 0.5}))
    feature = {
        "type": "Feature",
        "geometry": {"type": "Polygon", "coordinates": [problems[1].vertices + problems[1].vertices[:1]]},
    }
    (source / "star.geojson").write_text(json.dumps({**feature, "properties": {"mu": problems[1].mu}}))
    (source / "other.wkt").write_text("POLYGON ((" + ", ".join(f"{x!r} {y!r}" for x, y in problems[2].vertices) + "))")
    result = batch_cli(
        source, "--fingers", "3", "--mu", "0.5", "--out", tmp_path / "results", "--workers", "1", cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    objects = pq.read_table(tmp_path / "results" / "objects.parquet")
    assert objects.column("id").to_pylist() == ["other", "paper", "star"]
    reference = [Problem(p.vertices, 0.5, None, id=name) for p, name in zip(problems, ["paper", "star", "other"])]
    assert_equals_serial(reference, objects, pq.read_table(tmp_path / "results" / "candidates.parquet"))
    if shapes.is_dir():  # the shipped example dataset, once it exists
        shipped = batch_cli(shapes, "--fingers", "3", "--out", tmp_path / "shapes-results", "--workers", "1")
        assert shipped.returncode in (0, 3), shipped.stderr
        assert pq.read_table(tmp_path / "shapes-results" / "objects.parquet").num_rows == len(read_dataset(shapes))
