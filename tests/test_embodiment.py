"""The randomised training gripper: draws within the configured ranges, seeded, written into
the compiled model; off, the model keeps its own body and no draw is made."""

import mujoco
import numpy as np
import pytest

from vdemo.config import CONF_DIR, ConfigError, validate
from vdemo.envs.embodiment import apply_embodiment
from vdemo.envs.make import make_dm_env
from vdemo.robots.floating_gripper import PAD_CENTER_Z, PALM_HALF, WRIST_INSIDE


def _reset(cfg, seed):
    env = make_dm_env(cfg, seed=seed)
    env.reset()
    return env


def _body(physics):
    m, ids = physics.model.ptr, physics._ids()
    pad, palm, act = ids["left_pad"], ids["palm"], ids["actuators"][0]
    return {"pad_half_width": m.geom_size[pad, 1], "pad_half_length": m.geom_size[pad, 2],
            "palm_half_x": m.geom_size[palm, 0], "palm_half_y": m.geom_size[palm, 1],
            "depth_margin": m.geom_pos[palm, 2] - PALM_HALF[2] - PAD_CENTER_Z - m.geom_size[pad, 2],
            "pad_friction": m.geom_friction[pad, 0], "finger_force": m.actuator_forcerange[act, 1],
            "hand_mass": m.body_mass[ids["base"]], "weld_timeconst": m.eq_solref[ids["weld"], 0],
            "point": m.geom_type[pad] == mujoco.mjtGeom.mjGEOM_ELLIPSOID, **_wrist(m, ids["wrist"]),
            "finger_travel": _travel(m, ids), **_links(physics),
            "coupled": bool(ids["coupling"] >= 0 and physics.data.ptr.eq_active[ids["coupling"]])}


def _corners(physics, g):
    """Geom ``g``'s box corners in the gripper base's frame."""
    d, ids = physics.data.ptr, physics._ids()
    size = physics.model.ptr.geom_size[g]
    local = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]) * size
    world = local @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g]
    base = ids["base"]
    return (world - d.xpos[base]) @ d.xmat[base].reshape(3, 3)


def _links(physics):
    """The right inner link as placed: how far it reaches inside the right pad's face, and how
    far above the pad's top its lowest point is (0, 0 for a world without links or hidden ones)."""
    m, ids = physics.model.ptr, physics._ids()
    link = ids["inner_links"][1]
    if link < 0 or m.geom_rgba[link, 3] == 0:
        return {"link_inset": 0.0, "link_gap": 0.0}
    mujoco.mj_kinematics(m, physics.data.ptr)
    pad, plate = _corners(physics, ids["right_pad"]), _corners(physics, link)
    return {"link_inset": pad[:, 0].min() - plate[:, 0].min(), "link_gap": plate[:, 2].min() - pad[:, 2].max()}


def _travel(m, ids):
    """How far the fingers open: both joints' limits and both servos' ranges agree."""
    limits = {float(m.jnt_range[j, 1]) for j in ids["finger_joints"]} | {
        float(m.actuator_ctrlrange[a, 1]) for a in ids["actuators"]}
    assert len(limits) == 1, limits
    return limits.pop()


def _wrist(m, wrist):
    if wrist < 0 or m.geom_size[wrist, 0] <= WRIST_INSIDE[0]:
        return {"wrist_radius": 0.0, "wrist_length": 0.0}
    return {"wrist_radius": m.geom_size[wrist, 0], "wrist_length": 2 * m.geom_size[wrist, 1]}


@pytest.mark.parametrize("task", ["grasp", "place"])
def test_draws_stay_in_their_ranges_and_follow_the_seed(make_cfg, task):
    cfg = make_cfg(f"task={task}", "env=embodiment")
    ranges = cfg.env.embodiment
    bodies = [_body(_reset(cfg, seed).physics) for seed in range(12)]
    for body in bodies:
        for key, value in body.items():
            if key not in ("point", "coupled") and not (key == "link_gap" and body["link_inset"] == 0):  # no links: no gap
                lo, hi = ranges[key]
                assert lo - 1e-9 <= value <= hi + 1e-9, key
    assert len({round(float(b["palm_half_x"]), 6) for b in bodies}) == len(bodies)  # every episode a new hand
    assert {bool(b["point"]) for b in bodies} == {True, False}  # both contact models drawn
    assert _body(_reset(cfg, 3).physics) == pytest.approx(bodies[3])


def test_off_keeps_the_training_gripper_and_draws_nothing(make_cfg):
    cfg = make_cfg("task=grasp")
    env = _reset(cfg, 0)
    fresh = make_dm_env(cfg, seed=0).physics
    assert _body(env.physics) == pytest.approx(_body(fresh))
    assert env.task.embodiment is None


def test_a_training_fraction_gives_back_the_training_gripper(make_cfg):
    """With training_fraction, some episodes run the model's own body again after a draw
    changed it, and the share follows the setting."""
    fresh = _body(make_dm_env(make_cfg("task=grasp"), seed=0).physics)
    cfg = make_cfg("task=grasp", "env=embodiment", "env.embodiment.training_fraction=0.5")
    env = make_dm_env(cfg, seed=1)
    own = []
    for _ in range(24):
        env.reset()
        body = _body(env.physics)
        own.append(body == pytest.approx(fresh))
    assert 6 <= sum(own) <= 18  # both kinds of episode, about half each
    assert any(not a and b for a, b in zip(own, own[1:]))  # the own body again after a draw
    m, ids = env.physics.model.ptr, env.physics._ids()
    ref = make_dm_env(make_cfg("task=grasp"), seed=0).physics.model.ptr
    apply_embodiment(env.physics, env.task._own_embodiment)
    hand = [ids["left_pad"], ids["right_pad"], ids["palm"]]  # the object is resized every episode
    for name in ("geom_size", "geom_pos", "geom_rbound", "geom_aabb", "geom_type", "geom_friction"):
        assert np.allclose(getattr(m, name)[hand], getattr(ref, name)[hand]), name
    for name in ("body_mass", "body_inertia"):
        assert np.allclose(getattr(m, name)[ids["base"]], getattr(ref, name)[ids["base"]]), name
    assert np.allclose(m.actuator_forcerange, ref.actuator_forcerange)
    assert np.allclose(m.eq_solref, ref.eq_solref)


def test_a_drawn_hand_collides_where_it_is_drawn(make_cfg):
    """The palm's new size is what the collision sees: a wide palm lowered beside the object
    touches it, the training palm does not."""
    cfg = make_cfg("task=grasp", "env=embodiment", "env.embodiment.palm_half_x=[0.11,0.11]",
                   "env.embodiment.depth_margin=[0.002,0.002]")
    env = _reset(cfg, 0)
    p = env.physics
    obj, _ = p.object_pose()
    _, h = p.object_size()
    # hand pointing down, its fingers beside the object along y, its palm face 1 cm under the top
    ee = obj + np.array([0.08, 0.0, h / 2 - 0.01 - env.task.embodiment.usable_depth])
    p.set_gripper_pose(ee, [1, 0, 0, 0], 0.025)
    mujoco.mj_forward(p.model.ptr, p.data.ptr)
    palm = p._ids()["palm"]
    touching = {(c.geom1, c.geom2) for c in p.data.ptr.contact[: p.data.ptr.ncon]}
    assert any(palm in pair and p._ids()["obj_geom"] in pair for pair in touching)


@pytest.mark.parametrize("key, value", [("pad_half_width", "[0.02,0.01]"), ("finger_force", "[0,10]"),
                                        ("point_pad_fraction", "1.5"),
                                        ("training_fraction", "-0.1"), ("wrist_radius", "[0.04,0.03]"),
                                        ("wrist_radius", "[0.005,0.05]"), ("wrist_length", "[0.05,0.1]"),
                                        ("link_inset", "[0.0,0.04]"), ("link_gap", "[0.02,0.01]")])
def test_a_bad_range_names_its_key(make_cfg, key, value):
    with pytest.raises(ConfigError, match=f"env.embodiment.{key}"):
        make_cfg("task=grasp", f"env.embodiment.{key}={value}")


WRIST = ("env.embodiment.wrist_radius=[0.03,0.06]", "env.embodiment.wrist_length=[0.05,0.12]")


def _drawn_last(make_cfg, overrides, prefix: str, seeds: int = 6):
    """Bodies of ``seeds`` episodes with ``overrides``: every field not named ``prefix*`` as
    without them (drawn after the others), and those fields absent (0) without them."""
    plain = [_body(_reset(make_cfg("task=grasp", "env=embodiment"), seed).physics) for seed in range(seeds)]
    bodies = [_body(_reset(make_cfg("task=grasp", "env=embodiment", *overrides), seed).physics) for seed in range(seeds)]
    for body, before in zip(bodies, plain):
        assert {k: v for k, v in body.items() if not k.startswith(prefix)} == pytest.approx(
            {k: v for k, v in before.items() if not k.startswith(prefix)})
        assert all(v == 0.0 for k, v in before.items() if k.startswith(prefix))
    return bodies


def test_a_drawn_wrist_stays_in_its_range_and_leaves_the_other_draws_alone(make_cfg):
    for body in _drawn_last(make_cfg, WRIST, "wrist"):
        assert 0.03 <= body["wrist_radius"] <= 0.06 and 0.05 <= body["wrist_length"] <= 0.12
    own = make_cfg("task=grasp", "env=embodiment", *WRIST, "env.embodiment.training_fraction=1.0")
    assert _body(_reset(own, 0).physics)["wrist_radius"] == 0.0  # the training gripper has none


LINKS = ("env.embodiment.link_inset=[0.0,0.02]", "env.embodiment.link_gap=[0.005,0.02]")


def test_drawn_inner_links_stay_in_their_ranges_and_leave_the_other_draws_alone(make_cfg):
    bodies = _drawn_last(make_cfg, LINKS, "link")
    cfg = make_cfg("task=grasp", "env=embodiment", *LINKS)
    for body in bodies:
        assert 0.0 <= body["link_inset"] <= 0.02 + 1e-9 and 0.005 - 1e-9 <= body["link_gap"] <= 0.02 + 1e-9
    assert len({round(float(b["link_inset"]), 6) for b in bodies}) == len(bodies)
    assert _body(_reset(cfg, 4).physics) == pytest.approx(bodies[4])  # seeded
    own = make_cfg("task=grasp", "env=embodiment", *LINKS, "env.embodiment.training_fraction=1.0")
    assert _body(_reset(own, 0).physics)["link_inset"] == 0.0  # the training gripper has none


def test_inner_links_stop_a_rim_that_passes_between_the_pads(make_cfg):
    """A 64 mm cylinder fits between the open 2F-85-wide pads; with its top 25 mm above the
    pads' top it is in the links (which at its radius are 20 mm above the pads' top) and short
    of the palm (30 mm)."""
    def top_contact(links: tuple) -> tuple[bool, bool]:
        cfg = make_cfg("task=grasp", "env=embodiment", "env.embodiment.finger_travel=[0.0425,0.0425]",
                       "env.embodiment.depth_margin=[0.03,0.03]", *links)
        env = _reset(cfg, 0)
        p = env.physics
        p.set_object(0.032, 0.1, 0.3)
        p.set_object_pose([0.0, 0.0, 0.05], [1, 0, 0, 0])
        half_length = p.model.ptr.geom_size[p._ids()["left_pad"], 2]
        p.set_gripper_pose([0.0, 0.0, 0.1 - 0.025 - half_length], [1, 0, 0, 0], p.finger_travel())
        mujoco.mj_forward(p.model.ptr, p.data.ptr)
        ids, d = p._ids(), p.data.ptr
        pairs = {(c.geom1, c.geom2) for c in d.contact[: d.ncon]}
        touches = lambda geoms: any(g in pair and ids["obj_geom"] in pair for pair in pairs for g in geoms if g >= 0)
        return touches(ids["inner_links"]), touches((ids["palm"], ids["left_pad"], ids["right_pad"]))

    assert top_contact(("env.embodiment.link_inset=[0.016,0.016]", "env.embodiment.link_gap=[0.012,0.012]")) == (True, False)
    assert top_contact(()) == (False, False)


def test_coupled_fingers_are_drawn_last_in_their_share_and_hold_one_opening(make_cfg):
    """``env.embodiment.coupled_fraction``: the arms' hands drive both fingers to one opening;
    a finger held open holds the other, where the training gripper's close on their own."""
    bodies = _drawn_last(make_cfg, ["env.embodiment.coupled_fraction=0.5"], "coupled", seeds=8)
    cfg = make_cfg("task=grasp", "env=embodiment", "env.embodiment.coupled_fraction=0.5")
    assert {b["coupled"] for b in bodies} == {True, False}
    assert [_body(_reset(cfg, seed).physics)["coupled"] for seed in range(8)] == [b["coupled"] for b in bodies]

    def openings(coupled: bool):
        p = _reset(make_cfg("task=grasp", "env=embodiment", f"env.embodiment.coupled_fraction={float(coupled)}"), 0).physics
        m, d, ids = p.model.ptr, p.data.ptr, p._ids()
        d.ctrl[ids["actuators"][0]], d.ctrl[ids["actuators"][1]] = 0.0, p.finger_travel()  # one closes, one opens
        mujoco.mj_step(m, d, 300)
        return [d.qpos[q] for q in ids["fingers_qpos"]]

    left, right = openings(True)
    assert abs(left - right) < 0.002 and 0.005 < left < 0.02  # held together, midway
    left, right = openings(False)
    assert left < 0.001 and right > 0.024


def test_a_level_hand_low_over_the_table_touches_it_with_its_wrist_only_when_it_has_one(make_cfg):
    from vdemo import geometry as geo

    for wrist, touches in ((("env.embodiment.wrist_radius=[0.05,0.05]", "env.embodiment.wrist_length=[0.1,0.1]"), True),
                           ((), False)):
        cfg = make_cfg("task=grasp", "env=embodiment", "env.embodiment.palm_half_y=[0.02,0.02]", *wrist)
        env = _reset(cfg, 0)
        p = env.physics
        p.set_object_pose([0.25, 0.25, 0.05], [1, 0, 0, 0])  # out of the way
        level = geo.axis_angle_quat([1, 0, 0], np.pi / 2)  # fingers horizontal, closing along x
        p.set_gripper_pose([0.0, 0.0, 0.03], level, 0.025)  # palm 1 cm clear, a 5 cm wrist below the top
        mujoco.mj_forward(p.model.ptr, p.data.ptr)
        assert p.contact_summary()["gripper_table"] == touches


def test_a_rim_stands_beside_the_object_in_its_share_of_episodes_and_counts_as_a_collision(make_cfg):
    cfg = make_cfg("task=grasp", "env.world.rim_fraction=0.5", "env.world.rim_distance=[0.1,0.2]",
                   "env.world.rim_height=[0.02,0.035]")
    env = make_dm_env(cfg, seed=2)
    placed = []
    for _ in range(16):
        env.reset()
        p, ids = env.physics, env.physics._ids()
        at = p.data.ptr.mocap_pos[ids["rim_mocap"]]
        placed.append(at[2] == 0.0)
        if placed[-1]:
            gap = np.linalg.norm(at[:2] - p.object_pose()[0][:2]) - 0.005
            assert 0.1 - 1e-9 <= gap <= 0.2 + 1e-9
            assert 0.02 <= 2 * p.model.ptr.geom_size[ids["rim"], 2] <= 0.035
            top = p.model.ptr.geom_size[ids["rim"], 2] * 2
            p.set_gripper_pose([at[0], at[1], top + 0.015], [1, 0, 0, 0], 0.0)  # closed, its pads 5 mm into it
            mujoco.mj_forward(p.model.ptr, p.data.ptr)
            assert p.contact_summary()["gripper_table"]
    assert 4 <= sum(placed) <= 12
    with pytest.raises(ConfigError, match="env.world.rim_fraction"):
        make_cfg("task=place", "env.world.rim_fraction=0.5")
    assert make_dm_env(make_cfg("task=grasp"), seed=0).physics._ids()["rim"] == -1  # no rim: the world as before


def test_place_can_hold_the_grip_whatever_c_says(make_cfg):
    from conftest import ROOT
    from vdemo.envs.grasp_states import load_grasp_states

    states = load_grasp_states(ROOT / "skills/place/grasp_states")
    for hold, closed in ((True, True), (False, False)):
        cfg = make_cfg("task=place", f"task.hold_grip={str(hold).lower()}")
        env = make_dm_env(cfg, seed=0, grasp_states=states)
        env.reset()
        env.step(np.array([0, 0, 0, 1, 0, 0, 0, 0.0], np.float32))  # C = 0: open
        assert env.physics.is_closing() == closed
    with pytest.raises(ConfigError, match="task.hold_grip"):
        make_cfg("task=grasp", "task.hold_grip=true")


@pytest.mark.parametrize("hand", ["panda", "robotiq_2f85"])
def test_a_hand_body_file_fixes_every_episode_to_that_body(make_cfg, hand):
    from dataclasses import asdict

    from vdemo.envs.embodiment import fix_embodiment, load_hand_body

    body = load_hand_body(hand)
    cfg = make_cfg("task=grasp")
    fix_embodiment(cfg, body)
    names = {"point_pads": "point", "coupled_fingers": "coupled"}
    want = {names.get(k, k): v for k, v in asdict(body).items()}
    for seed in (0, 5):
        assert _body(_reset(cfg, seed).physics) == pytest.approx(want)


def test_a_bad_hand_body_file_fails_naming_the_key(tmp_path):
    from vdemo.envs.embodiment import load_hand_body

    good = (CONF_DIR / "hand_body" / "panda.yaml").read_text()
    (tmp_path / "typo.yaml").write_text(good.replace("pad_friction:", "pad_fricton:"))
    with pytest.raises(ConfigError, match=r"unknown keys \['pad_fricton'\], missing \['pad_friction'\]"):
        load_hand_body(str(tmp_path / "typo.yaml"))
    (tmp_path / "neg.yaml").write_text(good.replace("finger_force: 70.0", "finger_force: -1"))
    with pytest.raises(ConfigError, match="finger_force=-1 must be a number > 0"):
        load_hand_body(str(tmp_path / "neg.yaml"))
    (tmp_path / "flag.yaml").write_text(good.replace("coupled_fingers: true", "coupled_fingers: 1"))
    with pytest.raises(ConfigError, match="coupled_fingers=1 must be true or false"):
        load_hand_body(str(tmp_path / "flag.yaml"))
    (tmp_path / "links.yaml").write_text(good.replace("link_inset: 0.0", "link_inset: -0.01"))
    with pytest.raises(ConfigError, match=r"link_inset=-0.01 must be a number > 0 \(or 0\)"):
        load_hand_body(str(tmp_path / "links.yaml"))
    with pytest.raises(ConfigError, match="hand=nosuch: no file conf/hand_body/nosuch.yaml"):
        load_hand_body("nosuch")


def test_the_probe_config_holds_the_hand_the_start_and_the_task(make_cfg):
    from vdemo.config import ConfigError
    from vdemo.envs.embodiment import load_hand_body
    from vdemo.training.evaluate import probe_config

    cfg = probe_config(make_cfg(), hand="panda", start="overhead", grasp_task="strict")
    assert cfg.env.world.overhead_fraction == 1.0
    assert cfg.task.type_at_closing and cfg.task.side_centre_offset == 0.5
    assert cfg.env.embodiment.enabled and cfg.env.embodiment.training_fraction == 0.0
    body = load_hand_body("panda")
    assert cfg.env.embodiment.pad_half_width == [body.pad_half_width, body.pad_half_width]
    paper = probe_config(make_cfg("task.type_at_closing=true", "task.lift_upright_max_deg=8",
                                  "env.world.object_box_fraction=0.3", "env.world.rim_fraction=1.0"), grasp_task="paper")
    assert not paper.task.type_at_closing and paper.task.lift_upright_max_deg is None
    assert paper.env.world.object_box_fraction == 0.0  # the paper's objects are cylinders
    assert paper.env.world.rim_fraction == 0.0  # with no rim beside them (a bug until 2026-12-21)
    papers = ("env=embodiment", "env.embodiment.training_fraction=0.5", "env.world.own_body_papers_world=true")
    held = probe_config(make_cfg(*papers), hand="panda")  # every episode the Panda's body: the option is moot
    assert not held.env.world.own_body_papers_world
    validate(held)
    assert probe_config(make_cfg(), start="spawn").env.world.overhead_fraction == 0.0
    with pytest.raises(ConfigError, match="start=overhead: only grasp skills"):
        probe_config(make_cfg("task=place"), start="overhead")
    with pytest.raises(ConfigError, match="grasp_task=strict is for grasp skills"):
        probe_config(make_cfg("task=place"), grasp_task="strict")
    with pytest.raises(ConfigError, match="grasp_task=loose"):
        probe_config(make_cfg(), grasp_task="loose")
    glass = probe_config(make_cfg(), objects=["wine_glass"])
    assert glass.env.world.tabletop_objects == ["wine_glass"] and glass.env.world.tabletop_fraction == 1.0
    validate(glass)
    trained = ("env.world.tabletop_objects=[wine_glass]", "env.world.tabletop_fraction=0.3")
    assert probe_config(make_cfg(*trained), grasp_task="paper").env.world.tabletop_fraction == 0.0


def test_set_embodiment_fixes_draws_or_keeps_the_gripper_body(make_cfg):
    from vdemo.config import ConfigError
    from vdemo.training.evaluate import set_embodiment

    trained = make_cfg("env=embodiment", "env.embodiment.training_fraction=0.5")
    assert set_embodiment(trained, "trained").env.embodiment.enabled
    assert trained.env.embodiment.training_fraction == 0.5
    fixed = set_embodiment(make_cfg("env=embodiment"), "fixed")
    assert not fixed.env.embodiment.enabled
    drawn = set_embodiment(make_cfg("env=embodiment", "env.embodiment.training_fraction=0.5"), "random")
    assert drawn.env.embodiment.enabled and drawn.env.embodiment.training_fraction == 0.0
    for kind in ("fixed", "random"):
        cfg = set_embodiment(make_cfg("env=embodiment", "env.embodiment.training_fraction=0.5",
                                      "env.world.own_body_papers_world=true"), kind)
        assert not cfg.env.world.own_body_papers_world
        validate(cfg)
    with pytest.raises(ConfigError, match="embodiment=own"):
        set_embodiment(make_cfg(), "own")


def test_own_body_episodes_can_be_the_papers_world(make_cfg):
    """With env.world.own_body_papers_world, the own body's episodes have a cylinder, no rim, a
    spawn start and the paper's task; the drawn bodies' keep the box, the rim, the start over the
    object and the strict task."""
    shares = ("task=grasp", "env=embodiment", "env.embodiment.training_fraction=0.5", "env.world.rim_fraction=1.0",
              "env.world.object_box_fraction=1.0", "env.world.overhead_fraction=1.0", "task.type_at_closing=true",
              "task.side_centre_offset=0.5", "task.lift_upright_max_deg=5")
    cfg = make_cfg(*shares, "env.world.own_body_papers_world=true")
    w = cfg.env.world
    env = make_dm_env(cfg, seed=3)
    seen = set()
    for _ in range(12):
        env.reset()
        p, task, ids = env.physics, env.task, env.physics._ids()
        own = task.embodiment is task._own_embodiment
        seen.add(own)
        box = p.model.ptr.geom_type[ids["obj_geom"]] == mujoco.mjtGeom.mjGEOM_BOX
        rim = p.data.ptr.mocap_pos[ids["rim_mocap"]][2] == 0.0
        ee, obj = p.ee_pos(), p.object_pose()[0]
        over = np.linalg.norm(ee[:2] - obj[:2]) <= w.overhead_radius + 1e-9
        in_spawn = np.all(ee >= np.array(w.gripper_low) - 1e-6) and np.all(ee <= np.array(w.gripper_high) + 1e-6)
        assert (box, rim) == (not own, not own)
        assert in_spawn if own else over
        strict = (task.episode_task.type_at_closing, task.episode_task.side_centre_offset, task.episode_task.lift_upright_max_deg)
        assert strict == ((False, None, None) if own else (True, 0.5, 5.0))
    assert seen == {True, False}
    for bad in (("task=grasp", "env.world.own_body_papers_world=true"),
                ("task=grasp", "env=embodiment", "env.world.own_body_papers_world=true"),
                ("task=place", "env=embodiment", "env.embodiment.training_fraction=0.5",
                 "env.world.own_body_papers_world=true")):
        with pytest.raises(ConfigError, match="env.world.own_body_papers_world=true is for task=grasp"):
            make_cfg(*bad)


def test_the_fingers_opening_is_drawn_last_and_grips_what_only_it_fits(make_cfg):
    """``env.embodiment.finger_travel``: the arms' hands open 80-85 mm, the training gripper
    50 mm; a drawn opening leaves every other draw of the episode as it was."""
    cfg = make_cfg("task=grasp", "env=embodiment")
    wide = make_cfg("task=grasp", "env=embodiment", "env.embodiment.finger_travel=[0.025,0.045]")
    for seed in range(4):
        before, after = _body(_reset(cfg, seed).physics), _body(_reset(wide, seed).physics)
        assert before["finger_travel"] == pytest.approx(0.025) and 0.025 <= after["finger_travel"] <= 0.045
        assert {k: v for k, v in after.items() if k != "finger_travel"} == pytest.approx(
            {k: v for k, v in before.items() if k != "finger_travel"})

    def grip_wide_cylinder(travel: float):
        body = _reset(make_cfg("task=grasp", "env=embodiment", f"env.embodiment.finger_travel=[{travel},{travel}]"), 0)
        ph = body.physics
        ph.set_object(0.03, 0.1, 0.3)  # 60 mm across
        ph.set_object_pose([0.0, 0.0, 0.05], [1, 0, 0, 0])
        ph.set_gripper_pose([0.0, 0.0, 0.08], [1, 0, 0, 0], ph.finger_travel())  # fingers down around its top
        ph.forward()
        open_contacts = ph.contact_summary()
        ph.command_gripper(True)
        for _ in range(100):
            ph.step()
        return open_contacts, ph.contact_summary()

    opened, closed = grip_wide_cylinder(0.04)
    assert opened["left_force"] == opened["right_force"] == 0.0  # it fits between the open fingers
    assert closed["left_force"] > 1.0 and closed["right_force"] > 1.0
    opened, _ = grip_wide_cylinder(0.025)
    assert opened["left_force"] > 0.0 or opened["right_force"] > 0.0  # the training gripper's open pads are in it
