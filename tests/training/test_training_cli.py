"""The `pam-envs` commands, run for real with tiny budgets and short episodes."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from pam_envs import ENV_IDS
from pam_envs.training import rl
from pam_envs.training.bench import bench, jobs
from pam_envs.training.evaluate import available_env_ids
from pam_envs.training.leaderboard import slug
from pam_envs.training.presets import Preset
from pam_envs.training.runs import RunDir
from pam_envs.training.train import load_config
from tests.training.cli_helpers import cli

BENCH = next(env_id for env_id in ENV_IDS if env_id.startswith("PAM/MuscleBench-"))
SHORT = ["max_episode_steps=50"]
PPO_TINY = {"n_envs": 4, "n_steps": 16, "batch_size": 32, "n_epochs": 2, "checkpoint_every": 128}


def write_yaml(path, data):
    path.write_text(yaml.safe_dump(data))
    return path


def policy_weights(run_dir):
    return torch.load(Path(run_dir) / "policy.pt", weights_only=True)


def test_console_script_help_lists_every_command():
    exe = Path(sys.executable).with_name("pam-envs")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "pam_envs.training.cli"]
    out = subprocess.run(cmd + ["--help"], capture_output=True, text=True, check=True).stdout
    for command in ("list", "train", "eval", "bench", "export"):
        assert command in out
    out = subprocess.run(cmd + ["train", "--help"], capture_output=True, text=True, check=True).stdout
    assert "--budget" in out and "generations" in out


def test_list_shows_every_available_env_and_its_baselines():
    code, out, _ = cli("list")
    assert code == 0
    for env_id in available_env_ids():
        assert env_id in out
    assert "model_inverse" in out and "ppo" in out and "cmaes" in out


def test_eval_writes_the_metrics_json(tmp_path):
    path = tmp_path / "e.json"
    code, out, _ = cli("eval", "--env", BENCH, "--agent", "baseline:model_inverse", "--episodes", 2,
                       "--seed", 4, "--json", path, "--env-kwargs", *SHORT, "force_law=chou", "--workers", 1)
    assert code == 0
    result = json.loads(path.read_text())
    for key in ("mean_return", "std_return", "ci95_return", "episodes", "metrics", "per_episode"):
        assert key in result
    assert result["episodes"] == 2 and result["lengths"] == [50, 50]
    assert result["env_kwargs"] == {"max_episode_steps": 50, "force_law": "chou"}
    assert set(result["metrics"]) == set(result["per_episode"][0]) == {"force_rmse_n", "force_max_error_n"}
    assert json.loads(out)["mean_return"] == result["mean_return"]


def test_eval_records_a_video_of_the_first_episode(tmp_path):
    import imageio

    path = tmp_path / "bench.gif"
    code, _, err = cli("eval", "--env", BENCH, "--agent", "random", "--episodes", 1, "--video", path,
                       "--env-kwargs", "max_episode_steps=40", "--workers", 1)
    assert code == 0, err
    frames = imageio.mimread(path)
    assert len(frames) == 6  # 40 steps at 200 Hz, every 7th frame for <= 30 fps
    assert frames[0].ndim == 3 and frames[0].std() > 0


@pytest.mark.parametrize("args, message", [
    (["eval", "--env", "PAM/Nope-v1", "--agent", "random"], "unknown env id"),
    (["eval", "--env", BENCH, "--agent", "baseline:nope"], "no baseline"),
    (["eval", "--env", BENCH, "--agent", "/no/such/run"], "does not exist"),
    (["eval", "--env", BENCH, "--agent", "random", "--env-kwargs", "oops"], "KEY=VALUE"),
    (["eval", "--env", BENCH, "--agent", "random", "--episodes", "0"], "--episodes: must be in"),
    (["train", "--env", BENCH, "--algo", "ga", "--budget", "1", "--out", "x", "--config", "/no/file.yml"],
     "--config"),
    (["train", "--env", "PAM/Nope-v1", "--algo", "ppo", "--budget", "1", "--out", "x"], "unknown env id"),
    (["bench", "--preset", "huge"], "--preset"),
    (["bench", "--address", "auto"], "--address auto: only with --backend ray"),
    (["bench", "--backend", "slurm"], "--backend"),
    (["export", "/no/such/run", "--out", "x"], "RUN_DIR /no/such/run: does not exist"),
])
def test_bad_input_is_a_clear_error(args, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = cli(*args)
    assert code == 2 and message in err
    assert not (tmp_path / "x").exists()  # no run folder for a run that cannot start


def test_bench_on_ray_without_ray_is_a_one_line_hint(tmp_path, monkeypatch):
    import importlib.util

    from pam_envs.training import backends

    find_spec = importlib.util.find_spec
    without_ray = lambda name, *a: None if name == "ray" else find_spec(name, *a)  # noqa: E731
    monkeypatch.setattr(backends.importlib.util, "find_spec", without_ray)
    code, _, err = cli("bench", "--backend", "ray", "--out", tmp_path / "x")
    assert code == 2 and err.count("\n") == 1
    assert "--backend ray: ray is not installed" in err and "pip install 'pam-envs[ray]'" in err
    assert not (tmp_path / "x").exists()


def test_train_cmaes_writes_a_complete_run_folder_that_eval_reproduces(tmp_path):
    out = tmp_path / "run"
    config = write_yaml(tmp_path / "c.yml", {BENCH: {"population": 4}})
    code, _, _ = cli("train", "--env", BENCH, "--algo", "cmaes", "--budget", 2, "--seed", 5, "--out", out,
                     "--config", config, "--env-kwargs", *SHORT, "--eval-episodes", 2, "--quiet", "--workers", 2)
    assert code == 0
    meta = json.loads((out / "run.json").read_text())
    assert meta["seed"] == 5 and meta["config"]["population"] == 4 and "train" in meta["command"]
    assert {"numpy", "gymnasium", "mujoco", "cma"} <= set(meta["versions"]) and meta["git_revision"]
    curve = RunDir(out).read_curve()
    assert [row["generation"] for row in curve] == [1, 2]
    assert all(row["best_fitness"] >= row["mean_fitness"] for row in curve)
    assert curve[-1]["env_steps"] == 2 * 4 * 50
    saved = json.loads((out / "eval.json").read_text())
    assert saved["train_env_steps"] == 400 and saved["train_sim_time"] == pytest.approx(400 * 0.005)
    code, text, _ = cli("eval", "--env", BENCH, "--agent", out, "--episodes", 2, "--seed", 5,
                        "--env-kwargs", *SHORT, "--workers", 1)
    assert code == 0 and json.loads(text)["mean_return"] == saved["mean_return"]


def test_the_papers_ga_tunes_the_cyclic_legs_rectangle_waves(tmp_path):
    env_id = "PAM/CyclicLeg-v2"
    if env_id not in available_env_ids():
        pytest.skip(f"{env_id} has not landed")
    assert load_config("ga", env_id)["policy"] == "baseline:rectangle_wave"
    out = tmp_path / "ga"
    config = write_yaml(tmp_path / "c.yml", {"population": 4})
    code, _, err = cli("train", "--env", env_id, "--algo", "ga", "--budget", 2, "--out", out, "--config", config,
                       "--env-kwargs", "max_episode_steps=100", "--eval-episodes", 1, "--quiet", "--workers", 2)
    assert code == 0, err
    policy = json.loads((out / "policy.json").read_text())
    assert policy["baseline"] == "rectangle_wave" and policy["generation"] == 2
    params = policy["params"]
    omega = np.array([v for k, v in sorted(params.items()) if k.startswith("omega")])
    phase = np.array([v for k, v in sorted(params.items()) if k.startswith("phase")])
    assert omega.shape == phase.shape == (4,)
    np.testing.assert_allclose(omega * 10, np.round(omega * 10), atol=1e-9)  # Tomori2018 Table 2: 0.1 Hz grid
    assert np.all((omega >= 0.1 - 1e-9) & (omega <= 0.5 + 1e-9))
    k = phase / (np.pi / 16)  # Tomori2018 Table 2: pi/16 steps
    np.testing.assert_allclose(k, np.round(k), atol=1e-9)


OFF_TINY = {"learning_starts": 50, "batch_size": 32, "buffer_size": 1000, "checkpoint_every": 60}
# algo -> (config, budget, the step of the Ctrl-C: inside the third chunk)
TINY = {"ppo": (PPO_TINY, 320, 300), "sac": (OFF_TINY, 200, 150), "td3": (OFF_TINY, 200, 150)}


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_interrupted_run_resumes_to_the_same_weights(tmp_path, monkeypatch, algo):
    # Ctrl-C in the middle of the third chunk, then the same command again.
    settings, budget, crash_step = TINY[algo]
    config = write_yaml(tmp_path / "c.yml", settings)
    args = ["train", "--env", BENCH, "--algo", algo, "--budget", budget, "--seed", 2, "--config", config,
            "--env-kwargs", "max_episode_steps=70", "--eval-episodes", 1, "--quiet", "--workers", 1]
    code, _, err = cli(*args, "--out", tmp_path / "whole")
    assert code == 0, err
    step = rl._CurveCallback._on_step

    def crash(self):
        if self.model.num_timesteps == crash_step:
            raise KeyboardInterrupt
        return step(self)

    monkeypatch.setattr(rl._CurveCallback, "_on_step", crash)
    code, _, err = cli(*args, "--out", tmp_path / "cut")
    assert code == 130
    assert err.strip().splitlines()[-1].startswith("pam-envs: interrupted; the run in")
    assert "resumes from it with the same command: pam-envs train --env" in err
    assert json.loads((tmp_path / "cut" / "checkpoint.json").read_text())["chunk"] == 2
    monkeypatch.setattr(rl._CurveCallback, "_on_step", step)
    code, _, err = cli(*args, "--out", tmp_path / "cut")
    assert code == 0, err
    a, b = policy_weights(tmp_path / "whole"), policy_weights(tmp_path / "cut")
    assert all(torch.equal(a[k], b[k]) for k in a)
    whole, resumed = (json.loads((d / "eval.json").read_text()) for d in (tmp_path / "whole", tmp_path / "cut"))
    assert whole["mean_return"] == resumed["mean_return"]
    assert RunDir(tmp_path / "cut").read_curve() == RunDir(tmp_path / "whole").read_curve()
    # the whole final state is the same: counters, RNG states, buffers, optimizers (not wall times)
    a, b = (json.loads((d / "checkpoint.json").read_text()) for d in (tmp_path / "whole", tmp_path / "cut"))
    a.pop("sha256"), b.pop("sha256")  # the .npz files differ in the wall times only
    assert a == b
    chunk = a["chunk"]
    with np.load(tmp_path / "whole" / f"checkpoint-{chunk}.npz") as x, np.load(tmp_path / "cut" / f"checkpoint-{chunk}.npz") as y:
        assert x.files == y.files
        for key in x.files:
            if key != "ep_info_t":  # wall-clock times of the episodes
                np.testing.assert_array_equal(x[key], y[key], err_msg=key)
    ta, tb = (torch.load(d / f"checkpoint-{chunk}.pt", weights_only=True) for d in (tmp_path / "whole", tmp_path / "cut"))
    assert_same_tree(ta, tb)


def assert_same_tree(a, b):
    assert type(a) is type(b)
    if isinstance(a, dict):
        assert list(a) == list(b)
        for key in a:
            assert_same_tree(a[key], b[key])
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            assert_same_tree(x, y)
    elif isinstance(a, torch.Tensor):
        assert torch.equal(a, b)
    else:
        assert a == b


@pytest.mark.parametrize("algo", ["ga", "cmaes"])
def test_search_resumes_at_generation_granularity(tmp_path, algo):
    from pam_envs.training.search import run_search

    config = {"policy": "linear", "population": 4}
    kwargs = {"max_episode_steps": 30}
    ident = {"env_id": BENCH, "algo": algo, "seed": 3, "budget": 3, "env_kwargs": kwargs}
    whole = RunDir.create(tmp_path / "whole", ident, config)
    run_search(whole, BENCH, algo, 3, 3, config, kwargs, workers=1, progress=False)
    cut = RunDir.create(tmp_path / "cut", ident, config)
    run_search(cut, BENCH, algo, 3, 2, config, kwargs, workers=1, progress=False)  # stopped after 2
    run_search(cut, BENCH, algo, 3, 3, config, kwargs, workers=2, progress=False)
    assert cut.read_curve() == whole.read_curve() and len(whole.read_curve()) == 3
    assert json.loads(cut.file("policy.json").read_text()) == json.loads(whole.file("policy.json").read_text())


@pytest.mark.slow
def test_killed_ppo_run_resumes_to_the_same_weights(tmp_path):
    # SIGKILL of a real `pam-envs train` process (slow: a fresh process imports torch).
    config = write_yaml(tmp_path / "ppo.yml", PPO_TINY)
    args = ["train", "--env", BENCH, "--algo", "ppo", "--budget", 1024, "--seed", 2, "--config", config,
            "--env-kwargs", "max_episode_steps=100", "--eval-episodes", 1, "--quiet", "--workers", 1]
    code, _, err = cli(*args, "--out", tmp_path / "whole")
    assert code == 0, err
    killed = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "pam_envs.training.cli", *map(str, args), "--out", str(killed)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=os.environ | {"OMP_NUM_THREADS": "1"})
    deadline = time.time() + 300
    while not (killed / "checkpoint.json").exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (killed / "eval.json").exists(), "the run finished before it could be interrupted"
    code, _, err = cli(*args, "--out", killed)
    assert code == 0, err
    a, b = policy_weights(tmp_path / "whole"), policy_weights(killed)
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_bench_covers_every_agent_and_seed_and_skips_finished_work(tmp_path, monkeypatch):
    from pam_envs.envs.muscle_bench import MuscleBenchEnv

    monkeypatch.setattr(MuscleBenchEnv, "paper_metrics", {"force_rmse_n": 1.25}, raising=False)
    preset = Preset("test", seeds=(0, 1, 2), eval_episodes=1, train=(("cmaes", 1), ("ppo", 64)),
                    overrides={"cmaes": {"population": 3}, "ppo": PPO_TINY}, env_kwargs={"max_episode_steps": 40})
    text = bench(preset, tmp_path, [BENCH], workers=2, progress=False)
    table = text.split(f"## {BENCH}")[1]
    for agent in ("baseline:model_inverse", "random", "cmaes", "ppo"):
        row = next(line for line in table.splitlines() if line.startswith(f"| {agent} |"))
        assert row.split("|")[7].strip() == "3"  # seeds
    header = next(line for line in table.splitlines() if line.startswith("| agent |")).split("|")
    paper = next(line for line in table.splitlines() if line.startswith("| paper |")).split("|")
    assert paper[header.index(" force_rmse_n ")].strip() == "1.25"
    html = (tmp_path / "leaderboard.html").read_text()
    assert html.count("<img") == 3  # scores, learning curves, trajectories
    assert jobs(preset, tmp_path, [BENCH]) == []
    shutil.rmtree(tmp_path / slug(BENCH) / "random" / "seed1")
    assert [args[1:3] for _, args in jobs(preset, tmp_path, [BENCH])] == [("random", 1)]


@pytest.mark.slow
def test_quick_preset_covers_every_registered_env(tmp_path):
    code, out, err = cli("bench", "--preset", "quick", "--out", tmp_path, "--quiet")
    assert code == 0, err
    for env_id in available_env_ids():
        assert f"## {env_id}" in out
        section = out.split(f"## {env_id}")[1].split("## ")[0]
        assert "| random |" in section and "| ppo |" in section


def test_bench_refuses_to_mix_results_of_other_env_kwargs(tmp_path):
    env_id = next(i for i in ENV_IDS if i.startswith("PAM/WristOrthosis-"))
    old = tmp_path / slug(env_id) / "random" / "seed0" / "eval.json"
    old.parent.mkdir(parents=True)
    old.write_text(json.dumps({"env_kwargs": {}}))  # an older protocol: duty mode
    preset = Preset("t", seeds=(0,), eval_episodes=1, train=(), per_env_kwargs={env_id: {"action_mode": "pressure"}})
    with pytest.raises(ValueError, match="evaluated with env kwargs {}, the preset gives {'action_mode': 'pressure'}"):
        jobs(preset, tmp_path, [env_id])
    old.write_text(json.dumps({"env_kwargs": {"action_mode": "pressure"}}))
    assert ("random", 0) not in [args[1:3] for _, args in jobs(preset, tmp_path, [env_id])]
