"""Maps over finger-position space: the least grip force, and grasp quality."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.patches import Polygon as PolygonPatch
from matplotlib.patches import Rectangle
from numpy.typing import ArrayLike

from .._deprecation import dropped_polygon_argument, warn_deprecated
from ..exceptions import InvalidInput
from ._style import add_colorbar, axes, check_resolution, finger_label

__all__ = ["plot_force_map", "plot_quality_map"]


@dropped_polygon_argument(with_mu=True)
def plot_force_map(
    candidate: Any,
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

    Parameters
    ----------
    candidate
        A 2-finger :class:`graspregion.Candidate` (it knows its polygon and mu).
    ax
        2-D axes; default the current axes (new ones if they are 3-D).
    wrench, min_normal
        As for :func:`graspregion.min_norm_forces`.
    resolution
        Cells per axis, 2 to 1000.

    Returns
    -------
    ``{"ax", "mesh", "colorbar", "values", "l0", "l1"}``: ``values[j, i]`` is the magnitude at
    ``(l0[i], l1[j])`` (NaN where not held).
    """
    import graspregion as gr

    region = candidate.region
    if region.fingers != 2:
        raise InvalidInput(f"plot_force_map draws 2-finger regions, not {region.fingers}")
    resolution = check_resolution(resolution)
    ax = axes(ax, what="plot_force_map")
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
        batch = gr.min_norm_forces_batch(
            candidate.polygon, candidate.edges, grid[cells], candidate.mu, wrench=wrench, min_normal=min_normal
        )
        values[cells] = np.where(batch.held, np.linalg.norm(batch.forces.reshape(len(batch.held), -1), axis=1), np.nan)
    edges_x = np.linspace(0, L[0], resolution + 1)
    edges_y = np.linspace(0, L[1], resolution + 1)
    mesh = ax.pcolormesh(edges_x, edges_y, np.ma.masked_invalid(values), cmap="viridis", shading="flat")
    colorbar = add_colorbar(ax, mesh, "minimum-norm |F| (force units)")
    for piece in region.pieces:
        if piece.dim == 2:
            ax.add_patch(PolygonPatch(piece.outline(), closed=True, fill=False, edgecolor="white", lw=0.8))
    ax.add_patch(Rectangle((0, 0), L[0], L[1], fill=False, edgecolor="black", lw=1.2))
    ax.set_xlim(0, L[0])
    ax.set_ylim(0, L[1])
    ax.set_aspect("equal")
    ax.set_xlabel(finger_label(candidate.edges, 0))
    ax.set_ylabel(finger_label(candidate.edges, 1))
    load = f", wrench ({', '.join(f'{v:g}' for v in np.asarray(wrench, dtype=float))})" if loaded else ""
    ax.set_title(f"Least grip, edges {candidate.edges[0]}, {candidate.edges[1]}{load}")
    return {"ax": ax, "mesh": mesh, "colorbar": colorbar, "values": values, "l0": l0, "l1": l1}


def plot_quality_map(
    candidate: Any,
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
    candidate
        The edge combination (:class:`graspregion.Candidate`, 2 or 3 fingers).
    ax
        2-D axes; default the current axes (new ones if they are 3-D).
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
    import graspregion as gr

    region = candidate.region
    if region.fingers not in (2, 3):
        raise InvalidInput(f"plot_quality_map draws 2 fingers or a slice of 3, not {region.fingers}")
    resolution = check_resolution(resolution)
    L = region.lengths
    fixed = None
    free = [0, 1]
    if region.fingers == 3:
        finger, position = slice_at if slice_at is not None else (0, float(L[0]) / 2)
        if finger not in (0, 1, 2) or not 0 <= position <= L[finger]:
            raise InvalidInput(f"slice_at must be (finger 0-2, position on its edge), got {slice_at!r}")
        fixed = (int(finger), float(position))
        free = [i for i in range(3) if i != finger]
    ax = axes(ax, what="plot_quality_map")
    grid_axes = [(np.arange(resolution) + 0.5) / resolution * L[i] for i in free]
    grid = np.stack(np.meshgrid(*grid_axes), axis=-1).reshape(-1, 2)
    placements = np.zeros((len(grid), region.fingers))
    placements[:, free] = grid
    if fixed is not None:
        placements[:, fixed[0]] = fixed[1]
    values = gr.grasp_quality(
        candidate.polygon,
        candidate.edges,
        placements,
        candidate.mu,
        measure=measure,
        wrench=wrench,
        min_normal=min_normal,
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
    colorbar = add_colorbar(ax, mesh, f"{measure} ({unit})")
    inside = np.asarray(region.contains(placements)).reshape(resolution, resolution).astype(float)
    ax.contour(grid_axes[0], grid_axes[1], inside, levels=[0.5], colors="white", linewidths=1.0)
    ax.add_patch(Rectangle((0, 0), L[free[0]], L[free[1]], fill=False, edgecolor="black", lw=1.2))
    ax.set_xlim(0, L[free[0]])
    ax.set_ylim(0, L[free[1]])
    ax.set_aspect("equal")
    ax.set_xlabel(finger_label(candidate.edges, free[0]))
    ax.set_ylabel(finger_label(candidate.edges, free[1]))
    where = "" if fixed is None else f", $l_{{{candidate.edges[fixed[0]]}}}$ = {fixed[1]:.3g}"
    ax.set_title(f"{measure}, edges {', '.join(map(str, candidate.edges))}{where} (white: region boundary)")
    return {"ax": ax, "mesh": mesh, "colorbar": colorbar, "values": values, "axes": grid_axes, "fixed": fixed}


def quality_map(
    polygon: Any, candidate: Any, mu: float | None = None, ax: Any = None, **options: Any
) -> dict[str, Any]:
    """Deprecated: :func:`plot_quality_map` (``plot_quality_map(candidate, ax, ...)``)."""
    warn_deprecated("graspregion.plot.quality_map is deprecated; use plot_quality_map(candidate, ax, ...)")
    if polygon is not candidate.polygon:
        raise InvalidInput("polygon must be the candidate's polygon")
    if mu is not None and float(mu) != candidate.mu:
        raise InvalidInput(f"mu = {mu:g} differs from the candidate's mu = {candidate.mu:g}")
    return plot_quality_map(candidate, ax, **options)
