"""Typed schema of a recipe: a skill's whole training as an ordered chain of steps
(``conf/recipe/*.yaml``, run by ``vdemo/training/recipe.py``).

Each step does one thing: ``train`` a run (root-config overrides, optionally from an earlier
step's weights), ``select`` the best snapshot of a training step on its own seeds, record
scripted ``demos`` (root-config overrides), make ``grasp_states`` from a grasp skill, ``package`` runs into the skill folder, or ``evaluate``
the packaged skill. Steps refer to earlier steps by name; ``{out}`` in a value is the
recipe's output folder and ``{grasp_skill}`` the grasp skill a place recipe starts from.
"""

from __future__ import annotations

from dataclasses import dataclass, field

STEP_KINDS = ("train", "select", "demos", "grasp_states", "package", "evaluate")


@dataclass
class GraspStatesStepConfig:
    policy: str = "{grasp_skill}"  # a skill folder, checkpoint or latest:<task>/<stage>
    n: int = 500
    seed: int = 7


@dataclass
class PackageStepConfig:
    runs: list[str] = field(default_factory=list)  # train steps, in training order: the skill's lineage
    weights: str | None = None  # a select step whose choice are the weights; None: the last run's final
    by_grasp_type: dict[str, str] = field(default_factory=dict)  # grasp type -> select or train step acting for it


@dataclass
class EvaluateStepConfig:
    """The final report; ``start``, ``grasp_task`` and ``embodiment`` as ``evaluate.py``'s
    options of the same names (the defaults: the world the skill was trained in)."""
    grasp_states: str | None = None  # place: a grasp_states step giving the starts
    start: str = "trained"  # trained, spawn or overhead
    grasp_task: str = "trained"  # trained, paper or strict
    embodiment: str = "trained"  # trained, random or fixed


@dataclass
class SelectProbeConfig:
    """Where a select step ranks the snapshots (``evaluate.py``'s options of the same names);
    a None falls back to the recipe's ``select_*``."""
    hand: str | None = None  # conf/hand_body/<hand>.yaml: the training gripper's body held at a deployed hand's
    start: str = "trained"  # trained, spawn or overhead
    grasp_task: str = "trained"  # trained, paper or strict
    objects: list[str] | None = None  # every episode's object one of these (conf/tabletop_objects/)
    embodiment: str = "trained"  # trained, random or fixed (the training gripper's own body)
    grasp_types: list[str] | None = None
    episodes: int | None = None
    seeds: int | None = None
    first_seed: int | None = None


@dataclass
class RecipeStepConfig:
    name: str = ""
    train: list[str] | None = None  # overrides of the root config, after the command line's
    init_from: str | None = None  # train: an earlier train or select step's weights
    starts: str | None = None  # train (place): a grasp_states step whose states the episodes start from
    seed_offset: int = 0  # train: the run's seed is the recipe run's seed plus this
    select: str | None = None  # a train step (run with logger.snapshot_every) whose weights are ranked
    probe: SelectProbeConfig | None = None  # select: where they are ranked (default: the recipe's select_*)
    demos: list[str] | None = None  # overrides for the scripted recorder; written to <out>/<step>
    grasp_states: GraspStatesStepConfig | None = None
    package: PackageStepConfig | None = None
    evaluate: EvaluateStepConfig | None = None


@dataclass
class RecipeConfig:
    name: str | None = None  # None: scripts/train.py trains one stage
    skill: str | None = None  # the skill folder under out/ (its spec is copied from skills/<skill>)
    grasp_skill: str = "{out}/grasp_and_lift"  # what {grasp_skill} stands for
    chain: list[RecipeStepConfig] = field(default_factory=list)  # the steps, in order
    # the ranking of snapshots (on seeds the report does not use) and the final report
    select_episodes: int = 200
    select_seeds: int = 2
    select_first_seed: int = 100
    select_grasp_types: list[str] = field(default_factory=lambda: ["top", "side"])
    evaluate_episodes: int = 200
    evaluate_seeds: int = 5
    max_grasp_states: int | None = None  # caps grasp_states steps' n (preset=tiny)
    max_demos: int | None = None  # caps demos steps' demos.n (preset=tiny)
