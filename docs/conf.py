"""Sphinx configuration of the graspregion documentation.

Build: ``pip install -e ".[docs]" && sphinx-build -W -b html docs docs/_build/html``.

Two pages are generated at build time, so that they cannot drift from the code: the tolerance
table (from :data:`graspregion.tolerances.TOLERANCES`) and the notebooks (copied from
``../notebooks`` and executed by myst-nb).
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))

import graspregion  # noqa: E402

project = "graspregion"
author = "graspregion developers"
copyright = "2026, graspregion developers"
release = graspregion.__version__
version = release

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
]
source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "jupyter_execute"]
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# Notebooks are stored without outputs and executed at every build, with the inline backend
# (GRASPREGION_DOCS_EXECUTE=off skips that while editing the prose).
nb_execution_mode = os.environ.get("GRASPREGION_DOCS_EXECUTE", "force")
nb_execution_timeout = 900
nb_execution_raise_on_error = True
nb_merge_streams = True

autodoc_default_options = {"members": True, "show-inheritance": True, "member-order": "bysource"}
autodoc_typehints = "description"
autodoc_inherit_docstrings = True
autosummary_generate = False
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False

html_theme = "alabaster"
html_title = f"graspregion {release}"
html_static_path: list[str] = []

NOTEBOOKS = ROOT / "notebooks"
GENERATED = HERE / "_generated"


def _tolerance_table() -> str:
    from graspregion.tolerances import TOLERANCES

    lines = [
        "| constant | value | relative to | what it decides |",
        "| --- | --- | --- | --- |",
    ]
    for tolerance in TOLERANCES:
        meaning = tolerance.meaning.replace("|", "\\|")
        lines.append(f"| `{tolerance.name}` | {tolerance.value:g} | {tolerance.relative_to} | {meaning} |")
    return "\n".join(lines) + "\n"


def _backend_table() -> str:
    from graspregion.solvers import BACKENDS

    lines = [
        "| backend | LP rank | QP rank | conic rank | extra | known weaknesses |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for name, record in BACKENDS.items():
        ranks = [str(record.ranks.get(kind, "-")) for kind in ("lp", "qp", "conic")]
        extra = f"`{record.extra}`" if record.extra else "(always installed)"
        weaknesses = "; ".join(f"{kind}: {text}" for kind, text in record.weaknesses.items()) or "-"
        lines.append(f"| `{name}` | {' | '.join(ranks)} | {extra} | {weaknesses.replace('|', '/')} |")
    return "\n".join(lines) + "\n"


def _api_overview() -> str:
    import graspregion.plot

    lines = ["| name | what it is |", "| --- | --- |"]
    for package in (graspregion, graspregion.plot):
        for name in package.__all__:
            obj = getattr(package, name)
            module = getattr(obj, "__module__", package.__name__)
            summary = (getattr(obj, "__doc__", "") or "").strip().splitlines()
            first = summary[0] if summary and not isinstance(obj, tuple | str) else ""
            role = "class" if isinstance(obj, type) else "func" if callable(obj) else "data"
            target = f"{module}.{name}" if role != "data" else f"{package.__name__}.{name}"
            lines.append(f"| {{py:{role}}}`{package.__name__}.{name} <{target}>` | {first.replace('|', '/')} |")
    return "\n".join(lines) + "\n"


def _generate(app: object) -> None:
    GENERATED.mkdir(exist_ok=True)
    (GENERATED / "tolerances.md").write_text(_tolerance_table())
    (GENERATED / "backends.md").write_text(_backend_table())
    (GENERATED / "api_overview.md").write_text(_api_overview())
    target = HERE / "notebooks"
    target.mkdir(exist_ok=True)
    for notebook in sorted(NOTEBOOKS.glob("*.ipynb")):
        shutil.copyfile(notebook, target / notebook.name)


def setup(app: object) -> None:
    """Generate the tables and copy the notebooks before each build."""
    app.connect("builder-inited", _generate)  # type: ignore[attr-defined]
