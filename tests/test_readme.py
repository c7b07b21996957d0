"""The README's Python example runs as written and says what is true; its figure links exist."""

import re
import subprocess
import sys
import warnings

import matplotlib.pyplot as plt
import pytest
from helpers import ROOT, assert_real_png

import graspregion as gr

README = (ROOT / "README.md").read_text()


def test_python_blocks_run(tmp_path, monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    assert len(blocks) >= 1
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    with warnings.catch_warnings():
        warnings.simplefilter("error", gr.GraspRegionDeprecationWarning)  # the README uses the new names only
        for block in blocks:
            exec(compile(block, "README.md", "exec"), namespace)
    assert namespace["region"].volume == namespace["region"].box_volume * namespace["region"].fill_fraction
    assert abs(namespace["region"].volume - 147.55104166666666) < 1e-9
    # The values its comments state.
    assert [c.edges for c in namespace["analysis"].candidates] == [(0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)]
    assert namespace["region"].contains([2.016, 6.192, 1.3])
    assert [p.label for p in namespace["region"].pieces][:2] == ["V_12^2", "V_13^1"]
    # "Beyond the paper": the band of edges 1 and 3 (it was called band, box and best).
    pair = namespace["pair"]
    assert pair.force_closure([[4.0, 2.0], [9.0, 5.0]]).tolist() == [True, False]
    assert pair.force_closure_volume == pytest.approx(26.875, rel=1e-12)
    assert pair.independent_box().volume == pytest.approx(6.25, rel=1e-7)
    assert gr.optimal_placement(pair).value == pytest.approx(2**0.5, rel=1e-9)
    plt.close("all")


def test_the_readme_is_short():
    assert len(README.encode("utf-8")) < 12_000


def test_figure_links_exist():
    for link in re.findall(r"\]\(([^)]+\.png)\)", README):
        assert (ROOT / link).is_file(), link


def test_the_readme_figure_script_writes_its_figure(tmp_path):
    out = tmp_path / "beyond.png"
    script = ROOT / "examples" / "beyond_equilibrium.py"
    result = subprocess.run([sys.executable, str(script), str(out)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert "volume 6.25" in result.stdout  # the 2.5 x 2.5 square in the band 3.5 <= l_1 + l_3 <= 8.5
    assert "least grip |F| = 1.414" in result.stdout
    image = assert_real_png(out)
    assert image.shape[0] > 800 and image.shape[1] > 1000
