"""env.velocity: what the observed velocities mean, in training and at deployment."""
import numpy as np
import pytest

from vdemo import geometry as geo
from vdemo.config import ConfigError
from vdemo.envs.make import make_dm_env
from vdemo.envs.observations import GRASP_LAYOUT
from vdemo.envs.velocity import DecisionVelocity, angular_velocity

# 3 mm down and 0.5 deg about x per decision
DOWN_AND_TURN = np.array([0, 0, -0.003, np.cos(np.radians(0.25)), np.sin(np.radians(0.25)), 0, 0, 0], np.float32)


def test_angular_velocity_recovers_a_known_turn():
    prev = geo.axis_angle_quat(np.array([0.0, 0.0, 1.0]), 0.4)
    turn = geo.axis_angle_quat(np.array([1.0, 2.0, -1.0]) / np.sqrt(6), 0.05)
    w = angular_velocity(geo.quat_mul(turn, prev), prev, 0.05)  # a world-axes turn applied after prev
    assert np.allclose(w, np.array([1.0, 2.0, -1.0]) / np.sqrt(6) * 1.0, atol=1e-6)
    # the sign of a quaternion does not change the turn
    assert np.allclose(angular_velocity(-geo.quat_mul(turn, prev), prev, 0.05), w, atol=1e-6)


def test_decision_velocity_starts_at_rest_and_repeats_within_a_decision():
    v, q = DecisionVelocity(), np.array([1.0, 0, 0, 0])
    (lin, ang), = v(0.0, [(np.zeros(3), q)])
    assert not lin.any() and not ang.any()
    (lin, ang), = v(0.05, [(np.array([0.0, 0.0, -0.002]), q)])
    assert np.allclose(lin, [0, 0, -0.04]) and not ang.any()
    (again, _), = v(0.05, [(np.array([9.0, 9.0, 9.0]), q)])  # a second read in the same decision
    assert np.allclose(again, lin)
    v.reset()
    (lin, _), = v(0.1, [(np.ones(3), q)])
    assert not lin.any()
    (lin, _), = v(0.0, [(np.zeros(3), q)])  # time ran backwards: a new episode
    assert not lin.any()


@pytest.mark.parametrize("velocity", ["instantaneous", "decision_mean"])
def test_observed_velocities_against_the_hands_mean_speed(make_cfg, velocity):
    """The training gripper moves stop-and-go: at a decision's end it reports well under the speed
    it moved at; decision_mean reports that speed, as an arm moving smoothly would."""
    dm = make_dm_env(make_cfg("task.grasp_types=[side]", f"env.velocity={velocity}"), seed=3)
    f = GRASP_LAYOUT.unpack(dm.reset().observation["observation"])
    assert not f["gripper_linvel"].any() and not f["gripper_angvel"].any()
    ph = dm.physics
    for _ in range(3):
        ee, obj = ph.ee_pos().copy(), ph.object_pose()[0].copy()
        f = GRASP_LAYOUT.unpack(dm.step(DOWN_AND_TURN).observation["observation"])
    mean = (ph.ee_pos() - ee) / 0.05
    ratio = f["gripper_linvel"][2] / mean[2]
    if velocity == "decision_mean":
        assert np.allclose(f["gripper_linvel"], mean, atol=1e-5)
        assert np.allclose(f["object_linvel"], (ph.object_pose()[0] - obj) / 0.05, atol=1e-5)
        assert abs(f["gripper_angvel"][0] - np.radians(0.5) / 0.05) < 0.01
    else:
        assert 0.2 < ratio < 0.8 and f["gripper_angvel"][0] < 0.85 * np.radians(0.5) / 0.05


def test_an_unknown_velocity_names_its_key(make_cfg):
    with pytest.raises(ConfigError, match="env.velocity='mean'"):
        make_dm_env(make_cfg("env.velocity=mean"), seed=0)


def test_packaged_skills_keep_the_velocities_they_were_trained_with():
    """Skills trained before env.velocity existed read back as instantaneous (the schema's default);
    the hand-observing grasp skill was trained with decision means."""
    from vdemo.skills.policy import load_skill_policy

    for skill in ("starts/grasp_and_lift_floating", "place", "push"):
        assert load_skill_policy(f"skills/{skill}")[1].env.velocity == "instantaneous"
    assert load_skill_policy("skills/grasp_and_lift")[1].env.velocity == "decision_mean"


def test_place_starts_collect_a_grasp_policy_with_its_own_velocities(monkeypatch, make_cfg):
    from vdemo.training import place_starts

    class Built(Exception):
        pass

    def capture(cfg):
        raise Built(cfg.env.velocity)

    monkeypatch.setattr(place_starts, "policy_env", capture)
    world = make_cfg("task=grasp")
    with pytest.raises(Built, match="decision_mean"):
        place_starts.collect_policy_grasp_states(None, world, 1, trained=make_cfg("task=grasp", "env.velocity=decision_mean"))
    assert world.env.velocity == "instantaneous"  # the caller's config is left as it was
