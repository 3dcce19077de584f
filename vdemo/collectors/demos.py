"""Demonstration datasets: one memory-mapped TensorDict folder per episode.

Layout (robomimic/LeRobot style, TorchRL-native):

    <dataset>/info.json              task, observation layout, format version
    <dataset>/episodes/000007/       the episode's steps in TorchRL layout
                                     (observation, action.move, action.grip, next.*)
    <dataset>/episodes/000007/episode.json
                                     seed, grasp type, success, failure, steps, the env config
                                     it was recorded with, a checksum of every tensor, and for
                                     a successful grasp its end state (the place task's start)

An episode is written to a temporary folder and renamed into place, so a run killed midway
leaves every earlier episode readable. ``DemoDataset`` checks the layout against the env's
and every checksum, reads without pickle and refuses fields it does not know, and
``demo_buffer`` serves the transitions to GAIL and BC through one TorchRL replay buffer.
"""

from __future__ import annotations

import hashlib
import json
import uuid
from pathlib import Path

import numpy as np
import torch
from omegaconf import OmegaConf
from tensordict import TensorDict
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
from torchrl.data.replay_buffers.samplers import RandomSampler

from vdemo import storage
from vdemo.envs.observations import GRIP, HAND, MOVE, Layout

FORMAT_VERSION = 1
INFO, EPISODE = "info.json", "episode.json"
STEP_KEYS = (
    "observation", MOVE, GRIP,
    ("next", "observation"), ("next", "reward"), ("next", "done"),
    ("next", "terminated"), ("next", "truncated"), ("next", "success"),
)


class DatasetError(ValueError):
    """A demonstration dataset is missing, corrupt, or does not fit the environment."""


def _digest(t: torch.Tensor) -> str:
    return hashlib.sha256(t.contiguous().numpy().tobytes()).hexdigest()


def _key(k) -> str:
    return ".".join(k) if isinstance(k, tuple) else k


class DemoWriter:
    def __init__(self, path: str | Path, task: str, layout: Layout, append: bool = False,
                 velocity: str = "instantaneous"):
        self.path = Path(path)
        existing = self.path / "episodes"
        if existing.is_dir() and any(p.name.isdigit() for p in existing.iterdir()) and not append:
            raise DatasetError(f"{self.path} already holds episodes; delete it, choose another "
                               "demos.out, or pass demos.append=true to add to it")
        info = {"format_version": FORMAT_VERSION, "task": task, "layout": layout.to_dict()}
        if velocity != "instantaneous":  # datasets from before env.velocity hold instantaneous ones
            info["velocity"] = velocity
        if (self.path / INFO).exists():
            old = json.loads((self.path / INFO).read_text())
            if old != info:
                raise DatasetError(f"{self.path} holds a different dataset ({old['task']}, "
                                   f"{old['layout']['name']}); choose another demos.out")
        else:
            self.path.mkdir(parents=True, exist_ok=True)
            _atomic_text(self.path / INFO, json.dumps(info, indent=1))
        (self.path / "episodes").mkdir(exist_ok=True)

    def next_index(self) -> int:
        done = [int(p.name) for p in (self.path / "episodes").iterdir() if p.name.isdigit()]
        return max(done, default=-1) + 1

    def write(self, steps: TensorDict, meta: dict, cfg, grasp_state: dict | None = None) -> Path:
        steps = steps.select(*STEP_KEYS).cpu()
        index = self.next_index()
        final = self.path / "episodes" / f"{index:06d}"
        tmp = self.path / "episodes" / f".tmp-{uuid.uuid4().hex[:8]}"
        steps.memmap(tmp)
        meta = dict(meta, steps=int(steps.batch_size[0]), index=index,
                    env_config=OmegaConf.to_container(cfg, resolve=True) if OmegaConf.is_config(cfg) else cfg,
                    sha256={_key(k): _digest(steps[k]) for k in STEP_KEYS})
        if grasp_state is not None:
            record = {k: np.asarray(v, float).tolist() for k, v in grasp_state.items()}
            meta.update(grasp_state=record, grasp_state_sha256=_record_digest(record))
        (tmp / EPISODE).write_text(json.dumps(meta, indent=1))
        tmp.rename(final)
        return final


def episode_metas(path: str | Path) -> list[dict]:
    """The metadata of every complete episode of a dataset folder, in order ([] if none)."""
    folder = Path(path) / "episodes"
    if not folder.is_dir():
        return []
    return [json.loads((p / EPISODE).read_text()) for p in sorted(folder.iterdir()) if p.name.isdigit()]


def _record_digest(record: dict) -> str:
    return hashlib.sha256(json.dumps(record, sort_keys=True).encode()).hexdigest()


def grasp_state_record(meta: dict, where) -> dict | None:
    """An episode's stored grasp end state (checked against its checksum), or None."""
    record = meta.get("grasp_state")
    if record is None:
        return None
    if _record_digest(record) != meta.get("grasp_state_sha256"):
        raise DatasetError(f"{where}: grasp_state does not match its checksum")
    return record


def _atomic_text(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    tmp.replace(path)


class DemoDataset:
    def __init__(self, path: str | Path, layout: Layout | None = None, velocity: str | None = None):
        self.path = Path(path)
        if not (self.path / INFO).is_file():
            raise DatasetError(f"{self.path} is not a demonstration dataset (no {INFO}); "
                               "record one with `python scripts/record_demos.py`")
        try:
            self.info = json.loads((self.path / INFO).read_text())
        except json.JSONDecodeError as err:
            raise DatasetError(f"{self.path / INFO} is corrupt: {err}") from None
        if self.info.get("format_version") != FORMAT_VERSION:
            raise DatasetError(f"{self.path}: format_version {self.info.get('format_version')}, expected {FORMAT_VERSION}")
        if layout is not None:
            check_layout(self.info["layout"], layout, self.path)
        if velocity is not None and self.velocity != velocity:
            raise DatasetError(f"{self.path} holds {self.velocity} velocities, the env observes {velocity} ones "
                               "(env.velocity); record demos with the same env.velocity")
        self.episodes = sorted(p for p in (self.path / "episodes").iterdir() if p.name.isdigit())
        if not self.episodes:
            raise DatasetError(f"{self.path} has no complete episode")

    @property
    def task(self) -> str:
        return self.info["task"]

    @property
    def velocity(self) -> str:
        """What the observations' velocities mean (``env.velocity`` when recorded)."""
        return self.info.get("velocity", "instantaneous")

    def meta(self, i: int) -> dict:
        return json.loads((self.episodes[i] / EPISODE).read_text())

    def episode(self, i: int) -> TensorDict:
        folder = self.episodes[i]
        try:
            meta = json.loads((folder / EPISODE).read_text())
            td = storage.load_tensor_folder(folder, {_key(k) for k in STEP_KEYS}, f"episode {folder}")
        except (OSError, json.JSONDecodeError, storage.StorageError) as err:  # pickle-free: unknown fields refused
            raise DatasetError(f"episode {folder} cannot be read: {err}") from None
        for k in STEP_KEYS:
            if k not in td.keys(include_nested=True):
                raise DatasetError(f"episode {folder}: field {_key(k)!r} is missing")
            if td[k].shape[0] != meta["steps"] or _digest(td[k]) != meta["sha256"][_key(k)]:
                raise DatasetError(f"episode {folder}: field {_key(k)!r} is truncated or corrupt")
        return td

    def __len__(self) -> int:
        return len(self.episodes)

    def transitions(self) -> TensorDict:
        """All steps of all episodes, with ``episode`` and ``step`` indices."""
        parts = []
        for i in range(len(self)):
            td = self.episode(i).to_tensordict()
            n = td.batch_size[0]
            td["episode"] = torch.full((n,), i, dtype=torch.long)
            td["step"] = torch.arange(n)
            parts.append(td)
        return torch.cat(parts)


def check_layout(stored: dict, layout: Layout, where) -> None:
    if stored != layout.to_dict():
        hand = [list(HAND)] in [f[-1:] for f in (stored.get("fields") or [[]], layout.to_dict()["fields"])]
        raise DatasetError(
            f"{where}: observation layout {stored.get('name')} {stored.get('fields')} does not match "
            f"the env's {layout.name} {layout.to_dict()['fields']}"
            + ("; record the demos with the env's env.observe_hand" if hand else "")
        )


def demo_buffer(dataset: DemoDataset, batch_size: int | None = None, transform=None) -> TensorDictReplayBuffer:
    """A replay buffer of expert transitions, sampled uniformly (GAIL and BC both use it).
    ``transform`` maps the transitions once before storing (e.g. into policy action space).
    Without ``batch_size`` every ``sample`` names its size (GAIL's follows the PPO minibatch,
    whose last one is shorter; TorchRL warns when a sample's size differs from the default)."""
    data = dataset.transitions()
    if transform is not None:
        data = transform(data)
    buffer = TensorDictReplayBuffer(
        storage=LazyTensorStorage(data.batch_size[0]), sampler=RandomSampler(), batch_size=batch_size
    )
    buffer.extend(data)
    return buffer
