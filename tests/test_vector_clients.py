"""Real clients of the batched envs: Gymnasium's vector wrappers, SB3's VecEnv contract, PPO and
SAC `learn()`, `evaluate_policy` with the papers' baselines."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers.vector import RecordEpisodeStatistics
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import VecNormalize

import pam_envs
from pam_envs.baselines import make_baseline
from pam_envs.sb3 import make_vec_env

BENCH = "PAM/MuscleBench-v2"


def test_record_episode_statistics_counts_same_step_autoresets():
    envs = RecordEpisodeStatistics(gym.make_vec(BENCH, num_envs=3, vectorization_mode="vector_entry_point",
                                                max_episode_steps=25, nthread=1))
    envs.reset(seed=0)
    finished = []
    for _ in range(60):
        *_, info = envs.step(envs.action_space.sample())
        if "episode" in info:
            finished += list(info["episode"]["l"][info["_episode"]])
    assert finished == [25] * 6  # two episodes per world, each its full length


def test_sb3_vecenv_gives_terminal_observations_and_the_episodes_metrics():
    venv = make_vec_env(BENCH, n_envs=2, seed=3, monitor=False, max_episode_steps=10, nthread=1)
    obs = venv.reset()
    assert obs.shape == (2, venv.observation_space.shape[0])
    for t in range(10):
        obs, reward, done, infos = venv.step(np.zeros((2, 1), np.float32))
    assert done.all() and all(info["TimeLimit.truncated"] for info in infos)
    for info, first in zip(infos, obs):
        assert info["terminal_observation"].shape == first.shape
        assert not np.array_equal(info["terminal_observation"], first)  # obs is the next episode's first
        assert set(info["metrics"]) == {"force_rmse_n", "force_max_error_n"}


def test_sb3_world_i_is_gym_make_seeded_seed_plus_i():
    venv = make_vec_env(BENCH, n_envs=3, seed=10, monitor=False, nthread=1)
    obs = venv.reset()
    for i in range(3):
        single, _ = gym.make(BENCH).reset(seed=10 + i)
        np.testing.assert_array_equal(obs[i], single)


@pytest.mark.parametrize("algo", [PPO, SAC])
def test_ppo_and_sac_learn_on_the_batched_vecenv(algo):
    venv = VecNormalize(make_vec_env(BENCH, n_envs=4, seed=0, nthread=1))
    kwargs = {"n_steps": 32, "batch_size": 64} if algo is PPO else {"learning_starts": 64, "batch_size": 64}
    model = algo("MlpPolicy", venv, seed=0, device="cpu", **kwargs).learn(256)
    assert model.num_timesteps >= 256
    action, _ = model.predict(venv.reset(), deterministic=True)
    assert action.shape == (4, 1) and np.isfinite(action).all()


@pytest.mark.parametrize("env_id", [BENCH, "PAM/KneeExo-v1"])
def test_evaluate_policy_with_a_baseline_on_two_worlds_gives_the_single_env_returns(env_id):
    """SB3's evaluate_policy drives a baseline on a 2-world VecEnv: each world's return equals the
    single env's episode of that seed (the baselines keep their state per world)."""
    venv = make_vec_env(env_id, n_envs=2, seed=5, nthread=1)
    name = next(iter(pam_envs.baselines.baselines_for(env_id)))
    returns, _ = evaluate_policy(make_baseline(env_id, name, env=venv), venv, n_eval_episodes=2,
                                 return_episode_rewards=True)
    expected = []
    for seed in (5, 6):
        env = gym.make(env_id)
        policy = make_baseline(env_id, name, env=env)
        obs, _ = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(policy.predict(obs)[0])
            total, done = total + reward, terminated or truncated
        expected.append(total)
    assert sorted(returns) == pytest.approx(sorted(expected), rel=1e-6)
