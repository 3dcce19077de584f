"""Training speed against the physics limit, measured in the same run.

    python scripts/bench_train.py [updates=8] [profile=20] [task=grasp stage=fixed_height ...overrides]

Trains the first phase of a stage (collection + PPO + GAIL + BC, as scripts/train.py does)
into a temporary folder for ``updates`` updates, stops before the run is registered, and
prints the end-to-end training frames/s, the collection and update rates, the raw MuJoCo
rate of the same scene on one core (the best of 5 short runs before and 5 after the
training), and as its last line the ratio of training frames/s x
physics steps per decision to raw steps/s x cores. The first update (start-up) is left out.
``profile=N`` also prints the N functions of the training process with the most own time
(cProfile; with ``collector.workers`` > 1 the workers' stepping is not in it).
"""

import cProfile
import io
import itertools
import logging
import os
import pstats
import sys
import tempfile

import torch

from vdemo.cli import run_cli
from vdemo.config import ConfigError, load_config, validate
from vdemo.envs.make import raw_physics_rate
from vdemo.training.trainer import train, update_dtype


def _mean(rows, key: str) -> float:
    return sum(r[key] for r in rows) / len(rows)


def main(argv: list[str]) -> None:
    ours = [a for a in argv if a.startswith(("updates=", "profile="))]
    given = dict(a.split("=", 1) for a in ours)
    try:
        updates, top = int(given.get("updates", 8)), int(given.get("profile", 0))
    except ValueError as error:
        raise ConfigError(f"updates= and profile= take whole numbers: {error}") from None
    if updates < 2:
        raise ConfigError(f"updates={updates}: give at least 2 (the first is start-up and not timed)")
    overrides = [a for a in argv if a not in ours]
    if not any(a.startswith("task=") for a in overrides):
        overrides = ["task=grasp", "stage=fixed_height", *overrides]
    cfg = load_config([*overrides, "logger.progress=false"])
    validate(cfg)
    logging.getLogger("torchrl").setLevel(logging.WARNING)
    cores = len(os.sched_getaffinity(0))
    per_decision = round(cfg.env.physics.control_timestep / cfg.env.physics.timestep)
    raw_before = raw_physics_rate(cfg, 60_000, repeats=5)
    profiler = cProfile.Profile() if top else None
    with tempfile.TemporaryDirectory() as run:
        if profiler:
            profiler.enable()
        result = train(cfg, run, stop_after=updates)
        if profiler:
            profiler.disable()
    raw_after = raw_physics_rate(cfg, 60_000, repeats=5)
    raw = max(raw_before, raw_after)  # the limit: what one core did at its best in this run
    all_rows = result["rows"]
    # a row's frames count within its phase: an update's batch is the step from the row before
    steps = [r["frames"] - (p["frames"] if p["phase_index"] == r["phase_index"] else 0)
             for p, r in itertools.pairwise(all_rows)]
    rows = all_rows[1:]
    frames = sum(steps)
    seconds = rows[-1]["wall_time"] - all_rows[0]["wall_time"]
    fps = frames / seconds
    print(f"config: task={cfg.task.name} stage={cfg.stage.name} preset={cfg.preset.name}, "
          f"{cfg.collector.num_envs} envs, {cfg.collector.frames_per_batch} frames per batch, torch threads "
          f"{torch.get_num_threads()}, update in {update_dtype(cfg.algo.update_dtype)} (algo.update_dtype={cfg.algo.update_dtype})")
    print(f"training: {frames} frames in {seconds:.1f} s over {len(rows)} updates = {fps:,.0f} frames/s "
          f"(collection {_mean(rows, 'collect_fps'):,.0f} frames/s, update {_mean(rows, 'update_fps'):,.0f} frames/s)")
    print(f"raw MuJoCo physics: {raw:,.0f} steps/s on one core (best of 5 runs before training: {raw_before:,.0f}, "
          f"after: {raw_after:,.0f}); {per_decision} steps per decision; {cores} cores")
    if profiler:
        out = io.StringIO()
        pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(top)
        print(f"profile (training process, own time, under cProfile):{out.getvalue().split('Ordered by', 1)[1]}")
    print(f"ratio to physics limit: {fps * per_decision / (raw * cores):.1%}")


if __name__ == "__main__":
    run_cli(main, sys.argv[1:])
