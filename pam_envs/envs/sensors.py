"""The sensors of every world: Gaussian noise and a latency of whole control steps.

A robot's task returns the exact measurements (W, k); each world's reading is the one sensed
`latency_steps` control steps ago plus `sensor_noise * noise_std` times a standard normal drawn
from that world's own generator (in blocks, `NormalBlocks`, so no per-world draw per step).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pam_envs.pneumatics.noise import NormalBlocks


class Sensors:
    def __init__(self, worlds: int, noise_std: np.ndarray, sensor_noise: float, latency_steps: int):
        self.noise_std = np.asarray(noise_std, dtype=float)
        # the noise's std per world and reading, (W, k): a same-shape operand in the step
        self._scale = np.broadcast_to(sensor_noise * self.noise_std, (worlds, self.noise_std.size)).copy()
        self.latency_steps = int(latency_steps)
        k = self.noise_std.size
        self._ring = np.zeros((worlds, self.latency_steps + 1, k))
        self._head = 0  # every world steps at every call, so one write position serves them all
        noisy = sensor_noise > 0 and bool(np.any(self.noise_std > 0))
        self._noise = NormalBlocks(worlds, (k,)) if noisy else None

    def reset(self, ids: np.ndarray, sensed: np.ndarray, rngs: Sequence[np.random.Generator]) -> np.ndarray:
        """Start worlds `ids` with every delayed reading equal to `sensed` (len(ids), k); return
        their first measurement."""
        self._ring[ids] = sensed[:, None, :]
        if self._noise is None:
            return sensed.copy()
        self._noise.reset(ids, rngs)
        return sensed + self._scale[ids] * self._noise.next(ids)

    def measure(self, sensed: np.ndarray) -> np.ndarray:
        """Record this control step's exact readings (W, k); return the delayed, noisy ones."""
        if self.latency_steps:
            self._ring[:, self._head] = sensed
            self._head = (self._head + 1) % (self.latency_steps + 1)
            delayed = self._ring[:, self._head]  # the oldest: sensed latency_steps calls ago
        else:
            delayed = sensed
        if self._noise is None:
            return delayed.copy()
        return delayed + self._scale * self._noise.next()
