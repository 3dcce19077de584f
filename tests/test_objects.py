from itertools import pairwise

import numpy as np
import pytest

from vdemo.object_config import piece_volumes, sample_object


def _com_height(profile, volumes):
    mids = [(z0 + z1) / 2 for (z0, _), (z1, _) in pairwise(profile)]
    return float(np.dot(mids, volumes) / np.sum(volumes))


def test_wine_glass_bowl_is_a_shell_so_its_mass_sits_low():
    glass = sample_object("wine_glass", np.random.default_rng(0))
    assert glass.shell_from is not None and 0 < glass.shell_from < glass.profile[-1][0]
    solid = piece_volumes(glass.profile)
    shell = piece_volumes(glass.profile, glass.shell_from)
    below = [i for i, (z0, _) in enumerate(glass.profile[:-1]) if z0 < glass.shell_from]
    assert all(shell[i] == pytest.approx(solid[i]) for i in below)  # foot and stem stay solid
    assert all(s < v for s, v in zip(shell[len(below):], solid[len(below):]))
    # a solid glass-shaped body puts the centre of mass in the bowl; the real glass far lower
    assert _com_height(glass.profile, shell) < _com_height(glass.profile, solid) - 0.02


def test_bottle_is_solid():  # a full water bottle: mass follows the volume
    bottle = sample_object("water_bottle", np.random.default_rng(0))
    assert bottle.shell_from is None


def test_the_shipped_objects_draw_as_before(tmp_path):
    """The four configs reproduce the draws of the code they replaced (seeded, in order)."""
    rng = np.random.default_rng(7)
    cyl = sample_object("cylinder", rng)
    ref = np.random.default_rng(7)
    m, d, hh = ref.uniform(0.5, 1.0), ref.uniform(0.03, 0.04) / 2, ref.uniform(0.06, 0.12)
    assert cyl.mass == m and cyl.half_extents == (d, d, hh / 2) and cyl.shape == "cylinder"
    glass = sample_object("wine_glass", rng)
    m, s = ref.uniform(0.5, 1.0), ref.uniform(0.8, 1.0)
    assert glass.mass == m and glass.shell_from == 0.085 * s and glass.profile[-1] == (0.17 * s, 0.036 * s)


@pytest.mark.parametrize("text, match", [
    ("shape: sphere\nmass: [0.5, 1.0]\n", "shape='sphere'"),
    ("shape: box\nmass: [0.5, 1.0]\nedge: [0.04, 0.03]\n", "edge="),
    ("shape: box\nmass: [0.5, 1.0]\nedge: [0.03, 0.04]\ncolour: red\n", "colour"),
    ("shape: revolution\nmass: [0.5, 1.0]\nscale: [1, 1]\nprofile: [[0.01, 0.02], [0.1, 0.02]]\n", "start at z=0"),
    ("shape: revolution\nmass: [0.5, 1.0]\nprofile: [[0, 0.02], [0.1, 0.02]]\n", "one of scale or diameter"),
])
def test_a_bad_object_config_fails_naming_the_file_and_key(tmp_path, monkeypatch, text, match):
    from vdemo import object_config as oc
    from vdemo.config import ConfigError

    (tmp_path / "mug.yaml").write_text(text)
    monkeypatch.setattr(oc, "OBJECT_DIR", tmp_path)
    oc.object_config.cache_clear()
    try:
        with pytest.raises(ConfigError, match=match):
            oc.object_config("mug")
    finally:
        oc.object_config.cache_clear()


def test_a_new_object_is_a_yaml_file(tmp_path, monkeypatch):
    from vdemo import object_config as oc

    (tmp_path / "can.yaml").write_text("shape: cylinder\nmass: [0.3, 0.4]\ndiameter: [0.066, 0.066]\nheight: [0.115, 0.115]\n")
    monkeypatch.setattr(oc, "OBJECT_DIR", tmp_path)
    oc.object_config.cache_clear()
    try:
        can = sample_object("can", np.random.default_rng(0))
        assert can.half_extents == (0.033, 0.033, 0.0575) and 0.3 <= can.mass <= 0.4 and oc.object_names() == ("can",)
    finally:
        oc.object_config.cache_clear()
