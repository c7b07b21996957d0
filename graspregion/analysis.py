"""The pipeline: screen every edge combination, then each candidate's steps on demand.

:func:`analyze` runs Step 1 (:mod:`graspregion.screening`) at once. Each
:class:`Candidate` then computes, when first asked, its contact model
(:mod:`graspregion.contact`), its span vectors (Step 2, :mod:`graspregion.cone`), its boundary
hyperplanes (Step 3, :mod:`graspregion.hyperplanes`) and its region (Step 4,
:mod:`graspregion.region`); forces (Step 5) are in :mod:`graspregion.forces`. Force closure and
independent boxes, beyond the paper, are candidate methods too.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from ._combinations import ComplementCombinations
from ._deprecation import renamed_keywords, warn_deprecated
from .closure import every_cone_edge_in_play, force_closure, force_closure_lp
from .cone import cone_edges_in_play, span_vector_supports, span_vectors
from .contact import ContactBatch, PlanarContacts, contact_batch
from .exceptions import InvalidInput, NotGraspable
from .hyperplanes import boundary_hyperplanes, hyperplane_rows_batch
from .independent import IndependentBox, largest_box
from .polygon import Polygon
from .region import Region
from .screening import EdgeCombinations, resolve_screening, screen
from .tolerances import EPSILON_TABLE_RTOL, RANK_RTOL
from .volume import batched_fill_fractions, representable_box_volume

__all__ = [
    "CLOSURE_TESTS",
    "COLUMNS",
    "DEFAULT_COLUMNS",
    "REDUCTION_CHOICES",
    "SORT_KEYS",
    "Analysis",
    "Candidate",
    "CandidateList",
    "CandidateTable",
    "analyze",
]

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
        if len(flat) == 0:
            return np.zeros(0, dtype=bool)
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


#: Values of ``Analysis.table(sort=...)`` and the columns they sort by.
#: Sort keys of :meth:`Analysis.table` and the column each sorts by (largest first, except ``value``
#: for ``"min-force"``, smallest first).
SORT_KEYS = {
    "volume": "volume",
    "fill": "fill",
    "closure": "force_closure_volume",
    "epsilon": "epsilon",
    "J": "J",
    "value": "value",
}
#: The columns :meth:`Analysis.table` gives by default, and every column it can give.
DEFAULT_COLUMNS = ("edges", "J", "volume", "box_volume", "fill")
COLUMNS = ("index", *DEFAULT_COLUMNS, "force_closure_volume", "epsilon", "placement", "value")
#: Candidates per block of the batched computations (bounds memory whatever their number). Measured
#: on random_star(100, 0) with 3 fingers, random_star(20, 0) with 4 and random_star(1000, 0) with 2:
#: the whole call is within a few per cent of its best from 4096 to 16384, 8192 best (smaller
#: blocks slow the volumes down; the rest of the call alone is fastest near 4096).
_BLOCK = 8192


class CandidateTable(Mapping[str, NDArray[Any]]):
    """Every candidate's results as named numpy columns (:meth:`Analysis.table`).

    A mapping from column name to an array with one row per candidate: ``edges`` is ``(m, n)``,
    ``placement`` ``(m, n)``, the others ``(m,)``. Turn it into a table of another library with
    :meth:`to_pandas` or :meth:`to_arrow` (or ``pandas.DataFrame(table.flat())``).
    """

    def __init__(self, columns: Mapping[str, NDArray[Any]]) -> None:
        self._columns = {name: _readonly_any(values) for name, values in columns.items()}
        lengths = {len(values) for values in self._columns.values()}
        if len(lengths) > 1:  # pragma: no cover - built consistently by Analysis.table
            raise ValueError("columns of different lengths")

    def __getitem__(self, name: str) -> NDArray[Any]:
        return self._columns[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._columns)

    def __len__(self) -> int:
        return len(self._columns)

    @property
    def rows(self) -> int:
        """Number of candidates (rows)."""
        return len(next(iter(self._columns.values()))) if self._columns else 0

    def flat(self) -> dict[str, NDArray[Any]]:
        """One-dimensional columns: ``edges`` becomes ``edge_0 .. edge_{n-1}``, ``placement`` ``l_0 ..``."""
        out: dict[str, NDArray[Any]] = {}
        for name, values in self._columns.items():
            if values.ndim == 2:
                prefix = "edge" if name == "edges" else "l"
                for i in range(values.shape[1]):
                    out[f"{prefix}_{i}"] = values[:, i]
            else:
                out[name] = values
        return out

    def to_pandas(self) -> Any:
        """A :class:`pandas.DataFrame` with the :meth:`flat` columns (needs pandas)."""
        try:
            import pandas
        except ImportError:
            raise InvalidInput("to_pandas needs pandas: pip install pandas") from None
        return pandas.DataFrame(self.flat())

    def to_arrow(self) -> Any:
        """A :class:`pyarrow.Table`; ``edges`` and ``placement`` are fixed-size list columns (needs pyarrow)."""
        try:
            import pyarrow as pa
        except ImportError:
            raise InvalidInput("to_arrow needs pyarrow: pip install graspregion[batch]") from None
        arrays = {}
        for name, values in self._columns.items():
            if values.ndim == 2:
                arrays[name] = pa.FixedSizeListArray.from_arrays(pa.array(values.reshape(-1)), values.shape[1])
            else:
                arrays[name] = pa.array(values)
        return pa.table(arrays)

    def head(self, rows: int) -> CandidateTable:
        """The first ``rows`` rows."""
        return CandidateTable({name: values[:rows] for name, values in self._columns.items()})

    def to_dicts(self) -> list[dict[str, Any]]:
        """One JSON-ready dict per candidate."""
        return [{name: values[k].tolist() for name, values in self._columns.items()} for k in range(self.rows)]

    def __repr__(self) -> str:
        return f"CandidateTable({self.rows} candidates: {', '.join(self._columns)})"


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

    # ------------------------------------------------------------------ whole objects, batched
    def _batched(self, progress: Callable[[int, int], None] | None) -> dict[str, NDArray[Any]]:
        """J and fill fractions of every candidate, block by block, cached."""
        cached = self.__dict__.get("_whole")
        if cached is not None:
            return cached
        combos = self.candidates.combinations.array
        m = len(combos)
        J = np.zeros(m, dtype=np.intp)
        fill = np.zeros(m)
        polygon, mu = self.polygon, self.mu
        for start in range(0, m, _BLOCK):
            block = combos[start : start + _BLOCK].astype(np.intp)
            contacts = contact_batch(polygon, block, mu)
            rows = hyperplane_rows_batch(contacts)
            stop = start + len(block)
            J[start:stop] = rows.J
            fill[start:stop] = batched_fill_fractions(rows.A, rows.b, rows.mask, contacts.lengths, polygon.size)
            if progress is not None:
                progress(stop, m)
        if progress is not None and m == 0:
            progress(0, 0)
        result = {"J": J, "fill": fill}
        object.__setattr__(self, "_whole", result)  # the same values whichever thread stores them
        return result

    def _closure(self, progress: Callable[[int, int], None] | None) -> NDArray[np.bool_]:
        """Per candidate: force closure is possible (see :meth:`force_closure_volumes`), cached.

        Tested only on the candidates with a region: every cone edge in play, and the rank test.
        """
        cached = self.__dict__.get("_closure_flags")
        if cached is not None:
            return cached
        whole = self._batched(progress)
        closure = np.zeros(len(whole["fill"]), dtype=bool)
        tested = np.flatnonzero(whole["fill"] > 0)
        combos = self.candidates.combinations.array
        for start in range(0, len(tested), _BLOCK):
            chosen = tested[start : start + _BLOCK]
            contacts = contact_batch(self.polygon, combos[chosen].astype(np.intp), self.mu)
            K, n = contacts.lengths.shape
            supports = span_vector_supports(contacts.cone_edges.reshape(K, 2 * n, 2))
            in_play = cone_edges_in_play(supports, 2 * n)
            closure[chosen] = in_play & _wrenches_span(contacts, self.polygon, self.mu)
        object.__setattr__(self, "_closure_flags", closure)
        return closure

    def fill_fractions(self, *, progress: Callable[[int, int], None] | None = None) -> NDArray[np.float64]:
        """Every candidate's exact fill fraction (volume over box volume), ``(m,)``, in candidate order.

        Computed in blocks across candidates, vectorised (:mod:`graspregion.volume`), in units of
        the object's size: the same at every scale. ``progress(done, total)`` is called after each
        block.
        """
        return self._batched(progress)["fill"].copy()

    def box_volumes(self) -> NDArray[np.float64]:
        """Every candidate's edge-box volume ``prod(L)``, ``(m,)``.

        Raises
        ------
        InvalidInput
            When they are outside the range of a float (use :meth:`fill_fractions`).
        """
        lengths = self.polygon.edge_lengths[self.candidates.combinations.array.astype(np.intp)]
        with np.errstate(over="ignore", under="ignore"):
            boxes = np.prod(lengths, axis=1)
        bad = np.flatnonzero(~np.isfinite(boxes) | (boxes < np.finfo(float).tiny))
        if len(bad):
            representable_box_volume(lengths[bad[0]], self.polygon.size)  # raises, saying why
        return boxes

    def volumes(self, *, progress: Callable[[int, int], None] | None = None) -> NDArray[np.float64]:
        """Every candidate's exact region volume (eq. 24), ``(m,)``, in the order of :attr:`candidates`.

        Batched across candidates (:meth:`fill_fractions` times :meth:`box_volumes`), equal to each
        ``candidate.region.volume``. ``progress(done, total)`` is called after each block.
        """
        return self.fill_fractions(progress=progress) * self.box_volumes()

    def force_closure_volumes(self, *, progress: Callable[[int, int], None] | None = None) -> NDArray[np.float64]:
        """Every candidate's force-closure volume, ``(m,)``: its region's volume, or 0.

        See :attr:`Candidate.force_closure_volume`.

        The force-closure set is the region's interior minus sets of measure zero when every
        friction-cone edge appears in some span vector and the primitive wrenches span R^3 at a
        generic placement; else it is empty. Both tests are vectorised across candidates.
        """
        return np.where(self._closure(progress), self.volumes(progress=progress), 0.0)

    def table(
        self,
        columns: Sequence[str] = DEFAULT_COLUMNS,
        *,
        sort: str | None = None,
        nonempty: bool = False,
        limit: int | None = None,
        objective: str = "min-force",
        wrench: ArrayLike = (0.0, 0.0, 0.0),
        gravity: ArrayLike | None = None,
        min_normal: float = 1.0,
        progress: Callable[[int, int], None] | None = None,
    ) -> CandidateTable:
        """Every candidate's results as named numpy columns (a :class:`CandidateTable`).

        Parameters
        ----------
        columns
            Any of (in any order):

            - ``"index"``: the candidate's position in :attr:`candidates` (after sorting and
              filtering, the way back to each :class:`Candidate`);
            - ``"edges"`` ``(m, n)``, ``"J"`` (span vectors), ``"volume"``, ``"box_volume"`` and
              ``"fill"`` (the default set; batched, exact);
            - ``"force_closure_volume"`` (batched, exact);
            - ``"epsilon"``: the best Ferrari-Canny epsilon (L1) over the candidate's placements,
              certified to within :data:`~graspregion.tolerances.EPSILON_TABLE_RTOL` (relative) by
              :func:`graspregion.optimal_placement`; 0 where no placement is in force closure.
              One search per candidate with force closure (about 0.1-0.5 s each): use
              ``nonempty`` and ``limit`` with another ``sort`` to keep it to a few;
            - ``"placement"`` ``(m, n)`` and ``"value"``: the optimal placement and its objective
              (``objective``, ``wrench``, ``gravity``, ``min_normal``), NaN where none exists;
              for ``"min-force"`` batched (:func:`graspregion.optimal_placements`).
        sort
            ``"volume"``, ``"fill"``, ``"closure"`` (force-closure volume), ``"epsilon"``,
            ``"J"``: largest first; ``"value"``: best first (smallest ``|F|`` for
            ``"min-force"``, largest epsilon otherwise); NaN last. Ties keep candidate order.
            Default: candidate order (edges, lexicographic).
        nonempty
            Keep only candidates whose region has positive volume.
        limit
            Keep at most this many rows, after filtering and sorting. Columns that are not
            needed to sort are computed for the kept rows only.
        objective, wrench, gravity, min_normal
            For the ``placement`` and ``value`` columns, as for
            :func:`graspregion.optimal_placement`.
        progress
            ``progress(done, total)`` after each block of candidates (for each stage).

        Examples
        --------
        >>> import graspregion as gr
        >>> square = gr.Polygon([[0, 0], [1, 0], [1, 1], [0, 1]])
        >>> table = gr.analyze(square, 2, 0.5).table(sort="volume")
        >>> table["edges"].tolist(), table["fill"].round(3).tolist()
        ([[0, 2], [1, 3]], [0.75, 0.75])
        """
        if isinstance(columns, str) or not isinstance(columns, Sequence):
            raise InvalidInput(
                f"columns must be a sequence of column names (some of {', '.join(COLUMNS)}); got {columns!r}"
            )
        unknown = [c for c in columns if c not in COLUMNS]
        if unknown:
            raise InvalidInput(f"unknown columns {unknown}; choose from {', '.join(COLUMNS)}")
        if sort is not None and sort not in SORT_KEYS:
            raise InvalidInput(f"sort must be one of {', '.join(SORT_KEYS)} or None, got {sort!r}")
        if limit is not None and (isinstance(limit, bool) or not isinstance(limit, numbers.Integral) or limit < 0):
            raise InvalidInput(f"limit must be a whole number >= 0 or None, got {limit!r}")
        from .placement import OBJECTIVES

        if objective not in OBJECTIVES:
            raise InvalidInput(f"objective must be one of {', '.join(OBJECTIVES)}; got {objective!r}")
        _validate.check_load(self.polygon, wrench, gravity)
        _validate.check_nonnegative("min_normal", min_normal)
        whole = self._batched(progress)
        fill = whole["fill"]
        order = np.arange(len(fill))
        if nonempty:
            order = order[fill[order] > 0]
        # Batched columns (whole arrays), and under "_rows" the per-row results computed so far.
        values: dict[str, Any] = {"fill": fill, "J": whole["J"]}
        wanted = set(columns) | ({SORT_KEYS[sort]} if sort else set())
        if wanted & {"volume", "box_volume", "force_closure_volume", "epsilon"}:
            boxes = self.box_volumes()
            values["box_volume"] = boxes
            values["volume"] = fill * boxes
            values["force_closure_volume"] = np.where(self._closure(progress), fill * boxes, 0.0)
        options = {"objective": objective, "wrench": wrench, "gravity": gravity, "min_normal": min_normal}
        if sort is not None:
            key_name = SORT_KEYS[sort]
            key = self._expensive_column(key_name, order, values, options, progress)
            if key_name == "value" and objective == "min-force":
                key = -key
            key = np.where(np.isnan(key), -np.inf, key)
            order = order[np.argsort(-key, kind="stable")]
        if limit is not None:
            order = order[: int(limit)]
        out: dict[str, NDArray[Any]] = {}
        for name in columns:
            if name == "edges":
                out[name] = self.candidates.combinations.array[order].astype(np.int64)
            elif name == "index":
                out[name] = order.astype(np.int64)
            else:
                out[name] = self._expensive_column(name, order, values, options, progress)
        return CandidateTable(out)

    def _expensive_column(
        self,
        name: str,
        order: NDArray[np.intp],
        values: dict[str, Any],
        options: dict[str, Any],
        progress: Callable[[int, int], None] | None,
    ) -> NDArray[Any]:
        """Column ``name`` at the rows ``order``: batched columns are indexed, the others computed (and kept)."""
        if name in values:
            return values[name][order]
        cache = values.setdefault("_rows", {})
        missing = np.array([k for k in order.tolist() if (name, k) not in cache], dtype=np.intp)
        if len(missing):
            if name == "epsilon":
                computed = {"epsilon": self._epsilons(missing, values["force_closure_volume"], progress)}
            else:
                computed = self._placements(missing, options, progress)
            for column, array in computed.items():
                for k, row in zip(missing.tolist(), array, strict=True):
                    cache[(column, k)] = row
        rows = [cache[(name, k)] for k in order.tolist()]
        if name == "placement":
            return np.array(rows, dtype=float).reshape(len(order), self.fingers)
        return np.array(rows, dtype=float)

    def _placements(
        self, rows: NDArray[np.intp], options: dict[str, Any], progress: Callable[[int, int], None] | None
    ) -> dict[str, NDArray[np.float64]]:
        from .placement import optimal_placements

        found = optimal_placements([self.candidates[int(k)] for k in rows], progress=progress, **options)
        return {"placement": found.placements, "value": found.values}

    def _epsilons(
        self,
        rows: NDArray[np.intp],
        closure_volumes: NDArray[np.float64],
        progress: Callable[[int, int], None] | None,
    ) -> NDArray[np.float64]:
        from .placement import optimal_placement

        result = np.zeros(len(rows))
        searched = [i for i, k in enumerate(rows.tolist()) if closure_volumes[k] > 0]
        for done, i in enumerate(searched, start=1):
            try:
                best = optimal_placement(
                    self.candidates[int(rows[i])], objective="epsilon-l1", tolerance=EPSILON_TABLE_RTOL
                )
            except NotGraspable:  # force closure on too thin a set for the search to find
                continue
            result[i] = best.value
            if progress is not None:
                progress(done, len(searched))
        return result

    def iter_candidates(self, order: Sequence[int] | None = None) -> Iterator[Candidate]:
        """Every candidate (or those at the indices in ``order``), made fresh and not kept.

        For a whole object's pieces and vertices in bounded memory: each candidate (and its
        region, once built) is dropped when the loop moves on, unlike :attr:`candidates`, which
        keeps every candidate it has made.
        """
        combos = self.candidates.combinations
        indices = range(len(combos)) if order is None else order
        for index in indices:
            yield Candidate(
                self.polygon, combos[int(index)], self.mu, self.candidates._lp_solver, self.candidates._reduction
            )

    def to_dict(
        self,
        *,
        pieces: bool = False,
        limit: int | None = None,
        closure: bool = False,
        sort: str | None = None,
        nonempty: bool = False,
        lp_solver: str | None = None,
    ) -> dict[str, Any]:
        """The analysis as JSON-ready data (plain lists and numbers; see :func:`graspregion.io.analysis_to_dict`).

        ``json.dumps(analysis.to_dict())`` is the file ``graspregion analyze --json`` writes: a
        summary per candidate, with ``pieces=True`` also their pieces and vertices.
        """
        from .io import analysis_to_dict

        return analysis_to_dict(
            self, lp_solver=lp_solver, limit=limit, closure=closure, pieces=pieces, sort=sort, nonempty=nonempty
        )

    def candidate(self, edges: Sequence[int]) -> Candidate:
        """The candidate on these edges (in any order).

        Edges are integer indices (Python or numpy integers); strings and floats are refused, as
        everywhere else in the API.

        Raises
        ------
        InvalidInput
            When ``edges`` are not integers, or are not a candidate of this analysis.
        """
        if isinstance(edges, str | bytes) or not isinstance(edges, Sequence | np.ndarray):
            raise InvalidInput(f"edges must be a sequence of edge indices, got {edges!r}")
        for edge in edges:
            if isinstance(edge, bool) or not isinstance(edge, numbers.Integral):
                raise InvalidInput(f"edge indices must be integers, got {edge!r}")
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


def _wrenches_span(contacts: ContactBatch, polygon: Polygon, mu: float) -> NDArray[np.bool_]:
    """Per candidate: the primitive wrenches have rank 3 (with every cone edge in play: force closure possible).

    The rank is tested at a generic placement: the rank condition fails on a set of measure zero,
    or everywhere. The wrenches' force rows have rank 2 unless their Gram matrix is singular; then
    the torque row must stick out of their span. Arrays are ``(2n, K)``, one row per cone edge, so
    that sums over cone edges add rows.
    """
    K, n = contacts.lengths.shape
    generic = 0.5 + 0.1 * np.sin(np.arange(1, n + 1))  # an interior, non-special point of each box
    points = polygon.reference_point + contacts.arms + (contacts.lengths * generic)[..., None] * contacts.tangents
    arms = np.repeat((points - polygon.centroid).T, 2, axis=1).reshape(2, 2 * n, K)  # of each cone edge's finger
    forces = (contacts.cone_edges * np.hypot(1.0, mu)).reshape(K, 2 * n, 2).T  # (2, 2n, K): columns of W
    fx, fy = np.ascontiguousarray(forces[0]), np.ascontiguousarray(forces[1])
    torque = (arms[0] * fy - arms[1] * fx) / polygon.size  # the torque row, over the size
    xx, xy, yy = (fx * fx).sum(axis=0), (fx * fy).sum(axis=0), (fy * fy).sum(axis=0)  # the Gram matrix
    det = xx * yy - xy * xy
    full = det > RANK_RTOL * np.maximum(xx * yy, 1e-300)
    det = np.where(full, det, 1.0)
    xt, yt = (fx * torque).sum(axis=0), (fy * torque).sum(axis=0)
    cx, cy = (yy * xt - xy * yt) / det, (xx * yt - xy * xt) / det  # the torque row's projection
    residual = np.sqrt(((torque - fx * cx - fy * cy) ** 2).sum(axis=0))
    scale = np.maximum(np.sqrt((torque * torque).sum(axis=0)), 1.0)
    return np.asarray(full & (residual > RANK_RTOL * scale))


def _readonly_any(values: ArrayLike) -> NDArray[Any]:
    array = np.array(values)
    array.setflags(write=False)
    return array


def _readonly(values: ArrayLike) -> NDArray[np.float64]:
    array = np.array(values, dtype=float)
    array.setflags(write=False)
    return array
