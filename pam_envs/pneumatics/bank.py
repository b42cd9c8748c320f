"""One object that advances all muscles of W copies ("worlds") of a robot and their valves:
command -> force, state over (worlds, muscles).

The chamber of muscle i holds air of absolute pressure p_i in the volume V_i(l_i) + dead volume
(tubing, reservoirs). Over a step dt the valves give the mean mass flow into each chamber; the
bank applies the volume change polytropically, then adds the valves' mass at the new volume:

    p' = p (V / V')^n + n R T ṁ dt / V'

(n = 1: isothermal, exact for the ideal gas, p' V' = (m + ṁ dt) R T; n = 1.4: adiabatic).
A muscle cannot reach a pressure beyond the highest line feeding it nor below the atmosphere:
the exact solution never does, and the bank enforces those bounds against integration error.

Every world runs the same elementwise arithmetic: world i of a W-world bank gives bitwise the
pressures, forces and air of a 1-world bank fed world i's commands, lengths, resets and
generators. Arrays the bank hands out (`force`, `stiffness`, `pressure`, `t`, `air_used`) are
never modified by it afterwards.
"""

from collections.abc import Sequence

import numpy as np

from pam_envs.pneumatics.checks import as_array, count, generators, in_range, non_negative, positive, world_ids
from pam_envs.pneumatics.constants import P_ATM, R_AIR, T_AIR
from pam_envs.pneumatics.orifice import check_pressure
from pam_envs.pneumatics.valves import check_dt


class MuscleBank:
    """Muscles sharing one force law, one volume law and a list of valves (each serving all n
    muscles of all W worlds).

    Args:
        force_law: a `ForceLaw` (vectorized over the n muscles).
        volume: an object with `volume(length) -> m^3` (e.g. `BraidVolume`).
        valves: valves with `mass_flows(t, dt, p_abs, volume)`; their flows add up. Build each
            with this bank's n and `worlds`.
        supply_pressure: gauge Pa of the supply (upper bound of every chamber's pressure).
        dead_volume: m^3 of tubing / reservoir per muscle.
        damping: N s/m, viscous friction of the braid, (n,); not in `force` (the static force):
            the MuJoCo coupling adds damping * velocity at every physics step.
        temperature: K; polytropic_index: 1 (isothermal) to 1.4 (adiabatic).
        hysteresis: optional `MaxwellSlip`; drift: optional `ParameterDrift` (same n, worlds).
        worlds: W >= 1, the copies of the robot stepped together.

    State: `pressure` (gauge Pa), `force` (N), `stiffness` (N/m), `force_scale`, all (W, n);
    `t` (s) and `air_used` (kg), (W,), each world's since its reset.
    """

    def __init__(
        self,
        force_law,
        volume,
        valves,
        supply_pressure,
        dead_volume=0.0,
        damping=0.0,
        temperature=T_AIR,
        polytropic_index=1.0,
        hysteresis=None,
        drift=None,
        worlds: int = 1,
    ):
        self.force_law, self.volume_law, self.valves = force_law, volume, list(valves)
        self.worlds = count("worlds", worlds)
        n = force_law.n
        for part in (*self.valves, hysteresis, drift):
            if part is not None and (part.worlds, part.n) != (self.worlds, n):
                raise ValueError(
                    f"{type(part).__name__} serves worlds={part.worlds} of n={part.n} muscles, the bank "
                    f"worlds={self.worlds} of n={n}: build it with the bank's worlds and n"
                )
        for valve in self.valves:
            for name in valve.randomizable:
                if np.shape(getattr(valve, name)) != (self.worlds, n):
                    raise ValueError(
                        f"{type(valve).__name__}.{name} must have shape (worlds, n) = "
                        f"{(self.worlds, n)}, got {np.shape(getattr(valve, name))}"
                    )
        self.supply_pressure = float(positive("supply_pressure (gauge Pa, must exceed atmosphere)", supply_pressure))
        self.dead_volume = non_negative("dead_volume", dead_volume, n=n)
        self.damping = non_negative("damping", damping, n=n)
        self.temperature = float(positive("temperature", temperature))
        self.polytropic_index = float(in_range("polytropic_index", polytropic_index, 1.0, 1.4))
        self._nrt = self.polytropic_index * R_AIR * self.temperature  # J/kg: p' = p + n R T ṁ dt / V
        self._p_max = P_ATM + self.supply_pressure  # Pa absolute
        self.hysteresis, self.drift = hysteresis, drift
        shape = (self.worlds, n)
        self.force_scale = np.ones(shape)  # domain randomization of the muscles' strength, per world
        self._scale = np.ones(shape)  # force_scale at the reset (times the drift)
        self._nominal: list[dict[str, np.ndarray]] | None = None
        self._t, self._air = np.zeros(self.worlds), np.zeros(shape)  # _air: kg per muscle
        self._p_abs, self._volume = np.full(shape, P_ATM), np.zeros(shape)
        self.force, self.stiffness = np.zeros(shape), np.zeros(shape)
        # the step's world-shaped copies of the laws and parameters: every operation same-shape
        self._step_law = force_law.for_worlds(self.worlds) if hasattr(force_law, "for_worlds") else force_law
        self._step_volume = volume.for_worlds(self.worlds) if hasattr(volume, "for_worlds") else volume
        self._dead = np.broadcast_to(self.dead_volume, shape).copy()
        self._atm, self._max = np.full(shape, P_ATM), np.full(shape, self._p_max)
        self._nrt_w, self._zero = np.full(shape, self._nrt), np.zeros(shape)
        self._dt: float | None = None  # the last dt
        self._dt_w: np.ndarray | None = None  # it as a (W, n) array
        # the valves' flows on validated inputs (`_mass_flows`; any other valve: its `mass_flows`)
        self._flows = [getattr(valve, "_mass_flows", valve.mass_flows) for valve in self.valves]
        self.reset(None, np.zeros(n), force_law.rest_length)

    @property
    def n(self) -> int:
        return self.force_law.n

    @property
    def pressure(self) -> np.ndarray:
        """Gauge pressure of each chamber (Pa), (W, n)."""
        return self._gauge.copy()  # _p_abs - P_ATM, computed once per step

    @property
    def t(self) -> np.ndarray:
        """Each world's clock (s), (W,): time since its reset."""
        return self._t.copy()

    @property
    def air_used(self) -> np.ndarray:
        """Air drawn from the supply by each world since its reset (kg), (W,)."""
        return np.add.reduce(self._air, axis=1)

    def reset(self, ids: np.ndarray | None, p_gauge, length, rngs: Sequence[np.random.Generator] | None = None) -> None:
        """Start worlds `ids` (sorted ints, None: all) at gauge pressures `p_gauge` (Pa) and
        lengths `length` (m), both (len(ids), n) or (n,), valves at rest; the others untouched.
        `rngs`: one generator per reset world for the drift (None: each seeded with 0)."""
        ids = world_ids(ids, self.worlds)
        shape = (ids.size, self.n)
        p = in_range("p_gauge", p_gauge, 0.0, self.supply_pressure, shape=shape)
        length = as_array("length", length, shape=shape)
        self._t[ids], self._air[ids] = 0.0, 0.0
        self._p_abs[ids] = p + P_ATM
        self._volume[ids] = self.volume_law.volume(length) + self.dead_volume
        pressure = self._p_abs[ids] - P_ATM
        self._gauge = self._p_abs - P_ATM
        for valve in self.valves:
            valve.reset(ids)
        if self.hysteresis is not None:
            self.hysteresis.reset(ids, pressure)  # relaxed: no force offset at the reset
        if self.drift is not None:
            self.drift.reset(ids, [np.random.default_rng(0) for _ in ids] if rngs is None else rngs)
        self._scale[ids] = self.force_scale[ids]
        # every muscle at full strength, no drift: the step skips the (exact) multiplications by 1
        self._unscaled = self.drift is None and not np.any(self._scale != 1.0)
        force, stiffness = self.force_law.force_and_stiffness(pressure, length)
        self.force, self.stiffness = self.force.copy(), self.stiffness.copy()
        self.force[ids], self.stiffness[ids] = self._scale[ids] * force, self._scale[ids] * stiffness

    def step(self, dt: float, length, check: bool = True) -> None:
        """Advance every chamber of every world by dt (s) to the muscles' new lengths (m, (W, n));
        update the forces.

        The volume change acts first (polytropically), then the valves' mean flows over dt at that
        state, so a regulator's lag also absorbs the pressure disturbance of the motion.
        `check`: validate the chambers' pressures before the valves (finite, > 0); a caller
        stepping many times per control step may check once per control step."""
        p_abs = self._p_abs
        if type(length) is not np.ndarray or length.dtype != np.float64:
            length = np.asarray(length, dtype=float)
        if length.shape != p_abs.shape:
            raise ValueError(f"length must have shape (worlds, n) = {p_abs.shape}, got {length.shape}")
        if dt != self._dt:  # validated once per distinct dt (the valves' own checks are skipped)
            self._dt_w = np.full(p_abs.shape, check_dt(dt))
            self._dt = dt
        dt_w = self._dt_w
        volume = self._step_volume.volume(length) + self._dead
        n = self.polytropic_index
        ratio = self._volume / volume
        p = p_abs * (ratio if n == 1.0 else ratio**n)
        flows = self._flows
        if flows:
            if check:  # once for all valves (their public mass_flows check it too)
                check_pressure("p_abs", p)
            t = self._t
            chamber, supply = flows[0](t, dt, p, volume)
            for flow in flows[1:]:  # the same left-to-right sums as before
                more_chamber, more_supply = flow(t, dt, p, volume)
                chamber = chamber + more_chamber
                supply = supply + more_supply
            self._air += supply * dt_w
            p += self._nrt_w * chamber * dt_w / volume
        np.maximum(p, self._atm, out=p)
        self._p_abs = np.minimum(p, self._max, out=p)
        self._volume = volume
        self._t += dt
        if self.drift is not None:
            self._scale = self.force_scale * self.drift.step(dt)
        self._gauge = pressure = p - self._atm
        force, stiffness = self._step_law.force_and_stiffness(pressure, length)
        if not self._unscaled:
            force, stiffness = self._scale * force, self._scale * stiffness
        if self.hysteresis is not None:
            force = np.maximum(force - self.hysteresis.step(pressure), self._zero)
        self.force, self.stiffness = force, stiffness

    def randomize(self, ids: np.ndarray | None, rngs: Sequence[np.random.Generator], spread: float) -> None:
        """Scale muscle strength and each valve's `randomizable` parameters of worlds `ids` (sorted
        ints, None: all) by factors drawn uniformly in [1 - spread, 1 + spread] (per muscle), from
        the nominal values, each world's from its generator in `rngs`; call it before resetting
        those worlds (their strength is latched at the reset)."""
        ids = world_ids(ids, self.worlds)
        rngs = generators(rngs, ids.size)
        spread = float(in_range("randomize", spread, 0.0, 0.9))
        if self._nominal is None:
            self._nominal = [{name: np.array(getattr(v, name)) for name in v.randomizable} for v in self.valves]
        for i, rng in zip(ids, rngs):
            self.force_scale[i] = rng.uniform(1 - spread, 1 + spread, self.n)
            for valve, nominal in zip(self.valves, self._nominal):
                for name, value in nominal.items():
                    getattr(valve, name)[i] = value[i] * rng.uniform(1 - spread, 1 + spread, value[i].shape)
