"""Collect grasp-and-lift end states (the place task's starts) from any grasp operator."""

from __future__ import annotations

from vdemo.collectors.rollout import operator_episode
from vdemo.collectors.scripted_operator import ScriptedOperator
from vdemo.envs.grasp_states import record_grasp_state
from vdemo.envs.make import make_env


def collect_grasp_end_states(cfg, n: int, *, seed: int = 0, max_episodes: int | None = None):
    """Run the scripted operator in the grasp env until ``n`` successes; return records and
    the number of episodes it took."""
    if cfg.task.name != "grasp":
        raise ValueError(f"grasp end states come from task=grasp, not task={cfg.task.name}")
    env = make_env(cfg)
    records, episodes = [], 0
    limit = max_episodes or 3 * n
    while len(records) < n and episodes < limit:
        ep = operator_episode(env, ScriptedOperator("grasp", seed=seed + episodes), cfg, seed=seed + episodes)
        episodes += 1
        if ep["next", "success"][-1].item():
            records.append(record_grasp_state(env.dm_physics))
    if len(records) < n:
        raise RuntimeError(f"only {len(records)} of {n} grasps succeeded in {episodes} episodes")
    return records, episodes
