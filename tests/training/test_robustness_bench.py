"""The bench's robustness track: every agent but `random` evaluated under every variant of its env
on its own evaluation seeds, as resumable jobs, and the leaderboard's table and heat map."""

import json
import math
import shutil

import numpy as np
import pytest

from pam_envs.training.bench import bench, jobs, robustness_jobs, robustness_path
from pam_envs.training.evaluate import eval_seeds
from pam_envs.training.leaderboard import relative_to_nominal, slug
from pam_envs.training.presets import PRESETS, Preset, Trained
from pam_envs.training.variants import METRICS, NAMES, env_variants

BENCH = "PAM/MuscleBench-v2"
PRESET = Preset(
    "robust",
    seeds=(0, 1),
    eval_episodes=1,
    train=(("cmaes", 1),),
    overrides={"cmaes": {"population": 3}},
    env_kwargs={"max_episode_steps": 40},
    robustness_seeds=(1,),
)
AGENTS = ("baseline:model_inverse", "cmaes")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    return out, bench(PRESET, out, [BENCH], workers=2, progress=False)


def test_every_agent_but_random_is_evaluated_under_every_variant_with_its_own_seeds(run):
    out, _ = run
    variants = [v for v in env_variants(BENCH) if v != "nominal"]
    for label in AGENTS:
        for variant in variants:
            result = json.loads(robustness_path(out, BENCH, label, 1, variant).read_text())
            assert result["env_kwargs"] == {"max_episode_steps": 40} | env_variants(BENCH)[variant]
            assert result["eval_seeds"] == eval_seeds(1, 1)  # the agent's own evaluation seeds
            assert (result["label"], result["variant"], result["seed"]) == (label, variant, 1)
    assert not (out / slug(BENCH) / "robustness" / "random").exists()
    assert not (out / slug(BENCH) / "robustness" / slug(AGENTS[0]) / "seed0").exists()  # not a robustness seed
    assert not list(out.glob("**/load.json"))  # the bench muscle has no load variant


def test_the_nominal_variant_is_the_agents_own_evaluation(run):
    out, _ = run
    board = json.loads((out / "leaderboard.json").read_text())["robustness"][BENCH]
    metric = METRICS[BENCH][0]
    for label in AGENTS:
        folder = "cmaes" if label == "cmaes" else slug(label)
        own = json.loads((out / slug(BENCH) / folder / "seed1" / "eval.json").read_text())
        assert board[label]["nominal"] == own["metrics"][metric]
        drift = json.loads(robustness_path(out, BENCH, label, 1, "drift").read_text())
        assert board[label]["drift"] == drift["metrics"][metric]
        assert board[label]["load"] is None


def test_the_leaderboard_shows_the_variants_the_robustness_table_and_the_heat_map(run):
    out, text = run
    assert "| variant | MuscleBench-v2 |" in text
    assert "| supply_-20% | supply_scale=0.8 |" in text
    section = text.split(f"## {BENCH}")[1]
    header = "| agent | " + " | ".join(NAMES) + " |"
    assert header in section
    rows = section.split(header)[1].strip().splitlines()[1:3]
    assert sorted(row.split("|")[1].strip() for row in rows) == sorted(AGENTS)
    for row in rows:
        cells = [c.strip() for c in row.split("|")[2:-1]]
        assert cells[NAMES.index("load")] == "-" and "-" not in cells[: NAMES.index("load")]
    png = out / "leaderboard-plots" / f"{slug(BENCH)}-robustness.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f'src="leaderboard-plots/{png.name}"' in (out / "leaderboard.html").read_text()


def test_robustness_jobs_resume_only_what_is_missing(run):
    out, _ = run
    assert jobs(PRESET, out, [BENCH]) == [] and robustness_jobs(PRESET, out, [BENCH], trained=True) == []
    target = robustness_path(out, BENCH, "cmaes", 1, "drift")
    saved = target.read_text()
    target.unlink()
    left = robustness_jobs(PRESET, out, [BENCH], trained=True)
    assert [(args[2], args[5]) for _, args in left] == [("cmaes", "drift")]
    assert jobs(PRESET, out, [BENCH]) == []  # it waits for nothing but is not a first-phase job
    fn, args = left[0]
    fn(*args)
    assert json.loads(target.read_text()) | {"versions": None} == json.loads(saved) | {"versions": None}
    shutil.rmtree(target.parent.parent)
    assert len(robustness_jobs(PRESET, out, [BENCH], trained=True)) == len(env_variants(BENCH)) - 1


def test_relative_to_nominal_is_oriented_so_that_above_one_is_better():
    values = {"a": {name: None for name in NAMES} | {"nominal": 2.0, "drift": 4.0, "noise_x2": 0.0}}
    lower = relative_to_nominal(values, higher_is_better=False)[0]
    higher = relative_to_nominal(values, higher_is_better=True)[0]
    assert lower[NAMES.index("nominal")] == higher[NAMES.index("nominal")] == 1.0
    assert lower[NAMES.index("drift")] == 0.5 and higher[NAMES.index("drift")] == 2.0
    assert math.isnan(lower[NAMES.index("noise_x2")]) and higher[NAMES.index("noise_x2")] == 0.0
    assert np.isnan(lower[NAMES.index("load")])


def test_the_presets_robustness_seeds_are_among_their_seeds():
    assert PRESETS["quick"].robustness_seeds == (0,)
    assert PRESETS["full"].robustness_seeds == PRESETS["full"].seeds
    with pytest.raises(ValueError, match=r"robustness_seeds: \[3\] are not among the preset's seeds \[0, 1\]"):
        Preset("bad", seeds=(0, 1), eval_episodes=1, train=(), robustness_seeds=(3,))


@pytest.mark.slow
def test_ray_runs_the_robustness_jobs_with_the_local_results_bit_for_bit(tmp_path):
    ray = pytest.importorskip("ray", reason="needs Ray (the ray extra): pip install 'pam-envs[ray]'")
    out = tmp_path / "bench"
    bench(PRESET, out, [BENCH], workers=1, progress=False)
    local = {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.glob("*/robustness/*/seed*/*.json"))}
    out.rename(tmp_path / "local")  # the same --out path: the trained agents' paths in the results agree
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        bench(PRESET, out, [BENCH], progress=False, backend="ray")
    finally:
        ray.shutdown()
    assert len(local) == len(AGENTS) * (len(env_variants(BENCH)) - 1)
    assert {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.glob("*/robustness/*/seed*/*.json"))} == local


DR_PRESET = Preset(
    "dr",
    seeds=(0,),
    eval_episodes=1,
    train=(("ppo", 64), Trained("ppo", 64, "ppo_dr", {"randomize": 0.1})),
    overrides={"ppo": {"n_envs": 2, "n_steps": 16, "batch_size": 16, "n_epochs": 1, "checkpoint_every": 32}},
    env_kwargs={"max_episode_steps": 40},
    robustness_seeds=(0,),
)


def test_a_row_trained_with_domain_randomization_is_evaluated_on_the_nominal_env(tmp_path):
    """`train_kwargs` apply while the row trains only: its run records them, its evaluation and
    robustness jobs use the preset's kwargs, and it is a row of its own beside the nominal one."""
    text = bench(DR_PRESET, tmp_path, [BENCH], workers=2, progress=False)
    assert "| ppo_dr (trained with randomize=0.1) |" in text
    folder = tmp_path / slug(BENCH) / "ppo_dr" / "seed0"
    assert json.loads((folder / "run.json").read_text())["env_kwargs"] == {"max_episode_steps": 40, "randomize": 0.1}
    own = json.loads((folder / "eval.json").read_text())
    assert own["env_kwargs"] == {"max_episode_steps": 40} and own["label"] == "ppo_dr"
    drift = json.loads(robustness_path(tmp_path, BENCH, "ppo_dr", 0, "drift").read_text())
    assert drift["env_kwargs"] == {"max_episode_steps": 40, "drift": env_variants(BENCH)["drift"]["drift"]}
    board = json.loads((tmp_path / "leaderboard.json").read_text())
    assert {"ppo", "ppo_dr"} <= set(board["robustness"][BENCH])
    nominal = json.loads((tmp_path / slug(BENCH) / "ppo" / "seed0" / "eval.json").read_text())
    assert nominal["per_episode"] != own["per_episode"]  # trained on other worlds: another policy


def test_preset_rows_need_their_own_labels_and_bench_names_them():
    with pytest.raises(ValueError, match="own label"):
        Preset("twice", seeds=(0,), eval_episodes=1, train=(("ppo", 64), ("ppo", 128)))
    assert [row.label for row in PRESETS["full"].train] == [
        "ga", "ga_10x", "cmaes", "cmaes_10x", "ppo", "sac", "ppo_dr"
    ]
    with pytest.raises(ValueError, match="--train: 'ppo_x'"):
        PRESETS["full"].row("ppo_x")


def test_a_row_trains_an_env_of_its_own_budget_for_that_budget(tmp_path):
    """`Trained.budgets`: the env listed trains for its budget, every other for the row's."""
    row = Trained("ppo", 64, budgets={BENCH: 96})
    assert row.budget_for(BENCH) == 96 and row.budget_for("PAM/Other-v0") == 64
    preset = Preset(
        "budgets",
        seeds=(0,),
        eval_episodes=1,
        train=(row,),
        overrides=DR_PRESET.overrides,
        env_kwargs={"max_episode_steps": 40},
    )
    bench(preset, tmp_path, [BENCH], workers=1, progress=False)
    folder = tmp_path / slug(BENCH) / "ppo" / "seed0"
    assert json.loads((folder / "run.json").read_text())["budget"] == 96
    assert json.loads((folder / "eval.json").read_text())["train_env_steps"] >= 96
