"""Edge combinations in lexicographic order, in bounded blocks, stored compactly (graspregion/_combinations.py)."""

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from graspregion._combinations import ComplementCombinations, EdgeCombinations, all_combinations, combination_blocks


@given(st.integers(1, 12), st.integers(1, 6), st.integers(1, 50))
def test_combination_blocks_are_itertools_combinations(d, n, max_rows):
    if n > d:
        assert list(combination_blocks(d, n, max_rows)) == []
        return
    got = [tuple(row) for block in combination_blocks(d, n, max_rows) for row in block.tolist()]
    assert got == list(itertools.combinations(range(d), n))
    assert all(len(block) <= max(max_rows, d) for block in combination_blocks(d, n, max_rows))


def test_all_combinations_of_a_range():
    np.testing.assert_array_equal(all_combinations(2, 5, 2), [[2, 3], [2, 4], [3, 4]])
    assert all_combinations(0, 2, 3).shape == (0, 3)
    assert all_combinations(0, 4, 0).shape == (1, 0)


def test_edge_combinations_behave_like_the_sorted_list_of_tuples():
    expected = [c for c in itertools.combinations(range(7), 3) if sum(c) % 3 == 0]
    combos = EdgeCombinations(np.array(expected), 3)
    assert combos == expected and len(combos) == len(expected)
    assert list(combos) == expected and combos[2] == expected[2] and combos[-1] == expected[-1]
    assert combos[1:4] == expected[1:4] and isinstance(combos[1:4], EdgeCombinations)
    assert combos.array.shape == (len(expected), 3) and not combos.array.flags.writeable
    for k, c in enumerate(expected):
        assert c in combos and list(c) in combos and combos.index_of(c) == k
    assert (0, 1, 3) not in combos and combos.index_of((0, 1, 3)) is None
    assert (0, 1) not in combos and "abc" not in combos and (0.0, 1.0, 2.0) not in combos
    assert combos.index_of((0, 1)) is None and combos.index_of((-1, 0, 1)) is None
    assert combos == EdgeCombinations(np.array(expected), 3) and combos != expected[:-1]
    assert "EdgeCombinations(" in repr(combos)
    empty = EdgeCombinations(np.zeros((0, 3), dtype=int), 3)
    assert empty == [] and len(empty) == 0 and empty.index_of((0, 1, 2)) is None


def test_complement_combinations_are_the_rest_in_order():
    taken = [c for c in itertools.combinations(range(8), 3) if c[0] == 1 or c[2] == 7]
    rest = [c for c in itertools.combinations(range(8), 3) if c not in taken]
    complement = ComplementCombinations(8, 3, EdgeCombinations(np.array(taken), 3))
    assert len(complement) == len(rest) and list(complement) == rest and complement == rest
    assert complement[0] == rest[0] and complement[-1] == rest[-1] and complement[3:9] == rest[3:9]
    assert all(c in complement for c in rest) and not any(c in complement for c in taken)
    assert (0, 0, 1) not in complement and (2, 1, 3) not in complement and (0, 1, 9) not in complement
    with pytest.raises(IndexError):
        complement[len(rest)]
    everything = ComplementCombinations(5, 2, EdgeCombinations(np.zeros((0, 2), dtype=int), 2))
    assert everything == list(itertools.combinations(range(5), 2))
