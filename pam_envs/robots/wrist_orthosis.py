"""The robotic wrist orthosis of Meng2015: numbers, geometry, patient, planner, pressure loop.

Two antagonistic Festo DMSP-20 muscles pull steel wires wound in opposite senses on a hinge
pulley of radius r_p coaxial with the wrist. Following the paper, a muscle's "length" l_i in
eq. 1-2 is its contraction stroke (m): both start at l_offset = l_max / 2 (half the maximum
stroke) and l1 + l2 = 2 l_offset (eq. 1). θ > 0 is flexion: muscle 1 (extensor) releases and
muscle 2 (flexor) contracts, l1 = l_offset - r_p θ (eq. 2, θ in rad), and the muscles' net torque
on the hand is T = r_p (F2 - F1) (eq. 3).

The planner and the pressure loop keep their state per world, arrays over W worlds (axis 0):
every operation is elementwise over worlds, so world i never depends on the others.
"""

from dataclasses import dataclass, fields

import numpy as np

from pam_envs.pneumatics.checks import count, in_range, non_negative, positive, world_ids
from pam_envs.pneumatics.festo_dmsp import FestoDMSP

BAR = 1e5  # Pa
DEG = np.pi / 180.0


def check_range_pair(name: str, pair, low: float = 0.0, high: float = np.inf) -> tuple[float, float]:
    """A (low, high) range of a drawn parameter: two numbers within [low, high], the first not
    above the second; ValueError naming `name` otherwise."""
    message = f"{name} must be a range (low, high) with {low:g} <= low <= high <= {high:g}, got {pair!r}"
    if np.shape(pair) != (2,):
        raise ValueError(message)
    values = in_range(name, pair, low, high)
    if values[0] > values[1]:
        raise ValueError(message)
    return float(values[0]), float(values[1])


@dataclass(frozen=True)
class WristOrthosis:
    """The orthosis, its pneumatics and its controller settings (SI units, gauge pressures)."""

    # muscles: Festo DMSP-20
    muscle_length: float = 0.090  # m, "effective length of 90mm" (Meng2015 §II-A)
    # N, DMSP-20 theoretical force at 6 bar (Festo DMSP/MAS catalogue, Meng2015 ref. [17])
    theoretical_force: float = 1500.0
    max_pressure: float = 6e5  # Pa, DMSP operating pressure 0-6 bar (Festo DMSP/MAS catalogue)
    max_contraction: float = 0.25  # DMSP max stroke, 25 % of the nominal length (Festo DMSP/MAS catalogue)
    free_contraction_scale: float = 2e5  # Pa, assumed: see pam_envs/pneumatics/festo_dmsp.py
    muscle_volume: float = 0.03e-3  # m^3, "muscle volume (approx. 0.03l)" (Meng2015 §III-A)
    volume_growth: float = 1.5  # assumed: the bladder swells, V = V0 (1 + 1.5 ε), +37 % at full stroke
    # N, assumed: force hysteresis half-width, ~3 % of 1500 N; Meng2015 §V names it the cause of its angle error
    hysteresis: float = 40.0
    reservoir_volume: float = 0.05e-3  # m^3, assumed: the added reservoir of Meng2015 §III-A (size not given), 0.05 l
    # transmission
    # m, assumed (not given): the ±11.25 mm half stroke turns the hinge ±64°, about the wrist's active range
    pulley_radius: float = 0.010
    joint_range_deg: float = 60.0  # °, assumed: mechanical stops just inside the ±64° the strokes allow
    friction_torque: float = 0.05  # N m, assumed: bearing and wire friction, Meng2015 §V measured about 0.1 N m
    # pneumatics: per muscle an inlet and an exhaust Festo MHJ9, PWM
    supply_pressure: float = 6e5  # Pa, "160l/min for a 6bar pressure gradient" (Meng2015 §III-A)
    # the MHJ9's flow, 160 Nl/min at a 6 bar gradient (Meng2015 §III-A), is the core's AV_MHJ9 (valves.py)
    pwm_hz: float = 50.0  # Hz, "The valves are operated via pulse width modulation, running at 50Hz" (Meng2015 §III-A)
    # s, assumed: pick-up / take-down delays t1, t3 (Chandrapal2011 eq. 7.7) of the fast MHJ9
    valve_delay: float = 0.2e-3
    # s, assumed: spool travels t2, t4; about 0.5 ms signal to open, pulses < 1 % pass no air
    valve_travel: float = 0.3e-3
    # Pa, assumed: both muscles pre-tensioned alike at θ = 0 (Meng2015 §II-B)
    initial_pressure: tuple = (1.8e5, 2.6e5)
    # pressure loop (Meng2015 §III-D) and its actuator linearization (Meng2015 eq. 8)
    control_hz: float = 50.0  # Hz, "control frequency is synchronised with the PWM frequency" (Meng2015 §III-D)
    kp: float = 2.0  # per bar, K_P (Meng2015 §III-D)
    kd: float = 1.0  # per bar and control period, K_D (Meng2015 §III-D); assumed: de/dt per 50 Hz tick
    linear_dp: float = 2e5  # Pa, assumed: unit flow command = a_v sqrt(2 bar) (loop gain 0.36 per tick at 0.085 l)
    # safe trajectory planner (Meng2015 eq. 10-11); the paper gives no numbers for its settings
    # °, assumed: inside the wrist's functional range (Ryu et al. 1991: ~60° flexion, ~54° extension)
    angle_limit_deg: float = 30.0
    # °/s, assumed: a slow passive-motion speed (Meng2015 §IV: "patients tolerate well"); period ~38 s
    v_max_deg_s: float = 4.0
    k_theta_deg: float = 15.0  # °, assumed: damping starts 15° before the angle limit
    torque_limit: float = 1.5  # N m, assumed: τ_max on the patient's wrist
    k_tau: float = 0.75  # N m, assumed: damping starts half the limit before it
    k_d: float = 0.5  # assumed: exponent < 1 so the limit is reached in finite time
    # sensors (Meng2015 §II): potentiometer, in-line load cells, pressure sensors
    angle_noise_deg: float = 0.2  # °, assumed: potentiometer
    velocity_noise_deg_s: float = 1.0  # °/s, assumed: the potentiometer's filtered derivative
    force_noise: float = 0.5  # N, assumed: miniature in-line load cell
    pressure_noise: float = 100.0  # Pa, assumed: 1 mbar, well below the 25 mbar the paper resolves (Meng2015 Fig. 9)

    def __post_init__(self):
        for f in fields(self):
            value, name = getattr(self, f.name), f"WristOrthosis.{f.name}"
            if f.name == "initial_pressure":
                check_range_pair(name, value, 0.0, self.supply_pressure)
            elif f.name == "max_contraction":
                in_range(name, value, 0.0, 1.0, low_open=True, high_open=True)
            elif f.name in _MAY_BE_ZERO:
                non_negative(name, value)
            else:
                positive(name, value)
        in_range("WristOrthosis.angle_limit_deg", self.angle_limit_deg, 0.0, self.joint_range_deg, low_open=True)
        reach = self.offset_stroke / self.pulley_radius / DEG  # ° at which a muscle reaches rest or full stroke
        in_range(
            f"WristOrthosis.joint_range_deg (the strokes allow ±{reach:.1f}°)",
            self.joint_range_deg,
            0.0,
            reach,
            low_open=True,
            high_open=True,
        )

    @property
    def offset_stroke(self) -> float:
        """l_offset = l_max / 2 (m): each muscle's stroke at θ = 0 (Meng2015 eq. 1)."""
        return 0.5 * self.max_contraction * self.muscle_length

    @property
    def tendon_offset(self) -> float:
        """PAM length = tendon length - offset (m); the model's fixed tendons are +r_p θ (1) and -r_p θ (2)."""
        return -(self.muscle_length - self.offset_stroke)

    def strokes(self, theta) -> np.ndarray:
        """Contraction strokes (l1, l2) in m at hinge angle θ (rad), eq. 1-2; shape (..., 2)."""
        theta = np.asarray(theta, dtype=float)
        delta = self.pulley_radius * theta
        return np.stack([self.offset_stroke - delta, self.offset_stroke + delta], axis=-1)

    def angle(self, stroke_1) -> np.ndarray:
        """Hinge angle θ (rad) from muscle 1's stroke (m), eq. 2."""
        return (self.offset_stroke - np.asarray(stroke_1)) / self.pulley_radius

    def torque(self, force_1, force_2) -> np.ndarray:
        """Net muscle torque on the hand (N m, + flexion) from the wire forces (N), eq. 3."""
        return self.pulley_radius * (np.asarray(force_2) - np.asarray(force_1))

    def force_law(self, n: int = 1) -> FestoDMSP:
        """The DMSP-20 force law of n muscles (the env simulates 2; the baseline's rig measures 1)."""
        return FestoDMSP(
            np.full(n, self.muscle_length),
            self.theoretical_force,
            self.max_pressure,
            self.max_contraction,
            self.free_contraction_scale,
        )


# fields of WristOrthosis that may be 0 (the others must be > 0)
_MAY_BE_ZERO = frozenset(
    {
        "volume_growth",
        "hysteresis",
        "reservoir_volume",
        "friction_torque",
        "kp",
        "kd",
        "angle_noise_deg",
        "velocity_noise_deg_s",
        "force_noise",
        "pressure_noise",
    }
)


@dataclass(frozen=True)
class PatientHand:
    """Ranges of the patient's hand about the wrist's flexion-extension axis, drawn per episode.

    A draw picks an impairment s in `impairment` and scales the passive stiffness from the healthy
    range by 1 + s (stiffness_factor - 1), and the spastic (velocity-dependent) torque by s.
    Ranges are (low, high) pairs; every value is validated (ValueError naming it and its range).
    """

    # kg m^2, hand about the wrist; assumed: around Charles & Hogan 2011 (J Biomech) FE inertia
    inertia: tuple = (2.5e-3, 4.5e-3)
    # N m/rad, healthy passive FE stiffness; Formica et al. 2012 (J Neurophysiol) report ~0.8
    stiffness: tuple = (0.5, 1.2)
    stiffness_factor: float = 4.0  # assumed: an impaired (spastic, contracted) wrist up to 4x stiffer (Meng2015 §I)
    damping: tuple = (0.02, 0.05)  # N m s/rad, assumed: around Charles & Hogan 2011's ~0.03
    spastic_gain: float = 0.5  # N m s/rad at s = 1, assumed: velocity-dependent reflex torque (Lance 1980 definition)
    spastic_threshold: float = 5.0 * DEG  # rad/s, assumed: stretch-reflex speed threshold
    impairment: tuple = (0.0, 1.0)  # assumed: from healthy (0) to severely impaired (1)

    def __post_init__(self):
        check_range_pair("PatientHand.inertia (kg m^2)", self.inertia)
        check_range_pair("PatientHand.stiffness (N m/rad)", self.stiffness)
        check_range_pair("PatientHand.damping (N m s/rad)", self.damping)
        check_range_pair("PatientHand.impairment", self.impairment, 0.0, 1.0)
        # Meng2015 §I: impaired wrists "show an increased spasticity and stiffness"
        in_range("PatientHand.stiffness_factor", self.stiffness_factor, 1.0)
        non_negative("PatientHand.spastic_gain (N m s/rad)", self.spastic_gain)
        non_negative("PatientHand.spastic_threshold (rad/s)", self.spastic_threshold)

    def draw(self, rng: np.random.Generator) -> dict[str, float]:
        """One patient: impairment, inertia, stiffness, damping, spastic gain and threshold (SI)."""
        s = rng.uniform(*self.impairment)
        return {
            "impairment": s,
            "inertia": rng.uniform(*self.inertia),
            "stiffness": rng.uniform(*self.stiffness) * (1.0 + s * (self.stiffness_factor - 1.0)),
            "damping": rng.uniform(*self.damping),
            "spastic_gain": s * self.spastic_gain,
            "spastic_threshold": self.spastic_threshold,
        }


HAND_FIELDS = ("impairment", "inertia", "stiffness", "damping", "spastic_gain", "spastic_threshold")


def spastic_torque(velocity, gain, threshold):
    """Resistive torque (N m) of spasticity: -gain (|ω| - threshold) sign(ω) above the threshold;
    elementwise (velocity in rad/s, gain in N m s/rad, threshold in rad/s)."""
    excess = np.maximum(np.abs(velocity) - threshold, 0.0)
    # -gain excess sign(ω) with one operation less: the same values (a zero's sign aside, at ω = 0)
    return np.copysign(gain * excess, -velocity)


class SafeTrajectoryPlanner:
    """Torque-sensitive reference of Meng2015 §IV, eq. 10-11, one per world.

    The desired angle integrates a speed v of magnitude v_max, damped near a limit:
    D = min((θ_max - θ) / k_θ, (τ_max - τ) / k_τ), v = v_max D^k_d for D < 1, with θ the desired
    angle and τ the measured torque, both taken in the direction of motion (mirrored for the lower
    limit). Where D reaches 0 (a limit) the direction reverses at full speed.

    State (W,) each: `angle` (rad), `direction` (±1), `speed` (rad/s).
    """

    def __init__(
        self,
        angle_limit: float,
        v_max: float,
        k_theta: float,
        torque_limit: float,
        k_tau: float,
        k_d: float,
        worlds: int = 1,
    ):
        self.angle_limit = float(positive("angle_limit (rad)", angle_limit))
        self.v_max = float(positive("v_max (rad/s)", v_max))
        self.k_theta = float(positive("k_theta (rad)", k_theta))
        self.torque_limit = float(positive("torque_limit (N m)", torque_limit))
        self.k_tau = float(positive("k_tau (N m)", k_tau))
        self.k_d = float(positive("k_d", k_d))
        self.worlds = count("worlds", worlds)
        self.angle, self.direction, self.speed = np.zeros(self.worlds), np.ones(self.worlds), np.zeros(self.worlds)

    @classmethod
    def from_robot(cls, robot: "WristOrthosis | None" = None, worlds: int = 1, **overrides) -> "SafeTrajectoryPlanner":
        robot = robot or ROBOT
        args = dict(
            angle_limit=robot.angle_limit_deg * DEG,
            v_max=robot.v_max_deg_s * DEG,
            k_theta=robot.k_theta_deg * DEG,
            torque_limit=robot.torque_limit,
            k_tau=robot.k_tau,
            k_d=robot.k_d,
        )
        return cls(**{**args, **overrides}, worlds=worlds)

    def reset(self, ids=None, angle=0.0, direction=1) -> None:
        """Restart worlds `ids` (sorted ints, None: all) at `angle` (rad) moving in `direction`
        (sign taken; >= 0 is +1), each a scalar or one value per reset world."""
        ids = world_ids(ids, self.worlds)
        limit = self.angle_limit
        self.angle[ids] = in_range("angle (rad)", angle, -limit, limit, shape=(ids.size,))
        self.direction[ids] = np.where(np.broadcast_to(direction, (ids.size,)) >= 0, 1.0, -1.0)
        self.speed[ids] = 0.0

    def damping(self, torque) -> np.ndarray:
        """D of eq. 10 (W,) in each world's direction of motion, at measured torques (N m)."""
        angle_room = self.angle_limit - self.direction * self.angle
        torque_room = self.torque_limit - self.direction * np.asarray(torque, dtype=float)
        return np.minimum(angle_room / self.k_theta, torque_room / self.k_tau)

    def step(self, dt: float, torque) -> tuple[np.ndarray, np.ndarray]:
        """Advance every world by dt (s) given its measured torque (N m, (W,) or scalar); return
        the desired angles (rad) and speeds (rad/s), (W,) each (copies)."""
        d = self.damping(torque)
        limit = d <= 0.0
        if np.count_nonzero(limit):
            self.direction = np.where(limit, -self.direction, self.direction)
            d = np.where(limit, self.damping(torque), d)
        factor = np.where(d >= 1.0, 1.0, np.maximum(d, 0.0) ** self.k_d)
        self.speed = self.direction * self.v_max * factor
        # np.clip's values by two ufunc calls (np.clip's Python dispatch costs more than both)
        self.angle = np.minimum(np.maximum(self.angle + self.speed * dt, -self.angle_limit), self.angle_limit)
        return self.angle.copy(), self.speed.copy()


class PressureLoop:
    """The closed-loop pressure control of Meng2015 §III-D through the linearization of eq. 8, for
    n muscles in each of W worlds.

    Per muscle, e = p_d - p (bar), S = sat(K_P e + K_D Δe) (eq. 9, Δe per control tick, 0 at a
    world's first tick), and the duty cycles invert eq. 8 so the flow is linear in S: for S > 0
    the inlet opens with τ_in = S sqrt(Δp_ref / (p_S - p)), for S < 0 the exhaust with
    τ_ex = -S sqrt(Δp_ref / p); the saturation keeps both duties in [0, 1] (the linearization's
    input limits). `error` (W, n) is the last tick's p_d - p (Pa).
    """

    def __init__(self, n: int, kp: float, kd: float, supply_pressure: float, linear_dp: float, worlds: int = 1):
        self.n = count("n (number of muscles)", n)
        self.worlds = count("worlds", worlds)
        self.kp = float(non_negative("kp (per bar)", kp))
        self.kd = float(non_negative("kd (per bar and tick)", kd))
        self.supply_pressure = float(positive("supply_pressure (Pa)", supply_pressure))
        self.linear_dp = float(positive("linear_dp (Pa)", linear_dp))
        shape = (self.worlds, self.n)
        self._last_error, self.error = np.zeros(shape), np.zeros(shape)
        self._ticked = np.zeros(self.worlds, bool)

    @classmethod
    def from_robot(
        cls, robot: "WristOrthosis | None" = None, n: int = 2, worlds: int = 1, **overrides
    ) -> "PressureLoop":
        robot = robot or ROBOT
        args = dict(kp=robot.kp, kd=robot.kd, supply_pressure=robot.supply_pressure, linear_dp=robot.linear_dp)
        return cls(n, **{**args, **overrides}, worlds=worlds)

    def reset(self, ids=None) -> None:
        """Restart worlds `ids` (sorted ints, None: all): no derivative at their next tick."""
        ids = world_ids(ids, self.worlds)
        self._ticked[ids] = False
        self._last_error[ids] = 0.0
        self.error[ids] = 0.0

    def duties(self, target, measured) -> tuple[np.ndarray, np.ndarray]:
        """One tick of every world: inlet and exhaust duty cycles in [0, 1], (W, n) each, for
        target and measured gauge pressures (Pa, broadcast to (W, n))."""
        shape = (self.worlds, self.n)
        target = np.broadcast_to(np.asarray(target, dtype=float), shape)
        measured = np.broadcast_to(np.asarray(measured, dtype=float), shape)
        error = (target - measured) / BAR
        change = np.where(self._ticked[:, None], error - self._last_error, 0.0)
        self._last_error, self.error = error, target - measured
        self._ticked[:] = True
        command = np.clip(self.kp * error + self.kd * change, -1.0, 1.0)
        inlet_dp = np.maximum(self.supply_pressure - measured, 1.0)
        exhaust_dp = np.maximum(measured, 1.0)
        inlet = np.clip(np.maximum(command, 0.0) * np.sqrt(self.linear_dp / inlet_dp), 0.0, 1.0)
        exhaust = np.clip(np.maximum(-command, 0.0) * np.sqrt(self.linear_dp / exhaust_dp), 0.0, 1.0)
        return inlet, exhaust


ROBOT = WristOrthosis()
PATIENT = PatientHand()
