"""Replay a stored episode's actions in a fresh env built from the episode's own config."""

from __future__ import annotations

from torchrl.envs.utils import step_mdp

from vdemo.collectors.demos import DemoDataset
from vdemo.config import config_from_dict
from vdemo.envs.make import make_env
from vdemo.envs.observations import GRIP, MOVE


def replay_episode(dataset: DemoDataset, index: int, *, on_step=None) -> dict:
    meta = dataset.meta(index)
    steps = dataset.episode(index)
    cfg = config_from_dict(meta["env_config"])
    env = make_env(cfg)
    env.set_seed(meta["seed"])
    td = env.reset()
    first_error = (td["observation"] - steps["observation"][0]).abs().max().item()
    n = 0
    for t in range(steps.batch_size[0]):
        td.set(MOVE, steps[MOVE][t])
        td.set(GRIP, steps[GRIP][t])
        td = env.step(td)
        n += 1
        if on_step is not None:
            on_step(env)
        if td["next", "done"].item():
            break
        td = step_mdp(td)
    final = td["next"]
    error = (final["observation"] - steps["next", "observation"][n - 1]).abs().max().item()
    return dict(
        index=index, seed=meta["seed"], recorded_success=bool(meta["success"]),
        replayed_success=bool(final["success"].item()), steps=n, recorded_steps=int(meta["steps"]),
        start_error=first_error, final_error=error,
        reproduced=bool(final["success"].item()) == bool(meta["success"]) and n == int(meta["steps"]),
    )
