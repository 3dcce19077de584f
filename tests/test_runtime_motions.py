import mujoco
import numpy as np
from test_grasp_yaw import _scene

from vdemo.config import load_config
from vdemo.envs.objects import sample_object
from vdemo.planning.abstraction import Grid
from vdemo.planning.deploy import compose_deploy_config
from vdemo.planning.runtime import Runtime


def _runtime():
    cyl = sample_object("cylinder", np.random.default_rng(0), load_config([]).env.world)
    robot, model, data = _scene([("target", cyl, (0.6, 0.15))])
    mujoco.mj_step(model, data, 20)
    cfg = compose_deploy_config(["task=pick_and_place"]).runtime
    rt = Runtime(cfg, robot, model, data, Grid(cell=0.04, x=(0.4, 0.7), y=(-0.2, 0.2)), {"target": cyl}, (0.5, -0.25), {})
    rt.locations = {"far": (0.45, -0.15)}
    return rt


def _decisions(rt, op):
    n = [0]
    rt.on_step = lambda _: n.__setitem__(0, n[0] + 1)
    ok, _ = op()
    return ok, n[0]


def test_a_held_object_is_carried_slower_than_an_empty_hand_moves():
    rt = _runtime()
    ok, empty = _decisions(rt, lambda: rt.op_move("home", "far"))
    assert ok
    rt = _runtime()
    rt.held = "target"  # bookkeeping only: the carry speed follows what the runtime holds
    ok, carried = _decisions(rt, lambda: rt.op_move("home", "far"))
    assert ok
    ratio = rt.cfg.move_speed / rt.cfg.carry_speed
    assert carried > 0.8 * ratio * empty


def test_a_turn_in_place_takes_as_long_as_the_turn_speed_asks_and_arrives():
    from vdemo.envs import geometry as geo

    rt = _runtime()
    q = geo.quat_mul(geo.axis_angle_quat([0, 0, 1], np.deg2rad(60)), rt._hand_quat())
    pos, _ = rt.robot.site_pose()
    ok, n = _decisions(rt, lambda: (rt.move_to_pose(pos, q), ""))
    assert ok and n >= 60 / rt.cfg.turn_speed_deg
    err = 2 * np.rad2deg(np.arccos(min(1.0, abs(float(np.dot(rt._hand_quat(), q))))))
    assert err <= rt.cfg.turn_tolerance_deg
