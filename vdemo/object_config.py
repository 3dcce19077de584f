"""Deployment objects by config: one YAML file per object in ``conf/tabletop_objects/`` (the file's name
is the object's name), typed by ``ObjectConfig``; unknown keys are refused and values checked
when the file loads, each error naming the file and the key.

Shapes: ``cylinder`` (diameter, height), ``box`` (a cube of ``edge``), ``revolution`` (a
profile of (z, r) points turned about z: scaled as a whole by ``scale``, or with its radii
given as fractions of a radius drawn from ``diameter``; ``shell_from`` makes it a thin wall
above that height). Ranges are drawn uniformly, mass first.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

from omegaconf import MISSING, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from vdemo.config import CONF_DIR, ConfigError

SHAPES = ("cylinder", "box", "revolution")
OBJECT_DIR = CONF_DIR / "tabletop_objects"  # not a Hydra group, so `object=` stays a plain key


@dataclass
class ObjectConfig:
    shape: str = MISSING
    mass: list[float] = MISSING  # kg range
    diameter: list[float] | None = None  # cylinder; revolution with radii as fractions
    height: list[float] | None = None  # cylinder
    edge: list[float] | None = None  # box
    scale: list[float] | None = None  # revolution, scaled as a whole
    profile: list[Any] | None = None  # revolution: (z, r) points from the base up (checked below)
    shell_from: float | None = None  # revolution: a thin wall above this (unscaled) height


def object_names() -> tuple[str, ...]:
    """The objects ``conf/tabletop_objects/`` describes."""
    return tuple(sorted(p.stem for p in OBJECT_DIR.glob("*.yaml")))


@functools.lru_cache(maxsize=64)
def object_config(name: str) -> ObjectConfig:
    path = OBJECT_DIR / f"{name}.yaml"
    if not path.is_file():
        raise ConfigError(f"object {name!r} is unknown: no {path}; choose one of {list(object_names())}")
    try:
        cfg = OmegaConf.merge(OmegaConf.structured(ObjectConfig), OmegaConf.load(path))
    except OmegaConfBaseException as err:
        raise ConfigError(f"{path}: {err}".splitlines()[0]) from None
    validate_object(cfg, str(path))
    return OmegaConf.to_object(cfg)


def _range(cfg, key: str, where: str, lo: float = 0.0) -> None:
    value = cfg[key]
    if value is None or len(value) != 2 or not lo < value[0] <= value[1]:
        raise ConfigError(f"{where}: {key}={value} must be a range [low, high] with {lo} < low <= high")


def validate_object(cfg, where: str) -> None:
    if cfg.shape not in SHAPES:
        raise ConfigError(f"{where}: shape={cfg.shape!r}; choose one of {SHAPES}")
    _range(cfg, "mass", where)
    needs = {"cylinder": ("diameter", "height"), "box": ("edge",)}.get(cfg.shape, ())
    for key in needs:
        _range(cfg, key, where)
    if cfg.shape != "revolution":
        extra = [k for k in ("scale", "profile", "shell_from") if cfg[k] is not None]
        if extra:
            raise ConfigError(f"{where}: {extra} apply to shape=revolution only")
        return
    if (cfg.scale is None) == (cfg.diameter is None):
        raise ConfigError(f"{where}: a revolution takes one of scale or diameter")
    _range(cfg, "scale" if cfg.scale is not None else "diameter", where)
    prof = cfg.profile
    if prof is None or len(prof) < 2 or any(not OmegaConf.is_list(p) or len(p) != 2 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in p) for p in prof):
        raise ConfigError(f"{where}: profile must list at least two (z, r) points")
    zs = [p[0] for p in prof]
    if zs[0] != 0 or any(b <= a for a, b in zip(zs, zs[1:])) or any(p[1] <= 0 for p in prof):
        raise ConfigError(f"{where}: profile must start at z=0, rise in z, and keep r > 0")
    if cfg.shell_from is not None and not 0 < cfg.shell_from < zs[-1]:
        raise ConfigError(f"{where}: shell_from={cfg.shell_from} must lie inside the profile's height")
