"""The 2-DOF straight-fiber PAM leg of Tomori2018 (§2-3, Table 1) and its geometry.

Angles in rad. θ2 is the knee's relative angle (the shank turns further back by θ2). The paper's
text does not say from where θ1 is measured (its Fig. 4 does; the text copy lacks it), so the
convention is a parameter, `CyclicLeg.hip_angle_from`:

  - "horizontal": θ1 is the thigh's angle below the forward horizontal at the hip;
  - "vertical": θ1 is the thigh's angle forward of the downward vertical (the thigh points
    φ = 90° - θ1 below the forward horizontal, and a larger θ1 raises it forward).

With φ the thigh's angle below the forward horizontal (φ = θ1 or 90° - θ1), the tip, in the
sagittal plane with the hip at the origin (x forward, y up, m):

    x = l2 cos φ + l3 cos(φ + θ2),   y = -(l2 sin φ + l3 sin(φ + θ2))

Both conventions share the knee and Table 1's ranges (θ1 40-80°, θ2 50-90°); the vertical one
holds the thigh 10-50° below the horizontal instead of 40-80°, in front of the hip. The paper's
tip point [0, -600] mm (Tomori2018 Fig. 15) is the posture φ = 50.3°, θ2 = 79.4°: θ1 = 50.3°
inside Table 1's range when θ1 is measured from the horizontal, θ1 = 39.7° (0.3° outside) when
from the vertical (θ1 = 40°, θ2 = 80° gives [0, -597] mm).

Link 1 (355 mm) is the fixed frame above the hip that holds the hip muscles; links 2 and 3 are the
thigh and the shank.

`CyclicLeg` holds every number of the leg; the env builds the MuJoCo model's geometry (links,
pulleys, joint ranges, masses, tendons, the thigh's orientation) from it, so the MJCF holds none
of them.
"""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from pam_envs.pneumatics.checks import in_range, non_negative, positive

PAM_NAMES = ("pam_11", "pam_12", "pam_21", "pam_22")  # PAM_ij: joint i; j = 1 raises θi, j = 2 lowers it
JOINT_NAMES = ("hip", "knee")
PAM_JOINT = np.array([0, 0, 1, 1])  # joint of each PAM (hip, hip, knee, knee)
PAM_SIGN = np.array([-1.0, 1.0, -1.0, 1.0])  # PAM_i1's tendon shortens as θi grows, PAM_i2's lengthens
TASKS = ("large", "horizontal", "vertical")
G = 9.81  # m/s², gravity of the MJCF scene (assets/cyclic_leg.xml)
HIP_ANGLE_FROM = ("horizontal", "vertical")  # where θ1 is measured from (see the module docstring)


@dataclass(frozen=True)
class CyclicLeg:
    """Numbers of the leg, its muscles, valves and trial."""

    # links and joints
    hip_angle_from: str = "vertical"  # assumed, one of HIP_ANGLE_FROM: θ1 forward of the downward
    # vertical. Tomori2018's text does not define it (its Fig. 4 does); with it the 0.5 kg tip load
    # lowers the GA's f1 and f2 as in Fig. 22, which the horizontal reading does not for f2
    # (docs/results/cyclic_leg.md, "Where θ1 is measured from")
    frame_length: float = 0.355  # m, link 1 (Tomori2018 Table 1)
    thigh_length: float = 0.390  # m, link 2 (Tomori2018 Table 1)
    shank_length: float = 0.390  # m, link 3 (Tomori2018 Table 1)
    hip_range: tuple = (np.radians(40.0), np.radians(80.0))  # rad, θ1 range 40-80° (Tomori2018 Table 1)
    knee_range: tuple = (np.radians(50.0), np.radians(90.0))  # rad, θ2 range 50-90° (Tomori2018 Table 1)
    total_mass: float = 0.886  # kg, weight of the robot (Tomori2018 Table 1)
    frame_mass: float = 0.300  # kg, assumed: fixed frame, hip pulley and hip PAMs (does not move)
    thigh_mass: float = 0.366  # kg, assumed: thigh link 0.250 + its two knee PAMs 2 x 0.058
    shank_mass: float = 0.220  # kg, assumed: the rest of 0.886 kg
    thigh_inertia: tuple = (0.0001, 0.00465, 0.00465)  # kg m², assumed: principal moments about the
    # thigh's centre of mass (at mid length), about m l² / 12 across the link
    shank_inertia: tuple = (0.00005, 0.00279, 0.00279)  # kg m², assumed: the same for the shank
    stop_solref: tuple = (0.02, 1.0)  # s, 1: (time constant, damping ratio) of the joints' end
    # stops, assumed: MuJoCo's default, a critically damped (inelastic) stop; the paper's stops are
    # not described. A ratio of 0.1 (a bouncy stop) changes the learned f little (docs/results)
    joint_damping: float = 0.05  # N m s/rad, assumed: ball bearings and belt only (the muscles'
    # loss is `pam_damping`)
    pulley_radius: float = 0.025  # m, assumed (not in Tomori2018): a ±20° half range moves each PAM by
    # ±8.7 mm (4.2 % of l0), which keeps the stretched PAM shorter than its fibres at `pretension`
    # and swings the joint over about 3/4 of its range when one PAM is high and the other low
    pretension: float = 0.06  # assumed: contraction of both PAMs of a joint at mid range (the belt
    # is set below the 11.6 % free contraction at P_l: with both low the joint is held, but softly)
    tip_load_radius: float = 0.03  # m, assumed: the 0.5 kg load (Tomori2018 §5.3) as a 3 cm sphere
    hip_height: float = 0.9  # m, assumed: the stand holds the hip this high above the floor

    # straight-fiber PAM (Tomori2018 §2, Fig. 2)
    pam_rest_length: float = 0.210  # m, initial length l0 (Tomori2018 §2)
    pam_inner_diameter: float = 0.011  # m, d (Tomori2018 §2)
    pam_outer_diameter: float = 0.015  # m, D (Tomori2018 §2)
    pam_mass: float = 0.058  # kg (Tomori2018 §2)
    pam_segments: int = 5  # assumed: 4 rings hold the fibres, so the tube bulges in 5 lobes of
    # about 3 cm diameter (a single 210 mm lobe would reach 6 cm at 4 % contraction)
    rubber_modulus: float = 0.3e6  # Pa, assumed: latex hoop modulus; gives free contractions of
    # 11.6 % at P_l, 24.6 % at P_h and 35 % at 0.2 MPa (more than a McKibben muscle, Tomori2018 §2)
    pam_damping: float = 1570.0  # N s/m, assumed: 1.57 N s/mm, the lower of the damping coefficients
    # measured on a commercial PAM (Serres et al. 2009, three-element model: 1.57 relaxing, 2.90
    # contracting); none is published for the SFPAM. 2 r² B = 2.0 N m s/rad per joint: the hip's
    # damping ratio is about 1.4 without load, 0.6 with the 0.5 kg load (docs/results/cyclic_leg.md)

    # valves: a 2-input solenoid valve per PAM between two regulators (Tomori2018 §3, Fig. 5)
    p_high: float = 0.105e6  # Pa gauge, P_h of the example (Tomori2018 Fig. 7)
    p_low: float = 0.065e6  # Pa gauge, P_l of the example (Tomori2018 Fig. 7)
    valve_area: float = 1.0e-6  # m², assumed: effective orifice of the CKD solenoid valve and tube
    valve_switching_time: float = 0.01  # s, assumed: response of a small solenoid valve
    dead_volume: float = 10e-6  # m³, assumed: 10 cm³ of tube between valve and PAM

    # sensing and rates
    potentiometer_noise: float = np.radians(0.1)  # rad, assumed: 1 sigma of a rotary potentiometer
    pressure_noise: float = 1e3  # Pa, assumed: 1 sigma; the paper reads no pressures (Fig. 5)
    physics_dt: float = 0.001  # s, assumed: stable for the ~9 Hz knee swing
    pneumatic_dt: float = 0.005  # s, assumed: chamber and valve step; f within 0.002 of 1 ms steps (measured)
    control_dt: float = 0.01  # s, assumed: 100 Hz DSP loop (Tomori2018 §3 gives no rate)
    episode_seconds: float = 15.0  # s, one trial (Tomori2018 §5.2)

    # evaluation (Tomori2018 eq. 4-6)
    weights: float = 0.5  # C1-C6, "all of the weight coefficients are set at 0.5" (Tomori2018 §5.1)

    def __post_init__(self):
        if self.hip_angle_from not in HIP_ANGLE_FROM:
            raise ValueError(f"hip_angle_from must be one of {HIP_ANGLE_FROM}, got {self.hip_angle_from!r}")
        for name in (
            "frame_length",
            "thigh_length",
            "shank_length",
            "thigh_mass",
            "shank_mass",
            "pulley_radius",
            "tip_load_radius",
            "hip_height",
            "pam_rest_length",
            "pam_inner_diameter",
            "rubber_modulus",
            "valve_area",
            "valve_switching_time",
            "physics_dt",
            "pneumatic_dt",
            "control_dt",
            "episode_seconds",
        ):
            positive(name, getattr(self, name))
        for name in (
            "frame_mass",
            "joint_damping",
            "pam_damping",
            "dead_volume",
            "potentiometer_noise",
            "pressure_noise",
            "p_low",
            "weights",
        ):
            non_negative(name, getattr(self, name))
        for name in ("thigh_inertia", "shank_inertia"):
            positive(name, getattr(self, name), n=3)
        positive("stop_solref", self.stop_solref, n=2)
        for name in ("hip_range", "knee_range"):
            low, high = in_range(name, getattr(self, name), -np.pi, np.pi, n=2)
            if not low < high:
                raise ValueError(f"{name} must be (low, high) with low < high, got {getattr(self, name)!r}")
        in_range("pretension", self.pretension, 0.0, 1.0, high_open=True)
        in_range("pam_outer_diameter", self.pam_outer_diameter, self.pam_inner_diameter, np.inf, low_open=True)
        in_range("p_high", self.p_high, self.p_low, np.inf, low_open=True)
        if int(self.pam_segments) != self.pam_segments or self.pam_segments < 1:
            raise ValueError(f"pam_segments must be an integer >= 1, got {self.pam_segments!r}")

    @property
    def pam_radius(self) -> float:
        return self.pam_inner_diameter / 2  # m, r0 of the bulge (end fittings)

    @property
    def pam_wall(self) -> float:
        return (self.pam_outer_diameter - self.pam_inner_diameter) / 2  # m, 2 mm

    @property
    def mid_angles(self) -> np.ndarray:
        """(θ1, θ2) at the middle of the ranges (rad): the neutral posture of equal pressures."""
        return np.array([np.mean(self.hip_range), np.mean(self.knee_range)])

    @property
    def hip_sign(self) -> float:
        """dφ/dθ1: +1 when θ1 is measured from the horizontal, -1 from the vertical (φ, the
        thigh's angle below the forward horizontal, falls as θ1 grows)."""
        return 1.0 if self.hip_angle_from == "horizontal" else -1.0

    def thigh_angle(self, theta1):
        """φ (rad): the thigh's angle below the forward horizontal at hip angle θ1 (rad)."""
        theta1 = np.asarray(theta1, float)
        return theta1 if self.hip_angle_from == "horizontal" else np.pi / 2 - theta1

    @property
    def pam_coefficients(self) -> np.ndarray:
        """m/rad, the fixed tendon of each PAM (order `PAM_NAMES`): d(length)/d(joint angle)."""
        return PAM_SIGN * self.pulley_radius

    @property
    def tendon_offsets(self) -> np.ndarray:
        """m, PAM length = tendon length - offset; each PAM is l0 (1 - pretension) long at the
        middle of the joint ranges."""
        return self.pam_coefficients * self.mid_angles[PAM_JOINT] - self.pam_rest_length * (1.0 - self.pretension)


LEG = CyclicLeg()


def tip_position(theta1, theta2, leg: CyclicLeg = LEG) -> np.ndarray:
    """Tip (x, y) in m, hip at the origin; angles in rad (θ1 as `leg.hip_angle_from` measures it);
    broadcasts (last axis: x, y)."""
    phi = leg.thigh_angle(theta1)
    shank = phi + np.asarray(theta2, float)
    x = leg.thigh_length * np.cos(phi) + leg.shank_length * np.cos(shank)
    y = -(leg.thigh_length * np.sin(phi) + leg.shank_length * np.sin(shank))
    tip = np.empty(np.shape(x) + (2,))  # np.stack([x, y], axis=-1) without its overhead per call
    tip[..., 0], tip[..., 1] = x, y
    return tip


def jacobian(theta1: float, theta2: float, leg: CyclicLeg = LEG) -> np.ndarray:
    """d(x, y)/d(θ1, θ2), shape (2, 2), m/rad."""
    phi = leg.thigh_angle(theta1)
    s1, c1 = np.sin(phi), np.cos(phi)
    s12, c12 = np.sin(phi + theta2), np.cos(phi + theta2)
    l2, l3, k = leg.thigh_length, leg.shank_length, leg.hip_sign
    return np.array([[k * (-l2 * s1 - l3 * s12), -l3 * s12], [k * (-l2 * c1 - l3 * c12), -l3 * c12]])


def inverse_kinematics(x: float, y: float, leg: CyclicLeg = LEG) -> np.ndarray:
    """(θ1, θ2) in rad of the tip at (x, y) m with the knee bent back (θ2 > 0)."""
    l2, l3 = leg.thigh_length, leg.shank_length
    cos2 = (x * x + y * y - l2 * l2 - l3 * l3) / (2 * l2 * l3)
    if not -1.0 <= cos2 <= 1.0:
        raise ValueError(f"tip ({x}, {y}) m is out of reach (distance must be <= {l2 + l3} m)")
    theta2 = np.arccos(cos2)
    phi = np.arctan2(-y, x) - np.arctan2(l3 * np.sin(theta2), l2 + l3 * np.cos(theta2))
    return np.array([leg.thigh_angle(phi), theta2])  # φ <-> θ1 is its own inverse


def gravity_torque(theta1, theta2, mass: float, leg: CyclicLeg = LEG) -> np.ndarray:
    """Torques (N m) about (θ1, θ2) of the gravity on a point mass `mass` (kg) at the tip (the
    tip load of Tomori2018 §5.3), g = `G` down: τ = Jᵀ (0, -m g); a positive torque
    drives the angle up."""
    return jacobian(theta1, theta2, leg).T @ np.array([0.0, -G * mass])


def manipulability_ellipse(theta1: float, theta2: float, leg: CyclicLeg = LEG):
    """Velocity manipulability ellipse of the tip: semi-axes (m/rad, descending) and their unit
    directions (columns), from J Jᵀ (the ellipse of tip velocities for unit joint speed,
    Tomori2018 Fig. 15)."""
    eigval, eigvec = np.linalg.eigh(jacobian(theta1, theta2, leg) @ jacobian(theta1, theta2, leg).T)
    order = np.argsort(eigval)[::-1]
    return np.sqrt(eigval[order]), eigvec[:, order]


@lru_cache(maxsize=8)
def max_widths(leg: CyclicLeg = LEG, samples: int = 401) -> tuple[float, float]:
    """X_max, Y_max (m): the mechanism's largest tip-trajectory widths over the joint ranges
    (Tomori2018 eq. 4-6), from forward kinematics on a grid of the (θ1, θ2) rectangle."""
    (h0, h1), (k0, k1) = leg.hip_range, leg.knee_range
    t1, t2 = np.meshgrid(np.linspace(h0, h1, samples), np.linspace(k0, k1, samples))
    tip = tip_position(t1, t2, leg)
    return float(np.ptp(tip[..., 0])), float(np.ptp(tip[..., 1]))


def evaluation(task: str, width_x, width_y, leg: CyclicLeg = LEG):
    """The paper's evaluation value f of a trajectory of widths X, Y (m), Tomori2018 eq. 4-6;
    broadcasts over arrays of widths (one per world):

    large (f1):      C X/X_max + C Y/Y_max
    horizontal (f2): C X/X_max + C (1 - Y/Y_max)
    vertical (f3):   C (1 - X/X_max) + C Y/Y_max
    """
    x_max, y_max = max_widths(leg)
    return evaluation_of_ratios(task, np.asarray(width_x) / x_max, np.asarray(width_y) / y_max, leg.weights)


def evaluation_of_ratios(task: str, u, v, weight: float):
    """f of Tomori2018 eq. 4-6 from u = X/X_max and v = Y/Y_max, all weights C = `weight`."""
    c = weight
    if task == "large":
        return c * u + c * v
    if task == "horizontal":
        return c * u + c * (1.0 - v)
    if task == "vertical":
        return c * (1.0 - u) + c * v
    raise ValueError(f"task must be one of {TASKS}, got {task!r}")
