"""Builders: config -> dm_control environment -> TorchRL ``EnvBase`` (single or batched).

``VdemoEnv`` subclasses TorchRL's ``DMControlWrapper`` only where our action differs: the
action is a composite of a continuous ``move`` (dP, dq: 7 numbers) and a binary ``grip``
(C), so a policy can use a Gaussian and a Bernoulli head; the two are concatenated into the
8-number dm_control action. Everything else (reset, seeding, done/truncated reading) is
TorchRL's.
"""

from __future__ import annotations

import time

import mujoco
import numpy as np
from dm_control.mujoco import wrapper
from dm_control.rl import control
from torchrl.envs import DMControlWrapper, ParallelEnv, SerialEnv

from vdemo.config import ConfigError, validate
from vdemo.envs.grasp import GraspTask
from vdemo.envs.physics import TrainingPhysics
from vdemo.envs.place import PlaceTask
from vdemo.envs.push import PushTask
from vdemo.envs.scene import build_training_scene
from vdemo.envs.vec_env import VdemoVecEnv, make_specs
from vdemo.object_config import object_config

TASKS = {"grasp": GraspTask, "place": PlaceTask, "push": PushTask}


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
        finger_timeconst=p.finger_timeconst, impratio=p.impratio, rim=w.rim_fraction > 0,
        wrist=cfg.env.embodiment.enabled and cfg.env.embodiment.wrist_radius[1] > 0,
        inner_links=cfg.env.embodiment.enabled and cfg.env.embodiment.link_inset[1] > 0,
        coupling=cfg.env.embodiment.enabled and cfg.env.embodiment.coupled_fraction > 0,
        pieces=object_pieces(w.tabletop_objects) if w.tabletop_fraction > 0 else 1,
    )
    return TrainingPhysics.from_model(wrapper.MjModel(spec.compile()))


def object_pieces(names) -> int:
    """The object geoms a world needs for these deployment objects: a solid of revolution
    one per pair of its profile's rings."""
    return max([1, *(len(object_config(n).profile) - 1 for n in names if object_config(n).shape == "revolution")])


def raw_physics_rate(cfg, steps: int, repeats: int = 1) -> float:
    """MuJoCo steps/s of the training scene on one core (a C loop, no Python per step): the
    physics limit that the benchmark scripts measure their rates against. With ``repeats``,
    the best of that many runs of ``steps`` each: on a shared machine a single run read
    59-79 k steps/s within minutes."""
    physics = build_physics(cfg)
    m, d = physics.model.ptr, physics.data.ptr
    mujoco.mj_step(m, d, nstep=100)
    best = 0.0
    for _ in range(repeats):
        mujoco.mj_resetData(m, d)  # each run steps the same states
        t = time.perf_counter()
        mujoco.mj_step(m, d, nstep=steps)
        best = max(best, steps / (time.perf_counter() - t))
    return best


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
        obs, action, reward, done = make_specs(self._env.task.layout.size, tuple(self.batch_size))
        self.observation_spec, self.full_action_spec = obs, action
        self.reward_spec, self.full_done_spec = reward, done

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


def make_env(cfg, *, grasp_states=None, seed: int | None = None):
    """One TorchRL env for ``cfg``."""
    env = VdemoEnv(make_dm_env(cfg, grasp_states=grasp_states, seed=seed))
    if seed is not None:
        env.set_seed(seed)
    return env


def make_batched_env(cfg, num_envs: int, *, workers: int = 2, backend: str = "vec", grasp_states=None):
    """``num_envs`` environments over ``workers`` processes (``ParallelEnv``; one process
    when ``workers=1``), batch shape (workers, num_envs // workers) or (num_envs,).
    For training throughput prefer one ``VdemoVecEnv`` per collector
    process (``MultiSyncCollector``): ParallelEnv ships every step across processes.

    ``backend="vec"`` steps each process's share as one ``VdemoVecEnv`` (fast);
    ``backend="serial"`` uses TorchRL's ``SerialEnv`` of single envs (reference)."""
    if num_envs < 1 or workers < 1:
        raise ConfigError(f"num_envs={num_envs} and workers={workers} must be >= 1")
    if num_envs % workers:
        raise ConfigError(f"num_envs={num_envs} must be a multiple of workers={workers}")
    if backend not in ("vec", "serial"):
        raise ConfigError(f"backend={backend!r}: choose 'vec' or 'serial'")
    per_worker = num_envs // workers

    def share():
        if backend == "serial":
            return SerialEnv(per_worker, lambda: VdemoEnv(make_dm_env(cfg, grasp_states=grasp_states)))
        envs = [make_dm_env(cfg, grasp_states=grasp_states) for _ in range(per_worker)]
        return VdemoVecEnv(envs, envs[0].task.layout.size)

    if workers == 1:
        return share()
    return ParallelEnv(workers, share, mp_start_method="fork")
