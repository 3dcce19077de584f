"""A training run's folder: who may write into it, what a resume may change, and when a
finished run may become ``latest``.

A folder holds one run. A new run refuses a folder that already holds one unless
``overwrite=true`` (which deletes that run's files first); ``resume=true`` continues the run
only under the config it was started with; a lock is held while the run writes, so a
second training into the same folder is refused at once instead of mixing two runs' files.
A submitit job that was preempted and requeued runs again with its first command line, so
``requeued`` turns that command into a resume (or, before the first checkpoint, a restart).
"""

from __future__ import annotations

import math
import os
import shutil
from contextlib import ExitStack, contextmanager
from pathlib import Path

from omegaconf import OmegaConf

from vdemo import storage
from vdemo.config import ConfigError, VdemoConfig
from vdemo.training import checkpoint as ckpt

CHECKPOINT, FINAL, METRICS = "checkpoint.pt", "final.pt", "metrics.csv"
SNAPSHOT = "snapshot_"  # + the update number: weights kept along a phase, to select from
RUN_FILES = (CHECKPOINT, FINAL, METRICS, "phase*.pt", f"{SNAPSHOT}*.pt", "grasp_states", "selection.csv",
             "evaluation.json")
# keys a resume may change: they decide what is shown and kept, not what is learned
RESUME_MAY_CHANGE = ("resume", "overwrite", "logger.")
LOSSES = ("loss_objective", "loss_critic", "loss_entropy")


def holds_run(run_dir: Path) -> bool:
    return any((run_dir / name).exists() for name in (CHECKPOINT, FINAL, METRICS))


def in_submitit_job() -> bool:
    return bool(os.environ.get("SUBMITIT_EXECUTOR"))


def requeued(cfg, run_dir: Path, state_file: Path | None = None) -> bool:
    """In a submitit job whose folder already holds its run (a requeue after a preemption or
    a timeout), set ``resume`` (or ``overwrite`` when no checkpoint was written yet) and say
    so; ``state_file`` is what a recipe keeps instead of a checkpoint."""
    if not in_submitit_job() or cfg.resume or cfg.overwrite:
        return False
    run_dir = Path(run_dir)
    if (state_file or run_dir / CHECKPOINT).is_file():
        cfg.resume = True
        print(f"requeued job: resuming from {state_file or run_dir / CHECKPOINT}")
        return True
    if state_file is None and holds_run(run_dir):
        cfg.overwrite = True
        print(f"requeued job: {run_dir} has no {CHECKPOINT} yet, starting it again")
        return True
    return False


@contextmanager
def claim(cfg, run_dir: Path):
    """Lock ``run_dir`` for this run and check it may be written; yields the checkpoint to
    resume from (``None`` for a fresh run)."""
    run_dir = Path(run_dir)
    with ExitStack() as stack:
        try:
            stack.enter_context(storage.folder_lock(run_dir, "training"))
        except storage.StorageError as err:
            raise ConfigError(str(err)) from None
        saved = None
        if cfg.resume:
            if not (run_dir / CHECKPOINT).is_file():
                raise ConfigError(f"resume=true: {run_dir} has no {CHECKPOINT}, so there is nothing to resume; "
                                  "start the run without resume=true")
            saved = ckpt.load(run_dir / CHECKPOINT)
            check_same_run(saved["config"], cfg, run_dir, written_in=saved.get("run_dir"))
        elif holds_run(run_dir):
            if not cfg.get("overwrite", False):
                raise ConfigError(f"{run_dir} already holds a training run; pass resume=true to continue it, "
                                  "overwrite=true to replace it, or choose another hydra.run.dir")
            remove_run(run_dir)
        yield saved


def remove_run(run_dir: Path) -> None:
    for pattern in RUN_FILES:
        for path in run_dir.glob(pattern):
            shutil.rmtree(path) if path.is_dir() else path.unlink()


def flat(tree, prefix: str = "") -> dict:
    if isinstance(tree, dict):
        out = {}
        for k, v in tree.items():
            out.update(flat(v, f"{prefix}{k}."))
        return out if tree else {prefix[:-1]: {}}
    return {prefix[:-1]: tree}


def config_differences(saved: dict, cfg, moved: tuple[str, str] | None = None) -> list[tuple[str, object, object]]:
    """(dotted key, stored value, value in ``cfg``) wherever a run's stored config and ``cfg`` differ.
    A key the schema gained after the run was stored counts as its default (the run ran with it).
    ``moved=(old, new)``: the run's folder moved from ``old`` to ``new``, and a stored path
    beside it (a recipe's earlier step, its demos) counts as moved with it."""
    try:  # the schema fills what it gained since; a key it lost shows as a difference below
        old = flat(OmegaConf.to_container(OmegaConf.merge(OmegaConf.structured(VdemoConfig), saved), resolve=True))
    except (ValueError, KeyError, AttributeError):  # omegaconf's errors derive from these
        old = flat(saved)
    new = flat(OmegaConf.to_container(cfg, resolve=True))
    if moved is not None:
        before, after = (str(Path(p).parent) + "/" for p in moved)
        old = {k: after + v[len(before):] if isinstance(v, str) and v.startswith(before) else v for k, v in old.items()}
    return [(k, old.get(k), new.get(k)) for k in sorted(set(old) | set(new))
            if old.get(k) != new.get(k) and not k.startswith(RESUME_MAY_CHANGE)]


def check_same_run(saved: dict, cfg, run_dir: Path, written_in: str | None = None) -> None:
    """``written_in``: where the checkpoint was written, if the run has moved since."""
    here = str(Path(run_dir).resolve())
    diff = config_differences(saved, cfg, moved=(written_in, here) if written_in and written_in != here else None)
    if diff:
        shown = ", ".join(f"{k} ({a!r} -> {b!r})" for k, a, b in diff[:8])
        more = f" and {len(diff) - 8} more" if len(diff) > 8 else ""
        raise ConfigError(f"resume=true: the config differs from the run's in {run_dir}: {shown}{more}; "
                          "resume with the run's own config, or start a new run in another folder")


def degenerate(rows: list[dict], agent_state: dict) -> str | None:
    """Why a finished run must not become ``latest`` (no updates, non-finite losses or
    weights), or ``None``."""
    import torch

    if not rows:
        return "it made 0 updates"
    for row in rows:
        bad = [k for k in LOSSES if not math.isfinite(float(row[k]))]
        if row.get("bc_weight", 0) > 0 and not math.isfinite(float(row["bc_loss"])):
            bad.append("bc_loss")
        if bad:
            return f"update {row['update']} has non-finite {', '.join(bad)}"
    for name in ("policy", "critic", "discriminator", "norm"):
        for key, value in agent_state[name].items():
            if torch.is_tensor(value) and value.is_floating_point() and not torch.isfinite(value).all():
                return f"its {name} weights {key} are not finite"
    return None
