"""Pure math of PAM/CyclicLeg-v2: the straight-fiber PAM law, the leg's geometry and the
rectangle-wave controller (Tomori2018), no simulation."""

import dataclasses

import numpy as np
import pytest

from pam_envs.baselines.cyclic_leg import RectangleWaveParams, rectangle_wave, valve_highs
from pam_envs.envs.cyclic_leg import make_muscles
from pam_envs.pneumatics.straight_fiber import MAX_CONTRACTION, StraightFiber
from pam_envs.robots.cyclic_leg import (
    HIP_ANGLE_FROM,
    LEG,
    evaluation,
    gravity_torque,
    inverse_kinematics,
    jacobian,
    manipulability_ellipse,
    max_widths,
    tip_position,
)

L0 = LEG.pam_rest_length
LEGS = {name: dataclasses.replace(LEG, hip_angle_from=name) for name in HIP_ANGLE_FROM}


# --- straight-fiber PAM --------------------------------------------------------------------------
def test_force_difference_between_pressures_is_the_volume_slope():
    """Virtual work: dF/dP = -dV/dL at any length (the force law and the volume law agree)."""
    m = make_muscles(1)
    for eps in (0.03, 0.1, 0.2, 0.3):
        length, h = L0 * (1 - eps), 1e-6
        area = -(m.volume(length + h) - m.volume(length - h)) / (2 * h)
        slope = (m._raw(0.2e6, length)[0] - m._raw(0.1e6, length)[0]) / 0.1e6
        assert slope == pytest.approx(area[0], rel=2e-3)


def test_volume_at_half_circle_matches_closed_form():
    """At the geometric limit every lobe is a half circle of radius ρ = l / π around the tube."""
    m = make_muscles(1)
    rho = L0 / LEG.pam_segments / np.pi
    r0 = LEG.pam_radius
    lobe = np.pi * (2 * rho * r0**2 + np.pi * r0 * rho**2 + 4 / 3 * rho**3)
    assert m.volume(L0 * (1 - MAX_CONTRACTION))[0] == pytest.approx(LEG.pam_segments * lobe, rel=1e-4)


def test_stiffness_is_the_length_derivative_of_force():
    m = make_muscles(1)
    for p, eps in ((0.105e6, 0.04), (0.065e6, 0.08), (0.105e6, 0.2)):
        length, h = L0 * (1 - eps), 1e-7
        numeric = (m.force(p, length + h) - m.force(p, length - h)) / (2 * h)
        assert m.stiffness(p, length)[0] == pytest.approx(numeric[0], rel=1e-2)


def test_free_contraction_grows_with_pressure_up_to_the_half_circle_limit():
    """Tomori2018 §2: the SFPAM contracts more than a McKibben muscle (real ones reach about 25 %); the
    documented free contractions are 11.6 % at P_l and 24.6 % at P_h, over 30 % at 0.2 MPa."""
    m = make_muscles(1)
    free = m.free_contraction([LEG.p_low, LEG.p_high, 0.2e6, 1e6])
    assert np.all(np.diff(free) >= 0) and free[-1] <= MAX_CONTRACTION + 1e-9
    np.testing.assert_allclose(free[:2], [0.116, 0.246], atol=0.005)
    assert free[2] > 0.30 and free[-1] > 0.99 * MAX_CONTRACTION
    assert MAX_CONTRACTION == pytest.approx(1 - 2 / np.pi)


def test_force_never_negative_and_grows_with_pressure():
    m = make_muscles(4)
    lengths = L0 * (1 - np.array([-0.02, 0.05, 0.2, 0.5]))
    low, high = m.force(np.full(4, 0.05e6), lengths), m.force(np.full(4, 0.1e6), lengths)
    assert np.all(low >= 0) and np.all(high >= low)
    assert m.force(0.0, L0 * 0.9)[0] == 0.0  # unpressurized: the rubber alone does not pull


@pytest.mark.parametrize(
    "kwargs, word",
    [({"rest_length": -0.2}, "rest_length"), ({"segments": 0}, "segments"), ({"modulus": 0.0}, "modulus")],
)
def test_bad_muscle_parameters_raise(kwargs, word):
    args = {"rest_length": L0, "radius": 0.0055, "wall": 0.002, "modulus": 0.3e6} | kwargs
    with pytest.raises(ValueError, match=word):
        StraightFiber(**args)


# --- geometry --------------------------------------------------------------------------------------
def test_papers_tip_point_with_theta1_from_the_horizontal():
    """[0, -600] mm (Tomori2018 Fig. 15): θ1 = 50.3° from the horizontal, inside Table 1's 40-80°."""
    leg = LEGS["horizontal"]
    q = inverse_kinematics(0.0, -0.6, leg)
    assert leg.hip_range[0] < q[0] < leg.hip_range[1] and leg.knee_range[0] < q[1] < leg.knee_range[1]
    assert np.degrees(q[0]) == pytest.approx(50.3, abs=0.05)
    np.testing.assert_allclose(tip_position(*q, leg), [0.0, -0.6], atol=1e-12)


def test_papers_tip_point_with_theta1_from_the_vertical():
    """From the vertical, [0, -600] mm needs θ1 = 39.7°, 0.3° outside Table 1's range, and the
    range's end θ1 = 40°, θ2 = 80° gives [0, -597] mm (issue's trial convention)."""
    leg = LEGS["vertical"]
    q = inverse_kinematics(0.0, -0.6, leg)
    np.testing.assert_allclose(tip_position(*q, leg), [0.0, -0.6], atol=1e-12)
    assert np.degrees(leg.hip_range[0] - q[0]) == pytest.approx(0.3, abs=0.05)
    assert leg.knee_range[0] < q[1] < leg.knee_range[1]
    np.testing.assert_allclose(tip_position(np.radians(40.0), np.radians(80.0), leg), [0.0, -0.5975], atol=5e-4)


def test_the_two_conventions_are_one_posture_relabelled():
    """θ1 from the vertical is 90° minus θ1 from the horizontal: the same tip, the same posture
    at [0, -600] mm, the same manipulability ellipse there (Fig. 15 does not tell them apart)."""
    rng = np.random.default_rng(3)
    q = rng.uniform(0.2, 1.6, (50, 2))
    np.testing.assert_allclose(
        tip_position(q[:, 0], q[:, 1], LEGS["vertical"]),
        tip_position(np.pi / 2 - q[:, 0], q[:, 1], LEGS["horizontal"]),
        atol=1e-12,
    )
    qh, qv = (inverse_kinematics(0.0, -0.6, leg) for leg in LEGS.values())
    assert qv[0] == pytest.approx(np.pi / 2 - qh[0]) and qv[1] == pytest.approx(qh[1])
    (ah, dh), (av, dv) = (manipulability_ellipse(*inverse_kinematics(0.0, -0.6, leg), leg) for leg in LEGS.values())
    np.testing.assert_allclose(av, ah, rtol=1e-12)
    np.testing.assert_allclose(np.abs(dv), np.abs(dh), atol=1e-12)


def workspace(leg, n=81):
    t1, t2 = np.meshgrid(np.linspace(*leg.hip_range, n), np.linspace(*leg.knee_range, n))
    return t1.ravel(), t2.ravel()


def test_the_conventions_place_the_workspace_differently():
    """What tells them apart: with θ1 from the horizontal the hip-tip line stays within -35° to
    +25° of the vertical (the tip hangs under the hip, x from -316 to +299 mm); from the
    vertical it lies 5° behind to 55° in front (x from -48 to +579 mm)."""
    for name, (lean, reach) in {
        "horizontal": ((-35, 25), (-0.316, 0.299)),
        "vertical": ((-5, 55), (-0.048, 0.579)),
    }.items():
        tip = tip_position(*workspace(LEGS[name]), LEGS[name])
        angle = np.degrees(np.arctan2(tip[:, 0], -tip[:, 1]))
        np.testing.assert_allclose([angle.min(), angle.max()], lean, atol=0.01)
        np.testing.assert_allclose([tip[:, 0].min(), tip[:, 0].max()], reach, atol=1e-3)


def test_tip_load_gravity_torque_at_the_hip():
    """0.5 kg at the tip (Tomori2018 §5.3), at the middle of the ranges: from the horizontal the
    load hangs nearly under the hip (0.27 N m, towards smaller θ1); from the vertical it is 270 mm
    in front of the hip and pulls the thigh down with 1.3 N m (the issue estimated about 1.5),
    the same order as one PAM high against one low (1.8 N m: r (F(P_h) - F(P_l)) at mid range).
    Over the workspace the hip torque takes both signs from the horizontal (±1.5 N m) and pulls
    the thigh down almost everywhere from the vertical."""
    muscle = make_muscles(1)
    length = L0 * (1 - LEG.pretension)
    pair = LEG.pulley_radius * (muscle.force(LEG.p_high, length) - muscle.force(LEG.p_low, length))[0]
    assert 1.5 < pair < 2.2
    hip = {name: gravity_torque(*leg.mid_angles, 0.5, leg)[0] for name, leg in LEGS.items()}
    assert -0.4 < hip["horizontal"] < -0.15
    assert -1.8 < hip["vertical"] < -0.9 and pair / 3 < -hip["vertical"] < pair
    for leg in LEGS.values():  # τ1 = ± m g x: the load's lever arm is the tip's x
        t1, t2 = workspace(leg, 21)
        torque = np.array([gravity_torque(a, b, 0.5, leg)[0] for a, b in zip(t1, t2)])
        np.testing.assert_allclose(torque, leg.hip_sign * 0.5 * 9.81 * tip_position(t1, t2, leg)[:, 0], atol=1e-12)
    tq = {name: [gravity_torque(a, b, 0.5, leg)[0] for a, b in zip(*workspace(leg, 21))] for name, leg in LEGS.items()}
    assert min(tq["horizontal"]) < -1.4 and max(tq["horizontal"]) > 1.4
    assert max(tq["vertical"]) < 0.25 and min(tq["vertical"]) < -2.5


@pytest.mark.parametrize("name", HIP_ANGLE_FROM)
def test_jacobian_matches_finite_differences(name):
    leg, q, h = LEGS[name], np.array([1.0, 1.2]), 1e-7
    numeric = np.column_stack(
        [(tip_position(*(q + h * e), leg) - tip_position(*(q - h * e), leg)) / (2 * h) for e in np.eye(2)]
    )
    np.testing.assert_allclose(jacobian(*q, leg), numeric, atol=1e-7)


def test_manipulability_ellipse_at_0_minus_600_is_wider_horizontally():
    """Tomori2018 Fig. 15: the tip at [0, -600] mm draws horizontal trajectories more easily."""
    axes, directions = manipulability_ellipse(*inverse_kinematics(0.0, -0.6))
    assert axes[0] > 2 * axes[1]
    assert abs(directions[0, 0]) > abs(directions[1, 0])  # major axis closer to x than to y


@pytest.mark.parametrize("name", HIP_ANGLE_FROM)
def test_max_widths_bound_every_trajectory_in_the_joint_ranges(name):
    leg = LEGS[name]
    x_max, y_max = max_widths(leg)
    rng = np.random.default_rng(0)
    q = np.column_stack([rng.uniform(*leg.hip_range, 5000), rng.uniform(*leg.knee_range, 5000)])
    tip = tip_position(q[:, 0], q[:, 1], leg)
    assert np.ptp(tip[:, 0]) <= x_max and np.ptp(tip[:, 1]) <= y_max
    # no interior extremum (x needs sin φ = sin(φ + θ2) = 0, y cos φ = cos(φ + θ2) = 0, neither
    # inside the ranges): the widths are reached on the boundary
    (a, b), (c, d) = leg.hip_range, leg.knee_range
    s = np.linspace(0, 1, 20001)
    edge = np.concatenate(
        [np.column_stack([a + (b - a) * s, np.full_like(s, v)]) for v in (c, d)]
        + [np.column_stack([np.full_like(s, v), c + (d - c) * s]) for v in (a, b)]
    )
    tip = tip_position(edge[:, 0], edge[:, 1], leg)
    np.testing.assert_allclose([np.ptp(tip[:, 0]), np.ptp(tip[:, 1])], [x_max, y_max], rtol=1e-5)


def test_bad_hip_angle_convention_raises():
    with pytest.raises(ValueError, match="hip_angle_from"):
        dataclasses.replace(LEG, hip_angle_from="diagonal")


def test_evaluation_functions_eq_4_to_6():
    x_max, y_max = max_widths()
    assert evaluation("large", x_max, y_max) == pytest.approx(1.0)
    assert evaluation("horizontal", x_max, 0.0) == pytest.approx(1.0)
    assert evaluation("vertical", 0.0, y_max) == pytest.approx(1.0)
    assert evaluation("horizontal", x_max / 2, y_max / 2) == pytest.approx(0.5)
    np.testing.assert_allclose(evaluation("large", np.array([0.0, x_max]), np.array([0.0, y_max])), [0.0, 1.0])
    with pytest.raises(ValueError, match="task"):
        evaluation("diagonal", 0.1, 0.1)


# --- rectangle-wave controller (Tomori2018 eq. 1-3) ----------------------------------------------------
def test_fig7_example_switching_times():
    """Tomori2018 Fig. 7: ω1 = 0.4 Hz, φ1 = π/2, ω2 = 0.2 Hz, φ2 = 23π/16. Solving eq. 3 by hand:
    w1 >= 0 on [0, 0.625] and [1.875, 3.125] s, w2 >= 0 on [1.40625, 3.90625] s (period 5 s)."""
    p = RectangleWaveParams()
    expected = {0.3: (1, 0), 1.0: (0, 0), 1.6: (0, 1), 2.5: (0, 0), 3.5: (0, 1), 4.1: (0, 0), 4.7: (1, 0), 5.3: (1, 0)}
    highs = valve_highs(np.array(list(expected)), p.omega, p.phase)
    for row, (pam1, pam2) in zip(highs, expected.values()):
        assert tuple(row[:2].astype(int)) == (pam1, pam2)


def test_never_both_pams_of_a_joint_high():
    rng = np.random.default_rng(1)
    t = np.linspace(0, 15, 1501)
    for _ in range(20):
        highs = valve_highs(t, rng.choice([0.1, 0.2, 0.3, 0.4, 0.5], 4), rng.integers(0, 32, 4) * np.pi / 16)
        assert not np.any(highs[:, 0] & highs[:, 1]) and not np.any(highs[:, 2] & highs[:, 3])


def test_waves_of_many_worlds_are_row_wise():
    """One row of genes and one time per world give each world its own waves."""
    rng = np.random.default_rng(2)
    omega, phase = rng.choice([0.1, 0.3, 0.5], (5, 4)), rng.integers(0, 32, (5, 4)) * np.pi / 16
    t = rng.uniform(0, 15, 5)
    rows = valve_highs(t, omega, phase)
    for i in range(5):
        np.testing.assert_array_equal(rows[i], valve_highs(t[i], omega[i], phase[i]))


def test_genes_follow_table_2():
    low, high = RectangleWaveParams.bounds()
    step = RectangleWaveParams.grid()
    n_values = np.round((high - low) / step).astype(int) + 1
    np.testing.assert_array_equal(n_values, [5, 32] * 4)  # ω 0.1..0.5 by 0.1; φ by π/16 over a period
    p = RectangleWaveParams()
    x = p.to_vector()
    assert p.from_vector(x) == p and x[1] == pytest.approx(np.pi / 2) and x[3] == pytest.approx(23 * np.pi / 16)
    assert RectangleWaveParams.of(p.omega, p.phase) == p
    genes = p.from_vector([0.1, 0.0, 0.2, 1.0, 0.3, 2.0, 0.5, 3.0])  # (ω, φ) per PAM, order 11, 12, 21, 22
    np.testing.assert_array_equal(genes.omega, [0.1, 0.2, 0.3, 0.5])
    np.testing.assert_array_equal(genes.phase, [0.0, 1.0, 2.0, 3.0])


def test_policy_keeps_one_clock_per_world():
    """The waves run on each world's trial time, k control steps after its episode started; a
    world's clock restarts with its `episode_start` and the others keep theirs."""
    policy = rectangle_wave()
    obs = np.zeros((2, 15))
    steps = int(round(1.6 / LEG.control_dt))  # 1.6 s: PAM12 and PAM22 high (see the Fig. 7 test)
    for _ in range(steps):
        policy.predict(obs)
    action, _ = policy.predict(obs, episode_start=np.array([False, True]))
    np.testing.assert_array_equal(action, np.array([[-1, 1, -1, 1], [1, -1, 1, -1]], np.float32))
    assert action.dtype == np.float32
    single, _ = rectangle_wave().predict(obs[0])  # one observation (k,): one action (4,), at t = 0
    np.testing.assert_array_equal(single, [1, -1, 1, -1])
    with pytest.raises(ValueError, match="shape"):
        policy.predict(np.zeros(14))


def test_bad_wave_parameters_raise():
    with pytest.raises(ValueError, match="omega_22"):
        RectangleWaveParams(omega_22=0.9)
    with pytest.raises(ValueError, match="phase_12"):
        RectangleWaveParams(phase_12=np.nan)
    with pytest.raises(ValueError, match="omega_11"):
        RectangleWaveParams.of([0.0, 0.2, 0.2, 0.2], np.zeros(4))
