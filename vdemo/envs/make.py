"""Builders: config -> dm_control environment -> TorchRL ``EnvBase`` (single or batched).

``VdemoEnv`` subclasses TorchRL's ``DMControlWrapper`` only where our action differs: the
action is a composite of a continuous ``move`` (dP, dq: 7 numbers) and a binary ``grip``
(C), so a policy can use a Gaussian and a Bernoulli head; the two are concatenated into the
8-number dm_control action. Everything else (reset, seeding, done/truncated reading) is
TorchRL's.
"""

from __future__ import annotations

import numpy as np
import torch
from dm_control.mujoco import wrapper
from dm_control.rl import control
from torchrl.data import Binary, Bounded, Composite
from torchrl.envs import DMControlWrapper, ParallelEnv, SerialEnv, TransformedEnv, VecNormV2

from vdemo.config import ConfigError, validate
from vdemo.envs.grasp import GraspTask
from vdemo.envs.physics import TrainingPhysics
from vdemo.envs.place import PlaceTask
from vdemo.envs.scene import build_training_scene

TASKS = {"grasp": GraspTask, "place": PlaceTask}


class TerminationFirstEnvironment(control.Environment):
    """``control.Environment`` that reports success/failure on the last allowed step as
    termination (discount 0) rather than as a time-limit truncation."""

    def step(self, action):
        timestep = super().step(action)
        if timestep.last() and timestep.discount == 1.0 and self._task.get_termination(self._physics) == 0.0:
            timestep = timestep._replace(discount=0.0)
        return timestep


def build_physics(cfg) -> TrainingPhysics:
    p, w, t = cfg.env.physics, cfg.env.world, cfg.task
    spec = build_training_scene(
        timestep=p.timestep, object_radius=w.object_diameter[1] / 2,
        object_height=cfg.stage.object_height[1], object_mass=w.object_mass[1],
        object_friction=w.object_friction, zone_radius=t.zone_radius,
        pad_friction=p.pad_friction, finger_kp=p.finger_kp, finger_force=p.finger_force,
        finger_timeconst=p.finger_timeconst, impratio=p.impratio,
    )
    return TrainingPhysics.from_model(wrapper.MjModel(spec.compile()))


def make_dm_env(cfg, *, grasp_states=None, seed: int | None = None) -> control.Environment:
    validate(cfg)
    name = cfg.task.name
    if name not in TASKS:
        raise ConfigError(f"task.name={name!r} is unknown; choose one of {sorted(TASKS)}")
    kwargs = {"grasp_states": grasp_states} if name == "place" else {}
    task = TASKS[name](cfg, random=seed, **kwargs)
    physics = build_physics(cfg)
    control_dt = cfg.env.physics.control_timestep
    return TerminationFirstEnvironment(
        physics, task, time_limit=cfg.task.max_steps * control_dt,
        control_timestep=control_dt, legacy_step=False,
    )


class VdemoEnv(DMControlWrapper):
    def _make_specs(self, env) -> None:
        super()._make_specs(env)
        move = Bounded(-1.0, 1.0, shape=(*self.batch_size, 7), dtype=torch.float32, device=self.device)
        grip = Binary(n=1, shape=(*self.batch_size, 1), dtype=torch.float32, device=self.device)
        self.full_action_spec = Composite(
            action=Composite(move=move, grip=grip, shape=self.batch_size), shape=self.batch_size,
            device=self.device,
        )

    def read_action(self, action):
        # GymLikeEnv hands multi-key actions over as a nested dict of tensors
        return np.concatenate([
            np.asarray(action["action"]["move"], np.float32).reshape(-1),
            np.asarray(action["action"]["grip"], np.float32).reshape(-1),
        ])

    @property
    def dm_task(self):
        return self._env.task

    @property
    def dm_physics(self):
        return self._env.physics


def make_env(cfg, *, normalize: bool = False, grasp_states=None, seed: int | None = None):
    """One TorchRL env for ``cfg``; ``normalize`` appends running observation normalisation
    (``VecNormV2``) whose frozen statistics can be applied to demonstrations with
    ``frozen_observation_norm``."""
    env = VdemoEnv(make_dm_env(cfg, grasp_states=grasp_states, seed=seed))
    if seed is not None:
        env.set_seed(seed)
    if normalize:
        env = TransformedEnv(env, VecNormV2(in_keys=["observation"], decay=0.9999, eps=1e-4))
    return env


def make_batched_env(cfg, num_envs: int, *, parallel: bool = True, workers: int = 2, grasp_states=None):
    """``num_envs`` environments: ``workers`` processes each stepping a ``SerialEnv`` share,
    so inter-process traffic is paid once per worker, not once per environment."""
    if num_envs < 1:
        raise ConfigError(f"num_envs={num_envs} must be >= 1")

    def one():
        return VdemoEnv(make_dm_env(cfg, grasp_states=grasp_states))

    if not parallel or workers <= 1:
        return SerialEnv(num_envs, one)
    if num_envs % workers:
        raise ConfigError(f"num_envs={num_envs} must be a multiple of workers={workers}")
    per_worker = num_envs // workers
    return ParallelEnv(workers, lambda: SerialEnv(per_worker, one), mp_start_method="fork")
