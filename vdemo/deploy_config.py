"""Typed schemas and range checks of the planning and deployment configs (``conf/plan.yaml``,
``conf/deploy.yaml``, ``conf/evaluate_tasks.yaml``).

The YAML files hold the values and their reasons; these dataclasses hold the types (every
field ``MISSING``, so a value has one home), so Hydra rejects a misspelt key, and
``validate_*`` rejects a value that cannot work before a scene is built, naming the key.
The robot and the HTN domain have schemas of their own (their loaders check them).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from vdemo.config import ConfigError, compose, reject_unknown_keys
from vdemo.object_config import object_names
from vdemo.robot_config import RobotConfig, register_robot_config, validate_robot

MODES = ("top", "lat")  # pick-and-place grasp modes as the paper names them
DEPLOY_TASKS = ("pick_and_place", "clear_and_place", "arrange")
POLICIES = ("skills", "scripted")


@dataclass
class PlanRuntimeConfig:
    replan: bool = MISSING
    max_replans: int = MISSING


@dataclass
class MotionConfig:
    move_speed: float = MISSING
    carry_speed: float = MISSING
    carry_noslip_iterations: int = MISSING
    velocity_feedforward: bool = MISSING
    turn_speed_deg: float = MISSING
    turn_tolerance_deg: float = MISSING
    reach_tolerance: float = MISSING
    approach_height: float = MISSING
    carry_height: float = MISSING
    carry_lift: float = MISSING
    guided_moves: bool = MISSING
    arm_table_clearance: float = MISSING  # m (vdemo.deploy.table_clearance); 0: moves ignore the table
    skill_table_clearance: float = MISSING  # m: the same for a learned skill's IK; 0: it ignores the table


@dataclass
class PickConfig:
    steps: int = MISSING
    approach_clearance: float = MISSING
    grasp_yaw: str = MISSING
    miss_patience: int = MISSING
    side_from_front: float = MISSING  # m (Runtime._side_pickup_start); 0: the side pickUp starts where the hand is


@dataclass
class PlaceConfig:
    steps: int = MISSING
    region: str = MISSING
    drop_distance: float = MISSING
    approach: str = MISSING


@dataclass
class ReleaseConfig:
    decisions: int = MISSING
    retreat_distance: float = MISSING
    retreat_speed: float = MISSING  # m per decision
    rise_limit: float = MISSING


@dataclass
class RuntimeConfig:
    """The runtime's own settings, per operator; a skill's training values come from the skill."""

    plans: PlanRuntimeConfig = field(default_factory=PlanRuntimeConfig)
    motion: MotionConfig = field(default_factory=MotionConfig)
    pick: PickConfig = field(default_factory=PickConfig)
    place: PlaceConfig = field(default_factory=PlaceConfig)
    release: ReleaseConfig = field(default_factory=ReleaseConfig)


@dataclass
class WorkspaceConfig:
    """The table (``conf/workspace``): one grid and one frame for planning and deployment."""

    x: list[float] = MISSING
    y: list[float] = MISSING
    cell: float = MISSING
    corridor: int | None = MISSING
    corridor_width: int = MISSING
    object_spacing: float = MISSING
    box_spacing: float = MISSING
    home_xy: list[float] = MISSING
    disposal_xy: list[float] = MISSING


@dataclass
class DeployTaskConfig:
    name: str = MISSING


@dataclass
class DeployConfig:
    robot: RobotConfig = MISSING
    task: DeployTaskConfig = MISSING
    object: str = MISSING
    mode: str = MISSING
    obstacles: int = MISSING
    wide_obstacles: int = MISSING
    arranged: int = MISSING
    wide_object: str = MISSING
    seed: int = MISSING
    render: bool = MISSING
    out: str | None = MISSING
    policy: str = MISSING
    stand_ins: list[str] = MISSING
    skills: str = MISSING
    runtime: RuntimeConfig = field(default_factory=RuntimeConfig)
    workspace: WorkspaceConfig = field(default_factory=WorkspaceConfig)


@dataclass
class EvaluateTasksConfig(DeployConfig):
    experiment: str = MISSING
    objects: list[str] = MISSING
    modes: list[str] = MISSING
    obstacle_counts: list[int] = MISSING
    seeds: int = MISSING
    episodes: int = MISSING
    first_seed: int = 0  # seeds first_seed .. first_seed + seeds - 1 (choose settings on seeds the report does not use)


@dataclass
class ProblemConfig:
    object: str = MISSING
    mode: str = MISSING
    obstacles: int = MISSING
    wide_obstacles: int = MISSING
    arranged: int = MISSING


@dataclass
class PlannerConfig:
    max_depth: int = MISSING
    max_expansions: int = MISSING


@dataclass
class PlanConfig:
    domain: Any = MISSING
    seed: int = MISSING
    skills: str = MISSING
    workspace: WorkspaceConfig = field(default_factory=WorkspaceConfig)
    problem: ProblemConfig = field(default_factory=ProblemConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)


def register_deploy_configs() -> None:
    register_robot_config()
    cs = ConfigStore.instance()
    cs.store(name="deploy_schema", node=DeployConfig)
    cs.store(name="evaluate_tasks_schema", node=EvaluateTasksConfig)
    cs.store(name="plan_schema", node=PlanConfig)


def _check(cfg: DictConfig, key: str, ok, why: str) -> None:
    value = OmegaConf.select(cfg, key)
    values = list(value) if OmegaConf.is_list(value) else [value]
    if not all(ok(v) for v in values):
        raise ConfigError(f"{key}={value} {why}")


def _positive(cfg, *keys):
    for key in keys:
        _check(cfg, key, lambda v: v > 0, "must be > 0")


def _at_least(cfg, lo, *keys):
    for key in keys:
        _check(cfg, key, lambda v: v >= lo, f"must be >= {lo}")


def _one_of(cfg, key, allowed):
    _check(cfg, key, lambda v: v in allowed, f"is unknown; choose from {list(allowed)}")


def _pair(cfg, key, ordered: bool):
    value = list(OmegaConf.select(cfg, key))
    if len(value) != 2:
        raise ConfigError(f"{key}={value} must have 2 entries")
    if ordered and not value[0] < value[1]:
        raise ConfigError(f"{key}={value}: the lower bound must be below the upper bound")


def validate_runtime(cfg: DictConfig) -> None:
    """``cfg``: a deploy config (its ``runtime`` and ``workspace`` blocks)."""
    r = "runtime"
    _positive(cfg, *(f"{r}.motion.{k}" for k in ("move_speed", "carry_speed", "turn_speed_deg", "turn_tolerance_deg",
                                                 "reach_tolerance", "approach_height", "carry_height")))
    _positive(cfg, f"{r}.place.drop_distance", f"{r}.release.retreat_speed")
    _at_least(cfg, 0, f"{r}.plans.max_replans", f"{r}.motion.carry_noslip_iterations", f"{r}.motion.carry_lift",
              f"{r}.motion.arm_table_clearance", f"{r}.motion.skill_table_clearance",
              f"{r}.pick.approach_clearance", f"{r}.pick.side_from_front",
              f"{r}.pick.miss_patience", f"{r}.release.retreat_distance", f"{r}.release.rise_limit")
    _at_least(cfg, 1, f"{r}.pick.steps", f"{r}.place.steps", f"{r}.release.decisions")
    _one_of(cfg, f"{r}.pick.grasp_yaw", ("clearance", "keep"))
    _one_of(cfg, f"{r}.place.region", ("box", "zone"))
    _one_of(cfg, f"{r}.place.approach", ("trained", "above"))
    validate_workspace(cfg)


def validate_workspace(cfg: DictConfig) -> None:
    _pair(cfg, "workspace.x", ordered=True)
    _pair(cfg, "workspace.y", ordered=True)
    _pair(cfg, "workspace.home_xy", ordered=False)
    _pair(cfg, "workspace.disposal_xy", ordered=False)
    _positive(cfg, "workspace.cell")
    _at_least(cfg, 0, "workspace.object_spacing", "workspace.box_spacing")
    _at_least(cfg, 1, "workspace.corridor_width")
    if cfg.workspace.corridor is not None:
        _at_least(cfg, 1, "workspace.corridor")


def validate_deploy(cfg: DictConfig) -> None:
    reject_unknown_keys(cfg)
    _one_of(cfg, "task.name", DEPLOY_TASKS)
    _one_of(cfg, "object", object_names())
    _one_of(cfg, "mode", MODES)
    _at_least(cfg, 0, "obstacles", "wide_obstacles")
    _at_least(cfg, 1, "arranged")
    counts = list(cfg.obstacle_counts) if "obstacle_counts" in cfg else [cfg.obstacles]
    key = "obstacle_counts" if "obstacle_counts" in cfg else "obstacles"
    _check(cfg, "wide_obstacles", lambda v: v <= min(counts), f"is more than {key}={counts if len(counts) > 1 else counts[0]}")
    _one_of(cfg, "wide_object", object_names())
    _one_of(cfg, "policy", POLICIES)
    validate_robot(cfg.robot)
    validate_runtime(cfg)


def validate_evaluate_tasks(cfg: DictConfig) -> None:
    validate_deploy(cfg)
    _one_of(cfg, "experiment", DEPLOY_TASKS)
    _one_of(cfg, "objects", object_names())
    _one_of(cfg, "modes", MODES)
    _at_least(cfg, 0, "obstacle_counts")
    _at_least(cfg, 1, "seeds", "episodes")
    _at_least(cfg, 0, "first_seed")
    for key in ("objects", "modes", "obstacle_counts"):
        if len(OmegaConf.select(cfg, key)) == 0:
            raise ConfigError(f"{key} is empty")


def validate_plan(cfg: DictConfig) -> None:
    reject_unknown_keys(cfg)
    _one_of(cfg, "problem.object", object_names())
    _one_of(cfg, "problem.mode", MODES)
    _at_least(cfg, 0, "problem.obstacles", "problem.wide_obstacles")
    _check(cfg, "problem.wide_obstacles", lambda v: v <= cfg.problem.obstacles,
           f"is more than problem.obstacles={cfg.problem.obstacles}")
    _at_least(cfg, 1, "problem.arranged", "planner.max_depth", "planner.max_expansions")
    validate_workspace(cfg)


def compose_deploy_family(name: str, overrides: list[str] | None = None) -> DictConfig:
    """``conf/<name>.yaml`` (plan, deploy or evaluate_tasks) composed under its schema."""
    register_deploy_configs()
    return compose(name, overrides)


def compose_plan_config(overrides: list[str] | None = None) -> DictConfig:
    cfg = compose_deploy_family("plan", overrides)
    validate_plan(cfg)
    return cfg


def compose_deploy_config(overrides: list[str] | None = None) -> DictConfig:
    cfg = compose_deploy_family("deploy", overrides)
    validate_deploy(cfg)
    return cfg


def compose_robot_config(name: str) -> DictConfig:
    """``conf/robot/<name>.yaml`` under its schema, checked."""
    return compose_deploy_config([f"robot={name}"]).robot
