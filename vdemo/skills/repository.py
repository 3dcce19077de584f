"""Skill repository: one folder per skill with a ``skill.yaml`` spec beside its artifacts.

This package owns a skill: its spec and artifacts (here, no torch), its policy
(``vdemo.skills.policy``) and its packaging from training runs (``vdemo.skills.package``).

A spec holds the operator (typed parameters, preconditions, prec_op, add/delete effects)
and its implementation: a predefined primitive (``callable: module:function``) or a learned
policy (observation layout, artifacts: weights, normaliser, training config, metrics). Adding
a folder adds its operator to the planner with no code change. Loading validates every spec
and raises ``DomainError`` naming the file, the field and the problem.

A skill folder may come from somebody else, so loading runs nothing from it: a callable must
be one of the project's primitives (or on an allow-list the caller passes) and is imported
only when it is called; every artifact path must stay inside its skill folder; folders whose
names start with a dot (a packaging run's temporary copy) are skipped.
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import re
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from omegaconf import OmegaConf

from vdemo.config import CONF_DIR, config_from_dict, load_config, repo_path
from vdemo.deploy_config import compose_plan_config
from vdemo.envs.observations import LAYOUTS
from vdemo.robots.floating_gripper import FINGER_TRAVEL, PALM_HALF
from vdemo.planning import primitives
from vdemo.planning.abstraction import PushReach
from vdemo.planning.domain import (
    Domain,
    DomainError,
    Operator,
    parse_domain,
    parse_operator,
)

SPEC = "skill.yaml"
# a learned skill's files, by role; packaging writes them under these names
ARTIFACTS = {"policy": "policy.pt", "normalizer": "normalizer.pt", "config": "config.yaml", "metrics": "metrics.json"}
LEARNED_ARTIFACTS = tuple(ARTIFACTS)
PROJECT_CALLABLES = frozenset(f"{primitives.__name__}:{name}" for name in primitives.PRIMITIVES)
_CALLABLE = re.compile(r"^[A-Za-z_][\w.]*:[A-Za-z_]\w*$")


@dataclass(frozen=True)
class Skill:
    name: str
    folder: Path
    operator: Operator
    kind: str  # "primitive" or "learned"
    callable: str | None = None
    trained: bool = False
    observation_layout: str | None = None
    artifacts: dict[str, Path] = field(default_factory=dict)

    def training_config(self):
        """The config a learned skill was trained with (its ``config.yaml``): the one source of
        the values deployment must share with training (M_P, M_theta, the decision period,
        its success thresholds). A skill not yet trained gets the config its training would
        start from (the task of its observation layout), which a scripted stand-in runs with."""
        if self.kind == "learned" and not self.trained:
            return _default_training_config(self.observation_layout)
        if self.kind != "learned" or "config" not in self.artifacts:
            raise DomainError(str(self.folder / SPEC), "implementation.artifacts.config", "the skill has no training config")
        path = self.artifacts["config"]
        return _training_config(str(path), path.stat().st_mtime_ns)

    def resolve_callable(self):
        """The primitive's function, imported now (never when the repository loads)."""
        module, _, attr = self.callable.partition(":")
        try:
            fn = getattr(importlib.import_module(module), attr)
        except (ImportError, AttributeError) as err:
            raise DomainError(str(self.folder / SPEC), "implementation.callable", f"{self.callable!r} cannot be imported: {err}") from None
        if not callable(fn):
            raise DomainError(str(self.folder / SPEC), "implementation.callable", f"{self.callable!r} is not callable")
        return fn


@functools.lru_cache(maxsize=8)
def _default_training_config(layout: str):
    return load_config([f"task={layout}"])


@functools.lru_cache(maxsize=32)
def _training_config(path: str, mtime_ns: int):
    return config_from_dict(yaml.safe_load(Path(path).read_text()))


def artifact_path(folder: Path, relative, src: str, field: str) -> Path:
    """``folder / relative``, refused unless it stays inside ``folder`` (links resolved)."""
    if not isinstance(relative, str) or not relative or Path(relative).is_absolute():
        raise DomainError(src, field, f"{relative!r} must be a path relative to the skill folder")
    path = folder / relative
    if not path.resolve().is_relative_to(folder.resolve()):
        raise DomainError(src, field, f"{relative!r} leaves the skill folder {folder}")
    return path


def read_yaml(path: Path) -> dict:
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise DomainError(str(path), "<yaml>", f"not valid YAML: {err}") from None
    except OSError as err:
        raise DomainError(str(path), "<file>", f"cannot be read: {err}") from None
    if not isinstance(data, dict):
        raise DomainError(str(path), "<top>", "expected a mapping")
    return data


def load_skill(folder: Path, types, allowed_callables=frozenset()) -> Skill:
    path = folder / SPEC
    src = str(path)
    data = read_yaml(path)
    unknown = set(data) - {"operator", "implementation"}
    if unknown:
        raise DomainError(src, "<top>", f"unknown field(s) {sorted(unknown)}; allowed: ['implementation', 'operator']")
    op_spec, impl = data.get("operator"), data.get("implementation")
    if not isinstance(op_spec, dict) or "name" not in op_spec:
        raise DomainError(src, "operator", "missing, or without a 'name'")
    if not isinstance(impl, dict):
        raise DomainError(src, "implementation", "missing")
    op_spec = dict(op_spec)
    operator = parse_operator(op_spec.pop("name"), op_spec, src, types)
    kind = impl.get("kind")
    if kind == "primitive":
        target = impl.get("callable")
        if not isinstance(target, str) or not _CALLABLE.match(target):
            raise DomainError(src, "implementation.callable", "expected 'module:function'")
        if target not in PROJECT_CALLABLES | set(allowed_callables):
            raise DomainError(src, "implementation.callable",
                              f"{target!r} is not a project primitive; allowed: {sorted(PROJECT_CALLABLES | set(allowed_callables))}")
        return Skill(folder.name, folder, operator, kind, callable=target)
    if kind == "learned":
        layout = impl.get("observation_layout")
        if layout not in LAYOUTS:
            raise DomainError(src, "implementation.observation_layout", f"{layout!r} is not one of {sorted(LAYOUTS)}")
        trained = impl.get("trained")
        if not isinstance(trained, bool):
            raise DomainError(src, "implementation.trained", "must be true or false")
        artifacts = {}
        if trained:
            given = impl.get("artifacts") or {}
            for name in LEARNED_ARTIFACTS:
                if name not in given:
                    raise DomainError(src, f"implementation.artifacts.{name}", "missing for a trained skill")
                p = artifact_path(folder, given[name], src, f"implementation.artifacts.{name}")
                if not p.is_file():
                    raise DomainError(src, f"implementation.artifacts.{name}", f"missing artifact {p}")
                artifacts[name] = p
        return Skill(folder.name, folder, operator, kind, trained=trained,
                     observation_layout=layout, artifacts=artifacts)
    raise DomainError(src, "implementation.kind", f"{kind!r}: expected 'primitive' or 'learned'")


class SkillRepository:
    def __init__(self, root: str | Path, types: dict, allowed_callables=()):
        """``allowed_callables``: ``module:function`` names a spec may use beyond the project's
        primitives (e.g. a user's own primitive module)."""
        self.root = Path(root)
        if not self.root.is_dir():
            raise DomainError(str(self.root), "<folder>", "skill repository folder not found")
        self.skills: dict[str, Skill] = {}
        for folder in sorted(p for p in self.root.iterdir() if (p / SPEC).is_file() and not p.name.startswith(".")):
            skill = load_skill(folder, types, frozenset(allowed_callables))
            if skill.operator.name in self.skills:
                other = self.skills[skill.operator.name].folder
                raise DomainError(str(folder / SPEC), "operator.name", f"{skill.operator.name!r} is also defined in {other}")
            self.skills[skill.operator.name] = skill

    def operators(self) -> list[Operator]:
        return [s.operator for s in self.skills.values()]

    def build_domain(self, domain_data: dict, source: str):
        return parse_domain(domain_data, source, self.operators())


def weights_version(folder: Path) -> str | None:
    """A short hash of a skill folder's weight files (``*.pt``, sub-folders included): the
    version a result was measured with. ``None`` for a skill without weights."""
    folder = Path(folder)
    files = sorted(p for p in folder.rglob("*.pt") if not any(x.startswith(".") for x in p.relative_to(folder).parts))
    if not files:
        return None
    digest = hashlib.sha256()
    for path in files:
        digest.update(str(path.relative_to(folder)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


def build_domain(domain_cfg, skills_dir) -> tuple[Domain, SkillRepository]:
    """A domain from its config (``conf/domain``) plus the repository's operators."""
    data = OmegaConf.to_container(domain_cfg, resolve=True)
    source = str(CONF_DIR / "domain" / f"{data.get('name', 'domain')}.yaml")
    repo = SkillRepository(repo_path(skills_dir), data.get("types") or {})
    return repo.build_domain(data, source), repo


def domain_and_repository(name: str, skills_dir: str = "skills") -> tuple[Domain, SkillRepository]:
    """The HTN domain ``conf/domain/<name>.yaml`` with the operators of ``skills_dir``."""
    return build_domain(compose_plan_config([f"domain={name}"]).domain, skills_dir)


def load_domain(name: str, skills_dir: str = "skills") -> Domain:
    return domain_and_repository(name, skills_dir)[0]


def scene_reach(repository: SkillRepository, hand_sweep: float = PALM_HALF[0]) -> dict:
    """What the scene abstraction needs to know of the skills (``Scene.grasp_width``,
    ``Scene.push``), read from them: the width the grasp skills' training hand opens, and
    the object widths and distances the push skill trained on; ``hand_sweep``: half the
    width the pushing hand sweeps (the deployed hand's half length along its closing axis,
    which the push skill holds across the push; default the training gripper's palm)."""
    out = {"grasp_width": None, "push": None}
    for skill in repository.skills.values():
        if skill.kind != "learned":
            continue
        if skill.observation_layout == "grasp":
            out["grasp_width"] = 2 * FINGER_TRAVEL
        elif skill.observation_layout == "push":
            task = skill.training_config().task
            out["push"] = PushReach(tuple(task.push_diameter), tuple(task.push_distance), sweep=float(hand_sweep))
    return out
