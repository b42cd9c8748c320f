"""Maxwell-slip hysteresis of a muscle's force (Chandrapal2011 §7.3.3, [MIN 10]).

The braid's dry friction makes the force depend on the direction of pressure change: a bank of
elasto-slip elements, element i with stiffness k_i (N/Pa) and slip force f_i (N), driven by the
gauge pressure. Each element stretches with the pressure change until it slips at ±f_i; the sum
is subtracted from the static force, so the force lags the pressure (lower while inflating,
higher while deflating) and the loop's half-width tends to Σ f_i.
"""

import numpy as np

from pam_envs.pneumatics.checks import as_array, count, non_negative, positive, world_ids


class MaxwellSlip:
    def __init__(self, n: int, width: float = 10.0, elements: int = 4, pressure_span: float = 1e5, worlds: int = 1):
        """`width` (N): total slip force Σ f_i, split evenly; element i slips after a pressure
        change of (i + 1) / elements * `pressure_span` (Pa), giving a smooth loop. State of n
        muscles in `worlds` worlds: (W, n, elements)."""
        self.n = count("n (number of muscles)", n)
        self.worlds = count("worlds", worlds)
        elements = count("elements", elements)
        non_negative("width", width)
        positive("pressure_span", pressure_span)
        self.slip_force = np.full(elements, width / elements)
        self.stiffness = self.slip_force / (pressure_span * np.arange(1, elements + 1) / elements)
        self._floor = -self.slip_force
        self.state = np.zeros((self.worlds, self.n, elements))
        self._last = np.zeros((self.worlds, self.n))

    def reset(self, ids: np.ndarray | None, p_gauge_rows) -> None:
        """Relax the elements of worlds `ids` (sorted ints, None: all) at gauge pressures
        `p_gauge_rows` (Pa, shape (len(ids), n) or (n,))."""
        ids = world_ids(ids, self.worlds)
        self.state[ids] = 0.0
        self._last[ids] = as_array("p_gauge_rows", p_gauge_rows, shape=(ids.size, self.n))

    def step(self, p_gauge) -> np.ndarray:
        """Advance every world with the new gauge pressures (W, n); return the force offset (N, (W, n))
        to subtract. An ndarray `p_gauge` is kept until the next step, not copied: do not modify it."""
        p_gauge = np.asarray(p_gauge, dtype=float)
        delta = (p_gauge - self._last)[..., None]
        self._last = p_gauge
        np.minimum(np.maximum(self.state + self.stiffness * delta, self._floor), self.slip_force, out=self.state)
        return np.add.reduce(self.state, axis=-1)
