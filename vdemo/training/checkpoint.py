"""Atomic checkpoints and the "latest result" registry used by ``init_from: latest:<task>/<stage>``.

A checkpoint holds tensors and plain containers only (the config as a dict), so it loads
with ``weights_only=True``: a crafted ``.pt`` cannot run code here.
"""

from __future__ import annotations

import os
from pathlib import Path

from vdemo import storage
from vdemo.config import ConfigError, repo_path
from vdemo.skills.repository import ARTIFACTS

REGISTRY = "runs/latest"  # VDEMO_REGISTRY overrides it (tests point it at a temporary folder)


def registry_root() -> Path:
    return repo_path(os.environ.get("VDEMO_REGISTRY", REGISTRY))


def save_atomic(obj, path: str | Path) -> Path:
    return storage.save_torch_atomic(obj, path)


def load(path: str | Path) -> dict:
    try:
        saved = storage.load_torch(path, "checkpoint")
    except storage.StorageError as err:
        raise ConfigError(str(err)) from None
    if not isinstance(saved, dict) or "agent" not in saved or "config" not in saved:
        raise ConfigError(f"checkpoint {path} is not a vdemo training checkpoint (no agent and config)")
    return saved


SKILL_WEIGHTS = (ARTIFACTS["policy"], ARTIFACTS["normalizer"])  # a packaged skill's weights


def register_latest(task: str, stage: str, checkpoint: Path) -> None:
    entry = registry_root() / task / stage
    entry.parent.mkdir(parents=True, exist_ok=True)
    storage.write_text_atomic(entry, str(Path(checkpoint).resolve()))


def resolve(spec: str | None) -> Path | None:
    """``latest:<task>/<stage>`` -> that run's final checkpoint; a path -> itself (a checkpoint,
    or a packaged skill's folder of weights)."""
    if spec is None:
        return None
    if spec.startswith("latest:"):
        entry = registry_root() / spec[len("latest:"):]
        if not entry.is_file():
            raise ConfigError(
                f"init_from={spec}: no finished {spec[7:]} run is registered ({entry} missing); "
                "train that stage first or pass init_from=<checkpoint path>"
            )
        path = Path(entry.read_text().strip())
    else:
        path = repo_path(spec)
    if path.is_dir():
        missing = [f for f in SKILL_WEIGHTS if not (path / f).is_file()]
        if missing:
            raise ConfigError(f"init_from={spec}: folder {path} holds no skill weights ({', '.join(missing)} missing)")
        return path
    if not path.is_file():
        raise ConfigError(f"init_from={spec}: checkpoint {path} not found")
    return path
