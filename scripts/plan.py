"""Plan a sampled problem and print the initial state, the plan and the decomposition tree.

    python scripts/plan.py domain=clear_and_place problem.obstacles=5 seed=0
    python scripts/plan.py domain=pick_and_place problem.object=cylinder problem.mode=lat
    python scripts/plan.py domain=clear_and_place problem.obstacles=5 problem.wide_obstacles=1
    python scripts/plan.py domain=arrange problem.arranged=3
"""

import sys

from vdemo.cli import run_cli
from vdemo.deploy_config import compose_plan_config
from vdemo.planning.planner import PlanningError
from vdemo.planning.session import describe_state, setup_from_config
from vdemo.skills.repository import build_domain, scene_reach


def main(argv: list[str]) -> int:
    cfg = compose_plan_config(argv)
    domain, repository = build_domain(cfg.domain, cfg.skills)
    setup = setup_from_config(cfg, domain, scene_reach(repository))
    print(f"domain {setup.domain.name}, tasks: {', '.join(map(str, setup.problem.tasks))}")
    print("initial state:")
    print(describe_state(setup))
    try:
        result = setup.planner.plan(setup.problem)
    except PlanningError as err:
        print(err)
        return 1
    print(f"plan ({len(result.plan)} steps, {result.expansions} expansions, {result.seconds * 1000:.2f} ms):")
    for i, step in enumerate(result.steps(), 1):
        print(f"  {i}. {step}")
    print("decomposition tree:")
    print(result.tree.render("  "))
    return 0


if __name__ == "__main__":
    sys.exit(run_cli(main, sys.argv[1:]))
