"""The training collector in worker processes: lessons reach the workers, weights follow
every update, and a config that cannot split its environments fails at start."""

import pandas as pd
import pytest
import torch

from vdemo.config import ConfigError, load_config, validate
from vdemo.envs.observations import LAYOUTS
from vdemo.training.agent import Agent
from vdemo.training.collection import collector_seed, make_collector, sync_weights
from vdemo.training.trainer import train, update_dtype

WORKERS = ["task=grasp", "stage=fixed_height", "preset=tiny", "logger.progress=false", "collector.workers=2"]


def _log_prob_gap(agent, batch) -> float:
    """Largest difference between the log-probabilities stored at collection and those of
    ``agent``'s policy now: 0 when the batch was collected with its weights."""
    td = batch.reshape(-1).select("observation", "action").clone()
    keys = [("action", "move_log_prob"), ("action", "grip_log_prob")]
    stored = [td[k].clone() for k in keys]
    with torch.no_grad():
        now = agent.actor.get_dist(td).log_prob(td)
    return max(float((s - now[k]).abs().max()) for s, k in zip(stored, keys, strict=True))


def _update(agent) -> None:
    """What an update does to the policy: new weights, new normaliser statistics."""
    with torch.no_grad():
        for p in agent.policy_params():
            p.add_(0.3 * torch.randn_like(p))
        agent.norm.update(torch.randn(100, agent.obs_size) * 3.0)


def _assert_synced_only_after_sync(collector, agent):
    """Three batches: with the first weights, after an update before the sync (the old
    policy), after the sync (the new one). Returns the first batch; shuts the collector down."""
    batches = iter(collector)
    try:
        first = next(batches)
        assert _log_prob_gap(agent, first) < 1e-4
        _update(agent)
        assert _log_prob_gap(agent, next(batches)) > 0.1  # not yet synced: the old policy
        sync_weights(collector)
        assert _log_prob_gap(agent, next(batches)) < 1e-4
        return first
    finally:
        collector.shutdown()


def test_workers_collect_with_the_weights_of_the_last_update():
    cfg = load_config(WORKERS)
    agent = Agent(LAYOUTS["grasp"].size, cfg.algo)
    collector = make_collector(cfg, agent.actor, frames_per_batch=64, total_frames=-1, seed=0)
    _assert_synced_only_after_sync(collector, agent)


def test_workers_draw_the_lessons_object_heights():
    cfg = load_config(WORKERS)
    agent = Agent(LAYOUTS["grasp"].size, cfg.algo)
    collector = make_collector(cfg, agent.actor, frames_per_batch=64, total_frames=64, seed=3,
                               object_height=[0.12, 0.13])
    try:
        batch = next(iter(collector))
    finally:
        collector.shutdown()
    assert batch.shape == (4, 16)  # 2 workers x 2 envs, concatenated along the env dimension
    corners = batch["observation"][:, 0, LAYOUTS["grasp"].slice("corners_rel_ee")].reshape(-1, 8, 3)
    heights = corners[..., 2].amax(-1) - corners[..., 2].amin(-1)  # upright at reset
    assert ((heights >= 0.12 - 1e-4) & (heights <= 0.13 + 1e-4)).all()


@pytest.mark.slow
def test_training_with_workers_moves_on_through_its_lessons(tmp_path):
    lessons = ("'stage.lessons=[{object_height:[0.03,0.04],success_threshold:0.0,min_episodes:1},"
               "{object_height:[0.12,0.13],success_threshold:0.0,min_episodes:1}]'")
    cfg = load_config([*WORKERS, lessons.strip("'"), "preset.phase_frames=512", "task.max_steps=20"])
    result = train(cfg, tmp_path)
    assert result["final"] is not None
    df = pd.read_csv(tmp_path / "metrics.csv")
    assert df["lesson"].iloc[0] == 0 and df["lesson"].iloc[-1] == 1


def test_collector_seeds_differ_by_update():
    assert collector_seed(0, 0) != collector_seed(0, 5) != collector_seed(1, 5)
    assert collector_seed(0, 5) == collector_seed(0, 5)


@pytest.mark.parametrize("override, key", [
    (["collector.num_envs=5", "collector.workers=2"], "collector.workers"),
    (["collector.workers=0"], "collector.workers"),
    (["algo.update_dtype=float16"], "algo.update_dtype"),
])
def test_bad_collection_settings_fail_naming_the_key(override, key):
    with pytest.raises(ConfigError, match=key):
        validate(load_config(["task=grasp", *override]))


@pytest.mark.parametrize("amx, avx512_bf16, expected", [
    (True, False, "bfloat16"), (False, True, "bfloat16"), (False, False, "float32")])
def test_the_default_update_dtype_is_bfloat16_only_on_cpus_that_multiply_it_natively(monkeypatch, amx, avx512_bf16,
                                                                                     expected):
    monkeypatch.setattr(torch.cpu, "_is_amx_tile_supported", lambda: amx)
    monkeypatch.setattr(torch.cpu, "_is_avx512_bf16_supported", lambda: avx512_bf16)
    assert load_config(["task=grasp"]).algo.update_dtype == "auto"
    assert update_dtype("auto") == expected
    assert update_dtype("bfloat16") == "bfloat16" and update_dtype("float32") == "float32"


RAY = ["task=grasp", "stage=fixed_height", "preset=tiny", "logger.progress=false", "collector=ray"]


def test_a_ray_address_that_does_not_answer_fails_within_its_timeout():
    import time

    from vdemo.training.collection import connect_ray

    for address in ("10.255.255.1:6379", "127.0.0.1:1"):  # no Ray there (or no route), refused
        cfg = load_config([*RAY, f"collector.ray.address={address}", "collector.ray.connect_timeout_s=6"])
        start = time.monotonic()
        with pytest.raises(ConfigError, match="collector.ray.address"):
            connect_ray(cfg.collector.ray)
        assert time.monotonic() - start < 8


@pytest.fixture(scope="module")
def local_ray():
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="warning")
    yield ray
    ray.shutdown()


def test_ray_collectors_send_their_frames_and_take_the_weights_of_the_last_update(local_ray):
    cfg = load_config(RAY)
    agent = Agent(LAYOUTS["grasp"].size, cfg.algo)
    collector = make_collector(cfg, agent.actor, frames_per_batch=64, total_frames=3 * 64, seed=0)
    first = _assert_synced_only_after_sync(collector, agent)
    assert first.shape == (4, 16)  # 2 remote collectors x 2 envs, 16 steps each: 64 frames


@pytest.mark.slow
def test_a_tiny_training_collects_on_ray(local_ray, tmp_path):
    result = train(load_config(RAY), tmp_path)
    assert result["final"] is not None
    df = pd.read_csv(tmp_path / "metrics.csv")
    per_phase = df.groupby("phase_index")["frames"]  # a phase counts its own frames
    assert per_phase.apply(lambda f: list(f) == [256 * (i + 1) for i in range(len(f))]).all(), df["frames"]
    assert df["phase_index"].nunique() == 3  # every update had a whole batch from the actors
