"""Every tolerance in one place (graspregion/tolerances.py), each listed with its value."""

import ast
from pathlib import Path

import pytest

import graspregion
from graspregion import tolerances
from graspregion.tolerances import TOLERANCES, Tolerance

PACKAGE = Path(graspregion.__file__).resolve().parent
SUFFIXES = ("_RTOL", "_ATOL", "_TOL")


def upper_case_floats(module):
    return {name: value for name, value in vars(module).items() if name.isupper() and isinstance(value, float)}


def test_every_constant_is_listed_with_its_value():
    listed = {t.name: t for t in TOLERANCES}
    assert len(listed) == len(TOLERANCES)  # no name twice
    constants = upper_case_floats(tolerances)
    assert constants, "no constants found"
    for name, value in constants.items():
        assert name in listed, f"{name} is not in TOLERANCES"
        assert listed[name].value == value, name
    for entry in TOLERANCES:
        assert isinstance(entry, Tolerance)
        assert getattr(tolerances, entry.name) == entry.value
        assert entry.relative_to and entry.meaning
        assert entry.name in tolerances.__all__
    assert set(constants) == set(listed)


def test_the_new_names_and_their_relations():
    for name in (
        "VERTEX_RTOL",
        "IMPLICIT_RTOL",
        "CLOSURE_MARGIN_RTOL",
        "FLAT_RTOL",
        "RANK_RTOL",
        "SIGN_RTOL",
        "TIE_RTOL",
        "ROUNDING_ATOL",
        "DISPLAY_RTOL",
    ):
        assert isinstance(getattr(tolerances, name), float)
    assert tolerances.VERTEX_RTOL == pytest.approx(10 * tolerances.LENGTH_RTOL, rel=1e-15)
    assert tolerances.IMPLICIT_RTOL > 2 * tolerances.VERTEX_RTOL
    assert tolerances.CLOSURE_MARGIN_RTOL > tolerances.LENGTH_RTOL


def module_level_names(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in tree.body:
        targets = []
        if isinstance(node, ast.Assign):
            targets = node.targets
        elif isinstance(node, ast.AnnAssign):
            targets = [node.target]
        for target in targets:
            for name in ast.walk(target):
                if isinstance(name, ast.Name):
                    yield name.id


def test_no_other_module_defines_a_tolerance():
    modules = sorted(PACKAGE.rglob("*.py"))
    assert PACKAGE / "plot" / "space.py" in modules and len(modules) > 20
    offenders = [
        f"{path.relative_to(PACKAGE)}: {name}"
        for path in modules
        if path.name != "tolerances.py"
        for name in module_level_names(path)
        if name.endswith(SUFFIXES)
    ]
    assert offenders == []


def test_moved_tolerances_are_the_same_objects():
    from graspregion import closure, independent, screening

    assert closure.RANK_RTOL is tolerances.RANK_RTOL
    assert independent.FLAT_RTOL is tolerances.FLAT_RTOL
    assert screening.SCREEN_TOL is tolerances.SCREEN_TOL
