"""Record demonstration episodes with an operator into a ``DemoWriter`` dataset.

Grasp: ``n * top_fraction`` top grasps then side grasps (paper: 25 + 25); place: episodes
started from grasp end states. Failed episodes are counted and, unless ``keep_failures``,
kept out. Successful grasp end states are also written in the place task's format.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from omegaconf import OmegaConf

from vdemo.collectors.demos import DemoWriter
from vdemo.collectors.rollout import operator_episode
from vdemo.collectors.scripted_operator import ScriptedOperator
from vdemo.config import OperatorStyle, repo_path
from vdemo.envs.grasp_states import record_grasp_state, save_grasp_states
from vdemo.envs.make import make_env


@dataclass
class RecordStats:
    attempts: dict[str, int] = field(default_factory=dict)
    successes: dict[str, int] = field(default_factory=dict)
    failures: dict[str, int] = field(default_factory=dict)  # reason -> count
    seconds: float = 0.0
    out: str = ""

    def rate(self, kind: str) -> float:
        return self.successes.get(kind, 0) / max(self.attempts.get(kind, 0), 1)

    def summary(self) -> str:
        parts = [f"{k}: {self.successes.get(k, 0)}/{self.attempts[k]} ({100 * self.rate(k):.1f}%)" for k in self.attempts]
        total = sum(self.attempts.values())
        return (f"{', '.join(parts)}; failures {self.failures or 'none'}; "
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
    d, task = cfg.demos, cfg.task.name
    out = default_out(cfg)
    envs = {}
    if task == "grasp":
        n_top = round(d.n * d.top_fraction)
        plan = [("top", n_top), ("side", d.n - n_top)]
    else:
        plan = [("place", d.n)]
    writer = None
    stats, states = RecordStats(out=str(out)), []
    t0, seed = time.perf_counter(), int(cfg.seed) * 100_000
    for kind, wanted in plan:
        if wanted == 0:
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
            if success:
                stats.successes[kind] += 1
                if task == "grasp":
                    states.append(record_grasp_state(env.dm_physics))
            else:
                stats.failures[failure] = stats.failures.get(failure, 0) + 1
            if success or d.keep_failures:
                writer.write(ep, dict(seed=seed, grasp_type=kind if task == "grasp" else None,
                                      success=success, failure="" if success else failure,
                                      operator=d.operator), sub)
            if progress is not None:
                progress(stats)
    stats.seconds = time.perf_counter() - t0
    if states:
        save_grasp_states(out / "grasp_states", states, source=f"{d.operator} operator demos in {out}")
    return stats
