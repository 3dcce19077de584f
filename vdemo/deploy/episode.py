"""One deployment episode: sample a table scene, plan with the HTN planner, run the plan on
the configured arm, and report each operator's outcome."""

from __future__ import annotations

import mujoco
import numpy as np

from vdemo.collectors.scripted_operator import ScriptedOperator
from vdemo.collectors.teleop import controller_to_action
from vdemo.deploy.arm import Robot, hand_extents
from vdemo.config import ConfigError
from vdemo.object_config import object_config, sample_object
from vdemo.deploy.runtime import Runtime
from vdemo.deploy.tabletop import build_tabletop
from vdemo.planning.abstraction import BOX, Grid
from vdemo.planning.problems import arrange_scene, clear_and_place_scene, pick_and_place_scene
from vdemo.skills.policy import SkillController
from vdemo.skills.repository import domain_and_repository, scene_reach


class ScriptedStandIn:
    """The scripted virtual operator as a policy: observation + target -> env action, within
    the step limits ``action`` (a skill's ``env.action``: the skill it stands in for)."""

    def __init__(self, task: str, action, seed: int):
        self.op = ScriptedOperator(task, seed=seed)
        self.max_t, self.max_r = action.max_translation, np.deg2rad(action.max_rotation_deg)

    def reset(self, observation, target_pose):
        self.op.reset(observation, target_pose)

    def __call__(self, observation, target_pose):
        return controller_to_action(self.op(observation, target_pose), target_pose, self.max_t, self.max_r)


STAND_IN_TASKS = {"grasp": "grasp", "place": "place", "push": "push"}  # observation layout -> the scripted operator's task


def make_policies(dcfg, seed: int, repository=None) -> dict:
    """A controller for every learned skill of the repository (``dcfg.skills``): its trained
    policy (none for a skill not yet trained), or with ``policy=scripted`` (or for the
    operators ``stand_ins`` names) the scripted operator of its observation layout, which
    stands in for trained and untrained alike."""
    if repository is None:
        repository = domain_and_repository(dcfg.task.name, dcfg.skills)[1]
    policies = {}
    unknown = set(dcfg.stand_ins) - {n for n, s in repository.skills.items() if s.kind == "learned"}
    if unknown:
        raise ConfigError(f"stand_ins={list(dcfg.stand_ins)}: {sorted(unknown)} are not learned operators of {repository.root}")
    for name, skill in repository.skills.items():
        if skill.kind != "learned":
            continue
        if dcfg.policy == "scripted" or name in dcfg.stand_ins:
            policies[name] = ScriptedStandIn(STAND_IN_TASKS[skill.observation_layout], skill.training_config().env.action,
                                             seed)
        elif dcfg.policy == "skills":
            if skill.trained:  # an untrained skill has no policy: the runtime refuses to run it
                policies[name] = SkillController(skill.folder)
        else:
            raise ValueError(f"policy={dcfg.policy!r}: choose 'skills' or 'scripted'")
    return policies


def sample_layout(dcfg, rng, repository=None, hand_sweep: float | None = None):
    """Object name -> (ObjectSpec, xy), the box xy, the grid and the plan's tasks, per the
    task's placement rules. Objects too wide to grasp are ``wide_object``s."""
    ws = dcfg.workspace
    grid = Grid.from_workspace(ws)
    name = dcfg.task.name
    wide = str(dcfg.wide_object)
    if name == "pick_and_place":
        scene = pick_and_place_scene(rng, grid, str(dcfg.object), float(ws.box_spacing))
        kinds = {"target": str(dcfg.object)}
        tasks = [("pick_and_place", "target", str(dcfg.mode), BOX)]
    elif name == "clear_and_place":
        reach = _reach(dcfg, repository, hand_sweep)["push"] if int(dcfg.wide_obstacles) else None
        scene = clear_and_place_scene(rng, grid, int(dcfg.obstacles), wide=int(dcfg.wide_obstacles),
                                      wide_radius=_wide_radius(wide), reach=reach)
        kinds = {o.name: "water_bottle" if o.name == "bottle" else wide if o.name.startswith("wide") else "cylinder"
                 for o in scene.objects}
        tasks = [("clear_and_place", "bottle", BOX)]
    else:
        reach = _reach(dcfg, repository, hand_sweep)
        scene, targets = arrange_scene(rng, grid, int(dcfg.arranged), reach["push"], reach["grasp_width"],
                                       radius=_wide_radius(wide))
        kinds = {o.name: wide for o in scene.objects}
        tasks = [("arrange", o, cell) for o, cell in targets]
    layout = {o.name: (sample_object(kinds[o.name], rng), (o.x, o.y)) for o in scene.objects}
    box_xy = scene.box_xy if scene.box_xy is not None else (grid.x[0] + 0.05, grid.y[1] + 0.15)
    return layout, tuple(box_xy), grid, tasks


def _reach(dcfg, repository, hand_sweep: float | None) -> dict:
    """``scene_reach`` of the task's skills, for a hand sweeping ``hand_sweep`` (default: the
    training gripper's)."""
    repository = repository or domain_and_repository(dcfg.task.name, dcfg.skills)[1]
    return scene_reach(repository) if hand_sweep is None else scene_reach(repository, hand_sweep)


def _wide_radius(kind: str) -> float:
    """The largest radius an object of config ``kind`` can have: the scene keeps it apart so."""
    cfg = object_config(kind)
    if cfg.diameter is None:
        raise ConfigError(f"wide_object={kind!r} has no diameter range (conf/tabletop_objects/{kind}.yaml)")
    return float(cfg.diameter[1]) / 2


def run_episode(dcfg, *, on_step=None, policies=None) -> dict:
    rng = np.random.default_rng(int(dcfg.seed))
    domain, repository = domain_and_repository(dcfg.task.name, dcfg.skills)
    layout, box_xy, grid, tasks = sample_layout(dcfg, rng, repository, hand_extents(dcfg.robot)[0][0])
    rcfg = dcfg.robot
    spec = build_tabletop(rcfg, [(n, s, xy) for n, (s, xy) in layout.items()], box_xy)
    model = spec.compile()
    data = mujoco.MjData(model)
    motion = dcfg.runtime.motion
    robot = Robot(rcfg, model, data, spec, table_clearance=motion.arm_table_clearance,
                  skill_table_clearance=motion.skill_table_clearance)
    robot.reset_home()
    mujoco.mj_step(model, data, 50)
    runtime = Runtime(dcfg.runtime, robot, model, data, grid, {n: s for n, (s, _) in layout.items()}, box_xy,
                      policies or make_policies(dcfg, int(dcfg.seed), repository), on_step=on_step,
                      repository=repository, table=dcfg.workspace)
    runtime.robot_at = "home"
    result = runtime.execute(domain, tasks)
    final = runtime.sense()
    if dcfg.task.name == "arrange":  # every object in its target cell
        in_place = sum(("at", t[1], t[2]) in final.facts for t in tasks) / len(tasks)
        in_box = in_place == 1.0
    else:
        in_box = ("at", tasks[0][1], BOX) in final.facts
        in_place = float(in_box)
    # obstacles the plan set out to remove (the blockers); cleared = those now off the table
    planned = {step.split(", ")[1].rstrip(")") for step in result.plan if step.startswith("pickUp(top, cyl")}
    planned |= {step.split("(")[1].split(",")[0] for step in result.plan if step.startswith("push(wide")}
    obstacles = sorted(planned)
    pushed = {o.step.split("(")[1].split(",")[0] for o in result.outcomes if o.step.startswith("push(") and o.success}
    cleared = sum(("at", n, "disposal") in final.facts or n in pushed for n in obstacles)
    return {"plan": result.plan, "outcomes": result.outcomes, "success": bool(result.success and in_box),
            "failed_operator": result.failed_operator, "replans": result.replans,
            "obstacles": len(obstacles), "obstacles_cleared": cleared, "in_place": in_place, "runtime": runtime}

