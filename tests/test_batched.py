"""The batched core: world i of a vector env behaves exactly as `gym.make` with world i's seed and
actions, and the vector and SB3 interfaces keep their contracts (parametrized over every id)."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import pam_envs

IDS = pam_envs.ENV_IDS
WORLDS = 16
STEPS = 1000


def _flat(info: dict, prefix="") -> dict:
    out = {}
    for key, value in info.items():
        if key.startswith("_") or key in ("final_obs", "final_info"):
            continue
        if isinstance(value, dict):
            out.update(_flat(value, f"{prefix}{key}."))
        else:
            out[prefix + key] = value
    return out


def _kwargs(env_id):
    dt = gym.make(env_id).unwrapped.dt
    return {"randomize": 0.1, "sensor_noise": 1.0, "latency": 2 * dt}


@pytest.mark.parametrize("env_id", IDS)
def test_world_i_of_a_batch_equals_the_single_env(env_id):
    """16 worlds with their own seeds and actions, world i first reset at its own step and
    re-seeded there; same-step autoreset: bitwise the single env's trajectory, per world."""
    kwargs = _kwargs(env_id)
    vec = gym.make_vec(env_id, num_envs=WORLDS, vectorization_mode="vector_entry_point", nthread=1, **kwargs)
    limit = gym.spec(env_id).max_episode_steps
    seeds = [100 + 7 * i for i in range(WORLDS)]
    reseed_at = {i: 1 + 37 * i for i in range(WORLDS)}  # each world re-seeded at its own step
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (STEPS, WORLDS, *vec.single_action_space.shape))
    obs, _ = vec.reset(seed=seeds)
    trace = {i: [obs[i].copy()] for i in range(WORLDS)}
    for t in range(STEPS):
        mask = np.array([reseed_at[i] == t for i in range(WORLDS)])
        if mask.any():
            obs, _ = vec.reset(seed=[s + 1 for s in seeds], options={"reset_mask": mask})
            for i in np.flatnonzero(mask):
                trace[i].append(("reset", obs[i].copy()))
        obs, reward, terminated, truncated, info = vec.step(actions[t])
        flat = _flat(info)
        for i in range(WORLDS):
            done = terminated[i] or truncated[i]
            final = _flat(info["final_info"]) if done else flat
            row = {k: v[i] for k, v in final.items()}
            trace[i].append((reward[i], terminated[i], truncated[i], row,
                             info["final_obs"][i] if done else obs[i].copy(), obs[i].copy()))
    vec.close()

    for i in range(WORLDS):
        env = gym.make(env_id, **kwargs)
        single_obs, _ = env.reset(seed=seeds[i])
        steps = 0
        entries = iter(trace[i])
        np.testing.assert_array_equal(single_obs, next(entries), err_msg=f"world {i} reset")
        for t in range(STEPS):
            if reseed_at[i] == t:
                tag, expected = next(entries)
                single_obs, _ = env.reset(seed=seeds[i] + 1)
                steps = 0
                np.testing.assert_array_equal(single_obs, expected, err_msg=f"world {i} re-seeded at {t}")
            single_obs, r, term, trunc, single_info = env.step(actions[t, i])
            steps += 1
            trunc = trunc or steps >= limit
            reward, terminated, truncated, row, last_obs, next_obs = next(entries)
            where = f"world {i}, step {t}"
            assert (reward, terminated, truncated) == (r, term, trunc), where
            np.testing.assert_array_equal(last_obs, single_obs, err_msg=where)
            for key, value in _flat(single_info).items():
                np.testing.assert_array_equal(row[key], value, err_msg=f"{where}: {key}")
            if term or trunc:
                single_obs, _ = env.reset()
                steps = 0
                np.testing.assert_array_equal(next_obs, single_obs, err_msg=f"{where}: autoreset")
        env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_vector_env_declares_same_step_autoreset_and_validates_input(env_id):
    vec = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point", nthread=1)
    assert vec.metadata["autoreset_mode"] is AutoresetMode.SAME_STEP
    vec.reset(seed=0)
    good = vec.action_space.sample()
    bad = good.astype(float).copy()
    bad[2] = np.nan
    with pytest.raises(ValueError, match="world 2"):
        vec.step(bad)
    with pytest.raises(ValueError, match="shape"):
        vec.step(good[:2])
    with pytest.raises(ValueError, match="3 seeds"):
        vec.reset(seed=[1, 2])
    for kwargs, word in (({"num_envs": 0}, "num_envs"), ({"num_envs": 2, "nthread": -1}, "nthread")):
        with pytest.raises(ValueError, match=word):
            gym.make_vec(env_id, vectorization_mode="vector_entry_point", **kwargs)


def test_running_stats_keeping_a_subset_give_the_full_ones_values():
    """Each aggregate of a RunningStats that keeps only some equals, bitwise, the one of a
    RunningStats keeping all, with masked and unmasked adds; an aggregate not kept raises."""
    from pam_envs.envs.metrics import AGGREGATES, RunningStats

    rng = np.random.default_rng(3)
    full = RunningStats(4)
    subsets = [RunningStats(4, keep) for keep in (("rms",), ("mean", "var"), ("max",), ("mean",), ("min", "rms"))]
    for step in range(50):
        values, where = rng.normal(size=4), (rng.random(4) < 0.5 if step % 3 == 0 else None)
        for stats in (full, *subsets):
            stats.add(values, where=where)
    reads = {
        "mean": lambda s: s.mean,
        "var": lambda s: s.var,
        "rms": lambda s: s.rms,
        "max": lambda s: s.max_or(),
        "min": lambda s: s.min_or(),
    }
    for stats in subsets:
        for name in AGGREGATES:
            if name in stats.aggregates:
                np.testing.assert_array_equal(reads[name](stats), reads[name](full), err_msg=name)
            else:
                with pytest.raises(ValueError, match=name):
                    reads[name](stats)
    with pytest.raises(ValueError, match="var"):
        RunningStats(2, ("var",))
