"""Recipes: a skill's whole training composes, fails on bad input before any work, runs end
to end with preset=tiny (train, select, package, evaluate) and resumes where a kill stopped it."""

import json
import shutil

import pandas as pd
import pytest
import yaml
from omegaconf import OmegaConf

from vdemo.config import CONF_DIR, ConfigError, load_config
from vdemo.training import checkpoint as ckpt
from vdemo.training.checkpoint import registry_root
from vdemo.training.recipe import plan, run_recipe, state_name

RECIPES = sorted(p.stem for p in (CONF_DIR / "recipe").glob("*.yaml"))


def command(out, *extra):
    return ["recipe=grasp_and_lift", "preset=tiny", "logger.progress=false", f"out={out}", *extra]


@pytest.mark.parametrize("name", RECIPES)
def test_every_shipped_recipe_composes_and_plans(name, tmp_path):
    line = [f"recipe={name}", f"out={tmp_path}", "recipe.grasp_skill=skills/grasp_and_lift"]
    steps = plan(load_config(line), line, tmp_path)
    assert [s.kind for s in steps][-2:] == ["package", "evaluate"]
    assert all(s.overrides for s in steps if s.kind == "train")


def test_grasp_recipe_is_the_packaged_lineage(tmp_path):
    line = command(tmp_path)
    steps = {s.name: s for s in plan(load_config(line), line, tmp_path)}
    frames = {name: load_config(s.overrides).stage.phases for name, s in steps.items() if s.kind == "train"}
    assert [p.frames for p in frames["fixed_height"]] == [1_000_000, 1_000_000]
    assert sum(p.frames for ps in frames.values() for p in ps) == 9_000_000
    assert load_config(steps["focus3"].overrides).seed == 1  # seed_offset 1, as the packaged phase 3b


@pytest.mark.parametrize("change, message", [
    ({"chain": [{"name": "a", "train": ["task=grasp"], "init_from": "b"}]}, r"chain.0.init_from='b'"),
    ({"chain": [{"name": "a", "train": ["task.max_stepz=3"]}]}, r"chain.0 \(a\).train: .*max_stepz"),
    ({"chain": [{"name": "a"}]}, "give exactly one of"),
    ({"chain": [{"name": "a", "train": ["task=grasp"]}, {"name": "a", "select": "a"}]}, "unique name"),
    ({"chain": [{"name": "p", "package": {"runs": ["nothing"]}}]}, r"package.runs.0='nothing'"),
    ({"skill": "no_such_skill"}, "recipe.skill=no_such_skill"),
    ({"chain": [{"name": "a", "train": ["task=grasp"]}, {"name": "s", "select": "a", "probe": {"start": "nowhere"}}]},
     r"chain.1 \(s\).probe.start=nowhere"),
    ({"chain": [{"name": "a", "train": ["task=grasp"]}, {"name": "s", "select": "a", "probe": {"hand": "no_hand"}}]},
     r"chain.1 \(s\).probe.hand: hand=no_hand"),
    ({"chain": [{"name": "a", "train": ["task=grasp"], "probe": {"start": "overhead"}}]}, "probe is for select steps"),
    ({"chain": [{"name": "a", "train": ["task=grasp"]}, {"name": "s", "select": "a", "probe": {"embodiment": "own"}}]},
     r"chain.1 \(s\).probe.embodiment=own"),
    ({"chain": [{"name": "e", "evaluate": {"embodiment": "own"}}]}, r"chain.0 \(e\).evaluate.embodiment=own"),
    ({"chain": [{"name": "e", "evaluate": {"grasp_task": "loose"}}]}, r"chain.0 \(e\).evaluate.grasp_task=loose"),
    ({"skill": "place", "chain": [{"name": "e", "evaluate": {"start": "spawn"}}]},
     r"chain.0 \(e\).evaluate: start and grasp_task are for grasp skills; place observes 'place'"),
])
def test_a_bad_recipe_fails_naming_the_step_and_key(tmp_path, change, message):
    cfg = load_config(command(tmp_path))
    cfg.recipe = OmegaConf.merge(cfg.recipe, change)
    with pytest.raises(ConfigError, match=message):
        plan(cfg, command(tmp_path), tmp_path)


def test_place_names_the_grasp_skill_it_needs(tmp_path):
    line = ["recipe=place", f"out={tmp_path}"]
    with pytest.raises(ConfigError, match=r"place_starts\).grasp_states.policy: .*run recipe=grasp_and_lift"):
        plan(load_config(line), line, tmp_path)


@pytest.mark.slow
def test_a_recipe_killed_in_its_first_step_resumes(tmp_path):
    out = tmp_path / "exp"
    stopped = run_recipe(load_config(command(out)), command(out), stop_after=("fixed_height", 1))
    assert stopped["stopped"] == "fixed_height" and stopped["done"] == []
    resumed = run_recipe(load_config(command(out, "resume=true")), command(out, "resume=true"),
                         stop_after=("random_height", 1))
    assert resumed["done"] == ["fixed_height"]
    assert list(pd.read_csv(out / "fixed_height" / "metrics.csv")["update"]) == [1, 2, 3, 4]  # 2 phases x 2


@pytest.mark.slow
def test_a_recipe_folder_moved_elsewhere_resumes(tmp_path):
    out, moved = tmp_path / "exp", tmp_path / "elsewhere"
    run_recipe(load_config(command(out)), command(out), stop_after=("random_height", 1))
    shutil.move(out, moved)  # another disk, another machine
    resumed = run_recipe(load_config(command(moved, "resume=true")), command(moved, "resume=true"),
                         stop_after=("focus1", 1))
    assert resumed["done"] == ["fixed_height", "random_height"]
    assert list(pd.read_csv(moved / "random_height" / "metrics.csv")["update"]) == [1, 2, 3, 4]
    state = json.loads((moved / state_name("grasp_and_lift")).read_text())["done"]
    assert state["fixed_height"]["weights"] == "{out}/fixed_height/final.pt"


def test_a_recipe_does_not_write_over_another_run(tmp_path):
    with pytest.raises(ConfigError, match="give out="):
        run_recipe(load_config(["recipe=grasp_and_lift", "preset=tiny"]), [])
    (tmp_path / "focus2").mkdir()
    with pytest.raises(ConfigError, match=r"already holds \['focus2'\]"):
        run_recipe(load_config(command(tmp_path)), command(tmp_path))


@pytest.mark.slow
def test_the_tiny_chain_runs_end_to_end_and_resumes_where_it_was_killed(tmp_path):
    registry = sorted(registry_root().rglob("*")) if registry_root().exists() else []
    out = tmp_path / "exp"
    stopped = run_recipe(load_config(command(out)), command(out), stop_after=("focus1", 1))
    assert stopped["stopped"] == "focus1" and stopped["done"] == ["fixed_height", "random_height"]
    first = (out / "fixed_height" / "final.pt").stat().st_mtime_ns
    with pytest.raises(ConfigError, match="resume=true"):
        run_recipe(load_config(command(out)), command(out))
    with pytest.raises(ConfigError, match="another recipe or command line"):
        run_recipe(load_config(command(out, "seed=3", "resume=true")), command(out, "seed=3", "resume=true"))

    result = run_recipe(load_config(command(out, "resume=true")), command(out, "resume=true"))
    assert result["stopped"] is None
    assert result["done"] == ["fixed_height", "random_height", "focus1", "focus2", "focus3", "top_weights",
                              "package", "evaluate"]
    assert (out / "fixed_height" / "final.pt").stat().st_mtime_ns == first  # finished steps are not run again
    assert list(pd.read_csv(out / "focus1" / "metrics.csv")["update"]) == [1, 2]  # resumed, nothing repeated
    skill = out / "grasp_and_lift"
    spec = yaml.safe_load((skill / "skill.yaml").read_text())
    assert spec["implementation"]["trained"] and spec["implementation"]["by_grasp_type"] == {"top": "top"}
    assert (skill / "policy.pt").is_file() and (skill / "top" / "policy.pt").is_file()
    assert sorted(p.name for p in skill.glob("metrics_*.csv")) == [
        "metrics_0_fixed_height.csv", "metrics_1_random_height.csv", "metrics_2_focus1.csv", "metrics_3_focus2.csv"]
    assert [p.name for p in (skill / "top").glob("metrics_*.csv")] == ["metrics_4_focus3.csv"]
    report = json.loads((skill / "evaluation.json").read_text())
    assert set(report) == {"top", "side"} and report["top"]["seeds"] == 2
    state = json.loads((out / state_name("grasp_and_lift")).read_text())
    assert state["done"]["top_weights"]["weights"].endswith("final.pt")  # no snapshot in 2 updates: the end
    assert (out / "top_weights" / "selection.csv").is_file()
    assert (sorted(registry_root().rglob("*")) if registry_root().exists() else []) == registry


@pytest.mark.slow
def test_the_tiny_place_chain_records_demos_and_starts_from_the_grasp_skill(tmp_path):
    line = ["recipe=place", "preset=tiny", "logger.progress=false", f"out={tmp_path}",
            "recipe.grasp_skill=skills/grasp_and_lift"]
    result = run_recipe(load_config(line), line)
    assert result["stopped"] is None and result["done"][-2:] == ["package", "evaluate"]
    state = json.loads((tmp_path / state_name("place")).read_text())["done"]
    assert state["place_starts"]["n"] == 4 and state["report_starts"]["n"] == 4  # recipe.max_grasp_states
    assert len(list((tmp_path / "place_demos200" / "episodes").iterdir())) == 2  # recipe.max_demos
    trained = ckpt.load(tmp_path / "place_demos" / "final.pt")["config"]
    assert trained["algo"]["demos"] == str(tmp_path / "place_demos200") and trained["task"]["place_shaping"] == 2.0
    report = json.loads((tmp_path / "place" / "evaluation.json").read_text())
    assert set(report) == {"place"}


@pytest.mark.slow
def test_the_tiny_transfer_chain_ranks_side_snapshots_on_the_probe_and_packages_both_types(tmp_path):
    """recipe=grasp_and_lift_transfer from the packaged skill (its 512-unit networks: the
    weights it starts from), every step down to the evaluation."""
    line = ["recipe=grasp_and_lift_transfer", "preset=tiny", "logger.progress=false", "algo.ppo.hidden=[512,512,512]",
            f"out={tmp_path}"]
    result = run_recipe(load_config(line), line)
    assert result["stopped"] is None and result["done"][-2:] == ["package", "evaluate"]
    assert list(pd.read_csv(tmp_path / "side_probe" / "selection.csv").columns) == ["checkpoint", "side", "mean"]
    skill = tmp_path / "grasp_and_lift"
    side, top = (yaml.safe_load((d / "config.yaml").read_text()) for d in (skill, skill / "top"))
    assert side["env"]["velocity"] == top["env"]["velocity"] == "decision_mean"
    assert side["task"]["side_closing_max_tilt_deg"] is None and side["task"]["lift_upright_max_deg"] == 5
    assert side["env"]["world"]["rim_fraction"] == 1.0 and side["env"]["embodiment"]["wrist_radius"] == [0.03, 0.07]
    assert list(pd.read_csv(tmp_path / "side_upright_probe" / "selection.csv").columns) == ["checkpoint", "side", "mean"]
    assert side["task"]["grasp_types"] == ["side"] and top["task"]["grasp_types"] == ["top"]
    for world in (side["env"]["world"], top["env"]["world"]):  # the last steps: side_glass, top_links
        assert world["own_body_papers_world"] and world["tabletop_objects"] == ["wine_glass", "water_bottle"]
    assert top["env"]["embodiment"]["finger_travel"] == [0.025, 0.045]
    assert top["env"]["embodiment"]["link_inset"] == [0.0, 0.02] and top["env"]["embodiment"]["coupled_fraction"] == 0.75
    for select in ("top_weights", "top_links_probe"):
        assert list(pd.read_csv(tmp_path / select / "selection.csv").columns) == ["checkpoint", "top", "mean"]
    steps = {s.name: s for s in plan(load_config(line), line, tmp_path)}
    how = steps["evaluate"].spec.evaluate  # the report is the paper's world, not the randomised one trained in
    assert (how.start, how.grasp_task, how.embodiment) == ("spawn", "paper", "fixed")


def test_demo_steps_observe_as_the_command_line_says(tmp_path):
    """``env.observe_hand`` (or ``env.velocity``) on the command line reaches the demo steps as
    well as the training steps, so the runs accept the demos; other keys (seed) do not."""
    line = ["recipe=grasp_and_lift_transfer", f"out={tmp_path}", "env.observe_hand=true", "seed=3"]
    steps = {s.name: s for s in plan(load_config(line), line, tmp_path)}
    demos, side = load_config(steps["demos_dm"].overrides), load_config(steps["side_dm"].overrides)
    assert demos.env.observe_hand and side.env.observe_hand
    assert demos.env.velocity == side.env.velocity == "decision_mean"
    assert demos.seed == 0 and side.seed == 3


def test_a_select_probe_with_the_training_grippers_body_ranks_in_the_papers_world(monkeypatch):
    """``embodiment=fixed``: every ranked episode on the training gripper's own body, as the
    paper's world the top_world snapshots of the transfer recipe are chosen in."""
    from vdemo.training import evaluate as ev

    seen = []
    world = load_config(["task=grasp", "stage=embodiment", "env=embodiment", "env.embodiment.training_fraction=0.5",
                         "env.world.own_body_papers_world=true"])
    monkeypatch.setattr(ev, "load_policy", lambda path: (None, world.copy()))
    monkeypatch.setattr(ev, "evaluate", lambda policy, cfg, *a, **k: seen.append(cfg) or {"top": {"mean": 1.0}})
    ev.rank_checkpoints(["a.pt"], 1, 1, 100, ("top",), {"start": "spawn", "grasp_task": "paper", "embodiment": "fixed"})
    ev.rank_checkpoints(["a.pt"], 1, 1, 100, ("top",), {"start": "spawn"})
    fixed, trained = (c.env for c in seen)
    assert not fixed.embodiment.enabled and not fixed.world.own_body_papers_world
    assert trained.embodiment.enabled and trained.embodiment.training_fraction == 0.5
    with pytest.raises(ConfigError, match="embodiment=own"):
        ev.rank_checkpoints(["a.pt"], 1, 1, 100, ("top",), {"embodiment": "own"})
