"""The muscle bench and the §4.3 joint rig: the MuJoCo coupling, the static balance, the weight."""

import gymnasium as gym
import numpy as np
import pytest

from pam_envs.envs.muscle_bench import RIG, JointRigVectorEnv, make_force_law, rig_equilibrium
from pam_envs.robots.muscle_bench import BENCH


def _rig_angles(pressures, steps=300, **kwargs):
    """Joint angles (rad) of the §4.3 rig held at (flexor, extensor) gauge pressures, per world."""
    pressures = np.asarray(pressures, dtype=float)
    venv = JointRigVectorEnv(len(pressures), sensor_noise=0.0, **kwargs)
    obs, _ = venv.reset(seed=list(range(len(pressures))))
    action = 2.0 * pressures / BENCH.supply_pressure - 1.0
    for _ in range(steps):
        obs, *_ = venv.step(action)
    return obs[:, 0], obs[:, 1], obs[:, 2]


PRESSURES = [(3e5, 3e5), (2e5, 4.5e5), (5e5, 1.5e5)]


def test_massless_rig_settles_at_the_force_balance():
    """Li2025 §4.3: with the leg suspended and its mass negligible, τ(θ, P) = r (F_flex - F_ext) = 0
    fixes the angle (the model `rig_equilibrium` with the rig's own static law)."""
    angle, p_flexor, p_extensor = _rig_angles(PRESSURES, hysteresis=0.0, link_mass=0.0)
    predicted = rig_equilibrium(make_force_law("tondu"), p_flexor, p_extensor)
    np.testing.assert_allclose(angle, predicted, atol=2e-4)
    assert np.ptp(predicted) > 0.5  # the three pressure pairs span the range


def test_the_links_weight_pulls_the_joint_toward_hanging():
    """The mass the paper's model neglects (§4.3): the hanging link's torque -m g d sin θ moves
    every angle toward 0, so the model overestimates |θ|."""
    angle, p_flexor, p_extensor = _rig_angles([(2.5e5, 3.5e5), *PRESSURES[1:]], hysteresis=0.0)
    predicted = rig_equilibrium(make_force_law("tondu"), p_flexor, p_extensor)
    assert np.all(np.abs(angle) < np.abs(predicted))
    assert np.all(np.sign(angle) == np.sign(predicted))


def test_rig_equilibrium_rests_at_the_limit_it_is_pushed_to():
    law = make_force_law("tondu")
    assert rig_equilibrium(law, 6e5, 0.0) == pytest.approx(RIG.range)
    assert rig_equilibrium(law, 0.0, 6e5) == pytest.approx(-RIG.range)


def test_load_cell_reads_the_force_law_at_the_stretched_length():
    env = gym.make("PAM/MuscleBench-v2", sensor_noise=0.0, hysteresis=0.0)
    env.reset(seed=5)
    physics = env.unwrapped.physics
    for _ in range(300):
        obs, *_ = env.step(np.array([0.2], np.float32))
        law_force = physics.bank.force_law.force(physics.bank.pressure, physics.pam_length())[0, 0]
        assert obs[2] == pytest.approx(law_force, rel=2e-3, abs=0.05)
    assert obs[0] == pytest.approx(0.6 * 0.6e6, rel=0.01)  # (a + 1) / 2 of the supply, settled


def test_hysteresis_makes_inflation_pull_less_than_deflation():
    env = gym.make("PAM/MuscleBench-v2", sensor_noise=0.0, hysteresis=15.0, valve="regulator")
    env.reset(seed=0)
    physics = env.unwrapped.physics

    def force_at(action):
        for _ in range(200):
            env.step(np.array([action], np.float32))
        bank = physics.bank
        return bank.force[0, 0] / bank.force_law.force(bank.pressure, physics.pam_length())[0, 0]

    force_at(-0.6)
    inflating = force_at(0.0)
    force_at(0.6)
    deflating = force_at(0.0)
    assert inflating < 1.0 < deflating


def test_latency_delays_the_observations_by_whole_control_steps():
    def observations(latency):
        env = gym.make("PAM/MuscleBench-v2", sensor_noise=0.0, latency=latency)
        env.reset(seed=2)
        return np.array([env.step(np.array([np.sin(0.05 * k)], np.float32))[0] for k in range(60)])

    prompt, late = observations(0.0), observations(0.010)  # two steps at 200 Hz
    np.testing.assert_array_equal(late[2:], prompt[:-2])


def test_randomization_draws_muscle_and_valve_parameters_from_the_reset_seed():
    def state(seed):
        env = gym.make("PAM/MuscleBench-v2", randomize=0.2)
        env.reset(seed=seed)
        bank = env.unwrapped.physics.bank
        return bank.force_scale[0].copy(), bank.valves[0].time_constant[0].copy()

    (s1, t1), (s2, t2), (s3, t3) = state(1), state(1), state(2)
    assert s1 == s2 and t1 == t2
    assert s1 != s3 and t1 != t3
    assert 0.8 <= s1[0] <= 1.2


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"latency": 0.002}, "whole number of control steps"),
        ({"hysteresis": -1.0}, "hysteresis"),
        ({"drift": -0.1}, "drift"),
        ({"valve": "nope"}, "valve"),
        ({"randomize": 0.95}, "randomize"),
    ],
)
def test_bad_constructor_arguments_name_the_parameter(kwargs, words):
    with pytest.raises(ValueError, match=words):
        gym.make("PAM/MuscleBench-v2", **kwargs)


def test_step_before_reset_is_a_clear_error():
    from pam_envs.envs.muscle_bench import MuscleBenchEnv

    with pytest.raises(RuntimeError, match=r"reset\(\) before step\(\)"):
        MuscleBenchEnv().step(np.zeros(1, np.float32))


def test_reward_terms_sum_to_the_reward():
    env = gym.make("PAM/MuscleBench-v2")
    env.reset(seed=3)
    for k in range(50):
        _, reward, _, _, info = env.step(np.array([np.sin(0.1 * k)], np.float32))
        assert sum(info["reward_terms"].values()) == reward


def test_joint_rig_passes_gymnasiums_env_checker():
    from gymnasium.utils.env_checker import check_env

    from pam_envs.envs.muscle_bench import JointRigEnv

    check_env(JointRigEnv(), skip_render_check=True)
