"""Figures drawn on the object: the polygon, where fingers can be, one grasp, a box's intervals."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.patches import Polygon as PolygonPatch
from numpy.typing import ArrayLike, NDArray

from .._deprecation import dropped_polygon_argument
from ..exceptions import InvalidInput, NotGraspable
from ..polygon import Polygon
from ._style import NOT_GRASPABLE, OBJECT_FACE, OKABE_ITO, axes, cone_patch, pad

__all__ = ["plot_box_on_object", "plot_grasp", "plot_on_object", "plot_polygon"]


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
        2-D axes to draw on; default the current axes (new ones if they are 3-D).
    mu
        When given, also draw each edge's friction cone (edges ``e_i1``, ``e_i2``) at its midpoint.
    edge_labels
        True for the 0-based edge numbers, False for none, or one string per edge.

    Returns
    -------
    ``{"ax", "polygon", "labels", "normals", "cones"}``: the object patch, the label texts, the
    normals' quiver and the cone patches (empty without ``mu``).
    """
    ax = axes(ax, what="plot_polygon")
    patch = PolygonPatch(polygon.vertices, closed=True, facecolor=OBJECT_FACE, edgecolor="black", lw=1.5, zorder=1)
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
                cone_patch(ax, mid[i], edges[i], 0.3 * size, OKABE_ITO[0], label="friction cone" if i == 0 else None)
            )
    ax.set_aspect("equal")
    longest = max((len(t.get_text()) for t in labels), default=0)
    pad(ax, polygon.vertices, 0.18 * size + 0.04 * size * max(0, longest - 2))
    ax.set_xlabel("x (length units)")
    ax.set_ylabel("y (length units)")
    title = f"Object: {polygon.num_edges} edges" + (f", $\\mu$ = {mu:g}" if mu is not None else "")
    ax.set_title(title)
    if mu is not None:
        ax.legend(loc="best", fontsize=8)
    return {"ax": ax, "polygon": patch, "labels": labels, "normals": normals, "cones": cones}


@dropped_polygon_argument(with_mu=False)
def plot_on_object(candidate: Any, ax: Any = None, *, chords: int = 7) -> dict[str, Any]:
    """Highlight, on each edge of the combination, where its finger can be (the paper's Fig. 6).

    Finger ``i``'s stretch is the projection of the region on ``l_i``
    (:meth:`Region.finger_intervals`). For 2 fingers, up to ``chords`` representative placements
    (the pieces' vertices and centres) are drawn as chords between the two contacts.

    Parameters
    ----------
    candidate
        The edge combination (:class:`graspregion.Candidate`); its region is built if need be.
    ax
        2-D axes to draw on; default the current axes (new ones if they are 3-D).
    chords
        How many representative placements to draw for 2 fingers.

    Returns
    -------
    ``{"ax", "object", "stretches", "segments", "chords"}``: ``stretches[i]`` is finger ``i``'s
    list of ``(low, high)`` intervals, ``segments`` the drawn lines (one per interval, in the same
    order) and ``chords`` the chord lines.
    """
    ax = axes(ax, what="plot_on_object")
    polygon = candidate.polygon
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
            0.5, 0.02, "empty region: no placement balances", transform=ax.transAxes, ha="center", color=NOT_GRASPABLE
        )
    edges = ", ".join(map(str, candidate.edges))
    ax.set_title(f"Where fingers can be on edges {edges} ($\\mu$ = {candidate.mu:g})")
    ax.legend(loc="best", fontsize=8)
    return {"ax": ax, "object": drawn, "stretches": stretches, "segments": segments, "chords": chord_lines}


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
    import graspregion as gr

    ax = axes(ax, what="plot_grasp")
    edge_tuple = tuple(int(e) for e in edges)
    placement = np.asarray(l, dtype=float)
    cone = gr.force_cone(polygon, edge_tuple, placement, mu)
    graspable = cone.shape[1] > 0
    drawn = plot_polygon(polygon, ax)
    points = polygon.contact_points(edge_tuple, placement)
    cone_edges = polygon.contacts(edge_tuple, mu).cone_edges
    size = polygon.size
    cones = [
        cone_patch(ax, points[i], cone_edges[i], 0.25 * size, OKABE_ITO[0], "friction cone" if i == 0 else None)
        for i in range(len(edge_tuple))
    ]
    marker_color = "black" if graspable else NOT_GRASPABLE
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
            force_sets = [gr.min_norm_forces(polygon, edge_tuple, placement, mu, wrench=wrench, min_normal=min_normal)]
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
        ax.set_title(f"NOT graspable: edges {', '.join(map(str, edge_tuple))} at l = ({where})", color=NOT_GRASPABLE)
        ax.text(
            0.5,
            0.5,
            "not graspable",
            transform=ax.transAxes,
            ha="center",
            va="center",
            fontsize=20,
            color=NOT_GRASPABLE,
            alpha=0.6,
            zorder=9,
        )
    pad(ax, np.vstack([polygon.vertices, points]), 0.3 * size)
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


def plot_box_on_object(polygon: Polygon, box: Any, ax: Any = None) -> dict[str, Any]:
    """Draw an independent box as one interval per finger on the object.

    Returns
    -------
    ``{"ax", "object", "segments"}``: ``segments[i]`` is finger ``i``'s interval line.
    """
    ax = axes(ax, what="plot_box_on_object")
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
