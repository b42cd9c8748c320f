"""The SLIP-based musculoskeletal PAM biped of Li2025: its numbers, leg geometry and model.

Conventions (Li2025 §2.1, Fig. 1): the sagittal plane with x forward and y DOWN, origin at the
hip, angles positive clockwise in a side view with x to the right (from +x towards +y), the same
sense as a MuJoCo rotation about +y. Eq. 1 makes θ_K and θ_A the interior angles of the zigzag
leg at the knee and at the ankle, and θ_H the angle of the thigh below the body's forward axis.
The model's joints are offsets from a reference pose (`BipedParams.theta_*0`):
    θ_H = theta_h0 + q_hip      (q_hip > 0: extension, back swing, PAM #1)
    θ_K = theta_k0 - q_knee     (q_knee > 0: flexion, PAM #3)
    θ_A = theta_a0 + q_ankle    (q_ankle > 0: plantarflexion = extension, PAM #5)
A joint torque τ_j is positive in the direction of increasing paper angle θ_j.

PAMs (Li2025 §3.1): #1 hip back swing, #2 hip front swing, #3 knee flexion, #4 knee extension,
#5 ankle extension, #6 ankle flexion, per leg, straight between two attachment points, so the
MuJoCo spatial tendon has exactly the length and moment arm of Li2025 eq. 9; a rope (tendon
offset) links each PAM to its attachment, sized so the joint's range spans the PAM's contraction.

The model: `assets/biped_walk.xml` holds the floor, the body's root joints, the camera and the
experimenter's hold; `build_spec` adds the body, the legs with their PAM attachment sites, the
PAM tendons, the foot switches and the force plate's contact sensors, all from a `BipedParams`.
"""

import functools
from dataclasses import dataclass

import mujoco
import numpy as np

from pam_envs.assets import path as asset_path
from pam_envs.pneumatics.force_laws import IdentifiedPAM
from pam_envs.pneumatics.volume import BraidVolume

PAM_NAMES = ("hip_back", "hip_front", "knee_flex", "knee_ext", "ankle_ext", "ankle_flex")  # #1-#6
LEGS = ("left", "right")
JOINTS = ("hip", "knee", "ankle")
LINKS = ("thigh", "shank", "foot")  # the child link of each joint
PADS = ("toe", "heel")  # the contact pads of each foot
PAM_JOINT = (0, 0, 1, 1, 2, 2)  # joint index of each PAM #1-#6
PAM_JOINT_MASK = [np.array(PAM_JOINT) == j for j in range(3)]

# Joint ranges as offsets q (rad), Li2025 §3.1: hip 10° flexion / 10° extension, knee 50°
# flexion, ankle 30° plantarflexion / 15° dorsiflexion.
Q_RANGE = np.radians([[-10.0, 10.0], [0.0, 50.0], [-15.0, 30.0]])
# Li2025 Table 1: initial gauge pressures (Pa) of PAMs #1-#6, left leg (forward) then right (back)
TABLE1 = np.array([0.10, 0.50, 0.20, 0.20, 0.15, 0.30, 0.50, 0.10, 0.20, 0.15, 0.30, 0.30]) * 1e6


@dataclass(frozen=True)
class BipedParams:
    """All numbers of the robot, each with its source."""

    total_mass: float = 12.0  # kg, Li2025 §3.1
    height: float = 0.97  # m, Li2025 §3.1
    body_mass: float = 10.0  # kg, Li2025 §3.1: "10 kg concentrated near the hip joint"
    body_half_size: tuple = (0.09, 0.11, 0.07)  # m, assumed: a compact box (valves, board), x y z
    body_com_height: float = 0.06  # m, assumed: the body's centre above the hip, its top at 0.97 m
    hip_half_width: float = 0.07  # m, assumed: each hip joint beside the body's centre (no effect in the plane)
    # assumed: the remaining 2 kg split over the two legs, most in the thigh (PAM ends, joints)
    thigh_mass: float = 0.45  # kg, assumed (see above)
    shank_mass: float = 0.35  # kg, assumed
    foot_mass: float = 0.20  # kg, assumed
    pad_mass: float = 0.005  # kg, assumed: each toe and heel pad
    # Link lengths of eq. 1; the paper gives only the 0.97 m height and Fig. 1's zigzag shape:
    l1: float = 0.40  # m, assumed: thigh, hip to knee
    l2: float = 0.40  # m, assumed: shank, knee to ankle
    l3: float = 0.16  # m, assumed: foot, ankle to toe (the contact point p of eq. 1)
    link_radius: tuple = (0.012, 0.011, 0.006)  # m, assumed: thigh, shank and sole capsules (their inertia)
    # m, assumed: the heel pad in the foot's frame (x towards the toe, z normal to it): 45 mm
    # behind the ankle and level with the toe when the foot is pitched 24° toe down
    heel: tuple = (-0.01464, -0.077755)
    contact_radius: float = 0.015  # m, assumed: toe/heel pads
    switch_radius: float = 0.0195  # m, assumed: the touch switch's capsule from heel to toe, around the pads
    # (s, damping ratio) of the pads' solref, assumed: a soft rubber sole. With the floor's
    # default 0.02 s MuJoCo averages it to a 0.025 s contact, which lowers the touchdown
    # transient and the trailing toe's re-touches (docs/results/biped_walk.md)
    pad_solref: tuple = (0.03, 1.0)
    # Reference pose (q = 0) of the eq. 1 angles: the standing leg (knee flexed by stand_knee) is
    # 0.82 m from hip to toe, the height 0.97 m with the body on top.
    # rad, assumed: the hip range centred on the SLIP leg; from experiments/biped_walk_search.py
    # (docs/results/biped_walk.md)
    theta_h0: float = np.radians(71.354)
    # rad, assumed: the knee's extension stop (q_knee = 0), short of straight, so that the zigzag
    # leg's stance knee stays flexed (about 20°) and eq. 11 has its sign pattern (r_K < 0 < r_A);
    # a straight stance knee leaves eq. 11 without a root; same search
    theta_k0: float = np.radians(164.32)
    theta_a0: float = np.radians(89.32)  # rad: θ_K0 - 75°, the foot's angle to the thigh kept
    stand_knee: float = np.radians(20.0)  # rad, assumed: knee flexion when standing (as in stance)
    # PAM attachment points (x along the link, z normal to it, in the link's frame), both
    # relative to the joint the PAM spans: one point on the parent link, one on the child link.
    # assumed: chosen (small searches, docs/results/biped_walk.md) so that the two hip PAMs have
    # equal moment arms (about 45 mm: the stance and swing hips' torques on the body cancel), near
    # the standing pose the extensor moment arms exceed the flexors' (Li2025 Fig. 2B), and eq. 11
    # has its P_m6 root inside [0, 0.6 MPa] over part of the stance poses (the SLIP controller
    # needs a knee stiffer than the ankle).
    attach_parent: tuple = (
        (-0.06, 0.04),  # #1 hip back swing: body, behind and above the hip
        (0.04, 0.04),  # #2 hip front swing: body, in front of and above the hip
        (-0.094, -0.02),  # #3 knee flexion: thigh, back side
        (-0.296, 0.014),  # #4 knee extension: thigh, front side, near the hip
        (-0.256, 0.0),  # #5 ankle extension: shank, back side
        (-0.087, 0.006),  # #6 ankle flexion: shank, front side
    )
    attach_child: tuple = (
        (0.20, -0.03),  # #1 thigh, back side
        (0.20, 0.03),  # #2 thigh, front side
        (0.082, -0.022),  # #3 shank, back side
        (-0.037, 0.035),  # #4 shank, lever in front of the knee (patella-like)
        (-0.031, -0.006),  # #5 foot, heel lever behind the ankle
        (0.016, 0.025),  # #6 foot, instep
    )
    # Muscles: self-made silicone-tube McKibben PAMs, identified model eq. 12-13. The sizes are
    # in the paper's supplement (not available); assumed: tube radii per PAM, braid angle giving the
    # paper's ~30 % maximum contraction, a passive silicone stiffness.
    # m, assumed: #1-#6, Chou-equivalent tube radii (they set eq. 12's gain and the chamber
    # volume); the extensors (#4, #5) carry the body weight, so are thicker than the flexors; from
    # CMA-ES runs scored on steps, time walking, alternation, swing and stance durations, no flight,
    # the M of Fig. 10's stance force, walking under a 5 ms sensing delay, the share of stance
    # samples where eq. 11 has a root, a gait cycle of at least 1 s and Fig. 12's comparisons with
    # `slip_off` (experiments/biped_walk_search.py, docs/results/biped_walk.md)
    pam_radius: tuple = (0.0080131, 0.0080131, 0.014049, 0.016448, 0.033991, 0.013284)
    braid_angle: float = np.radians(34.4)  # rad, assumed: Chou ε_max = 1 - sqrt(β2/β1) = 0.30
    passive_stiffness: float = 300.0  # N/m, assumed: silicone tube (c1 of eq. 13), zero at rest length
    damping: float = 380.41  # N s/m, assumed: braid friction (eq. 12 has none, Li2025 §7); same search
    dead_volume: float = 15e-6  # m^3, assumed: tubing and valve manifold per muscle
    supply_pressure: float = 0.6e6  # Pa gauge, Li2025 §3.2
    # Rates, Li2025 §3.2
    sensing_hz: float = 200.0  # sensors and solenoid commands
    valve_hz: float = 60.0  # proportional-valve PID
    # Valves: per PAM a proportional valve in a PID loop and a 3-port solenoid valve (Li2025 §3.2).
    # assumed: orifice areas of small valves, the same solenoid on all 12 PAMs; the PID reaches
    # Table 3's pressures within 200 ms (Li2025 §5.2.3; the hip PAMs keep a ±10 % ripple at 60 Hz)
    # m^2 per PAM #1-#6, assumed (see above): 5 mm^2, and a larger valve on the ankle extensor #5,
    # whose chamber is the largest (5 mm^2 takes #5 0.28 s to Table 3's pressure; same search,
    # within 2x the solenoid)
    prop_area: tuple = (5.0e-6, 5.0e-6, 5.0e-6, 5.0e-6, 6.7518e-6, 5.0e-6)
    # the PID gains per m^3 of chamber (loop gain ~ kp area / volume, so every PAM's loop responds
    # alike): 2e-5 /Pa and 5e-5 /(Pa s) on a 50 cm^3 chamber
    prop_kp_per_volume: float = 0.4  # 1/(Pa m^3), assumed (see above)
    prop_ki_per_volume: float = 1.0  # 1/(Pa s m^3), assumed
    # m^2, assumed: a small 3-port valve, "rapid and dynamic" (Li2025 §3.2); same search
    solenoid_area: float = 3.5924e-6
    solenoid_switching: float = 0.005  # s, assumed: solenoid switching delay
    # Foot switches (Li2025 §5.2: switch-type touch sensors), assumed thresholds and debouncing
    switch_on: float = 2.0  # N, assumed
    switch_off: float = 0.5  # N, assumed
    switch_debounce: int = 3  # samples (15 ms at 200 Hz), assumed
    # Sensor noise (standard deviations), assumed: encoders, pressure sensors (PSE540-like), IMU
    encoder_noise: float = 0.002  # rad
    joint_rate_noise: float = 0.02  # rad/s
    pressure_noise: float = 2e3  # Pa
    pitch_noise: float = 0.005  # rad
    pitch_rate_noise: float = 0.02  # rad/s
    velocity_noise: float = 0.02  # m/s
    fall_height: float = 0.55  # m, assumed: body lower than this is a fall
    fall_pitch: float = np.radians(45.0)  # rad, assumed: body pitched more than this is a fall
    joint_damping: float = 0.29  # N m s/rad, assumed: bearing and rope friction; same search
    # contraction of each PAM #1-#6 at the end of its joint's range, assumed: the knee and ankle
    # PAMs about 28 % (~30 %, Li2025 §3.1: it "primarily determines the joint mobility ranges";
    # the knee and ankle extensors' 29.6 / 31.4 % from the searches: #5 past the braid's 30 %, so
    # it goes slack just before the plantarflexion stop); the hip PAMs are long (rest lengths
    # 0.094 / 0.11 m, with ropes to their attachments), so the hip range takes only 15.2 % of their
    # contraction: they keep their force at the range ends (Table 1 holds the front leg forward)
    # and their spring is soft (K ~ r^2 / l0); same search
    range_contraction: tuple = (0.15223, 0.15223, 0.28, 0.29558, 0.31409, 0.28)
    # m, assumed: the hands hold the body this far below the height where the back (right) foot
    # just touches in the start pose, so that foot is loaded and the front one in the air (Li2025
    # §5.1); a press that lands the front foot at once makes the robot fall backwards; same search
    hold_press: float = 0.0034393

    @property
    def leg_lengths(self) -> tuple[float, float, float]:
        return self.l1, self.l2, self.l3

    @property
    def reference_angles(self) -> tuple[float, float, float]:
        """rad: each link's rotation (about +y) from its parent's frame at q = 0: the thigh from
        the body, the shank from the thigh, the foot from the shank."""
        return self.theta_h0, np.pi - self.theta_k0, self.theta_a0 - np.pi


PARAMS = BipedParams()


# --- kinematics (Li2025 eq. 1-3) ----------------------------------------------------------------
def paper_angles(q, params: BipedParams = PARAMS):
    """(θ_H, θ_K, θ_A) of eq. 1 from joint offsets q = (q_hip, q_knee, q_ankle) (rad), (..., 3)."""
    q = np.asarray(q, dtype=float)
    return (params.theta_h0 + q[..., 0], params.theta_k0 - q[..., 1], params.theta_a0 + q[..., 2])


def foot_position(theta_h, theta_k, theta_a, params: BipedParams = PARAMS) -> np.ndarray:
    """Toe p = [p_x, p_y] (m) from the hip, x forward, y down (Li2025 eq. 1), (..., 2)."""
    l1, l2, l3 = params.leg_lengths
    phi2, phi3 = theta_k - theta_h, theta_a - theta_k + theta_h
    return np.stack(
        [
            l1 * np.cos(theta_h) - l2 * np.cos(phi2) + l3 * np.cos(phi3),
            l1 * np.sin(theta_h) + l2 * np.sin(phi2) + l3 * np.sin(phi3),
        ],
        axis=-1,
    )


def jacobian(theta_h, theta_k, theta_a, params: BipedParams = PARAMS) -> np.ndarray:
    """J = dp/d[θ_K, θ_A] (m/rad), (..., 2, 2) (Li2025 eq. 2)."""
    _, l2, l3 = params.leg_lengths
    phi2, phi3 = theta_k - theta_h, theta_a - theta_k + theta_h
    s2, c2, s3, c3 = np.sin(phi2), np.cos(phi2), np.sin(phi3), np.cos(phi3)
    return np.stack(
        [np.stack([l2 * s2 + l3 * s3, -l3 * s3], axis=-1), np.stack([l2 * c2 - l3 * c3, l3 * c3], axis=-1)], axis=-2
    )


# --- muscle geometry (Li2025 eq. 9) -------------------------------------------------------------
def muscle_geometry(q, params: BipedParams = PARAMS):
    """Lengths l_m (m), dl_m/dq (m/rad) and d²l_m/dq² (m/rad²) of one leg's six PAMs at offsets q.

    Each PAM spans its joint straight between a point at distance d1 on the parent link and d2
    on the child link, θ_m the angle between them at the joint: l_m = sqrt(d1² + d2² -
    2 d1 d2 cos θ_m), moment arm a_m = dl_m/dθ_m = d1 d2 sin θ_m / l_m (Li2025 eq. 9). Works on
    q of shape (3,) or (..., 3).
    """
    q = np.asarray(q, dtype=float)
    reference = params.reference_angles
    rel = np.stack([reference[j] + q[..., j] for j in range(3)], axis=-1)[..., list(PAM_JOINT)]
    r1 = np.asarray(params.attach_parent, dtype=float)  # (6, 2), parent frame
    r2 = np.asarray(params.attach_child, dtype=float)  # (6, 2), child frame at rel = 0
    d1, d2 = np.hypot(r1[:, 0], r1[:, 1]), np.hypot(r2[:, 0], r2[:, 1])
    # a child rotation by +rel (about +y) turns its points clockwise in the (x, z) plane
    angle = np.arctan2(r2[:, 1], r2[:, 0]) - rel - np.arctan2(r1[:, 1], r1[:, 0])
    theta_m = np.abs(np.angle(np.exp(1j * angle)))  # in [0, π]
    dtheta_dq = -np.sign(np.angle(np.exp(1j * angle)))
    length = np.sqrt(d1**2 + d2**2 - 2 * d1 * d2 * np.cos(theta_m))
    arm = d1 * d2 * np.sin(theta_m) / length  # eq. 9
    curvature = (d1 * d2 * np.cos(theta_m) - arm**2) / length
    return length, arm * dtheta_dq, curvature


@functools.lru_cache(maxsize=64)
def _tendon_range(params: BipedParams) -> tuple[np.ndarray, np.ndarray]:
    """Shortest and longest length (m) of each PAM tendon of a leg over its joint's range (read-only)."""
    t = np.linspace(0.0, 1.0, 51)[:, None]
    q = Q_RANGE[:, 0] + t * (Q_RANGE[:, 1] - Q_RANGE[:, 0])  # (51, 3): each joint over its range
    lengths = muscle_geometry(q, params)[0]
    shortest, longest = lengths.min(axis=0), lengths.max(axis=0)
    shortest.flags.writeable = longest.flags.writeable = False
    return shortest, longest


def rest_lengths(params: BipedParams = PARAMS) -> np.ndarray:
    """Relaxed length of each PAM of a leg (m), so that its joint's range takes it from rest to
    its `range_contraction` (Li2025 §3.1: about 30 % maximum contraction "primarily determines
    the joint mobility ranges"; the long hip PAMs use less of it)."""
    shortest, longest = _tendon_range(params)
    return (longest - shortest) / np.asarray(params.range_contraction)


def tendon_offsets(params: BipedParams = PARAMS) -> np.ndarray:
    """Rope between each PAM and its attachment (m): PAM length = tendon length - offset; the
    PAM is at rest length with its joint at the end of the range that stretches it."""
    return _tendon_range(params)[1] - rest_lengths(params)


def force_law(params: BipedParams = PARAMS, legs: int = 1) -> IdentifiedPAM:
    """The identified PAM model (Li2025 eq. 12-13) of `legs` legs' muscles, in PAM_NAMES order.

    The supplement's fitted parameters are not available; the assumed tube (radius, braid angle)
    sets them to Chou's law, which eq. 12-13 contains: F0 = -π r0² β2, a0 = 0, a1 = -1/l_min²,
    l_min = l0 sqrt(β2/β1) (30 % contraction), plus the silicone's passive term c0 + c1 l
    (zero at rest length).
    """
    l0 = np.tile(rest_lengths(params), legs)
    beta1 = 3.0 / np.tan(params.braid_angle) ** 2
    beta2 = 1.0 / np.sin(params.braid_angle) ** 2
    l_min = l0 * np.sqrt(beta2 / beta1)
    radius = np.tile(params.pam_radius, legs)
    return IdentifiedPAM(
        rest_length=l0,
        gain=-np.pi * radius**2 * beta2,
        a0=0.0,
        a1=-1.0 / l_min**2,
        c0=-params.passive_stiffness * l0,
        c1=params.passive_stiffness,
    )


def volume_law(params: BipedParams = PARAMS, legs: int = 1) -> BraidVolume:
    """Chamber volume of each PAM (m^3) from its braid (same tube as `force_law`)."""
    return BraidVolume(np.tile(rest_lengths(params), legs), np.tile(params.pam_radius, legs), params.braid_angle)


def start_pose(params: BipedParams = PARAMS) -> np.ndarray:
    """Joint offsets (rad) of the trials' start (Li2025 §5.1), (2, 3), left leg then right: the
    left leg forward in the air, the right leg back on the ground, body upright; the hips at their
    limits, the knees and ankles where Table 1's pressures balance (`equilibrium`, Li2025 §4.3)."""
    law = force_law(params)
    return np.array(
        [equilibrium(TABLE1[:6], Q_RANGE[0, 0], law, params), equilibrium(TABLE1[6:], Q_RANGE[0, 1], law, params)]
    )


# --- the model (Li2025 §3, Fig. 3A) --------------------------------------------------------------
LEG_RGBA = {"left": (0.55, 0.6, 0.7, 1.0), "right": (0.45, 0.5, 0.6, 1.0)}  # the far leg darker


def _about_y(angle: float) -> list[float]:
    """Quaternion of a rotation by `angle` (rad) about +y."""
    return [float(np.cos(angle / 2)), 0.0, float(np.sin(angle / 2)), 0.0]


def _site_pos(point, offset: float = 0.0, side: float = 0.0) -> list[float]:
    """A PAM attachment (x, z) in its link's frame, `offset` along the link (the joint's place on
    the parent link), `side` across it (the hip's place beside the body's centre)."""
    return [offset + point[0], side, point[1]]


def _add_leg(spec: mujoco.MjSpec, torso: mujoco.MjsBody, leg: str, side: float, params: BipedParams) -> None:
    """One leg: thigh, shank and foot with their joints, links, pads, toe site, switch site and
    PAM attachment sites, hanging from the body at `side` (+1 left, -1 right) × hip_half_width."""
    pam_site, rgba, hip = spec.find_default("pam"), LEG_RGBA[leg], side * params.hip_half_width
    for i, (name, joint) in enumerate(zip(PAM_NAMES, PAM_JOINT)):
        if joint == 0:  # the hip PAMs' body ends
            torso.add_site(pam_site, name=f"{name}_{leg}_a", pos=_site_pos(params.attach_parent[i], side=hip))
    parent = torso
    masses = (params.thigh_mass, params.shank_mass, params.foot_mass)
    for j, (link, joint_name) in enumerate(zip(LINKS, JOINTS)):
        pos = [0.0, hip, 0.0] if j == 0 else [params.leg_lengths[j - 1], 0.0, 0.0]
        body = parent.add_body(name=f"{link}_{leg}", pos=pos, quat=_about_y(params.reference_angles[j]))
        body.add_joint(name=f"{joint_name}_{leg}", range=Q_RANGE[j], damping=params.joint_damping)
        if link == "foot":
            heel, toe = [params.heel[0], 0.0, params.heel[1]], [params.l3, 0.0, 0.0]
            body.add_geom(
                name=f"sole_{leg}",
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                fromto=heel + toe,
                size=[params.link_radius[j], 0, 0],
                mass=masses[j],
                rgba=rgba,
            )
            for pad, at in zip(PADS, (toe, heel)):
                body.add_geom(
                    spec.find_default("pad"),
                    name=f"{pad}_{leg}",
                    pos=at,
                    size=[params.contact_radius, 0, 0],
                    solref=params.pad_solref,
                    mass=params.pad_mass,
                )
            body.add_site(name=f"toe_{leg}", pos=toe).size[0] = 0.004
            body.add_site(
                name=f"switch_{leg}", type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=heel + toe, rgba=[0, 0, 0, 0]
            ).size[0] = params.switch_radius
        else:
            body.add_geom(
                name=f"{link}_{leg}",
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                fromto=[0, 0, 0, params.leg_lengths[j], 0, 0],
                size=[params.link_radius[j], 0, 0],
                mass=masses[j],
                rgba=rgba,
            )
        for i, (name, joint) in enumerate(zip(PAM_NAMES, PAM_JOINT)):
            if joint == j:  # the child ends of joint j's PAMs
                body.add_site(pam_site, name=f"{name}_{leg}_b", pos=_site_pos(params.attach_child[i]))
            elif joint == j + 1:  # the parent ends of the next joint's PAMs, at its far end
                body.add_site(
                    pam_site,
                    name=f"{name}_{leg}_a",
                    pos=_site_pos(params.attach_parent[i], offset=params.leg_lengths[j]),
                )
        parent = body


def build_spec(params: BipedParams = PARAMS) -> mujoco.MjSpec:
    """The biped's MjSpec: the asset's floor, root joints, camera and hold, with the body, the two
    legs, their twelve PAM tendons `pam_<muscle>_<leg>` (straight between two sites, Li2025 eq. 9),
    the foot switches `switch_<leg>` (touch) and one contact sensor per pad and floor,
    `grf_<pad>_<leg>` (the net force on the pad, world frame, and its position), from `params`."""
    spec = mujoco.MjSpec.from_file(str(asset_path("biped_walk.xml")))
    torso = spec.body("torso")
    torso.add_geom(
        name="body",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=params.body_half_size,
        pos=[0.0, 0.0, params.body_com_height],
        mass=params.body_mass,
        contype=1,
        rgba=[0.2, 0.35, 0.6, 1.0],
    )
    torso.add_site(name="imu").size[0] = 0.01
    for leg, side in zip(LEGS, (1.0, -1.0)):
        _add_leg(spec, torso, leg, side, params)
    pam = spec.find_default("pam")
    for leg in LEGS:
        for name in PAM_NAMES:
            tendon = spec.add_tendon(pam, name=f"pam_{name}_{leg}")
            tendon.wrap_site(f"{name}_{leg}_a")
            tendon.wrap_site(f"{name}_{leg}_b")
    for leg in LEGS:
        spec.add_sensor(
            name=f"switch_{leg}",
            type=mujoco.mjtSensor.mjSENS_TOUCH,
            objtype=mujoco.mjtObj.mjOBJ_SITE,
            objname=f"switch_{leg}",
        )
    contact_data = (1 << int(mujoco.mjtConDataField.mjCONDATA_FORCE)) | (1 << int(mujoco.mjtConDataField.mjCONDATA_POS))
    netforce = 3  # the contact sensor's `reduce="netforce"`: one contact, world frame
    for leg in LEGS:
        for pad in PADS:
            spec.add_sensor(
                name=f"grf_{pad}_{leg}",
                type=mujoco.mjtSensor.mjSENS_CONTACT,
                objtype=mujoco.mjtObj.mjOBJ_GEOM,
                objname="floor",
                reftype=mujoco.mjtObj.mjOBJ_GEOM,
                refname=f"{pad}_{leg}",
                intprm=[contact_data, netforce, 1],
            )
    return spec


# --- joint stiffness and the SLIP constraint (Li2025 eq. 4-11) -----------------------------------
def joint_torque_and_stiffness(q, p_gauge, law: IdentifiedPAM, params: BipedParams = PARAMS):
    """Torques τ (N m, positive towards increasing θ_H, θ_K, θ_A) and stiffnesses K = ∂τ/∂θ
    (N m/rad, eq. 10) of one leg's hip, knee and ankle from its six PAM gauge pressures (Pa).

    Virtual work gives τ = -Σ F_i ∂l_i/∂θ (eq. 7-8: the PAMs' moment arms and forces), so
    K = -Σ (F_i ∂²l_i/∂θ² + (∂F_i/∂l) (∂l_i/∂θ)²): negative when the joint resists deflection.
    `q` (..., 3) and `p_gauge` (..., 6) broadcast against each other, so many poses and
    pressure sets are evaluated at once.
    """
    return _torque_and_stiffness(muscle_geometry(q, params), p_gauge, law, params)


def _torque_and_stiffness(geometry, p_gauge, law: IdentifiedPAM, params: BipedParams):
    """`joint_torque_and_stiffness` from the PAMs' `muscle_geometry` at the poses."""
    length, slope, curvature = geometry
    force, dforce = law.force_and_stiffness(p_gauge, length - tendon_offsets(params))
    sign = np.array([1.0, -1.0, 1.0])[list(PAM_JOINT)]  # dθ/dq: θ_K = θ_K0 - q_knee
    torque_i = -force * slope * sign
    stiff_i = -(force * curvature + dforce * slope**2)
    torque = np.stack([torque_i[..., PAM_JOINT_MASK[j]].sum(-1) for j in range(3)], axis=-1)
    stiffness = np.stack([stiff_i[..., PAM_JOINT_MASK[j]].sum(-1) for j in range(3)], axis=-1)
    return torque, stiffness


def _cross(a, b):
    """z of the planar cross product a × b, over the last axis."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _stiffness_arms(q, params: BipedParams) -> tuple[np.ndarray, np.ndarray]:
    """r_K, r_A of eq. 11 at offsets q (..., 3): r_j = p × (J⁻ᵀ e_j e_jᵀ J⁻¹ p), so that the
    residual is k_K r_K + k_A r_A."""
    theta = paper_angles(q, params)
    p = foot_position(theta[0], theta[1], theta[2], params)
    jac_inv = np.linalg.inv(jacobian(theta[0], theta[1], theta[2], params))
    along = np.einsum("...ij,...j->...i", jac_inv, p)  # J⁻¹ p
    return tuple(_cross(p, jac_inv[..., j, :] * along[..., j, None]) for j in range(2))


def slip_residual(q, stiffness_k, stiffness_a, params: BipedParams = PARAMS):
    """p × ((Jᵀ)⁻¹ K J⁻¹ p) of Li2025 eq. 11 (N m): zero when the leg's endpoint force along the
    hip-toe line p is parallel to p, the SLIP condition. Independent of θ_H (a rotation of the
    whole leg), so the hip angle only enters through p and J together."""
    r_k, r_a = _stiffness_arms(q, params)
    return stiffness_k * r_k + stiffness_a * r_a


def slip_pressure(q, p_gauge, law: IdentifiedPAM, params: BipedParams = PARAMS, n_grid: int = 61):
    """The ankle-flexion PAM #6 gauge pressure (Pa) that satisfies eq. 11, from the leg's joint
    offsets q (3,) or (N, 3) and the measured pressures of #3, #4, #5 (`p_gauge`, (6,) or (N, 6);
    #6 ignored): a float, or (N,) for N legs, each row computed alone.

    eq. 11 is linear in K (and K in F_6 where the PAM pulls): residual = k_K r_K + k_A r_A with
    r_j = p × (J⁻ᵀ e_j e_jᵀ J⁻¹ p). It is solved on a pressure grid over [0, supply], refined
    on a finer grid in the bracketing cell, the zero interpolated; without a zero in range,
    the end with the smaller residual.
    """
    q, p_gauge = np.asarray(q, dtype=float), np.asarray(p_gauge, dtype=float)
    single = q.ndim == 1
    q, p_gauge = np.atleast_2d(q), np.atleast_2d(p_gauge)
    r_k, r_a = _stiffness_arms(q, params)
    rows = np.arange(q.shape[0])
    low, high = np.zeros(q.shape[0]), np.full(q.shape[0], params.supply_pressure)
    solved = np.zeros(q.shape[0], bool)  # rows done: no zero in their cell
    result = np.zeros(q.shape[0])
    steps = np.arange(n_grid)
    geometry = muscle_geometry(q[:, None, :], params)
    for _ in range(2):
        grid = low[:, None] + steps * ((high - low) / (n_grid - 1))[:, None]  # np.linspace, row by row
        grid[:, -1] = high
        pressures = np.repeat(p_gauge[:, None, :], n_grid, axis=1)
        pressures[..., 5] = grid
        stiffness = _torque_and_stiffness(geometry, pressures, law, params)[1]
        res = stiffness[..., 1] * r_k[:, None] + stiffness[..., 2] * r_a[:, None]
        sign_change = np.diff(np.sign(res), axis=1) != 0
        none = ~sign_change.any(axis=1) & ~solved
        result[none] = grid[none, np.argmin(np.abs(res[none]), axis=1)]
        solved |= none
        i = np.argmax(sign_change, axis=1)
        low, high = np.where(solved, low, grid[rows, i]), np.where(solved, high, grid[rows, i + 1])
    below, above = res[rows, i], res[rows, i + 1]
    crossing = low - below * (high - low) / np.where(solved, 1.0, above - below)
    result = np.where(solved, result, crossing)
    return float(result[0]) if single else result


def equilibrium(p_gauge, q_hip=0.0, law: IdentifiedPAM | None = None, params: BipedParams = PARAMS):
    """Joint offsets (q_hip, q_knee, q_ankle) where the knee and ankle torques vanish for one
    leg's six gauge pressures (Pa): a suspended leg of negligible mass (Li2025 §4.3, τ(θ, P) = 0);
    a joint whose torque has no zero in its range rests at the limit it is pushed to."""
    law = law if law is not None else force_law(params)
    q = np.array([q_hip, 0.0, 0.0])
    for j in (1, 2):
        grid = np.linspace(Q_RANGE[j, 0], Q_RANGE[j, 1], 401)
        poses = np.tile(q, (grid.size, 1))
        poses[:, j] = grid
        torque = joint_torque_and_stiffness(poses, np.tile(p_gauge, (grid.size, 1)), law, params)[0][:, j]
        torque_q = torque * (-1.0 if j == 1 else 1.0)  # towards increasing q
        crossing = np.nonzero((torque_q[:-1] > 0) & (torque_q[1:] <= 0))[0]  # a stable zero
        if crossing.size:
            i = crossing[0]
            q[j] = grid[i] - torque_q[i] * (grid[i + 1] - grid[i]) / (torque_q[i + 1] - torque_q[i])
        else:
            q[j] = grid[-1] if torque_q[-1] > 0 else grid[0]
    return q


# --- the force plate's statistics (Li2025 eq. 15, Fig. 12) ---------------------------------------
def angle_counted(stance, grf):
    """Where eq. 15's angle counts for Fig. 12's statistics: the foot's switch on and its vertical
    GRF above 1 N (assumed: below it the force's direction is the plate's noise). `stance` (..., 2)
    booleans, `grf` (..., 2, 2) per leg (x, z) in N."""
    return np.asarray(stance, dtype=bool) & (np.asarray(grf)[..., 1] > 1.0)


def grf_com_angle(com_vector, grf):
    """Angle (deg, in [0, 180]) between the COM vector (contact point to COM) and the ground
    reaction force, Li2025 eq. 15; both (..., 2), (x, z) in the sagittal plane."""
    com_vector, grf = np.asarray(com_vector, dtype=float), np.asarray(grf, dtype=float)
    dot = com_vector[..., 0] * grf[..., 0] + com_vector[..., 1] * grf[..., 1]
    return np.degrees(np.abs(np.arctan2(_cross(com_vector, grf), dot)))
