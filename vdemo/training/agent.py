"""The learner's state: shared normaliser, policy, value, discriminator and their optimisers.

One object so that a curriculum can carry it from phase to phase and a checkpoint can hold
all of it.
"""

from __future__ import annotations

from pathlib import Path

import torch

from vdemo import storage
from vdemo.config import ConfigError
from vdemo.envs.observations import HAND
from vdemo.objectives.models import (
    RunningNorm,
    SamplingPolicy,
    make_actor,
    make_critic,
    make_discriminator,
)
from vdemo.skills.repository import ARTIFACTS


class Agent:
    def __init__(self, obs_size: int, algo):
        self.obs_size = obs_size
        self.norm = RunningNorm(obs_size)
        self.actor = make_actor(self.norm, obs_size, algo.ppo.hidden, algo.ppo.init_log_std)
        self.critic = make_critic(self.norm, obs_size, algo.ppo.hidden)
        self.discriminator = make_discriminator(obs_size, algo.gail.hidden)
        self.policy_net = self.actor.module[0].module
        self.collection_policy = SamplingPolicy(self.policy_net)  # the actor's samples, for the collectors
        # policy and value share one optimiser, as in ML-Agents; BC and GAIL have their own
        self.optim = torch.optim.Adam(
            [*self.policy_params(), *self.value_params()], lr=1e-4, fused=True
        )
        self.bc_optim = torch.optim.Adam(self.policy_params(), lr=1e-4, fused=True)
        self.disc_optim = torch.optim.Adam(self.disc_params(), lr=algo.gail.lr, fused=True)

    def policy_params(self):
        return [p for n, p in self.policy_net.named_parameters() if not n.startswith("norm.")]

    def value_params(self):
        return list(self.critic.module.body.parameters())

    def disc_params(self):
        return list(self.discriminator.module.body.parameters())

    def state_dict(self) -> dict:
        return {
            "obs_size": self.obs_size,
            "norm": self.norm.state_dict(),
            "policy": self.policy_net.state_dict(),
            "critic": self.critic.state_dict(),
            "discriminator": self.discriminator.state_dict(),
            "optim": self.optim.state_dict(),
            "bc_optim": self.bc_optim.state_dict(),
            "disc_optim": self.disc_optim.state_dict(),
        }

    def load_state_dict(self, state: dict, *, optimizers: bool = True) -> None:
        if state["obs_size"] != self.obs_size:
            raise ValueError(f"checkpoint is for {state['obs_size']} observation numbers, env has {self.obs_size}")
        self.norm.load_state_dict(state["norm"])
        self.policy_net.load_state_dict(state["policy"])
        self.critic.load_state_dict(state["critic"])
        self.discriminator.load_state_dict(state["discriminator"])
        if optimizers:
            self.optim.load_state_dict(state["optim"])
            self.bc_optim.load_state_dict(state["bc_optim"])
            self.disc_optim.load_state_dict(state["disc_optim"])


def load_skill_weights(agent: Agent, folder: Path, hand_stats=None) -> None:
    """Start ``agent`` from a packaged skill's policy and normaliser (``policy.pt``,
    ``normalizer.pt``): the critic and discriminator stay new, so a fine-tune begins with a
    phase that trains the critic alone (``actor: false``). ``hand_stats``: see ``start_policy``."""
    folder = Path(folder)
    saved = storage.load_torch(folder / ARTIFACTS["policy"], f"init_from {folder}: policy")
    hidden = [layer.out_features for layer in agent.policy_net.modules() if isinstance(layer, torch.nn.Linear)][:-1]
    if list(saved.get("hidden", [])) != hidden:
        raise ConfigError(f"init_from={folder}: weights with hidden {saved.get('hidden')}; this run has "
                          f"algo.ppo.hidden={hidden}")
    norm = storage.load_torch(folder / ARTIFACTS["normalizer"], f"init_from {folder}: normalizer")
    start_policy(agent, saved.get("obs_size"), saved["policy"], norm, f"init_from={folder}", hand_stats)


def start_policy(agent: Agent, obs_size, policy: dict, norm: dict, source: str, hand_stats=None) -> None:
    """The policy and normaliser from trained weights. Weights for ``HAND[1]`` fewer numbers
    start a run that observes the hand (``env.observe_hand``): the first layer gains zero
    columns, so the policy acts as before until it learns to use them, and the normaliser
    takes ``hand_stats`` (mean, variance) for them, the descriptor's over the run's world."""
    if obs_size != agent.obs_size:
        if hand_stats is None or obs_size + HAND[1] != agent.obs_size:
            raise ConfigError(f"{source}: weights for {obs_size} observation numbers; this run has {agent.obs_size}"
                              + ("" if hand_stats is None else
                                 f" (a run with env.observe_hand widens weights for {agent.obs_size - HAND[1]})"))
        policy, norm = _widened(agent, policy, norm, hand_stats)
    agent.policy_net.load_state_dict(policy)
    agent.norm.load_state_dict(norm)


def _widened(agent: Agent, policy: dict, norm: dict, hand_stats) -> tuple[dict, dict]:
    first = next(name for name, m in agent.policy_net.named_modules() if isinstance(m, torch.nn.Linear))
    policy = dict(policy)
    w = policy[f"{first}.weight"]
    policy[f"{first}.weight"] = torch.cat([w, w.new_zeros(w.shape[0], HAND[1])], dim=1)
    mean, var = (torch.as_tensor(v, dtype=norm["mean"].dtype) for v in hand_stats)
    norm = {**norm, "mean": torch.cat([norm["mean"], mean]), "var": torch.cat([norm["var"], var])}
    policy.update({f"norm.{k}": v for k, v in norm.items()})
    return policy, norm


def set_lr(optim: torch.optim.Optimizer, lr: float) -> None:
    for group in optim.param_groups:
        group["lr"] = lr
