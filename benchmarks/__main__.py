"""``python -m benchmarks``: the solver benchmark and the speed targets.

python -m benchmarks run [--sets ...] [--backends ...] [--per-set N] [--out results/solvers.csv]
python -m benchmarks report [--csv results/solvers.csv] [--out results]
python -m benchmarks targets [--out results/targets.md]
python -m benchmarks scanning [--out results]
python -m benchmarks beyond [--out results/beyond.md]   # force closure, boxes, placement
python -m benchmarks whole-object [--out results/whole_object.md]   # issue 12: whole objects, CLI, pycddlib
python -m benchmarks forces [--out results/forces.md]   # issue 13: minimum-norm forces against hand-written DAQP
python -m benchmarks batch [--out results/batch.md]   # issue 14: datasets on Dask, 1 and 2 workers
python -m benchmarks smoke        # seconds: the harness works and fast paths agree with LPs
python -m benchmarks qp-default   # how the default QP backend was chosen
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"


def _command() -> str:
    return "python -m benchmarks " + " ".join(shlex.quote(a) for a in sys.argv[1:])


def main(argv: list[str] | None = None) -> int:
    from .problems import SETS

    parser = argparse.ArgumentParser(prog="python -m benchmarks", description="graspregion benchmarks")
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="run problem sets through backends and store CSV")
    run.add_argument("--sets", nargs="+", default=list(SETS), choices=SETS)
    run.add_argument("--backends", nargs="+", help="backend names (default: all installed)")
    run.add_argument("--per-set", type=int, default=120)
    run.add_argument("--out", type=Path, default=RESULTS / "solvers.csv")
    report = commands.add_parser("report", help="markdown table and plots from a CSV")
    report.add_argument("--csv", type=Path, default=RESULTS / "solvers.csv")
    report.add_argument("--out", type=Path, default=RESULTS)
    report.add_argument("--quote", default=None, help="the run command to quote in the report")
    targets = commands.add_parser("targets", help="measure the speed targets")
    targets.add_argument("--out", type=Path, default=RESULTS / "targets.md")
    targets.add_argument("--quick", action="store_true")
    scanning = commands.add_parser("scanning", help="the analytic method against scanning")
    scanning.add_argument("--out", type=Path, default=RESULTS)
    scanning.add_argument("--quick", action="store_true")
    beyond = commands.add_parser("beyond", help="force closure, boxes and placement against sampling")
    beyond.add_argument("--out", type=Path, default=RESULTS / "beyond.md")
    beyond.add_argument("--quick", action="store_true")
    whole = commands.add_parser("whole-object", help="whole-object volumes, the command line and pycddlib")
    whole.add_argument("--out", type=Path, default=RESULTS / "whole_object.md")
    whole.add_argument("--quick", action="store_true")
    forces = commands.add_parser("forces", help="minimum-norm forces against the same QP written by hand")
    forces.add_argument("--out", type=Path, default=RESULTS / "forces.md")
    forces.add_argument("--quick", action="store_true")
    batch = commands.add_parser("batch", help="datasets on Dask: speed-up from 1 to 2 workers, overhead, memory")
    batch.add_argument("--out", type=Path, default=RESULTS / "batch.md")
    batch.add_argument("--quick", action="store_true")
    commands.add_parser("smoke", help="a seconds-long check of the harness and the fast paths")
    commands.add_parser("qp-default", help="compare QP backends on the force QPs")
    args = parser.parse_args(argv)

    if args.command == "run":
        from . import suite

        rows = suite.run(args.sets, args.backends, per_set=args.per_set, output=args.out)
        print(f"{len(rows)} solves written to {args.out}")
    elif args.command == "report":
        from . import suite

        rows = suite.read(args.csv)
        path = suite.report(
            rows, args.out, command=args.quote or "python -m benchmarks run && python -m benchmarks report"
        )
        print(path.read_text())
    elif args.command in ("targets", "beyond", "whole-object", "forces", "batch"):
        import importlib

        module = importlib.import_module(f".{args.command.replace('-', '_')}", __package__)
        text = module.markdown(module.measure(quick=args.quick), _command())
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
        print(text)
    elif args.command == "scanning":
        from . import scanning as module

        scans, exact = module.measure(quick=args.quick)
        args.out.mkdir(parents=True, exist_ok=True)
        text = module.markdown(scans, exact, _command())
        (args.out / "scanning.md").write_text(text)
        module.plot(scans, exact, args.out / "scanning.png")
        print(text)
    elif args.command == "smoke":
        from .smoke import smoke

        return smoke()
    elif args.command == "qp-default":
        from .qp_default import main as qp_main

        qp_main([])
    return 0


if __name__ == "__main__":
    sys.exit(main())
