"""Atomic checkpoints and the "latest result" registry used by ``init_from: latest:<task>/<stage>``."""

from __future__ import annotations

import os
from pathlib import Path

import torch

from vdemo.config import ConfigError, repo_path

REGISTRY = "runs/latest"  # VDEMO_REGISTRY overrides it (tests point it at a temporary folder)


def registry_root() -> Path:
    return repo_path(os.environ.get("VDEMO_REGISTRY", REGISTRY))


def save_atomic(obj, path: str | Path) -> Path:
    """torch.save to a temporary file, then rename: a killed run never leaves half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    torch.save(obj, tmp)
    os.replace(tmp, path)
    return path


def load(path: str | Path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"checkpoint {path} not found")
    try:
        return torch.load(path, map_location="cpu", weights_only=False)
    except Exception as err:  # any failure means an unreadable checkpoint
        raise ConfigError(f"checkpoint {path} cannot be read: {err}") from err


def register_latest(task: str, stage: str, checkpoint: Path) -> None:
    entry = registry_root() / task / stage
    entry.parent.mkdir(parents=True, exist_ok=True)
    tmp = entry.with_name(f".{entry.name}.tmp")
    tmp.write_text(str(Path(checkpoint).resolve()))
    os.replace(tmp, entry)


def resolve(spec: str | None) -> Path | None:
    """``latest:<task>/<stage>`` -> that run's final checkpoint; a path -> itself."""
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
    if not path.is_file():
        raise ConfigError(f"init_from={spec}: checkpoint {path} not found")
    return path
