"""Teleoperation devices behind the ``Operator`` interface: keyboard (MuJoCo viewer) and
SpaceMouse (``pyspacemouse``, optional). Both move a virtual controller; the shared
``controller_to_action`` mapping turns it into env actions, as for the scripted operator.
"""

from __future__ import annotations

import numpy as np

from vdemo import geometry as geo
from vdemo.collectors.teleop import ControllerState, Operator

# GLFW key codes, as the MuJoCo viewer's key callback reports them
KEYS = {
    "W": (0, +1), "S": (0, -1), "A": (1, +1), "D": (1, -1), "R": (2, +1), "F": (2, -1),
}
ROTATE_KEYS = {"Q": ([0, 0, 1], +1), "E": ([0, 0, 1], -1), "Z": ([1, 0, 0], +1), "X": ([1, 0, 0], -1)}
KEY_MAP = """keyboard teleoperation (MuJoCo viewer window focused):
  W/S  +x/-x     A/D  +y/-y     R/F  up/down
  Q/E  yaw +/-   Z/X  roll about the closing axis +/-
  SPACE toggle grip   ENTER finish and keep the episode   BACKSPACE discard it"""
GLFW_CODES = {**{k: ord(k) for k in [*KEYS, *ROTATE_KEYS]}, "SPACE": 32, "ENTER": 257, "BACKSPACE": 259}


class KeyboardOperator(Operator):
    """Each key press moves the controller by ``step`` m or ``angle`` rad."""

    def __init__(self, step: float = 0.01, angle: float = np.deg2rad(10)):
        self.step, self.angle = step, angle
        self.finished = self.discarded = False

    def reset(self, observation, target_pose) -> None:
        target_pose = np.asarray(target_pose, np.float64)
        self.ctrl = ControllerState(target_pose[:3].copy(), target_pose[3:7].copy(), False)
        self.finished = self.discarded = False

    def on_key(self, keycode: int) -> None:
        name = next((k for k, v in GLFW_CODES.items() if v == keycode), None)
        if name in KEYS:
            axis, sign = KEYS[name]
            self.ctrl.pos = self.ctrl.pos.copy()
            self.ctrl.pos[axis] += sign * self.step
        elif name in ROTATE_KEYS:
            axis, sign = ROTATE_KEYS[name]
            # yaw in the world frame, roll in the controller frame
            turn = geo.axis_angle_quat(axis, sign * self.angle)
            q = geo.quat_mul(turn, self.ctrl.quat) if name in "QE" else geo.quat_mul(self.ctrl.quat, turn)
            self.ctrl.quat = q / np.linalg.norm(q)
        elif name == "SPACE":
            self.ctrl.grip = not self.ctrl.grip
        elif name == "ENTER":
            self.finished = True
        elif name == "BACKSPACE":
            self.discarded = True

    def __call__(self, observation, target_pose) -> ControllerState:
        return self.ctrl

    def should_stop(self) -> bool:
        return self.finished or self.discarded


class SpaceMouseOperator(Operator):
    """6-DoF SpaceMouse: the puck's deflection is a controller velocity; button 0 toggles grip."""

    def __init__(self, speed: float = 0.004, angular_speed: float = np.deg2rad(1.5)):
        try:
            import pyspacemouse
        except ImportError as err:
            raise RuntimeError("demos.operator=spacemouse needs the optional package: "
                               "pip install -e '.[spacemouse]'") from err
        if not pyspacemouse.open():
            raise RuntimeError("no SpaceMouse found: is it plugged in and readable (udev rules)?")
        self._device = pyspacemouse
        self.speed, self.angular_speed = speed, angular_speed
        self._button = False

    def reset(self, observation, target_pose) -> None:
        target_pose = np.asarray(target_pose, np.float64)
        self.ctrl = ControllerState(target_pose[:3].copy(), target_pose[3:7].copy(), False)

    def __call__(self, observation, target_pose) -> ControllerState:
        s = self._device.read()
        self.ctrl.pos = self.ctrl.pos + self.speed * np.array([s.x, s.y, s.z])
        rot = np.array([s.roll, s.pitch, s.yaw]) * self.angular_speed
        if np.linalg.norm(rot) > 1e-9:
            turn = geo.axis_angle_quat(rot, float(np.linalg.norm(rot)))
            self.ctrl.quat = geo.quat_mul(turn, self.ctrl.quat)
        pressed = bool(s.buttons and s.buttons[0])
        if pressed and not self._button:
            self.ctrl.grip = not self.ctrl.grip
        self._button = pressed
        return self.ctrl
