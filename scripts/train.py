"""Train a skill stage: ``python scripts/train.py task=grasp stage=fixed_height``.

Phases as the stage lists them (PPO+GAIL+BC, then PPO+GAIL), each from the previous one's
weights; ``stage=random_height`` starts from the latest ``fixed_height`` run; ``task=place``
starts episodes from successful grasps of the latest trained grasp policy.
``hydra.run.dir=<run> resume=true`` continues a killed run.
"""

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from vdemo.config import register_configs, validate
from vdemo.training.place_starts import grasp_states_for_place
from vdemo.training.trainer import train

register_configs()


@hydra.main(config_path="../conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    validate(cfg)
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    states = grasp_states_for_place(cfg, run_dir) if cfg.task.name == "place" else None
    result = train(cfg, run_dir, grasp_states=states)
    last = result["rows"][-1] if result["rows"] else {}
    print(f"done: {result['updates']} updates, final checkpoint {result['final']}, "
          f"recent success {last.get('success_recent', float('nan')):.3f}")


if __name__ == "__main__":
    main()
