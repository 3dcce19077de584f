"""Resuming a run stored before the schema gained a key (fast: no training)."""
from omegaconf import OmegaConf

from vdemo.config import load_config
from vdemo.training.run_folder import config_differences


def _stored(cfg, drop: str) -> dict:
    saved = OmegaConf.to_container(cfg, resolve=True)
    section, key = drop.split(".")
    del saved[section][key]
    return saved


def test_a_key_added_since_the_run_counts_as_its_default():
    cfg = load_config(["task=grasp"])
    saved = _stored(cfg, "env.velocity")  # a run from before env.velocity existed
    assert config_differences(saved, cfg) == []
    changed = load_config(["task=grasp", "env.velocity=decision_mean"])
    assert config_differences(saved, changed) == [("env.velocity", "instantaneous", "decision_mean")]


def test_a_key_the_schema_lost_still_shows():
    cfg = load_config(["task=grasp"])
    saved = OmegaConf.to_container(cfg, resolve=True)
    saved["env"]["retired_setting"] = 1
    assert ("env.retired_setting", 1, None) in config_differences(saved, cfg)
