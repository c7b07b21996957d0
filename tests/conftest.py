"""Fixtures, the hypothesis profiles and the headless backend; shared helpers are in ``helpers.py``."""

import os

import matplotlib
import numpy as np
import pytest
from hypothesis import HealthCheck, settings

matplotlib.use("Agg")  # headless: tests draw figures without a display

# Hypothesis profiles: "ci" (default) keeps the suite quick; run "long" by hand with
# HYPOTHESIS_PROFILE=long pytest.
settings.register_profile(
    "ci", max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("long", max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture
def paper():
    from helpers import PAPER_VERTICES

    import graspregion as gr

    return gr.Polygon(PAPER_VERTICES)


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
