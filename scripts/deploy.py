"""Plan and run one task on the Panda.

    python scripts/deploy.py task=pick_and_place object=wine_glass mode=top seed=0 [render=true]
    python scripts/deploy.py task=clear_and_place obstacles=3 policy=scripted

``policy=skills`` (default) runs the trained skills in skills/; ``policy=scripted`` uses the
scripted virtual operator as a stand-in for them.
"""

import sys

from vdemo.cli import run_cli
from vdemo.deploy.episode import run_episode
from vdemo.deploy_config import compose_deploy_config
from vdemo.envs.render import write_video


def main(argv: list[str]) -> int:
    cfg = compose_deploy_config(argv)
    frames = []
    on_step = None
    if cfg.render:
        import mujoco

        renderer = {}

        def on_step(rt):
            if "r" not in renderer:
                renderer["r"] = mujoco.Renderer(rt.model, 480, 640)
            renderer["r"].update_scene(rt.data, camera="front")
            frames.append(renderer["r"].render())

    result = run_episode(cfg, on_step=on_step)
    print("plan:", " ; ".join(result["plan"]))
    for o in result["outcomes"]:
        print(f"  {'ok  ' if o.success else 'FAIL'} {o.step}  ({o.decisions} decisions, {o.seconds:.1f} s) {o.reason}")
    print(f"task success: {result['success']}" + (f", failed at {result['failed_operator']}" if result["failed_operator"] else ""))
    if cfg.render and frames:
        out = cfg.out or f"videos/deploy_{cfg.task.name}_{cfg.object}_{cfg.mode}_{cfg.seed}.mp4"
        print("video:", write_video(frames[::2], out, fps=10))
    return 0 if result["success"] else 1


if __name__ == "__main__":
    sys.exit(run_cli(main, sys.argv[1:]))
