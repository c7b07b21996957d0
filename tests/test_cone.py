"""Step 2, span vectors of the force cone (graspregion/cone.py), against brute force over supports."""

import numpy as np
import oracles as o
import pytest
from helpers import ORACLE_CASE_IDS, ORACLE_CASES, case_analysis, case_oracle, column_sets_equal

from graspregion.cone import span_vectors


@pytest.mark.parametrize("case", ORACLE_CASE_IDS)
def test_span_vectors_equal_brute_force(case):
    V, mu, n = ORACLE_CASES[case]
    for c in case_analysis(case).candidates:
        H = np.asarray(c.span_vectors, dtype=float)
        Hb = case_oracle(case, tuple(c.edges))[0]
        assert H.ndim == 2 and H.shape[0] == 2 * n
        assert H.min() >= -1e-12
        np.testing.assert_allclose(H.max(axis=0), 1.0, atol=1e-12)
        E1 = o.force_matrix_E1(V, tuple(c.edges), mu)
        np.testing.assert_allclose(E1 @ H, 0.0, atol=1e-9)
        if H.shape[1] > 1:  # no duplicate columns
            d = np.max(np.abs(H[:, :, None] - H[:, None, :]), axis=0)
            assert d[np.triu_indices(H.shape[1], 1)].min() > 1e-9
        assert column_sets_equal(H, Hb, 1e-9), (c.edges, H.round(4), Hb.round(4))


def test_span_vectors_of_a_combination_that_cannot_balance_are_none(paper):
    E1 = paper.contacts((0, 1), 0.5).friction_matrix  # rejected by screening
    assert span_vectors(E1).shape == (4, 0)
    assert o.brute_force_span_vectors(E1).shape == (4, 0)


def test_span_vectors_are_in_lexicographic_order(paper):
    H = span_vectors(paper.contacts((0, 1, 3), 0.5).friction_matrix)
    keys = [tuple(np.round(column, 12)) for column in H.T]
    assert keys == sorted(keys)
