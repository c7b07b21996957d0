"""The notebooks run top to bottom, headless under Agg (as in a script or CI), and their key printed results are right.

The documentation build (docs/conf.py, run by .ci/run) executes them again with the notebook's
inline backend, so both backends are exercised in CI.
"""

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))


def run(path):
    notebook = nbformat.read(path, as_version=4)
    NotebookClient(
        notebook, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    ).execute()
    return "\n".join(
        output.get("text", "")
        for cell in notebook.cells
        if cell.cell_type == "code"
        for output in cell.get("outputs", [])
        if output.get("output_type") == "stream"
    )


def test_there_are_five_notebooks():
    assert [p.name for p in NOTEBOOKS] == [
        "01_paper_walkthrough.ipynb",
        "02_solvers.ipynb",
        "03_minimum_norm_forces.ipynb",
        "04_beyond_equilibrium.ipynb",
        "05_datasets.ipynb",
    ]


def test_notebooks_are_stored_without_outputs():
    for path in NOTEBOOKS:
        notebook = nbformat.read(path, as_version=4)
        assert all(
            not cell.get("outputs") and cell.get("execution_count") is None
            for cell in notebook.cells
            if cell.cell_type == "code"
        ), path.name


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs(path, monkeypatch):
    """Under Agg, as in a script or CI (MPLBACKEND=Agg): a 2-D plot after a 3-D one must not break."""
    monkeypatch.setenv("MPLBACKEND", "Agg")
    text = run(path)
    if path.stem.startswith("01"):
        assert "2 fingers: [(0, 2), (1, 2), (1, 3)]" in text
        assert "V_12^2: 10 vertices; equal to de-garbled eq. 41: True" in text
        assert "equal to de-garbled eq. 43 within 0.0025: True" in text
        assert "printed column k is our column [3, 2, 1, 0]" in text
    elif path.stem.startswith("02"):
        assert "same answer: False" not in text
        assert "identical vertices: False" not in text
        assert "delta =   1e-06: margin 5.00e-07 -> rejected" in text
    elif path.stem.startswith("04"):
        for claim in [
            "force closure implies equilibrium: True",
            "vectorised test == LP test on 300 placements: True",
            "Nguyen agrees on 300 of 300 placements",
            "corner: equilibrium True | force closure False",
            "epsilon unchanged by scaling x1000: True",
            "largest box 2.5 x 2.5: True",
            "in force closure: same volume True",
            "equal to the unit-normal squeeze sqrt(2): True",
            "grid best within the certificate: True",
        ]:
            assert claim in text
        grid, exact = (float(x) for x in text.split("grid best ")[1].split(":")[0].split(" <= exact "))
        assert exact - 0.5 < grid <= exact
    elif path.stem.startswith("05"):
        for claim in [
            "batch == serial API to 1e-9: True",
            "every object is ok: True",
            "resumed: 2 of 3 partitions were done, 1 computed",
            "same tables: True",
        ]:
            assert claim in text
    else:
        assert "closed form sqrt(2 (1 + lean^2)) matches to" in text
        mismatch = float(text.split("matches to")[1].split()[0])
        assert mismatch < 1e-9
