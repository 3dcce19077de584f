"""Planning time for the paper's problems and a stress case.

    python scripts/bench_plan.py [seeds=20]

Pick-and-place (top, lat), clear-and-place with 1-5 obstacles on the authors' grid, and
30 obstacles on a 0.48 x 0.64 m grid; mean and worst planning time over ``seeds`` scenes.
"""

import sys

import numpy as np
from omegaconf import OmegaConf

from vdemo.deploy_config import compose_plan_config
from vdemo.planning.session import setup_from_config
from vdemo.skills.repository import build_domain


def time_case(overrides: list[str], seeds: int) -> tuple[float, float, float]:
    times, steps = [], []
    for seed in range(seeds):
        cfg = compose_plan_config([*overrides, f"seed={seed}"])
        setup = setup_from_config(cfg, build_domain(cfg.domain, cfg.skills)[0])
        result = setup.planner.plan(setup.problem)
        times.append(result.seconds * 1000)
        steps.append(len(result.plan))
    return float(np.mean(times)), float(np.max(times)), float(np.mean(steps))


def main(argv: list[str]) -> None:
    seeds = int(OmegaConf.from_dotlist(argv).get("seeds", 20))
    cases = [("pick-and-place, top", ["domain=pick_and_place", "problem.mode=top"]),
             ("pick-and-place, lat", ["domain=pick_and_place", "problem.mode=lat"])]
    cases += [(f"clear-and-place, {n} obstacles", ["domain=clear_and_place", f"problem.obstacles={n}"]) for n in range(1, 6)]
    cases.append(("stress: 30 obstacles, 12x16 grid", [
        "domain=clear_and_place", "problem.obstacles=30",
        "workspace.x=[0.425,0.905]", "workspace.y=[-0.32,0.32]"]))
    print(f"{'case':36s} {'mean ms':>8s} {'max ms':>8s} {'steps':>6s}")
    for name, overrides in cases:
        mean, worst, steps = time_case(overrides, seeds)
        print(f"{name:36s} {mean:8.2f} {worst:8.2f} {steps:6.1f}")


if __name__ == "__main__":
    main(sys.argv[1:])
