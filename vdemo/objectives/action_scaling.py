"""Policy actions in [-1, 1], env actions in metres and quaternions.

The policy samples u in R^7 (ML-Agents: a Gaussian clipped to [-1, 1] before the env); the
env receives dP = M_P u[0:3] and dq = (1 + s_w u[3], sin(M_theta / 2) u[4:7]), which covers
every clipped env action. Demonstrations go the other way through ``env_to_policy``.
"""

from __future__ import annotations

import math

import torch
from torchrl.envs.transforms import Transform

from vdemo.envs.observations import MOVE


def move_affine(max_translation: float, max_rotation_deg: float) -> tuple[torch.Tensor, torch.Tensor]:
    half = math.radians(max_rotation_deg) / 2
    scale = torch.tensor([max_translation] * 3 + [1.0 - math.cos(half)] + [math.sin(half)] * 3)
    offset = torch.tensor([0.0] * 3 + [1.0] + [0.0] * 3)
    return scale, offset


def policy_to_env(u: torch.Tensor, scale: torch.Tensor, offset: torch.Tensor) -> torch.Tensor:
    return offset + scale * u.clamp(-1.0, 1.0)


def env_to_policy(move: torch.Tensor, scale: torch.Tensor, offset: torch.Tensor) -> torch.Tensor:
    return ((move - offset) / scale).clamp(-1.0, 1.0)


class NormalizedMove(Transform):
    """Inverse transform on ``("action", "move")``: what the policy wrote -> what the env gets."""

    def __init__(self, max_translation: float, max_rotation_deg: float):
        super().__init__(in_keys_inv=[MOVE], out_keys_inv=[MOVE])
        scale, offset = move_affine(max_translation, max_rotation_deg)
        self.register_buffer("scale", scale)
        self.register_buffer("offset", offset)

    def _inv_apply_transform(self, action: torch.Tensor) -> torch.Tensor:
        return policy_to_env(action, self.scale, self.offset)
