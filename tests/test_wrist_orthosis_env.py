"""PAM/WristOrthosis-v1 and its model-based baseline against Meng2015."""

import gymnasium as gym
import numpy as np
import pytest

import pam_envs  # noqa: F401  (registers the ids)
from pam_envs.baselines import make_baseline
from pam_envs.envs.base import task_of
from pam_envs.robots.wrist_orthosis import DEG, ROBOT

ENV_ID = "PAM/WristOrthosis-v1"
HEALTHY = {"impairment": (0.0, 0.0), "stiffness": (0.8, 0.8)}  # Formica et al. 2012's ~0.8 N m/rad
IMPAIRED = {"impairment": (1.0, 1.0), "stiffness": (1.5, 1.5)}  # 6 N m/rad: 1.5 N m at 14°, inside ±30°


def run_baseline(steps, seed=0, **kwargs):
    """The baseline on one env (pressure mode unless told); the trace by observation field name,
    plus the wrist torque `torque` (N m), the last metrics and the env."""
    env = gym.make(ENV_ID, action_mode=kwargs.pop("action_mode", "pressure"), **kwargs)
    policy = make_baseline(ENV_ID, "model_based_pd", env=env)
    obs, _ = env.reset(seed=seed)
    policy.reset()
    observations, torques = [], []
    for _ in range(steps):
        action, _ = policy.predict(obs)
        obs, _, _, _, info = env.step(action)
        observations.append(obs)
        torques.append(info["torque_nm"])
    layout = env.unwrapped.layout
    trace = {name: layout.get(np.array(observations), name) for name in layout.names}
    trace["torque"] = np.array(torques)
    return trace, info["metrics"], env.unwrapped


def first_reversal(trace) -> int:
    reversal = np.flatnonzero(np.diff(np.sign(trace["reference_speed"])) != 0)
    assert reversal.size >= 1
    return int(reversal[0])


@pytest.fixture(scope="module")
def healthy_run():
    """14 s: from 0 to the first reversal at the angle limit and back."""
    return run_baseline(700, patient=HEALTHY)


def test_baseline_pressure_error_stays_under_25_mbar(healthy_run):
    _, metrics, _ = healthy_run
    assert 0.0 < metrics["pressure_error_max_mbar"] < 25.0  # Meng2015 Fig. 9


def angle_rms(trace, steps):
    """RMS (rad) of angle minus reference over the first `steps` steps."""
    return np.sqrt(np.mean((trace["angle"][:steps] - trace["reference_angle"][:steps]) ** 2))


def test_baseline_angle_error_of_the_papers_order_and_from_hysteresis(healthy_run):
    trace, metrics, _ = healthy_run
    assert 6.0 / 3.0 < metrics["angle_rmse_deg"] < 3.0 * 6.0  # Meng2015 §IV: 6°, "same order": a factor of 3
    # Meng2015 §V blames the muscles' hysteresis, which its static model lacks: without it, far less
    ideal, _, _ = run_baseline(300, patient=HEALTHY, hysteresis=0.0)
    assert angle_rms(ideal, 300) < 0.3 * angle_rms(trace, 300)


def test_angle_error_grows_with_the_assumed_hysteresis_width(healthy_run):
    """The sensitivity table of docs/results/wrist_orthosis.md: the angle error rises steadily with
    the assumed half-width (20, 40 = the default, 60 N)."""
    narrow, _, _ = run_baseline(300, patient=HEALTHY, hysteresis=20.0)
    wide, _, _ = run_baseline(300, patient=HEALTHY, hysteresis=60.0)
    errors = [angle_rms(t, 300) for t in (narrow, healthy_run[0], wide)]
    assert errors[0] < errors[1] < errors[2]
    assert 1.2 < errors[1] / errors[0] and 1.2 < errors[2] / errors[1]


def test_without_torque_the_trajectory_reverses_at_the_angle_limit(healthy_run):
    trace, metrics, _ = healthy_run
    first = first_reversal(trace)
    assert abs(trace["reference_angle"][first]) == pytest.approx(ROBOT.angle_limit_deg * DEG)
    assert metrics["torque_limit_violations"] == 0.0


def test_baseline_keeps_both_wire_forces_at_a_constant_level(healthy_run):
    trace, metrics, _ = healthy_run
    total = trace["wire_force"].sum(axis=1)
    assert total.std() < 0.1 * total.mean()  # Meng2015 Fig. 10: F1, F2 "little variance"
    assert metrics["differential_force_std_n"] > 0.0


def test_patient_resisting_beyond_the_limit_slows_and_reverses_the_trajectory():
    trace, metrics, _ = run_baseline(450, patient=IMPAIRED)  # Meng2015 Fig. 8 bottom
    first = first_reversal(trace)
    assert abs(trace["reference_angle"][first]) < ROBOT.angle_limit_deg * DEG - 5 * DEG  # before the angle limit
    assert abs(trace["torque"][first]) == pytest.approx(ROBOT.torque_limit, abs=0.2)  # at the torque limit
    slowest = np.abs(trace["reference_speed"][first - 25 : first + 1]).min()
    assert slowest < 0.3 * ROBOT.v_max_deg_s * DEG  # damped before the reversal (eq. 10-11)
    assert metrics["torque_limit_violations"] <= 2.0


def test_duty_mode_baseline_runs_the_same_pressure_loop_as_pressure_mode():
    a, duty_metrics, _ = run_baseline(60, seed=5, action_mode="duty")
    b, pressure_metrics, _ = run_baseline(60, seed=5, action_mode="pressure")
    for name in a:
        np.testing.assert_allclose(a[name], b[name], rtol=1e-3, atol=1e-4, err_msg=name)  # up to the float32 actions
    # the env's pressure error is that of its own loop: absent in duty mode, the baseline's in pressure mode
    assert "pressure_error_max_mbar" not in duty_metrics and pressure_metrics["pressure_error_max_mbar"] > 0.0


def test_flexor_inflation_flexes_and_eq3_is_the_joint_torque():
    env = gym.make(ENV_ID, sensor_noise=0.0, patient=HEALTHY).unwrapped
    joint_torque = env.physics.bind("qfrc_actuator")  # MuJoCo's joint torque, same substep as the forces
    env.reset(seed=1)
    action = np.array([-1.0, -1.0, -0.6, -1.0])  # flexor inlet at 20 % duty, the rest closed
    for _ in range(15):
        obs, *_ = env.step(action)
    pressure = env.layout.get(obs, "pressure")
    # θ > 0 is flexion, muscle 2 the flexor
    assert env.layout.get(obs, "angle") > 2 * DEG and pressure[1] > pressure[0]
    dof = env.model.joint("wrist").dofadr[0]
    torque = task_of(env).wrist_torque(env.physics)[0]
    assert torque == pytest.approx(joint_torque[0, dof], rel=1e-9)  # T = r_p (F2 - F1)


def test_closed_valves_hold_the_pretensioned_start():
    env = gym.make(ENV_ID, sensor_noise=0.0).unwrapped
    obs, _ = env.reset(seed=2)
    pressure, force = env.layout.get(obs, "pressure"), env.layout.get(obs, "wire_force")
    assert pressure[0] == pressure[1] and force[0] == pytest.approx(force[1]) and force[0] > 50.0
    for _ in range(25):
        obs, *_ = env.step(-np.ones(4))
    assert abs(env.layout.get(obs, "angle")) < 0.5 * DEG


def test_each_world_has_its_own_patient_drawn_per_episode_into_its_model():
    vec = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point", nthread=1)
    vec.reset(seed=3)
    task, physics = task_of(vec), vec.unwrapped.physics
    dof, joint = physics.model.joint("wrist").dofadr[0], physics.model.joint("wrist").id
    first = {name: values.copy() for name, values in task.hand.items()}
    fields = {"inertia": ("dof_armature", dof), "stiffness": ("jnt_stiffness", joint), "damping": ("dof_damping", dof)}
    for name, (field, index) in fields.items():
        np.testing.assert_array_equal(physics.expand(field)[:, index], first[name])
        assert len(set(first[name])) == 3  # three patients
        for world in range(3):  # what MuJoCo steps in that world
            assert getattr(physics.world_model(world), field)[index] == first[name][world]
    assert physics.model.dof_armature[dof] == 0.0  # the shared model keeps the device alone
    vec.reset(seed=[None, 40, None], options={"reset_mask": np.array([False, True, False])})
    for name in ("inertia", "stiffness", "damping"):
        assert task.hand[name][1] != first[name][1]  # a new patient in the reset world only
        np.testing.assert_array_equal(task.hand[name][[0, 2]], first[name][[0, 2]])
        np.testing.assert_array_equal(physics.expand(fields[name][0])[:, fields[name][1]], task.hand[name])


def test_spastic_patient_resists_fast_motion_per_world():
    """Each world's spasticity, from its own patient, acts on its own hinge."""
    spastic = {"impairment": (1.0, 1.0), "spastic_gain": 0.5}
    vec = gym.make_vec(
        ENV_ID,
        num_envs=2,
        vectorization_mode="vector_entry_point",
        nthread=1,
        sensor_noise=0.0,
        patient=spastic,
        patient_torque=0.3,
    )
    vec.reset(seed=0)
    task, physics = task_of(vec), vec.unwrapped.physics
    action = np.tile([-1.0, -1.0, 0.0, -1.0], (2, 1))  # the flexor inflates at 50 % duty: the hand moves
    applied = physics.qfrc_applied[:, physics.model.joint("wrist").dofadr[0]]
    for _ in range(10):
        vec.step(action)
        omega = physics.qvel[:, 0]
        expected = 0.3 - 0.5 * np.maximum(np.abs(omega) - task.hand["spastic_threshold"], 0.0) * np.sign(omega)
        np.testing.assert_array_equal(applied, expected)
    assert np.all(np.abs(physics.qvel[:, 0]) > task.hand["spastic_threshold"])  # above the reflex threshold


@pytest.mark.parametrize(
    "patient, word",
    [
        ({"inertia": (-1e-3, 1e-3)}, r"inertia \(kg m\^2\) must lie in \[0, inf\]"),
        ({"damping": (0.05, 0.02)}, r"damping .*low <= high"),
        ({"impairment": (0.0, 1.5)}, r"impairment must lie in \[0, 1\]"),
        ({"stiffness_factor": 0.5}, "stiffness_factor"),
        ({"spastic_gain": -0.1}, "spastic_gain"),
    ],
)
def test_bad_patients_raise_naming_the_parameter_and_its_range(patient, word):
    with pytest.raises(ValueError, match=word):
        gym.make(ENV_ID, patient=patient)


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({"action_mode": "torque"}, "action_mode"),
        ({"patient": {"height": 1.8}}, "patient"),
        ({"patient": 3.0}, "patient"),
        ({"hysteresis": -1.0}, "hysteresis"),
        ({"patient_torque": 25.0}, "patient_torque"),
        ({"params": {"pulley_radius": 0.01}}, "params"),
    ],
)
def test_bad_arguments_raise(kwargs, word):
    with pytest.raises(ValueError, match=word):
        gym.make(ENV_ID, **kwargs)


@pytest.mark.parametrize("mode", ["duty", "pressure"])
def test_reward_is_the_sum_of_its_terms_and_the_torque_term_penalizes_the_limit(mode):
    env = gym.make(ENV_ID, action_mode=mode, patient=IMPAIRED)
    env.reset(seed=4)
    flex = np.array([-1.0, -1.0, 1.0, -1.0]) if mode == "duty" else np.array([-1.0, 1.0])  # the flexor to supply
    penalized = 0
    for _ in range(60):
        _, reward, _, _, info = env.step(flex)
        terms = info["reward_terms"]
        assert list(terms) == ["angle_error", "torque_limit"]
        assert reward == terms["angle_error"] + terms["torque_limit"]
        excess = max(abs(info["torque_nm"]) - ROBOT.torque_limit, 0.0)
        assert terms["torque_limit"] == pytest.approx(-10.0 * excess / ROBOT.torque_limit)
        assert terms["angle_error"] == pytest.approx(-((info["angle_error_deg"] / 10.0) ** 2))
        penalized += terms["torque_limit"] < 0
    assert penalized > 0 and info["metrics"]["torque_limit_violations"] == penalized


@pytest.mark.parametrize("mode", ["duty", "pressure"])
def test_baseline_per_world_on_a_vector_env_equals_the_single_env(mode):
    """4 worlds, world 2 restarted mid-run (`episode_start`): each world's episode is the single
    env's with that seed, bitwise."""
    worlds, steps, restart_at, seeds = 4, 80, 30, [10, 11, 12, 13]
    vec = gym.make_vec(ENV_ID, num_envs=worlds, vectorization_mode="vector_entry_point", nthread=1, action_mode=mode)
    policy = make_baseline(ENV_ID, "model_based_pd", env=vec)
    obs, _ = vec.reset(seed=seeds)
    start = np.ones(worlds, bool)
    trace = []
    for t in range(steps):
        if t == restart_at:
            mask = np.arange(worlds) == 2
            obs, _ = vec.reset(seed=[None, None, 99, None], options={"reset_mask": mask})
            start = mask
        action, _ = policy.predict(obs, episode_start=start)
        obs, reward, *_ = vec.step(action)
        start = np.zeros(worlds, bool)
        trace.append((obs.copy(), reward.copy()))
    for world in range(worlds):
        env = gym.make(ENV_ID, action_mode=mode)
        single = make_baseline(ENV_ID, "model_based_pd", env=env)
        obs, _ = env.reset(seed=seeds[world])
        for t in range(steps):
            if t == restart_at and world == 2:
                obs, _ = env.reset(seed=99)
                single.reset()
            action, _ = single.predict(obs)
            obs, reward, *_ = env.step(action)
            np.testing.assert_array_equal(obs, trace[t][0][world], err_msg=f"world {world}, step {t}")
            assert reward == trace[t][1][world]


def test_pressure_mode_world_i_of_a_batch_equals_the_single_env():
    """The batch equivalence of tests/test_batched.py in pressure mode (the env's pressure loop
    and planner act on each world's own observed readings), with noise, latency, randomization
    and worlds re-seeded at different steps."""
    worlds, steps = 4, 150
    kwargs = {"action_mode": "pressure", "randomize": 0.1, "sensor_noise": 1.0, "latency": 0.04}
    vec = gym.make_vec(ENV_ID, num_envs=worlds, vectorization_mode="vector_entry_point", nthread=1, **kwargs)
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, worlds, 2))
    reseed_at = [20, 45, 70, 95]
    obs, _ = vec.reset(seed=list(range(worlds)))
    trace = []
    for t in range(steps):
        mask = np.array(reseed_at) == t
        if mask.any():
            vec.reset(seed=[100 + i for i in range(worlds)], options={"reset_mask": mask})
        obs, reward, _, _, info = vec.step(actions[t])
        trace.append((obs.copy(), reward.copy(), {k: v.copy() for k, v in info["metrics"].items()}))
    for world in range(worlds):
        env = gym.make(ENV_ID, **kwargs)
        env.reset(seed=world)
        for t in range(steps):
            if t == reseed_at[world]:
                env.reset(seed=100 + world)
            obs, reward, _, _, info = env.step(actions[t, world])
            where = f"world {world}, step {t}"
            np.testing.assert_array_equal(obs, trace[t][0][world], err_msg=where)
            assert reward == trace[t][1][world], where
            for name, value in info["metrics"].items():
                assert value == trace[t][2][name][world], f"{where}: {name}"


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_whole_episode_of_random_patients_meets_the_papers_numbers(seed):
    """40 s, about one trajectory period (Meng2015 Fig. 10), a random patient per seed."""
    _, metrics, _ = run_baseline(2000, seed=seed)
    assert 0.0 < metrics["pressure_error_max_mbar"] < 25.0  # the paper's bound
    assert 6.0 / 3.0 < metrics["angle_rmse_deg"] < 3.0 * 6.0  # the paper's 6°, a factor of 3 either way
    assert metrics["torque_limit_violations"] == 0.0
