"""Write the grasp end-state dataset the place task starts from: the scripted operator's, or a
trained grasp policy's successful grasps (a checkpoint, latest:<task>/<stage>, or a skill folder).

    python scripts/make_grasp_states.py n=200 out=data/grasp_states/scripted
    python scripts/make_grasp_states.py n=500 policy=skills/grasp_and_lift out=runs/states seed=7
"""

import sys

from vdemo.cli import int_option, parse_options, run_cli
from vdemo.collectors.end_states import collect_grasp_end_states
from vdemo.config import load_config
from vdemo.envs.grasp_states import save_grasp_states

OPTIONS = ("n", "out", "policy")


def main(argv: list[str]) -> None:
    opts = parse_options([a for a in argv if a.split("=")[0] in OPTIONS], OPTIONS)
    rest = [a for a in argv if a.split("=")[0] not in OPTIONS]  # training-config overrides
    n = int_option(opts, "n", 200, lo=1)
    cfg = load_config(["task=grasp", "stage=random_height", *rest])
    out = opts.get("out", "data/grasp_states/scripted")
    if opts.get("policy"):
        from vdemo.training.place_starts import (
            collect_policy_grasp_states,
            load_grasp_policy,
        )

        policy, _, trained = load_grasp_policy(str(opts.policy))
        records, episodes = collect_policy_grasp_states(policy, cfg, n, seed=int(cfg.seed) * 10_000, trained=trained)
        label = f"policy {opts.policy}"
    else:
        records, episodes = collect_grasp_end_states(cfg, n, seed=int(cfg.seed))
        label = "scripted operator"
    if not records:
        raise SystemExit(f"{label} succeeded in none of {episodes} episodes")
    save_grasp_states(out, records, source=f"{label}, {len(records)} successes in {episodes} episodes")
    print(f"wrote {len(records)} grasp end states ({episodes} episodes) to {out}")


if __name__ == "__main__":
    run_cli(main, sys.argv[1:])
