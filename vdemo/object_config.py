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
from itertools import pairwise
from typing import Any

import numpy as np
from omegaconf import MISSING, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from vdemo.config import OBJECT_DIR, ConfigError  # OBJECT_DIR: not a Hydra group, so `object=` stays a plain key

SHAPES = ("cylinder", "box", "revolution")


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


@dataclass(frozen=True)
class ObjectSpec:
    kind: str  # the object's name (its config file)
    half_extents: tuple[float, float, float]
    mass: float
    profile: tuple[tuple[float, float], ...] = ()  # (z from the base, radius) for revolutions
    shell_from: float | None = None  # z from the base above which the object is a thin shell
    shape: str = "revolution"  # cylinder | box | revolution

    @property
    def narrowest_width(self) -> float:
        """The narrowest width a parallel grasp can close on: a revolution's thinnest ring (a
        glass's stem, a bottle's neck), a box's or cylinder's width. Its bounding box, all a
        skill observes, can be wider than the hand opens while this is not."""
        if self.profile:
            return 2 * min(r for _, r in self.profile)
        return 2 * min(self.half_extents[:2])


SHELL_THICKNESS = 0.002  # glass wall of a wine glass's bowl


def sample_object(kind: str, rng: np.random.Generator) -> ObjectSpec:
    """One object of config ``kind``, its sizes and mass drawn from the config's ranges."""
    cfg = object_config(kind)
    mass = float(rng.uniform(*cfg.mass))
    if cfg.shape == "cylinder":
        r = rng.uniform(*cfg.diameter) / 2
        h = rng.uniform(*cfg.height)
        return ObjectSpec(kind, (r, r, h / 2), mass, shape="cylinder")
    if cfg.shape == "box":
        e = rng.uniform(*cfg.edge) / 2
        return ObjectSpec(kind, (e, e, e), mass, shape="box")
    shell_from = None
    if cfg.scale is not None:
        scale = rng.uniform(*cfg.scale)
        prof = [(z * scale, r * scale) for z, r in cfg.profile]
        shell_from = None if cfg.shell_from is None else cfg.shell_from * scale
    else:
        radius = rng.uniform(*cfg.diameter) / 2
        prof = [(z, f * radius) for z, f in cfg.profile]
        shell_from = cfg.shell_from
    rmax, height = max(r for _, r in prof), prof[-1][0]
    return ObjectSpec(kind, (rmax, rmax, height / 2), mass, tuple(prof), shell_from, shape="revolution")


def piece_volumes(profile, shell_from: float | None = None) -> list[float]:
    """Material volume of each frustum between consecutive rings: solid, or above
    ``shell_from`` a wall of SHELL_THICKNESS (a glass's bowl is hollow, so its mass, and its
    centre of mass, sit far lower than a solid glass-shaped body's)."""
    out = []
    for (z0, r0), (z1, r1) in pairwise(profile):
        if shell_from is not None and z0 >= shell_from - 1e-9:
            out.append(np.pi * (r0 + r1) * np.hypot(z1 - z0, r1 - r0) * SHELL_THICKNESS)
        else:
            out.append(np.pi * (r0**2 + r0 * r1 + r1**2) * (z1 - z0) / 3)
    return out
