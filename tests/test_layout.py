"""The package layout (issue 15): imports go down the layers only, and planning/ is symbolic."""

import ast
import subprocess
import sys

from conftest import ROOT

# lowest first; a module may import its own package and any lower layer
LAYERS = [
    {"vdemo.storage", "vdemo.geometry", "vdemo.recipe_config"},
    {"vdemo.config"},
    {"vdemo.robot_config", "vdemo.object_config"},
    {"vdemo.deploy_config", "vdemo.cli", "vdemo.robots", "vdemo.planning"},
    {"vdemo.envs"},
    {"vdemo.collectors", "vdemo.objectives"},
    {"vdemo.skills"},
    {"vdemo.training"},
    {"vdemo.deploy"},
]
RANK = {pkg: i for i, layer in enumerate(LAYERS) for pkg in layer}


def imported(path):
    """Every vdemo module a file imports, at the top or inside a function."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "vdemo":
            yield from ([f"vdemo.{a.name}" for a in node.names] if node.module == "vdemo" else [node.module])
        elif isinstance(node, ast.Import):
            yield from (a.name for a in node.names if a.name.split(".")[0] == "vdemo")


def package(module: str) -> str:
    return ".".join(module.split(".")[:2])


def test_imports_go_down_the_layers_only():
    upward = []
    for path in sorted((ROOT / "vdemo").rglob("*.py")):
        me = package(".".join(path.relative_to(ROOT).with_suffix("").parts))
        if me == "vdemo.__init__":
            continue
        assert me in RANK, f"{me} is in no layer of this test"
        for module in imported(path):
            other = package(module)
            if other != me and RANK[other] >= RANK[me]:
                upward.append(f"{path.relative_to(ROOT)} imports {module}")
    assert upward == []


def test_planning_imports_neither_mujoco_nor_torch():
    modules = [".".join(p.relative_to(ROOT).with_suffix("").parts) for p in (ROOT / "vdemo" / "planning").glob("*.py")]
    code = ("import importlib, sys\n"
            f"for m in {modules!r}: importlib.import_module(m)\n"
            "print(sorted(m for m in ('mujoco', 'torch', 'dm_control') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_the_planner_and_the_deployment_sample_one_table():
    import numpy as np

    from vdemo.deploy.episode import sample_layout
    from vdemo.deploy_config import compose_deploy_config, compose_plan_config
    from vdemo.planning.session import setup_from_config
    from vdemo.skills.repository import build_domain

    for task, extra in (("pick_and_place", ["problem.object=cube"]), ("clear_and_place", ["problem.obstacles=4"])):
        plan_cfg = compose_plan_config([f"domain={task}", "seed=3", *extra])
        setup = setup_from_config(plan_cfg, build_domain(plan_cfg.domain, plan_cfg.skills)[0])
        dcfg = compose_deploy_config([f"task={task}", "seed=3", "object=cube", "obstacles=4"])
        layout, box_xy, grid, _ = sample_layout(dcfg, np.random.default_rng(3))
        deployed = sorted(grid.symbol(*grid.index(*xy)) for _, xy in layout.values())
        assert deployed == sorted(setup.abstraction.cells.values()) and len(deployed) == (1 if task == "pick_and_place" else 5)
        assert setup.abstraction.locations["box"] == tuple(box_xy)
        assert setup.abstraction.locations["home"] == tuple(dcfg.workspace.home_xy)
        assert grid == type(grid).from_workspace(plan_cfg.workspace)
