"""PAM/KneeExo-v1: the pneumatic knee exoskeleton of Chandrapal2011 §7.2-7.7."""

import dataclasses

import mujoco
import numpy as np
from gymnasium import spaces

from pam_envs.envs.base import PamEnv, PamVectorEnv
from pam_envs.envs.layout import Field, ObservationLayout
from pam_envs.envs.metrics import RunningStats
from pam_envs.envs.physics import whole_ratio
from pam_envs.envs.task import Task
from pam_envs.pneumatics.bank import MuscleBank
from pam_envs.pneumatics.checks import in_range
from pam_envs.pneumatics.force_laws import ChouTondu
from pam_envs.pneumatics.valves import PWMValvePair
from pam_envs.pneumatics.volume import BraidVolume
from pam_envs.robots import knee_exo as robot
from pam_envs.robots import semg
from pam_envs.robots.knee_exo import EXO, MAS10, USER, VALVE

TASKS = ("track", "step", "assist")
STEP_TARGETS = (0.05, 0.10, 0.15)  # contraction steps of Chandrapal2011 Table 7.3
# each PAM tendon's origin site (built from `KneeExo.cable_length`), insertion site and site size (m)
PAM_SITES = {
    "pam_mas10": ("pam_origin", "pam_insertion", 0.004),
    "pam_mas5_a": ("pam_a_origin", "pam_a_insertion", 0.003),
    "pam_mas5_b": ("pam_b_origin", "pam_b_insertion", 0.003),
}
HIDDEN_GROUP = 3  # a geom / tendon group the renderer does not draw by default


def observation_layout(task: str) -> ObservationLayout:
    """The observation of `task`: the encoder, the knee rate and the pressure, then the position
    reference (`track`, `step`) or the force reference and the sEMG (`assist`)."""
    if task not in TASKS:
        raise ValueError(f"task must be one of {TASKS}, got {task!r}")
    head = (
        Field("contraction", "1", "PAM contraction ε = r θ / l0 from the encoder angle"),
        Field("knee_angle", "rad", "knee flexion θ, encoder-quantized (0 = full extension)"),
        Field("knee_velocity", "rad/s", "knee flexion rate"),
        Field("pressure", "Pa", "PAM gauge pressure (mean over the muscles)"),
    )
    if task != "assist":
        return ObservationLayout(
            *head,
            Field("reference", "1", "reference contraction ε_ref"),
            Field("reference_rate", "1/s", "rate of the reference contraction"),
        )
    names = ", ".join(name for name, _, _ in semg.MUSCLES)
    return ObservationLayout(
        *head,
        Field("force_reference", "N", "PAM force for the set assistance ratio, α / (1 - α) max(τ̂, 0) / r"),
        Field("torque_estimate", "N m", "the user's knee flexion torque τ̂ estimated from the sEMG (§7.6.3)"),
        Field(
            "semg", "V", f"rectified, 100-sample averaged sEMG envelopes of {names}", size=len(semg.MUSCLES), low=0.0
        ),
    )


def make_valves(n: int = 1, worlds: int = 1, exo: robot.KneeExo = EXO, valve: robot.MHE2Valve = VALVE) -> PWMValvePair:
    """The two MHE2 valves (inflate, exhaust) under 100 Hz PWM with the spool delays of
    Chandrapal2011 eq. 7.7 and the orifice flow of eq. 7.5, C_f A set by the datasheet flow
    (`valve`), for `worlds` worlds. They feed n equal muscles through one manifold: each muscle
    gets 1/n of the orifice."""
    return PWMValvePair(
        n,
        supply_pressure=exo.supply_pressure,
        pwm_hz=valve.pwm_hz,
        t1=valve.t1,
        t2=valve.t2,
        t3=valve.t3,
        t4=valve.t4,
        flow="orifice",
        area=valve.area / n,
        worlds=worlds,
    )


def make_force_law(muscle: robot.FestoMAS = MAS10, n: int = 1) -> ChouTondu:
    """Chou-Tondu (Chandrapal2011 eq. 7.2) fitted to the datasheet of `muscle` (`FestoMAS`), n of them."""
    return ChouTondu(np.full(n, muscle.rest_length), muscle.effective_radius, muscle.braid_angle)


class KneeExoTask(Task):
    """The knee exoskeleton's reference, user, sEMG, reward and metrics over W worlds.

    Args: see `KneeExoEnv` (`task`, `load`, `step_target`, `assistance_ratio`, `muscles`);
    `params` the exoskeleton (`robots.knee_exo.KneeExo`, default `EXO`), `user` the simulated
    user of `assist` (`robots.knee_exo.WalkingUser`, default `USER`).
    """

    model_xml = "knee_exo.xml"
    pneumatic_dt = 0.002  # s; the valves integrate their 1 ms switching edges exactly within a step
    camera_name = "side"

    def __init__(
        self,
        task: str = "track",
        load: str | None = None,
        step_target: float | None = None,
        assistance_ratio: float | None = None,
        muscles: str = "mas10",
        params: robot.KneeExo = EXO,
        user: robot.WalkingUser = USER,
    ):
        if task not in TASKS:
            raise ValueError(f"task must be one of {TASKS}, got {task!r}")
        if muscles not in robot.MUSCLES:
            raise ValueError(f"muscles must be one of {tuple(robot.MUSCLES)}, got {muscles!r}")
        load = ("leg" if task == "assist" else "rig") if load is None else load
        if load not in robot.LOADS or (task == "assist" and load != "leg"):
            allowed = ("leg",) if task == "assist" else robot.LOADS
            raise ValueError(f"load must be one of {allowed} for task={task!r}, got {load!r}")
        if not isinstance(params, robot.KneeExo):
            raise ValueError(f"params must be a pam_envs.robots.knee_exo.KneeExo, got {params!r}")
        if not isinstance(user, robot.WalkingUser):
            raise ValueError(f"user must be a pam_envs.robots.knee_exo.WalkingUser, got {user!r}")
        self.muscle, self.pam_tendons = robot.MUSCLES[muscles]
        if step_target is not None:
            step_target = float(
                in_range("step_target", step_target, 0.0, self.muscle.max_contraction, low_open=True, high_open=True)
            )
        ratio = user.assistance_ratio if assistance_ratio is None else assistance_ratio
        self.assistance_ratio = float(in_range("assistance_ratio", ratio, 0.0, 0.9))
        self.task_kind, self.load, self.step_target = task, load, step_target
        self.params, self.user = params, user
        self.control_dt = 1.0 / params.control_hz  # one PWM period (Chandrapal2011 §7.7)
        self.tendon_offset = params.cable_length
        self.layout = observation_layout(task)
        channels = len(semg.MUSCLES) if task == "assist" else 0
        self.noise_std = np.concatenate(
            [[0.0, 0.0, params.velocity_noise, params.pressure_noise, 0.0, 0.0], np.zeros(channels)]
        )
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        names = ["tracking_rmse_pct", "air_used_g"]
        if task == "step":
            names.append("steady_state_error_pct")
        if task == "assist":
            names += ["force_rmse_n", "assistance_ratio"]
        self.metric_names = tuple(names)

    # --- the model --------------------------------------------------------------------------------
    def build_spec(self) -> mujoco.MjSpec:
        """The MJCF with the geometry the robot's constants hold: the pulley's radius, the rig
        cable on it, and each PAM's origin on the thigh frame, level with the pulley's top and as
        far from it as makes the tendon its muscle's rest length plus `cable_length` at full
        extension."""
        spec = super().build_spec()
        r = self.params.pulley_radius
        knee = np.array(spec.body("shank").pos)  # the knee axis, in the world frame
        spec.geom("pulley").size[0] = r
        weight = spec.body("weight")
        weight.pos[0] = knee[0] - r
        spec.worldbody.add_site(name="cable_top", pos=[knee[0] - r, weight.pos[1], knee[2]], size=[0.002, 0, 0])
        spec.equality("rig_cable").data[1] = r  # weight_lift = r knee
        for muscle, tendons in robot.MUSCLES.values():
            for tendon in tendons:
                origin, insertion, size = PAM_SITES[tendon]
                at = spec.site(insertion).pos  # from the knee, in the shank frame (θ = 0: the world's axes)
                wrapped = robot.wrapped_cable_length(r, (at[0], at[2]))
                if self.params.cable_length < wrapped:
                    raise ValueError(
                        f"cable_length ({self.params.cable_length:g} m) must be at least the "
                        f"{wrapped:.5f} m of cable from the pulley's top to the shank frame"
                    )
                run = muscle.rest_length + self.params.cable_length - wrapped  # origin to the pulley's top
                spec.worldbody.add_site(
                    name=origin, pos=[knee[0] + run, knee[1] + at[1], knee[2] + r], size=[size, 0, 0]
                )
                if tendon == "pam_mas10":  # the bracket the muscle hangs from
                    spec.worldbody.add_geom(
                        name="pam_mount",
                        type=mujoco.mjtGeom.mjGEOM_BOX,
                        material="frame",
                        pos=[knee[0] + run + 0.012, knee[1] + at[1], knee[2] + r + 0.015],
                        size=[0.012, 0.012, 0.02],
                    )
        return spec

    def configure_model(self, model: mujoco.MjModel) -> None:
        """Write the robot's constants into the model and mount the chosen load."""
        exo, m = self.params, model
        knee = m.joint("knee")
        m.dof_damping[knee.dofadr[0]] = exo.knee_damping
        m.jnt_range[knee.id] = exo.flexion_range
        brace, leg, weight = m.body("shank").id, m.body("leg_load").id, m.body("weight").id
        m.body_mass[brace] = exo.brace_mass
        m.body_ipos[brace] = (-exo.brace_com, 0.0, 0.0)
        # (the axial inertias, about the bars' long axes, do not act on the knee's hinge)
        m.body_inertia[brace] = (0.025 * exo.brace_inertia, exo.brace_inertia, exo.brace_inertia)
        on = {"rig": self.load == "rig", "leg": self.load == "leg"}
        m.body_mass[leg] = exo.leg_mass if on["leg"] else 0.0
        m.body_ipos[leg] = (-exo.leg_com, 0.0, 0.0)
        m.body_inertia[leg] = (0.12 * exo.leg_inertia, exo.leg_inertia, exo.leg_inertia) if on["leg"] else 0.0
        m.body_mass[weight] = exo.rig_mass
        m.body_gravcomp[weight] = 0.0 if on["rig"] else 1.0  # unmounted: it stays where it is
        m.eq_active0[m.equality("rig_cable").id] = on["rig"]
        for geom, visible in (("shank_skin", on["leg"]), ("foot", on["leg"]), ("weight", on["rig"])):
            m.geom_group[m.geom(geom).id] = 0 if visible else HIDDEN_GROUP
        m.tendon_group[m.tendon("rig_cable").id] = 0 if on["rig"] else HIDDEN_GROUP
        for tendon in PAM_SITES:
            m.tendon_group[m.tendon(tendon).id] = 0 if tendon in self.pam_tendons else HIDDEN_GROUP
        mujoco.mj_setConst(m, mujoco.MjData(m))

    def make_bank(self, worlds: int) -> MuscleBank:
        n, muscle, variation = len(self.pam_tendons), self.muscle, self.variation
        exo = dataclasses.replace(self.params, supply_pressure=variation.supply(self.params.supply_pressure))
        return MuscleBank(
            force_law=make_force_law(muscle, n),
            volume=BraidVolume(np.full(n, muscle.rest_length), muscle.inner_radius, muscle.braid_angle),
            valves=[make_valves(n, worlds, exo)],
            supply_pressure=exo.supply_pressure,
            dead_volume=exo.dead_volume,
            damping=muscle.damping,
            drift=variation.drift_model(n, worlds),
            worlds=worlds,
        )

    def bind(self, physics) -> None:
        w = physics.worlds
        knee = physics.model.joint("knee")
        self._qpos, self._dof = int(knee.qposadr[0]), int(knee.dofadr[0])
        self._steps = np.zeros(w, np.int64)  # control steps since each world's reset
        self._target = np.zeros(w)
        self._error = RunningStats(w, ("rms",))
        self._last_second = np.zeros((w, int(round(1.0 / self.control_dt))))  # |error| ring, per world
        self._last_head = np.zeros(w, np.int64)
        self._last_count = np.zeros(w, np.int64)
        self._user_clock, self._torque = np.zeros(w), np.zeros(w)
        self._force_error = RunningStats(w, ("rms",))
        self._pam_impulse, self._user_impulse = np.zeros(w), np.zeros(w)
        self._world = np.arange(w)
        self._leg_inertia = robot.knee_inertia("leg", self.params)
        if self.task_kind == "assist":
            self._semg = semg.SEMGSimulator(w)
            self._samples_per_step = whole_ratio("pneumatic_dt", self.pneumatic_dt, 1.0 / self._semg.config.sample_hz)

    # --- the reference, the user and the sEMG --------------------------------------------------------
    @property
    def time(self) -> np.ndarray:
        """s since each world's episode started, (W,)."""
        return self._steps * self.control_dt

    def reference(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Reference contraction and its rate (1/s) of every world at its time t (s, (W,)); for
        `assist`, the contraction of the user's intended knee flexion."""
        if self.task_kind == "step":
            return self._target.copy(), np.zeros_like(self._target)
        if self.task_kind == "assist":
            theta, rate, _ = self.user.intended(t)
            return (
                robot.contraction_from_flexion(theta, self.muscle, self.params),
                robot.contraction_from_flexion(rate, self.muscle, self.params),
            )
        omega = np.pi * self.params.track_frequency
        a = self.params.reference_contraction
        sine = np.sin(omega * t)
        return a * np.abs(sine), a * omega * np.cos(omega * t) * np.sign(sine)

    def contraction(self, physics) -> np.ndarray:
        """Exact PAM contraction ε (fraction) of every world, (W,)."""
        return robot.contraction_from_flexion(physics.qpos[:, self._qpos], self.muscle, self.params)

    def _user_torque(self, physics) -> np.ndarray:
        """Knee flexion torque (N m, (W,)) of the users' muscles: the share 1 - α of the leg's
        inverse dynamics along the intended swing that the user expects to supply, plus feedback."""
        user, exo = self.user, self.params
        theta_d, rate_d, acc_d = user.intended(self._user_clock)
        dynamics = self._leg_inertia * acc_d + robot.gravity_torque(theta_d, "leg", exo)
        feedforward = np.where(theta_d > 0.0, dynamics, 0.0)  # in stance the leg rests on the knee's limit
        theta, rate = physics.qpos[:, self._qpos], physics.qvel[:, self._dof]
        return (
            (1.0 - self.assistance_ratio) * feedforward
            + user.stiffness * (theta_d - theta)
            + user.damping * (rate_d - rate)
        )

    def force_reference(self, estimate: np.ndarray | None = None) -> np.ndarray:
        """PAM force (N, (W,)) for the set assistance ratio α of the knee's flexion torque, from
        the user's torque estimated by sEMG (N m, (W,); None: from the current envelopes):
        F = α / (1 - α) max(τ̂, 0) / r."""
        if estimate is None:
            estimate = self._semg.torque_estimate(self._semg.envelope)
        ratio = self.assistance_ratio / (1.0 - self.assistance_ratio)
        return ratio * np.maximum(estimate, 0.0) / self.params.pulley_radius

    # --- hooks -------------------------------------------------------------------------------------
    def initialize_episode(self, physics, ids, rngs):
        physics.qpos[ids, self._qpos] = 0.0
        self._steps[ids] = 0
        if self.task_kind == "step":
            for world, rng in zip(ids, rngs):
                self._target[world] = self.step_target if self.step_target is not None else rng.choice(STEP_TARGETS)
        self._error.reset(ids)
        self._last_second[ids], self._last_head[ids], self._last_count[ids] = 0.0, 0, 0
        self._user_clock[ids], self._torque[ids] = 0.0, 0.0
        self._force_error.reset(ids)
        self._pam_impulse[ids], self._user_impulse[ids] = 0.0, 0.0
        if self.task_kind == "assist":
            self._semg.reset(ids, [np.random.default_rng(rng.integers(2**63)) for rng in rngs])
        return np.zeros((len(ids), len(self.pam_tendons)))

    def apply_action(self, physics, action):
        valve = physics.bank.valves[0]  # one manifold: every muscle gets the same duty
        valve.set_command(valve.duty_from_signed(np.broadcast_to(action[:, :1], (physics.worlds, physics.bank.n))))
        self._steps += 1

    def after_pneumatic_step(self, physics):
        if self.task_kind != "assist":
            return
        self._user_clock += self.pneumatic_dt
        self._torque = self._user_torque(physics)
        physics.qfrc_applied[:, self._dof] = self._torque
        self._semg.sample(self._torque, self._samples_per_step)

    def sense(self, physics):
        theta = robot.encoder_quantize(physics.qpos[:, self._qpos], self.params)
        head = [
            robot.contraction_from_flexion(theta, self.muscle, self.params),
            theta,
            physics.qvel[:, self._dof],
            np.mean(physics.bank.pressure, axis=1),
        ]
        if self.task_kind == "assist":
            estimate = self._semg.torque_estimate(self._semg.envelope)
            return np.column_stack([*head, self.force_reference(estimate), estimate, self._semg.envelope])
        return np.column_stack([*head, *self.reference(self.time)])

    def reward_terms(self, physics):
        error_pct = 100.0 * (self.reference(self.time)[0] - self.contraction(physics))
        self._error.add(error_pct)
        if self.task_kind == "step":
            self._last_second[self._world, self._last_head] = np.abs(error_pct)
            self._last_head = (self._last_head + 1) % self._last_second.shape[1]
            self._last_count = np.minimum(self._last_count + 1, self._last_second.shape[1])
        if self.task_kind != "assist":
            return {"tracking_error": -np.abs(error_pct) / 10.0}
        force = np.sum(physics.bank.force, axis=1)
        force_error = force - self.force_reference()
        self._force_error.add(force_error)
        self._pam_impulse += force * self.params.pulley_radius
        self._user_impulse += np.maximum(self._torque, 0.0)
        return {"force_error": -np.abs(force_error) / 100.0}

    def step_info(self, physics):
        info = {"contraction": self.contraction(physics), "pressure_pa": np.mean(physics.bank.pressure, axis=1)}
        if self.task_kind == "assist":
            info["user_torque_nm"] = self._torque.copy()
        return info

    def metrics(self, physics):
        metrics = {"tracking_rmse_pct": self._error.rms, "air_used_g": 1e3 * physics.bank.air_used}
        if self.task_kind == "step":
            count = self._last_count
            mean = np.sum(self._last_second, axis=1) / np.maximum(count, 1)
            metrics["steady_state_error_pct"] = np.where(count > 0, mean, 0.0)
        if self.task_kind == "assist":
            total = self._pam_impulse + self._user_impulse
            metrics["force_rmse_n"] = self._force_error.rms
            metrics["assistance_ratio"] = np.where(total > 0, self._pam_impulse / np.where(total > 0, total, 1.0), 0.0)
        return metrics


class KneeExoEnv(PamEnv):
    """
    ## Description
    The assistive knee exoskeleton of Chandrapal2011 (§7.2-7.7) on a prone leg-curl bench: one
    Festo MAS-10-N290 (10 mm, 290 mm) on the thigh frame winds its cable on a 47 mm knee pulley
    and flexes the knee against a load. `load="rig"` (default) is the paper's test condition: the
    4.55 kg weight "to represent the leg weight" (§7.7) hangs on a cable from the same pulley, so
    the PAM lifts it directly as on the test rig of Fig. 7.29; `load="leg"` is the user's own
    4.5 kg shank and foot (0.24 m lever, a 0.34 kg m² knee inertia: through the 47 mm pulley the
    PAM sees a 150 kg mass, and the leg's resonance on the PAM's stiffness is under 1 Hz, so the
    2 Hz reference is out of its reach); `load="none"` is the exoskeleton's 0.3 kg shank frame
    alone (Table 7.3's "no load"). Two fast on/off valves (Festo MHE2), one inflating from the
    600 kPa supply and one exhausting, are driven by 100 Hz PWM with the spool delays of eq. 7.7
    and the orifice flow of eq. 7.5. The encoder (360 pulses/rev, quadrature) measures the knee
    angle; the controlled variable is the PAM contraction ε = r θ / l0 (17 % <-> 60°, §7.5.4.1).

    Tasks: `track` follows the paper's training reference, a 2 Hz rectified sinusoid of 17 %
    contraction, ε_ref = 0.17 |sin(2π t)| (two flexions per second, §7.5.4.1); `step` steps from
    rest to 5, 10 or 15 % contraction (Table 7.3); `assist` (load "leg"): a simulated user swings
    the knee through the swing phase of walking strides (`USER`: 60° peak, 1 s stride) with
    the torque of their own thigh muscles, expecting the exoskeleton to supply the share
    `assistance_ratio` α of it; the six thigh muscles' sEMG is simulated, rectified and averaged
    over 100 samples at 1 kHz, and mapped proportionally to the user's torque τ̂ (§7.6,
    `pam_envs.robots.semg`); the PAM's force reference is α / (1 - α) max(τ̂, 0) / r.

    ## Action Space
    `Box(-1, 1, (1,))`: the signed PWM duty cycle of the 100 Hz valves, as the paper's controller
    outputs (§7.5.2): a > 0 opens the inlet valve for a fraction a of each period, a < 0 the
    exhaust valve for |a|.

    ## Observation Space
    `Box(6,)`, SI units, named (`env.layout`, `observation_layout(task)`): `contraction` (1, from
    the encoder angle), `knee_angle` (rad, encoder-quantized), `knee_velocity` (rad/s),
    `pressure` (Pa, PAM gauge pressure), `reference` (1, ε_ref) and `reference_rate` (1/s).
    `knee_velocity` and `pressure` carry sensor noise (`EXO.*_noise`). For `assist`, `Box(12,)`:
    the first four, then `force_reference` (N, the PAM force reference), `torque_estimate` (N m,
    the sEMG torque estimate τ̂) and `semg` (V, the six processed sEMG envelopes, `semg.MUSCLES`
    order).

    ## Rewards
    One term (`info["reward_terms"]`): `tracking_error`, `-100 |ε_ref - ε| / 10` per step (minus
    the tracking error in percentage points, over 10); `assist`: `force_error`, `-|F - F_ref| / 100`
    (PAM force error, N).

    ## Starting State
    The leg at full extension resting on the knee's limit, the PAM relaxed (ε = 0) at
    atmospheric pressure, both valves closed. `step` draws its target from (5, 10, 15) % unless
    `step_target` is given.

    ## Episode End
    No termination; `max_episode_steps=1000` (10 s at the 100 Hz control rate) from registration.

    ## Arguments
    `task` in `TASKS` (default "track"), `load` in `robot.LOADS` (default None: "rig", and
    "leg", the only one allowed, for `assist`), `step_target` (contraction in (0, 0.25), default
    None = random from 5/10/15 %), `assistance_ratio` α in [0, 0.9] (default None: the user's
    0.3, `assist`), `muscles` ("mas10", default: the first prototype's MAS-10-N290; "mas5x2": the
    second prototype's two 5 mm muscles side by side, fed by the same valves), `params` (the
    exoskeleton, `robots.knee_exo.KneeExo`), `user` (`robots.knee_exo.WalkingUser`), and the
    base's `sensor_noise`, `latency` (s), `randomize`, `supply_scale` (the inlet valve's supply),
    `drift`, `render_mode`, `nthread`; its muscle has no hysteresis (`hysteresis_scale` 1 only).

    ## Paper metrics
    In `info["metrics"]`: `tracking_rmse_pct` (RMS of ε_ref - ε, percentage points, over the
    episode), `steady_state_error_pct` (`step` only: mean |ε_ref - ε| over the last second, the
    paper's 1.2 / 1.76 / 1.25 % at 5 / 10 / 15 % with 4.5 kg (load="rig") and 0.07 % at 10 %
    unloaded (load="none"), Table 7.3), `air_used_g` (air drawn from the supply, g); `assist`
    adds `force_rmse_n` (PAM force against its reference, N) and `assistance_ratio` (the PAM's
    share of the knee's flexion torque, against the set α; the paper reports none). The paper
    shows the 2 Hz tracking before and after 80 s of SOFC training as plots only (Figs.
    7.23-7.24): lower error after.

    ## Version History
    v1: the batched core (`mujoco.batch`; `gym.make` is a batch of one world, `gym.make_vec`
    with `vectorization_mode="vector_entry_point"` a batch of N): each world draws its sensor
    noise and drift from child generators of its seed in blocks, so a seed gives another
    trajectory than under v0 (the same statistics); named observation fields; reward terms in
    `info["reward_terms"]`; `latency` must be a whole number of control steps; robot numbers
    passed as `params=`, the geometry they share with the MJCF built from them. The pulley
    radius and cable length come from `EXO` (47.078 mm; the v0 MJCF held 47.08 mm). `sofc` is
    frozen by default (`learn=True` adapts online).
    v0: first release.
    """

    task_class = KneeExoTask


class KneeExoVectorEnv(PamVectorEnv):
    """`PAM/KneeExo-v1` as N worlds stepped together (`gym.make_vec(..., vectorization_mode=
    "vector_entry_point")`); see `KneeExoEnv`."""

    task_class = KneeExoTask
