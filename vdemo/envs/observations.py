"""Observation layouts: the one place where field names, sizes and order are defined.

Tasks build observations with ``Layout.pack`` from a dict of named fields, and anything
that reads an observation (scripted operator, adapters, datasets) uses ``Layout.unpack``
or ``Layout.slice``, so the order cannot drift between producer and consumer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Layout:
    name: str
    fields: tuple[tuple[str, int], ...]

    @property
    def size(self) -> int:
        return sum(n for _, n in self.fields)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(k for k, _ in self.fields)

    def slice(self, field: str) -> slice:
        start = 0
        for k, n in self.fields:
            if k == field:
                return slice(start, start + n)
            start += n
        raise KeyError(f"observation layout {self.name!r} has no field {field!r}")

    def pack(self, values: dict[str, np.ndarray]) -> np.ndarray:
        """One float32 vector from named fields; every field present, each of its size."""
        if len(values) != len(self.fields) or not all(k in values for k in self.names):
            missing = set(self.names) - set(values)
            extra = set(values) - set(self.names)
            raise KeyError(f"layout {self.name!r}: missing {sorted(missing)}, unknown {sorted(extra)}")
        out = np.empty(self.size, np.float32)
        start = 0
        for k, n in self.fields:
            v = values[k]
            if len(v) != n:  # fields are flat sequences; a 2-D array fails here too
                raise ValueError(f"layout {self.name!r}: field {k!r} has {len(v)} entries, expected {n}")
            out[start:start + n] = v
            start += n
        return out

    def unpack(self, obs) -> dict:
        """Named views of an observation (numpy array or torch tensor, any batch shape)."""
        if obs.shape[-1] != self.size:
            raise ValueError(f"layout {self.name!r} expects {self.size} numbers, got {obs.shape[-1]}")
        return {k: obs[..., self.slice(k)] for k in self.names}

    def to_dict(self) -> dict:
        return {"name": self.name, "fields": [[k, n] for k, n in self.fields]}


GRASP_LAYOUT = Layout(
    "grasp",
    (
        ("corners_rel_ee", 24),
        ("object_pos", 3),
        ("object_quat", 4),
        ("object_linvel", 3),
        ("object_angvel", 3),
        ("ee_pos", 3),
        ("gripper_quat", 4),
        ("gripper_linvel", 3),
        ("gripper_angvel", 3),
        ("grasped", 1),
        ("grasp_type", 2),
    ),
)

PLACE_LAYOUT = Layout(
    "place",
    (
        ("corners", 24),
        ("base_to_zone", 3),
        ("object_quat", 4),
        ("object_linvel", 3),
        ("object_angvel", 3),
        ("zone_pos", 3),
        ("ee_pos", 3),
        ("gripper_quat", 4),
        ("gripper_linvel", 3),
        ("gripper_angvel", 3),
        ("grasped", 1),
    ),
)

LAYOUTS = {"grasp": GRASP_LAYOUT, "place": PLACE_LAYOUT}
