"""Edge combinations in lexicographic order, generated in bounded blocks with numpy.

The hot paths never build combinations one at a time: each block is made by repeating and
extending arrays, and blocks are split by prefix so that none holds more than ``max_rows`` rows.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
from numpy.typing import NDArray

__all__ = ["combination_blocks", "all_combinations"]


def all_combinations(start: int, stop: int, k: int) -> NDArray[np.intp]:
    """Every ``k``-combination of ``range(start, stop)``, as rows in lexicographic order."""
    if k == 0:
        return np.zeros((1, 0), dtype=np.intp)
    if stop - start < k:
        return np.zeros((0, k), dtype=np.intp)
    rows = np.arange(start, stop - k + 1, dtype=np.intp)[:, None]
    for position in range(1, k):
        last = rows[:, -1]
        # The element at this position can go from last + 1 up to stop - k + position.
        counts = stop - k + position - last
        rows = np.repeat(rows, counts, axis=0)
        offsets = np.arange(len(rows)) - np.repeat(np.cumsum(counts) - counts, counts)
        rows = np.column_stack([rows, np.repeat(last, counts) + 1 + offsets])
    return rows


def combination_blocks(d: int, n: int, max_rows: int = 1 << 18) -> Iterator[NDArray[np.intp]]:
    """Yield all ``n``-combinations of ``range(d)`` in lexicographic order, in blocks.

    Each block is an ``(K, n)`` integer array with ``K <= max(max_rows, d)``: blocks are split
    by prefix down to single last elements, of which there are at most ``d``.
    """
    yield from _blocks((), 0, d, n, max_rows)


def _blocks(prefix: tuple[int, ...], start: int, d: int, k: int, max_rows: int) -> Iterator[NDArray[np.intp]]:
    if k == 0 or math.comb(d - start, k) <= max_rows or k == 1:
        tail = all_combinations(start, d, k)
        if len(tail):
            head = np.broadcast_to(np.array(prefix, dtype=np.intp), (len(tail), len(prefix)))
            yield np.hstack([head, tail])
        return
    # Group consecutive first elements while their completions fit in one block.
    first = start
    while first <= d - k:
        group_end = first
        rows = math.comb(d - first - 1, k - 1)
        if rows > max_rows:
            yield from _blocks((*prefix, first), first + 1, d, k - 1, max_rows)
            first += 1
            continue
        while group_end + 1 <= d - k and rows + math.comb(d - group_end - 2, k - 1) <= max_rows:
            group_end += 1
            rows += math.comb(d - group_end - 1, k - 1)
        pieces = [all_combinations(f + 1, d, k - 1) for f in range(first, group_end + 1)]
        heads = np.repeat(np.arange(first, group_end + 1, dtype=np.intp), [len(p) for p in pieces])
        block = np.column_stack([heads, np.vstack(pieces)])
        yield np.hstack([np.broadcast_to(np.array(prefix, dtype=np.intp), (len(block), len(prefix))), block])
        first = group_end + 1
