"""`pam-envs export` and `eval --agent EXPORT`: the policy as data, reproduced exactly.

A tiny PPO run (VecNormalize on) and a tiny CMA-ES run of WristOrthosis (pressure mode) are
exported; evaluating the export with the command its model card gives reproduces the run's
eval.json bit for bit. A pickle put in place of the weights is never executed; every bad input
is one line, exit 2, nothing written.
"""

import io
import json
import pickle
import shlex
import shutil
from pathlib import Path

import pytest
import torch
import yaml

from pam_envs import ENV_IDS
from pam_envs.training.runs import sha256
from tests.training.cli_helpers import Evil, cli, one_error_line

BENCH = next(env_id for env_id in ENV_IDS if env_id.startswith("PAM/WristOrthosis-"))
SHORT = ["max_episode_steps=30", "action_mode=pressure"]
CONFIGS = {
    "ppo": ({"n_envs": 2, "n_steps": 16, "batch_size": 16, "n_epochs": 1, "checkpoint_every": 32}, 64),
    "cmaes": ({"population": 3}, 1),
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """algo -> a finished tiny run folder (seed 3, 3 evaluation episodes)."""
    root = tmp_path_factory.mktemp("runs")
    out = {}
    for algo, (config, budget) in CONFIGS.items():
        path = root / f"{algo}.yml"
        path.write_text(yaml.safe_dump(config))
        code, _, err = cli("train", "--env", BENCH, "--algo", algo, "--budget", budget, "--seed", 3, "--config", path,
                           "--env-kwargs", *SHORT, "--eval-episodes", 3, "--quiet", "--workers", 1,
                           "--out", root / algo)
        assert code == 0, err
        out[algo] = root / algo
    return out


@pytest.fixture(scope="module")
def exports(runs, tmp_path_factory):
    root = tmp_path_factory.mktemp("exports")
    out = {}
    for algo, run in runs.items():
        code, _, err = cli("export", run, "--out", root / algo)
        assert code == 0, err
        out[algo] = root / algo
    return out


def eval_json_of(command: str, path: Path) -> dict:
    """Run the model card's `pam-envs eval ...` command with --json `path`; the result."""
    words = shlex.split(command)
    assert words[:2] == ["pam-envs", "eval"]
    code, _, err = cli(*words[1:], "--json", path, "--workers", 1)
    assert code == 0, err
    return json.loads(path.read_text())


@pytest.mark.parametrize("algo", ["ppo", "cmaes"])
def test_the_exported_policy_reproduces_the_runs_evaluation_bit_for_bit(runs, exports, tmp_path, algo):
    folder = exports[algo]
    policy = {"ppo": {"policy.pt", "vecnormalize.json"}, "cmaes": {"policy.json"}}[algo]
    assert {p.name for p in folder.iterdir()} == policy | {
        "run.json", "config.yml", "env_spec.json", "eval.json", "export.json", "README.md"}
    assert not any(p.suffix in (".pkl", ".zip") for p in folder.iterdir())
    manifest = json.loads((folder / "export.json").read_text())
    saved = json.loads((runs[algo] / "eval.json").read_text())
    result = eval_json_of(manifest["eval_command"], tmp_path / "e.json")
    assert result["agent"] == str(folder)
    same = {k: v for k, v in result.items() if k != "agent"}
    assert json.dumps(same, sort_keys=True) == json.dumps({k: saved[k] for k in same}, sort_keys=True)
    assert len(set(result["returns"])) == 3  # three different episodes, each reproduced
    # the spec is the env's own, with the run's kwargs
    spec = json.loads((folder / "env_spec.json").read_text())
    assert spec["id"] == BENCH and spec["max_episode_steps"] == 30 and spec["kwargs"] == {"action_mode": "pressure"}
    config = json.loads((folder / "run.json").read_text())["config"]
    assert yaml.safe_load((folder / "config.yml").read_text()) == config
    if algo == "ppo":  # the weights are the run's, loadable as plain tensors
        a, b = (torch.load(d / "policy.pt", weights_only=True) for d in (runs[algo], folder))
        assert all(torch.equal(a[k], b[k]) for k in a)


def test_eval_takes_the_env_of_an_exported_folder(exports, tmp_path):
    folder = exports["cmaes"]
    command = json.loads((folder / "export.json").read_text())["eval_command"]
    words = shlex.split(command)
    i = words.index("--env")
    without = shlex.join(words[:i] + words[i + 2:])
    assert eval_json_of(without, tmp_path / "a.json") == eval_json_of(command, tmp_path / "b.json")
    code, _, err = cli("eval", "--agent", "random")
    one_error_line(code, err, "--env: required with --agent random")


def front_matter(text: str) -> dict:
    assert text.startswith("---\n")
    return yaml.safe_load(text.split("---\n")[1])


def test_the_model_card_has_hugging_faces_sb3_metadata(runs, exports):
    folder = exports["ppo"]
    card = (folder / "README.md").read_text()
    meta = front_matter(card)
    saved = json.loads((runs["ppo"] / "eval.json").read_text())
    assert meta["library_name"] == "stable-baselines3"
    assert {BENCH, "reinforcement-learning", "stable-baselines3"} <= set(meta["tags"])
    result = meta["model-index"][0]["results"][0]
    assert meta["model-index"][0]["name"] == "PPO"
    assert result["dataset"] == {"name": BENCH, "type": BENCH}
    metrics = {m["name"]: m["value"] for m in result["metrics"]}
    assert metrics.pop("mean_reward") == f"{saved['mean_return']:.2f} +/- {saved['std_return']:.2f}"
    assert metrics == pytest.approx(saved["metrics"], rel=1e-3)
    command = json.loads((folder / "export.json").read_text())["eval_command"]
    assert f"```bash\n{command}\n```" in card
    # a search's card names pam-envs, not SB3, as its library
    assert front_matter((exports["cmaes"] / "README.md").read_text())["library_name"] == "pam-envs"


def torch_pickle(obj) -> bytes:
    buf = io.BytesIO()
    torch.save(obj, buf)
    return buf.getvalue()


def test_a_pickle_in_place_of_the_weights_is_never_run(exports, tmp_path):
    marker = tmp_path / "marker"
    folder = tmp_path / "evil"
    shutil.copytree(exports["ppo"], folder)
    args = ["eval", "--agent", folder, "--episodes", 1, "--env-kwargs", *SHORT, "--workers", 1]
    evil = torch_pickle(Evil(marker))
    (folder / "policy.pt").write_bytes(evil)
    code, _, err = cli(*args)
    one_error_line(code, err, "policy.pt", "sha256 does not match export.json")
    manifest = json.loads((folder / "export.json").read_text())  # the attacker fixes the digest too
    manifest["sha256"]["policy.pt"] = sha256(evil)
    (folder / "export.json").write_text(json.dumps(manifest))
    code, _, err = cli(*args)
    one_error_line(code, err, "policy.pt", "refused by torch.load(weights_only=True)")
    (folder / "vecnormalize.pkl").write_bytes(pickle.dumps(Evil(marker)))  # an old-style pickle beside it
    code, _, err = cli(*args)
    one_error_line(code, err, "vecnormalize.pkl", "never read")
    assert not marker.exists()


def test_exporting_a_run_holding_a_pickle_refuses_it_unread(runs, tmp_path):
    marker = tmp_path / "marker"
    run = tmp_path / "run"
    shutil.copytree(runs["ppo"], run)
    (run / "checkpoint.pkl").write_bytes(pickle.dumps(Evil(marker)))
    code, _, err = cli("export", run, "--out", tmp_path / "x")
    one_error_line(code, err, "checkpoint.pkl", "never read")
    assert not marker.exists() and not (tmp_path / "x").exists()


def test_bad_export_inputs_are_one_line_before_anything_is_written(runs, tmp_path):
    unfinished = tmp_path / "unfinished"
    shutil.copytree(runs["cmaes"], unfinished)
    (unfinished / "eval.json").unlink()
    baseline = tmp_path / "baseline" / "seed0"
    baseline.mkdir(parents=True)
    (baseline / "eval.json").write_text(json.dumps({"agent": "baseline:model_based_pd"}))
    full = tmp_path / "full"
    full.mkdir()
    (full / "keep.txt").write_text("mine")
    a_file = tmp_path / "file"
    a_file.write_text("")
    cases = [
        ((tmp_path / "nope", tmp_path / "x"), ("RUN_DIR", "does not exist")),
        ((a_file, tmp_path / "x"), ("RUN_DIR", "is a file")),
        ((baseline, tmp_path / "x"), ("no run.json", "no trained policy")),
        ((unfinished, tmp_path / "x"), ("eval.json: missing",)),
        ((runs["cmaes"], full), ("--out", "not empty")),
        ((runs["cmaes"], a_file), ("--out", "is a file")),
    ]
    for (run, out), fragments in cases:
        before = sorted(p.name for p in tmp_path.iterdir())
        code, _, err = cli("export", run, "--out", out)
        one_error_line(code, err, str(run if "--out" not in fragments else out), *fragments)
        assert sorted(p.name for p in tmp_path.iterdir()) == before  # no folder, no temporary left
    assert [p.name for p in full.iterdir()] == ["keep.txt"]
    code, _, err = cli("export", runs["cmaes"])
    one_error_line(code, err, "--out")
