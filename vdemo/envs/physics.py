"""dm_control ``Physics`` for the training world, with named accessors (suite style).

Object resizing: the pitfall list warns that changing a geom's size does not update mass
and inertia. ``set_object`` writes shape, size, mass, principal inertia, bounding radius and
AABB of the cylinder (or box) analytically and recomputes the derived constants with ``mj_setConst``;
``set_revolution`` does the same for a solid of revolution (a deployment object's profile,
``conf/tabletop_objects/``) as a stack of cylinders, one per pair of its rings, with its
centre of mass where the profile's material puts it; tests compare both with freshly
compiled models.
"""

from __future__ import annotations

from itertools import pairwise

import mujoco
import numpy as np
from dm_control.mujoco import Physics

from vdemo import geometry as geo
from vdemo.envs.scene import OBJECT, OBJECT_GEOM, OBJECT_PIECE, PARKED, RIM, RIM_GEOM, TABLE_GEOM, ZONE
from vdemo.object_config import piece_volumes
from vdemo.robots.floating_gripper import NAMES, PAD_CENTER_Z


class TrainingPhysics(Physics):
    def _ids(self):
        # cached lookups; MjModel ids never change for a compiled model
        if not hasattr(self, "_id_cache"):
            m = self.model.ptr
            body = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n)
            geom = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n)
            jnt = lambda n: m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)]
            gripper_body = body(NAMES.base)
            gripper_geoms = {
                g for g in range(m.ngeom)
                if m.geom_bodyid[g] == gripper_body or m.body_parentid[m.geom_bodyid[g]] == gripper_body
            }
            pieces = [geom(OBJECT_GEOM)]
            while geom(f"{OBJECT_PIECE}{len(pieces)}") >= 0:
                pieces.append(geom(f"{OBJECT_PIECE}{len(pieces)}"))
            self._id_cache = dict(
                obj_body=body(OBJECT), obj_geom=pieces[0], obj_pieces=tuple(pieces), obj_geom_set=frozenset(pieces),
                table=geom(TABLE_GEOM),
                base=gripper_body, weld=mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, NAMES.weld),
                target_mocap=m.body_mocapid[body(NAMES.target)],
                zone_mocap=m.body_mocapid[body(ZONE)],
                left_pad=geom(NAMES.left_pad), right_pad=geom(NAMES.right_pad), palm=geom(NAMES.palm),
                wrist=geom(NAMES.wrist), rim=geom(RIM_GEOM),  # -1: this world has none
                inner_links=tuple(geom(n) for n in NAMES.inner_links),  # (-1, -1): none
                coupling=mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, NAMES.coupling),
                rim_mocap=m.body_mocapid[body(RIM)] if body(RIM) >= 0 else -1,
                gripper_geom_set=frozenset(gripper_geoms),
                base_qpos=jnt("gripper_free"), obj_qpos=jnt("object_free"),
                fingers_qpos=(jnt(NAMES.left_joint), jnt(NAMES.right_joint)),
                finger_joints=tuple(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)
                                    for n in (NAMES.left_joint, NAMES.right_joint)),
                actuators=tuple(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in NAMES.actuators),
            )
        return self._id_cache

    # ---- object -------------------------------------------------------------------
    def set_object(self, radius: float, height: float, mass: float, box: bool = False) -> None:
        """A cylinder of ``radius``, or with ``box`` a box of square section with half edge ``radius``."""
        m, ids = self.model.ptr, self._ids()
        g, b = ids["obj_geom"], ids["obj_body"]
        if box:
            m.geom_type[g] = mujoco.mjtGeom.mjGEOM_BOX
            m.geom_size[g] = [radius, radius, height / 2]
            m.geom_rbound[g] = np.sqrt(2 * radius**2 + (height / 2) ** 2)
            ixx, izz = mass * (4 * radius**2 + height**2) / 12.0, mass * 8 * radius**2 / 12.0
        else:
            m.geom_type[g] = mujoco.mjtGeom.mjGEOM_CYLINDER
            m.geom_size[g] = [radius, height / 2, 0.0]
            m.geom_rbound[g] = np.hypot(radius, height / 2)
            ixx, izz = mass * (3 * radius**2 + height**2) / 12.0, mass * radius**2 / 2.0
        m.geom_pos[g] = 0.0
        m.geom_aabb[g] = [0, 0, 0, radius, radius, height / 2]
        self._use_pieces(1)
        m.body_mass[b] = mass
        m.body_inertia[b] = [ixx, ixx, izz]
        m.body_ipos[b] = 0.0
        mujoco.mj_setConst(m, self.data.ptr)
        self._set_shape("box" if box else "cylinder", radius, height)

    def set_revolution(self, profile, mass: float, shell_from: float | None = None) -> None:
        """A solid of revolution: ``profile`` (z from the base, radius) pairs, a cylinder of
        the mean radius between each two (the deployed object's convex pieces, ``deploy.objects``,
        are the frustums themselves); mass shared by the pieces' material volumes
        (``piece_volumes``: above ``shell_from`` a thin wall), so the centre of mass sits where
        the deployed object's does. The body frame stays at the bounding box's centre."""
        m, ids = self.model.ptr, self._ids()
        pieces, b = ids["obj_pieces"], ids["obj_body"]
        if len(profile) - 1 > len(pieces):
            raise ValueError(f"a profile of {len(profile) - 1} pieces; this world's object has {len(pieces)} "
                             "(env.world.tabletop_objects sets them when the world is built)")
        height = profile[-1][0]
        masses = mass * np.asarray(piece_volumes(profile, shell_from)) / sum(piece_volumes(profile, shell_from))
        rows = [((z0 + z1) / 2 - height / 2, (r0 + r1) / 2, (z1 - z0) / 2, shell_from is not None and z0 >= shell_from - 1e-9)
                for (z0, r0), (z1, r1) in pairwise(profile)]
        com = float(np.dot(masses, [z for z, *_ in rows])) / mass
        ixx = izz = 0.0
        for g, mi, (z, r, half, shell) in zip(pieces, masses, rows):
            m.geom_type[g] = mujoco.mjtGeom.mjGEOM_CYLINDER
            m.geom_size[g] = [r, half, 0.0]
            m.geom_pos[g] = [0.0, 0.0, z]
            m.geom_rbound[g] = np.hypot(r, half)
            m.geom_aabb[g] = [0, 0, 0, r, r, half]
            if shell:  # a thin wall: its mass on the radius
                ixx += mi * (r**2 / 2 + (2 * half) ** 2 / 12 + (z - com) ** 2)
                izz += mi * r**2
            else:
                ixx += mi * ((3 * r**2 + (2 * half) ** 2) / 12 + (z - com) ** 2)
                izz += mi * r**2 / 2
        self._use_pieces(len(rows))
        m.body_mass[b] = mass
        m.body_inertia[b] = [ixx, ixx, izz]
        m.body_ipos[b] = [0.0, 0.0, com]
        mujoco.mj_setConst(m, self.data.ptr)
        self._set_shape("revolution", max(r for _, r in profile), height)

    def _use_pieces(self, n: int) -> None:
        """The object's first ``n`` geoms collide and show; the others are off."""
        m, pieces = self.model.ptr, self._ids()["obj_pieces"]
        for i, g in enumerate(pieces):
            on = i < n
            m.geom_contype[g] = m.geom_conaffinity[g] = 1 if on else 0
            m.geom_rgba[g, 3] = 1.0 if on else 0.0

    def _set_shape(self, kind: str, radius: float, height: float) -> None:
        self._shape = (kind, radius, height, geo.CORNER_SIGNS * np.array([radius, radius, height / 2]))

    def _object_shape(self) -> tuple:
        """(kind, radius or half edge, height, corner offsets (8, 3) in the body frame): set
        by ``set_object`` / ``set_revolution``, or read once from a freshly compiled model;
        the corners are needed every decision."""
        if getattr(self, "_shape", None) is None:
            g = self._ids()["obj_geom"]
            size = self.model.ptr.geom_size[g]
            box = bool(self.model.ptr.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX)
            self._set_shape("box" if box else "cylinder", float(size[0]), float(2 * (size[2] if box else size[1])))
        return self._shape

    def object_kind(self) -> str:
        """cylinder, box or revolution."""
        return self._object_shape()[0]

    def object_is_box(self) -> bool:
        return self._object_shape()[0] == "box"

    def object_size(self) -> tuple[float, float]:
        """(radius or half edge, height); a solid of revolution's largest radius."""
        return self._object_shape()[1:3]

    def object_half_extents(self) -> np.ndarray:
        r, h = self.object_size()
        return np.array([r, r, h / 2])

    def object_pose(self) -> tuple[np.ndarray, np.ndarray]:
        b = self._ids()["obj_body"]
        return self.data.ptr.xpos[b].copy(), self.data.ptr.xquat[b].copy()

    def object_corners(self) -> np.ndarray:
        b = self._ids()["obj_body"]
        rot = self.data.ptr.xmat[b].reshape(3, 3)
        return self.data.ptr.xpos[b] + self._object_shape()[3] @ rot.T

    def object_axis(self) -> np.ndarray:
        return self.data.ptr.xmat[self._ids()["obj_body"]].reshape(3, 3)[:, 2].copy()

    def set_object_pose(self, pos, quat) -> None:
        a = self._ids()["obj_qpos"]
        self.data.ptr.qpos[a:a + 3] = pos
        self.data.ptr.qpos[a + 3:a + 7] = quat

    def body_velocity(self, body: int) -> tuple[np.ndarray, np.ndarray]:
        """(linear, angular) velocity in world axes at the body frame origin."""
        res = np.zeros(6)
        mujoco.mj_objectVelocity(self.model.ptr, self.data.ptr, mujoco.mjtObj.mjOBJ_BODY, body, res, 0)
        return res[3:], res[:3]

    def object_velocity(self):
        return self.body_velocity(self._ids()["obj_body"])

    # ---- gripper ------------------------------------------------------------------
    def ee_pos(self) -> np.ndarray:
        """End-effector point: midpoint between the two finger pads."""
        ids, d = self._ids(), self.data.ptr
        return 0.5 * (d.geom_xpos[ids["left_pad"]] + d.geom_xpos[ids["right_pad"]])

    def gripper_quat(self) -> np.ndarray:
        return self.data.ptr.xquat[self._ids()["base"]].copy()

    def gripper_velocity(self):
        return self.body_velocity(self._ids()["base"])

    def approach_axis(self) -> np.ndarray:
        """Direction the fingers point along (local -z of the gripper base)."""
        return -self.data.ptr.xmat[self._ids()["base"]].reshape(3, 3)[:, 2]

    def finger_opening(self) -> float:
        left, right = self._ids()["fingers_qpos"]
        return float(0.5 * (self.data.ptr.qpos[left] + self.data.ptr.qpos[right]))

    def set_gripper_pose(self, ee_pos, quat, opening: float) -> None:
        """Teleport base, fingers, mocap target and servo state to a consistent pose."""
        ids, d = self._ids(), self.data.ptr
        quat = np.asarray(quat, np.float64)
        base_pos = np.asarray(ee_pos) - geo.quat_to_mat(quat) @ np.array([0, 0, PAD_CENTER_Z])
        a = ids["base_qpos"]
        d.qpos[a:a + 3] = base_pos
        d.qpos[a + 3:a + 7] = quat
        for q in ids["fingers_qpos"]:
            d.qpos[q] = opening
        for act in ids["actuators"]:
            d.act[act] = opening
            d.ctrl[act] = opening
        self.set_target(ee_pos, quat)

    def set_target(self, ee_pos, quat) -> None:
        m = self._ids()["target_mocap"]
        self.data.ptr.mocap_pos[m] = ee_pos
        self.data.ptr.mocap_quat[m] = quat

    def finger_travel(self) -> float:
        """How far each finger opens: the servo's range (the embodiment draw sets it)."""
        return float(self.model.ptr.actuator_ctrlrange[self._ids()["actuators"][0], 1])

    def command_gripper(self, close: bool) -> None:
        travel = self.finger_travel()
        for act in self._ids()["actuators"]:
            self.data.ptr.ctrl[act] = 0.0 if close else travel

    def is_closing(self) -> bool:
        return bool(self.data.ptr.ctrl[self._ids()["actuators"][0]] < 0.5 * self.finger_travel())

    # ---- contacts -----------------------------------------------------------------
    def contact_summary(self) -> dict:
        """Pad-object normal forces and gripper/object contacts with the table. Runs every
        decision over a handful of contacts: a plain loop on Python ints is fastest."""
        ids, m, d = self._ids(), self.model.ptr, self.data.ptr
        left = right = 0.0
        gripper_table = object_table = False
        obj, table, rim, grip = ids["obj_geom_set"], ids["table"], ids["rim"], ids["gripper_geom_set"]
        lpad, rpad = ids["left_pad"], ids["right_pad"]
        force = None
        for i, (a, b) in enumerate(zip(d.contact.geom1.tolist(), d.contact.geom2.tolist())):
            if a == table or b == table:
                other = b if a == table else a
                gripper_table = gripper_table or other in grip
                object_table = object_table or other in obj
            elif a == rim or b == rim:  # the hand on the rim is a collision, as on the table
                gripper_table = gripper_table or (b if a == rim else a) in grip
            elif a in obj or b in obj:
                other = b if a in obj else a
                if other == lpad or other == rpad:
                    if force is None:
                        force = np.zeros(6)
                    mujoco.mj_contactForce(m, d, i, force)
                    if other == lpad:
                        left += abs(force[0])
                    else:
                        right += abs(force[0])
        return dict(left_force=left, right_force=right,
                    gripper_table=gripper_table, object_table=object_table)

    def grasp_signal(self, summary: dict, force_threshold: float) -> bool:
        """G: closing, both pads touch the object, summed normal force over threshold."""
        both = summary["left_force"] > 0.0 and summary["right_force"] > 0.0
        total = summary["left_force"] + summary["right_force"]
        return self.is_closing() and both and total > force_threshold

    # ---- rim and place zone -------------------------------------------------------
    def set_rim(self, xy=None, yaw: float = 0.0, height: float = 0.0) -> None:
        """The rim standing on the table at ``xy``, its length across ``yaw``; None: parked
        under the table. Only in a world built with one (``env.world.rim_fraction``)."""
        m, d, ids = self.model.ptr, self.data.ptr, self._ids()
        if xy is None:
            d.mocap_pos[ids["rim_mocap"]] = PARKED
            return
        g = ids["rim"]
        m.geom_size[g, 2] = height / 2
        m.geom_pos[g, 2] = height / 2
        m.geom_rbound[g] = np.linalg.norm(m.geom_size[g])
        m.geom_aabb[g, 3:] = m.geom_size[g]
        d.mocap_pos[ids["rim_mocap"]] = [xy[0], xy[1], 0.0]
        d.mocap_quat[ids["rim_mocap"]] = geo.axis_angle_quat([0, 0, 1], yaw)

    def set_zone(self, pos) -> None:
        self.data.ptr.mocap_pos[self._ids()["zone_mocap"]] = pos

    def zone_pos(self) -> np.ndarray:
        return self.data.ptr.mocap_pos[self._ids()["zone_mocap"]].copy()
