"""Loaded files run no code and stay where they belong (issue 14, findings 8-12). Each crafted
file carries a payload that would create a marker file; every test checks it did not run."""

import json
import os
import shutil
import subprocess
import sys

import pytest
import torch
import yaml
from tensordict import NonTensorData, TensorDict

from conftest import ROOT
from vdemo import storage
from vdemo.config import ConfigError


class Payload:
    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def add_pickled_field(folder, marker):
    """What a crafted dataset holds: an extra non-tensor field that unpickles to a payload."""
    scratch = folder.parent / f".{folder.name}-scratch"
    td = TensorDict({}, [])
    td["extra"] = NonTensorData(Payload(marker))
    td.memmap(scratch)
    shutil.copytree(scratch / "extra", folder / "extra")
    meta = json.loads((folder / "meta.json").read_text())
    meta["extra"] = {"type": "NonTensorData"}
    (folder / "meta.json").write_text(json.dumps(meta))
    shutil.rmtree(scratch)


@pytest.mark.slow
def test_a_crafted_checkpoint_is_refused_everywhere_it_is_read(tmp_path):
    from vdemo.training import checkpoint as ckpt

    marker = tmp_path / "ran"
    bad = tmp_path / "final.pt"
    torch.save({"agent": Payload(marker), "config": {}, "state": {}}, bad)
    with pytest.raises(ConfigError, match="refused, since loading it could run code"):
        ckpt.load(bad)
    for args in (["scripts/evaluate.py", f"checkpoint={bad}", "episodes=1", "seeds=1"],
                 ["scripts/select_checkpoint.py", str(tmp_path), "episodes=1"],
                 ["scripts/make_grasp_states.py", "n=1", f"policy={bad}", f"out={tmp_path / 's'}"]):
        out = subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True, timeout=120)
        assert out.returncode != 0 and "could run code" in out.stderr, (args, out.stderr[-800:])
    assert not marker.exists()
    assert "weights_only=False" not in out.stderr  # no unsafe advice to the user


def test_a_crafted_resume_checkpoint_is_refused(tmp_path):
    from vdemo.config import load_config
    from vdemo.training.trainer import train

    marker = tmp_path / "ran"
    torch.save({"agent": Payload(marker), "config": {}, "state": {}}, tmp_path / "checkpoint.pt")
    with pytest.raises(ConfigError, match="could run code"):
        train(load_config(["task=grasp", "preset=tiny", "logger.progress=false", "resume=true"]), tmp_path)
    with pytest.raises(ConfigError, match="could run code"):
        train(load_config(["task=grasp", "preset=tiny", "logger.progress=false",
                           f"init_from={tmp_path / 'checkpoint.pt'}"]), tmp_path / "b")
    assert not marker.exists()


def test_a_pickled_field_in_a_demo_episode_is_refused(tmp_path):
    from vdemo.collectors.demos import STEP_KEYS, DatasetError, DemoDataset, DemoWriter
    from vdemo.envs.observations import GRASP_LAYOUT

    n = 3
    steps = TensorDict({}, [n])
    for k in STEP_KEYS:
        width = {"observation": GRASP_LAYOUT.size, ("next", "observation"): GRASP_LAYOUT.size,
                 ("action", "move"): 7}.get(k, 1)
        steps[k] = torch.zeros(n, width, dtype=torch.bool if k[-1] in ("done", "terminated", "truncated", "success") else torch.float32)
    writer = DemoWriter(tmp_path / "d", "grasp", GRASP_LAYOUT)
    folder = writer.write(steps, {"seed": 1}, {})
    data = DemoDataset(tmp_path / "d", GRASP_LAYOUT)
    assert data.episode(0).batch_size == (n,)  # readable before
    marker = tmp_path / "ran"
    add_pickled_field(folder, marker)
    with pytest.raises(DatasetError, match="unknown field 'extra'"):
        DemoDataset(tmp_path / "d", GRASP_LAYOUT).episode(0)
    assert not marker.exists()


def test_a_pickled_field_in_a_grasp_state_set_is_refused(tmp_path):
    from vdemo.envs.grasp_states import GraspStatesError, load_grasp_states

    path = tmp_path / "states"
    shutil.copytree(ROOT / "skills" / "place" / "grasp_states", path)
    assert load_grasp_states(path).batch_size[0] > 0
    marker = tmp_path / "ran"
    add_pickled_field(path, marker)
    with pytest.raises(GraspStatesError, match="unknown field 'extra'"):
        load_grasp_states(path)
    assert not marker.exists()


@pytest.fixture
def skills_copy(tmp_path):
    dest = tmp_path / "skills"
    shutil.copytree(ROOT / "skills", dest, ignore=shutil.ignore_patterns("*.csv", "*.png", "*.onnx", "grasp_states"))
    return dest


def edit(folder, fn):
    spec = yaml.safe_load((folder / "skill.yaml").read_text())
    fn(spec["implementation"])
    (folder / "skill.yaml").write_text(yaml.safe_dump(spec))


def repository(root):
    from vdemo.deploy_config import compose_plan_config
    from vdemo.skills.repository import build_domain

    return build_domain(compose_plan_config(["domain=pick_and_place"]).domain, root)[1]


def test_a_callable_outside_the_project_primitives_is_refused_without_import(skills_copy, tmp_path, monkeypatch):
    from vdemo.planning.domain import DomainError

    marker = tmp_path / "ran"
    (skills_copy / "move" / "payload.py").write_text(f"import pathlib\npathlib.Path({str(marker)!r}).touch()\ndef go(*a): pass\n")
    monkeypatch.syspath_prepend(str(skills_copy.parent))
    for target in ("os:system", "skills.move.payload:go"):
        edit(skills_copy / "move", lambda impl: impl.update(callable=target))
        with pytest.raises(DomainError, match="implementation.callable.*not a project primitive"):
            repository(skills_copy)
    assert not marker.exists() and "skills.move.payload" not in sys.modules
    # an explicit allow-list admits a user's own primitive, imported only when called
    from vdemo.deploy_config import compose_plan_config
    from vdemo.skills.repository import SkillRepository

    types = compose_plan_config(["domain=pick_and_place"]).domain.types
    from omegaconf import OmegaConf

    repo = SkillRepository(skills_copy, OmegaConf.to_container(types), allowed_callables=["skills.move.payload:go"])
    assert not marker.exists()
    repo.skills["move"].resolve_callable()
    assert marker.exists()


@pytest.mark.parametrize("field, value", [("config", "../../../../etc/hostname"), ("policy", "/etc/passwd")])
def test_an_artifact_path_leaving_the_skill_folder_is_refused(skills_copy, field, value):
    from vdemo.planning.domain import DomainError
    from vdemo.skills.policy import load_skill_policy

    edit(skills_copy / "place", lambda impl: impl["artifacts"].update({field: value}))
    with pytest.raises(DomainError, match=f"implementation.artifacts.{field}"):
        repository(skills_copy)
    with pytest.raises(DomainError, match=f"implementation.artifacts.{field}"):
        load_skill_policy(skills_copy / "place")


def test_a_grasp_type_folder_leaving_the_skill_is_refused(skills_copy):
    from vdemo.planning.domain import DomainError
    from vdemo.skills.policy import load_skill_policy

    edit(skills_copy / "grasp_and_lift", lambda impl: impl.update(by_grasp_type={"top": "../place"}))
    with pytest.raises(DomainError, match="by_grasp_type.top"):
        load_skill_policy(skills_copy / "grasp_and_lift")


@pytest.mark.parametrize("name", ["policy.pt", "normalizer.pt"])
def test_a_corrupt_weights_file_names_the_file_and_the_skill(skills_copy, name):
    from vdemo.skills.policy import load_skill_policy

    path = skills_copy / "place" / name
    path.write_bytes(path.read_bytes()[:200])
    with pytest.raises(storage.StorageError, match=f"skill place: .*{name} cannot be read") as err:
        load_skill_policy(skills_copy / "place")
    assert "weights_only" not in str(err.value)
