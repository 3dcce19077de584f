"""Deployment scene with MjSpec: the arm on a table, objects, an open box (paper §5).

Frames: the robot base is the world origin and the table top the plane z = 0. The authors'
object ranges (docs/paper.md: x 0.125-0.351 m, y -0.2-0.2 m "in the robot frame") are measured
from a workspace origin ``workspace_x`` in front of the base: their robot frame is not the
Panda base, and 0.125 m from its own base the hand cannot reach the table.
"""

from __future__ import annotations

import mujoco

from vdemo.deploy.arm import ROBOT_PREFIX, load_robot_spec
from vdemo.deploy.objects import add_object
from vdemo.object_config import ObjectSpec
from vdemo.planning.abstraction import BOX_INNER, BOX_WALL

TABLE, BOX = "table", "box"


def build_tabletop(rcfg, objects: list[tuple[str, ObjectSpec, tuple[float, float]]], box_xy,
                   *, friction: float = 0.6, timestep: float = 0.002) -> mujoco.MjSpec:
    spec = mujoco.MjSpec()
    spec.modelname = "vdemo_tabletop"
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 640, 480
    w = spec.worldbody
    w.add_light(pos=[0.5, 0, 1.5], dir=[0, 0, -1], diffuse=[0.8, 0.8, 0.8])
    w.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3, 3, 0.1], pos=[0, 0, -0.75],
               rgba=[0.3, 0.3, 0.32, 1])
    w.add_geom(name=TABLE, type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.45, 0.45, 0.02], pos=[0.45, 0, -0.02],
               rgba=[0.55, 0.45, 0.35, 1], friction=[friction, 0.005, 0.0001])
    w.add_camera(name="front", pos=[1.5, 0.0, 0.8], xyaxes=[0, 1, 0, -0.45, 0, 0.89])
    bx, by = box_xy
    box = w.add_body(name=BOX, pos=[bx, by, 0])
    t, h = BOX_WALL
    ix, iy = BOX_INNER
    box.add_geom(name="box_floor", type=mujoco.mjtGeom.mjGEOM_BOX, size=[ix + t, iy + t, t], pos=[0, 0, t],
                 rgba=[0.6, 0.5, 0.3, 1])
    for i, (px, py, sx, sy) in enumerate([(ix + t, 0, t, iy + t), (-ix - t, 0, t, iy + t),
                                          (0, iy + t, ix + t, t), (0, -iy - t, ix + t, t)]):
        box.add_geom(name=f"box_wall{i}", type=mujoco.mjtGeom.mjGEOM_BOX, size=[sx, sy, h / 2],
                     pos=[px, py, h / 2], rgba=[0.6, 0.5, 0.3, 1])
    colors = [[0.2, 0.5, 0.9, 1], [0.9, 0.4, 0.2, 1], [0.3, 0.8, 0.4, 1], [0.8, 0.8, 0.2, 1]]
    for i, (name, obj, (x, y)) in enumerate(objects):
        add_object(spec, name, obj, [x, y, obj.half_extents[2] + 1e-3], friction, colors[i % len(colors)])
    robot = load_robot_spec(rcfg)
    frame = w.add_frame(pos=[0, 0, 0])
    spec.attach(robot, frame=frame, prefix=ROBOT_PREFIX)
    return spec


def box_floor_height() -> float:
    return 2 * BOX_WALL[0]


def object_geoms(model: mujoco.MjModel, name: str) -> frozenset:
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    return frozenset(g for g in range(model.ngeom) if model.geom_bodyid[g] == body and model.geom_contype[g] != 0)
