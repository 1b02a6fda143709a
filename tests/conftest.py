import os

import numpy as np
import pytest
from hypothesis import settings

from workspace import Robot

os.environ.setdefault("MPLBACKEND", "Agg")

# CI runs every property test on the same fixed examples (derandomized); a developer
# gets fresh random ones each run (HYPOTHESIS_PROFILE=ci reproduces CI's)
settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("dev", deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev"))


@pytest.fixture(scope="session")
def robot():
    return Robot.paper()


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
