"""``graspregion demo``: the paper's Section 6 example, recomputed, in readable tables.

Every number below is computed, not copied. Where the paper's printed numbers differ from the
verified ones, the text says so (see also the README's "Where the paper differs").
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._table import fixed_point, format_matrix, format_table
from .analysis import analyze
from .exceptions import InvalidInput
from .forces import force_cone, min_norm_forces
from .paper import PAPER_MU, paper_polygon
from .screening import equilibrium_margin

__all__ = ["PAPER_FIGURES", "paper_demo", "write_paper_figures"]


def _paper_edges(edges: tuple[int, ...]) -> str:
    return "-".join(str(e + 1) for e in edges)


def _hyperplane_text(a: NDArray[np.float64], b: float, edges: tuple[int, ...]) -> str:
    terms = " + ".join(f"{coef:.3f} l{e + 1}" for coef, e in zip(a, edges, strict=True) if abs(coef) > 1e-12)
    return f"{terms} = {-b:.3f}"


def paper_demo() -> str:
    """The text printed by ``graspregion demo``."""
    polygon = paper_polygon()
    mu = PAPER_MU
    out: list[str] = []
    say = out.append

    say("graspregion demo: the paper's Section 6 example, recomputed")
    say("Edges are 0-based here; the paper's edge k is our edge k-1. Paper labels are shown as 'paper 2-4'.")
    say("")
    say(f"Object (Fig. 4): {polygon.num_edges} vertices, counterclockwise, area {polygon.area:g}, mu = {mu:g}")
    cones = polygon.friction_edges(mu)
    rows: list[tuple[object, ...]] = []
    for i in range(polygon.num_edges):
        r0, t, n = polygon.edge_starts[i], polygon.edge_directions[i], polygon.inward_normals[i]
        rows.append(
            (
                i,
                i + 1,
                _vec(r0),
                _vec(t),
                f"{polygon.edge_lengths[i]:.3f}",
                _vec(n),
                _vec(cones[i, 0]),
                _vec(cones[i, 1]),
            )
        )
    say(format_table(["edge", "paper", "r0", "t", "L", "inward n", "e_i1", "e_i2"], rows))
    say("")

    analyses = {}
    for fingers in (2, 3):
        analysis = analyze(polygon, fingers, mu)
        analyses[fingers] = analysis
        say(f"Candidates for {fingers} fingers (Section 6.1, eq. 4):")
        rows = []
        for candidate in analysis.candidates:
            margin = equilibrium_margin(candidate.contacts.friction_matrix)
            rows.append(
                (
                    candidate.edges,
                    _paper_edges(candidate.edges),
                    candidate.span_vectors.shape[1],
                    f"{candidate.region.volume:.4f}",
                    f"{margin:.1e}",
                )
            )
        say(format_table(["edges", "paper", "J", "region volume", "LP margin"], rows))
        say("  rejected: " + (", ".join(f"{e} (paper {_paper_edges(e)})" for e in analysis.rejected) or "none"))
        say("")
    say("  Note: the paper lists only 1-3 and 2-4 as 2-finger candidates. Edges 2-3 (our 1,2) also pass:")
    say("  they meet at 45 degrees at vertex (13, 2), less than twice the friction angle (2 x 26.57 degrees),")
    say("  so a pinch across that corner balances, and its region has positive area (volume above).")
    say("")

    two = analyses[2].candidate((1, 3))
    three = analyses[3].candidate((0, 1, 3))
    say("Span vectors H for edges 1,3 (paper 2-4, eq. 27); rows k21 k22 k41 k42:")
    say(format_matrix(two.span_vectors, row_labels=["k21", "k22", "k41", "k42"]))
    say("Span vectors H for edges 0,1,3 (paper 1-2-4, eq. 29); rows k11 .. k42:")
    say(format_matrix(three.span_vectors, row_labels=["k11", "k12", "k21", "k22", "k41", "k42"]))
    say("  Each column is scaled to a largest entry of 1. The paper's 4th column (1.333, 0, 0, 1.667, 1, 0)")
    say("  is the same ray scaled by 1.667.")
    say("")

    say("Boundary hyperplanes g_j(l) = 0 (eq. 19):")
    for candidate, equations in ((two, "33-34"), (three, "36-39")):
        region = candidate.region
        say(f"  edges {candidate.edges} (paper {_paper_edges(candidate.edges)}, eq. {equations}):")
        for j in range(region.moment_A.shape[1]):
            say(f"    p{j + 1}: {_hyperplane_text(region.moment_A[:, j], region.moment_b[j], candidate.edges)}")
    say("  The paper's eq. 39 (1.192 l1 + 1.491 l2 + 0.894 l4 = 9.091) is p4 scaled by 5/3, but its constant")
    say("  should be 5/3 x 5.456 = 9.093; that slip is why eq. 43 prints 6.098 and 2.099 for 6.1 and 2.1.")
    say("")

    say("Region of edges 1,3 (paper 2-4, eq. 35): vertices (l2, l4):")
    for piece in two.region.pieces:
        say(format_matrix(piece.vertices, row_labels=[f"v{k + 1}" for k in range(len(piece.vertices))]))
    say(f"  area {two.region.volume:g} of the {two.region.box_volume:g} box")
    say("")

    say("Pieces V_qr of edges 0,1,3 (paper 1-2-4, eq. 40-43), vertices (l1, l2, l4):")
    pieces = {piece.label: piece for piece in three.region.pieces}
    say(f"  V_12^1: {'empty' if 'V_12^1' not in pieces else 'non-empty'} (eq. 40)")
    for label, note in (
        ("V_12^2", "eq. 41; the paper's text says 8 vertices, its garbled matrix holds these 10"),
        ("V_34^1", "eq. 42"),
        ("V_34^2", "eq. 43; the garbled matrix de-interleaves to these 8"),
    ):
        piece = pieces[label]
        say(f"  {label} ({len(piece.vertices)} vertices, {note}):")
        say(format_matrix(piece.vertices, row_labels=[f"v{k + 1}" for k in range(len(piece.vertices))], indent="    "))
    region = three.region
    volume = f"region volume {region.volume:.6g} of the {region.box_volume:g} box"
    say(f"  {len(region.pieces)} non-empty pieces in all; {volume}")
    say("")

    l_a = pieces["V_34^2"].vertices.mean(axis=0)
    l_b = np.array([1.0, 8.0, 5.0])
    l_a_text = ", ".join(f"{v:.3f}" for v in l_a)
    say(f"l_a = mean of the vertices of V_34^2 (eq. 45) = ({l_a_text}): graspable = {region.contains(l_a)}")
    say("  (the paper prints l2 = 6.191, averaging its rounded 6.098 and 2.099)")
    say(f"l_b = (1, 8, 5) (eq. 47): graspable = {region.contains(l_b)}")
    say("")
    cone = force_cone(polygon, three.edges, l_a, mu)
    say(f"Force cone at l_a (eq. 46): {cone.shape[1]} generators, columns scaled to unit norm; rows f1x .. f4y:")
    say(format_matrix(cone, row_labels=["f1x", "f1y", "f2x", "f2y", "f4x", "f4y"]))
    say("  The paper's columns are the same rays (in the order 4, 3, 2, 1 here) at other scales.")
    forces = min_norm_forces(polygon, three.edges, l_a, mu)
    say("Minimum-norm forces at l_a (every normal force >= 1, no external wrench):")
    say(format_matrix(forces, row_labels=["f1", "f2", "f4"]))
    return "\n".join(out)


def _vec(v: NDArray[np.float64]) -> str:
    return "(" + ", ".join(fixed_point(float(x), 3) for x in v) + ")"


#: The paper's figures that ``graspregion demo --plot-dir`` writes, by file name.
PAPER_FIGURES = (
    "fig4_object.png",
    "fig5_region_2_fingers.png",
    "fig6_on_object.png",
    "fig8_region_3_fingers.png",
    "fig9_grasp_la.png",
    "fig11_grasp_lb.png",
)


def write_paper_figures(directory: str | Path) -> list[Path]:
    """Write the paper's Fig. 4, 5, 6, 8, 9 and 11, recomputed, as PNG files in ``directory``.

    Returns
    -------
    The paths written, in the order of :data:`PAPER_FIGURES`.
    """
    import matplotlib.pyplot as plt

    from . import plot
    from .io import write_figure

    folder = Path(directory)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exn:
        raise InvalidInput(f"cannot create --plot-dir {directory}: {exn.strerror or exn}") from None
    polygon = paper_polygon()
    mu = PAPER_MU
    two = analyze(polygon, 2, mu).candidate((1, 3))
    three = analyze(polygon, 3, mu).candidate((0, 1, 3))
    pieces = {piece.label: piece for piece in three.region.pieces}
    l_a = pieces["V_34^2"].vertices.mean(axis=0)
    l_b = np.array([1.0, 8.0, 5.0])
    paper_labels = [f"{i} (paper {i + 1})" for i in range(polygon.num_edges)]

    def single(draw, name: str, title: str, size: tuple[float, float] = (6.4, 4.8)) -> Path:
        figure, ax = plt.subplots(figsize=size, layout="constrained")
        draw(ax)
        ax.set_title(title, fontsize=10)
        path = folder / name
        write_figure(figure, path)
        plt.close(figure)
        return path

    paths = [
        single(
            lambda ax: plot.plot_polygon(polygon, ax, mu=mu, edge_labels=paper_labels),
            PAPER_FIGURES[0],
            "Fig. 4: the object, inward normals and friction cones ($\\mu$ = 0.5)",
        ),
        single(
            lambda ax: plot.plot_region(two.region, ax),
            PAPER_FIGURES[1],
            "Fig. 5: graspable positions of 2 fingers on edges 1, 3 (paper 2-4)",
        ),
        single(
            lambda ax: plot.plot_on_object(two, ax),
            PAPER_FIGURES[2],
            "Fig. 6: graspable stretches on edges 1, 3 (paper 2-4), with pairs",
        ),
    ]

    region = three.region
    count = len(region.pieces) + 1
    columns = 4
    rows = -(-count // columns)
    figure = plt.figure(figsize=(4.2 * columns, 4.0 * rows), layout="constrained")
    ax = figure.add_subplot(rows, columns, 1, projection="3d")
    plot.plot_region(region, ax)
    ax.set_title(f"union $V_l$: volume {region.volume:.4g}", fontsize=9)
    _drop_legend(ax)
    for k, piece in enumerate(region.pieces, start=2):
        ax = figure.add_subplot(rows, columns, k, projection="3d")
        plot.plot_region(region, ax, pieces=[k - 2])
        ax.set_title(f"{piece.tex_label}: {piece.dim}-D, volume {piece.volume:.3g}", fontsize=9)
        _drop_legend(ax)
    figure.suptitle("Fig. 8: graspable positions of 3 fingers on edges 0, 1, 3 (paper 1-2-4), and each piece")
    paths.append(folder / PAPER_FIGURES[3])
    write_figure(figure, paths[-1])
    plt.close(figure)

    paths.append(
        single(
            lambda ax: plot.plot_grasp(polygon, three.edges, l_a, mu, ax),
            PAPER_FIGURES[4],
            "Fig. 9-10: placement $l_a$ (eq. 45) and its minimum-norm finger forces",
        )
    )
    paths.append(
        single(
            lambda ax: plot.plot_grasp(polygon, three.edges, l_b, mu, ax),
            PAPER_FIGURES[5],
            "Fig. 11: placement $l_b$ (eq. 47) is not graspable",
        )
    )
    return paths


def _drop_legend(ax: Any) -> None:
    legend = ax.get_legend()
    if legend is not None:
        legend.remove()
