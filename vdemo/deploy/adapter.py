"""Run a skill trained on the floating gripper on any configured arm, unchanged.

The adapter builds the policy's observation from the live scene with the training field
definitions (``vdemo.envs.observations``) and turns the policy's action (dP, dq, C) into a
new end-effector target, solved by the robot's IK, and a gripper command. Positions and
orientations are expressed in a *skill frame*: the table top (z = 0) under a reference
point, yawed so that at the skill's start the hand looks like the training gripper
(pointing down, closing along x). Nothing here knows which robot it drives.
"""

from __future__ import annotations

import mujoco
import numpy as np

from vdemo import geometry as geo
from vdemo.envs.base_task import process_action
from vdemo.envs.observations import layout_for, observation_fields
from vdemo.envs.velocity import DecisionVelocity


class SkillFrame:
    def __init__(self, origin_xy, yaw: float):
        self.origin = np.array([origin_xy[0], origin_xy[1], 0.0])
        self.q = geo.axis_angle_quat([0, 0, 1], yaw)
        self.R = geo.quat_to_mat(self.q)

    def pos_in(self, p):
        return self.R.T @ (np.asarray(p) - self.origin)

    def vec_in(self, v):
        return self.R.T @ np.asarray(v)

    def quat_in(self, q):
        return geo.quat_mul(geo.quat_conj(self.q), q)

    def pos_out(self, p):
        return self.origin + self.R @ np.asarray(p)

    def quat_out(self, q):
        return geo.quat_mul(self.q, q)


class SkillAdapter:
    def __init__(self, robot, model, data, *, layout: str, obj: str, half_extents, grasp_type: str | None = None,
                 zone_world=None, frame: SkillFrame, max_translation: float, max_rotation_deg: float,
                 control_timestep: float, target_height: tuple[float, float] | None = None,
                 velocity: str = "instantaneous", hand=None):
        self.robot, self.model, self.data = robot, model, data
        self.layout = layout_for(layout, hand is not None)
        self.hand = hand  # the skill's hand descriptor of this robot, when it observes one
        self.body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, obj)
        self.geoms = frozenset(g for g in range(model.ngeom) if model.geom_bodyid[g] == self.body and model.geom_contype[g])
        self.half = np.asarray(half_extents, float)
        self.grasp_type = grasp_type
        self.zone = None if zone_world is None else frame.pos_in(zone_world)
        self.frame = frame
        self.max_t, self.max_r = max_translation, np.deg2rad(max_rotation_deg)
        # the training region's floor and ceiling for P_target (None: unclamped)
        self.target_height = target_height
        self.substeps = max(1, round(control_timestep / model.opt.timestep))
        self.dt = control_timestep
        self.closing = robot.gripper_commanded_closed()  # a held object starts with G = 1
        pos, quat = robot.commanded_pose()  # a zero action leaves the arm's setpoints where they are
        self.target_pos, self.target_quat = frame.pos_in(pos), frame.quat_in(quat)
        # the skill's own env.velocity: the arm's velocities as it reads them, or per decision
        self.velocity = DecisionVelocity() if velocity == "decision_mean" else None

    # ---- observation -----------------------------------------------------------------
    def grasped(self) -> bool:
        """Deployed G: closing and both finger pads touch the object (paper §5)."""
        left, right = self.robot.pad_contacts(self.geoms)
        return self.closing and left and right

    def object_state(self):
        pos = self.frame.pos_in(self.data.xpos[self.body])
        quat = self.frame.quat_in(self.data.xquat[self.body])  # made canonical where it is observed
        res = np.zeros(6)
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_BODY, self.body, res, 0)
        return pos, quat, self.frame.vec_in(res[3:]), self.frame.vec_in(res[:3])

    def corners(self) -> np.ndarray:
        pos, quat, _, _ = self.object_state()
        return geo.box_corners(pos, quat, self.half)

    def observation(self) -> np.ndarray:
        pos, quat, lin, ang = self.object_state()
        ee, gquat = self.frame.pos_in(self.robot.ee_point()), self.frame.quat_in(self.robot.train_frame_quat())
        if self.velocity is None:
            hlin, hang = (self.frame.vec_in(v) for v in self.robot.hand_velocity())
        else:  # in the skill frame, fixed while the operator runs
            (lin, ang), (hlin, hang) = self.velocity(float(self.data.time), ((pos, quat), (ee, gquat)))
        return self.layout.pack(observation_fields(
            self.layout, corners=geo.box_corners(pos, quat, self.half), object_pos=pos, object_quat=quat,
            object_linvel=lin, object_angvel=ang, ee_pos=ee, gripper_quat=gquat, gripper_linvel=hlin,
            gripper_angvel=hang, grasped=self.grasped(), grasp_type=self.grasp_type, zone=self.zone, hand=self.hand))

    def target_pose(self) -> np.ndarray:
        return np.concatenate([self.target_pos, self.target_quat]).astype(np.float32)

    # ---- action ----------------------------------------------------------------------
    def apply(self, action: np.ndarray) -> float:
        """One decision: move the target as the training env does, solve IK, step physics.
        The target's height is clamped to the training region's, as there: without the floor
        a hand stopped on a glass's rim had its target run 0.3 m below the table, and the arm
        pressed the rim down until the pads could not close on the bowl (docs/results.md).
        The region's x and y are about the training table's centre, which has no counterpart
        here, and are not applied."""
        dp, dq, close = process_action(action, self.max_t, self.max_r)
        self.target_pos = self.target_pos + dp
        if self.target_height is not None:
            self.target_pos[2] = min(max(self.target_pos[2], self.target_height[0]), self.target_height[1])
        q = geo.quat_mul(self.target_quat, dq)
        self.target_quat = q / np.linalg.norm(q)
        self.closing = close
        self.robot.command_gripper(close)
        err = self.robot.solve_ik(self.frame.pos_out(self.target_pos),
                                  self.robot.body_quat_from_train(self.frame.quat_out(self.target_quat)), self.dt,
                                  extra_limits=self.robot.skill_limits)
        self.robot.step(self.substeps)
        return err
