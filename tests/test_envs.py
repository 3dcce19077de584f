import numpy as np
import pytest
import torch
from torchrl.envs.utils import check_env_specs

from vdemo import geometry as geo
from vdemo.config import ConfigError
from vdemo.envs.make import build_physics, make_batched_env, make_dm_env, make_env
from vdemo.envs.observations import GRASP_LAYOUT, PLACE_LAYOUT
from vdemo.envs.place import PlaceTask

HOLD = np.array([0, 0, 0, 1, 0, 0, 0, 0], np.float32)


def act(close: bool, dz: float = 0.0) -> np.ndarray:
    a = HOLD.copy()
    a[2], a[7] = dz, float(close)
    return a


@pytest.mark.parametrize("task", ["grasp", "place"])
def test_specs_pass_torchrl_check(make_cfg, task):
    env = make_env(make_cfg(f"task={task}"), seed=0)
    check_env_specs(env)
    size = {"grasp": 53, "place": 54}[task]
    assert env.observation_spec["observation"].shape == (size,)
    assert env.full_action_spec["action", "move"].shape == (7,)
    assert env.full_action_spec["action", "grip"].shape == (1,)


def test_vectorised_env_matches_single_env(make_cfg):
    cfg = make_cfg()
    vec = make_batched_env(cfg, 2, workers=1)
    check_env_specs(vec)
    vec.set_seed(3)
    single = make_env(cfg, seed=3)
    a = vec.reset()["observation"][0]
    b = single.reset()["observation"]
    assert torch.allclose(a, b)


def test_parallel_env_runs(make_cfg):
    env = make_batched_env(make_cfg(), 4, workers=2)
    try:
        env.set_seed(0)
        td = env.rollout(5, break_when_any_done=False)
        assert td["next", "observation"].shape == (2, 2, 5, 53)  # (workers, envs per worker, time)
    finally:
        env.close()


def test_grasp_observation_semantics(make_cfg):
    dm = make_dm_env(make_cfg(), seed=1)
    obs = dm.reset().observation["observation"]
    f = GRASP_LAYOUT.unpack(obs)
    ph = dm.physics
    assert obs.shape == (53,)
    assert np.allclose(f["corners_rel_ee"].reshape(8, 3), ph.object_corners() - ph.ee_pos(), atol=1e-6)
    assert np.allclose(f["ee_pos"], ph.ee_pos(), atol=1e-6)
    assert np.allclose(f["object_pos"], ph.object_pose()[0], atol=1e-6)
    assert f["grasped"][0] == 0.0
    assert f["grasp_type"].sum() == 1.0
    # the end effector is the midpoint between the pads, below the base along -z
    assert np.allclose(f["gripper_quat"], [1, 0, 0, 0], atol=1e-6)


def test_place_observation_semantics(make_cfg):
    dm = make_dm_env(make_cfg("task=place"), seed=2)
    f = PLACE_LAYOUT.unpack(dm.reset().observation["observation"])
    corners = f["corners"].reshape(8, 3)
    lowest = corners[np.argsort(corners[:, 2])[:4]]
    assert np.allclose(f["base_to_zone"], (f["zone_pos"] - lowest).mean(axis=0), atol=1e-6)
    assert f["grasped"][0] == 1.0  # starts holding the object
    start = PlaceTask.base_center(dm.physics)
    assert np.linalg.norm(f["zone_pos"][:2] - start[:2]) == pytest.approx(0.2, abs=1e-5)  # float32 obs
    assert f["zone_pos"][2] >= 0.0


def _around_object(dm):
    ph = dm.physics
    pos, _ = ph.object_pose()
    radius, height = ph.object_size()
    ee = np.array([pos[0], pos[1], height - 0.015])
    ph.set_gripper_pose(ee, [1, 0, 0, 0], 0.025)
    dm.task.target_pos, dm.task.target_quat = ee.copy(), np.array([1.0, 0, 0, 0])
    return ph


def test_grasp_signal_flips_on_object_not_on_air(make_cfg):
    dm = make_dm_env(make_cfg("task.grasp_types=[top]"), seed=0)
    dm.reset()
    ph = _around_object(dm)
    signals = [dm.step(act(True)).observation["observation"][GRASP_LAYOUT.slice("grasped")][0] for _ in range(10)]
    assert signals[0] == 0.0 and signals[-1] == 1.0
    # closing in the air never gives G
    dm.reset()
    air = [dm.step(act(True)).observation["observation"][GRASP_LAYOUT.slice("grasped")][0] for _ in range(20)]
    assert max(air) == 0.0 and ph.finger_opening() < 0.005


def test_wrong_grasp_type_is_not_a_grasp(make_cfg):
    dm = make_dm_env(make_cfg("task.grasp_types=[side]"), seed=0)
    dm.reset()
    _around_object(dm)  # a top grasp pose
    total = 0.0
    for _ in range(15):
        ts = dm.step(act(True, dz=0.004))
        total += ts.reward
    assert dm.task.g_signal and not dm.task.grasped and total == 0.0 and not ts.last()


def _side_grasp_at(dm, above_centre: float):
    """A tall cylinder held from the side, the grasp point ``above_centre`` m over its centre."""
    ph = dm.physics
    ph.set_object(0.02, 0.12, 0.1)
    pos, quat = ph.object_pose()
    ph.set_object_pose([pos[0], pos[1], 0.06], quat)
    hand = geo.axis_angle_quat([1, 0, 0], np.pi / 2)  # fingers along +y, closing along x
    ee = np.array([pos[0], pos[1], 0.06 + above_centre])
    ph.set_gripper_pose(ee, hand, 0.025)
    dm.task.target_pos, dm.task.target_quat = ee.copy(), np.array(hand)
    ph.forward()


@pytest.mark.parametrize("above_centre, counts", [(0.0, True), (0.045, False)])
def test_side_grasps_far_from_the_centre_height_do_not_count(make_cfg, above_centre, counts):
    dm = make_dm_env(make_cfg("task.grasp_types=[side]", "task.side_centre_offset=0.5"), seed=0)
    dm.reset()
    _side_grasp_at(dm, above_centre)
    for _ in range(15):
        dm.step(act(True))
    assert dm.task.g_signal and dm.task.type_matches(dm.physics)
    assert dm.task.grasped == counts
    # without the setting (the paper's task) both are grasps
    dm = make_dm_env(make_cfg("task.grasp_types=[side]"), seed=0)
    dm.reset()
    _side_grasp_at(dm, above_centre)
    for _ in range(15):
        dm.step(act(True))
    assert dm.task.grasped


def _closed_and_turned_to_side(dm, close_deg: float = 45.0) -> bool:
    """Pads closed on a tall cylinder with the fingers ``close_deg`` from straight down, then the
    hand turned about the pads' axis until horizontal, still holding; returns whether the grasp
    was of the side type when the pads closed."""
    ph = dm.physics
    ph.set_object(0.02, 0.12, 0.1)
    pos, quat = ph.object_pose()
    ph.set_object_pose([pos[0], pos[1], 0.06], quat)
    ee = np.array([pos[0], pos[1], 0.06])
    hand = geo.axis_angle_quat([1, 0, 0], np.deg2rad(close_deg))
    ph.set_gripper_pose(ee, hand, 0.025)
    dm.task.target_pos, dm.task.target_quat = ee.copy(), np.array(hand)
    ph.forward()
    for _ in range(10):
        dm.step(act(True))
    assert dm.task.g_signal
    matched_at_closing = dm.task.type_matches(ph)
    for angle in np.linspace(np.deg2rad(close_deg), np.pi / 2, 20):
        dm.task.target_quat = np.array(geo.axis_angle_quat([1, 0, 0], angle))
        dm.step(act(True))
    for _ in range(5):
        dm.step(act(True))
    assert dm.task.g_signal and dm.task.type_matches(ph)
    return matched_at_closing


@pytest.mark.parametrize("at_closing", [False, True])
def test_a_grasp_closed_out_of_its_band_counts_only_without_type_at_closing(make_cfg, at_closing):
    dm = make_dm_env(make_cfg("task.grasp_types=[side]", "task.lift_height=0.2", f"task.type_at_closing={at_closing}"), seed=0)
    dm.reset()
    assert not _closed_and_turned_to_side(dm)
    assert dm.task.grasped == (not at_closing)


@pytest.mark.parametrize("limit", [None, 10.0, 25.0])
def test_side_pads_closed_short_of_level_count_only_within_the_closing_limit(make_cfg, limit):
    """Pads closed 20 deg short of level (inside the 30 deg side band), held as the hand levels."""
    extra = [] if limit is None else [f"task.side_closing_max_tilt_deg={limit}"]
    dm = make_dm_env(make_cfg("task.grasp_types=[side]", "task.lift_height=0.2", "task.type_at_closing=true", *extra), seed=0)
    dm.reset()
    assert _closed_and_turned_to_side(dm, close_deg=70.0)
    assert dm.task.grasped == (limit is None or limit >= 20.0)


@pytest.mark.parametrize("limit", [None, 8.0])
def test_a_lift_with_the_object_turned_in_the_hand_fails_past_the_upright_limit(make_cfg, limit):
    extra = [] if limit is None else [f"task.lift_upright_max_deg={limit}"]
    dm = make_dm_env(make_cfg("task.grasp_types=[side]", "task.lift_height=0.2", *extra), seed=0)
    dm.reset()
    assert not _closed_and_turned_to_side(dm)
    dm.task.cfg.task.lift_height = 0.02  # lifting now succeeds, or fails on the tilt
    tilt = dm.task.object_tilt_deg(dm.physics)
    assert tilt > 10.0  # the hand turned the held cylinder with it
    for _ in range(40):
        ts = dm.step(act(True, dz=0.005))
        if ts.last():
            break
    assert ts.last()
    if limit is None:
        assert dm.task.success
    else:
        assert not dm.task.success and dm.task.failure == "tilted" and ts.reward == 0.0


def test_the_closing_limit_needs_type_at_closing(make_cfg):
    from vdemo.config import ConfigError, validate

    with pytest.raises(ConfigError, match="side_closing_max_tilt_deg acts only with task.type_at_closing=true"):
        validate(make_cfg("task.side_closing_max_tilt_deg=10"))


def test_dropped_object_is_a_failure(make_cfg):
    dm = make_dm_env(make_cfg("task.grasp_types=[top]", "task.lift_height=0.2"), seed=0)
    dm.reset()
    _around_object(dm)
    for _ in range(10):
        ts = dm.step(act(True))
    assert dm.task.grasped
    for _ in range(5):
        ts = dm.step(act(True, dz=0.005))
    for _ in range(10):
        ts = dm.step(act(False))
        if ts.last():
            break
    assert ts.last() and ts.discount == 0.0 and ts.reward == 0.0
    assert dm.task.failure == "released"


def test_table_collision_is_a_failure(make_cfg):
    dm = make_dm_env(make_cfg(), seed=0)
    dm.reset()
    for _ in range(200):
        ts = dm.step(act(False, dz=-1.0))
        if ts.last():
            break
    assert ts.last() and ts.discount == 0.0 and dm.task.failure == "collision"


def test_step_limit_is_truncation(make_cfg):
    env = make_env(make_cfg("task.max_steps=5"), seed=0)
    td = env.rollout(10, break_when_any_done=True)
    assert td.numel() == 5
    assert td["next", "truncated"][-1].item() and not td["next", "terminated"][-1].item()


def test_same_seed_same_episode(make_cfg):
    cfg = make_cfg()
    runs = []
    for seed in (7, 7, 8):
        env = make_env(cfg, seed=seed)
        torch.manual_seed(0)
        runs.append(env.rollout(20, break_when_any_done=False)["next", "observation"])
    assert torch.equal(runs[0], runs[1])
    assert not torch.equal(runs[0], runs[2])


def test_resized_object_matches_a_fresh_compile(make_cfg):
    cfg = make_cfg("stage.object_height=[0.05,0.05]", "env.world.object_diameter=[0.032,0.032]",
                   "env.world.object_mass=[0.7,0.7]")
    fresh = build_physics(cfg)
    resized = build_physics(make_cfg())
    resized.set_object(0.016, 0.05, 0.7)
    b = fresh._ids()["obj_body"]
    m1, m2 = fresh.model.ptr, resized.model.ptr
    assert np.allclose(m1.body_mass[b], m2.body_mass[b])
    assert np.allclose(m1.body_inertia[b], m2.body_inertia[b], rtol=1e-6)
    g = fresh._ids()["obj_geom"]
    assert np.allclose(m1.geom_size[g], m2.geom_size[g])
    assert np.allclose(m1.geom_rbound[g], m2.geom_rbound[g])
    assert np.allclose(m1.geom_aabb[g], m2.geom_aabb[g])


def test_resized_box_matches_a_fresh_compile(make_cfg):
    import mujoco
    from dm_control.mujoco import wrapper
    from vdemo.envs.physics import TrainingPhysics
    from vdemo.envs.scene import OBJECT_GEOM, build_training_scene

    spec = build_training_scene(timestep=0.005, object_radius=0.02, object_height=0.05, object_mass=0.7,
                                object_friction=0.6, zone_radius=0.03, pad_friction=1.0, finger_kp=100.0,
                                finger_force=20.0, finger_timeconst=0.02, impratio=10.0)
    geom = spec.geom(OBJECT_GEOM)
    geom.type, geom.size = mujoco.mjtGeom.mjGEOM_BOX, [0.016, 0.016, 0.025]
    fresh = TrainingPhysics.from_model(wrapper.MjModel(spec.compile()))
    resized = build_physics(make_cfg())
    resized.set_object(0.016, 0.05, 0.7, box=True)
    assert resized.object_is_box() and fresh.object_is_box()
    assert resized.object_size() == pytest.approx((0.016, 0.05))
    b, g = fresh._ids()["obj_body"], fresh._ids()["obj_geom"]
    m1, m2 = fresh.model.ptr, resized.model.ptr
    assert np.allclose(m1.body_inertia[b], m2.body_inertia[b], rtol=1e-6)
    for field in ("geom_size", "geom_rbound", "geom_aabb"):
        assert np.allclose(getattr(m1, field)[g], getattr(m2, field)[g]), field
    resized.set_object(0.016, 0.05, 0.7)  # and back to a cylinder
    assert not resized.object_is_box() and resized.object_size() == pytest.approx((0.016, 0.05))


def test_the_corners_follow_each_resize(make_cfg):
    from vdemo import geometry as geo

    physics = build_physics(make_cfg())
    for radius, height, box in [(0.02, 0.1, False), (0.03, 0.06, True), (0.015, 0.14, False)]:
        physics.set_object(radius, height, 0.3, box=box)
        physics.set_object_pose([0.05, -0.02, height / 2], geo.axis_angle_quat([0.3, 1, 0], 0.4))
        physics.forward()
        pos, quat = physics.object_pose()
        expected = geo.box_corners(pos, quat, np.array([radius, radius, height / 2]))
        assert np.allclose(physics.object_corners(), expected, atol=1e-12)


def test_box_fraction_draws_boxes_seeded(make_cfg):
    def shapes(*overrides, seed=0):
        dm = make_dm_env(make_cfg(*overrides), seed=seed)
        out = []
        for _ in range(40):
            dm.reset()
            ph = dm.physics
            out.append(ph.object_is_box())
            if ph.object_is_box():  # the observed corners are the box's own
                pos, quat = ph.object_pose()
                local = (ph.object_corners() - pos) @ geo.quat_to_mat(quat)
                r, h = ph.object_size()
                assert np.allclose(np.abs(local), [r, r, h / 2])
        return out

    assert not any(shapes())
    drawn = shapes("env.world.object_box_fraction=0.5")
    assert 10 <= sum(drawn) <= 30
    assert drawn == shapes("env.world.object_box_fraction=0.5")
    assert all(shapes("env.world.object_box_fraction=1.0"))


def test_box_fraction_is_for_the_grasp_task(make_cfg):
    with pytest.raises(ConfigError, match="env.world.object_box_fraction"):
        make_dm_env(make_cfg("task=push", "env.world.object_box_fraction=0.5"), seed=0)
    with pytest.raises(ConfigError, match="env.world.object_box_fraction"):
        make_dm_env(make_cfg("env.world.object_box_fraction=1.5"), seed=0)


def test_grasp_state_of_a_box_is_refused(make_cfg):
    from vdemo.envs.grasp_states import GraspStatesError, record_grasp_state

    dm = make_dm_env(make_cfg("env.world.object_box_fraction=1.0"), seed=0)
    dm.reset()
    with pytest.raises(GraspStatesError, match="box"):
        record_grasp_state(dm.physics)


def test_target_is_clamped_to_region(make_cfg):
    dm = make_dm_env(make_cfg(), seed=0)
    dm.reset()
    for _ in range(100):
        dm.step(act(False, dz=1.0))
    assert dm.task.target_pos[2] == pytest.approx(dm.task.cfg.env.world.region_high[2])


def test_render_frame(make_cfg):
    from vdemo.envs.render import render_frame

    cfg = make_cfg("render.width=64", "render.height=48")
    dm = make_dm_env(cfg, seed=0)
    dm.reset()
    frame = render_frame(dm.physics, cfg.render)
    assert frame.shape == (48, 64, 3) and frame.std() > 0


def test_focus_oversamples_heights_for_its_grasp_types(make_cfg):
    dm = make_dm_env(make_cfg("stage.object_height=[0.03,0.05]", "stage.focus.object_height=[0.12,0.14]",
                              "stage.focus.fraction=0.5", "stage.focus.grasp_types=[top]"), seed=0)
    heights = {"top": [], "side": []}
    for _ in range(60):
        dm.reset()
        heights[dm.task.grasp_type].append(2 * dm.task.start_height)
    top, side = np.array(heights["top"]), np.array(heights["side"])
    assert np.all((side >= 0.03) & (side <= 0.05))
    focused = (top >= 0.12) & (top <= 0.14)
    assert np.all(focused | (top <= 0.05))
    assert 0.2 < focused.mean() < 0.8


def test_focus_off_keeps_seeded_episodes(make_cfg):
    def starts(*overrides):
        dm = make_dm_env(make_cfg("stage.object_height=[0.03,0.14]", *overrides), seed=4)
        out = []
        for _ in range(3):
            dm.reset()
            out.append((dm.physics.data.qpos.copy(), dm.task.start_height))
        return out

    for (qa, ha), (qb, hb) in zip(starts(), starts("stage.focus.object_height=[0.12,0.14]", "stage.focus.fraction=0.0")):
        assert np.array_equal(qa, qb) and ha == hb


def test_gripper_spawns_clear_above_tall_objects(make_cfg):
    dm = make_dm_env(make_cfg("stage.object_height=[0.2,0.22]", "env.world.spawn_clearance=0.05"), seed=1)
    for _ in range(20):
        dm.reset()
        top = 2 * dm.task.start_height
        assert dm.physics.ee_pos()[2] >= top + 0.05 - 0.005  # the weld settles within mm


def test_overhead_starts_put_the_hand_over_the_object(make_cfg):
    """env.world.overhead_fraction: the hand starts as a deployed pickUp does, within the
    radius of the object's axis and the clearance above its top; at 0 nothing changes."""
    dm = make_dm_env(make_cfg("env.world.overhead_fraction=1.0", "env.world.overhead_radius=0.04",
                              "env.world.overhead_clearance=[0.06,0.09]"), seed=2)
    for _ in range(20):
        dm.reset()
        ee, obj = dm.physics.ee_pos(), dm.physics.object_pose()[0]
        assert np.hypot(*(ee - obj)[:2]) <= 0.04 + 0.003  # the weld settles within mm
        assert 0.06 - 0.005 <= ee[2] - 2 * dm.task.start_height <= 0.09 + 0.005
    far = make_dm_env(make_cfg(), seed=2)
    dists = []
    for _ in range(20):
        far.reset()
        dists.append(np.hypot(*(far.physics.ee_pos() - far.physics.object_pose()[0])[:2]))
    assert np.median(dists) > 0.06  # from the spawn region the hand mostly starts off to the side


def test_overhead_fraction_zero_keeps_seeded_episodes(make_cfg):
    def starts(*overrides):
        dm = make_dm_env(make_cfg(*overrides), seed=3)
        out = []
        for _ in range(3):
            dm.reset()
            out.append(dm.physics.data.qpos.copy())
        return out

    for a, b in zip(starts(), starts("env.world.overhead_fraction=0.0", "env.world.overhead_radius=0.2")):
        assert np.array_equal(a, b)


@pytest.mark.parametrize("key, value", [("overhead_fraction", "1.5"), ("overhead_clearance", "[0.1,0.05]"),
                                        ("overhead_radius", "-0.1")])
def test_a_bad_overhead_start_names_its_key(make_cfg, key, value):
    with pytest.raises(ConfigError, match=f"env.world.{key}"):
        make_cfg(f"env.world.{key}={value}")


def test_spawn_clearance_that_leaves_no_room_is_an_error(make_cfg):
    with pytest.raises(ConfigError, match="spawn_clearance"):
        make_cfg("stage.object_height=[0.2,0.3]", "env.world.spawn_clearance=0.1")


def test_the_raw_physics_rate_steps_the_training_scene(make_cfg):
    from vdemo.envs.make import raw_physics_rate

    rate = raw_physics_rate(make_cfg(), 2000, repeats=3)
    assert np.isfinite(rate) and rate > 1000  # steps/s; the benchmarks' physics limit
