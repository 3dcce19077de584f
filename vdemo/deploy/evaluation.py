"""The paper's deployment tables on our system: per-operator success of pick-and-place
(Tables 1-2) and clear-and-place success / obstacles cleared (Table 3), with the paper's
95% intervals (mean over seeds, t-interval)."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pandas as pd

from vdemo.config import repo_path
from vdemo.deploy.episode import run_episode
from vdemo.skills.repository import SPEC, weights_version
from vdemo.training.evaluate import t_interval

STAGES = ("pickUp", "move", "place", "release")
PAPER_PNP = {  # docs/paper.md, whole task = release
    ("cylinder", "top"): (100, 100, 100, 100), ("wine_glass", "top"): (100, 100, 100, 94),
    ("cube", "top"): (100, 98, 92, 92), ("water_bottle", "top"): (86, 84, 64, 64),
    ("cylinder", "lat"): (92, 90, 84, 84), ("wine_glass", "lat"): (94, 92, 90, 90),
    ("cube", "lat"): (94, 94, 84, 82), ("water_bottle", "lat"): (100, 100, 92, 92),
}
PAPER_CAP = {1: (98, 100), 2: (94, 99), 3: (94, 94), 4: (94, 90), 5: (82, 81)}


def stage_successes(outcomes) -> dict:
    """pickUp, the move after it, place, release; a failure fails every later stage."""
    steps = [o for o in outcomes if not o.step.startswith("unblock")]
    ok, out, seen_pick = True, {}, False
    names = []
    for o in steps:
        name = o.step.split("(")[0]
        if name == "pickUp":
            seen_pick = True
        if seen_pick and name in STAGES and name not in out:
            names.append(name)
            ok = ok and o.success
            out[name] = ok
    for s in STAGES:
        out.setdefault(s, False)
    return out


def operator_rows(episode: dict, result: dict) -> list[dict]:
    """One row per executed operator: what ran, whether it worked, how long it took."""
    return [dict(**episode, order=i, step=o.step, success=o.success, decisions=o.decisions,
                 seconds=round(o.seconds, 3), reason=o.reason, plan=" ; ".join(result["plan"]))
            for i, o in enumerate(result["outcomes"])]


def pick_and_place_rows(dcfg, objects, modes, seeds: int, episodes: int, progress=None, operators=None,
                        first_seed: int = 0) -> pd.DataFrame:
    rows = []
    for obj in objects:
        for mode in modes:
            for seed in range(first_seed, first_seed + seeds):
                for ep in range(episodes):
                    cfg = dcfg.copy()
                    cfg.task.name, cfg.object, cfg.mode, cfg.seed = "pick_and_place", obj, mode, seed * 1000 + ep
                    r = run_episode(cfg)
                    if operators is not None:
                        operators.extend(operator_rows(dict(object=obj, mode=mode, seed=seed, episode=ep), r))
                    row = dict(object=obj, mode=mode, seed=seed, episode=ep, success=r["success"],
                               failed=r["failed_operator"], **stage_successes(r["outcomes"]))
                    row["release"] = row["release"] and r["success"]
                    rows.append(row)
                    if progress:
                        progress(row)
    return pd.DataFrame(rows)


def clear_and_place_rows(dcfg, counts, seeds: int, episodes: int, progress=None, operators=None,
                         first_seed: int = 0) -> pd.DataFrame:
    rows = []
    for n in counts:
        for seed in range(first_seed, first_seed + seeds):
            for ep in range(episodes):
                cfg = dcfg.copy()
                cfg.task.name, cfg.obstacles, cfg.seed = "clear_and_place", n, seed * 1000 + ep
                r = run_episode(cfg)
                if operators is not None:
                    operators.extend(operator_rows(dict(obstacles=n, seed=seed, episode=ep), r))
                to_clear = r["obstacles"]
                row = dict(obstacles=n, wide=int(dcfg.wide_obstacles), seed=seed, episode=ep, success=r["success"],
                           failed=r["failed_operator"],
                           blockers=to_clear, cleared=r["obstacles_cleared"] / to_clear if to_clear else 1.0,
                           plan_length=len(r["plan"]))
                rows.append(row)
                if progress:
                    progress(row)
    return pd.DataFrame(rows)


def arrange_rows(dcfg, seeds: int, episodes: int, progress=None, operators=None, first_seed: int = 0) -> pd.DataFrame:
    """Arrange episodes: whole-task success and the fraction of objects that ended in their cells."""
    rows = []
    for seed in range(first_seed, first_seed + seeds):
        for ep in range(episodes):
            cfg = dcfg.copy()
            cfg.task.name, cfg.seed = "arrange", seed * 1000 + ep
            r = run_episode(cfg)
            if operators is not None:
                operators.extend(operator_rows(dict(objects=int(dcfg.arranged), seed=seed, episode=ep), r))
            row = dict(objects=int(dcfg.arranged), seed=seed, episode=ep, success=r["success"],
                       failed=r["failed_operator"], in_place=r["in_place"])
            rows.append(row)
            if progress:
                progress(row)
    return pd.DataFrame(rows)


def arrange_table(df: pd.DataFrame) -> str:
    lines = ["| objects | task success | objects in their cells |", "| --- | --- | --- |"]
    for n, g in df.groupby("objects"):
        per_seed = g.groupby("seed")[["success", "in_place"]].mean()
        lines.append(f"| {n} | {ci(per_seed['success'])} | {ci(per_seed['in_place'])} |")
    return "\n".join(lines)


def ci(series_by_seed) -> str:
    mean, half = t_interval(list(series_by_seed))
    return f"{100 * mean:.0f} ± {100 * (0 if half is None else half):.1f}"


def pick_and_place_table(df: pd.DataFrame) -> str:
    """Stages count each operator's first run; ``task`` is whole-task success, replans included."""
    lines = ["| object | mode | pickUp | move | place | release | task | paper (pickUp/move/place/release) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for (obj, mode), g in df.groupby(["object", "mode"], sort=False):
        per_seed = g.groupby("seed")[[*STAGES, "success"]].mean()
        cells = [ci(per_seed[s]) for s in (*STAGES, "success")]
        paper = "/".join(map(str, PAPER_PNP.get((obj, mode), ())))
        lines.append(f"| {obj} | {mode} | " + " | ".join(cells) + f" | {paper} |")
    return "\n".join(lines)


def cross_robot_table(rows: dict[str, pd.DataFrame]) -> str:
    """Whole-task pick-and-place success, one row per label (a robot, a runtime setting),
    the object x mode cells as columns: mean over seeds ± 95 % half-width, and the total."""
    cells = list(dict.fromkeys((o, m) for df in rows.values() for o, m in zip(df["object"], df["mode"])))
    lines = ["| robot | " + " | ".join(f"{o} {m}" for o, m in cells) + " | all |",
             "| --- |" + " --- |" * (len(cells) + 1)]
    for label, df in rows.items():
        out = []
        for o, m in cells:
            g = df[(df["object"] == o) & (df["mode"] == m)]
            out.append(ci(g.groupby("seed")["success"].mean()) if len(g) else "-")
        out.append(f"{int(df['success'].sum())} / {len(df)}")
        lines.append(f"| {label} | " + " | ".join(out) + " |")
    return "\n".join(lines)


def clear_and_place_table(df: pd.DataFrame) -> str:
    """One row per obstacle count (and count of wide obstacles, pushed aside, where there are)."""
    lines = ["| obstacles | task success | obstacles cleared | paper (success / cleared) |", "| --- | --- | --- | --- |"]
    wide = df["wide"] if "wide" in df else pd.Series(0, index=df.index)
    for (n, w), g in df.assign(wide=wide).groupby(["obstacles", "wide"]):
        per_seed = g.groupby("seed")[["success", "cleared"]].mean()
        p = PAPER_CAP.get(int(n), ("?", "?")) if w == 0 else ("-", "-")
        label = f"{n}" + (f" ({w} wide)" if w else "")
        lines.append(f"| {label} | {ci(per_seed['success'])} | {ci(per_seed['cleared'])} | {p[0]} / {p[1]} |")
    return "\n".join(lines)


EPISODE_KEYS = {"pick_and_place": ["object", "mode", "seed", "episode"], "clear_and_place": ["obstacles", "seed", "episode"]}


def combine_runs(run_dirs) -> tuple[str, pd.DataFrame, pd.DataFrame]:
    """The results.csv and operators.csv of several evaluate_tasks runs of one experiment (a
    table split with multirun), as (experiment, episodes, operators). An episode found in two
    runs, runs of both experiments, or a run without results.csv is an error."""
    episodes, operators = [], []
    for run in map(Path, run_dirs):
        if not (run / "results.csv").exists():
            raise FileNotFoundError(f"{run}: no results.csv (an unfinished run keeps results.partial.csv)")
        episodes.append(pd.read_csv(run / "results.csv"))
        if (run / "operators.csv").exists():
            operators.append(pd.read_csv(run / "operators.csv"))
    if not episodes:
        raise ValueError("no run folders given")
    kinds = {"pick_and_place" if "object" in df.columns else "clear_and_place" for df in episodes}
    if len(kinds) != 1:
        raise ValueError(f"runs of different experiments: {sorted(kinds)}")
    experiment = kinds.pop()
    df = pd.concat(episodes, ignore_index=True)
    twice = df[df.duplicated(EPISODE_KEYS[experiment], keep=False)]
    if len(twice):
        raise ValueError(f"{len(twice)} episode rows appear in more than one run, e.g. {twice.iloc[0][EPISODE_KEYS[experiment]].to_dict()}")
    if experiment == "pick_and_place":  # the paper's row order: objects as in its tables, top before lat
        order = {v: i for i, v in enumerate([*dict.fromkeys(o for o, _ in PAPER_PNP), "top", "lat"])}
        df = df.sort_values(["object", "mode"], key=lambda col: col.map(lambda v: order.get(v, len(order))),
                            kind="stable", ignore_index=True)
    return experiment, df, pd.concat(operators, ignore_index=True) if operators else pd.DataFrame()


def stamp(skills_dir, robot: str | None = None) -> str:
    """What a table was measured with: the commit (``+changes`` when the work tree differs),
    the robot and the weights version of every trained skill in ``skills_dir``."""
    root = repo_path(".")
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True, text=True,
                                check=True).stdout.strip()
        changed = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                                 capture_output=True, text=True, check=True).stdout.strip()
        commit += "+changes" if changed else ""
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    folders = sorted(p for p in repo_path(skills_dir).iterdir() if (p / SPEC).is_file() and not p.name.startswith("."))
    versions = [f"{p.name}={v}" for p in folders if (v := weights_version(p)) is not None]
    return ", ".join([f"commit {commit}", *([f"robot {robot}"] if robot else []), *versions])


def run_policy(run) -> str:
    """The policy an evaluate_tasks run used, from the first line of its table.md."""
    first = (Path(run) / "table.md").read_text().splitlines()[0] if (Path(run) / "table.md").exists() else ""
    if not first.startswith("policy="):
        raise ValueError(f"{run}: table.md does not start with 'policy=...'")
    return first.removeprefix("policy=")


def run_stamp(run) -> str:
    """The stamp line of an evaluate_tasks run's table.md ("" for runs made before stamps)."""
    lines = (Path(run) / "table.md").read_text().splitlines()
    return lines[1].removeprefix("stamp: ") if len(lines) > 1 and lines[1].startswith("stamp: ") else ""


def write_tables(experiment: str, df: pd.DataFrame, operators: pd.DataFrame, out, policy: str, stamp: str = "") -> str:
    """results.csv, operators.csv, table.md (headed by the policy and the ``stamp``) and
    chart.png in ``out``; returns the table."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    table = {"pick_and_place": pick_and_place_table, "clear_and_place": clear_and_place_table,
             "arrange": arrange_table}[experiment](df)
    df.to_csv(out / "results.csv", index=False)
    operators.to_csv(out / "operators.csv", index=False)
    head = f"policy={policy}\n" + (f"stamp: {stamp}\n" if stamp else "")
    (out / "table.md").write_text(f"{head}\n{table}\n")
    bar_chart(df, experiment, out / "chart.png")
    return table


def bar_chart(df: pd.DataFrame, experiment: str, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4))
    if experiment == "pick_and_place":
        keys = list(df.groupby(["object", "mode"], sort=False).groups)
        ours = [100 * df[(df.object == o) & (df["mode"] == m)]["success"].mean() for o, m in keys]
        paper = [PAPER_PNP.get(k, (0, 0, 0, 0))[3] for k in keys]
        labels = [f"{o}\n{m}" for o, m in keys]
    elif experiment == "arrange":
        keys = sorted(df.objects.unique())
        ours = [100 * df[df.objects == n]["success"].mean() for n in keys]
        paper = [0 for _ in keys]
        labels = [f"{n} objects" for n in keys]
    else:
        keys = sorted(df.obstacles.unique())
        ours = [100 * df[df.obstacles == n]["success"].mean() for n in keys]
        paper = [PAPER_CAP.get(int(n), (0, 0))[0] for n in keys]
        labels = [f"{n} obstacles" for n in keys]
    x = np.arange(len(keys))
    ax.bar(x - 0.2, ours, 0.4, label="vdemo")
    ax.bar(x + 0.2, paper, 0.4, label="paper")
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_ylabel("whole-task success %")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
