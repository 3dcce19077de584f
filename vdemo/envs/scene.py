"""MjSpec builder for the training world: a table, one object, the floating gripper.

The table top is the plane z = 0 and the origin is the centre of the object area, so every
position the policy observes is expressed in that table frame. The place target zone is a
mocap body with a visual-only geom (it is not a physical obstacle).
"""

from __future__ import annotations

import mujoco

from vdemo.robots.floating_gripper import add_floating_gripper

OBJECT = "object"
OBJECT_GEOM = "object_geom"
OBJECT_PIECE = "object_piece"  # + 1, 2, ...: the further pieces of a stacked object (``pieces``)
TABLE_GEOM = "table"
ZONE = "target_zone"
RIM, RIM_GEOM = "rim", "rim_geom"
RIM_HALF_LENGTH = 0.15  # m along the table: wider than any hand's approach
RIM_HALF_THICKNESS = 0.005
PARKED = (0.0, 0.0, -1.0)  # under the table: out of every episode that has no rim
CAMERA = "front"


def build_training_scene(
    *,
    timestep: float,
    object_radius: float,
    object_height: float,
    object_mass: float,
    object_friction: float,
    zone_radius: float,
    pad_friction: float,
    finger_kp: float,
    finger_force: float,
    finger_timeconst: float,
    impratio: float,
    rim: bool = False,
    wrist: bool = False,
    inner_links: bool = False,
    coupling: bool = False,
    pieces: int = 1,
) -> mujoco.MjSpec:
    """``rim``: a low wall (a mocap body) that an episode places beside the object or parks
    under the table; ``wrist``, ``inner_links``, ``coupling``: the gripper's wrist and inner-link geoms and its
    fingers' coupling (``add_floating_gripper``);
    ``pieces``: the object's geoms, the first the cylinder (or box), the others stacked
    cylinders that a solid of revolution uses (``TrainingPhysics.set_revolution``), built
    without mass, and without contacts until an episode draws one."""
    spec = mujoco.MjSpec()
    spec.modelname = "vdemo_training"
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = impratio  # stiff friction: a held object creeps < 0.2 mm/s
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480

    world = spec.worldbody
    world.add_light(pos=[0, -0.5, 1.5], dir=[0, 0.3, -1], diffuse=[0.8, 0.8, 0.8])
    world.add_geom(
        name=TABLE_GEOM, type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.6, 0.45, 0.02],
        pos=[0, 0, -0.02], rgba=[0.55, 0.45, 0.35, 1], friction=[0.6, 0.005, 0.0001],
    )
    world.add_camera(name=CAMERA, pos=[0.0, -1.0, 0.75], xyaxes=[1, 0, 0, 0, 0.509, 0.861])

    obj = world.add_body(name=OBJECT, pos=[0, 0, object_height / 2])
    obj.add_freejoint(name="object_free")
    if pieces > 1:
        obj.simple = 0  # a solid of revolution moves the centre of mass off the body frame
    obj.add_geom(
        name=OBJECT_GEOM, type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[object_radius, object_height / 2, 0], mass=object_mass,
        friction=[object_friction, 0.005, 0.0001], rgba=[0.2, 0.5, 0.9, 1],
    )
    for i in range(1, pieces):
        obj.add_geom(
            name=f"{OBJECT_PIECE}{i}", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.001, 0.001, 0], mass=0,
            friction=[object_friction, 0.005, 0.0001], rgba=[0.2, 0.5, 0.9, 0],
        )  # compiled to collide (MuJoCo refuses to turn on a geom that was not); set_object turns it off

    zone = world.add_body(name=ZONE, mocap=True, pos=[0.2, 0, 0])
    zone.add_geom(
        name="zone_geom", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[zone_radius, 0.001, 0],
        contype=0, conaffinity=0, rgba=[1, 0, 0, 0.4], group=1,
    )

    if rim:
        body = world.add_body(name=RIM, mocap=True, pos=list(PARKED))
        body.add_geom(name=RIM_GEOM, type=mujoco.mjtGeom.mjGEOM_BOX, size=[RIM_HALF_THICKNESS, RIM_HALF_LENGTH, 0.01],
                      pos=[0, 0, 0.01], rgba=[0.6, 0.6, 0.55, 1])

    add_floating_gripper(
        spec, pad_friction=pad_friction, finger_kp=finger_kp,
        finger_force=finger_force, finger_timeconst=finger_timeconst, wrist=wrist,
        inner_links=inner_links, coupling=coupling,
    )
    return spec
