"""Turn a finished run into a skill folder (weights, normaliser, config, curves, spec)."""

from __future__ import annotations

import json
from pathlib import Path

import torch
import yaml
from omegaconf import OmegaConf

from vdemo.config import config_from_dict
from vdemo.objectives.models import RunningNorm, make_actor
from vdemo.planning.repository import SPEC
from vdemo.training import checkpoint as ckpt

ARTIFACTS = {"policy": "policy.pt", "normalizer": "normalizer.pt", "config": "config.yaml", "metrics": "metrics.json"}


def run_metrics(run_dirs: list[Path], last_update: int | None = None) -> list:
    """Each run's metrics.csv; the last run's cut at ``last_update`` (packaged weights that
    are a snapshot, not the run's end)."""
    import pandas as pd

    frames = [pd.read_csv(Path(run) / "metrics.csv") for run in run_dirs]
    if last_update is not None:
        frames[-1] = frames[-1][frames[-1]["update"] <= last_update]
    return frames


def package_run(run_dirs: list[Path], skill_dir: Path, metrics: dict, weights: Path | None = None) -> Path:
    """``run_dirs``: the stages of this skill in training order. The weights are the last
    run's final.pt, or ``weights`` (e.g. a snapshot chosen by select_checkpoint.py), whose
    update cuts the last run's copied metrics."""
    final = ckpt.load(Path(weights) if weights is not None else Path(run_dirs[-1]) / "final.pt")
    agent = final["agent"]
    skill_dir.mkdir(parents=True, exist_ok=True)
    torch.save({"obs_size": agent["obs_size"], "policy": agent["policy"],
                "hidden": list(final["config"]["algo"]["ppo"]["hidden"])}, skill_dir / ARTIFACTS["policy"])
    torch.save(agent["norm"], skill_dir / ARTIFACTS["normalizer"])
    (skill_dir / ARTIFACTS["config"]).write_text(OmegaConf.to_yaml(OmegaConf.create(final["config"])))
    last_update = final["state"]["update"] if weights is not None else None
    for i, (run, df) in enumerate(zip(run_dirs, run_metrics(run_dirs, last_update))):
        df.to_csv(skill_dir / f"metrics_{i}_{Path(run).name}.csv", index=False)
    (skill_dir / ARTIFACTS["metrics"]).write_text(json.dumps(metrics, indent=1))
    spec_path = skill_dir / SPEC
    spec = yaml.safe_load(spec_path.read_text())
    spec["implementation"].update(trained=True, artifacts=dict(ARTIFACTS))
    spec_path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return skill_dir


def load_skill_policy(skill_dir: Path):
    """(actor, training config) from a packaged skill folder."""
    skill_dir = Path(skill_dir)
    spec = yaml.safe_load((skill_dir / SPEC).read_text())
    impl = spec["implementation"]
    if not impl.get("trained"):
        raise ValueError(f"skill {skill_dir} has no trained policy yet (implementation.trained: false)")
    saved = torch.load(skill_dir / impl["artifacts"]["policy"], map_location="cpu")
    cfg = config_from_dict(yaml.safe_load((skill_dir / impl["artifacts"]["config"]).read_text()))
    norm = RunningNorm(saved["obs_size"])
    actor = make_actor(norm, saved["obs_size"], saved["hidden"])
    actor.module[0].module.load_state_dict(saved["policy"])
    norm.load_state_dict(torch.load(skill_dir / impl["artifacts"]["normalizer"], map_location="cpu"))
    actor.eval()
    return actor, cfg
