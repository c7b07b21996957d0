"""Old names and keywords that keep working for one release, with a deprecation warning."""

from __future__ import annotations

import functools
import importlib
import os
import sys
import warnings
from collections.abc import Callable, Mapping
from typing import Any, TypeVar

from .exceptions import GraspRegionDeprecationWarning, InvalidInput

F = TypeVar("F", bound=Callable[..., Any])

#: A renamed keyword maps to its new name, or to a function turning the old value into new keywords.
Rename = str | Callable[[Any], Mapping[str, Any]]


_PACKAGE = os.path.dirname(os.path.abspath(__file__))


def warn_deprecated(message: str, *, stacklevel: int | None = None) -> None:
    """Warn with :class:`GraspRegionDeprecationWarning`, attributed to the first caller outside graspregion.

    Python's default filters show a DeprecationWarning only when it is attributed to the code that
    triggered it (``__main__`` or a test), so the warning must skip every graspregion frame.
    """
    warnings.warn(
        message, GraspRegionDeprecationWarning, stacklevel=external_stacklevel() if stacklevel is None else stacklevel
    )


def external_stacklevel() -> int:
    """The ``stacklevel`` with which the caller's ``warnings.warn`` points at the first frame outside graspregion."""
    level = 2
    frame: Any = sys._getframe(2)  # the caller of the function that warns: stacklevel 2
    # functools' frames (cached_property, wraps) between graspregion frames are skipped too.
    while frame is not None and (
        os.path.abspath(frame.f_code.co_filename).startswith(_PACKAGE + os.sep)
        or frame.f_globals.get("__name__") == "functools"
    ):
        level += 1
        frame = frame.f_back
    return level


def renamed_keywords(**renames: Rename) -> Callable[[F], F]:
    """Accept old keyword names, warn, and pass their values under the new names."""

    def decorate(function: F) -> F:
        @functools.wraps(function)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            for old, new in renames.items():
                if old not in kwargs:
                    continue
                value = kwargs.pop(old)
                replacement = {new: value} if isinstance(new, str) else dict(new(value))
                clash = sorted(set(replacement) & set(kwargs))
                if clash:
                    raise InvalidInput(f"{_called(function)}() got both {old}= (deprecated) and {clash[0]}=")
                names = ", ".join(f"{name}=" for name in replacement)
                warn_deprecated(f"{_called(function)}({old}=...) is deprecated; use {names}")
                kwargs.update(replacement)
            return function(*args, **kwargs)

        return wrapper  # type: ignore[return-value]

    return decorate


def _called(function: Callable[..., Any]) -> str:
    """How a caller names ``function``: ``Region`` for ``Region.__init__``, ``Region.contains`` for a method."""
    qualified = function.__qualname__
    return qualified[: -len(".__init__")] if qualified.endswith(".__init__") else qualified


def moved_names(module: str, moves: Mapping[str, str]) -> Callable[[str], Any]:
    """A module ``__getattr__`` serving names that moved: ``{"old": "new.module:new_name"}``."""

    def __getattr__(name: str) -> Any:
        if name not in moves:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        target_module, _, target_name = moves[name].partition(":")
        where = f"{target_module}.{target_name}" if target_name != name else target_module
        warn_deprecated(f"{module}.{name} is deprecated; use {where}")
        return getattr(importlib.import_module(target_module), target_name)

    return __getattr__


def dropped_polygon_argument(*, with_mu: bool) -> Callable[[F], F]:
    """Accept the old ``f(polygon, candidate[, mu], ...)`` form of ``f(candidate, ...)``, with a warning.

    The candidate knows its polygon and mu; the old arguments must agree with it.
    """

    def decorate(function: F) -> F:
        @functools.wraps(function)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            from .polygon import Polygon

            if not args or not isinstance(args[0], Polygon):
                return function(*args, **kwargs)
            polygon, rest = args[0], list(args[1:])
            candidate = rest.pop(0) if rest else kwargs.pop("candidate", None)
            mu = (rest.pop(0) if rest else kwargs.pop("mu", None)) if with_mu else None
            old = "polygon, candidate, mu" if with_mu else "polygon, candidate"
            warn_deprecated(f"{function.__name__}({old}, ...) is deprecated; use {function.__name__}(candidate, ...)")
            if getattr(candidate, "polygon", None) is not polygon:
                raise InvalidInput("polygon must be the candidate's polygon")
            if mu is not None and float(mu) != candidate.mu:
                raise InvalidInput(f"mu = {mu:g} differs from the candidate's mu = {candidate.mu:g}")
            return function(candidate, *rest, **kwargs)

        return wrapper  # type: ignore[return-value]

    return decorate
