"""The teleoperation window: a GLFW window that renders an env's MuJoCo scene with a ghost
of the commanded pose, world axes at the ghost, an overlay of text, switchable cameras and
mouse orbit, and reports which keys are held.

Written on GLFW and MuJoCo's own renderer (``mjv_updateScene`` / ``mjr_render`` /
``mjr_overlay``) rather than on ``mujoco.viewer``: that viewer reports key presses only
(no held state, no releases), binds most letters to its own shortcuts, and stays bound to
the model it was launched with, so a person could neither hold a key to move nor follow a
second env.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from vdemo import geometry as geo
from vdemo.robots.floating_gripper import NAMES

# free-camera presets over the table: (azimuth, elevation, distance, lookat)
CAMERAS = {
    "front": (90.0, -22.0, 0.75, (0.0, 0.0, 0.1)),
    "side": (180.0, -22.0, 0.75, (0.0, 0.0, 0.1)),
    "top": (90.0, -89.0, 0.9, (0.0, 0.0, 0.0)),
}
GHOST_RGBA = (0.3, 1.0, 0.4, 0.25)
AXIS_RGBA = {"+x": (0.9, 0.15, 0.15, 1.0), "+y": (0.15, 0.8, 0.15, 1.0), "+z": (0.2, 0.35, 1.0, 1.0)}


class WindowError(ValueError):
    """No window can be opened (no display, no OpenGL)."""


@dataclass
class Overlay:
    """Text drawn over the scene: a two-column table top left, a banner top centre, the
    key map bottom left."""

    left: str = ""
    right: str = ""
    banner: str = ""
    help: str = ""


class TeleopWindow:
    def __init__(self, title: str = "vdemo teleoperation", width: int = 1024, height: int = 720,
                 camera: str = "front"):
        import glfw

        self._glfw = glfw
        if not glfw.init():
            raise WindowError("cannot open a window: no display (is DISPLAY set? a person's "
                              "teleoperation needs a screen; on a server run it under Xvfb)")
        glfw.window_hint(glfw.SAMPLES, 0)  # multisampling costs 5x under software OpenGL
        self.window = glfw.create_window(width, height, title, None, None)
        if not self.window:
            glfw.terminate()
            raise WindowError("cannot open a window: GLFW could not create an OpenGL context")
        glfw.make_context_current(self.window)
        glfw.swap_interval(0)
        self.pressed: list[str] = []
        self._names = {getattr(glfw, k): k[4:] for k in dir(glfw) if k.startswith("KEY_")}
        self._codes = {v: k for k, v in self._names.items()}
        self._drag: str | None = None
        self._cursor = (0.0, 0.0)
        glfw.set_key_callback(self.window, self._on_key)
        glfw.set_mouse_button_callback(self.window, self._on_button)
        glfw.set_cursor_pos_callback(self.window, self._on_cursor)
        glfw.set_scroll_callback(self.window, self._on_scroll)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera_name = ""
        self.set_camera(camera)
        self.option = mujoco.MjvOption()
        self._model = None
        self.scene = self.context = None

    # ---- input ---------------------------------------------------------------------
    def _on_key(self, window, key, scancode, action, mods) -> None:
        if action == self._glfw.PRESS and key in self._names:
            self.pressed.append(self._names[key])

    def _on_button(self, window, button, action, mods) -> None:
        glfw = self._glfw
        if action == glfw.RELEASE:
            self._drag = None
        elif button == glfw.MOUSE_BUTTON_LEFT:
            self._drag = "rotate"
        elif button == glfw.MOUSE_BUTTON_RIGHT:
            self._drag = "move"

    def _on_cursor(self, window, x, y) -> None:
        dx, dy = x - self._cursor[0], y - self._cursor[1]
        self._cursor = (x, y)
        if self._drag and self._model is not None:
            action = (mujoco.mjtMouse.mjMOUSE_ROTATE_V if self._drag == "rotate"
                      else mujoco.mjtMouse.mjMOUSE_MOVE_V)
            height = max(self._glfw.get_window_size(window)[1], 1)
            mujoco.mjv_moveCamera(self._model, action, dx / height, dy / height, self.scene, self.camera)
            self.camera_name = "free"

    def _on_scroll(self, window, dx, dy) -> None:
        if self._model is not None:
            mujoco.mjv_moveCamera(self._model, mujoco.mjtMouse.mjMOUSE_ZOOM, 0, -0.05 * dy, self.scene, self.camera)
            self.camera_name = "free"

    def poll(self) -> list[str]:
        """Process window events; the keys pressed since the last poll, in order."""
        self._glfw.poll_events()
        pressed, self.pressed = self.pressed, []
        return pressed

    def held(self, names) -> set[str]:
        return {n for n in names if self._glfw.get_key(self.window, self._codes[n]) == self._glfw.PRESS}

    @property
    def closed(self) -> bool:
        return bool(self._glfw.window_should_close(self.window))

    # ---- view ----------------------------------------------------------------------
    def set_camera(self, name: str) -> None:
        if name not in CAMERAS:
            raise ValueError(f"camera {name!r}: choose one of {', '.join(CAMERAS)}")
        azimuth, elevation, distance, lookat = CAMERAS[name]
        self.camera.azimuth, self.camera.elevation, self.camera.distance = azimuth, elevation, distance
        self.camera.lookat[:] = lookat
        self.camera_name = name

    def next_camera(self) -> None:
        names = list(CAMERAS)
        i = names.index(self.camera_name) + 1 if self.camera_name in names else 0
        self.set_camera(names[i % len(names)])

    def _bind(self, model) -> None:
        """A scene and a render context for this model (a new env brings a new model)."""
        if model is self._model:
            return
        if self.context is not None:
            self.context.free()
        self.scene = mujoco.MjvScene(model, maxgeom=2000)
        self.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0  # software OpenGL: 5x faster
        self.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        self.context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        self._model = model

    def draw(self, model, data, ghost: tuple[np.ndarray, np.ndarray] | None, overlay: Overlay) -> None:
        """Render one frame: the scene, the ghost (end-effector position, gripper quaternion)
        and the overlay."""
        self._bind(model)
        mujoco.mjv_updateScene(model, data, self.option, None, self.camera, mujoco.mjtCatBit.mjCAT_ALL, self.scene)
        if ghost is not None:
            add_ghost(self.scene, model, data, *ghost)
        width, height = self._glfw.get_framebuffer_size(self.window)
        viewport = mujoco.MjrRect(0, 0, width, height)
        mujoco.mjr_render(viewport, self.scene, self.context)
        font = mujoco.mjtFont
        if overlay.left or overlay.right:
            mujoco.mjr_overlay(font.mjFONT_NORMAL, mujoco.mjtGridPos.mjGRID_TOPLEFT, viewport,
                               overlay.left, overlay.right, self.context)
        if overlay.banner:
            mujoco.mjr_overlay(font.mjFONT_BIG, mujoco.mjtGridPos.mjGRID_TOP, viewport, overlay.banner, None, self.context)
        if overlay.help:
            mujoco.mjr_overlay(font.mjFONT_NORMAL, mujoco.mjtGridPos.mjGRID_BOTTOMLEFT, viewport,
                               overlay.help, None, self.context)
        self._glfw.swap_buffers(self.window)

    def close(self) -> None:
        if self.window is not None:
            if self.context is not None:
                self.context.free()
                self.context = None
            self._glfw.destroy_window(self.window)
            self.window = None
            self._glfw.terminate()


def _gripper_geoms(model) -> list[int]:
    base = model.body(NAMES.base).id
    bodies = {b for b in range(model.nbody) if _descends(model, b, base)}
    return [g for g in range(model.ngeom) if model.geom_bodyid[g] in bodies
            and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX]


def _descends(model, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = model.body_parentid[body]
    return False


def add_ghost(scene, model, data, ee_pos: np.ndarray, quat: np.ndarray) -> None:
    """A translucent copy of the gripper's boxes moved from the end effector's pose to the
    commanded one, with world axes (+x red, +y green, +z blue) drawn from it."""
    site = model.site("ee_site").id
    ee, ee_rot = data.site_xpos[site], data.site_xmat[site].reshape(3, 3)
    rot = geo.quat_to_mat(quat)
    for g in _gripper_geoms(model):
        if scene.ngeom >= scene.maxgeom:
            return
        rel_pos = ee_rot.T @ (data.geom_xpos[g] - ee)
        rel_rot = ee_rot.T @ data.geom_xmat[g].reshape(3, 3)
        mujoco.mjv_initGeom(scene.geoms[scene.ngeom], mujoco.mjtGeom.mjGEOM_BOX, model.geom_size[g],
                            ee_pos + rot @ rel_pos, (rot @ rel_rot).flatten(), np.array(GHOST_RGBA, np.float32))
        scene.ngeom += 1
    for i, (label, rgba) in enumerate(AXIS_RGBA.items()):
        if scene.ngeom >= scene.maxgeom:
            return
        tip = np.array(ee_pos, np.float64) + 0.06 * np.eye(3)[i]
        geom = scene.geoms[scene.ngeom]
        mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_ARROW, np.zeros(3), np.zeros(3), np.eye(3).flatten(),
                            np.array(rgba, np.float32))
        mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_ARROW, 0.003, np.asarray(ee_pos, np.float64), tip)
        geom.label = label
        scene.ngeom += 1
