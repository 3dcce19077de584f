"""The runtime's moves keep the arm's links above the table (vdemo.deploy.table_clearance)."""

import mujoco
import numpy as np
import pytest

from vdemo.deploy.arm import Robot, hand_root, part, subtree
from vdemo.deploy.tabletop import TABLE, build_tabletop
from vdemo.deploy.table_clearance import IK_TABLE, arm_geoms_clear_of_table
from vdemo.deploy_config import compose_robot_config

# clear-and-place seed 3, episode 7 on the Gen3 (the committed code before the limit): the carry
# of a side-held bottle from the far corner to the box, which took the elbow through the table
CARRY_JOINTS = [-2.6775, -1.7120, 2.2860, -0.0875, -0.7782, 2.0855, 3.2112]
CARRY_FROM, CARRY_TO = np.array([0.6545, -0.0362, 0.2160]), np.array([0.475, 0.35, 0.25])
CARRY_QUAT = np.array([-0.5013, 0.4834, 0.4759, 0.5372])


def carry(clearance: float) -> tuple[float, float]:
    """(lowest distance of an arm link to the scene's table, final error) of the IK along the carry."""
    rcfg = compose_robot_config("gen3_2f85")
    spec = build_tabletop(rcfg, [], (0.5, -0.25))
    model = spec.compile()
    data = mujoco.MjData(model)
    robot = Robot(rcfg, model, data, spec, table_clearance=clearance)
    data.qpos[robot.ids.arm_qpos] = CARRY_JOINTS
    mujoco.mj_kinematics(model, data)
    table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, TABLE)
    links = [g for g in range(model.ngeom) if model.body(int(model.geom_bodyid[g])).name.startswith("robot/")
             and not model.body(int(model.geom_bodyid[g])).name.startswith("robot/gripper/")
             and model.body_weldid[model.geom_bodyid[g]] != 0 and model.geom_contype[g] | model.geom_conaffinity[g]]
    fromto, lowest, n = np.zeros(6), np.inf, 175  # 0.0025 m a decision, as a carry moves
    for i in range(1, n + 1):
        robot.solve_ik(CARRY_FROM + i / n * (CARRY_TO - CARRY_FROM), CARRY_QUAT, 0.05, extra_limits=robot.move_limits)
        data.qpos[robot.ids.arm_qpos] = robot.q_target
        mujoco.mj_kinematics(model, data)
        lowest = min(lowest, *(mujoco.mj_geomDistance(model, data, g, table, 1.0, fromto) for g in links))
    for _ in range(20):
        err = robot.solve_ik(CARRY_TO, CARRY_QUAT, 0.05, extra_limits=robot.move_limits)
    return lowest, err


def test_the_ik_carries_the_gen3_elbow_above_the_table_where_it_went_through_it():
    lowest_off, _ = carry(0.0)
    lowest, err = carry(0.02)
    assert lowest_off < 0.0  # the IK alone takes a link into the table
    assert lowest > 0.015 and err < 0.005


@pytest.mark.parametrize("name", ["panda", "gen3_2f85", "panda_2f85"])
def test_the_table_limit_keeps_the_arm_links_and_leaves_out_the_hand_and_base(name):
    rcfg = compose_robot_config(name)
    spec = build_tabletop(rcfg, [], (0.5, -0.25))
    model = spec.compile()
    robot = Robot(rcfg, model, mujoco.MjData(model), spec, table_clearance=0.02)
    ik = robot.ik_model
    hand = subtree(ik, hand_root(ik, rcfg))
    assert mujoco.mj_name2id(ik, mujoco.mjtObj.mjOBJ_BODY, part(rcfg, rcfg.ee_body)) in hand
    key = mujoco.mj_name2id(ik, mujoco.mjtObj.mjOBJ_KEY, rcfg.home_key)
    geoms = arm_geoms_clear_of_table(ik, hand, key, 0.02)
    bodies = {int(ik.geom_bodyid[g]) for g in geoms}
    assert len(bodies) >= 5 and not bodies & hand and all(ik.body_weldid[b] != 0 for b in bodies)
    assert mujoco.mj_name2id(ik, mujoco.mjtObj.mjOBJ_GEOM, IK_TABLE) >= 0
    off = Robot(rcfg, model, mujoco.MjData(model), spec)
    assert mujoco.mj_name2id(off.ik_model, mujoco.mjtObj.mjOBJ_GEOM, IK_TABLE) < 0 and off.move_limits == ()
    assert len(robot.move_limits) == 1 and len(robot.limits) == 2  # a skill's IK (solve_ik alone) ignores the table
