import os

import numpy as np
import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

from workspace import Robot


@pytest.fixture(scope="session")
def robot():
    return Robot.paper()


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
