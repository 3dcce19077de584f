"""Place-task starts from the trained grasp policy (paper §4.6): run it deterministically in
the grasp env and keep the end states of its successful grasps."""

from __future__ import annotations

import copy
from pathlib import Path

from vdemo.config import OBSERVATION_KEYS, ConfigError, load_config, repo_path
from vdemo.envs.grasp_states import (
    load_grasp_states,
    record_grasp_state,
    save_grasp_states,
)
from vdemo.training import checkpoint as ckpt
from vdemo.training.policy import deterministic_episode, load_policy, policy_env


def collect_policy_grasp_states(policy, grasp_cfg, n: int, seed: int = 0, max_episodes: int | None = None,
                                trained=None):
    """Successful grasps of ``policy`` in ``grasp_cfg``'s world; ``trained`` (the policy's own
    training config) sets what the observation holds (``config.OBSERVATION_KEYS``)."""
    if trained is not None and any(getattr(grasp_cfg.env, k) != getattr(trained.env, k) for k in OBSERVATION_KEYS):
        grasp_cfg = copy.deepcopy(grasp_cfg)
        for key in OBSERVATION_KEYS:
            setattr(grasp_cfg.env, key, getattr(trained.env, key))
    env = policy_env(grasp_cfg)
    records, episodes = [], 0
    limit = max_episodes or 4 * n
    while len(records) < n and episodes < limit:
        last = deterministic_episode(policy, env, seed + episodes)
        episodes += 1
        if last["success"].item():
            records.append(record_grasp_state(env.base_env.dm_physics))
    return records, episodes


def load_grasp_policy(spec: str):
    """(actor, its path, its training config) from a checkpoint, ``latest:<task>/<stage>`` or a
    packaged skill folder."""
    if not spec.startswith("latest:") and repo_path(spec).is_dir():  # e.g. skills/grasp_and_lift
        from vdemo.skills.policy import load_skill_policy

        actor, trained = load_skill_policy(repo_path(spec))
        return actor, repo_path(spec), trained
    source = ckpt.resolve(spec)
    actor, trained = load_policy(source)
    return actor, source, trained


def grasp_states_for_place(cfg, run_dir: Path, n: int = 500):
    """The dataset place training starts from, built once per run into its folder."""
    out = Path(run_dir) / "grasp_states"
    if out.is_dir():
        return load_grasp_states(out)
    if cfg.task.grasp_policy is None:
        return load_grasp_states(repo_path(cfg.task.grasp_states))
    policy, source, trained = load_grasp_policy(str(cfg.task.grasp_policy))
    grasp_cfg = load_config(["task=grasp", "stage=random_height", f"seed={cfg.seed}"])
    records, episodes = collect_policy_grasp_states(policy, grasp_cfg, n, seed=int(cfg.seed) * 10_000, trained=trained)
    if not records:
        raise ConfigError(f"the grasp policy {source} succeeded in none of {episodes} episodes")
    save_grasp_states(out, records, source=f"policy {source}: {len(records)} successes in {episodes} episodes")
    print(f"place starts: {len(records)} successful grasps of {source} in {episodes} episodes")
    return load_grasp_states(out)
