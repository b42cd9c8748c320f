"""PAM/QuadrupedLeg-v1: the cheetah-inspired PAM leg of Lei2017 on a slider, over arrays of worlds."""

from dataclasses import replace

import mujoco
import numpy as np
from gymnasium import spaces

from pam_envs.assets import path as asset_path
from pam_envs.envs.base import PamEnv, PamVectorEnv
from pam_envs.envs.layout import Field, ObservationLayout
from pam_envs.envs.metrics import RunningStats
from pam_envs.envs.physics import Physics, whole_ratio
from pam_envs.envs.task import Task
from pam_envs.pneumatics.bank import MuscleBank
from pam_envs.pneumatics.checks import in_range, positive
from pam_envs.pneumatics.valves import PressureRegulator
from pam_envs.robots.quadruped_leg import (
    FIG7_ELLIPSES,
    LEG,
    QuadrupedLeg,
    foot_stiffness,
    jacobian,
    joint_stiffness,
    joint_stiffness_diagonal,
    toe_position,
)

MODEL_XML = "quadruped_leg.xml"  # the skeleton; `build_leg_spec` writes the leg's numbers into it
TASKS = ("land", "hop", "stiffness")
STOP_MARGIN = np.radians(0.5)  # rad: hip, knee, ankle this close to a flexion stop bottomed out
REST_SPEED = 0.05  # m/s and rad/s: below this in stance the leg is at rest (the planner's PID keeps a 0.5 mrad jitter)
REST_TIME = 0.5  # s at rest that ends a landing
BOTTOM_OUT_COST = 100.0  # land reward lost on first reaching a flexion stop: > any baseline landing's whole cost
STIFFNESS_SCALE = 10.0  # N m/rad, normalizes the stiffness reward
SEGMENTS = 64  # random ellipses drawn per episode (cycled if an episode outlasts them)
FLIGHT_CLEARANCE = 0.002  # m: the foot this high without contact is in flight
PNEUMATIC_DT = 0.002  # s: 500 Hz chambers, force refresh and ground-force sampling (1 kHz: the same peaks within 1.3 %)
GRF_WINDOW = round(0.02 / PNEUMATIC_DT)  # samples of the 20 ms moving mean that gives the peak ground force
MAX_BODY_MASS = 2.4  # kg on the slider: up to twice the whole forebody (Lei2017 Table 1: m1 = 1.2 kg)
HOLD_TIME_CONSTANTS = 5.0  # regulator time constants a drop is held; assumed: a step settles within e^-5 = 0.7 %
IMPACT_TIME = 0.03  # s after the first touchdown: the foot's impact (before the ankle spring loads)
INITIAL_PRESSURE = (0.25e6, 0.35e6)  # Pa gauge, range of every muscle's pressure at a reset
STAND_POSTURE = np.radians([25.0, 50.0])  # rad (θ2, θ3) of the hop and stiffness tasks' start
PULLEY_OFFSET = 0.03  # m, lateral placement of the pulleys (visual)
HIP_PAM_TOP, KNEE_PAM_TOP = 0.03, 0.06  # m below their pulley's body frame where the PAMs' visuals start
FOOT_INERTIA = 1e-6  # kg m^2, each principal moment of the foot; assumed: negligible beside the links'
LINK_AXIAL_INERTIA = (5e-5, 2e-5)  # kg m^2, thigh and shank about their own axis (acts on no hinge)
FOREBODY_INERTIA = (1e-3, 2.5e-4, 1.25e-3)  # kg m^2, principal moments of the forebody (on a slide: none acts)

_SENSED = (  # the fields every task observes, in `sense()` order
    Field("joint_angle", "rad", "θ2 (forward-swing hip) and θ3 (knee flexion), Lei2017 eq. 1; potentiometers", 2),
    Field("joint_velocity", "rad/s", "rates of θ2 and θ3", 2),
    Field("pressure", "Pa", "gauge pressures of PAM2, PAM3, PAM4, PAM5 (pressure sensors)", 4),
    Field("foot_force", "N", "normal force of the floor on the foot ball (touch sensor)"),
    Field("height", "m", "forebody (slider) height above the floor"),
    Field("vertical_velocity", "m/s", "forebody vertical velocity, up positive"),
)
_TASK_FIELDS = {
    "land": (),
    "hop": (Field("target_height", "m", "target apex of the foot ball's bottom above the floor"),),
    "stiffness": (
        Field(
            "ellipse_a",
            "m",
            "semi-axis a of the desired foot stiffness ellipse (Lei2017 eq. 6-11): the foot "
            "deformation along it at unit energy (QuadrupedLeg.ellipse_length)",
        ),
        Field("ellipse_b", "m", "semi-axis b of the desired ellipse, as a"),
        Field("ellipse_theta", "rad", "rotation θ of the desired ellipse (Lei2017 eq. 7)"),
    ),
}


def observation_layout(task: str = "land") -> ObservationLayout:
    """The named observation of task `task`: the sensed fields, then the task's own."""
    if task not in TASKS:
        raise ValueError(f"task must be one of {TASKS}, got {task!r}")
    return ObservationLayout(*_SENSED, *_TASK_FIELDS[task])


def _rod_inertia(mass: float, length: float, axial: float) -> list[float]:
    """Principal moments (kg m^2) of a slender link along z: m l² / 12 about x and y."""
    transverse = mass * length**2 / 12.0
    return [transverse, transverse, axial]


def build_leg_spec(leg: QuadrupedLeg = LEG) -> mujoco.MjSpec:
    """The leg's model: the MJCF skeleton (assets/quadruped_leg.xml) with every number `leg` holds
    written in (Lei2017 Table 1 and the dataclass's assumptions): link lengths, masses, inertias,
    joint ranges and damping, the ankle's spring and stops, the foot ball and its contact, one
    fixed tendon per PAM on its pulley (length = -M^T q, so τ = M F, Lei2017 eq. 4) and the
    muscles' visuals. The forebody's mass is `leg.contact_calibration_mass` here (MuJoCo normalizes
    the contact with the inertias it computes at compile time); `QuadrupedLegTask.configure_model`
    then puts `leg.slider_mass` on the slider."""
    spec = mujoco.MjSpec.from_file(str(asset_path(MODEL_XML)))
    forebody, thigh, shank, foot = (spec.body(name) for name in ("forebody", "thigh", "shank", "foot"))
    forebody.mass = leg.contact_calibration_mass
    forebody.ipos, forebody.inertia, forebody.explicitinertial = [0.0, 0.0, 0.0], list(FOREBODY_INERTIA), True
    spec.geom("body").size = [0.07, leg.body_width / 2, 0.02]
    spec.geom("link1").fromto = [0.0, 0.0, 0.0, 0.0, 0.0, -leg.l1]
    spec.geom("hip_pulley").pos = [0.0, PULLEY_OFFSET, -leg.l1]
    spec.geom("hip_pulley").size = [leg.hip_radius, 0.008, 0.0]
    for name, x in (("pam2_visual", -0.05), ("pam3_visual", 0.05)):
        spec.geom(name).fromto = [x, 0.06, -HIP_PAM_TOP, x, 0.06, -HIP_PAM_TOP - leg.hip_rest_length]
    for body, parent_length, mass, length, axial in (
        (thigh, leg.l1, leg.m2, leg.l2, LINK_AXIAL_INERTIA[0]),
        (shank, leg.l2, leg.m3, leg.l3, LINK_AXIAL_INERTIA[1]),
    ):
        body.pos = [0.0, 0.0, -parent_length]
        body.mass, body.ipos = mass, [0.0, 0.0, -length / 2]
        body.inertia, body.explicitinertial = _rod_inertia(mass, length, axial), True
    spec.geom("link2").fromto = [0.0, 0.0, 0.0, 0.0, 0.0, -leg.l2]
    spec.geom("knee_pulley").pos = [0.0, -PULLEY_OFFSET, -leg.l2]
    spec.geom("knee_pulley").size = [leg.knee_radius, 0.008, 0.0]
    for name, x in (("pam4_visual", -0.025), ("pam5_visual", 0.025)):
        spec.geom(name).fromto = [
            x,
            -PULLEY_OFFSET,
            -KNEE_PAM_TOP,
            x,
            -PULLEY_OFFSET,
            -KNEE_PAM_TOP - leg.knee_rest_length,
        ]
    spec.geom("link3").fromto = [0.0, 0.0, 0.0, 0.0, 0.0, -leg.l3]
    for name, joint_range in (("hip", leg.hip_range), ("knee", leg.knee_range)):
        joint = spec.joint(name)
        joint.range, joint.limited = list(joint_range), mujoco.mjtLimited.mjLIMITED_TRUE
        joint.damping = [leg.joint_damping, 0.0, 0.0]  # MjSpec: the damping polynomial's coefficients
    # the passive ankle: the foot lever points ankle_rest forward of the shank's line (-z), the ball at its tip
    ball = leg.foot_length * np.array([np.sin(leg.ankle_rest), 0.0, -np.cos(leg.ankle_rest)])
    foot.pos = [0.0, 0.0, -leg.l3]
    foot.mass, foot.ipos = leg.foot_mass, leg.foot_com_fraction * ball
    foot.inertia, foot.explicitinertial = [FOOT_INERTIA] * 3, True
    ankle = spec.joint("ankle")
    ankle.range, ankle.limited = list(leg.ankle_range), mujoco.mjtLimited.mjLIMITED_TRUE
    ankle.stiffness, ankle.damping = [leg.ankle_stiffness, 0.0, 0.0], [leg.ankle_damping, 0.0, 0.0]
    spec.geom("foot_lever").fromto = [0.0, 0.0, 0.0, *ball]
    ball_geom = spec.geom("foot")
    ball_geom.pos, ball_geom.size = ball, [leg.foot_radius, 0.0, 0.0]
    ball_geom.solref, ball_geom.solimp = list(leg.contact_solref), list(leg.contact_solimp)
    spec.site("foot").pos = ball
    for i, name in enumerate(QuadrupedLegTask.pam_tendons):  # PAM2, PAM3 on the hip; PAM4, PAM5 on the knee
        spec.add_tendon(name=name).wrap_joint(("hip", "knee")[i // 2], -float(leg.moment_arms[i // 2, i]))
    return spec


class QuadrupedLegTask(Task):
    """The leg's three tasks, per world (see `QuadrupedLegEnv`).

    Args:
        task: one of `TASKS`.
        drop_height: (low, high) m of the foot ball above the floor at a drop's release, in [0, 1].
        hop_height: (low, high) m of the hop target, in [0.005, 0.5].
        stiffness_segment: s between switches of the desired ellipse (> 0).
        body_mass: kg on the slider in (0, 2.4] (None: `params.slider_mass`).
        params: the leg's numbers (`QuadrupedLeg`), default `LEG`.
    """

    model_xml = MODEL_XML
    pam_tendons = ("pam_hip2", "pam_hip3", "pam_knee4", "pam_knee5")
    pneumatic_dt = PNEUMATIC_DT
    camera_name = "side"

    def __init__(
        self,
        task: str = "land",
        drop_height: tuple = (0.1, 0.3),
        hop_height: tuple = (0.03, 0.08),
        stiffness_segment: float = 2.0,
        body_mass: float | None = None,
        params: QuadrupedLeg = LEG,
    ):
        self.layout = observation_layout(task)
        self.task_kind = task
        if not isinstance(params, QuadrupedLeg):
            raise ValueError(f"params must be a QuadrupedLeg, got {type(params).__name__}")
        self.drop_height = self._interval("drop_height", drop_height, 0.0, 1.0)
        self.hop_height = self._interval("hop_height", hop_height, 0.005, 0.5)
        self.stiffness_segment = float(positive("stiffness_segment", stiffness_segment))
        mass = params.slider_mass if body_mass is None else body_mass
        mass = float(in_range("body_mass (kg)", mass, 0.0, MAX_BODY_MASS, low_open=True))
        self.leg = replace(params, slider_mass=mass)
        self.weight = self.leg.weight  # N, the mass the leg lands with
        self.control_dt = 1.0 / self.leg.control_hz
        self.tendon_offset = self.leg.tendon_offsets
        self.flexion_stops = self.leg.flexion_stops - STOP_MARGIN  # rad: hip, knee, ankle bottomed out
        self.hold_steps = int(round(HOLD_TIME_CONSTANTS * self.leg.regulator_time_constant / self.control_dt))
        self.noise_std = np.array([1e-3, 1e-3, 0.02, 0.02, 2e3, 2e3, 2e3, 2e3, 0.02 * self.weight, 1e-3, 0.01])
        self.action_space = spaces.Box(-1.0, 1.0, (4,), np.float32)
        self.metric_names = ("peak_grf_n", "peak_grf_raw_n", "peak_grf_stance_n", "bottomed_out") + {
            "land": (),
            "hop": ("hop_height_error_m",),
            "stiffness": ("stiffness_rmse_nm_per_rad",),
        }[task]
        grid = np.stack(np.meshgrid(*(np.linspace(low, high, 61) for low, high in self.leg.joint_ranges)), axis=-1)
        self._lowest_foot = float(toe_position(grid, 0.0, self.leg)[..., 0].max())  # m below the hip-free forebody

    @staticmethod
    def _interval(name, value, low, high) -> np.ndarray:
        pair = in_range(name, value, low, high)
        if pair.shape != (2,) or pair[0] > pair[1]:
            raise ValueError(f"{name} must be (low, high) with {low:g} <= low <= high <= {high:g}, got {value!r}")
        return pair

    # --- the model --------------------------------------------------------------------------------
    def build_spec(self) -> mujoco.MjSpec:
        return build_leg_spec(self.leg)

    def configure_model(self, model: mujoco.MjModel) -> None:
        model.body("forebody").mass[0] = self.leg.slider_mass

    def make_bank(self, worlds: int) -> MuscleBank:
        leg, variation = self.leg, self.variation
        supply = variation.supply(leg.supply_pressure)
        return MuscleBank(
            force_law=leg.force_law(),
            volume=leg.volume_law(),
            valves=[
                PressureRegulator(4, supply_pressure=supply, time_constant=leg.regulator_time_constant, worlds=worlds)
            ],
            supply_pressure=supply,
            dead_volume=leg.regulator_dead_volume,
            drift=variation.drift_model(4, worlds),
            worlds=worlds,
        )

    def bind(self, physics: Physics) -> None:
        model, w = physics.model, physics.worlds
        self._slider_home = float(model.body("forebody").pos[2])
        self._touch = int(model.sensor("foot_touch").adr[0])
        self._foot_site = model.site("foot").id
        self._hold = model.equality("hold").id
        self._slider_qpos0 = float(model.qpos0[model.joint("slider").qposadr[0]])
        self._sensordata, self._site_xpos = physics.bind("sensordata"), physics.bind("site_xpos")
        self._foot_touch, self._leg_joints = self._sensordata[:, self._touch], physics.qpos[:, 1:4]  # live views
        self._sensed = (  # live views of what `sense` reads (but the pressures), (W, ...)
            physics.qpos[:, 1:3],
            physics.qvel[:, 1:3],
            self._sensordata[:, self._touch, None],
            physics.qpos[:, :1],
            physics.qvel[:, :1],
        )
        self._speeds = physics.qvel[:, :3]  # slider, hip, knee
        self._eq_active, self._eq_data = physics.bind("eq_active"), physics.expand("eq_data")
        self._steps = np.zeros(w, np.int64)  # control steps since the reset
        self._held = np.zeros(w, bool)
        self._holding = False  # any world held (the detectors then mask the held ones)
        self._clearance, self._target = np.zeros(w), np.zeros(w)
        self._ellipses = np.zeros((w, SEGMENTS, 3))  # (a, b, θ) in the paper's numbers
        self._foot_stiffness = np.zeros((w, SEGMENTS, 2, 2))  # N/m, their K_F (Lei2017 eq. 11)
        self._peak, self._peak_raw, self._step_peak = np.zeros(w), np.zeros(w), np.zeros(w)
        self._stance_peak, self._touchdown = np.zeros(w), np.full(w, np.inf)  # s, time of the first contact
        self._rest, self._terminated = np.zeros(w), np.zeros(w, bool)
        self._bottomed, self._was_bottomed = np.zeros(w, bool), np.zeros(w, bool)
        # the foot force at every pneumatic step (N): the last GRF_WINDOW samples of the earlier control
        # steps (oldest first), then this control step's; its time (s) and the hip, knee and ankle (rad)
        samples = whole_ratio("control_dt", self.control_dt, PNEUMATIC_DT)
        self._forces, self._grf_sum = np.zeros((w, GRF_WINDOW + samples)), np.zeros(w)
        self._times, self._joints, self._sample = np.zeros((w, samples)), np.zeros((w, samples, 3)), 0
        self._running = np.zeros((w, samples + 1))  # the moving sum before and after each sample
        self._world = np.arange(w)
        self._in_stance = False  # every world IMPACT_TIME past its first touchdown (then until a reset)
        self._at_stop = np.zeros(w, bool)  # hip, knee or ankle on its flexion stop (at the last sample)
        self._airborne, self._counted, self._apex = np.zeros(w, bool), np.zeros(w, bool), np.zeros(w)
        self._apex_error = RunningStats(w, ("mean",))  # m
        self._stiffness_error = RunningStats(w, ("mean",))  # (N m/rad)² per step
        self._k, self._k_star = np.zeros((w, 2)), np.zeros((w, 2))  # N m/rad, the last step's (stiffness task)

    # --- measurements, (W, ...) over worlds --------------------------------------------------------
    @property
    def held(self) -> np.ndarray:
        """(W,) bool: the world's leg is held before its drop (task `land`)."""
        return self._held.copy()

    @property
    def target(self) -> np.ndarray:
        """(W,) m: the hop target of each world (0 on the other tasks)."""
        return self._target.copy()

    def joint_angles(self, physics: Physics) -> np.ndarray:
        """(W, 2) rad: θ2, θ3."""
        return physics.qpos[:, 1:3].copy()

    def ankle_angle(self, physics: Physics) -> np.ndarray:
        """(W,) rad: deflection of the passive ankle from its rest, positive toward the horizontal."""
        return physics.qpos[:, 3].copy()

    def foot_force(self, physics: Physics) -> np.ndarray:
        """(W,) N: normal force of the floor on the foot ball."""
        return self._foot_touch.copy()

    def foot_clearance(self, physics: Physics) -> np.ndarray:
        """(W,) m: height of the foot ball's bottom above the floor."""
        return self._site_xpos[:, self._foot_site, 2] - self.leg.foot_radius

    def joint_stiffness(self, physics: Physics) -> np.ndarray:
        """(W, 2) N m/rad: the muscles' true restoring stiffness (k_θ2, k_θ3) now (Lei2017 eq. 5)."""
        return joint_stiffness(physics.bank.stiffness, self.leg)

    def _segment(self) -> np.ndarray:
        """(W,) index of each world's current ellipse."""
        time = self._steps * self.control_dt
        return np.floor_divide(time + 1e-9, self.stiffness_segment).astype(np.int64) % SEGMENTS

    def ellipse(self) -> np.ndarray:
        """(W, 3): each world's desired foot stiffness ellipse (a, b, θ) now, in the paper's numbers
        (Lei2017 Fig. 7; stiffness task)."""
        return self._ellipses[np.arange(len(self._ellipses)), self._segment()]

    def desired_stiffness(self, physics: Physics) -> np.ndarray:
        """(W, 2) N m/rad: (k_θ2, k_θ3) of each world's desired ellipse at its joint angles, the
        diagonal of J^T K_F J (Lei2017 eq. 23)."""
        k_foot = self._foot_stiffness[np.arange(len(self._ellipses)), self._segment()]
        return joint_stiffness_diagonal(jacobian(physics.qpos[:, 1:3], self.leg), k_foot)

    def muscle_torques(self, physics: Physics, q, p_gauge, world: int = 0) -> np.ndarray:
        """Joint torques (τ2, τ3) in N m of the nominal muscles at gauge pressures p (Pa, (4,)) with the
        joints at q (rad, (2,)), through the env's coupling in world `world`'s model: the force law
        at the tendons' lengths, linearized into the actuators' bias, and MuJoCo's actuator moments
        (a check of Lei2017 eq. 4). A static computation on a scratch copy: the worlds are untouched."""
        model = physics.world_model(world)
        data = mujoco.MjData(model)
        data.qpos[1:3] = q
        mujoco.mj_forward(model, data)
        length = data.ten_length[physics.tendon_ids]
        force, stiffness = self.leg.force_law().force_and_stiffness(np.asarray(p_gauge, float), length - physics.offset)
        bias = model.actuator_biasprm[physics.actuator_ids]
        bias[:, 0], bias[:, 1], bias[:, 2] = stiffness * length - force, -stiffness, 0.0
        model.actuator_biasprm[physics.actuator_ids] = bias
        mujoco.mj_forward(model, data)
        return data.qfrc_actuator[1:3].copy()

    # --- episodes ---------------------------------------------------------------------------------
    def initialize_episode(self, physics, ids, rngs):
        leg, ranges = self.leg, self.leg.joint_ranges
        (a0, b0, t0), (a1, b1, t1) = FIG7_ELLIPSES[1], FIG7_ELLIPSES[2]
        pressure = np.empty((len(ids), 4))
        for j, (world, rng) in enumerate(zip(ids, rngs)):
            if self.task_kind == "land":  # held with the foot clear of the floor by the drop height in any posture
                q, clearance, depth = ranges.mean(axis=1), rng.uniform(*self.drop_height), self._lowest_foot
            else:
                q, clearance = STAND_POSTURE, 0.0
                depth = float(toe_position(q, 0.0, leg)[0])
            physics.qpos[world] = (leg.foot_radius + clearance + depth - self._slider_home, *q, 0.0)
            self._clearance[world] = clearance
            self._target[world] = rng.uniform(*self.hop_height) if self.task_kind == "hop" else 0.0
            u = rng.uniform(0.0, 1.0, SEGMENTS)
            self._ellipses[world] = np.stack([a0 + u * (a1 - a0), b0 + u * (b1 - b0), t0 + u * (t1 - t0)], axis=1)
            self._foot_stiffness[world] = foot_stiffness(*self._ellipses[world].T, leg)
            pressure[j] = rng.uniform(*INITIAL_PRESSURE)
        held = self.task_kind == "land"
        self._held[ids] = held
        self._holding = bool(self._held.any())
        self._in_stance = False
        if held:  # the experimenter's hold: the slider pinned where it starts
            self._eq_data[ids, self._hold, 0] = physics.qpos[ids, 0] - self._slider_qpos0
            self._eq_active[ids, self._hold] = 1.0
        self._steps[ids] = 0
        for array, value in (
            (self._peak, 0.0),
            (self._peak_raw, 0.0),
            (self._step_peak, 0.0),
            (self._rest, 0.0),
            (self._stance_peak, 0.0),
            (self._touchdown, np.inf),
            (self._grf_sum, 0.0),
            (self._apex, 0.0),
            (self._bottomed, False),
            (self._was_bottomed, False),
            (self._terminated, False),
            (self._airborne, False),
            (self._counted, False),
        ):
            array[ids] = value
        self._forces[ids] = 0.0
        self._apex_error.reset(ids)
        self._stiffness_error.reset(ids)
        return pressure

    # --- the step ---------------------------------------------------------------------------------
    def apply_action(self, physics, action):
        physics.bank.valves[0].set_command((action + 1.0) / 2.0 * self.leg.max_pressure)
        self._was_bottomed[:] = self._bottomed
        if self._holding:
            release = np.flatnonzero(self._held & (self._steps >= self.hold_steps))
            if release.size:  # a drop's release: rare, in those worlds only
                self._release(physics, release)
        self._steps += 1

    def _release(self, physics, ids):
        """End the hold of worlds `ids` with the foot ball at the drop height: the hanging leg's
        motion does not depend on its height, so lowering it rigidly first is holding it there."""
        physics.forward(ids)
        physics.qpos[ids, 0] += self._clearance[ids] - self.foot_clearance(physics)[ids]
        self._eq_active[ids, self._hold] = 0.0
        self._held[ids] = False
        self._holding = bool(self._held.any())
        physics.forward(ids)

    def after_pneumatic_step(self, physics):
        """Sample the foot force, the time and the joints; `after_physics` folds them."""
        k = self._sample
        self._forces[:, GRF_WINDOW + k] = self._foot_touch
        self._times[:, k] = physics.time
        self._joints[:, k] = self._leg_joints
        self._sample = k + 1

    def after_physics(self, physics):
        """The control step's samples into the peaks, touchdown and stops, in the worlds released:
        the 20 ms moving mean is the running sum s_k = s_(k-1) + (f_k - f_(k-window)) sample by
        sample (a cumulative sum), the peaks the maxima of its samples."""
        samples, self._sample = self._sample, 0
        forces, running = self._forces, self._running
        new = forces[:, GRF_WINDOW:]
        running[:, 0] = self._grf_sum
        np.subtract(new, forces[:, :samples], out=running[:, 1:])
        np.add.accumulate(running, axis=1, out=running)
        smoothed = running[:, 1:] / GRF_WINDOW
        peak = np.maximum.reduce(smoothed, axis=1)  # the step's (the running peaks start at 0: max(0, peak) alike)
        stops = self._joints >= self.flexion_stops  # (W, samples, 3)
        self._at_stop = np.logical_or.reduce(stops[:, -1], axis=1)  # on a stop now
        updates = [
            (self._grf_sum, running[:, -1]),
            (forces[:, :GRF_WINDOW], forces[:, samples:]),  # the window slides on (numpy copies overlaps)
            (self._step_peak, np.maximum(peak, 0.0)),
            (self._peak, np.maximum(self._peak, peak)),
            (self._peak_raw, np.maximum(self._peak_raw, np.maximum.reduce(new, axis=1))),
            (self._bottomed, self._bottomed | np.logical_or.reduce(stops, axis=(1, 2))),
        ]
        if self._in_stance:  # every world IMPACT_TIME past its first touchdown: every sample counts
            updates.append((self._stance_peak, np.maximum(self._stance_peak, peak)))
        else:
            contact = new > 0.0
            first = self._times[self._world, np.argmax(contact, axis=1)]  # s, the step's first contact
            touching = np.logical_or.reduce(contact, axis=1) & np.isinf(self._touchdown)  # the first time
            touchdown = np.where(touching, first, self._touchdown)
            past = self._times - touchdown[:, None] >= IMPACT_TIME
            stance = np.maximum.reduce(np.where(past, smoothed, -np.inf), axis=1)
            updates += [(self._touchdown, touchdown), (self._stance_peak, np.maximum(self._stance_peak, stance))]
            self._in_stance = not self._holding and np.count_nonzero(past[:, -1]) == past.shape[0]  # then for good
        active = ~self._held if self._holding else None  # nothing lands before the release
        for target, value in updates:
            if active is None:
                target[...] = value
            else:
                np.copyto(target, value, where=active.reshape(active.shape + (1,) * (target.ndim - 1)))

    def sense(self, physics):
        joints, rates, touch, slider, slider_rate = self._sensed
        return np.concatenate(
            [joints, rates, physics.bank.pressure, touch, slider + self._slider_home, slider_rate], axis=1
        )

    def observation(self, physics, measured):
        if self.task_kind == "hop":
            return np.concatenate([measured, self._target[:, None]], axis=1)
        if self.task_kind == "stiffness":
            ellipse = self.ellipse()
            axes = ellipse[:, :2] * self.leg.ellipse_length
            return np.concatenate([measured, axes, ellipse[:, 2:]], axis=1)
        return measured.copy()

    def reward_terms(self, physics):
        if self.task_kind == "land":
            return self._land_terms(physics, self._foot_touch, physics.qvel[:, 0])
        if self.task_kind == "hop":
            return {"apex": self._hop_reward(physics, self._sensordata[:, self._touch], physics.qvel[:, 0])}
        self._k, self._k_star = self.joint_stiffness(physics), self.desired_stiffness(physics)  # for step_info
        error = self._k - self._k_star
        squared = (error[:, 0] ** 2 + error[:, 1] ** 2) / 2.0  # (N m/rad)², the mean over both joints
        self._stiffness_error.add(squared)
        return {"stiffness_error": -squared / STIFFNESS_SCALE**2}

    def _land_terms(self, physics, force, vz):
        """From the release on (0 while held): the step's peak overload, the body's speed in
        contact, ending a step on a flexion stop, and reaching one first."""
        contact = force > 0.0
        speed = np.maximum.reduce(np.abs(self._speeds), axis=1)  # max(|v_z|, |θ2'|, |θ3'|)
        rest = np.where(contact & (speed < REST_SPEED), self._rest + self.control_dt, 0.0)
        at_stop = self._at_stop
        overload = np.maximum(self._step_peak / self.weight - 1.0, 0.0)
        first = self._bottomed & ~self._was_bottomed
        terms = {
            "overload": -0.1 * overload**2,
            "impact_speed": -0.1 * vz**2 * contact,
            "on_stop": np.negative(at_stop, dtype=float),
            "bottom_out": -BOTTOM_OUT_COST * first,
        }
        if not self._holding:  # every world released
            self._rest = rest
            self._terminated = rest >= REST_TIME
            return terms
        released = ~self._held
        self._rest = np.where(released, rest, self._rest)
        self._terminated = released & (self._rest >= REST_TIME)
        return {name: np.where(released, term, 0.0) for name, term in terms.items()}

    def _hop_reward(self, physics, force, vz):
        """At the first step past each flight's apex: 1 - |apex - target| / target (at least -1)."""
        clearance = self.foot_clearance(physics)
        flying = (force <= 0.0) & (clearance >= FLIGHT_CLEARANCE)
        start = flying & ~self._airborne
        self._apex = np.where(start, clearance, self._apex)
        self._counted &= ~start
        self._apex = np.where(flying, np.maximum(self._apex, clearance), self._apex)
        self._airborne = flying
        apex = flying & (vz < 0.0) & ~self._counted
        self._counted |= apex
        error = np.abs(self._apex - self._target)
        self._apex_error.add(error, where=apex)
        return np.where(apex, np.maximum(1.0 - error / self._target, -1.0), 0.0)

    def termination(self, physics):
        return self._terminated.copy()

    def step_info(self, physics):
        info = {"foot_force_n": self.foot_force(physics), "pressure_pa": physics.bank.pressure}  # (copies)
        if self.task_kind == "stiffness":
            info["joint_stiffness"], info["desired_stiffness"] = self._k.copy(), self._k_star.copy()  # this step's
        return info

    def metrics(self, physics):
        metrics = {
            "peak_grf_n": self._peak.copy(),
            "peak_grf_raw_n": self._peak_raw.copy(),
            "peak_grf_stance_n": self._stance_peak.copy(),
            "bottomed_out": self._bottomed.astype(float),
        }
        if self.task_kind == "hop":
            metrics["hop_height_error_m"] = np.where(self._apex_error.count > 0, self._apex_error.mean, self._target)
        if self.task_kind == "stiffness":
            metrics["stiffness_rmse_nm_per_rad"] = np.sqrt(self._stiffness_error.mean)  # over steps and joints
        return metrics


class QuadrupedLegEnv(PamEnv):
    """
    ## Description
    One leg of the PAM quadruped of Lei2017 (Fig. 3, Table 1): link 1 (155 mm) hangs from a
    forebody that slides on a vertical rail, so the leg drops, lands and hops; a forward-swing hip
    (thigh 370 mm, 0.43 kg) and a knee (shank 250 mm, 0.28 kg) are each driven by two antagonistic
    Festo muscles (Ø 10 mm, braid 25°; PAM2/PAM3 240 mm at the hip, PAM4/PAM5 180 mm at the knee)
    on 30 mm pulleys (Lei2017 eq. 4), with the Chou force law (Lei2017 eq. 3) and SMC ITV0050
    regulators (first-order lag, Chandrapal2011 eq. 7.3). The side-swing hip and its PAM1 are
    locked (the paper studies only the sagittal joints, Lei2017 §Desired joint angular stiffness).
    The passive ankle (Lei2017 Fig. 3) is an unactuated hinge at the end of link 3, which is eq. 1's
    foot point: a 50 mm, 40 g foot lever resting 70° forward of the shank's line, a return spring
    of 8 N m/rad, a 45° stop and a rubber ball at its tip (all assumed; the paper gives none),
    whose floor contact sinks as Hertz's law for shore A 65 rubber (`QuadrupedLeg.hertz_sink`).
    The slider carries the leg's share of the forebody: Lei2017 eq. 4 loads each leg with
    m1 / 4 = 0.3 kg; `body_mass=1.2` puts the whole forebody on it. The model's numbers are those
    of `params` (a `QuadrupedLeg`), written into the MJCF skeleton by `build_leg_spec`.
    Tasks (`task=`):
    - `land`: a drop test. The forebody is held still (an equality on the slider) for 5 regulator
      time constants (0.5 s) while the policy already sets the pressures and the joints move
      freely, then released with the foot ball at a random height; land softly (low peak ground
      reaction force), do not bottom out on the flexion stops (hip, knee, ankle), come to rest.
    - `hop`: hop repeatedly so that the foot's apex reaches a target height.
    - `stiffness`: stand while tracking the joint stiffness diag(J^T K_F J) (Lei2017 eq. 11,
      21-23) of a desired foot stiffness ellipse that switches every `stiffness_segment` s to a
      random ellipse between those of Lei2017 Fig. 7(c) and 7(d).

    ## Action Space
    `Box(-1, 1, (4,))`: regulator targets of PAM2..PAM5, gauge (a + 1) / 2 * 0.8 MPa.

    ## Observation Space
    `Box(11 + extra,)`, SI units, named by `observation_layout(task)` (`env.layout`):
    `joint_angle` θ2, θ3 (rad), `joint_velocity` (rad/s), `pressure` of PAM2..PAM5 (Pa gauge),
    `foot_force` the floor's normal force on the foot ball (N), `height` of the forebody (m),
    `vertical_velocity` (m/s); then `hop`: `target_height` (m); `stiffness`: the desired ellipse
    `ellipse_a`, `ellipse_b` (m: Fig. 7's numbers read in mm, `QuadrupedLeg.ellipse_length`) and
    `ellipse_theta` (rad). The passive ankle has no sensor (Lei2017 lists potentiometers for the
    driven joints). While held, the height is constant and the vertical velocity 0 (the hold is
    not observed otherwise). Sensor noise (`sensor_noise` scales it): 1 mrad, 0.02 rad/s, 2 kPa,
    2 % of the leg's weight, 1 mm, 0.01 m/s.

    ## Rewards
    The sum of `info["reward_terms"]`. `land`, per step from the release on (0 while held):
    `overload` -0.1 (F_peak / W - 1)+², `impact_speed` -0.1 v_z² in contact, `on_stop` -1 on a
    flexion stop, `bottom_out` -100 when a flexion stop is first reached (F_peak: the step's peak
    20 ms-mean ground force, W the weight; v_z the forebody's m/s; stops sampled at 500 Hz like
    `bottomed_out`). Bottoming out costs more than the whole return of any baseline's landing, so
    no softer peak it buys pays. `hop`: `apex`, at each apex 1 - |h - h*| / h* (at least -1).
    `stiffness`: `stiffness_error` -mean(((k - k*) / 10 N m/rad)²) per step, k the muscles' true
    joint stiffness.

    ## Starting State
    `land`: joints at mid-range, the ankle unloaded, every muscle at one pressure in 0.25-0.35 MPa,
    at rest, held with the foot ball clear of the floor by `drop_height` (0.1-0.3 m) in any
    posture; at the release the leg is lowered rigidly to put the ball exactly that high (the
    hanging leg's motion does not depend on its height, so this is holding it there all along).
    `hop`, `stiffness`: standing at θ2 = 25°, θ3 = 50° on the floor with the same pressures.

    ## Episode End
    `land` terminates after 0.5 s at rest in stance (metrics count from the release); otherwise
    the registration's limit (1000 steps, 10 s at 100 Hz). A physics blow-up truncates.

    ## Arguments
    `task` in `TASKS`; `drop_height` (low, high) m in [0, 1]; `hop_height` (low, high) m of the
    target in [0.005, 0.5]; `stiffness_segment` s; `body_mass` kg on the slider in (0, 2.4]
    (default `params.slider_mass`, Lei2017 eq. 4's m1 / 4; 1.2 the whole forebody); `params` the
    leg's numbers (`QuadrupedLeg`, default `LEG`); the base's `sensor_noise`, `latency` (s),
    `randomize`, `supply_scale` (the regulators' supply), `drift`, `render_mode`, `nthread`; its
    muscles have no hysteresis (`hysteresis_scale` 1 only).

    ## Paper metrics
    `peak_grf_n` (peak ground reaction force, N, of its 20 ms moving mean, sampled at 500 Hz),
    `peak_grf_raw_n` (the raw 500 Hz peak), `peak_grf_stance_n` (the peak of the 20 ms mean from
    30 ms after the first touchdown on), `bottomed_out` (0/1, the hip, knee or ankle reached its
    flexion stop), `hop_height_error_m` (hop: mean |apex - target|, the target if no apex yet),
    `stiffness_rmse_nm_per_rad` (stiffness: RMS over steps and both joints). The paper reports
    its stiffness tracking only as curves (Lei2017 Fig. 9-10) and no landing experiment.

    ## Version History
    v1: the batched core (`mujoco.batch`; `gym.make` is a batch of one world, `gym.make_vec`
    with `vectorization_mode="vector_entry_point"` a batch of N): each world draws its sensor
    noise and drift from child generators of its seed in blocks, so a seed gives another
    trajectory than under v0 (the same statistics); named observation fields; reward terms in
    `info["reward_terms"]`; `latency` must be a whole number of control steps; robot numbers
    passed as `params=`, the geometry they share with the MJCF built from them. Observations in
    SI units: pressures in Pa (v0: MPa), the foot force in N (v0: body weights), the stiffness
    task's ellipse axes in m.
    v0: first release.
    """

    task_class = QuadrupedLegTask


class QuadrupedLegVectorEnv(PamVectorEnv):
    """`PAM/QuadrupedLeg-v1` as N worlds stepped together (`gym.make_vec(..., vectorization_mode=
    "vector_entry_point")`); see `QuadrupedLegEnv`."""

    task_class = QuadrupedLegTask
