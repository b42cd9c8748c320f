"""PamBatch: the one implementation of every env, W worlds of one task.

`gym.make` is a batch of one world (`PamEnv`), `gym.make_vec(..., vectorization_mode=
"vector_entry_point")` a batch of N (`PamVectorEnv`), `pam_envs.sb3.make_vec_env` the same batch
as an SB3 VecEnv. The step path has no loop over worlds: the task, the bank, the sensors and the
physics all work on arrays over worlds. World i draws every random number from its own generator
(`rngs[i]`, seeded as Gymnasium seeds an env), so world i seeded s gives the same observations,
rewards and metrics as `gym.make` reset with seed s, whatever the other worlds do.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.utils import seeding

from pam_envs.envs.physics import Physics, add_pam_actuators, whole_ratio
from pam_envs.envs.sensors import Sensors
from pam_envs.envs.task import Task, Variation
from pam_envs.pneumatics.checks import in_range, non_negative


def check_worlds(name: str, value) -> int:
    """An integer >= 1 (`num_envs`, `n_envs`, `worlds`)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)


def check_nthread(value) -> int:
    """Threads of the batch: an integer >= 0 (0: all cores)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ValueError(f"nthread must be an integer >= 0 (0: all cores), got {value!r}")
    return int(value)


def latency_steps(latency: float, control_dt: float) -> int:
    """`latency` (s) as whole control steps; ValueError naming both unless it is one."""
    latency = float(non_negative("latency", latency))
    steps = latency / control_dt
    if abs(steps - round(steps)) > 1e-6:
        raise ValueError(
            f"latency ({latency:g} s) must be a whole number of control steps "
            f"(control_dt = {control_dt:g} s), e.g. {round(steps) * control_dt:g} s"
        )
    return int(round(steps))


def validate_actions(actions, space, worlds: int) -> np.ndarray:
    """Actions (W, a) as float64 clipped to the action space; ValueError naming the world."""
    array = np.asarray(actions)
    if array.dtype.kind not in "fiub":
        raise ValueError(f"actions must be real numbers, got dtype {array.dtype}")
    if array.shape != (worlds, *space.shape):
        raise ValueError(f"actions must have shape {(worlds, *space.shape)}, got {array.shape}")
    finite = np.isfinite(array).reshape(worlds, -1).all(axis=1)
    if np.count_nonzero(finite) != worlds:
        world = int(np.flatnonzero(~finite)[0])
        raise ValueError(f"action of world {world} must be finite (no NaN or inf), got {array[world]}")
    return np.minimum(np.maximum(array.astype(np.float64), space.low), space.high)


class PamBatch:
    """W worlds of `task`.

    Args:
        task: the robot's `Task` (constructed with its robot kwargs).
        worlds: W >= 1.
        sensor_noise: scale of the sensors' noise (>= 0; 1 = the robot's nominal sensors).
        latency: s, sensing delay, a whole number of control steps.
        randomize: relative spread of muscle and valve parameters in [0, 0.9], drawn per
            episode per world from that world's generator.
        supply_scale, drift, hysteresis_scale: the robot's `Variation` (supply pressure factor,
            muscle-strength drift, hysteresis-width factor), applied by the task's `make_bank`;
            an episode's initial pressures above a lowered supply start at the supply.
        nthread: threads stepping the worlds (0: all cores).
        max_episode_steps: truncate each world after this many steps (None: never; the single
            env leaves it to Gymnasium's TimeLimit).
    """

    def __init__(
        self,
        task: Task,
        worlds: int = 1,
        *,
        sensor_noise: float = 1.0,
        latency: float = 0.0,
        randomize: float = 0.0,
        supply_scale: float = 1.0,
        drift: float = 0.0,
        hysteresis_scale: float = 1.0,
        nthread: int = 0,
        max_episode_steps: int | None = None,
    ):
        self.task, self.worlds = task, check_worlds("worlds", worlds)
        task.variation = Variation(supply_scale, drift, hysteresis_scale)
        self.sensor_noise = float(non_negative("sensor_noise", sensor_noise))
        self.randomize = float(in_range("randomize", randomize, 0.0, 0.9))
        self.control_dt = float(task.control_dt)
        self.latency_steps = latency_steps(latency, self.control_dt)
        if max_episode_steps is not None:
            max_episode_steps = check_worlds("max_episode_steps", max_episode_steps)
        self.max_episode_steps = max_episode_steps
        spec = task.build_spec()
        add_pam_actuators(spec, task.pam_tendons)
        model = spec.compile()
        task.configure_model(model)
        bank = task.make_bank(self.worlds)
        if task.variation.hysteresis_scale != 1.0 and bank.hysteresis is None:
            raise ValueError(
                f"hysteresis_scale ({task.variation.hysteresis_scale:g}) does not apply: this robot's "
                "muscles have no hysteresis (only 1 is accepted)"
            )
        self.physics = Physics(
            model,
            bank,
            task.pam_tendons,
            task.tendon_offset,
            task.pneumatic_dt,
            self.worlds,
            check_nthread(nthread),
        )
        self.pneumatic_per_control = whole_ratio("control_dt", self.control_dt, task.pneumatic_dt)
        self.sensors = Sensors(self.worlds, task.noise_std, self.sensor_noise, self.latency_steps)
        task.bind(self.physics)
        overridden = type(task).after_pneumatic_step is not Task.after_pneumatic_step
        self._after_pneumatic_step = functools.partial(task.after_pneumatic_step, self.physics) if overridden else None
        self.rngs: list[np.random.Generator | None] = [None] * self.worlds
        self.elapsed_steps = np.zeros(self.worlds, np.int64)
        self.last_obs = np.zeros((self.worlds, task.layout.size))
        self._started = np.zeros(self.worlds, bool)
        self._all_started = False  # every world reset at least once (then it stays so)
        self._all_ids = np.arange(self.worlds)

    # --- episodes ---------------------------------------------------------------------------------
    def reset(
        self,
        ids: np.ndarray | None = None,
        seeds: Sequence[int | None] | None = None,
        rngs: Sequence[np.random.Generator] | None = None,
    ) -> tuple[np.ndarray, dict]:
        """Start new episodes in worlds `ids` (None: all): world ids[j] is reseeded with
        seeds[j] when given and not None, takes rngs[j] when given, else continues its generator.
        Returns their observations (len(ids), k) and info (metrics, (len(ids),) each)."""
        ids = np.arange(self.worlds) if ids is None else np.asarray(ids, dtype=np.int64)
        for j, world in enumerate(ids):
            if rngs is not None:
                self.rngs[world] = rngs[j]
            elif (seeds is not None and seeds[j] is not None) or self.rngs[world] is None:
                self.rngs[world] = seeding.np_random(None if seeds is None else seeds[j])[0]
        world_rngs: list[np.random.Generator] = [self.rngs[w] for w in ids]  # type: ignore[misc]
        task, physics = self.task, self.physics
        physics.reset(ids)
        if self.randomize > 0:
            physics.bank.randomize(ids, world_rngs, self.randomize)
        pressure = task.initialize_episode(physics, ids, world_rngs)
        if task.variation.supply_scale < 1.0:
            pressure = np.minimum(pressure, physics.bank.supply_pressure)
        # the chambers' and the sensors' streams: children of each world's generator
        streams = [
            (np.random.default_rng(rng.integers(2**63)), np.random.default_rng(rng.integers(2**63)))
            for rng in world_rngs
        ]
        physics.start_muscles(ids, pressure, [bank for bank, _ in streams])
        task.after_start(physics, ids, world_rngs)
        measured = self.sensors.reset(ids, task.sense(physics)[ids], [sensor for _, sensor in streams])
        rows = np.zeros((self.worlds, measured.shape[1]))
        rows[ids] = measured
        self.last_obs[ids] = task.observation(physics, rows)[ids]  # row-wise: other rows ignored
        task.observed(physics, ids, self.last_obs[ids])
        self.elapsed_steps[ids] = 0
        self._started[ids] = True
        metrics = {name: value[ids] for name, value in task.metrics(physics).items()}
        return self.last_obs[ids].copy(), {"metrics": metrics}

    # --- the step ---------------------------------------------------------------------------------
    def step(
        self, actions: np.ndarray, validated: bool = False
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        """One control step of every world: actions (W, a), validated and clipped (unless the
        caller did: `validated`, float64 within the action space). Returns
        observations (W, k), rewards, terminated, truncated (W,) and info (arrays over worlds:
        the task's step quantities, `reward_terms`, `metrics`, `physics_unstable`)."""
        if not self._all_started:
            if not self._started.all():
                never = np.flatnonzero(~self._started).tolist()
                raise RuntimeError(f"call reset() before step(): world(s) {never} were never reset")
            self._all_started = True
        task, physics = self.task, self.physics
        if not validated:
            actions = validate_actions(actions, task.action_space, self.worlds)
        task.apply_action(physics, actions)
        physics.step(self.pneumatic_per_control, self._after_pneumatic_step)
        task.after_physics(physics)
        obs = task.observation(physics, self.sensors.measure(task.sense(physics)))
        terms = task.reward_terms(physics)
        reward = functools.reduce(np.add, terms.values())
        terminated = np.asarray(task.termination(physics), bool)
        self.elapsed_steps += 1
        if self.max_episode_steps is not None:
            truncated = self.elapsed_steps >= self.max_episode_steps
        else:
            truncated = np.zeros(self.worlds, bool)
        unstable = physics.unstable.copy()
        if np.count_nonzero(unstable):  # the world's state was reset by MuJoCo: keep its last observation
            obs[unstable] = self.last_obs[unstable]
            reward = np.where(unstable, 0.0, reward)
            terminated &= ~unstable
            truncated |= unstable
        self.last_obs = obs
        task.observed(physics, self._all_ids, obs)
        info: dict[str, Any] = dict(task.step_info(physics))
        info["reward_terms"] = terms
        info["metrics"] = task.metrics(physics)
        info["physics_unstable"] = unstable
        return obs.copy(), reward, terminated, truncated, info
