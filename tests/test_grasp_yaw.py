import mujoco
import numpy as np
import pytest

from test_deploy import RCFG, Fumble
from vdemo import geometry as geo
from vdemo.deploy.arm import Robot
from vdemo.deploy.grasp_yaw import clear_grasp_yaw, footprint_clearance
from vdemo.deploy.tabletop import build_tabletop
from vdemo.object_config import sample_object

HALF = (0.1, 0.03)  # a Panda-like open hand: long along the closing axis


def test_footprint_clearance_measures_the_gap_to_the_nearest_neighbour():
    assert footprint_clearance([1, 0], [], *HALF) == np.inf
    assert footprint_clearance([1, 0], [(0.15, 0.0, 0.02)], *HALF) == pytest.approx(0.03)  # beyond the long end
    assert footprint_clearance([1, 0], [(0.0, 0.08, 0.02)], *HALF) == pytest.approx(0.03)  # beside the long side
    assert footprint_clearance([1, 0], [(0.08, 0.0, 0.02)], *HALF) < 0  # under the palm
    assert footprint_clearance([0, 1], [(0.08, 0.0, 0.02)], *HALF) == pytest.approx(0.03)


def test_grasp_yaw_turns_the_palm_off_a_neighbour_and_keeps_it_when_clear():
    assert clear_grasp_yaw([1, 0], [], *HALF) == 0.0
    assert clear_grasp_yaw([1, 0], [(0.0, 0.12, 0.02)], *HALF) == 0.0  # already clear enough
    yaw = clear_grasp_yaw([1, 0], [(0.08, 0.0, 0.025)], *HALF)
    assert abs(abs(np.rad2deg(yaw)) - 90) <= 30
    c = [np.cos(yaw), np.sin(yaw)]
    assert footprint_clearance(c, [(0.08, 0.0, 0.025)], *HALF) > 0.0
    # two neighbours on a diagonal and one on the axis: a yaw that clears all of them
    ring = [(0.057, 0.057, 0.02), (-0.057, -0.057, 0.02), (0.08, 0.0, 0.02)]
    yaw = clear_grasp_yaw([1, 0], ring, *HALF)
    assert footprint_clearance([np.cos(yaw), np.sin(yaw)], ring, *HALF) > 0.0


def _scene(objects):
    spec = build_tabletop(RCFG, objects, (0.5, -0.25))
    model = spec.compile()
    data = mujoco.MjData(model)
    robot = Robot(RCFG, model, data, spec)
    robot.reset_home()
    return robot, model, data


def test_hand_footprint_comes_from_the_model():
    robot, _, _ = _scene([("target", sample_object("cylinder", np.random.default_rng(0)), (0.5, 0.05))])
    along, across = robot.hand_half_extents
    assert 0.08 < along < 0.12 and 0.02 < across < 0.05  # the Panda hand: 0.2 m palm, fingers open


def test_top_pick_up_turns_the_open_hand_clear_of_a_tall_neighbour():
    from vdemo.deploy.runtime import Runtime
    from vdemo.deploy_config import compose_deploy_config, compose_plan_config
    from vdemo.planning.abstraction import Grid
    from vdemo.skills.repository import build_domain

    rng = np.random.default_rng(0)
    cyl, bottle = sample_object("cylinder", rng), sample_object("water_bottle", rng)
    robot, model, data = _scene([("target", cyl, (0.55, 0.0)), ("bottle", bottle, (0.55, 0.0))])
    closing = geo.quat_to_mat(robot.train_frame_quat())[:2, 0]
    bxy = np.array([0.55, 0.0]) + 0.09 * closing / np.linalg.norm(closing)  # the bottle under the palm's end
    b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "bottle")
    data.qpos[model.jnt_qposadr[model.body_jntadr[b]]:][:2] = bxy
    mujoco.mj_forward(model, data)
    cfg = compose_deploy_config(["task=clear_and_place", "runtime.pick.steps=1"]).runtime
    rt = Runtime(cfg, robot, model, data, Grid(cell=0.04, x=(0.4, 0.7), y=(-0.2, 0.2)),
                 {"target": cyl, "bottle": bottle}, (0.5, -0.25), {"pickUp": Fumble()},
                 repository=build_domain(compose_plan_config(["domain=clear_and_place"]).domain, "skills")[1])
    neighbour = [(*(bxy - [0.55, 0.0]), bottle.half_extents[0])]
    assert footprint_clearance(closing, neighbour, *robot.hand_half_extents) < 0
    rt.run_grasp_skill("pickUp", mode="top", obj="target")
    closing = geo.quat_to_mat(robot.train_frame_quat())[:2, 0]
    assert footprint_clearance(closing, neighbour, *robot.hand_half_extents) > 0
    assert geo.quat_to_mat(robot.train_frame_quat())[2, 2] > 0.98  # still pointing down: only turned about z
    cfg.pick.grasp_yaw = "sideways"
    with pytest.raises(ValueError, match="grasp_yaw"):
        rt.run_grasp_skill("pickUp", mode="top", obj="target")
