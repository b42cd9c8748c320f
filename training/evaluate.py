"""The one evaluator: every agent (anything with SB3's `predict()`), every env, every caller.

Seeds: evaluation episode i of evaluation seed s resets the env with ``EVAL_SEED_BASE + 10000 s + i``
(>= 2**31); every training draw uses `train_seed` (< 2**31), so the two sets never meet.
An evaluation's episodes run as the worlds of one batched vector env (`run_episodes`), in fixed
chunks of `BATCH_WORLDS`, on `workers` threads; results do not depend on the number of threads.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import signal
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

EVAL_SEED_BASE = 2**31
MAX_EPISODES = 10_000
# Student t 97.5 % quantiles for 1..30 degrees of freedom (two-sided 95 % interval); 1.96 beyond.
_T975 = (
    12.706,
    4.303,
    3.182,
    2.776,
    2.571,
    2.447,
    2.365,
    2.306,
    2.262,
    2.228,
    2.201,
    2.179,
    2.160,
    2.145,
    2.131,
    2.120,
    2.110,
    2.101,
    2.093,
    2.086,
    2.080,
    2.074,
    2.069,
    2.064,
    2.060,
    2.056,
    2.052,
    2.048,
    2.045,
    2.042,
)


def train_seed(seed: int, k: int) -> int:
    """The k-th training seed of a run with `seed` (always < EVAL_SEED_BASE)."""
    return (int(seed) * 1_000_003 + int(k)) % EVAL_SEED_BASE


def eval_seeds(seed: int, episodes: int) -> list[int]:
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or not 1 <= episodes <= MAX_EPISODES:
        raise ValueError(f"--episodes: must be in [1, {MAX_EPISODES}], got {episodes}")
    if seed < 0:
        raise ValueError(f"--seed: must be >= 0, got {seed}")
    return [EVAL_SEED_BASE + MAX_EPISODES * int(seed) + i for i in range(episodes)]


def mean_ci95(values) -> tuple[float, float, float]:
    """(mean, sample std, half-width of the 95 % t confidence interval; 0 for one value)."""
    v = np.asarray(values, dtype=float)
    if v.size < 2:
        return float(v.mean()), 0.0, 0.0
    std = float(v.std(ddof=1))
    t = _T975[v.size - 2] if v.size - 1 <= len(_T975) else 1.96
    return float(v.mean()), std, t * std / math.sqrt(v.size)


def _check_id(env_id: str) -> None:
    import pam_envs  # noqa: F401  (registers the ids)

    if env_id not in gym.registry:
        known = sorted(k for k in gym.registry if k.startswith("PAM/"))
        raise ValueError(f"--env: unknown env id {env_id!r}; registered: {known}")


def _construct(make, env_kwargs: dict | None):
    """`make()`, with the env's TypeError / ValueError for bad `env_kwargs` (an unknown keyword,
    a value out of range) as a ValueError naming --env-kwargs."""
    try:
        return make()
    except (TypeError, ValueError) as e:
        if not env_kwargs:
            raise
        text = str(e).split(" was raised from the environment creator")[0].strip().splitlines()
        raise ValueError(
            f"--env-kwargs {' '.join(f'{k}={v}' for k, v in env_kwargs.items())}: "
            f"{text[0] if text else type(e).__name__}"
        ) from None


def make_env(env_id: str, env_kwargs: dict | None = None, **make_kwargs) -> gym.Env:
    """`gym.make(env_id, **env_kwargs)` with a clear error for an unknown id or bad kwargs."""
    _check_id(env_id)
    return _construct(lambda: gym.make(env_id, **(env_kwargs or {}), **make_kwargs), env_kwargs)


def make_vec(env_id: str, num_envs: int, env_kwargs: dict | None = None, nthread: int = 1, **make_kwargs):
    """`num_envs` worlds of `env_id` as one batched vector env (same-step autoreset)."""
    _check_id(env_id)
    return _construct(
        lambda: gym.make_vec(
            env_id,
            num_envs=num_envs,
            vectorization_mode="vector_entry_point",
            nthread=nthread,
            **(env_kwargs or {}),
            **make_kwargs,
        ),
        env_kwargs,
    )


def check_env(env_id: str, env_kwargs: dict | None = None) -> None:
    """Construct `env_id` with `env_kwargs` once (ValueError naming --env / --env-kwargs)."""
    make_vec(env_id, 1, env_kwargs).close()


def check_workers(workers: int | None) -> int:
    """`workers` (None: `default_workers()`), an integer >= 1."""
    if workers is None:
        return default_workers()
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"--workers: must be an integer >= 1, got {workers!r}")
    return int(workers)


def available_env_ids() -> list[str]:
    import pam_envs

    return list(pam_envs.ENV_IDS)


def control_dt(env) -> float:
    """Simulated seconds per env step (a single, vector or SB3 env)."""
    return float(env.unwrapped.dt)


@dataclass(frozen=True)
class Step:
    """One step of `run_episodes`, over worlds: `obs` after the step (a world that just ended
    shows its next episode's first observation; its last one is `info["final_obs"]`), `done`
    the worlds whose counted episode ended at this step, `active` those still counting before
    it."""

    index: int  # 1 for the first step
    obs: np.ndarray
    action: np.ndarray
    reward: np.ndarray
    done: np.ndarray
    active: np.ndarray
    info: dict


def run_episodes(
    venv,
    policy,
    seeds: list[int],
    record_first: bool = False,
    frames: list | None = None,
    on_step: Callable[[Step], None] | None = None,
) -> list[dict]:
    """The one episode runner: world i of the batched `venv` plays one episode from seed
    `seeds[i]` under `policy` (SB3's `predict()` on the whole batch); each world stops counting
    at its first episode end. Returns per episode: return, length, simulated time, final metrics
    and, for world 0 with `record_first`, its trajectory; with `frames`, world 0's rendered
    frames until its episode ends. `on_step` sees every step as a `Step` (what an experiment
    traces: observations, infos, which worlds are still in their first episode)."""
    worlds = venv.num_envs
    if len(seeds) != worlds:
        raise ValueError(f"need one seed per world ({worlds}), got {len(seeds)}")
    obs, _ = venv.reset(seed=[int(s) for s in seeds])
    policy.reset()
    if hasattr(policy, "seed"):
        policy.seed(seeds)
    active, total, steps = np.ones(worlds, bool), np.zeros(worlds), np.zeros(worlds, np.int64)
    metrics: list[dict] = [{} for _ in range(worlds)]  # each episode's final metrics, at its end
    traj = {"observation": [np.asarray(obs[0], float).tolist()], "action": [], "reward": []}
    start, state = np.ones(worlds, bool), None
    while active.any():
        action, state = policy.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.zeros(worlds, bool)
        obs, reward, terminated, truncated, info = venv.step(action)
        total += np.where(active, reward, 0.0)
        steps += active
        done = (terminated | truncated) & active
        if on_step is not None:
            on_step(Step(int(steps.max(initial=0)), obs, action, reward, done, active.copy(), info))
        for world in np.flatnonzero(done):
            final = info["final_info"]["metrics"]
            metrics[world] = {k: float(v[world]) for k, v in final.items() if not k.startswith("_")}
        if record_first and active[0]:
            last = info["final_obs"][0] if done[0] else obs[0]
            traj["observation"].append(np.asarray(last, float).tolist())
            traj["action"].append(np.asarray(action[0], float).tolist())
            traj["reward"].append(float(reward[0]))
        if frames is not None and active[0]:
            frames.append(venv.render()[0])
        active &= ~done
    dt = control_dt(venv)
    out = [
        {"return": float(total[i]), "length": int(steps[i]), "sim_time": float(steps[i] * dt), "metrics": metrics[i]}
        for i in range(worlds)
    ]
    if record_first:
        out[0]["trajectory"] = traj | {"dt": dt}
    return out


BATCH_WORLDS = 64  # episodes evaluated at once (a fixed chunking: results do not depend on threads)


def _episodes(
    env_id: str, agent: str, env_kwargs: dict | None, seeds: list[int], record_first: bool, nthread: int
) -> list[dict]:
    from .agents import load_agent

    results: list[dict] = []
    for k in range(0, len(seeds), BATCH_WORLDS):
        chunk = seeds[k : k + BATCH_WORLDS]
        venv = make_vec(env_id, len(chunk), env_kwargs, nthread=nthread)
        try:
            policy = load_agent(agent, env_id, venv)
            results += run_episodes(venv, policy, chunk, record_first=record_first and k == 0)
        finally:
            venv.close()
    return results


def _ignore_interrupt() -> None:
    """A worker leaves Ctrl-C to the main process, which stops the pool."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def pool(workers: int) -> ProcessPoolExecutor:
    """A pool of spawned local processes: a fork of the caller would inherit torch's and OpenMP's
    thread pools, which deadlock in the child, and Python 3.11's fork server imports from the
    working directory (it ignores the caller's `sys.path`), where a checkout shadows the
    installed package."""
    ctx = multiprocessing.get_context("spawn")
    return ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_ignore_interrupt)


def default_workers() -> int:
    return max(1, min(2, os.cpu_count() or 1))


def evaluate(
    env_id: str,
    agent: str,
    episodes: int = 10,
    seed: int = 0,
    env_kwargs: dict | None = None,
    workers: int | None = None,
    trajectory: bool = False,
) -> dict:
    """Evaluate `agent` (a spec, see `pam_envs.training.agents`) on `episodes` fixed seeds.

    Returns a JSON-able dict: ``mean_return``, ``std_return``, ``ci95_return`` (half-width),
    ``returns``, ``episodes``, ``eval_seeds``, ``metrics`` (each name of ``info["metrics"]``
    averaged over episodes), ``per_episode`` (each episode's final ``info["metrics"]``),
    ``lengths``, ``sim_time`` (s, all episodes) and, with `trajectory`, episode 0's trajectory.
    """
    seeds = eval_seeds(seed, episodes)
    workers = check_workers(workers)
    results = _episodes(env_id, agent, env_kwargs, seeds, trajectory, nthread=workers)
    returns = [r["return"] for r in results]
    mean, std, ci = mean_ci95(returns)
    names = sorted({k for r in results for k in r["metrics"]})
    out = {
        "env_id": env_id,
        "agent": agent,
        "seed": seed,
        "env_kwargs": env_kwargs or {},
        "episodes": episodes,
        "eval_seeds": seeds,
        "mean_return": mean,
        "std_return": std,
        "ci95_return": ci,
        "returns": returns,
        "lengths": [r["length"] for r in results],
        "sim_time": float(sum(r["sim_time"] for r in results)),
        "metrics": {k: float(np.mean([r["metrics"][k] for r in results if k in r["metrics"]])) for k in names},
        "per_episode": [r["metrics"] for r in results],
    }
    if trajectory:
        out["trajectory"] = results[0]["trajectory"]
    return out


def record_video(
    env_id: str, agent: str, seed: int, path: str, env_kwargs: dict | None = None, max_fps: int = 30
) -> None:
    """Render the first evaluation episode of `seed` to `path` (.gif, or .mp4 with imageio-ffmpeg)."""
    import imageio

    from .agents import load_agent

    venv = make_vec(env_id, 1, env_kwargs, render_mode="rgb_array")
    try:
        frames: list = []
        run_episodes(venv, load_agent(agent, env_id, venv), eval_seeds(seed, 1), frames=frames)
    finally:
        venv.close()
    every = max(1, math.ceil(1.0 / control_dt(venv) / max_fps))
    imageio.mimsave(path, frames[::every], duration=every * control_dt(venv))
