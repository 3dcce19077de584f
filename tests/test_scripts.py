import subprocess
import sys

import pytest

from conftest import ROOT

pytestmark = pytest.mark.slow  # subprocesses and training runs


def run(*args):
    return subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True, timeout=300)


def test_train_runs_end_to_end_with_tiny_overrides(tmp_path):
    out = run("scripts/train.py", "task=grasp", "stage=fixed_height", "preset=tiny", "logger.progress=false",
              f"hydra.run.dir={tmp_path}", "seed=0")
    assert out.returncode == 0, out.stderr
    assert "done: 6 updates" in out.stdout
    assert (tmp_path / "final.pt").is_file() and (tmp_path / "metrics.csv").is_file()
    plot = run("scripts/plot_training.py", str(tmp_path))
    assert plot.returncode == 0, plot.stderr
    assert (tmp_path / "training_curves.png").is_file()


def test_bench_train_prints_the_ratio_to_the_physics_limit_and_registers_nothing():
    from vdemo.training.checkpoint import registry_root

    before = sorted(registry_root().rglob("*")) if registry_root().exists() else []
    out = run("scripts/bench_train.py", "updates=3", "preset=tiny")
    assert out.returncode == 0, out.stderr
    last = out.stdout.strip().splitlines()[-1]
    assert last.startswith("ratio to physics limit: ") and last.endswith("%")
    assert "training: 512 frames in" in out.stdout and "over 2 updates" in out.stdout  # 256 a batch, 2 phases
    after = sorted(registry_root().rglob("*")) if registry_root().exists() else []
    assert after == before
    bad = run("scripts/bench_train.py", "updates=1")
    assert bad.returncode != 0 and bad.stderr.startswith("error: updates=1")
    bad = run("scripts/bench_train.py", "profile=many")
    assert bad.returncode != 0 and bad.stderr.startswith("error: updates= and profile=")


def test_bench_collect_times_local_and_ray_collection_in_one_run():
    out = run("scripts/bench_collect.py", "batches=1", "preset=tiny", "collector.workers=2")
    assert out.returncode == 0, out.stderr
    lines = out.stdout.strip().splitlines()
    assert lines[-3].startswith("local:") and lines[-2].startswith("ray  :") and "batch of 256" in lines[-2]
    assert lines[-1].startswith("ray / local frames/s: ") and "overhead per batch" in lines[-1]
    bad = run("scripts/bench_collect.py", "batches=0")
    assert bad.returncode != 0 and "batches=" in bad.stderr


def test_bench_train_profiles_a_run_with_worker_processes():
    out = run("scripts/bench_train.py", "updates=2", "preset=tiny", "collector.workers=2", "profile=5")
    assert out.returncode == 0, out.stderr
    profile = out.stdout.split("profile (training process", 1)[1]
    assert "tottime" in profile and profile.count("\n") > 5
    assert out.stdout.strip().splitlines()[-1].startswith("ratio to physics limit: ")
    assert "Warning" not in out.stderr, out.stderr  # TorchRL's collector and buffer notes stay quiet


def test_train_runs_a_recipe_only_into_a_named_folder(tmp_path):
    out = run("scripts/train.py", "recipe=grasp_and_lift", "preset=tiny", f"hydra.run.dir={tmp_path}")
    assert out.returncode != 0 and "error: recipe=grasp_and_lift: give out=<folder>" in out.stderr


def test_train_rejects_a_misspelt_key(tmp_path):
    out = run("scripts/train.py", "task.max_stepz=5", f"hydra.run.dir={tmp_path}")
    assert out.returncode != 0 and "max_stepz" in out.stderr


def test_render_episode_writes_a_video(tmp_path):
    video = tmp_path / "ep.mp4"
    out = run("scripts/render_episode.py", "task=grasp", "task.grasp_types=[top]", "policy=scripted",
              f"out={video}", "render.width=160", "render.height=120")
    assert out.returncode == 0, out.stderr
    assert video.stat().st_size > 1000 and "'success': True" in out.stdout


def test_plan_script_prints_state_plan_and_tree():
    out = run("scripts/plan.py", "domain=clear_and_place", "problem.obstacles=5", "seed=1")
    assert out.returncode == 0, out.stderr
    assert "initial state:" in out.stdout and "decomposition tree:" in out.stdout
    assert "release(bottle)" in out.stdout and "[m_clear]" in out.stdout


def test_plan_script_pushes_what_it_cannot_grasp():
    out = run("scripts/plan.py", "domain=clear_and_place", "problem.obstacles=5", "problem.wide_obstacles=1", "seed=1")
    assert out.returncode == 0, out.stderr
    assert "push(wide1," in out.stdout and "[m_clear_push]" in out.stdout and "release(bottle)" in out.stdout
    out = run("scripts/plan.py", "domain=arrange", "problem.arranged=3")
    assert out.returncode == 0, out.stderr
    assert out.stdout.count("[m_arrange]") == 3


def test_evaluate_tasks_writes_tables(tmp_path):
    out = run("scripts/evaluate_tasks.py", "experiment=pick_and_place", "policy=scripted", "objects=[cylinder]",
              "modes=[top]", "seeds=2", "episodes=1", f"hydra.run.dir={tmp_path}")
    assert out.returncode == 0, out.stderr
    import pandas as pd

    ops = pd.read_csv(tmp_path / "operators.csv")
    assert list(ops["step"].str.split("(").str[0][:5]) == ["move", "pickUp", "move", "place", "release"]
    assert "| cylinder | top |" in (tmp_path / "table.md").read_text() and (tmp_path / "chart.png").is_file()
    # and as a row of the cross-robot table
    table = run("scripts/cross_robot_table.py", f"panda={tmp_path}")
    assert table.returncode == 0, table.stderr
    ok = int(pd.read_csv(tmp_path / "results.csv")["success"].sum())
    assert "| robot | cylinder top | all |" in table.stdout and f"| {ok} / 2 |" in table.stdout
    bad = run("scripts/cross_robot_table.py", f"panda{tmp_path}")
    assert bad.returncode != 0 and "give label=<run folder>" in bad.stderr


def test_select_checkpoint_ranks_snapshots_and_final(tmp_path):
    out = run("scripts/train.py", "task=grasp", "stage=fixed_height", "preset=tiny", "logger.progress=false",
              "logger.snapshot_every=3", f"hydra.run.dir={tmp_path}", "seed=0")
    assert out.returncode == 0, out.stderr
    sel = run("scripts/select_checkpoint.py", str(tmp_path), "episodes=1", "grasp_types=[top]")
    assert sel.returncode == 0, sel.stderr
    import pandas as pd

    df = pd.read_csv(tmp_path / "selection.csv")
    assert sorted(df["checkpoint"].map(lambda p: p.rsplit("/", 1)[-1])) == ["final.pt", "snapshot_00003.pt", "snapshot_00006.pt"]
    assert df["mean"].is_monotonic_decreasing and "best:" in sel.stdout
    bad = run("scripts/select_checkpoint.py", str(tmp_path), "episode=1")
    assert bad.returncode != 0 and "unknown option" in bad.stderr
    probe = run("scripts/select_checkpoint.py", str(tmp_path), "episodes=1", "grasp_types=[side]", "hand=panda",
                "start=overhead", "grasp_task=strict")  # ranked on the deployment-like probe
    assert probe.returncode == 0, probe.stderr
    assert list(pd.read_csv(tmp_path / "selection.csv").columns) == ["checkpoint", "side", "mean"]
    bad = run("scripts/select_checkpoint.py", str(tmp_path), "episodes=1", "start=nowhere")
    assert bad.returncode != 0 and "start=nowhere: choose one of" in bad.stderr
    paper = run("scripts/select_checkpoint.py", str(tmp_path), "episodes=1", "grasp_types=[top]", "start=spawn",
                "grasp_task=paper", "embodiment=fixed")  # the paper's world: the training gripper's own body
    assert paper.returncode == 0, paper.stderr
    bad = run("scripts/select_checkpoint.py", str(tmp_path), "episodes=1", "embodiment=own")
    assert bad.returncode != 0 and "embodiment=own: choose one of" in bad.stderr
    # the chosen snapshot packages with the run's metrics cut at its update
    skill = tmp_path / "skill"
    skill.mkdir()
    (skill / "skill.yaml").write_text((ROOT / "skills" / "grasp_and_lift" / "skill.yaml").read_text())
    pkg = run("scripts/package_skill.py", "skill=grasp_and_lift", f"runs=[{tmp_path}]",
              f"checkpoint={tmp_path / 'snapshot_00003.pt'}", f"out={skill}")
    assert pkg.returncode == 0, pkg.stderr
    import torch

    kept = pd.read_csv(skill / f"metrics_0_{tmp_path.name}.csv")
    assert list(kept["update"]) == [1, 2, 3]
    snap = torch.load(tmp_path / "snapshot_00003.pt", weights_only=False)["agent"]["policy"]
    packaged = torch.load(skill / "policy.pt", weights_only=False)["policy"]
    assert all(torch.equal(snap[k], packaged[k]) for k in snap)
    assert (skill / "training_curves.png").is_file()
    # final.pt acts for top grasps only; the snapshot stays for side grasps
    route = run("scripts/package_skill.py", "skill=grasp_and_lift", f"runs=[{tmp_path}]", "grasp_type=top", f"out={skill}")
    assert route.returncode == 0, route.stderr
    from tensordict import TensorDict
    from tensordict.nn import InteractionType, set_interaction_type

    from vdemo.envs.observations import GRASP_LAYOUT
    from vdemo.skills.policy import load_skill_policy
    from vdemo.training.policy import load_policy

    routed, _ = load_skill_policy(skill)
    obs = torch.randn(4, GRASP_LAYOUT.size)
    obs[:, GRASP_LAYOUT.slice("grasp_type")] = torch.tensor([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0], [0.0, 1.0]])
    with torch.no_grad(), set_interaction_type(InteractionType.DETERMINISTIC):
        got = routed(TensorDict({"observation": obs}, [4]))["action", "move"]
        for path, rows in ((tmp_path / "final.pt", [0, 2]), (tmp_path / "snapshot_00003.pt", [1, 3])):
            want = load_policy(path)[0](TensorDict({"observation": obs}, [4]))["action", "move"]
            assert torch.allclose(got[rows], want[rows], atol=1e-6)
    ev = run("scripts/evaluate.py", "skill=skill", f"skills={tmp_path}", "episodes=1", "seeds=1", f"out={tmp_path / 'ev.json'}")
    assert ev.returncode == 0, ev.stderr
    assert "top:" in ev.stdout and "side:" in ev.stdout
    assert (tmp_path / "ev.json").is_file() and not (skill / "evaluation.json").exists()
    bad = run("scripts/evaluate.py", "skill=skill", f"skills={tmp_path}", "episode=1")
    assert bad.returncode != 0 and "unknown option" in bad.stderr


def test_evaluate_holds_a_deployed_hands_body_and_the_strict_side_task(tmp_path):
    """The deployment-like probe: side grasps alone, the Panda's hand body, over the object."""
    ev = run("scripts/evaluate.py", "skill=grasp_and_lift", "hand=panda", "start=overhead", "grasp_task=strict",
             "types=[side]", "episodes=1", "seeds=1", f"out={tmp_path / 'probe.json'}")
    assert ev.returncode == 0, ev.stderr
    assert "side:" in ev.stdout and "top:" not in ev.stdout
    for bad, message in (("hand=nosuch", "no file conf/hand_body/nosuch.yaml"),
                         ("types=[front]", "types=['front']: give grasp types of ['top', 'side']"),
                         ("grasp_task=loose", "grasp_task=loose: choose one of trained, paper, strict")):
        out = run("scripts/evaluate.py", "skill=grasp_and_lift", bad, "episodes=1", "seeds=1")
        assert out.returncode != 0 and message in out.stderr, (bad, out.stderr)
    both = run("scripts/evaluate.py", "skill=grasp_and_lift", "hand=panda", "embodiment=random")
    assert both.returncode != 0 and "give one" in both.stderr


def test_evaluate_measures_on_deployment_objects(tmp_path):
    ev = run("scripts/evaluate.py", "skill=grasp_and_lift", "objects=[wine_glass,water_bottle]", "types=[side]",
             "episodes=2", "seeds=1", f"out={tmp_path / 'glass.json'}")
    assert ev.returncode == 0, ev.stderr
    assert "side:" in ev.stdout
    for bad, message in (("objects=[wine_glas]", "objects: object 'wine_glas' is unknown"),
                         ("objects=3", "objects=3: give a name or a list of names")):
        out = run("scripts/evaluate.py", "skill=grasp_and_lift", bad, "episodes=1", "seeds=1")
        assert out.returncode != 0 and message in out.stderr, (bad, out.stderr)
    paper = run("scripts/evaluate.py", "skill=grasp_and_lift", "objects=[cube]", "grasp_task=paper")
    assert paper.returncode != 0 and "the paper's world" in paper.stderr


def test_make_grasp_states_from_a_packaged_skill(tmp_path):
    out = run("scripts/make_grasp_states.py", "n=2", "policy=skills/grasp_and_lift", f"out={tmp_path / 's'}")
    assert out.returncode == 0, out.stderr
    from vdemo.envs.grasp_states import load_grasp_states

    assert load_grasp_states(tmp_path / "s").shape == (2,)
    assert "policy skills/grasp_and_lift" in (tmp_path / "s" / "info.json").read_text()


def test_the_main_job_prints_no_library_warnings(tmp_path):
    import os

    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY")}  # a new user's shell
    out = subprocess.run([sys.executable, "scripts/train.py", "task=grasp", "stage=fixed_height", "preset=tiny",
                          "logger.progress=false", f"hydra.run.dir={tmp_path}"], cwd=ROOT, capture_output=True,
                         text=True, timeout=300, env=env)
    assert out.returncode == 0, out.stderr
    console = out.stdout + out.stderr
    assert "done: 6 updates" in out.stdout
    assert not any(s in console for s in ("Warning", "GLFWError", "[torchrl][INFO]")), console[-2000:]


def test_summarize_runs_tabulates_a_sweep_per_point_and_names_a_failed_job(tmp_path):
    import pandas as pd
    import yaml

    def job(i, overrides, metrics=True):
        run = tmp_path / str(i)
        (run / ".hydra").mkdir(parents=True)
        (run / ".hydra" / "overrides.yaml").write_text(yaml.safe_dump(overrides))
        (run / "train.log").write_text("log\n")
        if metrics:
            success = 0.5 + 0.1 * i
            pd.DataFrame({"phase_index": [0, 0], "frames": [100, 200], "wall_time": [1.0, 2.0],
                          "success_recent": [0.1, success], "episode_reward": [0.2, 0.3]}).to_csv(run / "metrics.csv")
    for i, (seed, strength) in enumerate([(0, 0.01), (1, 0.01), (0, 0.025), (1, 0.025)]):
        job(i, [f"seed={seed}", f"algo.gail.strength={strength}"])
    job(4, ["seed=2", "algo.gail.strength=0.025"], metrics=False)
    out = run("scripts/summarize_runs.py", str(tmp_path))
    assert out.returncode != 0 and "1 of 5 runs have no metrics" in out.stderr
    assert f"no metrics: {tmp_path / '4'} (logs: {tmp_path / '4' / 'train.log'})" in out.stdout
    summary = pd.read_csv(tmp_path / "summary.csv")
    assert list(summary["point"]) == ["algo.gail.strength=0.01", "algo.gail.strength=0.025"]
    assert list(summary["runs"]) == [2, 2] and summary["success_mean"].round(3).tolist() == [0.55, 0.75]
    assert (summary["success_ci95"] > 0).all()  # two seeds: a t-interval
    assert "| algo.gail.strength=0.025 | 2 (0 1) | 0.750 ±" in (tmp_path / "summary.md").read_text()
    assert (tmp_path / "summary.png").stat().st_size > 0 and len(pd.read_csv(tmp_path / "runs.csv")) == 5
    bad = run("scripts/summarize_runs.py", str(tmp_path / "nothing"))
    assert bad.returncode != 0 and bad.stderr.startswith("error: ") and "no such folder" in bad.stderr


def test_a_tiny_sweep_through_the_local_submitit_launcher_finishes_and_is_summarised(tmp_path):
    import os

    env = {**os.environ, "VDEMO_REGISTRY": str(tmp_path / "registry")}
    sweep = tmp_path / "sweep"
    out = subprocess.run([sys.executable, "scripts/train.py", "-m", "hydra/launcher=local", "task=grasp",
                          "stage=fixed_height", "preset=tiny", "logger.progress=false", "seed=0,1",
                          f"hydra.sweep.dir={sweep}"], cwd=ROOT, capture_output=True, text=True, timeout=300, env=env)
    assert out.returncode == 0, out.stderr
    assert (sweep / "0" / "final.pt").is_file() and (sweep / "1" / "final.pt").is_file()
    assert (sweep / ".submitit").is_dir()  # the jobs went through submitit
    summary = run("scripts/summarize_runs.py", str(sweep))
    assert summary.returncode == 0, summary.stderr
    point = [line for line in summary.stdout.splitlines() if "| 2 (0 1) |" in line]  # one point, both seeds
    assert len(point) == 1 and "preset=tiny" in point[0] and "seed=" not in point[0]


def test_a_preempted_local_submitit_job_is_requeued_and_resumes_where_it_stopped(tmp_path):
    import os
    import signal
    import time

    import pandas as pd

    env = {**os.environ, "VDEMO_REGISTRY": str(tmp_path / "registry")}
    sweep = tmp_path / "sweep"
    sweeper = subprocess.Popen([sys.executable, "scripts/train.py", "-m", "hydra/launcher=local", "task=grasp",
                                "stage=fixed_height", "preset=tiny", "preset.phase_frames=5120",
                                "preset.max_phase_frames=5120", "logger.progress=false", "seed=0",
                                f"hydra.sweep.dir={sweep}"], cwd=ROOT, env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    metrics = sweep / "0" / "metrics.csv"
    try:
        until = time.monotonic() + 240
        while not (metrics.is_file() and len(metrics.read_text().splitlines()) > 3):  # 3 updates logged
            assert time.monotonic() < until and sweeper.poll() is None, "the job did not start training"
            time.sleep(0.2)
        job = subprocess.run(["pgrep", "-f", f"submitit.core._submit.*{sweep}"], capture_output=True, text=True,
                             check=True).stdout.split()
        os.kill(int(job[0]), signal.SIGUSR2)  # what SLURM sends before a preemption; submitit requeues
        stdout, _ = sweeper.communicate(timeout=300)
    finally:
        sweeper.kill()
    assert sweeper.returncode == 0, stdout
    logs = "".join(p.read_text() for p in (sweep / ".submitit").rglob("*_log.*"))
    assert "requeued job: resuming" in logs and "resumed at phase" in logs, logs[-3000:]
    rows = pd.read_csv(metrics)
    assert rows["update"].is_unique and (sweep / "0" / "final.pt").is_file()  # nothing lost, nothing twice
    assert len(rows) == 3 * 20  # the stage's 3 phases of 20 updates each


@pytest.mark.parametrize("bad, named", [("hydra.launcher.partitionn=cpu", "partitionn"),
                                        ("hydra/launcher=slrum", "hydra/launcher/slrum")])
def test_a_launcher_key_that_does_not_exist_is_refused_before_any_job(tmp_path, bad, named):
    overrides = [bad] if bad.startswith("hydra/launcher=") else ["hydra/launcher=slurm", bad]
    out = subprocess.run([sys.executable, "scripts/train.py", "-m", *overrides, "task=grasp", "preset=tiny",
                          f"hydra.sweep.dir={tmp_path / 'sweep'}"], cwd=ROOT, capture_output=True, text=True, timeout=120,
                         check=False)
    assert out.returncode != 0 and named in out.stderr + out.stdout
    assert not (tmp_path / "sweep").exists()


def test_bench_tracking_prints_each_robots_trail_and_refuses_a_bad_speed():
    out = run("scripts/bench_tracking.py", "robots=panda")
    assert out.returncode == 0, out.stderr
    rows = [line for line in out.stdout.splitlines() if line.startswith("panda")]
    assert len(rows) == 2 and rows[0].split()[1] == "off" and rows[1].split()[1] == "on"
    bad = run("scripts/bench_tracking.py", "speed=-1")
    assert bad.returncode != 0 and "speed=-1" in bad.stderr
    bad = run("scripts/bench_tracking.py", "robots=[nonesuch]")
    assert bad.returncode != 0 and "nonesuch" in bad.stderr
