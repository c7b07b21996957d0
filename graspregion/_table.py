"""Plain-text tables for the command line."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike


def format_table(headers: Sequence[str], rows: Sequence[Sequence[object]], *, indent: str = "  ") -> str:
    """Left-aligned text columns under a header row and a rule."""
    cells = [[str(h) for h in headers]] + [[_cell(v) for v in row] for row in rows]
    widths = [max(len(row[k]) for row in cells) for k in range(len(headers))]
    lines = [indent + "  ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)).rstrip() for row in cells]
    lines.insert(1, indent + "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def format_matrix(
    matrix: ArrayLike, *, row_labels: Sequence[str] | None = None, digits: int = 3, indent: str = "  "
) -> str:
    """A numeric matrix, right-aligned, with optional row labels."""
    values = np.atleast_2d(np.asarray(matrix, dtype=float))
    labels = list(row_labels) if row_labels is not None else [""] * len(values)
    label_width = max((len(s) for s in labels), default=0)
    text = [[fixed_point(float(v), digits) for v in row] for row in values]
    width = max((len(v) for row in text for v in row), default=0)
    lines = []
    for label, row in zip(labels, text, strict=True):
        prefix = f"{label.ljust(label_width)}  " if label_width else ""
        lines.append(indent + prefix + "  ".join(v.rjust(width) for v in row))
    return "\n".join(lines)


def _cell(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, tuple):
        return ",".join(str(v) for v in value)
    return str(value)


def fixed_point(value: float, digits: int) -> str:
    """Fixed-point text without a minus sign on values that round to zero."""
    text = f"{value:.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text
