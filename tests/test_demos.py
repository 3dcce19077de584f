import json

import numpy as np
import pytest
import torch

from vdemo.collectors.demos import DatasetError, DemoDataset, demo_buffer
from vdemo.collectors.recorder import record
from vdemo.collectors.replay import replay_episode
from vdemo.collectors.teleop import ControllerState, Operator
from vdemo.envs.grasp_states import load_grasp_states
from vdemo.envs.observations import GRASP_LAYOUT, PLACE_LAYOUT


@pytest.fixture(scope="module")
def grasp_demos(tmp_path_factory):
    from vdemo.config import load_config

    out = tmp_path_factory.mktemp("demos") / "grasp"
    cfg = load_config(["task=grasp", "stage=random_height", "demos.n=4", f"demos.out={out}"])
    stats = record(cfg)
    return out, stats


def test_record_writes_top_and_side_episodes(grasp_demos):
    out, stats = grasp_demos
    assert stats.successes == {"top": 2, "side": 2} and stats.rate("top") == 1.0
    ds = DemoDataset(out, GRASP_LAYOUT)
    assert len(ds) == 4 and [ds.meta(i)["grasp_type"] for i in range(4)] == ["top", "top", "side", "side"]
    ep = ds.episode(0)
    meta = ds.meta(0)
    assert ep["observation"].shape == (meta["steps"], 53) and ep["action", "move"].shape == (meta["steps"], 7)
    assert ep["next", "success"][-1].item() and meta["env_config"]["task"]["name"] == "grasp"
    # end states of the successful grasps, in the place task's format
    assert load_grasp_states(out / "grasp_states").batch_size[0] == 4


def test_layout_mismatch_is_a_clear_error(grasp_demos):
    out, _ = grasp_demos
    with pytest.raises(DatasetError, match="does not match"):
        DemoDataset(out, PLACE_LAYOUT)


def test_velocity_mismatch_is_a_clear_error(grasp_demos):
    out, _ = grasp_demos
    assert DemoDataset(out, GRASP_LAYOUT, velocity="instantaneous").velocity == "instantaneous"
    with pytest.raises(DatasetError, match="instantaneous velocities, the env observes decision_mean"):
        DemoDataset(out, GRASP_LAYOUT, velocity="decision_mean")


def test_decision_mean_demos_record_their_velocity(tmp_path):
    from vdemo.config import load_config

    out = tmp_path / "grasp_dm"
    record(load_config(["task=grasp", "stage=random_height", "demos.n=1", "demos.top_fraction=0",
                        "env.velocity=decision_mean", f"demos.out={out}"]))
    ds = DemoDataset(out, GRASP_LAYOUT, velocity="decision_mean")
    obs = ds.episode(0)["next", "observation"].numpy()
    ee, lin = obs[:, GRASP_LAYOUT.slice("ee_pos")], obs[:, GRASP_LAYOUT.slice("gripper_linvel")]
    assert np.allclose(lin[1:], (ee[1:] - ee[:-1]) / 0.05, atol=1e-4)


def test_corrupt_episode_is_a_clear_error(grasp_demos, tmp_path):
    import shutil

    out, _ = grasp_demos
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    ds = DemoDataset(copy, GRASP_LAYOUT)
    target = ds.episodes[1] / "observation.memmap"
    data = bytearray(target.read_bytes())
    data[10] ^= 0xFF
    target.write_bytes(bytes(data))
    with pytest.raises(DatasetError, match="observation.*corrupt"):
        ds.episode(1)
    (copy / "info.json").write_text("{not json")
    with pytest.raises(DatasetError, match="corrupt"):
        DemoDataset(copy)


def test_half_written_episode_is_ignored(grasp_demos, tmp_path):
    import shutil

    out, _ = grasp_demos
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    (copy / "episodes" / ".tmp-deadbeef").mkdir()  # what a killed writer leaves
    assert len(DemoDataset(copy, GRASP_LAYOUT)) == 4


def test_recording_into_an_existing_dataset_needs_append(grasp_demos):
    from vdemo.config import load_config

    out, _ = grasp_demos
    cfg = load_config(["task=grasp", "demos.n=1", f"demos.out={out}"])
    with pytest.raises(DatasetError, match="append"):
        record(cfg)


def test_replay_reproduces_the_recorded_outcome(grasp_demos):
    out, _ = grasp_demos
    ds = DemoDataset(out, GRASP_LAYOUT)
    for i in (0, 3):
        result = replay_episode(ds, i)
        assert result["reproduced"] and result["replayed_success"]
        assert result["start_error"] == 0.0 and result["final_error"] < 1e-5


def test_one_buffer_serves_gail_and_bc(grasp_demos):
    out, _ = grasp_demos
    ds = DemoDataset(out, GRASP_LAYOUT)
    buffer = demo_buffer(ds, batch_size=32)
    batch = buffer.sample()
    assert batch["observation"].shape == (32, 53) and batch["action", "move"].shape == (32, 7)
    assert len(buffer) == sum(ds.meta(i)["steps"] for i in range(len(ds)))


class Idle(Operator):
    def reset(self, observation, target_pose):
        self.ctrl = ControllerState(np.asarray(target_pose[:3], float), np.asarray(target_pose[3:7], float), False)

    def __call__(self, observation, target_pose):
        return self.ctrl


def test_failed_episodes_are_counted_and_kept_out(tmp_path):
    from vdemo.config import load_config

    cfg = load_config(["task=grasp", "task.max_steps=5", "demos.n=2", "demos.max_attempts=2",
                       f"demos.out={tmp_path / 'd'}"])
    stats = record(cfg, operator_factory=lambda *a: Idle())
    assert stats.attempts == {"top": 2, "side": 2} and sum(stats.successes.values()) == 0
    assert stats.failures == {"timeout": 4}
    assert not (tmp_path / "d").exists()  # no episode: no dataset folder left behind


def test_committed_demo_datasets_match_the_envs():
    from vdemo.config import repo_path

    grasp = DemoDataset(repo_path("data/demos/grasp_scripted"), GRASP_LAYOUT)
    place = DemoDataset(repo_path("data/demos/place_scripted"), PLACE_LAYOUT)
    assert len(grasp) == 50 and len(place) == 50
    assert sum(grasp.meta(i)["grasp_type"] == "top" for i in range(50)) == 25
    info = json.loads((repo_path("data/demos/grasp_scripted") / "info.json").read_text())
    assert info["task"] == "grasp"
    assert torch.isfinite(grasp.episode(0)["observation"]).all()


@pytest.mark.slow
def test_append_after_a_kill_continues_the_seeds_and_keeps_every_grasp_state(tmp_path):
    from vdemo.config import load_config

    out = tmp_path / "grasp"
    overrides = ["task=grasp", "stage=random_height", "demos.n=4", f"demos.out={out}"]

    def kill_after_two(stats):
        if sum(stats.successes.values()) == 2:
            raise KeyboardInterrupt  # what a kill does between two episodes

    with pytest.raises(KeyboardInterrupt):
        record(load_config(overrides), progress=kill_after_two)
    assert len(DemoDataset(out, GRASP_LAYOUT)) == 2
    assert load_grasp_states(out / "grasp_states").batch_size[0] == 2  # written per episode
    stats = record(load_config([*overrides, "demos.append=true"]))
    assert stats.existing == {"top": 2, "side": 0} and stats.successes == {"side": 2}  # topped up to n
    ds = DemoDataset(out, GRASP_LAYOUT)
    seeds = [ds.meta(i)["seed"] for i in range(len(ds))]
    assert len(ds) == 4 and len(set(seeds)) == 4 and seeds == sorted(seeds)
    assert [ds.meta(i)["grasp_type"] for i in range(4)] == ["top", "top", "side", "side"]
    states = load_grasp_states(out / "grasp_states")
    assert states.batch_size[0] == 4
    assert torch.allclose(states["object_height"], torch.tensor([ds.meta(i)["grasp_state"]["object_height"]
                                                                 for i in range(4)], dtype=torch.float64))
    # nothing left to record: the dataset is full
    again = record(load_config([*overrides, "demos.append=true"]))
    assert again.attempts == {} and len(DemoDataset(out, GRASP_LAYOUT)) == 4


def test_a_second_recorder_into_the_same_dataset_is_refused(grasp_demos):
    from vdemo import storage
    from vdemo.config import load_config

    out, _ = grasp_demos
    with storage.folder_lock(out, "recorder"):
        with pytest.raises(storage.StorageError, match="another recorder"):
            record(load_config(["task=grasp", "demos.n=1", f"demos.out={out}", "demos.append=true"]))
    assert len(DemoDataset(out, GRASP_LAYOUT)) == 4


def test_a_tampered_grasp_state_is_refused(grasp_demos):
    from vdemo.collectors.demos import grasp_state_record

    out, _ = grasp_demos
    meta = json.loads((out / "episodes" / "000000" / "episode.json").read_text())
    assert grasp_state_record(meta, out) is not None
    meta["grasp_state"]["object_mass"] = 9.0
    with pytest.raises(DatasetError, match="checksum"):
        grasp_state_record(meta, out)
