"""The pipeline: screen every edge combination, then each candidate's steps on demand.

:func:`analyze` runs Step 1 (:mod:`graspregion.screening`) at once. Each
:class:`Candidate` then computes, when first asked, its contact model
(:mod:`graspregion.contact`), its span vectors (Step 2, :mod:`graspregion.cone`), its boundary
hyperplanes (Step 3, :mod:`graspregion.hyperplanes`) and its region (Step 4,
:mod:`graspregion.region`); forces (Step 5) are in :mod:`graspregion.forces`. Force closure and
independent boxes, beyond the paper, are candidate methods too.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from ._combinations import ComplementCombinations
from ._deprecation import renamed_keywords, warn_deprecated
from .closure import every_cone_edge_in_play, force_closure, force_closure_lp
from .cone import span_vectors
from .contact import PlanarContacts
from .exceptions import InvalidInput, NotGraspable
from .hyperplanes import boundary_hyperplanes
from .independent import IndependentBox, largest_box
from .polygon import Polygon
from .region import Region
from .screening import EdgeCombinations, resolve_screening, screen

__all__ = ["CLOSURE_TESTS", "REDUCTION_CHOICES", "Analysis", "Candidate", "CandidateList", "analyze"]

#: Placements per chunk in the vectorised force-closure test.
_CLOSURE_CHUNK = 1 << 16
#: Values of ``Candidate.force_closure(test=...)``.
CLOSURE_TESTS = ("signs", "lp")
#: Values of ``analyze(reduction=...)``.
REDUCTION_CHOICES = ("auto", "enumerate", "lp")


@dataclass(frozen=True, eq=False)
class Candidate:
    """An edge combination that passes force screening (Section 3), and its steps 2-4.

    Attributes
    ----------
    polygon, edges, mu
        The object, the edges (increasing) and the friction coefficient.
    lp_solver
        cvxpy LP solver for the region's ``"lp"`` reduction and the LP force-closure test.
    reduction
        The region's reduction (see :class:`Region`).
    """

    polygon: Polygon
    edges: tuple[int, ...]
    mu: float
    lp_solver: str | None = field(default=None, repr=False)
    reduction: str = field(default="enumerate", repr=False)

    @property
    def solver(self) -> str | None:
        """Deprecated: :attr:`lp_solver`."""
        warn_deprecated("Candidate.solver is deprecated; use Candidate.lp_solver")
        return self.lp_solver

    @property
    def method(self) -> str:
        """Deprecated: :attr:`reduction`."""
        warn_deprecated("Candidate.method is deprecated; use Candidate.reduction")
        return self.reduction

    @property
    def fingers(self) -> int:
        """Number of fingers ``n``."""
        return len(self.edges)

    @cached_property
    def contacts(self) -> PlanarContacts:
        """The contact model of the fingers on these edges (:mod:`graspregion.contact`)."""
        return PlanarContacts(self.polygon, self.edges, self.mu)

    @cached_property
    def span_vectors(self) -> NDArray[np.float64]:
        """``H``, the ``(2n, J)`` span vectors of the force cone (eq. 7), max entry 1 per column."""
        return _readonly(span_vectors(self.contacts.friction_matrix))

    @cached_property
    def hyperplanes(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(A, b)``, the boundary hyperplanes of eq. 14 and 16: ``(n, J)`` and ``(J,)``."""
        A, b = boundary_hyperplanes(self.contacts, self.span_vectors)
        return _readonly(A), _readonly(b)

    @cached_property
    def region(self) -> Region:
        """The graspable finger position region, built on first access (eq. 24)."""
        A, b = self.hyperplanes
        region = Region(
            A,
            b,
            self.contacts.lengths,
            scale=self.polygon.size,
            lp_solver=self.lp_solver,
            edges=self.edges,
            reduction=self.reduction,
        )
        region._candidate = self
        return region

    # ------------------------------------------------------------------- beyond the paper
    @renamed_keywords(points="placements", method="test")
    def force_closure(self, placements: ArrayLike, *, test: str = "signs") -> bool | NDArray[np.bool_]:
        """Whether each placement is a force-closure grasp (beyond the paper).

        The contact wrenches positively span the plane's wrench space: the origin is strictly
        inside the convex hull of the primitive wrenches. That is the interior of the region,
        minus degenerate sets (see :mod:`graspregion.closure`). Placements outside the edge box
        are not.

        Parameters
        ----------
        placements
            One ``(n,)`` placement or an ``(m, n)`` array.
        test
            ``"signs"``: the characterisation by hyperplane signs and a rank test, vectorised;
            ``"lp"``: one LP per placement (``max t s.t. W k = 0, k >= t, 1'k = 1``) and the rank
            test, the reference. (``"auto"``, the old name of ``"signs"``, is deprecated.)

        Returns
        -------
        A bool for one placement, else an ``(m,)`` bool array.
        """
        if test == "auto":
            warn_deprecated("force_closure(test='auto') is deprecated; use test='signs'")
            test = "signs"
        if test not in CLOSURE_TESTS:
            raise InvalidInput(f"test must be one of {', '.join(CLOSURE_TESTS)}; got {test!r}")
        values = _validate.check_placement_array(placements, self.fingers)
        flat = values.reshape(-1, self.fingers)
        if test == "lp":
            closed = force_closure_lp(self.contacts, flat, lp_solver=self.lp_solver)
        else:
            A, b = self.hyperplanes
            closed = np.zeros(len(flat), dtype=bool)
            for start in range(0, len(flat), _CLOSURE_CHUNK):
                chunk = flat[start : start + _CLOSURE_CHUNK]
                closed[start : start + _CLOSURE_CHUNK] = force_closure(self.contacts, self.span_vectors, A, b, chunk)
        return bool(closed[0]) if values.ndim == 1 else closed

    @cached_property
    def force_closure_volume(self) -> float:
        """Measure of the force-closure placements (beyond the paper).

        The force-closure set is the region's interior minus sets of measure zero, or nothing
        (see :mod:`graspregion.closure`): so its measure is the region's volume when the interior
        point of some full-dimensional piece is in force closure, and 0 otherwise.
        """
        region = self.region
        if region.volume == 0.0 or not every_cone_edge_in_play(self.span_vectors):
            return 0.0
        centres = [piece.interior_point for piece in region.pieces if piece.dim == self.fingers]
        return region.volume if centres and bool(np.any(self.force_closure(np.array(centres)))) else 0.0

    @renamed_keywords(solver="conic_solver")
    def independent_box(
        self,
        *,
        around: ArrayLike | None = None,
        objective: str = "volume",
        closure: bool = False,
        conic_solver: str | None = None,
    ) -> IndependentBox:
        """The largest box of placements, all graspable: one interval per finger (beyond the paper).

        Each finger may then be anywhere in its interval, independently of the others. Exact for
        any number of fingers (the method is in :mod:`graspregion.independent`): every boundary
        function is monotone along the edges, so a box is inside the region exactly when its top
        corner avoids the upper failing set and its bottom corner the lower one; that is ``J^2``
        small convex problems, one per pair of span vectors.

        Parameters
        ----------
        around
            A placement the box must contain (the largest box *around* it); default anywhere.
        objective
            ``"volume"`` (largest product of interval lengths) or ``"width"`` (largest shortest
            interval).
        closure
            Require force closure in the whole box, not only equilibrium.
        conic_solver
            cvxpy backend for the box problems (an LP for the width, an exponential-cone program
            for the volume); default Clarabel, with fallbacks.

        Raises
        ------
        NotGraspable
            When no such box exists (for instance ``around`` outside the region, or no force
            closure anywhere).
        """
        if closure and not every_cone_edge_in_play(self.span_vectors):
            raise NotGraspable(
                f"edges {self.edges}: some friction-cone edge never balances, so no grasp is in force closure"
            )
        if around is not None:
            around = _validate.check_placement(around, self.edges, self.polygon)
        A, b = self.hyperplanes
        return largest_box(
            A,
            b,
            self.contacts.lengths,
            self.edges,
            scale=self.polygon.size,
            around=around,
            objective=objective,
            closure=closure,
            conic_solver=conic_solver,
        )

    def independent_regions(self, **options: Any) -> IndependentBox:
        """Deprecated: :meth:`independent_box` (it returns one box)."""
        warn_deprecated("Candidate.independent_regions is deprecated; use Candidate.independent_box")
        return self.independent_box(**options)


class CandidateList(Sequence[Candidate]):
    """The candidates of an analysis, in edge order, made when first looked at.

    Only the edge combinations are stored (:attr:`combinations`); a :class:`Candidate` is created
    the first time it is indexed or iterated over and kept, so each one's region is built once.
    """

    def __init__(
        self, polygon: Polygon, combinations: EdgeCombinations, mu: float, lp_solver: str | None, reduction: str
    ) -> None:
        self._polygon, self._combinations = polygon, combinations
        self._mu, self._lp_solver, self._reduction = mu, lp_solver, reduction
        self._made: dict[int, Candidate] = {}

    @property
    def combinations(self) -> EdgeCombinations:
        """The candidates' edge tuples."""
        return self._combinations

    def __len__(self) -> int:
        return len(self._combinations)

    @overload
    def __getitem__(self, index: int) -> Candidate: ...

    @overload
    def __getitem__(self, index: slice) -> list[Candidate]: ...

    def __getitem__(self, index: int | slice) -> Candidate | list[Candidate]:
        if isinstance(index, slice):
            return [self[k] for k in range(*index.indices(len(self)))]
        if index < 0:
            index += len(self)
        if not 0 <= index < len(self):
            raise IndexError("candidate index out of range")
        made = self._made.get(index)
        if made is None:
            made = Candidate(self._polygon, self._combinations[index], self._mu, self._lp_solver, self._reduction)
            # Two threads may make the same candidate at once; the first one stored is kept.
            made = self._made.setdefault(index, made)
        return made

    def __iter__(self) -> Iterator[Candidate]:
        return (self[k] for k in range(len(self)))

    def __repr__(self) -> str:
        return f"CandidateList({len(self)} candidates)"


@dataclass(frozen=True, eq=False)
class Analysis:
    """Result of :func:`analyze`.

    Attributes
    ----------
    polygon, fingers, mu
        The inputs.
    candidates
        :class:`Candidate` objects, sorted by edges (a :class:`CandidateList`: each made when first
        looked at).
    rejected
        Edge tuples that fail force screening, sorted (generated lazily from the candidates).
    """

    polygon: Polygon
    fingers: int
    mu: float
    candidates: CandidateList
    rejected: ComplementCombinations

    def candidate(self, edges: Sequence[int]) -> Candidate:
        """The candidate on these edges (in any order)."""
        key = tuple(sorted(int(e) for e in edges))
        index = self.candidates.combinations.index_of(key)
        if index is None:
            raise InvalidInput(f"edges {key} are not a candidate (rejected or not {self.fingers} edges)")
        return self.candidates[index]


def _old_method(value: Any) -> Mapping[str, Any]:
    """``analyze(method=...)`` chose screening and reduction together."""
    if value in ("lp", "lp-loop"):
        return {"screening": value, "reduction": "lp"}
    if value == "geometric":
        return {"screening": "closed-form", "reduction": "enumerate"}
    return {"screening": value, "reduction": "auto"}


@renamed_keywords(solver="lp_solver", method=_old_method)
def analyze(
    polygon: Polygon,
    fingers: int,
    mu: float,
    *,
    screening: str = "auto",
    reduction: str = "auto",
    lp_solver: str | None = None,
    max_combinations: int | None = None,
) -> Analysis:
    """Screen every edge combination and set up the candidates' regions (Sections 3-4).

    Screening runs now; span vectors, hyperplanes and regions are computed when first asked for.

    Parameters
    ----------
    polygon
        The object.
    fingers
        Number of fingers, ``2 <= fingers <= polygon.num_edges``.
    mu
        Coulomb friction coefficient, ``>= 0``.
    screening
        ``"auto"`` (default: the closed form, or the LP when ``lp_solver`` is named),
        ``"closed-form"``, ``"lp"`` (batched) or ``"lp-loop"``; see :func:`screen`.
    reduction
        How regions are reduced: ``"auto"`` (default: ``"enumerate"``, or ``"lp"`` when
        ``lp_solver`` is named or screening is by LP), ``"enumerate"`` or ``"lp"``; see
        :class:`Region`. Every choice gives the same answers.
    lp_solver
        cvxpy LP solver (lower case) for screening and regions; default ``"clarabel"``.
    max_combinations
        Refuse larger requests up front (see :func:`screen`).

    Returns
    -------
    Analysis

    Raises
    ------
    RequestTooLarge
        When there are too many edge combinations to screen.
    """
    friction = _validate.check_mu(mu)
    if reduction not in REDUCTION_CHOICES:
        raise InvalidInput(f"reduction must be one of {', '.join(REDUCTION_CHOICES)}; got {reduction!r}")
    chosen = resolve_screening(screening, lp_solver)
    accepted = screen(
        polygon, fingers, friction, screening=chosen, lp_solver=lp_solver, max_combinations=max_combinations
    )
    if reduction == "auto":
        reduction = "lp" if chosen in ("lp", "lp-loop") else "enumerate"
    count = int(fingers)
    return Analysis(
        polygon,
        count,
        friction,
        CandidateList(polygon, accepted, friction, lp_solver, reduction),
        ComplementCombinations(polygon.num_edges, count, accepted),
    )


def _readonly(values: ArrayLike) -> NDArray[np.float64]:
    array = np.array(values, dtype=float)
    array.setflags(write=False)
    return array
