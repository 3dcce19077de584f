"""Package finished training runs as a skill folder under skills/ (weights, normaliser,
config, per-stage metrics, training curves) and mark its spec as trained.

    python scripts/package_skill.py skill=grasp_and_lift runs=[runs/grasp_fixed,runs/grasp_random]
    python scripts/package_skill.py skill=grasp_and_lift runs=[...,runs/x] checkpoint=runs/x/snapshot_00032.pt

``checkpoint``: weights other than the last run's final.pt (a snapshot chosen by
select_checkpoint.py); the last run's metrics then end at that snapshot's update.
``out``: a skill folder other than skills/<skill> (a copy to try before packaging).
``grasp_type``: these weights act for that grasp type only (grasp_and_lift; written to
``<skill folder>/<grasp_type>/``); the skill's own weights stay for the other type.
The skill folder is replaced only once every file of the new one is written.
"""

import subprocess
import sys

from vdemo.cli import parse_options, run_cli
from vdemo.config import ConfigError, repo_path
from vdemo.skills.package import lineage_curves, package_run


def main(argv: list[str]) -> None:
    opts = parse_options(argv, ("skill", "runs", "checkpoint", "out", "grasp_type"))
    if "runs" not in opts or ("skill" not in opts and "out" not in opts):
        raise ConfigError("give runs=[<run folder>, ...] and skill=<name> (or out=<skill folder>)")
    runs = [repo_path(r) for r in opts.runs]
    skill_dir = repo_path(opts.get("out") or f"skills/{opts.skill}")

    def plot(folder):  # inside the new folder, before it replaces the old one
        curves = lineage_curves(folder)
        subprocess.run([sys.executable, str(repo_path("scripts/plot_training.py")), *map(str, curves),
                        f"out={folder / 'training_curves.png'}"], check=True)
    out = package_run(runs, skill_dir, weights=repo_path(opts.checkpoint) if opts.get("checkpoint") else None,
                      grasp_type=opts.get("grasp_type"), finish=plot)
    print(f"packaged {out}")


if __name__ == "__main__":
    run_cli(main, sys.argv[1:])
