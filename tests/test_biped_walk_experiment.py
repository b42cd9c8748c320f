"""experiments/biped_walk.py's analysis of the walking traces (Li2025 eq. 11, Fig. 10, Fig. 12):
each reading on constructed signals where the answer is known, and eq. 11's root check against the
controller's solver."""

import numpy as np
import pytest

from experiments import biped_walk as bw
from pam_envs.robots import biped


def test_stance_humps_tell_an_m_from_one_hump():
    phase = np.linspace(0.0, 1.0, 50)
    m = np.exp(-(((phase - 0.25) / 0.12) ** 2)) + np.exp(-(((phase - 0.75) / 0.12) ** 2))  # two humps
    humps = bw.stance_humps(m)
    assert humps["first"] == pytest.approx(humps["second"], rel=0.02) and humps["first"] > 0.95
    assert humps["dip"] == pytest.approx(2 * np.exp(-((0.25 / 0.12) ** 2)), abs=0.03)  # at mid-stance
    one = bw.stance_humps(np.sin(np.pi * phase) + 2.0 * (phase < 0.05))  # impact, then one hump
    assert one["touchdown"] > 2.0 and one["dip"] == pytest.approx(min(one["first"], one["second"]))


def test_stance_profiles_keep_only_complete_stances():
    on = np.array([1, 1, 0, 0, 1, 1, 1, 1, 0, 1, 1, 0, 1, 1], dtype=bool)  # under way, 4, 2, under way
    force = np.arange(on.size, dtype=float)
    profiles = bw.stance_profiles(on, force, points=5, min_samples=3)
    assert len(profiles) == 1
    np.testing.assert_allclose(profiles[0], np.linspace(4.0, 7.0, 5))  # touchdown to liftoff
    assert len(bw.stance_profiles(on, force, points=5, min_samples=2)) == 2


def test_fig12_compares_over_the_same_window_and_whole_episodes():
    """`slip` walks 10 s with a small angle and one late 70° sample; `slip_off` falls at 2 s with
    a larger, more spread angle: over the same window all three are smaller with `slip`, while
    its whole-episode maximum would not be; the whole-episode mean and variance are."""
    on_t = np.arange(0.0, 10.0, 0.005)
    on_a = 10.0 + np.sin(on_t * 7.0)
    on_a[np.searchsorted(on_t, 8.0)] = 70.0
    off_t = np.arange(0.0, 2.0, 0.005)
    off_a = 15.0 + 5.0 * np.sin(off_t * 7.0)
    np.testing.assert_allclose(bw.fig12_stats(off_t, off_a), (off_a.mean(), off_a.var(), off_a.max()))
    assert bw.fig12_stats(on_t, on_a, until=-1.0) == (0.0, 0.0, 0.0)
    assert bw.fig12_stats(on_t, on_a)[2] == 70.0 > off_a.max()
    np.testing.assert_array_equal(bw.fig12_smaller(on_t, on_a, 10.0, off_t, off_a, 2.0), [True] * 5)
    on_a[np.searchsorted(on_t, 1.0)] = 70.0  # now inside the window
    np.testing.assert_array_equal(
        bw.fig12_smaller(on_t, on_a, 10.0, off_t, off_a, 2.0), [True, True, False, True, True]
    )


def test_root_check_agrees_with_the_slip_solver():
    """`has_slip_root` (eq. 11's residual changes sign over P_m6 in [0, supply]) says yes exactly
    where the controller's solver `slip_pressure` finds a P_m6 inside the range that zeroes the
    residual, and no where it returns an end of the range (random poses, pressures)."""
    rng = np.random.default_rng(3)
    law, supply = biped.force_law(), biped.PARAMS.supply_pressure
    answers = []
    for _ in range(300):
        q = rng.uniform(biped.Q_RANGE[:, 0], biped.Q_RANGE[:, 1])
        p = rng.uniform(0.0, supply, 6)
        p6 = biped.slip_pressure(q, p, law)
        inside = 1e-6 * supply < p6 < (1 - 1e-6) * supply
        answers.append(bw.has_slip_root(q, p, law))
        assert answers[-1] == inside, (q, p, p6)
    assert 0 < sum(answers) < len(answers)  # both cases were drawn


def test_trace_reads_the_fig12_angles_it_counts_and_the_stances_it_completes():
    """A constructed trace (`run`'s columns): the left foot on for samples 10-29 with 100 N, the
    right for 0-4 (under way at release) and 20-39: `counted_angles` keeps the samples with a
    switch on and a vertical GRF above 1 N, timed from release; `stances` the complete ones."""
    rows = np.zeros((50, 12))
    rows[:, bw.TIME] = 1.005 + 0.005 * np.arange(50)
    left, right = (
        (np.arange(50) >= 10) & (np.arange(50) < 30),
        (np.arange(50) < 5) | ((np.arange(50) >= 20) & (np.arange(50) < 40)),
    )
    rows[:, 7], rows[:, 8] = left, right
    rows[:, 2], rows[:, 4] = 100.0 * left, 100.0 * right
    rows[25:, 4] = np.where(right[25:], 0.5, 0.0)  # the right foot's switch on at 0.5 N: not counted
    rows[:, 5], rows[:, 6] = 10.0, 20.0
    times, angles = bw.counted_angles(rows)
    assert len(angles) == 20 + 5 + 5 and set(angles) == {10.0, 20.0}
    assert times.min() == 0.0 and times.max() == pytest.approx(0.005 * 29)
    assert len(bw.stances(rows, 0)) == 1 and len(bw.stances(rows, 1)) == 1  # the stance under way left out
    assert bw.walked(rows) == pytest.approx(0.005 * 49)


def test_leg_vectors_are_the_models_hip_to_toe_lines_under_a_pitched_body():
    """eq. 1's toe turned by the body's pitch (> 0 nose down) is the MuJoCo model's toe relative to
    the hip, for both legs: a nose-down pitch turns the legs backwards."""
    import mujoco

    m = biped.build_spec().compile()
    d = mujoco.MjData(m)
    q = np.radians([-8.0, 25.0, 5.0, 6.0, 10.0, -5.0])  # left, right
    for pitch in (-0.3, 0.0, 0.25):
        d.qpos[:] = 0.0
        d.joint("rooty").qpos = pitch
        for leg, name in enumerate(biped.LEGS):
            for j, joint in enumerate(biped.JOINTS):
                d.joint(f"{joint}_{name}").qpos = q[3 * leg + j]
        mujoco.mj_kinematics(m, d)
        vectors = bw.leg_vectors(q, pitch)
        for leg, name in enumerate(biped.LEGS):
            toe = d.site_xpos[m.site(f"toe_{name}").id] - d.xpos[m.body(f"thigh_{name}").id]
            np.testing.assert_allclose(vectors[leg], [toe[0], -toe[2]], atol=1e-9)
    back = bw.leg_vectors(q, 0.1)[:, 0] - bw.leg_vectors(q, 0.0)[:, 0]
    assert np.all(back < 0.0)


def test_gait_geometry_reads_the_step_the_leg_angle_and_the_midstance_speed():
    """A constructed walk: the right foot alone on the ground while the body pitches nose down (its
    toe passes under the hip once), then two touchdowns; the release's first touchdown is left
    out, the second gives the step and the legs' angle, the crossing the mid-stance speed."""
    from pam_envs.envs.biped_walk import observation_layout

    layout = observation_layout()
    geometry = bw.GaitGeometry(1, layout)

    def obs(q, pitch, speed):
        o = np.zeros(layout.size)
        o[layout["joint_angle"]], o[layout["pitch"]], o[layout["forward_velocity"]] = q, pitch, speed
        return o

    apart = np.radians([-10.0, 15.0, 0.0, 10.0, 15.0, 0.0])  # left forward, right back
    swapped = np.concatenate([apart[3:], apart[:3]])
    pitches = np.linspace(-0.6, 0.3, 10)
    crossing = int(np.argmax([bw.leg_vectors(apart, pitch)[1, 0] <= 0.0 for pitch in pitches]))
    assert 0 < crossing  # the right toe starts ahead of the hip
    for k, pitch in enumerate(pitches):
        geometry.update(0, obs(apart, pitch, 0.1 * k), [False, True])
    geometry.update(0, obs(apart, 0.0, 0.5), [True, True])  # the release's first touchdown
    geometry.update(0, obs(swapped, 0.0, 0.5), [True, False])
    geometry.update(0, obs(swapped, 0.0, 0.5), [True, True])  # the right foot lands ahead
    legs = bw.leg_vectors(swapped, 0.0)
    angles = np.degrees(np.arctan2(legs[:, 0], legs[:, 1]))
    result = geometry.medians(0)
    assert result["step_m"] == pytest.approx(legs[1, 0] - legs[0, 0]) and result["step_m"] > 0.1
    assert result["touchdown_legs_deg"] == pytest.approx(angles[1] - angles[0])
    assert result["midstance_mps"] == pytest.approx(0.1 * crossing)
