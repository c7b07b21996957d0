"""Exact rational reference for region volumes (test oracle, slow; small cases only).

The float data ``A, b, L`` are converted exactly to :class:`fractions.Fraction`; the failing
sets ``{±g_j >= 0} ∩ box`` are then enumerated exactly (every ``n``-subset of the ``J + 2n``
constraints, solved by fraction-exact Gaussian elimination, kept when it satisfies every
constraint exactly), and their volumes are computed exactly by a recursive cone
decomposition over faces found by exact incidence. Nothing here is tolerance-based, so this
is the exact volume of the region defined by the given floating-point numbers.

It shares no code with ``graspregion``.
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np


def _solve(M: list[list[Fraction]], r: list[Fraction]) -> list[Fraction] | None:
    """Exact solution of the square system ``M x = r``, or None when singular."""
    n = len(M)
    rows = [list(M[i]) + [r[i]] for i in range(n)]
    for col in range(n):
        pivot = next((i for i in range(col, n) if rows[i][col] != 0), None)
        if pivot is None:
            return None
        rows[col], rows[pivot] = rows[pivot], rows[col]
        p = rows[col][col]
        for i in range(n):
            if i != col and rows[i][col] != 0:
                f = rows[i][col] / p
                rows[i] = [x - f * y for x, y in zip(rows[i], rows[col], strict=True)]
    return [rows[i][n] / rows[i][i] for i in range(n)]


def exact_vertices(
    A: list[list[Fraction]], b: list[Fraction]
) -> tuple[list[tuple[Fraction, ...]], list[frozenset[int]]]:
    """Vertices of ``{x : A x <= b}`` (bounded) and the rows tight at each, exactly."""
    m, n = len(A), len(A[0])
    found: dict[tuple[Fraction, ...], set[int]] = {}
    for subset in itertools.combinations(range(m), n):
        x = _solve([A[i] for i in subset], [b[i] for i in subset])
        if x is None:
            continue
        values = [sum(a * v for a, v in zip(A[i], x, strict=True)) for i in range(m)]
        if all(values[i] <= b[i] for i in range(m)):
            key = tuple(x)
            found.setdefault(key, set()).update(i for i in range(m) if values[i] == b[i])
    keys = sorted(found)
    return keys, [frozenset(found[k]) for k in keys]


def _det(rows: list[list[Fraction]]) -> Fraction:
    n = len(rows)
    M = [list(r) for r in rows]
    det = Fraction(1)
    for col in range(n):
        pivot = next((i for i in range(col, n) if M[i][col] != 0), None)
        if pivot is None:
            return Fraction(0)
        if pivot != col:
            M[col], M[pivot] = M[pivot], M[col]
            det = -det
        det *= M[col][col]
        for i in range(col + 1, n):
            f = M[i][col] / M[col][col]
            M[i] = [x - f * y for x, y in zip(M[i], M[col], strict=True)]
    return det


def exact_polytope_volume(A: list[list[Fraction]], b: list[Fraction]) -> Fraction:
    """Exact volume of a bounded polytope ``{x : A x <= b}`` (0 when empty or flat).

    Pulling triangulation over exact faces: ``T(F) = ∪ conv(w_F, T(G))`` over the faces
    ``G = F ∩ {row i tight}`` (as vertex sets, each once) not containing ``F``'s first vertex.
    Exact incidences make every face a true face, so the simplices tile the polytope.
    """
    vertices, tight = exact_vertices(A, b)
    n = len(A[0])
    if len(vertices) <= n:
        return Fraction(0)
    m = len(A)
    on_row = [frozenset(v for v in range(len(vertices)) if i in tight[v]) for i in range(m)]

    def simplices(face: frozenset[int], depth: int) -> list[tuple[int, ...]]:
        w = min(face)
        if depth == n:  # an edge: two vertices
            return [(w, v) for v in face if v != w][:1]
        out = []
        seen = set()
        for i in range(m):
            child = face & on_row[i]
            if w in child or child == face or len(child) < n - depth or child in seen:
                continue
            seen.add(child)
            out.extend((w,) + s for s in simplices(child, depth + 1))
        return out

    total = Fraction(0)
    for s in simplices(frozenset(range(len(vertices))), 1):
        origin = vertices[s[0]]
        rows = [[vertices[v][k] - origin[k] for k in range(n)] for v in s[1:]]
        total += abs(_det(rows))
    return total / math.factorial(n)


def exact_region_volume(A: np.ndarray, b: np.ndarray, lengths: np.ndarray) -> Fraction:
    """``prod(L) - vol{g >= 0} - vol{g <= 0}`` in exact arithmetic, for the given float data."""
    n, J = np.asarray(A).shape
    if J == 0:
        return Fraction(0)
    F = [[Fraction(float(x)) for x in row] for row in np.asarray(A, dtype=float).T]  # (J, n)
    g = [Fraction(float(x)) for x in np.asarray(b, dtype=float)]
    L = [Fraction(float(x)) for x in np.asarray(lengths, dtype=float)]
    box_A = [[Fraction(-1 if k == i else 0) for k in range(n)] for i in range(n)]
    box_A += [[Fraction(1 if k == i else 0) for k in range(n)] for i in range(n)]
    box_b = [Fraction(0)] * n + L
    volume = math.prod(L)
    for sign in (1, -1):
        # sign * g_j >= 0  <=>  -sign A_j . l <= sign b_j
        rows = [[-sign * x for x in row] for row in F] + box_A
        offsets = [sign * x for x in g] + box_b
        volume -= exact_polytope_volume(rows, offsets)
    return volume
