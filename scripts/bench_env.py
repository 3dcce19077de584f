"""Environment speed against the physics limit, for the grasp task on this machine.

    python scripts/bench_env.py [steps=3000] [num_envs=32] [workers=2]

Prints raw MuJoCo steps/s of the same scene (one core, C loop), decisions/s for one
TorchRL env, for a ``ParallelEnv`` batch and for a ``MultiSyncCollector`` (one
``VdemoVecEnv`` per process) over ``workers`` cores, and as its last line the collector's
ratio decisions/s x physics steps per decision / (raw x cores). Training today steps one
``VdemoVecEnv`` in its own process with TorchRL's single ``Collector``.
"""

import sys
import time

import torch
from omegaconf import OmegaConf
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.collectors import MultiSyncCollector

from vdemo.config import load_config
from vdemo.envs.make import make_batched_env, make_env, raw_physics_rate
from vdemo.envs.observations import GRIP, MOVE


class FixedAction(nn.Module):
    """Descend with no rotation, gripper open: the figure is the env's, not a policy's."""

    def forward(self, observation):
        move = torch.zeros(*observation.shape[:-1], 7)
        move[..., 2], move[..., 3] = -0.2, 1.0
        return move, torch.zeros(*observation.shape[:-1], 1)


def fixed_policy():
    return TensorDictModule(FixedAction(), in_keys=["observation"], out_keys=[MOVE, GRIP])


def rollout_rate(env, steps: int) -> float:
    policy = fixed_policy()
    env.rollout(20, policy, break_when_any_done=False)  # warm up
    t = time.perf_counter()
    td = env.rollout(steps, policy, break_when_any_done=False)
    return td.numel() / (time.perf_counter() - t)


def collector_rate(cfg, num_envs: int, workers: int, batches: int = 6) -> float:
    per_worker = num_envs // workers
    frames = num_envs * 64
    collector = MultiSyncCollector(
        [lambda: make_batched_env(cfg, per_worker, workers=1)] * workers, fixed_policy(),
        frames_per_batch=frames, total_frames=frames * (batches + 1),
    )
    n, t = 0, None
    for i, batch in enumerate(collector):
        if i == 0:
            t = time.perf_counter()  # the first batch includes start-up
            continue
        n += batch.numel()
    rate = n / (time.perf_counter() - t)
    collector.shutdown()
    return rate


def main(argv: list[str]) -> None:
    opts = OmegaConf.from_dotlist(argv)
    steps, num_envs, workers = int(opts.get("steps", 3000)), int(opts.get("num_envs", 32)), int(opts.get("workers", 2))
    torch.set_num_threads(1)
    cfg = load_config(["task=grasp"])
    per_decision = round(cfg.env.physics.control_timestep / cfg.env.physics.timestep)
    raw = raw_physics_rate(cfg, 30 * steps)
    print(f"raw MuJoCo physics: {raw:,.0f} steps/s (one core); {per_decision} steps per decision")
    single = rollout_rate(make_env(cfg, seed=0), steps)
    print(f"one env: {single:,.0f} decisions/s, ratio {single * per_decision / raw:.1%}")
    batched = make_batched_env(cfg, num_envs, workers=workers)
    batched.set_seed(0)
    rate = rollout_rate(batched, max(steps // num_envs, 50))
    batched.close()
    print(f"ParallelEnv ({num_envs} envs, {workers} processes): {rate:,.0f} decisions/s, "
          f"ratio {rate * per_decision / (raw * workers):.1%}")
    rate = collector_rate(cfg, num_envs, workers)
    print(f"MultiSyncCollector ({num_envs} envs, {workers} processes): {rate:,.0f} decisions/s")
    print(f"ratio to physics limit: {rate * per_decision / (raw * workers):.1%}")


if __name__ == "__main__":
    main(sys.argv[1:])
