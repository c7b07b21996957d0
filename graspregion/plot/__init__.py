"""Figures: the object, regions in finger-position space, graspable stretches, grasps, maps.

This package only draws; the maths modules never import it, and what it draws it either takes
as an argument or computes through graspregion's public API. It is split by what is drawn: on
the object (:mod:`~graspregion.plot.object`), in finger-position space
(:mod:`~graspregion.plot.space`) and maps over that space (:mod:`~graspregion.plot.maps`), with
the shared style in one place.

Conventions:

- Every function takes ``ax=None``: it draws on ``ax`` when given, else on the current axes when
  they are of the kind it needs (2-D, or 3-D for 3-finger regions), else on new axes in a new
  figure. Axes of the wrong kind passed explicitly are an :class:`~graspregion.InvalidInput`.
  ``plt.show()`` is never called, so figures work under any backend: the notebook's inline
  backend, and Agg in scripts and CI.
- Every function returns a ``dict`` of what it drew: ``"ax"`` is the axes, and the other keys
  name the matplotlib artists added (patches, lines, quivers, collections, colour bar) together
  with the numbers they show (for example the force vectors of :func:`plot_grasp` or the grid
  values of :func:`plot_force_map`), so that a caller or a test can check what was drawn.
- Colours are the Okabe-Ito palette (:data:`OKABE_ITO`), distinguishable with the common forms of
  colour blindness; anything drawn on the object has an equal aspect ratio; axes are labelled with
  their quantity and unit.
"""

from __future__ import annotations

from ._style import OKABE_ITO
from .maps import plot_force_map, plot_quality_map
from .maps import quality_map as quality_map  # deprecated: warns when called
from .object import plot_box_on_object, plot_grasp, plot_on_object, plot_polygon
from .space import plot_analysis, plot_box, plot_region

__all__ = [
    "OKABE_ITO",
    "plot_analysis",
    "plot_box",
    "plot_box_on_object",
    "plot_force_map",
    "plot_grasp",
    "plot_on_object",
    "plot_polygon",
    "plot_quality_map",
    "plot_region",
]
