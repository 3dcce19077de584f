import mujoco
import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf

from conftest import ROOT
from vdemo.deploy.adapter import SkillAdapter, SkillFrame
from vdemo.deploy.arm import ROBOT_PREFIX, Robot, RobotConfigError
from vdemo.deploy.objects import revolution_mesh
from vdemo.deploy.tabletop import build_tabletop
from vdemo.deploy_config import compose_robot_config
from vdemo.envs.observations import GRASP_LAYOUT, PLACE_LAYOUT, layout_for
from vdemo.object_config import object_config, sample_object

RCFG = compose_robot_config("panda")


@pytest.fixture
def scene():

    obj = sample_object("cylinder", np.random.default_rng(0))
    spec = build_tabletop(RCFG, [("target", obj, (0.5, 0.05))], (0.5, -0.2))
    model = spec.compile()
    data = mujoco.MjData(model)
    robot = Robot(RCFG, model, data, spec)
    robot.reset_home()
    return robot, model, data, obj


def test_panda_ik_reach_converges(scene):
    robot, model, data, _ = scene
    goal = np.array([0.45, -0.1, 0.25])
    down = robot.body_quat_from_train(np.array([1.0, 0, 0, 0]))
    for _ in range(60):
        robot.solve_ik(goal, down, 0.05)
        mujoco.mj_step(model, data, 25)
    pos, _ = robot.site_pose()
    assert np.linalg.norm(pos - goal) < 0.005
    # the hand points down: the training frame is level
    assert abs(robot.train_frame_quat()[0]) > 0.99


def test_finger_pads_come_from_the_config(scene):
    robot, model, *_ = scene
    for pads, body in ((robot.ids.left_pads, "left_finger"), (robot.ids.right_pads, "right_finger")):
        b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, ROBOT_PREFIX + body)
        assert len(pads) == 5 and all(model.geom_bodyid[g] == b for g in pads)


def test_adapter_observation_layouts_equal_training(scene):
    robot, model, data, obj = scene
    frame = SkillFrame((0.5, 0.0), 0.0)
    grasp = SkillAdapter(robot, model, data, layout="grasp", obj="target", half_extents=obj.half_extents,
                         grasp_type="top", frame=frame, max_translation=0.005, max_rotation_deg=1.0, control_timestep=0.05)
    obs = grasp.observation()
    assert obs.shape == (GRASP_LAYOUT.size,)
    f = GRASP_LAYOUT.unpack(obs)
    assert np.allclose(f["ee_pos"], frame.pos_in(robot.ee_point()), atol=1e-6)
    assert np.allclose(f["object_pos"], [0.0, 0.05, obj.half_extents[2]], atol=3e-3)
    assert list(f["grasp_type"]) == [1.0, 0.0] and f["grasped"][0] == 0.0
    place = SkillAdapter(robot, model, data, layout="place", obj="target", half_extents=obj.half_extents,
                         zone_world=np.array([0.5, -0.2, 0.01]), frame=frame, max_translation=0.005,
                         max_rotation_deg=1.0, control_timestep=0.05)
    assert place.observation().shape == (PLACE_LAYOUT.size,)
    # an action moves the target exactly as in training
    before = grasp.target_pos.copy()
    grasp.apply(np.array([0.01, 0, 0, 1, 0, 0, 0, 0], np.float32))
    assert np.allclose(grasp.target_pos - before, [0.005, 0, 0])


def test_adapter_clamps_the_targets_height_to_the_training_region(scene):
    """The training env clamps P_target to its region; so does the adapter, in height: a hand
    held up by an object keeps its target at the table top however long the skill pushes down,
    and a skill's terms carry its training region's heights."""
    robot, model, data, obj = scene
    frame = SkillFrame((0.5, 0.0), 0.0)
    kwargs = dict(layout="grasp", obj="target", half_extents=obj.half_extents, grasp_type="top", frame=frame,
                  max_translation=0.01, max_rotation_deg=1.0, control_timestep=0.05)
    down = np.array([0, 0, -0.01, 1, 0, 0, 0, 0], np.float32)
    clamped, free = SkillAdapter(robot, model, data, target_height=(0.0, 0.5), **kwargs), SkillAdapter(robot, model, data, **kwargs)
    start = clamped.target_pos[2]
    steps = int(start / 0.01) + 5
    for _ in range(steps):
        clamped.apply(down)
    assert clamped.target_pos[2] == 0.0
    for _ in range(steps):
        free.apply(down)
    assert free.target_pos[2] < -0.03  # without the floor it runs on below the table
    up = SkillAdapter(robot, model, data, target_height=(-1.0, 0.3), **kwargs)  # starts where free left the arm
    for _ in range(int((0.3 - up.target_pos[2]) / 0.01) + 5):
        up.apply(-down)
    assert up.target_pos[2] == pytest.approx(0.3)


def test_a_skills_terms_carry_its_training_regions_heights():
    from vdemo.deploy.runtime import Runtime
    from vdemo.deploy_config import compose_deploy_config, compose_plan_config
    from vdemo.skills.repository import build_domain

    from types import SimpleNamespace

    from vdemo.envs.embodiment import load_hand_body

    _, repo = build_domain(compose_plan_config(["domain=pick_and_place"]).domain, ROOT / "skills")
    arm = SimpleNamespace(hand_body=load_hand_body("panda"), cfg=SimpleNamespace(name="panda"))
    rt = Runtime(compose_deploy_config([]).runtime, arm, None, None, None, {}, (0.0, 0.0), {}, repository=repo)
    for op in ("pickUp", "place"):
        trained = rt.trained(op)
        terms = rt._skill_terms(trained)
        assert terms["target_height"] == (trained.env.world.region_low[2], trained.env.world.region_high[2]) == (0.0, 0.5)
        assert terms["max_translation"] == trained.env.action.max_translation


def test_adapter_decision_mean_velocities_are_the_hands_displacement(scene):
    """A skill trained with env.velocity=decision_mean sees the arm's last decision's
    displacement over its duration, in the skill frame; zero on the operator's first decision."""
    robot, model, data, obj = scene
    frame = SkillFrame((0.5, 0.0), 0.3)
    grasp = SkillAdapter(robot, model, data, layout="grasp", obj="target", half_extents=obj.half_extents,
                         grasp_type="side", frame=frame, max_translation=0.005, max_rotation_deg=1.0,
                         control_timestep=0.05, velocity="decision_mean")
    f = GRASP_LAYOUT.unpack(grasp.observation())
    assert not f["gripper_linvel"].any() and not f["gripper_angvel"].any() and not f["object_linvel"].any()
    for _ in range(3):
        before = frame.pos_in(robot.ee_point())
        grasp.apply(np.array([0.0, 0.004, -0.003, 1, 0, 0, 0, 0], np.float32))
        f = GRASP_LAYOUT.unpack(grasp.observation())
    assert np.allclose(f["gripper_linvel"], (frame.pos_in(robot.ee_point()) - before) / 0.05, atol=1e-5)
    assert np.linalg.norm(f["gripper_linvel"]) > 0.05  # the arm moved about 5 mm in the decision


def test_missing_frame_in_robot_config_is_a_clear_error():
    bad = OmegaConf.merge(RCFG, {"ee_body": "flange"})
    with pytest.raises(RobotConfigError, match="ee_body 'flange'"):
        build_tabletop(bad, [], (0.5, -0.2))
    spec = build_tabletop(RCFG, [], (0.5, -0.2))
    model = spec.compile()
    with pytest.raises(RobotConfigError, match="arm_joints"):
        Robot(OmegaConf.merge(RCFG, {"arm_joints": ["joint1", "elbow"]}), model, mujoco.MjData(model), spec)


def test_revolution_mesh_is_closed_and_sized():
    prof = [(z, f * 0.0225) for z, f in object_config("water_bottle").profile]  # a 0.045 m bottle
    verts, faces = revolution_mesh(prof)
    assert np.isclose(np.abs(verts[:, :2]).max(), 0.0225, atol=1e-6) and np.isclose(verts[:, 2].max(), 0.2)
    edges = {}
    for f in faces:
        for a, b in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0])):
            edges[frozenset((a, b))] = edges.get(frozenset((a, b)), 0) + 1
    assert set(edges.values()) == {2}  # every edge shared by two triangles: watertight


@pytest.mark.slow
def test_scripted_stand_in_pick_and_place_on_the_panda():
    from vdemo.deploy.episode import make_policies, run_episode
    from vdemo.deploy_config import compose_deploy_config

    cfg = compose_deploy_config(["task=pick_and_place", "object=cylinder", "mode=top", "policy=scripted", "seed=0"])
    policies = make_policies(cfg, 0)
    policies["place"] = FirstObservation(policies["place"])
    result = run_episode(cfg, policies=policies)
    assert result["plan"][1] == "pickUp(top, target)" and len(result["plan"]) == 5
    assert result["success"], [(o.step, o.reason) for o in result["outcomes"]]
    # place starts holding the object: its first observation has G = 1, as in training
    assert PLACE_LAYOUT.unpack(policies["place"].first)["grasped"][0] == 1.0


class FirstObservation:
    """Wraps a policy and keeps the first observation it was given."""

    def __init__(self, policy):
        self.policy, self.first = policy, None

    def reset(self, observation, target_pose):
        self.policy.reset(observation, target_pose)

    def __call__(self, observation, target_pose):
        if self.first is None:
            self.first = observation.copy()
        return self.policy(observation, target_pose)


class Hold:
    """A pickUp stand-in that keeps the hand still, open (``close=False``) or closed."""

    def __init__(self, close: bool = False):
        self.action = np.array([0, 0, 0, 1, 0, 0, 0, float(close)], np.float32)

    def reset(self, observation, target_pose):
        pass

    def __call__(self, observation, target_pose):
        return self.action


def Fumble():
    """Never closes the gripper."""
    return Hold(close=False)


def test_runtime_detects_a_failed_operator_and_replans():
    from vdemo.deploy.episode import make_policies, run_episode
    from vdemo.deploy_config import compose_deploy_config

    cfg = compose_deploy_config(["task=pick_and_place", "object=cylinder", "mode=top", "policy=scripted",
                                 "runtime.plans.replan=true", "runtime.plans.max_replans=1", "runtime.pick.steps=20"])
    policies = {"pickUp": Fumble(), "place": make_policies(cfg, 0)["place"]}
    result = run_episode(cfg, policies=policies)
    assert not result["success"] and result["failed_operator"] == "pickUp(top, target)"
    assert result["replans"] == 1
    picks = [o for o in result["outcomes"] if o.step.startswith("pickUp")]
    assert len(picks) == 2 and not any(o.success for o in picks) and picks[0].reason == "step limit"


def test_place_region_box_counts_an_object_wholly_on_the_box_floor():
    from vdemo.deploy.runtime import Runtime
    from vdemo.planning.abstraction import Grid

    cube = sample_object("cube", np.random.default_rng(0))
    cfg = OmegaConf.create({"place": {"region": "box"}})
    rt = Runtime(cfg, None, None, None, Grid(cell=0.04, x=(0.4, 0.6), y=(-0.2, 0.2)), {"target": cube}, (0.5, -0.2), {})
    at = {"xyz": np.array([0.55, -0.2, 0.03])}
    rt.object_xyz = lambda name: at["xyz"]
    assert rt._in_place_region("target", np.array([-0.05, 0.0, 0.0]), 0.02)  # 5 cm off centre, inside the box
    at["xyz"] = np.array([0.5 + 0.12, -0.2, 0.03])  # over the wall
    assert not rt._in_place_region("target", np.array([-0.12, 0.0, 0.0]), 0.02)
    cfg.place.region = "zone"  # the training criterion: within zone_radius of the centre
    at["xyz"] = np.array([0.55, -0.2, 0.03])
    assert not rt._in_place_region("target", np.array([-0.05, 0.0, 0.0]), 0.02)
    assert rt._in_place_region("target", np.array([-0.01, 0.0, 0.0]), 0.02)
    cfg.place.region = "tray"
    with pytest.raises(ValueError, match=r"runtime\.place\.region"):
        rt._in_place_region("target", np.zeros(3), 0.02)


def test_predefined_moves_start_and_stop_smoothly():
    from vdemo.deploy.runtime import _min_jerk

    t = np.linspace(0, 1, 101)
    s = np.array([_min_jerk(x) for x in t])
    assert s[0] == 0 and s[-1] == pytest.approx(1) and np.all(np.diff(s) >= 0)
    assert s[1] < 1e-4 and 1 - s[-2] < 1e-4  # zero velocity at both ends


def test_pick_up_starts_clear_above_a_tall_object():
    from vdemo.deploy.episode import make_policies, run_episode
    from vdemo.deploy_config import compose_deploy_config

    cfg = compose_deploy_config(["task=pick_and_place", "object=water_bottle", "mode=top", "policy=scripted",
                                 "runtime.pick.steps=1"])
    first = FirstObservation(Fumble())
    result = run_episode(cfg, policies={"pickUp": first, "place": make_policies(cfg, 0)["place"]})
    bottle_height = 2 * result["runtime"].objects["target"].half_extents[2]
    assert bottle_height + 0.01 > cfg.runtime.motion.approach_height  # the 0.2 m approach alone would not clear it
    layout = layout_for("grasp", observe_hand=first.first.size != GRASP_LAYOUT.size)  # as the packaged skill observes
    ee_height = layout.unpack(first.first)["ee_pos"][2]  # skill frame: z above the table
    assert ee_height >= bottle_height + cfg.runtime.pick.approach_clearance - cfg.runtime.motion.reach_tolerance


class Opener:
    """Wraps a policy and always asks for the hand to open."""

    def __init__(self, policy):
        self.policy = policy

    def reset(self, observation, target_pose):
        self.policy.reset(observation, target_pose)

    def __call__(self, observation, target_pose):
        return np.concatenate([self.policy(observation, target_pose)[:-1], [0.0]])


@pytest.mark.slow
@pytest.mark.parametrize("hold", [True, False])
def test_place_keeps_the_hand_closed_only_if_trained_so_and_a_drop_is_read_back(tmp_path, hold):
    """A place skill trained with task.hold_grip (the packaged one) keeps the hand closed as in
    its training world whatever its C; one trained without opens when C says so."""
    import shutil

    import yaml

    from vdemo.deploy.episode import make_policies, run_episode
    from vdemo.deploy_config import compose_deploy_config

    skills = tmp_path / "skills"
    shutil.copytree(ROOT / "skills", skills, ignore=shutil.ignore_patterns("*.csv", "*.png", "*.onnx"))
    config = skills / "place" / "config.yaml"
    trained = yaml.safe_load(config.read_text())
    assert trained["task"]["hold_grip"]  # the packaged place skill
    trained["task"]["hold_grip"] = hold
    config.write_text(yaml.safe_dump(trained))
    cfg = compose_deploy_config(["task=pick_and_place", "object=cylinder", "mode=top", "policy=scripted",
                                 f"skills={skills}"])
    policies = make_policies(cfg, 0)
    policies["place"] = Opener(policies["place"])
    result = run_episode(cfg, policies=policies)
    place = next(o for o in result["outcomes"] if o.step.startswith("place"))
    assert place.success == hold and result["success"] == hold
    if not hold:
        assert place.reason == "dropped"
        assert result["runtime"].held is None  # out of the hand: a replan must not plan from holding


def test_pick_and_place_table_reports_task_success_with_replans():
    from vdemo.deploy.evaluation import pick_and_place_table

    # two seeds, one episode each: the first pickUp failed, a replan then finished the task
    rows = [dict(object="cube", mode="lat", seed=s, episode=0, success=True, failed="",
                 pickUp=False, move=False, place=False, release=False) for s in (0, 1)]
    line = pick_and_place_table(pd.DataFrame(rows)).splitlines()[2]
    assert line.startswith("| cube | lat | 0 ± 0.0 | 0 ± 0.0 | 0 ± 0.0 | 0 ± 0.0 | 100 ± 0.0 |")


@pytest.mark.slow
def test_place_is_not_dropped_while_the_object_moves_with_the_hand(monkeypatch):
    """G can flicker off (one pad touching) while the object is still carried."""
    from vdemo.deploy.episode import make_policies, run_episode
    from vdemo.deploy_config import compose_deploy_config

    real = SkillAdapter.grasped
    monkeypatch.setattr(SkillAdapter, "grasped", lambda self: False if self.layout.name == "place" else real(self))
    cfg = compose_deploy_config(["task=pick_and_place", "object=cylinder", "mode=top", "policy=scripted"])
    policies = make_policies(cfg, 0)
    result = run_episode(cfg, policies=policies)
    assert result["success"], [(o.step, o.reason) for o in result["outcomes"]]


def _adapter(scene, grasp_type):
    robot, model, data, obj = scene
    return SkillAdapter(robot, model, data, layout="grasp", obj="target", half_extents=obj.half_extents,
                        grasp_type=grasp_type, frame=SkillFrame((0.5, 0.0), 0.0), max_translation=0.005,
                        max_rotation_deg=1.0, control_timestep=0.05)


def test_the_adapter_passes_every_decision_of_the_skill_through(scene):
    """No runtime rule overrides a skill's action (the five assists of issue 16 went with the
    hand-observing grasp skill): a side grasp descends while still pointing down, a top grasp
    closes far from the object's centre, and a held object opens when the skill says so."""
    side = _adapter(scene, "side")
    before = side.target_pos.copy()
    side.apply(np.array([0.003, 0, -0.003, 1, 0, 0, 0, 0], np.float32))  # down and along, within M_P
    assert np.allclose(side.target_pos - before, [0.003, 0, -0.003])
    top = _adapter(scene, "top")
    top.apply(np.array([0, 0, 0, 1, 0, 0, 0, 1], np.float32))
    assert top.closing and top.robot.gripper_commanded_closed()
    top.grasped = lambda: True  # both pads on the object
    top.apply(np.array([0, 0, 0, 1, 0, 0, 0, 0], np.float32))
    assert not top.closing and not top.robot.gripper_commanded_closed()


def _pnp_run(folder, objects, policy="skills"):
    from vdemo.deploy.evaluation import write_tables

    rows = [dict(object=o, mode="top", seed=s, episode=e, success=(s + e) % 3 > 0, failed="",
                 pickUp=True, move=True, place=(s + e) % 3 > 0, release=(s + e) % 3 > 0)
            for o in objects for s in range(2) for e in range(3)]
    ops = pd.DataFrame([dict(object=r["object"], seed=r["seed"], episode=r["episode"], step="pickUp(top, target)") for r in rows])
    write_tables("pick_and_place", pd.DataFrame(rows), ops, folder, policy)
    return pd.DataFrame(rows)


def _combine(*folders):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "scripts/combine_task_tables.py", *map(str, folders)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120, check=False)


@pytest.mark.slow
def test_combined_task_tables_equal_one_run(tmp_path):
    whole = _pnp_run(tmp_path / "whole", ["cylinder", "cube"])
    _pnp_run(tmp_path / "a", ["cylinder"])
    _pnp_run(tmp_path / "b", ["cube"])
    out = _combine(tmp_path / "out", tmp_path / "a", tmp_path / "b")
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "out" / "table.md").read_text() == (tmp_path / "whole" / "table.md").read_text()
    assert len(pd.read_csv(tmp_path / "out" / "operators.csv")) == len(whole)
    assert (tmp_path / "out" / "chart.png").stat().st_size > 0


@pytest.mark.slow
def test_combining_task_tables_refuses_overlap_and_mixed_inputs(tmp_path):
    from vdemo.deploy.evaluation import combine_runs

    _pnp_run(tmp_path / "a", ["cylinder"])
    _pnp_run(tmp_path / "b", ["cylinder", "cube"])
    _pnp_run(tmp_path / "c", ["cube"], policy="scripted")
    with pytest.raises(ValueError, match="more than one run"):
        combine_runs([tmp_path / "a", tmp_path / "b"])
    out = _combine(tmp_path / "out", tmp_path / "a", tmp_path / "c")
    assert out.returncode != 0 and "different policies" in out.stderr
    (tmp_path / "d").mkdir()
    with pytest.raises(FileNotFoundError, match="no results.csv"):
        combine_runs([tmp_path / "a", tmp_path / "d"])
