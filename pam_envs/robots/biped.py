"""The SLIP-based musculoskeletal PAM biped of 000_a7f91e9dbb803bb7.txt: numbers and leg geometry.

Conventions (000 §2.1, Fig. 1): the sagittal plane with x forward and y DOWN, origin at the hip,
angles positive clockwise in a side view with x to the right (from +x towards +y), the same sense
as a MuJoCo rotation about +y. Eq. 1 makes θ_K and θ_A the interior angles of the zigzag leg at
the knee and at the ankle, and θ_H the angle of the thigh below the body's forward axis. The MJCF
joints (assets/biped_walk.xml) are offsets from a reference pose (`BipedParams.theta_*0`):
    θ_H = theta_h0 + q_hip      (q_hip > 0: extension, back swing, PAM #1)
    θ_K = theta_k0 - q_knee     (q_knee > 0: flexion, PAM #3)
    θ_A = theta_a0 + q_ankle    (q_ankle > 0: plantarflexion = extension, PAM #5)
A joint torque τ_j is positive in the direction of increasing paper angle θ_j.

PAMs (000 §3.1): #1 hip back swing, #2 hip front swing, #3 knee flexion, #4 knee extension,
#5 ankle extension, #6 ankle flexion, per leg, straight between two attachment points, so the
MuJoCo spatial tendon has exactly the length and moment arm of 000 eq. 9; a rope (tendon offset)
links each PAM to its attachment, sized so the joint's range spans the PAM's contraction.
"""

from dataclasses import dataclass

import numpy as np

from pam_envs.pneumatics.force_laws import IdentifiedPAM
from pam_envs.pneumatics.volume import BraidVolume

PAM_NAMES = ("hip_back", "hip_front", "knee_flex", "knee_ext", "ankle_ext", "ankle_flex")  # #1-#6
LEGS = ("left", "right")
JOINTS = ("hip", "knee", "ankle")
PAM_JOINT = (0, 0, 1, 1, 2, 2)  # joint index of each PAM #1-#6
PAM_JOINT_MASK = [np.array(PAM_JOINT) == j for j in range(3)]

# Joint ranges as MJCF offsets q (rad), 000 §3.1: hip 10° flexion / 10° extension, knee 50°
# flexion, ankle 30° plantarflexion / 15° dorsiflexion.
Q_RANGE = np.radians([[-10.0, 10.0], [0.0, 50.0], [-15.0, 30.0]])


@dataclass(frozen=True)
class BipedParams:
    """All numbers of the robot; each with its source (`000` = 000_a7f91e9dbb803bb7.txt)."""

    total_mass: float = 12.0  # kg, 000 §3.1
    height: float = 0.97  # m, 000 §3.1
    body_mass: float = 10.0  # kg, 000 §3.1: "10 kg concentrated near the hip joint"
    body_half_size: tuple = (0.09, 0.11, 0.07)  # m, assumed: a compact box (valves, board), x y z
    body_com_height: float = 0.06  # m, assumed: the body's centre above the hip, its top at 0.97 m
    # assumed: the remaining 2 kg split over the two legs, most in the thigh (PAM ends, joints)
    thigh_mass: float = 0.45  # kg, assumed (see above)
    shank_mass: float = 0.35  # kg, assumed
    foot_mass: float = 0.20  # kg, assumed
    # Link lengths of eq. 1; the paper gives only the 0.97 m height and Fig. 1's zigzag shape:
    l1: float = 0.40  # m, assumed: thigh, hip to knee
    l2: float = 0.40  # m, assumed: shank, knee to ankle
    l3: float = 0.16  # m, assumed: foot, ankle to toe (the contact point p of eq. 1)
    heel_back: float = 0.045  # m, assumed: heel pad behind the ankle, level with the toe when standing
    contact_radius: float = 0.015  # m, assumed: toe/heel pads
    # (s, damping ratio) of the pads' MJCF solref, assumed: a soft rubber sole. With the floor's
    # default 0.02 s MuJoCo averages it to a 0.025 s contact (0.02 s until session 9, which
    # lowered the touchdown transient and the trailing toe's re-touches and kept the walk;
    # docs/notes/issue_8.md)
    pad_solref: tuple = (0.03, 1.0)
    # Reference pose (q = 0) of the eq. 1 angles: the standing leg (knee flexed by stand_knee) is
    # 0.82 m from hip to toe, the height 0.97 m with the body on top, the body pitched 11.5° back
    # to stand over the toe.
    # rad, assumed: the hip range centred on the SLIP leg; from benchmarks/biped_walk_search.py
    # (91.4° until session 5; 83.09° until session 8, 83.39° until session 12; the flexed-knee
    # walkers of the searches with the knee stop as a gene sit at 71-79°, below the search's old
    # 80° bound, docs/notes/issue_8.md sessions 11-12)
    theta_h0: float = np.radians(71.354)
    # rad, assumed: the knee's extension stop (q_knee = 0), short of straight, so that the zigzag
    # leg's stance knee stays flexed (about 20°) and eq. 11 has its sign pattern (r_K < 0 < r_A);
    # 170° until session 12 kept the stance knee straight, where eq. 11 has no root (sessions
    # 10-11); same search
    theta_k0: float = np.radians(164.32)
    theta_a0: float = np.radians(89.32)  # rad: θ_K0 - 75°, the foot's angle to the thigh kept
    stand_knee: float = np.radians(20.0)  # rad, assumed: knee flexion when standing (as in stance)
    # PAM attachment points (x along the link, z normal to it, in the link's MJCF frame), both
    # relative to the joint the PAM spans: one point on the parent link, one on the child link.
    # assumed: chosen (small searches, docs/results/biped_walk.md) so that the two hip PAMs have
    # equal moment arms (about 45 mm: the stance and swing hips' torques on the body cancel), near
    # the standing pose the extensor moment arms exceed the flexors' (000 Fig. 2B), and eq. 11 has
    # its P_m6 root inside [0, 0.6 MPa] over part of the stance poses (the SLIP controller needs
    # a knee stiffer than the ankle).
    attach_parent: tuple = (
        (-0.06, 0.04),     # #1 hip back swing: body, behind and above the hip
        (0.04, 0.04),      # #2 hip front swing: body, in front of and above the hip
        (-0.094, -0.02),   # #3 knee flexion: thigh, back side
        (-0.296, 0.014),   # #4 knee extension: thigh, front side, near the hip
        (-0.256, 0.0),     # #5 ankle extension: shank, back side
        (-0.087, 0.006),   # #6 ankle flexion: shank, front side
    )
    attach_child: tuple = (
        (0.20, -0.03),     # #1 thigh, back side
        (0.20, 0.03),      # #2 thigh, front side
        (0.082, -0.022),   # #3 shank, back side
        (-0.037, 0.035),   # #4 shank, lever in front of the knee (patella-like)
        (-0.031, -0.006),  # #5 foot, heel lever behind the ankle
        (0.016, 0.025),    # #6 foot, instep
    )
    # Muscles: self-made silicone-tube McKibben PAMs, identified model eq. 12-13. The sizes are
    # in the paper's supplement (not available); assumed: tube radii per PAM, braid angle giving the
    # paper's ~30 % maximum contraction, a passive silicone stiffness.
    # m, assumed: #1-#6, Chou-equivalent tube radii (they set eq. 12's gain and the chamber
    # volume); the extensors (#4, #5) carry the body weight, so are thicker than the flexors; from
    # CMA-ES runs scored on steps, time walking, alternation, swing and stance durations, no flight
    # and (session 5, `--m-shape`) the M of Fig. 10's stance force, then (session 8, `--gate-walks`)
    # on walking under a 5 ms sensing delay as well, then (session 11, with θ_K0 a gene) on the
    # share of stance samples where eq. 11 has a root and a gait cycle of at least 1 s, then
    # (session 12, `--fig12-weight`) on Fig. 12's comparisons with `slip_off`
    # (benchmarks/biped_walk_search.py, docs/results/biped_walk.md)
    pam_radius: tuple = (0.0080131, 0.0080131, 0.014049, 0.016448, 0.033991, 0.013284)
    braid_angle: float = np.radians(34.4)  # rad, assumed: Chou ε_max = 1 - sqrt(β2/β1) = 0.30
    passive_stiffness: float = 300.0  # N/m, assumed: silicone tube (c1 of eq. 13), zero at rest length
    damping: float = 380.41  # N s/m, assumed: braid friction (eq. 12 has none, 000 §7); same search
    dead_volume: float = 15e-6  # m^3, assumed: tubing and valve manifold per muscle
    supply_pressure: float = 0.6e6  # Pa gauge, 000 §3.2
    # Rates, 000 §3.2
    sensing_hz: float = 200.0  # sensors and solenoid commands
    valve_hz: float = 60.0  # proportional-valve PID
    # Valves: per PAM a proportional valve in a PID loop and a 3-port solenoid valve (000 §3.2).
    # assumed: orifice areas of small valves, the same solenoid on all 12 PAMs; the PID reaches
    # Table 3's pressures within 200 ms (000 §5.2.3; the hip PAMs keep a ±10 % ripple at 60 Hz)
    # m^2 per PAM #1-#6, assumed (see above): 5 mm^2 (the search's 3.9 raised to meet 200 ms),
    # and a larger valve on the ankle extensor #5, whose chamber is the largest (session 5's
    # search with the 200 ms as a constraint; 5 mm^2 takes #5 0.28 s; session 11's search ran it
    # to its 10 mm^2 bound; session 12's found 6.75 mm^2, within 2x the solenoid)
    prop_area: tuple = (5.0e-6, 5.0e-6, 5.0e-6, 5.0e-6, 6.7518e-6, 5.0e-6)
    # the PID gains per m^3 of chamber (loop gain ~ kp area / volume, so every PAM's loop responds
    # alike): 2e-5 /Pa and 5e-5 /(Pa s) on a 50 cm^3 chamber
    prop_kp_per_volume: float = 0.4  # 1/(Pa m^3), assumed (see above)
    prop_ki_per_volume: float = 1.0  # 1/(Pa s m^3), assumed
    solenoid_area: float = 3.5924e-6  # m^2, assumed: a small 3-port valve, "rapid and dynamic" (000 §3.2); same search
    solenoid_switching: float = 0.005  # s, assumed: solenoid switching delay
    # Foot switches (000 §5.2: switch-type touch sensors), assumed thresholds and debouncing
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
    # PAMs about 28 % (~30 %, 000 §3.1: it "primarily determines the joint mobility ranges"; the
    # knee and ankle extensors' 29.6 / 31.4 % from the searches: #5 past the braid's 30 %, so it
    # goes slack just before the plantarflexion stop); the hip PAMs are long (rest lengths
    # 0.094 / 0.11 m, with ropes to their attachments), so the hip range takes only 15.2 % of their
    # contraction: they keep their force at the range ends (Table 1 holds the front leg forward)
    # and their spring is soft (K ~ r^2 / l0); same search
    range_contraction: tuple = (0.15223, 0.15223, 0.28, 0.29558, 0.31409, 0.28)
    # m, assumed: the hands hold the body this far below the height where the back (right) foot
    # just touches in the start pose, so that foot is loaded and the front one in the air (000
    # §5.1). Session 4 swept 3-6.1 mm on the model before (4 mm: a front foot landing at once
    # falls backwards); session 5's search chose 6.5 mm with the rest, session 8's 8.7 mm,
    # session 12's 3.4 mm (the flexed knee loads the back foot at a smaller press)
    hold_press: float = 0.0034393

    @property
    def leg_lengths(self) -> tuple[float, float, float]:
        return self.l1, self.l2, self.l3


PARAMS = BipedParams()


# --- kinematics (000 eq. 1-3) -----------------------------------------------------------------
def paper_angles(q, params: BipedParams = PARAMS):
    """(θ_H, θ_K, θ_A) of eq. 1 from MJCF joint offsets q = (q_hip, q_knee, q_ankle) (rad)."""
    q = np.asarray(q, dtype=float)
    return (params.theta_h0 + q[..., 0], params.theta_k0 - q[..., 1], params.theta_a0 + q[..., 2])


def foot_position(theta_h, theta_k, theta_a, params: BipedParams = PARAMS) -> np.ndarray:
    """Toe p = [p_x, p_y] (m) from the hip, x forward, y down (000 eq. 1)."""
    l1, l2, l3 = params.leg_lengths
    phi2, phi3 = theta_k - theta_h, theta_a - theta_k + theta_h
    return np.stack([l1 * np.cos(theta_h) - l2 * np.cos(phi2) + l3 * np.cos(phi3),
                     l1 * np.sin(theta_h) + l2 * np.sin(phi2) + l3 * np.sin(phi3)], axis=-1)


def jacobian(theta_h, theta_k, theta_a, params: BipedParams = PARAMS) -> np.ndarray:
    """J = dp/d[θ_K, θ_A] (m/rad), 2x2 (000 eq. 2)."""
    _, l2, l3 = params.leg_lengths
    phi2, phi3 = theta_k - theta_h, theta_a - theta_k + theta_h
    s2, c2, s3, c3 = np.sin(phi2), np.cos(phi2), np.sin(phi3), np.cos(phi3)
    return np.array([[l2 * s2 + l3 * s3, -l3 * s3],
                     [l2 * c2 - l3 * c3, l3 * c3]])


# --- muscle geometry (000 eq. 9) --------------------------------------------------------------
def muscle_geometry(q, params: BipedParams = PARAMS):
    """Lengths l_m (m), dl_m/dq (m/rad) and d²l_m/dq² (m/rad²) of one leg's six PAMs at offsets q.

    Each PAM spans its joint straight between a point at distance d1 on the parent link and d2
    on the child link, θ_m the angle between them at the joint: l_m = sqrt(d1² + d2² -
    2 d1 d2 cos θ_m), moment arm a_m = dl_m/dθ_m = d1 d2 sin θ_m / l_m (000 eq. 9). Works on
    q of shape (3,) or (..., 3).
    """
    q = np.asarray(q, dtype=float)
    rel = np.stack([params.theta_h0 + q[..., 0], np.pi - params.theta_k0 + q[..., 1],
                    params.theta_a0 - np.pi + q[..., 2]], axis=-1)[..., list(PAM_JOINT)]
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


def _tendon_range(params: BipedParams):
    t = np.linspace(0.0, 1.0, 51)[:, None]
    q = Q_RANGE[:, 0] + t * (Q_RANGE[:, 1] - Q_RANGE[:, 0])  # (51, 3): each joint over its range
    lengths = muscle_geometry(q, params)[0]
    return lengths.min(axis=0), lengths.max(axis=0)


def rest_lengths(params: BipedParams = PARAMS) -> np.ndarray:
    """Relaxed length of each PAM of a leg (m), so that its joint's range takes it from rest to
    its `range_contraction` (000 §3.1: about 30 % maximum contraction "primarily determines the
    joint mobility ranges"; the long hip PAMs use less of it)."""
    shortest, longest = _tendon_range(params)
    return (longest - shortest) / np.asarray(params.range_contraction)


def tendon_offsets(params: BipedParams = PARAMS) -> np.ndarray:
    """Rope between each PAM and its attachment (m): PAM length = tendon length - offset; the
    PAM is at rest length with its joint at the end of the range that stretches it."""
    return _tendon_range(params)[1] - rest_lengths(params)


def force_law(params: BipedParams = PARAMS, legs: int = 1) -> IdentifiedPAM:
    """The identified PAM model (000 eq. 12-13) of `legs` legs' muscles, in PAM_NAMES order.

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
    return IdentifiedPAM(rest_length=l0, gain=-np.pi * radius**2 * beta2, a0=0.0,
                         a1=-1.0 / l_min**2, c0=-params.passive_stiffness * l0,
                         c1=params.passive_stiffness)


def volume_law(params: BipedParams = PARAMS, legs: int = 1) -> BraidVolume:
    """Chamber volume of each PAM (m^3) from its braid (same tube as `force_law`)."""
    return BraidVolume(np.tile(rest_lengths(params), legs), np.tile(params.pam_radius, legs),
                       params.braid_angle)


# --- joint stiffness and the SLIP constraint (000 eq. 4-11) ------------------------------------
def joint_torque_and_stiffness(q, p_gauge, law: IdentifiedPAM, params: BipedParams = PARAMS):
    """Torques τ (N m, positive towards increasing θ_H, θ_K, θ_A) and stiffnesses K = ∂τ/∂θ
    (N m/rad, eq. 10) of one leg's hip, knee and ankle from its six PAM gauge pressures (Pa).

    Virtual work gives τ = -Σ F_i ∂l_i/∂θ (eq. 7-8: the PAMs' moment arms and forces), so
    K = -Σ (F_i ∂²l_i/∂θ² + (∂F_i/∂l) (∂l_i/∂θ)²): negative when the joint resists deflection.
    `p_gauge` may be (..., 6) to evaluate many pressure sets at once.
    """
    length, slope, curvature = muscle_geometry(q, params)
    force, dforce = law.force_and_stiffness(p_gauge, length - tendon_offsets(params))
    sign = np.array([1.0, -1.0, 1.0])[list(PAM_JOINT)]  # dθ/dq: θ_K = θ_K0 - q_knee
    torque_i = -force * slope * sign
    stiff_i = -(force * curvature + dforce * slope**2)
    torque = np.stack([torque_i[..., PAM_JOINT_MASK[j]].sum(-1) for j in range(3)], axis=-1)
    stiffness = np.stack([stiff_i[..., PAM_JOINT_MASK[j]].sum(-1) for j in range(3)], axis=-1)
    return torque, stiffness


def _cross(a, b):
    """z of the planar cross product a × b."""
    return a[0] * b[1] - a[1] * b[0]


def slip_residual(q, stiffness_k, stiffness_a, params: BipedParams = PARAMS):
    """p × ((Jᵀ)⁻¹ K J⁻¹ p) of 000 eq. 11 (N m): zero when the leg's endpoint force along the
    hip-toe line p is parallel to p, the SLIP condition. Independent of θ_H (a rotation of the
    whole leg), so the hip angle only enters through p and J together."""
    theta = paper_angles(q, params)
    p = foot_position(*theta, params)
    jac_inv = np.linalg.inv(jacobian(*theta, params))
    stiffness = jac_inv.T @ np.diag([stiffness_k, stiffness_a]) @ jac_inv
    return float(_cross(p, stiffness @ p))


def slip_pressure(q, p_gauge, law: IdentifiedPAM, params: BipedParams = PARAMS, n_grid: int = 61):
    """The ankle-flexion PAM #6 gauge pressure (Pa) that satisfies eq. 11, from the leg's joint
    offsets q and the measured pressures of #3, #4, #5 (`p_gauge`, 6 entries; #6 ignored).

    eq. 11 is linear in K (and K in F_6 where the PAM pulls): residual = k_K r_K + k_A r_A with
    r_j = p × (J⁻ᵀ e_j e_jᵀ J⁻¹ p). It is solved on a pressure grid over [0, supply], refined
    on a finer grid in the bracketing cell, the zero interpolated; without a zero in range,
    the end with the smaller residual.
    """
    theta = paper_angles(q, params)
    p = foot_position(*theta, params)
    jac_inv = np.linalg.inv(jacobian(*theta, params))
    r = [_cross(p, jac_inv[j] * (jac_inv[j] @ p)) for j in range(2)]

    def residual(p6):
        pressures = np.tile(np.asarray(p_gauge, dtype=float), (p6.size, 1))
        pressures[:, 5] = p6
        stiffness = joint_torque_and_stiffness(q, pressures, law, params)[1]
        return stiffness[:, 1] * r[0] + stiffness[:, 2] * r[1]

    low, high = 0.0, params.supply_pressure
    for _ in range(2):
        grid = np.linspace(low, high, n_grid)
        res = residual(grid)
        crossing = np.nonzero(np.diff(np.sign(res)) != 0)[0]
        if crossing.size == 0:
            return float(grid[np.argmin(np.abs(res))])
        i = crossing[0]
        low, high = grid[i], grid[i + 1]
    return float(low - res[i] * (high - low) / (res[i + 1] - res[i]))


def equilibrium(p_gauge, q_hip=0.0, law: IdentifiedPAM | None = None, params: BipedParams = PARAMS):
    """Joint offsets (q_hip, q_knee, q_ankle) where the knee and ankle torques vanish for one
    leg's six gauge pressures (Pa): a suspended leg of negligible mass (000 §4.3, τ(θ, P) = 0);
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


def angle_counted(stance, grf):
    """Where eq. 15's angle counts for Fig. 12's statistics: the foot's switch on and its vertical
    GRF above 1 N (assumed: below it the force's direction is the plate's noise). `stance` (..., 2)
    booleans, `grf` (..., 2, 2) per leg (x, z) in N."""
    return np.asarray(stance, dtype=bool) & (np.asarray(grf)[..., 1] > 1.0)


def grf_com_angle(com_vector, grf) -> float:
    """Angle (deg, in [0, 180]) between the COM vector (contact point to COM) and the ground
    reaction force, 000 eq. 15; both (x, z) in the sagittal plane."""
    return float(np.degrees(np.abs(np.arctan2(_cross(com_vector, grf), np.dot(com_vector, grf)))))


def stance_profiles(on, force, points: int = 50, min_samples: int = 4) -> list:
    """Each complete stance in one foot's trace: `on` its switch per sample, `force` its vertical
    GRF; from a touchdown (off -> on) to the liftoff after it, of at least `min_samples` samples,
    resampled to `points` samples over 0-100 % of the stance. A stance under way at the start or
    the end of the trace is left out."""
    on, force = np.asarray(on, dtype=bool), np.asarray(force, dtype=float)
    edges = np.flatnonzero(np.diff(on.astype(int)))
    return [np.interp(np.linspace(0, 1, points), np.linspace(0, 1, end - start), force[start + 1:end + 1])
            for start, end in zip(edges[:-1], edges[1:]) if not on[start] and end - start >= min_samples]


def angle_stats(times, angles, until=np.inf) -> tuple[float, float, float]:
    """Fig. 12's statistics of eq. 15's angle (deg) sampled at `times` (s after release): mean,
    variance (deg²) and maximum over the samples up to `until` s (zeros without a sample)."""
    early = np.asarray(angles, dtype=float)[np.asarray(times, dtype=float) <= until]
    return (float(early.mean()), float(early.var()), float(early.max())) if early.size else (0.0, 0.0, 0.0)


def fig12_smaller(on_times, on_angles, on_walked, off_times, off_angles, off_walked) -> np.ndarray:
    """Which of Fig. 12's statistics are smaller with the SLIP controller (`on_*`) than without
    (`off_*`), each trial's angles sampled at its times (s after release) over the time it walked
    (s): mean, variance and maximum over the same window (release to the earlier end: `slip_off`
    falls after one or two steps where the paper's walked, and a maximum grows with the steps
    sampled), then mean and variance over the whole episodes (5 booleans)."""
    window = min(on_walked, off_walked)
    on, off = angle_stats(on_times, on_angles, window), angle_stats(off_times, off_angles, window)
    whole_on, whole_off = angle_stats(on_times, on_angles), angle_stats(off_times, off_angles)
    return np.less([*on, *whole_on[:2]], [*off, *whole_off[:2]])


def stance_humps(profile) -> dict:
    """The M of 000 Fig. 10 in a vertical GRF resampled over one stance (touchdown to liftoff,
    any unit, >= 10 samples): `touchdown` the largest value in the first 10 % (an impact peak),
    `first` and `second` the largest in 10-50 % and 50-90 %, `dip` the smallest between those two.
    An M has a dip below both humps; a single hump has `dip` equal to the lower of them."""
    force = np.asarray(profile, dtype=float)
    start, middle, end = (round(f * force.size) for f in (0.1, 0.5, 0.9))
    first = start + int(np.argmax(force[start:middle]))
    second = middle + int(np.argmax(force[middle:end]))
    return {"touchdown": float(force[:start].max()), "first": float(force[first]),
            "dip": float(force[first:second + 1].min()), "second": float(force[second])}
