"""Offscreen frames from the fixed camera and mp4 writing (``MUJOCO_GL=egl`` headless)."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import numpy as np


def render_frame(physics, render_cfg) -> np.ndarray:
    return physics.render(height=render_cfg.height, width=render_cfg.width, camera_id=render_cfg.camera)


def write_video(frames: list[np.ndarray], path: str | Path, fps: float) -> Path:
    if not frames:
        raise ValueError("no frames to write")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")  # a killed run leaves no half file
    imageio.mimsave(tmp, frames, fps=fps, macro_block_size=1)
    tmp.replace(path)
    return path
