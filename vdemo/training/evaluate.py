"""Success of a trained policy, per grasp type, as the paper reports it: ``episodes`` per
seed, mean over ``seeds`` with a 95% t-interval (paper §4.7)."""

from __future__ import annotations

import numpy as np
from scipy import stats

from vdemo.training.policy import deterministic_episode, policy_env, with_task


def run_episodes(policy, cfg, episodes: int, seed: int, grasp_states=None) -> list[bool]:
    env = policy_env(cfg, grasp_states=grasp_states)
    return [bool(deterministic_episode(policy, env, seed * 100_000 + i)["success"].item()) for i in range(episodes)]


def t_interval(rates: list[float], confidence: float = 0.95) -> tuple[float, float]:
    """(mean, half-width) of the t-interval over per-seed rates."""
    rates = np.asarray(rates, float)
    if len(rates) < 2:
        return float(rates.mean()), float("nan")
    half = stats.t.ppf((1 + confidence) / 2, len(rates) - 1) * rates.std(ddof=1) / np.sqrt(len(rates))
    return float(rates.mean()), float(half)


def evaluate(policy, cfg, episodes: int, seeds: int, grasp_states=None) -> dict:
    kinds = list(cfg.task.grasp_types) if cfg.task.name == "grasp" else ["place"]
    report = {}
    for kind in kinds:
        sub = with_task(cfg, grasp_types=[kind]) if cfg.task.name == "grasp" else cfg
        rates = [float(np.mean(run_episodes(policy, sub, episodes, s, grasp_states))) for s in range(seeds)]
        mean, half = t_interval(rates)
        report[kind] = {"per_seed": rates, "mean": mean, "ci95": half, "episodes": episodes, "seeds": seeds}
    return report
