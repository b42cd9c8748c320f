"""PAM/KneeExo-v1: the model's geometry and physics, the valve curve, the paper's numbers
(Chandrapal2011), the observation layout, the reward terms and the batch of worlds."""

import dataclasses
import warnings

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import pam_envs  # noqa: F401  (registers the ids)
from pam_envs.baselines import make_baseline
from pam_envs.envs.knee_exo import KneeExoEnv, KneeExoTask, make_force_law, make_valves, observation_layout
from pam_envs.pneumatics.constants import P_ATM, RHO_ANR
from pam_envs.robots import knee_exo as robot
from pam_envs.robots.knee_exo import EXO, MAS10

ENV_ID = "PAM/KneeExo-v1"


def tendon_lengths(model, tendon, angles):
    data = mujoco.MjData(model)
    knee = model.joint("knee").qposadr[0]
    lengths = []
    for theta in angles:
        data.qpos[knee] = theta
        mujoco.mj_forward(model, data)
        lengths.append(data.ten_length[model.tendon(tendon).id])
    return np.array(lengths)


@pytest.mark.parametrize("tendon", ["pam_mas10", "pam_mas5_a", "pam_mas5_b"])
def test_pulley_maps_17_percent_contraction_to_60_degrees_and_the_tendon_follows_it(tendon):
    assert robot.contraction_from_flexion(np.deg2rad(60.0)) == pytest.approx(0.17)
    model = KneeExoTask().build_spec().compile()
    lengths = tendon_lengths(model, tendon, np.deg2rad([0.0, 20.0, 40.0, 60.0, 80.0]))
    np.testing.assert_allclose(-np.diff(lengths) / np.deg2rad(20.0), EXO.pulley_radius, rtol=1e-3)
    # the cable length is built from the robot's constants: the PAM is at rest length at θ = 0
    assert lengths[0] - EXO.cable_length == pytest.approx(MAS10.rest_length, abs=1e-9)


def test_cable_length_and_pulley_come_from_the_params_and_bad_geometry_raises():
    exo = dataclasses.replace(EXO, cable_length=0.2, reference_flexion=np.deg2rad(50.0))
    model = KneeExoTask(params=exo).build_spec().compile()
    lengths = tendon_lengths(model, "pam_mas10", [0.0, 0.1])
    assert lengths[0] == pytest.approx(MAS10.rest_length + 0.2, abs=1e-9)
    assert (lengths[0] - lengths[1]) / 0.1 == pytest.approx(exo.pulley_radius, rel=1e-3)
    assert exo.pulley_radius > EXO.pulley_radius
    with pytest.raises(ValueError, match="cable_length"):
        KneeExoTask(params=dataclasses.replace(EXO, cable_length=0.1)).build_spec()
    with pytest.raises(ValueError, match="params"):
        KneeExoTask(params=MAS10)


def test_force_law_fits_the_datasheet_630_n_at_6_bar_and_vanishes_at_25_percent():
    law = make_force_law()
    l0 = MAS10.rest_length
    assert law.force(600e3, l0)[0] == pytest.approx(630.0)
    assert law.force(600e3, 0.75 * l0)[0] == pytest.approx(0.0, abs=1e-6)
    assert law.force(300e3, 0.9 * l0)[0] == pytest.approx(0.5 * law.force(600e3, 0.9 * l0)[0])


def mean_flow(duty):
    """Mean inflow (l/min ANR) over the third PWM period (periodic regime) into a chamber at
    atmosphere, and the supply's draw."""
    valve = make_valves()
    valve.set_command(valve.duty_from_signed(np.array([[duty]])))
    for k in range(3):
        inflow, supply = valve.mass_flows(np.array([k * 0.01]), 0.01, np.array([[P_ATM]]), np.array([[1e-3]]))
    return inflow[0, 0] / RHO_ANR * 60e3


def test_valve_flow_against_duty_has_the_dead_band_and_saturation_of_fig_7_13():
    duties = np.linspace(0.0, 1.0, 21)
    flows = np.array([mean_flow(d) for d in duties])
    assert np.all(flows[duties <= 0.1 + 1e-9] == 0.0)  # T_p <= t1: the spool never moves
    assert np.all(np.diff(flows) >= -1e-9)
    saturated = flows[duties >= 0.9 - 1e-9]  # T_p >= T_c - t3: the spool never closes
    np.testing.assert_allclose(saturated, saturated[-1], rtol=1e-9)
    assert flows[10] == pytest.approx(0.5 * saturated[-1], rel=0.02)  # linear in between
    valve = make_valves()
    valve.set_command(valve.duty_from_signed(np.array([[-0.5]])))
    inflow, supply = valve.mass_flows(np.zeros(1), 0.01, np.array([[P_ATM + 3e5]]), np.array([[1e-3]]))
    assert inflow[0, 0] < 0.0 and supply[0, 0] == 0.0


def test_static_equilibrium_pam_torque_balances_the_hanging_rig_load():
    env = KneeExoEnv(task="step", load="rig", sensor_noise=0.0)
    env.reset(seed=0)
    for k in range(250):
        env.step(np.array([0.3 if k < 4 else 0.0]))  # a short inflation, then both valves closed
    theta = env.data.qpos[env.model.joint("knee").qposadr[0]]
    assert 0.05 < theta < 1.3 and abs(env.data.qvel[env.model.joint("knee").dofadr[0]]) < 1e-3
    pam_torque = env.physics.bank.force[0, 0] * EXO.pulley_radius
    assert pam_torque == pytest.approx(robot.gravity_torque(theta, "rig"), rel=0.01)


def test_observation_layout_names_units_and_sizes():
    track = observation_layout("track")
    assert track.names == ("contraction", "knee_angle", "knee_velocity", "pressure", "reference", "reference_rate")
    assert [track.field(name).unit for name in track.names] == ["1", "rad", "rad/s", "Pa", "1", "1/s"]
    assist = observation_layout("assist")
    assert assist.names == (
        "contraction",
        "knee_angle",
        "knee_velocity",
        "pressure",
        "force_reference",
        "torque_estimate",
        "semg",
    )
    assert assist.size == 12 and assist["semg"] == slice(6, 12) and assist.field("torque_estimate").unit == "N m"
    env = gym.make(ENV_ID, task="step")
    assert env.observation_space.shape == (6,) and env.unwrapped.layout.names == track.names


def test_observed_angle_is_encoder_quantized_and_the_pressure_in_pascal():
    env = gym.make(ENV_ID)
    layout = env.unwrapped.layout
    obs, _ = env.reset(seed=3)
    step = 2 * np.pi / EXO.encoder_counts
    for _ in range(30):
        obs, _, _, _, info = env.step(np.array([0.4], dtype=np.float32))
    angle = layout.get(obs, "knee_angle")
    assert angle > 0 and angle / step == pytest.approx(round(angle / step), abs=1e-9)
    assert layout.get(obs, "contraction") == pytest.approx(robot.contraction_from_flexion(angle))
    assert 1e5 < layout.get(obs, "pressure") <= EXO.supply_pressure + 5 * EXO.pressure_noise
    assert layout.get(obs, "pressure") == pytest.approx(info["pressure_pa"], abs=6 * EXO.pressure_noise)


def test_tracking_metric_is_the_rms_of_the_contraction_error():
    env = gym.make(ENV_ID)
    task = env.unwrapped.task
    env.reset(seed=4)
    errors = []
    for k in range(60):
        _, _, _, _, info = env.step(np.array([0.5 * np.sin(k / 5)], dtype=np.float32))
        errors.append(100 * (task.reference(task.time)[0][0] - info["contraction"]))
    assert info["metrics"]["tracking_rmse_pct"] == pytest.approx(np.sqrt(np.mean(np.square(errors))))
    assert info["metrics"]["air_used_g"] > 0


@pytest.mark.parametrize(
    "kwargs, terms",
    [
        ({"task": "track"}, ("tracking_error",)),
        ({"task": "step"}, ("tracking_error",)),
        ({"task": "assist"}, ("force_error",)),
    ],
)
def test_reward_is_the_sum_of_its_named_terms(kwargs, terms):
    env = gym.make(ENV_ID, **kwargs)
    env.reset(seed=1)
    task = env.unwrapped.task
    for k in range(40):
        _, reward, _, _, info = env.step(np.array([np.sin(k / 6)], np.float32))
        assert tuple(info["reward_terms"]) == terms
        assert reward == sum(info["reward_terms"].values())
        if kwargs["task"] != "assist":  # minus the error in percentage points, over 10
            error = 100 * (task.reference(task.time)[0][0] - info["contraction"])
            assert reward == pytest.approx(-abs(error) / 10)


def test_step_steady_state_error_is_the_mean_error_over_the_last_second():
    env = gym.make(ENV_ID, task="step", step_target=0.1)
    env.reset(seed=2)
    errors = []
    for k in range(130):
        _, _, _, _, info = env.step(np.array([0.3 if k < 20 else -0.1], np.float32))
        errors.append(abs(100 * (0.1 - info["contraction"])))
        if k == 49:
            assert info["metrics"]["steady_state_error_pct"] == pytest.approx(np.mean(errors))
    assert info["metrics"]["steady_state_error_pct"] == pytest.approx(np.mean(errors[-100:]))


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({"task": "walk"}, "task"),
        ({"load": "heavy"}, "load"),
        ({"task": "step", "step_target": 0.3}, "step_target"),
        ({"muscles": "mas20"}, "muscles"),
        ({"user": 1.0}, "user"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(kwargs, word):
    with pytest.raises(ValueError, match=word):
        gym.make(ENV_ID, **kwargs)


def run(policy, steps, seed=0, **kwargs):
    env = gym.make(ENV_ID, **kwargs)
    obs, _ = env.reset(seed=seed)
    policy.reset()
    for _ in range(steps):
        obs, _, _, _, info = env.step(policy.predict(obs)[0])
    return info["metrics"]


TABLE_7_3_LOADED = [(0.05, "rig", 1.2), (0.10, "rig", 1.76), (0.15, "rig", 1.25)]  # Chandrapal2011 Table 7.3, %


@pytest.mark.parametrize("name", ["sofc", "fuzzy"])
@pytest.mark.parametrize("target, load, paper", TABLE_7_3_LOADED)
def test_step_steady_state_error_within_a_factor_of_3_of_table_7_3(name, target, load, paper):
    """The paper's hardware ran the trained table frozen (`sofc`, §7.7); the claim is "same
    order": a factor of 3 either way, over a 10 s episode's last second."""
    metrics = run(make_baseline(ENV_ID, name), 1000, task="step", step_target=target, load=load)
    assert paper / 3.0 < metrics["steady_state_error_pct"] < 3.0 * paper


@pytest.mark.xfail(
    strict=True,
    reason="known miss (docs/results/knee_exo.md): the paper's 0.07 % is one encoder "
    "count; fuzzy settles 4-5 counts off, the frozen SOFC 1.6 %",
)
@pytest.mark.parametrize("name", ["sofc", "fuzzy"])
def test_unloaded_step_steady_state_error_within_a_factor_of_3_of_table_7_3(name):
    metrics = run(make_baseline(ENV_ID, name), 1000, task="step", step_target=0.10, load="none")
    assert 0.07 / 3.0 < metrics["steady_state_error_pct"] < 3.0 * 0.07


def test_sofc_keeps_its_trained_table_and_sofc_online_changes_it():
    """The two SOFC protocols: `sofc` runs the trained table frozen (Table 7.3's), `sofc_online`
    corrects it on every step (eq. 7.9-7.10), so the same step differs."""
    frozen, online = make_baseline(ENV_ID, "sofc"), make_baseline(ENV_ID, "sofc_online")
    np.testing.assert_array_equal(frozen.initial_table, online.initial_table)
    errors = [run(policy, 300, task="step", step_target=0.10)["steady_state_error_pct"] for policy in (frozen, online)]
    np.testing.assert_array_equal(frozen.tables[0], frozen.initial_table)
    assert np.count_nonzero(online.tables[0] != online.initial_table) > 10
    assert errors[0] != errors[1]
    assert make_baseline(ENV_ID, "sofc", learn=False).params.learn is False  # the optimizers pass `learn` back
    for name, learn, other in (("sofc", True, "sofc_online"), ("sofc_online", False, "sofc")):
        with pytest.raises(ValueError, match=f"learn.*{other}"):
            make_baseline(ENV_ID, name, learn=learn)


def test_trained_sofc_tracks_the_2_hz_reference_better_than_the_untrained_fuzzy_controller():
    fuzzy = run(make_baseline(ENV_ID, "fuzzy"), 400, seed=5, task="track")["tracking_rmse_pct"]
    sofc = run(make_baseline(ENV_ID, "sofc"), 400, seed=5, task="track")["tracking_rmse_pct"]
    assert sofc < 0.9 * fuzzy


def test_second_prototype_two_5_mm_muscles_share_the_load_and_the_valves():
    env = KneeExoEnv(task="step", load="rig", muscles="mas5x2", sensor_noise=0.0)
    env.reset(seed=0)
    bank = env.physics.bank
    assert bank.n == 2
    for k in range(250):
        env.step(np.array([0.6 if k < 4 else 0.0]))
    theta = env.data.qpos[env.model.joint("knee").qposadr[0]]
    assert theta > 0.05 and bank.pressure[0, 0] == pytest.approx(bank.pressure[0, 1])
    assert np.sum(bank.force[0]) * EXO.pulley_radius == pytest.approx(robot.gravity_torque(theta, "rig"), rel=0.01)
    assert robot.MAS5.effective_radius == pytest.approx(MAS10.effective_radius / 2)  # a quarter of the force


@pytest.mark.parametrize("load", ["leg", "none"])
def test_model_inertia_and_gravity_are_the_robot_constants(load):
    env = KneeExoEnv(task="step", load=load)
    env.reset(seed=0)
    m, d = env.model, env.data
    dof = m.joint("knee").dofadr[0]
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    assert full[dof, dof] == pytest.approx(robot.knee_inertia(load) + m.dof_armature[dof], rel=1e-6)
    d.qpos[m.joint("knee").qposadr[0]] = 0.4
    mujoco.mj_forward(m, d)
    assert -d.qfrc_bias[dof] == pytest.approx(-robot.gravity_torque(0.4, load), rel=1e-6)  # at rest: gravity only


@pytest.mark.parametrize(
    "kwargs",
    [{"task": "step", "load": "none"}, {"task": "step", "load": "leg"}, {"task": "assist"}, {"muscles": "mas5x2"}],
)
def test_every_configuration_passes_check_env_and_repeats_per_seed(kwargs):
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # unbounded observation boxes are reported as warnings
        check_env(gym.make(ENV_ID, **kwargs).unwrapped, skip_render_check=True)
    traces = []
    for seed in (3, 3, 4):
        env = gym.make(ENV_ID, **kwargs)
        obs, _ = env.reset(seed=seed)
        trace = [obs]
        for k in range(30):
            obs, *_ = env.step(np.array([np.sin(k / 4)], np.float32))
            trace.append(obs)
        traces.append(np.array(trace))
    np.testing.assert_array_equal(traces[0], traces[1])
    assert not np.array_equal(traces[0], traces[2])


def single_env_episodes(env, policy, steps, seed):
    """Actions and rewards (steps,) of `policy` on a single env seeded `seed`, reset at each
    episode end, the policy told each episode start."""
    actions, rewards = [], []
    obs, _ = env.reset(seed=seed)
    start = True
    for _ in range(steps):
        action, _ = policy.predict(obs, episode_start=np.array([start]))
        obs, reward, terminated, truncated, _ = env.step(action)
        start = terminated or truncated
        if start:
            obs, _ = env.reset()
        actions.append(action[0])
        rewards.append(reward)
    return np.array(actions), np.array(rewards)


def vector_env_episodes(env, policy, steps, seed):
    """Actions and rewards (steps, N) of `policy` on a vector env seeded `seed` (world i: seed + i),
    autoreset, the policy told each world's episode starts."""
    actions, rewards = [], []
    obs, _ = env.reset(seed=seed)
    start = np.ones(env.num_envs, bool)
    for _ in range(steps):
        action, _ = policy.predict(obs, episode_start=start)
        obs, reward, terminated, truncated, _ = env.step(action)
        start = terminated | truncated
        actions.append(action[:, 0])
        rewards.append(reward)
    return np.array(actions), np.array(rewards)


@pytest.mark.parametrize("name, params", [("fuzzy", {}), ("sofc_online", {})])
def test_baseline_on_a_4_world_vector_env_repeats_each_single_env_episode(name, params):
    """Episodes of 60 steps (three per world, the SOFC learning its own table in each), worlds
    seeded 10..13 with randomized muscles and valves: world i == a single env seeded 10 + i."""
    kwargs = {"task": "step", "randomize": 0.2, "max_episode_steps": 60}
    vec = gym.make_vec(ENV_ID, num_envs=4, vectorization_mode="vector_entry_point", nthread=1, **kwargs)
    batch_actions, batch_rewards = vector_env_episodes(vec, make_baseline(ENV_ID, name, env=vec, **params), 150, 10)
    assert not np.array_equal(batch_rewards[:, 0], batch_rewards[:, 1])
    for world in range(4):
        env = gym.make(ENV_ID, **kwargs)
        actions, rewards = single_env_episodes(env, make_baseline(ENV_ID, name, env=env, **params), 150, 10 + world)
        np.testing.assert_array_equal(actions, batch_actions[:, world], err_msg=f"world {world}")
        np.testing.assert_array_equal(rewards, batch_rewards[:, world], err_msg=f"world {world}")
