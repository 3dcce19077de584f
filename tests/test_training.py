from pathlib import Path

import pandas as pd
import pytest
import torch

from vdemo.config import ConfigError, load_config
from vdemo.training import checkpoint as ckpt
from vdemo.training.trainer import train

TINY = ["preset=tiny", "logger.progress=false"]
START = Path(load_config(["stage=embodiment"]).stage.init_from)  # the packaged skill stage=embodiment tunes


@pytest.mark.slow
def test_phases_carry_weights_normaliser_and_optimiser(tmp_path):
    cfg = load_config(["task=grasp", "stage=fixed_height", *TINY])
    result = train(cfg, tmp_path)
    assert result["updates"] == 6  # 3 phases x 2 updates
    p0 = ckpt.load(tmp_path / "phase0_ppo_gail_bc.pt")["agent"]
    p1 = ckpt.load(tmp_path / "phase1_ppo_gail_1.pt")["agent"]
    assert p1["norm"]["count"] > p0["norm"]["count"] > 0  # statistics carried and extended
    step = lambda a: max(s["step"].item() for s in a["optim"]["state"].values())
    assert step(p1) == 2 * step(p0)  # the same Adam continues across phases (same steps per phase)
    df = pd.read_csv(tmp_path / "metrics.csv")
    assert list(df["phase"]) == ["ppo_gail_bc"] * 2 + ["ppo_gail_1"] * 2 + ["ppo_gail_2"] * 2
    assert df["bc_weight"].iloc[0] > 0 and (df["bc_weight"].iloc[2:] == 0).all()
    assert {"loss_objective", "loss_critic", "gail_loss", "bc_loss", "lr", "collect_fps", "update_fps",
            "success_rate", "episode_reward", "gail_reward"} <= set(df.columns)
    assert df["lr"].iloc[2] == pytest.approx(5e-5)


@pytest.mark.slow
def test_resume_continues_from_the_saved_update(tmp_path):
    cfg = load_config(["task=grasp", "stage=fixed_height", *TINY])
    stopped = train(cfg, tmp_path, stop_after=3)
    assert stopped["updates"] == 3 and stopped["final"] is None
    resumed = load_config(["task=grasp", "stage=fixed_height", *TINY, "resume=true"])
    result = train(resumed, tmp_path)
    df = pd.read_csv(tmp_path / "metrics.csv")
    assert result["updates"] == 6 and list(df["update"]) == [1, 2, 3, 4, 5, 6]
    assert df["wall_time"].is_monotonic_increasing  # the clock goes on from the checkpoint


@pytest.mark.slow
def test_random_height_starts_from_fixed_height(tmp_path, monkeypatch):
    monkeypatch.setenv("VDEMO_REGISTRY", str(tmp_path / "registry"))
    with pytest.raises(ConfigError, match="no finished grasp/fixed_height run"):
        train(load_config(["task=grasp", "stage=random_height", *TINY]), tmp_path / "b")
    first = train(load_config(["task=grasp", "stage=fixed_height", *TINY]), tmp_path / "a")
    second = train(load_config(["task=grasp", "stage=random_height", *TINY]), tmp_path / "b")
    a = ckpt.load(first["final"])["agent"]["norm"]["count"]
    b = ckpt.load(second["final"])["agent"]["norm"]["count"]
    assert b > a  # started from the fixed_height normaliser


def test_missing_init_checkpoint_is_an_error(tmp_path):
    cfg = load_config(["task=grasp", "stage=fixed_height", *TINY, f"init_from={tmp_path}/nothing.pt"])
    with pytest.raises(ConfigError, match="not found"):
        train(cfg, tmp_path)


def test_lesson_switches_on_success(tmp_path):
    from vdemo.training.collection import make_train_env

    cfg = load_config(["task=grasp", *TINY])
    env = make_train_env(cfg, 2, object_height=[0.05, 0.06])
    env.reset()
    heights = [e.physics.object_size()[1] for e in env.base_env.dm_envs]
    assert all(0.05 <= h <= 0.06 for h in heights)
    env.close()


@pytest.mark.slow
def test_policy_grasp_states_feed_place(tmp_path):
    from vdemo.training.place_starts import collect_policy_grasp_states
    from vdemo.training.policy import load_policy

    result = train(load_config(["task=grasp", *TINY]), tmp_path)
    policy, cfg = load_policy(result["final"])
    records, episodes = collect_policy_grasp_states(policy, load_config(["task=grasp", "task.max_steps=20"]), 1,
                                                    max_episodes=2)
    assert episodes == 2 and records == []  # an untrained policy does not grasp; nothing is faked
    assert torch.isfinite(ckpt.load(result["final"])["agent"]["norm"]["mean"]).all()


@pytest.mark.slow
def test_snapshots_are_kept_every_n_updates(tmp_path):
    cfg = load_config(["task=grasp", "stage=fixed_height", *TINY, "logger.snapshot_every=2"])
    train(cfg, tmp_path)
    snaps = sorted(p.name for p in tmp_path.glob("snapshot_*.pt"))
    assert snaps == ["snapshot_00002.pt", "snapshot_00004.pt", "snapshot_00006.pt"]
    assert ckpt.load(tmp_path / snaps[0])["state"]["update"] == 2


def test_selection_uses_its_own_seeds(monkeypatch):
    from vdemo.training import evaluate as ev

    seen = []
    monkeypatch.setattr(ev, "run_episodes", lambda policy, cfg, episodes, seed, states=None: seen.append(seed) or [True])
    cfg = load_config(["task=grasp"])
    ev.evaluate(None, ev.evaluation_config(cfg, grasp_types=("top",)), 1, 2, first_seed=100)
    assert seen == [100, 101]


@pytest.mark.parametrize("routes, error, match", [({"diagonal": "top"}, ValueError, "by_grasp_type"),
                                                   ({"top": "top"}, FileNotFoundError, "no policy.pt")])
def test_a_bad_grasp_type_route_is_a_clear_error(tmp_path, routes, error, match):
    import shutil

    import yaml

    from conftest import ROOT
    from vdemo.skills.policy import load_skill_policy

    skill = tmp_path / "grasp_and_lift"
    shutil.copytree(ROOT / "skills" / "grasp_and_lift", skill, ignore=shutil.ignore_patterns("top", "*.csv", "*.png", "*.onnx"))
    spec = yaml.safe_load((skill / "skill.yaml").read_text())
    spec["implementation"]["by_grasp_type"] = routes
    (skill / "skill.yaml").write_text(yaml.safe_dump(spec))
    with pytest.raises(error, match=match):
        load_skill_policy(skill)


@pytest.mark.slow
def test_place_starts_from_a_packaged_grasp_skill(tmp_path):
    from vdemo.training.place_starts import grasp_states_for_place

    cfg = load_config(["task=place", "task.grasp_policy=skills/grasp_and_lift"])
    states = grasp_states_for_place(cfg, tmp_path, n=2)
    assert states.shape == (2,)
    assert "skills/grasp_and_lift" in (tmp_path / "grasp_states" / "info.json").read_text()


@pytest.mark.slow
def test_fine_tune_starts_from_a_packaged_skill_and_warms_the_critic_alone(tmp_path):
    from conftest import ROOT

    cfg = load_config(["task=grasp", "stage=embodiment", "env=embodiment", *TINY, "algo.ppo.hidden=[512,512,512]"])
    train(cfg, tmp_path)
    skill = torch.load(ROOT / START / "policy.pt", weights_only=True)["policy"]
    warm = ckpt.load(tmp_path / "phase0_critic_warmup.pt")["agent"]
    tuned = ckpt.load(tmp_path / "phase1_ppo_bc_embodiment.pt")["agent"]
    body = [k for k in skill if not k.startswith("norm.")]
    assert all(torch.equal(warm["policy"][k], skill[k]) for k in body)  # the actor did not learn in the warm-up
    assert warm["optim"]["state"]  # the critic did
    assert not all(torch.equal(tuned["policy"][k], skill[k]) for k in body)
    df = pd.read_csv(tmp_path / "metrics.csv")
    assert (df[df["phase"] == "critic_warmup"]["bc_weight"] == 0).all()

    # packaged, the fine-tune continues the skill's history; files of the old weights go
    import json
    import shutil

    from vdemo.skills.package import package_run

    skill = tmp_path / "skill"
    shutil.copytree(ROOT / START, skill, ignore=shutil.ignore_patterns("top"))
    (skill / "skill.yaml").write_text((skill / "skill.yaml").read_text().replace("by_grasp_type:\n    top: top\n", ""))
    before = json.loads((skill / "metrics.json").read_text())
    last = max(int(p.name.split("_")[1]) for p in (ROOT / START).glob("metrics_*.csv"))
    stale = skill / f"metrics_{last + 2}_an_earlier_fine_tune.csv"  # bug: kept beside the new lineage
    stale.write_text("update\n")
    package_run([tmp_path], skill)
    assert not stale.exists()
    after = json.loads((skill / "metrics.json").read_text())
    assert after["fine_tuned_from"] == START.name
    assert after["phases"][: len(before["phases"])] == before["phases"]
    assert after["total_frames"] == before["total_frames"] + 1024
    assert (skill / f"metrics_{last + 1}_{tmp_path.name}.csv").is_file()
    assert not (skill / "policy.onnx").exists() and not (skill / "evaluation.json").exists()
    # packaged into a new folder, it holds the curves of the stages it inherits (bug: it had none)
    fresh = tmp_path / "fresh"
    fresh.mkdir()
    shutil.copy2(skill / "skill.yaml", fresh / "skill.yaml")
    package_run([tmp_path], fresh)
    assert sorted(p.name for p in fresh.glob("metrics_*.csv")) == sorted(p.name for p in skill.glob("metrics_*.csv"))


def test_init_from_a_folder_without_weights_names_what_is_missing(tmp_path):
    (tmp_path / "policy.pt").write_bytes(b"")
    cfg = load_config(["task=grasp", "stage=fixed_height", *TINY, f"init_from={tmp_path}"])
    with pytest.raises(ConfigError, match="normalizer.pt missing"):
        train(cfg, tmp_path / "run")


def test_init_from_a_skill_of_other_sizes_is_refused(tmp_path):
    cfg = load_config(["task=grasp", "stage=embodiment", *TINY])
    with pytest.raises(ConfigError, match=r"algo.ppo.hidden=\[32, 32\]"):
        train(cfg, tmp_path)


@pytest.mark.slow
def test_a_phase_that_is_not_whole_batches_ends_with_a_whole_batch_quietly(tmp_path):
    import warnings

    with pytest.raises(ConfigError, match="preset.max_phase_frames=512"):
        load_config(["task=grasp", *TINY, "preset.phase_frames=600"])
    cfg = load_config(["task=grasp", "stage=fixed_height", *TINY, "preset.phase_frames=600", "preset.max_phase_frames=null"])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        train(cfg, tmp_path, stop_after=3)
    assert not [w for w in caught if "divisible" in str(w.message)]
    df = pd.read_csv(tmp_path / "metrics.csv")
    assert list(df["frames"]) == [256, 512, 768]  # 600 frames: three 256-frame batches, as TorchRL collects them


def test_grasp_types_that_observe_different_velocities_are_refused(tmp_path):
    import shutil

    import yaml

    from conftest import ROOT
    from vdemo.skills.policy import load_skill_policy

    skill = tmp_path / "grasp_and_lift"
    shutil.copytree(ROOT / "skills" / "grasp_and_lift", skill, ignore=shutil.ignore_patterns("*.csv", "*.png", "*.onnx"))
    top_config = skill / "top" / "config.yaml"
    cfg = yaml.safe_load(top_config.read_text())
    other = {"decision_mean": "instantaneous", "instantaneous": "decision_mean"}[cfg["env"].get("velocity", "instantaneous")]
    cfg["env"]["velocity"] = other
    top_config.write_text(yaml.safe_dump(cfg))
    with pytest.raises(ValueError, match=f"top weights were trained with env.velocity={other}"):
        load_skill_policy(skill)


def test_an_interrupt_inside_a_tensordict_block_leaves_training_as_itself(tmp_path, monkeypatch):
    """A preemption's SystemExit (submitit's requeue) or a Ctrl-C that lands inside a
    tensordict ``with`` block (the PPO loss's ``to_module``) once became a RuntimeError, so
    the job ended as failed instead of being requeued."""
    from vdemo.training import trainer

    def interrupted_update(agent, losses, demos, n_demo, cfg, phase, batch, progress):
        with batch.unlock_():
            raise SystemExit(173)

    monkeypatch.setattr(trainer, "update", interrupted_update)
    cfg = load_config(["task=grasp", "stage=fixed_height", *TINY])
    with pytest.raises(SystemExit) as exit_:
        train(cfg, tmp_path / "run")
    assert exit_.value.code == 173


@pytest.mark.parametrize("interrupt", [KeyboardInterrupt, SystemExit])
def test_interrupts_propagate_passes_other_errors_unchanged(interrupt):
    from tensordict import TensorDict

    from vdemo.training.interrupts import interrupts_propagate

    td = TensorDict({"a": torch.zeros(1)}, [])
    with pytest.raises(interrupt), interrupts_propagate(), td.unlock_():
        raise interrupt()
    with pytest.raises(RuntimeError, match="not this"), interrupts_propagate(), td.unlock_():
        raise RuntimeError("not this")
