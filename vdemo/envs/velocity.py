"""The velocities a policy observes, defined so that they mean the same on every hand.

``instantaneous``: each body's velocity at the end of the decision (``mj_objectVelocity``),
as the packaged skills were trained. The training gripper moves stop-and-go: its weld pulls
the hand to a target that jumps once a decision, so at the decision's end it reports 0.3-0.65
of the speed it moved at (weld time constant 0.01-0.02 s). An arm tracking its IK target
moves smoothly and reports the whole speed; the side grasp, which descends and turns faster
the faster it sees itself move, then runs at its limits (docs/results.md, "The velocities the
policy sees").

``decision_mean``: the displacement over the last decision divided by its duration, of the
end-effector point and the object's centre (linear) and of their frames (angular): the same
numbers for the same motion whatever drives the hand. Zero on an episode's (or a deployed
operator's) first decision, as the training episodes start at rest.

A finite difference of poses has no library call; MuJoCo's ``mju_quat2Vel`` does the rotation.
"""

from __future__ import annotations

import mujoco
import numpy as np

from vdemo import geometry as geo


def angular_velocity(quat: np.ndarray, prev: np.ndarray, dt: float) -> np.ndarray:
    """World-axes angular velocity that turns ``prev`` into ``quat`` in ``dt``."""
    dq = geo.canonical(geo.quat_mul(np.asarray(quat, np.float64), geo.quat_conj(np.asarray(prev, np.float64))))
    res = np.zeros(3)
    mujoco.mju_quat2Vel(res, dq / np.linalg.norm(dq), dt)
    return res


class DecisionVelocity:
    """(linear, angular) velocity of each of a fixed list of poses, from the poses seen at the
    previous decision. Keyed on the simulation time, so a second read within a decision gives
    the same numbers and a reset (or time running backwards) starts from rest."""

    def __init__(self):
        self.reset()

    def reset(self) -> None:
        self._prev, self._time, self._out = None, None, None

    def __call__(self, time: float, poses) -> list[tuple[np.ndarray, np.ndarray]]:
        if self._out is not None and time == self._time:
            return self._out
        poses = [(np.array(p, np.float64), np.array(q, np.float64)) for p, q in poses]
        if self._prev is None or time <= self._time or len(poses) != len(self._prev):
            out = [(np.zeros(3), np.zeros(3)) for _ in poses]
        else:
            dt = time - self._time
            out = [((p - pp) / dt, angular_velocity(q, pq, dt)) for (p, q), (pp, pq) in zip(poses, self._prev)]
        self._prev, self._time, self._out = poses, time, out
        return out
