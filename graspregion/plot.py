"""Figures: the object, regions in finger-position space, graspable stretches, grasps, force maps.

Every function takes ``ax=None``: it draws on ``ax`` when given, else on the current axes
(``plt.gca()``), or on new 3-D axes where a 3-D plot is needed and the current axes are 2-D. It never
calls ``plt.show()``.

Every function returns a ``dict`` of what it drew: ``"ax"`` is the axes, and the other keys name
the matplotlib artists added (patches, lines, quivers, collections, colour bar) together with the
numbers they show (for example the force vectors of :func:`plot_grasp` or the grid values of
:func:`plot_force_map`), so that a caller or a test can check what was drawn.

Colours are the Okabe-Ito palette, distinguishable with the common forms of colour blindness.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon as PolygonPatch
from matplotlib.patches import Rectangle
from numpy.typing import ArrayLike, NDArray

from .exceptions import InvalidInput, NotGraspable
from .forces import force_cone, min_norm_forces, min_norm_forces_batch
from .polygon import Polygon
from .region import Analysis, Candidate, Region

__all__ = [
    "OKABE_ITO",
    "plot_analysis",
    "plot_force_map",
    "plot_grasp",
    "plot_on_object",
    "plot_polygon",
    "plot_region",
]

#: Okabe-Ito colours, without black: orange, sky blue, bluish green, blue, vermillion, reddish
#: purple, yellow.
OKABE_ITO = ("#E69F00", "#56B4E9", "#009E73", "#0072B2", "#D55E00", "#CC79A7", "#F0E442")
_OBJECT_FACE = "#DDDDDD"
_REGION_FACE = "#56B4E9"
_NOT_GRASPABLE = "#D55E00"


def _axes(ax: Any, *, three_d: bool = False) -> Any:
    if ax is None:
        if three_d:
            current = plt.gcf().gca() if plt.get_fignums() else None
            if current is not None and getattr(current, "name", "") == "3d":
                return current
            return plt.figure(figsize=(7, 6)).add_subplot(projection="3d")
        return plt.gca()
    if three_d and getattr(ax, "name", "") != "3d":
        raise InvalidInput("a 3-finger region needs 3-D axes: fig.add_subplot(projection='3d')")
    return ax


def _label(edges: tuple[int, ...] | None, i: int) -> str:
    if edges is None:
        return f"$l_{{{i}}}$ (length units)"
    return f"$l_{{{edges[i]}}}$ on edge {edges[i]} (length units)"


# ------------------------------------------------------------------------------------ the object
def plot_polygon(
    polygon: Polygon,
    ax: Any = None,
    *,
    mu: float | None = None,
    edge_labels: bool | Sequence[str] = True,
) -> dict[str, Any]:
    """Draw the object with its edge numbers and inward normals (the paper's Fig. 4).

    Parameters
    ----------
    polygon
        The object.
    ax
        Axes to draw on; default the current axes.
    mu
        When given, also draw each edge's friction cone (edges ``e_i1``, ``e_i2``) at its midpoint.
    edge_labels
        True for the 0-based edge numbers, False for none, or one string per edge.

    Returns
    -------
    ``{"ax", "polygon", "labels", "normals", "cones"}``: the object patch, the label texts, the
    normals' quiver and the cone patches (empty without ``mu``).
    """
    ax = _axes(ax)
    patch = PolygonPatch(polygon.vertices, closed=True, facecolor=_OBJECT_FACE, edgecolor="black", lw=1.5, zorder=1)
    ax.add_patch(patch)
    size = polygon.size
    mid = polygon.vertices + 0.5 * polygon.edge_lengths[:, None] * polygon.edge_directions
    normals = ax.quiver(
        mid[:, 0],
        mid[:, 1],
        polygon.inward_normals[:, 0],
        polygon.inward_normals[:, 1],
        angles="xy",
        scale_units="xy",
        scale=1 / (0.15 * size),
        color="black",
        width=0.004,
        zorder=3,
        label="inward normal",
    )
    labels = []
    if edge_labels is not False:
        names = [str(i) for i in range(polygon.num_edges)] if edge_labels is True else list(edge_labels)
        if len(names) != polygon.num_edges:
            raise InvalidInput(f"edge_labels needs {polygon.num_edges} strings, got {len(names)}")
        for i, name in enumerate(names):
            outward = -polygon.inward_normals[i]
            where = mid[i] + 0.06 * size * outward
            # Anchor the text on its side nearest the edge, so long labels grow away from it.
            ha = "left" if outward[0] > 0.3 else "right" if outward[0] < -0.3 else "center"
            va = "bottom" if outward[1] > 0.3 else "top" if outward[1] < -0.3 else "center"
            labels.append(ax.text(where[0], where[1], name, ha=ha, va=va, fontsize=11, zorder=4))
    cones = []
    if mu is not None:
        edges = polygon.friction_edges(mu)
        for i in range(polygon.num_edges):
            cones.append(
                _cone_patch(ax, mid[i], edges[i], 0.3 * size, OKABE_ITO[0], label="friction cone" if i == 0 else None)
            )
    ax.set_aspect("equal")
    longest = max((len(t.get_text()) for t in labels), default=0)
    _pad(ax, polygon.vertices, 0.18 * size + 0.04 * size * max(0, longest - 2))
    ax.set_xlabel("x (length units)")
    ax.set_ylabel("y (length units)")
    title = f"Object: {polygon.num_edges} edges" + (f", $\\mu$ = {mu:g}" if mu is not None else "")
    ax.set_title(title)
    if mu is not None:
        ax.legend(loc="best", fontsize=8)
    return {"ax": ax, "polygon": patch, "labels": labels, "normals": normals, "cones": cones}


def _cone_patch(
    ax: Any, apex: NDArray[np.float64], edges: NDArray[np.float64], length: float, color: str, label: str | None
) -> Any:
    """A friction cone drawn as a wedge from ``apex`` into the object, along its two edges."""
    wedge = PolygonPatch(
        [apex, apex + length * edges[0], apex + length * edges[1]],
        closed=True,
        facecolor=color,
        edgecolor=color,
        alpha=0.35,
        lw=1.0,
        zorder=2,
        label=label,
    )
    ax.add_patch(wedge)
    return wedge


def _pad(ax: Any, points: NDArray[np.float64], margin: float) -> None:
    low, high = points.min(axis=0) - margin, points.max(axis=0) + margin
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])


# ------------------------------------------------------------------------------ regions in l-space
def plot_region(region: Region, ax: Any = None, *, pieces: Sequence[int] | None = None) -> dict[str, Any]:
    """Draw a region in finger-position space (the paper's Fig. 5, 7 and 8).

    For 2 fingers: the edge-length box, the boundary lines ``g_j = 0`` (eq. 19) and the filled
    pieces (eq. 22-24). For 3 fingers: the box and each piece as a translucent polytope, its faces
    computed from its vertices (the vertices on each facet, in order around it).

    Parameters
    ----------
    region
        The region.
    ax
        Axes to draw on (3-D axes for 3 fingers); default the current axes, or new 3-D axes.
    pieces
        Indices into ``region.pieces`` to draw; default all (their union is the region).

    Returns
    -------
    ``{"ax", "box", "hyperplanes", "pieces"}``. For 2 fingers ``"pieces"`` are polygon patches,
    one per piece, whose vertices are the piece's vertices; for 3 fingers they are
    ``Poly3DCollection`` objects, one per full-dimensional or planar piece, and ``"faces"`` lists
    each one's face vertex arrays.

    Raises
    ------
    InvalidInput
        For more than 3 fingers (use :func:`plot_on_object`), or 2-D axes for 3 fingers.
    """
    chosen = list(region.pieces) if pieces is None else [region.pieces[k] for k in pieces]
    if region.fingers == 2:
        return _plot_region_2d(region, chosen, _axes(ax))
    if region.fingers == 3:
        return _plot_region_3d(region, chosen, _axes(ax, three_d=True))
    raise InvalidInput(f"plot_region draws 2 or 3 fingers, not {region.fingers}; use plot_on_object")


def _ordered_polygon(vertices: NDArray[np.float64]) -> NDArray[np.float64]:
    """2-D vertices of a convex polygon in counter-clockwise order."""
    centre = vertices.mean(axis=0)
    angles = np.arctan2(vertices[:, 1] - centre[1], vertices[:, 0] - centre[0])
    return vertices[np.argsort(angles)]


def _line_in_box(a: NDArray[np.float64], c: float, lengths: NDArray[np.float64]) -> NDArray[np.float64] | None:
    """The segment of ``a . l + c = 0`` inside the box ``0 <= l <= lengths``, or None."""
    points = []
    for axis in (0, 1):
        other = 1 - axis
        if abs(a[other]) < 1e-15:
            continue
        for value in (0.0, lengths[axis]):
            solved = -(c + a[axis] * value) / a[other]
            if -1e-9 * lengths[other] <= solved <= lengths[other] * (1 + 1e-9):
                point = np.zeros(2)
                point[axis], point[other] = value, solved
                points.append(point)
    if len(points) < 2:
        return None
    points_array = np.array(points)
    spread = points_array @ np.array([-a[1], a[0]])
    return points_array[[int(np.argmin(spread)), int(np.argmax(spread))]]


def _plot_region_2d(region: Region, chosen: list[Any], ax: Any) -> dict[str, Any]:
    lengths = region.lengths
    box = Rectangle(
        (0, 0),
        lengths[0],
        lengths[1],
        fill=False,
        edgecolor="black",
        lw=1.5,
        label="edge box $0 \\leq l \\leq L$",
        zorder=3,
    )
    ax.add_patch(box)
    pieces: list[Any] = []
    for piece in chosen:
        if len(piece.vertices) >= 3:
            outline = _ordered_polygon(piece.vertices)
            patch = PolygonPatch(
                outline,
                closed=True,
                facecolor=_REGION_FACE,
                edgecolor="none",
                alpha=1.0,
                zorder=1,
                label="graspable region" if not pieces else None,
            )
            ax.add_patch(patch)
            pieces.append(patch)
        else:
            (line,) = ax.plot(
                piece.vertices[:, 0],
                piece.vertices[:, 1],
                color=OKABE_ITO[3],
                lw=3,
                zorder=2,
                label="graspable region" if not pieces else None,
            )
            pieces.append(line)
    hyperplanes = []
    for j in range(region.A.shape[1]):
        segment = _line_in_box(region.A[:, j], float(region.b[j]), lengths)
        if segment is None:
            continue
        (line,) = ax.plot(
            segment[:, 0],
            segment[:, 1],
            color=OKABE_ITO[(j + 4) % len(OKABE_ITO)],
            lw=1.2,
            ls="--",
            zorder=4,
            label=f"$p_{{{j + 1}}}$: $g_{{{j + 1}}}(l) = 0$",
        )
        hyperplanes.append(line)
    ax.set_xlim(-0.05 * lengths[0], 1.05 * lengths[0])
    ax.set_ylim(-0.05 * lengths[1], 1.05 * lengths[1])
    ax.set_aspect("equal")
    ax.set_xlabel(_label(region.edges, 0))
    ax.set_ylabel(_label(region.edges, 1))
    edges = f"edges {region.edges[0]}, {region.edges[1]}" if region.edges else "2 fingers"
    ax.set_title(f"Graspable finger positions, {edges}: area {region.volume:.4g}")
    ax.legend(loc="best", fontsize=8)
    return {"ax": ax, "box": box, "hyperplanes": hyperplanes, "pieces": pieces}


def _order_in_plane(points: NDArray[np.float64], normal: NDArray[np.float64]) -> NDArray[np.float64]:
    """Coplanar 3-D points of a convex polygon, in order around it."""
    u = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    w = np.cross(normal, u)
    centred = points - points.mean(axis=0)
    return points[np.argsort(np.arctan2(centred @ w, centred @ u))]


def _faces(piece: Any) -> list[NDArray[np.float64]]:
    """Face polygons of a 3-D piece, from its vertices.

    A full-dimensional piece has one face per facet inequality: the vertices on it, in order. A
    planar piece is its own single face.
    """
    if piece.dim == 2:
        normal = np.linalg.svd(piece.vertices - piece.vertices.mean(axis=0))[2][-1]
        return [_order_in_plane(piece.vertices, normal)]
    faces = []
    for a, c in zip(piece.A, piece.b, strict=True):
        on = piece.vertices[np.abs(piece.vertices @ a - c) <= 1e-7 * (1 + abs(c))]
        if len(on) >= 3:
            faces.append(_order_in_plane(on, a))
    return faces


def _plot_region_3d(region: Region, chosen: list[Any], ax: Any) -> dict[str, Any]:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    L = region.lengths
    corners = np.array([[x, y, z] for x in (0, L[0]) for y in (0, L[1]) for z in (0, L[2])])
    box_lines = []
    for i, p in enumerate(corners):
        for q in corners[i + 1 :]:
            if np.sum(p != q) == 1:
                (line,) = ax.plot(*np.array([p, q]).T, color="black", lw=0.8)
                box_lines.append(line)
    collections, faces_drawn = [], []
    for piece in chosen:
        color = OKABE_ITO[region.pieces.index(piece) % len(OKABE_ITO)]
        if piece.dim < 2:
            ax.plot(*piece.vertices.T, color=color, lw=2, marker="o", ms=6)
            continue
        faces = _faces(piece)
        collection = Poly3DCollection(
            faces, facecolor=color, edgecolor="black", linewidths=0.3, alpha=0.22, label=piece.tex_label
        )
        ax.add_collection3d(collection)
        collections.append(collection)
        faces_drawn.append(faces)
    ax.set_xlim(0, L[0])
    ax.set_ylim(0, L[1])
    ax.set_zlim(0, L[2])
    ax.set_box_aspect(tuple(L / L.max()))
    for axis, setter in enumerate((ax.set_xlabel, ax.set_ylabel, ax.set_zlabel)):
        edge = region.edges[axis] if region.edges else axis
        setter(f"$l_{{{edge}}}$ (edge {edge})", fontsize=8)
    edges = ", ".join(map(str, region.edges)) if region.edges else "3 fingers"
    ax.set_title(f"Graspable finger positions, edges {edges}: volume {region.volume:.4g}")
    if collections:
        ax.legend(loc="upper left", fontsize=7, ncol=2)
    return {"ax": ax, "box": box_lines, "hyperplanes": [], "pieces": collections, "faces": faces_drawn}


# ------------------------------------------------------------------------------ on the object
def plot_on_object(polygon: Polygon, candidate: Candidate, ax: Any = None, *, chords: int = 7) -> dict[str, Any]:
    """Highlight, on each edge of the combination, where its finger can be (the paper's Fig. 6).

    Finger ``i``'s stretch is the projection of the region on ``l_i``
    (:meth:`Region.finger_intervals`). For 2 fingers, up to ``chords`` representative placements
    (the pieces' vertices and centres) are drawn as chords between the two contacts.

    Returns
    -------
    ``{"ax", "object", "stretches", "segments", "chords"}``: ``stretches[i]`` is finger ``i``'s
    list of ``(low, high)`` intervals, ``segments`` the drawn lines (one per interval, in the same
    order) and ``chords`` the chord lines.
    """
    ax = _axes(ax)
    drawn = plot_polygon(polygon, ax)
    region = candidate.region
    stretches = region.finger_intervals()
    segments = []
    for i, (edge, intervals) in enumerate(zip(candidate.edges, stretches, strict=True)):
        color = OKABE_ITO[i % len(OKABE_ITO)]
        for k, (low, high) in enumerate(intervals):
            ends = polygon.contact_points((edge, edge), [low, high])
            (line,) = ax.plot(
                ends[:, 0],
                ends[:, 1],
                color=color,
                lw=6,
                solid_capstyle="butt",
                alpha=0.9,
                zorder=5,
                label=f"finger {i} on edge {edge}" if k == 0 else None,
            )
            segments.append(line)
    chord_lines = []
    if region.fingers == 2 and region.pieces:
        placements = [v for piece in region.pieces for v in piece.vertices] + [p.interior_point for p in region.pieces]
        unique = np.unique(np.round(np.array(placements), 9), axis=0)
        picks = unique[np.linspace(0, len(unique) - 1, min(chords, len(unique))).astype(int)]
        for k, placement in enumerate(picks):
            ends = polygon.contact_points(candidate.edges, placement)
            (line,) = ax.plot(
                ends[:, 0],
                ends[:, 1],
                color="black",
                lw=0.8,
                ls=":",
                zorder=6,
                label="graspable pairs" if k == 0 else None,
            )
            chord_lines.append(line)
    if region.is_empty:
        ax.text(
            0.5, 0.02, "empty region: no placement balances", transform=ax.transAxes, ha="center", color=_NOT_GRASPABLE
        )
    edges = ", ".join(map(str, candidate.edges))
    ax.set_title(f"Where fingers can be on edges {edges} ($\\mu$ = {candidate.mu:g})")
    ax.legend(loc="best", fontsize=8)
    return {"ax": ax, "object": drawn, "stretches": stretches, "segments": segments, "chords": chord_lines}


# ------------------------------------------------------------------------------ one grasp
def plot_grasp(
    polygon: Polygon,
    edges: Sequence[int],
    l: ArrayLike,
    mu: float,
    ax: Any = None,
    *,
    forces: str | ArrayLike | None = None,
    wrench: ArrayLike = (0.0, 0.0, 0.0),
    min_normal: float = 1.0,
) -> dict[str, Any]:
    """Draw one grasp: the contacts, their friction cones and the finger forces (Fig. 9-11).

    Parameters
    ----------
    polygon, edges, l, mu
        As for :func:`graspregion.force_cone`.
    forces
        None for the minimum-norm forces (:func:`graspregion.min_norm_forces` with ``wrench`` and
        ``min_normal``), ``"cone"`` for the force-cone generators (one colour each), or an
        ``(n, 2)`` array of forces to draw.

    Returns
    -------
    ``{"ax", "object", "contacts", "cones", "arrows", "forces", "force_scale", "graspable"}``:
    ``arrows`` is a list of quivers (one per force set); ``forces`` the list of ``(n, 2)`` force
    arrays they show, drawn from each contact with length ``force_scale`` times the force.
    A placement that is not graspable is titled and marked as such.
    """
    ax = _axes(ax)
    edge_tuple = tuple(int(e) for e in edges)
    placement = np.asarray(l, dtype=float)
    cone = force_cone(polygon, edge_tuple, placement, mu)
    graspable = cone.shape[1] > 0
    drawn = plot_polygon(polygon, ax)
    points = polygon.contact_points(edge_tuple, placement)
    cone_edges = polygon.friction_edges(mu)[list(edge_tuple)]
    size = polygon.size
    cones = [
        _cone_patch(ax, points[i], cone_edges[i], 0.25 * size, OKABE_ITO[0], "friction cone" if i == 0 else None)
        for i in range(len(edge_tuple))
    ]
    marker_color = "black" if graspable else _NOT_GRASPABLE
    contacts = ax.scatter(
        points[:, 0],
        points[:, 1],
        s=60,
        color=marker_color,
        marker="o" if graspable else "X",
        zorder=7,
        label="finger contacts",
    )
    for i, point in enumerate(points):
        ax.annotate(f"finger {i}", point, textcoords="offset points", xytext=(6, 6), fontsize=8)

    force_sets: list[NDArray[np.float64]] = []
    labels: list[str] = []
    if isinstance(forces, str):
        if forces != "cone":
            raise InvalidInput(f"forces must be None, 'cone' or an (n, 2) array, got {forces!r}")
        force_sets = [column.reshape(-1, 2) for column in cone.T]
        labels = [f"cone generator {k + 1}" for k in range(len(force_sets))]
    elif forces is None:
        try:
            force_sets = [min_norm_forces(polygon, edge_tuple, placement, mu, wrench=wrench, min_normal=min_normal)]
            labels = ["minimum-norm forces"]
        except NotGraspable:
            force_sets = []
    else:
        given = np.asarray(forces, dtype=float)
        if given.shape != (len(edge_tuple), 2):
            raise InvalidInput(f"forces must have shape ({len(edge_tuple)}, 2), got {given.shape}")
        force_sets, labels = [given], ["forces"]
    largest = max((float(np.linalg.norm(f, axis=1).max()) for f in force_sets), default=1.0) or 1.0
    force_scale = 0.35 * size / largest
    arrows = []
    for k, (force, label) in enumerate(zip(force_sets, labels, strict=True)):
        color = OKABE_ITO[(k + 3) % len(OKABE_ITO)]
        arrows.append(
            ax.quiver(
                points[:, 0],
                points[:, 1],
                force[:, 0],
                force[:, 1],
                angles="xy",
                scale_units="xy",
                scale=1 / force_scale,
                color=color,
                width=0.006,
                zorder=8,
                label=label,
            )
        )
    where = ", ".join(f"{v:.3g}" for v in placement)
    if graspable:
        ax.set_title(f"Grasp on edges {', '.join(map(str, edge_tuple))} at l = ({where})")
    else:
        ax.set_title(f"NOT graspable: edges {', '.join(map(str, edge_tuple))} at l = ({where})", color=_NOT_GRASPABLE)
        ax.text(
            0.5,
            0.5,
            "not graspable",
            transform=ax.transAxes,
            ha="center",
            va="center",
            fontsize=20,
            color=_NOT_GRASPABLE,
            alpha=0.6,
            zorder=9,
        )
    _pad(ax, np.vstack([polygon.vertices, points]), 0.3 * size)
    ax.legend(loc="best", fontsize=8)
    return {
        "ax": ax,
        "object": drawn,
        "contacts": contacts,
        "cones": cones,
        "arrows": arrows,
        "forces": force_sets,
        "force_scale": force_scale,
        "graspable": graspable,
    }


# ------------------------------------------------------------------------------ force map
def plot_force_map(
    polygon: Polygon,
    candidate: Candidate,
    mu: float,
    ax: Any = None,
    *,
    wrench: ArrayLike = (0.0, 0.0, 0.0),
    min_normal: float = 1.0,
    resolution: int = 40,
) -> dict[str, Any]:
    """Heat map of the minimum-norm grip over a 2-finger region.

    Each cell shows ``|F| = sqrt(sum_i |f_i|^2)`` of :func:`graspregion.min_norm_forces_batch` at the
    cell's centre, with ``wrench`` and ``min_normal``; cells where no such forces exist are left
    blank. Without a wrench only placements in the region can hold; with one (gravity, say),
    placements outside it may too.

    Returns
    -------
    ``{"ax", "mesh", "colorbar", "values", "l0", "l1"}``: ``values[j, i]`` is the magnitude at
    ``(l0[i], l1[j])`` (NaN where not held).
    """
    region = candidate.region
    if region.fingers != 2:
        raise InvalidInput(f"plot_force_map draws 2-finger regions, not {region.fingers}")
    if isinstance(resolution, bool) or not isinstance(resolution, int) or not 2 <= resolution <= 1000:
        raise InvalidInput(f"resolution must be an integer from 2 to 1000, got {resolution!r}")
    ax = _axes(ax)
    L = region.lengths
    l0 = (np.arange(resolution) + 0.5) / resolution * L[0]
    l1 = (np.arange(resolution) + 0.5) / resolution * L[1]
    grid = np.stack(np.meshgrid(l0, l1), axis=-1)
    values = np.full((resolution, resolution), np.nan)
    loaded = np.any(np.asarray(wrench, dtype=float) != 0)
    candidates = (
        np.ones((resolution, resolution), bool)
        if loaded
        else np.asarray(region.contains(grid.reshape(-1, 2))).reshape(resolution, resolution)
    )
    cells = np.nonzero(candidates)
    if cells[0].size:
        batch = min_norm_forces_batch(polygon, candidate.edges, grid[cells], mu, wrench=wrench, min_normal=min_normal)
        values[cells] = np.where(batch.held, np.linalg.norm(batch.forces.reshape(len(batch.held), -1), axis=1), np.nan)
    edges_x = np.linspace(0, L[0], resolution + 1)
    edges_y = np.linspace(0, L[1], resolution + 1)
    mesh = ax.pcolormesh(edges_x, edges_y, np.ma.masked_invalid(values), cmap="viridis", shading="flat")
    colorbar = _colorbar(ax, mesh, "minimum-norm |F| (force units)")
    for piece in region.pieces:
        if len(piece.vertices) >= 3:
            ax.add_patch(
                PolygonPatch(_ordered_polygon(piece.vertices), closed=True, fill=False, edgecolor="white", lw=0.8)
            )
    ax.add_patch(Rectangle((0, 0), L[0], L[1], fill=False, edgecolor="black", lw=1.2))
    ax.set_xlim(0, L[0])
    ax.set_ylim(0, L[1])
    ax.set_aspect("equal")
    ax.set_xlabel(_label(candidate.edges, 0))
    ax.set_ylabel(_label(candidate.edges, 1))
    load = f", wrench ({', '.join(f'{v:g}' for v in np.asarray(wrench, dtype=float))})" if loaded else ""
    ax.set_title(f"Least grip, edges {candidate.edges[0]}, {candidate.edges[1]}{load}")
    return {"ax": ax, "mesh": mesh, "colorbar": colorbar, "values": values, "l0": l0, "l1": l1}


# ------------------------------------------------------------------------------ whole analysis
def plot_analysis(analysis: Analysis, *, max_candidates: int = 12) -> dict[str, Any]:
    """A figure of the object and each candidate's region, in a grid.

    Regions are drawn in finger-position space for 2 and 3 fingers (:func:`plot_region`) and on
    the object for more (:func:`plot_on_object`). At most ``max_candidates`` candidates are drawn,
    in order.

    Returns
    -------
    ``{"figure", "axes", "panels"}``: ``panels`` holds what each panel's function returned, the
    object first.
    """
    shown = analysis.candidates[:max_candidates]
    panels_count = 1 + len(shown)
    columns = min(3, panels_count)
    rows = -(-panels_count // columns)
    figure = plt.figure(figsize=(5.2 * columns, 4.4 * rows), layout="constrained")
    axes = [figure.add_subplot(rows, columns, 1)]
    panels = [plot_polygon(analysis.polygon, axes[0], mu=analysis.mu)]
    for k, candidate in enumerate(shown, start=2):
        if analysis.fingers == 3:
            ax = figure.add_subplot(rows, columns, k, projection="3d")
            panels.append(plot_region(candidate.region, ax))
        else:
            ax = figure.add_subplot(rows, columns, k)
            if analysis.fingers == 2:
                panels.append(plot_region(candidate.region, ax))
            else:
                panels.append(plot_on_object(analysis.polygon, candidate, ax))
        axes.append(ax)
    more = len(analysis.candidates) - len(shown)
    suffix = f" (first {len(shown)} of {len(analysis.candidates)} candidates)" if more else ""
    count = len(analysis.candidates)
    heading = f"{analysis.fingers} fingers, $\\mu$ = {analysis.mu:g}: {count} candidate{'s' if count != 1 else ''}"
    figure.suptitle(heading + suffix)
    return {"figure": figure, "axes": axes, "panels": panels}


# ------------------------------------------------------------------------------ beyond the paper
def _colorbar(ax: Any, mesh: Any, label: str) -> Any:
    """A colour bar as tall as an equal-aspect map, not as tall as its figure cell."""
    from mpl_toolkits.axes_grid1 import make_axes_locatable

    bar_ax = make_axes_locatable(ax).append_axes("right", size="4%", pad=0.08)
    return ax.figure.colorbar(mesh, cax=bar_ax, label=label)


def quality_map(
    polygon: Polygon,
    candidate: Candidate,
    mu: float | None = None,
    ax: Any = None,
    *,
    measure: str = "epsilon-l1",
    slice_at: tuple[int, float] | None = None,
    resolution: int = 40,
    wrench: ArrayLike = (0.0, 0.0, 0.0),
    min_normal: float = 1.0,
) -> dict[str, Any]:
    """Heat map of a grasp quality over a 2-finger region, or over a slice of a 3-finger one.

    Parameters
    ----------
    polygon, candidate
        The object and the edge combination.
    mu
        Friction coefficient; default the candidate's.
    measure
        ``"epsilon-l1"``, ``"epsilon-linf"`` or ``"min-force"`` (:func:`graspregion.grasp_quality`).
    slice_at
        For 3 fingers: ``(finger, position)`` held fixed; default the first finger at the middle of
        its edge.
    resolution
        Cells per axis.
    wrench, min_normal
        For ``"min-force"``.

    Returns
    -------
    ``{"ax", "mesh", "colorbar", "values", "axes", "fixed"}``: ``values[j, i]`` is the measure at
    ``(axes[0][i], axes[1][j])`` (NaN where it is 0 or infinite, i.e. no force closure or no holding
    forces); ``fixed`` the ``(finger, position)`` of a slice, or None.
    """
    from .quality import grasp_quality

    region = candidate.region
    friction = candidate.mu if mu is None else mu
    if region.fingers not in (2, 3):
        raise InvalidInput(f"quality_map draws 2 fingers or a slice of 3, not {region.fingers}")
    if isinstance(resolution, bool) or not isinstance(resolution, int) or not 2 <= resolution <= 1000:
        raise InvalidInput(f"resolution must be an integer from 2 to 1000, got {resolution!r}")
    L = region.lengths
    fixed = None
    free = [0, 1]
    if region.fingers == 3:
        finger, position = slice_at if slice_at is not None else (0, float(L[0]) / 2)
        if finger not in (0, 1, 2) or not 0 <= position <= L[finger]:
            raise InvalidInput(f"slice_at must be (finger 0-2, position on its edge), got {slice_at!r}")
        fixed = (int(finger), float(position))
        free = [i for i in range(3) if i != finger]
    ax = _axes(ax)
    axes = [(np.arange(resolution) + 0.5) / resolution * L[i] for i in free]
    grid = np.stack(np.meshgrid(*axes), axis=-1).reshape(-1, 2)
    placements = np.zeros((len(grid), region.fingers))
    placements[:, free] = grid
    if fixed is not None:
        placements[:, fixed[0]] = fixed[1]
    values = grasp_quality(
        polygon, candidate.edges, placements, friction, measure=measure, wrench=wrench, min_normal=min_normal
    )
    values = values.reshape(resolution, resolution)
    shown = np.where(np.isfinite(values) & (values > 0), values, np.nan)
    mesh = ax.pcolormesh(
        np.linspace(0, L[free[0]], resolution + 1),
        np.linspace(0, L[free[1]], resolution + 1),
        np.ma.masked_invalid(shown),
        cmap="viridis" if measure != "min-force" else "viridis_r",
        shading="flat",
    )
    unit = "force units" if measure == "min-force" else "wrench units"
    colorbar = _colorbar(ax, mesh, f"{measure} ({unit})")
    inside = np.asarray(region.contains(placements)).reshape(resolution, resolution).astype(float)
    ax.contour(axes[0], axes[1], inside, levels=[0.5], colors="white", linewidths=1.0)
    ax.add_patch(Rectangle((0, 0), L[free[0]], L[free[1]], fill=False, edgecolor="black", lw=1.2))
    ax.set_xlim(0, L[free[0]])
    ax.set_ylim(0, L[free[1]])
    ax.set_aspect("equal")
    ax.set_xlabel(_label(candidate.edges, free[0]))
    ax.set_ylabel(_label(candidate.edges, free[1]))
    where = "" if fixed is None else f", $l_{{{candidate.edges[fixed[0]]}}}$ = {fixed[1]:.3g}"
    ax.set_title(f"{measure}, edges {', '.join(map(str, candidate.edges))}{where} (white: region boundary)")
    return {"ax": ax, "mesh": mesh, "colorbar": colorbar, "values": values, "axes": axes, "fixed": fixed}


def plot_box(region: Region, box: Any, ax: Any = None) -> dict[str, Any]:
    """Draw an independent box (:meth:`Candidate.independent_regions`) over its region.

    The region is drawn by :func:`plot_region` (2 or 3 fingers), then the box: a rectangle, or the
    12 edges of a cuboid.

    Returns
    -------
    What :func:`plot_region` returned, plus ``"box"``: the patch (2 fingers) or the edge lines.
    """
    drawn = plot_region(region, ax)
    ax = drawn["ax"]
    low, high = np.asarray(box.lower), np.asarray(box.upper)
    label = f"independent box ({box.objective}{', force closure' if box.closure else ''})"
    if region.fingers == 2:
        patch = Rectangle(tuple(low), *(high - low), fill=False, edgecolor=OKABE_ITO[4], lw=2.5, zorder=6, label=label)
        ax.add_patch(patch)
        drawn["box"] = patch
    else:
        corners = np.array([[x, y, z] for x in (low[0], high[0]) for y in (low[1], high[1]) for z in (low[2], high[2])])
        lines: list[Any] = []
        for i, p in enumerate(corners):
            for q in corners[i + 1 :]:
                if np.sum(~np.isclose(p, q)) == 1:
                    (line,) = ax.plot(
                        *np.array([p, q]).T, color=OKABE_ITO[4], lw=2.0, label=label if not lines else None
                    )
                    lines.append(line)
        drawn["box"] = lines
    ax.legend(loc="best", fontsize=7)
    return drawn


def plot_box_on_object(polygon: Polygon, box: Any, ax: Any = None) -> dict[str, Any]:
    """Draw an independent box as one interval per finger on the object.

    Returns
    -------
    ``{"ax", "object", "segments"}``: ``segments[i]`` is finger ``i``'s interval line.
    """
    ax = _axes(ax)
    drawn = plot_polygon(polygon, ax)
    segments = []
    for i, edge in enumerate(box.edges):
        ends = polygon.contact_points((edge, edge), [box.lower[i], box.upper[i]])
        (line,) = ax.plot(
            ends[:, 0],
            ends[:, 1],
            color=OKABE_ITO[i % len(OKABE_ITO)],
            lw=7,
            solid_capstyle="butt",
            zorder=5,
            label=f"finger {i} anywhere in [{box.lower[i]:.3g}, {box.upper[i]:.3g}] on edge {edge}",
        )
        segments.append(line)
    kind = "force closure" if box.closure else "equilibrium"
    ax.set_title(f"Independent contact regions ({kind})")
    ax.legend(loc="best", fontsize=7)
    return {"ax": ax, "object": drawn, "segments": segments}
