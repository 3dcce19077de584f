"""Success of a trained policy, per grasp type, as the paper reports it: ``episodes`` per
seed, mean over ``seeds`` with a 95% t-interval (paper §4.7)."""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats

from vdemo.config import ConfigError, papers_task_values
from vdemo.training.policy import (
    deterministic_episode,
    load_policy,
    policy_env,
    with_task,
)

FULL_HEIGHT = (0.03, 0.14)  # the paper's cylinder heights: grasp success is reported over all of them
STARTS = ("trained", "spawn", "overhead")  # as trained; the spawn region alone (the paper's); all over the object
GRASP_TASKS = ("trained", "paper", "strict")
EMBODIMENTS = ("trained", "random", "fixed")  # as the skill was trained; drawn per episode; the model's own
# the grasp task's keys that are ours, not the paper's: their defaults are the paper's task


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


def rank_checkpoints(paths, episodes: int, seeds: int, first_seed: int, grasp_types=("top", "side"),
                     probe: dict | None = None) -> pd.DataFrame:
    """Deterministic grasp success of each checkpoint (a row each, best mean first). Select on
    seeds other than the report's (``evaluate`` uses 0..seeds-1), so the reported figure of
    the chosen checkpoint is not the one it was chosen on. ``probe``: ``probe_config``'s
    settings (a deployed hand's body, the start, the grasp task) and ``set_embodiment``'s."""
    rows, probe = [], dict(probe or {})
    embodiment = probe.pop("embodiment", None) or "trained"
    check_probe_options("trained", "trained", embodiment)
    for path in paths:
        policy, cfg = load_policy(path)
        cfg = set_embodiment(probe_config(evaluation_config(cfg, grasp_types=grasp_types), **probe), embodiment)
        report = evaluate(policy, cfg, episodes, seeds, first_seed=first_seed)
        rows.append({"checkpoint": str(path), **{k: r["mean"] for k, r in report.items()}})
    df = pd.DataFrame(rows)
    df["mean"] = df[list(grasp_types)].mean(axis=1)
    return df.sort_values("mean", ascending=False, kind="stable", ignore_index=True)


def probe_config(cfg, *, hand: str | None = None, start: str = "trained", grasp_task: str = "trained",
                 objects: list[str] | None = None):
    """The grasp world an evaluation measures in, changed in place: ``hand`` holds the training
    gripper's body at a deployed hand's (conf/hand_body/<hand>.yaml); ``start`` where episodes
    start (STARTS); ``grasp_task`` which grasps count: ``trained`` the skill's own task,
    ``paper`` the paper's (a grasp counts whenever held in its band), ``strict`` a side grasp
    only if its pads closed in its band near the object's centre height; ``objects``: every
    episode's object one of these deployment objects (conf/tabletop_objects/)."""
    from vdemo.envs.embodiment import fix_embodiment, load_hand_body
    check_probe_options(start, grasp_task, objects=objects)
    if objects and cfg.task.name != "grasp":
        raise ConfigError(f"objects={list(objects)} is for grasp skills, not {cfg.task.name}")
    if cfg.task.name != "grasp" and start != "trained":
        raise ConfigError(f"start={start}: only grasp skills choose their start, not {cfg.task.name}")
    if cfg.task.name != "grasp" and grasp_task != "trained":
        raise ConfigError(f"grasp_task={grasp_task} is for grasp skills, not {cfg.task.name}")
    body = load_hand_body(hand) if hand is not None else None
    if grasp_task == "paper":  # the paper's task, on its objects (cylinders), with no rim beside them
        for key, value in papers_task_values().items():
            setattr(cfg.task, key, value)
        cfg.env.world.object_box_fraction = 0.0
        cfg.env.world.rim_fraction = 0.0
        cfg.env.world.tabletop_fraction = 0.0
    elif grasp_task == "strict":
        cfg.task.type_at_closing = True
        if cfg.task.side_centre_offset is None:
            cfg.task.side_centre_offset = 0.5
    if body is not None:
        fix_embodiment(cfg, body)
    if start != "trained":  # env.world.overhead_fraction
        cfg.env.world.overhead_fraction = 1.0 if start == "overhead" else 0.0
    if objects:
        cfg.env.world.tabletop_objects, cfg.env.world.tabletop_fraction = list(objects), 1.0
    return cfg


def check_probe_options(start: str, grasp_task: str, embodiment: str = "trained", objects=None) -> None:
    """``probe_config``'s ``start``, ``grasp_task`` and ``objects`` and ``set_embodiment``'s
    choice are known ones (also before any work: recipes)."""
    from vdemo.object_config import object_config

    for name in objects or []:
        try:
            object_config(name)
        except ConfigError as error:
            raise ConfigError(f"objects: {error}") from None
    if objects and grasp_task == "paper":
        raise ConfigError(f"objects={list(objects)}: the paper's world (grasp_task=paper) has its own cylinders")
    if start not in STARTS:
        raise ConfigError(f"start={start}: choose one of {', '.join(STARTS)}")
    if grasp_task not in GRASP_TASKS:
        raise ConfigError(f"grasp_task={grasp_task}: choose one of {', '.join(GRASP_TASKS)}")
    if embodiment not in EMBODIMENTS:
        raise ConfigError(f"embodiment={embodiment}: choose one of {', '.join(EMBODIMENTS)}")


def set_embodiment(cfg, embodiment: str):
    """The gripper bodies an evaluation uses, changed in place: ``trained`` as the skill was
    trained; ``random`` every episode drawn from the skill's own ranges; ``fixed`` the
    training gripper's own body (the paper's world)."""
    check_probe_options("trained", "trained", embodiment)
    if embodiment != "trained":
        cfg.env.embodiment.enabled = embodiment == "random"
        cfg.env.embodiment.training_fraction = 0.0  # random: every episode drawn
        cfg.env.world.own_body_papers_world = False  # the evaluation's options set its world
    return cfg
