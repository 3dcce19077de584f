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
