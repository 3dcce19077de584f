"""Train a skill: ``python scripts/train.py task=grasp stage=fixed_height``.

Training (PPO + GAIL + BC, issue 4) is not implemented yet: for now this builds the
configured environment, runs one rollout with a random policy, and says so.
"""

import hydra
from omegaconf import DictConfig

from vdemo.config import register_configs, validate
from vdemo.envs.make import make_env

register_configs()


@hydra.main(config_path="../conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    validate(cfg)
    print("NOTE: training is not implemented yet; building the env and running one random rollout.")
    env = make_env(cfg, seed=cfg.seed)
    td = env.rollout(cfg.task.max_steps, break_when_any_done=True)
    end = td[-1]["next"]
    print(
        f"task={cfg.task.name} stage={cfg.stage.name}: observation {tuple(td['observation'].shape[1:])}, "
        f"{td.numel()} steps, return {td['next', 'reward'].sum().item():.3f}, "
        f"success={bool(end['success'].item())}, failure={env.dm_task.failure or 'none'}"
    )


if __name__ == "__main__":
    main()
