"""A floating parallel-jaw gripper modelled on the Robotiq Hand-E, built with MjSpec.

Design choice (documented as the issue asks): the gripper base is a free body welded to a
mocap body by a soft ``weld`` equality. Each decision moves the mocap body to the target
end-effector pose (P_target, q_target); the weld's spring-damper then drags the base there,
so the gripper has real inertia and is stopped by contacts. The weld's ``relpose`` puts the
mocap frame on the end-effector point (midpoint between the pads), so the mocap pose *is*
the target end-effector pose. Gravity is compensated on the gripper bodies (``gravcomp``),
as an arm would.

Frames: the base frame sits at the palm's lower face; the fingers extend along local -z
(the approach axis) and close along local x. The identity orientation points down.
Each finger has its own position servo and both always receive the same command, as the
Hand-E's single motor drives both jaws (a joint equality would be too soft: its stiffness
scales with the fingers' small mass). First-order filter dynamics on the servos reproduce
the authors' "closes a fixed fraction of the gap to its target each step".
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

FINGER_TRAVEL = 0.025  # m per finger, Hand-E: 50 mm stroke
PALM_HALF = (0.045, 0.02, 0.04)
PAD_HALF = (0.004, 0.011, 0.02)  # thickness (x), width (y), length (z)
PAD_CENTER_Z = -0.03  # pad centre below the palm face: also the end-effector point
LINK_HALF = (0.006, 0.011, 0.015)
WRIST_INSIDE = (0.005, 0.005)  # radius, half length of a wrist not drawn: inside the palm, it touches nothing
# An inner link behind each pad (the 2F-85's spring links): a plate whose underside starts
# INNER_LINK_OUT outside the pad's face and rises inward at INNER_LINK_SLOPE_DEG from the
# closing axis; sized and placed by the embodiment draw, hidden in the palm until then.
INNER_LINK_OUT = 0.004
INNER_LINK_SLOPE_DEG = 30.0
INNER_LINK_HALF_THICKNESS = 0.002
INNER_LINK_HALF_WIDTH = 0.017  # across the closing axis: the 2F-85's spring link is 34 mm wide
INNER_LINK_HIDDEN = 0.002  # half size of a link not drawn
INNER_LINK_HIDDEN_X = 0.02  # inward of its finger, so that a link not drawn stays inside the palm


@dataclass(frozen=True)
class GripperNames:
    """Names of the MJCF elements the rest of the code looks up; one place only."""

    base: str = "gripper_base"
    palm: str = "palm"
    wrist: str = "wrist"
    inner_links: tuple[str, str] = ("left_inner_link", "right_inner_link")
    coupling: str = "finger_coupling"
    target: str = "gripper_target"
    weld: str = "gripper_weld"
    left_pad: str = "left_pad"
    right_pad: str = "right_pad"
    left_joint: str = "left_finger"
    right_joint: str = "right_finger"
    actuators: tuple[str, str] = ("left_finger_servo", "right_finger_servo")


NAMES = GripperNames()


def add_floating_gripper(
    spec: mujoco.MjSpec,
    *,
    pad_friction: float = 1.0,
    finger_kp: float = 2000.0,
    finger_force: float = 60.0,
    finger_timeconst: float = 0.33,
    weld_solref: tuple[float, float] = (0.02, 1.0),
    wrist: bool = False,
    inner_links: bool = False,
    coupling: bool = False,
) -> None:
    """Add the gripper, its mocap target and its actuator to ``spec``'s world body.
    ``wrist``: also a wrist behind the palm, a cylinder about the approach axis, inside the
    palm until the embodiment draw sizes it (``vdemo/envs/embodiment.py``); ``inner_links``:
    likewise a plate behind each pad that reaches in over the object (``INNER_LINK_*``);
    ``coupling``: a joint equality that holds both fingers at one opening, as the arms' hands'
    single drive and linkage do, off until the draw turns it on."""
    world = spec.worldbody
    target = world.add_body(name=NAMES.target, mocap=True, pos=[0, 0, 0.3])
    target.add_site(name="target_site", size=[0.004] * 3, rgba=[0, 1, 0, 0.4], group=2)

    base = world.add_body(name=NAMES.base, pos=[0, 0, 0.3 - PAD_CENTER_Z], gravcomp=1)
    base.add_freejoint(name="gripper_free")
    base.add_geom(
        name=NAMES.palm, type=mujoco.mjtGeom.mjGEOM_BOX, size=PALM_HALF,
        pos=[0, 0, PALM_HALF[2]], mass=1.0, rgba=[0.25, 0.25, 0.3, 1],
    )
    base.add_site(name="ee_site", pos=[0, 0, PAD_CENTER_Z], size=[0.003] * 3, group=2)
    if wrist:  # inside the palm until drawn: MuJoCo's collision flags are fixed at compile time
        base.add_geom(name=NAMES.wrist, type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[*WRIST_INSIDE, 0],
                      pos=[0, 0, PALM_HALF[2]], mass=1e-4, rgba=[0.35, 0.35, 0.4, 0])

    for side, sign in (("left", -1.0), ("right", 1.0)):
        finger = base.add_body(name=f"{side}_finger_body", gravcomp=1)
        finger.add_joint(
            name=f"{side}_finger", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[sign, 0, 0],
            range=[0.0, FINGER_TRAVEL], damping=20.0,
            armature=0.1,  # reflected drive inertia; 0.01 lets a held object rattle at dt 5 ms
        )
        finger.add_geom(
            name=f"{side}_link", type=mujoco.mjtGeom.mjGEOM_BOX, size=LINK_HALF,
            pos=[sign * (2 * PAD_HALF[0] + LINK_HALF[0]), 0, -LINK_HALF[2]],
            mass=0.05, rgba=[0.2, 0.2, 0.2, 1],
        )
        finger.add_geom(
            name=f"{side}_pad", type=mujoco.mjtGeom.mjGEOM_BOX, size=PAD_HALF,
            pos=[sign * PAD_HALF[0], 0, PAD_CENTER_Z], mass=0.02,
            friction=[pad_friction, 0.02, 0.001], condim=4, rgba=[0.1, 0.1, 0.1, 1],
        )
        if inner_links:
            finger.add_geom(name=f"{side}_inner_link", type=mujoco.mjtGeom.mjGEOM_BOX, size=[INNER_LINK_HIDDEN] * 3,
                            pos=[-sign * INNER_LINK_HIDDEN_X, 0, PALM_HALF[2]], mass=1e-4, rgba=[0.2, 0.2, 0.2, 0])

    spec.add_exclude(bodyname1="left_finger_body", bodyname2="right_finger_body")
    if coupling:  # as Menagerie couples the Panda's fingers and the 2F-85's drivers
        spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name=NAMES.coupling, name1=NAMES.left_joint,
                          name2=NAMES.right_joint, data=[0, 1, 0, 0, 0] + [0] * (mujoco.mjNEQDATA - 5),
                          solref=[0.005, 1.0], solimp=[0.95, 0.99, 0.001, 0.5, 2.0], active=False)
    # weld: body1 = mocap target, body2 = base; relpose places the base above the EE point
    weld_data = np.zeros(mujoco.mjNEQDATA)
    weld_data[3:6] = [0, 0, -PAD_CENTER_Z]
    weld_data[6] = 1.0
    weld_data[10] = 1.0  # torquescale
    spec.add_equality(
        type=mujoco.mjtEq.mjEQ_WELD, name=NAMES.weld, name1=NAMES.target,
        name2=NAMES.base, objtype=mujoco.mjtObj.mjOBJ_BODY, data=weld_data,
        solref=list(weld_solref),
    )
    for joint in (NAMES.left_joint, NAMES.right_joint):
        act = spec.add_actuator(name=f"{joint}_servo", target=joint,
                                trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.dyntype = mujoco.mjtDyn.mjDYN_FILTEREXACT
        act.dynprm[0] = finger_timeconst
        act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        act.gainprm[0] = finger_kp
        act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        act.biasprm[:3] = [0, -finger_kp, -2.0 * np.sqrt(finger_kp * 0.07)]
        act.ctrlrange = [0.0, FINGER_TRAVEL]
        act.ctrllimited = True
        act.forcerange = [-finger_force, finger_force]
        act.forcelimited = True
