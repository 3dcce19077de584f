"""Place (paper §4.6): carry a held cylinder to a target zone and hold it there upright.

Start: a record from the grasp end-state dataset fixes object size, object pose in the
gripper, gripper orientation and opening; the gripper position is re-sampled in the spawn
region. The zone is a point ``zone_distance`` (horizontally) from the object's start base centre, at
a random height above the table, inside the object area; it is visual only. Each step in which the object's base centre
is within ``zone_radius`` horizontally and ``zone_tolerance`` vertically of the zone while the
object's axis is within ``upright_max_deg`` of vertical earns R_place; ``n_place`` such steps
in a row succeed. ``place_shaping`` > 0 adds a potential-based term, weight x the step's
decrease of the base-to-zone distance, so a policy that hovers near the zone still sees which
way is closer (a term of this form leaves the optimal policy unchanged). Failures: release,
gripper-table collision, the object touching the table outside the zone, losing the
placement once started, leaving the region.
"""

from __future__ import annotations

import mujoco
import numpy as np

from vdemo import geometry as geo
from vdemo.config import repo_path
from vdemo.envs.base_task import GripperTask
from vdemo.envs.grasp_states import load_grasp_states
from vdemo.envs.observations import PLACE_LAYOUT, base_centre, observation_fields, set_down, within_zone
from vdemo.robots.floating_gripper import PAD_CENTER_Z

SETTLE_STEPS = 20  # physics steps for the held object to settle into the pads


class PlaceTask(GripperTask):
    layout = PLACE_LAYOUT

    def __init__(self, cfg, random=None, grasp_states=None):
        super().__init__(cfg, random=random)
        self.states = grasp_states if grasp_states is not None else load_grasp_states(repo_path(cfg.task.grasp_states))
        self.g_signal = True
        self.placed_steps = 0
        self._lost = 0
        self._reward = 0.0
        self._zone_dist = 0.0

    def _sample_zone(self, base_center: np.ndarray) -> np.ndarray:
        """``zone_distance`` from the start horizontally, at a random height above the table."""
        t, w = self.cfg.task, self.cfg.env.world
        lo, hi = np.array(w.object_low), np.array(w.object_high)
        for _ in range(1000):
            angle = self.random.uniform(-np.pi, np.pi)
            xy = base_center[:2] + t.zone_distance * np.array([np.cos(angle), np.sin(angle)])
            if np.all(xy >= lo) and np.all(xy <= hi):
                return np.array([xy[0], xy[1], self.random.uniform(0.0, t.zone_max_height)])
        raise RuntimeError("could not place a target zone in the object area; check task.zone_distance")

    def initialize_episode(self, physics):
        self.draw_embodiment(physics)
        rec = self.states[int(self.random.randint(self.states.batch_size[0]))]
        rec = {k: v.numpy() for k, v in rec.items()}
        physics.set_object(float(rec["object_radius"]), float(rec["object_height"]), float(rec["object_mass"]))
        quat = rec["gripper_quat"] / np.linalg.norm(rec["gripper_quat"])
        rot = geo.quat_to_mat(quat)
        obj_rel = rec["object_pos_in_gripper"]
        # keep the whole object above the table: raise the spawn point if needed
        ee = self.sample_gripper_position()
        for _ in range(2):
            base = ee - rot @ np.array([0, 0, PAD_CENTER_Z])
            obj_pos = base + rot @ obj_rel
            obj_quat = geo.quat_mul(quat, rec["object_quat_in_gripper"])
            lowest = physics_lowest(obj_pos, obj_quat, rec)
            if lowest < 0.02:
                ee = ee + np.array([0, 0, 0.02 - lowest])
        self.start_episode(physics, ee, quat, float(rec["finger_opening"]))
        physics.set_object_pose(obj_pos, obj_quat)
        physics.command_gripper(True)
        for _ in range(SETTLE_STEPS):
            mujoco.mj_step(physics.model.ptr, physics.data.ptr)
        physics.set_zone(self._sample_zone(self.base_center(physics)))
        self.g_signal, self.placed_steps, self._lost, self._reward = True, 0, 0, 0.0
        self._zone_dist = self.distance_to_zone(physics)

    def distance_to_zone(self, physics) -> float:
        return float(np.linalg.norm(self.base_center(physics) - physics.zone_pos()))

    @staticmethod
    def base_center(physics) -> np.ndarray:
        return base_centre(physics.object_corners())

    def in_zone(self, physics) -> bool:
        d = self.base_center(physics) - physics.zone_pos()
        return within_zone(d, self.cfg.task.zone_radius) and set_down(d, physics.object_axis(), self.cfg.task)

    def after_step(self, physics):
        t, sig = self.cfg.task, self.cfg.env.grasp_signal
        contacts = physics.contact_summary()
        self.g_signal = physics.grasp_signal(contacts, sig.force_threshold)
        self._lost = 0 if self.g_signal else self._lost + 1
        placed = self.in_zone(physics)
        dist = self.distance_to_zone(physics)
        self._reward = (t.reward_place if placed else 0.0) + t.place_shaping * (self._zone_dist - dist)
        self._zone_dist = dist
        if placed:
            self.placed_steps += 1
            self.success = self.placed_steps >= t.n_place
        elif self.placed_steps > 0:
            self.failure = "lost_placement"
        if self.success:
            return
        self.check_failure(physics, contacts, released=self._lost >= sig.release_patience,
                           object_hit=contacts["object_table"] and not placed)

    def observation_fields(self, physics):
        return observation_fields(self.layout, **self.scene_quantities(physics, self.g_signal), zone=physics.zone_pos())


def physics_lowest(obj_pos, obj_quat, rec) -> float:
    r, h = float(rec["object_radius"]), float(rec["object_height"])
    return float(geo.box_corners(obj_pos, obj_quat, np.array([r, r, h / 2]))[:, 2].min())
