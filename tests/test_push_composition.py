"""The push skill in the composition (issue 19): what the scene abstraction says of objects
too wide to grasp, the clear-and-place push method, the arrange domain, and a push deployed
on the Panda through its spec."""

import numpy as np
import pytest

from vdemo.config import ConfigError
from vdemo.deploy_config import compose_deploy_config, compose_plan_config, validate_deploy
from vdemo.planning.abstraction import Grid, PushReach, Scene, SceneObject, abstract
from vdemo.planning.planner import NoPlan, Planner
from vdemo.planning.problems import arrange_scene, clear_and_place_scene, make_problem
from vdemo.skills.repository import domain_and_repository, scene_reach

GRID = Grid.from_workspace(compose_plan_config().workspace)
REACH = PushReach(widths=(0.06, 0.08), distances=(0.08, 0.15))


def test_objects_wider_than_the_hand_opens_are_pushable_not_graspable():
    scene = Scene([SceneObject("can", *GRID.center(2, 2), 0.02), SceneObject("jar", *GRID.center(2, 6), 0.035)],
                  grasp_width=0.05, push=REACH)
    facts = abstract(scene, GRID).facts
    assert ("graspable", "can") in facts and ("pushable", "can") not in facts
    assert ("pushable", "jar") in facts and ("graspable", "jar") not in facts
    targets = [f[2] for f in facts if f[0] == "push_to" and f[1] == "jar"]
    jar = np.array(GRID.center(2, 6))
    for cell in targets:  # free cells a trained push distance away, off the can's cell
        r, c = (int(v) - 1 for v in cell[1:].split("_"))
        assert 0.08 <= np.linalg.norm(np.array(GRID.center(r, c)) - jar) <= 0.15
    assert targets and ("push_to", "jar", "c3_3") not in facts  # the can stands there
    # a wider hand sweeps the can: fewer places to go
    wide_hand = abstract(Scene(scene.objects, grasp_width=0.05, push=PushReach((0.06, 0.08), (0.08, 0.15), sweep=0.1)),
                         GRID).facts
    assert {f for f in wide_hand if f[0] == "push_to"} < {f for f in facts if f[0] == "push_to"}


def test_a_glass_wider_than_the_hand_opens_is_graspable_by_its_stem():
    from vdemo.object_config import sample_object

    rng = np.random.default_rng(0)
    glass, wide = sample_object("wine_glass", rng), sample_object("wide_cylinder", rng)
    assert 2 * glass.half_extents[0] > 0.05 > glass.narrowest_width  # bowl wider than the opening, stem not
    assert wide.narrowest_width > 0.05
    scene = Scene([SceneObject("glass", *GRID.center(2, 2), glass.half_extents[0], grip_width=glass.narrowest_width),
                   SceneObject("jar", *GRID.center(2, 6), wide.half_extents[0], grip_width=wide.narrowest_width)],
                  grasp_width=0.05, push=REACH)
    facts = abstract(scene, GRID).facts
    assert ("graspable", "glass") in facts and ("pushable", "glass") not in facts
    assert ("pushable", "jar") in facts and ("graspable", "jar") not in facts


def blocked_bottle(reach=REACH) -> Scene:
    """The bottle with one wide obstacle right in front of it, in both side corridors."""
    return Scene([SceneObject("wide1", *GRID.center(2, 5), 0.035), SceneObject("bottle", *GRID.center(4, 5), 0.025)],
                 box_xy=(GRID.x[0] + 0.05, GRID.y[1] + 0.15), grasp_width=0.05, push=reach)


def test_a_wide_blocker_is_pushed_out_of_the_corridor_not_picked_up():
    domain, _ = domain_and_repository("clear_and_place")
    problem, ab = make_problem(domain, blocked_bottle(), GRID, "clear_and_place", obj="bottle")
    assert ("graspable", "wide1") not in ab.facts and ("left_free", "bottle") not in ab.facts
    plan = Planner(domain).plan(problem).plan
    pushes = [s for s in plan if s[0] == "push"]
    assert len(pushes) == 1 and pushes[0][1] == "wide1"
    assert not any(s[0] == "pickUp" and s[2] == "wide1" for s in plan)
    assert plan[plan.index(pushes[0]) - 1][0] == "move" and plan[plan.index(pushes[0]) - 1][2] == pushes[0][2]
    assert any(("push_out", "bottle", d, "wide1", pushes[0][3]) in ab.facts for d in ("left", "right"))
    assert plan[-1] == ("release", "bottle")


def test_the_planner_says_so_when_a_wide_blocker_has_nowhere_to_go():
    domain, _ = domain_and_repository("clear_and_place")
    far = PushReach((0.06, 0.08), (0.5, 0.6))  # no cell of the table is that far
    problem, ab = make_problem(domain, blocked_bottle(far), GRID, "clear_and_place", obj="bottle")
    assert ("pushable", "wide1") in ab.facts and not any(f[0] == "push_to" for f in ab.facts)
    with pytest.raises(NoPlan, match="wide1"):
        Planner(domain).plan(problem)


def test_a_clear_and_place_scene_with_wide_obstacles_has_a_plan():
    domain, repo = domain_and_repository("clear_and_place")
    reach = scene_reach(repo)
    for seed in range(3):
        scene = clear_and_place_scene(np.random.default_rng(seed), GRID, 5, wide=1, reach=reach["push"])
        assert sum(o.name.startswith("wide") for o in scene.objects) == 1
        scene.grasp_width, scene.push = reach["grasp_width"], reach["push"]
        problem, _ = make_problem(domain, scene, GRID, "clear_and_place", obj="bottle")
        assert Planner(domain).plan(problem).plan[-1] == ("release", "bottle")


def test_arrange_pushes_each_object_into_its_cell():
    domain, repo = domain_and_repository("arrange")
    reach = scene_reach(repo)
    scene, targets = arrange_scene(np.random.default_rng(1), GRID, 3, reach["push"], reach["grasp_width"])
    scene.grasp_width, scene.push = reach["grasp_width"], reach["push"]
    problem, ab = make_problem(domain, scene, GRID, "arrange", targets=targets)
    plan = Planner(domain).plan(problem).plan
    assert [(s[1], s[3]) for s in plan if s[0] == "push"] == targets
    assert [s[0] for s in plan] == ["move", "push"] * 3
    rows = {cell.split("_")[0] for _, cell in targets}
    assert len(rows) == 1  # one row of target cells


def test_an_arrange_task_with_no_push_to_its_cell_has_no_plan():
    domain, _ = domain_and_repository("arrange")
    scene = Scene([SceneObject("obj1", *GRID.center(0, 0), 0.035)], grasp_width=0.05, push=REACH)
    problem, _ = make_problem(domain, scene, GRID, "arrange", targets=[("obj1", "c6_10")])  # 0.42 m away
    with pytest.raises(NoPlan, match="push_to"):
        Planner(domain).plan(problem)


@pytest.mark.slow
def test_the_arrange_hddl_export_parses_with_unified_planning(tmp_path):
    up_io = pytest.importorskip("unified_planning.io")
    from vdemo.planning.hddl import domain_to_hddl, problem_to_hddl

    domain, repo = domain_and_repository("arrange")
    reach = scene_reach(repo)
    scene, targets = arrange_scene(np.random.default_rng(1), GRID, 3, reach["push"], reach["grasp_width"])
    scene.grasp_width, scene.push = reach["grasp_width"], reach["push"]
    problem, _ = make_problem(domain, scene, GRID, "arrange", targets=targets)
    (tmp_path / "d.hddl").write_text(domain_to_hddl(domain))
    (tmp_path / "p.hddl").write_text(problem_to_hddl(domain, problem))
    parsed = up_io.PDDLReader().parse_problem(str(tmp_path / "d.hddl"), str(tmp_path / "p.hddl"))
    assert "push" in {a.name.lower() for a in parsed.actions}
    assert {m.name.lower() for m in parsed.methods} == {m.name.lower() for m in domain.methods}
    assert len(parsed.task_network.subtasks) == 3


def test_an_untrained_skill_gets_the_config_its_training_starts_from(tmp_path):
    import shutil

    import yaml

    from conftest import ROOT

    skills = tmp_path / "skills"
    shutil.copytree(ROOT / "skills", skills, ignore=shutil.ignore_patterns("*.csv", "*.png", "*.onnx", "grasp_states"))
    spec = yaml.safe_load((skills / "push" / "skill.yaml").read_text())
    spec["implementation"] = {"kind": "learned", "trained": False, "observation_layout": "push"}
    (skills / "push" / "skill.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    _, repo = domain_and_repository("arrange", str(skills))
    cfg = repo.skills["push"].training_config()
    assert cfg.task.name == "push" and list(cfg.task.push_diameter) == [0.06, 0.08]
    assert scene_reach(repo)["push"].distances == tuple(cfg.task.push_distance)


@pytest.mark.parametrize("override, key", [
    (["task=clear_and_place", "obstacles=2", "wide_obstacles=3"], "wide_obstacles"),
    (["wide_object=teapot"], "wide_object"),
    (["arranged=0"], "arranged"),
])
def test_bad_push_deployment_settings_name_their_key(override, key):
    with pytest.raises(ConfigError, match=key):
        validate_deploy(compose_deploy_config(override))


def test_a_stand_in_for_an_operator_that_is_not_learned_is_refused():
    from vdemo.deploy.episode import make_policies

    with pytest.raises(ConfigError, match="stand_ins"):
        make_policies(compose_deploy_config(["stand_ins=[move]"]), 0)


@pytest.mark.slow
def test_a_scripted_push_arranges_three_objects_on_the_panda():
    from vdemo.deploy.episode import run_episode

    result = run_episode(compose_deploy_config(["task=arrange", "policy=scripted", "seed=2"]))
    assert [s.split("(")[0] for s in result["plan"]] == ["move", "push"] * 3
    assert result["success"] and result["in_place"] == 1.0, [(o.step, o.reason) for o in result["outcomes"]]
