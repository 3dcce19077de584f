"""A person at the recorder: the ``Frontend`` that runs the teleoperation window.

It draws every step of whichever env the recorder runs (top and side grasps have their own),
paces decisions in real time, gives the device its held keys, and turns command keys into
the recorder's decisions (keep, discard, redo, stop) and into grip, pause, camera and help
toggles. The overlay shows the task, grasp type, episode k of n, time left, grip, G and the
episode's outcome as it happens; the ghost shows the commanded pose.
"""

from __future__ import annotations

import time

import numpy as np

from vdemo.collectors import keys
from vdemo.collectors.devices import KeyboardOperator, SpaceMouseOperator
from vdemo.collectors.recorder import KEEP, QUIT, Frontend
from vdemo.collectors.teleop_window import Overlay, TeleopWindow

DECISIONS = {"keep": KEEP, "discard": "discard", "redo": "redo", "quit": QUIT}


class PersonFrontend(Frontend):
    def __init__(self, cfg, window: TeleopWindow | None = None):
        self.cfg, t = cfg, cfg.demos.teleop
        self.device = cfg.demos.operator
        self.window = window or TeleopWindow(width=t.width, height=t.height, camera=t.camera)
        self.dt = float(cfg.env.physics.control_timestep)
        self._operators: dict[str, object] = {}
        self.op = None
        self.env = None
        self._decision = ""
        self.paused = False
        self.show_help = True
        self.message = ""
        self.episode = ("", 0, 0, 0)
        self.steps = 0
        self._next = 0.0

    # ---- the recorder's side ---------------------------------------------------------
    def operator(self, cfg, task, seed):
        if task not in self._operators:
            max_t = float(cfg.env.action.max_translation)
            max_r = float(np.deg2rad(cfg.env.action.max_rotation_deg))
            lead = float(cfg.demos.teleop.lead)
            if self.device == "keyboard":
                self._operators[task] = KeyboardOperator(lambda: self.window.held(keys.watched_keys()),
                                                         task, max_t, max_r, lead)
            else:
                self._operators[task] = SpaceMouseOperator(task, max_t, max_r, lead)
        self.op = self._operators[task]
        return self.op

    def begin(self, kind, index, total, seed) -> None:
        self.episode = (kind, index, total, seed)
        if self._decision != QUIT:
            self._decision = ""
        self.message = ""

    def on_reset(self, env) -> None:
        self.env, self.steps = env, 0
        self._next = time.perf_counter()
        self._frame()

    def on_step(self, env) -> None:
        self.env = env
        self.steps += 1
        self._frame()
        while self.paused and not self._decision:
            self._frame()

    def decision(self) -> str:
        return self._decision

    def end(self, env, message: str) -> None:
        self.env, self.message = env, message
        until = time.perf_counter() + float(self.cfg.demos.teleop.banner_seconds)
        self._frame()
        while time.perf_counter() < until and self._decision != QUIT:
            self._frame()

    def close(self) -> None:
        self.window.close()

    # ---- the window's side -----------------------------------------------------------
    def _frame(self) -> None:
        """Handle keys, wait for the decision's real time, draw."""
        for key in self.window.poll():
            self._command(keys.command(key))
        if self.window.closed:
            self._decision = QUIT
        # real time: one decision per control timestep (a pause or a banner waits as long)
        self._next += self.dt if self.cfg.demos.teleop.real_time or self.paused or self.message else 0.0
        now = time.perf_counter()
        if self._next > now:
            time.sleep(self._next - now)
        else:  # drawing is slower than real time: do not try to catch up
            self._next = now
        if self.window.closed:
            return
        ph = self.env.dm_physics
        ghost = (self.op.ctrl.pos, self.op.ctrl.quat) if self.op is not None else None
        self.window.draw(ph.model.ptr, ph.data.ptr, ghost, self.overlay())

    def _command(self, cmd: str | None) -> None:
        if cmd is None:
            return
        if cmd in DECISIONS:
            self._decision = self._decision or DECISIONS[cmd]
        elif cmd == "grip" and self.op is not None:
            self.op.toggle_grip()
        elif cmd == "pause":
            self.paused = not self.paused
        elif cmd == "help":
            self.show_help = not self.show_help
        elif cmd == "camera_next":
            self.window.next_camera()
        elif cmd.startswith("camera_"):
            self.window.set_camera(cmd.removeprefix("camera_"))

    def overlay(self) -> Overlay:
        task = self.env.dm_task
        kind, index, total, seed = self.episode
        left_time = max(self.cfg.task.max_steps - self.steps, 0) * self.dt
        if task.success:
            status = "SUCCESS"
        elif task.failure:
            status = f"FAILED: {task.failure}"
        else:
            status = "PAUSED" if self.paused else "running"
        grip = "CLOSED" if self.op is not None and self.op.ctrl.grip else "open"
        rows = [("task", self.cfg.task.name + (f", {kind} grasp" if self.cfg.task.name == "grasp" else "")),
                ("episode", f"{index + 1} of {total}  (seed {seed})"), ("time left", f"{left_time:4.1f} s"),
                ("grip", grip), ("G", "1 grasped" if task.g_signal else "0"), ("status", status),
                ("camera", self.window.camera_name)]
        banner = self.message or ("PAUSED - P resumes" if self.paused else "")
        return Overlay(left="\n".join(r[0] for r in rows), right="\n".join(r[1] for r in rows),
                       banner=banner, help=keys.SCREEN_HELP if self.show_help else "H: keys")
