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


def stage_summary(run_dirs: list[Path], frames: list) -> dict:
    """Frames, wall time and last success of every phase of every run (metrics.json)."""
    stages, total_wall = [], 0.0
    for run, df in zip(run_dirs, frames):
        previous = 0.0  # wall_time counts from the run's start
        for (_, name), g in df.groupby(["phase_index", "phase"]):
            wall, previous = float(g["wall_time"].max()) - previous, float(g["wall_time"].max())
            stages.append({"run": Path(run).name, "phase": name, "frames": int(g["frames"].max()), "wall_time_s": wall,
                           "final_success": float(g["success_recent"].iloc[-1]),
                           "final_episode_reward": float(g["episode_reward"].tail(3).mean())})
        total_wall += previous
    return {"phases": stages, "total_frames": sum(st["frames"] for st in stages), "total_wall_time_s": total_wall}


def package_run(run_dirs: list[Path], skill_dir: Path, weights: Path | None = None) -> Path:
    """``run_dirs``: the stages of this skill in training order. The weights are the last
    run's final.pt, or ``weights`` (e.g. a snapshot chosen by select_checkpoint.py); then the
    last run's metrics end at that snapshot's update."""
    import pandas as pd

    final = ckpt.load(Path(weights) if weights is not None else Path(run_dirs[-1]) / "final.pt")
    agent = final["agent"]
    skill_dir.mkdir(parents=True, exist_ok=True)
    torch.save({"obs_size": agent["obs_size"], "policy": agent["policy"],
                "hidden": list(final["config"]["algo"]["ppo"]["hidden"])}, skill_dir / ARTIFACTS["policy"])
    torch.save(agent["norm"], skill_dir / ARTIFACTS["normalizer"])
    (skill_dir / ARTIFACTS["config"]).write_text(OmegaConf.to_yaml(OmegaConf.create(final["config"])))
    frames = [pd.read_csv(Path(run) / "metrics.csv") for run in run_dirs]
    if weights is not None:
        frames[-1] = frames[-1][frames[-1]["update"] <= final["state"]["update"]]
    for i, (run, df) in enumerate(zip(run_dirs, frames)):
        df.to_csv(skill_dir / f"metrics_{i}_{Path(run).name}.csv", index=False)
    metrics = stage_summary(run_dirs, frames)
    if weights is not None:
        metrics["weights"] = f"{Path(weights).parent.name}/{Path(weights).name}"  # run folder / snapshot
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
