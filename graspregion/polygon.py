"""The grasped object: a simple planar polygon (paper Section 4, eq. 9-12).

Edge ``i`` runs from vertex ``i`` to vertex ``i + 1`` (mod ``d``). A finger on edge ``i`` sits at
``r_i = r0_i + l_i t_i`` with ``0 <= l_i <= L_i`` (eq. 9-12), where ``r0_i`` is the edge's start
vertex, ``t_i`` its unit direction and ``L_i`` its length. Edge indices are 0-based: the paper's
edge 1 is edge 0 here.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._linalg import cross2
from .contact import PlanarContacts, cone_edges
from .exceptions import InvalidPolygon
from .tolerances import EDGE_RTOL, LENGTH_RTOL

__all__ = ["Polygon"]

# Candidate edge pairs are tested for intersection in batches of this many, to bound memory.
_PAIR_BATCH = 1 << 20


def _readonly(array: NDArray[np.float64]) -> NDArray[np.float64]:
    array.setflags(write=False)
    return array


class Polygon:
    """A simple polygon, convex or not, given by its vertices in either orientation.

    Parameters
    ----------
    vertices
        ``(d, 2)`` array-like of vertex coordinates, ``d >= 3``, listed clockwise or
        counter-clockwise, without repeating the first vertex at the end. The order is kept as
        given: edge ``i`` always runs from ``vertices[i]`` to ``vertices[i + 1]``.

    Raises
    ------
    InvalidPolygon
        For fewer than 3 vertices, a coordinate that is not a finite number, a zero-length edge
        (repeated vertex), zero area (all vertices collinear), or a self-intersecting boundary.

    Notes
    -----
    Collinear consecutive vertices are accepted: they split a straight side into two edges, and a
    finger may be placed on each. Lengths are compared relative to :attr:`size` (see
    :mod:`graspregion.tolerances`).
    """

    def __init__(self, vertices: ArrayLike) -> None:
        points = _as_vertex_array(vertices)
        mean = points.mean(axis=0)
        size = float(np.max(np.linalg.norm(points - mean, axis=1)))
        edge_vectors = np.roll(points, -1, axis=0) - points
        lengths = np.linalg.norm(edge_vectors, axis=1)
        _check_edge_lengths(lengths, size)
        _check_not_collinear(points, size)
        _check_simple(points, LENGTH_RTOL * size)

        signed_area = 0.5 * float(
            np.sum(points[:, 0] * np.roll(points[:, 1], -1) - np.roll(points[:, 0], -1) * points[:, 1])
        )
        directions = edge_vectors / lengths[:, None]
        orientation = 1.0 if signed_area > 0 else -1.0
        # The interior lies to the left of each edge of a counter-clockwise boundary.
        normals = orientation * np.column_stack([-directions[:, 1], directions[:, 0]])

        self._vertices = _readonly(points)
        self._directions = _readonly(directions)
        self._lengths = _readonly(lengths)
        self._normals = _readonly(normals)
        self._signed_area = signed_area
        self._size = size
        self._reference = _readonly(mean)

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
        x, y = self._vertices[:, 0], self._vertices[:, 1]
        xn, yn = np.roll(x, -1), np.roll(y, -1)
        cross = x * yn - xn * y
        return np.array([np.sum((x + xn) * cross), np.sum((y + yn) * cross)]) / (6.0 * self._signed_area)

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

    def __len__(self) -> int:
        return self.num_edges

    def __repr__(self) -> str:
        orientation = "ccw" if self.is_counterclockwise else "cw"
        return f"Polygon({self.num_edges} vertices, {orientation}, area={self.area:.6g})"


# --------------------------------------------------------------------------------- validation
def _as_vertex_array(vertices: ArrayLike) -> NDArray[np.float64]:
    try:
        points = np.array(vertices, dtype=float)
    except (TypeError, ValueError) as exn:
        raise InvalidPolygon(f"vertices must be a (d, 2) array of numbers: {exn}") from None
    if points.ndim != 2 or points.shape[1] != 2:
        raise InvalidPolygon(f"vertices must have shape (d, 2), got shape {points.shape}")
    if len(points) < 3:
        raise InvalidPolygon(f"a polygon needs at least 3 vertices, got {len(points)}")
    bad = np.flatnonzero(~np.isfinite(points).all(axis=1))
    if bad.size:
        raise InvalidPolygon(f"vertex {bad[0]} is not a finite number: {points[bad[0]].tolist()}")
    return points


def _check_edge_lengths(lengths: NDArray[np.float64], size: float) -> None:
    short = np.flatnonzero(lengths <= EDGE_RTOL * size)
    if short.size:
        i = int(short[0])
        j = (i + 1) % len(lengths)
        hint = " (do not repeat the first vertex at the end)" if j == 0 else ""
        raise InvalidPolygon(f"edge {i} has zero length: vertex {j} repeats vertex {i}{hint}")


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

    # Sweep in x: only edges whose x-extents overlap can meet.
    xmin = np.minimum(starts[:, 0], ends[:, 0]) - tol
    xmax = np.maximum(starts[:, 0], ends[:, 0]) + tol
    order = np.argsort(xmin, kind="stable")
    sorted_xmin = xmin[order]
    reach = np.searchsorted(sorted_xmin, xmax[order], side="right")
    counts = reach - np.arange(d) - 1
    cumulative = np.cumsum(counts)
    first_bad: tuple[int, int] | None = None
    position = 0
    while position < d:
        done = cumulative[position - 1] if position else 0
        stop = max(int(np.searchsorted(cumulative, done + _PAIR_BATCH, side="right")), position + 1)
        batch = counts[position:stop]
        left = np.repeat(np.arange(position, stop), batch)
        offsets = np.arange(batch.sum()) - np.repeat(np.cumsum(batch) - batch, batch)
        first, second = order[left], order[left + 1 + offsets]
        crossing = _segments_meet(starts, ends, first, second, d, tol)
        if crossing.any():
            pairs = np.sort(np.column_stack([first[crossing], second[crossing]]), axis=1)
            lowest = pairs[np.lexsort(pairs.T[::-1])[0]]
            candidate = (int(lowest[0]), int(lowest[1]))
            if first_bad is None or candidate < first_bad:
                first_bad = candidate
        position = stop
    if first_bad is not None:
        raise InvalidPolygon(f"polygon is self-intersecting: edges {first_bad[0]} and {first_bad[1]} intersect")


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
