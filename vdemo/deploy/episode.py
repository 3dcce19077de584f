"""One deployment episode: sample a table scene, plan with the HTN planner, run the plan on
the configured arm, and report each operator's outcome."""

from __future__ import annotations

import mujoco
import numpy as np
import torch
from tensordict import TensorDict
from tensordict.nn import InteractionType, set_interaction_type

from vdemo.collectors.scripted_operator import ScriptedOperator
from vdemo.collectors.teleop import controller_to_action
from vdemo.config import load_config, repo_path
from vdemo.deploy.objects import sample_object
from vdemo.deploy.tabletop import build_tabletop
from vdemo.objectives.action_scaling import move_affine, policy_to_env
from vdemo.planning.abstraction import BOX, Grid
from vdemo.planning.load import load_domain
from vdemo.deploy.runtime import Runtime
from vdemo.deploy.arm import Robot
from vdemo.training.package import load_skill_policy


class ScriptedStandIn:
    """The scripted virtual operator as a policy: observation + target -> env action."""

    def __init__(self, task: str, dcfg, seed: int):
        self.op = ScriptedOperator(task, seed=seed)
        self.max_t, self.max_r = dcfg.runtime.max_translation, np.deg2rad(dcfg.runtime.max_rotation_deg)

    def reset(self, observation, target_pose):
        self.op.reset(observation, target_pose)

    def __call__(self, observation, target_pose):
        return controller_to_action(self.op(observation, target_pose), target_pose, self.max_t, self.max_r)


class LearnedSkill:
    """A trained skill's deterministic policy, acting through the training action scaling."""

    def __init__(self, skill_dir):
        self.actor, self.cfg = load_skill_policy(skill_dir)
        self.scale, self.offset = move_affine(self.cfg.env.action.max_translation, self.cfg.env.action.max_rotation_deg)

    def reset(self, observation, target_pose):
        pass

    def __call__(self, observation, target_pose):  # once per decision: no imports in here
        td = TensorDict({"observation": torch.as_tensor(observation).float()}, [])
        with torch.no_grad(), set_interaction_type(InteractionType.DETERMINISTIC):
            td = self.actor(td)
        move = policy_to_env(td["action", "move"], self.scale, self.offset)
        return torch.cat([move, td["action", "grip"]]).numpy()


def make_policies(dcfg, seed: int) -> dict:
    if dcfg.policy == "scripted":
        return {"pickUp": ScriptedStandIn("grasp", dcfg, seed), "place": ScriptedStandIn("place", dcfg, seed)}
    if dcfg.policy != "skills":
        raise ValueError(f"policy={dcfg.policy!r}: choose 'skills' or 'scripted'")
    root = repo_path(dcfg.skills)
    return {"pickUp": LearnedSkill(root / "grasp_and_lift"), "place": LearnedSkill(root / "place")}


def sample_layout(dcfg, rng):
    """Object name -> (ObjectSpec, xy) and the box xy, per the task's placement rules."""
    world = load_config([]).env.world
    ws = dcfg.workspace
    grid = Grid(cell=ws.cell, x=tuple(ws.x), y=tuple(ws.y))
    if dcfg.task.name == "pick_and_place":
        for _ in range(1000):
            side = rng.choice([-1.0, 1.0])
            oxy = (rng.uniform(ws.x[0] + 0.03, ws.x[1] - 0.03), side * rng.uniform(0.05, ws.y[1] - 0.03))
            bxy = (rng.uniform(ws.x[0] + 0.05, ws.x[1] - 0.05), -side * rng.uniform(0.12, ws.y[1] + 0.05))
            if np.hypot(oxy[0] - bxy[0], oxy[1] - bxy[1]) >= ws.box_spacing + 0.07:
                return {"target": (sample_object(dcfg.object, rng, world), oxy)}, bxy, grid
        raise RuntimeError("could not sample a pick-and-place layout")
    from vdemo.planning.problems import clear_and_place_scene

    scene = clear_and_place_scene(rng, grid, int(dcfg.obstacles))
    layout = {}
    for o in scene.objects:
        kind = "water_bottle" if o.name == "bottle" else "cylinder"
        layout[o.name] = (sample_object(kind, rng, world), (o.x, o.y))
    return layout, (ws.x[0] + 0.05, ws.y[1] + 0.15), grid


def run_episode(dcfg, *, on_step=None, policies=None) -> dict:
    rng = np.random.default_rng(int(dcfg.seed))
    layout, box_xy, grid = sample_layout(dcfg, rng)
    rcfg = dcfg.robot
    spec = build_tabletop(rcfg, [(n, s, xy) for n, (s, xy) in layout.items()], box_xy)
    model = spec.compile()
    data = mujoco.MjData(model)
    robot = Robot(rcfg, model, data, spec)
    robot.reset_home()
    mujoco.mj_step(model, data, 50)
    domain = load_domain(dcfg.task.name, dcfg.skills)
    runtime = Runtime(dcfg.runtime, robot, model, data, grid, {n: s for n, (s, _) in layout.items()}, box_xy,
                      policies or make_policies(dcfg, int(dcfg.seed)), on_step=on_step)
    runtime.robot_at = "home"
    if dcfg.task.name == "pick_and_place":
        tasks = [("pick_and_place", "target", str(dcfg.mode), BOX)]
    else:
        tasks = [("clear_and_place", "bottle", BOX)]
    result = runtime.execute(domain, tasks)
    final = runtime.sense()
    target = "target" if dcfg.task.name == "pick_and_place" else "bottle"
    in_box = ("at", target, BOX) in final.facts
    # obstacles the plan set out to remove (the blockers); cleared = those now off the table
    planned = {step.split(", ")[1].rstrip(")") for step in result.plan if step.startswith("pickUp(top, cyl")}
    obstacles = sorted(planned)
    cleared = sum(("at", n, "disposal") in final.facts for n in obstacles)
    return {"plan": result.plan, "outcomes": result.outcomes, "success": bool(result.success and in_box),
            "failed_operator": result.failed_operator, "replans": result.replans,
            "obstacles": len(obstacles), "obstacles_cleared": cleared, "runtime": runtime}


def compose_deploy_config(overrides: list[str]):
    from vdemo.config import compose

    from vdemo.deploy_config import validate_deploy

    cfg = compose("deploy", overrides)
    validate_deploy(cfg)
    return cfg
