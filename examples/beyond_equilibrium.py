"""Force closure, grasp quality, an independent box and the best placements on the paper's object.

Writes ``examples/figures/beyond_equilibrium.png`` (the README's figure for "Beyond the paper"):

    python examples/beyond_equilibrium.py [OUT.png]
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import graspregion as gr  # noqa: E402
from graspregion import plot  # noqa: E402

MU = 0.5
EDGES = (1, 3)


def main(out: Path) -> None:
    """Compute everything for the paper's object and write the 2 x 2 figure to ``out``."""
    polygon = gr.Polygon([(2, 7), (2, 2), (13, 2), (8, 7)])
    candidate = gr.analyze(polygon, 2, MU).candidate(EDGES)
    box = candidate.independent_regions(closure=True)
    best = gr.optimal_placement(polygon, candidate, objective="epsilon-l1")
    least = gr.optimal_placement(polygon, candidate, objective="min-force")

    figure, ((left, middle), (right, grasp)) = plt.subplots(2, 2, figsize=(13, 9.5))
    plot.quality_map(polygon, candidate, ax=left, measure="epsilon-l1", resolution=80)
    left.plot(*best.placement, marker="*", ms=16, color="white", mec="black", ls="", label="largest epsilon")
    left.plot(*least.placement, marker="o", ms=9, color="white", mec="black", ls="", label="least grip force")
    left.legend(loc="upper right", fontsize=7)
    plot.plot_box(candidate.region, box, ax=middle)
    plot.plot_box_on_object(polygon, box, ax=right)
    plot.plot_grasp(polygon, EDGES, best.placement, MU, ax=grasp)
    grasp.set_title(f"The grasp of largest epsilon-l1 ({best.value:.3g}), minimum-norm forces")
    figure.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, dpi=110)
    print(f"box {box.lower.round(3).tolist()} .. {box.upper.round(3).tolist()}, volume {box.volume:.4g}")
    print(
        f"largest epsilon-l1 {best.value:.4g} (+- {best.certified_gap:.1g}) at l = {best.placement.round(3).tolist()}"
    )
    print(f"least grip |F| = {least.value:.4g} at l = {least.placement.round(3).tolist()}")
    print(f"wrote {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent / "figures" / "beyond_equilibrium.png")
