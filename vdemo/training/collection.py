"""The training environments and their collector.

``collector.workers`` 1 steps the ``num_envs`` environments in the training process
(TorchRL's ``Collector``); more spreads them over that many processes (its
``MultiSyncCollector``, one ``VdemoVecEnv`` of ``num_envs / workers`` each), so the
physics of one batch runs on every core. Both are synchronous: a batch is collected with the
weights (and observation normaliser) of the update before it, as PPO expects, so the worker
count changes the speed and not what is learned per frame. The training process keeps
its torch threads for the update, which runs while the workers wait.

A collector is built per phase and per lesson, seeded from the run's seed and the update it
starts at: a resumed run or a new lesson draws new episodes, not the first ones again.
"""

from __future__ import annotations

import functools

import numpy as np
import torch
from torchrl.collectors import Collector, MultiSyncCollector
from torchrl.envs import RewardSum, TransformedEnv
from torchrl.weight_update import SharedMemWeightSyncScheme

from vdemo.envs.make import make_dm_env
from vdemo.envs.vec_env import VdemoVecEnv
from vdemo.objectives.action_scaling import NormalizedMove


def make_train_env(cfg, num_envs: int, grasp_states=None, object_height=None):
    """``num_envs`` training worlds as one TorchRL env with normalised moves and episode
    rewards; ``object_height`` (a lesson's range) replaces the stage's draw range."""
    envs = [make_dm_env(cfg, grasp_states=grasp_states) for _ in range(num_envs)]
    env = TransformedEnv(VdemoVecEnv(envs, envs[0].task.layout.size))
    env.append_transform(NormalizedMove(cfg.env.action.max_translation, cfg.env.action.max_rotation_deg))
    env.append_transform(RewardSum(in_keys=["reward"], out_keys=["episode_reward"]))
    if object_height is not None:
        set_object_height(env, object_height)
    return env


def set_object_height(env, object_height) -> None:
    for dm_env in env.base_env.dm_envs:
        dm_env.task.cfg.stage.object_height = list(object_height)


def collector_seed(seed: int, update: int) -> int:
    """The seed of a collector that starts at ``update`` of a run seeded ``seed``."""
    return int(np.random.SeedSequence([seed, update]).generate_state(1)[0] % 2**31)


def make_collector(cfg, policy, *, frames_per_batch: int, total_frames: int, seed: int,
                   grasp_states=None, object_height=None):
    c = cfg.collector
    if c.workers == 1:
        env = make_train_env(cfg, c.num_envs, grasp_states, object_height)
        env.set_seed(seed)
        return Collector(env, policy, frames_per_batch=frames_per_batch, total_frames=total_frames,
                         auto_register_policy_transforms=False)
    build = functools.partial(make_train_env, cfg, c.num_envs // c.workers, grasp_states, object_height)
    collector = MultiSyncCollector(
        [build] * c.workers, policy, frames_per_batch=frames_per_batch, total_frames=total_frames,
        cat_results=0, num_threads=torch.get_num_threads(), use_buffers=True,
        # the workers keep their own copy of the weights and take new ones at sync_weights only
        weight_sync_schemes={"policy": SharedMemWeightSyncScheme(atomic=True)},
    )
    collector.set_seed(seed)
    return collector


def sync_weights(collector) -> None:
    """After an update: the workers' policies take the trained weights and normaliser."""
    if isinstance(collector, MultiSyncCollector):
        collector.update_policy_weights_()
