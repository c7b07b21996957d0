"""region_volumes with 4 fingers (and a few with 3 and 2) against the exact rational oracle.

Written without reading ``graspregion.volume`` (only the docstring of ``region_volumes``): the
expected values come from ``oracles.exact.exact_region_volume``, which converts the float data
exactly to fractions, so it is the exact volume of the region the given floats define.

The promise checked, for every candidate ``k``: ``|region_volumes(...)[k] - exact_k| <= 1e-9 prod(L_k)``
(and the same for ``fractions=True`` against ``exact_k / prod(L_k)``), one candidate per call and
all candidates in one padded call.

Groups of cases (``n = 4`` unless said):

``generic``
    Random nonnegative rows with 2 or 3 nonzero coefficients (as in the real problem), offsets
    chosen so that both failing sets have interior points (the origin corner and the far corner).
``exact``
    Exactly degenerate arrangements with exactly representable data (small integers, halves,
    quarters): four hyperplanes through one line (inside the box, and in a box face), three
    through one 2-plane, rows through box vertices, edges and 2-faces, rows touching the box only
    at its boundary, duplicate rows (also scaled copies), parallel rows, rows through the center,
    five rows through one box vertex, six rows through one interior point.
``near``
    The exact arrangements perturbed by a relative 1e-15 ... 1e-3 (rows and offsets, or offsets
    only: zero coefficients stay zero), and nearly parallel rows (angles 1e-8, 1e-5, 1e-3).
``threshold``
    The same perturbations and angles between the decades (3e-14 ... 3e-4, 5e-14 ... 2e-3), on
    either side of any 1e-k threshold a fast method may use.
``beyond``
    Rows the real problem does not produce but the contract allows: 4 or 1 nonzero coefficients
    (hyperplanes on a box facet), an all-zero row with a zero offset.
``zero-row``
    An all-zero valid row with a nonzero offset (``g_j = b_j`` constant, so one failing set is
    empty). It used to be ignored, as if always satisfied (found by this file); kept apart, with
    the batch of them checked on its own.
``n3``, ``n2``
    A few generic and degenerate cases with 3 and 2 fingers.

Every case is also run with the sign flipped (``-A, -b``: all valid entries nonpositive), which
describes the same region (``P+`` and ``P-`` swap); its exact volume is the same fraction (float
negation is exact), which ``test_negated_oracle_is_the_same`` confirms on a subset, so the oracle
runs once per case. Worst errors per group are printed by ``test_report_worst_errors``.
"""

from __future__ import annotations

import functools
import math
import time
import zlib
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import pytest
from oracles.exact import exact_region_volume

from graspregion.volume import region_volumes

#: The project's promise: absolute error at most this times the box volume prod(L).
RTOL = 1e-9
EPSILONS = (1e-15, 1e-12, 1e-9, 1e-6, 1e-3)
ANGLES = (1e-8, 1e-5, 1e-3)


@dataclass(frozen=True)
class Case:
    """One candidate: ``A`` is ``(n, J)`` (valid columns only), ``b`` is ``(J,)``, ``L`` is ``(n,)``."""

    name: str
    group: str
    A: np.ndarray
    b: np.ndarray
    L: np.ndarray

    @property
    def n(self) -> int:
        return self.A.shape[0]

    @property
    def J(self) -> int:
        return self.A.shape[1]

    def signed(self, sign: int) -> tuple[np.ndarray, np.ndarray]:
        return sign * self.A, sign * self.b


CASES: dict[str, Case] = {}
#: For exact cases: (rows, offsets, point) whose incidences the construction claims, checked exactly.
CLAIMS: dict[str, tuple[str, object]] = {}


def _seed(name: str) -> int:
    return zlib.crc32(name.encode())


def _add(group: str, name: str, rows, b, L) -> Case:
    """Register a case from rows ``(J, n)`` (one hyperplane each), offsets ``(J,)``, lengths ``(n,)``."""
    assert name not in CASES, name
    A = np.array(rows, dtype=float).T.copy()
    case = Case(name, group, A, np.array(b, dtype=float), np.array(L, dtype=float))
    assert case.b.shape == (case.J,) and case.L.shape == (case.n,)
    assert np.all(case.A >= 0), name  # stored nonnegative; the negated copy is tested too
    CASES[name] = case
    return case


def _through(rows, point) -> list[float]:
    """Offsets putting each row's hyperplane exactly through ``point`` (exactly representable)."""
    out = []
    for row in rows:
        value = -sum(Fraction(a) * Fraction(p) for a, p in zip(row, point))
        assert Fraction(float(value)) == value, (row, point)
        out.append(float(value))
    return out


# ------------------------------------------------------------------------------------- generic
def _random_row(rng, n, nonzeros):
    row = np.zeros(n)
    idx = rng.choice(n, size=nonzeros, replace=False)
    row[idx] = rng.uniform(0.1, 2.0, nonzeros)
    return row


def _build_generic():
    rng = np.random.default_rng(20240601)
    for i in range(40):
        J = 2 + i % 5
        L = rng.uniform(0.5, 2.0, 4)
        rows = [_random_row(rng, 4, int(rng.choice([2, 3]))) for _ in range(J)]
        t = rng.uniform(0.15, 0.85, J)
        b = [-t[j] * float(rows[j] @ L) for j in range(J)]
        _add("generic", f"generic-{i:02d}-J{J}", rows, b, L)


# --------------------------------------------------------------------------------------- exact
U = (1.0, 1.0, 1.0, 1.0)
BOX = (1.0, 1.5, 0.5, 2.0)  # a non-unit box with dyadic lengths
CENTER = (0.5, 0.5, 0.5, 0.5)
P = (0.25, 0.5, 0.75, 0.5)  # an interior point of U


def _exact(name, rows, b, L, claim=None):
    _add("exact", name, rows, b, L)
    if claim is not None:
        CLAIMS[name] = claim


def _build_exact():
    # Four hyperplanes containing one common line (rank 3, the line l = p + t d through the box).
    rows = [(1, 1, 0, 0), (1, 1, 2, 0), (1, 1, 0, 2), (0, 0, 1, 1)]  # d = (1, -1, 0, 0)
    _exact("line4-center", rows, _through(rows, CENTER), U, ("line", (rows, CENTER, (1, -1, 0, 0))))
    rows = [(1, 1, 0, 0), (1, 0, 0, 1), (0, 1, 1, 0), (0, 0, 1, 1)]  # d = (1, -1, 1, -1)
    _exact("line4-skew", rows, _through(rows, P), U, ("line", (rows, P, (1, -1, 1, -1))))
    rows5 = rows + [(2, 0, 1, 0)]
    _exact("line4-skew+1", rows5, _through(rows, P) + [-1.0], U, ("line", (rows, P, (1, -1, 1, -1))))
    rows = [(1, 1, 0, 0), (0, 1, 1, 1), (1, 0, 1, 1), (0, 0, 1, 1)]  # d = (0, 0, 1, -1), in the facet l1 = 0
    point = (0.0, 0.5, 0.5, 0.5)
    _exact("line4-in-facet", rows, _through(rows, point), U, ("line", (rows, point, (0, 0, 1, -1))))
    point = (0.5, 0.75, 0.25, 1.0)  # a line of the non-unit box
    rows = [(1, 1, 0, 0), (1, 1, 2, 0), (1, 1, 0, 2), (0, 0, 1, 1), (2, 2, 1, 0)]
    _exact("line5-box", rows, _through(rows, point), BOX, ("line", (rows, point, (1, -1, 0, 0))))
    # Three hyperplanes containing one common 2-plane (rank 2), and other rows.
    rows = [(2, 1, 0, 0), (1, 2, 0, 0), (1, 1, 0, 0)]  # the 2-plane l1 = l2 = 1/2
    _exact(
        "plane3-two-coords",
        rows + [(0, 0, 1, 1), (1, 0, 1, 0)],
        _through(rows, CENTER) + [-1.0, -0.75],
        U,
        ("plane", (rows, CENTER)),
    )
    rows = [(1, 1, 0, 0), (1, 1, 1, 0), (1, 1, 2, 0)]  # l1 + l2 = 1, l3 = 1/2
    _exact("plane3-span-e3", rows + [(0, 1, 0, 1)], _through(rows, CENTER) + [-1.0], U, ("plane", (rows, CENTER)))
    rows = [(1, 2, 1, 0), (1, 1, 0, 0), (0, 1, 1, 0)]  # span of (1,1,0,0) and (0,1,1,0)
    _exact(
        "plane3-span-3nz",
        rows + [(0, 0, 1, 1), (1, 0, 0, 1)],
        _through(rows, P) + [-1.0, -1.0],
        U,
        ("plane", (rows, P)),
    )
    # Rows with 2 nonzero coefficients through box vertices / 2-faces; 3 nonzero through box edges.
    _exact("corner-2nz", [(1, 2, 0, 0), (2, 1, 0, 0), (0, 0, 1, 1), (1, 0, 1, 0)], [-1.0, -1.0, -1.0, -1.0], U)
    _exact("edge-3nz", [(1, 1, 1, 0), (0, 1, 1, 1), (1, 0, 2, 1)], [-2.0, -1.0, -1.0], U)
    _exact("corner-box", [(2, 1, 0, 0), (0, 1, 0, 1), (0, 0, 4, 1)], [-2.0, -1.5, -2.0], BOX)
    # Rows touching the box only on its boundary (far 2-face, origin 2-face) with cutting rows.
    _exact("touch-far", [(1, 1, 0, 0), (0, 1, 1, 0), (1, 0, 1, 1)], [-2.0, -1.0, -1.5], U)
    _exact("touch-origin", [(1, 0, 1, 0), (0, 1, 1, 0), (1, 1, 0, 1)], [0.0, -1.0, -1.5], U)
    # Duplicates, scaled duplicates, parallel rows.
    _exact(
        "duplicates",
        [(1, 1, 0, 0), (0, 1, 2, 0), (1, 1, 0, 0), (0, 0, 1, 1), (0, 1, 2, 0)],
        [-1.0, -1.5, -1.0, -0.5, -1.5],
        U,
    )
    _exact("scaled-duplicate", [(1, 1, 0, 0), (2, 2, 0, 0), (1, 0, 1, 1)], [-1.0, -2.0, -1.5], U)
    _exact(
        "parallel",
        [(1, 1, 0, 0), (1, 1, 0, 0), (0, 1, 1, 0), (0, 1, 1, 0), (1, 0, 0, 1)],
        [-0.5, -1.5, -0.5, -0.25, -1.0],
        U,
    )
    _exact("parallel-box", [(1, 0, 2, 0), (2, 0, 4, 0), (0, 1, 0, 1), (0, 1, 1, 1)], [-1.0, -3.0, -2.0, -2.0], BOX)
    # Rows through the box's center (more than four through one point).
    rows = [(1, 1, 0, 0), (0, 1, 1, 0), (0, 0, 1, 1), (1, 0, 0, 1), (1, 0, 1, 0)]
    _exact("center5", rows, _through(rows, CENTER), U, ("point", (rows, CENTER)))
    center = tuple(x / 2 for x in BOX)
    rows = [(1, 2, 0, 0), (0, 1, 1, 0), (0, 0, 1, 2), (2, 0, 0, 1), (1, 0, 1, 1), (0, 1, 0, 1)]
    _exact("center6-box", rows, _through(rows, center), BOX, ("point", (rows, center)))
    # Several rows through one box vertex.
    vertex = (1.0, 0.0, 1.0, 0.0)
    rows = [(1, 1, 0, 0), (1, 2, 1, 0), (0, 1, 1, 0), (1, 0, 0, 1), (0, 2, 1, 1)]
    _exact("vertex5", rows, _through(rows, vertex), U, ("point", (rows, vertex)))
    vertex = (1.0, 1.5, 0.0, 0.0)
    rows = [(1, 0, 1, 0), (0, 1, 0, 1), (2, 1, 0, 1), (1, 1, 1, 0)]
    _exact("vertex4-box", rows, _through(rows, vertex), BOX, ("point", (rows, vertex)))
    # Six hyperplanes through one interior point.
    rows = [(1, 2, 0, 0), (0, 1, 3, 0), (2, 0, 0, 1), (0, 0, 1, 2), (1, 0, 1, 1), (0, 1, 2, 1)]
    _exact("point6", rows, _through(rows, P), U, ("point", (rows, P)))
    # A line and a point together: the line rows through P plus two more rows through P.
    rows = [(1, 1, 0, 0), (1, 0, 0, 1), (0, 1, 1, 0), (0, 0, 1, 1), (2, 1, 0, 0), (0, 0, 1, 3)]
    _exact("line4+point6", rows, _through(rows, P), U, ("point", (rows, P)))


# ---------------------------------------------------------------------------------------- near
PERTURBED = (
    "line4-center",
    "line4-skew",
    "line4-in-facet",
    "line5-box",
    "plane3-two-coords",
    "plane3-span-3nz",
    "corner-2nz",
    "edge-3nz",
    "touch-origin",
    "duplicates",
    "parallel",
    "center5",
    "vertex5",
    "point6",
)
OFFSETS_ONLY = ("line4-skew", "corner-2nz", "vertex5", "point6")
THRESHOLD_PERTURBED = ("line4-skew", "line4-in-facet", "plane3-span-3nz", "touch-origin", "point6")
THRESHOLD_EPSILONS = (3e-14, 3e-13, 3e-12, 3e-11, 3e-10, 3e-9, 3e-8, 3e-7, 3e-6, 3e-5, 3e-4)
THRESHOLD_ANGLES = (5e-14, 2e-13, 5e-6, 2e-5, 5e-5, 2e-4, 5e-4, 2e-3)


def _perturbed(case: Case, eps: float, *, rows: bool, offsets: bool, tag: str, group: str = "near"):
    rng = np.random.default_rng(_seed(case.name + tag))
    A = case.A * (1.0 + eps * rng.uniform(-1.0, 1.0, case.A.shape)) if rows else case.A.copy()  # zeros stay 0
    size = np.abs(case.A).T @ case.L  # the row's magnitude over the box
    b = case.b + eps * size * rng.uniform(-1.0, 1.0, case.J) if offsets else case.b.copy()
    _add(group, f"{case.name}~{tag}{eps:.0e}", A.T, b, case.L)


def _nearly_parallel(theta: float, group: str):
    # Angles between the two first rows are about theta.
    d = 2 * theta
    _add(
        group,
        f"np-2face-{theta:.0e}",  # (1,1,0,0) and (1,1+d,0,0), both b=-1: they meet on the box 2-face l1=1,l2=0
        [(1, 1, 0, 0), (1, 1 + d, 0, 0), (0, 0, 1, 1), (0, 1, 1, 0)],
        [-1.0, -1.0, -1.0, -0.75],
        U,
    )
    _add(
        group,
        f"np-cross-{theta:.0e}",  # meet on l1 = l2 = 1/2, inside the box
        [(1, 1, 0, 0), (1 + theta, 1 - theta, 0, 0), (1, 0, 1, 0), (0, 0, 1, 1)],
        [-1.0, -1.0, -1.0, -1.0],
        U,
    )
    e = theta * math.sqrt(2.0)
    _add(
        group,
        f"np-third-{theta:.0e}",  # meet on l1 + l2 = 1, l3 = 1/2; the second row gains a third coordinate
        [(1, 1, 0, 0), (1, 1, e, 0), (0, 1, 0, 1), (0, 0, 1, 1)],
        [-1.0, -1.0 - e / 2, -1.0, -1.0],
        U,
    )
    _add(
        group,
        f"np-offset-{theta:.0e}",  # almost the same hyperplane, slightly moved
        [(1, 1, 1, 0), (1, 1 + d, 1, 0), (1, 0, 0, 1)],
        [-1.5, -1.5 - d / 4 - 1e-3 * theta, -1.0],
        U,
    )


def _build_near():
    for name in PERTURBED:
        for eps in EPSILONS:
            _perturbed(CASES[name], eps, rows=True, offsets=True, tag="Ab")
    for name in OFFSETS_ONLY:
        for eps in (1e-15, 1e-9, 1e-3):
            _perturbed(CASES[name], eps, rows=False, offsets=True, tag="b")
    for theta in ANGLES:
        _nearly_parallel(theta, "near")
    # Between the decades: perturbations and angles on either side of any 1e-k threshold.
    for name in THRESHOLD_PERTURBED:
        for eps in THRESHOLD_EPSILONS:
            _perturbed(CASES[name], eps, rows=True, offsets=True, tag="Ab", group="threshold")
    for theta in THRESHOLD_ANGLES:
        _nearly_parallel(theta, "threshold")


# -------------------------------------------------------------------------------------- beyond
def _build_beyond():
    rng = np.random.default_rng(7)
    for i in range(4):
        J = 3 + i
        L = rng.uniform(0.5, 2.0, 4)
        rows = [_random_row(rng, 4, 4 if j % 2 == 0 else 3) for j in range(J)]
        b = [-rng.uniform(0.2, 0.8) * float(r @ L) for r in rows]
        _add("beyond", f"beyond-4nz-{i}", rows, b, L)
    _add("beyond", "beyond-1nz-cut", [(1, 0, 0, 0), (0, 1, 1, 0), (0, 0, 1, 1)], [-0.5, -1.0, -1.0], U)
    _add("beyond", "beyond-1nz-facet", [(1, 0, 0, 0), (0, 1, 1, 0), (0, 0, 1, 1)], [-1.0, -1.0, -1.0], U)
    _add("beyond", "beyond-1nz-origin-facet", [(0, 2, 0, 0), (1, 1, 0, 0), (0, 0, 1, 1)], [0.0, -1.0, -1.0], U)
    _add("beyond", "beyond-zero-row-zero", [(0, 0, 0, 0), (1, 1, 0, 0), (0, 1, 1, 1)], [0.0, -1.0, -1.0], U)
    # All-zero rows with a nonzero offset: g_j = b_j is constant, so one failing set is empty.
    _add("zero-row", "zero-row-neg", [(0, 0, 0, 0), (1, 1, 0, 0), (0, 0, 1, 1)], [-1.0, -1.0, -1.0], U)
    _add("zero-row", "zero-row-pos", [(0, 0, 0, 0), (1, 1, 0, 0), (0, 1, 1, 1)], [0.5, -1.0, -1.0], U)
    _add("zero-row", "zero-row-neg-J2", [(0, 0, 0, 0), (1, 1, 0, 0)], [-1.0, -1.0], U)
    _add("zero-row", "zero-row-n3", [(0, 0, 0), (1, 1, 0), (0, 1, 1)], [0.5, -1.0, -1.0], (1, 1, 1))
    _add("zero-row", "zero-row-n2", [(0, 0), (1, 2)], [-1.0, -1.0], (1, 1))


# ---------------------------------------------------------------------------------------- n3 n2
def _build_small():
    rng = np.random.default_rng(33)
    for i, J in enumerate((2, 3, 5)):
        L = rng.uniform(0.5, 2.0, 3)
        rows = [_random_row(rng, 3, 2) for _ in range(J)]
        b = [-rng.uniform(0.2, 0.8) * float(r @ L) for r in rows]
        _add("n3", f"n3-generic-{i}-J{J}", rows, b, L)
    c3 = (0.5, 0.5, 0.5)
    rows = [(1, 1, 0), (2, 1, 0), (1, 2, 0)]  # a common line l1 = l2 = 1/2
    _add("n3", "n3-line3", rows + [(0, 1, 1)], _through(rows, c3) + [-1.0], (1, 1, 1))
    rows = [(1, 1, 0), (0, 1, 1), (1, 0, 1), (1, 0, 2), (2, 1, 0)]  # five planes through the center
    _add("n3", "n3-center5", rows, _through(rows, c3), (1, 1, 1))
    _add("n3", "n3-corners", [(1, 1, 0), (0, 1, 1), (1, 0, 1), (1, 1, 0)], [-1.0, -1.0, -2.0, -1.0], (1, 1, 1))
    base = CASES["n3-center5"]
    for eps in (1e-12, 1e-6):
        rng2 = np.random.default_rng(_seed(f"n3-{eps}"))
        A = base.A * (1 + eps * rng2.uniform(-1, 1, base.A.shape))
        _add("n3", f"n3-center5~{eps:.0e}", A.T, base.b + eps * rng2.uniform(-1, 1, base.J), base.L)
    _add("n3", "n3-nearly-parallel", [(1, 1, 0), (1, 1 + 2e-8, 0), (0, 1, 1)], [-1.0, -1.0, -1.0], (1, 1, 1))

    for i, J in enumerate((2, 3, 4)):
        L = rng.uniform(0.5, 2.0, 2)
        rows = [rng.uniform(0.1, 2.0, 2) for _ in range(J)]
        b = [-rng.uniform(0.2, 0.8) * float(r @ L) for r in rows]
        _add("n2", f"n2-generic-{i}-J{J}", rows, b, L)
    rows = [(1, 1), (2, 1), (1, 2), (1, 3)]
    _add("n2", "n2-center4", rows, _through(rows, (0.5, 0.5)), (1, 1))
    _add("n2", "n2-corner", [(1, 1), (1, 2), (2, 1)], [-1.0, -1.0, -1.0], (1, 1))
    _add("n2", "n2-parallel-dup", [(1, 1), (1, 1), (2, 2), (1, 1)], [-0.5, -0.5, -1.0, -1.5], (1, 1))
    _add("n2", "n2-near", [(1, 1), (1, 1 + 1e-12), (1 + 1e-9, 2)], [-1.0, -1.0, -1.5], (1, 1))


_build_generic()
_build_exact()
_build_near()
_build_beyond()
_build_small()

GROUPS = ("generic", "exact", "near", "threshold", "beyond", "n3", "n2")
REAL_GROUPS = ("generic", "exact", "near", "threshold", "n3", "n2")
#: All-zero rows with a nonzero offset (see test_zero_row_with_offset), kept apart from the rest.
ZERO_ROW_NAMES = [name for name in CASES if CASES[name].group == "zero-row"]
NAMES = [name for name in CASES if CASES[name].group != "zero-row"]
SIGNS = (1, -1)
ORACLE_SECONDS: dict[str, float] = {}


# -------------------------------------------------------------------------------------- oracle
@functools.cache
def expected(name: str) -> Fraction:
    """The exact volume of the case (the same for both signs)."""
    case = CASES[name]
    start = time.perf_counter()
    value = exact_region_volume(case.A, case.b, case.L)
    ORACLE_SECONDS[name] = time.perf_counter() - start
    return value


def box(case: Case) -> float:
    return math.prod(float(x) for x in case.L)


def padded(entries, jmax: int, *, garbage: bool = False, seed: int = 0):
    """One ``region_volumes`` batch of ``(case, sign)`` entries, padded to ``jmax`` columns."""
    n = entries[0][0].n
    K = len(entries)
    rng = np.random.default_rng(seed)
    if garbage:  # padding of the candidate's sign and random offsets: must be ignored
        A = rng.uniform(0.1, 2.0, (K, n, jmax)) * np.array([s for _, s in entries], float)[:, None, None]
        b = rng.uniform(-3.0, 3.0, (K, jmax))
    else:
        A = np.zeros((K, n, jmax))
        b = np.zeros((K, jmax))
    mask = np.zeros((K, jmax), bool)
    lengths = np.zeros((K, n))
    for k, (case, sign) in enumerate(entries):
        Ak, bk = case.signed(sign)
        A[k, :, : case.J] = Ak
        b[k, : case.J] = bk
        mask[k, : case.J] = True
        lengths[k] = case.L
    return A, b, mask, lengths


def one_call(case: Case, sign: int, *, fractions: bool = False) -> float:
    Ak, bk = case.signed(sign)
    out = region_volumes(Ak[None], bk[None], np.ones((1, case.J), bool), case.L[None], 1.0, fractions=fractions)
    assert out.shape == (1,)
    return float(out[0])


def errors(entries, got, *, fractions: bool = False):
    """Absolute errors relative to the box, for each entry."""
    out = []
    for (case, _), value in zip(entries, got):
        exact = expected(case.name)
        if fractions:
            out.append(abs(Fraction(float(value)) - exact / Fraction(box(case))))
        else:
            out.append(abs(Fraction(float(value)) - exact) / Fraction(box(case)))
    return [float(e) for e in out]


def failures(entries, got, *, fractions: bool = False):
    return [
        (case.name, sign, float(value), float(expected(case.name)), err)
        for (case, sign), value, err in zip(entries, got, errors(entries, got, fractions=fractions))
        if err > RTOL
    ]


def batch_entries(n: int, names=None):
    """Every case with ``n`` fingers, both signs, in a fixed shuffled order."""
    names = NAMES if names is None else names
    entries = [(CASES[name], sign) for name in names if CASES[name].n == n for sign in SIGNS]
    order = np.random.default_rng(1000 + n).permutation(len(entries))
    return [entries[i] for i in order]


# --------------------------------------------------------------------------------------- tests
def test_constructions_are_what_they_claim():
    """The exact cases really are degenerate as named (exact arithmetic on the stored floats)."""
    assert len(CLAIMS) >= 12
    for name, (kind, data) in CLAIMS.items():
        case = CASES[name]
        rows, point = data[0], data[1]
        F = [[Fraction(float(x)) for x in row] for row in rows]
        for row in F:  # every claimed row is a column of the case, and passes through the point
            j = next(j for j in range(case.J) if [Fraction(float(x)) for x in case.A[:, j]] == row)
            assert sum(a * Fraction(float(p)) for a, p in zip(row, point)) + Fraction(float(case.b[j])) == 0, name
        rank = np.linalg.matrix_rank(np.array(rows, float))
        if kind == "line":
            assert rank == 3 and len(rows) >= 4, name
            assert all(sum(Fraction(a) * Fraction(d) for a, d in zip(row, data[2])) == 0 for row in rows), name
        elif kind == "plane":
            assert rank == 2 and len(rows) == 3, name
        else:
            assert len(rows) >= 4, name
        assert all(0 <= p <= L for p, L in zip(point, case.L)), name
    for name in NAMES:
        case = CASES[name]
        if case.group in REAL_GROUPS:  # the real problem: at most 3 nonzero coefficients a row
            assert np.all(np.count_nonzero(case.A, axis=0) <= 3), name
            assert np.all(np.count_nonzero(case.A, axis=0) >= 2) or case.n == 2, name


def test_generic_cases_cut_both_failing_sets():
    """Both failing sets of every generic case contain points (near the origin and the far corner)."""
    for name in NAMES:
        case = CASES[name]
        if case.group != "generic":
            continue
        near_origin = 1e-3 * case.L
        far = case.L * (1 - 1e-3)
        assert np.all(near_origin @ case.A + case.b < 0), name
        assert np.all(far @ case.A + case.b > 0), name
        value = expected(name)
        assert 0 < value < Fraction(box(case)), name


@pytest.mark.parametrize("sign", SIGNS, ids=["nonneg", "nonpos"])
@pytest.mark.parametrize("name", NAMES)
def test_one_candidate_per_call(name, sign):
    case = CASES[name]
    exact = expected(name)
    got = one_call(case, sign)
    assert abs(Fraction(got) - exact) <= Fraction(RTOL) * Fraction(box(case)), (name, sign, got, float(exact))
    frac = one_call(case, sign, fractions=True)
    assert abs(Fraction(frac) - exact / Fraction(box(case))) <= Fraction(RTOL), (name, sign, frac)


@pytest.mark.parametrize("garbage", [False, True], ids=["zero-padding", "garbage-padding"])
@pytest.mark.parametrize("n", [4, 3, 2])
def test_mixed_batch(n, garbage):
    """All cases with ``n`` fingers, both signs, different ``J``, in one padded call."""
    entries = batch_entries(n)
    jmax = max(case.J for case, _ in entries) + 1
    A, b, mask, lengths = padded(entries, jmax, garbage=garbage, seed=n)
    got = region_volumes(A, b, mask, lengths, 1.0)
    assert got.shape == (len(entries),)
    assert failures(entries, got) == []
    frac = region_volumes(A, b, mask, lengths, 1.0, fractions=True)
    assert failures(entries, frac, fractions=True) == []


def test_batch_and_single_calls_agree():
    """The batch and one-per-call results both meet the promise, so they agree to 2 RTOL of the box."""
    entries = batch_entries(4)
    A, b, mask, lengths = padded(entries, 7)
    got = region_volumes(A, b, mask, lengths, 1.0)
    for (case, sign), value in zip(entries, got):
        single = one_call(case, sign)
        assert abs(single - value) <= 2 * RTOL * box(case), (case.name, sign, single, value)


@pytest.mark.parametrize("sign", SIGNS, ids=["nonneg", "nonpos"])
@pytest.mark.parametrize("name", ZERO_ROW_NAMES)
def test_zero_row_with_offset(name, sign):
    case = CASES[name]
    got = one_call(case, sign)
    assert abs(Fraction(got) - expected(name)) <= Fraction(RTOL) * Fraction(box(case)), (got, float(expected(name)))


def test_zero_rows_in_a_batch():
    """Zero-row candidates are right in a batch, and so are the candidates sharing it."""
    entries = batch_entries(4, NAMES + ZERO_ROW_NAMES)
    A, b, mask, lengths = padded(entries, 7)
    got = region_volumes(A, b, mask, lengths, 1.0)
    assert not failures(entries, got)


def test_negated_oracle_is_the_same():
    """The oracle's value for ``(-A, -b)`` is the same fraction as for ``(A, b)`` (justifies running it once)."""
    picks = ["line4-skew", "corner-2nz", "touch-origin", "point6", "np-2face-1e-08", "generic-03-J5"]
    picks += ["line4-center~Ab1e-15", "vertex5~b1e-09", "n3-center5", "n2-corner"]
    for name in picks:
        case = CASES[name]
        assert exact_region_volume(-case.A, -case.b, case.L) == expected(name), name


def test_assertions_would_catch_a_wrong_volume():
    """The checks used above reject a volume off by a little more than the promise, in every group."""
    for group in GROUPS:
        names = [name for name in NAMES if CASES[name].group == group]
        case = CASES[names[0]]
        exact = float(expected(case.name))
        wrong = exact + 3 * RTOL * box(case)
        assert failures([(case, 1)], [wrong]) != []
        assert failures([(case, 1)], [exact]) == []


def _relative(value, exact: Fraction) -> float:
    """Error relative to the exact volume (1 when the exact volume is 0 and the value is not)."""
    return float(abs(Fraction(float(value)) - exact) / exact) if exact != 0 else float(value != 0)


def test_report_worst_errors(capsys):
    """Print the worst error per group (relative to prod(L), and relative to the exact volume)."""
    rows = []
    for n in (4, 3, 2):
        entries = batch_entries(n, NAMES + ZERO_ROW_NAMES)
        A, b, mask, lengths = padded(entries, max(case.J for case, _ in entries) + 1)
        got_batch = region_volumes(A, b, mask, lengths, 1.0)
        got_single = [one_call(case, sign) for case, sign in entries]
        for (case, sign), vb, vs in zip(entries, got_batch, got_single):
            exact = expected(case.name)
            rows.append(
                (
                    case.group,
                    case.name,
                    sign,
                    errors([(case, sign)], [vb])[0],
                    errors([(case, sign)], [vs])[0],
                    _relative(vb, exact),
                    _relative(vs, exact),
                    abs(float(vb) - vs) / box(case),
                )
            )
    lines = [
        "",
        f"worst errors per group (promise: {RTOL:g} of prod(L)); oracle total {sum(ORACLE_SECONDS.values()):.1f} s",
    ]
    lines.append(
        f"{'group':8} {'cases':>5} {'batch/box':>10} {'single/box':>10} {'batch/vol':>10} {'single/vol':>10} {'|b-s|/box':>10}  worst case"
    )
    for group in (*GROUPS, "zero-row"):
        sel = [r for r in rows if r[0] == group]
        worst = max(sel, key=lambda r: max(r[3], r[4]))
        lines.append(
            f"{group:8} {len(sel):5d} {max(r[3] for r in sel):10.2e} {max(r[4] for r in sel):10.2e} "
            f"{max(r[5] for r in sel):10.2e} {max(r[6] for r in sel):10.2e} {max(r[7] for r in sel):10.2e}  "
            f"{worst[1]} ({'+' if worst[2] > 0 else '-'})"
        )
    with capsys.disabled():
        print("\n".join(lines))
    bad = [r[:5] for r in rows if max(r[3], r[4]) > RTOL]
    assert bad == []
