"""The grasped object: a simple planar polygon (paper Section 4, eq. 9-12).

Edge ``i`` runs from vertex ``i`` to vertex ``i + 1`` (mod ``d``). A finger on edge ``i`` sits at
``r_i = r0_i + l_i t_i`` with ``0 <= l_i <= L_i`` (eq. 9-12), where ``r0_i`` is the edge's start
vertex, ``t_i`` its unit direction and ``L_i`` its length. Edge indices are 0-based: the paper's
edge 1 is edge 0 here.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._linalg import cross2
from .contact import PlanarContacts, cone_edges
from .exceptions import InvalidPolygon
from .tolerances import EDGE_RTOL, LENGTH_RTOL

__all__ = ["Polygon"]


def _readonly(array: NDArray[np.float64]) -> NDArray[np.float64]:
    array.setflags(write=False)
    return array


class Polygon:
    """A simple polygon, convex or not, given by its vertices in either orientation.

    Parameters
    ----------
    vertices
        ``(d, 2)`` array-like of vertex coordinates, ``d >= 3``, listed clockwise or
        counter-clockwise. A closed ring (the last vertex repeating the first, as shapely,
        scikit-image and trimesh give) is accepted: the repeat is dropped. The order is kept as
        given: edge ``i`` always runs from ``vertices[i]`` to ``vertices[i + 1]``.

    Raises
    ------
    InvalidPolygon
        For fewer than 3 vertices, a coordinate that is not a finite number, a zero-length edge
        (repeated vertex), zero area (all vertices collinear), a self-intersecting boundary, or a
        size outside :data:`SIZE_RANGE`.


    Notes
    -----
    Collinear consecutive vertices are accepted: they split a straight side into two edges, and a
    finger may be placed on each. Lengths are compared relative to :attr:`size` (see
    :mod:`graspregion.tolerances`).
    """

    def __init__(self, vertices: ArrayLike) -> None:
        points = _as_vertex_array(vertices)
        # Validation works in units of the object's size, so that no square of a coordinate can
        # overflow or underflow whatever the scale.
        magnitude = float(np.max(np.abs(points)))
        if magnitude == 0.0:
            raise InvalidPolygon("polygon has zero area: every vertex is at the origin")
        unit = points / magnitude
        unit_mean = unit.mean(axis=0)
        unit_size = float(np.max(np.hypot(*(unit - unit_mean).T)))
        size = unit_size * magnitude
        _check_size(size)
        centred = (unit - unit_mean) / unit_size  # coordinates in units of the size, about the mean
        unit_edges = np.roll(centred, -1, axis=0) - centred
        unit_lengths = np.hypot(unit_edges[:, 0], unit_edges[:, 1])
        _check_edge_lengths(unit_lengths, 1.0)
        _check_not_collinear(centred, 1.0)
        _check_simple(centred, LENGTH_RTOL)

        signed_area = (
            0.5
            * float(np.sum(centred[:, 0] * np.roll(centred[:, 1], -1) - np.roll(centred[:, 0], -1) * centred[:, 1]))
            * size
            * size
        )
        directions = unit_edges / unit_lengths[:, None]
        orientation = 1.0 if signed_area > 0 else -1.0
        # The interior lies to the left of each edge of a counter-clockwise boundary.
        normals = orientation * np.column_stack([-directions[:, 1], directions[:, 0]])
        with np.errstate(over="ignore"):
            lengths = np.hypot(*(np.roll(points, -1, axis=0) - points).T)

        self._vertices = _readonly(points)
        self._directions = _readonly(directions)
        self._lengths = _readonly(lengths)
        self._normals = _readonly(normals)
        self._signed_area = signed_area
        self._size = size
        self._reference = _readonly(unit_mean * magnitude)
        # In units of the size about the mean, so that no product overflows and a polygon far from
        # the origin keeps its digits.
        x, y = centred[:, 0], centred[:, 1]
        xn, yn = np.roll(x, -1), np.roll(y, -1)
        cross = x * yn - xn * y
        unit_centroid = np.array([np.sum((x + xn) * cross), np.sum((y + yn) * cross)]) / (3.0 * np.sum(cross))
        self._centroid = _readonly(unit_mean * magnitude + unit_centroid * size)

    # ----------------------------------------------------------------------------- per edge
    @property
    def vertices(self) -> NDArray[np.float64]:
        """``(d, 2)`` vertices, in the order given."""
        return self._vertices

    @property
    def edge_starts(self) -> NDArray[np.float64]:
        """``(d, 2)`` start vertex ``r0_i`` of each edge (eq. 9)."""
        return self._vertices

    @property
    def edge_directions(self) -> NDArray[np.float64]:
        """``(d, 2)`` unit direction ``t_i`` of each edge, from its start vertex to its end."""
        return self._directions

    @property
    def edge_lengths(self) -> NDArray[np.float64]:
        """``(d,)`` edge lengths ``L_i`` (eq. 12)."""
        return self._lengths

    @property
    def inward_normals(self) -> NDArray[np.float64]:
        """``(d, 2)`` unit normal ``n_i`` of each edge, pointing into the object."""
        return self._normals

    # ----------------------------------------------------------------------------- whole object
    @property
    def num_edges(self) -> int:
        """Number of edges ``d`` (equal to the number of vertices)."""
        return len(self._vertices)

    @property
    def is_counterclockwise(self) -> bool:
        """Whether the vertices are listed counter-clockwise."""
        return self._signed_area > 0

    @property
    def area(self) -> float:
        """Enclosed area (positive whatever the orientation)."""
        return abs(self._signed_area)

    @property
    def centroid(self) -> NDArray[np.float64]:
        """Area centroid of the enclosed region."""
        return self._centroid

    @property
    def size(self) -> float:
        """The object's size ``s``: the largest distance from the vertices' mean to a vertex.

        Every length tolerance is relative to it (:mod:`graspregion.tolerances`); it is invariant
        under rotation and translation and scales with the object.
        """
        return self._size

    @property
    def reference_point(self) -> NDArray[np.float64]:
        """The vertices' mean: the point torques are computed about internally.

        Moments about the origin (the paper's frame) and about this point agree for balanced
        forces; computing them here keeps them exact when the object is far from the origin.
        """
        return self._reference

    def friction_edges(self, mu: float) -> NDArray[np.float64]:
        """Friction-cone edge directions of every edge.

        ``e_i1 = normalize(n_i + mu t_i)`` and ``e_i2 = normalize(n_i - mu t_i)`` (Section 2,
        Fig. 1), which reproduces the paper's Section 6 values.

        Returns
        -------
        ``(d, 2, 2)`` array: ``[i, 0]`` is ``e_i1`` and ``[i, 1]`` is ``e_i2``.
        """
        return cone_edges(self._normals, self._directions, mu)

    def contacts(self, edges: Sequence[int], mu: float) -> PlanarContacts:
        """The contact model of fingers on ``edges`` with friction ``mu`` (:mod:`graspregion.contact`).

        Every step of the method asks the object for this, and nothing else about its shape.
        """
        from ._validate import check_edges, check_mu

        return PlanarContacts(self, check_edges(edges, self), check_mu(mu))

    def contact_points(self, edges: Sequence[int], placement: ArrayLike) -> NDArray[np.float64]:
        """Finger positions ``r_i = r0_i + l_i t_i`` (eq. 9) as an ``(n, 2)`` array."""
        index = np.asarray(edges, dtype=int)
        lengths = np.asarray(placement, dtype=float)
        return self._vertices[index] + lengths[..., None] * self._directions[index]

    def weight_wrench(self, gravity: ArrayLike) -> NDArray[np.float64]:
        """The wrench ``(w_x, w_y, w_tau)`` of the object's weight, acting at its centroid (beyond the paper).

        Parameters
        ----------
        gravity
            The weight: a number ``W >= 0`` for a weight ``W`` pointing down (``-y``), or the
            weight force ``(g_x, g_y)`` itself.

        Returns
        -------
        ``(g_x, g_y, c x g)``: the torque is about the origin, as every wrench in the API, with
        ``c`` the :attr:`centroid` (the centre of mass of a uniform plate).
        """
        from ._validate import check_gravity

        gx, gy = check_gravity(gravity)
        cx, cy = self._centroid.tolist()
        return np.array([gx, gy, cx * gy - cy * gx])

    # ----------------------------------------------------------------------------- real shapes
    @classmethod
    def from_shapely(cls, geometry: Any) -> Polygon:
        """The polygon of a shapely ``Polygon`` without holes, its exterior's vertices in order.

        Needs shapely (``pip install "graspregion[shapes]"``). The ring's closing repeat is
        dropped, so vertex ``i`` is ``geometry.exterior.coords[i]``.

        Raises
        ------
        InvalidPolygon
            For anything but one valid, non-empty, 2-D shapely Polygon without holes, saying
            what to do: for holes take ``Polygon.from_shapely(shapely.Polygon(geom.exterior))``;
            for a MultiPolygon pick a part, e.g. the largest,
            ``max(geom.geoms, key=lambda g: g.area)``; for an invalid geometry repair it with
            ``shapely.make_valid(geom)`` (and pick the largest polygon of what it returns).
            Also when the vertices do not make a polygon graspregion accepts (see the class).
        InvalidInput
            When shapely is not installed.
        """
        from .shapes import _optional_module

        shapely = _optional_module("shapely", "shapely", "Polygon.from_shapely")
        if not isinstance(geometry, shapely.Geometry):
            raise InvalidPolygon(
                f"expected a shapely Polygon, got {type(geometry).__name__}: "
                "for a list of vertices use graspregion.Polygon(vertices)"
            )
        kind = geometry.geom_type
        if geometry.is_empty:
            raise InvalidPolygon(f"the shapely {kind} is empty: there is no outline to make a polygon of")
        if kind == "MultiPolygon":
            raise InvalidPolygon(
                f"the shapely MultiPolygon has {len(geometry.geoms)} parts and a graspregion polygon is one: "
                "pick one, e.g. the largest, Polygon.from_shapely(max(geom.geoms, key=lambda g: g.area))"
            )
        if kind in ("LinearRing", "LineString"):
            raise InvalidPolygon(
                f"expected a shapely Polygon, got a {kind}: "
                "if it is closed, Polygon.from_shapely(shapely.Polygon(geom))"
            )
        if kind != "Polygon":
            raise InvalidPolygon(
                f"expected a shapely Polygon, got a {kind}: take the polygon you want out of it "
                "(for a collection, e.g. the largest of its polygons)"
            )
        if len(geometry.interiors):
            raise InvalidPolygon(
                f"the shapely Polygon has {len(geometry.interiors)} hole(s) and a graspregion polygon has none: "
                "take its outer boundary, Polygon.from_shapely(shapely.Polygon(geom.exterior))"
            )
        if geometry.has_z:
            raise InvalidPolygon("the shapely Polygon has z coordinates: drop them with shapely.force_2d(geom)")
        if not geometry.is_valid:
            raise InvalidPolygon(
                f"the shapely Polygon is invalid ({shapely.is_valid_reason(geometry)}): repair it with "
                "shapely.make_valid(geom) and, if that gives several parts, pick the largest polygon "
                "(max(parts.geoms, key=lambda g: g.area))"
            )
        ring = np.asarray(geometry.exterior.coords, dtype=float)[:-1]
        repeats = np.flatnonzero(np.all(ring == np.roll(ring, -1, axis=0), axis=1))
        if repeats.size:
            i = int(repeats[0])
            raise InvalidPolygon(
                f"vertex {(i + 1) % len(ring)} of the shapely Polygon repeats vertex {i}: "
                "drop repeated vertices with shapely.remove_repeated_points(geom)"
            )
        return cls(ring)

    def to_shapely(self) -> Any:
        """The polygon as a ``shapely.Polygon``, vertices in the same order and orientation.

        Needs shapely (``pip install "graspregion[shapes]"``; otherwise
        :class:`~graspregion.exceptions.InvalidInput`). Shapely closes the ring: its last
        coordinate repeats the first.
        """
        from .shapes import _optional_module

        shapely = _optional_module("shapely", "shapely", "Polygon.to_shapely")
        return shapely.Polygon(self._vertices)

    def simplified(self, max_edges: int | None = None, tolerance: float | None = None) -> Polygon:
        """A simple polygon on a subset of the vertices: at most ``max_edges`` edges, within ``tolerance``, or both.

        Parameters
        ----------
        max_edges
            At most this many edges (``>= 3``).
        tolerance
            The Hausdorff distance between the two boundaries is at most this, in the
            polygon's units (``>= 0``).

        Returns
        -------
        Polygon
            What it guarantees:

            - it is simple (never self-intersecting; touching counts as meeting, within
              ``LENGTH_RTOL`` of the size), with this polygon's orientation;
            - its vertices are a subset of these, in the same cyclic order;
            - with both arguments given, both constraints hold;
            - the Hausdorff distance between the boundaries is at most the largest distance
              ``delta`` from a removed vertex to the edge that replaced it (at most
              ``tolerance``), and the area of the symmetric difference of the two polygons, so
              also ``abs(result.area - self.area)``, is at most ``delta`` times this polygon's
              perimeter (``self.edge_lengths.sum()``).

            :func:`graspregion.shapes.simplify` returns the same polygon with ``delta``, the
            area change, a tighter area bound, and the indices of the vertices kept.
            ``max_edges`` alone returns this polygon itself when it has no more edges.

        Raises
        ------
        InvalidInput
            When neither is given, ``max_edges < 3`` or not an integer, ``tolerance`` negative
            or NaN, or both are given and no result meeting both was found.

        Notes
        -----
        Douglas-Peucker with a priority queue, a repair step that refines where the result
        would touch itself, then Visvalingam-Whyatt-style removals guarded so that each keeps
        the polygon simple; see :func:`graspregion.shapes.simplify` for the details and why.
        It needs neither shapely nor any other extra: 10,000 vertices to 60 edges takes a few
        hundredths of a second.
        """
        from .shapes import simplify

        return simplify(self, max_edges=max_edges, tolerance=tolerance).polygon

    def __len__(self) -> int:
        return self.num_edges

    def __repr__(self) -> str:
        orientation = "ccw" if self.is_counterclockwise else "cw"
        return f"Polygon({self.num_edges} vertices, {orientation}, area={self.area:.6g})"


# --------------------------------------------------------------------------------- validation
def _as_vertex_array(vertices: ArrayLike) -> NDArray[np.float64]:
    _refuse_text(vertices)
    try:
        points = np.array(vertices, dtype=float)
    except OverflowError:
        raise InvalidPolygon("vertex coordinates must be numbers a float can hold; one is too large") from None
    except (TypeError, ValueError) as exn:
        raise InvalidPolygon(f"vertices must be a (d, 2) array of numbers: {exn}") from None
    if points.ndim != 2 or points.shape[1] != 2:
        raise InvalidPolygon(f"vertices must have shape (d, 2), got shape {points.shape}")
    bad = np.flatnonzero(~np.isfinite(points).all(axis=1))
    if bad.size:
        raise InvalidPolygon(f"vertex {bad[0]} is not a finite number: {points[bad[0]].tolist()}")
    if len(points) > 3 and np.array_equal(points[0], points[-1]):
        points = points[:-1]  # a closed ring, as shapely, scikit-image and trimesh give: drop the repeat
    if len(points) < 3:
        raise InvalidPolygon(f"a polygon needs at least 3 vertices, got {len(points)}")
    return points


def _refuse_text(vertices: ArrayLike) -> None:
    """Refuse strings and booleans as coordinates, which numpy would convert (``"1"``, ``True``).

    The problem files and :meth:`Analysis.candidate` refuse them too.
    """
    if isinstance(vertices, np.ndarray) and vertices.dtype.kind != "O":
        if vertices.dtype.kind in "USb" and vertices.size:
            raise InvalidPolygon(f"vertex coordinates must be numbers, got an array of {vertices.dtype}")
        return
    try:
        raw = np.array(vertices, dtype=object)  # keeps each coordinate's own type
    except (TypeError, ValueError):
        return  # ragged or odd input: the float conversion says what is wrong
    bad = next((v for v in raw.ravel() if isinstance(v, str | bytes | bool | np.bool_ | np.str_)), None)
    if bad is not None:
        raise InvalidPolygon(
            f"vertex coordinates must be numbers, got {str(bad) if isinstance(bad, np.str_) else bad!r}"
        )


#: The documented range of object sizes (Polygon.size): beyond it, torques and squared lengths
#: would leave the range of a float somewhere in the method.
SIZE_RANGE = (1e-100, 1e100)


def _check_size(size: float) -> None:
    low, high = SIZE_RANGE
    if not low <= size <= high:
        raise InvalidPolygon(
            f"the object's size (its largest distance from the vertices' mean) is {size:.3g}, outside the range "
            f"graspregion handles, {low:g} to {high:g}: express the coordinates in other units"
        )


def _check_edge_lengths(lengths: NDArray[np.float64], size: float) -> None:
    short = np.flatnonzero(lengths <= EDGE_RTOL * size)
    if short.size:
        i = int(short[0])
        j = (i + 1) % len(lengths)
        raise InvalidPolygon(
            f"edge {i} has zero length: vertex {j} repeats vertex {i} (to within {EDGE_RTOL:g} of the object's size)"
        )


def _check_not_collinear(points: NDArray[np.float64], size: float) -> None:
    centred = points - points.mean(axis=0)
    # The right singular vector of the smallest singular value is the normal of the best line.
    normal = np.linalg.svd(centred, full_matrices=False)[2][-1]
    if np.max(np.abs(centred @ normal)) <= LENGTH_RTOL * size:
        raise InvalidPolygon("polygon has zero area: all vertices are collinear")


def _point_segment_distance(
    p: NDArray[np.float64], a: NDArray[np.float64], b: NDArray[np.float64]
) -> NDArray[np.float64]:
    ab = b - a
    s = np.clip(np.sum((p - a) * ab, axis=-1) / np.sum(ab * ab, axis=-1), 0.0, 1.0)
    return np.linalg.norm(p - (a + s[..., None] * ab), axis=-1)


def _check_simple(points: NDArray[np.float64], tol: float) -> None:
    """Raise InvalidPolygon unless no two edges meet except neighbours at their shared vertex."""
    d = len(points)
    starts, ends = points, np.roll(points, -1, axis=0)

    # Neighbouring edges share a vertex; they overlap only if the boundary folds back there.
    after = np.roll(points, -2, axis=0)
    folds = (_point_segment_distance(starts, ends, after) <= tol) | (
        _point_segment_distance(after, starts, ends) <= tol
    )
    if folds.any():
        i = int(np.flatnonzero(folds)[0])
        raise InvalidPolygon(
            f"polygon is self-intersecting: edges {i} and {(i + 1) % d} overlap "
            f"(the boundary folds back at vertex {(i + 1) % d})"
        )
    if d == 3:
        return

    first, second = _sweep_pairs(starts, ends)
    crossing = _segments_meet(starts, ends, first, second, d, tol)
    if crossing.any():
        pairs = np.sort(np.column_stack([first[crossing], second[crossing]]), axis=1)
        lowest = pairs[np.lexsort(pairs.T[::-1])[0]]
        raise InvalidPolygon(f"polygon is self-intersecting: edges {lowest[0]} and {lowest[1]} intersect")


def _sweep_pairs(starts: NDArray[np.float64], ends: NDArray[np.float64]) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Pairs of edges that are ever neighbours in a left-to-right sweep (Shamos-Hoey): ``O(d log d)``.

    If two edges meet, the leftmost meeting point is reached while the sweep's order of the
    edges is still consistent, and just before it those two edges are neighbours: so the pairs
    returned include a meeting pair whenever there is one. Each edge is paired with two
    neighbours on each side when it enters, and the edges around it are paired when it leaves,
    which also catches edges closer than the tolerance. The pairs are tested afterwards, at once.
    """
    d = len(starts)
    swap = (starts[:, 0] > ends[:, 0]) | ((starts[:, 0] == ends[:, 0]) & (starts[:, 1] > ends[:, 1]))
    left = np.where(swap[:, None], ends, starts)
    right = np.where(swap[:, None], starts, ends)
    x0, y0 = left[:, 0].tolist(), left[:, 1].tolist()
    dx = (right[:, 0] - left[:, 0]).tolist()
    dy = (right[:, 1] - left[:, 1]).tolist()
    slope = [b / a if a > 0 else math.inf for a, b in zip(dx, dy, strict=True)]
    # Events: enter (0) before leave (1) at the same x, then by y.
    events = sorted([(x0[k], 0, y0[k], k) for k in range(d)] + [(x0[k] + dx[k], 1, y0[k] + dy[k], k) for k in range(d)])
    status: list[int] = []
    found: list[tuple[int, int]] = []
    sweep_x = 0.0

    def key(k: int) -> tuple[float, float]:
        if dx[k] <= 0:  # vertical: it spans its y range at one x; order it by its lowest point
            return (y0[k], math.inf)
        return (y0[k] + (sweep_x - x0[k]) * slope[k], slope[k])

    for sweep_x, leaving, _, k in events:  # noqa: B007 (key() reads the sweep position)
        position = bisect.bisect_left(status, key(k), key=key)
        if not leaving:
            status.insert(position, k)
            for other in status[max(0, position - 2) : position] + status[position + 1 : position + 3]:
                found.append((k, other))
            continue
        # Edges meeting at this end share its key: look around for k itself.
        low, high = max(0, position - 3), min(len(status), position + 4)
        where = status.index(k, low, high) if k in status[low:high] else status.index(k)
        del status[where]
        around = status[max(0, where - 2) : where + 2]
        found.extend((around[a], around[b]) for a in range(len(around)) for b in range(a + 1, len(around)))
    if not found:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    both = np.unique(np.sort(np.array(found, dtype=np.intp), axis=1), axis=0)
    return both[:, 0], both[:, 1]


def _segments_meet(
    starts: NDArray[np.float64],
    ends: NDArray[np.float64],
    i: NDArray[np.intp],
    j: NDArray[np.intp],
    d: int,
    tol: float,
) -> NDArray[np.bool_]:
    """Whether non-neighbouring edges i and j touch or cross (neighbours are reported False)."""
    separation = np.abs(i - j)
    candidates = (separation != 1) & (separation != d - 1)
    ylo_i = np.minimum(starts[i, 1], ends[i, 1])
    yhi_i = np.maximum(starts[i, 1], ends[i, 1])
    ylo_j = np.minimum(starts[j, 1], ends[j, 1])
    yhi_j = np.maximum(starts[j, 1], ends[j, 1])
    candidates &= (ylo_i <= yhi_j + tol) & (ylo_j <= yhi_i + tol)
    result = np.zeros(len(i), dtype=bool)
    k = np.flatnonzero(candidates)
    if not k.size:
        return result
    a, b, c, e = starts[i[k]], ends[i[k]], starts[j[k]], ends[j[k]]
    o1, o2 = cross2(b - a, c - a), cross2(b - a, e - a)
    o3, o4 = cross2(e - c, a - c), cross2(e - c, b - c)
    proper = (o1 * o2 < 0) & (o3 * o4 < 0)
    touching = (
        (_point_segment_distance(c, a, b) <= tol)
        | (_point_segment_distance(e, a, b) <= tol)
        | (_point_segment_distance(a, c, e) <= tol)
        | (_point_segment_distance(b, c, e) <= tol)
    )
    result[k] = proper | touching
    return result
