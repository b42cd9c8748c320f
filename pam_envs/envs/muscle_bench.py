"""PAM/MuscleBench-v1: one muscle on the identification rig of Li2025 §4.2."""

import numpy as np
from gymnasium import spaces

from pam_envs.envs.base import PamEnv, PamVectorEnv
from pam_envs.envs.layout import Field, ObservationLayout
from pam_envs.envs.task import Task
from pam_envs.pneumatics.bank import MuscleBank
from pam_envs.pneumatics.checks import non_negative
from pam_envs.pneumatics.drift import ParameterDrift
from pam_envs.pneumatics.force_laws import ChouTondu, IdentifiedPAM, StaticPAM, TabulatedPAM
from pam_envs.pneumatics.hysteresis import MaxwellSlip
from pam_envs.pneumatics.valves import PressureRegulator, ProportionalValve, PWMValvePair, SwitchingValve
from pam_envs.pneumatics.volume import LinearVolume
from pam_envs.robots.muscle_bench import BENCH, MUSCLE

FORCE_LAWS = ("identified", "chou", "static", "table")
VALVES = ("regulator", "proportional", "pwm", "three_port")


def make_force_law(kind: str, muscle=MUSCLE):
    """The bench muscle under any force law of the core, all fitted to the same muscle: the
    identified law of Li2025 eq. 12-13 is the reference; Chou's law (Chandrapal2011 eq. 7.2) with the braid
    angle of its maximum contraction; the static law (Chandrapal2011 eq. 7.4) through its force at rest and
    its zero at l_min; the table samples the identified law (a measured surface's stand-in)."""
    l0 = muscle.rest_length
    identified = IdentifiedPAM(l0, **muscle.identified_parameters())
    if kind == "identified":
        return identified
    if kind == "chou":
        return ChouTondu(l0, muscle.radius, ChouTondu.braid_angle_for(muscle.max_contraction))
    if kind == "static":
        l_min = l0 * (1.0 - muscle.max_contraction)
        kp = float(identified.force(BENCH.supply_pressure, l0)[0]) / (BENCH.supply_pressure * (l0 - l_min))
        return StaticPAM(l0, l_min, kp)
    if kind == "table":
        pressures = np.linspace(0.0, BENCH.supply_pressure, 13)
        contractions = np.linspace(-0.05, muscle.max_contraction, 15)
        forces = identified.force(pressures[:, None], l0 * (1.0 - contractions[None, :]))
        return TabulatedPAM(pressures, contractions, forces, l0)
    raise ValueError(f"force_law must be one of {FORCE_LAWS}, got {kind!r}")


def make_valve(kind: str, supply: float, worlds: int = 1):
    if kind == "regulator":
        return PressureRegulator(1, supply_pressure=supply, time_constant=BENCH.regulator_time_constant, worlds=worlds)
    if kind == "proportional":
        return ProportionalValve(1, supply_pressure=supply, area=2e-6, worlds=worlds)
    if kind == "pwm":
        return PWMValvePair(
            1,
            supply_pressure=supply,
            pwm_hz=100.0,
            t1=1e-3,
            t2=1e-3,
            t3=1e-3,
            t4=1e-3,
            flow="orifice",
            area=1e-6,
            worlds=worlds,
        )
    if kind == "three_port":
        return SwitchingValve.three_port(1, supply_pressure=supply, area=1e-6, worlds=worlds)
    raise ValueError(f"valve must be one of {VALVES}, got {kind!r}")


COMMAND_UNITS = {"regulator": "Pa", "proportional": "Pa", "pwm": "1", "three_port": "1"}
COMMAND_MEANING = {
    "regulator": "target gauge pressure",
    "proportional": "target gauge pressure",
    "pwm": "signed PWM duty (> 0 inflates)",
    "three_port": "line: -1 closed, 0 exhaust, 1 supply",
}
THREE_PORT_LINES = np.array([0, -1, 1])  # a < -1/3: exhaust, closed, a > 1/3: supply


class _ErrorStats:
    """RMS and maximum of the force error per world: the two aggregates the metrics need, with
    `RunningStats`'s operations for them (the same values)."""

    def __init__(self, worlds: int):
        self.count, self.sumsq, self.max = np.zeros(worlds), np.zeros(worlds), np.zeros(worlds)
        self._square = np.zeros(worlds)

    def reset(self, ids) -> None:
        self.count[ids], self.sumsq[ids], self.max[ids] = 0.0, 0.0, 0.0  # errors are >= 0

    def add(self, error) -> None:
        np.add(self.count, 1.0, out=self.count)
        np.add(self.sumsq, np.multiply(error, error, out=self._square), out=self.sumsq)
        np.maximum(self.max, error, out=self.max)

    def rms(self) -> np.ndarray:
        """sqrt(mean square); 0 before the first step (as `RunningStats.rms`)."""
        return np.sqrt(self.sumsq / np.maximum(self.count, 1.0))


class MuscleBenchTask(Task):
    """The rig's scripted stretch, the reference force and the force-control reward, per world."""

    model_xml = "muscle_bench.xml"
    pam_tendons = ("pam",)
    control_dt = 1.0 / BENCH.sample_hz  # Li2025 §4.2: data at 200 Hz
    tendon_offset = BENCH.rope_length
    camera_name = "side"
    metric_names = ("force_rmse_n", "force_max_error_n")

    def __init__(
        self, force_law: str = "identified", valve: str = "regulator", hysteresis: float = 0.0, drift: float = 0.0
    ):
        if valve not in VALVES:
            raise ValueError(f"valve must be one of {VALVES}, got {valve!r}")
        self.force_law_kind, self.valve_kind = force_law, valve
        self.hysteresis_width = float(non_negative("hysteresis (N)", hysteresis))
        self.drift_std = float(non_negative("drift", drift))
        self._max_force = make_force_law(force_law)  # the reference's ceiling, nominal muscle
        # valve flows and chamber integration at 1 ms; a regulator's exact lag needs no substeps
        self.pneumatic_dt = self.control_dt if valve == "regulator" and self.hysteresis_width == 0 else 0.001
        self.noise_std = np.array([BENCH.pressure_noise, BENCH.length_noise, BENCH.force_noise, 0.0, 0.0, 0.0])
        self.layout = ObservationLayout(
            Field("pressure", "Pa", "chamber gauge pressure", low=0.0),
            Field("length", "m", "muscle length"),
            Field("force", "N", "load-cell force, pulling positive"),
            Field("reference_force", "N", "force to track"),
            Field("stretch_rate", "m/s", "the servo's length rate"),
            Field("command", COMMAND_UNITS[valve], f"the valve command: {COMMAND_MEANING[valve]}"),
        )
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)

    def make_bank(self, worlds):
        supply = BENCH.supply_pressure
        return MuscleBank(
            force_law=make_force_law(self.force_law_kind),
            volume=LinearVolume(MUSCLE.rest_volume, 1.0, MUSCLE.rest_length),
            valves=[make_valve(self.valve_kind, supply, worlds)],
            supply_pressure=supply,
            dead_volume=BENCH.tube_dead_volume,
            hysteresis=MaxwellSlip(1, self.hysteresis_width, worlds=worlds) if self.hysteresis_width > 0 else None,
            drift=ParameterDrift(1, self.drift_std, worlds=worlds) if self.drift_std > 0 else None,
            worlds=worlds,
        )

    def bind(self, physics):
        w = physics.worlds
        self._servo = physics.model.actuator("servo").id
        self._servo_ctrl = physics.ctrl[:, self._servo]  # a live view of the servo's command
        self._rngs = [None] * w
        self._servo_length, self._target_length = np.zeros(w), np.zeros(w)
        self._limit, self._neg_limit = np.zeros(w), np.zeros(w)  # m per control step, of each segment
        self._fraction, self._fraction_next = np.zeros(w), np.zeros(w)
        self._gap, self._step, self._ended = np.zeros(w), np.zeros(w), np.zeros(w, bool)
        self._error = _ErrorStats(w)
        self._sensed = np.zeros((w, self.layout.size))
        # the reference, the servo's rate and the command are kept in their observation columns
        self._reference, self._servo_rate, self._command = (self._sensed[:, k] for k in (3, 4, 5))

    # --- the rig's scripted stretch and the reference force --------------------------------------
    def _next_segment(self, world, rng):
        """A new stretch target (m) and rate (m/s), and the next reference fraction, of one world."""
        l0 = MUSCLE.rest_length
        self._target_length[world] = rng.uniform(0.75 * l0, l0)
        limit = rng.uniform(*BENCH.stretch_rate) * self.control_dt  # m per control step
        self._limit[world], self._neg_limit[world] = limit, -limit
        self._fraction_next[world] = rng.uniform(0.2, 0.8)

    def _update_reference(self):
        ceiling = self._max_force.force(BENCH.supply_pressure, self._servo_length)
        np.multiply(self._fraction, ceiling, out=self._reference)

    def _advance_servo(self):
        gap, step = self._gap, self._step
        np.subtract(self._target_length, self._servo_length, out=gap)
        np.minimum(np.maximum(gap, self._neg_limit, out=step), self._limit, out=step)
        np.add(self._servo_length, step, out=self._servo_length)
        np.divide(step, self.control_dt, out=self._servo_rate)
        np.subtract(self._servo_length, MUSCLE.rest_length, out=self._servo_ctrl)
        if np.less(np.abs(gap, out=gap), 1e-9, out=self._ended).any():  # a segment ends: rare, per world
            for world in np.flatnonzero(self._ended):
                self._fraction[world] = self._fraction_next[world]
                self._next_segment(world, self._rngs[world])
        self._update_reference()

    # --- hooks -----------------------------------------------------------------------------------
    def initialize_episode(self, physics, ids, rngs):
        start = 0.95 * MUSCLE.rest_length
        self._servo_length[ids], self._servo_rate[ids], self._command[ids] = start, 0.0, 0.0
        physics.qpos[ids, 0] = start - MUSCLE.rest_length
        physics.ctrl[ids, self._servo] = start - MUSCLE.rest_length
        pressure = np.empty((len(ids), 1))
        for j, (world, rng) in enumerate(zip(ids, rngs)):
            self._rngs[world] = rng
            self._fraction[world] = rng.uniform(0.2, 0.8)
            self._next_segment(world, rng)
            pressure[j] = rng.uniform(*BENCH.initial_pressure)
        self._update_reference()
        self._error.reset(ids)
        return pressure

    def apply_action(self, physics, action):
        a, command = action[:, 0], self._command
        valve = physics.bank.valves[0]
        if self.valve_kind in ("regulator", "proportional"):
            np.multiply(np.divide(np.add(a, 1.0, out=command), 2.0, out=command), BENCH.supply_pressure, out=command)
            valve.set_command(self._sensed[:, 5:6])  # the command column, (W, 1)
        elif self.valve_kind == "pwm":
            command[:] = a
            valve.set_command(valve.duty_from_signed(a[:, None]))
        else:
            line = THREE_PORT_LINES[np.digitize(a, (-1 / 3, 1 / 3))]
            command[:] = line
            valve.set_command(line[:, None])
        self._advance_servo()

    def sense(self, physics):
        sensed = self._sensed  # columns 3-5 are kept up to date by the action and the servo
        sensed[:, 0] = physics.bank.pressure[:, 0]
        sensed[:, 1] = physics.pam_length()[:, 0]
        sensed[:, 2] = physics.pam_force()[:, 0]
        return sensed  # a buffer: the core copies it

    def reward_terms(self, physics):
        error = np.abs(self._sensed[:, 2] - self._reference)  # sense() ran this step: the load cell
        self._error.add(error)
        return {"force_error": error / -100.0}

    def step_info(self, physics):
        return {"force_n": self._sensed[:, 2].copy(), "pressure_pa": self._sensed[:, 0].copy()}

    def metrics(self, physics):
        return {"force_rmse_n": self._error.rms(), "force_max_error_n": self._error.max.copy()}


class MuscleBenchEnv(PamEnv):
    """
    ## Description
    The PAM identification rig of Li2025 §4.2: a servo stretches one muscle
    through a rope at random rates while a load cell measures its force. The agent commands the
    valve; its task is force control: make the load cell read a reference force that moves
    within what the muscle can produce at its current length (`r(t) F(p_supply, l(t))`, r in
    [0.2, 0.8]), while the servo imposes the length. The same rig records the (pressure, length,
    force) data that `pam_envs.identify` fits (Li2025 §4.2: R² > 0.97).

    ## Action Space
    `Box(-1, 1, (1,))`. `regulator` / `proportional`: target gauge pressure (a + 1) / 2 * 0.6 MPa;
    `pwm`: signed duty (a > 0 inflates, a < 0 deflates); `three_port`: exhaust (a < -1/3),
    closed, supply (a > 1/3).

    ## Observation Space
    `Box(6,)`, SI units: gauge pressure (Pa), muscle length (m), load-cell force (N), reference
    force (N), the servo's length rate (m/s), the valve command (the action's physical value).
    Pressure, length and force carry sensor noise (`BENCH.*_noise`).

    ## Rewards
    `-|F - F_ref| / 100` per step (F in N).

    ## Starting State
    Chamber at a random gauge pressure in 0.1-0.55 MPa (Li2025 §4.2), the muscle at 95 % of its rest
    length, the servo at rest.

    ## Episode End
    No termination; `max_episode_steps=1000` (5 s at 200 Hz) from registration.

    ## Arguments
    `force_law` in `FORCE_LAWS` (default "identified", Li2025 eq. 12-13), `valve` in `VALVES`
    (default "regulator", Chandrapal2011 eq. 7.3), `hysteresis` (N, Maxwell-slip loop width, 0 = off),
    `drift` (relative std of a slow drift of the muscle's strength, 0 = off), and the base's
    `sensor_noise`, `latency` (s), `randomize`, `render_mode`.

    ## Paper metrics
    `force_rmse_n` (force-tracking error, N), `force_max_error_n`. The paper reports the
    identification fit, R² > 0.97 for every muscle: see `pam_envs.identify`.

    ## Version History
    v1: the batched core (`mujoco.batch`; `gym.make` is a batch of one world, `gym.make_vec`
    with `vectorization_mode="vector_entry_point"` a batch of N): each world draws its sensor
    noise and drift from child generators of its seed in blocks, so a seed gives another
    trajectory than under v0 (the same statistics); named observation fields; reward terms in
    `info["reward_terms"]`; `latency` must be a whole number of control steps; robot numbers
    passed as `params=`, the geometry they share with the MJCF built from them. Negative
    `hysteresis` or `drift` is an error (v0 turned them off).
    v0: first release.
    """

    task_class = MuscleBenchTask


class MuscleBenchVectorEnv(PamVectorEnv):
    """`PAM/MuscleBench-v1` as N worlds stepped together (`gym.make_vec(..., vectorization_mode=
    "vector_entry_point")`); see `MuscleBenchEnv`."""

    task_class = MuscleBenchTask
