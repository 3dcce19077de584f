"""How far each robot's hand trails a target moving at the skills' speed, with and without
the servo velocity feed-forward (``runtime.motion.velocity_feedforward``).

    python scripts/bench_tracking.py [robots=[panda,gen3_2f85,panda_2f85]] [speed=0.1]

The training gripper trails its target by 1.9 mm at 0.1 m/s (weld time constant 0.02 s);
``env.embodiment.weld_timeconst`` is drawn to cover what the arms show here.
"""

import sys

from vdemo.cli import parse_options, run_cli
from vdemo.config import ConfigError
from vdemo.deploy.tracking import AXES, tracking_trail
from vdemo.deploy_config import compose_robot_config


def main(argv: list[str]) -> None:
    opts = parse_options(argv, ("robots", "speed"))
    robots = opts.get("robots", ["panda", "gen3_2f85", "panda_2f85"])
    robots = [robots] if isinstance(robots, str) else list(robots)  # robots=panda names one
    speed = opts.get("speed", 0.1)
    if isinstance(speed, bool) or not isinstance(speed, (int, float)) or not 0 < speed <= 1:
        raise ConfigError(f"speed={speed!r}: a speed in m/s, in (0, 1]")
    rcfgs = [compose_robot_config(name) for name in robots]  # a bad name fails before any work
    print(f"hand trail behind its target at {speed} m/s, mm (IK's own error in brackets)")
    print(f"{'robot':12s} {'feed-forward':13s} " + " ".join(f"{a:>14s}" for a in AXES))
    for name, rcfg in zip(robots, rcfgs):
        for ff in (False, True):
            r = tracking_trail(rcfg, feedforward=ff, speed=speed)
            cells = " ".join(f"{1000 * t:6.1f} ({1000 * e:4.1f})" for t, e in r.values())
            print(f"{name:12s} {'on' if ff else 'off':13s} {cells}")


if __name__ == "__main__":
    run_cli(main, sys.argv[1:])
