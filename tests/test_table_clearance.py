"""The runtime's moves and a skill's IK keep the arm's links above the table (vdemo.deploy.table_clearance)."""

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


# pick-and-place on panda_2f85, side cube, deploy seed 4 (before the skill's limit): place took
# the side-held cube down onto the table and the IK pressed link5 into the table top, 2 cm short
PLACE_JOINTS = [-1.6655, -1.4723, 1.657, -2.4267, 0.318, 2.4994, 0.603]
PLACE_FROM, PLACE_TO = np.array([0.4851, -0.1983, 0.2497]), np.array([0.4851, -0.1983, 0.03])
PLACE_QUAT = np.array([0.4186, 0.5699, 0.5654, -0.4247])


def follow(name: str, joints, start, goal, quat, n: int, limits: str, **clearances) -> tuple[float, float]:
    """(lowest distance of an arm link to the scene's table, final error) of the IK along the
    line from start to goal in n decisions, with the robot's ``limits`` (move_limits or skill_limits)."""
    rcfg = compose_robot_config(name)
    spec = build_tabletop(rcfg, [], (0.5, -0.25))
    model = spec.compile()
    data = mujoco.MjData(model)
    robot = Robot(rcfg, model, data, spec, **clearances)
    data.qpos[robot.ids.arm_qpos] = joints
    mujoco.mj_kinematics(model, data)
    table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, TABLE)
    links = [g for g in range(model.ngeom) if model.body(int(model.geom_bodyid[g])).name.startswith("robot/")
             and not model.body(int(model.geom_bodyid[g])).name.startswith("robot/gripper/")
             and model.body_weldid[model.geom_bodyid[g]] != 0 and model.geom_contype[g] | model.geom_conaffinity[g]]
    fromto, lowest = np.zeros(6), np.inf
    for i in range(1, n + 1):
        robot.solve_ik(start + i / n * (goal - start), quat, 0.05, extra_limits=getattr(robot, limits))
        data.qpos[robot.ids.arm_qpos] = robot.q_target
        mujoco.mj_kinematics(model, data)
        lowest = min(lowest, *(mujoco.mj_geomDistance(model, data, g, table, 1.0, fromto) for g in links))
    for _ in range(20):
        err = robot.solve_ik(goal, quat, 0.05, extra_limits=getattr(robot, limits))
    return lowest, err


def test_the_ik_carries_the_gen3_elbow_above_the_table_where_it_went_through_it():
    carry = (CARRY_JOINTS, CARRY_FROM, CARRY_TO, CARRY_QUAT, 175)  # 0.0025 m a decision, as a carry moves
    lowest_off, _ = follow("gen3_2f85", *carry, "move_limits")
    lowest, err = follow("gen3_2f85", *carry, "move_limits", table_clearance=0.02)
    assert lowest_off < 0.0  # the IK alone takes a link into the table
    assert lowest > 0.015 and err < 0.005


def test_a_skills_ik_sets_the_panda_2f85_side_held_cube_down_with_link5_above_the_table():
    place = (PLACE_JOINTS, PLACE_FROM, PLACE_TO, PLACE_QUAT, 50)  # 4.4 mm a decision, as the skill came down
    lowest_off, _ = follow("panda_2f85", *place, "skill_limits", table_clearance=0.02)
    lowest, err = follow("panda_2f85", *place, "skill_limits", table_clearance=0.02, skill_table_clearance=0.005)
    assert lowest_off < -0.005  # the moves' limit alone leaves the skill's IK free to take link5 into the table
    assert lowest > 0.002 and err < 0.004  # link5 stays above it and the hand still comes down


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
    assert mujoco.mj_name2id(off.ik_model, mujoco.mjtObj.mjOBJ_GEOM, IK_TABLE) < 0
    assert off.move_limits == () and off.skill_limits == () and robot.skill_limits == ()
    assert len(robot.move_limits) == 1 and len(robot.limits) == 2  # solve_ik alone ignores the table
    both = Robot(rcfg, model, mujoco.MjData(model), spec, table_clearance=0.02, skill_table_clearance=0.005)
    assert len(both.skill_limits) == 1 and both.skill_limits[0] is not both.move_limits[0]
