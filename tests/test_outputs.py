"""Scripts keep what they did not make (issue 14, findings 5 and 7): evaluate.py writes a
skill's evaluation only when asked, package_skill.py replaces a skill only when complete."""

import json
import re
import shutil
import subprocess
import sys

import pytest
import yaml

from conftest import ROOT

pytestmark = pytest.mark.slow  # subprocesses and training runs


def run(*args):
    return subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True, timeout=300)


@pytest.fixture
def skills_copy(tmp_path):
    dest = tmp_path / "skills"
    shutil.copytree(ROOT / "skills", dest, ignore=shutil.ignore_patterns("*.csv", "*.png", "*.onnx"))
    return dest


def test_evaluate_keeps_the_skills_figure_unless_saved(skills_copy):
    stored = (skills_copy / "grasp_and_lift" / "evaluation.json").read_bytes()
    out = run("scripts/evaluate.py", "skill=grasp_and_lift", f"skills={skills_copy}", "episodes=1", "seeds=1")
    assert out.returncode == 0, out.stderr
    assert (skills_copy / "grasp_and_lift" / "evaluation.json").read_bytes() == stored
    written = ROOT / out.stdout.split("wrote ")[-1].strip()
    try:
        assert written.parent.parent.parent == ROOT / "outputs" / "evaluate"
        text = written.read_text()
        assert "NaN" not in text and json.loads(text)["top"]["ci95"] is None  # one seed: no interval
    finally:
        shutil.rmtree(written.parent)
    saved = run("scripts/evaluate.py", "skill=grasp_and_lift", f"skills={skills_copy}", "episodes=1", "seeds=1",
                "save=true")
    assert saved.returncode == 0, saved.stderr
    assert json.loads((skills_copy / "grasp_and_lift" / "evaluation.json").read_text())["top"]["episodes"] == 1


def test_evaluate_starts_grasps_over_the_object_when_asked(tmp_path):
    out = run("scripts/evaluate.py", "skill=grasp_and_lift", "episodes=2", "seeds=1", "start=overhead",
              f"out={tmp_path / 'ev.json'}")
    assert out.returncode == 0, out.stderr
    assert json.loads((tmp_path / "ev.json").read_text())["side"]["episodes"] == 2
    place = run("scripts/evaluate.py", "skill=place", "episodes=1", "seeds=1", "start=overhead")
    assert place.returncode != 0 and "start=overhead: only grasp skills" in place.stderr, place.stderr[-500:]


def test_evaluate_draws_the_gripper_when_asked(tmp_path):
    out = run("scripts/evaluate.py", "skill=grasp_and_lift", "episodes=2", "seeds=1", "embodiment=random",
              f"out={tmp_path / 'ev.json'}")
    assert out.returncode == 0, out.stderr
    assert json.loads((tmp_path / "ev.json").read_text())["side"]["episodes"] == 2


@pytest.mark.parametrize("arg, match", [("out=/nonexistent/folder/ev.json", "out=.*does not exist"),
                                        ("episodes=0", "episodes=0 must be >= 1"),
                                        ("seeds=0", "seeds=0 must be >= 1"),
                                        ("first_seed=abc", "first_seed='abc' must be an integer"),
                                        ("embodiment=wobbly", "embodiment=wobbly: choose one of trained, random"),
                                        ("start=sideways", "start=sideways: choose one of trained, spawn, overhead")])
def test_evaluate_checks_its_options_before_any_episode(arg, match):
    out = run("scripts/evaluate.py", "skill=grasp_and_lift", arg)
    assert out.returncode != 0
    assert re.search(match, out.stderr), out.stderr[-500:]
    assert "top:" not in out.stdout and "Traceback" not in out.stderr


def test_a_packaging_killed_midway_leaves_the_old_skill(tmp_path, skills_copy):
    from vdemo.config import load_config
    from vdemo.deploy_config import compose_plan_config
    from vdemo.skills.package import package_run
    from vdemo.skills.repository import build_domain
    from vdemo.training.trainer import train

    run_dir = tmp_path / "run"
    train(load_config(["task=grasp", "preset=tiny", "logger.progress=false"]), run_dir)
    skill = skills_copy / "grasp_and_lift"
    before = {p.relative_to(skill): p.read_bytes() for p in skill.rglob("*") if p.is_file()}

    def killed(folder):
        assert (folder / "policy.pt").is_file()  # the new weights are written, the old still served
        raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        package_run([run_dir], skill, finish=killed)
    after = {p.relative_to(skill): p.read_bytes() for p in skill.rglob("*") if p.is_file()}
    assert after == before and [p.name for p in skills_copy.iterdir() if p.name.startswith(".")] == []
    # a SIGKILL leaves the hidden copy behind: the repository does not serve it
    shutil.copytree(skill, skills_copy / ".grasp_and_lift.tmp-deadbeef")
    repo = build_domain(compose_plan_config(["domain=pick_and_place"]).domain, skills_copy)[1]
    assert repo.skills["pickUp"].folder == skill
    package_run([run_dir], skill)
    assert yaml.safe_load((skill / "skill.yaml").read_text())["implementation"]["trained"]
    assert (skill / "metrics_0_run.csv").is_file()
    # weights for one grasp type keep one copy of the stages they share with the skill's own
    top = package_run([run_dir], skill, grasp_type="top")
    assert (top / "policy.pt").is_file() and not (top / "metrics_0_run.csv").exists()
