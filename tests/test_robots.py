"""Robots composed from Menagerie arms and grippers by config (issue 16, robots by config)."""

import mujoco
import numpy as np
import pytest
from omegaconf import OmegaConf

from vdemo import geometry as geo
from vdemo.config import ConfigError
from vdemo.deploy.adapter import SkillAdapter, SkillFrame
from vdemo.deploy.arm import Robot, RobotConfigError, load_robot_spec
from vdemo.deploy.tabletop import build_tabletop
from vdemo.deploy_config import compose_robot_config
from vdemo.object_config import sample_object
from vdemo.robot_config import validate_robot

ROBOTS = ["panda", "gen3_2f85", "panda_2f85"]


def scene(rcfg, objects=()):
    spec = build_tabletop(rcfg, list(objects), (0.5, -0.25))
    model = spec.compile()
    data = mujoco.MjData(model)
    robot = Robot(rcfg, model, data, spec)
    robot.reset_home()
    mujoco.mj_forward(model, data)
    return robot, model, data


def drive(robot, model, data, pos, decisions=120, step=0.01):
    """Pointing down, the IK target slides toward ``pos`` at ``step`` m a decision (as the
    runtime's moves do), then waits there."""
    down = robot.body_quat_from_train(np.array([1.0, 0.0, 0.0, 0.0]))
    target = robot.site_pose()[0]
    for _ in range(decisions):
        gap = np.asarray(pos) - target
        target = target + gap * min(1.0, step / max(np.linalg.norm(gap), 1e-9))
        robot.solve_ik(target, down, 0.05)
        robot.step(25)
    return float(np.linalg.norm(robot.site_pose()[0] - pos))


@pytest.mark.parametrize("name", ROBOTS)
def test_each_shipped_robot_builds_reaches_and_points_down(name):
    robot, model, data = scene(compose_robot_config(name))
    for target in ([0.55, 0.05, 0.15], [0.45, -0.15, 0.05], [0.65, 0.18, 0.1]):
        assert drive(robot, model, data, np.array(target)) < 0.005
        assert robot.approach_axis()[2] < -0.99


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOTS)
def test_each_robots_pads_register_a_grasp_of_a_held_cylinder(name):
    rcfg = compose_robot_config(name)
    cyl = sample_object("cylinder", np.random.default_rng(1))
    robot, model, data = scene(rcfg, [("target", cyl, (0.55, 0.0))])
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "target")
    geoms = frozenset(g for g in range(model.ngeom) if model.geom_bodyid[g] == body)
    z0 = data.xpos[body][2]
    offset = robot.site_pose()[0] - robot.ee_point()  # the IK site above the pads' midpoint
    drive(robot, model, data, np.array([0.55, 0.0, 0.2]))
    drive(robot, model, data, np.array([0.55, 0.0, z0]) + offset)
    assert robot.pad_contacts(geoms) == (False, False)  # open: the fingers clear it
    robot.command_gripper(True)
    for _ in range(30):
        robot.step(25)
    assert robot.pad_contacts(geoms) == (True, True) and robot.gripper_commanded_closed()
    assert data.ctrl[robot.ids.gripper_actuator] == rcfg.gripper_closed  # squeezing with the hand's force
    drive(robot, model, data, np.array([0.55, 0.0, z0 + 0.1]) + offset, decisions=60)
    assert data.xpos[body][2] - z0 > 0.08 and robot.pad_contacts(geoms) == (True, True)  # held, lifted
    robot.command_gripper(False)  # the fingers leave it at once (bug: the slewed setpoint, left
    robot.step(50)  # past the held object, kept squeezing it for 0.7 s of the 0.5 s release)
    assert robot.pad_contacts(geoms) == (False, False)


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOTS)
def test_a_skill_taking_over_a_held_object_leaves_the_hand_where_the_servos_hold_it(name):
    """Bug: the skill's target started at the pads' midpoint, which on the 2F-85 swings 11 mm
    from the IK's site as the linkage fingers close; place's first decision jerked the hand
    that far and threw a side-held bottle out of the fingers."""
    rcfg = compose_robot_config(name)
    cyl = sample_object("cylinder", np.random.default_rng(1))
    robot, model, data = scene(rcfg, [("target", cyl, (0.55, 0.0))])
    z0 = cyl.half_extents[2]
    offset = robot.site_pose()[0] - robot.ee_point()
    drive(robot, model, data, np.array([0.55, 0.0, 0.2]))
    drive(robot, model, data, np.array([0.55, 0.0, z0]) + offset)
    robot.command_gripper(True)
    for _ in range(30):
        robot.step(25)
    drive(robot, model, data, np.array([0.55, 0.0, z0 + 0.1]) + offset, decisions=60)
    before = robot.site_pose()[0]
    place = SkillAdapter(robot, model, data, layout="place", obj="target", half_extents=cyl.half_extents,
                         zone_world=np.array([0.5, -0.2, 0.01]), frame=SkillFrame((0.5, 0.0), 0.0),
                         max_translation=0.005, max_rotation_deg=1.0, control_timestep=0.05)
    for _ in range(5):
        place.apply(np.array([0, 0, 0, 1, 0, 0, 0, 1], np.float32))  # stay, closed
    assert np.linalg.norm(robot.site_pose()[0] - before) < 0.002


@pytest.mark.parametrize("edit, match", [
    ({"mount": {"site": "flange"}}, "mount.site 'flange'"),
    ({"finger_pads": [{"body": "left_pad", "geom_prefix": "nothing"}, {"body": "right_pad", "geom_prefix": "x"}]},
     "finger_pads: no geom nothing"),
    ({"gripper_actuator": "fingers"}, "gripper_actuator 'fingers'"),
    ({"arm_actuators": ["joint_1"] * 6 + ["elbow"]}, "arm_actuators.6 'elbow'"),
    ({"joint_couplings": [{"joint": "right_spring_joint", "to": "right_driver_joint"}]},
     "joint_couplings.0.joint 'right_spring_joint'"),
])
def test_a_robot_config_naming_what_the_models_lack_fails_naming_the_key(edit, match):
    rcfg = OmegaConf.merge(compose_robot_config("gen3_2f85"), edit)
    with pytest.raises(RobotConfigError, match=match):
        scene(rcfg)


def _pinch_depth(rcfg, depth: float) -> float:
    """Without gravity, a cylinder lying across the open pads with its axis along their
    width, its centre ``depth`` behind the open pads' midpoint (toward the palm); after
    closing, how far behind that point it sits (the hand holds still)."""
    cyl = sample_object("cylinder", np.random.default_rng(1))
    robot, model, data = scene(rcfg, [("target", cyl, (0.8, 0.3))])
    model.opt.gravity[:] = 0.0
    a = robot.approach_axis()
    c = geo.quat_to_mat(robot.site_pose()[1]) @ np.asarray(rcfg.closing_axis, float)
    w = np.cross(a, c)  # the pads' width: the cylinder's axis
    q = np.empty(4)
    mujoco.mju_quatZ2Vec(q, w)
    adr = model.jnt_qposadr[model.body_jntadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "target")]]
    middle = robot.ee_point()
    data.qpos[adr:adr + 7] = [*(middle - depth * a), *q]
    mujoco.mj_forward(model, data)
    robot.command_gripper(True)
    robot.step(1500)
    return float(-(data.xpos[model.body("target").id] - middle) @ a)


@pytest.mark.slow
def test_the_2f85_with_coupled_fingers_pinches_behind_the_pad_middle_where_menageries_pulls_it_in():
    rcfg = compose_robot_config("panda_2f85")
    assert len(rcfg.joint_couplings) == 2
    assert abs(_pinch_depth(rcfg, 0.005) - 0.005) < 0.002  # held where the pads met it
    menagerie = OmegaConf.merge(rcfg, {"joint_couplings": []})
    assert _pinch_depth(menagerie, 0.005) > 0.018  # its underactuated fingers fold it in against the palm


def test_one_ik_solve_moves_no_joint_faster_than_the_velocity_limit():
    """The IK iterations share the decision (bug: three iterations of dt each let the
    Gen3's joints jump 3x the limit at a wrist limit, and the swing dropped a held cube)."""
    rcfg = compose_robot_config("gen3_2f85")
    robot, _, data = scene(rcfg)
    q0 = data.qpos[robot.ids.arm_qpos].copy()
    far = robot.site_pose()[0] + np.array([0.0, 0.3, -0.2])
    robot.solve_ik(far, robot.body_quat_from_train(np.array([0.0, 1.0, 0.0, 0.0])), 0.1)
    assert np.abs(robot.q_target - q0).max() <= rcfg.max_joint_velocity * 0.1 + 1e-6


@pytest.mark.parametrize("edit, match", [
    ({"actuation": {"kind": "torque"}}, r"robot\.actuation\.kp"),
    ({"actuation": {"kind": "velocity"}}, r"robot\.actuation\.kind"),
    ({"finger_pads": [{"body": "left_pad"}]}, r"robot\.finger_pads must name"),
    ({"finger_pads": [{"body": "a"}, {"body": "b"}]}, r"robot\.finger_pads\.0: give one"),
    ({"closing_axis": [0, 0, 0]}, r"robot\.closing_axis"),
    ({"gripper_stroke_time": 0.0}, r"robot\.gripper_stroke_time=0\.0 must be > 0"),
    ({"arm_armature": [0.1, 0.1]}, r"robot\.arm_armature=\[0\.1, 0\.1\]: one value >= 0 per arm joint \(7\)"),
    ({"arm_armature": [0.1] * 6 + [-0.1]}, r"robot\.arm_armature=.*: one value >= 0 per arm joint"),
])
def test_robot_values_that_cannot_work_fail_before_any_model_loads(edit, match):
    with pytest.raises(ConfigError, match=match):
        validate_robot(OmegaConf.merge(compose_robot_config("gen3_2f85"), edit))


def test_an_unknown_robot_key_is_refused(tmp_path):
    from hydra.errors import ConfigCompositionException

    from conftest import ROOT
    from vdemo.deploy_config import compose_deploy_config

    with pytest.raises(ConfigCompositionException, match="gripper_forse_range"):
        compose_deploy_config(["robot=gen3_2f85", "robot.gripper_forse_range=[-1,1]"])
    (tmp_path / "robot").mkdir()  # a user's robot file with a misspelt key
    text = (ROOT / "conf" / "robot" / "gen3_2f85.yaml").read_text()
    (tmp_path / "robot" / "mine.yaml").write_text(text + "gripper_forse_range: [-12, 12]\n")
    with pytest.raises(ConfigCompositionException, match="robot/mine"):
        compose_deploy_config(["robot=mine", f"hydra.searchpath=[file://{tmp_path}]"])


def _as_motors(spec):
    """Menagerie's Gen3 with torque motors in place of its position servos."""
    for act in list(spec.actuators)[:7]:
        act.gaintype, act.biastype = mujoco.mjtGain.mjGAIN_FIXED, mujoco.mjtBias.mjBIAS_NONE
        act.gainprm[0], act.biasprm[:3] = 1.0, [0.0, 0.0, 0.0]
        act.ctrlrange, act.ctrllimited = list(act.forcerange), True
    return spec


def test_a_torque_arm_is_servoed_with_its_gains_and_refused_without(monkeypatch):
    from vdemo.deploy import arm

    real = arm.menagerie_spec
    monkeypatch.setattr(arm, "menagerie_spec", lambda name, entry, robot: (
        _as_motors(real(name, entry, robot)) if name == "kinova_gen3" else real(name, entry, robot)))
    rcfg = compose_robot_config("gen3_2f85")
    with pytest.raises(RobotConfigError, match="is a torque motor; set actuation.kind=torque"):
        load_robot_spec(rcfg)
    torque = OmegaConf.merge(rcfg, {"actuation": {"kind": "torque", "kp": [2000.0] * 4 + [500.0] * 3,
                                                  "kd": [100.0] * 4 + [50.0] * 3}})
    model = load_robot_spec(torque).compile()
    assert model.actuator_biastype[0] == mujoco.mjtBias.mjBIAS_AFFINE and model.actuator_forcerange[0][1] == 105
    robot, model, data = scene(torque)
    assert drive(robot, model, data, np.array([0.55, 0.05, 0.15])) < 0.005


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOTS)
def test_a_scripted_pick_and_place_succeeds_on_each_robot(name):
    from vdemo.deploy.episode import run_episode
    from vdemo.deploy_config import compose_deploy_config

    cfg = compose_deploy_config([f"robot={name}", "task=pick_and_place", "object=cylinder", "mode=top",
                                 "policy=scripted", "seed=0"])
    result = run_episode(cfg)
    assert result["success"], [(o.step, o.reason) for o in result["outcomes"]]


@pytest.mark.slow
def test_the_gen3s_wrist_passes_its_singularity_without_a_jump_with_the_armature():
    """Menagerie's Gen3 has no armature: carrying a side-held cube (deploy seed 2004) joint 6
    passed 0, where joints 5 and 7 line up, and joint 5 jumped 1.75 rad within one decision,
    throwing the cube out of the hand. With the motors' reflected inertia (robot.arm_armature)
    the joints follow their targets and the episode succeeds."""
    from vdemo.deploy.episode import run_episode
    from vdemo.deploy_config import compose_deploy_config

    args = ["robot=gen3_2f85", "task=pick_and_place", "object=cube", "mode=lat", "seed=2004"]
    step, result = {}, {}
    for label, armature in (("none", "null"), ("0.1", "[0.1,0.1,0.1,0.1,0.1,0.1,0.1]")):
        last, jump = [None], [0.0]

        def on_step(rt):
            q = rt.data.qpos[rt.robot.ids.arm_qpos].copy()
            if last[0] is not None:
                jump[0] = max(jump[0], float(np.abs(q - last[0]).max()))
            last[0] = q

        result[label] = run_episode(compose_deploy_config(args + [f"robot.arm_armature={armature}"]),
                                    on_step=on_step)["success"]
        step[label] = jump[0]
    assert compose_robot_config("gen3_2f85").arm_armature == [0.1] * 7
    assert step["none"] > 1.0 and not result["none"], (step, result)
    assert step["0.1"] < 0.2 and result["0.1"], (step, result)


@pytest.mark.parametrize("name", ["panda", "panda_2f85"])
def test_velocity_feedforward_keeps_the_joints_on_their_moving_targets(name):
    """Moving at the skills' 0.1 m/s, a position servo trails its target by its lag (kd / kp
    x the target's velocity: 8 mm at the Panda's hand); led by that lag, the joints stay on
    the IK's targets (the Panda's hand within 0.2 mm). Not the Gen3: in this motion its IK
    itself trails by 7 mm and its joints' trail changes little (0.0045 -> 0.0040 rad)."""
    trail, hand = {}, {}
    for ff in (False, True):
        robot, _, data = scene(compose_robot_config(name))
        robot.velocity_feedforward = ff
        down = robot.body_quat_from_train(np.array([1.0, 0.0, 0.0, 0.0]))
        target = robot.site_pose()[0]
        for _ in range(40):  # turn to pointing down first (the panda_2f85's home is not), within the joints' speed limit
            robot.solve_ik(target, down, 0.05)
            robot.step(25)
        joints, cartesian = [], []
        for i in range(40):
            target = target + np.array([0.0, 0.005, -0.002])
            robot.solve_ik(target, down, 0.05)
            robot.step(25)
            if i >= 20:  # past the start-up
                joints.append(np.abs(data.qpos[robot.ids.arm_qpos] - robot.q_target).mean())
                cartesian.append(np.linalg.norm(robot.site_pose()[0] - target))
        trail[ff], hand[ff] = float(np.mean(joints)), float(np.mean(cartesian))
    assert trail[True] < 0.1 * trail[False], trail
    if name == "panda":
        assert hand[True] < 0.0002 and hand[False] > 0.005, hand


def test_the_servo_feed_forward_keeps_the_pandas_hand_on_a_moving_target():
    from vdemo.deploy.tracking import tracking_trail

    rcfg = compose_robot_config("panda")
    off, on = tracking_trail(rcfg, feedforward=False), tracking_trail(rcfg, feedforward=True)
    assert all(off[a][0] > 0.005 for a in off)  # the servo's lag, (kd + damping) / kp x 0.1 m/s
    assert all(trail - ik < 0.001 for trail, ik in on.values())  # what is left is the IK's own
    assert all(on[a][0] < off[a][0] for a in on)


def _pad_gap(robot, data) -> float:
    left, right = (np.mean([data.geom_xpos[g] for g in pads], axis=0) for pads in (robot.ids.left_pads, robot.ids.right_pads))
    return float(np.linalg.norm(left - right))


@pytest.mark.parametrize("name", ROBOTS)
def test_each_robots_fingers_close_at_its_hands_speed_not_menageries_snap(name):
    """``gripper_stroke_time``: open to closed takes the real hand's time (bug: Menagerie's
    servos shut the fingers at 0.6-1.7 m/s, and the skills let go of what they had grasped)."""
    def closing_speeds(rcfg):
        robot, model, data = scene(rcfg)
        robot.step(100)
        robot.command_gripper(True)
        assert robot.gripper_moving() == (rcfg.gripper_stroke_time is not None)  # what the runtime waits on
        gaps = [_pad_gap(robot, data)]
        for _ in range(60):  # 1.5 s in 25 ms steps
            robot.step(round(0.025 / model.opt.timestep))
            gaps.append(_pad_gap(robot, data))
        assert robot.gripper_commanded_closed() and not robot.gripper_moving()
        return -np.diff(gaps) / 0.025, gaps
    rcfg = compose_robot_config(name)
    speeds, gaps = closing_speeds(rcfg)
    top = (gaps[0] - gaps[-1]) / rcfg.gripper_stroke_time  # the stroke at the hand's speed
    assert top < 0.16 and speeds.max() < 1.5 * top  # m/s of opening: the datasheets' 0.1 and 0.15
    assert gaps[-1] < gaps[0] - 0.05  # and it does close
    snapped, _ = closing_speeds(OmegaConf.merge(rcfg, {"gripper_stroke_time": None}))
    assert snapped.max() > 3 * speeds.max()
