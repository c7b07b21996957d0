"""Real shapes in: polygons from binary images and triangle meshes, and their simplification.

Three ways in, each giving a :class:`~graspregion.polygon.Polygon`:

- :meth:`Polygon.from_shapely <graspregion.polygon.Polygon.from_shapely>` takes a shapely
  polygon (:meth:`~graspregion.polygon.Polygon.to_shapely` goes back);
- :func:`from_mask` takes the outline of the largest connected component of a binary image;
- :func:`from_mesh_section` takes the largest cross-section of a triangle mesh by a plane, with
  the plane's frame (:class:`MeshSection`), so that 2-D results map back to 3-D.

Real outlines have thousands of vertices; :func:`simplify` (and
:meth:`Polygon.simplified <graspregion.polygon.Polygon.simplified>`, which returns its polygon)
keeps a subset of them that stays simple, within a tolerance or an edge budget.

The readers need the ``shapes`` extra (``pip install "graspregion[shapes]"``: scikit-image,
trimesh, shapely). They are imported when first used, so ``import graspregion`` and
``import graspregion.shapes`` work without them; a call that needs a missing one raises
:class:`~graspregion.exceptions.InvalidInput` naming the extra. :func:`simplify` needs none of
them.
"""

from __future__ import annotations

import heapq
import importlib
import math
import numbers
import os
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .exceptions import InvalidInput, InvalidPolygon
from .polygon import Polygon
from .tolerances import EDGE_RTOL, LENGTH_RTOL

__all__ = ["MeshSection", "Simplification", "from_mask", "from_mesh_section", "simplify"]

#: How to install what the readers need.
SHAPES_EXTRA = 'pip install "graspregion[shapes]"'

# Candidate edge pairs are tested for meeting in blocks of about this many, to bound memory.
_PAIR_BLOCK = 1 << 18


def _optional_module(module: str, package: str, needed_for: str) -> Any:
    """Import an optional dependency, or say which extra brings it."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise InvalidInput(f"{needed_for} needs {package}, which is not installed: {SHAPES_EXTRA}") from None


# ------------------------------------------------------------------------------------ simplify
@dataclass(frozen=True, eq=False)
class Simplification:
    """A simplified polygon and what simplifying cost (the result of :func:`simplify`).

    Attributes
    ----------
    polygon
        The simplified polygon: simple, with the original's orientation, and vertices
        ``original.vertices[kept]``.
    kept
        Increasing indices into the original's vertices of the vertices kept.
    deviation
        The largest distance from a vertex of the original to the edge of the result that
        replaced it (0 when nothing was removed). The Hausdorff distance between the two
        boundaries is at most this.
    area_change
        ``polygon.area - original.area`` (signed).
    area_bound
        ``sum_k deviation_k * L_k`` over the result's edges, where ``deviation_k`` is the largest
        distance from a removed vertex to edge ``k`` and ``L_k`` the length of the stretch of
        the original's boundary that edge ``k`` replaced. The area of the symmetric difference
        of the two polygons, and so ``abs(area_change)``, is at most this, which is at most
        ``deviation * perimeter`` of the original.
    """

    polygon: Polygon
    kept: NDArray[np.intp]
    deviation: float
    area_change: float
    area_bound: float


def simplify(polygon: Polygon, *, max_edges: int | None = None, tolerance: float | None = None) -> Simplification:
    """Keep a subset of a polygon's vertices that stays simple, with few edges or close to it.

    :meth:`Polygon.simplified <graspregion.polygon.Polygon.simplified>` returns the polygon of
    this; this also says which vertices were kept and how far the result is from the original.

    Parameters
    ----------
    polygon
        The polygon to simplify.
    max_edges
        At most this many edges (``>= 3``).
    tolerance
        The Hausdorff distance between the boundaries is at most this, in the polygon's units
        (``>= 0``; 0 drops only vertices exactly on the line through their neighbours).

    Returns
    -------
    Simplification
        With both given, both hold.

    Raises
    ------
    InvalidInput
        When neither is given, ``max_edges`` is not an integer ``>= 3``, ``tolerance`` is
        negative or not a number, or both are given and no result with at most ``max_edges``
        edges within ``tolerance`` was found (the message says the fewest edges reached).

    Notes
    -----
    The method: Douglas-Peucker from the top down, with a priority queue over the edges so that
    it costs a few array operations per vertex kept, not per vertex of the input: start from two
    vertices far apart (the farthest from the vertices' mean, and the farthest from that one)
    and keep adding the vertex
    farthest from the edge that replaced it, until the result is within ``tolerance``, or has
    ``max_edges`` edges. If the result touches itself, or turned round, the edges involved are
    split at their farthest vertex and the search goes on (keeping every vertex gives back the
    original, which is simple, so this ends). Then, while there are more than ``max_edges``
    edges, the vertex whose removal moves the boundary least is removed
    (Visvalingam-Whyatt's order, with the Douglas-Peucker distance as the cost), but only if
    the triangle it cuts off or fills in holds no other vertex: of a simple polygon that
    removal leaves a simple polygon with the same orientation, and by the two-ears theorem
    there is always one. It is written in numpy, so it works without shapely; shapely's
    ``simplify(preserve_topology=True)`` has no edge budget and does not report the distance
    reached.

    Distances are measured to edges (segments, not their lines), which is what bounds the
    Hausdorff distance: every removed stretch of the boundary lies within ``deviation_k`` of its
    replacing edge, and, as it runs from one end of the edge to the other, every point of the
    edge lies within ``deviation_k`` of it. Points closer than ``LENGTH_RTOL`` times the
    polygon's size count as touching (:mod:`graspregion.tolerances`), as in
    :class:`~graspregion.polygon.Polygon`.
    """
    if not isinstance(polygon, Polygon):
        raise InvalidInput(f"expected a graspregion.Polygon, got {type(polygon).__name__}")
    budget = _check_max_edges(max_edges)
    limit = _check_tolerance(tolerance)
    if budget is None and limit is None:
        raise InvalidInput("simplifying needs max_edges, tolerance or both")

    vertices = polygon.vertices
    n = len(vertices)
    if limit is None and budget is not None and n <= budget:
        kept = np.arange(n, dtype=np.intp)
    else:
        # Centred coordinates: distances are differences, and centring keeps them exact far from the origin.
        points = vertices - polygon.reference_point
        # Within this of each other, two positions count as one (twice Polygon's own tolerance: the
        # result's size is within a factor 2 of the original's, so the result passes Polygon's check).
        touching = 2.0 * LENGTH_RTOL * polygon.size
        kept = _simplify_indices(points, budget, limit, touching, polygon.is_counterclockwise)

    result = Polygon(vertices[kept]) if len(kept) < n else polygon
    deviations, stretches = _edge_deviations(vertices - polygon.reference_point, kept)
    return Simplification(
        polygon=result,
        kept=_readonly(kept),
        deviation=float(deviations.max(initial=0.0)),
        area_change=result.area - polygon.area,
        area_bound=float(np.sum(deviations * stretches)),
    )


def _readonly(array: NDArray[Any]) -> NDArray[Any]:
    array.setflags(write=False)
    return array


def _check_max_edges(max_edges: object) -> int | None:
    if max_edges is None:
        return None
    if isinstance(max_edges, bool) or not isinstance(max_edges, numbers.Integral):
        raise InvalidInput(f"max_edges must be an integer, got {max_edges!r}")
    if int(max_edges) < 3:
        raise InvalidInput(f"max_edges must be at least 3 (a polygon has at least 3 edges), got {int(max_edges)}")
    return int(max_edges)


def _check_tolerance(tolerance: object) -> float | None:
    if tolerance is None:
        return None
    if isinstance(tolerance, bool) or not isinstance(tolerance, numbers.Real):
        raise InvalidInput(f"tolerance must be a number, got {tolerance!r}")
    value = float(tolerance)
    if math.isnan(value) or value < 0:
        raise InvalidInput(f"tolerance must be a distance >= 0, got {value!r}")
    return value


def _segment_distances(
    points: NDArray[np.float64], start: NDArray[np.float64], end: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Distance from each of ``points`` to the segment from ``start`` to ``end`` (which may coincide)."""
    along = end - start
    squared = float(along @ along)
    offsets = points - start
    if squared == 0.0:
        return np.hypot(offsets[:, 0], offsets[:, 1])
    s = np.clip(offsets @ along / squared, 0.0, 1.0)
    foot = offsets - s[:, None] * along
    return np.hypot(foot[:, 0], foot[:, 1])


class _Chords:
    """The current simplification as chords between kept vertices, each with its farthest skipped vertex.

    Vertex indices are those of the input; the chord from kept vertex ``a`` to the next kept
    vertex ``b`` replaces the input's vertices strictly between them (cyclically).
    """

    def __init__(self, points: NDArray[np.float64]) -> None:
        self.points = points
        self.n = len(points)
        self.doubled = np.concatenate([points, points])  # a cyclic stretch is one slice of this
        self.next: dict[int, int] = {}
        self.heap: list[tuple[float, int, int, int]] = []  # (-distance, start, end, farthest)

    def stretch(self, start: int, end: int) -> NDArray[np.float64]:
        stop = end if end > start else end + self.n
        return self.doubled[start + 1 : stop]

    def set_chord(self, start: int, end: int) -> None:
        self.next[start] = end
        skipped = self.stretch(start, end)
        if len(skipped):
            distances = _segment_distances(skipped, self.points[start], self.points[end])
            k = int(np.argmax(distances))
            heapq.heappush(self.heap, (-float(distances[k]), start, end, (start + 1 + k) % self.n))

    def largest(self) -> tuple[float, int, int, int] | None:
        """The chord with the farthest skipped vertex, or None when every vertex is kept."""
        while self.heap:
            distance, start, end, farthest = self.heap[0]
            if self.next.get(start) == end:
                return -distance, start, end, farthest
            heapq.heappop(self.heap)  # stale: that chord was split
        return None

    def split(self, start: int) -> bool:
        """Keep the farthest vertex skipped by the chord from ``start``; False if it skips none."""
        end = self.next[start]
        skipped = self.stretch(start, end)
        if not len(skipped):
            return False
        distances = _segment_distances(skipped, self.points[start], self.points[end])
        farthest = (start + 1 + int(np.argmax(distances))) % self.n
        self.set_chord(start, farthest)
        self.set_chord(farthest, end)
        return True

    def kept(self) -> NDArray[np.intp]:
        return np.array(sorted(self.next), dtype=np.intp)


def _simplify_indices(
    points: NDArray[np.float64], budget: int | None, limit: float | None, touching: float, counterclockwise: bool
) -> NDArray[np.intp]:
    chords = _Chords(points)
    # Start from a pair of vertices far apart: the farthest from the mean, and the farthest from it.
    first = int(np.argmax(np.hypot(points[:, 0], points[:, 1])))
    second = int(np.argmax(np.hypot(*(points - points[first]).T)))
    chords.set_chord(first, second)
    chords.set_chord(second, first)

    def wants_more() -> bool:
        top = chords.largest()
        if top is None:
            return False
        if len(chords.next) < 3:
            return True
        if limit is not None:
            return top[0] > limit
        assert budget is not None
        # Exactly collinear vertices are never worth an edge.
        return len(chords.next) < budget and top[0] > 0.0

    kept = chords.kept()
    while True:
        while wants_more():
            top = chords.largest()
            assert top is not None
            chords.split(top[1])
        kept = chords.kept()
        offending = _meeting_edges(points[kept], touching)
        if offending.size:
            split_any = False
            for edge in offending.tolist():
                split_any |= chords.split(int(kept[edge]))
            if split_any:
                continue
            # Only the input's own edges meet, at the tolerance's edge: Polygon will judge the result.
        if (_signed_area(points[kept]) > 0) != counterclockwise:
            # The subset turned round (its boundary is simple but runs the other way): refine further.
            top = chords.largest()
            if top is not None:
                chords.split(top[1])
                continue
        break

    if budget is not None and len(kept) > budget:
        kept = _remove_vertices(points, kept, budget, limit, touching)
    return kept


def _signed_area(points: NDArray[np.float64]) -> float:
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _meeting_edges(polygon: NDArray[np.float64], touching: float) -> NDArray[np.intp]:
    """Edges of a closed polyline that fold onto a neighbour or meet a non-neighbour (within ``touching``).

    Edge ``i`` runs from ``polygon[i]`` to ``polygon[i + 1]``. Pairs are found by sorting the
    edges' x ranges, then tested exactly: a proper crossing, or an end within ``touching`` of the
    other edge (which also catches overlapping collinear edges).
    """
    k = len(polygon)
    starts, ends = polygon, np.roll(polygon, -1, axis=0)
    after = np.roll(polygon, -2, axis=0)
    # Neighbours share a vertex; they overlap only if the boundary folds back there.
    folds = (_pointwise_segment_distances(after, starts, ends) <= touching) | (
        _pointwise_segment_distances(starts, ends, after) <= touching
    )
    found = [np.flatnonzero(folds), (np.flatnonzero(folds) + 1) % k]
    if k > 3:
        low = np.minimum(starts, ends) - touching
        high = np.maximum(starts, ends) + touching
        order = np.argsort(low[:, 0], kind="stable")
        sorted_low_x = low[order, 0]
        # Edge order[p] may meet only the edges order[p + 1 : stop[p]], whose x ranges start within its own.
        stop = np.searchsorted(sorted_low_x, high[order, 0], side="right")
        counts = np.maximum(stop - np.arange(1, k + 1), 0)
        begin = 0
        while begin < k:
            # A block of edges whose candidate pairs number about _PAIR_BLOCK (at least one edge).
            cumulative = np.cumsum(counts[begin:])
            end = begin + max(1, int(np.searchsorted(cumulative, _PAIR_BLOCK, side="right")))
            block = counts[begin:end]
            total = int(block.sum())
            if total:
                position = np.repeat(np.arange(begin, end), block)
                offset = np.arange(total) - np.repeat(np.cumsum(block) - block, block)
                i, j = order[position], order[position + 1 + offset]
                met = _pairs_meet(starts, ends, low, high, i, j, k, touching)
                found.extend([i[met], j[met]])
            begin = end
    return np.unique(np.concatenate(found)).astype(np.intp)


def _pointwise_segment_distances(
    points: NDArray[np.float64], starts: NDArray[np.float64], ends: NDArray[np.float64]
) -> NDArray[np.float64]:
    along = ends - starts
    squared = np.sum(along * along, axis=1)
    offsets = points - starts
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(squared > 0, np.clip(np.sum(offsets * along, axis=1) / squared, 0.0, 1.0), 0.0)
    foot = offsets - s[:, None] * along
    return np.hypot(foot[:, 0], foot[:, 1])


def _cross(u: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]


def _pairs_meet(
    starts: NDArray[np.float64],
    ends: NDArray[np.float64],
    low: NDArray[np.float64],
    high: NDArray[np.float64],
    i: NDArray[np.intp],
    j: NDArray[np.intp],
    k: int,
    touching: float,
) -> NDArray[np.bool_]:
    separation = np.abs(i - j)
    candidate = (separation != 1) & (separation != k - 1) & (low[i, 1] <= high[j, 1]) & (low[j, 1] <= high[i, 1])
    met = np.zeros(len(i), dtype=bool)
    c = np.flatnonzero(candidate)
    if not c.size:
        return met
    a, b, p, q = starts[i[c]], ends[i[c]], starts[j[c]], ends[j[c]]
    proper = (_cross(b - a, p - a) * _cross(b - a, q - a) < 0) & (_cross(q - p, a - p) * _cross(q - p, b - p) < 0)
    near = (
        (_pointwise_segment_distances(p, a, b) <= touching)
        | (_pointwise_segment_distances(q, a, b) <= touching)
        | (_pointwise_segment_distances(a, p, q) <= touching)
        | (_pointwise_segment_distances(b, p, q) <= touching)
    )
    met[c] = proper | near
    return met


def _remove_vertices(
    points: NDArray[np.float64], kept: NDArray[np.intp], budget: int, limit: float | None, touching: float
) -> NDArray[np.intp]:
    """Remove kept vertices, the cheapest first, while more than ``budget`` remain; each removal keeps it simple."""
    n = len(points)
    doubled = np.concatenate([points, points])
    alive = np.zeros(n, dtype=bool)
    alive[kept] = True
    previous = dict(zip(kept.tolist(), np.roll(kept, 1).tolist(), strict=True))
    following = dict(zip(kept.tolist(), np.roll(kept, -1).tolist(), strict=True))
    heap: list[tuple[float, int, int, int]] = []

    def push(vertex: int) -> None:
        a, b = previous[vertex], following[vertex]
        stop = b if b > a else b + n
        cost = float(_segment_distances(doubled[a + 1 : stop], points[a], points[b]).max())
        heapq.heappush(heap, (cost, vertex, a, b))

    for vertex in kept.tolist():
        push(vertex)
    count = len(kept)
    while count > budget:
        if not heap:
            reached = f"within tolerance {limit:g}" if limit is not None else "while staying simple"
            raise InvalidInput(
                f"could not simplify to at most {budget} edges {reached}: the fewest reached is {count}; "
                "raise max_edges" + (" or tolerance" if limit is not None else "")
            )
        cost, vertex, a, b = heapq.heappop(heap)
        if not alive[vertex] or previous[vertex] != a or following[vertex] != b:
            continue  # stale: a neighbour changed since this cost was computed
        if limit is not None and cost > limit:
            heap.clear()
            continue
        if _triangle_holds_vertex(points, alive, a, vertex, b, touching):
            continue  # removing it would make the boundary touch itself; retried when a neighbour changes
        alive[vertex] = False
        following[a], previous[b] = b, a
        count -= 1
        if count > 3:
            push(a)
            push(b)
    return np.flatnonzero(alive).astype(np.intp)


def _triangle_holds_vertex(
    points: NDArray[np.float64], alive: NDArray[np.bool_], a: int, v: int, b: int, touching: float
) -> bool:
    """Whether a kept vertex other than ``a``, ``v``, ``b`` is in the closed triangle ``a v b``, or within ``touching``.

    For a simple polygon, the chord ``a b`` that replaces ``a v b`` meets another edge only if an
    end of that edge is in the triangle (the edge cannot cross ``a v`` or ``v b``), and the
    polygon turns round only if the rest of it is inside the triangle: this test rules out both.
    """
    others = alive.copy()
    others[[a, v, b]] = False
    candidates = points[others]
    corners = points[[a, v, b]]
    box_low, box_high = corners.min(axis=0) - touching, corners.max(axis=0) + touching
    candidates = candidates[np.all((candidates >= box_low) & (candidates <= box_high), axis=1)]
    if not len(candidates):
        return False
    pa, pv, pb = corners
    turn = float(np.sign(_cross((pv - pa)[None], (pb - pa)[None])[0]))
    inside = np.zeros(len(candidates), dtype=bool)
    if turn != 0.0:
        inside = (
            (turn * _cross(np.broadcast_to(pv - pa, candidates.shape), candidates - pa) >= 0)
            & (turn * _cross(np.broadcast_to(pb - pv, candidates.shape), candidates - pv) >= 0)
            & (turn * _cross(np.broadcast_to(pa - pb, candidates.shape), candidates - pb) >= 0)
        )
    near = (
        (_segment_distances(candidates, pa, pv) <= touching)
        | (_segment_distances(candidates, pv, pb) <= touching)
        | (_segment_distances(candidates, pb, pa) <= touching)
    )
    return bool(np.any(inside | near))


def _edge_deviations(
    points: NDArray[np.float64], kept: NDArray[np.intp]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per edge of the result: the farthest distance of a removed vertex, and the length of boundary replaced."""
    n = len(points)
    doubled = np.concatenate([points, points])
    steps = np.hypot(*(np.roll(points, -1, axis=0) - points).T)
    along = np.concatenate([[0.0], np.cumsum(np.concatenate([steps, steps]))])  # arc length to doubled[i]
    deviations = np.zeros(len(kept))
    stretches = np.zeros(len(kept))
    for edge, (a, b) in enumerate(zip(kept.tolist(), np.roll(kept, -1).tolist(), strict=True)):
        stop = b if b > a else b + n
        stretches[edge] = along[stop] - along[a]
        if stop > a + 1:
            deviations[edge] = float(_segment_distances(doubled[a + 1 : stop], points[a], points[b]).max())
    return deviations, stretches


# ------------------------------------------------------------------------------------ from_mask
def from_mask(
    mask: ArrayLike,
    *,
    max_edges: int | None = None,
    tolerance: float | None = None,
    pixel_size: float = 1.0,
) -> Polygon:
    """The outline of the largest connected component of a binary image, as a polygon.

    Parameters
    ----------
    mask
        2-D array: booleans, or numbers with one nonzero value (0 outside, e.g. 1 or 255
        inside). Pixels touching at a corner are connected (8-connectivity).
    max_edges, tolerance
        Simplify the outline (see :meth:`Polygon.simplified
        <graspregion.polygon.Polygon.simplified>`); ``tolerance`` is in the units of
        ``pixel_size``. Without either, the outline keeps every vertex that is not on a
        straight line through its neighbours.
    pixel_size
        The side of a pixel in the units wanted (``> 0``).

    Returns
    -------
    Polygon
        Counter-clockwise, in a frame with **y up**: pixel ``mask[row, col]`` has its centre at
        ``x = col * pixel_size``, ``y = (mask.shape[0] - 1 - row) * pixel_size``, so the image's
        bottom-left pixel is at the origin and the shape is upright as the image shows it.

    Raises
    ------
    InvalidInput
        When scikit-image is missing, the mask is not a 2-D array of booleans or of two values,
        ``pixel_size`` is not a positive number, or no pixel is set.
    InvalidPolygon
        When the largest component holds no 2 x 2 block of pixels: it is a dot, or a curve one
        pixel thick, whose outline the image does not resolve.

    Notes
    -----
    The outline is scikit-image's marching squares (:func:`skimage.measure.find_contours` at
    level 0.5) around the component: it passes half-way between a pixel centre inside and one
    outside, so a filled ``w x h`` rectangle gives a ``w x h`` rectangle whose corners are cut by
    half a pixel (area ``w h - 1/2``). Holes in the component are ignored: the result is its outer
    boundary, filled. When components tie for the largest, the first in row-major order is taken.
    """
    measure = _optional_module("skimage.measure", "scikit-image", "from_mask")
    inside = _binary_mask(mask)
    scale = _positive_number(pixel_size, "pixel_size")
    if not inside.any():
        raise InvalidInput("the mask is empty: no pixel is set")

    labels = measure.label(inside, connectivity=2)
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    component = labels == int(np.argmax(sizes))
    blocks = component[:-1, :-1] & component[1:, :-1] & component[:-1, 1:] & component[1:, 1:]
    if not blocks.any():
        raise InvalidPolygon(
            f"the mask's largest connected component ({int(sizes.max())} pixels) holds no 2 x 2 block of pixels: "
            "it is a dot or a curve one pixel thick, which has no area at this resolution; "
            "give a mask of a solid shape (e.g. cleaned with skimage.morphology.binary_opening)"
        )
    rows, cols = np.nonzero(component)
    top, left = int(rows.min()), int(cols.min())
    window = component[top : int(rows.max()) + 1, left : int(cols.max()) + 1]
    # A border of background around the component, so that its outline is one closed curve.
    padded = np.pad(window, 1).astype(np.float64)
    # fully_connected="high": pixels set that touch at a corner are joined, as in the labelling.
    contours = measure.find_contours(padded, 0.5, fully_connected="high")
    # Holes give contours inside the outer one, so the outer one encloses the most area.
    outline = max(contours, key=lambda contour: abs(_signed_area(contour)))
    if np.array_equal(outline[0], outline[-1]):
        outline = outline[:-1]
    # Marching squares at 0.5 on a 0/1 image puts every point on a half-pixel: the arithmetic is exact.
    x = outline[:, 1] + (left - 1)
    y = (inside.shape[0] - 1) - (outline[:, 0] + (top - 1))
    vertices = _drop_straight_vertices(np.column_stack([x, y]))
    if _signed_area(vertices) < 0:
        vertices = vertices[::-1]
    polygon = Polygon(vertices * scale)
    if max_edges is None and tolerance is None:
        return polygon
    return polygon.simplified(max_edges=max_edges, tolerance=tolerance)


def _binary_mask(mask: ArrayLike) -> NDArray[np.bool_]:
    try:
        values = np.asarray(mask)
    except (TypeError, ValueError) as exn:
        raise InvalidInput(f"mask must be a 2-D array: {exn}") from None
    if values.ndim != 2:
        raise InvalidInput(f"mask must be a 2-D array (rows, columns), got shape {values.shape}")
    if values.dtype == np.bool_:
        return values
    if not (np.issubdtype(values.dtype, np.integer) or np.issubdtype(values.dtype, np.floating)):
        raise InvalidInput(f"mask must hold booleans or numbers, got dtype {values.dtype}")
    if np.issubdtype(values.dtype, np.floating) and not np.isfinite(values).all():
        raise InvalidInput("mask holds a value that is not a finite number")
    nonzero = np.unique(values[values != 0])
    if len(nonzero) > 1:
        raise InvalidInput(
            f"mask must be binary, but it holds {len(nonzero) + int(bool(np.any(values == 0)))} different values: "
            "threshold it first, e.g. image > skimage.filters.threshold_otsu(image)"
        )
    return values != 0


def _positive_number(value: object, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidInput(f"{what} must be a number, got {value!r}")
    number = float(value)
    if not (math.isfinite(number) and number > 0):
        raise InvalidInput(f"{what} must be a finite number > 0, got {number!r}")
    return number


def _drop_straight_vertices(vertices: NDArray[np.float64]) -> NDArray[np.float64]:
    """Drop the vertices exactly on the straight line through their neighbours (exact coordinates only)."""
    incoming = vertices - np.roll(vertices, 1, axis=0)
    outgoing = np.roll(vertices, -1, axis=0) - vertices
    straight = (_cross(incoming, outgoing) == 0) & (np.sum(incoming * outgoing, axis=1) > 0)
    return vertices[~straight]


# ------------------------------------------------------------------------------ from_mesh_section
@dataclass(frozen=True, eq=False)
class MeshSection:
    """A cross-section of a mesh by a plane: a polygon in the plane's own 2-D frame, and that frame.

    The point ``(u, v)`` of the polygon is the 3-D point ``origin + u * x_axis + v * y_axis``.

    Attributes
    ----------
    polygon
        The section, counter-clockwise seen from the side the normal points to.
    origin
        ``(3,)`` the plane's origin, as given: the 2-D frame's ``(0, 0)``.
    x_axis, y_axis
        ``(3,)`` orthonormal in-plane axes; ``(x_axis, y_axis, normal)`` is right-handed.
    """

    polygon: Polygon
    origin: NDArray[np.float64]
    x_axis: NDArray[np.float64]
    y_axis: NDArray[np.float64]

    @property
    def normal(self) -> NDArray[np.float64]:
        """``(3,)`` the plane's unit normal, ``x_axis x y_axis``."""
        return np.cross(self.x_axis, self.y_axis)

    def to_3d(self, points2d: ArrayLike) -> NDArray[np.float64]:
        """Map ``(..., 2)`` points of the plane's frame to ``(..., 3)`` points in the mesh's frame."""
        points = np.asarray(points2d, dtype=float)
        if points.shape[-1:] != (2,):
            raise InvalidInput(f"points2d must have shape (..., 2), got shape {points.shape}")
        return self.origin + points[..., :1] * self.x_axis + points[..., 1:] * self.y_axis

    def to_2d(self, points3d: ArrayLike) -> NDArray[np.float64]:
        """Project ``(..., 3)`` points onto the plane, in its frame: the inverse of :meth:`to_3d` on the plane."""
        points = np.asarray(points3d, dtype=float)
        if points.shape[-1:] != (3,):
            raise InvalidInput(f"points3d must have shape (..., 3), got shape {points.shape}")
        offsets = points - self.origin
        return np.stack([offsets @ self.x_axis, offsets @ self.y_axis], axis=-1)


def from_mesh_section(
    mesh: Any,
    origin: ArrayLike,
    normal: ArrayLike,
    *,
    max_edges: int | None = None,
    tolerance: float | None = None,
) -> MeshSection:
    """The largest cross-section of a triangle mesh by a plane, in the plane's own 2-D frame.

    Parameters
    ----------
    mesh
        A ``trimesh.Trimesh``, or the path of a mesh file trimesh reads (STL, OBJ, PLY, ...).
    origin
        ``(3,)`` a point of the plane; it becomes the 2-D frame's origin.
    normal
        ``(3,)`` the plane's normal (any length but 0).
    max_edges, tolerance
        Simplify the section (see :meth:`Polygon.simplified
        <graspregion.polygon.Polygon.simplified>`); ``tolerance`` is in the mesh's units.

    Returns
    -------
    MeshSection
        The polygon and the frame: ``x_axis`` is the coordinate axis of the mesh's frame most
        nearly in the plane (the first such, x before y before z), projected onto the plane;
        ``y_axis = normal x x_axis``. :meth:`MeshSection.to_3d` maps 2-D points back.

    Raises
    ------
    InvalidInput
        When trimesh (or networkx, which its sections use) is missing, the mesh is not a
        mesh or cannot be read, ``origin`` or ``normal`` is not 3 finite numbers (or the normal
        is 0), or the plane misses the mesh (also when it passes between its parts), only
        touches it, or cuts it only along open curves (a mesh with holes: the message suggests
        ``trimesh.repair.fill_holes``).

    Notes
    -----
    The section is ``trimesh.Trimesh.section``: closed curves, some of them outer boundaries and
    some the boundaries of holes. The result is the one enclosing the most area, which is the
    outer boundary of the largest piece; holes are dropped (a torus cut across its axis gives
    the outer circle). Vertices closer than ``EDGE_RTOL`` times the size to the previous one, and
    vertices within ``LENGTH_RTOL`` times the size of the straight line through their neighbours
    (where the plane crosses the edge between two triangles of one flat face), are dropped
    (:mod:`graspregion.tolerances`).
    """
    trimesh = _optional_module("trimesh", "trimesh", "from_mesh_section")
    surface = _load_mesh(trimesh, mesh)
    point = _three_numbers(origin, "origin")
    direction = _three_numbers(normal, "normal")
    length = float(np.linalg.norm(direction))
    if length == 0.0:
        raise InvalidInput("normal must not be the zero vector")
    unit_normal = direction / length
    x_axis, y_axis = _plane_axes(unit_normal)

    heights = (np.asarray(surface.vertices, dtype=float) - point) @ unit_normal
    plane = f"the plane through {point.tolist()} with normal {unit_normal.tolist()}"
    spans = f"(the mesh spans {heights.min():.6g} to {heights.max():.6g} along the normal from that point)"
    # The plane touches the mesh when it meets its vertices only within rounding of the mesh's extent.
    touching = LENGTH_RTOL * max(float(np.ptp(heights)), float(np.max(np.abs(surface.vertices))))
    try:
        section = surface.section(plane_origin=point, plane_normal=unit_normal)
        # trimesh joins the cut's segments into curves with networkx (which scikit-image brings).
        curves = [] if section is None else section.discrete
    except ImportError as exn:
        raise InvalidInput(
            f"from_mesh_section needs {exn.name or 'a package trimesh imports'} ({exn}): {SHAPES_EXTRA}"
        ) from None
    # Strictly between the mesh's lowest and highest vertex along the normal, beyond rounding.
    crosses_extent = heights.min() < -touching and heights.max() > touching
    if section is None:
        if crosses_extent:
            raise InvalidInput(
                f"{plane} cuts no face of the mesh: it passes between its parts, or only touches one {spans}"
            )
        if heights.min() > touching or heights.max() < -touching:
            raise InvalidInput(f"{plane} misses the mesh {spans}")
        raise InvalidInput(f"{plane} only touches the mesh {spans}: move it into the mesh")

    frame = np.column_stack([x_axis, y_axis])
    loops = []
    for curve in curves:
        flat = (np.asarray(curve, dtype=float) - point) @ frame
        if len(flat) >= 4 and math.hypot(*(flat[-1] - flat[0])) <= LENGTH_RTOL * float(np.ptp(flat, axis=0).max()):
            loops.append(flat[:-1])  # a closed curve; trimesh repeats its first point at the end
    loops = [loop for loop in loops if abs(_signed_area(loop)) > 0.0]
    if not loops and crosses_extent:
        raise InvalidInput(
            f"{plane} cuts the mesh along open curves only: the mesh has holes where the plane crosses it "
            "(mesh.is_watertight is False); close them first, e.g. with trimesh.repair.fill_holes(mesh)"
        )
    if not loops:
        raise InvalidInput(f"{plane} only touches the mesh {spans}: move it into the mesh")
    loop = _drop_collinear(_drop_repeats(max(loops, key=lambda curve: abs(_signed_area(curve)))))
    if _signed_area(loop) < 0:
        loop = loop[::-1]
    polygon = Polygon(loop)
    polygon = polygon.simplified(tolerance=LENGTH_RTOL * polygon.size)
    if max_edges is not None or tolerance is not None:
        polygon = polygon.simplified(max_edges=max_edges, tolerance=tolerance)
    return MeshSection(polygon=polygon, origin=_readonly(point), x_axis=_readonly(x_axis), y_axis=_readonly(y_axis))


def _load_mesh(trimesh: Any, mesh: Any) -> Any:
    source = "the mesh"
    if isinstance(mesh, (str, os.PathLike)):
        path = os.fspath(mesh)
        source = f"the mesh read from {path!r}"
        if not os.path.isfile(path):
            raise InvalidInput(f"mesh file {path!r} does not exist or is not a file")
        try:
            mesh = trimesh.load(path, force="mesh")
        except Exception as exn:  # a third-party reader of many formats: any failure means an unreadable file
            raise InvalidInput(f"mesh file {path!r} could not be read by trimesh: {exn}") from None
    if not isinstance(mesh, trimesh.Trimesh):
        raise InvalidInput(f"mesh must be a trimesh.Trimesh or the path of a mesh file, got {type(mesh).__name__}")
    if len(mesh.faces) == 0:
        raise InvalidInput(f"{source} has no faces (is it a mesh file?)")
    return mesh


def _three_numbers(value: ArrayLike, what: str) -> NDArray[np.float64]:
    try:
        numbers3 = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInput(f"{what} must be 3 numbers, got {value!r}") from None
    if numbers3.shape != (3,) or not np.isfinite(numbers3).all():
        raise InvalidInput(f"{what} must be 3 finite numbers, got {value!r}")
    return numbers3


def _plane_axes(unit_normal: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """In-plane axes: the coordinate axis most nearly in the plane, projected onto it, and ``normal x`` that."""
    axis = np.zeros(3)
    axis[int(np.argmin(np.abs(unit_normal)))] = 1.0
    x_axis = axis - (axis @ unit_normal) * unit_normal
    x_axis /= np.linalg.norm(x_axis)
    y_axis = np.cross(unit_normal, x_axis)
    return x_axis, y_axis


def _drop_collinear(loop: NDArray[np.float64]) -> NDArray[np.float64]:
    """Drop each vertex within ``EDGE_RTOL`` of the loop's size of the segment between its neighbours.

    Where the plane crosses an edge between two coplanar faces of the mesh (a face's
    triangulation: trimesh 5 returns these crossings, 4 did not), the section has a vertex in
    the middle of a side. It is the mesh's, not the shape's.
    """
    size = _loop_size(loop)
    while len(loop) > 3:
        straight = _pointwise_segment_distances(loop, np.roll(loop, 1, axis=0), np.roll(loop, -1, axis=0)) <= (
            EDGE_RTOL * size
        )
        if not straight.any():
            break
        first = straight & ~np.roll(straight, 1)  # never two neighbours at once: the first of each run
        if not first.any():  # every vertex marked (a sliver): one at a time
            first[np.flatnonzero(straight)[0]] = True
        if len(loop) - np.count_nonzero(first) < 3:
            break  # a sliver thinner than the tolerance: Polygon judges it
        loop = loop[~first]
    return loop


def _loop_size(loop: NDArray[np.float64]) -> float:
    """The largest distance from a loop's vertices' mean to a vertex (as Polygon.size)."""
    return float(np.max(np.hypot(*(loop - loop.mean(axis=0)).T)))


def _drop_repeats(loop: NDArray[np.float64]) -> NDArray[np.float64]:
    """Drop each vertex within ``EDGE_RTOL`` of the loop's size of the last one kept (the mesh's seams)."""
    size = _loop_size(loop)
    kept = [loop[0]]
    for vertex in loop[1:]:
        if math.hypot(*(vertex - kept[-1])) > EDGE_RTOL * size:
            kept.append(vertex)
    if len(kept) > 1 and math.hypot(*(kept[-1] - kept[0])) <= EDGE_RTOL * size:
        kept.pop()
    return np.array(kept)
