import re

import pytest
from hydra.errors import ConfigCompositionException

from vdemo.config import ConfigError, load_config
from vdemo.envs.make import make_env


def test_default_config_composes():
    cfg = load_config([])
    assert cfg.task.name == "grasp" and cfg.stage.name == "fixed_height"
    assert cfg.env.action.max_translation == 0.005 and cfg.env.action.max_rotation_deg == 1.0


def test_unknown_stage_names_the_group():
    with pytest.raises(ConfigCompositionException, match="stage"):
        load_config(["stage=no_such_stage"])


def test_unknown_task_option_names_the_group():
    with pytest.raises(ConfigCompositionException, match="task"):
        load_config(["task=juggle"])


def test_misspelt_key_fails():
    with pytest.raises(ConfigCompositionException, match="max_stepz"):
        load_config(["task.max_stepz=3"])


def test_unknown_task_name_value_names_the_key():
    with pytest.raises(ConfigError, match="task.name"):
        load_config(["task.name=juggle"])


@pytest.mark.parametrize(
    "override,key",
    [
        ("env.action.max_translation=-1", "env.action.max_translation"),
        ("stage.object_height=[0.2,0.1]", "stage.object_height"),
        ("env.world.object_diameter=[0.03,0.09]", "env.world.object_diameter"),
        ("env.physics.timestep=0.004", "env.physics.control_timestep"),
        ("task.grasp_types=[top,diagonal]", "task.grasp_types"),
        ("stage.focus.fraction=1.5", "stage.focus.fraction"),
        ("stage.focus.object_height=[0.14,0.12]", "stage.focus.object_height"),
        ("stage.focus.grasp_types=[diagonal]", "stage.focus.grasp_types"),
    ],
)
def test_out_of_range_values_name_the_key(override, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        load_config([override])


def test_make_env_validates_too(make_cfg):
    cfg = make_cfg()
    cfg.task.max_steps = 0
    with pytest.raises(ConfigError, match="task.max_steps"):
        make_env(cfg)


@pytest.mark.parametrize("override, key", [
    ("stage.phases.0.lr=0", "stage.phases.0.lr"),
    ("stage.phases.1.frames=0", "stage.phases.1.frames"),
    ("algo.ppo.gamma=1.5", "algo.ppo.gamma"),
    ("algo.ppo.lmbda=0", "algo.ppo.lmbda"),
    ("algo.ppo.clip=-0.1", "algo.ppo.clip"),
    ("algo.gail.strength=-1", "algo.gail.strength"),
    ("algo.bc.strength=-1", "algo.bc.strength"),
    ("algo.bc.minibatch=0", "algo.bc.minibatch"),
    ("logger.checkpoint_every=0", "logger.checkpoint_every"),
    ("collector.frames_per_batch=8", "collector.frames_per_batch"),
    ("demos.style.speed=-0.004", "demos.style.speed"),
    ("demos.style.pause_len=[5,2]", "demos.style.pause_len"),
    ("demos.max_attempts=0", "demos.max_attempts"),
    ("task.side_centre_offset=1.5", "task.side_centre_offset"),
    ("task.side_centre_floor=-0.01", "task.side_centre_floor"),
])
def test_training_and_demo_values_that_cannot_work_name_their_key(override, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        load_config([override])


def test_task_phases_are_checked_too():
    with pytest.raises(ConfigError, match=r"task\.stage_phases\.random_height\.0\.lr"):
        load_config(["task=place", "stage=random_height", "+task.stage_phases.random_height=[{name: a, lr: -1}]"])


@pytest.mark.parametrize("name, override, key", [
    ("deploy", "runtime.motion.move_speed=-0.005", "runtime.motion.move_speed"),
    ("deploy", "runtime.pick.grasp_yaw=sideways", "runtime.pick.grasp_yaw"),
    ("deploy", "runtime.pick.side_from_front=-0.08", "runtime.pick.side_from_front"),
    ("deploy", "runtime.motion.arm_table_clearance=-0.01", "runtime.motion.arm_table_clearance"),
    ("deploy", "runtime.motion.skill_table_clearance=-0.01", "runtime.motion.skill_table_clearance"),
    ("deploy", "obstacles=-1", "obstacles"),
    ("deploy", "object=glass", "object"),
    ("deploy", "mode=diag", "mode"),
    ("plan", "problem.object=glass", "problem.object"),
    ("plan", "problem.obstacles=-2", "problem.obstacles"),
    ("evaluate_tasks", "modes=[diag]", "modes"),
    ("evaluate_tasks", "objects=[cylinder,glass]", "objects"),
    ("evaluate_tasks", "seeds=0", "seeds"),
])
def test_deployment_values_that_cannot_work_name_their_key(name, override, key):
    from vdemo.deploy_config import compose_deploy_family as compose
    from vdemo.deploy_config import (
        validate_deploy,
        validate_evaluate_tasks,
        validate_plan,
    )

    check = {"deploy": validate_deploy, "plan": validate_plan, "evaluate_tasks": validate_evaluate_tasks}[name]
    check(compose(name, []))  # the shipped values pass
    with pytest.raises(ConfigError, match=f"^{key.replace('.', '[.]')}="):
        check(compose(name, [override]))


@pytest.mark.slow
def test_deployment_scripts_refuse_bad_values_before_any_work(tmp_path):
    import subprocess
    import sys

    from conftest import ROOT

    for args in (["scripts/plan.py", "problem.object=glass"], ["scripts/deploy.py", "runtime.pick.steps=-1"],
                 ["scripts/evaluate_tasks.py", "modes=[diag]", f"hydra.run.dir={tmp_path}"],
                 ["scripts/deploy.py", "runtime.max_translation=0.005"]):
        out = subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True, timeout=120)
        assert out.returncode != 0 and out.stderr.startswith("error: ") and "Traceback" not in out.stderr, out.stderr
    assert not (tmp_path / "results.csv").exists()


@pytest.mark.slow
def test_a_missing_menagerie_names_the_model_and_the_variable(monkeypatch, tmp_path):
    from vdemo.deploy.arm import RobotConfigError, menagerie_spec

    monkeypatch.setenv("MENAGERIE_ROOT", str(tmp_path / "nowhere"))
    with pytest.raises(RobotConfigError, match="'franka_emika_panda'.*MENAGERIE_ROOT=.*nowhere does not hold it"):
        menagerie_spec("franka_emika_panda", "panda", "panda")
    monkeypatch.delenv("MENAGERIE_ROOT")
    monkeypatch.setenv("MENAGERIE_CACHE_DIR", str(tmp_path / "cache"))  # empty cache, and no server answers
    monkeypatch.setenv("MENAGERIE_BASE_URL", "http://127.0.0.1:9")
    with pytest.raises(RobotConfigError, match="offline, set MENAGERIE_ROOT"):
        menagerie_spec("franka_emika_panda", "panda", "panda")


def test_a_stored_config_with_the_old_max_attempts_still_loads():
    import yaml

    from conftest import ROOT
    from vdemo.config import config_from_dict

    stored = yaml.safe_load((ROOT / "skills" / "place" / "config.yaml").read_text())
    stored["demos"]["max_attempts"] = 0  # "3 x n" before it became optional
    assert config_from_dict(stored).demos.max_attempts is None


def test_a_task_phase_gets_the_schema_defaults(make_cfg):
    from vdemo.config import stage_plan

    phases, init_from = stage_plan(make_cfg("task=place", "stage=embodiment"))
    assert [p.actor for p in phases] == [False, True]  # the second phase does not name it
    assert init_from == "skills/place"


@pytest.mark.parametrize("compose_name, override, key", [
    ("train", "+env.foo=1", "env.foo"),
    ("deploy", "+runtime.place.place_speed_scale=0.5", "runtime.place.place_speed_scale"),  # a removed assist
    ("deploy", "+robot.grip_force=3", "robot.grip_force"),
])
def test_a_key_added_with_plus_that_no_schema_holds_is_refused_naming_it(compose_name, override, key):
    """Bug: Hydra's ``+key=value`` added keys under typed nodes, and nothing read them."""
    from vdemo.deploy_config import compose_deploy_config

    compose_fn = load_config if compose_name == "train" else compose_deploy_config
    with pytest.raises(ConfigError, match=re.escape(key) + ": no such key"):
        compose_fn([override])
