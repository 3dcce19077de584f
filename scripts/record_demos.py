"""Record demonstrations: ``python scripts/record_demos.py task=grasp demos.n=50 demos.operator=scripted``.

``demos.operator=keyboard`` opens the teleoperation window (needs a display) and prints the
key map; ``demos.operator=spacemouse`` needs ``pip install -e '.[spacemouse]'`` and the device
and uses the same window and keys. Closing the window stops the run: what was kept stays.
"""

import hydra
from omegaconf import DictConfig
from tqdm import tqdm

from vdemo.cli import user_errors
from vdemo.collectors.recorder import record
from vdemo.config import register_configs, validate


@hydra.main(config_path="../conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    with user_errors():
        validate(cfg)
        run(cfg)


def run(cfg) -> None:
    frontend = None
    if cfg.demos.operator != "scripted":
        from vdemo.collectors.keys import KEY_MAP
        from vdemo.collectors.teleop_session import PersonFrontend

        print(KEY_MAP)
        frontend = PersonFrontend(cfg)
    bar = tqdm(total=cfg.demos.n, desc=f"{cfg.task.name} demos", unit="ep")

    def progress(stats):
        bar.n = sum(stats.kept(k) for k in stats.attempts) + sum(stats.existing.values())
        bar.set_postfix(attempts=sum(stats.attempts.values()))
        bar.refresh()

    try:
        stats = record(cfg, frontend=frontend, progress=progress)
    finally:
        bar.close()
        if frontend is not None:
            frontend.close()
    print(stats.summary())


if __name__ == "__main__":
    register_configs()
    main()
