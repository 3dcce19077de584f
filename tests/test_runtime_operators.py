"""The runtime runs every operator through the skill repository and refuses what it cannot
run (issue 15): no operator is a silent success."""

import shutil

import pytest
import yaml
from omegaconf import OmegaConf

from conftest import ROOT
from vdemo.deploy.runtime import ExecutionError, Runtime
from vdemo.deploy_config import compose_plan_config
from vdemo.skills.repository import SkillRepository, build_domain

CALLS = []


def recorded_move(runtime, loc1, loc2):
    """A user's own primitive (allow-listed): what the runtime passes it."""
    CALLS.append((runtime, loc1, loc2))
    return True, "recorded"


@pytest.fixture
def skills_copy(tmp_path):
    dest = tmp_path / "skills"
    shutil.copytree(ROOT / "skills", dest, ignore=shutil.ignore_patterns("*.csv", "*.png", "*.onnx", "grasp_states"))
    return dest


def runtime(domain, repository, policies=None):
    rt = Runtime(None, None, None, None, None, {}, (0.0, 0.0), policies or {}, repository=repository)
    rt.domain = domain
    return rt


def test_a_primitive_runs_through_its_callable(skills_copy):
    spec = yaml.safe_load((skills_copy / "move" / "skill.yaml").read_text())
    spec["implementation"]["callable"] = "test_runtime_operators:recorded_move"
    (skills_copy / "move" / "skill.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    domain_cfg = compose_plan_config(["domain=pick_and_place"]).domain
    types = OmegaConf.to_container(domain_cfg.types)
    repo = SkillRepository(skills_copy, types, allowed_callables=["test_runtime_operators:recorded_move"])
    rt = runtime(None, repo)
    CALLS.clear()
    outcome = rt.run_operator(("move", "home", "box"))
    assert outcome.success and outcome.reason == "recorded" and CALLS == [(rt, "home", "box")]


def test_an_operator_without_a_skill_or_symbolic_definition_is_an_error(skills_copy):
    domain, repo = build_domain(compose_plan_config(["domain=clear_and_place"]).domain, skills_copy)
    rt = runtime(domain, repo)
    assert rt.run_operator(("unblock_last_left", "bottle", "cyl0")).reason == "symbolic"  # the domain file's bookkeeping
    with pytest.raises(ExecutionError, match="operator teleport: no skill"):
        rt.run_operator(("teleport", "home"))
    with pytest.raises(ExecutionError, match="operator pickUp: .* has no policy loaded"):
        rt.run_operator(("pickUp", "top", "bottle"))
    with pytest.raises(ExecutionError, match="no skill in no repository"):
        runtime(domain, None).run_operator(("move", "home", "box"))


@pytest.mark.slow
def test_an_untrained_learned_skill_is_an_error(skills_copy):
    spec = yaml.safe_load((skills_copy / "place" / "skill.yaml").read_text())
    spec["implementation"]["trained"] = False
    (skills_copy / "place" / "skill.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    domain, repo = build_domain(compose_plan_config(["domain=pick_and_place"]).domain, skills_copy)
    with pytest.raises(ExecutionError, match="place: the learned skill .* is not trained"):
        runtime(domain, repo).run_operator(("place", "target", "home", "box"))
    from vdemo.deploy.episode import make_policies
    from vdemo.deploy_config import compose_deploy_config

    policies = make_policies(compose_deploy_config([f"skills={skills_copy}"]), 0, repo)
    assert "place" not in policies and "pickUp" in policies  # only a stand-in runs an untrained skill


def test_policies_come_from_the_repository_whatever_the_folder_names(skills_copy):
    from vdemo.deploy.episode import ScriptedStandIn, make_policies
    from vdemo.deploy_config import compose_deploy_config
    from vdemo.skills.policy import SkillController

    shutil.move(skills_copy / "grasp_and_lift", skills_copy / "my_grasp")
    cfg = compose_deploy_config(["task=pick_and_place", f"skills={skills_copy}"])
    policies = make_policies(cfg, 0)
    assert set(policies) == {"pickUp", "place", "push"} and all(isinstance(p, SkillController) for p in policies.values())
    cfg.policy = "scripted"
    assert all(isinstance(p, ScriptedStandIn) for p in make_policies(cfg, 0).values())


def test_the_runtime_holds_no_value_a_skill_was_trained_with():
    from vdemo.config import load_config
    from vdemo.deploy_config import compose_deploy_config
    from vdemo.training.run_folder import flat

    runtime = {k.rsplit(".", 1)[-1] for k in flat(OmegaConf.to_container(compose_deploy_config([]).runtime))}
    training = {k.rsplit(".", 1)[-1] for k in flat(OmegaConf.to_container(load_config([]), resolve=True))}
    assert runtime & training == set()


def test_a_skill_retrained_with_another_step_limit_is_deployed_with_it(skills_copy):
    from vdemo.deploy.episode import make_policies
    from vdemo.deploy_config import compose_deploy_config

    path = skills_copy / "place" / "config.yaml"
    cfg = yaml.safe_load(path.read_text())
    cfg["env"]["action"]["max_translation"] = 0.004
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    dcfg = compose_deploy_config(["task=pick_and_place", "policy=scripted", f"skills={skills_copy}"])
    policies = make_policies(dcfg, 0)
    assert policies["place"].max_t == 0.004 and policies["pickUp"].max_t == 0.005
    domain, repo = build_domain(compose_plan_config(["domain=pick_and_place"]).domain, skills_copy)
    assert runtime(domain, repo).trained("place").env.action.max_translation == 0.004


def test_a_table_is_stamped_with_the_commit_the_robot_and_the_skill_versions(skills_copy):
    from vdemo.deploy.evaluation import stamp
    from vdemo.skills.repository import weights_version

    line = stamp(skills_copy, "gen3_2f85")
    assert line.startswith("commit ") and ", robot gen3_2f85, " in line
    assert f"grasp_and_lift={weights_version(skills_copy / 'grasp_and_lift')}" in line
    before = weights_version(skills_copy / "place")
    (skills_copy / "place" / "policy.pt").write_bytes(b"retrained")
    assert weights_version(skills_copy / "place") != before and "move=" not in line  # primitives have no weights


def test_place_can_start_at_the_skills_own_zone_distance(skills_copy):
    """``place.approach=trained``: the start lies task.zone_distance from the box, on the hand's side."""
    import numpy as np

    from vdemo.deploy_config import compose_deploy_config

    class Hand:
        velocity_feedforward = False

        def site_pose(self):
            return np.array([0.5, 0.3, 0.2]), None

    _, repo = build_domain(compose_plan_config(["domain=pick_and_place"]).domain, skills_copy)
    cfg = compose_deploy_config(["runtime.place.approach=trained"]).runtime
    rt = Runtime(cfg, Hand(), None, None, None, {}, (0.5, -0.1), {}, repository=repo)
    rt.locations = {"box_approach": (0.5, -0.1)}
    pos, quat = rt.location_pose("box_approach")
    distance = rt.trained("place").task.zone_distance
    assert quat is None and np.allclose(pos, [0.5, -0.1 + distance, cfg.motion.carry_height])
    rt.cfg.place.approach = "above"
    assert np.allclose(rt.location_pose("box_approach")[0], [0.5, -0.1, cfg.motion.carry_height])
