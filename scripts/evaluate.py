"""Evaluate a trained skill as the paper does: ``episodes`` per seed, mean and 95% CI over seeds.

    python scripts/evaluate.py skill=grasp_and_lift episodes=200 seeds=5
    python scripts/evaluate.py checkpoint=runs/x/final.pt episodes=50 seeds=2
    python scripts/evaluate.py skill=place grasp_states=skills/place/grasp_states
    python scripts/evaluate.py skill=grasp_and_lift skills=runs/skills_trial   (another skills folder)

Prints success per grasp type and writes evaluation.json beside the skill (or checkpoint), or
to ``out=`` (e.g. a figure on other seeds or starts, without replacing the skill's own).
"""

import json
import sys
from pathlib import Path

from omegaconf import OmegaConf

from vdemo.config import repo_path
from vdemo.training.evaluate import FULL_HEIGHT, evaluate, evaluation_config
from vdemo.training.package import load_skill_policy
from vdemo.training.policy import load_policy

OPTIONS = ("skill", "skills", "checkpoint", "episodes", "seeds", "first_seed", "object_height", "grasp_states", "out")


def main(argv: list[str]) -> None:
    opts = OmegaConf.from_dotlist(argv)
    unknown = set(opts) - set(OPTIONS)
    if unknown:
        raise SystemExit(f"unknown option(s) {sorted(unknown)}: choose {', '.join(OPTIONS)}")
    if "checkpoint" in opts:
        policy, cfg = load_policy(repo_path(opts.checkpoint))
        out = repo_path(opts.checkpoint).parent / "evaluation.json"
    else:
        skill_dir = repo_path(opts.get("skills", "skills")) / opts.get("skill", "grasp_and_lift")
        policy, cfg = load_skill_policy(skill_dir)
        out = skill_dir / "evaluation.json"
    cfg = evaluation_config(cfg, object_height=opts.get("object_height", FULL_HEIGHT))
    states = None
    if cfg.task.name == "place":  # starts: grasp end states of the trained grasp policy, if packaged
        from vdemo.envs.grasp_states import load_grasp_states

        path = repo_path(opts.get("grasp_states", "skills/place/grasp_states"))
        states = load_grasp_states(path if path.is_dir() else repo_path(cfg.task.grasp_states))
    report = evaluate(policy, cfg, int(opts.get("episodes", 200)), int(opts.get("seeds", 5)), grasp_states=states,
                      first_seed=int(opts.get("first_seed", 0)))
    for kind, r in report.items():
        print(f"{kind}: {100 * r['mean']:.1f}% +- {100 * r['ci95']:.1f} (95% CI over {r['seeds']} seeds x {r['episodes']} episodes)")
    out = repo_path(opts.out) if "out" in opts else out
    Path(out).write_text(json.dumps(report, indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1:])
