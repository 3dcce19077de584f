"""Compose a domain from ``conf/domain`` (Hydra defaults lists) and the skill repository."""

from __future__ import annotations

from omegaconf import OmegaConf

from vdemo.config import CONF_DIR, compose, repo_path
from vdemo.planning.domain import Domain
from vdemo.planning.repository import SkillRepository


def compose_plan_config(overrides: list[str] | None = None):
    from vdemo.deploy_config import validate_plan

    cfg = compose("plan", overrides)
    validate_plan(cfg)
    return cfg


def build_domain(domain_cfg, skills_dir) -> tuple[Domain, SkillRepository]:
    data = OmegaConf.to_container(domain_cfg, resolve=True)
    source = str(CONF_DIR / "domain" / f"{data.get('name', 'domain')}.yaml")
    repo = SkillRepository(repo_path(skills_dir), data.get("types") or {})
    return repo.build_domain(data, source), repo


def load_domain(name: str, skills_dir: str = "skills") -> Domain:
    cfg = compose_plan_config([f"domain={name}"])
    return build_domain(cfg.domain, skills_dir)[0]
