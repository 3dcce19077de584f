import json

import numpy as np
import pytest

from vdemo.collectors.end_states import collect_grasp_end_states
from vdemo.envs.grasp_states import (
    FIELDS,
    GraspStatesError,
    load_grasp_states,
    save_grasp_states,
)
from vdemo.envs.make import make_env


@pytest.fixture
def states(make_cfg, tmp_path):
    records, episodes = collect_grasp_end_states(make_cfg("stage=random_height"), 3)
    assert episodes >= 3
    return save_grasp_states(tmp_path / "states", records, source="test"), records


def test_round_trip(states):
    path, records = states
    td = load_grasp_states(path)
    assert td.batch_size[0] == 3
    for k in FIELDS:
        assert np.allclose(td[k].numpy(), np.array([r[k] for r in records]))


def test_place_starts_from_the_dataset(make_cfg, states):
    path, records = states
    env = make_env(make_cfg("task=place", f"task.grasp_states={path}"), seed=0)
    env.reset()
    radius, height = env.dm_physics.object_size()
    assert any(np.isclose(radius, r["object_radius"]) and np.isclose(height, r["object_height"]) for r in records)


def test_missing_dataset_says_how_to_make_one(tmp_path):
    with pytest.raises(GraspStatesError, match="make_grasp_states"):
        load_grasp_states(tmp_path / "nothing")


def test_truncated_field_is_rejected(states):
    path, _ = states
    f = path / "object_mass.memmap"
    f.write_bytes(f.read_bytes()[:5])
    with pytest.raises(GraspStatesError):
        load_grasp_states(path)


def test_wrong_count_is_rejected(states):
    path, _ = states
    info = json.loads((path / "info.json").read_text())
    info["count"] = 10
    (path / "info.json").write_text(json.dumps(info))
    with pytest.raises(GraspStatesError, match="records"):
        load_grasp_states(path)


def test_committed_dataset_loads():
    from vdemo.config import repo_path

    td = load_grasp_states(repo_path("data/grasp_states/scripted"))
    assert td.batch_size[0] >= 100
