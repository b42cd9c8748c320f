"""The PAM identification rig of Li2025 §4.2 and its self-made muscle."""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SiliconePAM:
    """The self-made silicone-tube PAM of Li2025 (§3, §4). Its sizes and identified parameters are in
    the paper's supplement, which we lack: assumed values, chosen for about 30 % maximum contraction
    (Li2025 §3.1) and a force of a few hundred N at 0.5 MPa, as a muscle of a 12 kg biped needs."""

    rest_length: float = 0.20  # m, assumed: fits the 0.97 m biped's shank (Li2025 Fig. 3)
    radius: float = 0.010  # m, assumed: a 20 mm tube
    max_contraction: float = 0.30  # "about 30 %" (Li2025 §3.1)
    passive_stiffness: float = 300.0  # N/m, assumed: the silicone tube's elasticity (f_lp slope)
    passive_slack: float = 0.95  # assumed: the tube is slack below 95 % of its rest length
    # The bench muscle's "true" law (MuscleBench-v2), one that `pam_envs.identify` does not fit: Chou's
    # law with Tondu and Lopez's end correction k (as in Chandrapal2011 eq. 7.2) and Maxwell-slip
    # hysteresis (Chandrapal2011 §7.3.3).
    # assumed: k = 1.25, a moderate end correction (k = 1 is Chou's ideal cylinder); the braid
    # angle then gives the ~30 % maximum contraction of Li2025 §3.1
    end_factor: float = 1.25
    # N, assumed: loop half-width 2 % of the muscle's 464 N at 0.6 MPa and rest length, near the
    # 2.7 % (±40 N of 1500 N) WristOrthosis assumes for its DMSP-20
    hysteresis: float = 10.0

    def identified_parameters(self) -> dict:
        """(gain, a0, a1, c0, c1) of Li2025 eq. 12-13 for this muscle, in Pa and m.

        The active part is Chou's law (Chandrapal2011 eq. 7.2) written in length, with the braid angle that
        gives `max_contraction`, and a small asymmetry (second root of f_la at -1.2 l_min) as an
        identified polynomial would have; the passive part is the tube's elasticity.
        """
        l_min = self.rest_length * (1.0 - self.max_contraction)
        cos_a0 = 1.0 / (np.sqrt(3.0) * (1.0 - self.max_contraction))
        beta2 = 1.0 / (1.0 - cos_a0**2)
        root = -1.2 * l_min
        return {
            "gain": -np.pi * self.radius**2 * beta2 * (l_min / -root),  # N/Pa
            "a0": -(1.0 / root + 1.0 / l_min),  # 1/m
            "a1": 1.0 / (root * l_min),  # 1/m^2
            "c0": -self.passive_stiffness * self.passive_slack * self.rest_length,  # N
            "c1": self.passive_stiffness,  # N/m
        }

    @property
    def rest_volume(self) -> float:
        return np.pi * self.radius**2 * self.rest_length  # m^3


@dataclass(frozen=True)
class MuscleBench:
    """The rig: servo motor, Dyneema rope, load cell (Li2025 §4.2, Fig. 4A)."""

    sample_hz: float = 200.0  # Hz, "collect data at a frequency of 200 Hz" (Li2025 §4.2)
    initial_pressure: tuple = (0.1e6, 0.55e6)  # Pa gauge, "initial pressure ranging from 0.1 to 0.55 MPa"
    supply_pressure: float = 0.6e6  # Pa gauge, the robot's supply (Li2025 §3.2)
    preload: float = 8.0  # N, the rope is first stretched to about 8 N (Li2025 §4.2)
    stretch_rate: tuple = (0.005, 0.05)  # m/s, assumed: "different, randomly determined rates"
    rope_length: float = 0.10  # m, assumed: rope from the muscle to the servo's drum
    carriage_mass: float = 0.05  # kg, assumed: the rope's end on the servo drum
    regulator_time_constant: float = 0.05  # s, assumed: a small electro-pneumatic regulator (Chandrapal2011 eq. 7.3)
    tube_dead_volume: float = 5e-6  # m^3, assumed: 5 cm^3 of tubing
    pressure_noise: float = 2e3  # Pa, assumed: SMC PSE540 ±1 % FS of 1 MPa at 2 sigma
    length_noise: float = 2e-4  # m, assumed: encoder angle times drum radius
    force_noise: float = 1.0  # N, assumed: IMADA ZTA-500N ±0.2 % FS (500 N) at 1 sigma


MUSCLE = SiliconePAM()
BENCH = MuscleBench()


# --- Li2025 §4.3: an identified model tested on a suspended antagonistic joint ---
@dataclass(frozen=True)
class JointRig:
    """A suspended joint between two bench muscles (Li2025 §4.3: the knee or ankle of the robot
    held in the air, a flexor and an extensor PAM). All numbers assumed (the robot's are in the
    paper's supplement): a pulley, so each muscle's length changes by ∓ r θ; the hanging link is
    the shank and foot of the biped model (0.35 + 0.20 kg, `robots/biped.py`), the mass the
    paper's model neglects."""

    arm: float = 0.03  # m, assumed: pulley radius (the moment arm of both muscles)
    link_mass: float = 0.55  # kg, assumed: shank and foot
    link_com: float = 0.25  # m, assumed: joint to the link's centre of mass (it hangs down at θ = 0)
    damping: float = 0.5  # N m s/rad, assumed: bearing and rope friction, near critical for the link
    # rad: the range over which both muscles stay within 0.75-1.0 of their rest length, the
    # lengths the bench's identification stretched them to
    range: float = 0.8
    # Pa gauge, Li2025 §4.3: the flexor held at 0.15, 0.35 or 0.55 MPa, the extensor raised from
    # 0.1 to 0.6 MPa by 0.05 MPa every 0.1 s
    flexor_pressures: tuple = (0.15e6, 0.35e6, 0.55e6)
    extensor_steps: tuple = (0.1e6, 0.6e6, 0.05e6)  # first, last, increment
    step_s: float = 0.1  # s, each extensor pressure's duration
    settle_s: float = 0.5  # s, assumed: the extensor's first pressure held before the staircase
    encoder_noise: float = 0.002  # rad, assumed (as the biped's encoders)

    @property
    def mid_length(self) -> float:
        """m, both muscles' length at θ = 0: the middle of 0.75-1.0 of the rest length."""
        return 0.875 * MUSCLE.rest_length

    def lengths(self, theta):
        """(flexor, extensor) lengths (m) at joint angle θ (rad, > 0 flexion), (..., 2)."""
        theta = np.asarray(theta, dtype=float)[..., None]
        return self.mid_length + np.array([-self.arm, self.arm]) * theta

    def extensor_staircase(self) -> np.ndarray:
        """The extensor's pressures (Pa), one per `step_s` (Li2025 §4.3: 0.1 to 0.6 MPa by 0.05)."""
        first, last, increment = self.extensor_steps
        return first + increment * np.arange(int(round((last - first) / increment)) + 1)

    @property
    def seconds(self) -> float:
        """s, one run: the settling, then the staircase."""
        return self.settle_s + self.step_s * self.extensor_staircase().size


RIG = JointRig()
