"""The package layout (issue 15): imports go down the layers only, and planning/ is symbolic."""

import ast
import subprocess
import sys

from conftest import ROOT

# lowest first; a module may import its own package and any lower layer
LAYERS = [
    {"vdemo.storage", "vdemo.geometry"},
    {"vdemo.config"},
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
