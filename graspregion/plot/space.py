"""Figures in finger-position space: regions (the paper's Fig. 5, 7, 8), boxes, whole analyses."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon as PolygonPatch
from matplotlib.patches import Rectangle
from numpy.typing import NDArray

from ..exceptions import InvalidInput
from ..region import Region
from ..tolerances import LENGTH_RTOL
from ._style import OKABE_ITO, REGION_FACE, axes, finger_label

__all__ = ["plot_analysis", "plot_box", "plot_region"]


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
        Axes to draw on (2-D for 2 fingers, 3-D for 3); default the current axes when of that
        kind, else new ones.
    pieces
        Indices into ``region.pieces`` to draw; default all (their union is the region).

    Returns
    -------
    ``{"ax", "box", "hyperplanes", "pieces"}``. For 2 fingers ``"pieces"`` are polygon patches,
    one per piece, whose vertices are the piece's vertices; for 3 fingers they are
    ``Poly3DCollection`` objects, one per full-dimensional or planar piece, and ``"faces"`` lists
    each one's face vertex arrays (:meth:`Polytope.facet_vertices`, or :meth:`Polytope.outline`
    for a planar piece).

    Raises
    ------
    InvalidInput
        For more than 3 fingers (use :func:`plot_on_object`), or axes of the wrong kind.
    """
    chosen = list(region.pieces) if pieces is None else [region.pieces[k] for k in pieces]
    if region.fingers == 2:
        return _plot_region_2d(region, chosen, axes(ax, what="plot_region (2 fingers)"))
    if region.fingers == 3:
        return _plot_region_3d(region, chosen, axes(ax, three_d=True, what="plot_region (3 fingers)"))
    raise InvalidInput(f"plot_region draws 2 or 3 fingers, not {region.fingers}; use plot_on_object")


def _line_in_box(a: NDArray[np.float64], c: float, lengths: NDArray[np.float64]) -> NDArray[np.float64] | None:
    """The segment of ``a . l + c = 0`` inside the box ``0 <= l <= lengths``, or None."""
    points = []
    for axis in (0, 1):
        other = 1 - axis
        if abs(a[other]) <= LENGTH_RTOL * np.abs(a).max():
            continue
        for value in (0.0, lengths[axis]):
            solved = -(c + a[axis] * value) / a[other]
            if -LENGTH_RTOL * lengths[other] <= solved <= lengths[other] * (1 + LENGTH_RTOL):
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
        if piece.dim == 2:
            patch = PolygonPatch(
                piece.outline(),
                closed=True,
                facecolor=REGION_FACE,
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
    for j in range(region.moment_A.shape[1]):
        segment = _line_in_box(region.moment_A[:, j], float(region.moment_b[j]), lengths)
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
    ax.set_xlabel(finger_label(region.edges, 0))
    ax.set_ylabel(finger_label(region.edges, 1))
    edges = f"edges {region.edges[0]}, {region.edges[1]}" if region.edges else "2 fingers"
    ax.set_title(f"Graspable finger positions, {edges}: area {region.volume:.4g}")
    ax.legend(loc="best", fontsize=8)
    return {"ax": ax, "box": box, "hyperplanes": hyperplanes, "pieces": pieces}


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
        faces = [piece.outline()] if piece.dim == 2 else [f for f in piece.facet_vertices() if len(f) >= 3]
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


def plot_box(region: Region, box: Any, ax: Any = None) -> dict[str, Any]:
    """Draw an independent box (:meth:`Candidate.independent_box`) over its region.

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


def plot_analysis(
    analysis: Any, *, max_candidates: int = 12, order: Sequence[int] | None = None, ranking: str | None = None
) -> dict[str, Any]:
    """A figure of the object and each candidate's region, in a grid.

    Regions are drawn in finger-position space for 2 and 3 fingers (:func:`plot_region`) and on
    the object for more (:func:`plot_on_object`). At most ``max_candidates`` candidates are drawn:
    the first in candidate order, or those at the indices ``order`` (for instance the best, from
    ``analysis.table(...)``), described in the title as ``ranking`` (such as ``"by volume"``).

    Returns
    -------
    ``{"figure", "axes", "panels"}``: ``panels`` holds what each panel's function returned, the
    object first.
    """
    from .object import plot_on_object, plot_polygon

    if order is None:
        shown = analysis.candidates[:max_candidates]
    else:
        shown = [analysis.candidates[int(k)] for k in list(order)[:max_candidates]]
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
                panels.append(plot_on_object(candidate, ax))
        axes.append(ax)
    more = len(analysis.candidates) - len(shown)
    which = f"best {len(shown)} {ranking}" if ranking else f"first {len(shown)}"
    suffix = f" ({which} of {len(analysis.candidates)} candidates)" if more else ""
    count = len(analysis.candidates)
    heading = f"{analysis.fingers} fingers, $\\mu$ = {analysis.mu:g}: {count} candidate{'s' if count != 1 else ''}"
    figure.suptitle(heading + suffix)
    return {"figure": figure, "axes": axes, "panels": panels}
