"""The training environments and their collector.

``collector.workers`` 1 steps the ``num_envs`` environments in the training process
(TorchRL's ``Collector``); more spreads them over that many processes (its
``MultiSyncCollector``, one ``VdemoVecEnv`` of ``num_envs / workers`` each), so the
physics of one batch runs on every core. Both are synchronous: a batch is collected with the
weights (and observation normaliser) of the update before it, as PPO expects, so the worker
count changes the speed and not what is learned per frame. The training process keeps
its torch threads for the update, which runs while the workers wait.

``collector=ray`` steps them in ``collector.ray.collectors`` Ray actors instead (TorchRL's
``RayCollector``, synchronous, ``RayWeightSyncScheme``: the actors take the trained weights
at the sync after each update), for one learner and collection nodes elsewhere. Ray is
started (or joined) once per process and kept for its later collectors; an address that
does not answer fails within ``collector.ray.connect_timeout_s``.

A collector is built per phase and per lesson, seeded from the run's seed and the update it
starts at: a resumed run or a new lesson draws new episodes, not the first ones again.
"""

from __future__ import annotations

import functools
import socket
import subprocess
import sys

import numpy as np
import torch
from torchrl.collectors import Collector, MultiSyncCollector
from torchrl.envs import RewardSum, TransformedEnv
from torchrl.weight_update import SharedMemWeightSyncScheme

from vdemo.config import ConfigError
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
    if c.backend == "ray":
        return make_ray_collector(cfg, policy, frames_per_batch=frames_per_batch, total_frames=total_frames,
                                  seed=seed, grasp_states=grasp_states, object_height=object_height)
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
    if not isinstance(collector, Collector):  # in-process: the policy is the trained one
        collector.update_policy_weights_()


def make_ray_collector(cfg, policy, *, frames_per_batch: int, total_frames: int, seed: int,
                       grasp_states=None, object_height=None):
    from torchrl.collectors.distributed import RayCollector
    from torchrl.weight_update import RayWeightSyncScheme

    r = cfg.collector.ray
    if frames_per_batch % r.collectors:
        raise ConfigError(f"collector=ray: a batch of {frames_per_batch} frames does not split over "
                          f"collector.ray.collectors={r.collectors}")
    connect_ray(r)

    class FlatRayCollector(RayCollector):
        """Batches shaped (envs, time) as the local collectors' (RayCollector stacks one per actor)."""

        def iterator(self):
            for td in super().iterator():
                yield td.flatten(0, 1) if td is not None and td.ndim == 3 else td

    build = functools.partial(make_train_env, cfg, cfg.collector.num_envs // r.collectors, grasp_states, object_height)
    collector = FlatRayCollector(
        [build] * r.collectors, policy, frames_per_batch=frames_per_batch, total_frames=total_frames,
        num_collectors=r.collectors, sync=True, collector_class=Collector,
        collector_kwargs={"auto_register_policy_transforms": False},
        remote_configs={"num_cpus": r.cpus_per_collector, "num_gpus": None, "memory": 2 * 1024**3},
        weight_sync_schemes={"policy": RayWeightSyncScheme()},
    )
    collector.update_policy_weights_(policy)  # sets the sync up (the actors hold these weights already)
    collector.set_seed(seed)
    return collector


PROBE = ("import sys, ray; ray.init(address=sys.argv[1], include_dashboard=False, log_to_driver=False, "
         "logging_level='error'); ray.shutdown()")


def connect_ray(r) -> None:
    """Start a local Ray instance (no address) or join the cluster at ``r.address``, once per
    process. Joining is tried first in a child process killed after ``r.connect_timeout_s``:
    ``ray.init`` retries an address that answers but is not Ray for 20 s, past any setting."""
    try:
        import ray
    except ImportError:
        raise ConfigError('collector=ray needs Ray: pip install -e ".[ray]"') from None
    if r.address not in (None, "auto"):
        host, _, port = r.address.removeprefix("ray://").rpartition(":")
        if not host or not port.isdigit():
            raise ConfigError(f"collector.ray.address={r.address!r}: give <host>:<port> (e.g. head-node:6379) or auto")
        try:
            socket.create_connection((host, int(port)), timeout=r.connect_timeout_s).close()
        except OSError as err:
            raise ConfigError(f"collector.ray.address={r.address}: nothing answers there within "
                              f"{r.connect_timeout_s} s ({err}); is `ray start --head` running on it?") from None
    if ray.is_initialized():
        return
    if r.address is not None:
        try:
            probe = subprocess.run([sys.executable, "-c", PROBE, r.address], capture_output=True, text=True,
                                   timeout=r.connect_timeout_s, check=False)
        except subprocess.TimeoutExpired:
            raise ConfigError(f"collector.ray.address={r.address}: no Ray cluster answered within "
                              f"{r.connect_timeout_s} s (collector.ray.connect_timeout_s)") from None
        if probe.returncode != 0:
            last = (probe.stderr.strip().splitlines() or ["no message"])[-1]
            raise ConfigError(f"collector.ray.address={r.address}: cannot join a Ray cluster there: {last}")
    ray.init(address=r.address, include_dashboard=False, log_to_driver=False, logging_level="warning")
