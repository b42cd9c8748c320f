"""Stable-Baselines3 VecEnv over the batched core: `make_vec_env("PAM/KneeExo-v1", n_envs=64)`.

The N worlds step together in one `PamBatch` (no subprocesses, no per-world env objects); a
world whose episode ends is reset in the same step and its last observation is in
`infos[i]["terminal_observation"]`, with `infos[i]["TimeLimit.truncated"]` and the episode's
final `infos[i]["metrics"]`, as SB3's own VecEnvs give them. `PPO("MlpPolicy", venv)` trains on
it unchanged.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.envs.registration import load_env_creator
from stable_baselines3.common.vec_env import VecEnv, VecMonitor

from pam_envs.envs.batch import PamBatch, check_worlds


def task_class_of(env_id: str):
    """The `Task` class behind a registered PAM id."""
    import pam_envs  # noqa: F401  (registers the ids)

    entry_point = gym.spec(env_id).vector_entry_point
    if not isinstance(entry_point, str):
        raise ValueError(f"{env_id} has no batched implementation (a vector_entry_point string)")
    return load_env_creator(entry_point).task_class  # type: ignore[union-attr]


class PamVecEnv(VecEnv):
    """`n_envs` worlds of `env_id`; world i is seeded `seed + i` at the first reset."""

    def __init__(
        self,
        env_id: str,
        n_envs: int = 1,
        seed: int | None = None,
        *,
        sensor_noise: float = 1.0,
        latency: float = 0.0,
        randomize: float = 0.0,
        supply_scale: float = 1.0,
        drift: float = 0.0,
        hysteresis_scale: float = 1.0,
        nthread: int = 0,
        max_episode_steps: int | None = None,
        **task_kwargs,
    ):
        n_envs = check_worlds("n_envs", n_envs)
        self.env_id = env_id
        self.task = task_class_of(env_id)(**task_kwargs)
        limit = gym.spec(env_id).max_episode_steps if max_episode_steps is None else max_episode_steps
        self.batch = PamBatch(
            self.task,
            n_envs,
            sensor_noise=sensor_noise,
            latency=latency,
            randomize=randomize,
            supply_scale=supply_scale,
            drift=drift,
            hysteresis_scale=hysteresis_scale,
            nthread=nthread,
            max_episode_steps=limit,
        )
        self.layout = self.task.layout
        self.dt = self.task.control_dt
        self.render_mode = None  # SB3 reads it in __init__
        super().__init__(n_envs, self.task.layout.space(), self.task.action_space)
        if seed is not None:
            self.seed(seed)
        self._actions: np.ndarray | None = None

    def episode_seeds(self, ids: np.ndarray) -> list[int | None]:
        """Seeds of the new episodes of worlds `ids` at an autoreset (None: continue each world's
        generator); a subclass may seed every episode itself."""
        return [None] * len(ids)

    def reset(self):
        seeds = self._seeds if any(s is not None for s in self._seeds) else self.episode_seeds(np.arange(self.num_envs))
        obs, info = self.batch.reset(None, seeds)
        self.reset_infos = [
            {"metrics": {k: float(v[i]) for k, v in info["metrics"].items()}} for i in range(self.num_envs)
        ]
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions).reshape((self.num_envs, *self.task.action_space.shape))

    def step_wait(self):
        obs, reward, terminated, truncated, info = self.batch.step(self._actions)
        done = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if done.any():
            ids = np.flatnonzero(done)
            metrics = info["metrics"]
            for world in ids:
                infos[world] = {
                    "terminal_observation": obs[world].copy(),
                    "TimeLimit.truncated": bool(truncated[world] and not terminated[world]),
                    "metrics": {name: float(value[world]) for name, value in metrics.items()},
                    "physics_unstable": bool(info["physics_unstable"][world]),
                }
            reset_obs, _ = self.batch.reset(ids, self.episode_seeds(ids))
            obs[ids] = reset_obs
        return obs, reward.astype(np.float32), done, infos

    def close(self) -> None:
        pass

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [getattr(self, attr_name)] * len(list(self._get_indices(indices)))

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        raise AttributeError(f"the worlds of a PamVecEnv share their attributes; cannot set {attr_name!r}")

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        raise AttributeError(f"a PamVecEnv has no per-world env objects to call {method_name!r} on")

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices=None) -> list[bool]:
        return [False] * len(list(self._get_indices(indices)))

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None] * self.num_envs


def make_vec_env(env_id: str, n_envs: int = 1, seed: int | None = 0, monitor: bool = True, **env_kwargs) -> VecEnv:
    """The SB3 VecEnv of `n_envs` worlds of `env_id` (named after SB3's helper), wrapped in
    `VecMonitor` (episode returns and lengths for SB3's logger) unless `monitor=False`."""
    venv = PamVecEnv(env_id, n_envs, seed, **env_kwargs)
    return VecMonitor(venv) if monitor else venv
