import numpy as np
import pytest

import graspregion as gr

PAPER_VERTICES = [(2.0, 7.0), (2.0, 2.0), (13.0, 2.0), (8.0, 7.0)]


@pytest.fixture
def paper():
    return gr.Polygon(PAPER_VERTICES)


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
