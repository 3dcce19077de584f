"""Train a skill stage: ``python scripts/train.py task=grasp stage=fixed_height``.

Phases as the stage lists them (PPO+GAIL+BC, then PPO+GAIL), each from the previous one's
weights; ``stage=random_height`` starts from the latest ``fixed_height`` run; ``task=place``
starts episodes from successful grasps of the latest trained grasp policy.
``hydra.run.dir=<run> resume=true`` continues a killed run; a folder that holds a run is
refused unless ``resume=true`` or ``overwrite=true``. A submitit job requeued after a
preemption resumes by itself (``run_folder.requeued``).

``recipe=<name> out=<folder>`` runs a skill's whole recipe instead (conf/recipe/:
every stage and phase, snapshot selection, packaging, evaluation), resumable with
``resume=true`` (vdemo/training/recipe.py).
"""

import logging
import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from vdemo.cli import user_errors
from vdemo.config import register_configs, repo_path, validate
from vdemo.training import run_folder
from vdemo.training.interrupts import interrupts_propagate
from vdemo.training.trainer import train


@hydra.main(config_path="../conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    logging.getLogger("torchrl").setLevel(logging.WARNING)  # its storage set-up notes are not the job's progress
    with interrupts_propagate(), user_errors():  # a preemption's requeue exit reaches submitit
        validate(cfg)
        if cfg.recipe.name is not None:
            from vdemo.training.recipe import run_recipe, state_name

            if cfg.out is not None:
                run_folder.requeued(cfg, repo_path(cfg.out), repo_path(cfg.out) / state_name(cfg.recipe.name))
            result = run_recipe(cfg, list(HydraConfig.get().overrides.task))
            print(f"recipe {cfg.recipe.name}: {len(result['done'])} steps done in {result['out']}")
            return
        run_dir = Path(HydraConfig.get().runtime.output_dir)
        run_folder.requeued(cfg, run_dir)
        result = train(cfg, run_dir)
    last = result["rows"][-1] if result["rows"] else {}
    print(f"done: {result['updates']} updates, final checkpoint {result['final']}, "
          f"recent success {last.get('success_recent', float('nan')):.3f}")
    if not result["registered"]:
        sys.exit(f"error: the run is degenerate ({result['problem']}); kept, but not registered as latest")


if __name__ == "__main__":
    register_configs()
    main()
