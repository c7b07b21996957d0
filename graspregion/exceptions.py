"""Exceptions raised by graspregion.

Every error the package raises on purpose derives from :class:`GraspRegionError`, so a caller
can catch them all at once, or one kind at a time.
"""

from __future__ import annotations

__all__ = [
    "GraspRegionError",
    "InvalidInput",
    "InvalidPolygon",
    "NotGraspable",
    "RequestTooLarge",
    "SolverError",
    "SolverFallbackWarning",
]


class GraspRegionError(ValueError):
    """Base class of every error graspregion raises on purpose."""


class InvalidInput(GraspRegionError):
    """An argument is malformed or out of range (finger count, mu, edges, placement, solver)."""


class RequestTooLarge(InvalidInput):
    """The request is too large to compute in reasonable time and memory (refused up front)."""


class InvalidPolygon(InvalidInput):
    """The vertices do not describe a simple polygon with positive area."""


class NotGraspable(GraspRegionError):
    """No finger forces satisfy the requested conditions at this placement."""


class SolverFallbackWarning(UserWarning):
    """A backend failed and another one answered instead (the caller had not pinned a solver)."""


class SolverError(GraspRegionError):
    """A numerical backend failed.

    Attributes
    ----------
    solver
        Lower-case name of the backend that failed.
    status
        The backend's status, as a string.
    """

    def __init__(self, solver: str, status: str, detail: str = "") -> None:
        self.solver = solver
        self.status = status
        message = f"solver {solver!r} failed with status {status!r}"
        if detail:
            message += f": {detail}"
        super().__init__(message)
