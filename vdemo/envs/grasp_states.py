"""Dataset of grasp-and-lift end states: the place task's initial states (paper §4.6).

One record per successful grasp: object size and mass, the object's pose in the gripper
base frame, the gripper's world orientation and the finger opening. Stored as a
memory-mapped TensorDict folder, written to a temporary folder and renamed into place so a
killed writer never leaves a half dataset. Any grasp source (scripted operator, learned
policy) writes through ``save_grasp_states``; ``load_grasp_states`` reads without pickle,
refuses unknown fields and checks every field against its checksum.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDict

from vdemo import geometry as geo
from vdemo import storage

FORMAT_VERSION = 1
INFO = "info.json"
FIELDS = {
    "object_radius": (),
    "object_height": (),
    "object_mass": (),
    "object_pos_in_gripper": (3,),
    "object_quat_in_gripper": (4,),
    "gripper_quat": (4,),
    "finger_opening": (),
}


class GraspStatesError(ValueError):
    """The grasp-states dataset is missing, truncated or has the wrong fields."""


def record_grasp_state(physics) -> dict:
    """Read one end state from a live training physics (gripper holding the object)."""
    from vdemo.robots.floating_gripper import PAD_CENTER_Z

    obj_pos, obj_quat = physics.object_pose()
    g_quat = physics.gripper_quat()
    rot = geo.quat_to_mat(g_quat)
    base = physics.ee_pos() - rot @ np.array([0, 0, PAD_CENTER_Z])
    if physics.object_kind() != "cylinder":
        raise GraspStatesError(f"a grasp state holds a cylinder; this episode's object is a {physics.object_kind()} "
                               "(env.world.object_box_fraction, tabletop_fraction): place starts from cylinders only")
    radius, height = physics.object_size()
    return dict(
        object_radius=radius, object_height=height,
        object_mass=float(physics.model.ptr.body_mass[physics._ids()["obj_body"]]),
        object_pos_in_gripper=rot.T @ (obj_pos - base),
        object_quat_in_gripper=geo.quat_mul(geo.quat_conj(g_quat), obj_quat),
        gripper_quat=g_quat, finger_opening=physics.finger_opening(),
    )


def save_grasp_states(path: str | Path, records: list[dict], source: str) -> Path:
    path = Path(path)
    if not records:
        raise GraspStatesError("no grasp states to save")
    td = TensorDict(
        {k: torch.as_tensor(np.array([r[k] for r in records]), dtype=torch.float64) for k in FIELDS},
        batch_size=[len(records)],
    )
    tmp = storage.tmp_sibling(path)
    tmp.parent.mkdir(parents=True, exist_ok=True)
    td.memmap(tmp)
    info = {"format_version": FORMAT_VERSION, "source": source, "count": len(records),
            "sha256": {k: _digest(td[k]) for k in FIELDS}}
    (tmp / INFO).write_text(json.dumps(info, indent=1))
    storage.replace_dir(tmp, path)
    return path


def load_grasp_states(path: str | Path) -> TensorDict:
    path = Path(path)
    if not path.is_dir():
        raise GraspStatesError(
            f"grasp-states dataset {path} not found; create it with "
            "`python scripts/make_grasp_states.py` (or from a trained grasp policy)"
        )
    try:
        info = json.loads((path / INFO).read_text())
        td = storage.load_tensor_folder(path, set(FIELDS), f"grasp-states dataset {path}")
    except (OSError, json.JSONDecodeError, storage.StorageError) as err:  # pickle-free: unknown fields refused
        raise GraspStatesError(f"grasp-states dataset {path} cannot be read: {err}") from None
    if info.get("format_version") != FORMAT_VERSION:
        raise GraspStatesError(f"{path}: format_version {info.get('format_version')!r}, expected {FORMAT_VERSION}")
    n = td.batch_size[0] if td.batch_dims else 0
    if n == 0 or n != info.get("count"):
        raise GraspStatesError(f"{path}: {n} records, but {INFO} says {info.get('count')}")
    for key, shape in FIELDS.items():
        if key not in td.keys():
            raise GraspStatesError(f"{path}: field {key!r} is missing")
        if tuple(td[key].shape) != (n, *shape):
            raise GraspStatesError(f"{path}: field {key!r} has shape {tuple(td[key].shape)}, expected {(n, *shape)}")
        if _digest(td[key]) != info.get("sha256", {}).get(key):
            raise GraspStatesError(f"{path}: field {key!r} does not match its checksum (truncated or corrupt)")
    return td


def _digest(t: torch.Tensor) -> str:
    return hashlib.sha256(t.contiguous().numpy().tobytes()).hexdigest()
