"""A grasp policy whose weights depend on the grasp type it is asked for.

The grasp observation carries the requested grasp type as a one-hot (``grasp_type``); a
``GraspTypeRouter`` holds one ``PolicyNet`` per type and answers each observation with the
net of its type. It has the ``PolicyNet`` interface (obs -> move loc, move scale, grip
logit), so it sits inside the same TorchRL probabilistic actor and exports to ONNX as one
graph. Why: checkpoints of one training lineage peak at different updates for the two grasp
types, and a later fine-tune that lifted top grasps changed the side grasp's style in a way
that transferred worse to the Panda (measured, docs/results.md); a skill may therefore keep
the earlier weights for side grasps. Nothing in TorchRL routes a module by an input field.
"""

from __future__ import annotations

import torch
from torch import nn

from vdemo.config import GRASP_TYPES
from vdemo.envs.observations import GRASP_LAYOUT


class GraspTypeRouter(nn.Module):
    def __init__(self, nets: dict[str, nn.Module]):
        super().__init__()
        if set(nets) != set(GRASP_TYPES):
            raise ValueError(f"a net per grasp type {GRASP_TYPES} is needed; got {sorted(nets)}")
        self.nets = nn.ModuleDict({t: nets[t] for t in GRASP_TYPES})
        self.type_slice = GRASP_LAYOUT.slice("grasp_type")

    def forward(self, obs):
        which = obs[..., self.type_slice].argmax(-1, keepdim=True)  # index into GRASP_TYPES
        # every net answers and torch.where picks: no data-dependent branch, so a batch may mix
        # types and the ONNX graph is static (two 3x512 MLPs a decision is cheap beside physics)
        outs = [net(obs) for net in self.nets.values()]
        chosen = list(outs[0])
        for i, out in enumerate(outs[1:], start=1):
            chosen = [torch.where(which == i, o, c) for o, c in zip(out, chosen)]
        return tuple(chosen)
