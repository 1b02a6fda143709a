"""Every index `deltasens slice --index` offers draws, for both architectures (each name the refusal lists
was once a KeyError in the maps): one slice computed, each of the robot's indices saved from it."""

import numpy as np
import pytest

from reports.maps import is_slice_file, save_slice
from reports.slices import compute_slices
from reports.style import BETTER, INDEX_INFO
from workspace import Robot
from workspace.filters.evaluate import INDEX_NAMES, variables


@pytest.mark.parametrize("robot, z, alpha", [(Robot.paper(), 850.0, 0.5), (Robot.delta3(), 1100.0, 0.0)])
def test_every_index_of_the_slice_draws(tmp_path, robot, z, alpha):
    own = [n for n in INDEX_NAMES if n in variables(robot)]
    assert all(n in INDEX_INFO and n in BETTER for n in own)  # a label, a unit and a good end each
    (sl,) = compute_slices(robot, [z], [alpha], 100.0, ((-900, 900), (-900, 900)), workers=1)
    for name in own:
        assert np.isfinite(sl[name][sl["collision_free"]]).any(), name  # a map with something on it
        out = tmp_path / f"{name}.png"
        save_slice(sl, name, out)
        assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and is_slice_file(out)
