"""Deployment objects built with MjSpec from their configs (``conf/tabletop_objects/``, schema
``vdemo/object_config.py``): cylinders, boxes and solids of revolution (the wine glass, the
water bottle).

Glass and bottle are meshes of revolution: a profile r(z) turned about the z axis. The
visual mesh is the whole surface; collision is a compound of convex pieces, one frustum
per pair of consecutive profile rings (a frustum is convex, so MuJoCo's convex hull of each
piece is exact), i.e. a convex decomposition by slicing. Every object reports the half
extents of its bounding box about its body frame (origin at the base centre + half height),
which is all the policies observe of it.
"""

from __future__ import annotations

from itertools import pairwise

import mujoco
import numpy as np

from vdemo.object_config import ObjectSpec, piece_volumes

SEGMENTS = 24


def _ring(z: float, r: float) -> np.ndarray:
    a = np.linspace(0, 2 * np.pi, SEGMENTS, endpoint=False)
    return np.stack([r * np.cos(a), r * np.sin(a), np.full(SEGMENTS, z)], axis=1)


def revolution_mesh(profile) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of the closed surface of revolution of ``profile``."""
    rings = [_ring(z, r) for z, r in profile]
    verts = np.concatenate(rings + [np.array([[0, 0, profile[0][0]], [0, 0, profile[-1][0]]])])
    faces = []
    for i in range(len(rings) - 1):
        for j in range(SEGMENTS):
            a, b = i * SEGMENTS + j, i * SEGMENTS + (j + 1) % SEGMENTS
            faces += [[a, b, b + SEGMENTS], [a, b + SEGMENTS, a + SEGMENTS]]
    bottom, top = len(verts) - 2, len(verts) - 1
    last = (len(rings) - 1) * SEGMENTS
    for j in range(SEGMENTS):
        faces.append([bottom, (j + 1) % SEGMENTS, j])
        faces.append([top, last + j, last + (j + 1) % SEGMENTS])
    return verts, np.array(faces)


def add_object(spec: mujoco.MjSpec, name: str, obj: ObjectSpec, pos, friction: float, rgba) -> None:
    """A free body whose frame is at the bounding-box centre. Its geoms use soft-finger
    contacts (condim 4: torsional friction) so that a two-pad side grasp resists the object
    pivoting about the axis between the pads, as real finger pads do; with MuJoCo's default
    condim 3 a glass held off its centre of mass spins out of the grasp."""
    body = spec.worldbody.add_body(name=name, pos=list(pos))
    body.add_freejoint(name=f"{name}_free")
    hx, hy, hz = obj.half_extents
    fr = [friction, 0.005, 0.0001]
    if obj.shape == "cylinder":
        body.add_geom(name=f"{name}_geom", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[hx, hz, 0],
                      mass=obj.mass, friction=fr, condim=4, rgba=rgba)
        return
    if obj.shape == "box":
        body.add_geom(name=f"{name}_geom", type=mujoco.mjtGeom.mjGEOM_BOX, size=[hx, hy, hz],
                      mass=obj.mass, friction=fr, condim=4, rgba=rgba)
        return
    prof = [(z - hz, r) for z, r in obj.profile]  # body frame at the box centre
    verts, faces = revolution_mesh(prof)
    spec.add_mesh(name=f"{name}_visual", uservert=verts.reshape(-1).tolist(), userface=faces.reshape(-1).tolist())
    body.add_geom(name=f"{name}_visual", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"{name}_visual",
                  contype=0, conaffinity=0, group=1, rgba=rgba, mass=0)
    volumes = piece_volumes(obj.profile, obj.shell_from)
    for i, ((z0, r0), (z1, r1)) in enumerate(pairwise(prof)):
        piece = np.concatenate([_ring(z0, r0), _ring(z1, r1)])
        spec.add_mesh(name=f"{name}_piece{i}", uservert=piece.reshape(-1).tolist())
        body.add_geom(name=f"{name}_piece{i}", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"{name}_piece{i}",
                      mass=obj.mass * volumes[i] / sum(volumes), friction=fr, condim=4, rgba=[*rgba[:3], 0.0], group=3)
