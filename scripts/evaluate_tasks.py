"""Reproduce the paper's deployment tables on the Panda.

    python scripts/evaluate_tasks.py experiment=pick_and_place        # Tables 1-2
    python scripts/evaluate_tasks.py experiment=clear_and_place       # Table 3
    python scripts/evaluate_tasks.py experiment=clear_and_place obstacle_counts=[3] wide_obstacles=1
    python scripts/evaluate_tasks.py experiment=arrange arranged=3    # push 3 objects into a row
    python scripts/evaluate_tasks.py experiment=pick_and_place policy=scripted seeds=2 episodes=5

Writes results.csv (an episode a row), operators.csv (an operator a row: step, outcome,
decisions, seconds), table.md and chart.png into the Hydra run folder; while it runs, each
finished episode is appended to results.partial.csv.
"""

from pathlib import Path

import hydra
import pandas as pd
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig
from tqdm import tqdm

from vdemo.cli import user_errors
from vdemo.deploy import evaluation as ev
from vdemo.deploy_config import register_deploy_configs, validate_evaluate_tasks


@hydra.main(config_path="../conf", config_name="evaluate_tasks", version_base="1.3")
def main(cfg: DictConfig) -> None:
    with user_errors():
        validate_evaluate_tasks(cfg)
    out = Path(HydraConfig.get().runtime.output_dir)
    stamp = ev.stamp(cfg.skills, cfg.robot.name)  # the code and skills the episodes run with
    operators: list[dict] = []
    partial = out / "results.partial.csv"  # an episode a row as it ends: a killed run keeps them

    def keep(row: dict) -> None:
        pd.DataFrame([row]).to_csv(partial, mode="a", header=not partial.exists(), index=False)
        bar.update()
    if cfg.experiment == "pick_and_place":
        total = len(cfg.objects) * len(cfg.modes) * cfg.seeds * cfg.episodes
        bar = tqdm(total=total, desc="pick_and_place")
        df = ev.pick_and_place_rows(cfg, list(cfg.objects), list(cfg.modes), cfg.seeds, cfg.episodes,
                                    progress=keep, operators=operators, first_seed=cfg.first_seed)
    elif cfg.experiment == "clear_and_place":
        bar = tqdm(total=len(cfg.obstacle_counts) * cfg.seeds * cfg.episodes, desc="clear_and_place")
        df = ev.clear_and_place_rows(cfg, list(cfg.obstacle_counts), cfg.seeds, cfg.episodes,
                                     progress=keep, operators=operators, first_seed=cfg.first_seed)
    else:
        bar = tqdm(total=cfg.seeds * cfg.episodes, desc="arrange")
        df = ev.arrange_rows(cfg, cfg.seeds, cfg.episodes, progress=keep, operators=operators, first_seed=cfg.first_seed)
    bar.close()
    policy = cfg.policy + (f", stand_ins=[{','.join(cfg.stand_ins)}]" if cfg.stand_ins else "")
    table = ev.write_tables(cfg.experiment, df, pd.DataFrame(operators), out, policy, stamp=stamp)
    partial.unlink(missing_ok=True)
    print(table)
    print(f"wrote {out}/results.csv, operators.csv, table.md, chart.png")


if __name__ == "__main__":
    register_deploy_configs()
    main()
