"""Push (ours, issue 19): slide a standing cylinder too wide to grasp into a zone on the table.

Start: a cylinder of diameter ``push_diameter`` (wider than the hand opens) stands at a random
place in the object area; the zone lies ``push_distance`` from it, on the table, inside the
area; the gripper starts above, closed (``task.hold_grip``: C is ignored, as in place). Each
step with the object's base centre within ``zone_radius`` of the zone and its axis within
``upright_max_deg`` of vertical earns R_push; ``n_push`` such steps in a row succeed (leaving
the zone only restarts the count: a push may overshoot and come back). ``push_shaping`` adds
the potential-based term, weight x the step's decrease of the base-to-zone distance;
``push_aim_shaping`` another, x the decrease of the hand's horizontal distance to the object's
back as seen from the zone (faded out inside the zone, where that direction is undefined): an
object that drifts off the line moves its back, and following it steers the push (traced: the
policy without it stopped 2-4 cm beside the zone once a push had drifted sideways).
Failures: the object tipped (axis beyond ``push_tip_deg``), lifted (base more than
``push_lift_limit`` off the table), gripper-table collision, leaving the region.
"""

from __future__ import annotations

import numpy as np

from vdemo import geometry as geo
from vdemo.envs.base_task import GripperTask
from vdemo.envs.observations import PUSH_LAYOUT, base_centre, observation_fields, within_zone


class PushTask(GripperTask):
    layout = PUSH_LAYOUT

    def __init__(self, cfg, random=None):
        super().__init__(cfg, random=random)
        self.in_zone_steps = 0
        self._zone_dist = self._aim_dist = 0.0

    def initialize_episode(self, physics):
        self.draw_embodiment(physics)
        w, t = self.cfg.env.world, self.cfg.task
        radius = self.random.uniform(*t.push_diameter) / 2
        height = self.random.uniform(*self.cfg.stage.object_height)
        physics.set_object(radius, height, self.random.uniform(*w.object_mass))
        xy, zone = self._sample_start(radius)
        yaw = self.random.uniform(-np.pi, np.pi)
        physics.set_object_pose([xy[0], xy[1], height / 2], geo.axis_angle_quat([0, 0, 1], yaw))
        spawn = self.sample_gripper_position(min_height=height + w.spawn_clearance)
        self.start_episode(physics, spawn, [1, 0, 0, 0], 0.0)
        physics.command_gripper(True)
        physics.set_zone([zone[0], zone[1], 0.0])
        self.in_zone_steps, self._reward = 0, 0.0
        physics.forward()  # positions of this episode's start: the shaping's first potentials
        self._zone_dist, self._aim_dist = self.potentials(physics, base_centre(physics.object_corners()))

    def _sample_start(self, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """Object and zone centres in the object area, ``push_distance`` apart, the object
        wholly inside the area."""
        w, t = self.cfg.env.world, self.cfg.task
        lo, hi = np.array(w.object_low) + radius, np.array(w.object_high) - radius
        for _ in range(1000):
            xy = self.random.uniform(lo, hi)
            angle = self.random.uniform(-np.pi, np.pi)
            zone = xy + self.random.uniform(*t.push_distance) * np.array([np.cos(angle), np.sin(angle)])
            if np.all(zone >= lo) and np.all(zone <= hi):
                return xy, zone
        raise RuntimeError("could not place a push zone in the object area; check task.push_distance")

    def potentials(self, physics, base: np.ndarray) -> tuple[float, float]:
        """(base-to-zone distance, aim distance) for the object's base centre ``base``: the aim
        distance is the hand's horizontal distance to the object's back (the side away from the
        zone), scaled by min(1, base-to-zone distance / zone radius); 0 without aim shaping."""
        to_zone = physics.zone_pos()[:2] - base[:2]
        dist = float(np.linalg.norm(to_zone))
        if not self.cfg.task.push_aim_shaping or dist < 1e-9:
            return dist, 0.0
        back = base[:2] - to_zone / dist * physics.object_size()[0]
        return dist, float(np.linalg.norm(physics.ee_pos()[:2] - back)) * min(1.0, dist / self.cfg.task.zone_radius)

    def aim_distance(self, physics) -> float:
        return self.potentials(physics, base_centre(physics.object_corners()))[1]

    def after_step(self, physics):
        t = self.cfg.task
        contacts = physics.contact_summary()
        corners = physics.object_corners()
        tilt = self.object_tilt_deg(physics)
        base = base_centre(corners)
        upright = tilt <= t.upright_max_deg
        placed = upright and within_zone(base - physics.zone_pos(), t.zone_radius)
        dist, aim = self.potentials(physics, base)
        self._reward = ((t.reward_push if placed else 0.0) + t.push_shaping * (self._zone_dist - dist)
                        + t.push_aim_shaping * (self._aim_dist - aim))
        self._zone_dist, self._aim_dist = dist, aim
        self.in_zone_steps = self.in_zone_steps + 1 if placed else 0
        self.success = self.in_zone_steps >= t.n_push
        if self.success:
            return
        if tilt > t.push_tip_deg:
            self.failure = "tipped"
        elif corners[:, 2].min() > t.push_lift_limit:
            self.failure = "lifted"
        if self.failure:
            self._reward = 0.0
            return
        self.check_failure(physics, contacts, released=False)

    def observation_fields(self, physics):
        return observation_fields(self.layout, **self.scene_quantities(physics, False), zone=physics.zone_pos())
