"""Reward and success curves per phase (the paper's Fig. 7): ``python scripts/plot_training.py RUN_DIR...``.

Runs (folders with a metrics.csv, or metrics CSV files such as a skill's metrics_*.csv) are
drawn one after the other on a common frame axis; phases are shaded. Writes
``training_curves.png`` into the first run folder (or ``out=``).
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd


def main(argv: list[str]) -> None:
    runs = [Path(a) for a in argv if "=" not in a]
    opts = dict(a.split("=", 1) for a in argv if "=" in a)
    if not runs:
        print(__doc__)
        sys.exit(2)
    fig, (ax_r, ax_s) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    offset = 0
    for run in runs:
        df = pd.read_csv(run if run.is_file() else run / "metrics.csv")
        for _, phase in df.groupby("phase_index", sort=True):
            x = offset + phase["frames"]
            ax_r.plot(x, phase["episode_reward"].rolling(5, min_periods=1).mean(), label=f"{run.name}:{phase['phase'].iloc[0]}")
            ax_s.plot(x, phase["success_recent"])
            ax_r.axvspan(offset, offset + phase["frames"].max(), alpha=0.06)
            offset += phase["frames"].max()
    ax_r.set_ylabel("episode env reward")
    ax_s.set_ylabel("success (recent episodes)")
    ax_s.set_xlabel("frames")
    ax_r.legend(fontsize=7)
    out = Path(opts.get("out", (runs[0].parent if runs[0].is_file() else runs[0]) / "training_curves.png"))
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1:])
