import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import ROOT
from vdemo.deploy_config import compose_plan_config
from vdemo.planning.abstraction import BOX_INNER, BOX_WALL, Grid, Scene, SceneObject, abstract, box_distance, restrict
from vdemo.planning.domain import DomainError
from vdemo.planning.planner import NoPlan, Planner, PlanningLimit, Problem
from vdemo.planning.problems import make_problem, pick_and_place_scene
from vdemo.skills.repository import SkillRepository, build_domain, load_domain

GRID = Grid(x=(0.125, 0.351), y=(-0.2, 0.2))  # authors' 0.04 m grid and frame: 6 rows x 10 columns


@pytest.fixture(scope="module")
def pnp():
    return load_domain("pick_and_place")


@pytest.fixture(scope="module")
def cap():
    return load_domain("clear_and_place")


def apply(domain, op_name, args, state):
    """Apply one ground operator through the planner (checks its preconditions)."""
    objects = {a: "item" for f in state for a in f[1:]}
    objects.update({a: "location" for f in state if f[0] in ("free", "reachable") for a in f[1:]})
    result = Planner(domain).plan(Problem({k: v for k, v in objects.items() if k not in domain.constants},
                                          set(state), [(op_name, *args)]))
    return result


# ---- operators --------------------------------------------------------------------------
def test_pickup_preconditions_and_effects(pnp):
    state = {("at", "robot", "a"), ("at", "cup", "b"), ("movable", "cup"), ("reachable", "a", "b"),
             ("near", "a", "b"), ("free", "a")}
    op = pnp.operators["pickUp"]
    assert [str(lit) for lit in op.prec_op] == ["near(?loc1, ?loc2)"]
    assert apply(pnp, "pickUp", ("top", "cup"), state).steps() == ["pickUp(top, cup)"]
    for missing in [("near", "a", "b"), ("movable", "cup"), ("reachable", "a", "b")]:
        with pytest.raises(NoPlan):
            apply(pnp, "pickUp", ("top", "cup"), state - {missing})
    with pytest.raises(NoPlan, match="not holding"):
        apply(pnp, "pickUp", ("top", "cup"), state | {("holding", "cup")})
    assert set(op.add) == {("holding", "?obj"), ("free", "?loc2")} and set(op.delete) == {("at", "?obj", "?loc2")}


def test_move_place_release_effects(pnp):
    assert pnp.operators["move"].add == (("at", "robot", "?loc2"),)
    assert pnp.operators["move"].delete == (("at", "robot", "?loc1"),)
    assert pnp.operators["place"].add == (("at", "robot", "?loc2"),)
    assert [str(lit) for lit in pnp.operators["place"].precondition] == [
        "holding(?obj)", "at(robot, ?loc1)", "reachable(?loc1, ?loc2)"]
    assert pnp.operators["release"].add == (("at", "?obj", "?loc2"),)
    assert pnp.operators["release"].delete == (("holding", "?obj"),)
    state = {("at", "robot", "a"), ("reachable", "a", "b"), ("free", "b")}
    with pytest.raises(NoPlan):
        apply(pnp, "move", ("b", "a"), state)  # not at b
    assert apply(pnp, "move", ("a", "b"), state).steps() == ["move(a, b)"]


# ---- plans --------------------------------------------------------------------------------
def plan_pick_and_place(domain, obj_xy, mode, others=()):
    scene = Scene([SceneObject("cup", *obj_xy, 0.02), *others], box_xy=(0.2, -0.15))
    problem, _ = make_problem(domain, scene, GRID, "pick_and_place", obj="cup", mode=mode)
    return Planner(domain).plan(problem)


@pytest.mark.parametrize("mode,first,grasp", [("top", "move(home, c2_8)", "pickUp(top, cup)"),
                                              ("lat", "move(home, c3_9)", "pickUp(side, cup)")])
def test_pick_and_place_is_the_papers_five_steps(pnp, mode, first, grasp):
    result = plan_pick_and_place(pnp, (0.21, 0.09), mode)  # cell c3_8
    assert result.steps() == [first, grasp, "move(" + first.split(", ")[1][:-1] + ", box_approach)",
                              "place(cup, box_approach, box)", "release(cup)"]


def test_side_grasp_uses_the_right_method_when_left_is_blocked(pnp):
    blocker = SceneObject("can", 0.21, 0.13, 0.02)  # the cell left of the cup
    result = plan_pick_and_place(pnp, (0.21, 0.09), "lat", [blocker])
    assert result.steps()[0] == "move(home, c3_7)" and "[m_take_right]" in result.tree.render()


def test_clear_and_place_removes_blockers_in_order(cap):
    # bottle at row 5, col 5; both side corridors hold obstacles: left has three
    bottle = SceneObject("bottle", *GRID.center(5, 5), 0.025)
    obstacles = [SceneObject(n, *GRID.center(r, c), 0.02) for n, (r, c) in
                 {"o1": (0, 6), "o2": (2, 6), "o3": (3, 7), "o4": (1, 3), "o5": (0, 4), "o6": (3, 3)}.items()]
    scene = Scene([*obstacles, bottle], box_xy=(0.2, 0.3))
    problem, ab = make_problem(cap, scene, GRID, "clear_and_place", obj="bottle")
    assert ("next_blocker", "bottle", "left", "o1") in ab.facts
    assert ("after", "bottle", "left", "o1", "o2") in ab.facts
    result = Planner(cap).plan(problem)
    picked = [s.split(", ")[1][:-1] for s in result.steps() if s.startswith("pickUp(top")]
    assert picked == ["o1", "o2", "o3"]  # the left corridor, nearest the robot first
    assert result.steps()[-5:] == ["move(disposal, c6_7)", "pickUp(side, bottle)",
                                   "move(c6_7, box_approach)", "place(bottle, box_approach, box)",
                                   "release(bottle)"]
    assert result.steps()[:4] == ["move(home, c0_7)", "pickUp(top, o1)", "move(c0_7, disposal)", "release(o1)"]


def test_a_side_the_arm_cannot_grasp_from_is_neither_free_nor_cleared(cap):
    """The same scene with the left side out of the arm's reach: the right corridor is cleared."""
    bottle = SceneObject("bottle", *GRID.center(5, 5), 0.025, unreachable=frozenset({"left"}))
    obstacles = [SceneObject(n, *GRID.center(r, c), 0.02) for n, (r, c) in
                 {"o1": (0, 6), "o2": (2, 6), "o3": (3, 7), "o4": (1, 3), "o5": (0, 4), "o6": (3, 3)}.items()]
    problem, ab = make_problem(cap, Scene([*obstacles, bottle], box_xy=(0.2, 0.3)), GRID, "clear_and_place", obj="bottle")
    assert not any(f[:3] == ("next_blocker", "bottle", "left") for f in ab.facts) and ("left_free", "bottle") not in ab.facts
    result = Planner(cap).plan(problem)
    picked = [s.split(", ")[1][:-1] for s in result.steps() if s.startswith("pickUp(top")]
    assert set(picked) <= {"o4", "o5", "o6"} and picked  # the right corridor's
    assert "pickUp(side, bottle)" in result.steps()


def test_free_side_needs_no_clearing(cap):
    scene = Scene([SceneObject("bottle", *GRID.center(5, 5), 0.025)], box_xy=(0.2, 0.3))
    problem, _ = make_problem(cap, scene, GRID, "clear_and_place", obj="bottle")
    assert len(Planner(cap).plan(problem).plan) == 5


def test_unsolvable_problem_explains_the_deepest_failure(pnp):
    scene = Scene([SceneObject("cup", 0.21, 0.09, 0.02)], box_xy=(0.2, -0.15))
    problem, _ = make_problem(pnp, scene, GRID, "pick_and_place", obj="cup", mode="top")
    problem.state.discard(("movable", "cup"))
    with pytest.raises(NoPlan, match=r"take\(cup, top\).*movable\(cup\)"):
        Planner(pnp).plan(problem)


def test_expansion_and_depth_bounds(cap):
    bottle = SceneObject("bottle", *GRID.center(5, 5), 0.025)
    scene = Scene([SceneObject("o1", *GRID.center(0, 6), 0.02), bottle], box_xy=(0.2, 0.3))
    problem, _ = make_problem(cap, scene, GRID, "clear_and_place", obj="bottle")
    with pytest.raises(PlanningLimit, match="expansion bound 3"):
        Planner(cap, max_expansions=3).plan(problem)
    with pytest.raises(PlanningLimit, match="depth 2"):
        Planner(cap, max_depth=2).plan(problem)


# ---- abstraction --------------------------------------------------------------------------
def test_abstraction_cells_and_blocking_rule():
    a = SceneObject("a", *GRID.center(2, 4), 0.02)
    beside = SceneObject("b", *GRID.center(2, 5), 0.02)  # +y neighbour: left of a
    ahead = SceneObject("c", *GRID.center(0, 3), 0.02)  # in a's right corridor
    ab = abstract(Scene([a, beside, ahead]), GRID)
    assert ("at", "a", "c3_5") in ab.facts and ("free", "c3_5") not in ab.facts
    assert ("left_of", "c3_5", "c3_6") in ab.facts and ("near", "c3_6", "c3_5") in ab.facts
    assert ("left_free", "a") not in ab.facts and ("next_blocker", "a", "left", "b") in ab.facts
    assert ("right_free", "a") not in ab.facts and ("next_blocker", "a", "right", "c") in ab.facts
    assert ("front_free", "a") not in ab.facts  # b sits beside a along the closing axis
    assert ("front_free", "c") in ab.facts


def test_box_distance_is_to_the_walls_outside():
    half = BOX_INNER[0] + BOX_WALL[0]
    assert box_distance(1.0, 2.0, (1.0, 2.0)) == 0.0
    assert box_distance(1.0 + half + 0.15, 2.0, (1.0, 2.0)) == pytest.approx(0.15)
    assert box_distance(1.0 + half + 0.03, 2.0 + half + 0.04, (1.0, 2.0)) == pytest.approx(0.05)


def test_pick_and_place_keeps_the_object_the_papers_spacing_from_the_box():
    """The paper: 0.15 m from the box, i.e. from its walls (bug fixed: a centre spacing of
    0.22 m, from the first box's half width, put objects as near as 0.062 m to the 0.25 m tray)."""
    grid = Grid(x=(0.425, 0.651), y=(-0.2, 0.2))
    gaps = []
    for seed in range(300):
        scene = pick_and_place_scene(np.random.default_rng(seed), grid, box_spacing=0.15)
        o = scene.objects[0]
        gaps.append(box_distance(o.x, o.y, scene.box_xy))
        assert o.y * scene.box_xy[1] < 0  # opposite halves
    assert min(gaps) >= 0.15 and max(gaps) > 0.25


def test_abstraction_rejects_overlap_and_off_grid():
    with pytest.raises(ValueError, match="share cell"):
        abstract(Scene([SceneObject("a", 0.13, 0.0, 0.02), SceneObject("b", 0.14, 0.01, 0.02)]), GRID)
    with pytest.raises(ValueError, match="outside the grid"):
        abstract(Scene([SceneObject("a", 0.9, 0.0, 0.02)]), GRID)


def test_restrict_keeps_only_declared_predicates(pnp):
    ab = abstract(Scene([SceneObject("a", 0.2, 0.0, 0.02)], box_xy=(0.2, -0.15)), GRID)
    kept = restrict(ab, pnp.predicates)
    assert not any(f[0] == "next_blocker" for f in kept) and any(f[0] == "next_blocker" for f in ab.facts)


# ---- specs and YAML -----------------------------------------------------------------------
@pytest.fixture
def skills_copy(tmp_path):
    dst = tmp_path / "skills"
    shutil.copytree(ROOT / "skills", dst)
    return dst


def domain_cfg(name="pick_and_place"):
    return compose_plan_config([f"domain={name}"]).domain


def edit_spec(folder: Path, fn):
    path = folder / "skill.yaml"
    data = yaml.safe_load(path.read_text())
    fn(data)
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize("change,message", [
    (lambda d: d["operator"]["precondition"].append("flying(?obj)"), "unknown predicate 'flying'"),
    (lambda d: d["operator"]["add"].append("holding(?ghost)"), "unbound variable '?ghost'"),
    (lambda d: d["operator"]["precondition"].append("at(?obj)"), "wrong arity"),
    (lambda d: d["operator"].update(parameters={"mode": "colour", "obj": "item"}), "unknown type 'colour'"),
    (lambda d: d["implementation"].update(trained=True, artifacts={
        "policy": "policy.pt", "normalizer": "n.pt", "config": "c.yaml", "metrics": "m.json"}), "missing artifact"),
    (lambda d: d["implementation"].update(kind="magic"), "implementation.kind"),
    (lambda d: d["operator"].update(effects=[]), "unknown field"),
])
def test_bad_skill_specs_name_file_field_and_problem(skills_copy, change, message):
    path = edit_spec(skills_copy / "grasp_and_lift", change)
    with pytest.raises(DomainError) as err:
        build_domain(domain_cfg(), skills_copy)
    assert message in str(err.value) and str(path) in str(err.value)


def test_bad_callable_is_rejected(skills_copy):
    edit_spec(skills_copy / "move", lambda d: d["implementation"].update(callable="vdemo.planning.primitives:teleport"))
    with pytest.raises(DomainError, match="implementation.callable"):
        build_domain(domain_cfg(), skills_copy)


def test_invalid_yaml_is_rejected(skills_copy):
    (skills_copy / "move" / "skill.yaml").write_text("operator: [unclosed\n")
    with pytest.raises(DomainError, match="not valid YAML"):
        build_domain(domain_cfg(), skills_copy)


def test_bad_method_in_domain_is_rejected(skills_copy):
    cfg = domain_cfg()
    cfg.methods.m_leave.subtasks = ["move(?loc1, ?loc2)", "fly(?obj)"]
    with pytest.raises(DomainError, match="'fly' is neither an operator nor a compound task"):
        build_domain(cfg, skills_copy)


def test_new_skill_folder_adds_an_operator(skills_copy):
    (skills_copy / "wipe").mkdir()
    (skills_copy / "wipe" / "skill.yaml").write_text(yaml.safe_dump({
        "operator": {"name": "wipe", "parameters": {"loc": "location"},
                     "precondition": ["at(robot, ?loc)"], "add": ["free(?loc)"]},
        "implementation": {"kind": "primitive", "callable": "vdemo.planning.primitives:release"},
    }))
    domain, repo = build_domain(domain_cfg(), skills_copy)
    assert "wipe" in domain.operators and repo.skills["wipe"].kind == "primitive"
    state = {("at", "robot", "a")}
    assert Planner(domain).plan(Problem({"a": "location"}, state, [("wipe", "a")])).steps() == ["wipe(a)"]


def test_repository_reports_learned_and_primitive_skills():
    repo = SkillRepository(ROOT / "skills", load_domain("pick_and_place").types)
    assert repo.skills["pickUp"].kind == "learned" and repo.skills["pickUp"].observation_layout == "grasp"
    assert repo.skills["move"].resolve_callable().__name__ == "move"


# ---- HDDL ---------------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("name", ["pick_and_place", "clear_and_place"])
def test_hddl_export_parses_with_unified_planning(tmp_path, name):
    up_io = pytest.importorskip("unified_planning.io")
    from vdemo.planning.hddl import domain_to_hddl, problem_to_hddl

    domain = load_domain(name)
    scene = Scene([SceneObject("o1", *GRID.center(0, 6), 0.02),
                   SceneObject("bottle", *GRID.center(5, 5), 0.025)], box_xy=(0.2, 0.3))
    kind = "clear_and_place" if name == "clear_and_place" else "pick_and_place"
    problem, _ = make_problem(domain, scene, GRID, kind, obj="bottle", mode="lat")
    (tmp_path / "d.hddl").write_text(domain_to_hddl(domain))
    (tmp_path / "p.hddl").write_text(problem_to_hddl(domain, problem))
    parsed = up_io.PDDLReader().parse_problem(str(tmp_path / "d.hddl"), str(tmp_path / "p.hddl"))
    lower = lambda names: {n.lower() for n in names}  # PDDL names are case-insensitive
    assert lower(a.name for a in parsed.actions) == lower(domain.operators)
    assert lower(m.name for m in parsed.methods) == lower(m.name for m in domain.methods)
    assert lower(t.name for t in parsed.tasks) == lower(domain.tasks)
    assert len(parsed.task_network.subtasks) == 1


def test_a_replan_while_holding_the_object_only_leaves_it(pnp):
    scene = Scene([SceneObject("cup", 0.21, 0.09, 0.02)], box_xy=(0.2, -0.15), held="cup", robot_at="box_approach")
    problem, _ = make_problem(pnp, scene, GRID, "pick_and_place", obj="cup", mode="lat")
    steps = Planner(pnp).plan(problem).steps()
    assert steps == ["move(box_approach, box_approach)", "place(cup, box_approach, box)", "release(cup)"]
