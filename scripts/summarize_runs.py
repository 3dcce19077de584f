"""Collect the results of many runs (e.g. a Hydra multirun) into one table.

    python scripts/train.py -m seed=0,1,2 algo.gail.strength=0.01,0.025
    python scripts/summarize_runs.py multirun/2026-12-13/10-00-00
"""

import sys
from pathlib import Path

import pandas as pd
import yaml


def main(argv: list[str]) -> None:
    rows = []
    for root in map(Path, argv):
        for metrics in sorted(root.rglob("metrics.csv")):
            run = metrics.parent
            df = pd.read_csv(metrics)
            overrides = run / ".hydra" / "overrides.yaml"
            row = {"run": str(run), "overrides": " ".join(yaml.safe_load(overrides.read_text())) if overrides.exists() else ""}
            last = df.iloc[-1]
            row.update(updates=len(df), frames=int(df.groupby("phase_index")["frames"].max().sum()),
                       wall_time_s=float(last["wall_time"]), success_recent=float(last["success_recent"]),
                       episode_reward=float(df["episode_reward"].tail(5).mean()))
            rows.append(row)
    if not rows:
        print("no metrics.csv found under", argv)
        sys.exit(1)
    table = pd.DataFrame(rows)
    print(table.to_string(index=False))
    table.to_csv(Path(argv[0]) / "summary.csv", index=False)


if __name__ == "__main__":
    main(sys.argv[1:])
