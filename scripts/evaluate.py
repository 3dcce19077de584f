"""Evaluate a trained skill as the paper does: ``episodes`` per seed, mean and 95% CI over seeds.

    python scripts/evaluate.py skill=grasp_and_lift episodes=200 seeds=5 save=true
    python scripts/evaluate.py checkpoint=runs/x/final.pt episodes=50 seeds=2
    python scripts/evaluate.py skill=place grasp_states=skills/place/grasp_states
    python scripts/evaluate.py skill=grasp_and_lift skills=runs/skills_trial   (another skills folder)
    python scripts/evaluate.py skill=grasp_and_lift embodiment=random   (gripper bodies drawn per episode)
    python scripts/evaluate.py skill=grasp_and_lift start=overhead   (every grasp over the object; start=spawn: none)
    python scripts/evaluate.py skill=grasp_and_lift hand=panda start=overhead grasp_task=strict types=[side] \
        episodes=100 seeds=1 first_seed=7   (the deployment-like probe of docs/results.md)

``hand=<name>`` holds the training gripper's body at a deployed hand's (conf/hand_body/).
``grasp_task``: ``trained`` (default) the skill's own task settings; ``paper`` the paper's task
on its cylinders (a grasp counts whenever held in its band); ``strict`` counts a side grasp
only if the pads closed in its band and near the object's centre height
(task.type_at_closing, task.side_centre_offset 0.5 unless the skill has one).
``types=[side]`` evaluates those grasp types alone. ``objects=[wine_glass]``: every episode's
object one of these deployment objects (conf/tabletop_objects/), as the skills see it (its
bounding box) and as it stands (a solid of revolution as stacked cylinders).

Prints success per grasp type and writes evaluation.json into a new folder under
``outputs/evaluate/``, or to ``out=``; ``save=true`` writes it beside the skill (or checkpoint),
replacing the figure stored there.
"""

import json
import sys
import time
from pathlib import Path

from vdemo.cli import int_option, list_option, parse_options, run_cli
from vdemo.config import GRASP_TYPES, ConfigError, repo_path
from vdemo.skills.policy import load_skill_policy
from vdemo.training.evaluate import EMBODIMENTS, FULL_HEIGHT, evaluate, evaluation_config, probe_config, set_embodiment
from vdemo.training.policy import load_policy

OPTIONS = ("skill", "skills", "checkpoint", "episodes", "seeds", "first_seed", "object_height", "grasp_states", "out",
           "save", "embodiment", "start", "hand", "grasp_task", "types", "objects")


def output_path(opts, source: Path) -> Path:
    """Where the report goes, checked before any episode runs."""
    if "out" in opts and opts.get("save", False):
        raise ConfigError("out= and save=true both name where to write; give one")
    if "out" in opts:
        out = repo_path(opts.out)
        if not out.parent.is_dir():
            raise ConfigError(f"out={opts.out}: folder {out.parent} does not exist")
        return out
    if opts.get("save", False):
        return source / "evaluation.json"
    return repo_path(time.strftime("outputs/evaluate/%Y-%m-%d/%H-%M-%S")) / "evaluation.json"


def main(argv: list[str]) -> None:
    opts = parse_options(argv, OPTIONS)
    episodes, seeds = int_option(opts, "episodes", 200, lo=1), int_option(opts, "seeds", 5, lo=1)
    first_seed = int_option(opts, "first_seed", 0, lo=0)
    if "checkpoint" in opts:
        source = repo_path(opts.checkpoint).parent
        out = output_path(opts, source)
        policy, cfg = load_policy(repo_path(opts.checkpoint))
    else:
        source = repo_path(opts.get("skills", "skills")) / opts.get("skill", "grasp_and_lift")
        out = output_path(opts, source)
        policy, cfg = load_skill_policy(source)
    embodiment = opts.get("embodiment", "trained")
    if embodiment not in EMBODIMENTS:
        raise ConfigError(f"embodiment={embodiment}: choose one of {', '.join(EMBODIMENTS)}")
    if "hand" in opts and embodiment != "trained":
        raise ConfigError(f"hand={opts.hand} and embodiment={embodiment} both set the gripper's body; give one")
    types = opts.get("types", GRASP_TYPES)
    types = [types] if isinstance(types, str) else list(types)
    if not types or any(t not in GRASP_TYPES for t in types):
        raise ConfigError(f"types={types}: give grasp types of {list(GRASP_TYPES)}")
    if "types" in opts and cfg.task.name != "grasp":
        raise ConfigError(f"types= is for grasp skills, not {cfg.task.name}")
    cfg = evaluation_config(cfg, object_height=opts.get("object_height", FULL_HEIGHT), grasp_types=types)
    cfg = probe_config(cfg, hand=str(opts.hand) if "hand" in opts else None, start=opts.get("start", "trained"),
                       grasp_task=opts.get("grasp_task", "trained"), objects=list_option(opts, "objects"))
    set_embodiment(cfg, embodiment)
    states = None
    if cfg.task.name == "place":  # starts: grasp end states of the trained grasp policy, if packaged
        from vdemo.envs.grasp_states import load_grasp_states

        path = repo_path(opts.get("grasp_states", "skills/place/grasp_states"))
        states = load_grasp_states(path if path.is_dir() else repo_path(cfg.task.grasp_states))
    report = evaluate(policy, cfg, episodes, seeds, grasp_states=states, first_seed=first_seed)
    for kind, r in report.items():
        ci = f"+- {100 * r['ci95']:.1f} (95% CI" if r["ci95"] is not None else "(no CI with one seed;"
        print(f"{kind}: {100 * r['mean']:.1f}% {ci} over {r['seeds']} seeds x {r['episodes']} episodes)")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1, allow_nan=False))
    print(f"wrote {out}")


if __name__ == "__main__":
    run_cli(main, sys.argv[1:])
