"""Observation and action layouts, and the observation fields and success tests both worlds
compute: the one place where field names, sizes, order and meaning are defined.

The training tasks and the deployment adapter read their own scene (a dm_control physics,
an arm in a tabletop scene, in a skill frame) and hand the same quantities to
``observation_fields`` and to the success tests below; anything that reads an observation
(scripted operator, adapters, datasets) uses ``Layout.unpack`` or ``Layout.slice``, so the
order cannot drift between producer and consumer.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from vdemo import geometry as geo
from vdemo.config import GRASP_TYPES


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

    @cached_property
    def _spans(self) -> tuple[tuple[str, int, int, int], ...]:
        """(name, start, stop, size) of each field: ``pack`` runs every decision."""
        starts = np.cumsum([0] + [n for _, n in self.fields]).tolist()
        return tuple((k, a, a + n, n) for (k, n), a in zip(self.fields, starts))

    @cached_property
    def _name_set(self) -> frozenset:
        return frozenset(self.names)

    def pack(self, values: dict[str, np.ndarray]) -> np.ndarray:
        """One float32 vector from named fields; every field present, each of its size."""
        if values.keys() != self._name_set:
            missing = set(self.names) - set(values)
            extra = set(values) - set(self.names)
            raise KeyError(f"layout {self.name!r}: missing {sorted(missing)}, unknown {sorted(extra)}")
        out = np.empty(self.size, np.float32)
        for k, start, stop, n in self._spans:
            v = values[k]
            if len(v) != n:  # fields are flat sequences; a 2-D array fails here too
                raise ValueError(f"layout {self.name!r}: field {k!r} has {len(v)} entries, expected {n}")
            out[start:stop] = v
        return out

    def unpack(self, obs) -> dict:
        """Named views of an observation (numpy array or torch tensor, any batch shape)."""
        if obs.shape[-1] != self.size:
            raise ValueError(f"layout {self.name!r} expects {self.size} numbers, got {obs.shape[-1]}")
        return {k: obs[..., self.slice(k)] for k in self.names}

    def unpack_scene(self, obs) -> dict:
        """``unpack`` of an observation of this layout, or of it with the hand's descriptor
        after it (``layout_for``): what the operators read, who act alike for any hand."""
        if obs.shape[-1] == self.size + HAND[1] and HAND not in self.fields:
            obs = obs[..., :self.size]
        return self.unpack(obs)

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

# push: no grasp to report; the object's box is seen from the hand (as in grasp), the zone as in place
PUSH_LAYOUT = Layout(
    "push",
    (
        ("corners_rel_ee", 24),
        ("base_to_zone", 3),
        ("object_quat", 4),
        ("object_linvel", 3),
        ("object_angvel", 3),
        ("zone_pos", 3),
        ("ee_pos", 3),
        ("gripper_quat", 4),
        ("gripper_linvel", 3),
        ("gripper_angvel", 3),
    ),
)

LAYOUTS = {"grasp": GRASP_LAYOUT, "place": PLACE_LAYOUT, "push": PUSH_LAYOUT}

# With ``env.observe_hand``, every layout ends with the hand's descriptor: the gripper's body
# as numbers (metres), drawn each episode in the randomised training world and read from the
# robot's hand body at deployment, so that one policy can act for hands of other sizes.
HAND_DESCRIPTOR = ("pad_half_width", "pad_half_length", "usable_depth", "palm_half_x", "palm_half_y",
                   "wrist_radius", "wrist_length")
HAND = ("hand", len(HAND_DESCRIPTOR))


def layout_for(name: str, observe_hand: bool) -> Layout:
    """The layout ``name`` (LAYOUTS), with the hand's descriptor last when ``observe_hand``:
    weights trained without it widen to it by zero columns (``training.agent``)."""
    base = LAYOUTS[name]
    return Layout(name, base.fields + (HAND,)) if observe_hand else base


def task_layout(cfg) -> Layout:
    """The observation layout of ``cfg``'s task (each task observes the layout of its name), as
    its envs build it and its weights read it (``env.observe_hand``)."""
    return layout_for(cfg.task.name, bool(cfg.env.observe_hand))


# The action both worlds take: dP (3) + dq (4) as one continuous "move", and the grip C. The
# policy writes them under these TensorDict keys; the env action is their concatenation.
ACTION_LAYOUT = Layout("action", (("move", 7), ("grip", 1)))
MOVE, GRIP = ("action", "move"), ("action", "grip")
UP = np.array([0.0, 0.0, 1.0])


def split_action(action) -> tuple:
    """(move, grip) parts of an 8-number env action."""
    return action[..., ACTION_LAYOUT.slice("move")], action[..., ACTION_LAYOUT.slice("grip")]


def grasp_type_one_hot(grasp_type: str) -> np.ndarray:
    return np.eye(len(GRASP_TYPES))[GRASP_TYPES.index(grasp_type)]


_ONE_HOT = {t: grasp_type_one_hot(t) for t in GRASP_TYPES}  # read every decision; never written


def base_centre(corners: np.ndarray) -> np.ndarray:
    """Mean of the object's 4 lowest bounding-box corners: its base on the table."""
    return corners[np.argsort(corners[:, 2])[:4]].mean(axis=0)


def base_to_zone(corners: np.ndarray, zone: np.ndarray) -> np.ndarray:
    """Mean of the vectors from the 4 lowest corners to the zone centre (the authors' field)."""
    lowest = corners[np.argsort(corners[:, 2])[:4]]
    return (zone - lowest).mean(axis=0)


def observation_fields(layout: Layout, *, corners, object_pos, object_quat, object_linvel, object_angvel, ee_pos,
                       gripper_quat, gripper_linvel, gripper_angvel, grasped: bool, grasp_type=None, zone=None,
                       hand=None) -> dict:
    """Every field of ``layout`` from one world's scene quantities (all in that world's frame;
    quaternions as read, made canonical here); ``hand``: the descriptor, for a layout with one."""
    fields = dict(object_quat=geo.canonical(object_quat), object_linvel=object_linvel, object_angvel=object_angvel,
                  ee_pos=ee_pos, gripper_quat=geo.canonical(gripper_quat), gripper_linvel=gripper_linvel,
                  gripper_angvel=gripper_angvel, grasped=[float(grasped)])
    if layout.name == "grasp":
        fields.update(corners_rel_ee=(corners - ee_pos).reshape(-1), object_pos=object_pos,
                      grasp_type=_ONE_HOT[grasp_type])
    elif layout.name == "place":
        fields.update(corners=corners.reshape(-1), base_to_zone=base_to_zone(corners, zone), zone_pos=zone)
    elif layout.name == "push":
        fields.update(corners_rel_ee=(corners - ee_pos).reshape(-1), base_to_zone=base_to_zone(corners, zone),
                      zone_pos=zone)
        del fields["grasped"]
    else:
        raise KeyError(f"no observation fields for layout {layout.name!r}")
    if HAND in layout.fields:
        if hand is None:
            raise ValueError(f"layout {layout.name!r} observes the hand: give its descriptor ({', '.join(HAND_DESCRIPTOR)})")
        fields["hand"] = hand
    return fields


def lifted(height: float, start_height: float, task) -> bool:
    """Grasp success height: the object ``task.lift_height`` above its start."""
    return height - start_height >= task.lift_height


def set_down(base_minus_zone: np.ndarray, object_axis: np.ndarray, task) -> bool:
    """Place: the base at the zone's height (``zone_tolerance``) and the object upright
    (``upright_max_deg``); where in the plane counts is the caller's (``within_zone``)."""
    upright = np.rad2deg(geo.tilt_from(object_axis, UP)) <= task.upright_max_deg
    return bool(abs(base_minus_zone[2]) <= task.zone_tolerance and upright)


def within_zone(base_minus_zone: np.ndarray, zone_radius: float) -> bool:
    """Place, in the plane: the base centre within ``zone_radius`` of the zone centre."""
    return bool(np.linalg.norm(base_minus_zone[:2]) <= zone_radius)
