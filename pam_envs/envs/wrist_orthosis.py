"""PAM/WristOrthosis-v1: the 1-DOF wrist rehabilitation orthosis of Meng2015."""

from dataclasses import replace

import mujoco
import numpy as np
from gymnasium import spaces

from pam_envs.envs.base import PamEnv, PamVectorEnv
from pam_envs.envs.layout import Field, ObservationLayout
from pam_envs.envs.metrics import RunningStats
from pam_envs.envs.physics import Physics
from pam_envs.envs.task import Task
from pam_envs.pneumatics.bank import MuscleBank
from pam_envs.pneumatics.checks import in_range
from pam_envs.pneumatics.valves import PWMValvePair
from pam_envs.pneumatics.volume import LinearVolume
from pam_envs.robots.wrist_orthosis import (
    DEG,
    HAND_FIELDS,
    PATIENT,
    ROBOT,
    PatientHand,
    PressureLoop,
    SafeTrajectoryPlanner,
    WristOrthosis,
    spastic_torque,
)

ACTION_MODES = ("duty", "pressure")
TENDONS = (("pam_extensor", 1.0), ("pam_flexor", -1.0))  # muscle 1 releases, muscle 2 contracts as θ grows
PULLEYS = ("pulley_top", "pulley_bottom")
PULLEY_HALF_HEIGHT = 0.004  # m, visual only


class WristOrthosisTask(Task):
    """The orthosis and the patient's hand of every world: Meng2015's safe trajectory to follow,
    the torque limit on the wrist, the PWM valves or the env's PD pressure loop."""

    model_xml = "wrist_orthosis.xml"
    pam_tendons = tuple(name for name, _ in TENDONS)
    pneumatic_dt = 0.005  # s: the valves integrate their PWM openings exactly, the chambers need no finer step
    camera_name = "side"

    def __init__(
        self,
        action_mode: str = "duty",
        patient: "dict | PatientHand | None" = None,
        patient_torque: float = 0.0,
        hysteresis: float | None = None,
        params: WristOrthosis = ROBOT,
    ):
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode must be one of {ACTION_MODES}, got {action_mode!r}")
        if not isinstance(params, WristOrthosis):
            raise ValueError(f"params must be a WristOrthosis, got {type(params).__name__}")
        self.action_mode, self.params = action_mode, params
        # the pressure error needs a desired pressure: pressure mode only (a duty has none)
        pressure = ("pressure_error_max_mbar",) if action_mode == "pressure" else ()
        self.metric_names = ("angle_rmse_deg", *pressure, "torque_limit_violations", "differential_force_std_n")
        self.patient = self._patient(patient)
        self.patient_torque = float(in_range("patient_torque (N m)", patient_torque, -20.0, 20.0))
        width = params.hysteresis if hysteresis is None else hysteresis
        self.hysteresis_width = float(in_range("hysteresis (N)", width, 0.0, 500.0))
        self.control_dt = 1.0 / params.control_hz  # Meng2015 §III-D: 50 Hz, synchronised with the PWM
        self.tendon_offset = params.tendon_offset
        self.max_target_pressure = params.supply_pressure  # Pa, a = 1 in pressure mode
        p = params
        self.noise_std = np.array(
            [
                p.angle_noise_deg * DEG,
                p.velocity_noise_deg_s * DEG,
                p.pressure_noise,
                p.pressure_noise,
                p.force_noise,
                p.force_noise,
                0.0,
                0.0,
            ]
        )
        self.layout = ObservationLayout(
            Field("angle", "rad", "hinge angle θ (potentiometer), + flexion"),
            Field("angular_velocity", "rad/s", "hinge angular velocity"),
            Field("pressure", "Pa", "gauge pressures of muscle 1 (extensor) and 2 (flexor)", size=2),
            Field("wire_force", "N", "wire tensions F1, F2 (in-line load cells)", size=2),
            Field("reference_angle", "rad", "the safe trajectory's desired angle (Meng2015 eq. 10-11)"),
            Field("reference_speed", "rad/s", "the safe trajectory's speed"),
        )
        self.action_space = spaces.Box(-1.0, 1.0, (4 if action_mode == "duty" else 2,), np.float32)

    @staticmethod
    def _patient(patient) -> PatientHand:
        if isinstance(patient, PatientHand):
            return patient
        if patient is not None and not isinstance(patient, dict):
            raise ValueError(f"patient must be a dict of PatientHand fields or a PatientHand, got {patient!r}")
        try:
            return replace(PATIENT, **(patient or {}))
        except TypeError as error:
            raise ValueError(f"patient must only override fields of PatientHand: {error}") from None

    # --- the model --------------------------------------------------------------------------------
    def build_spec(self) -> mujoco.MjSpec:
        """The MJCF plus what `params` holds: the wires (fixed tendons ±r_p θ, Meng2015 eq. 2),
        the pulleys' radius, the hinge's stops and friction."""
        spec = super().build_spec()
        r_p = self.params.pulley_radius
        for name in PULLEYS:
            spec.geom(name).size = [r_p, PULLEY_HALF_HEIGHT, 0.0]
        joint = spec.joint("wrist")
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.range = [-self.params.joint_range_deg, self.params.joint_range_deg]  # the MJCF's angles are °
        joint.frictionloss = self.params.friction_torque
        for name, sign in TENDONS:
            spec.add_tendon(name=name).wrap_joint("wrist", sign * r_p)
        return spec

    def make_bank(self, worlds: int) -> MuscleBank:
        p, variation = self.params, self.variation
        supply = variation.supply(p.supply_pressure)
        valves = PWMValvePair(
            2,
            supply_pressure=supply,
            pwm_hz=p.pwm_hz,
            t1=p.valve_delay,
            t2=p.valve_travel,
            t3=p.valve_delay,
            t4=p.valve_travel,
            flow="sqrt",
            worlds=worlds,
        )
        return MuscleBank(
            p.force_law(2),
            LinearVolume(p.muscle_volume, p.volume_growth, p.muscle_length),
            [valves],
            supply_pressure=supply,
            dead_volume=p.reservoir_volume,
            hysteresis=variation.hysteresis_model(2, self.hysteresis_width, worlds),
            drift=variation.drift_model(2, worlds),
            worlds=worlds,
        )

    def bind(self, physics: Physics) -> None:
        w, model = physics.worlds, physics.model
        joint = model.joint("wrist")
        self._qpos, self._dof, self._joint = int(joint.qposadr[0]), int(joint.dofadr[0]), int(joint.id)
        self._columns = slice(self._qpos, self._qpos + 1), slice(self._dof, self._dof + 1)  # (W, 1) views
        self._omega, self._applied = physics.qvel[:, self._dof], physics.qfrc_applied[:, self._dof]  # live (W,)
        self._pressure_field, self._force_field = self.layout["pressure"], self.layout["wire_force"]
        # the patient's hand, per world: its inertia, passive stiffness and damping about the hinge
        self._armature = physics.expand("dof_armature")
        self._stiffness = physics.expand("jnt_stiffness")
        self._damping = physics.expand("dof_damping")
        self.hand = {name: np.zeros(w) for name in HAND_FIELDS}  # the drawn patients, (W,) each (written in place)
        self._spastic = self.hand["spastic_gain"], self.hand["spastic_threshold"]
        self._patient_torque = np.full(w, self.patient_torque)
        self.planner = SafeTrajectoryPlanner.from_robot(self.params, worlds=w)
        self.pressure_loop = PressureLoop.from_robot(self.params, worlds=w)
        # the controllers' readings: pressures and torque of the last observation
        self._measured_pressure, self._measured_torque = np.zeros((w, 2)), np.zeros(w)
        self._angle_error = RunningStats(w, ("rms",))
        self._differential = RunningStats(w, ("mean", "var"))
        self._pressure_error = RunningStats(w, ("max",))
        self._violations = np.zeros(w)
        self._info = {"torque_nm": np.zeros(w), "angle_error_deg": np.zeros(w)}  # the last step's (reward_terms)

    # --- measurements -----------------------------------------------------------------------------
    def wire_forces(self, physics: Physics) -> np.ndarray:
        """Tension of each wire (W, 2), N: the PAM actuators' force, pulling positive."""
        return physics.pam_force()

    def wrist_torque(self, physics: Physics) -> np.ndarray:
        """Torque of the orthosis on the wrist (W,), N m, + flexion (Meng2015 eq. 3)."""
        force = self.wire_forces(physics)
        return self.params.torque(force[:, 0], force[:, 1])

    # --- episodes ---------------------------------------------------------------------------------
    def initialize_episode(self, physics, ids, rngs):
        pressure = np.empty((len(ids), 2))
        for j, (world, rng) in enumerate(zip(ids, rngs)):
            hand = self.patient.draw(rng)
            for name in HAND_FIELDS:
                self.hand[name][world] = hand[name]
            self.planner.reset([world], 0.0, 1 if rng.random() < 0.5 else -1)
            pressure[j] = rng.uniform(*self.params.initial_pressure)
        self._armature[ids, self._dof] = self.hand["inertia"][ids]
        self._stiffness[ids, self._joint] = self.hand["stiffness"][ids]
        self._damping[ids, self._dof] = self.hand["damping"][ids]
        self.pressure_loop.reset(ids)
        self._measured_pressure[ids], self._measured_torque[ids] = 0.0, 0.0
        for stats in (self._angle_error, self._differential, self._pressure_error):
            stats.reset(ids)
        self._violations[ids] = 0.0
        physics.qfrc_applied[ids, self._dof] = self._patient_torques(physics)[ids]
        return pressure

    # --- the step ---------------------------------------------------------------------------------
    def _patient_torques(self, physics: Physics) -> np.ndarray:
        """The patient's own torque plus the spastic one (W,), N m, at each hinge's velocity."""
        return self._patient_torque + spastic_torque(self._omega, *self._spastic)

    def apply_action(self, physics, action):
        worlds = physics.worlds
        if self.action_mode == "duty":
            duty = (action.reshape(worlds, 2, 2) + 1.0) / 2.0
        else:
            target = (action + 1.0) / 2.0 * self.max_target_pressure
            inlet, exhaust = self.pressure_loop.duties(target, self._measured_pressure)
            self._pressure_error.add(np.abs(self.pressure_loop.error).max(axis=1))
            duty = np.stack([inlet, exhaust], axis=-1)
            duty = np.minimum(np.maximum(duty, 0.0), 1.0)  # (the duty mode's are within [0, 1] already)
        physics.bank.valves[0].set_command(duty)
        self.planner.step(self.control_dt, self._measured_torque)

    def after_pneumatic_step(self, physics):
        self._applied[...] = self._patient_torques(physics)

    def sense(self, physics):
        angle, velocity = self._columns
        columns = (
            physics.qpos[:, angle],
            physics.qvel[:, velocity],
            physics.bank.pressure,
            self.wire_forces(physics),
            self.planner.angle[:, None],
            self.planner.speed[:, None],
        )
        return np.concatenate(columns, axis=1)

    def observed(self, physics, ids, obs):
        # The PD pressure loop (pressure mode) and the planner act on these readings at the next
        # step, as the orthosis' controller on its sensors (Meng2015 Fig. 6-7).
        self._measured_pressure[ids] = obs[:, self._pressure_field]
        force = obs[:, self._force_field]
        self._measured_torque[ids] = self.params.torque(force[:, 0], force[:, 1])

    def reward_terms(self, physics):
        error = physics.qpos[:, self._qpos] - self.planner.angle
        force = self.wire_forces(physics)
        differential = force[:, 1] - force[:, 0]  # N, F2 - F1
        torque = self.params.pulley_radius * differential  # N m, eq. 3 (`params.torque`, the same operations)
        limit = self.planner.torque_limit
        excess = np.maximum(np.abs(torque) - limit, 0.0)
        error_deg = error / DEG
        self._angle_error.add(error_deg)
        self._differential.add(differential)
        self._violations += excess > 0.0
        self._info = {"torque_nm": torque, "angle_error_deg": error_deg}  # this step's, for step_info
        return {"angle_error": -((error / (10.0 * DEG)) ** 2), "torque_limit": -(10.0 * excess / limit)}

    def step_info(self, physics):
        return {**self._info, "pressure_pa": physics.bank.pressure}

    def metrics(self, physics):
        metrics = {
            "angle_rmse_deg": self._angle_error.rms,
            "torque_limit_violations": self._violations.copy(),
            "differential_force_std_n": self._differential.std,
        }
        if self.action_mode == "pressure":
            metrics["pressure_error_max_mbar"] = self._pressure_error.max_or() / 100.0
        return metrics


class WristOrthosisEnv(PamEnv):
    """
    ## Description
    The robotic wrist orthosis of Meng2015: two antagonistic Festo DMSP-20 muscles (90 mm, force
    law `pam_envs.pneumatics.festo_dmsp`) on the back of the forearm turn a hinge pulley coaxial
    with the wrist through steel wires (eq. 1-3, r_p = 10 mm assumed); each muscle has an inlet
    and an exhaust Festo MHJ9 valve driven by PWM at 50 Hz (§III-A, flow law eq. 4-8,
    `PWMValvePair(flow="sqrt")`) and a 0.05 l reservoir; the muscles' force has a hysteresis loop
    (§V). The patient's hand (inertia, passive stiffness, damping, spasticity; drawn per episode
    and per world, `pam_envs.robots.wrist_orthosis.PatientHand`) rests on the hinge, whose axis
    is vertical (no gravity torque). The task is the paper's experiment: follow the safe
    trajectory of eq. 10-11 (v_max 4°/s, ±30°, damped near the angle and torque limits,
    reversing at a limit) without exceeding the 1.5 N m torque limit on the wrist. θ > 0 is
    flexion; muscle 1 is the extensor, muscle 2 the flexor. All these numbers, with their
    sources, are in `pam_envs.robots.wrist_orthosis.WristOrthosis`.

    ## Action Space
    `action_mode="duty"` (default): `Box(-1, 1, (4,))`, PWM duty cycles (a + 1) / 2 of
    (inlet 1, exhaust 1, inlet 2, exhaust 2), latched at each 50 Hz period.
    `action_mode="pressure"`: `Box(-1, 1, (2,))`, target gauge pressures (a + 1) / 2 * 6 bar of
    muscles 1 and 2; the env runs the paper's PD pressure loop (eq. 9, K_P 2, K_D 1, 50 Hz)
    through the flow linearization of eq. 8 on the observed pressures.

    ## Observation Space
    `Box(8,)`, SI units, named (`env.layout`): `angle` (rad, potentiometer), `angular_velocity`
    (rad/s), `pressure` (2, gauge Pa of muscles 1 and 2), `wire_force` (2, N, in-line load
    cells), `reference_angle` (rad) and `reference_speed` (rad/s) of the planner. Sensors carry
    noise (`WristOrthosis.*_noise`, times `sensor_noise`).

    ## Rewards
    `-(e / 10°)² - 10 max(0, |T| - T_max) / T_max` per step, e the angle error, T = r_p (F2 - F1)
    the torque on the wrist (eq. 3) and T_max = 1.5 N m; `info["reward_terms"]` has the two
    terms, `angle_error` and `torque_limit`.

    ## Starting State
    θ = 0 at rest, both muscles at the same gauge pressure in 1.8-2.6 bar (wires pre-tensioned,
    §II-B), the planner at 0 moving in a random direction, a new patient hand.

    ## Episode End
    No termination; `max_episode_steps=2000` (40 s at 50 Hz, about one trajectory period, as the
    "whole sine period" of Fig. 10).

    ## Arguments
    `action_mode` in `ACTION_MODES`; `patient`: a `PatientHand` or a dict overriding its fields
    (e.g. `{"impairment": (1, 1)}` for a severely impaired wrist), validated (ValueError naming
    the field and its range); `patient_torque`: the patient's own constant torque (N m,
    + flexion, in [-20, 20], default 0); `hysteresis`: half-width of the muscles' force
    hysteresis (N in [0, 500], `MaxwellSlip`, default `params.hysteresis` = 40, 0 = off);
    `params`: the `WristOrthosis` (default `ROBOT`); the base's `sensor_noise`, `latency` (s),
    `randomize`, `supply_scale` (the PWM valves' supply), `drift`, `hysteresis_scale` (on
    `hysteresis`), `render_mode`.

    ## Paper metrics
    `angle_rmse_deg` (paper: "mean squared error of the angle control is 6°", §IV),
    `pressure_error_max_mbar` (largest |desired - measured| pressure of the env's pressure loop;
    pressure mode only: in duty mode the env has no desired pressure and the metric is absent;
    paper: under 25 mbar, Fig. 9), `torque_limit_violations` (steps with |T| > T_max),
    `differential_force_std_n` (std of F2 - F1, N; paper: "consistent differential force",
    Fig. 10). Measured values: docs/results/wrist_orthosis.md.

    ## Version History
    v1: the batched core (`mujoco.batch`; `gym.make` is a batch of one world, `gym.make_vec`
    with `vectorization_mode="vector_entry_point"` a batch of N): each world draws its sensor
    noise and drift from child generators of its seed in blocks, so a seed gives another
    trajectory than under v0 (the same statistics); named observation fields; reward terms in
    `info["reward_terms"]`; `latency` must be a whole number of control steps; robot numbers
    passed as `params=`, the geometry they share with the MJCF built from them. The patient's
    hand is drawn per world (its own inertia, stiffness, damping); a patient with parameters
    outside their ranges is an error.
    v0: first release.
    """

    # Meng2015 §IV: "mean squared error of the angle control is 6°". The leaderboard runs the
    # default duty mode, where the pressure error is 0 by definition, so the paper's < 25 mbar
    # (Fig. 9) is compared in pressure mode on the results page.
    paper_metrics = {"angle_rmse_deg": 6.0}
    task_class = WristOrthosisTask


class WristOrthosisVectorEnv(PamVectorEnv):
    """`PAM/WristOrthosis-v1` as N worlds stepped together (`gym.make_vec(..., vectorization_mode=
    "vector_entry_point")`), each with its own patient; see `WristOrthosisEnv`."""

    task_class = WristOrthosisTask
