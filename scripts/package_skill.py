"""Package finished training runs as a skill folder under skills/ (weights, normaliser,
config, per-stage metrics, training curves) and mark its spec as trained.

    python scripts/package_skill.py skill=grasp_and_lift runs=[runs/grasp_fixed,runs/grasp_random]
    python scripts/package_skill.py skill=grasp_and_lift runs=[...,runs/x] checkpoint=runs/x/snapshot_00032.pt

``checkpoint``: weights other than the last run's final.pt (a snapshot chosen by
select_checkpoint.py); the last run's metrics then end at that snapshot's update.
``out``: a skill folder other than skills/<skill> (a copy to try before packaging).
"""

import subprocess
import sys

from omegaconf import OmegaConf

from vdemo.config import repo_path
from vdemo.training import checkpoint as ckpt
from vdemo.training.package import package_run, run_metrics


def main(argv: list[str]) -> None:
    opts = OmegaConf.from_dotlist(argv)
    unknown = set(opts) - {"skill", "runs", "checkpoint", "out"}
    if unknown:
        raise SystemExit(f"unknown option(s) {sorted(unknown)}: choose skill, runs, checkpoint, out")
    runs = [repo_path(r) for r in opts.runs]
    skill_dir = repo_path(opts.get("out") or f"skills/{opts.skill}")
    weights = repo_path(opts.checkpoint) if opts.get("checkpoint") else None
    last_update = ckpt.load(weights)["state"]["update"] if weights is not None else None
    stages, total_wall = [], 0.0
    for run, df in zip(runs, run_metrics(runs, last_update)):
        previous = 0.0  # wall_time counts from the run's start
        for (_, name), g in df.groupby(["phase_index", "phase"]):
            wall, previous = float(g["wall_time"].max()) - previous, float(g["wall_time"].max())
            stages.append(dict(run=run.name, phase=name, frames=int(g["frames"].max()), wall_time_s=wall,
                               final_success=float(g["success_recent"].iloc[-1]),
                               final_episode_reward=float(g["episode_reward"].tail(3).mean())))
        total_wall += previous
    metrics = {"phases": stages, "total_frames": sum(s["frames"] for s in stages), "total_wall_time_s": total_wall}
    if weights is not None:
        metrics["weights"] = str(opts.checkpoint)
    package_run(runs, skill_dir, metrics, weights=weights)
    curves = [skill_dir / f"metrics_{i}_{run.name}.csv" for i, run in enumerate(runs)]
    subprocess.run([sys.executable, str(repo_path("scripts/plot_training.py")), *map(str, curves),
                    f"out={skill_dir / 'training_curves.png'}"], check=True)
    print(f"packaged {skill_dir}")


if __name__ == "__main__":
    main(sys.argv[1:])
