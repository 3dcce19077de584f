"""Record demonstrations: ``python scripts/record_demos.py task=grasp demos.n=50 demos.operator=scripted``.

``demos.operator=keyboard`` opens the MuJoCo viewer (needs a display) and prints the key map;
``demos.operator=spacemouse`` needs ``pip install -e '.[spacemouse]'`` and the device.
"""

import time

import hydra
from omegaconf import DictConfig
from tqdm import tqdm

from vdemo.cli import user_errors
from vdemo.collectors.recorder import record
from vdemo.config import register_configs, validate


def viewer_hook(cfg):
    """For a person at the keyboard: a passive viewer, real-time pacing, keys to the operator."""
    import mujoco.viewer

    from vdemo.collectors import devices

    print(devices.KEY_MAP)
    operator = devices.KeyboardOperator()
    state = {"viewer": None}

    def factory(sub, task, seed):
        return operator

    def on_step(env):
        if state["viewer"] is None:
            physics = env.dm_physics
            state["viewer"] = mujoco.viewer.launch_passive(physics.model.ptr, physics.data.ptr,
                                                           key_callback=operator.on_key)
        state["viewer"].sync()
        time.sleep(cfg.env.physics.control_timestep)

    return factory, on_step


@hydra.main(config_path="../conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    with user_errors():
        validate(cfg)
        run(cfg)


def run(cfg) -> None:
    kwargs = {}
    if cfg.demos.operator == "keyboard":
        factory, on_step = viewer_hook(cfg)
        kwargs = dict(operator_factory=factory, on_step=on_step)
    bar = tqdm(total=cfg.demos.n, desc=f"{cfg.task.name} demos", unit="ep")

    def progress(stats):
        bar.n = sum(stats.successes.values()) + sum(stats.existing.values())
        bar.set_postfix(attempts=sum(stats.attempts.values()))
        bar.refresh()

    stats = record(cfg, progress=progress, **kwargs)
    bar.close()
    print(stats.summary())


if __name__ == "__main__":
    register_configs()
    main()
