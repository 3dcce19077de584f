"""Load a trained policy from a checkpoint and run it in its env (evaluation, place starts)."""

from __future__ import annotations

from omegaconf import OmegaConf
from torchrl.envs import TransformedEnv

from vdemo.config import config_from_dict
from vdemo.envs.make import make_env
from vdemo.objectives.action_scaling import NormalizedMove
from vdemo.training import checkpoint as ckpt
from vdemo.training.agent import Agent


def load_policy(path):
    """(actor, training config) from a checkpoint written by the trainer."""
    saved = ckpt.load(path)
    cfg = config_from_dict(saved["config"])
    agent = Agent(saved["agent"]["obs_size"], cfg.algo)
    agent.load_state_dict(saved["agent"], optimizers=False)
    agent.actor.eval()
    return agent.actor, cfg


def policy_env(cfg, *, seed: int | None = None, grasp_states=None):
    """A single env whose action is the policy's normalised move (as in training)."""
    env = TransformedEnv(make_env(cfg, seed=seed, grasp_states=grasp_states))
    env.append_transform(NormalizedMove(cfg.env.action.max_translation, cfg.env.action.max_rotation_deg))
    return env


def deterministic_episode(policy, env, seed: int):
    """One episode of the policy's deterministic action; returns the last step's ``next``."""
    import torch
    from tensordict.nn import InteractionType, set_interaction_type
    from torchrl.envs.utils import step_mdp

    env.set_seed(seed)
    td = env.reset()
    with torch.no_grad(), set_interaction_type(InteractionType.DETERMINISTIC):
        while True:
            td = env.step(policy(td))
            if td["next", "done"].item():
                return td["next"]
            td = step_mdp(td)


def with_task(cfg, **task):
    cfg = cfg.copy()
    for k, v in task.items():
        OmegaConf.update(cfg, f"task.{k}", v)
    return cfg
