"""graspregion: exact graspable finger position regions of planar polygons.

The method follows Sections 3-5 of the paper: screen edge combinations by force equilibrium
(:func:`screen`), find the span vectors of the force cone, turn each into a boundary hyperplane
in finger-position space, and take the region between pairs of hyperplanes within the edge box
(:func:`analyze`, :class:`Candidate`, :class:`Region`); then find the finger forces at a placement
(:func:`force_cone`, :func:`min_norm_forces`). One module per step: :mod:`~graspregion.polygon`
and :mod:`~graspregion.contact` (the object and its contacts), :mod:`~graspregion.screening`,
:mod:`~graspregion.cone`, :mod:`~graspregion.hyperplanes`, :mod:`~graspregion.region` and
:mod:`~graspregion.polytope`, :mod:`~graspregion.forces`; :mod:`~graspregion.analysis` runs them
as a pipeline.
"""

from __future__ import annotations

from .analysis import Analysis, Candidate, CandidateList, analyze
from .closure import primitive_wrenches
from .contact import PlanarContacts
from .exceptions import (
    GraspRegionDeprecationWarning,
    GraspRegionError,
    InvalidInput,
    InvalidPolygon,
    NotGraspable,
    RequestTooLarge,
    SolverError,
    SolverFallbackWarning,
    WriteError,
)
from .forces import (
    ForceBatch,
    ForceSolution,
    ForceSolver,
    force_cone,
    force_residuals,
    min_norm_forces,
    min_norm_forces_batch,
)
from .independent import IndependentBox
from .placement import OptimalPlacement, PlacementBatch, optimal_placement, optimal_placements
from .polygon import Polygon
from .polytope import Polytope, compute_polytope_vertices, polytope_from_halfspaces
from .quality import grasp_quality
from .region import Piece, Region
from .screening import screen
from .solvers import available_lp_solvers, available_qp_solvers, fallback_log

__version__ = "0.2.0"

__all__ = [
    "Analysis",
    "Candidate",
    "CandidateList",
    "ForceBatch",
    "ForceSolution",
    "ForceSolver",
    "GraspRegionDeprecationWarning",
    "GraspRegionError",
    "IndependentBox",
    "InvalidInput",
    "InvalidPolygon",
    "NotGraspable",
    "OptimalPlacement",
    "PlacementBatch",
    "Piece",
    "PlanarContacts",
    "Polygon",
    "Polytope",
    "Region",
    "RequestTooLarge",
    "SolverError",
    "SolverFallbackWarning",
    "WriteError",
    "analyze",
    "available_lp_solvers",
    "available_qp_solvers",
    "compute_polytope_vertices",
    "fallback_log",
    "force_cone",
    "force_residuals",
    "grasp_quality",
    "min_norm_forces",
    "min_norm_forces_batch",
    "optimal_placement",
    "optimal_placements",
    "polytope_from_halfspaces",
    "primitive_wrenches",
    "screen",
]
