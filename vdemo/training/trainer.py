"""Run the phases of a stage: collect, add GAIL reward, GAE, PPO epochs with a discriminator
step per minibatch, then a BC step; log, checkpoint, switch lessons.

Reads top to bottom in build order, like TorchRL's sota PPO script: env and demos, agent,
losses, then the loop. ``resume=true`` restarts from ``checkpoint.pt`` in the run folder at
the saved phase and update, so no update is lost or repeated; ``run_folder`` decides whether
the folder may be written and whether the finished run may become ``latest``.
"""

from __future__ import annotations

import time
from collections import deque
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from omegaconf import OmegaConf
from tensordict import TensorDict
from tqdm import tqdm

from vdemo import storage
from vdemo.collectors.demos import DemoDataset, demo_buffer
from vdemo.config import repo_path, stage_plan
from vdemo.envs.embodiment import hand_statistics, read_embodiment
from vdemo.envs.make import build_physics
from vdemo.envs.observations import task_layout
from vdemo.objectives.action_scaling import env_to_policy, move_affine
from vdemo.objectives.losses import gail_action, gail_reward, linear, make_losses
from vdemo.objectives.models import MOVE
from vdemo.training import checkpoint as ckpt
from vdemo.training import run_folder
from vdemo.training.agent import Agent, load_skill_weights, set_lr, start_policy
from vdemo.training.collection import collector_seed, make_collector, sync_weights
from vdemo.training.interrupts import interrupts_propagate
from vdemo.training.place_starts import grasp_states_for_place
from vdemo.training.run_folder import CHECKPOINT, FINAL, METRICS, SNAPSHOT


def load_demos(cfg, layout):
    path = repo_path(cfg.algo.demos or f"data/demos/{cfg.task.name}_scripted")
    data = DemoDataset(path, layout, velocity=cfg.env.velocity)
    scale, offset = move_affine(cfg.env.action.max_translation, cfg.env.action.max_rotation_deg)

    def to_policy_space(td):  # the demos' moves as the policy writes them
        td.set(MOVE, env_to_policy(td.get(MOVE), scale, offset))
        return td

    buffer = demo_buffer(data, transform=to_policy_space)
    return buffer, len(buffer)


def train(cfg, run_dir: Path, *, grasp_states=None, stop_after: int | None = None, register: bool = True) -> dict:
    """Train every phase of the stage into ``run_dir``; ``stop_after`` ends the run after that
    many updates without finishing it (what a kill does; tests use it to check ``resume``).
    Place runs start from grasp end states (``grasp_states``, else built into the run folder).
    ``register``: a finished, sound run becomes ``latest:<task>/<stage>``."""
    run_dir = Path(run_dir)
    phases, init_from = stage_plan(cfg)
    with interrupts_propagate(), run_folder.claim(cfg, run_dir) as saved:
        if grasp_states is None and cfg.task.name == "place":
            grasp_states = grasp_states_for_place(cfg, run_dir)
        return _train(cfg, run_dir, phases, init_from, saved, grasp_states, stop_after, register)


def hand_stats(cfg):
    """The hand descriptor's mean and variance over ``cfg``'s world (its own gripper read from
    the model it builds)."""
    return hand_statistics(cfg, read_embodiment(build_physics(cfg)))


def _train(cfg, run_dir: Path, phases, init_from, saved, grasp_states, stop_after, register) -> dict:
    torch.manual_seed(cfg.seed)
    c, algo = cfg.collector, cfg.algo
    layout = task_layout(cfg)  # the envs themselves live in the collector
    demos, n_demo = load_demos(cfg, layout)
    agent = Agent(layout.size, algo)
    losses = make_losses(agent.actor, agent.critic, agent.discriminator, algo)
    lessons = list(cfg.stage.lessons)
    outcomes: deque = deque(maxlen=max([lesson.min_episodes for lesson in lessons] + [100]))

    state = {"phase": 0, "update": 0, "phase_frames": 0, "lesson": 0}
    rows: list[dict] = []

    def save(name: str, resumable: bool = False) -> Path:
        """Weights, normaliser, optimisers, progress and config; ``resumable`` adds the RNG
        and the lesson's recent outcomes."""
        payload = {"agent": agent.state_dict(), "state": dict(state), "config": OmegaConf.to_container(cfg, resolve=True)}
        if resumable:
            payload["run_dir"] = str(run_dir.resolve())  # a moved run resumes (run_folder.check_same_run)
            payload["torch_rng"] = torch.get_rng_state()
            payload["outcomes"] = [bool(o) for o in outcomes]
        return ckpt.save_atomic(payload, run_dir / name)
    if saved is not None:
        agent.load_state_dict(saved["agent"])
        state = saved["state"]
        rows = pd.read_csv(run_dir / METRICS).to_dict("records")[: state["update"]] if (run_dir / METRICS).is_file() else []
        torch.set_rng_state(saved["torch_rng"])
        outcomes.extend(saved.get("outcomes", []))
        print(f"resumed at phase {state['phase']} update {state['update']} ({state['phase_frames']} frames into it)")
    elif init_from is not None:
        source = ckpt.resolve(init_from)
        stats = hand_stats(cfg) if cfg.env.observe_hand else None
        if source.is_dir():  # a packaged skill's weights: policy and normaliser, a new critic
            load_skill_weights(agent, source, stats)
        else:
            weights = ckpt.load(source)["agent"]
            if weights["obs_size"] == agent.obs_size:
                agent.load_state_dict(weights, optimizers=True)
            else:  # weights that did not observe the hand: their policy widened, a new critic
                start_policy(agent, weights["obs_size"], weights["policy"], weights["norm"], f"init_from={source}", stats)
        print(f"initialised from {source}")

    # wall time counts on from the last logged update after a resume
    t_start = time.perf_counter() - (float(rows[-1]["wall_time"]) if rows else 0.0)
    for phase_index in range(state["phase"], len(phases)):
        phase = phases[phase_index]
        total = phase_total(cfg, phase)
        fpb = min(c.frames_per_batch, total)
        fpb -= fpb % c.num_envs
        bar = tqdm(total=total, initial=state["phase_frames"], desc=f"{cfg.task.name}/{cfg.stage.name} {phase.name}",
                   unit="frame", disable=not cfg.logger.progress)
        # the phase's last update may have been logged before a kill closed it: nothing remains
        while state["phase_frames"] < total:
            lesson = state["lesson"]
            batches = -(-(total - state["phase_frames"]) // fpb)  # the last batch is whole, as before
            collector = make_collector(
                cfg, agent.collection_policy, frames_per_batch=fpb, total_frames=batches * fpb,
                grasp_states=grasp_states, object_height=lessons[lesson].object_height if lessons else None,
                seed=collector_seed(cfg.seed, state["update"]))
            try:  # the workers end with the phase, a lesson, a stop or an error
                t_collect = time.perf_counter()
                for batch in collector:
                    collect_s = time.perf_counter() - t_collect
                    t_update = time.perf_counter()
                    row = update(agent, losses, demos, n_demo, cfg, phase, batch, state["phase_frames"] / total)
                    sync_weights(collector)
                    update_s = time.perf_counter() - t_update

                    done = batch["next", "done"].squeeze(-1)
                    outcomes.extend(batch["next", "success"].squeeze(-1)[done].tolist())
                    frames = batch.numel()
                    state["phase_frames"] += frames
                    state["update"] += 1
                    rows.append(dict(
                        update=state["update"], phase=phase.name, phase_index=phase_index,
                        frames=state["phase_frames"], wall_time=time.perf_counter() - t_start,
                        success_recent=float(np.mean(outcomes)) if outcomes else float("nan"),
                        **row, lesson=state["lesson"],
                        collect_fps=frames / max(collect_s, 1e-9), update_fps=frames / max(update_s, 1e-9),
                    ))
                    if lessons and state["lesson"] + 1 < len(lessons):
                        current = lessons[state["lesson"]]
                        if len(outcomes) >= current.min_episodes and np.mean(outcomes) >= current.success_threshold:
                            state["lesson"] += 1
                            outcomes.clear()
                    bar.update(frames)
                    bar.set_postfix(success=f"{rows[-1]['success_recent']:.2f}", reward=f"{rows[-1]['episode_reward']:.2f}")
                    if state["update"] % cfg.logger.checkpoint_every == 0:
                        write_metrics(rows, run_dir)
                        save(CHECKPOINT, resumable=True)
                    if cfg.logger.snapshot_every and state["update"] % cfg.logger.snapshot_every == 0:
                        save(f"{SNAPSHOT}{state['update']:05d}.pt")
                    if stop_after is not None and state["update"] >= stop_after:
                        bar.close()
                        return {"final": None, "updates": state["update"], "rows": rows, "registered": False}
                    if state["lesson"] != lesson:
                        break  # the next batch comes from worlds of the new lesson
                    t_collect = time.perf_counter()
            finally:
                collector.shutdown()
        bar.close()
        save(f"phase{phase_index}_{phase.name}.pt")
        state.update(phase=phase_index + 1, phase_frames=0)
        write_metrics(rows, run_dir)
        save(CHECKPOINT, resumable=True)  # a resume starts the next phase, never re-enters this one
    final = save(FINAL)
    problem = run_folder.degenerate(rows, agent.state_dict())
    if problem is None and register:
        ckpt.register_latest(cfg.task.name, cfg.stage.name, final)
    elif problem is not None:
        print(f"not registered as latest:{cfg.task.name}/{cfg.stage.name}: {problem}")
    return {"final": str(final), "updates": state["update"], "rows": rows, "registered": problem is None and register,
            "problem": problem}


def phase_total(cfg, phase) -> int:
    frames = cfg.preset.phase_frames or phase.frames
    return min(frames, cfg.preset.max_phase_frames) if cfg.preset.max_phase_frames else frames


def update(agent: Agent, losses, demos, n_demo: int, cfg, phase, batch, progress: float) -> dict:
    """One PPO update on a collected batch (GAIL reward, GAE, epochs with a discriminator step
    per minibatch), then a BC step; returns the update's metrics row."""
    algo, c = cfg.algo, cfg.collector
    lr = linear(phase.lr, algo.ppo.lr_final, progress)
    clip = linear(algo.ppo.clip, algo.ppo.clip_final, progress)
    losses.ppo.clip_epsilon.fill_(clip)
    losses.ppo.entropy_coeff.fill_(linear(algo.ppo.entropy, algo.ppo.entropy_final, progress))
    set_lr(agent.optim, lr)
    bc_weight = linear(algo.bc.strength, 0.0, progress) if phase.bc and phase.actor else 0.0

    agent.norm.update(batch["observation"])
    env_reward = batch["next", "reward"].clone()
    gail_r = gail_reward(agent.discriminator, agent.norm, batch["observation"], algo.gail.strength) if phase.gail else torch.zeros_like(env_reward)
    batch["next", "reward"] = env_reward + gail_r
    with torch.no_grad():
        losses.gae(batch)
    adv = batch["advantage"]
    batch["advantage"] = (adv - adv.mean()) / (adv.std() + 1e-8)  # over the whole buffer
    flat = batch.reshape(-1)
    autocast = update_autocast(algo)
    stats = {k: [] for k in ("loss_objective", "loss_critic", "loss_entropy", "entropy", "gail_loss", "gp_loss")}
    for _ in range(algo.ppo.epochs):
        for idx in torch.randperm(flat.batch_size[0]).split(algo.ppo.minibatch):
            mb = flat[idx]
            with autocast:
                out = losses.ppo(mb)
            loss = out["loss_objective"] + out["loss_critic"] + out["loss_entropy"] if phase.actor else out["loss_critic"]
            agent.optim.zero_grad()
            loss.backward()
            if c.max_grad_norm > 0:
                torch.nn.utils.clip_grad_norm_([*agent.policy_params(), *agent.value_params()], c.max_grad_norm)
            agent.optim.step()
            for k in ("loss_objective", "loss_critic", "loss_entropy", "entropy"):
                stats[k].append(out[k].item())
            if phase.gail:
                stats_g = discriminator_step(agent, losses, mb, demos)
                stats["gail_loss"].append(stats_g[0])
                stats["gp_loss"].append(stats_g[1])
    bc_loss = bc_step(agent, losses, demos, n_demo, algo, lr * bc_weight, autocast) if bc_weight > 0 else float("nan")
    done = batch["next", "done"].squeeze(-1)
    ended_success = batch["next", "success"].squeeze(-1)[done]
    ended_reward = batch["next", "episode_reward"].squeeze(-1)[done]
    return dict(
        episodes=int(done.sum()), episode_reward=float(ended_reward.mean()) if done.any() else float("nan"),
        success_rate=float(ended_success.float().mean()) if done.any() else float("nan"),
        **{k: float(np.mean(v)) if v else float("nan") for k, v in stats.items()},
        bc_loss=bc_loss, bc_weight=bc_weight, gail_reward=float(gail_r.mean()),
        env_reward=float(env_reward.mean()), lr=lr, clip=clip,
    )


def discriminator_step(agent: Agent, losses, mb, demos) -> tuple[float, float]:
    expert = demos.sample(mb.batch_size[0])
    with torch.no_grad():  # D sees observations through the shared normaliser
        td = TensorDict({"observation": agent.norm(expert["observation"]),
                         "collector_observation": agent.norm(mb["observation"])}, batch_size=mb.batch_size)
    td["gail_action"] = gail_action(expert)
    td["collector_action"] = gail_action(mb)
    out = losses.gail(td)
    agent.disc_optim.zero_grad()
    out["loss"].backward()
    agent.disc_optim.step()
    return out["loss"].item(), out["gp_loss"].item()


def update_autocast(algo) -> torch.autocast:
    """The context of PPO's and BC's passes (``algo.update_dtype``); the networks return
    float32, so losses, log-probabilities and ratios stay float32."""
    dtype = getattr(torch, update_dtype(algo.update_dtype))
    return torch.autocast("cpu", dtype=dtype, enabled=dtype != torch.float32)


def update_dtype(name: str) -> str:
    """``auto``: bfloat16 where the CPU multiplies it natively (AMX or AVX-512 BF16), float32
    elsewhere: emulated, bfloat16 made a PPO minibatch ~20x slower on an AVX2-only EPYC
    (1.8 s against 90 ms, forward and backward of the 3 x 512 actor on 1,000 rows)."""
    if name != "auto":
        return name
    return "bfloat16" if torch.cpu._is_amx_tile_supported() or torch.cpu._is_avx512_bf16_supported() else "float32"


def bc_step(agent: Agent, losses, demos, n_demo: int, algo, lr: float, autocast) -> float:
    set_lr(agent.bc_optim, lr)
    batches = algo.bc.epochs * (algo.bc.batches_per_update or max(1, n_demo // algo.bc.minibatch))
    total = 0.0
    for _ in range(batches):
        expert = demos.sample(algo.bc.minibatch)
        with autocast:
            loss = losses.bc(expert)
        agent.bc_optim.zero_grad()
        loss.backward()
        agent.bc_optim.step()
        total += loss.item()
    return total / batches


def write_metrics(rows: list[dict], run_dir: Path) -> None:
    run_dir.mkdir(parents=True, exist_ok=True)
    path = run_dir / METRICS
    tmp = storage.tmp_sibling(path)
    pd.DataFrame(rows).to_csv(tmp, index=False)
    tmp.replace(path)
