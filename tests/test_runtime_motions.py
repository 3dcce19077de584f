import mink
import mujoco
import numpy as np
import pytest

from test_deploy import Hold
from test_grasp_yaw import _scene
from vdemo.config import load_config
from vdemo.deploy.runtime import Runtime
from vdemo.deploy_config import compose_deploy_config, compose_plan_config
from vdemo.object_config import sample_object
from vdemo.planning.abstraction import Grid
from vdemo.skills.repository import build_domain


def _runtime():
    cyl = sample_object("cylinder", np.random.default_rng(0))
    robot, model, data = _scene([("target", cyl, (0.6, 0.15))])
    mujoco.mj_step(model, data, 20)
    cfg = compose_deploy_config(["task=pick_and_place"]).runtime
    repository = build_domain(compose_plan_config(["domain=pick_and_place"]).domain, "skills")[1]
    rt = Runtime(cfg, robot, model, data, Grid(cell=0.04, x=(0.4, 0.7), y=(-0.2, 0.2)), {"target": cyl}, (0.5, -0.25), {},
                 repository=repository)
    rt.locations = {"far": (0.45, -0.15)}
    return rt


def _decisions(rt, op):
    n = [0]
    rt.on_step = lambda _: n.__setitem__(0, n[0] + 1)
    ok, _ = op()
    return ok, n[0]


@pytest.mark.slow
def test_a_held_object_is_carried_slower_than_an_empty_hand_moves():
    rt = _runtime()
    ok, empty = _decisions(rt, lambda: rt.move_to("far"))
    assert ok
    rt = _runtime()
    rt.held = "target"  # bookkeeping only: the carry speed follows what the runtime holds
    ok, carried = _decisions(rt, lambda: rt.move_to("far"))
    assert ok
    ratio = rt.cfg.motion.move_speed / rt.cfg.motion.carry_speed
    assert carried > 0.8 * ratio * empty


def test_a_turn_in_place_takes_as_long_as_the_turn_speed_asks_and_arrives():
    from vdemo import geometry as geo

    rt = _runtime()
    q = geo.quat_mul(geo.axis_angle_quat([0, 0, 1], np.deg2rad(60)), rt._hand_quat())
    pos, _ = rt.robot.site_pose()
    ok, n = _decisions(rt, lambda: (rt.move_to_pose(pos, q), ""))
    assert ok and n >= 60 / rt.cfg.motion.turn_speed_deg
    err = 2 * np.rad2deg(np.arccos(min(1.0, abs(float(np.dot(rt._hand_quat(), q))))))
    assert err <= rt.cfg.motion.turn_tolerance_deg


def test_release_backs_the_hand_out_along_its_approach_axis():
    from vdemo import geometry as geo

    rt = _runtime()
    pos, _ = rt.robot.site_pose()
    side = geo.quat_mul(rt._hand_quat(), geo.axis_angle_quat([0, 1, 0], np.deg2rad(70)))  # fingers tilted toward horizontal
    assert rt.move_to_pose(pos, side)
    approach = -geo.quat_to_mat(rt.robot.train_frame_quat())[:, 2]
    assert abs(approach[2]) < 0.5  # mostly horizontal
    start, _ = rt.robot.site_pose()
    ok, reason = rt.open_gripper("target")
    moved = rt.robot.site_pose()[0] - start
    assert ok, reason
    assert np.dot(moved, -approach) > 0.9 * rt.cfg.release.retreat_distance - rt.cfg.motion.reach_tolerance
    assert np.linalg.norm(moved) < rt.cfg.release.retreat_distance + 2 * rt.cfg.motion.reach_tolerance


def test_release_backs_out_at_its_retreat_speed():
    """At a move's speed (1 cm a decision) the Gen3's open fingers swung into a bottle just let
    go and tipped it out of the box; the retreat goes at ``release.retreat_speed``."""
    rt = _runtime()
    steps = []
    rt.on_step = lambda r: steps.append(r.robot.site_pose()[0])
    ok, _ = rt.open_gripper("target")
    rel = rt.cfg.release
    retreat = steps[-int(np.ceil(rel.retreat_distance / rel.retreat_speed)):]  # after the opening's decisions
    speeds = np.linalg.norm(np.diff(retreat, axis=0), axis=1)
    assert ok and rel.retreat_speed < rt.cfg.motion.move_speed
    assert speeds.max() < 2.0 * rel.retreat_speed  # min-jerk: the peak is 1.9x the mean
    assert np.linalg.norm(steps[-1] - steps[-len(retreat)]) > 0.5 * rel.retreat_distance


@pytest.mark.slow
def test_a_bottle_let_go_in_the_box_stays_there_while_the_gen3_backs_out():
    """Deploy seed 2007 (clear-and-place, 5 obstacles): with the skills of 8264928 every
    operator succeeded and the bottle lay off the table at the end, tipped out of the box as
    the hand backed out at 1 cm a decision; at release.retreat_speed it stayed in the box. With
    the top weights of 9bb5657 the episode runs otherwise, and none of 48 other seeds (0-3, 5-9,
    1000-1009, 2000-2009 but 2007, 3000-3009, 4000-4009) fails at 1 cm and succeeds at the retreat's
    speed (searched at c53899c; 4002 loses its bottle at both): this
    episode now checks that the bottle stays, and the retreat's speed is checked by
    ``test_release_backs_out_at_its_retreat_speed``."""
    from vdemo.deploy.episode import run_episode
    from vdemo.deploy_config import compose_deploy_config

    args = ["task=clear_and_place", "robot=gen3_2f85", "obstacles=5", "seed=2007"]
    assert run_episode(compose_deploy_config(args))["success"]


def test_release_fails_when_the_object_rises_with_the_hand():
    rt = _runtime()
    heights = iter([0.05, 0.05 + 2 * rt.cfg.release.rise_limit])
    real = rt.object_xyz
    rt.object_xyz = lambda name: np.array([*real(name)[:2], next(heights)])
    ok, reason = rt.open_gripper("target")
    assert not ok and reason == "object rose with the hand"


def test_an_object_let_go_over_the_disposal_point_has_not_risen_with_the_hand():
    """Bug: the held height was read once the hand had opened, when an obstacle dropped off the
    table was already at the floor; settling 3 cm higher there, it failed the release (traced:
    4 of the Gen3's 50 clear-and-place episodes)."""
    import itertools

    rt = _runtime()
    opened, real_grip, real_xyz = [], rt._grip, rt.object_xyz
    rt._grip = lambda close: opened.append(close) or real_grip(close)
    floor = itertools.chain([-0.74], itertools.repeat(-0.71))  # at the floor, then settled
    rt.object_xyz = lambda name: np.array([*real_xyz(name)[:2], next(floor) if opened else 0.23])
    ok, reason = rt.open_gripper("target")
    assert ok, reason


def test_carries_run_with_the_noslip_pass_and_the_skills_without():
    rt = _runtime()
    seen = set()
    rt.on_step = lambda r: seen.add(int(r.model.opt.noslip_iterations))
    rt.move_to("far")
    assert seen == {0}  # an empty hand: the training physics
    rt.held = "target"
    seen.clear()
    rt.move_to("far")
    assert seen == {rt.cfg.motion.carry_noslip_iterations} and rt.cfg.motion.carry_noslip_iterations > 0
    assert rt.model.opt.noslip_iterations == 0  # restored for the skill that follows


@pytest.mark.slow
def test_pick_up_that_stays_closed_on_nothing_fails_early():
    rt = _runtime()
    rt.policies = {"pickUp": Hold(close=True)}  # closes at once, far above the object
    outcome = rt.run_operator(("pickUp", "top", "target"))
    assert not outcome.success and outcome.reason == "closed on nothing"
    assert outcome.decisions < rt.cfg.pick.steps  # ended by the monitor, not the step limit
    rt = _runtime()
    rt.policies = {"pickUp": Hold(close=True)}
    rt.cfg.pick.miss_patience = 0  # off: the step limit ends it
    outcome = rt.run_operator(("pickUp", "top", "target"))
    assert not outcome.success and outcome.reason == "step limit"


@pytest.mark.slow
def test_pick_and_place_run_at_the_training_step_limits(monkeypatch):
    from vdemo.deploy import runtime
    from vdemo.deploy.episode import make_policies, run_episode

    built = []

    class Recording(runtime.SkillAdapter):
        def __init__(self, *args, **kw):
            super().__init__(*args, **kw)
            built.append((kw["layout"], self.max_t, self.max_r))

    monkeypatch.setattr(runtime, "SkillAdapter", Recording)
    cfg = compose_deploy_config(["task=pick_and_place", "object=cylinder", "mode=top", "policy=scripted"])
    policies = make_policies(cfg, 0)
    result = run_episode(cfg, policies=policies)
    r = load_config([]).env.action  # the packaged skills' training step limits
    assert ("grasp", r.max_translation, np.deg2rad(r.max_rotation_deg)) in built
    assert ("place", r.max_translation, np.deg2rad(r.max_rotation_deg)) in built
    assert result["success"], [(o.step, o.reason) for o in result["outcomes"]]


def test_the_hover_over_a_cell_clears_the_tallest_object_under_the_hand():
    """A move to a cell hovers as high as pickUp would start over its object (bug: the
    2F-85's rigid fingers landed on a 0.2 m bottle's cap at the 0.2 m approach height)."""
    rt = _runtime()
    low = rt._hover_height(np.array([0.45, -0.15]))  # nothing there
    assert low == rt.cfg.motion.approach_height
    spec = rt.objects["target"]
    top = rt.object_xyz("target")[2] + spec.half_extents[2]
    rt.cfg.motion.approach_height = float(top)  # as if the object stood as tall as the approach height
    xy = rt.object_xyz("target")[:2]
    assert rt._hover_height(xy) == pytest.approx(top + rt.cfg.pick.approach_clearance)  # where pickUp starts
    rt.robot.reach_error = lambda p, q: 1.0  # out of the arm's reach so high: the fingertips just clear it
    assert rt._hover_height(xy) == pytest.approx(top + rt.robot.tip_reach + rt.cfg.motion.reach_tolerance)


def test_a_carry_keeps_the_hand_orientation_where_reachable_and_else_faces_away_from_the_base(monkeypatch):
    from vdemo import geometry as geo

    rt = _runtime()
    keep = rt._hand_quat()
    pos = np.array([0.475, 0.35, 0.25])
    monkeypatch.setattr(rt.robot, "reach_error", lambda p, q: 0.0)
    assert np.allclose(rt._reachable_carry_quat(pos), keep)
    monkeypatch.setattr(rt.robot, "reach_error", lambda p, q: 0.05)  # out of reach as it is
    side = np.array([0.0, -0.9, -0.44]) / np.linalg.norm([0.0, -0.9, -0.44])  # a side grasp's hand, facing -y
    monkeypatch.setattr(rt.robot, "approach_axis", lambda: side)
    q = rt._reachable_carry_quat(pos)
    turned = geo.quat_to_mat(geo.quat_mul(q, geo.quat_conj(keep))) @ side
    assert np.degrees(np.arctan2(turned[1], turned[0])) == pytest.approx(np.degrees(np.arctan2(0.35, 0.475)), abs=0.1)
    assert turned[2] == pytest.approx(side[2])  # the tilt, and so the held object, unchanged


def test_the_reach_error_is_small_where_the_hand_is_and_large_out_of_reach():
    rt = _runtime()
    pos = rt.robot.site_pose()[0]
    assert rt.robot.reach_error(pos, rt._hand_quat()) < 1e-3
    assert rt.robot.reach_error(pos + np.array([1.5, 0.0, 0.0]), rt._hand_quat()) > 0.3


def test_a_move_turns_the_hand_before_it_goes_down():
    """From a tilted hand (the Gen3's home is level), the turn to pointing down ends before
    the descent starts (bug: turning on the way down swung the fingers into a glass)."""
    from vdemo import geometry as geo

    rt = _runtime()
    tilted = geo.quat_mul(geo.axis_angle_quat([1, 0, 0], np.radians(60)), rt.down_quat())
    start = np.array([0.55, -0.1, 0.35])
    assert rt.move_to_pose(start, tilted)
    seen = []
    rt.on_step = lambda r: seen.append((r.robot.site_pose()[0][2], np.degrees(
        2 * np.arccos(min(1.0, abs(float(np.dot(r._hand_quat(), r.down_quat()))))))))
    ok, _ = rt.move_to("far")
    assert ok
    turning = [z for z, angle in seen if angle > 2 * rt.cfg.motion.turn_tolerance_deg]
    assert turning and min(turning) > start[2] - 0.01
    assert seen[-1][0] == pytest.approx(rt.cfg.motion.approach_height, abs=0.01)


def test_a_side_pickup_starts_toward_the_base_with_its_closing_axis_across_the_line():
    from vdemo import geometry as geo

    rt = _runtime()
    centre = rt.object_xyz("target")[:2]
    radial = centre / np.linalg.norm(centre)
    xy, q = rt._side_start("target", 0.08)
    assert np.allclose(xy, centre - 0.08 * radial)
    R = geo.quat_to_mat(geo.quat_mul(q, geo.quat_conj(rt._hand_quat()))) @ geo.quat_to_mat(rt.robot.train_frame_quat())
    assert abs(R[:2, 0] @ radial) < 1e-6  # the closing axis across the line to the base
    assert np.degrees(np.arccos(np.clip(R[:, 0] @ geo.quat_to_mat(rt.robot.train_frame_quat())[:, 0], -1, 1))) <= 90.0


def test_a_side_pickup_starts_on_a_side_from_which_the_arm_reaches_a_level_grasp(monkeypatch):
    rt = _runtime()
    centre, q = rt.object_xyz("target")[:2], rt._hand_quat()
    d, across = rt.cfg.pick.side_from_front, rt._across_closing()
    for errors, expected in (([0.0, 0.05], centre - d * across[0]), ([0.05, 0.0], centre - d * across[1])):
        monkeypatch.setattr(rt, "_level_side_errors", lambda obj, e=errors: e)
        for side in across:  # wherever the hand is
            start, quat = rt._side_pickup_start("target", centre + 0.04 * side, q)
            assert np.allclose(start, expected) and np.allclose(quat, q)  # the hand's yaw kept
    # reached from both sides: on the hand's side, the one the plan's move chose (bug: the hand
    # stayed one cell beside the object, and the skill went round to the other side)
    monkeypatch.setattr(rt, "_level_side_errors", lambda obj: [0.0, 0.0])
    for i, side in enumerate(across):
        start, quat = rt._side_pickup_start("target", centre - 0.04 * side, q)
        assert np.allclose(start, centre - d * across[i]) and np.allclose(quat, q)
    monkeypatch.setattr(rt, "_level_side_errors", lambda obj: [0.05, 0.05])
    start, quat = rt._side_pickup_start("target", np.array([0.3, 0.2]), q)
    base_xy, base_q = rt._side_start("target", d)
    assert np.allclose(start, base_xy) and np.allclose(quat, base_q)  # from neither: toward the base


def test_the_planner_is_told_the_side_the_arm_cannot_grasp_from(monkeypatch):
    """From the hover over the cell on each side (where a plan's move leaves the hand): a side
    is unreachable when the level grasp from it fails and the other's does not; cached per
    object position."""
    rt = _runtime()
    calls = []

    def errors(obj, body_quat=None, start=None):
        calls.append(start)
        across = rt._across_closing(body_quat)
        return [0.0 if a[1] > 0 else 0.05 for a in across]  # only the approach toward +y: from the right

    monkeypatch.setattr(rt, "_level_side_errors", errors)
    assert rt.unreachable_sides("target") == frozenset({"left"})
    assert len(calls) == 2 and rt.unreachable_sides("target") == frozenset({"left"}) and len(calls) == 2
    rt._unreachable.clear()
    monkeypatch.setattr(rt, "_level_side_errors", lambda obj, body_quat=None, start=None: [0.05, 0.05])
    assert rt.unreachable_sides("target") == frozenset()  # from neither: the runtime starts toward the base


def test_the_level_side_check_turns_the_hand_level_toward_each_side(monkeypatch):
    from vdemo import geometry as geo

    rt = _runtime()
    asked = []
    monkeypatch.setattr(rt.robot, "reach_error", lambda p, q, start=None: asked.append((p, q)) or 0.0)
    assert rt._level_side_errors("target") == [0.0, 0.0]
    closing = geo.quat_to_mat(rt.robot.train_frame_quat())[:, 0]
    for (p, q), approach in zip(asked, rt._across_closing()):
        assert np.allclose(p, rt.object_xyz("target"))
        assert np.allclose(rt.robot.approach_axis_of(q), [approach[0], approach[1], 0.0], atol=1e-6)
        turned_closing = geo.quat_to_mat(q) @ geo.quat_to_mat(geo.quat_mul(geo.quat_conj(rt._hand_quat()),
                                                                          rt.robot.train_frame_quat()))[:, 0]
        assert np.allclose(turned_closing, closing, atol=1e-6)  # turned about the closing axis


def test_goal_joints_reach_a_pose_on_the_robot_alone_and_say_when_out_of_reach():
    rt = _runtime()
    robot = rt.robot
    pos, quat = robot.site_pose()[0] + np.array([-0.1, 0.15, -0.1]), rt._hand_quat()
    before = rt.data.qpos[robot.ids.arm_qpos].copy()
    (joints, err), _ = robot.goal_joints(pos, quat)
    assert err < 1e-3
    assert np.array_equal(rt.data.qpos[robot.ids.arm_qpos], before)  # nothing in the scene moved
    q = robot._q_home.copy()
    q[robot._ik_arm] = joints
    cfg = mink.Configuration(robot.ik_model, q)
    assert np.linalg.norm(cfg.get_transform_frame_to_world("vdemo_ee", "site").translation() - pos) < 1e-3
    assert robot.goal_joints(pos + np.array([1.5, 0.0, 0.0]), quat)[0][1] > 0.3


def test_the_predicted_line_is_what_the_ik_then_does():
    rt = _runtime()
    robot, dt = rt.robot, rt.control_timestep
    start, quat = robot.site_pose()[0], rt._hand_quat()
    targets = [(start + np.array([0.0, -0.004 * i, -0.002 * i]), quat) for i in range(1, 40)]
    before = robot.ik_joints()
    predicted = robot.predict_line(targets, dt)
    assert np.array_equal(robot.ik_joints(), before)  # predicting moved nothing
    for p, q in targets:
        err = robot.solve_ik(p, q, dt)
    assert err == pytest.approx(predicted, abs=1e-12)


def test_a_move_the_ik_reaches_by_itself_is_not_guided(monkeypatch):
    rt = _runtime()
    guides = []
    guide = rt._guide
    monkeypatch.setattr(rt, "_guide", lambda *a: guides.append(guide(*a)) or guides[-1])
    ok, reason = rt.move_to("far")
    assert ok, reason
    assert guides and all(postures is None for postures, _ in guides)


def test_a_move_the_ik_would_stall_on_is_led_to_the_joints_of_its_goal(monkeypatch):
    rt = _runtime()
    robot = rt.robot
    predict = robot.predict_line
    # the line alone stalls (as a joint at its limit would make it); a guided one reaches
    monkeypatch.setattr(robot, "predict_line", lambda t, dt, postures=None, cost=None, **k: (
        1.0 if postures is None else predict(t, dt, postures, cost, **k)))
    solves = []
    solve = robot.solve_ik
    monkeypatch.setattr(robot, "solve_ik", lambda *a, **k: solves.append(k.get("posture")) or solve(*a, **k))
    ok, reason = rt.move_to("far")
    assert ok, reason
    assert solves and all(p is not None and len(p) == len(robot.ids.arm_qpos) for p in solves)

    rt = _runtime()
    rt.cfg.motion.guided_moves = False
    monkeypatch.setattr(rt.robot, "predict_line", lambda *a, **k: 1.0)
    solves.clear()
    solve = rt.robot.solve_ik
    monkeypatch.setattr(rt.robot, "solve_ik", lambda *a, **k: solves.append(k.get("posture")) or solve(*a, **k))
    assert rt.move_to("far")[0]
    assert solves and all(p is None for p in solves)


def test_a_stalled_carry_that_lost_the_object_says_it_dropped(monkeypatch):
    rt = _runtime()
    rt.held = "target"
    adr = rt.model.jnt_qposadr[rt.model.body_jntadr[mujoco.mj_name2id(rt.model, mujoco.mjtObj.mjOBJ_BODY, "target")]]

    def thrown(pos, quat, max_decisions=200, speed=None):
        rt.data.qpos[adr] += 0.1  # the object leaves the hand while the arm stalls
        mujoco.mj_forward(rt.model, rt.data)
        return False

    monkeypatch.setattr(rt, "move_to_pose", thrown)
    assert rt.move_to("far") == (False, "dropped during the carry")
    assert rt.held is None


@pytest.mark.slow
def test_the_gen3_reaches_the_far_corner_from_home_led_to_its_goal_joints(monkeypatch):
    """Traced (clear-and-place, 5 obstacles, seed 3005): from home the Gen3's straight line to
    the far corner stalled 11 mm short with a wrist joint near its limit."""
    from vdemo.deploy.episode import run_episode

    guided = []
    guide = Runtime._guide

    def record(self, *a):
        postures, cost = guide(self, *a)
        guided.append(postures is not None)
        return postures, cost

    monkeypatch.setattr(Runtime, "_guide", record)
    monkeypatch.setattr(Runtime, "unreachable_sides", lambda self, obj: frozenset())  # the plan of the trace
    cfg = compose_deploy_config(["task=clear_and_place", "robot=gen3_2f85", "obstacles=5", "seed=3005"])
    result = run_episode(cfg)
    assert any(guided), "no line stalls any more: this test no longer tests the guidance"
    assert result["outcomes"][0].step == "move(home, c6_0)" and result["outcomes"][0].success
