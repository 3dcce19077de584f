"""Run one episode of an operator (scripted or a person's device) in a TorchRL env."""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict
from torchrl.envs.utils import step_mdp

from vdemo.collectors.teleop import Operator, controller_to_action
from vdemo.envs.observations import GRIP, MOVE, split_action


def operator_episode(env, operator: Operator, cfg, *, seed: int | None = None, on_reset=None,
                     on_step=None, stop=None) -> TensorDict:
    """One episode; returns the stacked TensorDict of steps (TorchRL layout with ``next``).

    ``on_reset(env)`` is called once the episode has started and ``on_step(env)`` after every
    step (a window draws, a video grabs frames); a true ``stop()`` ends the episode after
    the step (a person's keep or discard)."""
    if seed is not None:
        env.set_seed(seed)
    td = env.reset()
    operator.reset(td["observation"].numpy(), td["target_pose"].numpy())
    if on_reset is not None:
        on_reset(env)
    max_t = float(cfg.env.action.max_translation)
    max_r = float(np.deg2rad(cfg.env.action.max_rotation_deg))
    steps = []
    while True:
        ctrl = operator(td["observation"].numpy(), td["target_pose"].numpy())
        a = torch.as_tensor(controller_to_action(ctrl, td["target_pose"].numpy(), max_t, max_r))
        move, grip = split_action(a)
        td.set(MOVE, move)
        td.set(GRIP, grip)
        td = env.step(td)
        steps.append(td.clone())
        if on_step is not None:
            on_step(env)
        if td["next", "done"].item() or (stop is not None and stop()):
            break
        td = step_mdp(td)
    return torch.stack(steps)
