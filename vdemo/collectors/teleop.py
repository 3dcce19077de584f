"""Task-agnostic teleoperation mapping (paper §4.4) and the operator interface.

A device (keyboard, SpaceMouse, scripted virtual operator) yields a controller pose and a
grip button; ``controller_to_action`` turns it into the env action
dP = P_controller - P_target, dq = q_target^-1 q_controller, C = button, with the env's own
clipping. It knows nothing about the task.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vdemo import geometry as geo
from vdemo.envs.base_task import process_action


@dataclass
class ControllerState:
    pos: np.ndarray
    quat: np.ndarray
    grip: bool


def controller_to_action(
    ctrl: ControllerState, target_pose: np.ndarray, max_translation: float, max_rotation: float
) -> np.ndarray:
    """8-number action for the env from a controller state and the current target pose."""
    target_pose = np.asarray(target_pose, np.float64)
    p_target, q_target = target_pose[:3], target_pose[3:7]
    dp = np.asarray(ctrl.pos, np.float64) - p_target
    dq = geo.quat_mul(geo.quat_conj(q_target), np.asarray(ctrl.quat, np.float64))
    raw = np.concatenate([dp, dq, [1.0 if ctrl.grip else 0.0]])
    dp, dq, close = process_action(raw, max_translation, max_rotation)
    return np.concatenate([dp, dq, [float(close)]]).astype(np.float32)


class Operator:
    """What a teleoperation device provides. ``observation`` is the policy observation and
    ``target_pose`` the current target (7 numbers) the operator sees as the gripper ghost."""

    def reset(self, observation: np.ndarray, target_pose: np.ndarray) -> None:
        raise NotImplementedError

    def __call__(self, observation: np.ndarray, target_pose: np.ndarray) -> ControllerState:
        raise NotImplementedError
