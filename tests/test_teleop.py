"""A person's teleoperation: the key map, the velocity devices, the recorder's decisions
(keep, discard, redo, stop), and the keyboard recorder driven under Xvfb as a person would."""

import sys
import types

import numpy as np
import pytest
import torch

from vdemo import geometry as geo
from vdemo.collectors import keys
from vdemo.collectors.devices import DeviceError, KeyboardOperator, SpaceMouseOperator
from vdemo.collectors.recorder import DISCARD, KEEP, QUIT, REDO, Frontend, plan_episodes, record
from vdemo.config import ConfigError, load_config, validate
from vdemo.envs.observations import GRASP_LAYOUT

M_P, M_THETA = 0.005, np.deg2rad(1.0)


def test_held_keys_give_a_unit_velocity_and_command_keys_are_their_own():
    d, yaw, roll, speed = keys.held_motion({"W", "A"})
    assert np.allclose(d, [2 ** -0.5, 2 ** -0.5, 0]) and yaw == roll == 0 and speed == 1
    d, *_ = keys.held_motion({"W", "S", "R"})
    assert np.allclose(d, [0, 0, 1])
    _, yaw, roll, speed = keys.held_motion({"Q", "X", "LEFT_SHIFT"})
    assert (yaw, roll, speed) == (1, -1, keys.SLOW_FACTOR)
    assert not set(keys.COMMAND_KEYS) & set(keys.watched_keys())
    assert keys.command("BACKSPACE") == "discard" and keys.command("DELETE") == "redo" and keys.command("W") is None


def observation(ee):
    obs = np.zeros(GRASP_LAYOUT.size, np.float32)
    obs[GRASP_LAYOUT.slice("ee_pos")] = ee
    return obs


def test_keyboard_operator_moves_at_the_env_limits_while_held_and_waits_for_a_stopped_gripper():
    held = set()
    op = KeyboardOperator(lambda: held, "grasp", M_P, M_THETA, lead=0.02)
    op.reset(observation([0, 0, 0.2]), np.array([0, 0, 0.2, 1, 0, 0, 0]))
    held |= {"F"}
    ee = np.array([0, 0, 0.2])
    for _ in range(3):  # the gripper follows
        ee = op(observation(ee), None).pos.copy()
    assert np.allclose(ee, [0, 0, 0.2 - 3 * M_P])
    for _ in range(20):  # the gripper rests on something at 0.19: the command stays 2 cm ahead
        ctrl = op(observation([0, 0, 0.19]), None)
    assert np.allclose(ctrl.pos, [0, 0, 0.17])
    held.clear()
    assert np.allclose(op(observation([0, 0, 0.19]), None).pos, [0, 0, 0.17])  # released: stays
    held |= {"Q", "LEFT_SHIFT"}
    ctrl = op(observation([0, 0, 0.17]), None)
    assert np.rad2deg(geo.quat_angle(ctrl.quat)) == pytest.approx(0.25)
    assert not ctrl.grip
    op.toggle_grip()
    assert op(observation([0, 0, 0.17]), None).grip


def fake_spacemouse(monkeypatch, states):
    mod = types.SimpleNamespace(open=lambda: True, read=lambda: states.pop(0))
    monkeypatch.setitem(sys.modules, "pyspacemouse", mod)


def test_spacemouse_deflection_is_a_velocity_and_its_button_toggles_once_per_press(monkeypatch):
    def state(x=0.0, z=0.0, yaw=0.0, button=0):
        return types.SimpleNamespace(x=x, y=0.01, z=z, roll=0.0, pitch=0.0, yaw=yaw, buttons=[button])

    fake_spacemouse(monkeypatch, [state(x=1.0, button=1), state(x=0.5, button=1), state(z=-1.0, yaw=1.0)])
    op = SpaceMouseOperator("grasp", M_P, M_THETA, lead=0.05)
    op.reset(observation([0, 0, 0.2]), np.array([0, 0, 0.2, 1, 0, 0, 0]))
    c = op(observation([0, 0, 0.2]), None)
    assert np.allclose(c.pos, [M_P, 0, 0.2]) and c.grip  # y = 0.01 is in the deadzone
    c = op(observation([0, 0, 0.2]), None)
    assert np.allclose(c.pos, [1.5 * M_P, 0, 0.2]) and c.grip  # still held: no second toggle
    c = op(observation([0, 0, 0.2]), None)
    assert c.pos[2] == pytest.approx(0.2 - M_P) and np.rad2deg(geo.quat_angle(c.quat)) == pytest.approx(1.0)


def test_spacemouse_without_package_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "pyspacemouse", None)  # import fails
    with pytest.raises(DeviceError, match="spacemouse"):
        SpaceMouseOperator("grasp", M_P, M_THETA)


class Idle:
    def reset(self, observation, target_pose):
        from vdemo.collectors.teleop import ControllerState

        self.ctrl = ControllerState(np.asarray(target_pose[:3], float), np.asarray(target_pose[3:7], float), False)

    def __call__(self, observation, target_pose):
        return self.ctrl


class Scripted(Frontend):
    """A person's decisions, one per episode, each made after ``after`` steps."""

    def __init__(self, decisions, after=3):
        super().__init__(lambda *a: Idle())
        self.plan, self.after, self.seeds, self.messages = list(decisions), after, [], []

    def begin(self, kind, index, total, seed):
        self.seeds.append(seed)
        self.now, self.steps = (self.plan.pop(0) if self.plan else ""), 0

    def on_step(self, env):
        self.steps += 1

    def decision(self):
        return self.now if self.steps >= self.after else ""

    def end(self, env, message):
        self.messages.append(message)


def test_discard_redo_keep_and_stop_do_what_the_key_map_says(tmp_path):
    from vdemo.collectors.demos import DemoDataset
    from vdemo.envs.make import make_env

    cfg = load_config(["task=grasp", "demos.n=2", "demos.top_fraction=1.0", f"demos.out={tmp_path / 'd'}"])
    front = Scripted([DISCARD, REDO, KEEP, QUIT])
    stats = record(cfg, frontend=front)
    assert front.seeds == [1, 2, 2, 3]  # discard: the next start; redo: the same start again
    assert stats.dropped == {DISCARD: 1, REDO: 1} and stats.attempts == {"top": 1}
    assert stats.kept_early == {"top": 1} and stats.stopped and "stopped by the operator" in stats.summary()
    data = DemoDataset(tmp_path / "d")
    assert len(data) == 1  # the stopped episode is dropped, the kept one stays
    meta = data.meta(0)
    assert (meta["seed"], meta["ended_by"], meta["success"], meta["steps"]) == (2, "operator", False, 3)
    sub = cfg.copy()
    sub.task.grasp_types = ["top"]
    env = make_env(sub)
    env.set_seed(2)
    assert torch.equal(env.reset()["observation"], data.episode(0)["observation"][0])  # the seeded start
    assert "dropped" in front.messages[-1] or "stopped" in front.messages[-1]


def test_one_demo_at_half_top_is_a_top_grasp():
    cfg = load_config(["task=grasp", "demos.n=1", "demos.top_fraction=0.5"])
    assert plan_episodes(cfg) == [("top", 1), ("side", 0)]


def test_teleop_config_names_its_bad_key():
    from vdemo.collectors.teleop_window import CAMERAS
    from vdemo.config import TELEOP_CAMERAS

    assert tuple(CAMERAS) == TELEOP_CAMERAS
    with pytest.raises(ConfigError, match="demos.teleop.camera"):
        validate(load_config(["task=grasp", "demos.teleop.camera=back"]))
    with pytest.raises(ValueError, match="record_demos"):
        from vdemo.collectors.recorder import make_operator

        make_operator(load_config(["task=grasp", "demos.operator=keyboard"]), "grasp", 1)


class FakeWindow:
    """The window's interface without a display: keys pressed at given decisions."""

    camera_name = "front"

    def __init__(self, presses: dict[int, list[str]], close_at: int | None = None):
        self.presses, self.close_at, self.frames, self.models, self.overlays = presses, close_at, 0, [], []

    def poll(self):
        self.frames += 1
        return self.presses.pop(self.frames, [])

    def held(self, names):
        return set()

    @property
    def closed(self):
        return self.close_at is not None and self.frames >= self.close_at

    def draw(self, model, data, ghost, overlay):
        self.models.append(model)
        self.overlays.append(overlay)

    def set_camera(self, name):
        self.camera_name = name

    def next_camera(self):
        pass

    def close(self):
        pass


def test_the_person_frontend_follows_each_env_and_turns_keys_into_decisions(tmp_path, monkeypatch):
    from vdemo.collectors.teleop_session import PersonFrontend

    cfg = load_config(["task=grasp", "demos.operator=spacemouse", "demos.n=2", f"demos.out={tmp_path / 'd'}",
                       "demos.teleop.real_time=false", "demos.teleop.banner_seconds=0"])
    still = types.SimpleNamespace(x=0.0, y=0.0, z=0.0, roll=0.0, pitch=0.0, yaw=0.0, buttons=[0])
    monkeypatch.setitem(sys.modules, "pyspacemouse", types.SimpleNamespace(open=lambda: True, read=lambda: still))
    # top episode: camera 3, ENTER at frame 4; side episode: ENTER at frame 10
    window = FakeWindow({2: ["3"], 4: ["ENTER"], 10: ["ENTER"]})
    stats = record(cfg, frontend=PersonFrontend(cfg, window=window))
    assert stats.kept_early == {"top": 1, "side": 1} and not stats.stopped
    assert len({id(m) for m in window.models}) == 2, "the window follows the side grasps' env too"
    assert window.camera_name == "top"
    first = window.overlays[0]
    assert "top grasp" in first.right and "1 of 1" in first.right and "open" in first.right
    assert any("side grasp" in o.right for o in window.overlays)
    assert any("kept" in o.banner for o in window.overlays)

    place = load_config(["task=place", "demos.operator=keyboard", "demos.n=1", f"demos.out={tmp_path / 'p'}",
                         "demos.teleop.real_time=false", "demos.teleop.banner_seconds=0"])
    window = FakeWindow({30: ["ENTER"]})
    stats = record(place, frontend=PersonFrontend(place, window=window))
    assert stats.kept_early == {"place": 1} and not stats.failures.get("released")
    assert "CLOSED" in window.overlays[0].right, "a place episode starts with the object held"

    cfg.demos.out = str(tmp_path / "e")
    closing = FakeWindow({}, close_at=5)
    stats = record(cfg, frontend=PersonFrontend(cfg, window=closing))
    assert stats.stopped and stats.attempts == {"top": 0} and not (tmp_path / "e").exists()


def test_pause_stops_the_episode_clock_until_resumed(tmp_path):
    from vdemo.collectors.demos import DemoDataset
    from vdemo.collectors.teleop_session import PersonFrontend

    cfg = load_config(["task=grasp", "demos.operator=keyboard", "demos.n=1", "demos.top_fraction=1.0",
                       f"demos.out={tmp_path / 'd'}", "demos.teleop.real_time=false", "demos.teleop.banner_seconds=0"])
    window = FakeWindow({3: ["P"], 8: ["P"], 12: ["ENTER"]})  # frame 1 is the reset's, then one per step
    record(cfg, frontend=PersonFrontend(cfg, window=window))
    assert DemoDataset(tmp_path / "d").meta(0)["steps"] == 6  # 11 frames drawn, 5 of them paused
    assert sum("PAUSED" in o.banner for o in window.overlays) == 5
