"""A training run's folder: resume at any point, refusal of changed or foreign runs, locks,
and which runs become ``latest`` (issue 14, findings 1-4)."""

import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest
import torch

from conftest import ROOT
from vdemo import storage
from vdemo.config import ConfigError, load_config
from vdemo.training import checkpoint as ckpt
from vdemo.training.trainer import train

pytestmark = pytest.mark.slow  # subprocesses and training runs


TINY = ["task=grasp", "stage=fixed_height", "preset=tiny", "logger.progress=false"]
PHASES = ["ppo_gail_bc"] * 2 + ["ppo_gail_1"] * 2 + ["ppo_gail_2"] * 2


def test_resume_at_a_phase_boundary_finishes_every_phase(tmp_path):
    stopped = train(load_config(TINY), tmp_path, stop_after=2)  # the last update of phase 0
    assert stopped["updates"] == 2
    result = train(load_config([*TINY, "resume=true"]), tmp_path)
    df = pd.read_csv(tmp_path / "metrics.csv")
    assert result["updates"] == 6 and list(df["update"]) == [1, 2, 3, 4, 5, 6]
    assert list(df["phase"]) == PHASES and list(df["frames"]) == [256, 512] * 3
    assert sorted(p.name for p in tmp_path.glob("phase*.pt")) == [
        "phase0_ppo_gail_bc.pt", "phase1_ppo_gail_1.pt", "phase2_ppo_gail_2.pt"]
    assert ckpt.load(result["final"])["state"]["phase"] == 3 and result["registered"]


def test_resume_of_a_changed_run_names_the_keys(tmp_path):
    train(load_config(TINY), tmp_path, stop_after=1)
    with pytest.raises(ConfigError, match=r"algo\.ppo\.hidden.*preset\.phase_frames"):
        train(load_config([*TINY, "resume=true", "algo.ppo.hidden=[16,16]", "preset.phase_frames=256"]), tmp_path)
    # what is shown and kept may change
    result = train(load_config([*TINY, "resume=true", "logger.snapshot_every=3"]), tmp_path)
    assert result["updates"] == 6


def test_resume_without_a_checkpoint_says_so(tmp_path):
    with pytest.raises(ConfigError, match="nothing to resume"):
        train(load_config([*TINY, "resume=true"]), tmp_path)
    assert not (tmp_path / "metrics.csv").exists()


def test_a_folder_holding_a_run_is_refused_unless_overwrite(tmp_path):
    first = train(load_config(TINY), tmp_path)
    before = (tmp_path / "final.pt").read_bytes()
    with pytest.raises(ConfigError, match="already holds a training run"):
        train(load_config(TINY), tmp_path)
    assert (tmp_path / "final.pt").read_bytes() == before and first["registered"]
    (tmp_path / "snapshot_00099.pt").write_bytes(b"old")
    again = train(load_config([*TINY, "overwrite=true"]), tmp_path)
    assert again["updates"] == 6 and not (tmp_path / "snapshot_00099.pt").exists()


def test_a_second_training_into_a_locked_folder_is_refused(tmp_path):
    with storage.folder_lock(tmp_path, "training"):
        with pytest.raises(ConfigError, match="in use"):
            train(load_config(TINY), tmp_path)
    assert not (tmp_path / "metrics.csv").exists()


def test_a_degenerate_run_is_not_registered(tmp_path, monkeypatch):
    registry = tmp_path / "registry"
    monkeypatch.setenv("VDEMO_REGISTRY", str(registry))
    from vdemo.training import trainer

    make = trainer.make_losses

    def nan_losses(*args):
        losses = make(*args)
        forward = losses.ppo.forward

        def poisoned(td):
            out = forward(td)
            out["loss_objective"] = out["loss_objective"] + float("nan") * out["loss_objective"].detach()
            return out
        losses.ppo.forward = poisoned
        return losses
    monkeypatch.setattr(trainer, "make_losses", nan_losses)
    result = train(load_config(TINY), tmp_path / "run")
    assert not result["registered"] and "non-finite loss_objective" in result["problem"]
    assert (tmp_path / "run" / "final.pt").is_file() and not (registry / "grasp" / "fixed_height").exists()


def _train_process(run_dir, *extra):
    return subprocess.Popen([sys.executable, "scripts/train.py", *TINY, "seed=3", f"hydra.run.dir={run_dir}", *extra],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _kill_after_rows(run_dir, rows: int, timeout: float = 120.0) -> None:
    """SIGKILL the run as soon as its checkpoint holds ``rows`` updates: the process is then
    collecting the next update's batch."""
    proc = _train_process(run_dir, *(["resume=true"] if (run_dir / "checkpoint.pt").exists() else []))
    path, t0, seen = run_dir / "checkpoint.pt", time.monotonic(), None
    while time.monotonic() - t0 < timeout and proc.poll() is None:
        stamp = path.stat().st_mtime_ns if path.is_file() else None
        if stamp != seen and stamp is not None:
            seen = stamp
            if ckpt.load(path)["state"]["update"] >= rows:
                break
        time.sleep(0.005)
    assert proc.poll() is None, proc.communicate()[1][-2000:]
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()


def test_a_run_killed_three_times_finishes_as_an_uninterrupted_one(tmp_path):
    whole = _train_process(tmp_path / "whole")
    assert whole.wait(timeout=300) == 0, whole.communicate()[1][-2000:]
    run = tmp_path / "killed"
    _kill_after_rows(run, 1)  # inside phase 0
    _kill_after_rows(run, 2)  # inside phase 1's first batch
    assert ckpt.load(run / "checkpoint.pt")["state"]["update"] == 2
    _kill_after_rows(run, 5)  # inside phase 2
    last = _train_process(run, "resume=true")
    out, err = last.communicate(timeout=300)
    assert last.returncode == 0, err[-2000:]
    assert "done: 6 updates" in out
    a, b = pd.read_csv(tmp_path / "whole" / "metrics.csv"), pd.read_csv(run / "metrics.csv")
    for col in ("update", "phase", "phase_index", "frames"):
        assert list(a[col]) == list(b[col])
    assert list(b["phase"]) == PHASES and b["wall_time"].is_monotonic_increasing
    done = ckpt.load(run / "final.pt")["state"]
    assert done == ckpt.load(tmp_path / "whole" / "final.pt")["state"]
    assert torch.isfinite(ckpt.load(run / "final.pt")["agent"]["norm"]["mean"]).all()
