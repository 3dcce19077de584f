"""PPO + GAIL + BC from TorchRL loss modules, configured as ML-Agents runs them.

- ``ClipPPOLoss``: 0.5 x MSE value loss with value clipping; advantages are standardised over
  the whole buffer before minibatching (``normalize_advantage=False`` here).
- ``GAILLoss``: discriminator on observations only (ML-Agents ``use_actions: false``). TorchRL's
  gradient penalty also differentiates with respect to the action, so the discriminator takes
  the action with weight zero (``NormedMLP``): the penalty is then the observation gradient's.
- ``BehaviourCloning``: MSE between a reparameterised sample of the policy's move and the
  expert's (as ML-Agents: it also shrinks the spread), and binary cross-entropy on the grip
  logit; run with its own optimiser (lr = policy lr x strength) for ``bc.epochs`` passes over
  the demonstrations after each PPO update, as ML-Agents does. By hand because TorchRL's
  ``BCLoss`` takes one action key: one for the move and one for the grip ran the policy twice
  on each demo batch, forward and backward, 12 % of an update's arithmetic.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torch.nn.functional as F
from torch import nn
from torchrl.objectives import ClipPPOLoss, GAILLoss
from torchrl.objectives.value import GAE

from vdemo.objectives.models import GRIP, MOVE, SampledAction

GAIL_EPS = 1e-7


@dataclass
class Losses:
    ppo: ClipPPOLoss
    gae: GAE
    gail: GAILLoss
    bc: BehaviourCloning


class BehaviourCloning(nn.Module):
    """The BC loss of a demo batch (a TensorDict with the observation and the expert's move
    and grip): the two means TorchRL's ``BCLoss`` computes, from one pass of the policy."""

    def __init__(self, head: SampledAction):
        super().__init__()
        self.head = head

    def forward(self, expert) -> torch.Tensor:
        move, logit = self.head(expert.get("observation"))
        return F.mse_loss(move, expert.get(MOVE)) + F.binary_cross_entropy_with_logits(logit, expert.get(GRIP))


def make_losses(actor, critic, discriminator, algo) -> Losses:
    ppo = ClipPPOLoss(
        actor, critic, clip_epsilon=algo.ppo.clip, entropy_coeff=algo.ppo.entropy,
        critic_coeff=algo.ppo.critic_coeff, loss_critic_type="l2", normalize_advantage=False,
        clip_value=True,
    )
    gae = GAE(gamma=algo.ppo.gamma, lmbda=algo.ppo.lmbda, value_network=critic, average_gae=False)
    gail = GAILLoss(discriminator, use_grad_penalty=True, gp_lambda=algo.gail.gp_lambda)
    gail.set_keys(expert_observation="observation", expert_action="gail_action",
                  collector_observation="collector_observation", collector_action="collector_action")
    policy_net = actor.module[0].module
    return Losses(ppo, gae, gail, BehaviourCloning(SampledAction(policy_net)))


def gail_action(td) -> torch.Tensor:
    return torch.cat([td.get(MOVE), td.get(GRIP)], dim=-1)


@torch.no_grad()
def gail_reward(discriminator, norm, observation: torch.Tensor, strength: float) -> torch.Tensor:
    """ML-Agents' GAIL reward: -log(1 - D(s)) times the strength."""
    d = discriminator.module(norm(observation), torch.zeros(*observation.shape[:-1], 8))
    return -torch.log(1.0 - d + GAIL_EPS) * strength


def linear(start: float, end: float, progress: float) -> float:
    """ML-Agents' linear schedule: start at progress 0, end at progress 1."""
    p = min(max(progress, 0.0), 1.0)
    return start + (end - start) * p
