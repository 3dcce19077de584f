import numpy as np
import pytest

from vdemo import geometry as geo
from vdemo.envs.base_task import process_action


def test_translation_is_clipped_to_max():
    dp, dq, close = process_action([1, 2, 2, 1, 0, 0, 0, 1], 0.005, np.deg2rad(1))
    assert np.linalg.norm(dp) == pytest.approx(0.005)
    assert np.allclose(dp / np.linalg.norm(dp), [1 / 3, 2 / 3, 2 / 3])
    assert close


def test_small_translation_is_kept():
    dp, _, close = process_action([0.001, 0, 0, 1, 0, 0, 0, 0], 0.005, np.deg2rad(1))
    assert np.allclose(dp, [0.001, 0, 0]) and not close


def test_rotation_is_normalised_and_clipped():
    big = geo.axis_angle_quat([0, 0, 1], np.deg2rad(30)) * 3.0
    _, dq, _ = process_action([0, 0, 0, *big, 0], 0.005, np.deg2rad(1))
    assert np.linalg.norm(dq) == pytest.approx(1.0)
    assert np.rad2deg(geo.quat_angle(dq)) == pytest.approx(1.0)
    assert np.allclose(dq[1:] / np.linalg.norm(dq[1:]), [0, 0, 1])


def test_negative_hemisphere_quaternion_is_the_same_rotation():
    q = -geo.axis_angle_quat([1, 0, 0], np.deg2rad(0.5))
    _, dq, _ = process_action([0, 0, 0, *q, 0], 0.005, np.deg2rad(1))
    assert np.allclose(dq, -q)


def test_zero_quaternion_means_no_rotation():
    _, dq, _ = process_action([0] * 8, 0.005, np.deg2rad(1))
    assert np.allclose(dq, [1, 0, 0, 0])


def test_bad_actions_raise():
    with pytest.raises(ValueError, match="expected 8"):
        process_action([0] * 7, 0.005, 0.01)
    with pytest.raises(ValueError, match="non-finite"):
        process_action([np.nan] + [0] * 7, 0.005, 0.01)


def test_box_corners_order_and_rotation():
    q = geo.axis_angle_quat([0, 0, 1], np.pi / 2)
    c = geo.box_corners(np.array([1.0, 0, 0]), q, np.array([0.1, 0.2, 0.3]))
    assert c.shape == (8, 3)
    # first corner has signs (-,-,-); rotating 90 deg about z maps (-0.1,-0.2) to (0.2,-0.1)
    assert np.allclose(c[0], [1.2, -0.1, -0.3])
