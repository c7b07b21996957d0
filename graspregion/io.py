"""Reading problem files and datasets, and writing results.

A problem file is a JSON object ``{"vertices": [[x, y], ...], "mu": 0.5}``; ``mu``, ``name`` and
``id`` are optional. GeoJSON (a Polygon, a Feature or a FeatureCollection of one Feature) and WKT
(``POLYGON ((x y, ...))``, in a ``.wkt`` file) are read too, and closed rings (the last vertex
repeating the first) are accepted in each. A dataset (:func:`read_dataset`) is a directory of
problem files, a JSON Lines file or a GeoJSON FeatureCollection; an object of it that cannot be
read is an entry saying why, so that the others are still analysed.

Reading is bounded: only regular files are read (a device, a FIFO or a directory is refused
before it is opened), at most 64 MiB, and a JSON object with a repeated key is refused, as an
unknown key is.

Writing is safe for what the path points at:

- a regular file, or a new path, is written atomically: to a temporary file beside it (with
  the target's permissions, or those the umask gives a new file), then renamed over it, so an
  interrupted run never leaves a partial file; a file without write permission is refused;
- a symbolic link is followed: the file it points to is replaced, the link itself stays;
- a character device or a FIFO (``/dev/null``, ``/dev/stdout``) is written directly, never
  replaced; a FIFO that no process reads is refused rather than waited on; anything else (a
  directory, a block device, a socket) is refused;
- the input file is never overwritten (``protect=``).

A destination that cannot be written is an :class:`InvalidInput` naming it and the reason; a
write that fails on the way (a full disk) is a :class:`WriteError`.
"""

from __future__ import annotations

import contextlib
import errno
import io
import json
import math
import os
import re
import secrets
import stat
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from ._deprecation import renamed_keywords
from .analysis import Analysis
from .exceptions import InvalidInput, WriteError

__all__ = [
    "JSON_LINES_SUFFIXES",
    "MAX_FILE_BYTES",
    "PROBLEM_SUFFIXES",
    "DatasetEntry",
    "Problem",
    "analysis_to_dict",
    "atomic_output",
    "candidate_details",
    "candidate_records",
    "candidate_summary",
    "candidate_to_dict",
    "summary_columns",
    "check_writable",
    "load_problem",
    "problem_from_data",
    "problem_from_geojson",
    "problem_from_wkt",
    "polygon_summary",
    "read_dataset",
    "read_text",
    "write_atomically",
    "write_figure",
    "write_json",
]

_ALLOWED_KEYS = ("vertices", "mu", "name", "id")
#: File name endings of problem files: JSON, GeoJSON and WKT (also the files a dataset directory holds).
PROBLEM_SUFFIXES = (".json", ".geojson", ".wkt")
#: File name endings of JSON Lines datasets.
JSON_LINES_SUFFIXES = (".jsonl", ".ndjson")
#: Longest object id.
_MAX_ID_LENGTH = 1000
#: Largest input file read.
MAX_FILE_BYTES = 64 * 1024 * 1024


@dataclass(frozen=True)
class Problem:
    """The contents of a problem file, or one object of a dataset (``id`` None when it has none)."""

    vertices: list[list[float]]
    mu: float | None
    name: str | None
    id: str | None = None


def _reject_constant(token: str) -> None:
    raise InvalidInput(f"{token} is not allowed: numbers must be finite")


def _stat(path: str | os.PathLike[str]) -> os.stat_result:
    """The path's status, without opening it; a missing or unreachable path is bad input."""
    try:
        return os.stat(path)
    except FileNotFoundError:
        raise InvalidInput(f"{path}: no such file or directory") from None
    except OSError as exn:
        raise InvalidInput(f"cannot read {path}: {exn.strerror or exn}") from None


def read_text(path: str | os.PathLike[str], *, what: str = "problem file") -> str:
    """The text of a regular UTF-8 file of at most :data:`MAX_FILE_BYTES`, read without blocking.

    Raises
    ------
    InvalidInput
        When the path is missing, is not a regular file (a directory, a device, a FIFO: refused
        before it is opened, since reading one may never end), is too large, or is not UTF-8.
    """
    where = str(path)
    info = _stat(path)
    if stat.S_ISDIR(info.st_mode):
        raise InvalidInput(f"{where} is a directory, not a {what}")
    if not stat.S_ISREG(info.st_mode):
        raise InvalidInput(f"{where} is not a regular file ({_kind(info.st_mode)}); give a {what}")
    if info.st_size > MAX_FILE_BYTES:
        raise InvalidInput(f"{where} is larger than {MAX_FILE_BYTES // (1024 * 1024)} MiB")
    try:
        with open(path, "rb") as stream:
            raw = stream.read(MAX_FILE_BYTES + 1)
    except OSError as exn:
        raise InvalidInput(f"cannot read {where}: {exn.strerror or exn}") from None
    if len(raw) > MAX_FILE_BYTES:  # it grew while being read
        raise InvalidInput(f"{where} is larger than {MAX_FILE_BYTES // (1024 * 1024)} MiB")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise InvalidInput(f"{where} is not a UTF-8 text file") from None


def _kind(mode: int) -> str:
    for test, name in (
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "not a regular file"


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    result: dict[str, Any] = {}
    for key, value in pairs:
        if key in result:
            raise InvalidInput(f"key {key!r} appears more than once")
        result[key] = value
    return result


def parse_json(text: str, where: str) -> Any:
    """JSON with finite numbers only and no repeated keys, or an :class:`InvalidInput` saying where."""
    if not text.strip():
        raise InvalidInput(f"{where} is empty")
    try:
        return json.loads(text, parse_constant=_reject_constant, object_pairs_hook=_unique_keys)
    except json.JSONDecodeError as exn:
        raise InvalidInput(f"{where} is not valid JSON: {exn.msg} at line {exn.lineno} column {exn.colno}") from None
    except InvalidInput as exn:
        raise InvalidInput(f"{where}: {exn}") from None
    except RecursionError:
        raise InvalidInput(f"{where} is nested too deeply to be a problem file") from None
    except ValueError as exn:  # e.g. an integer literal longer than Python's digit limit
        raise InvalidInput(f"{where} is not valid JSON: {exn}") from None


def load_problem(path: str | os.PathLike[str]) -> Problem:
    """Read and check a problem file: JSON, GeoJSON or WKT.

    A file whose name ends in ``.wkt`` holds a WKT polygon (:func:`problem_from_wkt`). Any other
    holds JSON: a GeoJSON Polygon, Feature, or FeatureCollection of one Feature
    (:func:`problem_from_geojson`; a ``.geojson`` file must be GeoJSON), or a problem object.

    Raises
    ------
    InvalidInput
        When the file is missing, unreadable, not a regular file, not in its format, or not of
        the documented shape; a JSON Lines file is a dataset, not a problem file.
    """
    where = str(path)
    suffix = Path(path).suffix.lower()
    if suffix in JSON_LINES_SUFFIXES:
        raise InvalidInput(f"{where} is a JSON Lines dataset, not a problem file (run it with graspregion batch)")
    text = read_text(path)
    try:
        if suffix == ".wkt":
            return problem_from_wkt(text)
    except InvalidInput as exn:
        raise InvalidInput(f"{where}: {exn}") from None
    data = parse_json(text, where)
    try:
        return problem_from_data(data, geojson=suffix == ".geojson")
    except InvalidInput as exn:
        raise InvalidInput(f"{where}: {exn}") from None


def _problem_from_json(data: Any) -> Problem:
    if not isinstance(data, dict):
        raise InvalidInput("expected a JSON object with a 'vertices' key")
    unknown = sorted(set(data) - set(_ALLOWED_KEYS))
    if unknown:
        raise InvalidInput(f"unknown key {unknown[0]!r} (allowed keys: {', '.join(_ALLOWED_KEYS)})")
    if "vertices" not in data:
        raise InvalidInput("missing key 'vertices'")
    raw = data["vertices"]
    if not isinstance(raw, list):
        raise InvalidInput("'vertices' must be a list of [x, y] pairs")
    vertices = []
    for i, vertex in enumerate(raw):
        if not isinstance(vertex, list) or len(vertex) != 2:
            raise InvalidInput(f"vertex {i} must be a list [x, y] of two numbers, got {_short(vertex)}")
        vertices.append([_finite_number(value, f"vertex {i}") for value in vertex])
    mu = data.get("mu")
    if mu is not None:
        mu = _finite_number(mu, "'mu'")
        if mu < 0:
            raise InvalidInput(f"'mu' must be >= 0, got {mu:g}")
    name = data.get("name")
    if name is not None and not isinstance(name, str):
        raise InvalidInput("'name' must be a string")
    identifier = None if data.get("id") is None else _identifier(data["id"], "'id'")
    return Problem(vertices=vertices, mu=mu, name=name, id=identifier)


def _finite_number(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InvalidInput(f"{what} must contain numbers, got {_short(value)}")
    try:
        number = float(value)
    except OverflowError:
        raise InvalidInput(f"{what} has a number too large to represent") from None
    if not math.isfinite(number):
        raise InvalidInput(f"{what} has a number too large to represent")
    return number


def _short(value: Any) -> str:
    text = json.dumps(value) if not isinstance(value, (dict, list)) or len(str(value)) < 60 else type(value).__name__
    return text if len(text) <= 60 else text[:57] + "..."


def problem_from_data(data: Any, *, geojson: bool = False) -> Problem:
    """A problem from parsed JSON: a GeoJSON object (it has a ``"type"``) or a problem object.

    ``geojson`` refuses anything but GeoJSON (for ``.geojson`` files).

    Raises
    ------
    InvalidInput
        When the data is neither, or not of the documented shape (one line saying why).
    """
    if isinstance(data, dict) and "type" in data:
        return problem_from_geojson(data)
    if geojson:
        raise InvalidInput("expected a GeoJSON object (a Polygon, a Feature or a FeatureCollection) with a 'type'")
    return _problem_from_json(data)


# ---------------------------------------------------------------------------------------- GeoJSON
_GEOJSON_GEOMETRIES = (
    "Point",
    "MultiPoint",
    "LineString",
    "MultiLineString",
    "Polygon",
    "MultiPolygon",
    "GeometryCollection",
)


def problem_from_geojson(data: Any) -> Problem:
    """A problem from GeoJSON (RFC 7946): a Polygon, a Feature of one, or a FeatureCollection of one Feature.

    The Polygon must have one ring and no holes; the ring may be closed (its last position
    repeating the first, as RFC 7946 asks) or not. Positions are ``[x, y]``: a third coordinate
    (altitude) is refused rather than dropped. A Feature's ``properties`` may hold ``id``,
    ``mu`` and ``name``; other properties, ``bbox`` and foreign members are ignored. Without
    ``properties.id`` the Feature's own ``id`` member is the problem's id.

    Raises
    ------
    InvalidInput
        For any other geometry (a MultiPolygon, a LineString, ...), holes, missing or malformed
        coordinates, a Feature without geometry, or a FeatureCollection of more than one Feature
        (that is a dataset: :func:`read_dataset`).
    """
    kind = _geojson_type(data)
    if kind == "FeatureCollection":
        features = _collection_features(data)
        if len(features) != 1:
            raise InvalidInput(
                f"a FeatureCollection of {len(features)} features is a dataset, not one problem "
                "(run it with graspregion batch)"
            )
        return _problem_from_feature(features[0])
    if kind == "Feature":
        return _problem_from_feature(data)
    return Problem(vertices=_polygon_ring(data), mu=None, name=None)


def _geojson_type(data: Any) -> str:
    if not isinstance(data, dict) or not isinstance(data.get("type"), str):
        raise InvalidInput(f"expected a GeoJSON object with a 'type', got {_short(data)}")
    return str(data["type"])


def _collection_features(data: dict[str, Any]) -> list[Any]:
    features = data.get("features")
    if not isinstance(features, list):
        raise InvalidInput("a FeatureCollection needs a 'features' list")
    return features


def _feature_properties(feature: dict[str, Any]) -> dict[str, Any]:
    properties = feature.get("properties")
    if properties is None:
        return {}
    if not isinstance(properties, dict):
        raise InvalidInput("a Feature's 'properties' must be an object or null")
    return properties


def _problem_from_feature(feature: Any) -> Problem:
    kind = _geojson_type(feature)
    if kind != "Feature":
        raise InvalidInput(f"expected a Feature, got a {kind}")
    properties = _feature_properties(feature)
    geometry = feature.get("geometry")
    if geometry is None:
        raise InvalidInput("the Feature has no geometry")
    vertices = _polygon_ring(geometry)
    return Problem(
        vertices=vertices,
        mu=_optional_mu(properties.get("mu"), "property 'mu'"),
        name=_optional_name(properties.get("name"), "property 'name'"),
        id=_feature_id(feature),
    )


def _feature_id(feature: dict[str, Any]) -> str | None:
    """``properties.id``, else the Feature's ``id`` member, else None."""
    properties = _feature_properties(feature)
    if properties.get("id") is not None:
        return _identifier(properties["id"], "property 'id'")
    if feature.get("id") is not None:
        return _identifier(feature["id"], "the Feature's 'id'")
    return None


def _polygon_ring(geometry: Any) -> list[list[float]]:
    kind = _geojson_type(geometry)
    if kind == "MultiPolygon":
        raise InvalidInput("a MultiPolygon is not supported: give each part as its own Polygon")
    if kind in ("Feature", "FeatureCollection"):
        raise InvalidInput(f"expected a Polygon geometry, got a {kind}")
    if kind != "Polygon":
        known = kind in _GEOJSON_GEOMETRIES
        raise InvalidInput(f"a {kind} is not a polygon: give a Polygon" if known else f"unknown GeoJSON type {kind!r}")
    if "coordinates" not in geometry:
        raise InvalidInput("the Polygon has no 'coordinates'")
    rings = geometry["coordinates"]
    if not isinstance(rings, list) or not all(isinstance(ring, list) for ring in rings):
        raise InvalidInput("a Polygon's 'coordinates' must be a list of rings, each a list of [x, y] positions")
    if not rings:
        raise InvalidInput("the Polygon has no ring (empty 'coordinates')")
    if len(rings) > 1:
        holes = len(rings) - 1
        raise InvalidInput(
            f"the Polygon has {holes} hole{'s' if holes > 1 else ''}: graspregion takes polygons without holes"
        )
    vertices = []
    for i, position in enumerate(rings[0]):
        if not isinstance(position, list) or len(position) < 2:
            raise InvalidInput(f"position {i} must be [x, y], got {_short(position)}")
        if len(position) > 2:
            raise InvalidInput(
                f"position {i} has {len(position)} coordinates: graspregion takes planar [x, y] positions"
            )
        vertices.append([_finite_number(value, f"position {i}") for value in position])
    return vertices


# ---------------------------------------------------------------------------------------- WKT
_WKT_TOKEN = re.compile(
    r"\s*(?:(?P<number>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)|(?P<word>[A-Za-z_]+)|(?P<symbol>[(),])|(?P<other>\S))"
)
_WKT_GEOMETRIES = ("POINT", "MULTIPOINT", "LINESTRING", "MULTILINESTRING", "MULTIPOLYGON", "GEOMETRYCOLLECTION")


def problem_from_wkt(text: str) -> Problem:
    """A problem from well-known text: ``POLYGON ((x y, x y, ...))``, one ring, no holes.

    The ring may be closed or not; ``mu`` is not part of WKT (give it with ``--mu``). The parser
    is graspregion's own and strict: ``POLYGON Z``/``M``, ``EMPTY``, holes, other geometries
    (``MULTIPOLYGON`` ...), an SRID prefix and trailing text are each refused with the reason.

    Raises
    ------
    InvalidInput
        For anything else, naming the character where it went wrong.
    """
    tokens = [
        (match.lastgroup or "other", match.group(match.lastgroup or "other"), match.start(match.lastgroup or "other"))
        for match in _WKT_TOKEN.finditer(text)
    ]
    if not tokens:
        raise InvalidInput("the WKT text is empty")
    kind, word, _ = tokens[0]
    keyword = word.upper()
    if kind != "word" or keyword != "POLYGON":
        if keyword == "SRID":
            raise InvalidInput("an SRID prefix (EWKT) is not supported: give POLYGON ((x y, ...))")
        if keyword == "MULTIPOLYGON":
            raise InvalidInput("a MULTIPOLYGON is not supported: give each part as its own POLYGON")
        if keyword in _WKT_GEOMETRIES:
            raise InvalidInput(f"a {keyword} is not a polygon: give POLYGON ((x y, ...))")
        raise InvalidInput(f"expected WKT POLYGON ((x y, ...)), got {_short(word)}")
    position = 1

    def expect(symbol: str) -> None:
        nonlocal position
        if position >= len(tokens):
            raise InvalidInput(f"the WKT polygon ends early: expected {symbol!r}")
        found, value, where = tokens[position]
        if found != "symbol" or value != symbol:
            raise InvalidInput(f"expected {symbol!r} at character {where} of the WKT, got {_short(value)}")
        position += 1

    if position < len(tokens) and tokens[position][0] == "word":
        modifier = tokens[position][1].upper()
        if modifier == "EMPTY":
            raise InvalidInput("POLYGON EMPTY has no vertices")
        if modifier in ("Z", "M", "ZM"):
            raise InvalidInput(f"POLYGON {modifier} has 3-D or measured coordinates: give planar x y pairs")
    expect("(")
    rings: list[list[list[float]]] = []
    while True:
        expect("(")
        ring: list[list[float]] = []
        while True:
            coordinates = []
            while position < len(tokens) and tokens[position][0] == "number":
                coordinates.append(tokens[position])
                position += 1
            if len(coordinates) < 2 and position < len(tokens) and tokens[position][0] in ("word", "other"):
                _, value, where = tokens[position]
                raise InvalidInput(f"expected a number at character {where} of the WKT, got {_short(value)}")
            if len(coordinates) != 2:
                where = (
                    coordinates[0][2] if coordinates else (tokens[position][2] if position < len(tokens) else len(text))
                )
                raise InvalidInput(
                    f"point {len(ring)} of the WKT polygon (character {where}) has {len(coordinates)} "
                    f"coordinate{'' if len(coordinates) == 1 else 's'}: give planar x y pairs"
                )
            ring.append([_wkt_number(value, len(ring)) for _, value, _ in coordinates])
            if position < len(tokens) and tokens[position][1] == ",":
                position += 1
                continue
            expect(")")
            break
        rings.append(ring)
        if position < len(tokens) and tokens[position][1] == ",":
            position += 1
            continue
        expect(")")
        break
    if position < len(tokens):
        raise InvalidInput(
            f"unexpected {_short(tokens[position][1])} at character {tokens[position][2]} after the polygon"
        )
    if len(rings) > 1:
        holes = len(rings) - 1
        raise InvalidInput(
            f"the WKT polygon has {holes} hole{'s' if holes > 1 else ''}: graspregion takes polygons without holes"
        )
    return Problem(vertices=rings[0], mu=None, name=None)


def _wkt_number(text: str, index: int) -> float:
    number = float(text)
    if not math.isfinite(number):
        raise InvalidInput(f"point {index} of the WKT polygon has a number too large to represent")
    return number


# ---------------------------------------------------------------------------------------- datasets
@dataclass(frozen=True)
class DatasetEntry:
    """One object of a dataset (:func:`read_dataset`): its problem, or the one-line reason it could not be read.

    Attributes
    ----------
    id
        The object's id (see :func:`read_dataset` for where it comes from).
    source
        Where it was read: a file name, ``"line 7"`` or ``"feature 3"``.
    problem
        The problem, or None when it could not be read.
    error
        Why it could not be read (one line), or None.
    """

    id: str
    source: str
    problem: Problem | None = None
    error: str | None = None


def read_dataset(path: str | os.PathLike[str]) -> list[DatasetEntry]:
    """The objects of a dataset, in order; an object that cannot be read is an entry saying why.

    ``path`` is one of:

    - a directory: every problem file in it (names ending in :data:`PROBLEM_SUFFIXES`, not
      hidden, not in subdirectories), sorted by name; an object's id is the file's ``id`` (a
      key of a JSON problem, a GeoJSON Feature's ``properties.id`` or ``id``), else the file
      name without its ending;
    - a JSON Lines file (ending in :data:`JSON_LINES_SUFFIXES`): one problem object or GeoJSON
      Feature per line, each with an ``id``; blank lines are skipped; a line that is not JSON,
      or has no ``id``, is an entry with the reason and the id ``line-<number>``;
    - a GeoJSON FeatureCollection: one object per Feature; the id is ``properties.id``, else the
      Feature's ``id``, else ``feature-<index>`` (counting from 0);
    - any other problem file: a dataset of that one object.

    Ids are strings (an integer id is written in decimal). Whether they are unique is for the
    caller to decide (:func:`graspregion.batch.analyze_dataset` refuses duplicates).

    Raises
    ------
    InvalidInput
        When the dataset itself cannot be read: a missing path, a file that is not a regular
        UTF-8 file, a FeatureCollection that is not valid JSON or is larger than
        :data:`MAX_FILE_BYTES` (a JSON Lines file is read line by line, each line at most that).
    """
    info = _stat(path)
    if stat.S_ISDIR(info.st_mode):
        return _read_directory(Path(path))
    if Path(path).suffix.lower() in JSON_LINES_SUFFIXES:
        return _read_json_lines(Path(path))
    return _read_collection(Path(path))


def _read_directory(directory: Path) -> list[DatasetEntry]:
    try:
        names = sorted(
            entry.name
            for entry in os.scandir(directory)
            if not entry.name.startswith(".")
            and Path(entry.name).suffix.lower() in PROBLEM_SUFFIXES
            and entry.is_file()
        )
    except OSError as exn:
        raise InvalidInput(f"cannot read directory {directory}: {exn.strerror or exn}") from None
    entries = []
    for name in names:
        stem = Path(name).stem
        try:
            problem = load_problem(directory / name)
        except InvalidInput as exn:
            entries.append(DatasetEntry(id=stem, source=name, error=_one_line(exn)))
            continue
        entries.append(DatasetEntry(id=problem.id or stem, source=name, problem=problem))
    return entries


def _read_json_lines(path: Path) -> list[DatasetEntry]:
    where = str(path)
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode):
            raise InvalidInput(f"{where} is not a regular file ({_kind(info.st_mode)}); give a dataset")
        stream = open(path, "rb")  # noqa: SIM115 - closed below, after reading line by line
    except OSError as exn:
        raise InvalidInput(f"cannot read {where}: {exn.strerror or exn}") from None
    entries = []
    with stream:
        number = 0
        while True:
            try:
                raw = stream.readline(MAX_FILE_BYTES + 1)
            except OSError as exn:
                raise InvalidInput(f"cannot read {where}: {exn.strerror or exn}") from None
            if not raw:
                break
            number += 1
            source = f"line {number}"
            if len(raw) > MAX_FILE_BYTES and not raw.endswith(b"\n"):
                while raw and not raw.endswith(b"\n"):  # skip the rest of the line, in bounded pieces
                    raw = stream.readline(MAX_FILE_BYTES)
                message = f"{source} is longer than {MAX_FILE_BYTES // (1024 * 1024)} MiB"
                entries.append(DatasetEntry(id=f"line-{number}", source=source, error=message))
                continue
            try:
                line = raw.decode("utf-8")
            except UnicodeDecodeError:
                entries.append(DatasetEntry(id=f"line-{number}", source=source, error=f"{source} is not UTF-8 text"))
                continue
            if not line.strip():
                continue
            entries.append(_entry_from_line(line, number))
    return entries


def _entry_from_line(line: str, number: int) -> DatasetEntry:
    source = f"line {number}"
    fallback = f"line-{number}"
    try:
        data = parse_json(line, source)
    except InvalidInput as exn:
        return DatasetEntry(id=fallback, source=source, error=_one_line(exn))
    try:
        identifier = _data_id(data)
    except InvalidInput as exn:
        return DatasetEntry(id=fallback, source=source, error=f"{source}: {_one_line(exn)}")
    if identifier is None:
        return DatasetEntry(
            id=fallback, source=source, error=f"{source} has no 'id' (every line of a dataset needs one)"
        )
    try:
        problem = problem_from_data(data)
    except InvalidInput as exn:
        return DatasetEntry(id=identifier, source=source, error=f"{source}: {_one_line(exn)}")
    return DatasetEntry(id=identifier, source=source, problem=problem)


def _data_id(data: Any) -> str | None:
    """The id of a problem object or a GeoJSON Feature, before the rest is checked."""
    if not isinstance(data, dict):
        return None
    if data.get("type") == "Feature":
        return _feature_id(data)
    return None if data.get("id") is None else _identifier(data["id"], "'id'")


def _read_collection(path: Path) -> list[DatasetEntry]:
    where = str(path)
    stem = path.stem
    text = read_text(path, what="dataset")
    if path.suffix.lower() == ".wkt":
        try:
            return [DatasetEntry(id=stem, source=path.name, problem=problem_from_wkt(text))]
        except InvalidInput as exn:
            return [DatasetEntry(id=stem, source=path.name, error=f"{where}: {_one_line(exn)}")]
    try:
        data = parse_json(text, where)
    except InvalidInput as exn:
        hint = "; a JSON Lines dataset needs a name ending in .jsonl" if "Extra data" in str(exn) else ""
        raise InvalidInput(f"{exn}{hint}") from None
    if not (isinstance(data, dict) and data.get("type") == "FeatureCollection"):
        try:
            problem = problem_from_data(data, geojson=path.suffix.lower() == ".geojson")
        except InvalidInput as exn:
            return [DatasetEntry(id=stem, source=path.name, error=f"{where}: {_one_line(exn)}")]
        return [DatasetEntry(id=problem.id or stem, source=path.name, problem=problem)]
    try:
        features = _collection_features(data)
    except InvalidInput as exn:
        raise InvalidInput(f"{where}: {exn}") from None
    entries = []
    for index, feature in enumerate(features):
        source = f"feature {index}"
        identifier = f"feature-{index}"
        try:
            if isinstance(feature, dict):
                identifier = _feature_id(feature) or identifier
            problem = _problem_from_feature(feature)
        except InvalidInput as exn:
            entries.append(DatasetEntry(id=identifier, source=source, error=f"{source}: {_one_line(exn)}"))
            continue
        entries.append(DatasetEntry(id=identifier, source=source, problem=problem))
    return entries


def _identifier(value: Any, what: str) -> str:
    if isinstance(value, bool) or not isinstance(value, (str, int)):
        raise InvalidInput(f"{what} must be a string or an integer, got {_short(value)}")
    text = str(value)
    if not text.strip():
        raise InvalidInput(f"{what} must not be empty")
    if len(text) > _MAX_ID_LENGTH or "\n" in text:
        raise InvalidInput(f"{what} must be one line of at most {_MAX_ID_LENGTH} characters")
    return text


def _optional_mu(value: Any, what: str) -> float | None:
    if value is None:
        return None
    mu = _finite_number(value, what)
    if mu < 0:
        raise InvalidInput(f"{what} must be >= 0, got {mu:g}")
    return mu


def _optional_name(value: Any, what: str) -> str | None:
    if value is not None and not isinstance(value, str):
        raise InvalidInput(f"{what} must be a string")
    return value


def _one_line(exn: BaseException) -> str:
    text = str(exn).strip()
    return text.splitlines()[0] if text else type(exn).__name__


def _array(values: np.ndarray) -> Any:
    return np.asarray(values, dtype=float).tolist()


def candidate_summary(candidate: Any, *, closure: bool = False) -> dict[str, Any]:
    """One candidate's summary: edges, J, volume, box volume and fill (and force-closure volume)."""
    region = candidate.region
    data: dict[str, Any] = {
        "edges": list(candidate.edges),
        "J": int(candidate.span_vectors.shape[1]),
        "volume": region.volume,
        "box_volume": region.box_volume,
        "fill_fraction": region.fill_fraction,
    }
    if closure:
        data["force_closure_volume"] = candidate.force_closure_volume
    return data


def candidate_details(candidate: Any) -> dict[str, Any]:
    """A candidate's span vectors, hyperplanes and pieces with their vertices (what ``--pieces`` adds)."""
    region = candidate.region
    return {
        "span_vectors": _array(candidate.span_vectors),
        "hyperplanes": {"A": _array(region.moment_A), "b": _array(region.moment_b)},
        "lengths": _array(region.lengths),
        "pieces": [
            {
                "label": piece.label,
                "q": piece.q,
                "r": piece.r,
                "side": piece.side,
                "dimension": piece.dim,
                "A": _array(piece.A_ub),
                "b": _array(piece.b_ub),
                "vertices": _array(piece.vertices),
            }
            for piece in region.pieces
        ],
    }


def candidate_to_dict(candidate: Any, *, closure: bool = False) -> dict[str, Any]:
    """Everything about one candidate: the summary, span vectors, hyperplanes and pieces with vertices."""
    return {**candidate_summary(candidate, closure=closure), **candidate_details(candidate)}


#: Names of :meth:`Analysis.table` columns in JSON records (the others keep their names).
_RECORD_NAMES = {"fill": "fill_fraction"}


def candidate_records(
    analysis: Analysis,
    table: Any,
    *,
    pieces: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> Iterator[dict[str, Any]]:
    """One JSON-ready record per row of ``table`` (from :meth:`Analysis.table`, with an ``index`` column).

    Each record holds the row's columns (``fill`` is called ``fill_fraction``, as in
    :func:`candidate_summary`); with ``pieces`` also :func:`candidate_details`, built for that
    candidate and then dropped, so that memory stays bounded however many rows there are.
    Records are made one at a time, as they are asked for.
    """
    if "index" not in table:
        raise InvalidInput("candidate_records needs a table with the 'index' column")
    indices = table["index"].tolist()
    names = [name for name in table if name != "index"]
    candidates = analysis.iter_candidates(indices) if pieces else None
    for row in range(len(indices)):
        record: dict[str, Any] = {}
        for name in names:
            value = table[name][row]
            record[_RECORD_NAMES.get(name, name)] = value.tolist() if isinstance(value, np.ndarray) else value.item()
        if candidates is not None:
            record.update(candidate_details(next(candidates)))
        yield record
        if progress is not None and ((row + 1) % 256 == 0 or row + 1 == len(indices)):
            progress(row + 1, len(indices))


def summary_columns(*, closure: bool = False) -> list[str]:
    """The table columns of a candidate's summary: index, edges, J, volumes and fill (and closure)."""
    return ["index", "edges", "J", "volume", "box_volume", "fill"] + (["force_closure_volume"] if closure else [])


@renamed_keywords(solver="lp_solver")
def analysis_to_dict(
    analysis: Analysis,
    *,
    lp_solver: str | None = None,
    limit: int | None = None,
    closure: bool = False,
    pieces: bool = False,
    sort: str | None = None,
    nonempty: bool = False,
    table: Any = None,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """The result of an analysis, as JSON-ready data.

    Each listed candidate gets its summary (edges, ``J``, volume, box volume, fill fraction; with
    ``closure`` also ``force_closure_volume``), from the batched whole-object path; with
    ``pieces``, also its span vectors, hyperplanes and pieces with vertices. Candidates are listed
    in the order of :meth:`Analysis.table` with ``sort`` and ``nonempty`` (default: candidate
    order, all), or as the rows of ``table`` (which must have the ``index`` column; its other
    columns are what each record holds); ``limit`` lists only the first that many candidates
    and rejected combinations, and ``candidate_count``, ``matching_count`` (after ``nonempty``),
    ``listed_count``, ``rejected_count`` and ``truncated`` say so.
    """
    polygon = analysis.polygon
    if table is None:
        table = analysis.table(summary_columns(closure=closure), sort=sort, nonempty=nonempty, progress=progress)
    matching = table.rows
    shown = table if limit is None else table.head(limit)
    rejected = analysis.rejected if limit is None else analysis.rejected[:limit]
    truncated = limit is not None and (matching > limit or len(analysis.rejected) > limit)
    return {
        "input": {
            "vertices": _array(polygon.vertices),
            "mu": analysis.mu,
            "fingers": analysis.fingers,
            "solver": lp_solver,
        },
        "polygon": polygon_summary(polygon),
        "candidate_count": len(analysis.candidates),
        "sort": sort,
        "nonempty": nonempty,
        "matching_count": matching,
        "listed_count": shown.rows,
        "rejected_count": len(analysis.rejected),
        "truncated": truncated,
        "pieces": pieces,
        "candidates": list(candidate_records(analysis, shown, pieces=pieces, progress=progress)),
        "rejected": [list(edges) for edges in rejected],
    }


def polygon_summary(polygon: Any) -> dict[str, Any]:
    """The polygon's orientation, area and edges (start, direction, length, inward normal), JSON-ready."""
    return {
        "orientation": "counterclockwise" if polygon.is_counterclockwise else "clockwise",
        "area": polygon.area,
        "edges": [
            {
                "index": i,
                "start": _array(polygon.edge_starts[i]),
                "direction": _array(polygon.edge_directions[i]),
                "length": float(polygon.edge_lengths[i]),
                "inward_normal": _array(polygon.inward_normals[i]),
            }
            for i in range(polygon.num_edges)
        ],
    }


def check_writable(path: str | os.PathLike[str], *, protect: Sequence[str | os.PathLike[str]] = ()) -> Path:
    """Where ``path`` would be written (a symbolic link followed), or an :class:`InvalidInput` why not.

    See the module docstring for what each kind of destination gets. ``protect`` lists files
    that must not be overwritten (the input file).
    """
    try:
        target = _resolved(Path(path))
    except OSError as exn:
        raise InvalidInput(f"cannot write {path}: {exn.strerror or exn}") from None
    directory = target.parent
    for guarded in protect:
        if _same_file(target, Path(guarded)):
            raise InvalidInput(f"cannot write {path}: it is the input file {guarded}; refusing to overwrite it")
    try:
        info = os.stat(target)
    except FileNotFoundError:
        info = None
    except OSError as exn:
        raise InvalidInput(f"cannot write {path}: {exn.strerror or exn}") from None
    if info is not None:
        if stat.S_ISDIR(info.st_mode):
            raise InvalidInput(f"cannot write {path}: it is a directory")
        if stat.S_ISCHR(info.st_mode) or stat.S_ISFIFO(info.st_mode):
            return target
        if not stat.S_ISREG(info.st_mode):
            raise InvalidInput(f"cannot write {path}: it is {_kind(info.st_mode)}")
        if not info.st_mode & 0o222:
            raise InvalidInput(f"cannot write {path}: it is read-only")
    if not directory.is_dir():
        raise InvalidInput(f"cannot write {path}: directory {directory} does not exist")
    if not os.access(directory, os.W_OK):
        raise InvalidInput(f"cannot write {path}: directory {directory} is not writable")
    return target


def _resolved(target: Path) -> Path:
    """``target`` with symbolic links followed (the file a link points to is the one written)."""
    if target.is_symlink():
        return Path(os.path.realpath(target))
    return target


def _same_file(first: Path, second: Path) -> bool:
    try:
        return os.path.samefile(first, second)
    except OSError:
        return False


def write_json(data: Any, path: str | os.PathLike[str], *, protect: Sequence[str | os.PathLike[str]] = ()) -> None:
    """Write JSON to ``path`` safely (see the module docstring)."""
    text = json.dumps(data, indent=2, allow_nan=False) + "\n"
    write_atomically(path, text.encode("utf-8"), protect=protect)


def write_figure(
    figure: Any, path: str | os.PathLike[str], *, dpi: int = 120, protect: Sequence[str | os.PathLike[str]] = ()
) -> None:
    """Save a matplotlib figure to ``path`` safely; the format follows the file's extension."""
    target = Path(path)
    fmt = target.suffix.lstrip(".").lower() or "png"
    buffer = io.BytesIO()
    try:
        figure.savefig(buffer, format=fmt, dpi=dpi)
    except ValueError as exn:
        raise InvalidInput(f"cannot write {target}: {exn}") from None
    write_atomically(target, buffer.getvalue(), protect=protect)


#: errno values that mean the write itself failed (the destination was fine): a WriteError.
_WRITE_FAILURES = {errno.ENOSPC, errno.EIO, errno.EDQUOT, errno.EFBIG}


def write_atomically(
    path: str | os.PathLike[str], content: bytes, *, protect: Sequence[str | os.PathLike[str]] = ()
) -> None:
    """Write ``content`` to ``path`` as the module docstring says: atomically for regular files.

    Raises
    ------
    InvalidInput
        When the destination cannot be written (see :func:`check_writable`).
    WriteError
        When writing fails on the way (no space left, an I/O error); no partial file is left.
    """
    with atomic_output(path, protect=protect) as stream:
        stream.write(content)


@contextlib.contextmanager
def atomic_output(
    path: str | os.PathLike[str], *, protect: Sequence[str | os.PathLike[str]] = ()
) -> Iterator[BinaryIO]:
    """A binary stream whose content replaces ``path`` only when the ``with`` block succeeds.

    For streaming output (``analyze --jsonl``): the content goes to a temporary file beside the
    target, which is renamed over it at the end, keeping the target's permissions. If the block
    raises (an error, Ctrl-C, SIGTERM turned into an exception), the temporary file is removed
    and the target is untouched. Character devices and FIFOs are written in place.

    Raises
    ------
    InvalidInput
        When the destination cannot be written (see :func:`check_writable`).
    WriteError
        When writing fails on the way (no space left, an I/O error); no partial file is left.
    """
    target = check_writable(path, protect=protect)
    try:
        info = os.stat(target)
    except FileNotFoundError:
        info = None
    except OSError as exn:
        raise _write_failure(path, exn) from None
    if info is not None and not stat.S_ISREG(info.st_mode):
        with _direct_output(path, target, fifo=stat.S_ISFIFO(info.st_mode)) as stream:
            yield stream
        return
    temporary: Path | None = None
    try:
        try:
            # The name is known before the file exists, so that a SIGTERM or Ctrl-C landing just
            # after its creation (before a later assignment) still removes it.
            for temporary in _temporary_names(target.parent, target.name):
                try:
                    handle = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
                    break
                except FileExistsError:
                    temporary = None  # somebody else's
            else:
                raise InvalidInput(f"cannot create a temporary file in {target.parent}")  # pragma: no cover
            with os.fdopen(handle, "wb") as stream:
                yield stream
            if info is not None:  # keep the target's permissions (and owner, when allowed)
                os.chmod(temporary, stat.S_IMODE(info.st_mode))
                if hasattr(os, "chown"):
                    try:
                        os.chown(temporary, info.st_uid, info.st_gid)
                    except PermissionError:
                        pass
            os.replace(temporary, target)
        except OSError as exn:
            raise _write_failure(path, exn) from None
    except BaseException:
        if temporary is not None:
            temporary.unlink(missing_ok=True)
        raise


@contextlib.contextmanager
def _direct_output(path: str | os.PathLike[str], target: Path, *, fifo: bool) -> Iterator[BinaryIO]:
    """Write a character device or a FIFO in place, never replacing it."""
    flags = os.O_WRONLY | (os.O_NONBLOCK if fifo else 0)
    try:
        handle = os.open(target, flags)
    except OSError as exn:
        if exn.errno == errno.ENXIO:
            raise InvalidInput(f"cannot write {path}: no process is reading the FIFO") from None
        raise _write_failure(path, exn) from None
    if fifo:
        os.set_blocking(handle, True)
    try:
        with os.fdopen(handle, "wb") as stream:
            yield stream
    except OSError as exn:
        raise _write_failure(path, exn) from None


def _write_failure(path: str | os.PathLike[str], exn: OSError) -> Exception:
    reason = exn.strerror or str(exn)
    if exn.errno in _WRITE_FAILURES:
        return WriteError(f"cannot write {path}: {reason}")
    return InvalidInput(f"cannot write {path}: {reason}")


def _temporary_names(directory: Path, name: str) -> Iterator[Path]:
    """Up to 100 new names beside the target, for files created with mode 0666 so that the umask applies.

    (The process-wide umask is never read by changing it: that would race with other threads.)
    The name is shortened if need be, so that a long target name does not make it too long.
    """
    for _ in range(100):
        yield directory / f".{name[:200]}.{secrets.token_hex(6)}.tmp"
