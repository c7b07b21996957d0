"""``graspregion demo`` (graspregion/demo.py): the paper's Section 6, recomputed, and its figures."""

import subprocess
import sys
import warnings

import matplotlib.pyplot as plt
from helpers import assert_real_png
from helpers import run_cli as run

import graspregion as gr
from graspregion.demo import PAPER_FIGURES, paper_demo, write_paper_figures


def test_demo_reproduces_section_6():
    result = run("demo")
    assert result.returncode == 0, result.stderr
    out = result.stdout
    for fragment in [
        "p1: 0.894 l2 + 0.894 l4 = 7.603",
        "p3: 0.716 l1 + 0.537 l2 + 0.894 l4 = 6.708",
        "V_12^2 (10 vertices",
        "V_34^2 (8 vertices",
        "l_a = mean of the vertices of V_34^2 (eq. 45) = (2.016, 6.192, 1.300): graspable = True",
        "l_b = (1, 8, 5) (eq. 47): graspable = False",
        "Force cone at l_a (eq. 46): 4 generators",
        "1,2    2-3",
    ]:
        assert fragment in out, fragment


def test_demo_writes_the_papers_figures(tmp_path):
    out = tmp_path / "figs"
    result = subprocess.run(
        [sys.executable, "-m", "graspregion", "demo", "--plot-dir", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in out.iterdir()) == sorted(PAPER_FIGURES)
    for name in PAPER_FIGURES:
        assert_real_png(out / name)
        assert f"wrote {out / name}" in result.stdout


def test_the_demo_text_in_process():
    with warnings.catch_warnings():
        warnings.simplefilter("error", gr.GraspRegionDeprecationWarning)
        text = paper_demo()
    assert text == run("demo").stdout.rstrip("\n")
    assert text.startswith("graspregion demo: the paper's Section 6 example, recomputed")
    assert "Candidates for 3 fingers" in text and "Minimum-norm forces at l_a" in text


def test_the_figures_use_no_deprecated_name(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error", gr.GraspRegionDeprecationWarning)
        try:
            write_paper_figures(tmp_path)
        finally:
            plt.close("all")
