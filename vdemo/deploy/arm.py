"""An arm + gripper from MuJoCo Menagerie, described entirely by a robot config, driven
through mink differential IK.

Nothing here names a joint, body or geom of a particular robot: everything comes from
``conf/robot/<name>.yaml``. IK: a ``FrameTask`` on the end-effector site, a ``PostureTask``
toward the home keyframe, configuration and velocity limits, solver ``daqp``; the arm's
own position actuators then track the IK joint targets while MuJoCo steps the scene.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import mink
import mujoco
import numpy as np

from vdemo import geometry as geo
from vdemo.deploy.table_clearance import add_table_plane, table_limit
from vdemo.envs.embodiment import load_hand_body

EE_SITE = "vdemo_ee"
POSTURE_COST = 1e-2  # the IK's pull toward its posture, against the end-effector task's 1.0


class RobotConfigError(ValueError):
    """The robot config names something the Menagerie model does not have."""


def menagerie_spec(name: str, entry: str, robot: str) -> mujoco.MjSpec:
    """A Menagerie model's MjSpec; offline without a local copy, a message that says so."""
    import mujoco_menagerie
    from mujoco_menagerie._errors import MenagerieError

    try:
        return mujoco_menagerie.get(name).spec(entry)
    except MenagerieError as err:
        root = os.environ.get("MENAGERIE_ROOT")
        where = (f"MENAGERIE_ROOT={root} does not hold it" if root else
                 "it is not cached and could not be downloaded; offline, set MENAGERIE_ROOT to a local copy of "
                 "MuJoCo Menagerie (the tests use ../shared/menagerie)")
        raise RobotConfigError(f"robot {robot}: Menagerie model {name!r} (entry {entry!r}) could not be had: {where} "
                               f"({type(err).__name__}: {str(err)[:200]})") from None


ROBOT_PREFIX = "robot/"  # the robot's names in a scene (MuJoCo warns about an empty attach prefix)


def part(rcfg, name: str) -> str:
    """A gripper part's name in the composed model (the gripper model's name + the mount prefix)."""
    return f"{rcfg.mount.prefix}{name}" if rcfg.gripper_model is not None else name


def _found(thing, rcfg, key: str, value, where: str):
    if thing is None:
        raise RobotConfigError(f"robot {rcfg.name}: {key} {value!r} is not in {where}")
    return thing


def load_robot_spec(rcfg) -> mujoco.MjSpec:
    """The robot as one MjSpec: the arm model, with the gripper model attached at the mount
    site when the config names one; the IK site, gravity compensation, servoed torque motors,
    the arm's armature, and the gripper's actuator and pad overrides applied."""
    arm_name = f"{rcfg.arm.menagerie}/{rcfg.arm.entry}"
    spec = menagerie_spec(rcfg.arm.menagerie, rcfg.arm.entry, rcfg.name)
    hand_name = arm_name
    if rcfg.gripper_model is not None:
        gripper = menagerie_spec(rcfg.gripper_model.menagerie, rcfg.gripper_model.entry, rcfg.name)
        hand_name = f"{rcfg.gripper_model.menagerie}/{rcfg.gripper_model.entry}"
        site = _found(spec.site(rcfg.mount.site), rcfg, "mount.site", rcfg.mount.site, arm_name)
        # the scene sets the physics options; matching them here leaves attach nothing to reconcile
        spec.option.impratio, spec.option.cone = gripper.option.impratio, gripper.option.cone
        gripper.worldbody.first_body().quat = list(rcfg.mount.quat)
        spec.attach(gripper, site=site, prefix=rcfg.mount.prefix)
    body = _found(spec.body(part(rcfg, rcfg.ee_body)), rcfg, "ee_body", rcfg.ee_body, hand_name)
    body.add_site(name=EE_SITE, pos=list(rcfg.ee_offset), size=[0.005] * 3, group=4)
    if rcfg.gravity_compensation:  # as the arm's own controller does
        for b in spec.bodies:
            b.gravcomp = 1.0
    if rcfg.exclude_base_contacts:
        for b in spec.bodies:
            parent = b.parent
            if parent is not None and parent.name and parent.parent is not None and parent.parent.name == "world":
                spec.add_exclude(bodyname1=parent.name, bodyname2=b.name)
    _servo_arm(spec, rcfg, arm_name)
    if rcfg.arm_armature is not None:
        for i, (joint, value) in enumerate(zip(rcfg.arm_joints, rcfg.arm_armature)):
            _found(spec.joint(joint), rcfg, f"arm_joints.{i}", joint, arm_name).armature = float(value)
    act = _found(spec.actuator(part(rcfg, rcfg.gripper_actuator)), rcfg, "gripper_actuator", rcfg.gripper_actuator,
                 hand_name)
    if rcfg.gripper_gain is not None:
        act.gainprm[0] = rcfg.gripper_gain
    if rcfg.gripper_bias is not None:
        act.biasprm[:3] = list(rcfg.gripper_bias)
    if rcfg.gripper_force_range is not None:
        act.forcerange, act.forcelimited = list(rcfg.gripper_force_range), True
    _pad_contacts(spec, rcfg, hand_name)
    _couple_joints(spec, rcfg, hand_name)
    return spec


def _couple_joints(spec: mujoco.MjSpec, rcfg, hand_name: str) -> None:
    """``joint_couplings``: joint equalities, as stiff as the 2F-85's own (solref 5 ms)."""
    for i, c in enumerate(rcfg.joint_couplings):
        for key in ("joint", "to"):
            _found(spec.joint(part(rcfg, c[key])), rcfg, f"joint_couplings.{i}.{key}", c[key], hand_name)
        spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=part(rcfg, c.joint), name2=part(rcfg, c.to),
                          data=[0.0, float(c.ratio)] + [0.0] * (mujoco.mjNEQDATA - 2), solref=[0.005, 1.0])


def _servo_arm(spec: mujoco.MjSpec, rcfg, arm_name: str) -> None:
    """Position servos as they are; torque motors become servos with the configured gains,
    their torque limits kept as force limits. A motor under ``actuation.kind=position``
    would take joint angles as torques: refused here, not later as "target not reached"."""
    for i, (name, joint) in enumerate(zip(rcfg.arm_actuators, rcfg.arm_joints)):
        act = _found(spec.actuator(name), rcfg, f"arm_actuators.{i}", name, arm_name)
        motor = act.biastype == mujoco.mjtBias.mjBIAS_NONE
        if rcfg.actuation.kind == "position":
            if motor:
                raise RobotConfigError(f"robot {rcfg.name}: arm_actuators.{i}={name!r} is a torque motor; set "
                                       "actuation.kind=torque with actuation.kp and actuation.kd")
            continue
        if not motor:
            raise RobotConfigError(f"robot {rcfg.name}: actuation.kind=torque, but arm_actuators.{i}={name!r} is "
                                   "already a servo")
        jnt = _found(spec.joint(joint), rcfg, f"arm_joints.{i}", joint, arm_name)
        kp, kd = float(rcfg.actuation.kp[i]), float(rcfg.actuation.kd[i])
        limit = act.ctrlrange if act.ctrllimited else act.forcerange
        act.forcerange, act.forcelimited = list(limit), True
        act.gaintype, act.biastype = mujoco.mjtGain.mjGAIN_FIXED, mujoco.mjtBias.mjBIAS_AFFINE
        act.gainprm[0], act.biasprm[:3] = kp, [0.0, -kp, -kd]
        act.ctrlrange, act.ctrllimited = list(jnt.range), True


def _pad_contacts(spec: mujoco.MjSpec, rcfg, hand_name: str) -> None:
    pc = rcfg.pad_contact
    for i, pad in enumerate(rcfg.finger_pads):
        _found(spec.body(part(rcfg, pad.body)), rcfg, f"finger_pads.{i}.body", pad.body, hand_name)
        for g in pad_geoms(spec, rcfg, pad):
            if pc.condim is not None:
                g.condim = pc.condim
            if pc.torsional_friction is not None:
                g.friction[1] = pc.torsional_friction


def is_pad(geom, rcfg, pad, prefix: str = "") -> bool:
    """Whether a spec geom is one of ``pad``'s (by default class or by name); ``prefix``: the
    scene's prefix of the robot."""
    if pad.class_prefix is not None:
        return geom.classname.name.startswith(f"{prefix}{part(rcfg, pad.class_prefix)}")
    return geom.name.startswith(f"{prefix}{part(rcfg, pad.geom_prefix)}")


def pad_geoms(spec: mujoco.MjSpec, rcfg, pad) -> list:
    """The geoms of one finger pad in the robot's spec."""
    body = part(rcfg, pad.body)
    return [g for g in spec.geoms if g.parent.name == body and is_pad(g, rcfg, pad)]


@dataclass
class RobotIds:
    arm_qpos: np.ndarray
    arm_dofs: np.ndarray
    arm_actuators: np.ndarray
    gripper_actuator: int
    ee_body: int
    ee_site: int
    left_pads: frozenset
    right_pads: frozenset


class Robot:
    """Live handle on a robot inside a compiled scene (model + data)."""

    def __init__(self, rcfg, model: mujoco.MjModel, data: mujoco.MjData, spec: mujoco.MjSpec,
                 prefix: str = ROBOT_PREFIX, table_clearance: float = 0.0, skill_table_clearance: float = 0.0):
        """``table_clearance`` > 0 (``runtime.motion.arm_table_clearance``): ``move_limits`` keep
        the arm's links this far above the table top (``vdemo.deploy.table_clearance``);
        ``skill_table_clearance`` (``runtime.motion.skill_table_clearance``): ``skill_limits``, the
        same for the IK of a learned skill's targets."""
        self.cfg, self.model, self.data = rcfg, model, data
        name = lambda n: f"{prefix}{n}"
        self.ids = RobotIds(
            arm_qpos=np.array([self._id(mujoco.mjtObj.mjOBJ_JOINT, name(j), "arm_joints", model.jnt_qposadr) for j in rcfg.arm_joints]),
            arm_dofs=np.array([self._id(mujoco.mjtObj.mjOBJ_JOINT, name(j), "arm_joints", model.jnt_dofadr) for j in rcfg.arm_joints]),
            arm_actuators=np.array([self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, name(a), "arm_actuators") for a in rcfg.arm_actuators]),
            gripper_actuator=self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, name(part(rcfg, rcfg.gripper_actuator)),
                                      "gripper_actuator"),
            ee_body=self._id(mujoco.mjtObj.mjOBJ_BODY, name(part(rcfg, rcfg.ee_body)), "ee_body"),
            ee_site=self._id(mujoco.mjtObj.mjOBJ_SITE, name(EE_SITE), "ee_offset"),
            left_pads=self._pads(spec, rcfg.finger_pads[0], prefix),
            right_pads=self._pads(spec, rcfg.finger_pads[1], prefix),
        )
        key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, name(rcfg.home_key))
        if key < 0:
            raise RobotConfigError(f"robot {rcfg.name}: home_key {rcfg.home_key!r} not found")
        self.home_key = key
        # IK runs on the robot alone (same base pose as in the scene: the world origin), so the
        # scene's free objects never enter the QP
        ik_spec = load_robot_spec(rcfg)
        if table_clearance > 0 or skill_table_clearance > 0:
            add_table_plane(ik_spec)
        self.ik_model = ik_spec.compile()
        ik_key = mujoco.mj_name2id(self.ik_model, mujoco.mjtObj.mjOBJ_KEY, rcfg.home_key)
        self._q_home = self.ik_model.key_qpos[ik_key].copy()
        self._ik_arm = np.array([self.ik_model.jnt_qposadr[mujoco.mj_name2id(self.ik_model, mujoco.mjtObj.mjOBJ_JOINT, j)]
                                 for j in rcfg.arm_joints])
        self.configuration = mink.Configuration(self.ik_model)
        self.ee_task = mink.FrameTask(EE_SITE, "site", position_cost=1.0, orientation_cost=0.5, lm_damping=1e-3)
        self.posture_task = mink.PostureTask(self.ik_model, cost=POSTURE_COST)
        self.limits = [mink.ConfigurationLimit(self.ik_model),
                       mink.VelocityLimit(self.ik_model, {j: rcfg.max_joint_velocity for j in rcfg.arm_joints})]
        self._joint_range = self.limits[:1]  # solves on the robot alone that no decision period bounds
        # a skill's IK keeps the arm nearer the table than the runtime's moves: at 2 cm the
        # Panda's side pickUps of cubes stalled (100 -> 84 %, docs/results.md)
        hand = subtree(self.ik_model, hand_root(self.ik_model, rcfg))
        self.move_limits, self.skill_limits = (
            (table_limit(self.ik_model, hand, ik_key, c),) if c > 0 else () for c in (table_clearance, skill_table_clearance))
        self.q_target = None  # arm joint targets
        # velocity feed-forward (``velocity_feedforward``, ``step``): a position servo, force =
        # kp (ctrl - q) - kd qdot (+ joint damping), trails a target moving at v by
        # (kd + damping) / kp x v (the Panda's 0.1 s: 8 mm at the skills' 0.1 m/s, where the
        # training gripper trails 1.9 mm); the setpoint leads by that time x the target's
        # velocity, a PD with velocity reference. From the model's gains, nothing tuned.
        acts = self.ids.arm_actuators
        kp = model.actuator_gainprm[acts, 0]
        self._servo_lead = (-model.actuator_biasprm[acts, 2] + model.dof_damping[self.ids.arm_dofs]) / kp
        self._ctrl_range = np.where(model.actuator_ctrllimited[acts][:, None] > 0, model.actuator_ctrlrange[acts],
                                    [-np.inf, np.inf])
        self.velocity_feedforward = False
        self._q_from = None  # the servo targets before the last IK solve
        # the gripper's command moves at most this far a physics step (``gripper_stroke_time``)
        stroke = rcfg.gripper_stroke_time
        self._grip_goal = None
        self._pad_arrays = (np.array(sorted(self.ids.left_pads)), np.array(sorted(self.ids.right_pads)))
        self._grip_rate = (abs(rcfg.gripper_open - rcfg.gripper_closed) * model.opt.timestep / stroke
                           if stroke is not None else None)
        self._R_body_train = body_train_rotation(rcfg)
        self.hand_half_extents, self.tip_reach = hand_extents(rcfg, self.ik_model)
        # what a skill that observes the hand sees (env.observe_hand); None: no such skill runs
        self.hand_body = load_hand_body(rcfg.hand_body, "robot.hand_body") if rcfg.hand_body is not None else None

    def _id(self, kind, name, field, table=None):
        i = mujoco.mj_name2id(self.model, kind, name)
        if i < 0:
            raise RobotConfigError(f"robot {self.cfg.name}: {field} names {name!r}, which the model does not have")
        return int(table[i]) if table is not None else i

    def _pads(self, spec, pad_cfg, prefix) -> frozenset:
        body = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, f"{prefix}{part(self.cfg, pad_cfg.body)}")
        if body < 0:
            raise RobotConfigError(f"robot {self.cfg.name}: finger_pads body {pad_cfg.body!r} not found")
        geoms = frozenset(g for g in range(self.model.ngeom) if self.model.geom_bodyid[g] == body
                          and is_pad(spec.geoms[g], self.cfg, pad_cfg, prefix))
        if not geoms:
            which = pad_cfg.class_prefix if pad_cfg.class_prefix is not None else pad_cfg.geom_prefix
            raise RobotConfigError(f"robot {self.cfg.name}: finger_pads: no geom {which}* in {pad_cfg.body}")
        return geoms


    # ---- state -----------------------------------------------------------------------
    def reset_home(self) -> None:
        """Arm and gripper at the home keyframe (the rest of the scene keeps its state)."""
        key_q = self.model.key_qpos[self.home_key]
        self.data.qpos[self.ids.arm_qpos] = key_q[self.ids.arm_qpos]
        self.data.qvel[self.ids.arm_dofs] = 0.0
        self.data.ctrl[self.ids.arm_actuators] = key_q[self.ids.arm_qpos]
        self._grip_goal = None
        self.command_gripper(False)
        self.data.ctrl[self.ids.gripper_actuator] = self._grip_goal  # home: open already
        mujoco.mj_forward(self.model, self.data)
        self.q_target = self.data.qpos[self.ids.arm_qpos].copy()
        self._q_from = None

    def ee_point(self) -> np.ndarray:
        """Midpoint between the finger pads (the policy's end-effector point)."""
        x = self.data.geom_xpos
        left = np.mean([x[g] for g in self.ids.left_pads], axis=0)
        right = np.mean([x[g] for g in self.ids.right_pads], axis=0)
        return 0.5 * (left + right)

    def site_pose(self) -> tuple[np.ndarray, np.ndarray]:
        pos = self.data.site_xpos[self.ids.ee_site].copy()
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, self.data.site_xmat[self.ids.ee_site])
        return pos, quat

    def commanded_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The EE site's position and the training frame's orientation at the arm's joint
        setpoints: where the servos hold the hand, which a skill's target starts from. The pads'
        midpoint is not it: the 2F-85's linkage pads swing 11 mm from the site as they close on
        a bottle, and a target started there jerked the hand that far and threw the bottle out."""
        if self.q_target is None:
            return self.site_pose()[0], self.train_frame_quat()
        self.configuration.update(self._ik_start())
        pose = self.configuration.get_transform_frame_to_world(EE_SITE, "site")
        R = geo.quat_to_mat(pose.rotation().wxyz) @ self._R_body_train
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, R.reshape(-1))
        return np.asarray(pose.translation(), float), quat

    def train_frame_quat(self) -> np.ndarray:
        """Orientation of the training gripper's base frame attached to the live hand."""
        R = self.data.xmat[self.ids.ee_body].reshape(3, 3) @ self._R_body_train
        q = np.empty(4)
        mujoco.mju_mat2Quat(q, R.reshape(-1))
        return q

    def approach_axis(self) -> np.ndarray:
        """Direction the fingers point along (the training frame's -z), as ``Physics.approach_axis``."""
        return -(self.data.xmat[self.ids.ee_body].reshape(3, 3) @ self._R_body_train)[:, 2]

    def approach_axis_of(self, body_quat: np.ndarray) -> np.ndarray:
        """The same for the ee_body orientation ``body_quat``."""
        return -(geo.quat_to_mat(body_quat) @ self._R_body_train)[:, 2]

    def closing_axis_of(self, body_quat: np.ndarray) -> np.ndarray:
        """The direction the fingers close along (the training frame's x) for the ee_body
        orientation ``body_quat``."""
        return (geo.quat_to_mat(body_quat) @ self._R_body_train)[:, 0]

    def body_quat_from_train(self, q_train: np.ndarray) -> np.ndarray:
        """ee_body orientation whose training-frame orientation is ``q_train``."""
        R = geo.quat_to_mat(q_train) @ self._R_body_train.T
        q = np.empty(4)
        mujoco.mju_mat2Quat(q, R.reshape(-1))
        return q

    def hand_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        res = np.zeros(6)
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_BODY, self.ids.ee_body, res, 0)
        return res[3:], res[:3]

    def pad_contacts(self, geom: int) -> tuple[bool, bool]:
        """Whether the left and right pads touch ``geom`` (a set of object geoms)."""
        left = right = False
        for a, b in zip(self.data.contact.geom1.tolist(), self.data.contact.geom2.tolist()):
            other = b if a in geom else (a if b in geom else None)
            if other is None:
                continue
            left = left or other in self.ids.left_pads
            right = right or other in self.ids.right_pads
        return left, right

    # ---- commands --------------------------------------------------------------------
    def gripper_commanded_closed(self) -> bool:
        """Whether the gripper's last command was the closed one."""
        return self._grip_goal == self.cfg.gripper_closed

    def command_gripper(self, close: bool) -> None:
        """Open or close; with ``gripper_stroke_time`` the servo's setpoint then slews there in
        ``step``: Menagerie's servos snap the fingers shut at 0.6-1.7 m/s where the real hands
        top out at 0.1-0.15 m/s, and the slam made the skills let go of what they had just
        grasped (docs/results.md, "How fast the hands close")."""
        goal = float(self.cfg.gripper_closed if close else self.cfg.gripper_open)
        g = self.ids.gripper_actuator
        if self._grip_rate is None:
            self.data.ctrl[g] = goal
        elif goal != self._grip_goal:  # from where the fingers are: a setpoint left past a held
            self.data.ctrl[g] = self._servo_rest_command()  # object would hold it while opening
        self._grip_goal = goal

    def _both_pads_touch(self) -> bool:
        n = self.data.ncon
        touching = np.concatenate([self.data.contact.geom1[:n], self.data.contact.geom2[:n]])
        return bool(np.isin(self._pad_arrays[0], touching).any() and np.isin(self._pad_arrays[1], touching).any())

    def _servo_rest_command(self) -> float:
        """The gripper command at which its position servo pushes no force where its fingers
        are now (gain x ctrl + bias0 + bias1 x length = 0), within the command's range."""
        g, m = self.ids.gripper_actuator, self.model
        ctrl = -(m.actuator_biasprm[g, 0] + m.actuator_biasprm[g, 1] * self.data.actuator_length[g]) / m.actuator_gainprm[g, 0]
        lo, hi = sorted((self.cfg.gripper_open, self.cfg.gripper_closed))
        return float(np.clip(ctrl, lo, hi))

    def gripper_moving(self) -> bool:
        """Whether the gripper's setpoint is still on its way to the last command."""
        return (self._grip_rate is not None and self._grip_goal is not None
                and self.data.ctrl[self.ids.gripper_actuator] != self._grip_goal)

    def _slew_gripper(self) -> None:
        """The setpoint one physics step on; closing, once both pads touch something it goes
        to the closed command, so the hand squeezes with its force at contact as the real
        hands' grasp commands do, not ~0.4 s later as a setpoint slewed on past contact would."""
        g = self.ids.gripper_actuator
        if self._grip_goal == self.cfg.gripper_closed and self._both_pads_touch():
            self.data.ctrl[g] = self._grip_goal
            return
        gap = self._grip_goal - self.data.ctrl[g]
        self.data.ctrl[g] = self._grip_goal if abs(gap) <= self._grip_rate else self.data.ctrl[g] + np.sign(gap) * self._grip_rate

    def _ik_start(self) -> np.ndarray:
        """The IK's joints for its next solve: the last targets (the servos' setpoints)."""
        q = self._q_home.copy()
        q[self._ik_arm] = self.data.qpos[self.ids.arm_qpos] if self.q_target is None else self.q_target
        return q

    def ik_joints(self) -> np.ndarray:
        """The arm joints the IK's next solve starts from."""
        return self._ik_start()[self._ik_arm].copy()

    def solve_ik(self, pos: np.ndarray, body_quat: np.ndarray, dt: float, iterations: int = 3,
                 extra_limits=(), posture: np.ndarray | None = None, posture_cost: float = POSTURE_COST) -> float:
        """Move the joint targets toward the EE-site pose (pos, ee_body orientation); returns
        the remaining position error. The site is rigidly offset in the body, so the body
        orientation is also the site's. ``posture``: arm joints the posture task pulls toward
        (default: the home keyframe's), at ``posture_cost``."""
        q = self._ik_start()
        # the iterations share the decision: the velocity limit holds over it
        err = self._iterate(q, pos, body_quat, dt / iterations, iterations, [*self.limits, *extra_limits],
                            posture, posture_cost)
        self._q_from = q[self._ik_arm].copy()
        self.q_target = self.configuration.q[self._ik_arm].copy()
        self.data.ctrl[self.ids.arm_actuators] = self.q_target
        return err

    def predict_line(self, targets, dt: float, postures=None, posture_cost: float = POSTURE_COST,
                     iterations: int = 3, extra_limits=()) -> float:
        """The position error that ``solve_ik`` ends with after one solve per (pos, body_quat)
        of ``targets`` (one per decision; ``postures``: one per decision or None), solved the
        same way on the robot alone: the IK's joints depend only on its own last output, so
        this is what the move would do. Nothing moves."""
        q, err = self._ik_start(), np.inf
        for i, (pos, quat) in enumerate(targets):
            err = self._iterate(q, pos, quat, dt / iterations, iterations, [*self.limits, *extra_limits],
                                None if postures is None else postures[i], posture_cost)
            q = self._q_home.copy()
            q[self._ik_arm] = self.configuration.q[self._ik_arm]
        return err

    def reach_error(self, pos: np.ndarray, body_quat: np.ndarray, iterations: int = 60, start=None) -> float:
        """How near the EE site the IK gets to (pos, ee_body orientation) from the current
        joints (or the arm joints ``start``), solved on the robot alone, with the joint limits,
        without moving anything."""
        q = self._q_home.copy()
        q[self._ik_arm] = self.data.qpos[self.ids.arm_qpos] if start is None else start
        return self._iterate(q, pos, body_quat, 0.1, iterations, self._joint_range)

    def goal_joints(self, pos: np.ndarray, body_quat: np.ndarray, iterations: int = 60) -> list[tuple[np.ndarray, float]]:
        """[(arm joints, position error)] of the IK solved on the robot alone toward the pose,
        from the current joints and from home, nearest first: where a move along a straight
        line stalls (a joint at its limit), joints it could end at."""
        found = []
        for start in (self.data.qpos[self.ids.arm_qpos], self._q_home[self._ik_arm]):
            q = self._q_home.copy()
            q[self._ik_arm] = start
            err = self._iterate(q, pos, body_quat, 0.1, iterations, self._joint_range)
            found.append((self.configuration.q[self._ik_arm].copy(), err))
        return sorted(found, key=lambda f: f[1])

    def _iterate(self, q: np.ndarray, pos, body_quat, h: float, iterations: int, limits, posture=None,
                 posture_cost: float = POSTURE_COST) -> float:
        """Differential IK from ``q`` toward the pose, ``iterations`` steps of ``h`` seconds
        (until within 0.1 mm); leaves the result in ``self.configuration``, returns the
        remaining position error."""
        self.configuration.update(q)
        self.ee_task.set_target(mink.SE3.from_rotation_and_translation(mink.SO3(np.asarray(body_quat, float)),
                                                                       np.asarray(pos, float)))
        target = self._q_home.copy()
        if posture is not None:
            target[self._ik_arm] = posture
        self.posture_task.set_target(target)
        self.posture_task.set_cost(posture_cost)
        err = np.inf
        for _ in range(iterations):
            vel = mink.solve_ik(self.configuration, [self.ee_task, self.posture_task], h, "daqp",
                                damping=1e-3, limits=limits)
            self.configuration.integrate_inplace(vel, h)
            err = float(np.linalg.norm(self.ee_task.compute_error(self.configuration)[:3]))
            if err < 1e-4:
                break
        return err

    def step(self, substeps: int) -> None:
        """Advance the physics one decision. With ``velocity_feedforward`` the servo setpoints
        move from the last targets to the new ones across the decision, each led by its
        servo's lag times the targets' velocity: a setpoint that jumped, led, at the decision
        start swung the hand at 10 m/s^2 and threw a held cylinder out of the 2F-85. With
        ``gripper_stroke_time`` the gripper's setpoint moves toward its command each physics step."""
        lead = self.velocity_feedforward and self._q_from is not None
        slew = self.gripper_moving()
        if not lead and not slew:
            mujoco.mj_step(self.model, self.data, substeps)
            return
        if lead:
            q0, q1 = self._q_from, self.q_target
            ahead = self._servo_lead * (q1 - q0) / (substeps * self.model.opt.timestep)
            lo, hi = self._ctrl_range.T
        for i in range(substeps):
            if lead:
                self.data.ctrl[self.ids.arm_actuators] = np.clip(q0 + (i + 1) / substeps * (q1 - q0) + ahead, lo, hi)
            if slew:
                self._slew_gripper()
            mujoco.mj_step(self.model, self.data)
        if lead:
            self._q_from = q1.copy()


def subtree(model: mujoco.MjModel, body: int) -> set[int]:
    """``body`` and every body below it."""
    found = {body}
    for b in range(body + 1, model.nbody):  # MuJoCo numbers a parent before its children
        if model.body_parentid[b] in found:
            found.add(b)
    return found


def hand_root(model: mujoco.MjModel, rcfg) -> int:
    """The hand's top body: the gripper model's root where one is attached, else ee_body."""
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, part(rcfg, rcfg.ee_body))
    if rcfg.gripper_model is not None:
        while model.body(int(model.body_parentid[body])).name.startswith(rcfg.mount.prefix):
            body = int(model.body_parentid[body])
    return body


def hand_extents(rcfg, model=None) -> tuple[tuple[float, float], float]:
    """Half size of the open hand seen along its approach axis (along the closing axis,
    across it), and how far its fingertips reach beyond the EE site along that axis; over
    the collision geoms of ee_body and its children at the home key."""
    m = load_robot_spec(rcfg).compile() if model is None else model
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, rcfg.home_key))
    mujoco.mj_forward(m, d)
    hand = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, part(rcfg, rcfg.ee_body))
    bodies = subtree(m, hand)
    R = d.xmat[hand].reshape(3, 3) @ body_train_rotation(rcfg)  # columns: closing, across, -approach
    pts = []
    for g in range(m.ngeom):
        if m.geom_bodyid[g] not in bodies or (m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0):
            continue
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:
            i = m.geom_dataid[g]
            local = m.mesh_vert[m.mesh_vertadr[i]:m.mesh_vertadr[i] + m.mesh_vertnum[i]]
        else:  # a primitive: the cube around its bounding sphere
            rb = m.geom_rbound[g]
            local = np.array(np.meshgrid([-rb, rb], [-rb, rb], [-rb, rb])).reshape(3, -1).T
        pts.append((d.geom_xpos[g] + local @ d.geom_xmat[g].reshape(3, 3).T - d.xpos[hand]) @ R)
    if not pts:
        raise RobotConfigError(f"robot {rcfg.name}: ee_body {rcfg.ee_body!r} has no collision geoms")
    pts = np.concatenate(pts)
    ext = np.abs(pts).max(axis=0)
    site = (d.site_xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, EE_SITE)] - d.xpos[hand]) @ R
    return (float(ext[0]), float(ext[1])), float(site[2] - pts[:, 2].min())


def body_train_rotation(rcfg) -> np.ndarray:
    """The training gripper's base axes in ee_body coordinates: x = closing, z = -approach."""
    approach, closing = np.asarray(rcfg.approach_axis, float), np.asarray(rcfg.closing_axis, float)
    z = -approach / np.linalg.norm(approach)
    x = closing / np.linalg.norm(closing)
    return np.stack([x, np.cross(z, x), z], axis=1)
