"""Exceptions and warnings raised by graspregion.

Every error the package raises on purpose derives from :class:`GraspRegionError`, so a caller
can catch them all at once, or one kind at a time. The hierarchy has the shape ``except``
clauses need:

- bad input is a :class:`ValueError` (:class:`InvalidInput` and its subclasses
  :class:`InvalidPolygon` and :class:`RequestTooLarge`);
- a request that is valid but has no answer is :class:`NotGraspable`;
- a failure of a numerical backend is :class:`SolverError`, a :class:`RuntimeError`, never a
  ``ValueError``: nothing was wrong with the input.
"""

from __future__ import annotations

__all__ = [
    "GraspRegionDeprecationWarning",
    "GraspRegionError",
    "InvalidInput",
    "InvalidPolygon",
    "NotGraspable",
    "RequestTooLarge",
    "SolverError",
    "SolverFallbackWarning",
    "WriteError",
]


class GraspRegionError(Exception):
    """Base class of every error graspregion raises on purpose."""


class InvalidInput(GraspRegionError, ValueError):
    """An argument is malformed or out of range (finger count, mu, edges, placement, solver)."""


class RequestTooLarge(InvalidInput):
    """The request is too large to compute in reasonable time and memory (refused up front)."""


class InvalidPolygon(InvalidInput):
    """The vertices do not describe a simple polygon with positive area."""


class NotGraspable(GraspRegionError):
    """No finger forces (or no placement) satisfy the requested conditions."""


class SolverError(GraspRegionError, RuntimeError):
    """A numerical backend failed on a problem that is well posed.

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
        self.detail = detail
        message = f"solver {solver!r} failed with status {status!r}"
        if detail:
            message += f": {detail}"
        super().__init__(message)

    def __reduce__(self) -> tuple[type[SolverError], tuple[str, str, str]]:
        return (type(self), (self.solver, self.status, self.detail))


class WriteError(GraspRegionError, OSError):
    """Writing an output failed on the way (no space left on the device, an I/O error).

    Not bad input: the destination was valid. Nothing partial is left behind.
    """


class SolverFallbackWarning(UserWarning):
    """A backend failed and another one answered instead (the caller had not pinned a solver)."""


class GraspRegionDeprecationWarning(DeprecationWarning):
    """A name or keyword that still works for this release but will be removed."""
