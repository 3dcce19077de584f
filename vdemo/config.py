"""Typed configuration: dataclasses registered in Hydra's ConfigStore, plus range checks.

The YAML files under ``conf/`` fill these schemas, so a misspelt key fails when Hydra
composes the config. ``validate`` checks values (ranges, names) and raises ``ConfigError``
naming the offending key. ``load_config`` composes the same tree from Python (tests, notebooks).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, is_dataclass
from pathlib import Path

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, ListConfig, OmegaConf

from vdemo.recipe_config import RecipeConfig

CONF_DIR = Path(__file__).resolve().parent.parent / "conf"
TASKS = ("grasp", "place", "push")
GRASP_TYPES = ("top", "side")
# env keys that say what an observation holds: a policy is run with its own training config's
OBSERVATION_KEYS = ("velocity", "observe_hand")
HAND_BODIES = "conf/hand_body"  # <name>.yaml: a deployed hand's body, one value per Embodiment field
OBJECT_DIR = CONF_DIR / "tabletop_objects"  # <name>.yaml: a deployment object (vdemo/object_config.py)
UPDATE_DTYPES = ("auto", "float32", "bfloat16")
VELOCITIES = ("instantaneous", "decision_mean")  # vdemo/envs/velocity.py


def repo_path(path: str | Path) -> Path:
    """A config path: absolute as given, relative ones against the repository root."""
    path = Path(path)
    return path if path.is_absolute() else CONF_DIR.parent / path


class ConfigError(ValueError):
    """A configuration value is out of range or names something that does not exist."""


@dataclass
class PhysicsConfig:
    # MuJoCo step. The authors' Unity step is 0.01 s; in MuJoCo a 1 kg cylinder held by
    # friction slips out at 0.01 s and holds at 0.005 s, so we halve it.
    timestep: float = 0.005
    # One decision per 0.05 s: ML-Agents' default DecisionPeriod (5) x the authors' 0.01 s.
    control_timestep: float = 0.05
    impratio: float = 50.0  # friction-to-normal impedance ratio; stops grasp creep
    pad_friction: float = 1.0  # rubber finger pads (the object keeps 0.6)
    finger_kp: float = 2000.0  # N/m servo gain per finger
    finger_force: float = 60.0  # N, per-finger force limit
    # Authors: the gripper closes 0.03 of the gap per 0.01 s step -> tau = -0.01/ln(0.97)
    finger_timeconst: float = 0.328


@dataclass
class ActionConfig:
    max_translation: float = 0.005  # M_P, m per decision (authors)
    max_rotation_deg: float = 1.0  # M_theta, degrees per decision (authors)


@dataclass
class WorldConfig:
    # End-effector spawn region (paper: 0.3 x 0.06 x 0.23 m above the table).
    gripper_low: list[float] = field(default_factory=lambda: [-0.15, -0.03, 0.15])
    gripper_high: list[float] = field(default_factory=lambda: [0.15, 0.03, 0.38])
    # grasp: the spawn's floor rises to this far above the object's top (ours: the paper's
    # floor of 0.15 m already clears its objects <= 0.14 m; taller ones would start in the hand)
    spawn_clearance: float = 0.01
    # grasp: a share of episodes whose hand starts over the object, as a deployed pickUp does
    # (the hand where the move to the object's cell left it, runtime.pick.approach_clearance
    # above the top); from the spawn region the hand starts over the object in few episodes,
    # and from there, with a hand as stiff as the arms', the packaged side grasp fails half
    # its episodes (docs/results.md, "Side grasps without the descent hold")
    overhead_fraction: float = 0.0
    overhead_clearance: list[float] = field(default_factory=lambda: [0.05, 0.12])  # m above the top
    overhead_radius: float = 0.06  # m, at most this far from the object's axis horizontally
    # Object area on the table (paper: 0.6 x 0.297 m).
    object_low: list[float] = field(default_factory=lambda: [-0.3, -0.1485])
    object_high: list[float] = field(default_factory=lambda: [0.3, 0.1485])
    # Region the target is clamped to; leaving it (plus margin) fails the episode.
    region_low: list[float] = field(default_factory=lambda: [-0.45, -0.3, 0.0])
    region_high: list[float] = field(default_factory=lambda: [0.45, 0.3, 0.5])
    region_margin: float = 0.03
    object_diameter: list[float] = field(default_factory=lambda: [0.03, 0.04])
    # grasp: a share of episodes whose object is a box of square section (its edge the drawn
    # diameter, its yaw random) instead of a cylinder; deployment has cubes, and side grasps
    # fine-tuned on cylinders alone lost them (docs/results.md, "What drops them, traced")
    object_box_fraction: float = 0.0
    object_mass: list[float] = field(default_factory=lambda: [0.5, 1.0])
    object_friction: float = 0.6
    # grasp: a share of episodes with a low rim standing on the table beside the object, on a
    # random side (m: height, and its near face's distance from the object's axis), as the
    # place box's rim stands 0.15 m from a deployed object; an arm's wrist that came down on it
    # held the hand above a cube (docs/results.md). The hand touching it is a collision.
    rim_fraction: float = 0.0
    rim_height: list[float] = field(default_factory=lambda: [0.02, 0.035])
    rim_distance: list[float] = field(default_factory=lambda: [0.1, 0.2])
    # grasp with env.embodiment: the episodes on the training gripper's own body are the
    # paper's world (its cylinders, a spawn start, no rim, its task: STRICT_TASK_KEYS at their
    # defaults) whatever the shares above and the task say; the hand's descriptor
    # (env.observe_hand) tells the policy which world it is in. The transfer skill's side grasps
    # fell to 94.9 % there; a last side step with this option reached 98.1 % (docs/results.md,
    # "The paper's world without the rim").
    own_body_papers_world: bool = False
    # grasp: a share of episodes whose object is one of these deployment objects
    # (conf/tabletop_objects/<name>.yaml, drawn from its own ranges; a solid of revolution as a
    # stack of cylinders, TrainingPhysics.set_revolution) instead of a cylinder or box. The
    # skills see only the bounding box: a wine glass's (0.064-0.08 m across) is wider than any
    # training cylinder's, and every side fine-tune lost some of the Panda's glasses.
    tabletop_objects: list[str] = field(default_factory=list)
    tabletop_fraction: float = 0.0


@dataclass
class GraspSignalConfig:
    force_threshold: float = 5.0  # N, summed normal force of both pads on the object
    release_patience: int = 3  # decisions without G after a grasp before "released"


@dataclass
class EmbodimentConfig:
    """Randomised gripper body (``vdemo/envs/embodiment.py``), drawn each episode when
    ``enabled``; ranges [low, high] around the training gripper's own values (given first in
    each comment). Panda hand: pads 17 x 17 mm, hand 0.21 x 0.06 m; Robotiq 2F-85: pads
    22 x 37.5 mm, friction 0.6-0.7. Off: no draw, so seeded episodes keep."""

    enabled: bool = False
    pad_half_width: list[float] = field(default_factory=lambda: [0.008, 0.0125])  # 0.011
    pad_half_length: list[float] = field(default_factory=lambda: [0.008, 0.02])  # 0.02
    palm_half_x: list[float] = field(default_factory=lambda: [0.045, 0.11])  # 0.045, along closing
    # across the closing axis; the hands (arm.hand_extents): Panda 0.032, 2F-85 0.0375
    palm_half_y: list[float] = field(default_factory=lambda: [0.02, 0.04])  # 0.02
    # pad top to palm face; deep hands (the 2F-85's links are 20 mm behind its pad centre, its
    # base 41 mm) with short pads leave room to push an object past the pads
    depth_margin: list[float] = field(default_factory=lambda: [0.002, 0.04])  # 0.01
    pad_friction: list[float] = field(default_factory=lambda: [0.6, 1.2])  # 1.0
    finger_force: list[float] = field(default_factory=lambda: [35.0, 80.0])  # 60 N
    hand_mass: list[float] = field(default_factory=lambda: [0.6, 1.6])  # 1.0 kg
    # weld time constant (s): how far the hand trails its target at M_P (0.02 s: 1.9 mm, 0.06 s:
    # 9.7 mm). The arms' servos trailed 3-8 mm before runtime.motion.velocity_feedforward; with
    # it, in free motion at 0.1 m/s, the Panda 0.3-2.5 mm, the Gen3 0.2-0.3 mm (docs/results.md).
    # 0.02-0.06 until 2026-12-17, where the push skill fell to 18 %
    weld_timeconst: list[float] = field(default_factory=lambda: [0.02, 0.03])  # 0.02
    # a wrist behind the palm (a cylinder about the approach axis from the palm's back face;
    # 0: none, the training gripper's own): the arms' wrists, Panda 0.044 m in radius from 0.1
    # to 0.16 m behind the pads, the Gen3's 0.04-0.075 m to 0.18 m (docs/results.md)
    wrist_radius: list[float] = field(default_factory=lambda: [0.0, 0.0])
    wrist_length: list[float] = field(default_factory=lambda: [0.0, 0.0])
    # how far each finger opens (m): the training gripper's Hand-E 0.025 (50 mm), the Panda's
    # hand 0.04 (80 mm), the 2F-85 0.0425 (85 mm); a glass's bowl (64-80 mm) fits only the arms'
    finger_travel: list[float] = field(default_factory=lambda: [0.025, 0.025])
    # inner links behind the pads that reach in over the object (0: none, the training
    # gripper's own and the Panda's): the 2F-85's spring links sit 12 mm above its pads' top
    # and reach 9-16 mm inside their faces, where a glass's rim lands (docs/results.md)
    link_inset: list[float] = field(default_factory=lambda: [0.0, 0.0])  # m inward of the pad's face
    link_gap: list[float] = field(default_factory=lambda: [0.012, 0.012])  # m above the pad's top
    point_pad_fraction: float = 0.3  # share of episodes whose pads are ellipsoids (point contact)
    # share of drawn bodies whose fingers are held at one opening, as the Panda's and the 2F-85's
    # are (one drive); the training gripper's two servos each close until they touch, which
    # centres an off-centre object the arms' hands push instead (docs/results.md)
    coupled_fraction: float = 0.0
    # share of episodes with the training gripper's own body, not drawn: a fine-tune that
    # saw only drawn bodies lost success on the training gripper (docs/results.md)
    training_fraction: float = 0.0


@dataclass
class EnvConfig:
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    action: ActionConfig = field(default_factory=ActionConfig)
    world: WorldConfig = field(default_factory=WorldConfig)
    grasp_signal: GraspSignalConfig = field(default_factory=GraspSignalConfig)
    embodiment: EmbodimentConfig = field(default_factory=EmbodimentConfig)
    # What the observation's velocities mean (vdemo/envs/velocity.py): "instantaneous" at the
    # decision's end, as the packaged skills were trained, or "decision_mean", the last
    # decision's displacement over its duration, the same on the training gripper and an arm.
    # A skill's own value is read from its training config at deployment.
    velocity: str = "instantaneous"
    # The observation ends with the hand's descriptor (vdemo/envs/observations.py, HAND): the
    # episode's drawn body in the training world, the robot's ``hand_body`` at deployment. A
    # skill's own value is read from its training config, as ``velocity``.
    observe_hand: bool = False


@dataclass
class PhaseConfig:
    name: str = MISSING
    frames: int = 20_000_000  # paper: 20 M steps per phase (a preset may scale it)
    lr: float = 2.5e-4
    gail: bool = True
    bc: bool = False
    actor: bool = True  # false: only the value function learns (a fresh critic's warm-up)


# The grasp task's keys that are ours, not the paper's: at their defaults the task is the paper's
# (evaluate.py grasp_task=paper; env.world.own_body_papers_world).
STRICT_TASK_KEYS = ("type_at_closing", "side_centre_offset", "side_closing_max_tilt_deg", "lift_upright_max_deg")


def papers_task_values() -> dict:
    """``STRICT_TASK_KEYS`` at their defaults: what makes a grasp task the paper's."""
    return {f.name: f.default for f in fields(TaskConfig) if f.name in STRICT_TASK_KEYS}


@dataclass
class TaskConfig:
    name: str = MISSING
    max_steps: int = 400
    # grasp-and-lift
    grasp_types: list[str] = field(default_factory=lambda: list(GRASP_TYPES))
    reward_grasp: float = 0.5  # R_grasp, once when a grasp of the right type starts
    reward_lift: float = 1.0  # R_lift, at success
    lift_height: float = 0.026  # m above the start while grasped (paper)
    top_max_tilt_deg: float = 30.0  # top: approach axis within this of straight down
    side_max_tilt_deg: float = 30.0  # side: approach axis within this of horizontal
    # ours: a side grasp counts only with the grasp point within max(this x the object's half
    # height, side_centre_floor) of its centre height (place tips objects held at their top
    # third); null: anywhere, as the paper and the packaged skills
    side_centre_offset: float | None = None
    side_centre_floor: float = 0.016  # m: the operator's lowest side grasp (3 cm) over a 3 cm object
    # ours: a grasp counts only if its type (and centre) held when the pads closed on the object;
    # false (the paper): also a grasp closed out of its band and turned into it while held
    type_at_closing: bool = False
    # ours, with type_at_closing: a side grasp's pads must close within this of level (null: the
    # type's band); closed at 72-78 deg from down while still turning, an arm's fingers turned
    # the object 8-17 deg as they closed, and place dropped it (docs/results.md)
    side_closing_max_tilt_deg: float | None = None
    # ours: a lift succeeds only with the object's axis within this of vertical, else the
    # episode fails ("tilted"); null: any tilt (the paper). Place must set a side-held object
    # upright, and on the Panda it failed with those held 15 deg off or more (docs/results.md)
    lift_upright_max_deg: float | None = None
    # place
    reward_place: float = 0.1  # R_place, each step in the zone and upright
    n_place: int = 10  # consecutive placed steps for success
    zone_distance: float = 0.2  # m from the object's start (paper)
    zone_radius: float = 0.02  # m, the base centre must lie within it
    zone_tolerance: float = 0.01  # m, vertical distance of base to zone that counts as contact
    zone_max_height: float = 0.15  # m above the table
    upright_max_deg: float = 10.0
    # ours, not the paper's: potential-based shaping (Ng et al. 1999), weight x the decrease of
    # the base-to-zone distance per step; 0 keeps the paper's sparse R_place
    place_shaping: float = 0.0
    # place: the hand stays closed whatever C says; opening is the release operator's, and in
    # training any opening during place only ended the episode as a failure
    hold_grip: bool = False
    # push (ours): slide a standing object too wide to grasp into a zone on the table
    push_diameter: list[float] = field(default_factory=lambda: [0.06, 0.08])  # m; the hand opens 0.05
    push_distance: list[float] = field(default_factory=lambda: [0.08, 0.15])  # m, zone from the start
    n_push: int = 10  # consecutive steps in the zone, upright, for success
    reward_push: float = 0.1  # each step in the zone and upright
    push_shaping: float = 5.0  # x the step's decrease of the base-to-zone distance (potential-based)
    # x the step's decrease of the hand's distance (xy) to the object's back, seen from the zone
    # (potential-based, faded out inside the zone): re-aim as the object drifts off the line
    push_aim_shaping: float = 0.0
    push_tip_deg: float = 30.0  # the object's axis further from vertical: tipped over (failure)
    push_lift_limit: float = 0.01  # m the object's base may rise off the table: more is a lift (failure)
    grasp_states: str = "data/grasp_states/scripted"  # dataset of grasp end states
    # task-specific training: phases (and start) that replace a stage's for this task
    stage_phases: dict[str, list[PhaseConfig]] = field(default_factory=dict)
    stage_init_from: dict[str, str | None] = field(default_factory=dict)
    grasp_policy: str | None = None  # place: checkpoint or skill folder whose successful grasps start episodes


@dataclass
class LessonConfig:
    """ML-Agents-style lesson: env parameters, and when to move on to the next one."""

    object_height: list[float] = field(default_factory=lambda: [0.08, 0.08])
    success_threshold: float = 0.9  # success over the last ``min_episodes`` episodes
    min_episodes: int = 200


@dataclass
class FocusConfig:
    """Oversampling of hard starts: this fraction of the episodes of the named grasp types
    draws the object height from ``object_height`` instead of the stage's range."""

    object_height: list[float] = field(default_factory=lambda: [0.08, 0.08])
    fraction: float = 0.0  # 0: off (and no extra random draw, so seeded episodes keep)
    grasp_types: list[str] = field(default_factory=lambda: list(GRASP_TYPES))


@dataclass
class StageConfig:
    name: str = MISSING
    object_height: list[float] = field(default_factory=lambda: [0.08, 0.08])
    phases: list[PhaseConfig] = field(default_factory=list)
    lessons: list[LessonConfig] = field(default_factory=list)  # empty: object_height throughout
    focus: FocusConfig = field(default_factory=FocusConfig)
    init_from: str | None = None  # "latest:<task>/<stage>", a checkpoint path, or null


@dataclass
class PPOConfig:
    # ML-Agents defaults (trainer_settings.py), which the paper kept for what it does not name
    clip: float = 0.2  # epsilon, decayed linearly ...
    clip_final: float = 0.1  # ... to this
    entropy: float = 5e-3  # beta, decayed linearly to entropy_final
    entropy_final: float = 1e-5
    gamma: float = 0.99
    lmbda: float = 0.95
    epochs: int = 3
    minibatch: int = 512  # paper
    critic_coeff: float = 0.5  # value loss 0.5 x MSE
    lr_final: float = 1e-10  # linear learning-rate decay to ~0
    hidden: list[int] = field(default_factory=lambda: [512, 512, 512])  # paper: 3 x 512
    init_log_std: float = 0.0  # ML-Agents starts the Gaussian at std 1


@dataclass
class GAILConfig:
    strength: float = 0.025  # paper
    lr: float = 3e-4  # ML-Agents default
    hidden: list[int] = field(default_factory=lambda: [128, 128])
    gp_lambda: float = 10.0  # ML-Agents gradient penalty weight


@dataclass
class BCConfig:
    strength: float = 0.125  # paper; decayed linearly to 0 over the phase
    minibatch: int = 512
    epochs: int = 3  # ML-Agents: BC num_epoch defaults to the trainer's
    batches_per_update: int = 0  # per epoch; 0: one pass over the demonstrations


@dataclass
class AlgoConfig:
    ppo: PPOConfig = field(default_factory=PPOConfig)
    gail: GAILConfig = field(default_factory=GAILConfig)
    bc: BCConfig = field(default_factory=BCConfig)
    demos: str | None = None  # default: data/demos/<task>_scripted
    # PPO's and BC's forward and backward passes under CPU autocast (float32 master weights,
    # losses and distributions): bfloat16 runs them on the CPU's matrix units where it has them
    update_dtype: str = "float32"


@dataclass
class RayCollectorConfig:
    """collector=ray: the environments step in Ray actors (TorchRL RayCollector)."""

    address: str | None = None  # None: start a local Ray instance; "auto" or "<head>:6379": join a cluster
    collectors: int = 2  # remote collectors (one Ray actor each); collector.num_envs split over them
    cpus_per_collector: float = 1.0
    connect_timeout_s: float = 15.0  # joining an address takes at most this (a child process tries it first)


COLLECTOR_BACKENDS = ("local", "ray")


@dataclass
class CollectorConfig:
    backend: str = "local"  # local | ray (collector=ray)
    num_envs: int = 16  # environments stepped together, over all workers
    workers: int = 1  # processes that step them (vdemo/training/collection.py); 1: the training process
    frames_per_batch: int = 64_000  # paper's buffer size: frames per PPO update
    max_grad_norm: float = 0.0  # 0: no clipping (ML-Agents does not clip)
    ray: RayCollectorConfig = field(default_factory=RayCollectorConfig)


@dataclass
class LoggerConfig:
    progress: bool = True
    checkpoint_every: int = 1  # updates between checkpoints
    snapshot_every: int = 0  # updates between kept snapshot_<update>.pt (0: none); scripts/select_checkpoint.py ranks them


@dataclass
class PresetConfig:
    name: str = "default"
    phase_frames: int | None = None  # frames of every phase; None: each phase's own frames
    max_phase_frames: int | None = None  # upper bound on every phase, a recipe's included (tiny)


@dataclass
class RenderConfig:
    width: int = 640
    height: int = 480
    camera: str = "front"


@dataclass
class OperatorStyle:
    """Human-like variability of the scripted virtual operator."""

    speed: float = 0.0045  # m per decision the controller travels
    speed_jitter: float = 0.2  # relative
    pose_noise: float = 0.0005  # m, per-decision controller jitter
    pause_prob: float = 0.01  # chance per decision to start a pause
    pause_len: list[int] = field(default_factory=lambda: [2, 8])  # decisions, [low, high)
    hold_after_grasp: int = 3  # decisions to wait once G = 1 before lifting


TELEOP_CAMERAS = ("front", "side", "top")


@dataclass
class TeleopConfig:
    """A person's teleoperation window (keyboard or SpaceMouse)."""

    width: int = 1024
    height: int = 720
    camera: str = "front"  # front | side | top; 1/2/3 switch, the mouse orbits
    lead: float = 0.02  # m per axis the commanded pose may run ahead of the end effector
    banner_seconds: float = 1.5  # how long an episode's outcome stays on screen
    real_time: bool = True  # pace decisions at env.physics.control_timestep


@dataclass
class DemosConfig:
    n: int = 50  # successful episodes to keep
    operator: str = "scripted"  # scripted | keyboard | spacemouse
    out: str | None = None  # default: data/demos/<task>_<operator>
    top_fraction: float = 0.5  # grasp: share of top grasps (paper: 25 top + 25 side)
    keep_failures: bool = False
    append: bool = False  # add to an existing dataset (e.g. after a killed run) instead of refusing
    max_attempts: int | None = None  # episodes to try at most per grasp type; None: 3 x n
    style: OperatorStyle = field(default_factory=OperatorStyle)
    teleop: TeleopConfig = field(default_factory=TeleopConfig)


@dataclass
class VdemoConfig:
    task: TaskConfig = MISSING
    stage: StageConfig = MISSING
    env: EnvConfig = MISSING
    render: RenderConfig = field(default_factory=RenderConfig)
    demos: DemosConfig = field(default_factory=DemosConfig)
    algo: AlgoConfig = field(default_factory=AlgoConfig)
    collector: CollectorConfig = field(default_factory=CollectorConfig)
    logger: LoggerConfig = field(default_factory=LoggerConfig)
    preset: PresetConfig = field(default_factory=PresetConfig)
    resume: bool = False  # continue the run in hydra.run.dir from its checkpoint.pt
    overwrite: bool = False  # replace the run in hydra.run.dir (refused otherwise)
    init_from: str | None = None  # overrides stage.init_from
    seed: int = 0
    num_envs: int = 1
    recipe: RecipeConfig = field(default_factory=RecipeConfig)  # a skill's whole recipe (recipe=<name>)
    out: str | None = None  # a recipe's output folder


def register_configs() -> None:
    cs = ConfigStore.instance()
    cs.store(name="vdemo_schema", node=VdemoConfig)
    cs.store(group="task", name="task_schema", node=TaskConfig)
    cs.store(group="stage", name="stage_schema", node=StageConfig)
    cs.store(group="env", name="env_schema", node=EnvConfig)
    cs.store(group="algo", name="algo_schema", node=AlgoConfig)
    cs.store(group="collector", name="collector_schema", node=CollectorConfig)
    cs.store(group="logger", name="logger_schema", node=LoggerConfig)
    cs.store(group="preset", name="preset_schema", node=PresetConfig)
    cs.store(group="recipe", name="recipe_schema", node=RecipeConfig)


def compose(config_name: str, overrides: list[str] | None = None) -> DictConfig:
    """Hydra's compose API on ``conf/``; inside a running Hydra app it reuses that app's."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    register_configs()
    if GlobalHydra.instance().is_initialized():
        return hydra_compose(config_name=config_name, overrides=list(overrides or []))
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return hydra_compose(config_name=config_name, overrides=list(overrides or []))


def load_config(overrides: list[str] | None = None, config_name: str = "config") -> DictConfig:
    """The training config tree, composed and validated (no output folder, no logging)."""
    cfg = compose(config_name, overrides)
    validate(cfg)
    return cfg


def stage_plan(cfg) -> tuple[list, str | None]:
    """(phases, init_from) of the configured stage for the configured task."""
    name = cfg.stage.name
    phases = cfg.task.stage_phases.get(name, cfg.stage.phases)
    init_from = cfg.task.stage_init_from[name] if name in cfg.task.stage_init_from else cfg.stage.init_from
    if cfg.init_from is not None:
        init_from = cfg.init_from
    if len(phases) == 0:
        raise ConfigError(f"stage {name} has no phases for task {cfg.task.name}")
    # OmegaConf leaves a task.stage_phases entry's missing keys unset: the schema's defaults fill them
    return [OmegaConf.merge(OmegaConf.structured(PhaseConfig), p) for p in phases], init_from


def config_from_dict(data: dict) -> DictConfig:
    """A stored config (e.g. a dataset episode's) back into the typed schema, validated.
    Configs stored before ``demos.max_attempts`` became optional wrote 0 for "3 x n"."""
    data = dict(data)
    if isinstance(data.get("demos"), dict) and data["demos"].get("max_attempts") == 0:
        data["demos"] = dict(data["demos"], max_attempts=None)
    cfg = OmegaConf.merge(OmegaConf.structured(VdemoConfig), data)
    validate(cfg)
    return cfg


def _range(cfg: DictConfig, key: str, lo: float | None = None, hi: float | None = None):
    value = OmegaConf.select(cfg, key)
    values = list(value) if OmegaConf.is_list(value) or isinstance(value, list) else [value]
    for v in values:
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            raise ConfigError(f"{key}={value} is out of range [{lo}, {hi}]")


def _above(cfg: DictConfig, key: str, lo: float, hi: float | None = None):
    """lo < value (<= hi): a bound that the value itself may not take."""
    value = OmegaConf.select(cfg, key)
    if not value > lo or (hi is not None and value > hi):
        raise ConfigError(f"{key}={value} must be in ({lo}, {hi if hi is not None else 'inf'}]")


def _phases(cfg: DictConfig):
    named = {"stage.phases": cfg.stage.phases, **{f"task.stage_phases.{k}": v for k, v in cfg.task.stage_phases.items()}}
    for where, phases in named.items():
        for i in range(len(phases)):
            _above(cfg, f"{where}.{i}.lr", 0.0)
            _range(cfg, f"{where}.{i}.frames", 1, None)


def _interval(cfg: DictConfig, key: str, lo: float, hi: float, n: int = 2):
    value = list(OmegaConf.select(cfg, key))
    if len(value) != n:
        raise ConfigError(f"{key}={value} must have {n} entries")
    _range(cfg, key, lo, hi)
    if value[0] > value[1]:
        raise ConfigError(f"{key}={value}: lower bound above upper bound")


def _box(cfg: DictConfig, low: str, high: str, n: int):
    lo, hi = list(OmegaConf.select(cfg, low)), list(OmegaConf.select(cfg, high))
    if len(lo) != n or len(hi) != n:
        raise ConfigError(f"{low} and {high} must have {n} entries each")
    if any(a > b for a, b in zip(lo, hi)):
        raise ConfigError(f"{low}={lo} is above {high}={hi}")


def _grasp_types(cfg: DictConfig, key: str):
    for t in OmegaConf.select(cfg, key):
        if t not in GRASP_TYPES:
            raise ConfigError(f"{key} contains {t!r}; allowed: {GRASP_TYPES}")


def _tabletop_objects(cfg) -> None:
    """The names exist; each file's own keys are checked when the world loads it."""
    w = cfg.env.world
    _range(cfg, "env.world.tabletop_fraction", 0.0, 1.0)
    known = sorted(p.stem for p in OBJECT_DIR.glob("*.yaml"))
    for name in w.tabletop_objects:
        if name not in known:
            raise ConfigError(f"env.world.tabletop_objects: object {name!r} is unknown: no {OBJECT_DIR / name}.yaml; "
                              f"choose one of {known}")
    if w.tabletop_fraction > 0 and not w.tabletop_objects:
        raise ConfigError(f"env.world.tabletop_fraction={w.tabletop_fraction} draws from env.world.tabletop_objects, "
                          "which is empty: name objects of conf/tabletop_objects/")
    if w.tabletop_fraction > 0 and cfg.task.name != "grasp":
        raise ConfigError(f"env.world.tabletop_fraction={w.tabletop_fraction} is for task=grasp; "
                          f"task.name={cfg.task.name!r} draws only cylinders")


def _embodiment(cfg: DictConfig) -> None:
    key = "env.embodiment"
    for name, lo, hi in (("pad_half_width", 0.003, 0.025), ("pad_half_length", 0.004, 0.03),
                         ("palm_half_x", 0.04, 0.15), ("palm_half_y", 0.01, 0.06), ("depth_margin", 0.0, 0.05),
                         ("pad_friction", 0.1, 3.0), ("finger_force", 5.0, 500.0), ("hand_mass", 0.05, 10.0),
                         ("weld_timeconst", 0.005, 0.2)):
        _interval(cfg, f"{key}.{name}", lo, hi)
    _interval(cfg, f"{key}.wrist_radius", 0.0, 0.1)
    _interval(cfg, f"{key}.wrist_length", 0.0, 0.2)
    _interval(cfg, f"{key}.finger_travel", 0.01, 0.06)
    _interval(cfg, f"{key}.link_inset", 0.0, 0.03)
    _interval(cfg, f"{key}.link_gap", 0.0, 0.05)
    e = cfg.env.embodiment
    if (e.wrist_radius[0] > 0) != (e.wrist_length[0] > 0) or (e.wrist_radius[1] > 0) != (e.wrist_length[1] > 0):
        raise ConfigError(f"{key}.wrist_radius={list(e.wrist_radius)} and {key}.wrist_length={list(e.wrist_length)}: "
                          "a wrist has both a radius and a length, or neither (0)")
    if 0 < e.wrist_radius[0] < 0.01:
        raise ConfigError(f"{key}.wrist_radius={list(e.wrist_radius)}: a wrist is at least 0.01 m in radius (0: none)")
    _range(cfg, f"{key}.point_pad_fraction", 0.0, 1.0)
    _range(cfg, f"{key}.coupled_fraction", 0.0, 1.0)
    _range(cfg, f"{key}.training_fraction", 0.0, 1.0)


def reject_unknown_keys(cfg, where: str = "") -> None:
    """Hydra's ``+key=value`` adds a key even under a typed node, where nothing would read it:
    raise ``ConfigError`` naming the first key that no schema field holds."""
    if isinstance(cfg, ListConfig):
        for i in range(len(cfg)):
            reject_unknown_keys(cfg._get_node(i), f"{where}{i}.")
        return
    if not isinstance(cfg, DictConfig):
        return
    schema = OmegaConf.get_type(cfg)
    known = {f.name for f in fields(schema)} if is_dataclass(schema) else None
    for key in cfg:
        if known is not None and key not in known:
            raise ConfigError(f"{where}{key}: no such key (the schema {schema.__name__} holds {sorted(known)})")
        reject_unknown_keys(cfg._get_node(key), f"{where}{key}.")


def validate(cfg: DictConfig) -> None:
    """Raise ``ConfigError`` naming the first key whose value cannot work."""
    reject_unknown_keys(cfg)
    if cfg.task.name not in TASKS:
        raise ConfigError(f"task.name={cfg.task.name!r} is unknown; choose one of {TASKS}")
    _grasp_types(cfg, "task.grasp_types")
    if len(cfg.task.grasp_types) == 0:
        raise ConfigError("task.grasp_types is empty")
    _range(cfg, "env.physics.timestep", 1e-4, 0.02)
    ratio = cfg.env.physics.control_timestep / cfg.env.physics.timestep
    if ratio < 1 or abs(ratio - round(ratio)) > 1e-6:
        raise ConfigError(
            f"env.physics.control_timestep={cfg.env.physics.control_timestep} must be a "
            f"positive multiple of env.physics.timestep={cfg.env.physics.timestep}"
        )
    if cfg.env.velocity not in VELOCITIES:
        raise ConfigError(f"env.velocity={cfg.env.velocity!r} is unknown; choose one of {VELOCITIES}")
    _range(cfg, "env.action.max_translation", 1e-5, 0.1)
    _range(cfg, "env.action.max_rotation_deg", 1e-3, 45.0)
    _range(cfg, "env.grasp_signal.force_threshold", 0.0, None)
    _range(cfg, "env.grasp_signal.release_patience", 1, None)
    _interval(cfg, "env.world.object_diameter", 0.005, 0.05)  # the gripper opens 50 mm
    _interval(cfg, "env.world.object_mass", 1e-3, 5.0)
    _interval(cfg, "stage.object_height", 0.02, 0.3)
    _embodiment(cfg)
    _interval(cfg, "stage.focus.object_height", 0.02, 0.3)
    _range(cfg, "stage.focus.fraction", 0.0, 1.0)
    _grasp_types(cfg, "stage.focus.grasp_types")
    _box(cfg, "env.world.gripper_low", "env.world.gripper_high", 3)
    _range(cfg, "env.world.spawn_clearance", 0.0, 0.2)
    _range(cfg, "env.world.overhead_fraction", 0.0, 1.0)
    _interval(cfg, "env.world.overhead_clearance", 0.0, 0.3)
    _range(cfg, "env.world.overhead_radius", 0.0, 0.3)
    _range(cfg, "env.world.object_box_fraction", 0.0, 1.0)
    _range(cfg, "env.world.rim_fraction", 0.0, 1.0)
    _interval(cfg, "env.world.rim_height", 0.005, 0.1)
    _interval(cfg, "env.world.rim_distance", 0.05, 0.4)
    if cfg.env.world.own_body_papers_world and (cfg.task.name != "grasp" or not cfg.env.embodiment.enabled
                                                or cfg.env.embodiment.training_fraction == 0):
        raise ConfigError("env.world.own_body_papers_world=true is for task=grasp with env=embodiment and "
                          f"env.embodiment.training_fraction > 0 (here task={cfg.task.name}, env.embodiment.enabled="
                          f"{cfg.env.embodiment.enabled}, training_fraction={cfg.env.embodiment.training_fraction})")
    _tabletop_objects(cfg)
    if cfg.env.world.rim_fraction > 0 and cfg.task.name != "grasp":
        raise ConfigError(f"env.world.rim_fraction={cfg.env.world.rim_fraction} is for task=grasp; "
                          f"task={cfg.task.name} has no rim")
    if cfg.env.world.object_box_fraction > 0 and cfg.task.name != "grasp":
        raise ConfigError(f"env.world.object_box_fraction={cfg.env.world.object_box_fraction} is for task=grasp; "
                          f"task.name={cfg.task.name!r} draws only cylinders")
    tallest = max(cfg.stage.object_height[1], cfg.stage.focus.object_height[1] if cfg.stage.focus.fraction > 0 else 0.0)
    if tallest + cfg.env.world.spawn_clearance > cfg.env.world.gripper_high[2]:
        raise ConfigError(f"objects up to {tallest} m leave no spawn height under env.world.gripper_high[2]="
                          f"{cfg.env.world.gripper_high[2]} with env.world.spawn_clearance={cfg.env.world.spawn_clearance}")
    _box(cfg, "env.world.object_low", "env.world.object_high", 2)
    _box(cfg, "env.world.region_low", "env.world.region_high", 3)
    _range(cfg, "task.max_steps", 1, None)
    if cfg.task.hold_grip and cfg.task.name not in ("place", "push"):
        raise ConfigError(f"task.hold_grip=true is for the place and push tasks; task.name={cfg.task.name!r} "
                          "must open and close")
    _range(cfg, "task.lift_height", 0.0, 0.3)
    _range(cfg, "task.n_place", 1, None)
    _range(cfg, "task.zone_distance", 0.0, 0.5)
    _range(cfg, "task.top_max_tilt_deg", 0.0, 90.0)
    _range(cfg, "task.side_max_tilt_deg", 0.0, 90.0)
    if cfg.task.side_centre_offset is not None:
        _range(cfg, "task.side_centre_offset", 0.0, 1.0)
    _range(cfg, "task.side_centre_floor", 0.0, 0.1)
    if cfg.task.side_closing_max_tilt_deg is not None:
        _range(cfg, "task.side_closing_max_tilt_deg", 0.0, 90.0)
        if not cfg.task.type_at_closing:
            raise ConfigError("task.side_closing_max_tilt_deg acts only with task.type_at_closing=true")
    if cfg.task.lift_upright_max_deg is not None:
        _range(cfg, "task.lift_upright_max_deg", 0.0, 90.0)
    _range(cfg, "task.upright_max_deg", 0.0, 90.0)
    if cfg.task.name == "push":
        for key, lo, hi in (("task.push_diameter", 0.005, 0.3), ("task.push_distance", 0.0, 0.5)):
            low, high = list(OmegaConf.select(cfg, key))
            if not lo <= low <= high <= hi:
                raise ConfigError(f"{key}=[{low}, {high}] must be a range within [{lo}, {hi}]")
        _range(cfg, "task.n_push", 1, None)
        _range(cfg, "task.push_aim_shaping", 0.0, None)
        _range(cfg, "task.push_tip_deg", cfg.task.upright_max_deg, 90.0)
        _range(cfg, "task.push_lift_limit", 0.0, 0.1)
    _range(cfg, "num_envs", 1, None)
    if cfg.demos.operator not in ("scripted", "keyboard", "spacemouse"):
        raise ConfigError(f"demos.operator={cfg.demos.operator!r}: choose scripted, keyboard or spacemouse")
    _range(cfg, "demos.n", 1, None)
    _range(cfg, "demos.top_fraction", 0.0, 1.0)
    _range(cfg, "collector.num_envs", 1, None)
    _range(cfg, "collector.frames_per_batch", 1, None)
    _range(cfg, "algo.ppo.minibatch", 1, None)
    _range(cfg, "algo.ppo.epochs", 1, None)
    for key in ("preset.phase_frames", "preset.max_phase_frames"):
        if OmegaConf.select(cfg, key) is not None:
            _range(cfg, key, 1, None)
    p = cfg.preset
    if p.phase_frames is not None and p.max_phase_frames is not None and p.phase_frames > p.max_phase_frames:
        raise ConfigError(f"preset.phase_frames={p.phase_frames} is above preset.max_phase_frames={p.max_phase_frames}, "
                          "which would cap it; raise that too (or set it to null)")
    _phases(cfg)
    _above(cfg, "algo.ppo.gamma", 0.0, 1.0)
    _above(cfg, "algo.ppo.lmbda", 0.0, 1.0)
    for key in ("ppo.clip", "ppo.clip_final", "ppo.entropy", "ppo.entropy_final", "ppo.critic_coeff", "ppo.lr_final",
                "gail.strength", "gail.gp_lambda", "bc.strength", "bc.batches_per_update"):
        _range(cfg, f"algo.{key}", 0.0, None)
    _above(cfg, "algo.gail.lr", 0.0)
    for key in ("bc.minibatch", "bc.epochs", "ppo.hidden", "gail.hidden"):
        _range(cfg, f"algo.{key}", 1, None)
    _range(cfg, "logger.checkpoint_every", 1, None)
    _range(cfg, "logger.snapshot_every", 0, None)
    _range(cfg, "collector.max_grad_norm", 0.0, None)
    _range(cfg, "collector.workers", 1, None)
    if cfg.collector.backend not in COLLECTOR_BACKENDS:
        raise ConfigError(f"collector.backend={cfg.collector.backend!r}: choose collector=local or collector=ray")
    if cfg.collector.backend == "ray":
        if cfg.collector.workers != 1:
            raise ConfigError(f"collector.workers={cfg.collector.workers} is for collector=local; with collector=ray "
                              "each actor steps its environments in one process: set collector.ray.collectors")
        _range(cfg, "collector.ray.collectors", 1, None)
        _above(cfg, "collector.ray.cpus_per_collector", 0.0)
        _above(cfg, "collector.ray.connect_timeout_s", 0.0)
        if cfg.collector.num_envs % cfg.collector.ray.collectors:
            raise ConfigError(f"collector.num_envs={cfg.collector.num_envs} does not split evenly over "
                              f"collector.ray.collectors={cfg.collector.ray.collectors}")
        if cfg.collector.frames_per_batch % cfg.collector.ray.collectors:
            raise ConfigError(f"collector.frames_per_batch={cfg.collector.frames_per_batch} does not split evenly "
                              f"over collector.ray.collectors={cfg.collector.ray.collectors}")
    if cfg.collector.num_envs % cfg.collector.workers:
        raise ConfigError(f"collector.num_envs={cfg.collector.num_envs} does not split evenly over "
                          f"collector.workers={cfg.collector.workers}")
    if cfg.algo.update_dtype not in UPDATE_DTYPES:
        raise ConfigError(f"algo.update_dtype={cfg.algo.update_dtype!r}: choose one of {UPDATE_DTYPES}")
    if cfg.collector.frames_per_batch < cfg.collector.num_envs:
        raise ConfigError(f"collector.frames_per_batch={cfg.collector.frames_per_batch} is below "
                          f"collector.num_envs={cfg.collector.num_envs}: every env needs a frame per batch")
    if cfg.demos.max_attempts is not None:
        _range(cfg, "demos.max_attempts", 1, None)
    _range(cfg, "demos.teleop.width", 200, 8192)
    _range(cfg, "demos.teleop.height", 200, 8192)
    _range(cfg, "demos.teleop.lead", 0.0, 0.2)
    _range(cfg, "demos.teleop.banner_seconds", 0.0, 60.0)
    if cfg.demos.teleop.camera not in TELEOP_CAMERAS:
        raise ConfigError(f"demos.teleop.camera={cfg.demos.teleop.camera!r}: choose one of {', '.join(TELEOP_CAMERAS)}")
    style = "demos.style"
    _above(cfg, f"{style}.speed", 0.0)
    _range(cfg, f"{style}.speed_jitter", 0.0, 0.99)  # a speed of (1 +- jitter) x speed stays positive
    _range(cfg, f"{style}.pose_noise", 0.0, None)
    _range(cfg, f"{style}.pause_prob", 0.0, 1.0)
    _range(cfg, f"{style}.hold_after_grasp", 0, None)
    pause = list(cfg.demos.style.pause_len)
    if len(pause) != 2 or pause[0] < 0 or pause[1] <= pause[0]:
        raise ConfigError(f"{style}.pause_len={pause} must be [low, high) decisions with 0 <= low < high")
