"""Run a recipe: a packaged skill's whole training (``conf/recipe/*.yaml``) into one
folder, unattended.

    python scripts/train.py recipe=grasp_and_lift seed=1 out=runs/seed1
    python scripts/train.py recipe=grasp_and_lift seed=1 out=runs/seed1 resume=true

Every step is checked (names, references, each training step's composed config) before the
first one runs. ``<recipe>.recipe.json`` in the folder records each finished step and what it
made, rewritten atomically after every step: a resumed recipe skips finished steps, and
a killed training step goes on from its checkpoint and a killed recording appends to its
episodes, losing nothing. A killed ``select``, ``grasp_states``, ``package`` or ``evaluate``
step runs again from its start (they keep no partial state). Training runs are not registered as ``latest``: a recipe leaves the
user's registry alone. Why by hand: Hydra runs one job per config; a chain whose steps feed
each other (weights, a chosen snapshot, grasp states, a skill folder) is not a sweep.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import yaml
from omegaconf import OmegaConf

from vdemo import storage
from vdemo.config import GRASP_TYPES, OBSERVATION_KEYS, ConfigError, load_config, repo_path
from vdemo.recipe_config import STEP_KINDS
from vdemo.skills.repository import SPEC
from vdemo.training.run_folder import CHECKPOINT, FINAL, SNAPSHOT


def state_name(recipe: str) -> str:
    """The file in the output folder that records a recipe's finished steps; several recipes
    may share a folder (place starts from the grasp skill made beside it)."""
    return f"{recipe}.recipe.json"

# keys of the command line that belong to the recipe run, not to its steps' configs
OWN_KEYS = ("recipe", "out", "resume", "overwrite", "hydra")


@dataclass
class Step:
    name: str
    kind: str
    spec: object  # the step's entry of recipe.chain
    overrides: list[str] | None = None  # train: the run's config, as composed


# the command line's keys that demo steps inherit too: demos must observe as the runs that learn from them
OBSERVED = tuple(f"env.{k}" for k in OBSERVATION_KEYS)


def override_key(override: str) -> str:
    """The dotted key a Hydra override sets (``+``/``~`` prefixes dropped)."""
    return override.lstrip("+~").split("=", 1)[0]


def step_overrides(command_line: list[str]) -> list[str]:
    """The command line's overrides that every training step inherits (preset=, seed=, ...)."""
    return [o for o in command_line if override_key(o).split(".", 1)[0] not in OWN_KEYS]


def plan(cfg, command_line: list[str], out: Path) -> list[Step]:
    """The recipe's steps, validated, with each training step's overrides; fails naming the
    step and key before any work."""
    rc = cfg.recipe
    if not rc.chain:
        raise ConfigError(f"recipe={rc.name}: recipe.chain is empty")
    if rc.skill is None or not (repo_path("skills") / rc.skill / SPEC).is_file():
        raise ConfigError(f"recipe.skill={rc.skill}: no skills/{rc.skill}/{SPEC} to copy the spec from")
    for t in rc.select_grasp_types:
        if t not in GRASP_TYPES:
            raise ConfigError(f"recipe.select_grasp_types contains {t!r}; allowed: {GRASP_TYPES}")
    inherited = step_overrides(command_line)
    steps: list[Step] = []
    for i, s in enumerate(rc.chain):
        where = f"recipe.chain.{i}"
        kinds = [k for k in STEP_KINDS if s.get(k) is not None]
        if len(kinds) != 1:
            raise ConfigError(f"{where} ({s.name or 'unnamed'}): give exactly one of {', '.join(STEP_KINDS)}; got {kinds}")
        if not s.name or any(c in s.name for c in "/\\ ") or s.name in (x.name for x in steps):
            raise ConfigError(f"{where}.name={s.name!r}: each step needs a unique name usable as a folder")
        step = Step(s.name, kinds[0], s)
        before = {x.name: x.kind for x in steps}

        def ref(key: str, value, allowed: tuple[str, ...], where=where, before=before):
            if value not in before or before[value] not in allowed:
                raise ConfigError(f"{where}.{key}={value!r}: name an earlier step of kind {' or '.join(allowed)}")

        if step.kind == "train":
            if s.init_from is not None:
                ref("init_from", s.init_from, ("train", "select"))
            if s.starts is not None:
                ref("starts", s.starts, ("grasp_states",))
            step.overrides = [*inherited, *(fill(o, cfg, out) for o in s.train), f"seed={cfg.seed + s.seed_offset}"]
            try:
                load_config(step.overrides)
            except Exception as error:  # noqa: BLE001 - Hydra's and the schema's errors alike
                raise ConfigError(f"{where} ({s.name}).train: {error}") from None
        elif step.kind == "select":
            ref("select", s.select, ("train",))
            if s.probe is not None:
                _check_probe(s.probe, f"{where} ({s.name}).probe")
        elif step.kind == "demos":
            observed = [o for o in inherited if override_key(o) in OBSERVED]  # as the runs observe
            step.overrides = demo_overrides(cfg, [*observed, *(fill(o, cfg, out) for o in s.demos)], out / s.name)
            try:
                load_config(step.overrides)
            except Exception as error:  # noqa: BLE001
                raise ConfigError(f"{where} ({s.name}).demos: {error}") from None
        elif step.kind == "package":
            for j, run in enumerate(s.package.runs):
                ref(f"package.runs.{j}", run, ("train",))
            if not s.package.runs:
                raise ConfigError(f"{where}.package.runs is empty")
            if s.package.weights is not None:
                ref("package.weights", s.package.weights, ("select",))
            for t, source in s.package.by_grasp_type.items():
                if t not in GRASP_TYPES:
                    raise ConfigError(f"{where}.package.by_grasp_type.{t}: not a grasp type of {GRASP_TYPES}")
                ref(f"package.by_grasp_type.{t}", source, ("train", "select"))
        elif step.kind == "grasp_states":
            source = fill(s.grasp_states.policy, cfg, out)
            if not source.startswith("latest:") and not repo_path(source).exists():
                raise ConfigError(f"{where} ({s.name}).grasp_states.policy: {source} does not exist; a place recipe "
                                  f"starts from recipe.grasp_skill={rc.grasp_skill}: run recipe=grasp_and_lift "
                                  "with the same out= first, or name a skill (recipe.grasp_skill=skills/grasp_and_lift)")
        elif step.kind == "evaluate":
            if s.evaluate.grasp_states is not None:
                ref("evaluate.grasp_states", s.evaluate.grasp_states, ("grasp_states",))
            _check_evaluate(s.evaluate, rc.skill, f"{where} ({s.name}).evaluate")
        if s.get("probe") is not None and step.kind != "select":
            raise ConfigError(f"{where} ({s.name}).probe is for select steps; this step is {step.kind}")
        steps.append(step)
    return steps


def _check_evaluate(e, skill: str, where: str) -> None:
    from vdemo.training.evaluate import check_probe_options

    try:
        check_probe_options(e.start, e.grasp_task, e.embodiment)
    except ConfigError as error:
        raise ConfigError(f"{where}.{error}") from None
    layout = yaml.safe_load((repo_path("skills") / skill / SPEC).read_text())["implementation"]["observation_layout"]
    if layout != "grasp" and (e.start, e.grasp_task) != ("trained", "trained"):
        raise ConfigError(f"{where}: start and grasp_task are for grasp skills; {skill} observes {layout!r}")


def _check_probe(p, where: str) -> None:
    from vdemo.envs.embodiment import load_hand_body
    from vdemo.training.evaluate import check_probe_options

    try:
        check_probe_options(p.start, p.grasp_task, p.embodiment, objects=p.objects)
    except ConfigError as error:
        raise ConfigError(f"{where}.{error}") from None
    for t in p.grasp_types or []:
        if t not in GRASP_TYPES:
            raise ConfigError(f"{where}.grasp_types contains {t!r}; allowed: {GRASP_TYPES}")
    for key in ("episodes", "seeds"):
        if p[key] is not None and p[key] < 1:
            raise ConfigError(f"{where}.{key}={p[key]}: give at least 1")
    if p.hand is not None:
        try:
            load_hand_body(p.hand)
        except Exception as error:  # noqa: BLE001 - a missing or bad hand file, named by the loader
            raise ConfigError(f"{where}.hand: {error}") from None


def fill(value: str, cfg, out: Path) -> str:
    grasp_skill = cfg.recipe.grasp_skill.replace("{out}", str(out))
    return value.replace("{grasp_skill}", grasp_skill).replace("{out}", str(out))


def demo_overrides(cfg, overrides: list[str], folder: Path) -> list[str]:
    """The recorder's config: the step's overrides, its folder, and the recipe's cap on demos.n."""
    line = [*overrides, "demos.operator=scripted", f"demos.out={folder}"]
    if cfg.recipe.max_demos is not None:
        n = load_config(line).demos.n
        line.append(f"demos.n={min(n, cfg.recipe.max_demos)}")
    return line


def run_recipe(cfg, command_line: list[str], *, stop_after: tuple[str, int] | None = None) -> dict:
    """Run (or resume) the recipe of ``cfg`` into ``cfg.out``. ``stop_after=(step, n)``
    stops that training step after ``n`` updates, as a kill would (tests)."""
    if cfg.out is None:
        raise ConfigError(f"recipe={cfg.recipe.name}: give out=<folder> for its runs and skill")
    out = repo_path(cfg.out)
    steps = plan(cfg, command_line, out)
    state_path = out / state_name(cfg.recipe.name)
    recipe = {"recipe": OmegaConf.to_container(cfg.recipe, resolve=True), "overrides": step_overrides(command_line),
              "seed": cfg.seed}
    if state_path.is_file():
        state = json.loads(state_path.read_text())
        if not cfg.resume:
            raise ConfigError(f"out={cfg.out} holds recipe {cfg.recipe.name} ({state_path.name}); pass "
                              "resume=true to continue it, or choose another out=")
        if state["recipe"] != recipe:
            raise ConfigError(f"resume=true: {state_path} was started with another recipe or command line; "
                              f"it had {state['recipe']['overrides']} and seed {state['recipe']['seed']}")
    else:
        taken = [p.name for p in (*(out / s.name for s in steps), out / cfg.recipe.skill) if p.exists()]
        if taken:
            raise ConfigError(f"out={cfg.out} already holds {taken} and no {state_path.name}; choose another out=")
        state = {"recipe": recipe, "done": {}}
    out.mkdir(parents=True, exist_ok=True)
    storage.write_text_atomic(state_path, json.dumps(state, indent=1))  # before the first step: a kill in it resumes
    for step in steps:
        if step.name in state["done"]:
            continue
        print(f"recipe {cfg.recipe.name}: step {step.name} ({step.kind})")
        made = RUNNERS[step.kind](cfg, step, out, _resolved(state["done"], out), stop_after)
        if made is None:  # stopped (stop_after)
            return {"out": str(out), "done": list(state["done"]), "stopped": step.name}
        state["done"][step.name] = _relative(made, out)
        storage.write_text_atomic(state_path, json.dumps(state, indent=1))
    return {"out": str(out), "done": list(state["done"]), "stopped": None, "steps": _resolved(state["done"], out)}


def _relative(made: dict, out: Path) -> dict:
    """A step's outputs inside ``out`` stored as ``{out}/...``, so a moved folder resumes."""
    def rel(v):
        if isinstance(v, str) and Path(v).is_absolute() and Path(v).is_relative_to(out):
            return "{out}/" + Path(v).relative_to(out).as_posix()
        return v
    return {k: rel(v) for k, v in made.items()}


def _resolved(done: dict, out: Path) -> dict:
    return {name: {k: v.replace("{out}", str(out)) if isinstance(v, str) else v for k, v in made.items()}
            for name, made in done.items()}


def weights_of(name: str, done: dict) -> Path:
    return Path(done[name]["weights"])


def _train(cfg, step: Step, out: Path, done: dict, stop_after):
    from vdemo.envs.grasp_states import load_grasp_states
    from vdemo.training.trainer import train

    run_dir = out / step.name
    overrides = list(step.overrides)
    if step.spec.init_from is not None:  # known once that step has run
        overrides.append(f"init_from={weights_of(step.spec.init_from, done)}")
    if (run_dir / CHECKPOINT).is_file():
        overrides.append("resume=true")
    starts = load_grasp_states(done[step.spec.starts]["grasp_states"]) if step.spec.starts else None
    limit = stop_after[1] if stop_after and stop_after[0] == step.name else None
    result = train(load_config(overrides), run_dir, grasp_states=starts, stop_after=limit, register=False)
    if result["final"] is None:
        return None
    if result["problem"] is not None:
        raise ConfigError(f"step {step.name}: the run in {run_dir} is degenerate ({result['problem']}); "
                          "the recipe stops before a later step builds on it")
    return {"run": str(run_dir), "weights": result["final"], "updates": result["updates"]}


def _select(cfg, step: Step, out: Path, done: dict, stop_after):
    from vdemo.training.evaluate import rank_checkpoints

    e, p = cfg.recipe, step.spec.probe
    pick = lambda key, default: default if p is None or p[key] is None else p[key]  # noqa: E731
    episodes, seeds, first = pick("episodes", e.select_episodes), pick("seeds", e.select_seeds), pick("first_seed", e.select_first_seed)
    types = tuple(pick("grasp_types", e.select_grasp_types))
    probe = None if p is None else {"hand": p.hand, "start": p.start, "grasp_task": p.grasp_task,
                                    "objects": None if p.objects is None else list(p.objects),
                                    "embodiment": p.embodiment}
    run = Path(done[step.spec.select]["run"])
    paths = sorted(run.glob(f"{SNAPSHOT}*.pt")) + [run / FINAL]
    ranking = rank_checkpoints(paths, episodes, seeds, first, types, probe)
    folder = out / step.name
    folder.mkdir(exist_ok=True)
    ranking.to_csv(folder / "selection.csv", index=False)
    best = ranking.iloc[0]
    print(f"  chose {best['checkpoint']} (mean {best['mean']:.3f} on seeds {first}+)")
    return {"run": str(run), "weights": str(best["checkpoint"]), "mean": float(best["mean"])}


def _demos(cfg, step: Step, out: Path, done: dict, stop_after):
    from vdemo.collectors.recorder import record

    stats = record(load_config(step.overrides))  # a killed recording is appended to, not restarted
    print(f"  {stats.summary()}")
    return {"demos": str(out / step.name)}


def _grasp_states(cfg, step: Step, out: Path, done: dict, stop_after):
    from vdemo.envs.grasp_states import save_grasp_states
    from vdemo.training.place_starts import collect_policy_grasp_states, load_grasp_policy

    g = step.spec.grasp_states
    n = min(g.n, cfg.recipe.max_grasp_states or g.n)
    source = fill(g.policy, cfg, out)
    policy, _, trained = load_grasp_policy(source)
    world = load_config(["task=grasp", "stage=random_height", f"seed={g.seed}"])
    records, episodes = collect_policy_grasp_states(policy, world, n, seed=g.seed * 10_000, trained=trained)
    if not records:
        raise ConfigError(f"step {step.name}: the grasp policy {source} succeeded in none of {episodes} episodes")
    path = save_grasp_states(out / step.name, records, source=f"policy {source}: {len(records)} successes in {episodes} episodes")
    return {"grasp_states": str(path), "n": len(records), "episodes": episodes}


def _package(cfg, step: Step, out: Path, done: dict, stop_after):
    from vdemo.skills.package import package_run

    p = step.spec.package
    skill_dir = out / cfg.recipe.skill
    if not (skill_dir / SPEC).is_file():  # the skill's symbolic spec, without the packaged skill's weights
        spec = yaml.safe_load((repo_path("skills") / cfg.recipe.skill / SPEC).read_text())
        spec["implementation"] = {k: v for k, v in spec["implementation"].items() if k not in ("by_grasp_type", "artifacts")}
        spec["implementation"]["trained"] = False
        skill_dir.mkdir(parents=True, exist_ok=True)
        (skill_dir / SPEC).write_text(yaml.safe_dump(spec, sort_keys=False))
    runs = [Path(done[r]["run"]) for r in p.runs]
    weights = weights_of(p.weights, done) if p.weights is not None else None
    package_run(runs, skill_dir, weights=weights)
    for grasp_type, source in p.by_grasp_type.items():  # the run those weights come from ends their lineage
        run = Path(done[source]["run"])
        package_run(runs if run in runs else [*runs, run], skill_dir, weights=weights_of(source, done),
                    grasp_type=grasp_type)
    return {"skill": str(skill_dir)}


def _evaluate(cfg, step: Step, out: Path, done: dict, stop_after):
    from vdemo.envs.grasp_states import load_grasp_states
    from vdemo.skills.policy import load_skill_policy
    from vdemo.training.evaluate import evaluate, evaluation_config, probe_config, set_embodiment

    e = cfg.recipe
    skill_dir = out / e.skill
    policy, skill_cfg = load_skill_policy(skill_dir)
    starts = step.spec.evaluate.grasp_states
    states = load_grasp_states(done[starts]["grasp_states"]) if starts else None
    how = step.spec.evaluate
    world = set_embodiment(probe_config(evaluation_config(skill_cfg), start=how.start, grasp_task=how.grasp_task),
                           how.embodiment)
    report = evaluate(policy, world, e.evaluate_episodes, e.evaluate_seeds, grasp_states=states)
    path = skill_dir / "evaluation.json"
    storage.write_text_atomic(path, json.dumps(report, indent=1, allow_nan=False))
    for kind, r in report.items():
        print(f"  {kind}: {100 * r['mean']:.1f} % over {r['seeds']} seeds x {r['episodes']} episodes")
    return {"evaluation": str(path), **{kind: r["mean"] for kind, r in report.items()}}


RUNNERS = {"train": _train, "select": _select, "demos": _demos, "grasp_states": _grasp_states,
           "package": _package, "evaluate": _evaluate}
