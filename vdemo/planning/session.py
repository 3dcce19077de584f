"""From a plan config (``conf/plan.yaml``) and its domain to a planning problem: what
``plan.py`` and the planning benchmark share."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vdemo.planning.abstraction import Abstraction, Grid
from vdemo.planning.planner import Planner, Problem
from vdemo.planning.problems import (
    arrange_scene,
    clear_and_place_scene,
    make_problem,
    pick_and_place_scene,
)


@dataclass
class PlanningSetup:
    domain: object
    problem: Problem
    abstraction: Abstraction
    planner: Planner


def setup_from_config(cfg, domain, reach: dict | None = None) -> PlanningSetup:
    """``domain``: the config's domain with the repository's operators (``build_domain``);
    ``reach``: what the scene abstraction needs of the skills (``skills.repository.scene_reach``:
    the grasp width and the push skill's reach), None where no skill can push."""
    ws = cfg.workspace
    grid = Grid.from_workspace(ws)
    rng = np.random.default_rng(cfg.seed)
    reach = reach or {"grasp_width": None, "push": None}
    wide = int(cfg.problem.wide_obstacles)
    if wide and reach["push"] is None:
        raise ValueError("problem.wide_obstacles needs a push skill in the repository")
    if domain.name == "clear_and_place":
        scene = clear_and_place_scene(rng, grid, int(cfg.problem.obstacles), wide=wide, reach=reach["push"])
        problem, abstraction = make_problem(domain, on_table(scene, ws, reach), grid, "clear_and_place", obj="bottle")
    elif domain.name == "pick_and_place":
        obj = str(cfg.problem.object)
        scene = pick_and_place_scene(rng, grid, obj, float(ws.box_spacing), name=obj)
        problem, abstraction = make_problem(domain, on_table(scene, ws, reach), grid, "pick_and_place", obj=obj,
                                            mode=str(cfg.problem.mode))
    elif domain.name == "arrange":
        if reach["push"] is None:
            raise ValueError("domain arrange needs a push skill in the repository")
        scene, targets = arrange_scene(rng, grid, int(cfg.problem.arranged), reach["push"], reach["grasp_width"])
        problem, abstraction = make_problem(domain, on_table(scene, ws, reach), grid, "arrange", targets=targets)
    else:
        raise ValueError(f"domain {domain.name!r} has no problem generator")
    planner = Planner(domain, max_depth=cfg.planner.max_depth, max_expansions=cfg.planner.max_expansions)
    return PlanningSetup(domain, problem, abstraction, planner)


def on_table(scene, ws, reach: dict):
    """The scene with the table's home and disposal locations (``conf/workspace``) and the
    skills' grasp width and push reach."""
    scene.home_xy, scene.disposal_xy = tuple(ws.home_xy), tuple(ws.disposal_xy)
    scene.grasp_width, scene.push = reach["grasp_width"], reach["push"]
    return scene


def describe_state(setup: PlanningSetup) -> str:
    """The initial state without the bulky static relations (reachable, adjacency)."""
    hidden = {"reachable", "near", "front_of", "left_of", "right_of", "free"}
    facts = sorted(f for f in setup.problem.state if f[0] not in hidden)
    free = sum(1 for f in setup.problem.state if f[0] == "free")
    lines = [f"  {f[0]}({', '.join(f[1:])})" for f in facts]
    lines.append(f"  (+ {free} free cells and the reachable/near/front_of/left_of/right_of relations)")
    return "\n".join(lines)
