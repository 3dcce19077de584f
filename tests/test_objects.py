from itertools import pairwise

import numpy as np
import pytest

from vdemo.config import load_config
from vdemo.deploy.objects import piece_volumes, sample_object


def _com_height(profile, volumes):
    mids = [(z0 + z1) / 2 for (z0, _), (z1, _) in pairwise(profile)]
    return float(np.dot(mids, volumes) / np.sum(volumes))


def test_wine_glass_bowl_is_a_shell_so_its_mass_sits_low():
    glass = sample_object("wine_glass", np.random.default_rng(0), load_config([]).env.world)
    assert glass.shell_from is not None and 0 < glass.shell_from < glass.profile[-1][0]
    solid = piece_volumes(glass.profile)
    shell = piece_volumes(glass.profile, glass.shell_from)
    below = [i for i, (z0, _) in enumerate(glass.profile[:-1]) if z0 < glass.shell_from]
    assert all(shell[i] == pytest.approx(solid[i]) for i in below)  # foot and stem stay solid
    assert all(s < v for s, v in zip(shell[len(below):], solid[len(below):]))
    # a solid glass-shaped body puts the centre of mass in the bowl; the real glass far lower
    assert _com_height(glass.profile, shell) < _com_height(glass.profile, solid) - 0.02


def test_bottle_is_solid():  # a full water bottle: mass follows the volume
    bottle = sample_object("water_bottle", np.random.default_rng(0), load_config([]).env.world)
    assert bottle.shell_from is None
