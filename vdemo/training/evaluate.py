"""Success of a trained policy, per grasp type, as the paper reports it: ``episodes`` per
seed, mean over ``seeds`` with a 95% t-interval (paper §4.7)."""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats

from vdemo.training.policy import (
    deterministic_episode,
    load_policy,
    policy_env,
    with_task,
)

FULL_HEIGHT = (0.03, 0.14)  # the paper's cylinder heights: grasp success is reported over all of them


def run_episodes(policy, cfg, episodes: int, seed: int, grasp_states=None) -> list[bool]:
    env = policy_env(cfg, grasp_states=grasp_states)
    return [bool(deterministic_episode(policy, env, seed * 100_000 + i)["success"].item()) for i in range(episodes)]


def t_interval(rates: list[float], confidence: float = 0.95) -> tuple[float, float | None]:
    """(mean, half-width) of the t-interval over per-seed rates; one seed has no interval (None)."""
    rates = np.asarray(rates, float)
    if len(rates) < 2:
        return float(rates.mean()), None
    half = stats.t.ppf((1 + confidence) / 2, len(rates) - 1) * rates.std(ddof=1) / np.sqrt(len(rates))
    return float(rates.mean()), float(half)


def evaluate(policy, cfg, episodes: int, seeds: int, grasp_states=None, first_seed: int = 0) -> dict:
    kinds = list(cfg.task.grasp_types) if cfg.task.name == "grasp" else [cfg.task.name]
    report = {}
    for kind in kinds:
        sub = with_task(cfg, grasp_types=[kind]) if cfg.task.name == "grasp" else cfg
        rates = [float(np.mean(run_episodes(policy, sub, episodes, s, grasp_states)))
                 for s in range(first_seed, first_seed + seeds)]
        mean, half = t_interval(rates)
        report[kind] = {"per_seed": rates, "mean": mean, "ci95": half, "episodes": episodes, "seeds": seeds}
    return report


def evaluation_config(cfg, object_height=FULL_HEIGHT, grasp_types=("top", "side")):
    """A training run's config as evaluation uses it: grasp over every type and the full
    height range, whatever the run's last phase focused on."""
    if cfg.task.name != "grasp":
        return cfg
    cfg = with_task(cfg, grasp_types=list(grasp_types))
    cfg.stage.object_height = list(object_height)
    return cfg


def rank_checkpoints(paths, episodes: int, seeds: int, first_seed: int, grasp_types=("top", "side")) -> pd.DataFrame:
    """Deterministic grasp success of each checkpoint (a row each, best mean first). Select on
    seeds other than the report's (``evaluate`` uses 0..seeds-1), so the reported figure of
    the chosen checkpoint is not the one it was chosen on."""
    rows = []
    for path in paths:
        policy, cfg = load_policy(path)
        report = evaluate(policy, evaluation_config(cfg, grasp_types=grasp_types), episodes, seeds, first_seed=first_seed)
        rows.append({"checkpoint": str(path), **{k: r["mean"] for k, r in report.items()}})
    df = pd.DataFrame(rows)
    df["mean"] = df[list(grasp_types)].mean(axis=1)
    return df.sort_values("mean", ascending=False, kind="stable", ignore_index=True)
