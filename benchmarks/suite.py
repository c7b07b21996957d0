"""The solver benchmark: run problem sets through backends, store CSV, report markdown and plots.

Metrics per problem set and backend (in the spirit of qpbenchmark):

- **success rate**: the backend reported an (accurate) optimum;
- **correct rate**: the answer matches the exact one (:class:`benchmarks.problems.Problem`), not
  just the status;
- **median and 95th-percentile time** (build plus solve), over every problem, failures included
  at the time they took;
- **shifted geometric mean** of the time in microseconds, ``exp(mean(log(t + s))) - s`` with
  shift ``s = 10`` microseconds;
- **build and solve time** medians where the backend separates them.
"""

from __future__ import annotations

import csv
import math
import sys
import time
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from . import backends as backend_module
from .machine import describe
from .problems import LP_SETS, QP_SETS, SETS, build

SHIFT_US = 10.0
FIELDS = [
    "set",
    "problem",
    "backend",
    "edges",
    "fingers",
    "success",
    "correct",
    "status",
    "build_us",
    "solve_us",
    "total_us",
    "objective",
    "exact",
]


def _progress(done: int, total: int, label: str, started: float) -> None:
    width = 30
    filled = int(width * done / max(total, 1))
    elapsed = time.perf_counter() - started
    sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} {label[:40]:<40} {elapsed:6.1f}s")
    if done == total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def run(
    sets: Iterable[str] = SETS,
    backends: Iterable[str] | None = None,
    *,
    per_set: int = 120,
    output: Path | None = None,
    progress: bool = True,
) -> list[dict[str, object]]:
    """Solve each problem of ``sets`` with each applicable backend; return (and write) the rows."""
    chosen_sets = tuple(sets)
    unknown = set(chosen_sets) - set(SETS)
    if unknown:
        raise ValueError(f"unknown problem sets {sorted(unknown)}; choose from {', '.join(SETS)}")
    problems = build(chosen_sets, per_set=per_set)
    lp, qp = backend_module.lp_backends(), backend_module.qp_backends()
    wanted = set(backends) if backends is not None else set(lp) | set(qp)
    missing = wanted - set(lp) - set(qp)
    if missing:
        raise ValueError(
            f"unknown or uninstalled backends {sorted(missing)}; installed: {', '.join(sorted(lp) + sorted(qp))}"
        )
    jobs = [
        (problem, name, function)
        for problem in problems
        for name, function in (qp if problem.set in QP_SETS else lp).items()
        if name in wanted
    ]
    rows: list[dict[str, object]] = []
    started = time.perf_counter()
    for k, (problem, name, function) in enumerate(jobs, start=1):
        outcome = function(problem.data)
        correct = bool(outcome.success and np.isfinite(outcome.objective) and problem.is_correct(outcome.objective))
        rows.append(
            {
                "set": problem.set,
                "problem": problem.name,
                "backend": name,
                "edges": problem.edges,
                "fingers": problem.fingers,
                "success": int(outcome.success),
                "correct": int(correct),
                "status": outcome.status,
                "build_us": 1e6 * outcome.build_time,
                "solve_us": 1e6 * outcome.solve_time,
                "total_us": 1e6 * outcome.total_time,
                "objective": outcome.objective,
                "exact": problem.exact
                if problem.exact is not None
                else ("feasible" if problem.decision else "infeasible"),
            }
        )
        if progress and (k % 20 == 0 or k == len(jobs)):
            _progress(k, len(jobs), f"{problem.set} / {name}", started)
    if output is not None:
        output.parent.mkdir(parents=True, exist_ok=True)
        with output.open("w", newline="", encoding="utf-8") as stream:
            writer = csv.DictWriter(stream, fieldnames=FIELDS)
            writer.writeheader()
            writer.writerows(rows)
    return rows


def read(path: Path) -> list[dict[str, object]]:
    with path.open(encoding="utf-8") as stream:
        return list(csv.DictReader(stream))


def shifted_geometric_mean(times_us: np.ndarray, shift: float = SHIFT_US) -> float:
    return float(math.exp(np.mean(np.log(np.asarray(times_us) + shift))) - shift)


def summarise(rows: list[dict[str, object]]) -> list[dict[str, object]]:
    groups: dict[tuple[str, str], list[dict[str, object]]] = {}
    for row in rows:
        groups.setdefault((str(row["set"]), str(row["backend"])), []).append(row)
    table = []
    order = {name: k for k, name in enumerate(SETS)}
    for (problem_set, backend), items in sorted(groups.items(), key=lambda kv: (order.get(kv[0][0], 99), kv[0][1])):
        total = np.array([float(r["total_us"]) for r in items])
        build = np.array([float(r["build_us"]) for r in items])
        solve = np.array([float(r["solve_us"]) for r in items])
        table.append(
            {
                "set": problem_set,
                "backend": backend,
                "problems": len(items),
                "success": np.mean([int(r["success"]) for r in items]),
                "correct": np.mean([int(r["correct"]) for r in items]),
                "median_us": float(np.median(total)),
                "p95_us": float(np.percentile(total, 95)),
                "sgm_us": shifted_geometric_mean(total),
                "build_us": float(np.median(build)),
                "solve_us": float(np.median(solve)),
            }
        )
    return table


def report(rows: list[dict[str, object]], directory: Path, *, command: str) -> Path:
    """Write ``solvers.md`` and the plots into ``directory``; return the markdown path."""
    directory.mkdir(parents=True, exist_ok=True)
    table = summarise(rows)
    lines = [
        "# Solver benchmark",
        "",
        f"Command: `{command}`",
        "",
        f"Machine: {describe()}",
        "",
        "Times are per problem, build plus solve, in microseconds, over every problem (failures",
        f"included at the time they took). SGM: shifted geometric mean with a shift of {SHIFT_US:g} us.",
        "Correct: the answer matches the exact one, not just the status.",
        "",
    ]
    for problem_set in SETS:
        block = [t for t in table if t["set"] == problem_set]
        if not block:
            continue
        lines += [
            f"## {problem_set} ({block[0]['problems']} problems)",
            "",
            "| backend | success | correct | median (us) | p95 (us) | SGM (us) | build (us) | solve (us) |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for t in sorted(block, key=lambda t: (-float(t["correct"]), float(t["sgm_us"]))):
            lines.append(
                f"| {t['backend']} | {100 * float(t['success']):.0f}% | {100 * float(t['correct']):.0f}% | "
                f"{float(t['median_us']):.0f} | {float(t['p95_us']):.0f} | {float(t['sgm_us']):.0f} | "
                f"{float(t['build_us']):.0f} | {float(t['solve_us']):.0f} |"
            )
        lines.append("")
    lines += ["![runtimes](solvers_runtimes.png)", "", "![cost against size](solvers_scaling.png)", ""]
    path = directory / "solvers.md"
    path.write_text("\n".join(lines), encoding="utf-8")
    _plots(rows, directory)
    return path


def _plots(rows: list[dict[str, object]], directory: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    present = [s for s in SETS if any(r["set"] == s for r in rows)]
    figure, axes = plt.subplots(len(present), 1, figsize=(10, 2.6 * len(present)), layout="constrained", squeeze=False)
    for ax, problem_set in zip(axes[:, 0], present, strict=True):
        names = sorted({str(r["backend"]) for r in rows if r["set"] == problem_set})
        data = [
            [float(r["total_us"]) for r in rows if r["set"] == problem_set and r["backend"] == name] for name in names
        ]
        ax.boxplot(data, vert=False, tick_labels=names, showfliers=False)
        ax.set_xscale("log")
        ax.set_title(f"{problem_set}: time per problem", fontsize=10)
        ax.set_xlabel("build + solve time (us)")
    figure.savefig(directory / "solvers_runtimes.png", dpi=110)
    plt.close(figure)

    figure, axes = plt.subplots(1, 2, figsize=(12, 4.2), layout="constrained")
    lp_rows = [r for r in rows if r["set"] in LP_SETS]
    for ax, key, label in ((axes[0], "edges", "number of edges d"), (axes[1], "fingers", "number of fingers n")):
        for k, name in enumerate(sorted({str(r["backend"]) for r in lp_rows})):
            mine = [r for r in lp_rows if r["backend"] == name]
            sizes = sorted({int(r[key]) for r in mine})
            medians = [np.median([float(r["total_us"]) for r in mine if int(r[key]) == size]) for size in sizes]
            ax.plot(sizes, medians, marker="o", label=name, color=plt.cm.tab20(k % 20))
        ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("median time per LP (us)")
        ax.set_title(f"LP cost against {label}", fontsize=10)
    axes[1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    figure.savefig(directory / "solvers_scaling.png", dpi=110)
    plt.close(figure)


def compact_tables(rows: list[dict[str, object]]) -> str:
    """Backends against problem sets, each cell "correct % / shifted geometric mean (us)"."""
    table = summarise(rows)
    out = []
    for family, sets in (("LP", LP_SETS), ("QP", QP_SETS)):
        present = [s for s in sets if any(t["set"] == s for t in table)]
        if not present:
            continue
        backends = sorted({str(t["backend"]) for t in table if t["set"] in present})
        cells = {(str(t["set"]), str(t["backend"])): t for t in table}

        def key(name: str, present: list[str] = present, cells: dict = cells) -> tuple[float, float]:
            mine = [cells[(s, name)] for s in present if (s, name) in cells]
            return (
                -float(np.mean([float(t["correct"]) for t in mine])),
                float(np.mean([float(t["sgm_us"]) for t in mine])),
            )

        out += [f"| {family} backend | " + " | ".join(present) + " |", "| --- |" + " --- |" * len(present)]
        for name in sorted(backends, key=key):
            row = []
            for s in present:
                t = cells.get((s, name))
                row.append("-" if t is None else f"{100 * float(t['correct']):.0f}% / {float(t['sgm_us']):.0f}")
            out.append(f"| {name} | " + " | ".join(row) + " |")
        out.append("")
    return "\n".join(out)
