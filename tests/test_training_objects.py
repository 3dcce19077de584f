"""Deployment objects in the training world (``env.world.tabletop_objects``): a solid of
revolution as stacked cylinders with the deployed object's mass distribution."""

from itertools import pairwise

import mujoco
import numpy as np
import pytest
from dm_control.mujoco import wrapper

from vdemo.config import ConfigError, load_config
from vdemo.envs.make import build_physics, make_dm_env
from vdemo.envs.physics import TrainingPhysics
from vdemo.envs.scene import OBJECT_GEOM, OBJECT_PIECE, build_training_scene
from vdemo.object_config import object_config, piece_volumes, sample_object

BOTTLE = ((0.0, 0.021), (0.005, 0.0225), (0.13, 0.0225), (0.16, 0.0124), (0.175, 0.0072), (0.2, 0.0072))
TABLETOP = ["env.world.tabletop_objects=[wine_glass,water_bottle]", "env.world.tabletop_fraction=1.0"]


def _world(*overrides):
    return build_physics(load_config(["task=grasp", *TABLETOP, *overrides]))


def test_a_solid_of_revolution_matches_a_fresh_compile():
    pieces = len(BOTTLE) - 1
    spec = build_training_scene(timestep=0.005, object_radius=0.02, object_height=0.05, object_mass=0.7,
                                object_friction=0.6, zone_radius=0.03, pad_friction=1.0, finger_kp=100.0,
                                finger_force=20.0, finger_timeconst=0.02, impratio=10.0, pieces=pieces)
    height, volumes = BOTTLE[-1][0], piece_volumes(BOTTLE)
    for i, ((z0, r0), (z1, r1)) in enumerate(pairwise(BOTTLE)):
        g = spec.geom(OBJECT_GEOM if i == 0 else f"{OBJECT_PIECE}{i}")
        g.size, g.pos = [(r0 + r1) / 2, (z1 - z0) / 2, 0], [0, 0, (z0 + z1) / 2 - height / 2]
        g.mass = 0.8 * volumes[i] / sum(volumes)
    fresh = TrainingPhysics.from_model(wrapper.MjModel(spec.compile()))
    drawn = _world()
    drawn.set_revolution(BOTTLE, 0.8)
    b = fresh._ids()["obj_body"]
    m1, m2 = fresh.model.ptr, drawn.model.ptr
    assert m2.body_mass[b] == pytest.approx(m1.body_mass[b])
    assert np.allclose(m2.body_ipos[b], m1.body_ipos[b], atol=1e-9) and m2.body_ipos[b][2] < 0  # the base is heavier
    assert np.allclose(sorted(m2.body_inertia[b]), sorted(m1.body_inertia[b]), rtol=1e-6)
    for i, g in enumerate(fresh._ids()["obj_pieces"][:pieces]):
        for field in ("geom_size", "geom_pos", "geom_rbound", "geom_aabb"):
            assert np.allclose(getattr(m2, field)[g], getattr(m1, field)[g]), (i, field)
    assert drawn.object_kind() == "revolution" and drawn.object_size() == pytest.approx((0.0225, 0.2))


def test_a_glass_bowl_is_a_shell_so_the_centre_of_mass_sits_low():
    glass = sample_object("wine_glass", np.random.default_rng(0))
    physics = _world()
    b = physics._ids()["obj_body"]
    physics.set_revolution(glass.profile, glass.mass)
    solid = physics.model.ptr.body_ipos[b][2]
    physics.set_revolution(glass.profile, glass.mass, glass.shell_from)
    assert physics.model.ptr.body_ipos[b][2] < solid - 0.02
    assert physics.model.ptr.body_mass[b] == pytest.approx(glass.mass)


def test_the_grasp_world_draws_deployment_objects_in_their_ranges_seeded():
    cfg = load_config(["task=grasp", *TABLETOP])
    seen = []
    for run in range(2):
        env = make_dm_env(cfg, seed=3)
        sizes = []
        for _ in range(8):
            env.reset()
            ph = env.physics
            assert ph.object_kind() == "revolution"
            r, h = ph.object_size()
            glass = h > 0.13 and h < 0.18
            lo, hi = object_config("wine_glass").scale if glass else object_config("water_bottle").diameter
            assert (lo * 0.04 <= r <= hi * 0.04 + 1e-9) if glass else (lo / 2 <= r <= hi / 2 + 1e-9)
            z = ph.object_pose()[0][2]
            for _ in range(20):  # it stands where it was put
                env.step(np.array([0, 0, 0, 0, 0, 0, 0, 0], np.float32))
            assert abs(ph.object_pose()[0][2] - z) < 1e-3 and abs(ph.object_axis()[2]) > 0.999
            sizes.append((r, h))
        seen.append(sizes)
    assert seen[0] == seen[1]  # seeded
    assert len({round(h, 3) > 0.185 for _, h in seen[0]}) == 2  # both objects drawn


def test_the_pads_grip_a_bottle_neck_and_the_pieces_left_off_touch_nothing():
    physics = _world()
    physics.set_revolution(BOTTLE, 0.6)
    physics.set_object_pose([0.0, 0.0, 0.1], [1, 0, 0, 0])
    physics.set_gripper_pose([0.0, 0.0, 0.185], [1, 0, 0, 0], 0.025)  # pointing down around the neck
    physics.forward()
    physics.command_gripper(True)
    for _ in range(100):
        physics.step()
    summary = physics.contact_summary()
    assert summary["left_force"] > 1.0 and summary["right_force"] > 1.0

    physics.set_object(0.015, 0.05, 0.5)  # a cylinder again: only its one geom collides
    physics.set_object_pose([0.0, 0.0, 0.025], [1, 0, 0, 0])
    physics.set_gripper_pose([0.2, 0.0, 0.3], [1, 0, 0, 0], 0.025)
    for _ in range(20):
        physics.step()
    pieces = set(physics._ids()["obj_pieces"][1:])
    touching = {int(g) for c in physics.data.contact for g in (c.geom1, c.geom2)}
    assert not pieces & touching and physics._ids()["obj_geom"] in touching  # the cylinder on the table
    assert all(physics.model.ptr.geom_contype[g] == 0 for g in pieces)


def test_a_world_without_tabletop_objects_builds_no_pieces():
    physics = build_physics(load_config(["task=grasp"]))
    assert len(physics._ids()["obj_pieces"]) == 1
    assert mujoco.mj_name2id(physics.model.ptr, mujoco.mjtObj.mjOBJ_GEOM, f"{OBJECT_PIECE}1") == -1


@pytest.mark.parametrize("overrides, named", [
    (["env.world.tabletop_objects=[wine_glas]", "env.world.tabletop_fraction=0.5"], "wine_glas"),
    (["env.world.tabletop_fraction=0.5"], "env.world.tabletop_fraction"),
    (["env.world.tabletop_objects=[cube]", "env.world.tabletop_fraction=1.5"], "env.world.tabletop_fraction"),
    (["task=place", "env.world.tabletop_objects=[cube]", "env.world.tabletop_fraction=0.5"], "task=grasp"),
])
def test_a_bad_tabletop_object_setting_is_refused_naming_it(overrides, named):
    with pytest.raises(ConfigError, match=named) as error:
        load_config(overrides if overrides[0].startswith("task=") else ["task=grasp", *overrides])
    assert "env.world.tabletop" in str(error.value)
