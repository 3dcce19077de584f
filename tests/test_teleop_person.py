"""The keyboard recorder driven as a person would: a real window on a virtual display (Xvfb),
keys held and pressed with xdotool, the overlay read back from a screenshot (tesseract), the
window closed the way a window manager's close button does (WM_DELETE_WINDOW)."""

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

ROOT = Path(__file__).resolve().parent.parent
TOOLS = ("Xvfb", "xdotool", "tesseract")
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(any(shutil.which(t) is None for t in TOOLS),
                       reason=f"needs {', '.join(TOOLS)} (.ci/run installs them with apt-get)"),
]
OVERRIDES = [  # the cylinder right under the gripper, so a fixed key sequence grasps it
    "task=grasp", "demos.operator=keyboard", "demos.n=2", "demos.top_fraction=1.0",
    "demos.teleop.banner_seconds=0.3", "env.world.gripper_low=[0,0,0.2]", "env.world.gripper_high=[0,0,0.2]",
    "env.world.object_low=[0,0]", "env.world.object_high=[0,0]",
]


@pytest.fixture
def display():
    read, write = os.pipe()
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", "1280x900x24", "-nolisten", "tcp"],
                            pass_fds=(write,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write)
    number = b""
    while not number.endswith(b"\n"):  # the pipe stays open: Xvfb dies if its write fails
        number += os.read(read, 16)
    yield f":{number.decode().strip()}"
    xvfb.terminate()
    xvfb.wait()
    os.close(read)


def xdotool(env, *args, timeout=60) -> str:
    return subprocess.run(["xdotool", *args], env=env, capture_output=True, text=True, timeout=timeout,
                          check=True).stdout.strip()


def start_recorder(env, overrides, out: Path, tmp: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "scripts/record_demos.py", *overrides, f"demos.out={out}",
                             f"hydra.run.dir={tmp / 'hydra'}"], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def focus_window(env, proc) -> str:
    """The recorder's window, focused as a person's click would."""
    window = find_window(env, proc, "vdemo teleoperation")
    xdotool(env, "windowfocus", "--sync", window)
    return window


def find_window(env, proc, name: str, timeout: float = 60) -> str:
    """The window's id once it is mapped (a search can fail while GLFW makes its helper windows)."""
    until = time.monotonic() + timeout
    while time.monotonic() < until:
        if proc.poll() is not None:
            raise AssertionError(f"the recorder ended before its window appeared:\n{proc.stdout.read()}")
        found = subprocess.run(["xdotool", "search", "--onlyvisible", "--name", name], env=env,
                               capture_output=True, text=True, check=False).stdout.split()
        if found:
            return found[0]
        time.sleep(0.2)
    raise AssertionError(f"no window named {name!r} after {timeout} s")


def hold(env, key: str, seconds: float) -> None:
    xdotool(env, "keydown", key)
    time.sleep(seconds)
    xdotool(env, "keyup", key)


def overlay_text(display: str, tmp: Path) -> str:
    """The overlay's text as OCR reads it from a screenshot of the window's top left."""
    import mss
    from PIL import Image, ImageOps

    with mss.MSS(display=display) as screen:
        shot = screen.grab({"left": 0, "top": 0, "width": 520, "height": 300})
    image = Image.frombytes("RGB", shot.size, shot.rgb)
    ImageOps.invert(image.convert("L")).resize((1040, 600)).save(tmp / "overlay.png")
    return subprocess.run(["tesseract", str(tmp / "overlay.png"), "stdout"], capture_output=True, text=True,
                          timeout=60, check=True).stdout


def close_window(display: str, window: int) -> None:
    """What a window manager sends when its close button is clicked."""
    from Xlib import X, protocol
    from Xlib import display as xdisplay

    d = xdisplay.Display(display)
    win = d.create_resource_object("window", window)
    protocols, delete = d.intern_atom("WM_PROTOCOLS"), d.intern_atom("WM_DELETE_WINDOW")
    win.send_event(protocol.event.ClientMessage(window=win, client_type=protocols,
                                                data=(32, [delete, X.CurrentTime, 0, 0, 0])), event_mask=X.NoEventMask)
    d.sync()  # a round trip: with a bare flush the closing connection can lose the event
    d.close()


def test_a_person_discards_redoes_grasps_and_closes_the_window(display, tmp_path):
    from vdemo.collectors.demos import DemoDataset
    from vdemo.config import load_config
    from vdemo.envs.make import make_env

    out = tmp_path / "demos"
    env = dict(os.environ, DISPLAY=display)
    proc = start_recorder(env, OVERRIDES, out, tmp_path)
    try:
        window = focus_window(env, proc)
        hold(env, "d", 0.5)  # episode 1 (seed 1): move, then discard it
        xdotool(env, "key", "BackSpace")
        time.sleep(1.0)
        hold(env, "a", 0.5)  # episode 2 (seed 2): move, then redo the same start
        xdotool(env, "key", "Delete")
        time.sleep(1.0)
        hold(env, "f", 4.0)  # episode 3 (seed 2 again): down onto the cylinder, close, lift
        xdotool(env, "key", "space")
        time.sleep(1.5)
        text = overlay_text(display, tmp_path)
        hold(env, "r", 2.5)
        time.sleep(1.5)  # success ends it; episode 4 (seed 3) starts
        close_window(display, int(window))
        try:
            stdout, _ = proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            raise AssertionError(f"closing the window did not end the run:\n{proc.communicate()[0]}") from None
    finally:
        proc.kill()
    assert proc.returncode == 0, stdout
    for word in ("top grasp", "episode", "CLOSED", "grasped", "time left"):
        assert word in text, f"{word!r} not on screen; OCR read:\n{text}"
    assert "top: 1/1" in stdout and "stopped by the operator" in stdout, stdout
    assert "'discard': 1" in stdout and "'redo': 1" in stdout, stdout
    data = DemoDataset(out)
    assert len(data) == 1, "the episode in progress at the close is dropped, the kept one stays"
    meta = data.meta(0)
    assert meta["seed"] == 2 and meta["success"] and meta["ended_by"] == "env"
    cfg = load_config([o for o in OVERRIDES if not o.startswith("demos.operator")] + ["task.grasp_types=[top]"])
    fresh = make_env(cfg)
    fresh.set_seed(2)  # the discarded and redone episodes left the kept one's start untouched
    assert torch.equal(fresh.reset()["observation"], data.episode(0)["observation"][0])


def test_a_person_records_a_side_grasp_by_holding_keys(display, tmp_path):
    from vdemo.collectors.demos import DemoDataset

    out = tmp_path / "demos"
    env = dict(os.environ, DISPLAY=display)
    side = [o.replace("demos.n=2", "demos.n=1").replace("top_fraction=1.0", "top_fraction=0.0") for o in OVERRIDES]
    proc = start_recorder(env, side, out, tmp_path)
    try:
        focus_window(env, proc)
        hold(env, "z", 4.0)  # roll ~80 degrees: the fingers point along +y
        hold(env, "d", 0.8)  # at 5 mm a decision: back 8 cm in -y, down 16 cm, in 8 cm to the cylinder
        hold(env, "f", 1.6)
        xdotool(env, "key", "2")  # the side camera
        hold(env, "a", 0.8)
        text = overlay_text(display, tmp_path)
        xdotool(env, "key", "space")
        time.sleep(1.0)
        hold(env, "r", 1.0)
        stdout, _ = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 0, stdout
    assert "side grasp" in text and "side" in text.split("camera")[-1], text
    assert "side: 1/1" in stdout, stdout
    assert DemoDataset(out).meta(0)["success"]
