"""Turn a finished run into a skill folder (weights, normaliser, config, curves, spec).

Packaging writes into a hidden copy of the skill folder and swaps it into place when every
file is written, so a killed packaging leaves the old skill served, never half a new one.
Loading reads weights with ``weights_only=True`` and keeps every artifact inside its folder.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import torch
import yaml
from omegaconf import OmegaConf

from vdemo import storage
from vdemo.config import GRASP_TYPES, config_from_dict
from vdemo.objectives.models import PolicyNet, RunningNorm, actor_for
from vdemo.objectives.routing import GraspTypeRouter
from vdemo.planning.repository import SPEC, artifact_path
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


def package_run(run_dirs: list[Path], skill_dir: Path, weights: Path | None = None, grasp_type: str | None = None,
                finish=None) -> Path:
    """``run_dirs``: the stages of this skill in training order. The weights are the last
    run's final.pt, or ``weights`` (e.g. a snapshot chosen by select_checkpoint.py); then the
    last run's metrics end at that snapshot's update. ``grasp_type``: these weights act for
    that grasp type only (sub-folder ``<grasp_type>/``, spec ``by_grasp_type``); the skill's
    own weights stay for the other type. ``finish(folder)`` adds files (e.g. the curves)
    before the new folder replaces the old one. Returns the folder the weights went to."""
    skill_dir = Path(skill_dir)
    if not (skill_dir / SPEC).is_file():
        raise FileNotFoundError(f"{skill_dir} has no {SPEC}: write the skill's spec before packaging weights into it")
    tmp = storage.tmp_sibling(skill_dir)
    shutil.copytree(skill_dir, tmp, ignore=shutil.ignore_patterns(".*"))
    try:
        out = _package_into(run_dirs, tmp, weights, grasp_type)
        if finish is not None:
            finish(out)
        storage.replace_dir(tmp, skill_dir)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return skill_dir / out.relative_to(tmp)


def _package_into(run_dirs: list[Path], skill_dir: Path, weights: Path | None, grasp_type: str | None) -> Path:
    import pandas as pd

    spec_path = Path(skill_dir) / SPEC
    spec = yaml.safe_load(spec_path.read_text())
    out = Path(skill_dir)
    if grasp_type is not None:
        if grasp_type not in GRASP_TYPES:
            raise ValueError(f"grasp_type={grasp_type!r}: choose one of {GRASP_TYPES}")
        if not spec["implementation"].get("trained"):
            raise ValueError(f"{skill_dir}: package the skill's own weights before a grasp type's")
        out = out / grasp_type
    final = ckpt.load(Path(weights) if weights is not None else Path(run_dirs[-1]) / "final.pt")
    agent = final["agent"]
    out.mkdir(parents=True, exist_ok=True)
    torch.save({"obs_size": agent["obs_size"], "policy": agent["policy"],
                "hidden": list(final["config"]["algo"]["ppo"]["hidden"])}, out / ARTIFACTS["policy"])
    torch.save(agent["norm"], out / ARTIFACTS["normalizer"])
    (out / ARTIFACTS["config"]).write_text(OmegaConf.to_yaml(OmegaConf.create(final["config"])))
    frames = [pd.read_csv(Path(run) / "metrics.csv") for run in run_dirs]
    if weights is not None:
        frames[-1] = frames[-1][frames[-1]["update"] <= final["state"]["update"]]
    for i, (run, df) in enumerate(zip(run_dirs, frames)):
        df.to_csv(out / f"metrics_{i}_{Path(run).name}.csv", index=False)
    metrics = stage_summary(run_dirs, frames)
    if weights is not None:
        metrics["weights"] = f"{Path(weights).parent.name}/{Path(weights).name}"  # run folder / snapshot
    (out / ARTIFACTS["metrics"]).write_text(json.dumps(metrics, indent=1))
    if grasp_type is None:
        spec["implementation"].update(trained=True, artifacts=dict(ARTIFACTS))
    else:
        spec["implementation"].setdefault("by_grasp_type", {})[grasp_type] = grasp_type
    spec_path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return out


def _load_net(skill_dir: Path, folder: Path, artifacts: dict):
    src = str(skill_dir / SPEC)
    files = {k: artifact_path(folder, artifacts.get(k), src, f"implementation.artifacts.{k}") for k in ("policy", "normalizer")}
    saved = storage.load_torch(files["policy"], f"skill {skill_dir.name}: policy")
    norm_state = storage.load_torch(files["normalizer"], f"skill {skill_dir.name}: normalizer")
    try:
        norm = RunningNorm(saved["obs_size"])
        net = PolicyNet(norm, saved["obs_size"], saved["hidden"])
        net.load_state_dict(saved["policy"])  # the norm is a submodule: its statistics come next
        norm.load_state_dict(norm_state)
    except (KeyError, TypeError, RuntimeError) as err:
        raise storage.StorageError(f"skill {skill_dir.name}: {files['policy']} or {files['normalizer']} does not hold "
                                   f"the weights this skill's spec describes ({type(err).__name__}: {err})") from None
    return net


def load_skill_policy(skill_dir: Path):
    """(actor, training config) from a packaged skill folder. A spec's
    ``implementation.by_grasp_type`` ({grasp type: sub-folder}) gives those grasp types
    their own weights (``GraspTypeRouter``); the folder's own weights act for the others."""
    skill_dir = Path(skill_dir)
    spec = yaml.safe_load((skill_dir / SPEC).read_text())
    impl = spec["implementation"]
    if not impl.get("trained"):
        raise ValueError(f"skill {skill_dir} has no trained policy yet (implementation.trained: false)")
    artifacts = impl.get("artifacts") or {}
    src = str(skill_dir / SPEC)
    cfg = config_from_dict(yaml.safe_load(artifact_path(skill_dir, artifacts.get("config"), src,
                                                        "implementation.artifacts.config").read_text()))
    routes = impl.get("by_grasp_type") or {}
    if not routes:
        actor = actor_for(_load_net(skill_dir, skill_dir, artifacts))
    else:
        if not isinstance(routes, dict) or set(routes) - set(GRASP_TYPES):
            raise ValueError(f"{skill_dir / SPEC}: by_grasp_type must map grasp types {GRASP_TYPES} to folders, got {routes!r}")
        folders = {t: artifact_path(skill_dir, sub, src, f"implementation.by_grasp_type.{t}") for t, sub in routes.items()}
        for t, sub in folders.items():
            if not (sub / artifacts["policy"]).is_file():
                raise FileNotFoundError(f"{skill_dir / SPEC}: by_grasp_type.{t} names {sub}, which has no {artifacts['policy']}")
        own = _load_net(skill_dir, skill_dir, artifacts) if set(routes) != set(GRASP_TYPES) else None
        actor = actor_for(GraspTypeRouter({t: _load_net(skill_dir, folders[t], artifacts) if t in routes else own
                                           for t in GRASP_TYPES}))
    actor.eval()
    return actor, cfg
