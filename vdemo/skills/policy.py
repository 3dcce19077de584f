"""A packaged skill's policy: its weights (read with ``weights_only=True``, every artifact
inside the skill folder), per-grasp-type routing, and the deterministic controller that
deployment calls once per decision."""

from __future__ import annotations

from pathlib import Path

import torch
import yaml
from tensordict import TensorDict
from tensordict.nn import InteractionType, set_interaction_type

from vdemo import storage
from vdemo.config import GRASP_TYPES, OBSERVATION_KEYS, config_from_dict
from vdemo.envs.observations import GRIP, MOVE, task_layout
from vdemo.objectives.action_scaling import move_affine, policy_to_env
from vdemo.objectives.models import PolicyNet, RunningNorm, actor_for
from vdemo.objectives.routing import GraspTypeRouter
from vdemo.skills.repository import SPEC, artifact_path


def _load_net(skill_dir: Path, folder: Path, artifacts: dict, obs_size: int):
    src = str(skill_dir / SPEC)
    files = {k: artifact_path(folder, artifacts.get(k), src, f"implementation.artifacts.{k}") for k in ("policy", "normalizer")}
    saved = storage.load_torch(files["policy"], f"skill {skill_dir.name}: policy")
    if isinstance(saved, dict) and saved.get("obs_size") != obs_size:
        raise storage.StorageError(f"skill {skill_dir.name}: {files['policy']} holds weights for {saved.get('obs_size')} "
                                   f"observation numbers, and its config's observation has {obs_size} "
                                   "(env.observe_hand adds the hand's)")
    norm_state = storage.load_torch(files["normalizer"], f"skill {skill_dir.name}: normalizer")
    try:
        norm = RunningNorm(saved["obs_size"])
        net = PolicyNet(norm, saved["obs_size"], saved["hidden"])
        net.load_state_dict(saved["policy"])  # the norm is a submodule: its statistics come next
        norm.load_state_dict(norm_state)
    except (KeyError, TypeError, RuntimeError) as err:
        raise storage.StorageError(f"skill {skill_dir.name}: {files['policy']} or {files['normalizer']} does not hold "
                                   f"the weights this skill's spec describes ({type(err).__name__}: {err})") from None
    return net


def _same_observation(cfg, sub_config: Path, skill_dir: Path, grasp_type: str) -> None:
    """Every grasp type's weights observe as the skill's config says (one adapter serves them)."""
    if not sub_config.is_file():
        return
    own = config_from_dict(yaml.safe_load(sub_config.read_text())).env
    for key in OBSERVATION_KEYS:
        if getattr(own, key) != getattr(cfg.env, key):
            raise ValueError(f"{skill_dir / SPEC}: the {grasp_type} weights were trained with env.{key}={getattr(own, key)} "
                             f"({sub_config}), the skill's config says {getattr(cfg.env, key)}; package them from runs "
                             "that observe the same way")


def load_skill_policy(skill_dir: Path):
    """(actor, training config) from a packaged skill folder. A spec's
    ``implementation.by_grasp_type`` ({grasp type: sub-folder}) gives those grasp types
    their own weights (``GraspTypeRouter``); the folder's own weights act for the others."""
    skill_dir = Path(skill_dir)
    spec = yaml.safe_load((skill_dir / SPEC).read_text())
    impl = spec["implementation"]
    if not impl.get("trained"):
        raise ValueError(f"skill {skill_dir} has no trained policy yet (implementation.trained: false)")
    artifacts = impl.get("artifacts") or {}
    src = str(skill_dir / SPEC)
    cfg = config_from_dict(yaml.safe_load(artifact_path(skill_dir, artifacts.get("config"), src,
                                                        "implementation.artifacts.config").read_text()))
    routes = impl.get("by_grasp_type") or {}
    size = task_layout(cfg).size
    if not routes:
        actor = actor_for(_load_net(skill_dir, skill_dir, artifacts, size))
    else:
        if not isinstance(routes, dict) or set(routes) - set(GRASP_TYPES):
            raise ValueError(f"{skill_dir / SPEC}: by_grasp_type must map grasp types {GRASP_TYPES} to folders, got {routes!r}")
        folders = {t: artifact_path(skill_dir, sub, src, f"implementation.by_grasp_type.{t}") for t, sub in routes.items()}
        for t, sub in folders.items():
            if not (sub / artifacts["policy"]).is_file():
                raise FileNotFoundError(f"{skill_dir / SPEC}: by_grasp_type.{t} names {sub}, which has no {artifacts['policy']}")
            _same_observation(cfg, sub / (artifacts.get("config") or "config.yaml"), skill_dir, t)
        own = _load_net(skill_dir, skill_dir, artifacts, size) if set(routes) != set(GRASP_TYPES) else None
        actor = actor_for(GraspTypeRouter({t: _load_net(skill_dir, folders[t], artifacts, size) if t in routes else own
                                           for t in GRASP_TYPES}))
    actor.eval()
    return actor, cfg


class SkillController:
    """A trained skill's deterministic policy, acting through its training action scaling:
    observation (and target pose, unused) -> env action (dP, dq, C)."""

    def __init__(self, skill_dir):
        self.actor, self.cfg = load_skill_policy(skill_dir)
        self.scale, self.offset = move_affine(self.cfg.env.action.max_translation, self.cfg.env.action.max_rotation_deg)

    def reset(self, observation, target_pose):
        pass

    def __call__(self, observation, target_pose):  # once per decision: no imports in here
        td = TensorDict({"observation": torch.as_tensor(observation).float()}, [])
        with torch.no_grad(), set_interaction_type(InteractionType.DETERMINISTIC):
            td = self.actor(td)
        move = policy_to_env(td[MOVE], self.scale, self.offset)
        return torch.cat([move, td[GRIP]]).numpy()
