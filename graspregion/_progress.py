"""Progress bars for the command line: tqdm on stderr when it is a terminal, silent otherwise.

The library reports progress through callbacks ``progress(done, total)``; this module turns
such a callback into a bar. tqdm is used because it handles terminal widths, rates and
redrawing well and is small; it is only imported when a bar is shown.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, TextIO

__all__ = ["ProgressCallback", "shows_progress", "terminal_progress"]

#: ``progress(done, total)``: ``done`` of ``total`` units finished so far.
ProgressCallback = Callable[[int, int], None]


def shows_progress(*, quiet: bool = False, stream: TextIO | None = None) -> bool:
    """Whether a bar would be drawn: not ``quiet``, and the stream (stderr) is a terminal."""
    stream = sys.stderr if stream is None else stream
    if quiet:
        return False
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # a closed or replaced stream
        return False


@contextmanager
def terminal_progress(
    description: str, *, unit: str = "it", quiet: bool = False, stream: TextIO | None = None, **extra: Any
) -> Iterator[ProgressCallback | None]:
    """A ``progress(done, total)`` callback drawing a bar, or ``None`` when nothing is shown.

    ``None`` lets the library skip its progress bookkeeping in pipes and under ``--quiet``.
    The bar is closed (and its line ended) when the ``with`` block ends, however it ends.
    """
    stream = sys.stderr if stream is None else stream
    if not shows_progress(quiet=quiet, stream=stream):
        yield None
        return
    from tqdm import tqdm

    # A terminal that reports no size (a bare pseudo-terminal) gets 80 x 24, not a hidden bar.
    try:
        size = os.get_terminal_size(stream.fileno())
    except (AttributeError, OSError, ValueError):
        size = os.terminal_size((0, 0))
    sizing: dict[str, Any] = (
        {"dynamic_ncols": True} if size.columns > 0 and size.lines > 0 else {"ncols": 80, "nrows": 24}
    )
    bar = tqdm(total=0, desc=description, unit=unit, file=stream, leave=False, **sizing, **extra)

    def update(done: int, total: int) -> None:
        if bar.total != total:
            bar.total = total
        bar.n = done
        bar.refresh()

    try:
        yield update
    finally:
        bar.close()
