"""The env of one world (`gym.make`) and the vector env of N (`gym.make_vec`), both a `PamBatch`.

A robot module defines its `Task` and two one-line classes naming it:

    class KneeExoEnv(PamEnv):             task_class = KneeExoTask
    class KneeExoVectorEnv(PamVectorEnv): task_class = KneeExoTask

Both take the robot's kwargs (passed to the task) and the common ones: `sensor_noise`,
`latency` (s), `randomize`, the variations `supply_scale`, `drift` and `hysteresis_scale`
(`pam_envs.envs.task.Variation`), `nthread`; `PamEnv` also `render_mode`, `width`, `height`.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium.utils import EzPickle
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from pam_envs.envs.batch import PamBatch, check_worlds, validate_actions
from pam_envs.envs.task import Task


def _scalars(info: dict) -> dict:
    """The entries of a one-world batch info (arrays over its world) as Python scalars / rows."""
    return {
        key: _scalars(value) if isinstance(value, dict) else (value.item() if value.ndim == 1 else value[0])
        for key, value in info.items()
    }


def _scatter(into: dict[str, np.ndarray], rows: dict[str, np.ndarray], ids: np.ndarray) -> None:
    """Write each entry of `rows` (len(ids),) into world rows `ids` of `into`'s arrays (N,)."""
    for name, value in rows.items():
        into[name][ids] = value


class WorldRenderer:
    """Renders world `world` of a `Physics` with Gymnasium's MuJoCo renderer."""

    def __init__(self, physics, camera_name: str | None, width: int, height: int):
        self.physics, self._camera, self._size = physics, camera_name, (width, height)
        self._data: mujoco.MjData | None = None
        self._renderer: Any = None  # Gymnasium's MujocoRenderer, made on the first frame

    def render(self, mode: str, world: int = 0):
        self._data = self.physics.world_data(world, self._data)
        if self._renderer is None:
            from gymnasium.envs.mujoco.mujoco_rendering import MujocoRenderer

            width, height = self._size
            self._renderer = MujocoRenderer(
                self.physics.model, self._data, width=width, height=height, camera_name=self._camera
            )
        return self._renderer.render(mode)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class PamEnv(gym.Env, EzPickle):
    """One world of a PAM robot, as Gymnasium's MuJoCo envs: `model`, `data` (a snapshot of the
    world's MjData, computed on access), `dt` (the control step, s)."""

    task_class: type[Task]
    metadata: dict[str, Any] = {"render_modes": ["human", "rgb_array"], "render_fps": 50}

    def __init__(
        self,
        *,
        sensor_noise: float = 1.0,
        latency: float = 0.0,
        randomize: float = 0.0,
        supply_scale: float = 1.0,
        drift: float = 0.0,
        hysteresis_scale: float = 1.0,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        nthread: int = 1,
        **task_kwargs,
    ):
        common: dict[str, Any] = dict(
            sensor_noise=sensor_noise,
            latency=latency,
            randomize=randomize,
            supply_scale=supply_scale,
            drift=drift,
            hysteresis_scale=hysteresis_scale,
            nthread=nthread,
        )
        EzPickle.__init__(self, render_mode=render_mode, width=width, height=height, **common, **task_kwargs)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.task = self.task_class(**task_kwargs)
        self.batch = PamBatch(self.task, 1, **common)
        self.physics = self.batch.physics
        self.model = self.physics.model
        self.dt = self.task.control_dt
        self.observation_space = self.task.layout.space()
        self.action_space = self.task.action_space
        space = self.action_space  # its bounds as (1, a) float64 rows: same-shape clipping
        self._bounds = tuple(np.asarray(bound, dtype=np.float64)[None].copy() for bound in (space.low, space.high))
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / self.dt))}
        self.render_mode = render_mode
        self._renderer = WorldRenderer(self.physics, self.task.camera_name, width, height)
        self._data: mujoco.MjData | None = None

    @property
    def layout(self):
        """The named observation layout (`pam_envs.envs.layout.ObservationLayout`)."""
        return self.task.layout

    @property
    def data(self) -> mujoco.MjData:
        """The world's MjData, derived quantities computed (a snapshot: writes do not act)."""
        self._data = self.physics.world_data(0, self._data)
        return self._data

    @property
    def time(self) -> float:
        """s since the episode started."""
        return float(self.batch.elapsed_steps[0] * self.dt)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        obs, info = self.batch.reset(np.array([0]), rngs=[self.np_random])
        return obs[0], _scalars(info)

    def step(self, action):
        array = np.asarray(action)
        if array.dtype.kind not in "fiub":
            raise ValueError(f"action must be real numbers, got dtype {array.dtype}")
        if array.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {array.shape}")
        if np.count_nonzero(np.isfinite(array)) != array.size:  # not all finite
            raise ValueError(f"action must be finite (no NaN or inf), got {array}")
        low, high = self._bounds  # float64: the clipped action is float64 (exact: every real dtype widens)
        clipped = np.minimum(np.maximum(array.reshape(low.shape), low), high)
        obs, reward, terminated, truncated, info = self.batch.step(clipped, validated=True)
        if self.render_mode == "human":
            self.render()
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), _scalars(info)

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        return self._renderer.render(self.render_mode)

    def close(self):
        self._renderer.close()


class PamVectorEnv(VectorEnv):
    """N worlds of a PAM robot as a Gymnasium VectorEnv, stepped together by `mujoco.batch`.

    Autoreset is same-step: a world whose episode ended is reset within that `step()`; its last
    observation and info are in `info["final_obs"]` / `info["final_info"]` (masks `_final_obs`,
    `_final_info`), as in `SyncVectorEnv(autoreset_mode=SAME_STEP)`. `reset(seed=s)` seeds world i
    with s + i; a list gives one seed per world. Episodes are truncated at `max_episode_steps`
    (the registered limit under `gym.make_vec`)."""

    task_class: type[Task]
    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": ["rgb_array"]}

    def __init__(
        self,
        num_envs: int = 1,
        *,
        max_episode_steps: int | None = None,
        sensor_noise: float = 1.0,
        latency: float = 0.0,
        randomize: float = 0.0,
        supply_scale: float = 1.0,
        drift: float = 0.0,
        hysteresis_scale: float = 1.0,
        nthread: int = 0,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        **task_kwargs,
    ):
        self.num_envs = check_worlds("num_envs", num_envs)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        self.task = self.task_class(**task_kwargs)
        self.batch = PamBatch(
            self.task,
            self.num_envs,
            sensor_noise=sensor_noise,
            latency=latency,
            randomize=randomize,
            supply_scale=supply_scale,
            drift=drift,
            hysteresis_scale=hysteresis_scale,
            nthread=nthread,
            max_episode_steps=max_episode_steps,
        )
        self.physics = self.batch.physics
        self.dt = self.task.control_dt
        self.single_observation_space = self.task.layout.space()
        self.single_action_space = self.task.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._all = np.ones(self.num_envs, bool)
        self._renderer = WorldRenderer(self.physics, self.task.camera_name, width, height)
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / self.dt))}

    def render(self) -> tuple[np.ndarray, ...] | None:
        """One frame per world (render_mode "rgb_array")."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        return tuple(self._renderer.render(self.render_mode, world) for world in range(self.num_envs))

    def close_extras(self, **kwargs) -> None:
        self._renderer.close()

    @property
    def layout(self):
        return self.task.layout

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        """Reset every world, or those of `options["reset_mask"]` (a bool array (N,)); returns
        all worlds' observations."""
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(
                    f"seed must be an int or a list of {self.num_envs} seeds (one per world), got {len(seeds)}"
                )
        mask = self._all
        if options is not None and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"])
            if mask.shape != (self.num_envs,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(
                    f"options['reset_mask'] must be a bool array of shape ({self.num_envs},) "
                    f"with at least one True, got {mask!r}"
                )
        ids = np.flatnonzero(mask)
        _, info = self.batch.reset(ids, [seeds[i] for i in ids])
        metrics = {name: np.zeros(self.num_envs) for name in info["metrics"]}
        _scatter(metrics, info["metrics"], ids)
        return self.batch.last_obs.copy(), self._masked({"metrics": metrics}, mask)

    def step(self, actions):
        actions = validate_actions(actions, self.single_action_space, self.num_envs)
        obs, reward, terminated, truncated, info = self.batch.step(actions, validated=True)
        done = terminated | truncated
        if np.count_nonzero(done):
            ids = np.flatnonzero(done)
            final_obs = np.full(self.num_envs, None, dtype=object)
            for world in ids:
                final_obs[world] = obs[world].copy()  # the row is overwritten by the reset below
            final_info = self._masked(info, done)
            reset_obs, reset_info = self.batch.reset(ids)
            obs[ids] = reset_obs
            info = self._masked(info)  # copies: the reset rows go in below
            _scatter(info["metrics"], reset_info["metrics"], ids)
            info.update(final_obs=final_obs, _final_obs=done.copy(), final_info=final_info, _final_info=done.copy())
            return obs, reward, terminated, truncated, info
        return obs, reward, terminated, truncated, self._masked(info)

    def _masked(self, info: dict, mask: np.ndarray | None = None) -> dict:
        """Gymnasium's vector info convention: each key with a boolean mask `_key`."""
        mask = self._all if mask is None else mask
        out: dict[str, Any] = {}
        for key, value in info.items():
            out[key] = self._masked(value, mask) if isinstance(value, dict) else np.asarray(value).copy()
            out[f"_{key}"] = mask.copy()
        return out


def task_of(env) -> Task:
    """The `Task` of a PAM env: a `gym.make` env (wrapped or not), a `gym.make_vec` vector env,
    or an SB3 VecEnv from `pam_envs.sb3.make_vec_env` (wrapped or not)."""
    task = getattr(getattr(env, "unwrapped", env), "task", None)
    if not isinstance(task, Task):
        raise TypeError(f"not a pam-envs env (no Task behind it): {env!r}")
    return task
