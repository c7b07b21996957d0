"""Make the example dataset of real shapes, ``examples/shapes/*.json``, from shapes that ship in packages.

Images come from scikit-image's bundled data (the horse silhouette, the cameraman, a coin, the
Shepp-Logan phantom's outline), through :func:`graspregion.shapes.from_mask`, in pixel units with
y up; meshes are trimesh primitives cut by planes, through
:func:`graspregion.shapes.from_mesh_section`, in the mesh's units. Every outline is simplified
to a few sizes with :meth:`graspregion.Polygon.simplified`. Needs the ``shapes`` extra::

    python examples/make_shapes.py [OUT_DIR]   # default: examples/shapes next to this script

The output is deterministic: running it again rewrites the same bytes (coordinates are rounded
to 6 decimals, and every file is checked to load as a polygon that ``graspregion.analyze(...,
3, mu)`` accepts). ``tests/test_shapes.py`` regenerates the files and compares them.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import trimesh
from scipy import ndimage
from skimage import data, filters, measure, segmentation

import graspregion as gr
from graspregion.shapes import from_mask, from_mesh_section

HERE = Path(__file__).resolve().parent
DECIMALS = 6


# ----------------------------------------------------------------------------------- images
def horse_mask() -> np.ndarray:
    """The horse is the black (False) part of ``skimage.data.horse()``."""
    return ~data.horse()


def cameraman_mask() -> np.ndarray:
    """The cameraman, his camera and tripod: the dark part of ``skimage.data.camera()`` (Otsu threshold)."""
    image = data.camera()
    return image < filters.threshold_otsu(image)


def coin_mask() -> np.ndarray:
    """The largest coin of ``skimage.data.coins()``: Otsu threshold, holes filled, coins on the border dropped."""
    image = data.coins()
    coins = segmentation.clear_border(ndimage.binary_fill_holes(image > filters.threshold_otsu(image)))
    labels = measure.label(coins)
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    return labels == int(np.argmax(sizes))


def phantom_mask() -> np.ndarray:
    """The skull outline of the Shepp-Logan phantom (``skimage.data.shepp_logan_phantom()``), filled."""
    return data.shepp_logan_phantom() > 0.5


# ----------------------------------------------------------------------------------- meshes
def vase() -> trimesh.Trimesh:
    """A solid of revolution: a vase profile (radius, height) turned about the z axis."""
    profile = [(0.0, 0.0), (1.0, 0.0), (1.5, 1.0), (1.6, 1.6), (1.2, 2.6), (0.6, 3.2), (0.9, 4.0), (0.0, 4.0)]
    return trimesh.creation.revolve(profile, sections=64)


def section(mesh: Callable[[], trimesh.Trimesh], origin, normal, **simplify) -> Callable[[], gr.Polygon]:
    """Make the mesh when asked, and take its section by the plane (``simplify``: max_edges or tolerance)."""
    return lambda: from_mesh_section(mesh(), origin, normal, **simplify).polygon


def image(mask: Callable[[], np.ndarray], **simplify) -> Callable[[], gr.Polygon]:
    """Make the mask when asked, and take the outline of its largest component (``simplify``: as in from_mask)."""
    return lambda: from_mask(mask(), **simplify)


#: file stem -> (name, mu, how the polygon is made)
SHAPES: dict[str, tuple[str, float, Callable[[], gr.Polygon]]] = {
    "horse_12": ("skimage.data.horse() silhouette, 12 edges", 0.5, image(horse_mask, max_edges=12)),
    "horse_20": ("skimage.data.horse() silhouette, 20 edges", 0.5, image(horse_mask, max_edges=20)),
    "horse_40": ("skimage.data.horse() silhouette, 40 edges", 0.5, image(horse_mask, max_edges=40)),
    "horse_80": ("skimage.data.horse() silhouette, 80 edges", 0.5, image(horse_mask, max_edges=80)),
    "cameraman_24": ("skimage.data.camera() cameraman and tripod, 24 edges", 0.6, image(cameraman_mask, max_edges=24)),
    "cameraman_60": ("skimage.data.camera() cameraman and tripod, 60 edges", 0.6, image(cameraman_mask, max_edges=60)),
    "coin_16": ("skimage.data.coins() largest coin, 16 edges", 0.3, image(coin_mask, max_edges=16)),
    "phantom_tol2px": (
        "skimage.data.shepp_logan_phantom() skull outline, within 2 pixels",
        0.4,
        image(phantom_mask, tolerance=2.0),
    ),
    "cube_hexagon": (
        "unit cube cut through its centre normal to a diagonal (a regular hexagon)",
        0.5,
        section(lambda: trimesh.creation.box(extents=[1.0, 1.0, 1.0]), [0, 0, 0], [1, 1, 1]),
    ),
    "box_pentagon": (
        "2 x 3 x 4 box cut by the plane x + y + z = 1 (a pentagon)",
        0.5,
        section(lambda: trimesh.creation.box(extents=[2.0, 3.0, 4.0]), [0.5, 0.5, 0.0], [1, 1, 1]),
    ),
    "capsule_oblique_24": (
        "capsule (radius 0.7, height 3) cut obliquely, 24 edges",
        0.5,
        section(lambda: trimesh.creation.capsule(height=3.0, radius=0.7), [0, 0, 0.4], [1, 0, 0.6], max_edges=24),
    ),
    "cone_oblique_20": (
        "cone (radius 1, height 2) cut obliquely (an ellipse), 20 edges",
        0.4,
        section(
            lambda: trimesh.creation.cone(radius=1.0, height=2.0, sections=64), [0, 0, 0.5], [0.3, 0, 1], max_edges=20
        ),
    ),
    "torus_exterior_16": (
        "torus (radii 2 and 0.5) cut across its axis: the outer circle of the annulus, 16 edges",
        0.5,
        section(
            lambda: trimesh.creation.torus(major_radius=2.0, minor_radius=0.5), [0, 0, 0.2], [0, 0, 1], max_edges=16
        ),
    ),
    "vase_axial": (
        "vase (a revolved profile) cut through its axis",
        0.6,
        section(vase, [0, 0, 0], [0, -1, 0]),
    ),
}


def problem(stem: str) -> dict:
    """The problem file's contents for one shape, rounded and checked."""
    name, mu, make = SHAPES[stem]
    polygon = make()
    vertices = np.round(polygon.vertices, DECIMALS) + 0.0  # + 0.0 turns -0.0 into 0.0
    checked = gr.Polygon(vertices)  # rounding must keep it a valid polygon
    gr.analyze(checked, 3, mu)
    return {"name": name, "mu": mu, "vertices": vertices.tolist()}


def dumps(contents: dict) -> str:
    """JSON with one vertex a line, so that diffs of the files read well."""
    rows = ",\n".join(f"    [{x!r}, {y!r}]" for x, y in contents["vertices"])
    head = f'{{\n  "name": {json.dumps(contents["name"])},\n  "mu": {contents["mu"]!r},\n'
    return head + f'  "vertices": [\n{rows}\n  ]\n}}\n'


def main(out_dir: Path) -> list[Path]:
    """Write every shape to ``out_dir/<stem>.json``; return the paths written."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for stem in SHAPES:
        path = out_dir / f"{stem}.json"
        path.write_text(dumps(problem(stem)))
        written.append(path)
    return written


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "shapes"
    for path in main(target):
        print(path)
