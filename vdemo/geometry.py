"""Small pose helpers shared by the tasks, the teleoperation mapping and the adapters.

Quaternions are (w, x, y, z), MuJoCo's convention; products use MuJoCo's own routines.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

# Both worlds put the table top at z = 0: an object whose centre is this far below it has
# fallen off the table (training failure, deployment's disposal, pickUp's "fell off").
OFF_TABLE_Z = -0.05

# Bounding-box corner signs, in the order the observation lists the 8 corners.
CORNER_SIGNS = np.array(
    [[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64
)


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.empty(4)
    mujoco.mju_mulQuat(out, np.asarray(a, np.float64), np.asarray(b, np.float64))
    return out


def quat_conj(q: np.ndarray) -> np.ndarray:
    return np.array([q[0], -q[1], -q[2], -q[3]], dtype=np.float64)


def quat_to_mat(q: np.ndarray) -> np.ndarray:
    out = np.empty(9)
    mujoco.mju_quat2Mat(out, np.asarray(q, np.float64))
    return out.reshape(3, 3)


def canonical(q: np.ndarray) -> np.ndarray:
    """The representative with w >= 0 (q and -q are the same rotation)."""
    return -q if q[0] < 0 else q


def quat_angle(q: np.ndarray) -> float:
    """Rotation angle in [0, pi] of a unit quaternion."""
    return 2.0 * float(np.arctan2(np.linalg.norm(q[1:]), abs(q[0])))


def axis_angle_quat(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = np.asarray(axis, np.float64)
    axis = axis / np.linalg.norm(axis)
    return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis])


# The two clips run every decision: scalar math on Python floats beats numpy on 3-4 numbers.
def clip_norm(v: np.ndarray, max_norm: float) -> np.ndarray:
    x, y, z = (float(c) for c in v)
    n = math.sqrt(x * x + y * y + z * z)
    if n <= max_norm:
        return np.array([x, y, z])
    s = max_norm / n
    return np.array([x * s, y * s, z * s])


def clip_rotation(dq: np.ndarray, max_angle: float) -> np.ndarray:
    """Normalise ``dq`` and shorten its rotation to at most ``max_angle`` radians.

    A zero quaternion means "no rotation".
    """
    w, x, y, z = (float(c) for c in dq)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if n < 1e-9:
        return np.array([1.0, 0.0, 0.0, 0.0])
    if w < 0:
        n = -n
    w, x, y, z = w / n, x / n, y / n, z / n
    v = math.sqrt(x * x + y * y + z * z)
    if 2.0 * math.atan2(v, w) <= max_angle:
        return np.array([w, x, y, z])
    s = math.sin(max_angle / 2) / v
    return np.array([math.cos(max_angle / 2), x * s, y * s, z * s])


def box_corners(pos: np.ndarray, quat: np.ndarray, half_extents: np.ndarray) -> np.ndarray:
    """The 8 corners (8, 3) of an oriented box, in ``CORNER_SIGNS`` order."""
    return pos + (CORNER_SIGNS * half_extents) @ quat_to_mat(quat).T


def tilt_from(vec: np.ndarray, ref: np.ndarray) -> float:
    """Angle in radians between two vectors."""
    c = float(np.dot(vec, ref) / (np.linalg.norm(vec) * np.linalg.norm(ref)))
    return float(np.arccos(np.clip(c, -1.0, 1.0)))
