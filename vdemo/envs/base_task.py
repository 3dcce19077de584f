"""What grasp-and-lift and place share: the action model (paper §4.3) and failure checks.

Action a = (dP, dq, C) as 8 numbers: dP is clipped to M_P, dq normalised and its angle
clipped to M_theta, then P_target += dP (world axes), q_target = q_target * dq (target axes,
so that dq = q_target^-1 q_controller as in §4.4), and P_target is clamped to the region.
C >= 0.5 closes. All randomness comes from ``self.random`` (dm_control seeding).
"""

from __future__ import annotations

import collections
import math

import numpy as np
from dm_control.suite import base
from dm_env import specs
from omegaconf import OmegaConf

from vdemo import geometry as geo
from vdemo.envs.embodiment import apply_embodiment, hand_descriptor, read_embodiment, sample_embodiment
from vdemo.envs.observations import UP, Layout, layout_for
from vdemo.envs.velocity import DecisionVelocity

ACTION_SIZE = 8  # dP (3), dq (4), C (1)


def process_action(action: np.ndarray, max_translation: float, max_rotation: float):
    """Clip a raw action; returns (dP, dq, close). Shared with the teleoperation mapping."""
    action = np.asarray(action, np.float64).reshape(-1)
    if action.size != ACTION_SIZE:
        raise ValueError(f"action has {action.size} numbers, expected {ACTION_SIZE}")
    if not np.isfinite(action).all():
        raise ValueError(f"action has non-finite values: {action}")
    dp = geo.clip_norm(action[:3], max_translation)
    dq = geo.clip_rotation(action[3:7], max_rotation)
    return dp, dq, bool(action[7] >= 0.5)


class GripperTask(base.Task):
    layout: Layout  # the class's: without the hand; an instance's follows env.observe_hand

    def __init__(self, cfg, random=None):
        super().__init__(random=random)
        self.layout = layout_for(type(self).layout.name, bool(cfg.env.observe_hand))
        self.hand = None  # the descriptor this episode observes (with env.observe_hand)
        # plain dataclasses: OmegaConf attribute access costs ~10 us, too slow per step
        self.cfg = OmegaConf.to_object(cfg) if OmegaConf.is_config(cfg) else cfg
        w = cfg.env.world
        self._region_low = np.array(w.region_low, np.float64)
        self._region_high = np.array(w.region_high, np.float64)
        self._max_translation = float(cfg.env.action.max_translation)
        self._max_rotation = np.deg2rad(float(cfg.env.action.max_rotation_deg))
        self.target_pos = np.zeros(3)
        self.target_quat = np.array([1.0, 0, 0, 0])
        self.success = False
        self.failure = ""
        self._reward = 0.0
        self.embodiment = None  # the episode's draw when env.embodiment.enabled
        self._own_embodiment = None
        self._velocity = DecisionVelocity() if cfg.env.velocity == "decision_mean" else None

    # ---- dm_control Task API -----------------------------------------------------
    def action_spec(self, physics):
        low = np.array([-1.0] * 3 + [-1.0] * 4 + [0.0], np.float32)
        high = np.array([1.0] * 3 + [1.0] * 4 + [1.0], np.float32)
        return specs.BoundedArray((ACTION_SIZE,), np.float32, low, high, name="action")

    def observation_spec(self, physics):
        return collections.OrderedDict(
            observation=specs.Array((self.layout.size,), np.float32, name="observation"),
            success=specs.Array((1,), np.bool_, name="success"),
            target_pose=specs.Array((7,), np.float32, name="target_pose"),
        )

    def before_step(self, action, physics):
        dp, dq, close = process_action(action, self._max_translation, self._max_rotation)
        # np.minimum / np.maximum and sqrt(q . q): np.clip's and np.linalg.norm's values, cheaper
        self.target_pos = np.minimum(np.maximum(self.target_pos + dp, self._region_low), self._region_high)
        q = geo.quat_mul(self.target_quat, dq)
        self.target_quat = q / math.sqrt(q.dot(q))
        physics.set_target(self.target_pos, self.target_quat)
        physics.command_gripper(close or self.cfg.task.hold_grip)

    def get_observation(self, physics):
        return collections.OrderedDict(
            observation=self.layout.pack(self.observation_fields(physics)),
            success=np.array([self.success]),
            target_pose=np.concatenate([self.target_pos, self.target_quat]).astype(np.float32),
        )

    def get_termination(self, physics):
        if self.success or self.failure:
            return 0.0
        return None

    # ---- shared pieces -------------------------------------------------------------
    def draw_embodiment(self, physics) -> None:
        """A new gripper body for this episode (``env.embodiment``); off: the model's own.
        A ``training_fraction`` share of episodes gets the training gripper's own body back, so
        a fine-tune keeps seeing the body its skill was trained on."""
        e = self.cfg.env.embodiment
        if self._own_embodiment is None and (e.enabled or self.cfg.env.observe_hand):
            self._own_embodiment = read_embodiment(physics)  # before the first draw changes the model
        if not e.enabled:
            self.hand = hand_descriptor(self._own_embodiment) if self.cfg.env.observe_hand else None
            return
        if e.training_fraction > 0 and self.random.uniform() < e.training_fraction:
            self.embodiment = self._own_embodiment
        else:
            self.embodiment = sample_embodiment(self.random, self.cfg)
        apply_embodiment(physics, self.embodiment)
        if self.cfg.env.observe_hand:
            self.hand = hand_descriptor(self.embodiment)

    def start_episode(self, physics, ee_pos, quat, opening: float) -> None:
        self.success, self.failure = False, ""
        physics.set_gripper_pose(ee_pos, quat, opening)
        if self._velocity is not None:
            self._velocity.reset()
        self.target_pos = np.array(ee_pos, np.float64)
        self.target_quat = np.array(quat, np.float64)

    @staticmethod
    def object_tilt_deg(physics) -> float:
        """The object's axis from vertical."""
        return float(np.rad2deg(geo.tilt_from(physics.object_axis(), UP)))

    def sample_gripper_position(self, min_height: float = 0.0) -> np.ndarray:
        """Uniform in the spawn region, its floor raised to ``min_height`` where that is higher."""
        w = self.cfg.env.world
        low = [w.gripper_low[0], w.gripper_low[1], max(w.gripper_low[2], min_height)]
        return self.random.uniform(low, w.gripper_high)

    def out_of_region(self, physics) -> bool:
        """End effector outside the region (plus margin), or the object off the table."""
        margin = self.cfg.env.world.region_margin
        lo, hi = self._region_low.tolist(), self._region_high.tolist()
        ee = physics.ee_pos().tolist()
        ox, oy, oz = physics.object_pose()[0].tolist()
        return (
            any(e < a - margin or e > b + margin for e, a, b in zip(ee, lo, hi))
            or not (lo[0] - margin <= ox <= hi[0] + margin)
            or not (lo[1] - margin <= oy <= hi[1] + margin)
            or oz < geo.OFF_TABLE_Z
        )

    def check_failure(self, physics, contacts: dict, *, released: bool, object_hit: bool = False) -> None:
        """Set ``failure`` (first reason wins) and void this step's reward if it failed."""
        if released:
            self.failure = "released"
        elif contacts["gripper_table"]:
            self.failure = "collision"
        elif object_hit:
            self.failure = "object_hit_table"
        elif self.out_of_region(physics):
            self.failure = "out_of_region"
        if self.failure:
            self._reward = 0.0

    def get_reward(self, physics):
        return self._reward

    def scene_quantities(self, physics, grasped: bool) -> dict:
        """What ``observations.observation_fields`` needs, read from the training physics."""
        pos, quat = physics.object_pose()
        ee, gquat = physics.ee_pos(), physics.gripper_quat()
        if self._velocity is None:
            (lin, ang), (glin, gang) = physics.object_velocity(), physics.gripper_velocity()
        else:
            (lin, ang), (glin, gang) = self._velocity(float(physics.data.time), ((pos, quat), (ee, gquat)))
        return dict(corners=physics.object_corners(), object_pos=pos, object_quat=quat, object_linvel=lin,
                    object_angvel=ang, ee_pos=ee, gripper_quat=gquat,
                    gripper_linvel=glin, gripper_angvel=gang, grasped=grasped, hand=self.hand)

    def observation_fields(self, physics) -> dict:
        raise NotImplementedError
