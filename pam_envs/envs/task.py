"""Task: one robot's model, muscles, action, observation, reward and metrics, over arrays of worlds.

dm_control's split: the `Physics` steps the worlds; a `Task` says what they mean. Every method
works on arrays whose first axis is the world (W of them); none loops over worlds in the step
path. `ids` are sorted integer arrays of the worlds concerned; `rngs[j]` is world `ids[j]`'s
generator, the only source of that world's random draws, so a world seeded s behaves the same
in any batch and alone.

The step of the env (`pam_envs.envs.batch.PamBatch`), per control step:
    task.apply_action(physics, action)                    # (W, a), clipped to the action space
    pneumatic_per_control x [bank, bias, physics substeps, task.after_pneumatic_step(physics)]
    task.after_physics(physics)                           # once: fold what was sampled above
    measured = sensors.measure(task.sense(physics))       # delayed, noisy
    obs = task.observation(physics, measured); task.observed(physics, all worlds, obs)
    terms = task.reward_terms(physics)                    # reward = sum of the terms
    terminated = task.termination(physics)
    info = task.step_info(physics); info["metrics"] = task.metrics(physics)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from gymnasium import spaces

from pam_envs.assets import path as asset_path
from pam_envs.envs.layout import ObservationLayout
from pam_envs.envs.physics import Physics
from pam_envs.pneumatics.bank import MuscleBank
from pam_envs.pneumatics.checks import in_range
from pam_envs.pneumatics.drift import ParameterDrift
from pam_envs.pneumatics.hysteresis import MaxwellSlip

SUPPLY_SCALE_RANGE = (0.5, 1.5)  # supply_scale accepted: from half the rated supply to 1.5 x
MAX_DRIFT = 0.5  # the largest relative std of the muscles' drift accepted
HYSTERESIS_SCALE_RANGE = (0.0, 10.0)  # hysteresis_scale accepted (0: no hysteresis)


@dataclass(frozen=True)
class Variation:
    """The variations every robot accepts as env kwargs (besides `sensor_noise`, `latency` and
    `randomize`, which `PamBatch` applies itself); the defaults leave every robot as it is, bit
    for bit. A task's `make_bank` applies them through the methods below.

    Args:
        supply_scale: factor on every supply line of the robot's valves (gauge pressures, e.g.
            a regulated line the valves switch to) and on the bank's bound, in [0.5, 1.5]; the
            commands keep their nominal range (a command above the lowered supply saturates).
        drift: relative std of a slow random walk of each muscle's strength (`ParameterDrift`,
            60 s correlation time; Tomori2018 §5.2 blames time-varying PAMs), in [0, 0.5], 0: off.
        hysteresis_scale: factor on the width of the muscles' Maxwell-slip hysteresis loop, in
            [0, 10]; a robot whose muscles have no hysteresis accepts only 1.
    """

    supply_scale: float = 1.0
    drift: float = 0.0
    hysteresis_scale: float = 1.0

    def __post_init__(self):
        low, high = SUPPLY_SCALE_RANGE
        object.__setattr__(self, "supply_scale", float(in_range("supply_scale", self.supply_scale, low, high)))
        object.__setattr__(self, "drift", float(in_range("drift", self.drift, 0.0, MAX_DRIFT)))
        low, high = HYSTERESIS_SCALE_RANGE
        scale = float(in_range("hysteresis_scale", self.hysteresis_scale, low, high))
        object.__setattr__(self, "hysteresis_scale", scale)

    def supply(self, pressure):
        """A supply (line) pressure, gauge Pa (scalar or array), scaled."""
        return pressure * self.supply_scale

    def drift_model(self, n: int, worlds: int) -> ParameterDrift | None:
        """The drift of n muscles in `worlds` worlds (None when off)."""
        return ParameterDrift(n, self.drift, worlds=worlds) if self.drift > 0 else None

    def hysteresis_model(self, n: int, width: float, worlds: int) -> MaxwellSlip | None:
        """The Maxwell-slip hysteresis of n muscles whose nominal loop width is `width` (N), scaled
        (None when the width is 0)."""
        width = width * self.hysteresis_scale
        return MaxwellSlip(n, width, worlds=worlds) if width > 0 else None


class Task:
    """Subclasses set the class attributes below and implement the abstract methods.

    Class attributes:
        model_xml: the MJCF asset (or override `build_spec`).
        pam_tendons: the PAM tendons, in the bank's muscle order.
        tendon_offset: m, PAM length = tendon length - offset.
        control_dt, pneumatic_dt: s, the env step and the bank step.
        camera_name: the camera `render()` uses (None: free camera).
    Instance attributes set in `__init__`: `layout` (ObservationLayout), `action_space` (one
    world's Box), `noise_std` (std of each `sense()` entry at sensor_noise=1), `metric_names`.
    `variation` (`Variation`, set by `PamBatch` before `make_bank`): what `make_bank` (and the
    episodes' initial pressures) apply.
    """

    model_xml: str
    pam_tendons: tuple[str, ...]
    tendon_offset: float | np.ndarray = 0.0
    control_dt: float
    pneumatic_dt: float
    camera_name: str | None = None

    layout: ObservationLayout
    action_space: spaces.Box
    noise_std: np.ndarray
    metric_names: tuple[str, ...]
    variation: Variation = Variation()

    # --- the model --------------------------------------------------------------------------------
    def build_spec(self) -> mujoco.MjSpec:
        """The robot's model as an MjSpec (default: the MJCF asset `model_xml`); geometry that
        the robot's parameters also hold is built here from them."""
        return mujoco.MjSpec.from_file(str(asset_path(self.model_xml)))

    def configure_model(self, model: mujoco.MjModel) -> None:
        """Write the robot's constants into the compiled model, before the worlds copy it."""

    def make_bank(self, worlds: int) -> MuscleBank:
        """The muscles and valves of `worlds` worlds, with `self.variation` applied."""
        raise NotImplementedError

    def bind(self, physics: Physics) -> None:
        """Once, after the worlds exist: look up ids, allocate per-world task state (W, ...)."""

    # --- episodes ---------------------------------------------------------------------------------
    def initialize_episode(self, physics: Physics, ids: np.ndarray, rngs: Sequence[np.random.Generator]) -> np.ndarray:
        """Set the state of worlds `ids` (just reset to the model's defaults) and their task
        state; return their muscles' initial gauge pressures (len(ids), n), Pa."""
        raise NotImplementedError

    def after_start(self, physics: Physics, ids: np.ndarray, rngs: Sequence[np.random.Generator]) -> None:
        """After the muscles of worlds `ids` started (their forces act): e.g. settle them."""

    # --- the step ---------------------------------------------------------------------------------
    def apply_action(self, physics: Physics, action: np.ndarray) -> None:
        raise NotImplementedError

    def after_pneumatic_step(self, physics: Physics) -> None:
        """After every pneumatic step of every world (inner loops, applied torques, samples)."""

    def after_physics(self, physics: Physics) -> None:
        """Once per control step, after its pneumatic steps and before sensing: e.g. fold the
        samples `after_pneumatic_step` took into running peaks (a few array operations per
        control step instead of per pneumatic step)."""

    def sense(self, physics: Physics) -> np.ndarray:
        """The exact measurements (W, k)."""
        raise NotImplementedError

    def observation(self, physics: Physics, measured: np.ndarray) -> np.ndarray:
        """The observation (W, layout.size) from the delayed, noisy measurements."""
        return measured

    def observed(self, physics: Physics, ids: np.ndarray, obs: np.ndarray) -> None:
        """The observations (len(ids), k) just delivered to worlds `ids` (after a reset or a
        step): for in-robot loops that act on what the agent saw (a pressure loop, a planner)."""

    def reward_terms(self, physics: Physics) -> dict[str, np.ndarray]:
        """The reward's terms, (W,) each; the reward is their sum. Updates running metrics."""
        raise NotImplementedError

    def termination(self, physics: Physics) -> np.ndarray:
        return np.zeros(physics.worlds, bool)

    def step_info(self, physics: Physics) -> dict[str, np.ndarray]:
        """Extra per-step quantities for `info`, (W,) each."""
        return {}

    def metrics(self, physics: Physics) -> dict[str, np.ndarray]:
        """The paper's metrics as running aggregates, (W,) each, names `metric_names`."""
        raise NotImplementedError
