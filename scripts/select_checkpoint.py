"""Rank a training run's snapshots (``logger.snapshot_every``) and its final weights by
deterministic grasp success, on seeds the report does not use.

    python scripts/train.py ... logger.snapshot_every=8 hydra.run.dir=runs/x
    python scripts/select_checkpoint.py runs/x episodes=200 seeds=1 first_seed=100
    python scripts/evaluate.py checkpoint=<the best> episodes=200 seeds=5      # the figure to report

Writes selection.csv into the run folder, best first.
"""

import sys
from pathlib import Path

from omegaconf import OmegaConf

from vdemo.config import repo_path
from vdemo.training.evaluate import rank_checkpoints
from vdemo.training.trainer import FINAL, SNAPSHOT


def main(argv: list[str]) -> None:
    if not argv or "=" in argv[0]:
        raise SystemExit(__doc__)
    run = repo_path(argv[0])
    opts = OmegaConf.from_dotlist(argv[1:])
    unknown = set(opts) - {"episodes", "seeds", "first_seed", "grasp_types"}
    if unknown:
        raise SystemExit(f"unknown option(s) {sorted(unknown)}: choose episodes, seeds, first_seed, grasp_types")
    paths = sorted(run.glob(f"{SNAPSHOT}*.pt")) + ([run / FINAL] if (run / FINAL).exists() else [])
    if not paths:
        raise SystemExit(f"{run}: no {SNAPSHOT}*.pt or {FINAL} (train with logger.snapshot_every=N)")
    first_seed = int(opts.get("first_seed", 100))
    if first_seed < 5:
        print("warning: selecting on seeds that evaluate.py reports on (0-4 by default)")
    df = rank_checkpoints(paths, int(opts.get("episodes", 200)), int(opts.get("seeds", 1)), first_seed,
                          tuple(opts.get("grasp_types", ["top", "side"])))
    df.to_csv(run / "selection.csv", index=False)
    print(df.to_string(index=False))
    print(f"best: {df.iloc[0]['checkpoint']}; wrote {run / 'selection.csv'}")


if __name__ == "__main__":
    main(sys.argv[1:])
