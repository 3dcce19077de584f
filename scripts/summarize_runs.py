"""Tabulate a sweep: the runs of a Hydra multirun folder (any launcher), or any folders of runs.

    python scripts/train.py -m seed=0,1,2 algo.gail.strength=0.01,0.025
    python scripts/summarize_runs.py multirun/2026-12-13/10-00-00 [more folders ...]

One row per run (its overrides, frames, wall time, last training success and reward), and
one per sweep point (the overrides without ``seed=``) with the mean and 95 % t-interval over
its seeds of the last training success. Written into the first folder as ``runs.csv``,
``summary.csv``, ``summary.md`` and ``summary.png``. A run without metrics (failed, or not
started) is listed with its log files, and the exit status is then 1.
"""

import sys
from pathlib import Path

import pandas as pd
import yaml

from vdemo.cli import run_cli
from vdemo.config import ConfigError
from vdemo.training.evaluate import t_interval

OVERRIDES = Path(".hydra") / "overrides.yaml"


def run_folders(root: Path) -> list[Path]:
    """Folders under ``root`` that hold a run (metrics) or were a job of a sweep (Hydra's record)."""
    found = {p.parent for p in root.rglob("metrics.csv")} | {p.parent.parent for p in root.rglob(str(OVERRIDES))}
    return sorted(f for f in found if not any(part.startswith(".") for part in f.relative_to(root).parts))


def run_row(run: Path) -> dict:
    overrides = yaml.safe_load((run / OVERRIDES).read_text()) if (run / OVERRIDES).is_file() else []
    row = {"run": str(run), "overrides": " ".join(overrides),
           "point": " ".join(o for o in overrides if not o.startswith("seed=")) or "(no overrides)",
           "seed": next((o.split("=", 1)[1] for o in overrides if o.startswith("seed=")), "")}
    if not (run / "metrics.csv").is_file():
        logs = sorted(map(str, run.glob("*.log"))) + sorted(map(str, run.rglob(".submitit/**/*.err")))
        return {**row, "status": "no metrics.csv", "logs": " ".join(logs) or "(no log)"}
    df = pd.read_csv(run / "metrics.csv")
    last = df.iloc[-1]
    return {**row, "status": "ok", "updates": len(df), "frames": int(df.groupby("phase_index")["frames"].max().sum()),
            "wall_time_s": float(last["wall_time"]), "success_recent": float(last["success_recent"]),
            "episode_reward": float(df["episode_reward"].tail(5).mean())}


def summarize(runs: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for point, g in runs[runs["status"] == "ok"].groupby("point", sort=True):
        mean, half = t_interval(list(g["success_recent"]))
        rows.append({"point": point, "runs": len(g), "seeds": " ".join(map(str, g["seed"])),
                     "success_mean": mean, "success_ci95": half, "frames_mean": float(g["frames"].mean()),
                     "wall_time_s_mean": float(g["wall_time_s"].mean())})
    return pd.DataFrame(rows)


def markdown(summary: pd.DataFrame, failed: pd.DataFrame) -> str:
    lines = ["| sweep point | runs (seeds) | last training success, mean ± 95 % CI | frames | wall time (min) |",
             "| --- | --- | --- | --- | --- |"]
    for r in summary.itertuples():
        ci = f"± {r.success_ci95:.3f}" if pd.notna(r.success_ci95) else "(one seed: no CI)"
        lines.append(f"| {r.point} | {r.runs} ({r.seeds}) | {r.success_mean:.3f} {ci} | {r.frames_mean:,.0f} | "
                     f"{r.wall_time_s_mean / 60:.1f} |")
    for r in failed.itertuples():
        lines.append(f"\nno metrics: {r.run} (logs: {r.logs})")
    return "\n".join(lines) + "\n"


def plot(summary: pd.DataFrame, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")  # a file, no window
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(max(4.0, 1.2 * len(summary) + 2), 3.5))
    errors = summary["success_ci95"].fillna(0.0)
    ax.bar(range(len(summary)), summary["success_mean"], yerr=errors, capsize=4, color="tab:blue")
    ax.set_xticks(range(len(summary)), summary["point"], rotation=20, ha="right", fontsize=8)
    ax.set_ylabel("last training success")
    ax.set_ylim(0, 1.05)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str]) -> None:
    if not argv or any("=" in a for a in argv):
        raise ConfigError("give one or more folders of runs, e.g. multirun/<date>/<time>")
    roots = [Path(a) for a in argv]
    for root in roots:
        if not root.is_dir():
            raise ConfigError(f"{root}: no such folder")
    folders = [f for root in roots for f in run_folders(root)]
    if not folders:
        raise ConfigError(f"no runs (metrics.csv or {OVERRIDES}) under {', '.join(argv)}")
    runs = pd.DataFrame([run_row(f) for f in folders])
    failed = runs[runs["status"] != "ok"]
    summary = summarize(runs)
    out = roots[0]
    runs.to_csv(out / "runs.csv", index=False)
    summary.to_csv(out / "summary.csv", index=False)
    (out / "summary.md").write_text(markdown(summary, failed))
    if len(summary):
        plot(summary, out / "summary.png")
    print(markdown(summary, failed), end="")
    print(f"wrote {out / 'runs.csv'}, summary.csv, summary.md" + (", summary.png" if len(summary) else ""))
    if len(failed):
        sys.exit(f"error: {len(failed)} of {len(runs)} runs have no metrics (logs above)")


if __name__ == "__main__":
    run_cli(main, sys.argv[1:])
