"""The teleoperation key map: which key moves, turns or commands what, and the motion a set
of held keys asks for. Pure functions of key names, so the mapping is tested without a window.

Motion keys act while held (velocity from the key state); command keys act once per press.
The teleoperation window owns its keys: no viewer shortcut shares them.
"""

from __future__ import annotations

import numpy as np

# held: unit direction per axis of the world (table) frame
MOVE_KEYS = {"W": (0, +1), "S": (0, -1), "A": (1, +1), "D": (1, -1), "R": (2, +1), "F": (2, -1)}
# held: yaw about the world's vertical, roll about the gripper's closing axis
TURN_KEYS = {"Q": ("yaw", +1), "E": ("yaw", -1), "Z": ("roll", +1), "X": ("roll", -1)}
SLOW_KEYS = ("LEFT_SHIFT", "RIGHT_SHIFT")
SLOW_FACTOR = 0.25
# pressed once
COMMAND_KEYS = {
    "SPACE": "grip", "ENTER": "keep", "BACKSPACE": "discard", "DELETE": "redo", "P": "pause",
    "1": "camera_front", "2": "camera_side", "3": "camera_top", "TAB": "camera_next",
    "H": "help", "ESCAPE": "quit",
}
KEY_MAP = """teleoperation keys (the vdemo window focused; hold a motion key to move):
  W/S  +x/-x (away from / towards the front camera)   A/D  +y/-y   R/F  up/down
  Q/E  yaw +/-   Z/X  roll about the closing axis +/-   hold SHIFT: slow (x0.25)
  SPACE  close / open the gripper
  ENTER  end the episode now and keep it     BACKSPACE  discard it, next start
  DELETE discard it and redo the same start  P  pause / resume
  1/2/3  front / side / top camera (TAB cycles; mouse: left drag orbits, right drag pans,
         wheel zooms)   H  hide / show this help   ESC or closing the window: stop the run
  An episode also ends by itself on success (kept) or failure (dropped)."""

SCREEN_HELP = """W/S A/D R/F  move x / y / z    Q/E yaw   Z/X roll   SHIFT slow
SPACE grip   ENTER keep   BACKSPACE discard   DELETE redo   P pause
1/2/3 camera (mouse orbits)   H hide keys   ESC stop the run"""


def held_motion(held: set[str]) -> tuple[np.ndarray, float, float, float]:
    """(unit direction in the world frame, yaw sign, roll sign, speed factor) for the held
    keys. Opposite keys cancel; a diagonal is as fast as a single axis."""
    direction = np.zeros(3)
    for key, (axis, sign) in MOVE_KEYS.items():
        if key in held:
            direction[axis] += sign
    norm = np.linalg.norm(direction)
    if norm > 0:
        direction /= norm
    turns = {"yaw": 0.0, "roll": 0.0}
    for key, (kind, sign) in TURN_KEYS.items():
        if key in held:
            turns[kind] += sign
    speed = SLOW_FACTOR if any(k in held for k in SLOW_KEYS) else 1.0
    return direction, turns["yaw"], turns["roll"], speed


def command(key: str) -> str | None:
    """The command a pressed key gives, or None for a motion key or an unbound one."""
    return COMMAND_KEYS.get(key)


def watched_keys() -> tuple[str, ...]:
    """Every key whose held state the operator reads."""
    return (*MOVE_KEYS, *TURN_KEYS, *SLOW_KEYS)
