"""Small pose helpers shared by the tasks, the teleoperation mapping and the adapters.

Quaternions are (w, x, y, z), MuJoCo's convention; products use MuJoCo's own routines.
"""

from __future__ import annotations

import mujoco
import numpy as np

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


def clip_norm(v: np.ndarray, max_norm: float) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v * (max_norm / n) if n > max_norm else v


def clip_rotation(dq: np.ndarray, max_angle: float) -> np.ndarray:
    """Normalise ``dq`` and shorten its rotation to at most ``max_angle`` radians.

    A zero (or non-finite) quaternion means "no rotation".
    """
    dq = np.asarray(dq, np.float64)
    n = float(np.linalg.norm(dq))
    if not np.isfinite(n) or n < 1e-9:
        return np.array([1.0, 0.0, 0.0, 0.0])
    dq = canonical(dq / n)
    angle = quat_angle(dq)
    if angle <= max_angle:
        return dq
    return axis_angle_quat(dq[1:], max_angle)


def box_corners(pos: np.ndarray, quat: np.ndarray, half_extents: np.ndarray) -> np.ndarray:
    """The 8 corners (8, 3) of an oriented box, in ``CORNER_SIGNS`` order."""
    return pos + (CORNER_SIGNS * half_extents) @ quat_to_mat(quat).T


def tilt_from(vec: np.ndarray, ref: np.ndarray) -> float:
    """Angle in radians between two vectors."""
    c = float(np.dot(vec, ref) / (np.linalg.norm(vec) * np.linalg.norm(ref)))
    return float(np.arccos(np.clip(c, -1.0, 1.0)))
