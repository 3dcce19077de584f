"""The learner's state: shared normaliser, policy, value, discriminator and their optimisers.

One object so that a curriculum can carry it from phase to phase and a checkpoint can hold
all of it.
"""

from __future__ import annotations

from pathlib import Path

import torch

from vdemo import storage
from vdemo.config import ConfigError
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


def load_skill_weights(agent: Agent, folder: Path) -> None:
    """Start ``agent`` from a packaged skill's policy and normaliser (``policy.pt``,
    ``normalizer.pt``): the critic and discriminator stay new, so a fine-tune begins with a
    phase that trains the critic alone (``actor: false``)."""
    folder = Path(folder)
    saved = storage.load_torch(folder / ARTIFACTS["policy"], f"init_from {folder}: policy")
    hidden = [layer.out_features for layer in agent.policy_net.modules() if isinstance(layer, torch.nn.Linear)][:-1]
    if saved.get("obs_size") != agent.obs_size or list(saved.get("hidden", [])) != hidden:
        raise ConfigError(f"init_from={folder}: weights for {saved.get('obs_size')} observation numbers and hidden "
                         f"{saved.get('hidden')}; this run has {agent.obs_size} and algo.ppo.hidden={hidden}")
    agent.policy_net.load_state_dict(saved["policy"])
    agent.norm.load_state_dict(storage.load_torch(folder / ARTIFACTS["normalizer"], f"init_from {folder}: normalizer"))


def set_lr(optim: torch.optim.Optimizer, lr: float) -> None:
    for group in optim.param_groups:
        group["lr"] = lr
