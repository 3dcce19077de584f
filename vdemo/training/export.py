"""ONNX export of a policy's deterministic action (for deployment outside PyTorch)."""

from __future__ import annotations

from pathlib import Path

import torch
from torch import nn


class DeterministicPolicy(nn.Module):
    """observation -> (move in policy space [-1, 1], grip in {0, 1}), the actor's DETERMINISTIC mode."""

    def __init__(self, policy_net):
        super().__init__()
        self.policy_net = policy_net

    def forward(self, observation):
        loc, _, logit = self.policy_net(observation)
        return loc, (logit > 0).to(loc.dtype)


def export_onnx(policy_net, obs_size: int, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    model = DeterministicPolicy(policy_net).eval()
    example = torch.zeros(1, obs_size)
    torch.onnx.export(
        model, (example,), str(path), input_names=["observation"], output_names=["move", "grip"],
        dynamic_axes={"observation": {0: "batch"}, "move": {0: "batch"}, "grip": {0: "batch"}},
        dynamo=False,
    )
    return path
