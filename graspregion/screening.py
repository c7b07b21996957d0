"""Step 1: edge-candidate screening by force equilibrium (paper Section 3, eq. 4-6).

A combination of edges can only hold the object if its fingers' forces can balance:
``E1 k = 0`` with ``k >= 0`` and ``k != 0`` (eq. 4). Normalising ``1' k = 1``, that holds exactly
when the origin lies in the convex hull of the combination's friction-cone edges. Every method
here decides it the same way: the combination passes when the *equilibrium margin*, the
infinity-norm distance from the origin to that hull, is at most ``SCREEN_TOL``
(:mod:`graspregion.tolerances`).

Screening methods (the ``screening=`` keyword)
----------------------------------------------
``"lp"``
    The reference. The margin is the optimum of the LP
    ``min s  s.t.  -s <= E1 k <= s,  k >= 0,  1' k = 1`` (through cvxpy). Many combinations go
    into one LP, each block with its own ``k`` and ``s`` and the objective the sum of the ``s``:
    the blocks are independent, so one solve gives every block's optimum.
``"lp-loop"``
    The same LP solved once per combination (kept for benchmarking).
``"closed-form"``
    A closed form, vectorised over combinations. All friction cones have the same half-angle
    ``phi = atan(mu)``, so the cone edges of a combination lie in an open half-plane exactly when
    the largest circular gap ``G`` between consecutive inward-normal angles exceeds
    ``pi + 2 phi``. Then the part of the hull facing the origin is the chord between the two cone
    edges bounding that gap, and the margin is the infinity-norm distance from the origin to that
    chord, in closed form; otherwise the margin is 0.
``"auto"`` (default)
    ``"closed-form"``, unless an LP solver is named, in which case ``"lp"``: naming a solver asks
    for the LP.

``"geometric"`` is the deprecated name of ``"closed-form"``.
"""

from __future__ import annotations

import itertools
import math
import numbers
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _validate
from ._combinations import EdgeCombinations, combination_blocks
from ._deprecation import renamed_keywords, warn_deprecated
from .exceptions import InvalidInput, RequestTooLarge
from .polygon import Polygon
from .solvers import compiled, run_cvxpy, solve_lp, with_fallbacks
from .tolerances import SCREEN_TOL

__all__ = [
    "COMBINATION_LIMITS",
    "SCREENING_METHODS",
    "EdgeCombinations",
    "check_combination_count",
    "equilibrium_margin",
    "equilibrium_margins",
    "friction_matrix",
    "screen",
]

SCREENING_METHODS = ("auto", "closed-form", "lp", "lp-loop")

# Combinations per block in the vectorised and batched methods: bounds memory and LP size.
_CLOSED_FORM_BLOCK = 1 << 17
_LP_BATCH = 256


def friction_matrix(polygon: Polygon, edges: Sequence[int], mu: float) -> NDArray[np.float64]:
    """``E1`` (eq. 5), a ``(2, 2n)`` array; deprecated: use ``polygon.contacts(edges, mu).friction_matrix``."""
    warn_deprecated(
        "graspregion.screening.friction_matrix is deprecated; use polygon.contacts(edges, mu).friction_matrix"
    )
    return polygon.contacts(edges, mu).friction_matrix


def _margin_lp(
    E1: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``(c, A_ub, b_ub, A_eq)`` of the margin LP over ``x = (k, s)`` for one combination."""
    m = E1.shape[1]
    ones = np.ones((2, 1))
    A_ub = np.block([[E1, -ones], [-E1, -ones], [-np.eye(m), np.zeros((m, 1))]])
    c = np.zeros(m + 1)
    c[-1] = 1.0
    return c, A_ub, np.zeros(4 + m), np.concatenate([np.ones(m), [0.0]])[None, :]


@renamed_keywords(solver="lp_solver")
def equilibrium_margin(E1: NDArray[np.float64], *, lp_solver: str | None = None) -> float:
    """Infinity-norm distance from the origin to the convex hull of the columns of ``E1``, by LP.

    It is the optimum of ``min s  s.t.  -s <= E1 k <= s,  k >= 0,  1' k = 1``, which is always
    feasible; force equilibrium (eq. 4) holds exactly when it is zero.
    """
    c, A_ub, b_ub, A_eq = _margin_lp(np.asarray(E1, dtype=float))
    # The optimum is >= 0 by construction; a backend may land a rounding error below it.
    return max(0.0, solve_lp(c, A_ub, b_ub, A_eq, np.ones(1), solver=lp_solver).objective)


def equilibrium_margins(polygon: Polygon, combinations: NDArray[np.intp], mu: float) -> NDArray[np.float64]:
    """The equilibrium margin of each combination, in closed form (see the module's ``"closed-form"``).

    Parameters
    ----------
    combinations
        ``(K, n)`` edge indices, one combination per row.

    Returns
    -------
    ``(K,)`` margins: 0 where forces balance.
    """
    return _margins(polygon, combinations, mu, only_near=None)


def _balanced(polygon: Polygon, combinations: NDArray[np.intp], mu: float) -> NDArray[np.bool_]:
    """Whether each combination's margin is ``<= SCREEN_TOL``, computing margins only near it.

    The chord lies at Euclidean distance ``sin(excess / 2)`` from the origin, where ``excess`` is
    how far the widest gap exceeds ``pi + 2 phi``; the infinity-norm distance is at least that
    over ``sqrt(2)``, so rows with ``sin(excess / 2) > sqrt(2) SCREEN_TOL`` fail without it.
    """
    return _margins(polygon, combinations, mu, only_near=np.sqrt(2) * SCREEN_TOL) <= SCREEN_TOL


def _margins(
    polygon: Polygon, combinations: NDArray[np.intp], mu: float, only_near: float | None
) -> NDArray[np.float64]:
    """Margins in closed form; with ``only_near``, rows whose chord is farther than it get inf."""
    combos = np.asarray(combinations, dtype=np.intp)
    normals = polygon.inward_normals
    angles = np.arctan2(normals[:, 1], normals[:, 0])
    half_angle = math.atan(mu)
    centres = _sorted_rows(angles[combos])
    gaps = np.empty_like(centres)
    np.subtract(centres[:, 1:], centres[:, :-1], out=gaps[:, :-1])
    gaps[:, -1] = centres[:, 0] + 2 * np.pi - centres[:, -1]
    excess = np.max(gaps, axis=1) - 2 * half_angle - np.pi
    margins = np.zeros(len(combos))
    outside = excess > 0
    if only_near is not None:
        far = np.sin(np.minimum(excess, np.pi) / 2) > only_near
        margins[far] = np.inf
        outside &= ~far
    outside = np.flatnonzero(outside)
    if outside.size:
        # The gap runs counter-clockwise from cone k's upper edge to cone k+1's lower edge.
        widest = np.argmax(gaps[outside], axis=1)
        start = centres[outside, widest] + half_angle
        stop = centres[outside, (widest + 1) % combos.shape[1]] - half_angle
        a = np.column_stack([np.cos(start), np.sin(start)])
        b = np.column_stack([np.cos(stop), np.sin(stop)])
        margins[outside] = _chord_distance(a, b)
    return margins


def _sorted_rows(values: NDArray[np.float64]) -> NDArray[np.float64]:
    """Each row sorted, by a sorting network of column minima and maxima for up to 4 columns.

    The same values as ``np.sort(values, axis=1)``, several times faster on many short rows.
    """
    K, n = values.shape
    network = {2: ((0, 1),), 3: ((0, 1), (1, 2), (0, 1)), 4: ((0, 1), (2, 3), (0, 2), (1, 3), (1, 2))}.get(n)
    if network is None:
        return np.sort(values, axis=1)
    columns = [values[:, i].copy() for i in range(n)]
    for i, j in network:
        low = np.minimum(columns[i], columns[j])
        np.maximum(columns[i], columns[j], out=columns[j])
        columns[i] = low
    return np.column_stack(columns)


def _chord_distance(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """``min over s in [0, 1] of |(1 - s) a + s b|_inf``, row by row, in closed form.

    The function is convex and piecewise linear in ``s``; its minimum is at an end or where
    ``x = 0``, ``y = 0`` or ``|x| = |y|``.
    """
    delta = b - a
    candidates = [np.zeros(len(a)), np.ones(len(a))]
    with np.errstate(divide="ignore", invalid="ignore"):
        for numerator, denominator in (
            (-a[:, 0], delta[:, 0]),
            (-a[:, 1], delta[:, 1]),
            (a[:, 1] - a[:, 0], delta[:, 0] - delta[:, 1]),
            (-(a[:, 0] + a[:, 1]), delta[:, 0] + delta[:, 1]),
        ):
            s = numerator / denominator
            candidates.append(np.where(np.isfinite(s), np.clip(s, 0.0, 1.0), 0.0))
    s_all = np.stack(candidates, axis=1)  # (K, 6)
    points = a[:, None, :] + s_all[..., None] * delta[:, None, :]
    return np.min(np.max(np.abs(points), axis=2), axis=1)


#: Most combinations each method screens unless ``max_combinations`` says otherwise: about 20 s
#: for the closed form (0.2 us a combination), 2 minutes for the batched LP and 3 minutes for one
#: LP per combination on a 2-core machine.
#: Most combinations each method screens by default. The closed form's bound (C(10000, 2) fits,
#: the 52 million of a 198-gon with 4 fingers do not) keeps the accepted combinations, two bytes
#: per edge index, within about 100 MB per finger, and screening itself within about 10 s.
COMBINATION_LIMITS = {"closed-form": 50_000_000, "lp": 2_000_000, "lp-loop": 200_000}


@renamed_keywords(solver="lp_solver", method="screening")
def screen(
    polygon: Polygon,
    fingers: int,
    mu: float,
    *,
    screening: str = "auto",
    lp_solver: str | None = None,
    max_combinations: int | None = None,
) -> EdgeCombinations:
    """Edge combinations whose fingers can balance forces (eq. 4).

    A combination passes when ``E1 k = 0, k >= 0, 1' k = 1`` is feasible, decided as an
    equilibrium margin ``<= SCREEN_TOL``. This is necessary for a grasp, not sufficient: moment
    equilibrium is left to the region (Section 4). All methods agree; see the module docstring.

    Parameters
    ----------
    polygon
        The object.
    fingers
        Number of fingers ``n``, ``2 <= n <= d``.
    mu
        Coulomb friction coefficient, ``>= 0``.
    screening
        ``"auto"`` (default), ``"closed-form"``, ``"lp"`` (batched) or ``"lp-loop"``; see the
        module docstring.
    lp_solver
        cvxpy LP solver name (lower case) for the LP methods; default ``"clarabel"``.
    max_combinations
        Refuse, before any work, to screen more combinations than this; default
        :data:`COMBINATION_LIMITS` for the method.

    Returns
    -------
    The passing combinations in increasing order, each a tuple of increasing edge indices, as an
    :class:`EdgeCombinations`: a compact sequence that compares equal to the list of tuples.

    Raises
    ------
    RequestTooLarge
        When there are more than ``max_combinations`` combinations.
    GraspRegionError
        For a bad finger count, mu, screening method or solver name.
    """
    _validate.check_polygon(polygon)
    count = _validate.check_fingers(fingers, polygon)
    friction = _validate.check_mu(mu)
    chosen = resolve_screening(screening, lp_solver)
    d = polygon.num_edges
    check_combination_count(d, count, chosen, max_combinations)
    if chosen == "lp-loop":
        loop = [
            edges
            for edges in itertools.combinations(range(d), count)
            if equilibrium_margin(polygon.contacts(edges, friction).friction_matrix, lp_solver=lp_solver) <= SCREEN_TOL
        ]
        return EdgeCombinations(np.array(loop, dtype=np.intp), count)
    accepted: list[NDArray[np.integer]] = []
    for block in _blocks(d, count, chosen):
        if chosen == "closed-form":
            passed = _balanced(polygon, block, friction)
        else:
            passed = _batched_lp_margins(polygon, block, friction, lp_solver) <= SCREEN_TOL
        accepted.append(EdgeCombinations(block[passed], count).array)
    return EdgeCombinations(np.concatenate(accepted) if accepted else np.zeros((0, count), dtype=np.intp), count)


def check_combination_count(d: int, n: int, screening: str, limit: int | None) -> int:
    """The number of combinations, after refusing it when it is over ``limit`` (the method's default)."""
    count = math.comb(d, n)
    if limit is not None and (isinstance(limit, bool) or not isinstance(limit, numbers.Integral) or limit < 0):
        raise InvalidInput(f"max_combinations must be a whole number >= 0, got {limit!r}")
    ceiling = COMBINATION_LIMITS[resolve_screening(screening, None)] if limit is None else int(limit)
    if count > ceiling:
        raise RequestTooLarge(
            f"{d} edges and {n} fingers make C({d}, {n}) = {count:,} edge combinations, more than the "
            f"limit of {ceiling:,} for screening {screening!r}; use fewer fingers, simplify the polygon "
            "(Polygon.simplified(max_edges=...): fewer, longer edges), or pass a larger max_combinations "
            "if you mean it"
        )
    return count


def resolve_screening(screening: object, lp_solver: str | None) -> str:
    """The screening method ``screening`` asks for: ``"auto"`` resolved, ``"geometric"`` renamed."""
    if screening == "geometric":
        warn_deprecated("screening='geometric' is deprecated; use screening='closed-form'")
        screening = "closed-form"
    if screening not in SCREENING_METHODS:
        raise InvalidInput(f"screening must be one of {', '.join(SCREENING_METHODS)}; got {screening!r}")
    if screening == "auto":
        return "closed-form" if lp_solver is None else "lp"
    return str(screening)


def _blocks(d: int, n: int, screening: str) -> Iterator[NDArray[np.intp]]:
    size = _CLOSED_FORM_BLOCK if screening == "closed-form" else _LP_BATCH
    for block in combination_blocks(d, n, size):
        for start in range(0, len(block), size):
            yield block[start : start + size]


def _batched_lp_margins(
    polygon: Polygon, block: NDArray[np.intp], mu: float, solver: str | None
) -> NDArray[np.float64]:
    """Margins of a block of combinations from one LP with a separate slack per combination."""
    cones = polygon.friction_edges(mu)[block]  # (B, n, 2 cone edges, 2)
    directions = cones.reshape(len(block), -1, 2)  # (B, 2n, 2)
    count = len(block)
    # Pad to the cached problem's batch size with copies of the first row, dropped afterwards.
    padded = np.concatenate([directions, np.repeat(directions[:1], _LP_BATCH - count, axis=0)])

    def attempt(name: str) -> NDArray[np.float64]:
        lp = compiled(("margin", directions.shape[1], name), lambda: _BatchedMarginLP(directions.shape[1]))
        lp.x_parts.value = padded[:, :, 0]
        lp.y_parts.value = padded[:, :, 1]
        run_cvxpy(lp.problem, name)
        if lp.slack.value is None:  # pragma: no cover - run_cvxpy only returns on an optimum
            raise RuntimeError("optimal LP without a solution")
        return np.maximum(np.asarray(lp.slack.value, dtype=float)[:count], 0.0)

    margins, _ = with_fallbacks("lp", solver, attempt)
    return margins


class _BatchedMarginLP:
    """The margin LP of ``_LP_BATCH`` combinations at once, parametrised by their cone edges."""

    def __init__(self, m: int) -> None:
        import cvxpy as cp

        self.x_parts = cp.Parameter((_LP_BATCH, m))
        self.y_parts = cp.Parameter((_LP_BATCH, m))
        weights = cp.Variable((_LP_BATCH, m), nonneg=True)
        self.slack = cp.Variable(_LP_BATCH)
        x_sum = cp.sum(cp.multiply(self.x_parts, weights), axis=1)
        y_sum = cp.sum(cp.multiply(self.y_parts, weights), axis=1)
        constraints: list[Any] = [
            cp.sum(weights, axis=1) == 1,
            x_sum <= self.slack,
            -self.slack <= x_sum,
            y_sum <= self.slack,
            -self.slack <= y_sum,
        ]
        self.problem = cp.Problem(cp.Minimize(cp.sum(self.slack)), constraints)
