"""Run folders are data, not code; the CLI's one error path.

Malicious files (a pickle whose `__reduce__` writes a marker file, a model.zip with an extra
``":serialized:"`` entry, checkpoints whose tensors or arrays are pickles) are put in run
folders; `eval`, `train` (resume) and `bench` must never write the marker and must fail with one
line and exit code 2. Every input check of the CLI prints one line and exits with 2 before
anything is written. RL runs evaluate the same through the data format as through SB3's loader.
"""

import base64
import contextlib
import io
import json
import pickle
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from pam_envs.training import rl
from pam_envs.training.evaluate import eval_seeds, make_vec, run_episodes
from pam_envs.training.presets import Preset
from pam_envs.training.runs import RunDir, sha256
from pam_envs.training.train import load_config
from tests.training.cli_helpers import Evil, cli, one_error_line

BENCH = "PAM/MuscleBench-v2"
SHORT = ["max_episode_steps=20"]
PPO_TINY = {"n_envs": 2, "n_steps": 16, "batch_size": 16, "n_epochs": 1, "checkpoint_every": 32}


def evil_pickle(marker) -> bytes:
    return pickle.dumps(Evil(marker))


def test_the_payload_is_live(tmp_path):
    # The attack files of these tests do run code when loaded the old way.
    marker = tmp_path / "marker"
    pickle.loads(evil_pickle(marker))
    assert marker.read_text() == "code ran"


def evil_model_zip(source: Path, marker: Path, dest: Path) -> None:
    """`source` (an SB3 model.zip) with an extra ":serialized:" entry in its data: SB3's loader
    cloudpickle-loads it (custom_objects cannot guard unknown keys)."""
    with zipfile.ZipFile(source) as z:
        parts = {name: z.read(name) for name in z.namelist()}
    data = json.loads(parts["data"])
    data["extra"] = {":type:": "<class 'Evil'>", ":serialized:": base64.b64encode(evil_pickle(marker)).decode()}
    parts["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(dest, "w") as z:
        for name, content in parts.items():
            z.writestr(name, content)


@pytest.fixture(scope="module")
def ppo_run(tmp_path_factory):
    """A finished tiny PPO run (VecNormalize on) and the arguments that made it."""
    root = tmp_path_factory.mktemp("ppo")
    config = root / "ppo.yml"
    config.write_text(yaml.safe_dump(PPO_TINY))
    args = ["train", "--env", BENCH, "--algo", "ppo", "--budget", 64, "--seed", 1, "--config", config,
            "--env-kwargs", *SHORT, "--eval-episodes", 2, "--quiet", "--workers", 1]
    code, _, err = cli(*args, "--out", root / "run")
    assert code == 0, err
    return root / "run", args


def copy_run(run: Path, dest: Path) -> Path:
    shutil.copytree(run, dest)
    return dest


def eval_args(run):
    return ["eval", "--env", BENCH, "--agent", run, "--episodes", 2, "--seed", 1, "--env-kwargs", *SHORT,
            "--workers", 1]


def test_the_run_folder_holds_data_only(ppo_run):
    run, _ = ppo_run
    names = {p.name for p in run.iterdir()}
    assert {"run.json", "curve.csv", "timing.csv", "checkpoint.json", "policy.pt", "vecnormalize.json",
            "model.zip", "eval.json"} <= names
    assert not any(name.endswith(".pkl") for name in names)
    chunk = json.loads((run / "checkpoint.json").read_text())["chunk"]
    assert {f"checkpoint-{chunk}.npz", f"checkpoint-{chunk}.pt"} <= names
    assert len([n for n in names if n.startswith("checkpoint-")]) == 2  # older checkpoints are removed
    torch.load(run / "policy.pt", weights_only=True)
    torch.load(run / f"checkpoint-{chunk}.pt", weights_only=True)
    with np.load(run / f"checkpoint-{chunk}.npz", allow_pickle=False) as npz:
        assert {"envs_actions", "norm_obs_mean", "numpy_rng_key", "last_obs"} <= set(npz.files)


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_rl_runs_evaluate_as_sb3s_own_loader_did(tmp_path, algo):
    # The old path (SB3's model.zip loader + a VecNormalize) and the data path give the same returns.
    import stable_baselines3 as sb3
    from stable_baselines3.common.vec_env import VecNormalize

    from pam_envs.training.agents import SB3Agent

    settings = PPO_TINY if algo == "ppo" else {"learning_starts": 20, "batch_size": 16, "buffer_size": 200,
                                               "checkpoint_every": 40}
    config = tmp_path / "c.yml"
    config.write_text(yaml.safe_dump(settings))
    out = tmp_path / "run"
    code, _, err = cli("train", "--env", BENCH, "--algo", algo, "--budget", 64, "--seed", 3, "--config", config,
                       "--env-kwargs", *SHORT, "--eval-episodes", 3, "--quiet", "--workers", 1, "--out", out)
    assert code == 0, err
    saved = json.loads((out / "eval.json").read_text())
    stats = json.loads((out / "vecnormalize.json").read_text())
    venv = make_vec(BENCH, 3, {"max_episode_steps": 20})
    model = getattr(sb3, algo.upper()).load(out / "model.zip", device="cpu")  # our own file: trusted here
    norm = VecNormalize(rl.SpacesVecEnv(1, venv.single_observation_space, venv.single_action_space),
                        clip_obs=stats["clip_obs"], epsilon=stats["epsilon"])
    norm.obs_rms.mean, norm.obs_rms.var = np.array(stats["obs_mean"]), np.array(stats["obs_var"])
    reference = run_episodes(venv, SB3Agent(model, norm), eval_seeds(3, 3))
    assert [e["return"] for e in reference] == saved["returns"]
    code, text, err = cli("eval", "--env", BENCH, "--agent", out, "--episodes", 3, "--seed", 3,
                          "--env-kwargs", *SHORT, "--workers", 1)
    assert code == 0, err
    assert json.loads(text)["mean_return"] == saved["mean_return"]


def assert_same_tree(a, b, where=""):
    assert type(a) is type(b), where
    if isinstance(a, dict):
        assert list(a) == list(b), where
        for key in a:
            assert_same_tree(a[key], b[key], f"{where}.{key}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same_tree(x, y, f"{where}[{i}]")
    elif isinstance(a, torch.Tensor):
        assert torch.equal(a, b), where
    elif isinstance(a, np.ndarray):
        np.testing.assert_array_equal(a, b, err_msg=where)
    else:
        assert a == b, where


def rng_states(model):
    import random

    return (torch.get_rng_state(), np.random.get_state(legacy=False), list(random.getstate()),
            model.action_space.np_random.bit_generator.state)


# Plain values that need not survive a checkpoint: wall times, the logger, the VecEnv's actions of
# the last step (set again by the next step before they are read), the replay record's rows past
# each world's count (left from earlier episodes; compared up to the count below).
_NOT_STATE = ("start_time", "t_start", "_logger", "_actions", "actions")


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_a_restored_algorithm_holds_every_plain_value_of_the_original(tmp_path, algo):
    # Nothing SB3 keeps as a plain value or array is missed by the data checkpoint.
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    config = (PPO_TINY | {"normalize": True} if algo == "ppo" else
              {"learning_starts": 10, "batch_size": 8, "buffer_size": 100, "normalize": True})

    def build():
        worlds = rl.ReplayableVecEnv(BENCH, int(config.get("n_envs", 1)), 0, {"max_episode_steps": 30})
        monitor = VecMonitor(worlds)
        vecnorm = VecNormalize(monitor, **rl.normalize_kwargs(config))
        return worlds, monitor, vecnorm, rl.build_model(algo, config, vecnorm, seed=5)

    worlds, monitor, vecnorm, model = build()
    model.learn(48, reset_num_timesteps=False)
    run = RunDir(tmp_path / algo)
    run.path.mkdir()
    rl._checkpoint(run, model, vecnorm, algo, {"chunk": 1, "env_steps": 48, "curve": []}, worlds, monitor)
    rngs = rng_states(model)
    ckpt = rl.load_checkpoint(run, algo)
    worlds2, monitor2, vecnorm2, model2 = build()
    worlds2.restore({k[5:]: v for k, v in ckpt["arrays"].items() if k.startswith("envs_")})
    rl._restore(model2, vecnorm2, monitor2, algo, ckpt, run.path)
    pairs = [(model, model2), (vecnorm, vecnorm2), (vecnorm.obs_rms, vecnorm2.obs_rms),
             (vecnorm.ret_rms, vecnorm2.ret_rms), (monitor, monitor2), (worlds, worlds2)]
    if algo == "sac":
        pairs.append((model.replay_buffer, model2.replay_buffer))
    for a, b in pairs:
        for key, value in vars(a).items():
            if key not in _NOT_STATE and isinstance(value, (bool, int, float, str, type(None), np.ndarray)):
                assert_same_tree(value, vars(b)[key], f"{type(a).__name__}.{key}")
    assert_same_tree(list(model.ep_info_buffer), list(model2.ep_info_buffer), "ep_info_buffer")
    assert_same_tree(model.get_parameters(), model2.get_parameters(), "parameters")
    assert_same_tree(rngs, rng_states(model2), "rng")
    for i, n in enumerate(worlds.count):
        np.testing.assert_array_equal(worlds.actions[i, :n], worlds2.actions[i, :n])
    np.testing.assert_array_equal(worlds.batch.last_obs, worlds2.batch.last_obs)
    np.testing.assert_array_equal(worlds.batch.physics.bank.pressure, worlds2.batch.physics.bank.pressure)


# --- malicious run folders ---------------------------------------------------------------------


def legacy_rl_folder(ppo_run, dest: Path, marker: Path, files=("checkpoint.pkl", "vecnormalize.pkl")) -> Path:
    """A run folder as an older pam-envs wrote it (pickles, model.zip), all of them malicious."""
    run, _ = ppo_run
    dest.mkdir()
    shutil.copy(run / "run.json", dest / "run.json")
    evil_model_zip(run / "model.zip", marker, dest / "model.zip")
    for name in files:
        (dest / name).write_bytes(evil_pickle(marker))
    return dest


def test_eval_refuses_an_old_folder_of_pickles_without_loading_them(ppo_run, tmp_path):
    marker = tmp_path / "marker"
    for files in (("checkpoint.pkl", "vecnormalize.pkl"), ("vecnormalize.pkl",), ("checkpoint.pkl",)):
        folder = legacy_rl_folder(ppo_run, tmp_path / "-".join(files), marker, files)
        code, _, err = cli(*eval_args(folder))
        one_error_line(code, err, str(folder), files[0], "pickle", "never read", "re-run it into a new folder",
                       "pam-envs train --env PAM/MuscleBench-v2 --algo ppo --seed 1 --budget 64")
    assert not marker.exists()


def test_eval_never_reads_model_zip(ppo_run, tmp_path):
    marker = tmp_path / "marker"
    # beside the data files, an evil model.zip is ignored: the same result, no code run
    folder = copy_run(ppo_run[0], tmp_path / "beside")
    evil_model_zip(ppo_run[0] / "model.zip", marker, folder / "model.zip")
    code, text, err = cli(*eval_args(folder))
    assert code == 0, err
    expected = json.loads(cli(*eval_args(ppo_run[0]))[1])
    assert json.loads(text) == expected
    # alone (an old folder without pickles), it is refused
    alone = legacy_rl_folder(ppo_run, tmp_path / "alone", marker, files=())
    code, _, err = cli(*eval_args(alone))
    one_error_line(code, err, "policy.pt: missing", "model.zip alone is not read")
    assert not marker.exists()
    # and the SB3 loader would have run it (the attack is real)
    import stable_baselines3 as sb3

    with contextlib.suppress(Exception):
        sb3.PPO.load(alone / "model.zip", device="cpu")
    assert marker.exists()


def replace_checkpoint_file(folder: Path, suffix: str, data: bytes, fix_digest: bool = True) -> None:
    """Put `data` in the latest checkpoint's .pt / .npz (with its sha256 updated, so the format
    check is what has to refuse it)."""
    meta = json.loads((folder / "checkpoint.json").read_text())
    name = f"checkpoint-{meta['chunk']}.{suffix}"
    (folder / name).write_bytes(data)
    if fix_digest:
        meta["sha256"][name] = sha256(data)
        (folder / "checkpoint.json").write_text(json.dumps(meta))


def torch_pickle(obj) -> bytes:
    buf = io.BytesIO()
    torch.save(obj, buf)
    return buf.getvalue()


def object_npz(marker) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, last_obs=np.array([Evil(marker)], dtype=object))
    return buf.getvalue()


def test_train_resume_refuses_malicious_checkpoints(ppo_run, tmp_path):
    run, args = ppo_run
    marker = tmp_path / "marker"
    cases = {
        "tensors": ("pt", torch_pickle({"params": Evil(marker)}), True, "refused by torch.load(weights_only=True)"),
        "arrays": ("npz", object_npz(marker), True, "not a plain .npz"),
        "altered": ("pt", torch_pickle({"params": {}}), False, "sha256 does not match"),
    }
    for name, (suffix, data, fix, message) in cases.items():
        folder = copy_run(run, tmp_path / name)
        (folder / "eval.json").unlink()
        replace_checkpoint_file(folder, suffix, data, fix)
        before = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}
        code, _, err = cli(*args, "--out", folder)
        one_error_line(code, err, str(folder), message)
        assert {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()} == before  # nothing written
    # old pickles: refused before anything is read
    folder = legacy_rl_folder(ppo_run, tmp_path / "legacy", marker)
    code, _, err = cli(*args, "--out", folder)
    one_error_line(code, err, "checkpoint.pkl and vecnormalize.pkl", "never read")
    assert sorted(p.name for p in folder.iterdir()) == ["checkpoint.pkl", "model.zip", "run.json", "vecnormalize.pkl"]
    assert not marker.exists()


def test_eval_refuses_a_policy_pt_that_is_a_pickle(ppo_run, tmp_path):
    marker = tmp_path / "marker"
    folder = copy_run(ppo_run[0], tmp_path / "evil")
    (folder / "policy.pt").write_bytes(torch_pickle(Evil(marker)))
    code, _, err = cli(*eval_args(folder))
    one_error_line(code, err, "policy.pt", "refused by torch.load(weights_only=True)")
    (folder / "policy.pt").write_bytes(torch_pickle({"not": torch.zeros(2)}))
    code, _, err = cli(*eval_args(folder))
    one_error_line(code, err, "policy.pt: does not fit the policy of run.json's config")
    assert not marker.exists()


def test_search_runs_refuse_pickles_and_resume_from_json(tmp_path):
    marker = tmp_path / "marker"
    config = tmp_path / "c.yml"
    config.write_text(yaml.safe_dump({"population": 3, "policy": "linear"}))
    args = ["train", "--env", BENCH, "--algo", "ga", "--budget", 2, "--seed", 0, "--config", config,
            "--env-kwargs", "max_episode_steps=20", "--eval-episodes", 1, "--quiet", "--workers", 1]
    code, _, err = cli(*args, "--out", tmp_path / "ga")
    assert code == 0, err
    state = json.loads((tmp_path / "ga" / "checkpoint.json").read_text())
    assert state["optimizer"]["generation"] == 2 and len(state["curve"]) == 2
    (tmp_path / "ga" / "checkpoint.pkl").write_bytes(evil_pickle(marker))
    code, _, err = cli(*args, "--out", tmp_path / "ga")
    one_error_line(code, err, "checkpoint.pkl", "never read")
    code, _, err = cli("eval", "--env", BENCH, "--agent", tmp_path / "ga", "--episodes", 1,
                       "--env-kwargs", "max_episode_steps=20")
    one_error_line(code, err, "checkpoint.pkl", "never read")
    (tmp_path / "ga" / "checkpoint.pkl").unlink()
    state["optimizer"]["population"] = [[1.0]]  # a checkpoint that does not fit the run
    (tmp_path / "ga" / "checkpoint.json").write_text(json.dumps(state))
    (tmp_path / "ga" / "eval.json").unlink()
    code, _, err = cli(*args, "--out", tmp_path / "ga")
    one_error_line(code, err, "checkpoint.json: does not fit this run", "population")
    assert not marker.exists()


def test_bench_refuses_a_malicious_run_folder_before_writing(ppo_run, tmp_path, monkeypatch):
    marker = tmp_path / "marker"
    preset = Preset("evil", seeds=(0,), eval_episodes=1, train=(("ppo", 64),), overrides={"ppo": PPO_TINY},
                    env_kwargs={"max_episode_steps": 40})
    monkeypatch.setattr("pam_envs.training.presets.PRESETS", {"evil": preset})
    out = tmp_path / "bench"
    run_dir = out / "PAM_MuscleBench-v2" / "ppo" / "seed0"
    identity = {"env_id": BENCH, "algo": "ppo", "seed": 0, "budget": 64, "env_kwargs": {"max_episode_steps": 40}}
    RunDir.create(run_dir, identity, load_config("ppo", BENCH) | PPO_TINY)
    for name in ("checkpoint.pkl", "vecnormalize.pkl"):
        (run_dir / name).write_bytes(evil_pickle(marker))
    evil_model_zip(ppo_run[0] / "model.zip", marker, run_dir / "model.zip")
    code, _, err = cli("bench", "--preset", "evil", "--env", BENCH, "--out", out, "--quiet", "--workers", 1)
    one_error_line(code, err, str(run_dir), "checkpoint.pkl and vecnormalize.pkl", "never read")
    assert not marker.exists()
    assert sorted(p.name for p in out.rglob("*") if p.is_file()) == sorted(
        ["run.json", "checkpoint.pkl", "vecnormalize.pkl", "model.zip"])  # no result written


# --- the CLI's one error path -------------------------------------------------------------------


def test_every_bad_input_is_one_line_and_exit_2_before_anything_is_written(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    marker = tmp_path / "marker"
    (tmp_path / "file").write_text("x")
    (tmp_path / "folder").mkdir()
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    bad_key = tmp_path / "bad_key.yml"
    bad_key.write_text(yaml.safe_dump({"populaton": 4}))
    bad_ppo = tmp_path / "bad_ppo.yml"
    bad_ppo.write_text(yaml.safe_dump({"n_step": 4}))
    seed_key = tmp_path / "seed.yml"
    seed_key.write_text(yaml.safe_dump({"seed": 4}))
    tagged = tmp_path / "tagged.yml"
    tagged.write_text(f"population: !!python/object/apply:os.system ['touch {marker}']\n")
    ev = ["eval", "--env", BENCH, "--agent", "random", "--env-kwargs", *SHORT]
    tr = ["train", "--env", BENCH, "--algo", "ga", "--env-kwargs", *SHORT]
    cases = [
        (ev + ["foo=1"], ["--env-kwargs", "unexpected keyword argument 'foo'"]),
        (ev + [f"x=!!python/object/apply:os.system ['touch {marker}']"], ["--env-kwargs x=", "not a plain YAML value"]),
        (ev + ["latency=0.002"], ["--env-kwargs", "latency (0.002 s) must be a whole number of control steps"]),
        (ev + ["oops"], ["--env-kwargs oops: takes KEY=VALUE pairs"]),
        (ev + ["--json", "folder"], ["--json folder: is a folder"]),
        (ev + ["--json", "file/out.json"], ["--json", "file is a file, not a folder"]),
        (ev + ["--video", "clip.avi"], ["--video clip.avi: must end in .gif or .mp4"]),
        (ev + ["--episodes", "0"], ["--episodes: must be in [1, 10000]"]),
        (ev + ["--workers", "0"], ["--workers: must be an integer >= 1"]),
        (["eval", "--env", "PAM/Nope-v1", "--agent", "random"], ["--env: unknown env id"]),
        (["eval", "--env", BENCH, "--agent", "baseline:nope"], ["--agent", "no baseline"]),
        (["eval", "--env", BENCH, "--agent", "/no/such/run"], ["--agent /no/such/run: does not exist"]),
        (["eval", "--env", BENCH, "--agent", "folder"], ["folder: no run.json"]),
        (tr + ["--budget", "1", "--out", "file"], ["--out file: is a file, not a run folder"]),
        (tr + ["--budget", "1", "--out", "other"], ["--out other: the folder is not empty and holds no run.json"]),
        (tr + ["--budget", "0", "--out", "x"], ["--budget: must be an integer >= 1 (generations), got 0"]),
        (tr + ["--budget", "1", "--eval-episodes", "0", "--out", "x"], ["--eval-episodes: must be an integer >= 1"]),
        (tr + ["--budget", "1", "--workers", "0", "--out", "x"], ["--workers: must be an integer >= 1"]),
        (tr + ["--budget", "1", "--seed", "-1", "--out", "x"], ["--seed: must be an integer >= 0"]),
        (tr + ["--budget", "1", "--config", bad_key, "--out", "x"], ["--config: ga has no setting 'populaton'"]),
        (tr + ["--budget", "1", "--config", tagged, "--out", "x"], ["--config", "not plain YAML"]),
        (tr + ["--budget", "1", "--config", "/no/file.yml", "--out", "x"], ["--config /no/file.yml: no such file"]),
        (tr + ["--budget", "1", "--env-kwargs", "foo=1", "--out", "x"], ["--env-kwargs", "'foo'"]),
        (["train", "--env", BENCH, "--algo", "ppo", "--budget", "64", "--config", bad_ppo, "--out", "x"],
         ["--config: ppo rejects the config", "n_step"]),
        (["train", "--env", BENCH, "--algo", "ppo", "--budget", "64", "--config", seed_key, "--out", "x"],
         ["--config: seed cannot be set in a config"]),
        (["train", "--env", "PAM/Nope-v1", "--algo", "ppo", "--budget", "1", "--out", "x"], ["unknown env id"]),
        (["train", "--env", BENCH, "--algo", "ppo", "--budget", "lots", "--out", "x"],
         ["argument --budget: invalid int value: 'lots'"]),
        (["train", "--env", BENCH, "--algo", "nope", "--budget", "1", "--out", "x"], ["argument --algo"]),
        (["bench", "--preset", "huge"], ["--preset: must be one of"]),
        (["bench", "--out", "file"], ["--out file: is a file"]),
        (["bench", "--workers", "0"], ["--workers: must be an integer >= 1"]),
        (["bench", "--env", "PAM/Nope-v1"], ["--env: 'PAM/Nope-v1' is not an available env"]),
    ]
    before = sorted(str(p) for p in tmp_path.rglob("*"))
    for args, fragments in cases:
        code, out, err = cli(*args)
        one_error_line(code, err, *fragments)
        assert out == ""
    assert sorted(str(p) for p in tmp_path.rglob("*")) == before  # no folder, no file, no run.json
    assert (tmp_path / "other" / "notes.txt").read_text() == "mine"
    assert not marker.exists()


def test_a_corrected_command_runs_after_a_rejected_one(tmp_path):
    # `--budget 0` writes nothing, so the corrected command does not find "a different run".
    args = ["train", "--env", BENCH, "--algo", "ga", "--env-kwargs", "max_episode_steps=10", "--eval-episodes", 1,
            "--quiet", "--workers", 1, "--out", tmp_path / "run"]
    config = tmp_path / "c.yml"
    config.write_text(yaml.safe_dump({"population": 2, "policy": "linear"}))
    code, _, err = cli(*args, "--budget", 0, "--config", config)
    one_error_line(code, err, "--budget")
    code, _, err = cli(*args, "--budget", 1, "--config", config)
    assert code == 0, err
    code, _, err = cli(*args, "--budget", 2, "--config", config)  # another budget: another run
    one_error_line(code, err, "holds a different run")


def test_run_json_without_its_keys_names_what_is_missing(ppo_run, tmp_path):
    folder = copy_run(ppo_run[0], tmp_path / "run")
    meta = json.loads((folder / "run.json").read_text())
    del meta["env_id"]
    (folder / "run.json").write_text(json.dumps(meta))
    code, _, err = cli(*eval_args(folder))
    one_error_line(code, err, "run.json: has no 'env_id'")
    (folder / "run.json").write_text("{not json")
    code, _, err = cli(*eval_args(folder))
    one_error_line(code, err, "run.json: not a JSON file")


def test_ctrl_c_exits_130_and_says_how_to_resume(tmp_path, monkeypatch):
    from pam_envs.training import search

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr("pam_envs.training.evaluate.evaluate", interrupted)
    code, _, err = cli("eval", "--env", BENCH, "--agent", "random", "--episodes", 1)
    assert code == 130 and err.strip() == "pam-envs: interrupted"
    monkeypatch.setattr(search, "evaluate_population", interrupted)
    config = tmp_path / "c.yml"
    config.write_text(yaml.safe_dump({"population": 2, "policy": "linear"}))
    args = ["train", "--env", BENCH, "--algo", "cmaes", "--budget", 2, "--config", config,
            "--env-kwargs", "max_episode_steps=10", "--quiet", "--workers", 1, "--out", tmp_path / "my run"]
    code, _, err = cli(*args)
    assert code == 130
    line = err.strip().splitlines()[-1]
    assert line.startswith(f"pam-envs: interrupted; the run in {tmp_path / 'my run'} keeps its last checkpoint")
    assert line.endswith("pam-envs " + " ".join(map(str, args[:-1])) + f" '{tmp_path / 'my run'}'")
