"""A scripted virtual operator: moves a virtual controller through waypoints.

It sees what a person in VR sees and nothing more: the named observation fields (the
object's bounding box and pose, the grasp type, the target zone) and the target ghost pose.
Its controller pose goes through the same ``controller_to_action`` mapping as a device, so
its episodes are teleoperation demonstrations. Variability: controller speed with jitter,
small pose noise, and random pauses, all drawn from its own seeded generator.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vdemo import geometry as geo
from vdemo.collectors.teleop import ControllerState, Operator
from vdemo.config import OperatorStyle
from vdemo.envs.observations import LAYOUTS
from vdemo.robots.floating_gripper import PAD_HALF

DOWN_QUAT = np.array([1.0, 0.0, 0.0, 0.0])
MIN_SIDE_HEIGHT = 0.03  # keeps the palm clear of the table in a side grasp
MIN_TOP_HEIGHT = 0.022  # pad half-length plus a little: fingertips clear the table
PUSH_HEIGHT = (0.03, 0.05)  # the closed pads' centre: fingertips 1 cm over the table, under the top
PUSH_LEAD = PAD_HALF[1]  # pushing, the closed pads' edge is this far ahead of the end effector
PUSH_DEPTH = 0.01  # m the pushing target lies inside the object: a steady push
PUSH_SPEED = 0.5  # x the style's speed while in contact: a slow push lets the object follow the hand's turns
PUSH_DONE = 0.008  # m from the zone's centre the push stops (an arm's hand trails its target)


@dataclass
class Waypoint:
    pos: np.ndarray
    quat: np.ndarray
    grip: bool
    tol: float = 0.004  # m, how close the end effector must come
    wait_grasp: bool = False  # stay until G = 1 (and hold_after_grasp more decisions)
    terminal: bool = False  # stay here until the env ends the episode
    speed: float = 1.0  # x the style's speed


class ScriptedOperator(Operator):
    def __init__(self, task: str, style: OperatorStyle | None = None, seed: int = 0):
        if task not in LAYOUTS:
            raise ValueError(f"scripted operator: unknown task {task!r}")
        self.task = task
        self.layout = LAYOUTS[task]
        self.style = style or OperatorStyle()
        self.rng = np.random.default_rng(seed)
        self.plan: list[Waypoint] = []

    # ---- planning from what the operator sees ------------------------------------
    def _grasp_plan(self, f: dict) -> list[Waypoint]:
        corners = f["corners_rel_ee"].reshape(8, 3) + f["ee_pos"]
        obj = f["object_pos"]
        top, height = corners[:, 2].max(), corners[:, 2].max() - corners[:, 2].min()
        lift = np.array([0, 0, 0.06])
        if f["grasp_type"][0] > 0.5:  # top
            z = max(top - min(0.018, height / 2), MIN_TOP_HEIGHT)
            above = np.array([obj[0], obj[1], top + 0.06])
            grasp = np.array([obj[0], obj[1], z])
            return [
                Waypoint(above, DOWN_QUAT, False, tol=0.01),
                Waypoint(grasp, DOWN_QUAT, False, tol=0.003),
                Waypoint(grasp, DOWN_QUAT, True, wait_grasp=True),
                Waypoint(grasp + lift, DOWN_QUAT, True, terminal=True),
            ]
        side = 1.0 if obj[1] >= f["ee_pos"][1] else -1.0  # come from the gripper's side
        quat = geo.axis_angle_quat([1, 0, 0], side * np.pi / 2)  # approach along +-y
        z = max(obj[2], MIN_SIDE_HEIGHT)
        back = np.array([obj[0], obj[1] - side * 0.08, z])
        grasp = np.array([obj[0], obj[1], z])
        return [
            Waypoint(np.array([back[0], back[1], max(top + 0.04, 0.12)]), quat, False, tol=0.01),
            Waypoint(back, quat, False, tol=0.005),
            Waypoint(grasp, quat, False, tol=0.003),
            Waypoint(grasp, quat, True, wait_grasp=True),
            Waypoint(grasp + lift, quat, True, terminal=True),
        ]

    def _place_plan(self, f: dict, target_quat: np.ndarray) -> list[Waypoint]:
        corners = f["corners"].reshape(8, 3)
        base = corners[np.argsort(corners[:, 2])[:4]].mean(axis=0)
        zone, ee = f["zone_pos"], f["ee_pos"]
        offset = ee - base  # the object moves rigidly with the gripper
        # turn the gripper so that the object's axis becomes vertical
        axis = geo.quat_to_mat(f["object_quat"])[:, 2]
        axis = axis if axis[2] >= 0 else -axis
        tilt = geo.tilt_from(axis, np.array([0, 0, 1.0]))
        quat = target_quat
        if tilt > 1e-3:
            turn = geo.axis_angle_quat(np.cross(axis, [0, 0, 1.0]), tilt)
            quat = geo.quat_mul(turn, target_quat)
            rot = geo.quat_to_mat(turn)
            offset = rot @ offset
        hover = zone + offset + np.array([0, 0, 0.05])
        return [
            Waypoint(np.array([hover[0], hover[1], max(hover[2], ee[2])]), quat, True, tol=0.01),
            Waypoint(hover, quat, True, tol=0.004),
            Waypoint(zone + offset + np.array([0, 0, 0.002]), quat, True, terminal=True),
        ]

    def _push_plan(self, f: dict) -> list[Waypoint]:
        """Closed hand behind the object, the pads' edge leading, then straight through to
        where the object's centre is on the zone."""
        corners = f["corners_rel_ee"].reshape(8, 3) + f["ee_pos"]
        centre, top = corners[:, :2].mean(axis=0), corners[:, 2].max()
        radius = float(np.linalg.norm(corners[0, :2] - centre)) / np.sqrt(2)
        to_zone = f["zone_pos"][:2] - centre
        u = to_zone / max(float(np.linalg.norm(to_zone)), 1e-9)
        # the pads' width (the y axis) along the push: the closed pads' edges and the palm's
        # long side lead, a broad face that keeps a cylinder in front of the hand (with the
        # closing axis along the push, the palm's end struck tall objects high: 10 of 100 tipped)
        quat = _push_quat(u, self.ctrl.quat)
        z = float(np.clip(0.4 * top, *PUSH_HEIGHT))
        behind = centre - u * (radius + PUSH_LEAD + 0.03)
        end = f["zone_pos"][:2] - u * (radius + PUSH_LEAD)
        return [
            Waypoint(np.array([*behind, max(top + 0.03, f["ee_pos"][2])]), quat, True, tol=0.01),
            Waypoint(np.array([*behind, z]), quat, True, tol=0.004),
            Waypoint(np.array([*end, z]), quat, True, terminal=True),
        ]

    def _push_contact(self, f: dict, wp: Waypoint) -> Waypoint:
        """The push phase, closed loop: the pads' edge a little into the object on the far
        side from the zone, so the object moves toward the zone wherever it has slid along
        the hand; once the object's centre is on the zone, the hand backs off so that an
        object leaning on it stands up again."""
        corners = f["corners_rel_ee"].reshape(8, 3) + f["ee_pos"]
        centre = corners[:, :2].mean(axis=0)
        radius = float(np.linalg.norm(corners[0, :2] - centre)) / np.sqrt(2)
        to_zone = f["zone_pos"][:2] - centre
        dist = float(np.linalg.norm(to_zone))
        if self.push_start is None:
            self.push_start = to_zone / max(dist, 1e-9)
        passed = float(to_zone @ self.push_start) <= 0.0  # overshot the zone: a push cannot pull back
        if dist < PUSH_DONE or passed or self.pushed:
            self.pushed = True
            back = self.push_centre - self.push_u * (radius + PUSH_LEAD + PUSH_DEPTH)
            return Waypoint(np.array([*back, wp.pos[2]]), wp.quat, True, terminal=True)
        u = to_zone / dist
        self.push_u, self.push_centre = u, centre
        contact = centre - u * (radius + PUSH_LEAD - min(PUSH_DEPTH, dist))
        return Waypoint(np.array([*contact, wp.pos[2]]), _push_quat(u, self.ctrl.quat), True, terminal=True,
                        speed=PUSH_SPEED)

    # ---- Operator API ----------------------------------------------------------------
    def reset(self, observation, target_pose) -> None:
        f = self.layout.unpack_scene(np.asarray(observation, np.float64))
        target_pose = np.asarray(target_pose, np.float64)
        self.ctrl = ControllerState(target_pose[:3].copy(), target_pose[3:7].copy(), self.task != "grasp")
        plans = {"grasp": lambda: self._grasp_plan(f), "place": lambda: self._place_plan(f, target_pose[3:7]),
                 "push": lambda: self._push_plan(f)}
        self.plan = plans[self.task]()
        self.index, self.pause, self.held = 0, 0, 0
        self.pushed = False  # push: the object has reached the zone (the hand backs off)
        self.push_u = self.push_centre = self.push_start = None

    def __call__(self, observation, target_pose) -> ControllerState:
        f = self.layout.unpack_scene(np.asarray(observation, np.float64))
        wp = self.plan[self.index]
        if self.task == "push" and wp.terminal:
            wp = self._push_contact(f, wp)
        st = self.style
        if self.pause > 0:
            self.pause -= 1
            return self.ctrl
        if self.rng.random() < st.pause_prob:
            self.pause = int(self.rng.integers(*st.pause_len))
        # controller translation toward the waypoint at a jittered speed
        step = wp.speed * st.speed * (1.0 + st.speed_jitter * self.rng.uniform(-1, 1))
        delta = geo.clip_norm(wp.pos - self.ctrl.pos, step)
        self.ctrl.pos = self.ctrl.pos + delta + self.rng.normal(0, st.pose_noise, 3)
        # controller rotation toward the waypoint, about as fast as the env allows
        rel = geo.quat_mul(geo.quat_conj(self.ctrl.quat), wp.quat)
        self.ctrl.quat = geo.quat_mul(self.ctrl.quat, geo.clip_rotation(rel, np.deg2rad(1.5)))
        self.ctrl.grip = wp.grip
        reached = np.linalg.norm(f["ee_pos"] - wp.pos) < wp.tol and geo.quat_angle(
            geo.quat_mul(geo.quat_conj(np.asarray(target_pose[3:7], np.float64)), wp.quat)
        ) < np.deg2rad(3)
        if wp.wait_grasp:
            self.held = self.held + 1 if f["grasped"][0] > 0.5 else 0
            reached = self.held >= st.hold_after_grasp
        if reached and not wp.terminal:
            self.index += 1
        return self.ctrl


def _push_quat(u: np.ndarray, near: np.ndarray) -> np.ndarray:
    """The hand pointing down with its y axis along the push direction ``u`` (xy): of the two
    such yaws, the one nearer ``near``'s. The closed hand is the same under a half turn, and
    turning to the other one took up to 120 of the 400 decisions at the operator's turn rate."""
    yaw = float(np.arctan2(u[1], u[0])) - np.pi / 2
    R = geo.quat_to_mat(near)
    if np.cos(yaw - np.arctan2(R[1, 0], R[0, 0])) < 0.0:  # more than a quarter turn away
        yaw += np.pi
    return geo.axis_angle_quat([0, 0, 1], yaw)
