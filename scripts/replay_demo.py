"""Replay a stored demonstration from its seed and write a video.

    MUJOCO_GL=egl python scripts/replay_demo.py data/demos/grasp_scripted episode=0 out=videos/replay.mp4
"""

import sys

from omegaconf import OmegaConf

from vdemo.collectors.demos import DemoDataset
from vdemo.collectors.replay import replay_episode
from vdemo.config import config_from_dict
from vdemo.envs.render import render_frame, write_video


def main(argv: list[str]) -> int:
    if not argv or "=" in argv[0]:
        print(__doc__)
        return 2
    opts = OmegaConf.from_dotlist(argv[1:])
    dataset = DemoDataset(argv[0])
    index = int(opts.get("episode", 0))
    cfg = config_from_dict(dataset.meta(index)["env_config"])
    frames = []
    result = replay_episode(dataset, index, on_step=lambda env: frames.append(render_frame(env.dm_physics, cfg.render)))
    out = opts.get("out", f"videos/replay_{dataset.task}_{index}.mp4")
    write_video(frames, out, fps=1.0 / cfg.env.physics.control_timestep)
    print({**result, "video": out})
    return 0 if result["reproduced"] else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
