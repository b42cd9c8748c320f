"""The one evaluator, run folders and parametric policies, on the registered envs."""

import json
import os

import numpy as np
import pytest

from pam_envs.training.agents import baseline_names
from pam_envs.training.evaluate import (EVAL_SEED_BASE, available_env_ids, eval_seeds, evaluate, make_env,
                                        mean_ci95, train_seed)
from pam_envs.training.parametric import Target, default_target, linear_target
from pam_envs.training.runs import RunDir, atomic_write_json

BENCH = "PAM/MuscleBench-v2"
ENV_IDS = available_env_ids()
SHORT = {"max_episode_steps": 60}  # gym.make's own argument: short episodes keep the suite fast


def test_ci95_uses_student_t():
    mean, std, ci = mean_ci95([1.0, 2.0, 3.0])
    assert (mean, std) == (2.0, 1.0)
    assert ci == pytest.approx(4.303 / np.sqrt(3))  # t(0.975, df=2) = 4.303
    assert mean_ci95([5.0])[2] == 0.0


def test_evaluation_seeds_are_disjoint_from_training_seeds():
    evals = {s for seed in range(50) for s in eval_seeds(seed, 100)}
    trains = {train_seed(seed, k) for seed in range(50) for k in range(2000)}
    assert not evals & trains
    assert min(evals) >= EVAL_SEED_BASE > max(trains)
    assert len(evals) == 50 * 100  # distinct per (seed, episode)
    with pytest.raises(ValueError, match="episodes"):
        eval_seeds(0, 0)


def test_muscle_bench_is_registered():
    assert BENCH in ENV_IDS


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_evaluate_reports_metrics_of_every_episode_and_is_reproducible(env_id):
    a = evaluate(env_id, "random", episodes=2, seed=1, workers=1, env_kwargs=SHORT, trajectory=True)
    assert a["episodes"] == 2 and len(a["per_episode"]) == len(a["returns"]) == 2
    assert a["mean_return"] == pytest.approx(np.mean(a["returns"]))
    assert a["std_return"] == pytest.approx(np.std(a["returns"], ddof=1))
    for name, value in a["metrics"].items():
        assert value == pytest.approx(np.mean([ep[name] for ep in a["per_episode"]]), nan_ok=True)
    env = make_env(env_id)
    assert a["sim_time"] == pytest.approx(sum(a["lengths"]) * env.unwrapped.dt)
    b = evaluate(env_id, "random", episodes=2, seed=1, workers=1, env_kwargs=SHORT, trajectory=True)
    assert a["returns"] == b["returns"] and a["trajectory"] == b["trajectory"]
    c = evaluate(env_id, "random", episodes=2, seed=2, workers=1, env_kwargs=SHORT, trajectory=True)
    assert a["trajectory"]["observation"] != c["trajectory"]["observation"]
    assert len(a["trajectory"]["action"]) == a["lengths"][0]


def test_results_do_not_depend_on_the_number_of_threads():
    one = evaluate(BENCH, "random", episodes=3, seed=0, workers=1, env_kwargs=SHORT)
    two = evaluate(BENCH, "random", episodes=3, seed=0, workers=2, env_kwargs=SHORT)
    assert one["returns"] == two["returns"] and one["per_episode"] == two["per_episode"]


def test_paper_controller_beats_random_on_the_bench():
    # Model-inverse pressure control of the bench muscle tracks force far better than random valves.
    base = evaluate(BENCH, "baseline:model_inverse", episodes=2, seed=0, workers=2)
    rand = evaluate(BENCH, "random", episodes=2, seed=0, workers=2)
    assert base["metrics"]["force_rmse_n"] < 0.5 * rand["metrics"]["force_rmse_n"]
    assert base["mean_return"] > rand["mean_return"]


def test_env_kwargs_reach_gym_make():
    default = evaluate(BENCH, "baseline:model_inverse", episodes=1, seed=0, workers=1, env_kwargs=SHORT)
    chou = evaluate(BENCH, "baseline:model_inverse", episodes=1, seed=0, workers=1,
                    env_kwargs=SHORT | {"force_law": "chou"})
    assert chou["env_kwargs"] == SHORT | {"force_law": "chou"} and chou["lengths"] == [60]
    assert chou["returns"] != default["returns"]


def test_unknown_ids_and_agents_are_clear_errors():
    with pytest.raises(ValueError, match="unknown env id"):
        evaluate("PAM/Nope-v1", "random", episodes=1)
    with pytest.raises(ValueError, match="no baseline"):
        evaluate(BENCH, "baseline:nope", episodes=1, workers=1)
    with pytest.raises(ValueError, match="does not exist"):
        evaluate(BENCH, "/no/such/run", episodes=1, workers=1)


def test_default_target_is_the_baseline_with_genes_and_the_linear_policy_is_bounded():
    env = make_env(BENCH)
    assert default_target(BENCH, env, seed=0).baseline == "model_inverse"  # its feedback gain is a gene
    target = linear_target(BENCH, None, seed=0)
    genome = target.genome(env)
    obs, _ = env.reset(seed=0)
    zero = target.policy(env, genome.x0).predict(obs)[0]
    np.testing.assert_array_equal(zero, 0.0)
    x = genome.x0.copy()
    x[-1] = 10.0  # the bias: tanh(10) ~ 1, inside the action Box
    act = target.policy(env, x).predict(obs)[0]
    assert act.shape == env.action_space.shape and 0.999 < act[0] <= 1.0


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_optimizable_baselines_round_trip_their_genes(env_id):
    # The protocol of pam_envs.training.parametric: genes inside bounds, on the grid, round-trip.
    env = make_env(env_id)
    for name in baseline_names(env_id):
        try:
            target = Target(env_id, name)
            genome = target.genome(env)
        except (AttributeError, TypeError):
            continue  # not optimizable: these envs use the linear policy
        x = genome.sample(np.random.default_rng(0))
        assert np.all(genome.low <= x) and np.all(x <= genome.high)
        np.testing.assert_allclose(genome.snap(x), x)
        policy = target.policy(env, x)
        np.testing.assert_allclose(policy.params.to_vector(), x)


def test_run_folder_writes_atomically_and_refuses_another_run(tmp_path):
    ident = {"env_id": BENCH, "algo": "ga", "seed": 0, "budget": 1, "env_kwargs": {}}
    run = RunDir.create(tmp_path / "r", ident, {"population": 4})
    meta = run.meta
    assert meta["versions"]["numpy"] == np.__version__ and "git_revision" in meta and "command" in meta
    RunDir.create(tmp_path / "r", ident, {"population": 4})  # same run: resumes
    with pytest.raises(ValueError, match="different run"):
        RunDir.create(tmp_path / "r", ident | {"seed": 1}, {"population": 4})
    atomic_write_json(run.file("x.json"), {"a": np.float64(1.5)})
    assert json.loads(run.file("x.json").read_text()) == {"a": 1.5}
    assert not [f for f in os.listdir(run.path) if f.endswith(".tmp")]
    run.write_curve([{"generation": 1, "best_fitness": 0.5}])
    assert run.read_curve() == [{"generation": 1.0, "best_fitness": 0.5}]


def test_on_step_sees_each_counted_step_once_and_its_rewards_sum_to_the_returns():
    """`on_step`'s view agrees with the runner's results: numbered steps, counted rewards summing
    to each episode's return, each world's counted episode ending once."""
    from pam_envs.training.agents import load_agent
    from pam_envs.training.evaluate import make_vec, run_episodes

    venv = make_vec(BENCH, 3)
    steps = []
    results = run_episodes(venv, load_agent("random", BENCH, venv), [4, 5, 6], on_step=steps.append)
    counted = np.sum([np.where(s.active, s.reward, 0.0) for s in steps], axis=0)
    np.testing.assert_allclose(counted, [r["return"] for r in results], rtol=1e-12)
    assert [s.index for s in steps] == list(range(1, len(steps) + 1))
    ended = np.sum([s.done for s in steps], axis=0)
    assert ended.tolist() == [1, 1, 1]  # each world's counted episode ends exactly once
    assert steps[-1].done.any() and not (steps[-1].active & ~steps[-1].done).any()


def test_wall_time_accumulates_over_sessions_at_each_checkpoint(tmp_path):
    run = RunDir(tmp_path)
    run.record_wall_time(100, 2.5)
    RunDir(tmp_path).record_wall_time(200, 1.0)  # a resumed session adds to what was recorded
    assert RunDir(tmp_path).read_wall_times() == [
        {"env_steps": 100.0, "wall_time_s": 2.5}, {"env_steps": 200.0, "wall_time_s": 3.5}]
    assert RunDir(tmp_path / "none").read_wall_times() == []
