"""Record demonstration episodes with an operator into a ``DemoWriter`` dataset.

Grasp: ``n * top_fraction`` top grasps then side grasps (paper: 25 + 25); place: episodes
started from grasp end states. Failed episodes are counted and, unless ``keep_failures``,
kept out. Each successful grasp keeps its end state in its episode, and the dataset's
``grasp_states/`` (the place task's format) is rebuilt after each one. ``append`` tops the
dataset up to ``n`` from the seed after its last one.
"""

from __future__ import annotations

import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

from omegaconf import OmegaConf

from vdemo import storage
from vdemo.collectors.demos import DemoWriter, episode_metas, grasp_state_record
from vdemo.collectors.rollout import operator_episode
from vdemo.collectors.scripted_operator import ScriptedOperator
from vdemo.config import OperatorStyle, repo_path
from vdemo.envs.grasp_states import (
    load_grasp_states,
    record_grasp_state,
    save_grasp_states,
)
from vdemo.envs.make import make_env


@dataclass
class RecordStats:
    attempts: dict[str, int] = field(default_factory=dict)
    successes: dict[str, int] = field(default_factory=dict)
    failures: dict[str, int] = field(default_factory=dict)  # reason -> count
    existing: dict[str, int] = field(default_factory=dict)  # successful episodes the dataset held before
    seconds: float = 0.0
    out: str = ""

    def rate(self, kind: str) -> float:
        return self.successes.get(kind, 0) / max(self.attempts.get(kind, 0), 1)

    def summary(self) -> str:
        parts = [f"{k}: {self.successes.get(k, 0)}/{self.attempts[k]} ({100 * self.rate(k):.1f}%)" for k in self.attempts]
        total = sum(self.attempts.values())
        kept = f"; the dataset held {sum(self.existing.values())} before" if any(self.existing.values()) else ""
        return (f"{', '.join(parts) or 'nothing to record'}{kept}; failures {self.failures or 'none'}; "
                f"{total / max(self.seconds, 1e-9):.2f} episodes/s; dataset {self.out}")


def make_operator(cfg, task: str, seed: int):
    kind = cfg.demos.operator
    if kind == "scripted":
        style = OmegaConf.to_object(cfg.demos.style) if OmegaConf.is_config(cfg.demos.style) else cfg.demos.style
        return ScriptedOperator(task, style=style if isinstance(style, OperatorStyle) else OperatorStyle(**style), seed=seed)
    if kind == "keyboard":
        from vdemo.collectors.devices import KeyboardOperator

        return KeyboardOperator()
    from vdemo.collectors.devices import SpaceMouseOperator

    return SpaceMouseOperator()


def default_out(cfg) -> Path:
    return repo_path(cfg.demos.out or f"data/demos/{cfg.task.name}_{cfg.demos.operator}")


def record(cfg, *, on_step=None, operator_factory=make_operator, progress=None) -> RecordStats:
    """Record into ``demos.out`` while holding its lock (a second recorder is refused); a
    dataset folder this call made and left without an episode is removed."""
    out = default_out(cfg)
    created = not out.exists()
    try:
        with storage.folder_lock(out, "recorder"):
            return _record(cfg, out, on_step, operator_factory, progress)
    finally:
        episodes = out / "episodes"
        if created and not (episodes.is_dir() and any(p.name.isdigit() for p in episodes.iterdir())):
            shutil.rmtree(out, ignore_errors=True)


def plan_episodes(cfg) -> list[tuple[str, int]]:
    """(kind, successful episodes wanted) in recording order."""
    if cfg.task.name == "grasp":
        n_top = round(cfg.demos.n * cfg.demos.top_fraction)
        return [("top", n_top), ("side", cfg.demos.n - n_top)]
    return [("place", cfg.demos.n)]


def existing_grasp_states(out: Path, metas: list[dict]) -> list[dict]:
    """The grasp end states an appended dataset already holds: each episode's own, or for
    episodes recorded before they kept one, the dataset's grasp_states/ in episode order."""
    succeeded = [m for m in metas if m.get("success") and m.get("grasp_type")]
    records = [grasp_state_record(m, out) for m in succeeded]
    if any(r is None for r in records) and (out / "grasp_states").is_dir():
        old = load_grasp_states(out / "grasp_states")
        if old.batch_size[0] == len(records):
            records = [r if r is not None else {k: old[i][k].numpy() for k in old.keys()} for i, r in enumerate(records)]
    return [r for r in records if r is not None]


def _record(cfg, out: Path, on_step, operator_factory, progress) -> RecordStats:
    d, task = cfg.demos, cfg.task.name
    envs, writer = {}, None
    metas = episode_metas(out) if d.append else []
    stats, states = RecordStats(out=str(out)), existing_grasp_states(out, metas) if task == "grasp" else []
    # an append continues after the dataset's last seed: no episode is recorded twice
    t0, seed = time.perf_counter(), max([int(cfg.seed) * 100_000] + [int(m["seed"]) for m in metas])
    for kind, target in plan_episodes(cfg):
        have = sum(bool(m.get("success")) and (m.get("grasp_type") or "place") == kind for m in metas)
        stats.existing[kind] = have
        wanted = target - have
        if wanted <= 0:
            continue
        sub = cfg.copy()
        if task == "grasp":
            sub.task.grasp_types = [kind]
        env = envs.setdefault(kind, make_env(sub))
        if writer is None:
            writer = DemoWriter(out, task, env.dm_task.layout, append=d.append)
        limit = d.max_attempts or 3 * wanted
        stats.attempts[kind] = stats.successes[kind] = 0
        while stats.successes[kind] < wanted and stats.attempts[kind] < limit:
            seed += 1
            op = operator_factory(sub, task, seed)
            ep = operator_episode(env, op, sub, seed=seed, on_step=on_step)
            stats.attempts[kind] += 1
            success = bool(ep[-1]["next", "success"].item()) and not getattr(op, "discarded", False)
            failure = env.dm_task.failure or ("discarded" if getattr(op, "discarded", False) else "timeout")
            state = record_grasp_state(env.dm_physics) if success and task == "grasp" else None
            if success:
                stats.successes[kind] += 1
            else:
                stats.failures[failure] = stats.failures.get(failure, 0) + 1
            if success or d.keep_failures:
                writer.write(ep, dict(seed=seed, grasp_type=kind if task == "grasp" else None,
                                      success=success, failure="" if success else failure,
                                      operator=d.operator), sub, grasp_state=state)
            if state is not None:  # the set is rebuilt from the episodes: a kill loses none
                states.append(state)
                save_grasp_states(out / "grasp_states", states, source=f"{d.operator} operator demos in {out}")
            if progress is not None:
                progress(stats)
    stats.seconds = time.perf_counter() - t0
    return stats
