"""The documentation covers every public name and every tolerance, and its pages are all reachable.

The build itself (sphinx-build -W) runs in CI (.ci/run); these checks need no Sphinx.
"""

import re
from pathlib import Path

import graspregion as gr
import graspregion.plot
from graspregion.tolerances import TOLERANCES

DOCS = Path(__file__).resolve().parents[1] / "docs"


def documented_modules():
    return set(re.findall(r"\.\. automodule:: ([\w.]+)", (DOCS / "api.md").read_text()))


def test_every_public_name_is_defined_in_a_documented_module():
    modules = documented_modules()
    for package in (gr, graspregion.plot):
        for name in package.__all__:
            obj = getattr(package, name)
            module = getattr(obj, "__module__", None) if not isinstance(obj, tuple | str) else package.__name__
            assert module in modules or module == "graspregion._combinations", (package.__name__, name, module)


def test_every_module_with_public_names_is_in_the_api_reference():
    import importlib
    import pkgutil

    modules = documented_modules()
    for info in pkgutil.walk_packages(gr.__path__, "graspregion."):
        if info.name.split(".")[-1].startswith("_") or info.name == "graspregion.cli":
            continue
        module = importlib.import_module(info.name)
        if getattr(module, "__all__", None):
            assert info.name in modules, info.name


def test_the_tolerance_table_is_generated_from_the_code():
    conf = (DOCS / "conf.py").read_text()
    numerics = (DOCS / "numerics.md").read_text()
    assert "TOLERANCES" in conf and "_generated/tolerances.md" in numerics
    names = [t.name for t in TOLERANCES]
    assert len(names) == len(set(names)) and all(isinstance(t.value, float) for t in TOLERANCES)


def test_every_page_is_in_a_toctree():
    pages = {p.stem for p in DOCS.glob("*.md")} - {"index"}
    toctrees = (DOCS / "index.md").read_text()
    listed = set(re.findall(r"^([a-z][\w-]*)$", toctrees, flags=re.M))
    assert pages <= listed, pages - listed
