"""Render one episode to mp4.

    MUJOCO_GL=egl python scripts/render_episode.py task=grasp policy=scripted out=videos/grasp.mp4
"""

import sys

from omegaconf import OmegaConf

from vdemo.collectors.video import episode_video
from vdemo.config import load_config

OWN = ("policy", "out")


def main(argv: list[str]) -> None:
    opts = OmegaConf.from_dotlist([a for a in argv if a.split("=")[0] in OWN])
    cfg = load_config([a for a in argv if a.split("=")[0] not in OWN])
    out = opts.get("out", f"videos/{cfg.task.name}_{opts.get('policy', 'scripted')}.mp4")
    print(episode_video(cfg, opts.get("policy", "scripted"), out, seed=int(cfg.seed)))


if __name__ == "__main__":
    main(sys.argv[1:])
