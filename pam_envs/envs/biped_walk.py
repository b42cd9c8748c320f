"""PAM/BipedWalk-v0: the SLIP-based musculoskeletal PAM biped of 000_a7f91e9dbb803bb7.txt walking."""

import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle

import mujoco

from pam_envs.envs.base import PamMujocoEnv
from pam_envs.envs.metrics import RunningStats
from pam_envs.pneumatics.bank import MuscleBank
from pam_envs.pneumatics.checks import in_range
from pam_envs.pneumatics.valves import ProportionalValve, SwitchingValve
from pam_envs.robots import biped
from pam_envs.robots.biped import JOINTS, LEGS, PAM_NAMES, PARAMS, Q_RANGE

N_PAM = 12  # six per leg, left then right, each in PAM_NAMES order
# Valve mode per PAM, from the action's second half (see the docstring)
EXHAUST, CLOSED, PID, SUPPLY = 0, 1, 2, 3
MODE_EDGES = (-0.5, 0.0, 0.5)
# Table 1 of 000: initial gauge pressures (Pa), left leg forward, right leg back
TABLE1 = np.array([0.10, 0.50, 0.20, 0.20, 0.15, 0.30, 0.50, 0.10, 0.20, 0.15, 0.30, 0.30]) * 1e6
# The start pose (000 §5.1: left leg forward in the air, right leg back on the ground, body
# upright): hips at their limits, knees and ankles where Table 1's pressures balance (§4.3)
START_POSE = {"left": biped.equilibrium(TABLE1[:6], Q_RANGE[0, 0]),
              "right": biped.equilibrium(TABLE1[6:], Q_RANGE[0, 1])}


class BipedWalkEnv(PamMujocoEnv, EzPickle):
    """
    ## Description
    The planar 12 kg, 0.97 m musculoskeletal biped of `000_a7f91e9dbb803bb7.txt` (§3): a compact
    10 kg body at the hip on two light zigzag legs (eq. 1), each with a hip, knee and ankle and
    six monoarticular PAMs (#1 hip back swing, #2 hip front swing, #3 knee flexion, #4 knee
    extension, #5 ankle extension, #6 ankle flexion; moment arms of eq. 9). Each PAM is inflated
    from a 0.6 MPa supply by a proportional valve with a PID pressure loop at 60 Hz and a 3-port
    solenoid valve (supply / exhaust / closed), both on its chamber (§3.2). Sensing at 200 Hz;
    touch switches in the feet; the ground reaction force of each foot is measured as a force
    plate would (sum of its contact forces). Task: walk forward. The episode starts as the
    paper's trials (§5.1): held upright for `hold_s` with the left leg forward in the air and the
    right leg back, its foot pressed on the ground (the hands hold x, height and pitch; the
    valves work, the PAMs settle), then released.

    ## Action Space
    `Box(-1, 1, (24,))`. Entries 0-11: target gauge pressure of each PAM's proportional valve,
    (a + 1) / 2 * 0.6 MPa. Entries 12-23: the valve mode of each PAM: a < -0.5 solenoid exhaust,
    -0.5 <= a < 0 closed (both valves hold the chamber), 0 <= a <= 0.5 proportional-valve PID to
    the target, a > 0.5 solenoid supply. PAM order: left #1-#6, right #1-#6.

    ## Observation Space
    `Box(30,)`, SI units: joint offsets q (rad: hip > 0 extension, knee > 0 flexion, ankle > 0
    plantarflexion; left hip, knee, ankle, right hip, knee, ankle), their velocities (rad/s), the
    12 gauge pressures (Pa), the two foot switches (0/1), and the IMU's body pitch (rad, > 0
    nose down), pitch rate (rad/s), forward and vertical body velocity (m/s).

    ## Rewards
    Forward body velocity (m/s) + 0.1 while up - `air_cost` * air drawn from the supply in the
    step (g); 0.1 and `air_cost` = 1 / g make an effort term of the size of the progress term.

    ## Starting State
    `START_POSE` with the right foot pressed `hold_press` into the ground, the body's x, height and
    pitch held for `hold_s`, Table 1 pressures; joint offsets and pressures perturbed uniformly by
    `start_noise` (rad, and that fraction of the pressure) from the seed.

    ## Episode End
    Terminates on a fall: body below 0.55 m or pitched over 45°. `max_episode_steps` = 2200
    (1 s held + 10 s) from registration.

    ## Arguments
    `hold_s` (s held before release, default 1.0, 000 §5.2.1), `air_cost` (1/g),
    `start_noise` (default 0.01), and the base's `sensor_noise`, `latency`, `randomize`,
    `render_mode`.

    ## Paper metrics
    In `info["metrics"]` each step (000 §6): `steps` (alternating touchdowns with forward progress),
    `distance_m`, `speed_mps` (paper 0.26), `gait_cycle_s` (1.574), `stance_s` (0.853),
    `swing_s` (0.721), `double_support_s` (about 0.080), `grf_com_angle_mean_deg`,
    `grf_com_angle_var_deg2`, `grf_com_angle_max_deg` (eq. 15 over the stance samples; smaller
    with the SLIP controller than without, Fig. 12), `air_used_g`, `fell` (0/1), and
    `alternating_fraction` (not in the paper: the share of touchdowns by the other leg than the
    previous one and not within 40 ms of the other leg's; 1 for a walk, 0 for a hop). `info` also has
    each step `grf` (N, per leg, x and z), `com_vector` (m, per leg, contact point to COM) and
    `grf_com_angle_deg` (per leg, 0 unless `stance`, the leg's switch, is on).

    ## Version History
    v0: first release (revised before any release: the hands' hold, one valve size for all PAMs,
    re-derived assumed hardware numbers, long soft hip PAMs and a centred hip range;
    docs/notes/issue_8.md).
    """

    model_xml = "biped_walk.xml"
    # 000 §6 with the SLIP controller: speed, gait cycle, stance, swing, double support
    paper_metrics = {"speed_mps": 0.26, "gait_cycle_s": 1.574, "stance_s": 0.853, "swing_s": 0.721,
                     "double_support_s": 0.080, "fell": 0.0}
    pam_tendons = tuple(f"pam_{name}_{leg}" for leg in LEGS for name in PAM_NAMES)
    control_dt = 1.0 / PARAMS.sensing_hz  # 000 §3.2: 200 Hz
    # chamber and valve integration, the solenoid ramping over 5 steps: 1 ms since session 12,
    # whose hip PAMs' 60 Hz PID loops (at the edge of their ripple) differed from the finest step,
    # the physics' 0.5 ms, by 3.7 % of supply at 2.5 ms and 0.8 % at 1 ms (tests/test_biped_walk.py)
    pneumatic_dt = 0.001
    camera_name = "side"
    tendon_offset = np.tile(biped.tendon_offsets(PARAMS), 2)  # m, ropes between PAMs and links

    def __init__(self, hold_s: float = 1.0, air_cost: float = 1.0, start_noise: float = 0.01, **kwargs):
        EzPickle.__init__(self, hold_s=hold_s, air_cost=air_cost, start_noise=start_noise, **kwargs)
        self.hold_s = float(in_range("hold_s", hold_s, 0.0, 5.0))
        self.air_cost = float(in_range("air_cost", air_cost, 0.0, 100.0))
        self.start_noise = float(in_range("start_noise", start_noise, 0.0, 0.1))
        p = PARAMS
        self.noise_std = np.concatenate([np.full(6, p.encoder_noise), np.full(6, p.joint_rate_noise),
                                         np.full(12, p.pressure_noise), np.zeros(2),
                                         [p.pitch_noise, p.pitch_rate_noise, p.velocity_noise, p.velocity_noise]])
        super().__init__(**kwargs)
        self.action_space = spaces.Box(-1.0, 1.0, (2 * N_PAM,), np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, (30,), np.float64)
        m = self.model
        self._qadr = np.array([m.joint(f"{j}_{leg}").qposadr[0] for leg in LEGS for j in JOINTS])
        self._dadr = np.array([m.joint(f"{j}_{leg}").dofadr[0] for leg in LEGS for j in JOINTS])
        self._switch_adr = np.array([m.sensor(f"switch_{leg}").adr[0] for leg in LEGS])
        self._torso = m.body("torso").id
        self._foot_bodies = np.array([m.body(f"foot_{leg}").id for leg in LEGS])
        self._toe_sites = np.array([m.site(f"toe_{leg}").id for leg in LEGS])
        self._floor = m.geom("floor").id
        self._hold = np.array([m.equality(name).id for name in ("hold_x", "hold_z", "hold_pitch")])

    def make_bank(self):
        p = PARAMS
        volume = biped.volume_law(p, legs=2)
        chamber = volume.volume(volume.rest_length) + p.dead_volume  # m^3 at rest
        proportional = ProportionalValve(N_PAM, supply_pressure=p.supply_pressure, rate_hz=p.valve_hz, area=np.tile(p.prop_area, 2),
                                         kp=p.prop_kp_per_volume * chamber, ki=p.prop_ki_per_volume * chamber)
        solenoid = SwitchingValve.three_port(N_PAM, supply_pressure=p.supply_pressure, area=p.solenoid_area,
                                             switching_time=p.solenoid_switching)
        return MuscleBank(
            force_law=biped.force_law(p, legs=2),
            volume=volume,
            valves=[proportional, solenoid],
            supply_pressure=p.supply_pressure,
            dead_volume=p.dead_volume,
            damping=p.damping,
        )

    # --- measurements -----------------------------------------------------------------------
    def foot_switches(self) -> np.ndarray:
        """Touch switches (0/1): hysteresis between `switch_off` and `switch_on` newtons, and a
        change counts once it has lasted `switch_debounce` samples (a switch's debouncing)."""
        touch = self.data.sensordata[self._switch_adr]
        raw = np.where(touch > PARAMS.switch_on, True,
                       np.where(touch < PARAMS.switch_off, False, self._raw_switch))
        self._raw_switch = raw
        self._pending = np.where(raw != self._switch, self._pending + 1, 0)
        flip = self._pending >= PARAMS.switch_debounce
        self._switch = np.where(flip, raw, self._switch)
        self._pending[flip] = 0
        return self._switch.astype(float)

    def ground_reaction(self):
        """Per leg: GRF on the foot (N, world x and z) and its centre of pressure (m, x and z)."""
        grf, cop = np.zeros((2, 2)), np.zeros((2, 2))
        weight = np.zeros(2)
        local = np.zeros(6)
        for i in range(self.data.ncon):
            contact = self.data.contact[i]
            if self._floor not in (contact.geom1, contact.geom2):
                continue
            robot_geom = contact.geom2 if contact.geom1 == self._floor else contact.geom1
            body = self.model.geom_bodyid[robot_geom]
            if body not in self._foot_bodies:
                continue
            leg = int(np.nonzero(self._foot_bodies == body)[0][0])
            mujoco.mj_contactForce(self.model, self.data, i, local)
            force = contact.frame.reshape(3, 3).T @ local[:3]  # on geom2, world frame
            force = force if contact.geom2 == robot_geom else -force
            grf[leg] += force[[0, 2]]
            cop[leg] += max(force[2], 0.0) * contact.pos[[0, 2]]
            weight[leg] += max(force[2], 0.0)
        on = weight > 0
        cop[on] /= weight[on, None]
        return grf, cop

    def _sense(self):
        d = self.data
        pitch = float(d.qpos[2])
        return np.concatenate([d.qpos[self._qadr], d.qvel[self._dadr], self.bank.pressure,
                               self.foot_switches(), [pitch, d.qvel[2], d.qvel[0], d.qvel[1]]])

    def _observation(self, measured):
        return measured

    # --- task -------------------------------------------------------------------------------
    def _reset_task(self, rng):
        d = self.data
        noise = self.start_noise
        for k, leg in enumerate(LEGS):
            d.qpos[self._qadr[3 * k:3 * k + 3]] = START_POSE[leg] + rng.uniform(-noise, noise, 3)
        mujoco.mj_kinematics(self.model, d)
        pads = [self.model.geom(f"{part}_right").id for part in ("toe", "heel")]
        lowest = min(d.geom_xpos[g][2] for g in pads) - PARAMS.contact_radius
        d.qpos[1] = -lowest - PARAMS.hold_press  # rootz: the right (back) foot pressed on the ground
        mujoco.mj_kinematics(self.model, d)
        # the experimenter's hands (000 §5.1): x, height and pitch held, the back (right) foot
        # pressed on the ground by `hold_press`, the front one in the air
        self.pin_joints(self._hold, self.hold_s > 0)
        self._switch = np.array([False, True])  # the start pose: right foot on the ground
        self._raw_switch, self._pending = self._switch.copy(), np.zeros(2, dtype=int)
        self._x0 = float(d.qpos[0])
        self._stats = RunningStats()
        self._air0 = self._air_last = 0.0
        self._fell = False
        self._released = self.hold_s == 0
        self._gait = _GaitClock()
        return np.clip(TABLE1 * (1 + rng.uniform(-noise, noise, N_PAM)), 0.0, PARAMS.supply_pressure)

    def _apply_action(self, action):
        target = (action[:N_PAM] + 1.0) / 2.0 * PARAMS.supply_pressure
        mode = np.digitize(action[N_PAM:], MODE_EDGES)
        self.bank.valves[0].set_command(target, shut=mode != PID)  # outside PID mode: shut
        self.bank.valves[1].set_command(np.select([mode == EXHAUST, mode == SUPPLY], [0, 1], -1))
        if not self._released and self.time + 1e-9 >= self.hold_s:
            self.pin_joints(self._hold, False)
            self._released = True
            self._x0 = float(self.data.qpos[0])
            self._air0 = self.bank.air_used

    def _reward_and_done(self):
        d = self.data
        grf, cop = self.ground_reaction()
        com = d.subtree_com[self._torso][[0, 2]]
        com_vec = com - cop
        switches = self._switch
        angles = np.zeros(2)
        for leg in np.flatnonzero(biped.angle_counted(switches, grf)):
            angles[leg] = biped.grf_com_angle(com_vec[leg], grf[leg])
            if self._released:
                self._stats.add(angles[leg])
        toe_x = d.site_xpos[self._toe_sites, 0]
        if self._released:
            self._gait.update(self.time - self.hold_s, switches, toe_x)
        fell = bool(d.xpos[self._torso, 2] < PARAMS.fall_height or abs(d.qpos[2]) > PARAMS.fall_pitch)
        self._fell = self._fell or fell
        air = (self.bank.air_used - self._air_last) * 1e3
        self._air_last = self.bank.air_used
        reward = float(d.qvel[0]) + 0.1 - self.air_cost * air if self._released else 0.0
        info = {"grf": grf, "com_vector": com_vec, "grf_com_angle_deg": angles,
                "stance": switches.copy(), "released": self._released}
        return reward, fell, info

    def _metrics(self):
        elapsed = max(self.time - self.hold_s, 0.0)
        distance = float(self.data.qpos[0]) - self._x0 if self._released else 0.0
        stats = self._stats
        return {**self._gait.metrics(),
                "distance_m": distance, "speed_mps": distance / elapsed if elapsed > 0 else 0.0,
                "grf_com_angle_mean_deg": stats.mean, "grf_com_angle_var_deg2": stats.var,
                "grf_com_angle_max_deg": stats.max_or(),
                "air_used_g": 1e3 * (self.bank.air_used - self._air0), "fell": float(self._fell)}


class _GaitClock:
    """Touchdown / liftoff events of the two foot switches -> the paper's gait durations (000 §6.1),
    and `alternating_fraction`: the share of touchdowns that alternate, i.e. are made by the other
    leg than the previous touchdown and are not within `in_phase_s` of the other leg's touchdown
    (both of an in-phase pair count as not alternating: legs landing together hop, not walk)."""

    in_phase_s = 0.04  # s, assumed: touchdowns closer than this are in phase (8 samples at 200 Hz)

    def __init__(self):
        self.steps, self.last_leg = 0, 1  # the right leg starts on the ground
        self.last_touch, self.last_touch_t = 1, -np.inf  # the previous touchdown: the start's right foot
        self.alternates = []  # per touchdown: does it alternate
        self.previous = np.array([False, True])
        self.touchdown = [None, None]
        self.liftoff = [None, None]
        self.double_start = None
        self.stance, self.swing, self.cycle, self.double = (RunningStats() for _ in range(4))

    def update(self, t, switches, toe_x):
        for leg in range(2):
            on, was = bool(switches[leg]), bool(self.previous[leg])
            if on and not was:  # touchdown
                if self.liftoff[leg] is not None:
                    self.swing.add(t - self.liftoff[leg])
                if self.touchdown[leg] is not None:
                    self.cycle.add(t - self.touchdown[leg])
                if leg != self.last_leg and toe_x[leg] > toe_x[1 - leg]:
                    self.steps += 1
                    self.last_leg = leg
                in_phase = leg != self.last_touch and t - self.last_touch_t < self.in_phase_s
                if in_phase and self.alternates:
                    self.alternates[-1] = False
                self.alternates.append(leg != self.last_touch and not in_phase)
                self.last_touch, self.last_touch_t = leg, t
                self.touchdown[leg] = t
            elif was and not on:  # liftoff
                if self.touchdown[leg] is not None:
                    self.stance.add(t - self.touchdown[leg])
                self.liftoff[leg] = t
        both, both_before = bool(switches.all()), bool(self.previous.all())
        if both and not both_before:
            self.double_start = t
        elif both_before and not both and self.double_start is not None:
            self.double.add(t - self.double_start)
        self.previous = np.asarray(switches, dtype=bool).copy()

    def metrics(self):
        return {"steps": float(self.steps), "gait_cycle_s": self.cycle.mean, "stance_s": self.stance.mean,
                "swing_s": self.swing.mean, "double_support_s": self.double.mean,
                "alternating_fraction": float(np.mean(self.alternates)) if self.alternates else 0.0}
