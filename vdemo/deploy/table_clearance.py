"""The runtime's moves keep the arm's links above the table top (mink's ``CollisionAvoidanceLimit``).

The IK solves on the robot alone, so nothing told it where the table is: carrying a side-held
bottle from the far corner to the box, the Gen3's IK took its elbow (``half_arm_2_link``)
down through the table, the servos pressed it there at their force limits and the hand
stopped 31 mm short ("target not reached (IK)", clear-and-place seed 3, episode 7). Here
the IK model gets the table top as the plane z = 0 of the robot's base frame (the scene's
table top, ``deploy.tabletop``) and every collision geom of the arm that is clear of the
plane at the home keyframe keeps ``clearance`` from it. The hand (``deploy.arm.hand_root`` and
what hangs from it) is left out. A skill's own IK keeps a smaller clearance
(``Robot.skill_limits``, 5 mm, against the moves' ``Robot.move_limits``, 2 cm): at 2 cm the
Panda's side pickUps of cubes stalled, 100 -> 84 %; with none, the Panda + 2F-85's place took
link5 onto the table (pick-and-place deploy seed 4, side cube).
"""

from __future__ import annotations

import mink
import mujoco
import numpy as np

IK_TABLE = "vdemo_ik_table"
ALL_GROUPS = 0x7FFFFFFF  # contype / conaffinity: the plane pairs with every geom, whatever its bits


def add_table_plane(spec: mujoco.MjSpec) -> None:
    """The table top, z = 0 in the robot's frame, as a plane of the IK's model (it never steps)."""
    spec.worldbody.add_geom(name=IK_TABLE, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1],
                            contype=ALL_GROUPS, conaffinity=ALL_GROUPS, group=5)


def arm_geoms_clear_of_table(model: mujoco.MjModel, hand: set[int], home_key: int, clearance: float) -> list[int]:
    """Collision geoms of the arm's moving links (not of the ``hand`` bodies) farther than
    ``clearance`` from the table plane at the home keyframe: those that start clear must stay so."""
    plane = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, IK_TABLE)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, home_key)
    mujoco.mj_kinematics(model, data)
    fromto, found = np.zeros(6), []
    for g in range(model.ngeom):
        body = model.geom_bodyid[g]
        if (g == plane or body in hand or model.body_weldid[body] == 0
                or (model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0)):
            continue
        if mujoco.mj_geomDistance(model, data, g, plane, 1.0, fromto) > clearance:
            found.append(g)
    return found


def table_limit(model: mujoco.MjModel, hand: set[int], home_key: int, clearance: float) -> mink.CollisionAvoidanceLimit:
    """The limit for the IK model (built with ``add_table_plane``): active within twice the clearance."""
    geoms = arm_geoms_clear_of_table(model, hand, home_key, clearance)
    plane = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, IK_TABLE)
    return mink.CollisionAvoidanceLimit(model, [(geoms, [plane])], minimum_distance_from_collisions=clearance,
                                        collision_detection_distance=2 * clearance)
