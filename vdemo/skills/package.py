"""Turn finished training runs into a skill folder (weights, normaliser, config, curves, spec).

Packaging writes into a hidden copy of the skill folder and swaps it into place when every
file is written, so a killed packaging leaves the old skill served, never half a new one.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import torch
import yaml
from omegaconf import OmegaConf

from vdemo import storage
from vdemo.config import GRASP_TYPES, config_from_dict, repo_path, stage_plan
from vdemo.skills.repository import ARTIFACTS, SPEC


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


def _index(path: Path) -> int:
    return int(path.name.split("_")[1])


def lineage_curves(folder: Path) -> list[Path]:
    """The metrics files of the weights in ``folder``, in training order: its own, and for a
    grasp type's sub-folder the skill's earlier stages that it shares (packaged once)."""
    folder = Path(folder)
    own = sorted(folder.glob("metrics_*.csv"), key=_index)
    if (folder.parent / SPEC).is_file() and own:
        shared = [p for p in folder.parent.glob("metrics_*.csv") if _index(p) < _index(own[0])]
        own = sorted(shared, key=_index) + own
    return own


def _copy_inherited_curves(inherited: Path, out: Path, first: int, shared_with: Path | None) -> None:
    """Give ``out`` the curves of the stages it inherits that it lacks (a fine-tune packaged into
    a new folder), unless ``shared_with`` (a grasp type's skill folder) holds the same file."""
    for curve in lineage_curves(inherited):
        if _index(curve) >= first or (out / curve.name).is_file():
            continue
        shared = shared_with / curve.name if shared_with is not None else None
        if shared is not None and shared.is_file() and shared.read_bytes() == curve.read_bytes():
            continue
        shutil.copy2(curve, out / curve.name)


def _fine_tuned_from(run_dir: Path) -> Path | None:
    """The packaged skill folder a run started from (``init_from`` naming a folder of skill
    weights with its metrics), or None."""
    cfg = config_from_dict(storage.load_torch(Path(run_dir) / "final.pt", "checkpoint")["config"])
    source = stage_plan(cfg)[1]
    if not isinstance(source, str) or source.startswith("latest:"):
        return None
    folder = repo_path(source)
    return folder if folder.is_dir() and (folder / ARTIFACTS["metrics"]).is_file() else None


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
    final = storage.load_torch(Path(weights) if weights is not None else Path(run_dirs[-1]) / "final.pt", "checkpoint")
    agent = final["agent"]
    out.mkdir(parents=True, exist_ok=True)
    torch.save({"obs_size": agent["obs_size"], "policy": agent["policy"],
                "hidden": list(final["config"]["algo"]["ppo"]["hidden"])}, out / ARTIFACTS["policy"])
    torch.save(agent["norm"], out / ARTIFACTS["normalizer"])
    (out / ARTIFACTS["config"]).write_text(OmegaConf.to_yaml(OmegaConf.create(final["config"])))
    for stale in (*out.glob("evaluation*.json"), out / "policy.onnx", Path(skill_dir) / "evaluation.json"):
        stale.unlink(missing_ok=True)  # they describe the weights being replaced
    frames = [pd.read_csv(Path(run) / "metrics.csv") for run in run_dirs]
    if weights is not None:
        frames[-1] = frames[-1][frames[-1]["update"] <= final["state"]["update"]]
    inherited = _fine_tuned_from(run_dirs[0])
    earlier = [_index(p) for p in inherited.glob("metrics_*.csv")] if inherited is not None else []
    first = max(earlier) + 1 if earlier else 0
    for old in out.glob("metrics_*.csv"):  # the replaced weights' stages after the inherited ones
        if _index(old) >= first:
            old.unlink()
    if inherited is not None:
        _copy_inherited_curves(inherited, out, first, shared_with=skill_dir if grasp_type is not None else None)
    for i, (run, df) in enumerate(zip(run_dirs, frames), start=first):
        path = out / f"metrics_{i}_{Path(run).name}.csv"
        df.to_csv(path, index=False)
        shared = skill_dir / path.name  # a grasp type's stages that the skill's own weights share
        if grasp_type is not None and shared.is_file() and shared.read_bytes() == path.read_bytes():
            path.unlink()
    metrics = stage_summary(run_dirs, frames)
    if inherited is not None:  # a fine-tune: the stages of the skill it started from come first
        before = json.loads((inherited / ARTIFACTS["metrics"]).read_text())
        metrics = {"phases": before["phases"] + metrics["phases"], "fine_tuned_from": str(inherited.name),
                   "total_frames": before["total_frames"] + metrics["total_frames"],
                   "total_wall_time_s": before["total_wall_time_s"] + metrics["total_wall_time_s"]}
    if weights is not None:
        metrics["weights"] = f"{Path(weights).parent.name}/{Path(weights).name}"  # run folder / snapshot
    (out / ARTIFACTS["metrics"]).write_text(json.dumps(metrics, indent=1))
    if grasp_type is None:
        spec["implementation"].update(trained=True, artifacts=dict(ARTIFACTS))
    else:
        spec["implementation"].setdefault("by_grasp_type", {})[grasp_type] = grasp_type
    spec_path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return out
