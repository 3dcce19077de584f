"""Package finished training runs as a skill folder under skills/ (weights, normaliser,
config, per-stage metrics, training curves) and mark its spec as trained.

    python scripts/package_skill.py skill=grasp_and_lift runs=[runs/grasp_fixed,runs/grasp_random]
"""

import subprocess
import sys

import pandas as pd
from omegaconf import OmegaConf

from vdemo.config import repo_path
from vdemo.training.package import package_run


def main(argv: list[str]) -> None:
    opts = OmegaConf.from_dotlist(argv)
    runs = [repo_path(r) for r in opts.runs]
    skill_dir = repo_path(f"skills/{opts.skill}")
    stages, total_wall = [], 0.0
    for run in runs:
        df = pd.read_csv(run / "metrics.csv")
        previous = 0.0  # wall_time counts from the run's start
        for (_, name), g in df.groupby(["phase_index", "phase"]):
            wall, previous = float(g["wall_time"].max()) - previous, float(g["wall_time"].max())
            stages.append(dict(run=run.name, phase=name, frames=int(g["frames"].max()), wall_time_s=wall,
                               final_success=float(g["success_recent"].iloc[-1]),
                               final_episode_reward=float(g["episode_reward"].tail(3).mean())))
        total_wall += previous
    package_run(runs, skill_dir, {"phases": stages, "total_frames": sum(s["frames"] for s in stages),
                                  "total_wall_time_s": total_wall})
    subprocess.run([sys.executable, str(repo_path("scripts/plot_training.py")), *map(str, runs),
                    f"out={skill_dir / 'training_curves.png'}"], check=True)
    print(f"packaged {skill_dir}")


if __name__ == "__main__":
    main(sys.argv[1:])
