"""The push world (issue 19): what its observation means, when it succeeds and fails, and
that the scripted virtual operator pushes through the same teleoperation mapping."""

import numpy as np
import pytest
import torch

from vdemo import geometry as geo
from vdemo.collectors.rollout import operator_episode
from vdemo.collectors.scripted_operator import ScriptedOperator
from vdemo.config import ConfigError, load_config
from vdemo.envs.make import make_env
from vdemo.envs.observations import PUSH_LAYOUT, base_centre
from vdemo.robots.floating_gripper import FINGER_TRAVEL


@pytest.fixture
def env():
    return make_env(load_config(["task=push"]))


def hold_step(env, td, grip=0.0):
    """One decision that keeps the target where it is."""
    td = td.clone()
    td.set(("action", "move"), torch.tensor([0, 0, 0, 1, 0, 0, 0], dtype=torch.float32))
    td.set(("action", "grip"), torch.tensor([grip], dtype=torch.float32))
    return env.step(td)["next"]


def test_the_push_observation_names_what_the_world_holds(env):
    env.set_seed(4)
    td = env.reset()
    f = PUSH_LAYOUT.unpack(td["observation"].numpy().astype(np.float64))
    ph, task = env.dm_physics, env.dm_task
    corners = ph.object_corners()
    assert np.allclose(f["corners_rel_ee"].reshape(8, 3) + f["ee_pos"], corners, atol=1e-5)
    assert np.allclose(f["zone_pos"], ph.zone_pos(), atol=1e-6) and f["zone_pos"][2] == 0.0  # on the table
    assert np.allclose(f["base_to_zone"], ph.zone_pos() - base_centre(corners), atol=1e-5)
    radius, _ = ph.object_size()
    lo, hi = task.cfg.task.push_diameter
    assert lo / 2 <= radius <= hi / 2 and 2 * radius > 2 * FINGER_TRAVEL  # wider than the hand opens
    dist = np.linalg.norm(f["base_to_zone"][:2])
    assert task.cfg.task.push_distance[0] - 1e-6 <= dist <= task.cfg.task.push_distance[1] + 1e-6
    assert ph.finger_opening() < 1e-3  # the hand starts closed


def test_the_first_decision_earns_no_shaping_for_a_distance_it_did_not_cover():
    """Bug: the start potentials were read before the physics was forwarded, i.e. from the
    previous episode's poses, and the first decision's shaping was up to ~0.5 of noise."""
    env = make_env(load_config(["task=push", "task.push_aim_shaping=2.0"]))
    for seed in (1, 2, 3):
        env.set_seed(seed)
        td = hold_step(env, env.reset())
        assert abs(float(td["reward"])) < 1e-3, seed


def test_the_hand_stays_closed_whatever_c_says(env):
    env.set_seed(1)
    td = env.reset()
    for _ in range(5):
        td = hold_step(env, td, grip=0.0)
    assert env.dm_physics.finger_opening() < 1e-3


def test_the_object_in_the_zone_upright_for_n_steps_succeeds(env):
    env.set_seed(2)
    td = env.reset()
    ph, n = env.dm_physics, env.dm_task.cfg.task.n_push
    _, height = ph.object_size()
    zone = ph.zone_pos()
    ph.set_object_pose([zone[0], zone[1], height / 2], [1, 0, 0, 0])
    rewards = []
    for i in range(n):
        td = hold_step(env, td)
        rewards.append(float(td["reward"]))
        assert bool(td["success"]) == (i == n - 1)
    assert bool(td["done"]) and min(rewards) >= 0.1 - 1e-6


@pytest.mark.parametrize("pose, failure", [("tipped", "tipped"), ("lifted", "lifted")])
def test_a_tipped_or_lifted_object_fails(env, pose, failure):
    env.set_seed(3)
    td = env.reset()
    ph = env.dm_physics
    pos, _ = ph.object_pose()
    radius, height = ph.object_size()
    if pose == "tipped":  # lying on its side
        ph.set_object_pose([pos[0], pos[1], radius], geo.axis_angle_quat([1, 0, 0], np.pi / 2))
    else:  # held 5 cm up: it cannot fall back within one decision
        ph.set_object_pose([pos[0], pos[1], height / 2 + 0.05], [1, 0, 0, 0])
    td = hold_step(env, td)
    assert bool(td["done"]) and env.dm_task.failure == failure and float(td["reward"]) == 0.0


def test_the_scripted_operator_pushes_through_the_teleop_mapping():
    cfg = load_config(["task=push", "stage=random_height"])
    env = make_env(cfg)
    outcomes, turns = [], []
    for seed in range(1, 11):
        ep = operator_episode(env, ScriptedOperator("push", seed=seed), cfg, seed=seed)
        outcomes.append(bool(ep[-1]["next", "success"].item()))
        quats = ep["target_pose"][:, 3:7].numpy().astype(np.float64)
        turns.append(max(np.rad2deg(geo.quat_angle(geo.quat_mul(geo.quat_conj(quats[0]), q))) for q in quats))
    assert all(outcomes), outcomes
    # the closed hand is the same under a half turn: never more than a quarter turn to the push yaw
    assert max(turns) <= 91.0, turns


def test_bad_push_ranges_name_their_key():
    with pytest.raises(ConfigError, match="task.push_diameter"):
        load_config(["task=push", "task.push_diameter=[0.08,0.06]"])
    with pytest.raises(ConfigError, match="task.push_tip_deg"):
        load_config(["task=push", "task.push_tip_deg=5"])


def test_the_aim_shaping_rewards_the_hand_for_following_the_objects_back():
    env = make_env(load_config(["task=push", "task.push_shaping=0", "task.push_aim_shaping=2.0"]))
    env.set_seed(5)
    td = env.reset()
    ph, task = env.dm_physics, env.dm_task
    base, zone = base_centre(ph.object_corners())[:2], ph.zone_pos()[:2]
    u = (zone - base) / np.linalg.norm(zone - base)
    back = base - u * ph.object_size()[0]
    assert task.aim_distance(ph) == pytest.approx(np.linalg.norm(ph.ee_pos()[:2] - back), abs=1e-9)
    before = task.aim_distance(ph)
    td = td.clone()
    step = np.zeros(3)
    step[:2] = 0.004 * (back - ph.ee_pos()[:2]) / np.linalg.norm(back - ph.ee_pos()[:2])
    td.set(("action", "move"), torch.tensor([*step, 1, 0, 0, 0], dtype=torch.float32))
    td.set(("action", "grip"), torch.tensor([0.0]))
    td = env.step(td)["next"]
    after = task.aim_distance(ph)
    assert after < before - 1e-3  # the hand moved toward the back
    assert float(td["reward"]) == pytest.approx(2.0 * (before - after), abs=1e-5)
    ph.set_object_pose([zone[0], zone[1], ph.object_size()[1] / 2], [1, 0, 0, 0])
    ph.forward()
    assert task.aim_distance(ph) == pytest.approx(0.0, abs=1e-4)  # faded out at the zone's centre
