"""Edge combinations in lexicographic order, generated in bounded blocks with numpy.

The hot paths never build combinations one at a time: each block is made by repeating and
extending arrays, and blocks are split by prefix so that none holds more than ``max_rows`` rows.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Sequence
from typing import overload

import numpy as np
from numpy.typing import NDArray

__all__ = ["ComplementCombinations", "EdgeCombinations", "all_combinations", "combination_blocks"]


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


def _keys(rows: NDArray[np.integer]) -> NDArray[np.bytes_]:
    """Byte strings that sort like the rows (big-endian fixed-width integers, row by row)."""
    width = 2 if rows.size == 0 or int(rows.max(initial=0)) < 1 << 16 else 4
    big_endian = np.ascontiguousarray(np.asarray(rows).astype(f">u{width}"))
    return big_endian.view(f"S{width * rows.shape[1]}").reshape(-1)


class EdgeCombinations(Sequence[tuple[int, ...]]):
    """Sorted edge combinations, stored compactly; each item is a tuple of edge indices.

    It behaves like the sorted list of tuples it stands for (indexing, slicing, iteration,
    ``in``, ``len`` and ``==`` with a list), while holding one small integer array, so that
    millions of combinations fit in bounded memory. :attr:`array` gives the ``(K, n)`` array.
    """

    def __init__(self, array: NDArray[np.integer], fingers: int) -> None:
        rows = np.asarray(array).reshape(-1, fingers)
        dtype = np.uint16 if rows.size == 0 or int(rows.max(initial=0)) < 1 << 16 else np.uint32
        self._array = rows.astype(dtype)
        self._array.setflags(write=False)
        self._fingers = fingers
        self._sorted_keys: NDArray[np.bytes_] | None = None

    @property
    def array(self) -> NDArray[np.integer]:
        """The ``(K, n)`` read-only array of edge indices, one combination per row."""
        return self._array

    def __len__(self) -> int:
        return len(self._array)

    @overload
    def __getitem__(self, index: int) -> tuple[int, ...]: ...

    @overload
    def __getitem__(self, index: slice) -> EdgeCombinations: ...

    def __getitem__(self, index: int | slice) -> tuple[int, ...] | EdgeCombinations:
        if isinstance(index, slice):
            return EdgeCombinations(self._array[index], self._fingers)
        return tuple(int(v) for v in self._array[index])

    def __iter__(self) -> Iterator[tuple[int, ...]]:
        for start in range(0, len(self._array), 1 << 16):
            yield from zip(*self._array[start : start + (1 << 16)].astype(np.intp).T.tolist(), strict=True)

    def index_of(self, edges: Sequence[int]) -> int | None:
        """Position of a combination (increasing indices), or None when absent."""
        if len(edges) != self._fingers or not len(self._array) or max(edges) >= 1 << 32 or min(edges) < 0:
            return None
        if self._sorted_keys is None:
            self._sorted_keys = _keys(self._array)
        key = _keys(np.array([edges]))[0]
        position = int(np.searchsorted(self._sorted_keys, key))
        if position < len(self._array) and self._sorted_keys[position] == key:
            return position
        return None

    def __contains__(self, edges: object) -> bool:
        if not isinstance(edges, tuple | list) or not all(isinstance(e, int | np.integer) for e in edges):
            return False
        return self.index_of(tuple(int(e) for e in edges)) is not None

    def __eq__(self, other: object) -> bool:
        if isinstance(other, EdgeCombinations):
            return self._fingers == other._fingers and np.array_equal(self._array, other._array)
        if isinstance(other, Sequence) and not isinstance(other, str | bytes):
            return len(other) == len(self) and all(tuple(a) == b for a, b in zip(other, self, strict=True))
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        shown = ", ".join(str(c) for c in self[:4])
        more = ", ..." if len(self) > 4 else ""
        return f"EdgeCombinations({len(self)} of {self._fingers} edges: [{shown}{more}])"


class ComplementCombinations(Sequence[tuple[int, ...]]):
    """All ``n``-combinations of ``range(d)`` that are not in ``taken``, in order, generated lazily."""

    def __init__(self, d: int, n: int, taken: EdgeCombinations) -> None:
        self._d, self._n, self._taken = d, n, taken

    def __len__(self) -> int:
        return math.comb(self._d, self._n) - len(self._taken)

    def _blocks(self) -> Iterator[NDArray[np.intp]]:
        taken_keys = _keys(self._taken.array) if len(self._taken) else np.zeros(0, dtype="S1")
        for block in combination_blocks(self._d, self._n):
            if len(taken_keys):
                keys = _keys(block)
                position = np.searchsorted(taken_keys, keys)
                found = (position < len(taken_keys)) & (taken_keys[np.minimum(position, len(taken_keys) - 1)] == keys)
                block = block[~found]
            yield block

    def __iter__(self) -> Iterator[tuple[int, ...]]:
        for block in self._blocks():
            yield from zip(*block.T.tolist(), strict=True)

    @overload
    def __getitem__(self, index: int) -> tuple[int, ...]: ...

    @overload
    def __getitem__(self, index: slice) -> list[tuple[int, ...]]: ...

    def __getitem__(self, index: int | slice) -> tuple[int, ...] | list[tuple[int, ...]]:
        """Indexing walks the blocks: fine for the first items, slow deep into a huge complement."""
        if isinstance(index, slice):
            return list(itertools.islice(self, *index.indices(len(self))))
        if index < 0:
            index += len(self)
        if not 0 <= index < len(self):
            raise IndexError("combination index out of range")
        for block in self._blocks():
            if index < len(block):
                return tuple(int(v) for v in block[index])
            index -= len(block)
        raise IndexError("combination index out of range")  # pragma: no cover

    def __contains__(self, edges: object) -> bool:
        if not isinstance(edges, tuple | list) or len(edges) != self._n:
            return False
        values = tuple(int(e) for e in edges)
        valid = all(0 <= v < self._d for v in values) and list(values) == sorted(set(values))
        return valid and values not in self._taken

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Sequence) and not isinstance(other, str | bytes):
            return len(other) == len(self) and all(tuple(a) == b for a, b in zip(other, self, strict=True))
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"ComplementCombinations({len(self)} combinations of {self._n} of {self._d} edges)"
