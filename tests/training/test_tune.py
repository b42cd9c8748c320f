"""`pam_envs.training.tune`: Optuna trials on training seeds only, resumable to the same result."""

import json

import pytest

pytest.importorskip("optuna")

from pam_envs.training.evaluate import EVAL_SEED_BASE, MAX_EPISODES, eval_seeds  # noqa: E402
from pam_envs.training.train import load_config  # noqa: E402
from pam_envs.training.tune import to_config, tune, tuning_seeds  # noqa: E402
from tests.training.cli_helpers import cli, one_error_line  # noqa: E402

ENV = "PAM/MuscleBench-v2"
SHORT = {"max_episode_steps": 40}
BASE = {"policy": "MlpPolicy", "n_envs": 4, "nthread": 1, "normalize": {"norm_obs": True, "norm_reward": True}}


def run(out, trials):
    return tune(ENV, "ppo", trials, 512, out, seed=1, episodes=2, env_kwargs=SHORT, config=BASE, progress=False)


def test_tuning_seeds_are_never_evaluation_seeds():
    seeds = tuning_seeds(MAX_EPISODES)
    assert max(seeds) < EVAL_SEED_BASE and len(set(seeds)) == len(seeds)
    assert not set(seeds) & {s for seed in range(20) for s in eval_seeds(seed, MAX_EPISODES)}


def test_an_interrupted_tuning_resumes_to_the_same_trials(tmp_path):
    """Three trials in one go equal two, then a restart asked for three: the same settings and
    scores (trial k's sampler is seeded by its number over the trials before it)."""
    whole = run(tmp_path / "whole", 3)
    run(tmp_path / "parts", 2)
    resumed = run(tmp_path / "parts", 3)
    assert resumed["trials"] == whole["trials"]
    assert len({json.dumps(t["params"], sort_keys=True) for t in whole["trials"]}) == 3  # they differ


def test_best_yml_is_a_config_of_the_best_trial(tmp_path):
    state = run(tmp_path / "t", 2)
    best = max(state["trials"], key=lambda t: t["score"])
    assert state["best"] == best
    config = load_config("ppo", ENV, tmp_path / "t" / "best.yml")
    assert {k: config[k] for k in to_config(best["params"])} == to_config(best["params"])


@pytest.mark.parametrize(
    "kwargs, flag",
    [
        ({"algo": "ga"}, "--algo"),
        ({"trials": 0}, "--trials"),
        ({"episodes": 0}, "--episodes"),
        ({"budget": 0}, "--budget"),
    ],
)
def test_bad_arguments_name_the_flag_and_write_nothing(tmp_path, kwargs, flag):
    args = {"env_id": ENV, "algo": "ppo", "trials": 1, "budget": 512, "out": tmp_path / "t"} | kwargs
    with pytest.raises(ValueError, match=flag):
        tune(**args, env_kwargs=SHORT, config=BASE, progress=False)
    assert not (tmp_path / "t").exists()


def test_a_foreign_folder_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="no tuning.json"):
        run(tmp_path, 1)
    first = run(tmp_path / "t", 1)
    with pytest.raises(ValueError, match="another tuning"):
        tune(ENV, "ppo", 1, 1024, tmp_path / "t", seed=1, episodes=2, env_kwargs=SHORT, config=BASE, progress=False)
    assert run(tmp_path / "t", 1) == first


def test_the_cli_tunes_and_its_bad_input_is_one_line(tmp_path):
    config = tmp_path / "base.yml"
    config.write_text("n_envs: 4\nnthread: 1\n")
    args = ["tune", "--env", ENV, "--algo", "ppo", "--budget", 512, "--episodes", 2, "--config", config,
            "--env-kwargs", "max_episode_steps=40", "--quiet"]
    code, _, err = cli(*args, "--trials", 0, "--out", tmp_path / "bad")
    one_error_line(code, err, "--trials")
    assert not (tmp_path / "bad").exists()
    code, out, _ = cli(*args, "--trials", 2, "--out", tmp_path / "t")
    assert code == 0 and "best.yml" in out
    assert len(json.loads((tmp_path / "t" / "tuning.json").read_text())["trials"]) == 2
