"""The README's Python examples run as written, and its figure links exist."""

import re
from pathlib import Path

import matplotlib.pyplot as plt
import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_python_blocks_run(tmp_path, monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    assert len(blocks) >= 2
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)
    assert namespace["region"].volume == namespace["region"].box_volume * namespace["region"].fill_fraction
    assert abs(namespace["region"].volume - 147.55104166666666) < 1e-9
    assert (tmp_path / "regions.png").stat().st_size > 10000
    # "Beyond the paper": the values its comments state.
    assert namespace["band"].force_closure([[4.0, 2.0], [9.0, 5.0]]).tolist() == [True, False]
    assert namespace["band"].force_closure_volume == pytest.approx(26.875, rel=1e-12)
    assert namespace["box"].volume == pytest.approx(6.25, rel=1e-7)
    assert namespace["best"].value == pytest.approx(2**0.5, rel=1e-9)
    plt.close("all")


def test_figure_links_exist():
    for link in re.findall(r"\]\(([^)]+\.png)\)", README):
        assert (ROOT / link).is_file(), link
