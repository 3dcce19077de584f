"""Collection frames/s on this machine through the local collector and through Ray, in one run.

    python scripts/bench_collect.py [batches=6] [ray_collectors=2] [task=grasp ...overrides]

Builds the training collector twice with the same environments, policy and batch size:
``collector=local`` (``collector.workers`` processes) and ``collector=ray`` (a local Ray
instance, ``ray_collectors`` actors, one process each). It times ``batches`` batches of each
after a first one (start-up), and a weight sync per batch as training does, and prints the
frames/s of each, their ratio, and Ray's cost per batch over the local collector's
(collection plus sync): what a remote node must pay back.
"""

import logging
import sys
import time

from vdemo.cli import run_cli
from vdemo.config import ConfigError, load_config, validate
from vdemo.envs.observations import task_layout
from vdemo.training.agent import Agent
from vdemo.training.collection import connect_ray, make_collector, sync_weights


def timed(cfg, agent, batches: int) -> tuple[float, float, float]:
    """(seconds per batch, of which weight sync, start-up seconds)."""
    fpb = cfg.collector.frames_per_batch
    start = time.perf_counter()
    collector = make_collector(cfg, agent.collection_policy, frames_per_batch=fpb, total_frames=(batches + 1) * fpb, seed=0)
    it = iter(collector)
    try:
        next(it)
        startup = time.perf_counter() - start
        sync = 0.0
        t0 = time.perf_counter()
        for _ in range(batches):
            s = time.perf_counter()
            sync_weights(collector)
            sync += time.perf_counter() - s
            next(it)
        return (time.perf_counter() - t0) / batches, sync / batches, startup
    finally:
        collector.shutdown()


def main(argv: list[str]) -> None:
    ours = [a for a in argv if a.startswith(("batches=", "ray_collectors="))]
    given = dict(a.split("=", 1) for a in ours)
    try:
        batches, actors = int(given.get("batches", 6)), int(given.get("ray_collectors", 2))
    except ValueError as error:
        raise ConfigError(f"batches= and ray_collectors= take whole numbers: {error}") from None
    if batches < 1 or actors < 1:
        raise ConfigError("batches= and ray_collectors= must be at least 1")
    overrides = [a for a in argv if a not in ours]
    if not any(a.startswith("task=") for a in overrides):
        overrides = ["task=grasp", "stage=fixed_height", *overrides]
    local = load_config([*overrides, "collector=local"])
    ray_cfg = load_config([*overrides, "collector=ray", f"collector.ray.collectors={actors}", "collector.workers=1"])
    validate(local)
    validate(ray_cfg)
    logging.getLogger("torchrl").setLevel(logging.WARNING)
    agent = Agent(task_layout(local).size, local.algo)
    fpb = local.collector.frames_per_batch
    rows = {}
    for name, cfg in (("local", local), ("ray", ray_cfg)):
        if name == "ray":
            connect_ray(cfg.collector.ray)
        rows[name] = timed(cfg, agent, batches)
        per, sync, startup = rows[name]
        print(f"{name:5s}: {fpb / per:8.0f} frames/s  ({per * 1e3:.0f} ms a batch of {fpb}, weight sync "
              f"{sync * 1e3:.1f} ms, start-up {startup:.1f} s)")
    (lp, _, _), (rp, rsync, _) = rows["local"], rows["ray"]
    print(f"ray / local frames/s: {lp / rp:.2f}; ray's overhead per batch: {(rp - lp) * 1e3:.0f} ms "
          f"(weight sync {rsync * 1e3:.1f} ms of it)")


if __name__ == "__main__":
    run_cli(main, sys.argv[1:])
