"""The ``graspregion`` command line: analyze, plan, check, demo.

Exit codes: 0 on success, 2 on bad input (with one line ``error: ...`` on stderr), 1 on an
internal failure such as a solver failure.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from . import __version__
from ._table import format_matrix, format_table
from .analysis import analyze
from .exceptions import GraspRegionError, InvalidInput, NotGraspable, SolverError
from .forces import force_cone, min_norm_forces
from .io import analysis_to_dict, check_writable, load_problem, write_figure, write_json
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


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="graspregion",
        description="Exact graspable finger position regions of planar polygons.",
    )
    parser.add_argument("--version", action="version", version=f"graspregion {__version__}")
    commands = parser.add_subparsers(dest="command", parser_class=_Parser)

    analyze_cmd = commands.add_parser("analyze", help="screen edge combinations and compute their regions")
    analyze_cmd.add_argument("file", help='problem file: JSON {"vertices": [[x, y], ...], "mu": 0.5}')
    analyze_cmd.add_argument("--fingers", type=int, required=True, help="number of fingers")
    analyze_cmd.add_argument("--mu", type=_finite_float, help="friction coefficient (overrides the file's)")
    analyze_cmd.add_argument("--lp-solver", help="cvxpy LP solver for screening and regions (default: closed forms)")
    analyze_cmd.add_argument("--solver", help=argparse.SUPPRESS)
    analyze_cmd.add_argument("--json", metavar="PATH", help="write the full result as JSON to PATH, or - for stdout")
    analyze_cmd.add_argument(
        "--plot", metavar="OUT", help="write a figure of the object and each region (png, pdf, svg)"
    )
    analyze_cmd.add_argument(
        "--limit",
        type=_positive_int,
        default=200,
        help="list at most this many candidates (and rejected combinations) in the table and JSON (default 200)",
    )
    analyze_cmd.add_argument(
        "--closure", action="store_true", help="also say which candidates have force-closure grasps, and their volume"
    )
    analyze_cmd.set_defaults(run=_analyze)

    plan_cmd = commands.add_parser("plan", help="best placements and independent regions, candidate by candidate")
    plan_cmd.add_argument("file", help="problem file")
    plan_cmd.add_argument("--fingers", type=int, required=True, help="number of fingers")
    plan_cmd.add_argument("--mu", type=_finite_float, help="friction coefficient (overrides the file's)")
    plan_cmd.add_argument(
        "--objective",
        choices=["min-force", "epsilon-l1", "epsilon-linf"],
        default="min-force",
        help="least grip force (default) or largest Ferrari-Canny epsilon",
    )
    plan_cmd.add_argument(
        "--wrench", type=_number_list(float, "--wrench"), default=[0.0, 0.0, 0.0], help="external wrench fx,fy,tau"
    )
    plan_cmd.add_argument(
        "--min-normal", type=_finite_float, default=1.0, help="least normal force per finger (default 1)"
    )
    plan_cmd.add_argument(
        "--closure", action="store_true", help="independent regions in force closure, not only equilibrium"
    )
    plan_cmd.add_argument(
        "--top", type=_positive_int, default=10, help="print the best this many candidates (default 10)"
    )
    plan_cmd.add_argument("--json", metavar="PATH", help="write the plans as JSON to PATH, or - for stdout")
    plan_cmd.add_argument("--qp-solver", help="qpsolvers backend for the force QPs (default clarabel)")
    plan_cmd.add_argument("--lp-solver", help="cvxpy LP solver for feasibility LPs (default clarabel)")
    plan_cmd.set_defaults(run=_plan)

    check_cmd = commands.add_parser("check", help="check one placement and print its forces")
    check_cmd.add_argument("file", help="problem file")
    check_cmd.add_argument("--edges", type=_number_list(int, "--edges"), required=True, help="edges, e.g. 0,1,3")
    check_cmd.add_argument("--at", type=_number_list(float, "--at"), required=True, help="positions l, e.g. 2,6,1.3")
    check_cmd.add_argument("--mu", type=_finite_float, help="friction coefficient (overrides the file's)")
    check_cmd.add_argument(
        "--wrench",
        type=_number_list(float, "--wrench"),
        default=[0.0, 0.0, 0.0],
        help="external wrench fx,fy,tau (torque about the origin)",
    )
    check_cmd.add_argument(
        "--min-normal", type=_finite_float, default=1.0, help="least normal force per finger (default 1)"
    )
    check_cmd.add_argument("--qp-solver", help="qpsolvers backend for the forces (default clarabel)")
    check_cmd.add_argument("--lp-solver", help="cvxpy LP solver for the feasibility LP (default clarabel)")
    check_cmd.add_argument("--solver", help=argparse.SUPPRESS)
    check_cmd.add_argument("--plot", metavar="OUT", help="write a figure of the grasp (png, pdf, svg)")
    check_cmd.set_defaults(run=_check)

    demo_cmd = commands.add_parser("demo", help="reproduce the paper's Section 6 example")
    demo_cmd.add_argument(
        "--plot-dir", metavar="DIR", help="also write the paper's figures 4, 5, 6, 8, 9, 11 as PNG files"
    )
    demo_cmd.set_defaults(run=_demo)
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
    for path in (args.json, args.plot):
        if path and path != "-":
            check_writable(path)
    analysis = analyze(polygon, args.fingers, mu, lp_solver=args.lp_solver)
    if args.plot:
        _write_plot(args.plot, lambda plot: plot.plot_analysis(analysis)["figure"])
    data = (
        analysis_to_dict(analysis, lp_solver=args.lp_solver, limit=args.limit, closure=args.closure)
        if args.json
        else None
    )
    if args.json == "-":
        return _json_to_stdout(data)
    orientation = "counterclockwise" if polygon.is_counterclockwise else "clockwise"
    total = len(analysis.candidates) + len(analysis.rejected)
    shape = f"{polygon.num_edges} edges, {orientation}, area {polygon.area:.6g}"
    print(f"polygon: {shape}; mu = {mu:g}; {analysis.fingers} fingers")
    print(f"{len(analysis.candidates):,} of {total:,} edge combinations pass force screening")
    rows = []
    for candidate in analysis.candidates[: args.limit]:
        region = candidate.region
        row: tuple[object, ...] = (
            candidate.edges,
            candidate.span_vectors.shape[1],
            region.volume,
            region.box_volume,
            f"{100 * region.fill_fraction:.2f}%",
        )
        if args.closure:
            closure_volume = candidate.force_closure_volume
            row += (f"yes, volume {closure_volume:.6g}" if closure_volume > 0 else "no",)
        rows.append(row)
    headers = ["edges", "J", "volume", "box volume", "fill"] + (["force closure"] if args.closure else [])
    if rows:
        print(format_table(headers, rows))
    if len(analysis.candidates) > args.limit:
        print(f"  ... showing the first {args.limit:,} of {len(analysis.candidates):,} candidates (see --limit)")
    if analysis.rejected:
        listed = " ".join(",".join(map(str, e)) for e in analysis.rejected[: args.limit])
        more = f" ... and {len(analysis.rejected) - args.limit:,} more" if len(analysis.rejected) > args.limit else ""
        print(f"rejected: {listed}{more}")
    if args.json:
        write_json(data, args.json)
        print(f"wrote {args.json}")
    if args.plot:
        print(f"wrote {args.plot}")
    return 0


def _json_to_stdout(data: object) -> int:
    json.dump(data, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")
    return 0


def _plan(args: argparse.Namespace) -> int:
    from .placement import optimal_placement

    resolve_qp_solver(args.qp_solver)
    resolve_lp_solver(args.lp_solver)
    polygon, mu = _load(args.file, args.mu)
    if len(args.wrench) != 3:
        raise InvalidInput(f"--wrench needs three numbers fx,fy,tau, got {len(args.wrench)}")
    if args.json and args.json != "-":
        check_writable(args.json)
    analysis = analyze(polygon, args.fingers, mu)
    plans = []
    for candidate in analysis.candidates:
        try:
            best = optimal_placement(
                candidate,
                wrench=args.wrench,
                objective=args.objective,
                min_normal=args.min_normal,
                qp_solver=args.qp_solver,
                lp_solver=args.lp_solver,
            )
        except NotGraspable:
            continue
        plans.append((candidate, best))
    smaller_is_better = args.objective == "min-force"
    # Values equal to rounding (ties are common: see the docs) are ordered by edges, whatever the solver.
    plans.sort(key=lambda item: (float(f"{item[1].value if smaller_is_better else -item[1].value:.9g}"), item[0].edges))
    results = []
    for candidate, best in plans[: args.top]:
        try:
            box = candidate.independent_box(closure=args.closure)
        except NotGraspable:
            box = None
        results.append((candidate, best, box))
    if args.json:
        data = {
            "input": {
                "vertices": polygon.vertices.tolist(),
                "mu": mu,
                "fingers": args.fingers,
                "objective": args.objective,
                "wrench": args.wrench,
            },
            "plans": [
                {
                    "edges": list(candidate.edges),
                    "placement": best.placement.tolist(),
                    "forces": best.forces.tolist(),
                    "value": best.value,
                    "certified_gap": best.certified_gap,
                    "method": best.method,
                    "independent_region": None
                    if box is None
                    else {"lower": box.lower.tolist(), "upper": box.upper.tolist(), "volume": box.volume},
                }
                for candidate, best, box in results
            ],
        }
        if args.json == "-":
            return _json_to_stdout(data)
        write_json(data, args.json)
    unit = "|F|" if smaller_is_better else args.objective
    found = f"{len(plans)} of {len(analysis.candidates)} candidates have a placement"
    print(f"{found}; best {len(results)} by {args.objective}:")
    rows = []
    for candidate, best, box in results:
        # Rounded to DISPLAY_RTOL of the object's size: a corner 2e-8 from an edge's end prints as 0.
        digits = round(-math.log10(DISPLAY_RTOL))
        corners = np.vstack([box.lower, box.upper]) if box is not None else None
        shown = "-" if corners is None else np.round(corners / polygon.size, digits) * polygon.size
        interval = shown if isinstance(shown, str) else " ".join(f"[{a:.3g}, {b:.3g}]" for a, b in shown.T)
        gap = f" (+-{best.certified_gap:.2g})" if best.certified_gap else ""
        rows.append(
            (candidate.edges, f"{best.value:.6g}{gap}", ", ".join(f"{v:.4g}" for v in best.placement), interval)
        )
    if rows:
        kind = "force closure" if args.closure else "equilibrium"
        print(format_table(["edges", unit, "best placement l", f"independent intervals ({kind})"], rows))
    if args.json:
        print(f"wrote {args.json}")
    return 0


def _write_plot(path: str, draw: Callable[[Any], Any]) -> None:
    """Draw a figure headless with ``draw(graspregion.plot)`` and write it atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import plot

    figure = draw(plot)
    try:
        write_figure(figure, path)
    finally:
        plt.close(figure)


def _check(args: argparse.Namespace) -> int:
    _deprecated_solver(args, "qp_solver")
    resolve_qp_solver(args.qp_solver)
    resolve_lp_solver(args.lp_solver)
    polygon, mu = _load(args.file, args.mu)
    edges, placement = tuple(args.edges), np.array(args.at, dtype=float)
    if len(args.wrench) != 3:
        raise InvalidInput(f"--wrench needs three numbers fx,fy,tau, got {len(args.wrench)}")
    if args.plot:
        check_writable(args.plot)
    cone = force_cone(polygon, edges, placement, mu)
    n = len(edges)
    points = polygon.contact_points(edges, placement)
    print(f"edges {','.join(map(str, edges))} at l = ({', '.join(f'{v:g}' for v in placement)}), mu = {mu:g}")
    print(
        format_table(
            ["finger", "edge", "l", "x", "y"],
            [(i, edges[i], float(placement[i]), float(points[i, 0]), float(points[i, 1])) for i in range(n)],
        )
    )
    if cone.shape[1]:
        print(f"graspable: yes ({cone.shape[1]} force-cone generators)")
        print("force-cone generators (columns, unit norm):")
        labels = [f"f{i}{axis}" for i in range(n) for axis in "xy"]
        print(format_matrix(cone, row_labels=labels))
    else:
        print("graspable: no (no finger forces balance the object here)")
    wrench = ", ".join(f"{v:g}" for v in args.wrench)
    try:
        forces = min_norm_forces(
            polygon,
            edges,
            placement,
            mu,
            wrench=args.wrench,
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
        _write_plot(args.plot, lambda plot: _grasp_figure(plot, polygon, edges, placement, mu, args))
        print(f"wrote {args.plot}")
    return 0


def _grasp_figure(plot: Any, polygon: Polygon, edges: tuple[int, ...], placement: Any, mu: float, args: Any) -> Any:
    import matplotlib.pyplot as plt

    figure, ax = plt.subplots(figsize=(7, 5.5), layout="constrained")
    plot.plot_grasp(polygon, edges, placement, mu, ax, wrench=args.wrench, min_normal=args.min_normal)
    return figure


def _print_forces(polygon: Polygon, edges: tuple[int, ...], forces: Any, min_normal: float, wrench: str) -> None:
    n = len(edges)
    normals = polygon.inward_normals[list(edges)]
    tangents = polygon.edge_directions[list(edges)]
    rows = [
        (
            i,
            edges[i],
            float(forces[i, 0]),
            float(forces[i, 1]),
            float(np.linalg.norm(forces[i])),
            float(forces[i] @ normals[i]),
            float(forces[i] @ tangents[i]),
        )
        for i in range(n)
    ]
    print(f"minimum-norm forces (normal force >= {min_normal:g}, wrench ({wrench})):")
    print(format_table(["finger", "edge", "fx", "fy", "|f|", "normal", "tangential"], rows))
    print(f"  sum of |f|^2 = {float(np.sum(forces**2)):.6g}")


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


def _one_line_warning(message: Warning | str, category: type[Warning], *args: Any, **kwargs: Any) -> None:
    print(f"warning: {str(message).strip().splitlines()[0]}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    warnings.showwarning = _one_line_warning
    parser = _build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            raise _UsageError("choose a command: analyze, plan, check or demo (see graspregion --help)")
        return int(args.run(args))
    except (_UsageError, InvalidInput) as exn:
        return _fail(str(exn), 2)
    except SolverError as exn:
        return _fail(str(exn), 1)
    except GraspRegionError as exn:
        return _fail(str(exn), 1)
    except KeyboardInterrupt:
        return _fail("interrupted", 130)
    except BrokenPipeError:
        return 1
    except Exception as exn:  # an internal failure: one line, no traceback
        return _fail(f"internal failure: {type(exn).__name__}: {exn}", 1)


def _fail(message: str, code: int) -> int:
    first_line = message.strip().splitlines()[0] if message.strip() else "unknown error"
    print(f"error: {first_line}", file=sys.stderr)
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
