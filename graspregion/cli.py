"""The ``graspregion`` command line: analyze, plan, check, demo.

Exit codes: 0 on success, 2 on bad input (with one line ``error: ...`` on stderr), 1 on an
internal failure such as a solver failure.
"""

from __future__ import annotations

import _thread
import argparse
import json
import math
import os
import signal
import sys
import threading
import warnings
from collections.abc import Callable, Iterator, Sequence
from decimal import Decimal
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from . import __version__
from ._arguments import finite_float, positive_int
from ._progress import terminal_progress
from ._table import format_matrix, format_table
from .analysis import analyze
from .batch_cli import add_batch_command
from .exceptions import GraspRegionError, InvalidInput, NotGraspable, RequestTooLarge, SolverError, WriteError
from .forces import balances, force_cone, min_norm_forces
from .io import (
    analysis_to_dict,
    atomic_output,
    candidate_records,
    check_writable,
    load_problem,
    summary_columns,
    write_figure,
    write_json,
)
from .polygon import Polygon
from .solvers import resolve_lp_solver, resolve_qp_solver
from .tolerances import DISPLAY_RTOL

__all__ = ["main"]


class _UsageError(Exception):
    """A command-line argument is malformed."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise _UsageError(f"{message} (see {self.prog} --help)")


def _number_list(kind: type, what: str) -> Callable[[str], list[Any]]:
    def parse(text: str) -> list[Any]:
        parts = [p.strip() for p in text.split(",")]
        try:
            values = [kind(p) for p in parts]
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} must be comma-separated {kind.__name__}s, got {text!r}") from None
        if kind is float and not all(math.isfinite(v) for v in values):
            raise argparse.ArgumentTypeError(f"{what} must be finite numbers, got {text!r}")
        return values

    return parse


def _limit(text: str) -> int | None:
    if text.strip().lower() == "all":
        return None
    return positive_int(text)


def _gravity(text: str) -> float | list[float]:
    values = _number_list(float, "--gravity")(text)
    if len(values) == 1:
        if values[0] < 0:
            raise argparse.ArgumentTypeError(f"--gravity W must be >= 0 (a weight pointing down), got {text!r}")
        return values[0]
    if len(values) == 2:
        return values
    raise argparse.ArgumentTypeError(f"--gravity takes a weight W or a force gx,gy, got {text!r}")


#: ``analyze --sort`` choices, and the :meth:`Analysis.table` sort key of each.
ANALYZE_SORTS = ("volume", "fill", "closure", "epsilon", "edges")
PLAN_RANKS = ("auto", "objective", "volume", "fill", "closure")


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="graspregion",
        description="Exact graspable finger position regions of planar polygons.",
    )
    parser.add_argument("--version", action="version", version=f"graspregion {__version__}")
    commands = parser.add_subparsers(dest="command", parser_class=_Parser)

    analyze_cmd = commands.add_parser("analyze", help="screen edge combinations and compute every candidate's region")
    analyze_cmd.add_argument("file", help='problem file: JSON {"vertices": [[x, y], ...], "mu": 0.5}')
    analyze_cmd.add_argument("--fingers", type=int, required=True, help="number of fingers")
    analyze_cmd.add_argument("--mu", type=finite_float, help="friction coefficient (overrides the file's)")
    analyze_cmd.add_argument("--lp-solver", help="cvxpy LP solver for screening and regions (default: closed forms)")
    analyze_cmd.add_argument("--solver", help=argparse.SUPPRESS)
    analyze_cmd.add_argument(
        "--sort",
        choices=ANALYZE_SORTS,
        default="volume",
        help="order of the listing: largest region volume (default), fill fraction, force-closure volume, "
        "best epsilon (one search per candidate in force closure: slow on big objects), or edges",
    )
    analyze_cmd.add_argument("--nonempty", action="store_true", help="list only candidates with a region of volume > 0")
    analyze_cmd.add_argument(
        "--limit",
        type=_limit,
        default=200,
        help="list at most this many candidates (and rejected combinations), or 'all' (default 200)",
    )
    analyze_cmd.add_argument(
        "--json", metavar="PATH", help="write a summary per listed candidate as JSON to PATH, or - for stdout"
    )
    analyze_cmd.add_argument(
        "--pieces", action="store_true", help="also put each listed candidate's pieces and vertices in the JSON"
    )
    analyze_cmd.add_argument(
        "--jsonl",
        metavar="PATH",
        help="stream each listed candidate, with its pieces and vertices, as one JSON line to PATH (or -)",
    )
    analyze_cmd.add_argument(
        "--closure", action="store_true", help="also say which candidates have force-closure grasps, and their volume"
    )
    analyze_cmd.add_argument(
        "--plot", metavar="OUT", help="write a figure of the object and the best candidates' regions (png, pdf, svg)"
    )
    analyze_cmd.add_argument("--quiet", action="store_true", help="no progress bar and no report on stdout")
    analyze_cmd.set_defaults(run=_analyze)

    plan_cmd = commands.add_parser(
        "plan", help="the best candidates, with their best placements and independent regions"
    )
    plan_cmd.add_argument("file", help="problem file")
    plan_cmd.add_argument("--fingers", type=int, required=True, help="number of fingers")
    plan_cmd.add_argument("--mu", type=finite_float, help="friction coefficient (overrides the file's)")
    plan_cmd.add_argument(
        "--objective",
        choices=["min-force", "epsilon-l1", "epsilon-linf"],
        default="min-force",
        help="the best placement on each candidate: least grip force (default) or largest Ferrari-Canny epsilon",
    )
    plan_cmd.add_argument(
        "--rank",
        choices=PLAN_RANKS,
        default="auto",
        help="how candidates are ranked: by the objective's value, by region volume, fill fraction or "
        "force-closure volume; auto (default): the objective, except min-force without a load, where "
        "every candidate needs at least sqrt(n) x min-normal and little more, and region volume ranks instead",
    )
    plan_cmd.add_argument(
        "--wrench", type=_number_list(float, "--wrench"), default=[0.0, 0.0, 0.0], help="external wrench fx,fy,tau"
    )
    plan_cmd.add_argument(
        "--gravity",
        type=_gravity,
        help="the object's weight at its centroid: W (pointing down, -y) or gx,gy; added to --wrench",
    )
    plan_cmd.add_argument(
        "--min-normal", type=finite_float, default=1.0, help="least normal force per finger (default 1)"
    )
    plan_cmd.add_argument(
        "--closure", action="store_true", help="independent regions in force closure, not only equilibrium"
    )
    plan_cmd.add_argument(
        "--top", type=positive_int, default=10, help="print the best this many candidates (default 10)"
    )
    plan_cmd.add_argument(
        "--max-candidates",
        type=positive_int,
        help="rank by the objective only this many candidates, those of largest region volume (default: all)",
    )
    plan_cmd.add_argument("--json", metavar="PATH", help="write the plans as JSON to PATH, or - for stdout")
    plan_cmd.add_argument("--qp-solver", help="qpsolvers backend for the force QPs (default: graspregion's own)")
    plan_cmd.add_argument("--lp-solver", help="cvxpy LP solver for feasibility LPs (default clarabel)")
    plan_cmd.add_argument("--quiet", action="store_true", help="no progress bar")
    plan_cmd.set_defaults(run=_plan)

    check_cmd = commands.add_parser("check", help="check one placement and print its forces")
    check_cmd.add_argument("file", help="problem file")
    check_cmd.add_argument("--edges", type=_number_list(int, "--edges"), required=True, help="edges, e.g. 0,1,3")
    check_cmd.add_argument("--at", type=_number_list(float, "--at"), required=True, help="positions l, e.g. 2,6,1.3")
    check_cmd.add_argument("--mu", type=finite_float, help="friction coefficient (overrides the file's)")
    check_cmd.add_argument(
        "--wrench",
        type=_number_list(float, "--wrench"),
        default=[0.0, 0.0, 0.0],
        help="external wrench fx,fy,tau (torque about the origin)",
    )
    check_cmd.add_argument(
        "--gravity",
        type=_gravity,
        help="the object's weight at its centroid: W (pointing down, -y) or gx,gy; added to --wrench",
    )
    check_cmd.add_argument(
        "--min-normal", type=finite_float, default=1.0, help="least normal force per finger (default 1)"
    )
    check_cmd.add_argument(
        "--qp-solver", help="qpsolvers backend for the forces (default: graspregion's own exact method)"
    )
    check_cmd.add_argument("--lp-solver", help="cvxpy LP solver for the feasibility LP (default clarabel)")
    check_cmd.add_argument("--solver", help=argparse.SUPPRESS)
    check_cmd.add_argument("--plot", metavar="OUT", help="write a figure of the grasp (png, pdf, svg)")
    check_cmd.set_defaults(run=_check)

    demo_cmd = commands.add_parser("demo", help="reproduce the paper's Section 6 example")
    demo_cmd.add_argument(
        "--plot-dir", metavar="DIR", help="also write the paper's figures 4, 5, 6, 8, 9, 11 as PNG files"
    )
    demo_cmd.set_defaults(run=_demo)
    add_batch_command(commands)
    return parser


def _load(path: str, mu_option: float | None) -> tuple[Polygon, float]:
    problem = load_problem(path)
    mu = mu_option if mu_option is not None else problem.mu
    if mu is None:
        raise InvalidInput(f"{path} gives no 'mu'; add it to the file or pass --mu")
    if mu < 0:
        raise InvalidInput(f"--mu must be >= 0, got {mu:g}")
    return Polygon(problem.vertices), mu


def _deprecated_solver(args: argparse.Namespace, replacement: str) -> None:
    """``--solver`` is the old name of ``--lp-solver`` (analyze) and ``--qp-solver`` (check)."""
    if args.solver is None:
        return
    print(f"warning: --solver is deprecated; use --{replacement.replace('_', '-')}", file=sys.stderr)
    if getattr(args, replacement) is None:
        setattr(args, replacement, args.solver)


def _analyze(args: argparse.Namespace) -> int:
    _deprecated_solver(args, "lp_solver")
    polygon, mu = _load(args.file, args.mu)
    if args.pieces and not args.json:
        raise InvalidInput("--pieces adds each candidate's pieces to the --json output: give --json PATH or -")
    _check_outputs(args.file, json=args.json, jsonl=args.jsonl, plot=args.plot)
    analysis = analyze(polygon, args.fingers, mu, lp_solver=args.lp_solver)
    sort = None if args.sort == "edges" else args.sort
    closure = args.closure or args.sort == "closure"
    columns = summary_columns(closure=closure) + (["epsilon"] if args.sort == "epsilon" else [])
    with terminal_progress("regions", unit="candidates", quiet=args.quiet) as progress:
        table = analysis.table(columns, sort=sort, nonempty=args.nonempty, progress=progress)
    listed = table if args.limit is None else table.head(args.limit)
    ranking = "by edges" if sort is None else f"by {_SORT_WORDS[args.sort]}"
    if args.plot:
        best = listed["index"][:12]
        _write_plot(
            args.plot,
            lambda plot: plot.plot_analysis(analysis, order=best, ranking=ranking)["figure"],
            protect=[args.file],
        )
    if args.jsonl:
        with terminal_progress("pieces", unit="candidates", quiet=args.quiet) as progress:
            _write_jsonl(candidate_records(analysis, listed, pieces=True, progress=progress), args.jsonl, args.file)
    data = None
    if args.json:
        with terminal_progress("pieces", unit="candidates", quiet=args.quiet or not args.pieces) as progress:
            data = analysis_to_dict(
                analysis,
                lp_solver=args.lp_solver,
                limit=args.limit,
                closure=closure,
                pieces=args.pieces,
                sort=sort,
                nonempty=args.nonempty,
                table=table,
                progress=progress,
            )
        data["ranking"] = ranking
        if args.json == "-":
            return _json_to_stdout(data)
        write_json(data, args.json, protect=[args.file])
    if args.quiet or args.jsonl == "-":
        return 0
    orientation = "counterclockwise" if polygon.is_counterclockwise else "clockwise"
    total = len(analysis.candidates) + len(analysis.rejected)
    nonempty = int(np.count_nonzero(analysis.fill_fractions() > 0))
    print(
        f"polygon: {polygon.num_edges} edges, {orientation}, area {polygon.area:.6g}; "
        f"mu = {mu:g}; {analysis.fingers} fingers"
    )
    print(
        f"{len(analysis.candidates):,} of {total:,} edge combinations pass force screening; "
        f"{nonempty:,} {'has' if nonempty == 1 else 'have'} a region of positive volume"
    )
    rows = []
    for k in range(listed.rows):
        row: tuple[object, ...] = (
            tuple(listed["edges"][k].tolist()),
            int(listed["J"][k]),
            f"{listed['volume'][k]:.6g}",
            f"{listed['box_volume'][k]:.6g}",
            f"{100 * listed['fill'][k]:.2f}%",
        )
        if closure:
            closure_volume = float(listed["force_closure_volume"][k])
            row += (f"yes, volume {closure_volume:.6g}" if closure_volume > 0 else "no",)
        if "epsilon" in listed:
            row += (f"{listed['epsilon'][k]:.4g}",)
        rows.append(row)
    headers = ["edges", "J", "volume", "box volume", "fill"] + (["force closure"] if closure else [])
    headers += ["epsilon"] if "epsilon" in listed else []
    if rows:
        print(f"candidates {ranking}{', with a region' if args.nonempty else ''}:")
        print(format_table(headers, rows))
    if listed.rows < table.rows:
        print(f"  ... showing {listed.rows:,} of {table.rows:,} candidates (see --limit)")
    if analysis.rejected:
        shown_rejected = analysis.rejected if args.limit is None else analysis.rejected[: args.limit]
        listed_rejected = " ".join(",".join(map(str, e)) for e in shown_rejected)
        more = len(analysis.rejected) - len(shown_rejected)
        print(f"rejected: {listed_rejected}{f' ... and {more:,} more' if more else ''}")
    for path in (args.json, args.jsonl, args.plot):
        if path:
            print(f"wrote {path}")
    return 0


#: How each ``--sort`` is described in the report.
_SORT_WORDS = {
    "volume": "region volume",
    "fill": "fill fraction",
    "closure": "force-closure volume",
    "epsilon": "best epsilon",
    "edges": "edges",
}


def _check_outputs(source: str, **outputs: str | None) -> None:
    """Refuse outputs that cannot be written, that overwrite the input, or that collide."""
    given = {name: path for name, path in outputs.items() if path}
    if sum(path == "-" for path in given.values()) > 1:
        raise InvalidInput("only one of " + ", ".join(f"--{name}" for name in given) + " can write to stdout (-)")
    seen: dict[Path, str] = {}
    for name, path in given.items():
        if path == "-":
            if name == "plot":
                raise InvalidInput("--plot needs a file name (png, pdf or svg), not -")
            continue
        target = check_writable(path, protect=[source])
        if target.resolve() in seen and not target.is_char_device():
            raise InvalidInput(f"--{name} and --{seen[target.resolve()]} are the same file {path}")
        seen[target.resolve()] = name


def _write_jsonl(records: Iterator[dict[str, Any]], path: str, source: str) -> None:
    """Write one JSON line per record as it is made: to stdout, or atomically to ``path``."""
    if path == "-":
        for record in records:
            sys.stdout.write(json.dumps(record, allow_nan=False) + "\n")
        return
    with atomic_output(path, protect=[source]) as stream:
        for record in records:
            stream.write((json.dumps(record, allow_nan=False) + "\n").encode("utf-8"))


def _json_to_stdout(data: object) -> int:
    json.dump(data, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")
    return 0


def _plan(args: argparse.Namespace) -> int:
    from .placement import optimal_placements

    resolve_qp_solver(args.qp_solver)
    resolve_lp_solver(args.lp_solver)
    polygon, mu = _load(args.file, args.mu)
    load = _load_wrench(polygon, args)
    _check_outputs(args.file, json=args.json)
    analysis = analyze(polygon, args.fingers, mu)
    rank, reason = _plan_ranking(args.rank, args.objective, bool(np.any(load != 0)))
    epsilon = args.objective != "min-force"
    with terminal_progress("regions", unit="candidates", quiet=args.quiet) as progress:
        whole = analysis.table(["index", "volume", "fill", "force_closure_volume"], progress=progress)
    # Which candidates can have a placement: force closure for epsilon; for min-force any, as a load
    # can be held where the unloaded region is empty, but without one only inside the region.
    if epsilon:
        possible = whole["force_closure_volume"] > 0
    elif not np.any(load != 0):
        possible = whole["fill"] > 0
    else:
        possible = np.ones(whole.rows, dtype=bool)
    key = {"objective": "volume", "volume": "volume", "fill": "fill", "closure": "force_closure_volume"}[rank]
    size_order = np.argsort(-np.where(possible, whole[key], -np.inf), kind="stable")[: int(possible.sum())]
    pool = size_order if args.max_candidates is None else size_order[: args.max_candidates]
    options = {
        "objective": args.objective,
        "wrench": load,
        "min_normal": args.min_normal,
        "qp_solver": args.qp_solver,
        "lp_solver": args.lp_solver,
    }
    if rank == "objective":
        with terminal_progress("placements", unit="candidates", quiet=args.quiet) as progress:
            found = optimal_placements([analysis.candidates[int(k)] for k in pool], progress=progress, **options)
        sign = 1.0 if args.objective == "min-force" else -1.0
        # Values equal to 9 significant digits (ties: see --rank) are ordered by volume, then edges.
        keys = [
            (float(f"{sign * found.values[i]:.9g}"), -float(whole["volume"][k]), analysis.candidates[int(k)].edges)
            for i, k in enumerate(pool.tolist())
            if found.found[i]
        ]
        chosen_rows = [i for i, k in enumerate(pool.tolist()) if found.found[i]]
        ranked = [row for _, row in sorted(zip(keys, chosen_rows, strict=True), key=lambda item: item[0])]
        placements = {int(pool[i]): found[i] for i in ranked[: args.top]}
        had_placement = len(chosen_rows)
    else:
        placements, had_placement = {}, 0
        for start in range(0, len(pool), max(args.top, 16)):
            block = pool[start : start + max(args.top, 16)]
            found = optimal_placements([analysis.candidates[int(k)] for k in block], **options)
            had_placement += int(found.found.sum())
            for i, k in enumerate(block.tolist()):
                if found.found[i] and len(placements) < args.top:
                    placements[int(k)] = found[i]
            if len(placements) >= args.top:
                break
    results = []
    for index, best in placements.items():
        if best is None:  # only where found.found is False, which was filtered out
            continue
        candidate = analysis.candidates[index]
        try:
            box = candidate.independent_box(closure=args.closure)
        except NotGraspable:
            box = None
        results.append((index, candidate, best, box))
    if args.json:
        data = {
            "input": {
                "vertices": polygon.vertices.tolist(),
                "mu": mu,
                "fingers": args.fingers,
                "objective": args.objective,
                "wrench": load.tolist(),
                "gravity": args.gravity,
                "min_normal": args.min_normal,
            },
            "ranked_by": rank,
            "ranking_reason": reason,
            "candidate_count": len(analysis.candidates),
            "considered_count": len(pool),
            "plans": [
                {
                    "edges": list(candidate.edges),
                    "volume": float(whole["volume"][index]),
                    "fill_fraction": float(whole["fill"][index]),
                    "force_closure_volume": float(whole["force_closure_volume"][index]),
                    "placement": best.placement.tolist(),
                    "forces": best.forces.tolist(),
                    "value": best.value,
                    "certified_gap": best.certified_gap,
                    "method": best.method,
                    "independent_region": None
                    if box is None
                    else {"lower": box.lower.tolist(), "upper": box.upper.tolist(), "volume": box.volume},
                }
                for index, candidate, best, box in results
            ],
        }
        if args.json == "-":
            return _json_to_stdout(data)
        write_json(data, args.json, protect=[args.file])
    unit = "|F|" if args.objective == "min-force" else args.objective
    considered = f"{len(pool):,} of {len(analysis.candidates):,} candidates considered"
    print(f"{considered}; best {len(results)} by {_RANK_WORDS[rank].format(objective=args.objective)} ({reason}):")
    rows = []
    digits = round(-math.log10(DISPLAY_RTOL))
    for index, candidate, best, box in results:
        # Rounded to DISPLAY_RTOL of the object's size: a corner 2e-8 from an edge's end prints as 0.
        if box is None:
            interval = "-"
        else:
            shown = np.round(np.vstack([box.lower, box.upper]) / polygon.size, digits) * polygon.size
            interval = " ".join(f"[{a:.3g}, {b:.3g}]" for a, b in shown.T)
        gap = f" (+-{best.certified_gap:.2g})" if best.certified_gap else ""
        rows.append(
            (
                candidate.edges,
                f"{whole['volume'][index]:.4g}",
                f"{best.value:.6g}{gap}",
                ", ".join(f"{v:.4g}" for v in best.placement),
                interval,
            )
        )
    if rows:
        kind = "force closure" if args.closure else "equilibrium"
        print(format_table(["edges", "volume", unit, "best placement l", f"independent intervals ({kind})"], rows))
    elif not had_placement:
        print("no candidate has a placement that holds the object with these settings")
    if args.json:
        print(f"wrote {args.json}")
    return 0


_RANK_WORDS = {
    "objective": "{objective}",
    "volume": "region volume",
    "fill": "fill fraction",
    "closure": "force-closure volume",
}


def _load_wrench(polygon: Polygon, args: argparse.Namespace) -> np.ndarray:
    """``--wrench`` plus the weight of ``--gravity`` at the centroid (torque about the origin)."""
    if len(args.wrench) != 3:
        raise InvalidInput(f"--wrench needs three numbers fx,fy,tau, got {len(args.wrench)}")
    load = np.array(args.wrench, dtype=float)
    if args.gravity is not None:
        load = load + polygon.weight_wrench(args.gravity)
    if not np.isfinite(load).all():
        raise InvalidInput("--wrench plus --gravity is too large for a float")
    return load


def _plan_ranking(rank: str, objective: str, loaded: bool) -> tuple[str, str]:
    """The ranking ``plan`` uses, and why (``--rank auto`` explained)."""
    if rank != "auto":
        return rank, "as asked"
    if objective != "min-force":
        return "objective", f"the largest {objective} first"
    if loaded:
        return "objective", "the least grip force against the load first"
    return (
        "volume",
        "without a load the least grip force only squeezes, at least sqrt(n) x min-normal on every candidate, "
        "and ranks little; add --gravity or --wrench, or --rank objective",
    )


def _write_plot(path: str, draw: Callable[[Any], Any], *, protect: Sequence[str] = ()) -> None:
    """Draw a figure headless with ``draw(graspregion.plot)`` and write it atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import plot

    figure = draw(plot)
    try:
        write_figure(figure, path, protect=protect)
    finally:
        plt.close(figure)


def _check(args: argparse.Namespace) -> int:
    _deprecated_solver(args, "qp_solver")
    resolve_qp_solver(args.qp_solver)
    resolve_lp_solver(args.lp_solver)
    polygon, mu = _load(args.file, args.mu)
    edges, placement = tuple(args.edges), np.array(args.at, dtype=float)
    load = _load_wrench(polygon, args)
    if args.plot:
        check_writable(args.plot, protect=[args.file])
    try:
        cone: np.ndarray | None = force_cone(polygon, edges, placement, mu)
    except RequestTooLarge as exn:
        cone, too_large = None, str(exn)
    n = len(edges)
    points = polygon.contact_points(edges, placement)
    print(f"edges {','.join(map(str, edges))} at l = ({', '.join(f'{v:g}' for v in placement)}), mu = {mu:g}")
    print(
        format_table(
            ["finger", "edge", "l", "x", "y"],
            [(i, edges[i], float(placement[i]), float(points[i, 0]), float(points[i, 1])) for i in range(n)],
        )
    )
    if cone is None:
        held = balances(polygon, edges, placement, mu, lp_solver=args.lp_solver)
        print(f"graspable: {'yes' if held else 'no'} (decided by an LP; force cone not listed: {too_large})")
    elif cone.shape[1]:
        print(f"graspable: yes ({cone.shape[1]} force-cone generators)")
        print("force-cone generators (columns, unit norm):")
        labels = [f"f{i}{axis}" for i in range(n) for axis in "xy"]
        print(format_matrix(cone, row_labels=labels))
    else:
        print("graspable: no (no finger forces balance the object here)")
    wrench = ", ".join(f"{v:g}" for v in load)
    try:
        forces = min_norm_forces(
            polygon,
            edges,
            placement,
            mu,
            wrench=load,
            min_normal=args.min_normal,
            qp_solver=args.qp_solver,
            lp_solver=args.lp_solver,
        )
    except NotGraspable:
        print(f"minimum-norm forces: none satisfy normal force >= {args.min_normal:g} with wrench ({wrench})")
        forces = None
    if forces is not None:
        _print_forces(polygon, edges, forces, args.min_normal, wrench)
    if args.plot:
        _write_plot(
            args.plot, lambda plot: _grasp_figure(plot, polygon, edges, placement, mu, args), protect=[args.file]
        )
        print(f"wrote {args.plot}")
    return 0


def _grasp_figure(plot: Any, polygon: Polygon, edges: tuple[int, ...], placement: Any, mu: float, args: Any) -> Any:
    import matplotlib.pyplot as plt

    figure, ax = plt.subplots(figsize=(7, 5.5), layout="constrained")
    load = _load_wrench(polygon, args)
    plot.plot_grasp(polygon, edges, placement, mu, ax, wrench=load, min_normal=args.min_normal)
    return figure


def _print_forces(polygon: Polygon, edges: tuple[int, ...], forces: Any, min_normal: float, wrench: str) -> None:
    n = len(edges)
    normals = polygon.inward_normals[list(edges)]
    tangents = polygon.edge_directions[list(edges)]
    # In units of the largest component, so that 1e300 forces print their magnitudes, not inf.
    peak = float(np.max(np.abs(forces))) or 1.0
    unit = forces / peak
    magnitudes = peak * np.linalg.norm(unit, axis=1)
    normal = peak * np.sum(unit * normals, axis=1)
    tangential = peak * np.sum(unit * tangents, axis=1)
    if not (np.isfinite(magnitudes).all() and np.isfinite(normal).all() and np.isfinite(tangential).all()):
        raise InvalidInput(
            f"the forces for min-normal {min_normal:g} and wrench ({wrench}) are too large for a float: "
            "use smaller units"
        )
    rows = [
        (
            i,
            edges[i],
            float(forces[i, 0]),
            float(forces[i, 1]),
            float(magnitudes[i]),
            float(normal[i]),
            float(tangential[i]),
        )
        for i in range(n)
    ]
    print(f"minimum-norm forces (normal force >= {min_normal:g}, wrench ({wrench})):")
    print(format_table(["finger", "edge", "fx", "fy", "|f|", "normal", "tangential"], rows))
    # Decimal: the sum of squares of 1e300 forces is beyond a float, yet it has a value to print.
    total = Decimal(peak) ** 2 * Decimal(float(np.sum(unit * unit)))
    print(f"  sum of |f|^2 = {float(total) if total < Decimal(sys.float_info.max) else total:.6g}")


def _demo(args: argparse.Namespace) -> int:
    from .demo import paper_demo

    if args.plot_dir:
        _check_directory(args.plot_dir)
    print(paper_demo())
    if args.plot_dir:
        import matplotlib

        matplotlib.use("Agg")
        from .demo import write_paper_figures

        for path in write_paper_figures(args.plot_dir):
            print(f"wrote {path}")
    return 0


def _check_directory(path: str) -> None:
    target = Path(path)
    if target.exists() and not target.is_dir():
        raise InvalidInput(f"--plot-dir {path} exists and is not a directory")
    if not target.exists() and not target.parent.is_dir():
        raise InvalidInput(f"--plot-dir {path}: its parent directory does not exist")
    where = target if target.exists() else target.parent
    if not os.access(where, os.W_OK):
        raise InvalidInput(f"cannot write in --plot-dir {path}: directory {where} is not writable")


def _one_line_warning(message: Warning | str, category: type[Warning], *args: Any, **kwargs: Any) -> None:
    print(f"warning: {str(message).strip().splitlines()[0]}", file=sys.stderr)


class _Terminated(BaseException):
    """SIGTERM, raised where the program is so that unwinding removes temporary files."""


def _on_sigterm(signum: int, frame: Any) -> None:
    raise _Terminated


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    warnings.showwarning = _one_line_warning
    previous = _install_sigterm()
    previous_hook = _redeliver_interrupts_from_finalizers()
    parser = _build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            raise _UsageError("choose a command: analyze, plan, check or demo (see graspregion --help)")
        code = int(args.run(args))
        sys.stdout.flush()
        return code
    except (_UsageError, InvalidInput) as exn:
        return _fail(str(exn), 2)
    except (SolverError, WriteError) as exn:
        return _fail(str(exn), 1)
    except GraspRegionError as exn:
        return _fail(str(exn), 1)
    except KeyboardInterrupt:
        return _fail("interrupted", 130)
    except _Terminated:
        return _fail("terminated", 143)
    except BrokenPipeError:
        _quiet_stdout()
        return 1
    except OSError as exn:  # writing the standard output failed (a full disk, say)
        _quiet_stdout()
        return _fail(f"cannot write standard output: {exn.strerror or exn}", 1)
    except MemoryError:
        return _fail("out of memory: the request is too large for this machine (see RequestTooLarge limits)", 1)
    except Exception as exn:  # an internal failure: one line, no traceback
        return _fail(f"internal failure: {type(exn).__name__}: {exn}", 1)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        if previous_hook is not None:
            sys.unraisablehook = previous_hook


def _install_sigterm() -> Any:
    """Turn SIGTERM into an exception in the main thread (so files being written are cleaned up)."""
    if threading.current_thread() is not threading.main_thread():
        return None
    return signal.signal(signal.SIGTERM, _on_sigterm)


def _redeliver_interrupts_from_finalizers() -> Any:
    """Make a Ctrl-C that lands in a finalizer interrupt the command anyway; the previous hook.

    Python cannot raise an exception out of ``__del__``: it prints "Exception ignored" with a
    traceback and carries on, so a Ctrl-C arriving while Dask's futures are collected was lost
    (``graspregion batch`` then ran to the end and exited 0). Such an interrupt is delivered to
    the main thread again, where :func:`main` turns it into ``error: interrupted`` and 130.
    """
    if threading.current_thread() is not threading.main_thread():
        return None
    previous = sys.unraisablehook

    def hook(unraisable: Any) -> None:
        if isinstance(unraisable.exc_value, KeyboardInterrupt):
            # From another thread, once this hook has returned: raised here, it would be dropped
            # again (an exception in the hook itself); a later finalizer that drops it comes back.
            redeliver = threading.Timer(0.01, _thread.interrupt_main)
            redeliver.daemon = True  # never keeps a finished command alive
            redeliver.start()
            return
        previous(unraisable)

    sys.unraisablehook = hook
    return previous


def _quiet_stdout() -> None:
    """Point stdout at /dev/null so that the interpreter's final flush does not fail again."""
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, sys.stdout.fileno())
        os.close(null)
    except (OSError, ValueError):
        pass


def _fail(message: str, code: int) -> int:
    first_line = message.strip().splitlines()[0] if message.strip() else "unknown error"
    print(f"error: {first_line}", file=sys.stderr)
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
