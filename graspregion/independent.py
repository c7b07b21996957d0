"""Independent contact regions: boxes where each finger may be anywhere in its interval.

Beyond the paper.

A box ``[a, b]`` (``a <= b`` componentwise) is an *independent region* when every placement in it
is graspable: each finger can be placed anywhere in ``[a_i, b_i]`` on its edge, whatever the
others do, which makes the grasp robust to positioning error.

Why this is exact and cheap. Every boundary function ``g_j(l) = A[:, j] . l + b[j]`` is monotone
in each coordinate, with one sign for the whole polygon: ``A[i, j] = s (k_i1 + k_i2) / sqrt(1 + mu^2)``
where ``s = +1`` for a counter-clockwise polygon and ``-1`` for a clockwise one (moving a finger
along its edge turns the object's moment one way). With ``G = s g``, every ``G_j`` is
nondecreasing. A placement fails when all ``G_j > 0`` (an *upper* set) or all ``G_j < 0`` (a
*lower* set). So a box avoids the first exactly when its top corner ``b`` does, and the second
exactly when its bottom corner ``a`` does:

    [a, b] inside the region  <=>  min_j G_j(b) <= 0  and  max_k G_k(a) >= 0.

Each condition is a union of half-spaces, one per span vector. For each pair ``(j, k)`` the box
problem is convex: ``G_j(b) <= 0``, ``G_k(a) >= 0``, ``0 <= a <= b <= L`` (and ``a <= p <= b`` for a
box around ``p``), maximising ``sum_i log(b_i - a_i)`` (volume; an exponential-cone problem) or
the smallest width ``min_i (b_i - a_i)`` (an LP). The best of the ``J^2`` pairs is the global
optimum, for any number of fingers. For force closure the conditions are strict (``< 0``,
``> 0``): they are imposed with a margin of ``CLOSURE_MARGIN_RTOL * size`` in distance.

Numerics. The problems are posed in units of the object's size. The width LP decides whether a
pair admits a box; a pair whose widest box is thinner than :data:`FLAT_RTOL` of the size is
scored by that box rather than by the volume problem, on which interior-point solvers are
inaccurate then. So when every box in the region is that thin (near-degenerate regions, such as
``mu`` below ~1e-4), the box returned maximises the smallest width, not the volume. The solver's
corners are snapped to an edge's end within ``VERTEX_RTOL * size`` and then moved back onto
the right side of their hyperplanes, so that the returned box lies inside the region, not ~1e-8
outside it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._deprecation import renamed_keywords
from .exceptions import InvalidInput, NotGraspable, RequestTooLarge, SolverError
from .solvers import compiled, run_cvxpy, with_fallbacks
from .tolerances import CLOSURE_MARGIN_RTOL, FLAT_RTOL, LENGTH_RTOL, ROUNDING_ATOL, SIGN_RTOL, TIE_RTOL, VERTEX_RTOL

__all__ = ["IndependentBox", "largest_box"]

OBJECTIVES = ("volume", "width")
#: Most pair problems a box search may solve (each a small convex problem, a few ms).
PAIR_LIMIT = 4_000


@dataclass(frozen=True)
class IndependentBox:
    """An axis-aligned box of placements, all graspable: finger ``i`` anywhere in ``[lower[i], upper[i]]``.

    Attributes
    ----------
    lower, upper
        ``(n,)`` corners ``a`` and ``b``.
    edges
        The fingers' edges.
    objective
        ``"volume"`` or ``"width"``: what was maximised.
    closure
        Whether the box was asked to be in force closure rather than only equilibrium.
    pair
        The span vectors ``(j, k)`` whose half-spaces bound the top and bottom corners.
    """

    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    edges: tuple[int, ...]
    objective: str
    closure: bool
    pair: tuple[int, int]

    @property
    def widths(self) -> NDArray[np.float64]:
        """``upper - lower``, one interval length per finger."""
        return self.upper - self.lower

    @property
    def volume(self) -> float:
        """``prod(upper - lower)``."""
        return float(np.prod(self.widths))

    @property
    def min_width(self) -> float:
        """The shortest interval."""
        return float(self.widths.min())

    def contains(self, points: ArrayLike) -> bool | NDArray[np.bool_]:
        """Whether placements lie in the box (closed)."""
        x = np.asarray(points, dtype=float)
        inside = np.all((x >= self.lower) & (x <= self.upper), axis=-1)
        return bool(inside) if x.ndim == 1 else inside


class _PairBoxProgram:
    """One pair's box problem (see :func:`_pair_box`), parametrised by its data and compiled once per thread.

    cvxpy canonicalises a problem on every solve unless it is parametrised (DPP), which cost
    about 10 ms of the 12 ms of each of the ``J^2`` pair problems.
    """

    def __init__(self, goal: str, n: int, around: bool) -> None:
        import cvxpy as cp

        self.top_a, self.bottom_a, self.lengths = cp.Parameter(n), cp.Parameter(n), cp.Parameter(n)
        self.top_rhs, self.bottom_rhs = cp.Parameter(), cp.Parameter()
        self.point = cp.Parameter(n) if around else None
        self.lower, self.upper = cp.Variable(n), cp.Variable(n)
        constraints = [
            self.lower >= 0,
            self.upper <= self.lengths,
            self.upper >= self.lower,
            self.top_a @ self.upper <= self.top_rhs,
            self.bottom_a @ self.lower >= self.bottom_rhs,
        ]
        if self.point is not None:
            constraints += [self.lower <= self.point, self.upper >= self.point]
        # sum(log) rather than geo_mean: Clarabel's exponential cone stays accurate where the
        # geo_mean chain of second-order cones stalls on boxes touching an edge's end.
        widths = self.upper - self.lower
        goal_expression = cp.sum(cp.log(widths)) if goal == "volume" else cp.min(widths)
        self.problem = cp.Problem(cp.Maximize(goal_expression), constraints)


@renamed_keywords(solver="conic_solver")
def largest_box(
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    lengths: NDArray[np.float64],
    edges: tuple[int, ...],
    *,
    scale: float,
    around: ArrayLike | None = None,
    objective: str = "volume",
    closure: bool = False,
    conic_solver: str | None = None,
) -> IndependentBox:
    """The largest box inside the region ``{min_j g_j <= 0 <= max_j g_j}`` within ``[0, L]``.

    Parameters
    ----------
    A, b
        The region's hyperplanes (eq. 14-19).
    lengths
        Edge lengths ``L``.
    scale
        The object's size (for the force-closure margin).
    around
        A placement the box must contain; default: the largest box anywhere.
    objective
        ``"volume"`` (default) or ``"width"`` (the smallest interval).
    closure
        Require force closure (strict inequalities, with a margin) instead of equilibrium.
    conic_solver
        cvxpy backend for the pair problems (the width LP and the exponential-cone volume
        program); default Clarabel, with fallbacks.

    Raises
    ------
    NotGraspable
        When no box (not even a point) satisfies the conditions, e.g. ``around`` outside the region.
    """
    if objective not in OBJECTIVES:
        raise InvalidInput(f"objective must be one of {', '.join(OBJECTIVES)}; got {objective!r}")
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    n, J = A.shape
    if J == 0:
        raise NotGraspable(f"edges {edges} have no span vectors: no placement is graspable")
    if J * J > PAIR_LIMIT:
        raise RequestTooLarge(
            f"the largest box solves one convex problem per pair of span vectors: {J} span vectors make "
            f"{J * J:,} (limit {PAIR_LIMIT:,}); use fewer fingers"
        )
    sign = 1.0 if np.all(A >= -SIGN_RTOL * np.abs(A).max()) else -1.0
    if sign < 0 and not np.all(A <= SIGN_RTOL * np.abs(A).max()):  # pragma: no cover - impossible for a polygon
        raise InvalidInput("the hyperplanes are not monotone: A must have one sign")
    norms = np.linalg.norm(A, axis=0)
    G_A, G_b = sign * A / norms, sign * b / norms  # nondecreasing, in distance units
    # Strictly beyond force_closure's own tolerance (LENGTH_RTOL * scale), whatever the rounding.
    margin = CLOSURE_MARGIN_RTOL * scale if closure else 0.0
    point = None if around is None else np.asarray(around, dtype=float)
    if point is not None and point.shape != (n,):
        raise InvalidInput(f"around must have {n} coordinates, got shape {point.shape}")

    best: tuple[float, NDArray[np.float64], NDArray[np.float64], tuple[int, int]] | None = None
    for j in range(J):
        for k in range(J):
            found = _pair_box(
                G_A[:, j], G_b[j], G_A[:, k], G_b[k], lengths, margin, scale, point, objective, conic_solver
            )
            if found is not None and (best is None or found[0] > best[0] + TIE_RTOL * abs(found[0])):
                best = (found[0], found[1], found[2], (j, k))
    if best is None:
        where = "" if point is None else f" containing l = {point.tolist()}"
        raise NotGraspable(
            f"no box of placements on edges {edges}{where} is {'in force closure' if closure else 'graspable'}"
        )
    _, lower, upper, pair = best
    return IndependentBox(lower=lower, upper=upper, edges=edges, objective=objective, closure=closure, pair=pair)


def _pair_box(
    top_a: NDArray[np.float64],
    top_b: float,
    bottom_a: NDArray[np.float64],
    bottom_b: float,
    lengths: NDArray[np.float64],
    margin: float,
    scale: float,
    point: NDArray[np.float64] | None,
    objective: str,
    solver: str | None,
) -> tuple[float, NDArray[np.float64], NDArray[np.float64]] | None:
    """The best box whose top corner satisfies ``G_j <= -margin`` and bottom ``G_k >= margin``.

    The solver's corners are then snapped to an edge's end when within ``VERTEX_RTOL * scale``
    of it, and moved back onto the right side of their hyperplanes, which solver
    tolerance and snapping can leave them ~1e-8 beyond: the box returned is inside the region.
    The problems are posed in units of ``scale``, so that the solvers see the same numbers for
    an object of any size.
    """
    top_b, bottom_b, margin = top_b / scale, bottom_b / scale, margin / scale
    lengths = lengths / scale
    point = None if point is None else point / scale
    # Quick infeasibility: the top corner can go no lower than the bottom of the box range.
    lowest_top = point if point is not None else np.zeros_like(lengths)
    highest_bottom = point if point is not None else lengths
    if (
        top_a @ lowest_top + top_b > -margin + ROUNDING_ATOL
        or bottom_a @ highest_bottom + bottom_b < margin - ROUNDING_ATOL
    ):
        return None

    def solve(goal_name: str) -> tuple[float, NDArray[np.float64], NDArray[np.float64]] | None:
        def attempt(name: str) -> tuple[float, NDArray[np.float64], NDArray[np.float64]] | None:
            box = compiled(
                ("independent-box", goal_name, len(lengths), point is not None, name),
                lambda: _PairBoxProgram(goal_name, len(lengths), point is not None),
            )
            box.top_a.value, box.top_rhs.value = top_a, -margin - top_b
            box.bottom_a.value, box.bottom_rhs.value = bottom_a, margin - bottom_b
            box.lengths.value = lengths
            if box.point is not None:
                box.point.value = point
            try:
                run_cvxpy(box.problem, name)
            except SolverError as exn:
                # Only the width LP decides feasibility; the volume problem is solved once it has
                # found a box of positive width, so "infeasible" there is a solver failure.
                if goal_name == "width" and exn.status in ("infeasible", "infeasible_inaccurate"):
                    return None
                raise
            lower, upper = (np.asarray(x.value, dtype=float).copy() for x in (box.lower, box.upper))
            return float(box.problem.value), lower, upper

        kind = "conic" if goal_name == "volume" else "lp"
        return with_fallbacks(
            kind, solver, attempt, label="independent-box " + ("conic program" if kind == "conic" else "LP")
        )[0]

    # The width LP first: it is robust, and it decides feasibility. When its box is thinner than
    # FLAT_RTOL the log-volume problem has almost no interior and interior-point methods stall on
    # it; such a pair is scored by the width box, whose volume is within FLAT_RTOL * size *
    # prod(L) / min(L) of the pair's best (negligible beside any box of real width).
    result = solve("width")
    if result is not None and objective == "volume" and result[0] > FLAT_RTOL:
        result = solve("volume")
    if result is None:
        return None
    _, lower, upper = result
    snap = VERTEX_RTOL
    lower = np.clip(np.where(lower <= snap, 0.0, lower), 0.0, lengths)
    upper = np.clip(np.where(upper >= lengths - snap, lengths, upper), lower, lengths)
    # top_a and bottom_a are unit vectors with nonnegative entries, so stepping a corner along
    # them changes its G by exactly the step: the smallest move that restores the constraint.
    # A flat box may then cross itself (by the solver's tolerance), and uncrossing it undoes a
    # little of the step: a few rounds leave it far inside the region's own tolerance.
    for _ in range(3):
        upper = upper - max(float(top_a @ upper + top_b + margin), 0.0) * top_a
        lower = lower + max(float(margin - (bottom_a @ lower + bottom_b)), 0.0) * bottom_a
        # With a force-closure margin, crossing means the solver accepted an infeasible pair
        # within its tolerance (the 1e-8 margin is at it): there is no box for this pair.
        if margin > 0 and np.any(lower > upper + TIE_RTOL):
            return None
        lower = np.clip(np.minimum(lower, upper), 0.0, lengths)
        upper = np.clip(upper, lower, lengths)
    slack = 0.1 * LENGTH_RTOL
    if top_a @ upper + top_b > -margin + slack or bottom_a @ lower + bottom_b < margin - slack:
        return None
    widths = upper - lower
    score = float(np.prod(widths) ** (1 / len(widths))) if objective == "volume" else float(widths.min())
    return score * scale, lower * scale, upper * scale
