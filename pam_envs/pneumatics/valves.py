"""Valve models: command -> mass flow into each chamber, vectorized over W worlds of n muscles.

Every valve has the interface the `MuscleBank` calls:

    valve.worlds, valve.n              worlds W and muscles per world served
    valve.rate_hz                      its own update rate (None: continuous); commands set with
                                       `set_command` take effect at its next tick
    valve.set_command(u)               every world's commands at once, shape (W, n) (or as
                                       documented per class), in the physical units of the class
    valve.mass_flows(t, dt, p_abs, volume) -> (mdot_chamber, mdot_supply)
        mean mass flow (kg/s, (W, n)) over [t, t+dt]: net into each chamber, and drawn from the
        supply (air consumption, >= 0); p_abs chamber absolute pressure (Pa, (W, n)), volume
        (m^3, (W, n), incl. dead volume); t (s, (W,)) is each world's clock, 0 after its reset
    valve.reset(ids=None)              initial state of worlds `ids` (sorted ints, None: all),
                                       commands at their neutral value; the others untouched
    valve.randomizable                 names of per-muscle (W, n) parameter arrays that domain
                                       randomization may scale per world; they are read at every
                                       reset and command (`set_command`: what is derived from them
                                       alone is kept until then; the others are set at
                                       construction only)

Each world has its own clock: a valve ticks in the worlds whose clock reached its next tick and
updates only those (masks), so worlds reset at different times run out of phase. World i of W
worlds computes exactly (bitwise) what a 1-world valve fed world i's inputs computes.
Supply and line pressures are gauge (Pa) at the API, absolute inside. Air at `temperature`.
"""

import math

import numpy as np

from pam_envs.pneumatics.checks import count, first_bad_world, in_range, non_negative, per_world, positive, world_ids
from pam_envs.pneumatics.constants import P_ATM, R_AIR, RHO_ANR, T_AIR
from pam_envs.pneumatics.orifice import CD, check_pressure, nominal_area, orifice_flow, sqrt_flow

Flows = tuple[np.ndarray, np.ndarray]  # (mdot_chamber, mdot_supply), kg/s, (W, n) each
_EPS_T = 1e-9  # s, clock tolerance: a tick at t + 1 ns counts as due at t (float sums of dt)
_INLET_EXHAUST = np.array([1.0, -1.0])  # a signed opening or duty x: inlet max(x, 0), exhaust max(-x, 0)

# Festo MHE2-MS1H-3/2G (Chandrapal2011 §7.4): assumed: 100 l/min standard nominal flow of the MH2 series
# (Festo catalogue; Chandrapal2011 gives none), measured from 6 to 5 bar gauge as for Festo's qnN.
AREA_MHE2 = float(nominal_area(100e-3 / 60, P_ATM + 6e5, P_ATM + 5e5))  # m^2, about 2.1 mm^2
# Festo MHJ9 (Meng2015 §III-A): 160 l/min at a 6 bar pressure gradient, Q = a_v sqrt(Δp) (Meng2015 eq. 4).
AV_MHJ9 = 160e-3 / 60 / np.sqrt(6e5)  # m^3/(s Pa^0.5) of air at ANR


def check_dt(dt) -> float:
    """Bank step (s), finite and > 0 (plain float test: this runs at every step)."""
    dt = float(dt)
    if not 0.0 < dt < np.inf:
        raise ValueError(f"dt (s) must lie in (0, inf), got {dt!r}")
    return dt


def ramp(x, target, rate, dt, limits=None):
    """Move x linearly toward `target` at `rate` (1/s), stopping there: (mean over dt, end value).
    `limits`: (-rate dt, rate dt) if the caller keeps them."""
    low, high = (-(rate * dt), rate * dt) if limits is None else limits
    step = np.minimum(np.maximum(target - x, low), high)
    end = x + step
    moving = np.abs(step) / rate  # s spent moving (<= dt)
    return (moving * (x + end) / 2 + (dt - moving) * end) / dt, end


def _merge(due, new, old):
    """`new` in the worlds where the clock ticked, `old` elsewhere; `due` is True (all worlds) or
    a mask (W,) over the leading axis."""
    if due is True:
        return new
    return np.where(due.reshape(due.shape + (1,) * (np.ndim(new) - 1)), new, old)


def _knots(columns):
    """(m, n, 2) arrays stacked along a new last axis (a view): np.stack(columns, axis=-1) with
    less overhead."""
    return np.array(columns).transpose(1, 2, 3, 0)


def _among(worlds, mask):
    """The worlds (a slice of all or an index array) where `mask` (one entry per world) is true."""
    return np.flatnonzero(mask) if isinstance(worlds, slice) else worlds[mask]


class Valve:
    """Shared clock of the valves: `rate_hz`, ticks at k / rate_hz of each world's clock."""

    randomizable: tuple[str, ...] = ()

    def __init__(self, n, rate_hz, temperature, worlds):
        self.n = count("n (number of muscles)", n)
        self.worlds = count("worlds", worlds)
        self.rate_hz = None if rate_hz is None else float(positive("rate_hz", rate_hz))
        self.temperature = float(positive("temperature (K)", temperature))
        self._next_tick = np.zeros(self.worlds)
        self._memos = {}  # name -> (dt, key, arrays), see `_memo`

    def reset(self, ids: np.ndarray | None = None) -> None:
        """Initial state and neutral command in worlds `ids` (sorted ints, None: all)."""
        ids = world_ids(ids, self.worlds)
        self._next_tick[ids] = 0.0
        self._memos.clear()
        self._reset(ids)

    def _reset(self, ids):
        raise NotImplementedError

    def mass_flows(self, t: np.ndarray, dt: float, p_abs: np.ndarray, volume: np.ndarray) -> Flows:
        """Mean mass flows over [t, t+dt] (see the module docstring); dt and p_abs validated."""
        dt = check_dt(dt)
        return self._mass_flows(t, dt, check_pressure("p_abs", p_abs), volume)

    def _mass_flows(self, t, dt, p_abs, volume) -> Flows:
        """`mass_flows` on inputs already validated (the bank validates them once per step)."""
        raise NotImplementedError

    def _memo(self, name, compute, dt, key=None):
        """`compute()` (arrays derived from the parameters, the step dt and `key`, an array of the
        state compared by identity), kept until dt or `key` changes, or the next reset or command:
        the valve's parameters are read again then. The same operations, done once per command
        instead of at every bank step."""
        entry = self._memos.get(name)
        if entry is None or entry[0] != dt or entry[1] is not key:
            entry = self._memos[name] = (dt, key, compute())
        return entry[2]

    def _full(self, name, shape, value):
        """A cached read-only array of `shape` filled with `value` (recomputed when either changes)."""
        cache = self.__dict__.setdefault("_full_cache", {})
        entry = cache.get(name)
        if entry is None or entry[0] != value or entry[1].shape != shape:
            array = np.full(shape, value)
            array.flags.writeable = False
            entry = cache[name] = (value, array)
        return entry[1]

    def _ticks(self, t):
        """The worlds whose clock ticks at their time t (s, (W,)): None (no world), True (every
        world; always if continuous) or a mask (W,)."""
        if self.rate_hz is None:
            return True
        due = t + _EPS_T >= self._next_tick
        ticking = np.count_nonzero(due)
        if ticking == 0:
            return None
        due = True if ticking == self.worlds else due
        self._next_tick = _merge(due, (np.floor(t * self.rate_hz + _EPS_T) + 1.0) / self.rate_hz, self._next_tick)
        return due

    def _command_array(self, u, trailing=()):
        """`u` as a new finite float array of shape (W, n, *trailing)."""
        array = np.array(u, dtype=float)
        shape = (self.worlds, self.n, *trailing)
        if array.shape != shape:
            raise ValueError(
                f"command must have shape {shape} (worlds, muscles{', ...' if trailing else ''}), "
                f"got shape {array.shape}"
            )
        _reject(array, np.isfinite(array), "command must be finite")
        return array


def _reject(array, ok, message):
    """ValueError `message` showing the commands of the first world where `ok` is false."""
    world = first_bad_world(ok)
    if world is not None:
        raise ValueError(f"{message}, got {array[world]!r} in world {world}")


class _InletExhaust:
    """Pressures across an inlet (supply -> chamber, port 0) and an exhaust (chamber ->
    atmosphere, port 1), shape (W, n, 2) each, so that both flows take one orifice evaluation."""

    def __init__(self, supply_pressure, worlds):
        self.upstream = np.full((worlds, supply_pressure.size, 2), P_ATM)
        self.upstream[..., 0] = P_ATM + supply_pressure
        self.downstream = np.full_like(self.upstream, P_ATM)

    def at(self, p_abs) -> tuple[np.ndarray, np.ndarray]:
        """(upstream, downstream) with the chambers at `p_abs` (Pa absolute, (W, n)); arrays reused."""
        self.upstream[..., 1] = p_abs
        self.downstream[..., 0] = p_abs
        return self.upstream, self.downstream


class PressureRegulator(Valve):
    """Electro-pneumatic pressure regulator (e.g. SMC ITV1050 of Tomori2018 §3): the chamber pressure
    follows the target with a first-order lag p(s)/u(s) = K_m / (T_m s + 1)
    (Chandrapal2011 eq. 7.3).

    Command: target gauge pressure (Pa), shape (W, n), clipped to [0, supply_pressure]; the steady
    pressure is min(gain * target, supply). Neutral command 0 Pa.
    The mass flow is the one that moves the chamber along the exact exponential over dt at fixed
    volume, ṁ = (p_next - p) V / (n R T dt), with the bank's `polytropic_index` n and
    `temperature` T (they must match the bank's); the supply gives max(ṁ, 0).

    Args: n muscles; supply_pressure (gauge Pa, > 0); time_constant T_m (s, > 0); gain K_m (> 0);
    rate_hz (None: continuous regulator); temperature (K); polytropic_index (1 to 1.4); worlds W.
    """

    randomizable = ("time_constant", "gain")

    def __init__(
        self,
        n,
        *,
        supply_pressure,
        time_constant,
        gain=1.0,
        rate_hz=None,
        temperature=T_AIR,
        polytropic_index=1.0,
        worlds: int = 1,
    ):
        super().__init__(n, rate_hz, temperature, worlds)
        self.supply_pressure = positive("supply_pressure (gauge Pa)", supply_pressure, n=self.n)
        self.time_constant = per_world(positive("time_constant (s)", time_constant, n=self.n), self.worlds)
        self.gain = per_world(positive("gain", gain, n=self.n), self.worlds)
        self.polytropic_index = float(in_range("polytropic_index", polytropic_index, 1.0, 1.4))
        self._command = np.zeros((self.worlds, self.n))
        self._target = np.zeros((self.worlds, self.n))
        self._supply_w = per_world(self.supply_pressure, self.worlds)
        self._lowest_supply = float(np.min(self.supply_pressure))  # Pa gauge, of the fast path in set_command
        self._atm_w, self._zero_w = np.full((self.worlds, self.n), P_ATM), np.zeros((self.worlds, self.n))
        self.reset()

    def _reset(self, ids):
        self._command[ids] = 0.0
        self._target[ids] = 0.0

    def set_command(self, u) -> None:
        array = np.array(u, dtype=float)
        if array.shape == (self.worlds, self.n):  # fast path: finite and in [0, supply], which the clip keeps
            low, high = np.minimum.reduce(array, axis=None), np.maximum.reduce(array, axis=None)
            if low >= 0.0 and high <= self._lowest_supply:
                self._command = array
                self._memos.clear()
                return
        self._command = np.minimum(np.maximum(self._command_array(u), 0.0), self.supply_pressure)
        self._memos.clear()

    def _mass_flows(self, t, dt, p_abs, volume) -> Flows:
        due = self._ticks(t)
        if due is not None:
            self._target = _merge(due, self._command, self._target)
        shape = p_abs.shape  # (W, n): parameters and constants world-shaped (same values, same operations)
        target = self._memo(
            "target", lambda: self._atm_w + np.minimum(self.gain * self._target, self._supply_w), dt, self._target
        )
        decay = self._memo("decay", lambda: np.exp(self._full("-dt", shape, -dt) / self.time_constant), dt)
        p_next = target + (p_abs - target) * decay
        denominator = self._full("nRTdt", shape, self.polytropic_index * R_AIR * self.temperature * dt)
        mdot = (p_next - p_abs) * volume / denominator
        return mdot, np.maximum(mdot, self._zero_w)


class ProportionalValve(Valve):
    """Proportional flow-control valve with an embedded PID pressure loop at its own rate
    (Li2025 §3.2: proportional valves with pressure sensors in a PID loop,
    60 Hz; §5.2 / Table 3: the PID reaches the late-stage pressures within 200 ms).

    Command: target gauge pressure (Pa), shape (W, n); neutral 0 Pa; `set_command(target,
    shut=mask)` closes the valves of the muscles where `mask` (W, n) is true (no flow; the PID
    keeps tracking). At each tick (1 / rate_hz) the PID, on the
    pressure error e (Pa), sets the spool command
        u = clip(kp e + ki ∫e dt - kd dp/dt, -1, 1)
    (u > 0 opens supply -> chamber, u < 0 chamber -> exhaust; derivative on the measurement, no
    kick at set-point steps; anti-windup: the integral is frozen while u saturates in the
    direction of e). The spool opening x follows u with a first-order lag (`spool_time_constant`),
    integrated exactly over dt; the flow is `orifice_mass_flow` through area * |x̄| (x̄ its mean
    over dt).
    Defaults (assumed: Li2025 gives neither gains nor valve size): area 2 mm^2 (cd 0.8) and gains
    that take a 50 cm^3 chamber from 0 to 0.4 MPa at a 0.6 MPa supply to within 5 % in 0.14 s
    without overshoot (30-100 cm^3: 0.09-0.26 s, no overshoot), tests/pneumatics/test_valves.py.
    ki = 0 by default: the chamber integrates the flow, so PD already has no steady error, while
    an integral term leaves a slow tail of time constant kp / ki after each step.

    Args: n; supply_pressure (gauge Pa); area (m^2, fully open); kp (1/Pa), ki (1/(Pa s)),
    kd (s/Pa); rate_hz (None: PID at every bank step); spool_time_constant (s); cd; temperature;
    worlds W.
    """

    randomizable = ("area", "spool_time_constant")

    def __init__(
        self,
        n,
        *,
        supply_pressure,
        area=2.0e-6,
        kp=7.0e-6,
        ki=0.0,
        kd=1.0e-7,
        rate_hz=60.0,
        spool_time_constant=0.005,
        cd=CD,
        temperature=T_AIR,
        worlds: int = 1,
    ):
        super().__init__(n, rate_hz, temperature, worlds)
        self.supply_pressure = positive("supply_pressure (gauge Pa)", supply_pressure, n=self.n)
        self.area = per_world(non_negative("area (m^2)", area, n=self.n), self.worlds)
        self.kp = non_negative("kp (1/Pa)", kp, n=self.n)
        self.ki = non_negative("ki (1/(Pa s))", ki, n=self.n)
        self.kd = non_negative("kd (s/Pa)", kd, n=self.n)
        self.spool_time_constant = per_world(
            positive("spool_time_constant (s)", spool_time_constant, n=self.n), self.worlds
        )
        self.cd = float(in_range("cd", cd, 0.0, 1.0, low_open=True))
        self._ports = _InletExhaust(self.supply_pressure, self.worlds)
        self._sqrt_t = math.sqrt(self.temperature)
        shape = (self.worlds, self.n)
        self._command, self._integral, self._u, self._x = (np.zeros(shape) for _ in range(4))
        self._previous = np.zeros(shape)  # gauge pressure at the previous tick
        self._fresh = np.ones(self.worlds, bool)  # no tick since the reset: no derivative yet
        self._passing = np.ones(shape)  # 0 where the valve is shut
        self._constants = (
            np.ones(shape),
            np.full(shape, self.cd),
            np.full(shape, self._sqrt_t),
            np.broadcast_to(_INLET_EXHAUST, (*shape, 2)).copy(),
            np.zeros((*shape, 2)),
        )
        self.reset()

    def _reset(self, ids):
        for state in (self._command, self._integral, self._u, self._x):
            state[ids] = 0.0
        self._fresh[ids] = True
        self._passing[ids] = 1.0

    def set_command(self, u, shut=None) -> None:
        command, shape = self._command_array(u), (self.worlds, self.n)
        try:
            closed = np.broadcast_to(np.asarray(False if shut is None else shut, bool), shape)
        except ValueError:
            raise ValueError(f"shut must broadcast to shape {shape}, got shape {np.shape(shut)}") from None
        self._command, self._passing = command, 1.0 - closed
        self._memos.clear()

    @property
    def spool_command(self) -> np.ndarray:
        """The PID's latest output u in [-1, 1], (W, n)."""
        return self._u.copy()

    def _pid(self, p_gauge, period, due):
        error = self._command - p_gauge
        rate = (p_gauge - self._previous) / period
        if np.count_nonzero(self._fresh):
            rate = np.where(self._fresh[:, None], 0.0, rate)
            self._fresh[slice(None) if due is True else due] = False
        integral = self._integral + error * period
        raw = self.kp * error + self.ki * integral - self.kd * rate
        winding = ((raw > 1.0) & (error > 0.0)) | ((raw < -1.0) & (error < 0.0))
        integral = np.where(winding, self._integral, integral)
        u = np.minimum(np.maximum(self.kp * error + self.ki * integral - self.kd * rate, -1.0), 1.0)
        self._integral = _merge(due, integral, self._integral)
        self._u = _merge(due, u, self._u)
        self._previous = _merge(due, p_gauge, self._previous)

    def _mass_flows(self, t, dt, p_abs, volume) -> Flows:
        due = self._ticks(t)
        if due is not None:
            self._pid(p_abs - P_ATM, dt if self.rate_hz is None else 1.0 / self.rate_hz, due)
        shape = p_abs.shape  # (W, n): scalars as world-shaped arrays (the same operations and values)
        one, cd, sqrt_t, signs, zero = self._constants

        def spool():  # the lag's decay over dt and its complement
            decay = np.exp(self._full("-dt", shape, -dt) / self.spool_time_constant)
            return decay, one - decay

        decay, complement = self._memo("spool", spool, dt)
        lag = self._x - self._u
        mean = self._u + lag * self.spool_time_constant / self._full("dt", shape, dt) * complement
        self._x = self._u + lag * decay
        conductance = self._memo("conductance", lambda: cd * self.area * self._passing / sqrt_t, dt) * mean
        opening = np.maximum(conductance[..., None] * signs, zero)  # ports: inlet (x̄ > 0), exhaust (x̄ < 0)
        flow = orifice_flow(*self._ports.at(p_abs), opening)
        inflow = flow[..., 0]
        return inflow - flow[..., 1], np.maximum(inflow, 0.0)


class SwitchingValve(Valve):
    """Solenoid valve connecting each chamber through an orifice to one of k pressure lines, or
    closing it.

    Command: line index per muscle (integer in [0, k-1]) or -1 for closed, shape (W, n); neutral
    -1. On a switch the opening to each line moves linearly to 1 (selected) or 0 at
    1 / switching_time (the solenoid's switching delay): the old port closes while the new one
    opens. The flow is bidirectional (`orifice_mass_flow` from each line into the chamber: a
    chamber above a line vents into it); the supply gives the inflow from every line above the
    atmosphere. Openings have shape (W, k, n).

    Presets: `three_port` (Li2025 Tables 2-3: -1 close, 0 exhaust, 1 supply) and `two_pressure`
    (Tomori2018 eq. 1-2: 0 -> P_l, 1 -> P_h, two regulated lines).

    Args: n; line_pressures (gauge Pa >= 0, shape (k,) or (k, n)); area (m^2); switching_time (s);
    rate_hz (None: a command acts at the next bank step); cd; temperature; worlds W.
    """

    randomizable = ("area", "switching_time")

    def __init__(
        self, n, *, line_pressures, area, switching_time=0.005, rate_hz=None, cd=CD, temperature=T_AIR, worlds: int = 1
    ):
        super().__init__(n, rate_hz, temperature, worlds)
        lines = non_negative("line_pressures (gauge Pa)", line_pressures)
        if lines.ndim == 1:
            lines = lines[:, None]
        if lines.ndim != 2 or lines.shape[0] < 1 or lines.shape[1] not in (1, self.n):
            raise ValueError(f"line_pressures must have shape (k,) or (k, {self.n}), got {lines.shape}")
        self.line_pressures = np.broadcast_to(lines, (lines.shape[0], self.n)).copy()
        self.area = per_world(non_negative("area (m^2)", area, n=self.n), self.worlds)
        self.switching_time = per_world(positive("switching_time (s)", switching_time, n=self.n), self.worlds)
        self.cd = float(in_range("cd", cd, 0.0, 1.0, low_open=True))
        self._lines_abs = P_ATM + self.line_pressures
        self._supplied = (self.line_pressures > 0.0).astype(float)  # lines that draw on the supply
        self._line_index = np.arange(lines.shape[0])[:, None]
        self._sqrt_t = math.sqrt(self.temperature)
        self._command = np.full((self.worlds, self.n), -1)
        self._selected = self._command.copy()
        self._opening = np.zeros((self.worlds, *self.line_pressures.shape))
        shape = self._opening.shape
        self._lines_w = np.broadcast_to(self._lines_abs, shape).copy()
        self._supplied_w = np.broadcast_to(self._supplied, shape).copy()
        self._chamber, self._zero_w = np.empty(shape), np.zeros(shape)
        self.reset()

    @classmethod
    def three_port(cls, n, *, supply_pressure, area, **kwargs):
        """3-port solenoid valve: lines [atmosphere (exhaust), supply]; -1 closed / 0 / 1."""
        supply = positive("supply_pressure (gauge Pa)", supply_pressure)
        return cls(n, line_pressures=[np.zeros_like(supply), supply], area=area, **kwargs)

    @classmethod
    def two_pressure(cls, n, *, p_low=0.065e6, p_high=0.105e6, area, **kwargs):
        """Solenoid valve between two regulated lines [P_l, P_h] (gauge Pa; Tomori2018 Fig. 7 example
        0.065 / 0.105 MPa); 0 -> P_l, 1 -> P_h."""
        return cls(n, line_pressures=[p_low, p_high], area=area, **kwargs)

    def _reset(self, ids):
        self._command = self._command.copy()  # a new array, as from set_command
        self._command[ids] = -1
        self._opening[ids] = 0.0
        selected = self._selected.copy()
        selected[ids] = -1
        self._select(selected)

    def _select(self, selected):
        """Latch the selected line per muscle; the target opening of each line, shape (W, k, n)."""
        self._selected = selected
        self._target = (self._line_index == selected[:, None, :]).astype(float)
        self._settled = np.count_nonzero(self._opening == self._target) == self._target.size  # np.array_equal

    def set_command(self, u) -> None:
        k = self.line_pressures.shape[0]
        array = np.asarray(u)
        if array.dtype.kind in "iu" and array.shape == (self.worlds, self.n):  # integers: only the range to check
            if np.minimum.reduce(array, axis=None) >= -1 and np.maximum.reduce(array, axis=None) <= k - 1:
                self._command = array.astype(int)  # a new array (`_mass_flows` tells commands by identity)
                self._memos.clear()
                return
        u = self._command_array(u)
        _reject(
            u, (u == np.round(u)) & (u >= -1) & (u <= k - 1), f"command must be integers in [-1, {k - 1}] (-1 closed)"
        )
        self._command = u.astype(int)
        self._memos.clear()

    def _mass_flows(self, t, dt, p_abs, volume) -> Flows:
        due = self._ticks(t)
        if due is not None and self._command is not self._selected:  # set_command makes a new array
            self._select(_merge(due, self._command, self._selected))
        if self._settled:  # every opening at its target (exactly 0 or 1): the ramp would keep it
            mean = self._opening
        else:  # a settled world's ramp keeps its openings exactly

            def ramp_rate():  # 1/s, and the ramp's limits per step
                rate = 1.0 / self.switching_time[:, None, :]
                return rate, (-(rate * dt), rate * dt)

            rate, limits = self._memo("rate", ramp_rate, dt)
            mean, self._opening = ramp(self._opening, self._target, rate, dt, limits)
            self._settled = np.count_nonzero(self._opening == self._target) == self._target.size
        # world-shaped (W, k, n) operands: the same operations as with broadcasting, on numpy's fast path
        chamber = self._chamber
        chamber[...] = p_abs[:, None, :]

        def conductance():  # (W, k, n)
            array = np.empty_like(chamber)
            array[...] = (self.cd * self.area / self._sqrt_t)[:, None, :]
            return array

        flow = orifice_flow(self._lines_w, chamber, np.multiply(self._memo("conductance", conductance, dt), mean))
        return np.add.reduce(flow, axis=1), np.add.reduce(np.maximum(flow, self._zero_w) * self._supplied_w, axis=1)


class PWMValvePair(Valve):
    """Inlet (supply -> chamber) and exhaust (chamber -> atmosphere) on/off valves driven by PWM
    (Chandrapal2011 §7.4: two Festo MHE2 at 100 Hz, about 2 ms switching;
    Meng2015 §III-A: two Festo MHJ9 at 50 Hz).

    Command: array (W, n, 2) of duty cycles (inlet, exhaust) in [0, 1], latched at each PWM
    period start (k / pwm_hz of each world's clock); neutral 0. `duty_from_signed` maps Chandrapal2011's
    signed duty (negative deflates).

    Spool of each valve, normalized x = X / X_m in [0, 1], after Chandrapal2011 eq. 7.7 (Chen et al.): a
    magnetic state m in [0, 1] ramps up in t1 while the coil is on (electrical and magnetic
    pick-up delay) and down in t3 while it is off (take-down delay); the spool opens at 1/t2 while
    m = 1, closes at 1/t4 while m = 0, and holds between. This is eq. 7.7 exactly in Chandrapal2011's state 3,
    t1 + t2 <= T_p <= T_c - t3 - t4, and covers the other four states continuously in T_p:
      1. T_p <= t1: m never reaches 1, the spool never moves (dead band);
      2. t1 < T_p < t1 + t2: the spool opens to (T_p - t1) / t2 only, holds for t3, closes;
      4. T_c - t3 - t4 < T_p < T_c - t3: the spool has not closed when the next pulse comes;
      5. T_p >= T_c - t3: the spool never starts closing, fully open (saturation).
    The mean opening over [t, t+dt] is integrated exactly (the motion is piecewise linear), so the
    flow does not depend on dt.

    Flow of a valve at mean opening x: flow="orifice": `orifice_mass_flow` through area * x
    (Chandrapal2011 eq. 7.5); flow="sqrt": `sqrt_mass_flow` with av * x (Meng2015 eq. 4-8, eq. 8 when both open).

    Args: n; supply_pressure (gauge Pa); pwm_hz; t1..t4 (s, per muscle); flow; area (m^2, default
    `AREA_MHE2`); av (m^3/(s Pa^0.5), default `AV_MHJ9`); cd; temperature; worlds W.
    """

    def __init__(
        self,
        n,
        *,
        supply_pressure,
        pwm_hz=100.0,
        t1=1e-3,
        t2=1e-3,
        t3=1e-3,
        t4=1e-3,
        flow="orifice",
        area=AREA_MHE2,
        av=AV_MHJ9,
        cd=CD,
        temperature=T_AIR,
        worlds: int = 1,
    ):
        super().__init__(n, pwm_hz, temperature, worlds)
        if flow not in ("orifice", "sqrt"):
            raise ValueError(f"flow must be 'orifice' or 'sqrt', got {flow!r}")
        self.flow = flow
        self.supply_pressure = positive("supply_pressure (gauge Pa)", supply_pressure, n=self.n)
        for name, value in (("t1", t1), ("t2", t2), ("t3", t3), ("t4", t4)):
            setattr(self, name, per_world(positive(f"{name} (s)", value, n=self.n), self.worlds))
        self.area = per_world(non_negative("area (m^2)", area, n=self.n), self.worlds)
        self.av = per_world(non_negative("av (m^3/(s Pa^0.5))", av, n=self.n), self.worlds)
        self.cd = float(in_range("cd", cd, 0.0, 1.0, low_open=True))
        self.randomizable = ("area" if flow == "orifice" else "av", "t1", "t2", "t3", "t4")
        self._ports = _InletExhaust(self.supply_pressure, self.worlds)
        self._sqrt_t = math.sqrt(self.temperature)
        shape = (self.worlds, self.n, 2)
        self._command = np.zeros(shape)
        self._period_index = np.full(self.worlds, -1.0)  # PWM period laid out in each world
        self._magnet = np.zeros(shape)  # m at the end of the laid-out period
        self._spool = np.zeros(shape)  # x at the end of the laid-out period
        self._t0, self._t1, self._x0, self._slope = (np.zeros((*shape, 6)) for _ in range(4))  # see _lay_out
        self._lo, self._hi, self._mid = (np.zeros((*shape, 6)) for _ in range(3))  # _integral's buffers
        self._two = np.full((*shape, 6), 2.0)
        self._delays = np.zeros((4, *shape))  # t1..t4 of every world, per port (read at every lay-out)
        self._lay_out_constants = (
            np.full(shape, 1.0 / self.rate_hz),
            np.ones(shape),
            np.zeros(shape),
            np.zeros((*shape, 6)),
            np.ones((*shape, 6)),
        )
        self._zero_w = np.zeros((self.worlds, self.n))
        self._period = 1.0 / self.rate_hz
        self._flow_constants = tuple(
            np.full((self.worlds, self.n), value) for value in (self.cd, self._sqrt_t, RHO_ANR)
        )
        self.reset()

    @property
    def period(self) -> float:
        """PWM period T_c (s)."""
        return 1.0 / self.rate_hz

    @staticmethod
    def duty_from_signed(u) -> np.ndarray:
        """Signed duty in [-1, 1] per muscle, (W, n) -> (W, n, 2) duties (inlet, exhaust); u < 0
        deflates."""
        u = in_range("signed duty", u, -1.0, 1.0)
        return np.maximum(u[..., None] * _INLET_EXHAUST, 0.0)

    def _reset(self, ids):
        self._command[ids] = 0.0
        self._period_index[ids] = -1.0
        self._magnet[ids] = 0.0
        self._spool[ids] = 0.0

    def set_command(self, u) -> None:
        array = np.array(u, dtype=float)
        if array.shape == (self.worlds, self.n, 2) and array.size:  # fast path: finite and in [0, 1]
            if np.minimum.reduce(array, axis=None) >= 0.0 and np.maximum.reduce(array, axis=None) <= 1.0:
                self._command = array
                self._memos.clear()
                return
        u = self._command_array(u, (2,))
        _reject(u, (u >= 0.0) & (u <= 1.0), "command (duty) must lie in [0, 1]")
        self._command = u
        self._memos.clear()

    def mean_opening(self, t: np.ndarray, dt: float) -> np.ndarray:
        """Advance both spools of every world over [t, t+dt] (s, t of shape (W,)); their mean
        openings x in [0, 1], shape (W, n, 2).

        The worlds' periods need not be in phase: each pass integrates the next segment (up to
        its next period start or the end) of every world not done yet, at once."""
        return self._mean_opening(t, check_dt(dt))

    def _mean_opening(self, t, dt):
        if self.worlds == 1:  # one world: its clock as Python floats (the same float operations)
            return self._mean_opening_one(float(t[0]), dt)
        worlds, start, end = slice(None), t, t + dt  # worlds: those not done, all or an index array
        integral = None
        while True:
            k = np.floor(start / self.period + _EPS_T)
            new = k != self._period_index[worlds]
            latching = np.count_nonzero(new)
            if latching == new.size:
                self._lay_out(k, worlds)
            elif latching:
                self._lay_out(k[new], _among(worlds, new))
            period_start = k * self.period
            stop = np.minimum(end, period_start + self.period)
            segment = self._integral(np.maximum(start - period_start, 0.0), stop - period_start, worlds)
            if integral is None:
                integral = segment
            else:
                integral[worlds] += segment
            running = stop < end - _EPS_T  # a period starting within 1 ns of the end: the next call's
            remaining = np.count_nonzero(running)
            if remaining == 0:
                return integral / dt
            if remaining == running.size:
                start = stop
            else:
                worlds, start, end = _among(worlds, running), stop[running], end[running]

    def _mean_opening_one(self, start, dt):
        """`mean_opening` of a 1-world valve at its time `start` (a float): the array path's
        arithmetic on Python floats (IEEE doubles, bitwise the same)."""
        period, all_worlds = self._period, slice(None)
        end = start + dt
        integral = None
        while True:
            k = float(math.floor(start / period + _EPS_T))
            if k != self._period_index[0]:
                self._lay_out(np.array([k]), all_worlds)
            period_start = k * period
            stop = min(end, period_start + period)
            segment = self._integral(max(start - period_start, 0.0), stop - period_start, all_worlds)
            if integral is None:
                integral = segment
            else:
                integral += segment
            if not stop < end - _EPS_T:  # a period starting within 1 ns of the end: the next call's
                return integral / dt
            start = stop

    def _lay_out(self, k, worlds):
        """Latch the duty at the start of period k (one per world of `worlds`, a slice or an index
        array); lay out each spool's piecewise-linear opening over the period as 7 knots (times
        from the period start, openings)."""
        if isinstance(worlds, slice):  # every world: the same operations on same-shape operands
            delays = self._delays
            for delay, name in zip(delays, ("t1", "t2", "t3", "t4")):
                delay[...] = getattr(self, name)[:, :, None]
            t1, t2, t3, t4 = delays
            period, one, zero, knot_zero, knot_one = self._lay_out_constants
        else:
            period, one, zero = self.period, 1.0, 0.0
            knot_zero, knot_one = 0.0, 1.0
            t1, t2, t3, t4 = (getattr(self, name)[worlds, :, None] for name in ("t1", "t2", "t3", "t4"))
        m0, x0 = self._magnet[worlds], self._spool[worlds]
        on = self._command[worlds] * period  # T_p
        picked = np.minimum((one - m0) * t1, on)  # m reaches 1 (or the pulse ends first)
        opened = np.minimum(on, picked + (one - x0) * t2)  # fully open (or the pulse ends first)
        x_on = np.minimum(x0 + (opened - picked) / t2, one)  # opening at the pulse end
        m_on = np.minimum(m0 + on / t1, one)
        released = np.minimum(period, on + m_on * t3)  # m back to 0 (or the period ends first)
        closed = np.minimum(period, released + x_on * t4)  # fully closed (or the period ends)
        x_end = np.maximum(x_on - (closed - released) / t4, zero)
        times = _knots([np.zeros_like(on), picked, opened, on, released, closed, np.full_like(on, self.period)])
        openings = _knots([x0, x0, x_on, x_on, x_on, x_end, x_end])
        span = times[..., 1:] - times[..., :-1]
        self._slope[worlds] = (openings[..., 1:] - openings[..., :-1]) / np.where(span > knot_zero, span, knot_one)
        self._t0[worlds], self._t1[worlds], self._x0[worlds] = times[..., :-1], times[..., 1:], openings[..., :-1]
        self._period_index[worlds] = k
        self._magnet[worlds] = np.maximum(m_on - (period - on) / t3, zero)  # m0, x0 may be views: last
        self._spool[worlds] = x_end

    def _integral(self, a, b, worlds):
        """∫ x dt over [a, b] (s from the period start, one per world of `worlds`), exact on the
        piecewise-linear knots; shape (len(worlds), n, 2)."""
        knots = self._t0, self._t1, self._x0, self._slope
        if isinstance(worlds, slice):  # every world: into buffers, the same operations
            t0, t1, x0, slope = knots
            if not isinstance(a, float):
                a, b = a[:, None, None, None], b[:, None, None, None]
            lo = np.minimum(np.maximum(a, t0, out=self._lo), t1, out=self._lo)
            hi = np.minimum(np.maximum(b, t0, out=self._hi), t1, out=self._hi)
            mid = np.add(lo, hi, out=self._mid)
            np.divide(mid, self._two, out=mid)
            np.subtract(mid, t0, out=mid)
            np.multiply(slope, mid, out=mid)
            np.add(x0, mid, out=mid)  # x at the segment's midpoint
            np.subtract(hi, lo, out=hi)
            return np.add.reduce(np.multiply(hi, mid, out=hi), axis=-1)
        t0, t1, x0, slope = (knot[worlds] for knot in knots)
        a, b = a[:, None, None, None], b[:, None, None, None]
        lo = np.minimum(np.maximum(a, t0), t1)
        hi = np.minimum(np.maximum(b, t0), t1)
        mid = x0 + slope * ((lo + hi) / 2 - t0)  # x at the segment's midpoint
        return np.add.reduce((hi - lo) * mid, axis=-1)

    def mass_flows(self, t: np.ndarray, dt: float, p_abs: np.ndarray, volume: np.ndarray) -> Flows:
        dt = check_dt(dt)
        opening = self._mean_opening(t, dt)  # ports: inlet, exhaust
        return self._flows(opening, check_pressure("p_abs", p_abs))

    def _mass_flows(self, t, dt, p_abs, volume) -> Flows:
        return self._flows(self._mean_opening(t, dt), p_abs)

    def _flows(self, opening, p_abs) -> Flows:
        cd, sqrt_t, rho = self._flow_constants  # (W, n) arrays of cd, sqrt(T), RHO_ANR: same-shape operands

        def conductance():  # of a fully open valve, (W, n, 1)
            return (cd * self.area / sqrt_t if self.flow == "orifice" else rho * self.av)[..., None]

        law = orifice_flow if self.flow == "orifice" else sqrt_flow
        flow = law(*self._ports.at(p_abs), self._memo("conductance", conductance, None) * opening)
        into = flow[..., 0]
        return into - flow[..., 1], np.maximum(into, self._zero_w)
