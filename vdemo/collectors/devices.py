"""Teleoperation devices behind the ``Operator`` interface: keyboard and SpaceMouse
(``pyspacemouse``, optional). Both are velocity devices: each decision the controller pose
moves by the device's deflection times the env's per-decision limits (M_P, M_theta), so a
held key or a pushed puck moves the gripper as fast as the env lets it. The controller may
lead the end effector by at most ``lead`` per axis: when a contact stops the gripper, the
commanded pose waits for it instead of running away. The shared ``controller_to_action``
mapping turns the controller into env actions, as for the scripted operator.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from vdemo import geometry as geo
from vdemo.collectors import keys
from vdemo.collectors.teleop import ControllerState, Operator
from vdemo.envs.observations import LAYOUTS


class DeviceError(ValueError):
    """A teleoperation device is missing or unreadable."""


class VelocityOperator(Operator):
    """A controller moved by a velocity each decision; ``velocity`` says which."""

    def __init__(self, task: str, max_translation: float, max_rotation: float, lead: float = 0.02):
        self.layout = LAYOUTS[task]
        self.max_translation, self.max_rotation, self.lead = max_translation, max_rotation, lead
        self.ctrl = ControllerState(np.zeros(3), np.array([1.0, 0, 0, 0]), False)

    def reset(self, observation, target_pose) -> None:
        """The controller starts on the target, closed if the episode starts with the object
        held (place) or the task has no grasp (push), so nothing drops before the person acts."""
        target_pose = np.asarray(target_pose, np.float64)
        f = self.layout.unpack_scene(np.asarray(observation))
        held = "grasped" not in f or bool(f["grasped"][0] > 0.5)
        self.ctrl = ControllerState(target_pose[:3].copy(), target_pose[3:7].copy(), held)

    def toggle_grip(self) -> None:
        self.ctrl.grip = not self.ctrl.grip

    def velocity(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(translation in the world frame, rotation vector in the world frame, rotation
        vector in the gripper frame), each in units of the per-decision limit (norm <= 1)."""
        raise NotImplementedError

    def __call__(self, observation, target_pose) -> ControllerState:
        move, turn_world, turn_local = self.velocity()
        ee = np.asarray(self.layout.unpack_scene(np.asarray(observation))["ee_pos"], np.float64)
        pos = self.ctrl.pos + self.max_translation * move
        self.ctrl.pos = np.clip(pos, ee - self.lead, ee + self.lead)
        q = self.ctrl.quat
        for vec, world in ((turn_world, True), (turn_local, False)):
            angle = float(np.linalg.norm(vec))
            if angle > 1e-9:
                turn = geo.axis_angle_quat(vec, self.max_rotation * min(angle, 1.0))
                q = geo.quat_mul(turn, q) if world else geo.quat_mul(q, turn)
        self.ctrl.quat = q / np.linalg.norm(q)
        return self.ctrl


class KeyboardOperator(VelocityOperator):
    """Velocity from the held keys (``keys.held_motion``); ``held()`` names the keys held now."""

    def __init__(self, held: Callable[[], set[str]], task: str, max_translation: float,
                 max_rotation: float, lead: float = 0.02):
        super().__init__(task, max_translation, max_rotation, lead)
        self.held = held

    def velocity(self):
        direction, yaw, roll, speed = keys.held_motion(self.held())
        return speed * direction, speed * np.array([0, 0, yaw]), speed * np.array([roll, 0, 0])


class SpaceMouseOperator(VelocityOperator):
    """6-DoF SpaceMouse: the puck's deflection (each axis in [-1, 1]) is the controller's
    velocity in the world frame; button 0 toggles the grip."""

    def __init__(self, task: str, max_translation: float, max_rotation: float, lead: float = 0.02,
                 deadzone: float = 0.05):
        super().__init__(task, max_translation, max_rotation, lead)
        try:
            import pyspacemouse
        except ImportError as err:
            raise DeviceError("demos.operator=spacemouse needs the optional package: "
                               "pip install -e '.[spacemouse]'") from err
        if not pyspacemouse.open():
            raise DeviceError("no SpaceMouse found: is it plugged in and readable (udev rules)?")
        self._device = pyspacemouse
        self.deadzone = deadzone
        self._button = False

    def velocity(self):
        s = self._device.read()
        axes = np.array([s.x, s.y, s.z, s.roll, s.pitch, s.yaw], np.float64)
        axes[np.abs(axes) < self.deadzone] = 0.0
        pressed = bool(s.buttons and s.buttons[0])
        if pressed and not self._button:
            self.toggle_grip()
        self._button = pressed
        move = axes[:3] / max(1.0, float(np.linalg.norm(axes[:3])))
        turn = axes[3:] / max(1.0, float(np.linalg.norm(axes[3:])))
        return move, turn, np.zeros(3)
