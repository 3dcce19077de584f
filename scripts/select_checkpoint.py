"""Rank a training run's snapshots (``logger.snapshot_every``) and its final weights by
deterministic grasp success, on seeds the report does not use.

    python scripts/train.py ... logger.snapshot_every=8 hydra.run.dir=runs/x
    python scripts/select_checkpoint.py runs/x episodes=200 seeds=1 first_seed=100
    python scripts/select_checkpoint.py runs/x hand=panda start=overhead grasp_task=strict grasp_types=[side] \
        episodes=100 seeds=1 first_seed=7      # on the deployment-like probe (evaluate.py's options)
    python scripts/select_checkpoint.py runs/x ... objects=[cylinder,wine_glass]   # on deployment objects
    python scripts/select_checkpoint.py runs/x start=spawn grasp_task=paper embodiment=fixed   # the paper's world
    python scripts/evaluate.py checkpoint=<the best> episodes=200 seeds=5      # the figure to report

Writes selection.csv into the run folder, best first.
"""

import sys

from vdemo.cli import int_option, list_option, parse_options, run_cli
from vdemo.config import repo_path
from vdemo.training.evaluate import rank_checkpoints
from vdemo.training.trainer import FINAL, SNAPSHOT


def main(argv: list[str]) -> None:
    if not argv or "=" in argv[0]:
        raise SystemExit(__doc__)
    run = repo_path(argv[0])
    opts = parse_options(argv[1:], ("episodes", "seeds", "first_seed", "grasp_types", "hand", "start", "grasp_task",
                                    "objects", "embodiment"))
    episodes, seeds = int_option(opts, "episodes", 200, lo=1), int_option(opts, "seeds", 1, lo=1)
    first_seed = int_option(opts, "first_seed", 100, lo=0)
    paths = sorted(run.glob(f"{SNAPSHOT}*.pt")) + ([run / FINAL] if (run / FINAL).exists() else [])
    if not paths:
        raise SystemExit(f"{run}: no {SNAPSHOT}*.pt or {FINAL} (train with logger.snapshot_every=N)")
    if first_seed < 5:
        print("warning: selecting on seeds that evaluate.py reports on (0-4 by default)")
    probe = {"hand": str(opts.hand) if "hand" in opts else None, "start": opts.get("start", "trained"),
             "grasp_task": opts.get("grasp_task", "trained"), "objects": list_option(opts, "objects"),
             "embodiment": opts.get("embodiment", "trained")}
    types = opts.get("grasp_types", ["top", "side"])
    df = rank_checkpoints(paths, episodes, seeds, first_seed, tuple([types] if isinstance(types, str) else types), probe)
    df.to_csv(run / "selection.csv", index=False)
    print(df.to_string(index=False))
    print(f"best: {df.iloc[0]['checkpoint']}; wrote {run / 'selection.csv'}")


if __name__ == "__main__":
    run_cli(main, sys.argv[1:])
