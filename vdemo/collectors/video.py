"""One episode of the scripted operator or a random policy, rendered to a video."""

from __future__ import annotations

from vdemo.collectors.rollout import operator_episode
from vdemo.collectors.scripted_operator import ScriptedOperator
from vdemo.envs.make import make_env
from vdemo.envs.render import render_frame, write_video

POLICIES = ("scripted", "random")


def episode_video(cfg, policy: str, path, *, seed: int = 0) -> dict:
    if policy not in POLICIES:
        raise ValueError(f"policy={policy!r}: choose one of {POLICIES}")
    env = make_env(cfg)
    frames = []

    def grab(e):
        frames.append(render_frame(e.dm_physics, cfg.render))

    if policy == "scripted":
        env.set_seed(seed)
        ep = operator_episode(env, ScriptedOperator(cfg.task.name, seed=seed), cfg, seed=seed, on_step=grab)
    else:
        env.set_seed(seed)
        td = env.reset()
        steps = []
        while True:
            td = env.step(env.rand_action(td))
            grab(env)
            steps.append(td)
            if td["next", "done"].item():
                break
            td = td["next"].clone()
        ep = steps
    success = bool(ep[-1]["next", "success"].item())
    write_video(frames, path, fps=1.0 / cfg.env.physics.control_timestep)
    return {"path": str(path), "steps": len(ep), "success": success, "failure": env.dm_task.failure}
