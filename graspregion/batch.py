"""Datasets on Dask: every object of a dataset analysed, the results in two Parquet tables.

:func:`analyze_dataset` runs :func:`graspregion.analyze` and :meth:`Analysis.table
<graspregion.analysis.Analysis.table>` on every object of a dataset (:func:`graspregion.io.read_dataset`:
a directory of problem files, a JSON Lines file or a GeoJSON FeatureCollection) on a Dask
cluster, and gives two tables: ``objects`` (one row per object: ``id``, ``edges``, ``mu``,
``status``, ``error``, ``candidates``, ``seconds``) and ``candidates`` (one row per candidate:
``id``, ``edges``, ``J``, ``volume``, ``box_volume``, ``fill``, and ``force_closure_volume``,
``placement`` and ``value`` when asked). The numbers are those of the serial API, object by
object and candidate by candidate: each is computed by the same code.

How the work is cut
-------------------
The unit of work is a pure function of plain data: a list of objects (id, vertices, mu) in, two
small Arrow tables out. Objects are grouped, in input order, into *partitions* of about
:data:`PARTITION_COST` edge combinations (an object's cost is ``C(d, n)``, at least a floor for
its fixed overhead, times :data:`PLAN_COST` when placements are asked for): a few hundred
milliseconds to a second of work each, well above Dask's scheduling overhead. An object that
costs more than :data:`SPLIT_COST` is a partition of its own and is *split*: one task screens
it, then its candidates go out in blocks of :data:`BLOCK_CANDIDATES` (divided by
:data:`PLAN_COST` with placements), so that one large polygon keeps every worker busy instead of
one. The partitions depend only on the dataset and the options, never on the cluster, so a
resumed run finds the same ones.

Faults
------
Errors are data. An object that cannot be read, is not a valid polygon, is too large
(:class:`~graspregion.exceptions.RequestTooLarge`) or makes a solver fail is a row with status
``error`` and a one-line reason; the others go on. Duplicate ids are refused before any work
(:class:`~graspregion.exceptions.InvalidInput`): ids join the two tables and key the resume. A
worker that dies takes its tasks with it; the scheduler runs them again elsewhere. A partition
whose tasks kill workers again and again is retried object by object, and the object that does
it becomes an error row, so that one hostile object never loses the others.

Output and resume
-----------------
With ``out``, each partition is written as it completes, as ``out/candidates.parquet/part-N.parquet``
and then ``out/objects.parquet/part-N.parquet``, each atomically (a temporary name, then a
rename), and ``out/batch.json`` records the dataset's fingerprint. A partition is done when
both parts exist and the objects part has all its rows, so a killed run loses at most the
partitions in flight, and ``resume=True`` computes only the partitions that are missing. Each
dataset is a directory of parts that :func:`pyarrow.parquet.read_table` reads as one table;
``single_file=True`` merges each into one file at the end.

The engine is Dask distributed (the ``batch`` extra: ``pip install graspregion[batch]``); the
results are written by the process that calls :func:`analyze_dataset`, so the workers need no
shared file system, only graspregion itself.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import importlib
import itertools
import json
import logging
import math
import os
import secrets
import shutil
import signal
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .analysis import Analysis, CandidateList, analyze
from .exceptions import GraspRegionError, InvalidInput
from .io import DatasetEntry, Problem, atomic_output, parse_json, read_dataset, read_text, write_json
from .placement import OBJECTIVES
from .polygon import Polygon
from .screening import COMBINATION_LIMITS, check_combination_count
from .tolerances import MU_MAX

__all__ = [
    "BLOCK_CANDIDATES",
    "PARTITION_COST",
    "PLAN_COST",
    "SPLIT_COST",
    "DatasetResult",
    "analyze_dataset",
    "candidates_schema",
    "dask_client",
    "dashboard_link",
    "objects_schema",
]

#: Edge combinations per partition: about half a second of work on one core, for volumes.
PARTITION_COST = 40_000
#: An object costing more than this (about 5 s) is split over candidate blocks.
SPLIT_COST = 200_000
#: Candidates per block of a split object (about a second of work), for volumes.
BLOCK_CANDIDATES = 32_768
#: How much more a candidate costs when its optimal placement is asked for (one optimisation each).
PLAN_COST = 250
#: The least cost counted for an object: its fixed overhead (building the polygon, screening).
_COST_FLOOR = 200
#: Most objects in one partition.
_MAX_PARTITION_OBJECTS = 1000
#: Longest error reason kept in the objects table.
_MAX_REASON = 500

OBJECTS = "objects.parquet"
CANDIDATES = "candidates.parquet"
MANIFEST = "batch.json"
_FORMAT = 1

#: ``progress(done, total, errors)``: objects done (including those a resumed run found done),
#: objects in the dataset, and error rows among those done.
BatchProgress = Callable[[int, int, int], None]


# ------------------------------------------------------------------------------------ optional imports
def _require(name: str) -> Any:
    try:
        return importlib.import_module(name)
    except ImportError:
        raise InvalidInput(
            f"datasets need dask, distributed and pyarrow ({name} is missing): pip install graspregion[batch]"
        ) from None


def _arrow() -> tuple[Any, Any]:
    return _require("pyarrow"), _require("pyarrow.parquet")


# ------------------------------------------------------------------------------------ schemas
def objects_schema() -> Any:
    """The :class:`pyarrow.Schema` of the objects table.

    ``id`` (string), ``edges`` (the polygon's edge count; null when it could not be read),
    ``mu`` (the friction used), ``status`` (``"ok"`` or ``"error"``), ``error`` (one line, null
    when ok), ``candidates`` (the candidate count; null on error) and ``seconds`` (the time its
    analysis took on its worker; null when its worker died).
    """
    pa, _ = _arrow()
    return pa.schema(
        [
            pa.field("id", pa.string(), nullable=False),
            pa.field("edges", pa.int64()),
            pa.field("mu", pa.float64()),
            pa.field("status", pa.string(), nullable=False),
            pa.field("error", pa.string()),
            pa.field("candidates", pa.int64()),
            pa.field("seconds", pa.float64()),
        ]
    )


def candidates_schema(closure: bool = False, plan: str | None = None) -> Any:
    """The :class:`pyarrow.Schema` of the candidates table.

    ``id`` and the columns of :meth:`Analysis.table <graspregion.analysis.Analysis.table>`:
    ``edges`` (a list of ``n`` edge indices), ``J``, ``volume``, ``box_volume``, ``fill``; with
    ``closure`` also ``force_closure_volume``; with ``plan`` also ``placement`` (a list of ``n``
    positions, NaN where there is none) and ``value``.
    """
    pa, _ = _arrow()
    fields = [
        pa.field("id", pa.string(), nullable=False),
        pa.field("edges", pa.list_(pa.int64())),
        pa.field("J", pa.int64()),
        pa.field("volume", pa.float64()),
        pa.field("box_volume", pa.float64()),
        pa.field("fill", pa.float64()),
    ]
    if closure:
        fields.append(pa.field("force_closure_volume", pa.float64()))
    if plan is not None:
        fields += [pa.field("placement", pa.list_(pa.float64())), pa.field("value", pa.float64())]
    return pa.schema(fields)


# ------------------------------------------------------------------------------------ the unit of work
@dataclass(frozen=True)
class _Settings:
    """What every object is asked (plain, picklable data)."""

    fingers: int
    mu: float | None
    closure: bool
    plan: str | None

    @property
    def columns(self) -> tuple[str, ...]:
        columns: tuple[str, ...] = ("edges", "J", "volume", "box_volume", "fill")
        if self.closure:
            columns += ("force_closure_volume",)
        if self.plan is not None:
            columns += ("placement", "value")
        return columns

    def table(self, analysis: Analysis) -> Any:
        return analysis.table(columns=self.columns, objective=self.plan or "min-force")


@dataclass(frozen=True)
class _Item:
    """One object as the workers see it: its id, vertices and mu, or why it could not be read."""

    id: str
    vertices: NDArray[np.float64] | None
    mu: float | None
    error: str | None

    @property
    def edges(self) -> int | None:
        """The polygon's edge count, as :class:`Polygon` will count it (a closed ring's repeat dropped)."""
        if self.vertices is None or self.vertices.ndim != 2:
            return None
        count = len(self.vertices)
        if count > 3 and np.array_equal(self.vertices[0], self.vertices[-1]):
            count -= 1
        return count


class _Unreadable(Exception):
    """The object could not be read (its reason is already in the item)."""


def _reason(exn: BaseException) -> str:
    """One line: the kind of failure, then its message."""
    text = str(exn).strip()
    line = text.splitlines()[0] if text else ""
    if isinstance(exn, _Unreadable):
        kind = "unreadable"
    elif isinstance(exn, GraspRegionError | MemoryError):
        kind = type(exn).__name__
    else:
        kind = f"internal failure: {type(exn).__name__}"
    reason = f"{kind}: {line}" if line else kind
    return reason if len(reason) <= _MAX_REASON else reason[: _MAX_REASON - 3] + "..."


def _object_mu(item: _Item, settings: _Settings) -> float | None:
    return settings.mu if settings.mu is not None else item.mu


def _analysis(item: _Item, settings: _Settings) -> Analysis:
    """Screen one object, refusing a huge one before its polygon is even built."""
    if item.error is not None:
        raise _Unreadable(item.error)
    mu = _object_mu(item, settings)
    if mu is None:
        raise InvalidInput("no mu: give the object a 'mu', or give one for the whole dataset (--mu)")
    if item.vertices is None:  # pragma: no cover - an item without vertices has an error
        raise _Unreadable("no vertices")
    edges = item.edges
    if edges is not None:
        check_combination_count(edges, settings.fingers, "closed-form", None)
    return analyze(Polygon(item.vertices), settings.fingers, mu)


def _row(item: _Item, settings: _Settings, seconds: float | None, candidates: int | None, error: str | None) -> dict:
    return {
        "id": item.id,
        "edges": item.edges,
        "mu": _object_mu(item, settings),
        "status": "ok" if error is None else "error",
        "error": error,
        "candidates": None if error is not None else candidates,
        "seconds": seconds,
    }


def _analyze_object(item: _Item, settings: _Settings) -> tuple[dict, Any]:
    """The object's row and its candidate table (None on error); every failure is caught as a reason."""
    start = time.perf_counter()
    try:
        table = settings.table(_analysis(item, settings))
    except (Exception, MemoryError) as exn:  # errors are data: the reason goes in the row
        return _row(item, settings, time.perf_counter() - start, None, _reason(exn)), None
    return _row(item, settings, time.perf_counter() - start, table.rows, None), table


def _objects_table(rows: Sequence[dict]) -> Any:
    pa, _ = _arrow()
    return pa.Table.from_pylist(list(rows), schema=objects_schema())


def _candidates_table(pieces: Sequence[tuple[str, Any]], settings: _Settings) -> Any:
    """One Arrow table of the candidates of several objects, ``(id, CandidateTable)`` pairs, in order."""
    pa, _ = _arrow()
    schema = candidates_schema(settings.closure, settings.plan)
    pieces = [(identifier, table) for identifier, table in pieces if table.rows]
    if not pieces:
        return schema.empty_table()
    counts = np.array([table.rows for _, table in pieces])
    ids = pa.array(np.repeat(np.array([identifier for identifier, _ in pieces], dtype=object), counts), pa.string())
    arrays = {"id": ids}
    for name in settings.columns:
        values = np.concatenate([np.asarray(table[name]) for _, table in pieces])
        if values.ndim == 2:
            width = values.shape[1]
            offsets = pa.array(np.arange(0, values.size + 1, width, dtype=np.int64), pa.int64())
            flat = pa.array(values.reshape(-1), schema.field(name).type.value_type)
            arrays[name] = pa.LargeListArray.from_arrays(offsets, flat).cast(schema.field(name).type)
        else:
            arrays[name] = pa.array(values, schema.field(name).type)
    return pa.table(arrays, schema=schema)


def _analyze_partition(items: Sequence[_Item], settings: _Settings) -> tuple[Any, Any]:
    """The task of a partition: every object analysed, in order; the objects and candidates tables."""
    rows, pieces = [], []
    for item in items:
        row, table = _analyze_object(item, settings)
        rows.append(row)
        if table is not None:
            pieces.append((item.id, table))
    return _objects_table(rows), _candidates_table(pieces, settings)


@dataclass(frozen=True)
class _Screened:
    """A split object after screening: its analysis, or the reason it failed."""

    item: _Item
    analysis: Analysis | None
    error: str | None
    seconds: float


def _screen_object(item: _Item, settings: _Settings) -> _Screened:
    start = time.perf_counter()
    try:
        analysis = _analysis(item, settings)
    except (Exception, MemoryError) as exn:
        return _Screened(item, None, _reason(exn), time.perf_counter() - start)
    return _Screened(item, analysis, None, time.perf_counter() - start)


def _screened_summary(screened: _Screened) -> tuple[int, str | None, float]:
    """What the client needs to plan the blocks: the candidate count, the error, the time taken."""
    count = 0 if screened.analysis is None else len(screened.analysis.candidates)
    return count, screened.error, screened.seconds


def _candidate_block(screened: _Screened, start: int, stop: int, settings: _Settings) -> tuple[Any, str | None, float]:
    """Candidates ``start:stop`` of a split object: the same computation as the whole table, on a slice of it."""
    began = time.perf_counter()
    analysis = screened.analysis
    assert analysis is not None  # blocks are only planned for objects that screened
    try:
        combinations = analysis.candidates.combinations[start:stop]
        block = dataclasses.replace(
            analysis, candidates=CandidateList(analysis.polygon, combinations, analysis.mu, None, "enumerate")
        )
        table = settings.table(block)
    except (Exception, MemoryError) as exn:
        return None, _reason(exn), time.perf_counter() - began
    return _candidates_table([(screened.item.id, table)], settings), None, time.perf_counter() - began


# ------------------------------------------------------------------------------------ the dataset
def _settings(fingers: Any, mu: Any, closure: bool, plan: str | None) -> _Settings:
    if isinstance(fingers, bool) or not isinstance(fingers, int | np.integer) or int(fingers) < 2:
        raise InvalidInput(f"fingers must be an integer >= 2, got {fingers!r}")
    if mu is not None:
        if isinstance(mu, bool) or not isinstance(mu, int | float | np.floating | np.integer):
            raise InvalidInput(f"mu must be a number or None, got {mu!r}")
        mu = float(mu)
        if not math.isfinite(mu) or not 0 <= mu <= MU_MAX:
            raise InvalidInput(f"mu must be a finite number between 0 and {MU_MAX:g}, got {mu:g}")
    if plan is not None and plan not in OBJECTIVES:
        raise InvalidInput(f"plan must be one of {', '.join(OBJECTIVES)} or None, got {plan!r}")
    return _Settings(int(fingers), mu, bool(closure), plan)


def _entries(problems: Any) -> list[DatasetEntry]:
    if isinstance(problems, str | os.PathLike):
        return read_dataset(problems)
    if isinstance(problems, Problem | DatasetEntry | Polygon | bytes) or not isinstance(problems, Iterable):
        raise InvalidInput(f"problems must be a path or an iterable of Problem, got {type(problems).__name__}")
    entries = []
    for index, problem in enumerate(problems):
        if isinstance(problem, DatasetEntry):
            entries.append(problem)
        elif isinstance(problem, Problem):
            entries.append(DatasetEntry(id=problem.id or str(index), source=f"item {index}", problem=problem))
        elif isinstance(problem, Polygon):
            vertices = problem.vertices.tolist()
            entries.append(DatasetEntry(id=str(index), source=f"item {index}", problem=Problem(vertices, None, None)))
        else:
            raise InvalidInput(f"item {index} of problems is a {type(problem).__name__}, not a Problem")
    return entries


def _items(entries: Sequence[DatasetEntry]) -> list[_Item]:
    """The workers' items, after refusing duplicate ids (they join the tables and key the resume)."""
    first: dict[str, str] = {}
    items = []
    for entry in entries:
        if entry.id in first:
            raise InvalidInput(
                f"duplicate id {entry.id!r} ({first[entry.id]} and {entry.source}): every object needs its own id"
            )
        first[entry.id] = entry.source
        problem = entry.problem
        if problem is None:
            items.append(_Item(entry.id, None, None, entry.error or "no problem"))
            continue
        try:
            vertices = np.array(problem.vertices, dtype=float)
        except (TypeError, ValueError, OverflowError):
            items.append(_Item(entry.id, None, problem.mu, "vertices must be [x, y] pairs of numbers"))
            continue
        vertices.setflags(write=False)
        items.append(_Item(entry.id, vertices, problem.mu, None))
    return items


@dataclass(frozen=True)
class _Partition:
    index: int
    start: int
    stop: int
    split: bool

    @property
    def size(self) -> int:
        return self.stop - self.start


def _cost(item: _Item, settings: _Settings) -> int:
    """Edge combinations to screen, the work of an object (a refused one costs only the floor)."""
    edges = item.edges
    if item.error is not None or edges is None or edges < settings.fingers:
        return _COST_FLOOR
    combinations = math.comb(edges, settings.fingers)
    if combinations > COMBINATION_LIMITS["closed-form"]:
        return _COST_FLOOR  # refused at once
    return max(combinations, _COST_FLOOR) * (PLAN_COST if settings.plan is not None else 1)


def _layout(items: Sequence[_Item], settings: _Settings, partition_cost: int, split_cost: int) -> list[_Partition]:
    """Consecutive objects in partitions of about ``partition_cost``; costlier objects alone, split."""
    partitions: list[_Partition] = []
    start, cost = 0, 0

    def close(stop: int, split: bool = False) -> None:
        partitions.append(_Partition(len(partitions), start, stop, split))

    for index, item in enumerate(items):
        item_cost = _cost(item, settings)
        if item_cost > split_cost:
            if index > start:
                close(index)
            start = index
            close(index + 1, split=True)
            start, cost = index + 1, 0
            continue
        cost += item_cost
        if cost >= partition_cost or index + 1 - start >= _MAX_PARTITION_OBJECTS:
            close(index + 1)
            start, cost = index + 1, 0
    if start < len(items) or not partitions:
        close(len(items))  # an empty dataset is one empty partition, so the tables have parts and a schema
    return partitions


def _fingerprint(items: Sequence[_Item], settings: _Settings, layout: Sequence[_Partition], block: int) -> str:
    """A digest of the dataset, the options and the partitions: a resumed run must match it."""
    digest = hashlib.sha256()
    header = {
        "format": _FORMAT,
        "settings": dataclasses.asdict(settings),
        "block": block,
        "layout": [[p.start, p.stop, p.split] for p in layout],
    }
    digest.update(json.dumps(header, sort_keys=True).encode())
    for item in items:
        digest.update(json.dumps([item.id, item.mu, item.error]).encode())
        if item.vertices is not None:
            digest.update(np.ascontiguousarray(item.vertices, dtype="<f8").tobytes())
        digest.update(b"\x00")
    return digest.hexdigest()


# ------------------------------------------------------------------------------------ where results go
class _MemoryStore:
    """Results kept in memory (no ``out``)."""

    def __init__(self, settings: _Settings) -> None:
        self.settings = settings
        self.parts: dict[int, tuple[Any, Any]] = {}

    def prepare(self, layout: Sequence[_Partition], fingerprint: str, resume: bool) -> list[_Partition]:
        return list(layout)

    def write(self, partition: _Partition, objects: Any, candidates: Any) -> None:
        self.parts[partition.index] = (objects, candidates)

    def finish(self, layout: Sequence[_Partition], single_file: bool) -> None:
        pass

    def objects(self, layout: Sequence[_Partition]) -> Any:
        pa, _ = _arrow()
        return pa.concat_tables([self.parts[p.index][0] for p in layout]).combine_chunks()

    def candidates(self, layout: Sequence[_Partition]) -> Any:
        pa, _ = _arrow()
        return pa.concat_tables([self.parts[p.index][1] for p in layout])

    def errors_in(self, partitions: Sequence[_Partition]) -> int:
        return 0  # nothing is done before a run in memory


class _ParquetStore:
    """Results in ``out``: a directory of Parquet parts per table, written atomically, and a manifest."""

    def __init__(self, out: Path, settings: _Settings) -> None:
        self.out = out
        self.settings = settings

    def part(self, kind: str, index: int) -> Path:
        return self.out / kind / f"part-{index:06d}.parquet"

    def _single(self) -> bool:
        return (self.out / OBJECTS).is_file() and (self.out / CANDIDATES).is_file()

    def prepare(self, layout: Sequence[_Partition], fingerprint: str, resume: bool) -> list[_Partition]:
        """Check ``out`` and write the manifest; the partitions still to compute."""
        out = self.out
        if out.exists() and not out.is_dir():
            raise InvalidInput(f"--out {out} exists and is not a directory")
        manifest = out / MANIFEST
        if manifest.exists():
            recorded = parse_json(read_text(manifest, what="batch manifest"), str(manifest))
            if not resume:
                raise InvalidInput(
                    f"{out} already holds batch results; pass --resume to finish or reuse them, or choose another --out"
                )
            if not isinstance(recorded, dict) or recorded.get("fingerprint") != fingerprint:
                raise InvalidInput(
                    f"{out} holds the results of another dataset or other options: --resume needs the same INPUT, "
                    "--fingers, --mu, --closure and --plan (or choose another --out)"
                )
            self._recover()
            if recorded.get("complete") and self._single():
                return []
        else:
            for kind in (OBJECTS, CANDIDATES):
                if (out / kind).exists():
                    raise InvalidInput(
                        f"{out / kind} exists but was not written by graspregion batch (no {MANIFEST}); "
                        "choose another --out"
                    )
            if not out.exists():
                if not out.parent.is_dir():
                    raise InvalidInput(f"cannot write {out}: directory {out.parent} does not exist")
                try:
                    out.mkdir()
                except OSError as exn:
                    raise InvalidInput(f"cannot create {out}: {exn.strerror or exn}") from None
            self._manifest(layout, fingerprint, complete=False)
        if self._single():  # a completed single-file run whose manifest was not marked: nothing to redo
            return []
        for kind in (OBJECTS, CANDIDATES):
            try:
                (out / kind).mkdir(exist_ok=True)
            except OSError as exn:
                raise InvalidInput(f"cannot create {out / kind}: {exn.strerror or exn}") from None
        return [partition for partition in layout if not self.done(partition)]

    def _manifest(self, layout: Sequence[_Partition], fingerprint: str, *, complete: bool) -> None:
        from . import __version__

        write_json(
            {
                "format": _FORMAT,
                "graspregion": __version__,
                "fingerprint": fingerprint,
                "settings": dataclasses.asdict(self.settings),
                "objects": layout[-1].stop if layout else 0,
                "partitions": len(layout),
                "complete": complete,
            },
            self.out / MANIFEST,
        )

    def _recover(self) -> None:
        """Finish or undo a merge (``single_file``) that was interrupted between its renames."""
        for kind in (OBJECTS, CANDIDATES):
            hidden = self.out / f".{kind}.parts"
            if hidden.is_dir():
                if (self.out / kind).is_file():
                    shutil.rmtree(hidden, ignore_errors=True)
                else:
                    os.replace(hidden, self.out / kind)

    def done(self, partition: _Partition) -> bool:
        _, pq = _arrow()
        objects, candidates = self.part(OBJECTS, partition.index), self.part(CANDIDATES, partition.index)
        if not (objects.is_file() and candidates.is_file()):
            return False
        try:
            return bool(pq.read_metadata(objects).num_rows == partition.size)
        except (OSError, ValueError):  # unreadable: computed again
            return False

    def errors_in(self, partitions: Sequence[_Partition]) -> int:
        """Error rows among these finished partitions."""
        _, pq = _arrow()
        if self._single():
            paths = [self.out / OBJECTS]
        else:
            paths = [self.part(OBJECTS, partition.index) for partition in partitions]
        statuses = [pq.read_table(path, columns=["status"]).column("status").to_pylist() for path in paths]
        return int(sum(status == "error" for column in statuses for status in column))

    def write(self, partition: _Partition, objects: Any, candidates: Any) -> None:
        # Candidates first: an objects part is the sign that its partition is complete.
        self._write_table(candidates, self.part(CANDIDATES, partition.index))
        self._write_table(objects, self.part(OBJECTS, partition.index))

    @staticmethod
    def _write_table(table: Any, path: Path) -> None:
        _, pq = _arrow()
        with atomic_output(path) as stream:
            pq.write_table(table, stream)

    def _read(self, kind: str, layout: Sequence[_Partition], schema: Any) -> Any:
        pa, pq = _arrow()
        if (self.out / kind).is_file():
            return pq.read_table(self.out / kind, schema=schema)
        return pa.concat_tables([pq.read_table(self.part(kind, p.index), schema=schema) for p in layout])

    def objects(self, layout: Sequence[_Partition]) -> Any:
        return self._read(OBJECTS, layout, objects_schema()).combine_chunks()

    def candidates(self, layout: Sequence[_Partition]) -> Any:
        return self._read(CANDIDATES, layout, candidates_schema(self.settings.closure, self.settings.plan))

    def finish(self, layout: Sequence[_Partition], single_file: bool) -> None:
        fingerprint = json.loads((self.out / MANIFEST).read_text())["fingerprint"]
        if single_file and not self._single():
            self._merge(OBJECTS, layout, objects_schema())
            self._merge(CANDIDATES, layout, candidates_schema(self.settings.closure, self.settings.plan))
        self._manifest(layout, fingerprint, complete=True)

    def _merge(self, kind: str, layout: Sequence[_Partition], schema: Any) -> None:
        """Replace the directory of parts by one file: written beside it, then swapped in by renames."""
        _, pq = _arrow()
        merged = self.out / f".{kind}.merged"
        with atomic_output(merged) as stream:
            writer = pq.ParquetWriter(stream, schema)
            for partition in layout:
                writer.write_table(pq.read_table(self.part(kind, partition.index), schema=schema))
            writer.close()
        hidden = self.out / f".{kind}.parts"
        os.replace(self.out / kind, hidden)
        os.replace(merged, self.out / kind)
        shutil.rmtree(hidden, ignore_errors=True)


# ------------------------------------------------------------------------------------ the cluster
def _default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


#: Dask settings for the workers of the local cluster :func:`dask_client` starts. Dask's nanny sets
#: ``MALLOC_TRIM_THRESHOLD_=65536`` in its workers by default; setting it at all turns off glibc's
#: dynamic mmap threshold, so every numpy array above 128 KiB is mapped and unmapped anew, and
#: graspregion's analyses take about 30% more CPU (measured: 3.7 s against 2.9 s on 60 objects, with
#: six times the page faults). ``None`` leaves glibc's default. The statistical profiler feeds the
#: dashboard's profile page and costs about 5% more; it is off too. See docs/datasets.md for
#: applying the same to an external cluster.
_LOCAL_WORKER_CONFIG: dict[str, Any] = {
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    "distributed.worker.profile.enabled": False,
}


@contextlib.contextmanager
def dask_client(scheduler: str | None = None, *, workers: int | None = None, timeout: float = 30.0) -> Iterator[Any]:
    """A :class:`distributed.Client`: of the scheduler at ``scheduler``, or of a new :class:`distributed.LocalCluster`.

    The local cluster has ``workers`` processes of one thread each (default: one per core) and
    is closed at the end of the ``with`` block; a scheduler's cluster is left running.

    Raises
    ------
    InvalidInput
        When the scheduler cannot be reached, or has no worker within ``timeout`` seconds; when
        dask or distributed is not installed.
    """
    distributed = _require("distributed")
    if scheduler is not None:
        _check_address(scheduler)
        try:
            client = distributed.Client(scheduler, timeout=timeout)
        except Exception as exn:  # a malformed address or an unreachable scheduler: one line
            raise InvalidInput(f"cannot connect to the Dask scheduler at {scheduler}: {_first_line(exn)}") from None
        try:
            try:
                client.wait_for_workers(1, timeout=timeout)
            except TimeoutError:
                raise InvalidInput(f"the Dask scheduler at {scheduler} has no workers (waited {timeout:g} s)") from None
            yield client
        finally:
            client.close()
        return
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InvalidInput(f"workers must be a positive integer, got {workers!r}")
    with _sigint_ignored(), _require("dask").config.set(_LOCAL_WORKER_CONFIG):
        cluster = distributed.LocalCluster(
            n_workers=workers or _default_workers(),
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",  # any free port: two runs on one machine must not collide
            silence_logs=logging.ERROR,
        )
    try:
        client = distributed.Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


@contextlib.contextmanager
def _sigint_ignored() -> Iterator[None]:
    """SIGINT ignored while the local workers start, so that they inherit it.

    Ctrl-C in a terminal reaches the whole process group: this way it stops only the client,
    which then closes the cluster, instead of printing a traceback from every worker.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _check_address(scheduler: str) -> None:
    """Refuse a malformed address before a client is made (a half-made client complains at exit)."""
    addressing = _require("distributed.comm.addressing")
    registry = _require("distributed.comm.registry")
    if not isinstance(scheduler, str) or not scheduler.strip():
        raise InvalidInput(f"a scheduler address is tcp://host:port, got {scheduler!r}")
    try:
        scheme, location = addressing.parse_address(scheduler)
        registry.get_backend(scheme)
        if scheme in ("tcp", "tls", "ws", "wss"):
            addressing.parse_host_port(location)
    except (ValueError, TypeError) as exn:
        raise InvalidInput(f"cannot connect to the Dask scheduler at {scheduler}: {_first_line(exn)}") from None


def dashboard_link(client: Any) -> str | None:
    """The address of the Dask dashboard of ``client``'s scheduler, or None when it serves none."""
    try:
        services = client.scheduler_info().get("services", {})
        # The scheduler's HTTP server runs without bokeh too, but the dashboard pages need it.
        has_bokeh = client.run_on_scheduler(lambda: importlib.util.find_spec("bokeh") is not None)
    except Exception:  # an old scheduler or a refused call: no dashboard to report
        return None
    if "dashboard" not in services or not has_bokeh:
        return None
    return str(client.dashboard_link)


@contextlib.contextmanager
def _client_for(client: Any, workers: int | None) -> Iterator[Any]:
    if client is None:
        distributed = _require("distributed")
        try:
            existing = distributed.default_client()
        except ValueError:
            existing = None
        if existing is not None:
            yield existing
            return
        with dask_client(workers=workers) as local:
            yield local
        return
    if isinstance(client, str):
        with dask_client(client) as remote:
            yield remote
        return
    if not hasattr(client, "submit"):
        raise InvalidInput(f"client must be a distributed.Client, a scheduler address or None, got {client!r}")
    yield client


def _first_line(exn: BaseException) -> str:
    text = str(exn).strip()
    return text.splitlines()[0] if text else type(exn).__name__


# ------------------------------------------------------------------------------------ running it
@dataclass
class _Split:
    """A split object in flight: its screening future, then its blocks as they come back."""

    screened: Any
    seconds: float = 0.0
    count: int = 0
    blocks: dict[int, Any] = dataclasses.field(default_factory=dict)
    remaining: int = 0
    error: str | None = None


@dataclass
class _Isolated:
    """A partition retried object by object after its task killed workers."""

    results: dict[int, tuple[Any, Any]] = dataclasses.field(default_factory=dict)


class _Driver:
    """Computes partitions on a cluster and hands each one, complete, to ``emit``.

    Tasks are submitted in a window of a few per worker thread, so that the scheduler never
    holds the whole dataset, and collected with :class:`distributed.as_completed` in whatever
    order they finish.
    """

    def __init__(
        self,
        client: Any,
        items: Sequence[_Item],
        settings: _Settings,
        block: int,
        emit: Callable[[_Partition, Any, Any], None],
    ) -> None:
        self.distributed = _require("distributed")
        self.client, self.items, self.settings, self.block, self.emit = client, items, settings, block, emit
        self.token = secrets.token_hex(4)
        self.counter = itertools.count()
        self.stream = self.distributed.as_completed(loop=client.loop)
        self.tags: dict[str, tuple[str, _Partition, int]] = {}
        self.futures: dict[str, Any] = {}
        self.splits: dict[int, _Split] = {}
        self.isolated: dict[int, _Isolated] = {}
        self.window = max(8, 3 * sum(client.nthreads().values()))

    def run(self, todo: Sequence[_Partition]) -> None:
        queue = deque(todo)
        try:
            while queue and len(self.tags) < self.window:
                self.start(queue.popleft())
            for future in self.stream:
                kind, partition, slot = self.tags.pop(future.key)
                del self.futures[future.key]
                if future.status == "error" and isinstance(future.exception(), self.distributed.KilledWorker):
                    self.killed(kind, partition, slot)
                else:
                    self.handle(kind, partition, slot, _result(future))
                while queue and len(self.tags) < self.window:
                    self.start(queue.popleft())
        finally:
            if self.futures:  # interrupted: the cluster need not finish what nobody will collect
                with contextlib.suppress(Exception):
                    self.client.cancel(list(self.futures.values()))

    def submit(self, kind: str, partition: _Partition, slot: int, function: Callable[..., Any], *args: Any) -> Any:
        key = f"graspregion-batch-{self.token}-{partition.index}-{kind}-{next(self.counter)}"
        future = self.client.submit(function, *args, key=key, pure=False, priority=1 if partition.split else 0)
        self.tags[future.key] = (kind, partition, slot)
        self.futures[future.key] = future
        self.stream.add(future)
        return future

    def start(self, partition: _Partition) -> None:
        chunk = list(self.items[partition.start : partition.stop])
        if partition.split:
            screened = self.submit("screen", partition, 0, _screen_object, chunk[0], self.settings)
            self.splits[partition.index] = _Split(screened)
            # The summary, not the analysis, comes back: the analysis stays on the cluster for the blocks.
            self.submit("summary", partition, 0, _screened_summary, screened)
        else:
            self.submit("partition", partition, 0, _analyze_partition, chunk, self.settings)

    def handle(self, kind: str, partition: _Partition, slot: int, result: Any) -> None:
        if kind == "partition":
            self.emit(partition, *result)
        elif kind == "single":
            self.single_done(partition, slot, result)
        elif kind == "summary":
            count, error, seconds = result
            split = self.splits[partition.index]
            split.count, split.error, split.seconds = count, error, seconds
            starts = range(0, count, self.block) if error is None else range(0)
            split.remaining = len(starts)
            for number, first in enumerate(starts):
                stop = min(first + self.block, count)
                self.submit("block", partition, number, _candidate_block, split.screened, first, stop, self.settings)
            if not split.remaining:
                self.split_done(partition)
        elif kind == "block":
            table, error, seconds = result
            split = self.splits[partition.index]
            split.blocks[slot] = table
            split.seconds += seconds
            split.error = split.error or error
            split.remaining -= 1
            if not split.remaining:
                self.split_done(partition)
        # "screen" futures are never collected on their own: their summary and blocks depend on them.

    def killed(self, kind: str, partition: _Partition, slot: int) -> None:
        """A task killed workers each time it ran: isolate the object that did it, keep the others."""
        if kind == "partition" and partition.size > 1:
            self.isolated[partition.index] = _Isolated()
            for offset in range(partition.size):
                item = self.items[partition.start + offset]
                self.submit("single", partition, offset, _analyze_partition, [item], self.settings)
        elif kind in ("partition", "single"):
            self.single_done(partition, slot, self.died(partition.start + slot))
        else:  # a split object: the whole object is an error row
            split = self.splits[partition.index]
            split.error = split.error or _WORKER_DIED
            if kind == "block":
                split.remaining -= 1
                if not split.remaining:
                    self.split_done(partition)
            elif kind == "summary":
                split.remaining = 0
                self.split_done(partition)

    def died(self, index: int) -> tuple[Any, Any]:
        row = _row(self.items[index], self.settings, None, None, _WORKER_DIED)
        return _objects_table([row]), candidates_schema(self.settings.closure, self.settings.plan).empty_table()

    def single_done(self, partition: _Partition, slot: int, result: tuple[Any, Any]) -> None:
        if partition.size == 1 and partition.index not in self.isolated:
            self.emit(partition, *result)
            return
        isolated = self.isolated[partition.index]
        isolated.results[slot] = result
        if len(isolated.results) == partition.size:
            pa, _ = _arrow()
            ordered = [isolated.results[k] for k in range(partition.size)]
            del self.isolated[partition.index]
            self.emit(
                partition,
                pa.concat_tables([objects for objects, _ in ordered]).combine_chunks(),
                pa.concat_tables([candidates for _, candidates in ordered]),
            )

    def split_done(self, partition: _Partition) -> None:
        pa, _ = _arrow()
        split = self.splits.pop(partition.index)
        item = self.items[partition.start]
        schema = candidates_schema(self.settings.closure, self.settings.plan)
        if split.error is not None:
            seconds = None if split.error == _WORKER_DIED else split.seconds
            row = _row(item, self.settings, seconds, None, split.error)
            self.emit(partition, _objects_table([row]), schema.empty_table())
            return
        tables = [split.blocks[k] for k in range(len(split.blocks))] or [schema.empty_table()]
        candidates = pa.concat_tables(tables)
        row = _row(item, self.settings, split.seconds, candidates.num_rows, None)
        self.emit(partition, _objects_table([row]), candidates)


_WORKER_DIED = "WorkerDied: the workers computing this object died each time (out of memory?)"


def _result(future: Any) -> Any:
    """A task's result; a failure outside graspregion's own (which are rows) stops the run, in one line."""
    if future.status == "cancelled":
        raise GraspRegionError(
            "the Dask scheduler cancelled the batch's tasks (was it restarted?); rerun with --resume"
        )
    try:
        return future.result()
    except Exception as exn:
        raise GraspRegionError(
            f"a Dask task of the batch failed outside graspregion ({type(exn).__name__}: {_first_line(exn)}); "
            "do the workers have graspregion installed?"
        ) from None


@dataclass(frozen=True)
class DatasetResult:
    """What :func:`analyze_dataset` gives: the two tables, and what this run computed.

    Unpacks as ``objects, candidates = analyze_dataset(...)``.

    Attributes
    ----------
    objects
        The objects table (:func:`objects_schema`), in input order.
    partitions, computed, skipped
        Partitions of the dataset; computed by this run; found already done (``resume``).
    out
        Where the tables were written, or None.
    """

    objects: Any
    partitions: int
    computed: int
    skipped: int
    out: Path | None
    _candidates: Callable[[], Any] = dataclasses.field(repr=False)

    @property
    def candidates(self) -> Any:
        """The candidates table (:func:`candidates_schema`), in input order (read from ``out`` when it was written)."""
        return self._candidates()

    @property
    def errors(self) -> int:
        """Objects whose status is ``error``."""
        return int(sum(status == "error" for status in self.objects.column("status").to_pylist()))

    def __iter__(self) -> Iterator[Any]:
        yield self.objects
        yield self.candidates


def analyze_dataset(
    problems: str | os.PathLike[str] | Iterable[Problem | DatasetEntry | Polygon],
    fingers: int,
    mu: float | None = None,
    *,
    client: Any = None,
    workers: int | None = None,
    out: str | os.PathLike[str] | None = None,
    closure: bool = False,
    plan: str | None = None,
    resume: bool = False,
    single_file: bool = False,
    progress: BatchProgress | None = None,
    on_client: Callable[[Any], None] | None = None,
    partition_cost: int = PARTITION_COST,
    split_cost: int = SPLIT_COST,
    block_candidates: int = BLOCK_CANDIDATES,
) -> DatasetResult:
    """Analyse every object of a dataset on Dask; the objects and candidates tables.

    Parameters
    ----------
    problems
        A dataset path (:func:`graspregion.io.read_dataset`: a directory of problem files, a JSON
        Lines file, a GeoJSON FeatureCollection), or an iterable of :class:`~graspregion.io.Problem`
        (an id-less one gets its position as id), :class:`~graspregion.io.DatasetEntry` or
        :class:`~graspregion.polygon.Polygon` (with ``mu``).
    fingers
        Number of fingers, ``>= 2``; an object with fewer edges is an error row.
    mu
        Friction for every object, overriding theirs (as ``--mu`` does); None: each object's own,
        and an object without one is an error row.
    client
        A :class:`distributed.Client`, a scheduler address (``"tcp://host:port"``), or None: the
        current default client if there is one, else a :class:`distributed.LocalCluster` of
        ``workers`` processes (default: one per core), closed at the end.
    out
        A directory to write ``objects.parquet`` and ``candidates.parquet`` in (see the module
        docstring); None keeps the tables in memory only.
    closure
        Add each candidate's ``force_closure_volume``.
    plan
        An objective of :func:`graspregion.optimal_placement` (``"min-force"``, ``"epsilon-l1"``,
        ``"epsilon-linf"``): add each candidate's optimal ``placement`` and its ``value``.
    resume
        Finish the run that wrote ``out``: compute only the partitions that are missing. Without
        it, an ``out`` holding results is refused.
    single_file
        Merge each table's parts into one Parquet file at the end.
    progress
        ``progress(done, total, errors)`` in objects, after each partition.
    on_client
        Called with the client once the cluster is ready (before any task), e.g. to print the
        dashboard address. Not called when there is nothing to compute.
    partition_cost, split_cost, block_candidates
        How the work is cut (see the module docstring); the defaults suit objects of up to a few
        hundred edges.

    Returns
    -------
    DatasetResult
        ``objects, candidates = analyze_dataset(...)``; the candidates of objects in error are absent.

    Raises
    ------
    InvalidInput
        For bad arguments, an unreadable dataset (as opposed to an unreadable object: a row),
        duplicate ids, an ``out`` holding other results, a cluster that cannot be reached.
    KeyboardInterrupt
        On Ctrl-C; the partitions written so far stay, and ``resume=True`` finishes the run.
    """
    settings = _settings(fingers, mu, closure, plan)
    for name, value in (
        ("partition_cost", partition_cost),
        ("split_cost", split_cost),
        ("block_candidates", block_candidates),
    ):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise InvalidInput(f"{name} must be a positive integer, got {value!r}")
    _arrow()  # fail now, not after reading, when pyarrow is missing
    items = _items(_entries(problems))
    layout = _layout(items, settings, partition_cost, split_cost)
    block = max(1, block_candidates // (PLAN_COST if settings.plan is not None else 1))
    store: _MemoryStore | _ParquetStore = _MemoryStore(settings) if out is None else _ParquetStore(Path(out), settings)
    todo = store.prepare(layout, _fingerprint(items, settings, layout, block), resume)
    pending = {partition.index for partition in todo}
    total = len(items)
    done = sum(p.size for p in layout if p.index not in pending)
    errors = store.errors_in([p for p in layout if p.index not in pending])

    def emit(partition: _Partition, objects: Any, candidates: Any) -> None:
        nonlocal done, errors
        if objects.num_rows != partition.size:  # pragma: no cover - a partition's rows are its objects
            raise GraspRegionError(f"partition {partition.index} came back with {objects.num_rows} rows")
        store.write(partition, objects, candidates)
        done += partition.size
        errors += int(sum(status == "error" for status in objects.column("status").to_pylist()))
        if progress is not None:
            progress(done, total, errors)

    if progress is not None:
        progress(done, total, errors)
    empty = [p for p in todo if not p.size]
    for partition in empty:  # an empty dataset: empty tables, without a cluster
        emit(partition, _objects_table([]), candidates_schema(settings.closure, settings.plan).empty_table())
    work = [p for p in todo if p.size]
    if work:
        with _client_for(client, workers) as dask:
            if on_client is not None:
                on_client(dask)
            _Driver(dask, items, settings, block, emit).run(work)
    store.finish(layout, single_file)
    return DatasetResult(
        objects=store.objects(layout),
        partitions=len(layout),
        computed=len(todo),
        skipped=len(layout) - len(todo),
        out=None if out is None else Path(out),
        _candidates=lambda: store.candidates(layout),
    )
