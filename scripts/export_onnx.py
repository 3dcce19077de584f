"""Export a skill's deterministic policy to ONNX: ``python scripts/export_onnx.py skill=grasp_and_lift``."""

import sys

from omegaconf import OmegaConf

from vdemo.config import repo_path
from vdemo.envs.observations import task_layout
from vdemo.skills.policy import load_skill_policy
from vdemo.training.export import export_onnx


def main(argv: list[str]) -> None:
    opts = OmegaConf.from_dotlist(argv)
    skill_dir = repo_path(f"skills/{opts.get('skill', 'grasp_and_lift')}")
    actor, cfg = load_skill_policy(skill_dir)
    path = export_onnx(actor.module[0].module, task_layout(cfg).size, opts.get("out", skill_dir / "policy.onnx"))
    print(f"wrote {path}")


if __name__ == "__main__":
    main(sys.argv[1:])
