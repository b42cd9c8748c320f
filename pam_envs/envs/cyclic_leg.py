"""PAM/CyclicLeg-v2: the 2-DOF straight-fiber PAM leg of Tomori2018."""

import dataclasses

import mujoco
import numpy as np
from gymnasium import spaces

from pam_envs.envs.base import PamEnv, PamVectorEnv
from pam_envs.envs.layout import Field, ObservationLayout
from pam_envs.envs.physics import Physics
from pam_envs.envs.task import Task
from pam_envs.pneumatics.bank import MuscleBank
from pam_envs.pneumatics.checks import in_range
from pam_envs.pneumatics.straight_fiber import StraightFiber
from pam_envs.pneumatics.valves import SwitchingValve
from pam_envs.robots.cyclic_leg import (
    HIP_ANGLE_FROM,
    JOINT_NAMES,
    LEG,
    PAM_JOINT,
    PAM_NAMES,
    TASKS,
    CyclicLeg,
    evaluation_of_ratios,
    max_widths,
    tip_position,
)

MAX_TIP_LOAD = 2.0  # kg, the largest tip load accepted (4 x the paper's 0.5 kg)
START_NOISE = np.radians(0.2)  # rad, std of each joint's deviation from the rest posture at a reset
SETTLE_SECONDS = 3.0  # s the leg hangs with every valve low to find its rest posture
LOW, HIGH = 0, 1  # SwitchingValve.two_pressure's lines: P_l, P_h

# visuals (no mass, no contact), m
_LINK_HALF_WIDTH = 0.008  # square aluminium links
_LINK_Y = 0.03  # links, foot and load sit beside the muscles' plane
_PULLEY_HALF_WIDTH = 0.006
_BELT_HALF_SIZE = (0.001, 0.004)  # thickness, width
_HIP_PAM_BOTTOM = 0.65  # fraction of link 1 above the hip where the hip PAMs' lower ends are
_KNEE_PAM_END = 2 / 3  # fraction of the thigh from the hip where the knee PAMs' belt ends are
_FOOT_RADIUS, _TIP_SITE_SIZE = 0.012, 0.005
_STAND_X, _STAND_Y, _STAND_HALF_SIZE = -0.5, 0.06, 0.015  # the stand's column, behind the leg
_ARM_END_X = 0.01  # where the stand's arm ends, just past link 1
_LOAD_PLACEHOLDER_MASS, _LOAD_PLACEHOLDER_INERTIA = 1e-6, 1e-9  # kg, kg m²: the load body without a load


def make_muscles(n: int = 4, params: CyclicLeg = LEG) -> StraightFiber:
    """The leg's straight-fiber PAMs (Tomori2018 §2), force law and volume law in one."""
    return StraightFiber(
        params.pam_rest_length,
        params.pam_radius,
        params.pam_wall,
        params.rubber_modulus,
        segments=params.pam_segments,
        n=n,
    )


def add_leg(spec: mujoco.MjSpec, leg: CyclicLeg) -> None:
    """Add the stand, the two links with their joints, the muscle visuals, the tip load's body and
    the four PAM tendons (order `PAM_NAMES`) to the scene `spec`, all sized from `leg`; set the
    timestep to `leg.physics_dt`."""
    spec.option.timestep = leg.physics_dt
    pam, belt = spec.find_default("pam"), spec.find_default("belt")
    r, l0, hip = leg.pulley_radius, leg.pam_rest_length, leg.hip_height
    pam_radius = leg.pam_outer_diameter / 2
    world = spec.worldbody
    arm_z = hip + leg.frame_length + _STAND_HALF_SIZE  # the stand's arm holds link 1's top
    stand_half_height = (arm_z + _STAND_HALF_SIZE) / 2
    world.add_geom(
        name="stand",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        material="aluminium",
        pos=[_STAND_X, _STAND_Y, stand_half_height],
        size=[_STAND_HALF_SIZE, _STAND_HALF_SIZE, stand_half_height],
    )
    arm_half_length = (_ARM_END_X - _STAND_X) / 2
    world.add_geom(
        name="mount",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        material="aluminium",
        pos=[_STAND_X + arm_half_length, _STAND_Y, arm_z],
        size=[arm_half_length, _STAND_HALF_SIZE, _STAND_HALF_SIZE],
    )
    world.add_geom(
        name="link1",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        material="aluminium",
        pos=[0, _LINK_Y, hip + leg.frame_length / 2],
        size=[_LINK_HALF_WIDTH, _LINK_HALF_WIDTH, leg.frame_length / 2],
    )
    bottom = hip + _HIP_PAM_BOTTOM * leg.frame_length  # hip PAMs on link 1, belts down to the hip pulley
    for i, x in enumerate((r, -r), start=1):
        world.add_geom(pam, name=f"pam_1{i}_body", fromto=[x, 0, bottom, x, 0, bottom + l0], size=[pam_radius, 0, 0])
        world.add_geom(
            belt, name=f"hip_belt_{i}", pos=[x, 0, (hip + bottom) / 2], size=[*_BELT_HALF_SIZE, (bottom - hip) / 2]
        )

    thigh = _add_link(
        world,
        "thigh",
        "hip",
        "link2",
        [0, 0, hip],
        leg.thigh_length,
        leg.thigh_mass,
        leg.thigh_inertia,
        leg.hip_range,
        leg,
        **_thigh_frame(leg),
    )
    end = _KNEE_PAM_END * leg.thigh_length  # knee PAMs along the thigh, belts on to the knee pulley
    for i, z in enumerate((-r, r), start=1):
        thigh.add_geom(pam, name=f"pam_2{i}_body", fromto=[end - l0, 0, z, end, 0, z], size=[pam_radius, 0, 0])
        thigh.add_geom(
            belt,
            name=f"knee_belt_{i}",
            pos=[(end + leg.thigh_length) / 2, 0, z],
            size=[(leg.thigh_length - end) / 2, _BELT_HALF_SIZE[1], _BELT_HALF_SIZE[0]],
        )
    shank = _add_link(
        thigh,
        "shank",
        "knee",
        "link3",
        [leg.thigh_length, 0, 0],
        leg.shank_length,
        leg.shank_mass,
        leg.shank_inertia,
        leg.knee_range,
        leg,
    )
    tip = leg.shank_length
    shank.add_geom(
        name="foot",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        pos=[tip, _LINK_Y, 0],
        size=[_FOOT_RADIUS, 0, 0],
        mass=0,
        material="pulley",
    )
    shank.add_site(name="tip", pos=[tip, 0, 0], size=[_TIP_SITE_SIZE, 0, 0])
    load = shank.add_body(
        name="load",
        pos=[tip, _LINK_Y, 0],
        mass=_LOAD_PLACEHOLDER_MASS,
        ipos=[0, 0, 0],
        inertia=[_LOAD_PLACEHOLDER_INERTIA] * 3,
        explicitinertial=True,
    )
    load.add_geom(
        name="load",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[leg.tip_load_radius, 0, 0],
        mass=0,
        rgba=[0.75, 0.2, 0.15, 0.0],
    )  # shown once `tip_load` sets a mass

    for name, joint, coef in zip(PAM_NAMES, PAM_JOINT, leg.pam_coefficients):
        spec.add_tendon(name=name).wrap_joint(JOINT_NAMES[joint], coef)


def _thigh_frame(leg: CyclicLeg) -> dict:
    """The thigh body's orientation and hip axis that make the hip joint's angle the paper's θ1
    (`leg.hip_angle_from`): from the horizontal, the body's x axis (along the thigh) points
    forward at θ1 = 0 and the hinge turns it down about +y; from the vertical, it points down
    (the body turned 90° about +y) and the hinge turns it forward about -y."""
    if leg.hip_angle_from == "horizontal":
        return {"quat": [1.0, 0.0, 0.0, 0.0], "axis": [0.0, 1.0, 0.0]}
    half = np.pi / 4
    return {"quat": [np.cos(half), 0.0, np.sin(half), 0.0], "axis": [0.0, -1.0, 0.0]}


def _add_link(
    parent: mujoco.MjsBody,
    name: str,
    joint: str,
    bar: str,
    pos,
    length: float,
    mass: float,
    inertia,
    joint_range,
    leg: CyclicLeg,
    quat=(1.0, 0.0, 0.0, 0.0),
    axis=(0.0, 1.0, 0.0),
) -> mujoco.MjsBody:
    """A link body at `pos` turned by `quat` from its parent, hinged at its origin about `axis`
    (both in the parent's frame; a positive knee angle turns the shank down and back about +y), its
    centre of mass at mid length, with its pulley and its aluminium bar `bar`."""
    body = parent.add_body(
        name=name,
        pos=pos,
        quat=list(quat),
        mass=mass,
        ipos=[length / 2, 0, 0],
        inertia=list(inertia),
        explicitinertial=True,
    )
    body.add_joint(
        name=joint,
        type=mujoco.mjtJoint.mjJNT_HINGE,
        axis=list(axis),
        range=list(joint_range),
        damping=leg.joint_damping,
        solref_limit=list(leg.stop_solref),
    )
    pulley = body.add_geom(
        name=f"{joint}_pulley",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[leg.pulley_radius, _PULLEY_HALF_WIDTH, 0],
        mass=0,
        material="pulley",
    )
    pulley.alt.type = mujoco.mjtOrientation.mjORIENTATION_ZAXIS
    pulley.alt.zaxis = [0, 1, 0]
    body.add_geom(
        name=bar,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=[length / 2, _LINK_Y, 0],
        size=[length / 2, _LINK_HALF_WIDTH, _LINK_HALF_WIDTH],
        mass=0,
        material="aluminium",
    )
    return body


def set_tip_load(model: mujoco.MjModel, tip_load: float, leg: CyclicLeg = LEG) -> None:
    """Give the load body `tip_load` kg (a solid sphere of `leg.tip_load_radius`), show it and
    recompute the model's constants (Tomori2018 §5.3: 0.5 kg at the tip); 0 leaves the model."""
    if tip_load <= 0:
        return
    body, geom = model.body("load").id, model.geom("load").id
    model.body_mass[body] = tip_load
    model.body_inertia[body] = 0.4 * tip_load * leg.tip_load_radius**2
    model.geom_rgba[geom, 3] = 1.0
    mujoco.mj_setConst(model, mujoco.MjData(model))


class CyclicLegTask(Task):
    """The leg's valves, sensors and the paper's running evaluation value, per world.

    Attributes: `task_name` (the evaluation function, one of `TASKS`), `params` (the leg),
    `tip_load` (kg); after `bind`, `rest_angles` (θ1, θ2 of the leg at rest with every valve
    low, its supply scaled, without drift or randomization, rad), the posture every episode
    starts from."""

    model_xml = "cyclic_leg.xml"
    pam_tendons = PAM_NAMES
    camera_name = "side"
    metric_names = ("f", "width_x_m", "width_y_m")

    def __init__(
        self,
        task: str = "large",
        tip_load: float = 0.0,
        params: CyclicLeg = LEG,
        hip_angle_from: str | None = None,
    ):
        if task not in TASKS:
            raise ValueError(f"task must be one of {TASKS}, got {task!r}")
        if not isinstance(params, CyclicLeg):
            raise TypeError(f"params must be a pam_envs.robots.cyclic_leg.CyclicLeg, got {type(params).__name__}")
        if hip_angle_from is not None:
            if hip_angle_from not in HIP_ANGLE_FROM:
                raise ValueError(f"hip_angle_from must be one of {HIP_ANGLE_FROM}, got {hip_angle_from!r}")
            params = dataclasses.replace(params, hip_angle_from=hip_angle_from)
        self.task_name, self.params = task, params
        self.tip_load = float(in_range("tip_load (kg)", tip_load, 0.0, MAX_TIP_LOAD))
        self.control_dt, self.pneumatic_dt = params.control_dt, params.pneumatic_dt
        self.tendon_offset = params.tendon_offsets
        self._width_max = np.array(max_widths(params))  # X_max, Y_max (m), Tomori2018 eq. 4-6
        pot = params.potentiometer_noise
        vel = np.sqrt(2.0) * pot / params.control_dt  # a finite difference of two readings
        # sense(): angles, velocities, valve states, pressures, time (the tip follows from the angles)
        self.noise_std = np.array([pot, pot, vel, vel, 0, 0, 0, 0] + [params.pressure_noise] * 4 + [0.0])
        self.layout = ObservationLayout(
            Field("joint_angle", "rad", "θ1 (hip), θ2 (knee) from the potentiometers", size=2, low=-np.pi, high=np.pi),
            Field("joint_velocity", "rad/s", "θ̇1, θ̇2", size=2, low=-100.0, high=100.0),
            Field(
                "valve_high",
                "1",
                "valve of PAM11, PAM12, PAM21, PAM22 on the P_h line (1) or P_l (0)",
                size=4,
                low=0.0,
                high=1.0,
            ),
            Field("pressure", "Pa", "gauge pressure of each PAM, same order", size=4, low=-0.1e6, high=0.3e6),
            Field(
                "tip_position",
                "m",
                "tip x (forward), y (up), hip at the origin, from the measured angles",
                size=2,
                low=-1.0,
                high=1.0,
            ),
            Field("time", "s", "time since the trial began", low=0.0, high=1e4),
        )
        assert self.layout["tip_position"] == slice(12, 14) and self.layout.size == 15  # observation()'s order
        self.action_space = spaces.Box(-1.0, 1.0, (4,), np.float32)

    # --- the model --------------------------------------------------------------------------------
    def build_spec(self):
        spec = super().build_spec()
        add_leg(spec, self.params)
        return spec

    def configure_model(self, model):
        set_tip_load(model, self.tip_load, self.params)

    def _bank(self, worlds: int, drift: bool) -> MuscleBank:
        """The leg's muscles and valves; `supply_scale` scales both regulated lines (the leg's
        supply: the regulators feeding them are outside the model)."""
        leg, variation = self.params, self.variation
        return MuscleBank(
            force_law=make_muscles(4, leg),
            volume=make_muscles(4, leg),
            valves=[
                SwitchingValve.two_pressure(
                    4,
                    p_low=variation.supply(leg.p_low),
                    p_high=variation.supply(leg.p_high),
                    area=leg.valve_area,
                    switching_time=leg.valve_switching_time,
                    worlds=worlds,
                )
            ],
            supply_pressure=variation.supply(leg.p_high),
            dead_volume=leg.dead_volume,
            damping=leg.pam_damping,
            drift=variation.drift_model(4, worlds) if drift else None,
            worlds=worlds,
        )

    def make_bank(self, worlds):
        return self._bank(worlds, drift=True)

    def bind(self, physics):
        w, model = physics.worlds, physics.model
        self._joints = np.array([model.joint(name).qposadr[0] for name in JOINT_NAMES])
        self._dofs = np.array([model.joint(name).dofadr[0] for name in JOINT_NAMES])
        if np.any(np.diff(self._joints) != 1) or np.any(np.diff(self._dofs) != 1):
            raise ValueError(f"the joints {JOINT_NAMES} must be consecutive in the model")
        # live (W, 2) views of the joints' angles (θ1, θ2) and velocities
        q, v = int(self._joints[0]), int(self._dofs[0])
        self._angles, self._velocities = physics.qpos[:, q : q + 2], physics.qvel[:, v : v + 2]
        self._high = np.zeros((w, 4), bool)
        self._time = np.zeros(w)
        self._f = np.zeros(w)
        # running extents of the tip trajectory: min and max of (x, y), and the widths X, Y (m)
        self._tip_min, self._tip_max, self._widths = np.zeros((w, 2)), np.zeros((w, 2)), np.zeros((w, 2))
        self.rest_angles = self._settle(model)

    def _settle(self, model: mujoco.MjModel) -> np.ndarray:
        """The rest posture (θ1, θ2), rad, of the leg (its supply scaled; no drift, no randomization) hanging
        with every valve low for `SETTLE_SECONDS` from the middle of the ranges."""
        physics = Physics(
            model,
            self._bank(1, drift=False),
            self.pam_tendons,
            self.tendon_offset,
            self.pneumatic_dt,
            worlds=1,
            nthread=1,
        )
        world = np.array([0])
        physics.reset(world)
        physics.qpos[0, self._joints] = self.params.mid_angles
        low = np.full((1, 4), self.variation.supply(self.params.p_low))
        physics.start_muscles(world, low, [np.random.default_rng(0)])
        physics.bank.valves[0].set_command(np.full((1, 4), LOW))
        physics.step(int(round(SETTLE_SECONDS / self.pneumatic_dt)))
        return physics.qpos[0, self._joints].copy()

    # --- episodes ---------------------------------------------------------------------------------
    def initialize_episode(self, physics, ids, rngs):
        for world, rng in zip(ids, rngs):
            physics.qpos[world, self._joints] = self.rest_angles + START_NOISE * rng.standard_normal(2)
        self._high[ids], self._time[ids], self._f[ids] = False, 0.0, 0.0
        tip = self._tip(physics)[ids]
        self._tip_min[ids], self._tip_max[ids], self._widths[ids] = tip, tip, 0.0
        return np.full((len(ids), 4), self.variation.supply(self.params.p_low))

    def _tip(self, physics) -> np.ndarray:
        """Tip (x, y) of every world from its exact joint angles, (W, 2), m."""
        q = self._angles
        return tip_position(q[:, 0], q[:, 1], self.params)

    # --- the step ---------------------------------------------------------------------------------
    def apply_action(self, physics, action):
        self._high = action >= 0.0
        physics.bank.valves[0].set_command(np.where(self._high, HIGH, LOW))
        self._time = self._time + self.control_dt  # the time at the end of this step

    def sense(self, physics):
        return np.concatenate(
            [
                self._angles,
                self._velocities,
                self._high.astype(float),
                physics.bank.pressure,
                self._time[:, None],
            ],
            axis=1,
        )

    def observation(self, physics, measured):
        # the layout is the measurements (angles, velocities, valves, pressures, time) with the
        # tip computed from the measured angles inserted before the time
        tip = tip_position(measured[:, 0], measured[:, 1], self.params)
        return np.concatenate([measured[:, :12], tip, measured[:, 12:]], axis=1)

    def reward_terms(self, physics):
        """The increment of the running evaluation value f (Tomori2018 eq. 4-6): the return is f of
        the whole trial. A world whose physics blew up keeps its extents."""
        tip = self._tip(physics)
        if np.count_nonzero(physics.unstable):
            stable = ~physics.unstable[:, None]
            self._tip_min = np.where(stable, np.minimum(self._tip_min, tip), self._tip_min)
            self._tip_max = np.where(stable, np.maximum(self._tip_max, tip), self._tip_max)
        else:
            self._tip_min = np.minimum(self._tip_min, tip)
            self._tip_max = np.maximum(self._tip_max, tip)
        self._widths = self._tip_max - self._tip_min
        ratio = self._widths / self._width_max
        f = evaluation_of_ratios(self.task_name, ratio[:, 0], ratio[:, 1], self.params.weights)
        increment = f - self._f
        self._f = f
        return {"f_increment": increment}

    def metrics(self, physics):
        return {"f": self._f.copy(), "width_x_m": self._widths[:, 0].copy(), "width_y_m": self._widths[:, 1].copy()}


class CyclicLegEnv(PamEnv):
    """
    ## Description
    The hanging 2-DOF leg of Tomori2018 (§3, Figs. 3-5, Table 1): hip and knee each turned by a
    belt pulley between two straight-fiber PAMs (`pam_envs.pneumatics.straight_fiber`), each PAM
    fed by a solenoid valve that switches it between two regulated lines, P_h = 0.105 and P_l =
    0.065 MPa (Tomori2018 Fig. 7). Alternate contraction turns the joint, co-contraction stiffens
    it. The task is one of the paper's evaluation functions (Tomori2018 eq. 4-6): `large` (f1, a
    wide and tall tip trajectory), `horizontal` (f2) or `vertical` (f3) swing.

    ## Action Space
    `Box(-1, 1, (4,))`, one entry per PAM in the order PAM11, PAM12, PAM21, PAM22 (PAMij: joint
    i, j = 1 raises θi, j = 2 lowers it): a >= 0 switches the valve to P_h, a < 0 to P_l. The
    valve's pneumatic lag (orifice flow, 10 ms switching) is simulated; the rectangle-wave logic
    of Tomori2018 eq. 1-2 (both low when both waves are positive) is the baseline's, not the env's.

    ## Observation Space
    `Box(15,)`, SI units, named fields (`env.unwrapped.layout`): `joint_angle` θ1, θ2 (rad,
    potentiometers, noise 0.1°), `joint_velocity` θ̇1, θ̇2 (rad/s, noise of a 10 ms finite
    difference of them), `valve_high` the 4 valve states (1 = P_h), `pressure` the 4 PAM gauge
    pressures (Pa, noise 1 kPa; the paper has no pressure sensors), `tip_position` x, y (m, hip at
    the origin, from the measured angles by forward kinematics as in Tomori2018 §3) and `time`
    since the trial began (s, what a cyclic controller such as Tomori2018 eq. 3 needs).

    ## Rewards
    One term, `f_increment`: the increment of the trial's running evaluation value, r_t = f(X_t,
    Y_t) - f(X_{t-1}, Y_{t-1}) with f(·) = 0 before the first step, so the episode's return is f
    of the whole trial (Tomori2018 eq. 4-6, all C = 0.5). X, Y are the widths (max - min) of the
    tip trajectory sampled at every env step from the exact joint angles (the potentiometer noise
    would widen them by about 1 mm), X_max and Y_max the widths of the workspace over the joint
    ranges (0.615 m and 0.255 m with θ1 from the horizontal, 0.627 m and 0.277 m from the
    vertical).

    ## Starting State
    All valves low, the leg at rest in its P_l equilibrium under gravity (the nominal leg's with
    its `supply_scale`, computed when the env is built), both angles perturbed by N(0, 0.2°).

    ## Episode End
    No termination; the trial lasts 15 s (Tomori2018 §5.2): `max_episode_steps=1500` at 100 Hz.

    ## Arguments
    `task` in ("large", "horizontal", "vertical"); `tip_load` (kg, 0 to 2; Tomori2018 §5.3 uses
    0.5); `hip_angle_from` ("horizontal" or "vertical",
    default the leg's: where θ1 is measured from, `pam_envs.robots.cyclic_leg`; the joint
    angles observed are θ1, θ2 in that convention); `params` (a `pam_envs.robots.cyclic_leg.CyclicLeg`,
    default `LEG`: the leg's geometry, muscles, valves and rates; the model is built from it); and
    the base's `sensor_noise`, `latency` (s), `randomize`, `drift` (0 to 0.5, 0 = off: relative
    std of a slow random drift of each PAM's strength, 60 s correlation time; each trial starts
    from a fresh draw, the time variation Tomori2018 §5.2 blames for the GA's non-monotone
    progress), `supply_scale` (on both regulated lines P_l, P_h: the leg's supply), `render_mode`;
    its muscles have no hysteresis (`hysteresis_scale` 1 only).

    ## Paper metrics
    `f` (the evaluation value of the task), `width_x_m`, `width_y_m` (X, Y). The paper plots f per
    generation (Tomori2018 Figs. 14, 22) without printing values; its findings are that the GA
    raises f, that the horizontal swing comes out flatter than the vertical one (the
    manipulability ellipse at [0, -600] mm is wider horizontally, Fig. 15) and that a 0.5 kg tip
    load lowers f1 and f2 (reproduced here for the GA's learned f1 and f2, with θ1 measured from
    the vertical; f3 falls with the load where the paper's rose: docs/results/cyclic_leg.md).

    ## Version History
    v2: θ1 is measured forward of the downward vertical by default (`hip_angle_from="vertical"`;
    v1's θ1 below the forward horizontal is `hip_angle_from="horizontal"`): Table 1's 40-80° put
    the thigh 10-50° below the horizontal instead of 40-80°, the workspace in front of the hip;
    X_max, Y_max 0.627, 0.277 m (v1: 0.615, 0.255). The joint stops' solref is a robot parameter
    (unchanged: MuJoCo's default).
    v1: the batched core (`mujoco.batch`; `gym.make` is a batch of one world, `gym.make_vec`
    with `vectorization_mode="vector_entry_point"` a batch of N): each world draws its sensor
    noise and drift from child generators of its seed in blocks, so a seed gives another
    trajectory than under v0 (the same statistics); named observation fields; reward terms in
    `info["reward_terms"]`; `latency` must be a whole number of control steps; robot numbers
    passed as `params=`, the geometry they share with the MJCF built from them. The rest posture
    is the nominal leg's whatever `randomize` and `drift`.
    v0: first release.
    """

    task_class = CyclicLegTask


class CyclicLegVectorEnv(PamVectorEnv):
    """`PAM/CyclicLeg-v2` as N worlds stepped together (`gym.make_vec(..., vectorization_mode=
    "vector_entry_point")`); see `CyclicLegEnv`."""

    task_class = CyclicLegTask
