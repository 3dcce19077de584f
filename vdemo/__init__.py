"""vdemo: manipulation skills learned from virtual demonstrations, composed by an HTN planner."""

import os
import sys

# Offscreen rendering on a Linux machine without a display: MuJoCo's EGL backend, chosen before
# dm_control imports a GL backend (GLFW would warn that DISPLAY is missing). A user's
# MUJOCO_GL wins; macOS and Windows keep their own default.
if sys.platform.startswith("linux") and "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"
