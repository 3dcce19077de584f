import numpy as np
import pytest

from vdemo import geometry as geo
from vdemo.collectors.rollout import operator_episode
from vdemo.collectors.scripted_operator import ScriptedOperator
from vdemo.collectors.teleop import ControllerState, controller_to_action
from vdemo.envs.make import make_dm_env, make_env


@pytest.mark.parametrize("grasp_type", ["top", "side"])
def test_scripted_grasp_succeeds_with_its_reward(make_cfg, grasp_type):
    cfg = make_cfg(f"task.grasp_types=[{grasp_type}]", "stage=random_height")
    env = make_env(cfg)
    for seed in range(3):
        ep = operator_episode(env, ScriptedOperator("grasp", seed=seed), cfg, seed=seed)
        last = ep[-1]["next"]
        assert last["success"].item() and last["terminated"].item() and not last["truncated"].item()
        total = ep["next", "reward"].sum().item()
        assert total == pytest.approx(cfg.task.reward_grasp + cfg.task.reward_lift)
        axis = env.dm_physics.approach_axis()
        assert (axis[2] < -0.8) if grasp_type == "top" else (abs(axis[2]) < 0.3)


def test_scripted_place_succeeds(make_cfg):
    cfg = make_cfg("task=place", "stage=random_height")
    env = make_env(cfg)
    for seed in range(3):
        ep = operator_episode(env, ScriptedOperator("place", seed=seed), cfg, seed=seed)
        assert ep[-1]["next", "success"].item()
        placed = (ep["next", "reward"] > 0).sum().item()
        assert placed == cfg.task.n_place
        assert ep["next", "reward"].sum().item() == pytest.approx(cfg.task.n_place * cfg.task.reward_place)


def test_operator_reads_only_the_observation(make_cfg):
    """The plan is a function of (observation, target pose): two different physics states
    with the same observation give the same controller commands."""
    cfg = make_cfg("task.grasp_types=[side]")
    env = make_env(cfg, seed=4)
    td = env.reset()
    obs, target = td["observation"].numpy(), td["target_pose"].numpy()
    a, b = ScriptedOperator("grasp", seed=0), ScriptedOperator("grasp", seed=0)
    a.reset(obs, target)
    env.dm_physics.data.ptr.qvel[:] = 5.0  # scramble the physics, not the observation
    b.reset(obs, target)
    for _ in range(5):
        ca, cb = a(obs, target), b(obs, target)
        assert np.allclose(ca.pos, cb.pos) and np.allclose(ca.quat, cb.quat) and ca.grip == cb.grip


def test_mapping_round_trip_reaches_the_controller_pose(make_cfg):
    cfg = make_cfg()
    dm = make_dm_env(cfg, seed=0)
    dm.reset()
    task = dm.task
    goal = ControllerState(task.target_pos + [0.03, -0.02, -0.04],
                           geo.quat_mul(task.target_quat, geo.axis_angle_quat([1, 0, 0], 0.3)), False)
    max_r = np.deg2rad(cfg.env.action.max_rotation_deg)
    for _ in range(40):
        a = controller_to_action(goal, np.concatenate([task.target_pos, task.target_quat]),
                                 cfg.env.action.max_translation, max_r)
        assert np.linalg.norm(a[:3]) <= cfg.env.action.max_translation + 1e-9
        assert geo.quat_angle(a[3:7]) <= max_r + 1e-6
        dm.step(a)
    assert np.allclose(task.target_pos, goal.pos, atol=1e-6)
    assert geo.quat_angle(geo.quat_mul(geo.quat_conj(task.target_quat), goal.quat)) < 1e-5
    # physics followed the target: the end effector is there too
    assert np.linalg.norm(dm.physics.ee_pos() - goal.pos) < 0.003


def test_place_shaping_pays_the_distance_closed(make_cfg):
    """Shaping is potential-based: its sum over an episode is weight x (start - end distance)."""
    from vdemo.envs.observations import PLACE_LAYOUT

    cfg = make_cfg("task=place", "stage=random_height", "task.place_shaping=2.0")
    ep = operator_episode(make_env(cfg), ScriptedOperator("place", seed=1), cfg, seed=1)
    assert ep[-1]["next", "success"].item()
    start, end = (np.linalg.norm(PLACE_LAYOUT.unpack(o.numpy())["base_to_zone"])
                  for o in (ep[0]["observation"], ep[-1]["next", "observation"]))
    shaping = ep["next", "reward"].sum().item() - cfg.task.reward_place * cfg.task.n_place
    assert start > 0.15 and end < 0.03
    assert shaping == pytest.approx(2.0 * (start - end), abs=1e-3)
