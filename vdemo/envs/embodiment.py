"""Embodiment randomisation: the training gripper's body and tracking drawn anew each episode.

A skill learned on one gripper learns that gripper's body: with the Panda's 0.21 m hand it
lowered the hand while still turning it and landed on the object, with its 17 mm pads it
closed off centre, and without the servo feed-forward the arms trailed their targets 2-4x
further than the training gripper; with it they are stiffer than its soft weld, which stops
on an object's top where an arm does not (docs/results.md). Drawing pad size and contact
model, the palm behind the fingers and links reaching in over the object, fingers that close
independently or at one opening, friction, grip force, hand mass, the fingers' opening and
the weld's time constant from ranges that cover the deployed hands makes the skill carry the transfer
instead of runtime rules.

The draw writes the compiled model's arrays (sizes, positions, bounding volumes, types,
friction, force limits, mass) and leaves ``mj_setConst`` to the object resize that follows
in each episode's start; no library does this for dm_control tasks (dm_control's
``variation`` module samples MJCF attributes before compiling, a recompile per episode).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import mujoco
import numpy as np
from omegaconf import OmegaConf

from vdemo.config import HAND_BODIES, ConfigError, repo_path
from vdemo.envs.observations import HAND_DESCRIPTOR
from vdemo.robots.floating_gripper import (
    FINGER_TRAVEL, INNER_LINK_HALF_THICKNESS, INNER_LINK_HALF_WIDTH, INNER_LINK_HIDDEN, INNER_LINK_HIDDEN_X, INNER_LINK_OUT,
    INNER_LINK_SLOPE_DEG, PAD_CENTER_Z, PAD_HALF, PALM_HALF, WRIST_INSIDE,
)

WRIST = ("wrist_radius", "wrist_length")
LINKS = ("link_inset", "link_gap")
FLAGS = ("point_pads", "coupled_fingers")  # true or false; every other field is a number
_SLOPE = np.deg2rad(INNER_LINK_SLOPE_DEG)


@dataclass(frozen=True)
class Embodiment:
    pad_half_width: float
    pad_half_length: float
    palm_half_x: float
    palm_half_y: float
    depth_margin: float  # pad top to the palm's face
    pad_friction: float
    finger_force: float
    hand_mass: float
    weld_timeconst: float  # how far the hand trails its target
    point_pads: bool
    wrist_radius: float = 0.0  # a wrist behind the palm (0: none)
    wrist_length: float = 0.0
    finger_travel: float = FINGER_TRAVEL  # how far each finger opens (not observed: the grip is open or closed)
    # inner links (not observed): how far each reaches inward of its pad's face (0: none), and
    # how far above the pad's top its underside starts
    link_inset: float = 0.0
    link_gap: float = 0.0
    coupled_fingers: bool = False  # both fingers at one opening (not observed)

    @property
    def usable_depth(self) -> float:
        """End-effector point (pad centres) to the palm's face: how deep an object can sit."""
        return self.pad_half_length + self.depth_margin


def hand_descriptor(e: Embodiment) -> np.ndarray:
    """The observation's ``hand`` field (``observations.HAND_DESCRIPTOR``, in its order)."""
    return np.array([getattr(e, name) for name in HAND_DESCRIPTOR], np.float64)


def hand_statistics(cfg, own: Embodiment, n: int = 4096) -> tuple[np.ndarray, np.ndarray]:
    """Mean and variance of the descriptor over the episodes of ``cfg``'s world (``own``: the
    training gripper's body, every episode's when the draw is off), from ``n`` draws of its
    own sampler: the normaliser's start for columns that weights trained without them gain."""
    e = cfg.env.embodiment
    if not e.enabled:
        return hand_descriptor(own), np.zeros(len(HAND_DESCRIPTOR))
    random = np.random.RandomState(0)
    rows = [hand_descriptor(own if random.uniform() < e.training_fraction else sample_embodiment(random, cfg))
            for _ in range(n)]
    return np.mean(rows, axis=0), np.var(rows, axis=0)


def sample_embodiment(random: np.random.RandomState, cfg) -> Embodiment:
    """One draw from ``env.embodiment``'s ranges (uniform, in field order; the contact model
    by its share). Every field but the FLAGS has a [low, high] range of its name."""
    e = cfg.env.embodiment
    drawn = {f.name: float(random.uniform(*getattr(e, f.name))) for f in fields(Embodiment)
             if f.name not in (*FLAGS, *WRIST, "finger_travel", *LINKS)}
    point = bool(random.uniform() < e.point_pad_fraction)
    if e.wrist_radius[1] > 0:  # drawn last and only when asked: the other draws keep their seeds
        drawn.update({f: float(random.uniform(*getattr(e, f))) for f in WRIST})
    low, high = e.finger_travel  # likewise: a fixed opening takes no draw
    drawn["finger_travel"] = float(low if low == high else random.uniform(low, high))
    if e.link_inset[1] > 0:  # last, and only when asked, as the wrist
        drawn.update({f: float(random.uniform(*getattr(e, f))) for f in LINKS})
    coupled = bool(e.coupled_fraction > 0 and random.uniform() < e.coupled_fraction)  # likewise
    return Embodiment(**drawn, point_pads=point, coupled_fingers=coupled)


def load_hand_body(name: str, option: str = "hand") -> Embodiment:
    """The training gripper's body set to a deployed hand's (``conf/hand_body/<name>.yaml``, or
    a path to such a file): for evaluations in the training world that hold the body fixed, and
    the descriptor a skill that observes the hand sees on a robot (``option``: the key named in
    errors)."""
    path = repo_path(f"{HAND_BODIES}/{name}.yaml")
    if not path.is_file():
        path = repo_path(name)
    if not path.is_file():
        known = sorted(p.stem for p in repo_path(HAND_BODIES).glob("*.yaml"))
        raise ConfigError(f"{option}={name}: no file {HAND_BODIES}/{name}.yaml or {name}; known: {', '.join(known)}")
    values = OmegaConf.to_container(OmegaConf.load(path))
    names = [f.name for f in fields(Embodiment)]
    if not isinstance(values, dict) or set(values) != set(names):
        given = set(values) if isinstance(values, dict) else set()
        raise ConfigError(f"{path}: unknown keys {sorted(given - set(names))}, missing {sorted(set(names) - given)}")
    for key, value in values.items():
        if key in FLAGS:
            if not isinstance(value, bool):
                raise ConfigError(f"{path}: {key}={value!r} must be true or false")
        elif (isinstance(value, bool) or not isinstance(value, (int, float)) or value < 0
              or (value == 0 and key not in (*WRIST, *LINKS))):  # a wrist or links may be 0: none
            raise ConfigError(f"{path}: {key}={value!r} must be a number > 0"
                              + (" (or 0)" if key in (*WRIST, *LINKS) else ""))
    return Embodiment(**{k: v if k in FLAGS else float(v) for k, v in values.items()})


def fix_embodiment(cfg, body: Embodiment) -> None:
    """Collapse ``cfg.env.embodiment``'s draw to ``body``: every episode gets that body (the
    draw still runs, so the episodes' other random numbers are those of a drawn world)."""
    e = cfg.env.embodiment
    e.enabled, e.training_fraction = True, 0.0
    cfg.env.world.own_body_papers_world = False  # no episode has the own body: the probe's options set the world
    for f in fields(Embodiment):
        if f.name not in FLAGS:
            value = getattr(body, f.name)
            setattr(e, f.name, [value, value])
    e.point_pad_fraction = 1.0 if body.point_pads else 0.0
    e.coupled_fraction = 1.0 if body.coupled_fingers else 0.0


def read_embodiment(physics) -> Embodiment:
    """The body ``physics``'s model has now (before any draw: the training gripper's own)."""
    m, ids = physics.model.ptr, physics._ids()
    pad, palm = ids["left_pad"], ids["palm"]
    return Embodiment(
        pad_half_width=float(m.geom_size[pad, 1]), pad_half_length=float(m.geom_size[pad, 2]),
        palm_half_x=float(m.geom_size[palm, 0]), palm_half_y=float(m.geom_size[palm, 1]),
        depth_margin=float(m.geom_pos[palm, 2] - PALM_HALF[2] - PAD_CENTER_Z - m.geom_size[pad, 2]),
        pad_friction=float(m.geom_friction[pad, 0]),
        finger_force=float(m.actuator_forcerange[ids["actuators"][0], 1]),
        hand_mass=float(m.body_mass[ids["base"]]), weld_timeconst=float(m.eq_solref[ids["weld"], 0]),
        point_pads=bool(m.geom_type[pad] == mujoco.mjtGeom.mjGEOM_ELLIPSOID), **_wrist_of(m, ids["wrist"]),
        finger_travel=physics.finger_travel(),
        **_links_of(m, ids["inner_links"][1], pad_top=PAD_CENTER_Z + float(m.geom_size[pad, 2])),
        coupled_fingers=bool(ids["coupling"] >= 0 and physics.data.ptr.eq_active[ids["coupling"]]))


def _wrist_of(m, wrist: int) -> dict:
    if wrist < 0 or m.geom_size[wrist, 0] <= WRIST_INSIDE[0]:  # none, or inside the palm
        return {}
    return {"wrist_radius": float(m.geom_size[wrist, 0]), "wrist_length": float(2 * m.geom_size[wrist, 1])}


def _links_of(m, link: int, pad_top: float) -> dict:
    """The right link's inset and gap, inverted from its size and centre (``_apply_links``)."""
    if link < 0 or m.geom_size[link, 0] <= INNER_LINK_HIDDEN:
        return {}
    run = 2 * m.geom_size[link, 0] * np.cos(_SLOPE)  # along the closing axis, from outside the face
    centre_z = m.geom_pos[link, 2] - INNER_LINK_HALF_THICKNESS * np.cos(_SLOPE)
    return {"link_inset": float(run - INNER_LINK_OUT), "link_gap": float(centre_z - run * np.tan(_SLOPE) / 2 - pad_top)}


def apply_embodiment(physics, e: Embodiment) -> None:
    """Write ``e`` into ``physics``'s model; the caller runs ``mj_setConst`` (``set_object``)."""
    m, ids = physics.model.ptr, physics._ids()
    pad_size = np.array([PAD_HALF[0], e.pad_half_width, e.pad_half_length])
    kind = mujoco.mjtGeom.mjGEOM_ELLIPSOID if e.point_pads else mujoco.mjtGeom.mjGEOM_BOX
    for g in (ids["left_pad"], ids["right_pad"]):
        m.geom_type[g] = kind
        m.geom_size[g] = pad_size
        m.geom_rbound[g] = pad_size.max() if e.point_pads else np.linalg.norm(pad_size)
        m.geom_aabb[g] = [0, 0, 0, *pad_size]
        m.geom_friction[g, 0] = e.pad_friction
    palm = ids["palm"]
    palm_size = np.array([e.palm_half_x, e.palm_half_y, PALM_HALF[2]])
    m.geom_size[palm] = palm_size
    m.geom_pos[palm] = [0.0, 0.0, PAD_CENTER_Z + e.usable_depth + PALM_HALF[2]]
    m.geom_rbound[palm] = np.linalg.norm(palm_size)
    m.geom_aabb[palm] = [0, 0, 0, *palm_size]
    _apply_wrist(m, ids["wrist"], e, palm_top=m.geom_pos[palm, 2] + PALM_HALF[2])
    _apply_links(m, ids["inner_links"], e, palm_centre=m.geom_pos[palm, 2])
    _apply_coupling(physics, ids["coupling"], e.coupled_fingers)
    for a in ids["actuators"]:
        m.actuator_forcerange[a] = [-e.finger_force, e.finger_force]
        m.actuator_ctrlrange[a] = [0.0, e.finger_travel]
    for joint in ids["finger_joints"]:
        m.jnt_range[joint] = [0.0, e.finger_travel]
    base = ids["base"]
    m.body_inertia[base] *= e.hand_mass / m.body_mass[base]
    m.body_mass[base] = e.hand_mass
    m.eq_solref[ids["weld"], 0] = e.weld_timeconst


def _apply_wrist(m, wrist: int, e: Embodiment, palm_top: float) -> None:
    """The wrist from the palm's back face; a body without one puts it back inside the palm."""
    if wrist < 0:
        if e.wrist_radius > 0:
            raise ConfigError("this body has a wrist, and the world was built without one "
                              "(env.embodiment.wrist_radius must be > 0 when it is built)")
        return
    on = e.wrist_radius > 0
    size = np.array([e.wrist_radius, e.wrist_length / 2, 0.0]) if on else np.array([*WRIST_INSIDE, 0.0])
    m.geom_size[wrist] = size
    m.geom_pos[wrist] = [0.0, 0.0, palm_top + size[1] if on else palm_top - PALM_HALF[2]]
    m.geom_rbound[wrist] = np.hypot(size[0], size[1])
    m.geom_aabb[wrist] = [0, 0, 0, size[0], size[0], size[1]]
    m.geom_rgba[wrist, 3] = float(on)


def _apply_links(m, links: tuple[int, int], e: Embodiment, palm_centre: float) -> None:
    """Each finger's inner link: a plate whose underside runs from ``INNER_LINK_OUT`` outside
    the pad's face, ``link_gap`` above its top, inward and up at the slope to ``link_inset``
    inside the face (in the finger's frame, whose x is 0 at the face). A body without links
    puts them back inside the palm."""
    if links[0] < 0:
        if e.link_inset > 0:
            raise ConfigError("this body has inner links, and the world was built without them "
                              "(env.embodiment.link_inset must be > 0 when it is built)")
        return
    on = e.link_inset > 0
    run = e.link_inset + INNER_LINK_OUT
    half = np.array([run / np.cos(_SLOPE) / 2, INNER_LINK_HALF_WIDTH, INNER_LINK_HALF_THICKNESS])
    base_z = PAD_CENTER_Z + e.pad_half_length + e.link_gap
    for g, sign in zip(links, (-1.0, 1.0)):  # left, right: the finger opens along sign * x
        if not on:
            m.geom_size[g] = [INNER_LINK_HIDDEN] * 3
            m.geom_pos[g] = [-sign * INNER_LINK_HIDDEN_X, 0.0, palm_centre]
            m.geom_quat[g] = [1.0, 0.0, 0.0, 0.0]
        else:
            along = np.array([-sign * np.cos(_SLOPE), 0.0, np.sin(_SLOPE)])  # inward and up
            upper = np.array([sign * np.sin(_SLOPE), 0.0, np.cos(_SLOPE)])  # the side away from the object
            start = np.array([sign * INNER_LINK_OUT, 0.0, base_z])
            m.geom_size[g] = half
            m.geom_pos[g] = start + along * half[0] + upper * half[2]
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, np.column_stack([along, [0.0, 1.0, 0.0], np.cross(along, [0.0, 1.0, 0.0])]).ravel())
            m.geom_quat[g] = quat
        size = m.geom_size[g]
        m.geom_rbound[g] = np.linalg.norm(size)
        m.geom_aabb[g] = [0, 0, 0, *size]
        m.geom_rgba[g, 3] = float(on)


def _apply_coupling(physics, coupling: int, on: bool) -> None:
    """The fingers' coupling on or off, in the model (a reset's start) and the episode's data."""
    if coupling < 0:
        if on:
            raise ConfigError("this body's fingers are coupled, and the world was built without the coupling "
                              "(env.embodiment.coupled_fraction must be > 0 when it is built)")
        return
    physics.model.ptr.eq_active0[coupling] = on
    physics.data.ptr.eq_active[coupling] = on
