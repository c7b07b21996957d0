"""What every figure shares: colours, axes of the right kind, labels, colour bars."""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon as PolygonPatch
from numpy.typing import NDArray

from ..exceptions import InvalidInput

#: Okabe-Ito colours, without black: orange, sky blue, bluish green, blue, vermillion, reddish
#: purple, yellow. Distinguishable with the common forms of colour blindness.
OKABE_ITO = ("#E69F00", "#56B4E9", "#009E73", "#0072B2", "#D55E00", "#CC79A7", "#F0E442")
OBJECT_FACE = "#DDDDDD"
REGION_FACE = "#56B4E9"
NOT_GRASPABLE = "#D55E00"


def is_3d(ax: Any) -> bool:
    """Whether ``ax`` are 3-D axes."""
    return getattr(ax, "name", "") == "3d"


def axes(ax: Any, *, three_d: bool = False, what: str = "this plot") -> Any:
    """The axes to draw on: ``ax`` checked, else the current axes when of the right kind, else new ones.

    A 2-D plot whose current axes are 3-D draws on new 2-D axes in a new figure, and the reverse;
    axes of the wrong kind passed explicitly are an :class:`InvalidInput`.
    """
    kind = "3-D" if three_d else "2-D"
    if ax is not None:
        if not hasattr(ax, "figure") or not hasattr(ax, "plot"):
            raise InvalidInput(f"ax must be matplotlib axes, got {type(ax).__name__}")
        if is_3d(ax) != three_d:
            hint = " (fig.add_subplot(projection='3d'))" if three_d else " (plt.subplots())"
            raise InvalidInput(f"{what} draws on {kind} axes, got {'3-D' if is_3d(ax) else '2-D'} axes{hint}")
        return ax
    projection = "3d" if three_d else None
    if plt.get_fignums():
        figure = plt.gcf()
        if not figure.axes:
            return figure.add_subplot(projection=projection)
        current = figure.gca()
        if is_3d(current) == three_d:
            return current
    size = (7, 6) if three_d else None
    return plt.figure(figsize=size).add_subplot(projection=projection)


def finger_label(edges: tuple[int, ...] | None, i: int) -> str:
    """Axis label of finger ``i``'s position, with its quantity and unit."""
    if edges is None:
        return f"$l_{{{i}}}$ (length units)"
    return f"$l_{{{edges[i]}}}$ on edge {edges[i]} (length units)"


def pad(ax: Any, points: NDArray[np.float64], margin: float) -> None:
    """Limits around ``points`` with a margin."""
    low, high = points.min(axis=0) - margin, points.max(axis=0) + margin
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])


def cone_patch(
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


def add_colorbar(ax: Any, mesh: Any, label: str) -> Any:
    """A colour bar as tall as an equal-aspect map, not as tall as its figure cell."""
    from mpl_toolkits.axes_grid1 import make_axes_locatable

    bar_ax = make_axes_locatable(ax).append_axes("right", size="4%", pad=0.08)
    return ax.figure.colorbar(mesh, cax=bar_ax, label=label)


def check_resolution(resolution: object) -> int:
    """A grid resolution: an integer from 2 to 1000."""
    if isinstance(resolution, bool) or not isinstance(resolution, int | np.integer) or not 2 <= resolution <= 1000:
        raise InvalidInput(f"resolution must be an integer from 2 to 1000, got {resolution!r}")
    return int(resolution)
