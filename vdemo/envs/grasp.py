"""Grasp-and-lift (paper §4.5): reach a cylinder (or, ours, a box), grasp it top or side as told, lift it.

Rewards: R_grasp once when a grasp of the requested type starts; R_lift when the object is
``lift_height`` above its start while still grasped (success, terminal). Failures end the
episode with no reward: release after a grasp, gripper-table collision, leaving the region.
A grasp of the wrong type (approach axis not within the tilt limit of the type) is not a
grasp: it earns nothing and cannot succeed; nor, with ``task.side_centre_offset`` set, is a
side grasp that holds the object far from its centre height, and, with
``task.type_at_closing``, a grasp whose pads closed out of the type's band and that was
turned into it while held (in deployment the hand's pads do not pivot about the object as
the training pads do, and the object turned with the hand and dropped); with
``task.side_closing_max_tilt_deg`` also one whose pads closed further from level than that.
With ``task.lift_upright_max_deg``, a lift with the object tilted further than that fails.
With ``env.world.tabletop_fraction``, some episodes' object is a deployment object (a wine
glass, a bottle) drawn from its own config. With ``env.world.rim_fraction``, some episodes have a low rim beside the object, which the
hand must not touch (the place box's rim beside a deployed object). With
``env.world.own_body_papers_world``, the episodes on the training gripper's own body have
none of the three (box, rim, overhead start) and the paper's task (``STRICT_TASK_KEYS`` at their
defaults): the paper's world.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from vdemo import geometry as geo
from vdemo.config import papers_task_values
from vdemo.envs.base_task import GripperTask
from vdemo.envs.observations import GRASP_LAYOUT, lifted, observation_fields
from vdemo.envs.scene import RIM_HALF_THICKNESS
from vdemo.object_config import sample_object

DOWN = np.array([0.0, 0.0, -1.0])


def set_tabletop_object(physics, obj) -> float:
    """A deployment object (``object_config.sample_object``) as this world's object; its height."""
    hx, _, hz = obj.half_extents
    if obj.shape == "revolution":
        physics.set_revolution(obj.profile, obj.mass, obj.shell_from)
    else:
        physics.set_object(hx, 2 * hz, obj.mass, box=obj.shape == "box")
    return 2 * hz


class GraspTask(GripperTask):
    layout = GRASP_LAYOUT

    def __init__(self, cfg, random=None):
        super().__init__(cfg, random=random)
        self.grasp_type = "top"
        self.start_height = 0.0
        self.g_signal = False
        self.grasped = False  # a grasp of the requested type has happened
        self._closed_ok = True  # the grasp now held matched its type when the pads closed
        self._lost = 0
        self._reward = 0.0
        self.episode_task = self.cfg.task  # this episode's task: the paper's in the paper's world
        self._papers_task = replace(self.cfg.task, **papers_task_values()) if self.cfg.env.world.own_body_papers_world else None

    def initialize_episode(self, physics):
        self.draw_embodiment(physics)
        w, stage = self.cfg.env.world, self.cfg.stage
        types = list(self.cfg.task.grasp_types)
        self.grasp_type = types[self.random.randint(len(types))]
        radius = self.random.uniform(*w.object_diameter) / 2
        height = self.random.uniform(*self._height_range(stage))
        mass = self.random.uniform(*w.object_mass)
        papers = w.own_body_papers_world and self.embodiment is self._own_embodiment
        self.episode_task = self._papers_task if papers else self.cfg.task
        box = not papers and w.object_box_fraction > 0 and self.random.uniform() < w.object_box_fraction
        if not papers and w.tabletop_fraction > 0 and self.random.uniform() < w.tabletop_fraction:
            name = w.tabletop_objects[self.random.randint(len(w.tabletop_objects))]
            height = set_tabletop_object(physics, sample_object(name, self.random))
        else:
            physics.set_object(radius, height, mass, box=box)
        xy = self.random.uniform(w.object_low, w.object_high)
        yaw = self.random.uniform(-np.pi, np.pi)
        physics.set_object_pose([xy[0], xy[1], height / 2], geo.axis_angle_quat([0, 0, 1], yaw))
        if w.rim_fraction > 0:
            self._place_rim(physics, xy, none=papers)
        spawn = self.sample_gripper_position(min_height=height + w.spawn_clearance)
        if not papers and w.overhead_fraction > 0 and self.random.uniform() < w.overhead_fraction:
            spawn = self._overhead_start(xy, height)
        self.start_episode(physics, spawn, [1, 0, 0, 0], physics.finger_travel())
        physics.set_zone([0.0, 0.0, -1.0])  # no target zone in this task: out of sight
        self.start_height = height / 2
        self.g_signal = self.grasped = False
        self._closed_ok = True
        self._lost = 0
        self._reward = 0.0

    def _place_rim(self, physics, xy, none: bool = False) -> None:
        """``env.world.rim_*``: the rim on a random side of the object, its near face
        ``rim_distance`` from the object's axis, or, in the other episodes (and with ``none``), parked."""
        w = self.cfg.env.world
        if none or self.random.uniform() >= w.rim_fraction:
            physics.set_rim(None)
            return
        a, d, h = self.random.uniform(-np.pi, np.pi), self.random.uniform(*w.rim_distance), self.random.uniform(*w.rim_height)
        centre = np.asarray(xy) + (d + RIM_HALF_THICKNESS) * np.array([np.cos(a), np.sin(a)])
        physics.set_rim(centre, a, h)

    def _overhead_start(self, xy, height: float) -> np.ndarray:
        """Over the object (``env.world.overhead_*``), uniform in a disc about its axis."""
        w = self.cfg.env.world
        r, a = w.overhead_radius * np.sqrt(self.random.uniform()), self.random.uniform(-np.pi, np.pi)
        return np.array([xy[0] + r * np.cos(a), xy[1] + r * np.sin(a), height + self.random.uniform(*w.overhead_clearance)])

    def _height_range(self, stage):
        focus = stage.focus
        if focus.fraction > 0 and self.grasp_type in focus.grasp_types and self.random.uniform() < focus.fraction:
            return focus.object_height
        return stage.object_height

    @staticmethod
    def hand_tilt_deg(physics) -> float:
        """The fingers' pointing direction from straight down."""
        return float(np.rad2deg(geo.tilt_from(physics.approach_axis(), DOWN)))

    def type_matches(self, physics) -> bool:
        tilt = self.hand_tilt_deg(physics)
        if self.grasp_type == "top":
            return tilt <= self.cfg.task.top_max_tilt_deg
        return abs(tilt - 90.0) <= self.cfg.task.side_max_tilt_deg

    def hold_matches(self, physics) -> bool:
        """Side grasps with ``task.side_centre_offset``: the grasp point near the object's centre height."""
        t = self.episode_task
        if self.grasp_type != "side" or t.side_centre_offset is None:
            return True
        half = physics.object_size()[1] / 2
        offset = abs(physics.ee_pos()[2] - physics.object_pose()[0][2])
        return offset <= max(t.side_centre_offset * half, t.side_centre_floor)

    def closes_level(self, physics) -> bool:
        """``task.side_closing_max_tilt_deg``: a side grasp's pads close this near level."""
        limit = self.episode_task.side_closing_max_tilt_deg
        if self.grasp_type != "side" or limit is None:
            return True
        return abs(self.hand_tilt_deg(physics) - 90.0) <= limit

    def after_step(self, physics):
        t, sig = self.episode_task, self.cfg.env.grasp_signal
        contacts = physics.contact_summary()
        was_held = self.g_signal
        self.g_signal = physics.grasp_signal(contacts, sig.force_threshold)
        valid = self.g_signal and self.type_matches(physics) and self.hold_matches(physics)
        if self.g_signal and not was_held:
            self._closed_ok = (valid and self.closes_level(physics)) or not t.type_at_closing
        valid = valid and self._closed_ok
        self._reward = 0.0
        if valid and not self.grasped:
            self.grasped = True
            self._reward += t.reward_grasp
        self._lost = 0 if valid else self._lost + 1
        if valid and lifted(physics.object_pose()[0][2], self.start_height, t):
            if t.lift_upright_max_deg is not None and self.object_tilt_deg(physics) > t.lift_upright_max_deg:
                self.failure, self._reward = "tilted", 0.0
            else:
                self.success = True
                self._reward += t.reward_lift
        else:
            self.check_failure(physics, contacts, released=self.grasped and self._lost >= sig.release_patience)

    def observation_fields(self, physics):
        return observation_fields(self.layout, **self.scene_quantities(physics, self.g_signal), grasp_type=self.grasp_type)
