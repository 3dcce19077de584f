"""The hand's descriptor in the observation (``env.observe_hand``): drawn with the body in the
training world, read from the robot's hand body at deployment, and weights trained without
it widened so that they act as before."""

import mujoco
import numpy as np
import pytest
import torch
from omegaconf import OmegaConf
from tensordict import TensorDict
from tensordict.nn import InteractionType, set_interaction_type

from conftest import ROOT
from vdemo.config import ConfigError, load_config
from vdemo.deploy.adapter import SkillAdapter, SkillFrame
from vdemo.deploy.arm import Robot
from vdemo.deploy.tabletop import build_tabletop
from vdemo.deploy_config import compose_robot_config
from vdemo.envs.embodiment import hand_descriptor, hand_statistics, load_hand_body, read_embodiment
from vdemo.envs.make import build_physics, make_env
from vdemo.envs.observations import GRASP_LAYOUT, HAND, HAND_DESCRIPTOR, layout_for, observation_fields, task_layout
from vdemo.object_config import sample_object
from vdemo.robot_config import validate_robot
from vdemo.training.agent import Agent, load_skill_weights, start_policy

FLOATING = ROOT / "skills" / "starts" / "grasp_and_lift_floating"  # weights trained without the hand descriptor

EMBODIMENT = ["env=embodiment", "env.embodiment.training_fraction=0.3", "env.embodiment.wrist_radius=[0.03,0.07]",
              "env.embodiment.wrist_length=[0.04,0.1]"]


def test_the_hand_is_the_last_field_and_is_required():
    layout = layout_for("grasp", True)
    assert layout.fields[:-1] == GRASP_LAYOUT.fields and layout.fields[-1] == HAND
    assert layout_for("place", False) is not None and layout_for("grasp", False) == GRASP_LAYOUT
    zero = np.zeros(3)
    scene = {"corners": np.zeros((8, 3)), "object_pos": zero, "object_quat": [1, 0, 0, 0], "object_linvel": zero,
             "object_angvel": zero, "ee_pos": zero, "gripper_quat": [1, 0, 0, 0], "gripper_linvel": zero,
             "gripper_angvel": zero, "grasped": False, "grasp_type": "top"}
    with pytest.raises(ValueError, match="observes the hand"):
        observation_fields(layout, **scene)
    assert layout.pack(observation_fields(layout, **scene, hand=np.arange(HAND[1]))).shape == (layout.size,)


@pytest.mark.parametrize("task", ["grasp", "place", "push"])
def test_training_world_observes_each_episodes_drawn_body(task):
    """The descriptor is the episode's body, and the rest of the observation is the same as
    without it, number for number (the draw's random stream is unchanged)."""
    cfg = load_config([f"task={task}", *EMBODIMENT, "env.observe_hand=true"])
    plain = make_env(load_config([f"task={task}", *EMBODIMENT]), seed=5)
    env = make_env(cfg, seed=5)
    layout, bodies = task_layout(cfg), set()
    for _ in range(4):
        obs, base = env.reset()["observation"].numpy(), plain.reset()["observation"].numpy()
        drawn = env.dm_task.embodiment
        assert np.array_equal(layout.unpack(obs)["hand"], hand_descriptor(drawn).astype(np.float32))
        assert np.array_equal(obs[:-HAND[1]], base)
        bodies.add(drawn)
    assert len(bodies) > 1


def test_without_the_draw_the_hand_is_the_training_grippers():
    cfg = load_config(["task=grasp", "env.observe_hand=true"])
    obs = make_env(cfg, seed=0).reset()["observation"].numpy()
    own = read_embodiment(build_physics(cfg))
    assert np.allclose(task_layout(cfg).unpack(obs)["hand"], hand_descriptor(own))
    mean, var = hand_statistics(cfg, own)
    assert np.array_equal(mean, hand_descriptor(own)) and not var.any()


def test_hand_statistics_follow_the_configured_ranges():
    cfg = load_config(["task=grasp", *EMBODIMENT, "env.observe_hand=true"])
    mean, var = hand_statistics(cfg, read_embodiment(build_physics(cfg)))
    e = cfg.env.embodiment
    i = HAND_DESCRIPTOR.index("palm_half_x")
    lo, hi = e.palm_half_x
    own = 0.045  # the training gripper's, in 30 % of the episodes
    expected = 0.3 * own + 0.7 * (lo + hi) / 2
    assert abs(mean[i] - expected) < 0.002 and var[i] > 0


def _skill_agent(observe_hand: bool):
    cfg = load_config(["task=grasp", *EMBODIMENT, f"env.observe_hand={str(observe_hand).lower()}"])
    agent = Agent(task_layout(cfg).size, cfg.algo)
    stats = hand_statistics(cfg, read_embodiment(build_physics(cfg))) if observe_hand else None
    load_skill_weights(agent, FLOATING, stats)
    return agent, stats


@pytest.mark.parametrize("source", ["skill", "checkpoint"])
def test_weights_without_the_hand_widen_and_act_as_before(source):
    plain, _ = _skill_agent(False)
    wide, (mean, var) = _skill_agent(True)
    if source == "checkpoint":  # a trainer's checkpoint: the agent's own state, as init_from reads it
        state = plain.state_dict()
        wide = Agent(wide.obs_size, load_config(["task=grasp"]).algo)
        start_policy(wide, state["obs_size"], state["policy"], state["norm"], "init_from=ckpt", (mean, var))
    assert np.allclose(wide.norm.mean[-HAND[1]:].numpy(), mean) and np.allclose(wide.norm.var[-HAND[1]:].numpy(), var)
    obs = make_env(load_config(["task=grasp"]), seed=1).reset()["observation"].expand(6, -1)
    hands = torch.rand(6, HAND[1]) * 0.1  # any hand: the new columns are zero
    with torch.no_grad(), set_interaction_type(InteractionType.DETERMINISTIC):
        a = plain.actor(TensorDict({"observation": obs}, [6]))
        b = wide.actor(TensorDict({"observation": torch.cat([obs, hands], -1)}, [6]))
    # equal up to rounding: a product over 60 inputs may sum in other blocks than over 53
    assert torch.allclose(a["action", "move"], b["action", "move"], atol=1e-6, rtol=0)
    assert torch.equal(a["action", "grip"], b["action", "grip"])
    # the widened columns learn: they are parameters like the others
    first = next(m for m in wide.policy_net.modules() if isinstance(m, torch.nn.Linear))
    assert first.weight.shape[1] == GRASP_LAYOUT.size + HAND[1] and first.weight.requires_grad


def test_weights_of_another_size_are_refused_naming_init_from():
    cfg = load_config(["task=place"])
    agent = Agent(task_layout(cfg).size, cfg.algo)
    with pytest.raises(ConfigError, match=f"init_from=.*weights for {GRASP_LAYOUT.size} observation numbers"):
        load_skill_weights(agent, FLOATING, (np.zeros(HAND[1]), np.ones(HAND[1])))


def test_robots_name_their_hand_body_and_a_missing_one_is_named():
    for name, hand in (("panda", "panda"), ("gen3_2f85", "gen3_2f85"), ("panda_2f85", "robotiq_2f85")):
        assert compose_robot_config(name).hand_body == hand
    bad = OmegaConf.merge(compose_robot_config("panda"), {"hand_body": "pandas"})
    with pytest.raises(ConfigError, match=r"robot.hand_body='pandas': no file conf/hand_body/pandas.yaml; known: gen3_2f85, panda, robotiq_2f85"):
        validate_robot(bad)


@pytest.mark.parametrize("name", ["panda", "gen3_2f85"])
def test_adapter_gives_the_robots_hand_to_a_skill_that_observes_it(name):
    rcfg = compose_robot_config(name)
    obj = sample_object("cylinder", np.random.default_rng(0))
    spec = build_tabletop(rcfg, [("target", obj, (0.5, 0.05))], (0.5, -0.2))
    model = spec.compile()
    data = mujoco.MjData(model)
    robot = Robot(rcfg, model, data, spec)
    robot.reset_home()
    kwargs = {"layout": "grasp", "obj": "target", "half_extents": obj.half_extents, "grasp_type": "top",
              "frame": SkillFrame((0.5, 0.0), 0.0), "max_translation": 0.005, "max_rotation_deg": 1.0,
              "control_timestep": 0.05}
    hand = hand_descriptor(robot.hand_body)
    assert np.array_equal(hand, hand_descriptor(load_hand_body(rcfg.hand_body)))
    wide = SkillAdapter(robot, model, data, hand=hand, **kwargs).observation()
    plain = SkillAdapter(robot, model, data, **kwargs).observation()
    assert np.array_equal(wide[:-HAND[1]], plain)
    assert np.array_equal(layout_for("grasp", True).unpack(wide)["hand"], hand.astype(np.float32))
    # the hand body's palm is inside the open hand the model has, as wide across the closing axis
    along, across = robot.hand_half_extents
    assert robot.hand_body.palm_half_x <= along + 0.005 and abs(robot.hand_body.palm_half_y - across) < 0.005


def test_demos_record_the_hand_and_demos_without_it_name_the_key(tmp_path):
    """The scripted operator acts alike with the hand observed; a run that observes the hand
    refuses demos recorded without it, naming env.observe_hand."""
    from vdemo.collectors.demos import DatasetError, DemoDataset
    from vdemo.collectors.recorder import record

    runs = {}
    for hand in (False, True):
        out = tmp_path / f"hand_{hand}"
        record(load_config(["task=grasp", "stage=random_height", "demos.n=1", "demos.top_fraction=0",
                            f"env.observe_hand={str(hand).lower()}", f"demos.out={out}"]))
        runs[hand] = out
    wide = DemoDataset(runs[True], layout_for("grasp", True)).episode(0)
    plain = DemoDataset(runs[False], GRASP_LAYOUT).episode(0)
    assert torch.equal(wide["observation"][:, :-HAND[1]], plain["observation"])
    assert torch.equal(wide["action", "move"], plain["action", "move"])
    own = hand_descriptor(read_embodiment(build_physics(load_config(["task=grasp"])))).astype(np.float32)
    assert np.array_equal(wide["observation"][:, -HAND[1]:].numpy(), np.tile(own, (len(wide), 1)))
    with pytest.raises(DatasetError, match="record the demos with the env's env.observe_hand"):
        DemoDataset(runs[False], layout_for("grasp", True))


def test_a_robot_without_a_hand_body_is_refused_at_the_start(tmp_path):
    """Runtime construction, not the skill's first decision, names robot.hand_body."""
    import shutil
    from types import SimpleNamespace

    import yaml

    from vdemo.deploy.runtime import Runtime
    from vdemo.deploy_config import compose_deploy_config, compose_plan_config
    from vdemo.skills.repository import build_domain

    skills = tmp_path / "skills"
    shutil.copytree(ROOT / "skills", skills, ignore=shutil.ignore_patterns("*.csv", "*.png", "*.onnx", "grasp_states"))
    config = skills / "grasp_and_lift" / "config.yaml"
    cfg = yaml.safe_load(config.read_text())
    cfg["env"]["observe_hand"] = True
    config.write_text(yaml.safe_dump(cfg))
    _, repo = build_domain(compose_plan_config(["domain=pick_and_place"]).domain, skills)
    dcfg = compose_deploy_config([]).runtime
    arm = SimpleNamespace(hand_body=None, cfg=SimpleNamespace(name="bare"))
    with pytest.raises(ConfigError, match="robot.hand_body: robot bare names no hand body.*skill pickUp observes the hand"):
        Runtime(dcfg, arm, None, None, None, {}, (0.0, 0.0), {"pickUp": object()}, repository=repo)
    arm.hand_body = load_hand_body("panda")
    rt = Runtime(dcfg, arm, None, None, None, {}, (0.0, 0.0), {"pickUp": object()}, repository=repo)
    assert np.array_equal(rt._skill_terms(rt.trained("pickUp"))["hand"], hand_descriptor(arm.hand_body))


def test_a_skill_whose_weights_and_config_disagree_on_the_hand_is_refused(tmp_path):
    import shutil

    import yaml

    from vdemo.skills.policy import load_skill_policy
    from vdemo.storage import StorageError

    skill = tmp_path / "grasp_and_lift"
    shutil.copytree(FLOATING, skill, ignore=shutil.ignore_patterns("*.csv", "*.png", "*.onnx"))
    for config in (skill / "config.yaml", skill / "top" / "config.yaml"):
        cfg = yaml.safe_load(config.read_text())
        cfg["env"]["observe_hand"] = True
        config.write_text(yaml.safe_dump(cfg))
    with pytest.raises(StorageError, match=f"weights for {GRASP_LAYOUT.size} observation numbers, and its config's "
                                           f"observation has {GRASP_LAYOUT.size + HAND[1]}"):
        load_skill_policy(skill)
