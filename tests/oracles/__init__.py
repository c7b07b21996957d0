"""Independent reference computations ("oracles") for testing ``graspregion``.

Everything here is derived from the raw vertex list with numpy / scipy / cvxpy only; this package
never imports ``graspregion`` (``tests/test_oracles.py`` checks it), and was written without
reading it. Each module holds one topic:

:mod:`oracles.polygons`
    The test polygons, as raw vertex lists.
:mod:`oracles.geometry`
    Edges, inward normals, contact points, friction-cone edges and torques (the conventions).
:mod:`oracles.equilibrium`
    The direct contact-force LP (is a placement graspable?) and screening by angular gaps.
:mod:`oracles.cones`
    Span vectors by brute force over supports, and their boundary hyperplanes.
:mod:`oracles.polytopes`
    Polytope vertices and volumes by an independent method; exact and Monte Carlo region volumes.
:mod:`oracles.forces`
    Force cones by brute force, minimum-norm forces by cvxpy, residuals of a force solution.
:mod:`oracles.closure`
    Force closure by a strict-positivity LP and by a convex hull; Nguyen's two-finger criterion.
:mod:`oracles.quality`
    Ferrari-Canny epsilons by facet enumeration, support functions and facet normals.
:mod:`oracles.exact`
    Region and polytope volumes in exact rational arithmetic (fractions), small cases only.
:mod:`oracles.grids`
    Brute force over grids: largest boxes of graspable placements, best grid placements.

Every public function and polygon is also available from the package itself
(``import oracles as o; o.direct_graspable(...)``); tolerances stay in their modules.
"""

from __future__ import annotations

from .closure import (
    closure_by_hull,
    closure_by_lp,
    default_center_rho,
    nguyen_two_finger_closure,
    primitive_wrenches_ref,
)
from .cones import (
    boundary_distance,
    brute_force_extreme_rays,
    brute_force_span_vectors,
    hyperplane_criterion,
    hyperplanes_from_span,
    oracle_hyperplanes,
)
from .equilibrium import (
    batched_min_residual,
    direct_graspable,
    direct_graspable_batch,
    direct_residual,
    direct_screen,
    in_box,
    origin_in_hull_of_directions,
)
from .exact import exact_polytope_volume, exact_region_volume
from .forces import equilibrium_residuals, gravity_wrench, in_cone, reference_force_cone, reference_min_norm_forces
from .geometry import (
    contact_points,
    contact_setup,
    cross2,
    edge_geometry,
    force_matrix_E1,
    moment_row,
    object_scale,
    polygon_centroid,
    signed_area,
)
from .grids import (
    grid_largest_box,
    grid_max_epsilon,
    grid_min_force,
    largest_grid_box,
    largest_grid_box_width,
    placement_grid,
)
from .polygons import CONVEX_PENTAGON, NONCONVEX_HEXAGON, PAPER_CW_VERTICES, PAPER_VERTICES, RECTANGLE
from .polytopes import (
    box_halfspaces,
    exact_volume_reference,
    monte_carlo_volume,
    polytope_vertices_reference,
    polytope_volume_reference,
)
from .quality import (
    epsilon_bruteforce,
    epsilon_by_directions,
    epsilon_linf_by_normals,
    epsilon_of_points,
    fibonacci_sphere,
    quality_points,
    support_min_of_points,
)

__all__ = [
    "exact_polytope_volume",
    "exact_region_volume",
    "CONVEX_PENTAGON",
    "NONCONVEX_HEXAGON",
    "PAPER_CW_VERTICES",
    "PAPER_VERTICES",
    "RECTANGLE",
    "batched_min_residual",
    "boundary_distance",
    "box_halfspaces",
    "brute_force_extreme_rays",
    "brute_force_span_vectors",
    "closure_by_hull",
    "closure_by_lp",
    "contact_points",
    "contact_setup",
    "cross2",
    "default_center_rho",
    "direct_graspable",
    "direct_graspable_batch",
    "direct_residual",
    "direct_screen",
    "edge_geometry",
    "epsilon_bruteforce",
    "epsilon_by_directions",
    "epsilon_linf_by_normals",
    "epsilon_of_points",
    "equilibrium_residuals",
    "exact_volume_reference",
    "fibonacci_sphere",
    "force_matrix_E1",
    "gravity_wrench",
    "grid_largest_box",
    "grid_max_epsilon",
    "grid_min_force",
    "hyperplane_criterion",
    "hyperplanes_from_span",
    "in_box",
    "in_cone",
    "largest_grid_box",
    "largest_grid_box_width",
    "moment_row",
    "monte_carlo_volume",
    "nguyen_two_finger_closure",
    "object_scale",
    "oracle_hyperplanes",
    "origin_in_hull_of_directions",
    "placement_grid",
    "polygon_centroid",
    "polytope_vertices_reference",
    "polytope_volume_reference",
    "primitive_wrenches_ref",
    "quality_points",
    "reference_force_cone",
    "reference_min_norm_forces",
    "signed_area",
    "support_min_of_points",
]
