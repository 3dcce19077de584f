"""vdemo: manipulation skills learned from virtual demonstrations, composed by an HTN planner."""

import os

# Offscreen rendering without a display: MuJoCo's EGL backend, chosen before dm_control
# imports a GL backend (GLFW would warn that DISPLAY is missing). A user's MUJOCO_GL wins.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"
