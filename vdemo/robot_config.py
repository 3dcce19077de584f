"""Typed robot schema (``conf/robot/*.yaml``): an arm from MuJoCo Menagerie, with its own hand
or with a gripper from another Menagerie model mounted on one of its sites.

Names of the gripper's parts (its base body, pads, actuator) are given as in the gripper's
own model; the loader adds the mount prefix. Values are range-checked here; names are
checked against the models when they load (``vdemo.deploy.arm``), each error naming its key.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from vdemo.config import HAND_BODIES, ConfigError, repo_path

ACTUATION_KINDS = ("position", "torque")


@dataclass
class ModelRef:
    menagerie: str = MISSING  # the mujoco-menagerie name, e.g. kinova_gen3
    entry: str = MISSING  # the model file's entry, e.g. gen3


@dataclass
class MountConfig:
    site: str = "attachment_site"  # the arm's site the gripper's root body is attached at
    prefix: str = "gripper/"  # added to every name of the gripper model
    quat: list[float] = field(default_factory=lambda: [1.0, 0.0, 0.0, 0.0])  # gripper frame in the site's


@dataclass
class ActuationConfig:
    """How the arm's actuators follow the IK targets: ``position`` servos as the model has
    them, or ``torque`` motors that the loader turns into servos with these gains (the
    motors' own limits stay the force limits)."""

    kind: str = "position"
    kp: list[float] | None = None  # N m / rad per arm joint (torque only)
    kd: list[float] | None = None  # N m s / rad per arm joint (torque only)


@dataclass
class PadConfig:
    body: str = MISSING
    class_prefix: str | None = None  # the pad geoms: default class starts with this ...
    geom_prefix: str | None = None  # ... or geom name starts with this


@dataclass
class PadContactConfig:
    condim: int | None = None  # None: as the model has it
    torsional_friction: float | None = None


@dataclass
class JointCouplingConfig:
    """``joint`` follows ``to`` (``joint = ratio * to``, a MuJoCo joint equality): e.g. an
    underactuated finger's passive joint held to its driver, so the pads stay parallel."""

    joint: str = MISSING
    to: str = MISSING
    ratio: float = 1.0


@dataclass
class RobotConfig:
    name: str = MISSING
    arm: ModelRef = field(default_factory=ModelRef)
    gripper_model: ModelRef | None = None  # None: the arm model comes with its hand
    mount: MountConfig = field(default_factory=MountConfig)
    actuation: ActuationConfig = field(default_factory=ActuationConfig)
    ee_body: str = MISSING  # the gripper base: its pose and velocities feed the policy
    ee_offset: list[float] = MISSING  # IK frame between the fingertips, in ee_body coordinates
    approach_axis: list[float] = MISSING  # ee_body axis the fingers point along
    closing_axis: list[float] = MISSING  # ee_body axis the fingers slide along
    finger_pads: list[PadConfig] = MISSING  # left, right
    pad_contact: PadContactConfig = field(default_factory=PadContactConfig)
    joint_couplings: list[JointCouplingConfig] = field(default_factory=list)  # gripper joints (names as in its model)
    gripper_actuator: str = MISSING
    gripper_open: float = MISSING
    gripper_closed: float = MISSING
    gripper_gain: float | None = None  # gainprm[0] override (None: the model's)
    gripper_bias: list[float] | None = None  # biasprm[:3] override
    gripper_force_range: list[float] | None = None  # forcerange override
    # seconds from fully open to closed at the hand's top speed: the command slews across its
    # range in that time, as a real hand's fingers move (None: at once, as Menagerie's servo)
    gripper_stroke_time: float | None = None
    arm_joints: list[str] = MISSING
    arm_actuators: list[str] = MISSING
    home_key: str = MISSING
    max_joint_velocity: float = MISSING  # rad/s, mink velocity limit per arm joint
    # kg m^2 per arm joint: the motors' rotor inertia seen through the gear, for a model that
    # omits it (None: as the model has it). Without it a wrist whose two roll axes line up has a
    # mode that turns only the link between them, too light for the servos at the physics step
    arm_armature: list[float] | None = None
    gravity_compensation: bool = False
    # MuJoCo filters a body's contacts with its parent only when the parent moves; an arm whose
    # fixed base mesh overlaps its first link (Menagerie's Gen3) needs the pair excluded
    exclude_base_contacts: bool = False
    # conf/hand_body/<name>.yaml: this robot's hand as the training gripper's numbers, the
    # descriptor that a skill observing the hand (env.observe_hand) sees; geometry, no tuning
    hand_body: str | None = None


def register_robot_config() -> None:
    ConfigStore.instance().store(group="robot", name="robot_schema", node=RobotConfig)


def _vec(cfg, name: str, n: int, key: str, nonzero: bool = False) -> None:
    value = OmegaConf.select(cfg, name)
    if value is None or len(value) != n:
        raise ConfigError(f"{key}.{name}={value} must have {n} entries")
    if nonzero and not any(abs(v) > 0 for v in value):
        raise ConfigError(f"{key}.{name}={list(value)} must not be zero")


def validate_robot(rcfg: DictConfig, key: str = "robot") -> None:
    """Values that cannot work, before any model loads; ``key`` prefixes the names."""
    k = lambda name: f"{key}.{name}"
    _vec(rcfg, "ee_offset", 3, key)
    for axis in ("approach_axis", "closing_axis"):
        _vec(rcfg, axis, 3, key, nonzero=True)
    if len(rcfg.finger_pads) != 2:
        raise ConfigError(f"{k('finger_pads')} must name the left and the right pad, got {len(rcfg.finger_pads)}")
    for i, pad in enumerate(rcfg.finger_pads):
        if (pad.class_prefix is None) == (pad.geom_prefix is None):
            raise ConfigError(f"{k(f'finger_pads.{i}')}: give one of class_prefix or geom_prefix")
    if len(rcfg.arm_joints) == 0 or len(rcfg.arm_joints) != len(rcfg.arm_actuators):
        raise ConfigError(f"{k('arm_joints')} and {k('arm_actuators')} must list one actuator per joint")
    if rcfg.max_joint_velocity <= 0:
        raise ConfigError(f"{k('max_joint_velocity')}={rcfg.max_joint_velocity} must be > 0")
    arm = rcfg.arm_armature
    if arm is not None and (len(arm) != len(rcfg.arm_joints) or any(v < 0 for v in arm)):
        raise ConfigError(f"{k('arm_armature')}={list(arm)}: one value >= 0 per arm joint ({len(rcfg.arm_joints)})")
    if rcfg.gripper_open == rcfg.gripper_closed:
        raise ConfigError(f"{k('gripper_open')} and {k('gripper_closed')} must differ")
    if rcfg.gripper_stroke_time is not None and rcfg.gripper_stroke_time <= 0:
        raise ConfigError(f"{k('gripper_stroke_time')}={rcfg.gripper_stroke_time} must be > 0 (or null: at once)")
    a = rcfg.actuation
    if a.kind not in ACTUATION_KINDS:
        raise ConfigError(f"{k('actuation.kind')}={a.kind!r}: choose one of {ACTUATION_KINDS}")
    if a.kind == "torque":
        for gain in ("kp", "kd"):
            values = a[gain]
            if values is None or len(values) != len(rcfg.arm_joints) or any(v <= 0 for v in values):
                raise ConfigError(f"{k(f'actuation.{gain}')}={values}: a torque arm needs one gain > 0 per arm "
                                  f"joint ({len(rcfg.arm_joints)}) to be servoed")
    if rcfg.gripper_model is not None:
        _vec(rcfg, "mount.quat", 4, key, nonzero=True)
    if rcfg.hand_body is not None and not repo_path(f"{HAND_BODIES}/{rcfg.hand_body}.yaml").is_file():
        known = sorted(p.stem for p in repo_path(HAND_BODIES).glob("*.yaml"))
        raise ConfigError(f"{k('hand_body')}={rcfg.hand_body!r}: no file {HAND_BODIES}/{rcfg.hand_body}.yaml; "
                          f"known: {', '.join(known)}")
    pc = rcfg.pad_contact
    if pc.condim is not None and pc.condim not in (1, 3, 4, 6):
        raise ConfigError(f"{k('pad_contact.condim')}={pc.condim}: MuJoCo takes 1, 3, 4 or 6")
    if pc.torsional_friction is not None and pc.torsional_friction < 0:
        raise ConfigError(f"{k('pad_contact.torsional_friction')}={pc.torsional_friction} must be >= 0")
