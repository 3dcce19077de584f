"""Record demonstration episodes with an operator into a ``DemoWriter`` dataset.

Grasp: ``n * top_fraction`` top grasps then side grasps (paper: 25 + 25); place: episodes
started from grasp end states. Failed episodes are counted and, unless ``keep_failures``,
kept out. Each successful grasp keeps its end state in its episode, and the dataset's
``grasp_states/`` (the place task's format) is rebuilt after each one. ``append`` tops the
dataset up to ``n`` from the seed after its last one.

A ``Frontend`` drives the episodes: the default runs an operator and never intervenes; a
person's (``teleop_session``) can keep an episode before the env ends it, discard it (the
next start), redo it (the same start again) or stop the run (the episode in progress is
dropped, everything kept before stays).
"""

from __future__ import annotations

import math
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
    existing: dict[str, int] = field(default_factory=dict)  # counted episodes the dataset held before
    kept_early: dict[str, int] = field(default_factory=dict)  # kept by the operator before success
    dropped: dict[str, int] = field(default_factory=dict)  # discard / redo -> count (not attempts)
    stopped: bool = False  # the operator ended the run
    seconds: float = 0.0
    out: str = ""

    def rate(self, kind: str) -> float:
        return self.successes.get(kind, 0) / max(self.attempts.get(kind, 0), 1)

    def kept(self, kind: str) -> int:
        """Episodes of this run that count towards ``demos.n``."""
        return self.successes.get(kind, 0) + self.kept_early.get(kind, 0)

    def summary(self) -> str:
        parts = [f"{k}: {self.successes.get(k, 0)}/{self.attempts[k]} ({100 * self.rate(k):.1f}%)" for k in self.attempts]
        total = sum(self.attempts.values())
        extra = [f"the dataset held {sum(self.existing.values())} before"] if any(self.existing.values()) else []
        if any(self.kept_early.values()):
            extra.append(f"{sum(self.kept_early.values())} kept by the operator before success")
        if self.dropped:
            extra.append(f"dropped by the operator {self.dropped}")
        if self.stopped:
            extra.append("stopped by the operator")
        return "; ".join([", ".join(parts) or "nothing recorded", *extra, f"failures {self.failures or 'none'}",
                          f"{total / max(self.seconds, 1e-9):.2f} episodes/s", f"dataset {self.out}"])


KEEP, DISCARD, REDO, QUIT = "keep", "discard", "redo", "quit"


def make_operator(cfg, task: str, seed: int):
    """The scripted virtual operator; a person's devices come with their ``Frontend``."""
    if cfg.demos.operator != "scripted":
        raise ValueError(f"demos.operator={cfg.demos.operator!r} is a person's device: record with "
                         "scripts/record_demos.py, which opens its window")
    style = OmegaConf.to_object(cfg.demos.style) if OmegaConf.is_config(cfg.demos.style) else cfg.demos.style
    return ScriptedOperator(task, style=style if isinstance(style, OperatorStyle) else OperatorStyle(**style), seed=seed)


class Frontend:
    """Who drives the recorder's episodes. This default runs ``operator_factory``'s operator
    and never intervenes."""

    def __init__(self, operator_factory=make_operator, on_step=None):
        self._factory, self._on_step = operator_factory, on_step

    def operator(self, cfg, task: str, seed: int):
        return self._factory(cfg, task, seed)

    def begin(self, kind: str, index: int, total: int, seed: int) -> None:
        """Episode ``index`` (0-based) of ``total`` of this kind starts from ``seed``."""

    def on_reset(self, env) -> None:
        pass

    def on_step(self, env) -> None:
        if self._on_step is not None:
            self._on_step(env)

    def decision(self) -> str:
        """"" while the episode runs on; else KEEP, DISCARD, REDO or QUIT (ends it now)."""
        return ""

    def end(self, env, message: str) -> None:
        """The episode is over; ``message`` says what became of it."""


def default_out(cfg) -> Path:
    return repo_path(cfg.demos.out or f"data/demos/{cfg.task.name}_{cfg.demos.operator}")


def record(cfg, *, on_step=None, operator_factory=make_operator, frontend: Frontend | None = None,
           progress=None) -> RecordStats:
    """Record into ``demos.out`` while holding its lock (a second recorder is refused); a
    dataset folder this call made and left without an episode is removed."""
    out = default_out(cfg)
    created = not out.exists()
    frontend = frontend or Frontend(operator_factory, on_step)
    try:
        with storage.folder_lock(out, "recorder"):
            return _record(cfg, out, frontend, progress)
    finally:
        episodes = out / "episodes"
        if created and not (episodes.is_dir() and any(p.name.isdigit() for p in episodes.iterdir())):
            shutil.rmtree(out, ignore_errors=True)


def plan_episodes(cfg) -> list[tuple[str, int]]:
    """(kind, successful episodes wanted) in recording order."""
    if cfg.task.name == "grasp":  # half rounds up: n=1 at 0.5 is one top grasp
        n_top = math.floor(cfg.demos.n * cfg.demos.top_fraction + 0.5)
        return [("top", n_top), ("side", cfg.demos.n - n_top)]
    return [(cfg.task.name, cfg.demos.n)]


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


def _record(cfg, out: Path, frontend: Frontend, progress) -> RecordStats:
    d, task = cfg.demos, cfg.task.name
    envs, writer = {}, None
    metas = episode_metas(out) if d.append else []
    stats, states = RecordStats(out=str(out)), existing_grasp_states(out, metas) if task == "grasp" else []
    # an append continues after the dataset's last seed: no episode is recorded twice
    t0, seed = time.perf_counter(), max([int(cfg.seed) * 100_000] + [int(m["seed"]) for m in metas])
    for kind, target in plan_episodes(cfg):
        have = sum(_counts(m) and (m.get("grasp_type") or task) == kind for m in metas)
        stats.existing[kind] = have
        wanted = target - have
        if wanted <= 0 or stats.stopped:
            continue
        sub = cfg.copy()
        if task == "grasp":
            sub.task.grasp_types = [kind]
        env = envs.setdefault(kind, make_env(sub))
        if writer is None:
            writer = DemoWriter(out, task, env.dm_task.layout, append=d.append, velocity=cfg.env.velocity)
        limit = d.max_attempts or 3 * wanted
        stats.attempts[kind] = stats.successes[kind] = stats.kept_early[kind] = 0
        while stats.kept(kind) < wanted and stats.attempts[kind] < limit:
            seed += 1
            frontend.begin(kind, have + stats.kept(kind), target, seed)
            if frontend.decision() == QUIT:  # stopped between two episodes
                stats.stopped = True
                break
            op = frontend.operator(sub, task, seed)
            ep = operator_episode(env, op, sub, seed=seed, on_reset=frontend.on_reset,
                                  on_step=frontend.on_step, stop=frontend.decision)
            decision = frontend.decision()
            if decision == QUIT:
                stats.stopped = True
                frontend.end(env, "stopped: this episode is dropped, the kept ones stay")
                break
            if decision in (DISCARD, REDO):
                stats.dropped[decision] = stats.dropped.get(decision, 0) + 1
                seed -= decision == REDO  # the same start again
                frontend.end(env, "discarded" if decision == DISCARD else "discarded: the same start again")
                continue
            stats.attempts[kind] += 1
            success = bool(ep[-1]["next", "success"].item())
            failure = "" if success else env.dm_task.failure or ("kept before success" if decision == KEEP else "timeout")
            state = record_grasp_state(env.dm_physics) if success and task == "grasp" and env.dm_physics.object_kind() == "cylinder" else None
            if success:
                stats.successes[kind] += 1
            else:
                stats.failures[failure] = stats.failures.get(failure, 0) + 1
                stats.kept_early[kind] += decision == KEEP
            kept = success or decision == KEEP or d.keep_failures
            if kept:
                meta = {"seed": seed, "grasp_type": kind if task == "grasp" else None, "success": success,
                        "failure": failure, "operator": d.operator, "ended_by": "operator" if decision == KEEP else "env"}
                writer.write(ep, meta, sub, grasp_state=state)
            if state is not None:  # the set is rebuilt from the episodes: a kill loses none
                states.append(state)
                save_grasp_states(out / "grasp_states", states, source=f"{d.operator} operator demos in {out}")
            frontend.end(env, ("SUCCESS" if success else f"FAILED: {failure}") + (": kept" if kept else ": dropped"))
            if progress is not None:
                progress(stats)
    stats.seconds = time.perf_counter() - t0
    return stats


def _counts(meta: dict) -> bool:
    """A stored episode counts towards ``demos.n``: a success, or kept by its operator."""
    return bool(meta.get("success")) or meta.get("ended_by") == "operator"
