"""graspregion: exact graspable finger position regions of planar polygons.

The method follows Section 3-5 of the paper (see the README): screen edge combinations by force
equilibrium (:func:`screen`), find the span vectors of the force cone, turn each into a boundary
hyperplane in finger-position space, and take the region between pairs of hyperplanes within the
edge box (:func:`analyze`, :class:`Region`); then find the finger forces at a placement
(:func:`force_cone`, :func:`min_norm_forces`).
"""

from __future__ import annotations

from .closure import primitive_wrenches
from .exceptions import (
    GraspRegionError,
    InvalidInput,
    InvalidPolygon,
    NotGraspable,
    RequestTooLarge,
    SolverError,
    SolverFallbackWarning,
)
from .forces import ForceBatch, force_cone, force_residuals, min_norm_forces, min_norm_forces_batch
from .independent import IndependentBox
from .placement import OptimalPlacement, optimal_placement
from .polygon import Polygon
from .polytope import Polytope
from .quality import grasp_quality
from .region import Analysis, Candidate, Piece, Region, analyze
from .screening import screen
from .solvers import available_lp_solvers, available_qp_solvers

__version__ = "0.1.0"

__all__ = [
    "Analysis",
    "Candidate",
    "ForceBatch",
    "GraspRegionError",
    "IndependentBox",
    "InvalidInput",
    "InvalidPolygon",
    "NotGraspable",
    "OptimalPlacement",
    "Piece",
    "Polygon",
    "Polytope",
    "Region",
    "RequestTooLarge",
    "SolverError",
    "SolverFallbackWarning",
    "analyze",
    "available_lp_solvers",
    "available_qp_solvers",
    "force_cone",
    "force_residuals",
    "grasp_quality",
    "min_norm_forces",
    "min_norm_forces_batch",
    "optimal_placement",
    "primitive_wrenches",
    "screen",
]
