"""Networks: mixed-action policy, value and GAIL discriminator, with shared normalisation.

Observation normalisation lives inside the networks (one ``RunningNorm`` instance shared by
policy, value and discriminator), so demonstrations and collected data are always seen
through the same statistics; it is updated once per collected batch, as ML-Agents does.
Written by hand because TorchRL's ``VecNorm`` transforms update on every call and would
normalise demonstrations with other statistics than the networks'.

The policy is one TorchRL ``ProbabilisticActor`` over a ``CompositeDistribution``: an
independent Gaussian on the 7 normalised move numbers and a Bernoulli on the grip. Its
deterministic mode (mean, p > 0.5) is used for evaluation and deployment.

``SamplingPolicy`` is the same policy for the collectors, written by hand: it draws the same
samples from the same generator and writes the same keys, bit for bit (a test compares them),
without the ``CompositeDistribution`` and probabilistic-module layers, which on 8 rows cost
as much as the network (1.1 against 0.7-0.85 ms a step of 8 envs on one core).
"""

from __future__ import annotations

import torch
import torch.distributions as D
from tensordict.nn import (
    CompositeDistribution,
    InteractionType,
    TensorDictModule,
    TensorDictModuleBase,
    interaction_type,
)
from torch import nn
from torchrl.modules import MLP, ProbabilisticActor, ValueOperator

from vdemo.envs.observations import GRIP, MOVE


class RunningNorm(nn.Module):
    """Running mean/variance (parallel Welford update) and clipped standardisation."""

    def __init__(self, size: int, clip: float = 5.0, eps: float = 1e-6):
        super().__init__()
        self.register_buffer("mean", torch.zeros(size))
        self.register_buffer("var", torch.ones(size))
        self.register_buffer("count", torch.zeros((), dtype=torch.float64))
        self.clip, self.eps = clip, eps

    @torch.no_grad()
    def update(self, x: torch.Tensor) -> None:
        x = x.reshape(-1, x.shape[-1]).to(self.mean)
        n = x.shape[0]
        if n == 0:
            return
        b_mean, b_var = x.mean(0), x.var(0, unbiased=False)
        total = self.count + n
        delta = b_mean - self.mean
        self.mean += delta * (n / total).float()
        m2 = self.var * self.count.float() + b_var * n + delta**2 * (self.count * n / total).float()
        self.var.copy_(m2 / total.float())
        self.count.copy_(total)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return ((x - self.mean) / torch.sqrt(self.var + self.eps)).clamp(-self.clip, self.clip)


# Without torch's argument checks (validate_args): they cost more than the sampling, and the
# networks' outputs are finite by construction (the scale is exp of a clamped log-std).
class IndependentNormal(D.Independent):
    def __init__(self, loc, scale):
        super().__init__(D.Normal(loc, scale, validate_args=False), 1, validate_args=False)

    @property
    def deterministic_sample(self):
        return self.mean


class IndependentBernoulli(D.Independent):
    def __init__(self, logits):
        super().__init__(D.Bernoulli(logits=logits, validate_args=False), 1, validate_args=False)

    @property
    def deterministic_sample(self):
        return (self.base_dist.logits > 0).to(self.base_dist.logits.dtype)


class PolicyNet(nn.Module):
    """obs -> (move loc, move scale, grip logit). State-independent log-std, as ML-Agents."""

    def __init__(self, norm: RunningNorm, obs_size: int, hidden: list[int], init_log_std: float = 0.0):
        super().__init__()
        self.norm = norm
        self.body = MLP(in_features=obs_size, out_features=8, num_cells=list(hidden), activation_class=nn.SiLU)
        self.log_std = nn.Parameter(torch.full((7,), float(init_log_std)))

    def forward(self, obs):
        out = self.body(self.norm(obs)).float()  # float32 out of an autocast update
        loc = out[..., :7]
        scale = self.log_std.clamp(-5.0, 1.0).exp().expand_as(loc)
        return loc, scale, out[..., 7:]


def make_actor(norm: RunningNorm, obs_size: int, hidden, init_log_std: float = 0.0) -> ProbabilisticActor:
    return actor_for(PolicyNet(norm, obs_size, hidden, init_log_std))


def actor_for(net: nn.Module) -> ProbabilisticActor:
    """The probabilistic actor around a net with ``PolicyNet``'s outputs (loc, scale, logit)."""
    module = TensorDictModule(
        net, in_keys=["observation"],
        out_keys=[("params", "move", "loc"), ("params", "move", "scale"), ("params", "grip", "logits")],
    )
    return ProbabilisticActor(
        module, in_keys=["params"], out_keys=[MOVE, GRIP],
        distribution_class=CompositeDistribution,
        distribution_kwargs={
            "distribution_map": {"move": IndependentNormal, "grip": IndependentBernoulli},
            "name_map": {"move": MOVE, "grip": GRIP},
        },
        return_log_prob=True,
    )


class SamplingPolicy(TensorDictModuleBase):
    """``actor_for(net)``'s outputs from ``net`` (its params, actions and their log-probs),
    sampled as the actor samples under ``InteractionType.RANDOM`` (the collectors' setting) and
    taken as its mode otherwise, as the actor's default. It holds ``net`` itself, so it has
    the actor's weights."""

    def __init__(self, net: nn.Module):
        super().__init__()
        self.net = net
        self.in_keys = ["observation"]
        self.out_keys = [("params", "move", "loc"), ("params", "move", "scale"), ("params", "grip", "logits"),
                         MOVE, GRIP, ("action", "move_log_prob"), ("action", "grip_log_prob")]

    def forward(self, tensordict):
        loc, scale, logits = self.net(tensordict.get("observation"))
        move, grip = IndependentNormal(loc, scale), IndependentBernoulli(logits)
        if interaction_type() == InteractionType.RANDOM:
            move_action, grip_action = move.sample(), grip.sample()
        else:
            move_action, grip_action = move.deterministic_sample, grip.deterministic_sample
        for key, value in zip(self.out_keys, (loc, scale, logits, move_action, grip_action,
                                              move.log_prob(move_action), grip.log_prob(grip_action))):
            tensordict.set(key, value)
        return tensordict


class SampledAction(nn.Module):
    """For behavioural cloning as ML-Agents does it: a reparameterised sample of the move
    (so the MSE to the expert also shrinks the policy's spread) and the grip logit."""

    def __init__(self, policy: PolicyNet):
        super().__init__()
        self.policy = policy

    def forward(self, obs):
        loc, scale, logit = self.policy(obs)
        return loc + scale * torch.randn_like(loc), logit


class NormedMLP(nn.Module):
    def __init__(self, norm: RunningNorm | None, in_features: int, out_features: int, hidden, *, sigmoid=False):
        super().__init__()
        self.norm = norm if norm is not None else nn.Identity()
        self.body = MLP(in_features=in_features, out_features=out_features, num_cells=list(hidden),
                        activation_class=nn.SiLU)
        self.sigmoid = sigmoid

    def forward(self, obs, *extra):
        x = self.norm(obs)
        out = self.body(x).float()
        if extra:  # GAIL on observations only: the action enters with weight 0 (see losses.py)
            out = out + 0.0 * extra[0].sum(-1, keepdim=True)
        return torch.sigmoid(out) if self.sigmoid else out


def make_critic(norm: RunningNorm, obs_size: int, hidden) -> ValueOperator:
    return ValueOperator(NormedMLP(norm, obs_size, 1, hidden), in_keys=["observation"])


def make_discriminator(obs_size: int, hidden) -> TensorDictModule:
    """D(s) in (0, 1): probability that s comes from the expert (TorchRL's GAILLoss wants
    probabilities in ``d_logits``). It reads *normalised* observations (the caller applies the
    shared ``RunningNorm``), so that the gradient penalty acts in the space D sees."""
    return TensorDictModule(NormedMLP(None, obs_size, 1, hidden, sigmoid=True),
                            in_keys=["observation", "gail_action"], out_keys=["d_logits"])
