"""Reading problem files and writing results: JSON in, JSON out.

A problem file is a JSON object ``{"vertices": [[x, y], ...], "mu": 0.5}``; ``mu`` and ``name``
are optional. Results are written atomically: to a temporary file beside the target, then
renamed, so an interrupted run never leaves a partial file.
"""

from __future__ import annotations

import io
import json
import math
import os
import secrets
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ._deprecation import renamed_keywords
from .analysis import Analysis
from .exceptions import InvalidInput

__all__ = [
    "Problem",
    "analysis_to_dict",
    "check_writable",
    "load_problem",
    "write_atomically",
    "write_figure",
    "write_json",
]

_ALLOWED_KEYS = ("vertices", "mu", "name")
_MAX_FILE_BYTES = 64 * 1024 * 1024


@dataclass(frozen=True)
class Problem:
    """The contents of a problem file."""

    vertices: list[list[float]]
    mu: float | None
    name: str | None


def _reject_constant(token: str) -> None:
    raise InvalidInput(f"{token} is not allowed: numbers must be finite")


def load_problem(path: str | os.PathLike[str]) -> Problem:
    """Read and check a problem file.

    Raises
    ------
    InvalidInput
        When the file is missing, unreadable, not JSON, or not of the documented shape.
    """
    where = str(path)
    file = Path(path)
    if file.is_dir():
        raise InvalidInput(f"{where} is a directory, not a problem file")
    try:
        if file.stat().st_size > _MAX_FILE_BYTES:
            raise InvalidInput(f"{where} is larger than {_MAX_FILE_BYTES // (1024 * 1024)} MiB")
        text = file.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InvalidInput(f"{where}: no such file") from None
    except UnicodeDecodeError:
        raise InvalidInput(f"{where} is not a UTF-8 text file") from None
    except OSError as exn:
        raise InvalidInput(f"cannot read {where}: {exn.strerror or exn}") from None
    if not text.strip():
        raise InvalidInput(f"{where} is empty")
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exn:
        raise InvalidInput(f"{where} is not valid JSON: {exn.msg} at line {exn.lineno} column {exn.colno}") from None
    except InvalidInput as exn:
        raise InvalidInput(f"{where}: {exn}") from None
    except RecursionError:
        raise InvalidInput(f"{where} is nested too deeply to be a problem file") from None
    except ValueError as exn:  # e.g. an integer literal longer than Python's digit limit
        raise InvalidInput(f"{where} is not a valid problem file: {exn}") from None
    try:
        return _problem_from_json(data)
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
    return Problem(vertices=vertices, mu=mu, name=name)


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


def _array(values: np.ndarray) -> Any:
    return np.asarray(values, dtype=float).tolist()


@renamed_keywords(solver="lp_solver")
def analysis_to_dict(
    analysis: Analysis, *, lp_solver: str | None = None, limit: int | None = None, closure: bool = False
) -> dict[str, Any]:
    """The result of an analysis, as JSON-ready data.

    Each listed candidate's span vectors, hyperplanes, volume and pieces (with vertices) are
    included, which builds its region; with ``closure``, also ``force_closure_volume``
    (:attr:`Candidate.force_closure_volume`). ``limit`` lists only the first that many candidates and
    rejected combinations; ``candidate_count``, ``rejected_count`` and ``truncated`` say so.
    """
    polygon = analysis.polygon
    candidates = []
    shown = analysis.candidates if limit is None else analysis.candidates[:limit]
    for candidate in shown:
        region = candidate.region
        candidates.append(
            {
                "edges": list(candidate.edges),
                "span_vectors": _array(candidate.span_vectors),
                "hyperplanes": {"A": _array(region.moment_A), "b": _array(region.moment_b)},
                "lengths": _array(region.lengths),
                "volume": region.volume,
                "box_volume": region.box_volume,
                "fill_fraction": region.fill_fraction,
                **({"force_closure_volume": candidate.force_closure_volume} if closure else {}),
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
        )
    return {
        "input": {
            "vertices": _array(polygon.vertices),
            "mu": analysis.mu,
            "fingers": analysis.fingers,
            "solver": lp_solver,
        },
        "polygon": {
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
        },
        "candidate_count": len(analysis.candidates),
        "rejected_count": len(analysis.rejected),
        "truncated": limit is not None and max(len(analysis.candidates), len(analysis.rejected)) > limit,
        "candidates": candidates,
        "rejected": [list(edges) for edges in (analysis.rejected if limit is None else analysis.rejected[:limit])],
    }


def check_writable(path: str | os.PathLike[str]) -> Path:
    """The directory ``path`` would be written in; raise InvalidInput when it cannot be."""
    target = Path(path)
    directory = target.parent
    if not directory.is_dir():
        raise InvalidInput(f"cannot write {target}: directory {directory} does not exist")
    if target.is_dir():
        raise InvalidInput(f"cannot write {target}: it is a directory")
    if not os.access(directory, os.W_OK):
        raise InvalidInput(f"cannot write {target}: directory {directory} is not writable")
    return directory


def write_json(data: Any, path: str | os.PathLike[str]) -> None:
    """Write JSON to ``path`` atomically (temporary file in the same directory, then rename)."""
    text = json.dumps(data, indent=2, allow_nan=False) + "\n"
    write_atomically(path, text.encode("utf-8"))


def write_figure(figure: Any, path: str | os.PathLike[str], *, dpi: int = 120) -> None:
    """Save a matplotlib figure to ``path`` atomically; the format follows the file's extension."""
    target = Path(path)
    fmt = target.suffix.lstrip(".").lower() or "png"
    buffer = io.BytesIO()
    try:
        figure.savefig(buffer, format=fmt, dpi=dpi)
    except ValueError as exn:
        raise InvalidInput(f"cannot write {target}: {exn}") from None
    write_atomically(target, buffer.getvalue())


def write_atomically(path: str | os.PathLike[str], content: bytes) -> None:
    """Write ``content`` to a temporary file beside ``path``, then rename it over ``path``."""
    target = Path(path)
    directory = check_writable(target)
    handle, temporary = _new_temporary(directory, target.name)
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(content)
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def _new_temporary(directory: Path, name: str) -> tuple[int, Path]:
    """A new file beside the target, created with mode 0666 so that the process umask applies.

    (The process-wide umask is never read by changing it: that would race with other threads.)
    """
    for _ in range(100):
        candidate = directory / f".{name}.{secrets.token_hex(6)}.tmp"
        try:
            return os.open(candidate, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666), candidate
        except FileExistsError:
            continue
    raise InvalidInput(f"cannot create a temporary file in {directory}")  # pragma: no cover
