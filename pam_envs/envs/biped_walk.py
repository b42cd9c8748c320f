"""PAM/BipedWalk-v1: the SLIP-based musculoskeletal PAM biped of Li2025 walking."""

from __future__ import annotations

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
from pam_envs.pneumatics.valves import ProportionalValve, SwitchingValve
from pam_envs.robots import biped
from pam_envs.robots.biped import JOINTS, LEGS, PADS, PAM_NAMES, PARAMS, TABLE1, BipedParams

N_PAM = 12  # six per leg, left then right, each in PAM_NAMES order
# Valve mode per PAM, from the action's second half (see the docstring)
EXHAUST, CLOSED, PID, SUPPLY = 0, 1, 2, 3
MODE_EDGES = (-0.5, 0.0, 0.5)
SOLENOID_LINE = np.array([0, -1, -1, 1])  # per mode: the solenoid's line (0 exhaust, 1 supply, -1 closed)
# Li2025 §6 with the SLIP controller: speed, gait cycle, stance, swing, double support
PAPER_METRICS = {
    "speed_mps": 0.26,
    "gait_cycle_s": 1.574,
    "stance_s": 0.853,
    "swing_s": 0.721,
    "double_support_s": 0.080,
    "fell": 0.0,
}
GAIT_METRICS = ("steps", "gait_cycle_s", "stance_s", "swing_s", "double_support_s", "alternating_fraction")
METRICS = (
    *GAIT_METRICS,
    "distance_m",
    "speed_mps",
    "grf_com_angle_mean_deg",
    "grf_com_angle_var_deg2",
    "grf_com_angle_max_deg",
    "air_used_g",
    "fell",
)


def observation_layout() -> ObservationLayout:
    """The env's 30 observation entries (SI units); the same for every `BipedParams`."""
    joints = ", ".join(f"{leg} {joint}" for leg in LEGS for joint in JOINTS)
    return ObservationLayout(
        Field(
            "joint_angle",
            "rad",
            f"joint offsets q from the reference pose ({joints}): hip > 0 extension, "
            "knee > 0 flexion, ankle > 0 plantarflexion",
            size=6,
        ),
        Field("joint_velocity", "rad/s", "their rates, same order", size=6),
        Field("pressure", "Pa", "gauge pressure of each PAM: left #1-#6, right #1-#6", size=N_PAM),
        Field("foot_switch", "1", "the feet's debounced touch switches (left, right), 1 on the ground", size=2),
        Field("pitch", "rad", "the IMU's body pitch, > 0 nose down"),
        Field("pitch_rate", "rad/s", "the IMU's pitch rate"),
        Field("forward_velocity", "m/s", "the body's forward velocity"),
        Field("vertical_velocity", "m/s", "the body's vertical velocity, > 0 up"),
    )


def foot_forces(sensordata: np.ndarray, adr: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The force plate, per world and leg: the GRF on the foot (N, world x and z) and its centre of
    pressure (m, x and z; 0 without a pushing contact), (W, 2, 2) each, from the pads' contact
    sensors (`sensordata` (W, nsensordata); `adr` (2 legs, 2 pads) their addresses, each sensor the
    net force on its pad in the world frame, then its position): the sum of the contact forces and
    their positions weighted by the vertical forces that push."""
    data = sensordata[:, adr[..., None] + np.arange(6)]  # (W, leg, pad, force xyz + pos xyz)
    force, position = data[..., :3], data[..., 3:]
    weight = np.maximum(force[..., 2], 0.0)
    total = weight.sum(axis=2)
    pushing = total > 0.0
    cop = (weight[..., None] * position).sum(axis=2) / np.where(pushing, total, 1.0)[..., None]
    return force.sum(axis=2)[..., [0, 2]], np.where(pushing[..., None], cop, 0.0)[..., [0, 2]]


class GaitClock:
    """Touchdown / liftoff events of the two foot switches of every world -> the paper's gait
    durations (Li2025 §6.1), and `alternating_fraction`: the share of touchdowns that alternate,
    i.e. are made by the other leg than the previous touchdown and are not within `in_phase_s` of
    the other leg's touchdown (both of an in-phase pair count as not alternating: legs landing
    together hop, not walk). State arrays over worlds; `update` is elementwise over them."""

    in_phase_s = 0.04  # s, assumed: touchdowns closer than this are in phase (8 samples at 200 Hz)

    def __init__(self, worlds: int):
        w = int(worlds)
        self.steps, self.touches, self.alternating = (np.zeros(w, np.int64) for _ in range(3))
        self.last_leg, self.last_touch = np.ones(w, np.int64), np.ones(w, np.int64)
        self.last_touch_t, self.double_start = np.zeros(w), np.zeros(w)
        self.last_alternates = np.zeros(w, bool)  # whether the latest touchdown alternates
        self.previous = np.zeros((w, 2), bool)
        self.touchdown, self.liftoff = np.zeros((w, 2)), np.zeros((w, 2))  # s, NaN: none yet
        self.stance, self.swing, self.cycle, self.double = (RunningStats(w, ("mean",)) for _ in range(4))
        self.reset(np.arange(w))

    def reset(self, ids: np.ndarray) -> None:
        """Restart worlds `ids`: the right foot on the ground, no event yet."""
        for array, value in (
            (self.steps, 0),
            (self.touches, 0),
            (self.alternating, 0),
            (self.last_leg, 1),
            (self.last_touch, 1),
            (self.last_touch_t, -np.inf),
            (self.double_start, np.nan),
            (self.last_alternates, False),
            (self.previous, (False, True)),
            (self.touchdown, np.nan),
            (self.liftoff, np.nan),
        ):
            array[ids] = value
        for stats in (self.stance, self.swing, self.cycle, self.double):
            stats.reset(ids)

    def update(self, t: np.ndarray, switches: np.ndarray, toe_x: np.ndarray, where: np.ndarray) -> None:
        """One sample: time `t` (s, (W,)), the switches (W, 2) and the toes' x (m, (W, 2)), in the
        worlds where `where` (W,) is true."""
        on_all = np.asarray(switches, dtype=bool)
        changed = where[:, None] & (on_all != self.previous)
        for leg in np.flatnonzero(changed.any(axis=0)):  # the legs with a touchdown or liftoff
            self._events(int(leg), t, on_all[:, leg] & changed[:, leg], ~on_all[:, leg] & changed[:, leg], toe_x)
        if np.count_nonzero(changed):
            both, both_before = on_all.all(axis=1), self.previous.all(axis=1)
            ended = where & both_before & ~both & ~np.isnan(self.double_start)
            self.double.add(t - self.double_start, where=ended)
            self.double_start = np.where(where & both & ~both_before, t, self.double_start)
            self.previous = np.where(where[:, None], on_all, self.previous)

    def _events(self, leg: int, t: np.ndarray, down: np.ndarray, up: np.ndarray, toe_x: np.ndarray) -> None:
        """Leg `leg`'s touchdowns (`down`, (W,)) and liftoffs (`up`) at time `t`."""
        self.swing.add(t - self.liftoff[:, leg], where=down & ~np.isnan(self.liftoff[:, leg]))
        self.cycle.add(t - self.touchdown[:, leg], where=down & ~np.isnan(self.touchdown[:, leg]))
        step = down & (self.last_leg != leg) & (toe_x[:, leg] > toe_x[:, 1 - leg])
        self.steps += step
        self.last_leg = np.where(step, leg, self.last_leg)
        other = self.last_touch != leg
        in_phase = down & other & (t - self.last_touch_t < self.in_phase_s)
        undo = in_phase & (self.touches > 0) & self.last_alternates  # the previous one did not alternate
        self.alternating -= undo
        alternates = other & ~in_phase
        self.alternating += down & alternates
        self.last_alternates = np.where(down, alternates, self.last_alternates & ~undo)
        self.touches += down
        self.last_touch = np.where(down, leg, self.last_touch)
        self.last_touch_t = np.where(down, t, self.last_touch_t)
        self.touchdown[:, leg] = np.where(down, t, self.touchdown[:, leg])
        self.stance.add(t - self.touchdown[:, leg], where=up & ~np.isnan(self.touchdown[:, leg]))
        self.liftoff[:, leg] = np.where(up, t, self.liftoff[:, leg])

    def metrics(self) -> dict[str, np.ndarray]:
        """`GAIT_METRICS`, (W,) each: s for the durations (0 before the first of each)."""
        touches = np.maximum(self.touches, 1)
        return {
            "steps": self.steps.astype(float),
            "gait_cycle_s": self.cycle.mean.copy(),
            "stance_s": self.stance.mean.copy(),
            "swing_s": self.swing.mean.copy(),
            "double_support_s": self.double.mean.copy(),
            "alternating_fraction": np.where(self.touches > 0, self.alternating / touches, 0.0),
        }


class BipedWalkTask(Task):
    """The held start, the release, the valves, the force plate, the gait clock and the reward of
    every world (see `BipedWalkEnv`)."""

    pam_tendons = tuple(f"pam_{name}_{leg}" for leg in LEGS for name in PAM_NAMES)
    # chamber and valve integration, the solenoid ramping over 5 steps: the hip PAMs' 60 Hz PID
    # loops (at the edge of their ripple) follow the finest step, the physics' 0.5 ms, within 0.8 %
    # of supply at 1 ms (3.7 % at 2.5 ms; tests/test_biped_walk.py)
    pneumatic_dt = 0.001
    camera_name = "side"
    metric_names = METRICS

    def __init__(
        self, hold_s: float = 1.0, air_cost: float = 1.0, start_noise: float = 0.01, params: BipedParams = PARAMS
    ):
        if not isinstance(params, BipedParams):
            raise ValueError(f"params must be a pam_envs.robots.biped.BipedParams, got {type(params).__name__}")
        self.params = params
        self.hold_s = float(in_range("hold_s", hold_s, 0.0, 5.0))
        self.air_cost = float(in_range("air_cost", air_cost, 0.0, 100.0))
        self.start_noise = float(in_range("start_noise", start_noise, 0.0, 0.1))
        self.control_dt = 1.0 / float(in_range("params.sensing_hz", params.sensing_hz, 0.0, 1e4, low_open=True))
        self.tendon_offset = np.tile(biped.tendon_offsets(params), 2)  # m, ropes between PAMs and links
        self.start_pose = biped.start_pose(params)  # (2, 3) rad
        p = params
        self.noise_std = np.concatenate(
            [
                np.full(6, p.encoder_noise),
                np.full(6, p.joint_rate_noise),
                np.full(N_PAM, p.pressure_noise),
                np.zeros(2),
                [p.pitch_noise, p.pitch_rate_noise, p.velocity_noise, p.velocity_noise],
            ]
        )
        self.layout = observation_layout()
        self.action_space = spaces.Box(-1.0, 1.0, (2 * N_PAM,), np.float32)

    # --- the model --------------------------------------------------------------------------------
    def build_spec(self) -> mujoco.MjSpec:
        return biped.build_spec(self.params)

    def make_bank(self, worlds: int) -> MuscleBank:
        p, variation = self.params, self.variation
        supply = variation.supply(p.supply_pressure)
        volume = biped.volume_law(p, legs=2)
        chamber = volume.volume(volume.rest_length) + p.dead_volume  # m^3 at rest
        proportional = ProportionalValve(
            N_PAM,
            supply_pressure=supply,
            rate_hz=p.valve_hz,
            area=np.tile(p.prop_area, 2),
            kp=p.prop_kp_per_volume * chamber,
            ki=p.prop_ki_per_volume * chamber,
            worlds=worlds,
        )
        solenoid = SwitchingValve.three_port(
            N_PAM,
            supply_pressure=supply,
            area=p.solenoid_area,
            switching_time=p.solenoid_switching,
            worlds=worlds,
        )
        return MuscleBank(
            force_law=biped.force_law(p, legs=2),
            volume=volume,
            valves=[proportional, solenoid],
            supply_pressure=supply,
            dead_volume=p.dead_volume,
            damping=p.damping,
            drift=variation.drift_model(N_PAM, worlds),
            worlds=worlds,
        )

    def bind(self, physics) -> None:
        m, w = physics.model, physics.worlds
        self._qadr = np.array([m.joint(f"{j}_{leg}").qposadr[0] for leg in LEGS for j in JOINTS])
        self._dadr = np.array([m.joint(f"{j}_{leg}").dofadr[0] for leg in LEGS for j in JOINTS])
        self._x, self._z, self._pitch = (int(m.joint(name).qposadr[0]) for name in ("rootx", "rootz", "rooty"))
        self._vx, self._vz, self._vpitch = (int(m.joint(name).dofadr[0]) for name in ("rootx", "rootz", "rooty"))
        self._switch_adr = np.array([m.sensor(f"switch_{leg}").adr[0] for leg in LEGS])
        self._grf_adr = np.array([[m.sensor(f"grf_{pad}_{leg}").adr[0] for pad in PADS] for leg in LEGS])
        self._torso = m.body("torso").id
        self._toe_sites = np.array([m.site(f"toe_{leg}").id for leg in LEGS])
        self._back_pads = np.array([m.geom(f"{pad}_right").id for pad in PADS])
        self._hold = np.array([m.equality(name).id for name in ("hold_x", "hold_z", "hold_pitch")])
        self._hold_adr = m.jnt_qposadr[m.eq_obj1id[self._hold]]
        self._per_control = whole_ratio("control_dt", self.control_dt, self.pneumatic_dt)
        self._sensordata, self._subtree_com = physics.bind("sensordata"), physics.bind("subtree_com")
        self._site_xpos, self._xpos = physics.bind("site_xpos"), physics.bind("xpos")
        self._eq_active, self._eq_data = physics.bind("eq_active"), physics.expand("eq_data")
        self._scratch = mujoco.MjData(m)  # the start pose's kinematics, at reset
        self._switch, self._raw_switch = np.zeros((w, 2), bool), np.zeros((w, 2), bool)
        self._pending = np.zeros((w, 2), np.int64)
        self._steps = np.zeros(w, np.int64)
        self._substeps = 0
        self._released, self._fell, self._fell_now = np.zeros(w, bool), np.zeros(w, bool), np.zeros(w, bool)
        self._x0, self._air0, self._air_last = np.zeros(w), np.zeros(w), np.zeros(w)
        self._angles = RunningStats(w, ("mean", "var", "max"))
        self._gait = GaitClock(w)
        self._info: dict[str, np.ndarray] = {}

    # --- episodes ---------------------------------------------------------------------------------
    def _pressed_height(self, model: mujoco.MjModel, qpos: np.ndarray) -> float:
        """rootz (m) that presses the back (right) foot `hold_press` into the ground at pose `qpos`."""
        data = self._scratch
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        lowest = data.geom_xpos[self._back_pads, 2].min() - self.params.contact_radius
        return float(qpos[self._z] - lowest - self.params.hold_press)

    def initialize_episode(self, physics, ids, rngs):
        noise, p = self.start_noise, self.params
        pressure = np.empty((len(ids), N_PAM))
        for j, (world, rng) in enumerate(zip(ids, rngs)):
            pose = [self.start_pose[k] + rng.uniform(-noise, noise, 3) for k in range(2)]
            physics.qpos[world, self._qadr] = np.concatenate(pose)
            physics.qpos[world, self._z] = self._pressed_height(physics.model, physics.qpos[world])
            pressure[j] = np.clip(TABLE1 * (1 + rng.uniform(-noise, noise, N_PAM)), 0.0, p.supply_pressure)
        # the experimenter's hands (Li2025 §5.1): x, height and pitch held where they are, the back
        # (right) foot pressed on the ground by `hold_press`, the front one in the air
        held = physics.qpos[np.ix_(ids, self._hold_adr)] - physics.model.qpos0[self._hold_adr]
        self._eq_data[ids[:, None], self._hold, 0] = held
        self._eq_active[np.ix_(ids, self._hold)] = float(self.hold_s > 0)
        self._switch[ids], self._raw_switch[ids], self._pending[ids] = (False, True), (False, True), 0
        self._steps[ids] = 0
        self._released[ids], self._fell[ids], self._fell_now[ids] = self.hold_s == 0, False, False
        self._x0[ids] = physics.qpos[ids, self._x]
        self._air0[ids], self._air_last[ids] = 0.0, 0.0
        self._angles.reset(ids)
        self._gait.reset(ids)
        return pressure

    def after_start(self, physics, ids, rngs):
        self._read_switches(ids)  # the switches' first sample, at the start pose

    # --- the step ---------------------------------------------------------------------------------
    def _read_switches(self, rows) -> None:
        """Sample the touch switches of worlds `rows`: hysteresis between `switch_off` and
        `switch_on` newtons, and a change counts once it has lasted `switch_debounce` samples
        (a switch's debouncing)."""
        p = self.params
        touch = self._sensordata[rows][:, self._switch_adr]
        raw = np.where(touch > p.switch_on, True, np.where(touch < p.switch_off, False, self._raw_switch[rows]))
        pending = np.where(raw != self._switch[rows], self._pending[rows] + 1, 0)
        flip = pending >= p.switch_debounce
        self._switch[rows] = np.where(flip, raw, self._switch[rows])
        self._pending[rows] = np.where(flip, 0, pending)
        self._raw_switch[rows] = raw

    def apply_action(self, physics, action):
        target = (action[:, :N_PAM] + 1.0) / 2.0 * self.params.supply_pressure
        mode = np.digitize(action[:, N_PAM:], MODE_EDGES)
        physics.bank.valves[0].set_command(target, shut=mode != PID)  # outside PID mode: shut
        physics.bank.valves[1].set_command(SOLENOID_LINE[mode])
        release = ~self._released & (self._steps * self.control_dt + 1e-9 >= self.hold_s)
        if np.count_nonzero(release):
            self._eq_active[np.ix_(release, self._hold)] = 0.0
            self._x0 = np.where(release, physics.qpos[:, self._x], self._x0)
            self._air0 = np.where(release, physics.bank.air_used, self._air0)
            self._released |= release
        self._steps += 1
        self._substeps = 0

    def after_pneumatic_step(self, physics):
        self._substeps += 1
        if self._substeps == self._per_control:  # the control step's sample
            self._read_switches(slice(None))

    def sense(self, physics):
        qpos, qvel = physics.qpos, physics.qvel
        return np.concatenate(
            [
                qpos[:, self._qadr],
                qvel[:, self._dadr],
                physics.bank.pressure,
                self._switch.astype(float),
                qpos[:, [self._pitch]],
                qvel[:, [self._vpitch, self._vx, self._vz]],
            ],
            axis=1,
        )

    def reward_terms(self, physics):
        p = self.params
        grf, cop = foot_forces(self._sensordata, self._grf_adr)
        com_vector = self._subtree_com[:, self._torso][:, None, [0, 2]] - cop  # contact point to COM
        switches, released = self._switch.copy(), self._released.copy()
        counted = biped.angle_counted(switches, grf)
        angles = np.where(counted, biped.grf_com_angle(com_vector, grf), 0.0)
        for leg in np.flatnonzero((counted & released[:, None]).any(axis=0)):
            self._angles.add(angles[:, leg], where=counted[:, leg] & released)
        self._gait.update(
            self._steps * self.control_dt - self.hold_s,
            switches,
            self._site_xpos[:, self._toe_sites, 0],
            where=released,
        )
        self._fell_now = (self._xpos[:, self._torso, 2] < p.fall_height) | (
            np.abs(physics.qpos[:, self._pitch]) > p.fall_pitch
        )
        self._fell |= self._fell_now
        air_used = physics.bank.air_used
        air = (air_used - self._air_last) * 1e3  # g drawn in this step
        self._air_last = air_used
        self._info = {
            "grf": grf,
            "com_vector": com_vector,
            "grf_com_angle_deg": angles,
            "stance": switches,
            "released": released,
        }
        return {
            "forward_velocity": np.where(released, physics.qvel[:, self._vx], 0.0),
            "alive": np.where(released, 0.1, 0.0),
            "air": np.where(released, -self.air_cost * air, 0.0),
        }

    def termination(self, physics):
        return self._fell_now.copy()

    def step_info(self, physics):
        return dict(self._info)

    def metrics(self, physics):
        elapsed = np.maximum(self._steps * self.control_dt - self.hold_s, 0.0)
        distance = np.where(self._released, physics.qpos[:, self._x] - self._x0, 0.0)
        angles = self._angles
        return {
            **self._gait.metrics(),
            "distance_m": distance,
            "speed_mps": np.where(elapsed > 0, distance / np.where(elapsed > 0, elapsed, 1.0), 0.0),
            "grf_com_angle_mean_deg": angles.mean.copy(),
            "grf_com_angle_var_deg2": angles.var,
            "grf_com_angle_max_deg": angles.max_or(),
            "air_used_g": 1e3 * (physics.bank.air_used - self._air0),
            "fell": self._fell.astype(float),
        }


class BipedWalkEnv(PamEnv):
    """
    ## Description
    The planar 12 kg, 0.97 m musculoskeletal biped of Li2025 (§3): a compact 10 kg body at the
    hip on two light zigzag legs (eq. 1), each with a hip, knee and ankle and six monoarticular
    PAMs (#1 hip back swing, #2 hip front swing, #3 knee flexion, #4 knee extension, #5 ankle
    extension, #6 ankle flexion; moment arms of eq. 9). Each PAM is inflated from a 0.6 MPa
    supply by a proportional valve with a PID pressure loop at 60 Hz and a 3-port solenoid valve
    (supply / exhaust / closed), both on its chamber (§3.2). Sensing at 200 Hz; touch switches in
    the feet; the ground reaction force of each foot is measured as a force plate would (the sum
    of its pads' contact forces, from MuJoCo contact sensors). Task: walk forward. The episode
    starts as the paper's trials (§5.1): held upright for `hold_s` with the left leg forward in
    the air and the right leg back, its foot pressed on the ground (the hands hold x, height and
    pitch; the valves work, the PAMs settle), then released.

    ## Action Space
    `Box(-1, 1, (24,))`. Entries 0-11: target gauge pressure of each PAM's proportional valve,
    (a + 1) / 2 * 0.6 MPa. Entries 12-23: the valve mode of each PAM: a < -0.5 solenoid exhaust,
    -0.5 <= a < 0 closed (both valves hold the chamber), 0 <= a <= 0.5 proportional-valve PID to
    the target, a > 0.5 solenoid supply. PAM order: left #1-#6, right #1-#6.

    ## Observation Space
    `Box(30,)`, SI units, named (`env.layout`, `observation_layout()`): `joint_angle` (6, rad:
    offsets q, hip > 0 extension, knee > 0 flexion, ankle > 0 plantarflexion; left hip, knee,
    ankle, right hip, knee, ankle), `joint_velocity` (6, rad/s), `pressure` (12 gauge pressures,
    Pa), `foot_switch` (2, 0/1), and the IMU's `pitch` (rad, > 0 nose down), `pitch_rate` (rad/s),
    `forward_velocity` and `vertical_velocity` (m/s).

    ## Rewards
    Forward body velocity (m/s) + 0.1 while up - `air_cost` * air drawn from the supply in the
    step (g); 0.1 and `air_cost` = 1 / g make an effort term of the size of the progress term.
    Zero while held. Terms in `info["reward_terms"]`: `forward_velocity`, `alive`, `air`.

    ## Starting State
    The start pose (`biped.start_pose(params)`: hips at their limits, knees and ankles where
    Table 1's pressures balance) with the right foot pressed `hold_press` into the ground, the
    body's x, height and pitch held for `hold_s`, Table 1 pressures; joint offsets and pressures
    perturbed uniformly by `start_noise` (rad, and that fraction of the pressure) from the seed.

    ## Episode End
    Terminates on a fall: body below 0.55 m or pitched over 45°. `max_episode_steps` = 2200
    (1 s held + 10 s) from registration.

    ## Arguments
    `hold_s` (s held before release, default 1.0, Li2025 §5.2.1), `air_cost` (1/g),
    `start_noise` (default 0.01), `params` (a `pam_envs.robots.biped.BipedParams`, default
    `biped.PARAMS`: the model is built from it), and the base's `sensor_noise`, `latency`,
    `randomize`, `supply_scale` (both valves' supply), `drift`, `render_mode`; its muscles have no
    hysteresis (`hysteresis_scale` 1 only).

    ## Paper metrics
    In `info["metrics"]` each step (Li2025 §6): `steps` (alternating touchdowns with forward
    progress), `distance_m`, `speed_mps` (paper 0.26), `gait_cycle_s` (1.574), `stance_s`
    (0.853), `swing_s` (0.721), `double_support_s` (about 0.080), `grf_com_angle_mean_deg`,
    `grf_com_angle_var_deg2`, `grf_com_angle_max_deg` (eq. 15 over the stance samples; smaller
    with the SLIP controller than without, Fig. 12), `air_used_g`, `fell` (0/1), and
    `alternating_fraction` (not in the paper: the share of touchdowns by the other leg than the
    previous one and not within 40 ms of the other leg's; 1 for a walk, 0 for a hop). `info` also
    has each step `grf` (N, per leg, x and z), `com_vector` (m, per leg, contact point to COM),
    `grf_com_angle_deg` (per leg, 0 unless counted: `stance`, the leg's switch, on and a vertical
    GRF above 1 N) and `released`.

    ## Version History
    v1: the batched core (`mujoco.batch`; `gym.make` is a batch of one world, `gym.make_vec`
    with `vectorization_mode="vector_entry_point"` a batch of N): each world draws its sensor
    noise and drift from child generators of its seed in blocks, so a seed gives another
    trajectory than under v0 (the same statistics); named observation fields; reward terms in
    `info["reward_terms"]`; `latency` must be a whole number of control steps; robot numbers
    passed as `params=`, the geometry they share with the MJCF built from them. The force plate
    reads MuJoCo contact sensors (equal to v0's contact loop within 1e-12).
    v0: first release.
    """

    task_class = BipedWalkTask
    paper_metrics = PAPER_METRICS


class BipedWalkVectorEnv(PamVectorEnv):
    """`PAM/BipedWalk-v1` as N worlds stepped together (`gym.make_vec(..., vectorization_mode=
    "vector_entry_point")`); see `BipedWalkEnv`."""

    task_class = BipedWalkTask
