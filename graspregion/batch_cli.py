"""The ``graspregion batch`` command: a dataset on Dask, two Parquet tables out (:mod:`graspregion.batch`).

``graspregion batch INPUT --fingers N [--mu M] --out DIR [--scheduler ADDRESS | --workers K]
[--closure] [--plan OBJECTIVE] [--resume] [--single-file] [--quiet]``

Exit codes: 0 when every object is ``ok``; 3 when some objects are ``error`` rows (the others
are in the tables); 2 for bad arguments (one line ``error: ...``); 130 on Ctrl-C, after which
``--resume`` finishes the job.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import logging
import os
import sys
from collections.abc import Iterator
from typing import Any

from ._arguments import finite_float, positive_int
from ._progress import shows_progress
from .batch import CANDIDATES, OBJECTS, PARTITION_COST, BatchProgress, analyze_dataset, dashboard_link
from .exceptions import InvalidInput
from .placement import OBJECTIVES

#: Exit code when some objects are error rows.
SOME_ERRORS = 3
#: Exit code after Ctrl-C.
INTERRUPTED = 130


def add_batch_command(commands: Any) -> None:
    """Add ``batch`` to the subcommands ``commands`` (from ``add_subparsers``, whose parser class is used)."""
    batch = commands.add_parser(
        "batch",
        help="analyse every object of a dataset on Dask; Parquet tables out",
        description="Analyse every object of a dataset on a Dask cluster and write two Parquet tables, "
        "DIR/objects.parquet and DIR/candidates.parquet. Exit 0 when every object is ok, 3 when some "
        "are error rows, 2 for bad arguments, 130 on Ctrl-C (then --resume finishes the job).",
    )
    batch.add_argument(
        "input",
        metavar="INPUT",
        help="a directory of problem files (.json, .geojson, .wkt), a JSON Lines file (.jsonl, one problem "
        "with an 'id' per line) or a GeoJSON FeatureCollection",
    )
    batch.add_argument("--fingers", type=int, required=True, help="number of fingers")
    batch.add_argument("--mu", type=finite_float, help="friction coefficient for every object (overrides theirs)")
    batch.add_argument(
        "--out", required=True, metavar="DIR", help="directory for objects.parquet and candidates.parquet"
    )
    engine = batch.add_mutually_exclusive_group()
    engine.add_argument(
        "--scheduler", metavar="ADDRESS", help="use the Dask cluster of this scheduler (tcp://host:port)"
    )
    engine.add_argument(
        "--workers",
        type=positive_int,
        help="worker processes of the local cluster started otherwise (default: one per core)",
    )
    batch.add_argument("--closure", action="store_true", help="add each candidate's force-closure volume")
    batch.add_argument(
        "--plan",
        choices=OBJECTIVES,
        metavar="OBJECTIVE",
        help=f"add each candidate's optimal placement and its value ({', '.join(OBJECTIVES)})",
    )
    batch.add_argument(
        "--resume", action="store_true", help="finish the run that wrote DIR: compute only what is missing"
    )
    batch.add_argument(
        "--single-file", action="store_true", help="merge each table into one Parquet file at the end (default: parts)"
    )
    batch.add_argument(
        "--partition-cost",
        type=positive_int,
        default=PARTITION_COST,
        metavar="C",
        help=f"edge combinations per task (default {PARTITION_COST:,}: about a second of work; smaller: more, "
        "smaller parts)",
    )
    batch.add_argument("--quiet", action="store_true", help="no progress bar and no dashboard address")
    batch.set_defaults(run=run)


@contextlib.contextmanager
def _progress_bar(quiet: bool) -> Iterator[BatchProgress | None]:
    """A tqdm bar on stderr, objects done with the errors and the rate, when stderr is a terminal."""
    if not shows_progress(quiet=quiet):
        yield None
        return
    tqdm = importlib.import_module("tqdm").tqdm  # a core dependency, imported only when a bar is shown

    # A terminal that reports no size (a bare pseudo-terminal) gets 80 x 24: tqdm would draw nothing.
    try:
        size = os.get_terminal_size(sys.stderr.fileno())
    except (AttributeError, OSError, ValueError):
        size = os.terminal_size((0, 0))
    sizing: dict[str, Any] = (
        {"dynamic_ncols": True} if size.columns > 0 and size.lines > 0 else {"ncols": 80, "nrows": 24}
    )
    bar = tqdm(total=0, desc="batch", unit="obj", file=sys.stderr, leave=False, **sizing)
    first = True

    def update(done: int, total: int, errors: int) -> None:
        nonlocal first
        if first:  # objects a resumed run found done do not count in the rate
            bar.reset(total=total)
            bar.initial = bar.n = done
            first = False
        bar.total = total
        bar.n = done
        bar.set_postfix(errors=errors, refresh=False)
        bar.refresh()

    try:
        yield update
    finally:
        bar.close()


def run(args: argparse.Namespace) -> int:
    """Run ``graspregion batch``; the exit code."""
    if args.fingers < 2:
        raise InvalidInput(f"--fingers must be at least 2, got {args.fingers}")
    # Dask's own log lines (a worker restarted, a slow event loop) would break the bar and the
    # one-line error convention; real failures still reach the user as errors. Tornado logs the
    # callbacks that fail on the way out of a Ctrl-C (distributed's sync() cancelling a future it
    # never made: a NameError with a traceback), after which the interrupt is reported anyway.
    logging.getLogger("distributed").setLevel(logging.ERROR)
    logging.getLogger("tornado.application").setLevel(logging.CRITICAL)
    finished = 0

    def on_client(client: Any) -> None:
        link = dashboard_link(client)
        if link and not args.quiet:
            print(f"dashboard: {link}", file=sys.stderr)

    try:
        with _progress_bar(args.quiet) as bar:

            def progress(done: int, total: int, errors: int) -> None:
                nonlocal finished
                finished = done
                if bar is not None:
                    bar(done, total, errors)

            result = analyze_dataset(
                args.input,
                args.fingers,
                args.mu,
                client=args.scheduler,  # connected to only when there is work to do
                workers=args.workers,
                out=args.out,
                closure=args.closure,
                plan=args.plan,
                resume=args.resume,
                single_file=args.single_file,
                progress=progress,
                on_client=on_client,
                partition_cost=args.partition_cost,
            )
    except KeyboardInterrupt:
        print(
            f"error: interrupted; {finished} objects are written in {args.out}: rerun with --resume to finish",
            file=sys.stderr,
        )
        return INTERRUPTED
    objects = result.objects
    errors = result.errors
    count = objects.num_rows
    candidates = sum(value or 0 for value in objects.column("candidates").to_pylist())
    if count == 0:
        print(f"warning: {args.input} holds no objects; the tables are empty", file=sys.stderr)
    if args.resume:
        print(f"resumed: {result.skipped} of {result.partitions} partitions were done, {result.computed} computed")
    print(f"{count:,} objects: {count - errors:,} ok, {errors:,} errors; {candidates:,} candidates")
    print(f"wrote {args.out}/{OBJECTS} and {args.out}/{CANDIDATES}")
    return SOME_ERRORS if errors else 0
