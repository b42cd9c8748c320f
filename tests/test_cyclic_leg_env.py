"""PAM/CyclicLeg-v2 behaviour: the paper's reward, the leg's mechanics and the valves' lag
(Tomori2018), on the single env and on a batch of worlds."""

import dataclasses

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import pam_envs
from pam_envs.baselines.cyclic_leg import rectangle_wave
from pam_envs.envs.cyclic_leg import CyclicLegEnv, CyclicLegVectorEnv
from pam_envs.robots.cyclic_leg import (
    HIP_ANGLE_FROM,
    JOINT_NAMES,
    LEG,
    PAM_JOINT,
    PAM_NAMES,
    evaluation,
    gravity_torque,
    max_widths,
    tip_position,
)

HIGH, LOW = 1.0, -1.0
STEPS = int(round(LEG.episode_seconds / LEG.control_dt))


@pytest.fixture(scope="module")
def env():
    return CyclicLegEnv(sensor_noise=0.0)


def field(env, obs, name):
    return env.layout.get(obs, name)


def hold(env, action, seconds, seed=0):
    env.reset(seed=seed)
    return keep(env, action, seconds)


def keep(env, action, seconds):
    for _ in range(int(round(seconds / env.dt))):
        obs, *_ = env.step(np.asarray(action, np.float32))
    return obs


def episode(env, policy, seed=0):
    """Return, final metrics and the reward terms' largest deviation from the reward."""
    obs, _ = env.reset(seed=seed)
    policy.reset()
    total, deviation = 0.0, 0.0
    for _ in range(STEPS):
        obs, reward, *_, info = env.step(policy.predict(obs)[0])
        total += reward
        deviation = max(deviation, abs(sum(info["reward_terms"].values()) - reward))
    return total, info["metrics"], deviation


def test_model_matches_the_robot_constants(env):
    m = env.model
    for name, (low, high) in zip(JOINT_NAMES, (LEG.hip_range, LEG.knee_range)):
        np.testing.assert_allclose(m.jnt_range[m.joint(name).id], [low, high])
        assert m.dof_damping[m.joint(name).dofadr[0]] == pytest.approx(LEG.joint_damping)
    for name, coef, joint in zip(PAM_NAMES, LEG.pam_coefficients, PAM_JOINT):
        adr = m.tendon_adr[m.tendon(name).id]
        assert m.wrap_prm[adr] == pytest.approx(coef)
        assert m.wrap_objid[adr] == m.joint(JOINT_NAMES[joint]).id
    assert m.body_mass[m.body("thigh").id] + m.body_mass[m.body("shank").id] + LEG.frame_mass == pytest.approx(
        LEG.total_mass, abs=1e-5
    )
    assert m.opt.timestep == LEG.physics_dt
    assert gym.spec("PAM/CyclicLeg-v2").max_episode_steps * env.dt == pytest.approx(15.0)  # Tomori2018 §5.2


def test_model_geometry_is_built_from_the_params():
    """Link lengths, pulley radii and joint ranges come from `params`: the MJCF holds no copy."""
    leg = dataclasses.replace(
        LEG, thigh_length=0.35, shank_length=0.42, pulley_radius=0.03, knee_range=(np.radians(45.0), np.radians(95.0))
    )
    env = CyclicLegEnv(params=leg, sensor_noise=0.0)
    m, physics = env.model, env.unwrapped.physics
    assert m.body_pos[m.body("shank").id][0] == pytest.approx(0.35)
    assert m.site_pos[m.site("tip").id][0] == pytest.approx(0.42)
    assert m.body_ipos[m.body("shank").id][0] == pytest.approx(0.21)
    np.testing.assert_allclose(m.jnt_range[m.joint("knee").id], leg.knee_range)
    np.testing.assert_allclose(m.wrap_prm[m.tendon_adr], [-0.03, 0.03, -0.03, 0.03])
    # every PAM is l0 (1 - pretension) long at the middle of the ranges
    env.reset(seed=0)
    physics.qpos[0, :2] = leg.mid_angles
    physics.forward()
    np.testing.assert_allclose(physics.pam_length()[0], leg.pam_rest_length * (1 - leg.pretension), atol=1e-12)
    # the exact tip of the model is the paper's forward kinematics (hip at the origin)
    data = env.unwrapped.data
    hip = data.xpos[m.body("thigh").id]
    x, _, z = data.site_xpos[m.site("tip").id] - hip
    np.testing.assert_allclose([x, z], tip_position(*leg.mid_angles, leg), atol=1e-12)


@pytest.mark.parametrize("hip_angle_from", HIP_ANGLE_FROM)
def test_model_joint_angles_are_the_papers_in_both_conventions(hip_angle_from):
    """The hip joint's angle is θ1 as `hip_angle_from` measures it: the model's exact tip is
    `tip_position` over the workspace, and MuJoCo's gravity on the 0.5 kg tip load is
    `gravity_torque` (the generalized force of the load's weight, Tomori2018 §5.3)."""
    leg = dataclasses.replace(LEG, hip_angle_from=hip_angle_from)
    free, loaded = CyclicLegEnv(params=leg, sensor_noise=0.0), CyclicLegEnv(params=leg, tip_load=0.5)
    m = free.model
    for q in ((0.7, 0.9), (1.05, 1.2), (1.4, 1.57)):
        bias = []
        for env in (free, loaded):
            data = mujoco.MjData(env.model)
            data.qpos[:2] = q
            mujoco.mj_forward(env.model, data)
            bias.append(data.qfrc_bias[:2].copy())
        hip = data.xpos[m.body("thigh").id]
        x, _, z = data.site_xpos[m.site("tip").id] - hip
        np.testing.assert_allclose([x, z], tip_position(*q, leg), atol=1e-12)
        np.testing.assert_allclose(bias[0] - bias[1], gravity_torque(*q, 0.5, leg), atol=2e-4)  # + the sphere's size


def test_tip_load_pulls_the_hip_to_its_stop_only_from_the_vertical():
    """The load's lever at the hip (robots/cyclic_leg.py) shows in the rest posture: from the
    horizontal it hangs under the hip and lowers θ1 by < 1.5° (the knee sags 10°); from the
    vertical it lowers θ1 by > 3°, towards the 40° stop."""
    drop = {}
    for name in HIP_ANGLE_FROM:
        rest = [CyclicLegEnv(hip_angle_from=name, tip_load=load).unwrapped.task.rest_angles for load in (0.0, 0.5)]
        drop[name] = np.degrees(rest[0] - rest[1])
        assert 5 < drop[name][1] < 15  # the knee sags in both
    assert 0 < drop["horizontal"][0] < 1.5 and 3 < drop["vertical"][0] < 10


def test_hip_angle_kwarg_sets_the_leg():
    env = CyclicLegEnv(hip_angle_from="vertical")
    assert env.unwrapped.task.params == dataclasses.replace(LEG, hip_angle_from="vertical")
    assert CyclicLegEnv().unwrapped.task.params.hip_angle_from == LEG.hip_angle_from


@pytest.mark.parametrize("task", ["large", "horizontal", "vertical"])
def test_return_is_the_trials_evaluation_value(task):
    """The rewards add up to f of Tomori2018 eq. 4-6 on the trial's widths; the reward is the sum
    of its terms."""
    env = CyclicLegEnv(task=task)
    total, metrics, deviation = episode(env, rectangle_wave(env))
    assert deviation == 0.0
    assert total == pytest.approx(metrics["f"], abs=1e-12)
    assert metrics["f"] == pytest.approx(float(evaluation(task, metrics["width_x_m"], metrics["width_y_m"])))
    x_max, y_max = max_widths(env.unwrapped.task.params)
    assert 0.05 < metrics["width_x_m"] < x_max and 0.02 < metrics["width_y_m"] < y_max  # Fig. 7's waves swing both


def test_alternate_contraction_turns_the_joints_and_hits_no_limit_before_the_swing(env):
    """Tomori2018 §3: alternate contraction rotates a joint; PAM_i1 high raises θi, PAM_i2 high
    lowers it."""
    up = field(env, hold(env, [HIGH, LOW, HIGH, LOW], 2.0), "joint_angle")
    down = field(env, hold(env, [LOW, HIGH, LOW, HIGH], 2.0), "joint_angle")
    rest = env.unwrapped.task.rest_angles
    assert np.all(up > rest + np.radians(8)) and np.all(down < rest - np.radians(8))
    lo, hi = np.array([LEG.hip_range[0], LEG.knee_range[0]]), np.array([LEG.hip_range[1], LEG.knee_range[1]])
    assert np.all(up <= hi + np.radians(1)) and np.all(down >= lo - np.radians(1))


def test_equal_pressures_give_the_same_angle_and_high_pressures_a_stiffer_joint():
    """Tomori2018 §4.1: both PAMs high hold the joint at the same angle as both low (here without
    gravity, which sags the softer joint more), with a much higher stiffness."""
    env = CyclicLegEnv(sensor_noise=0.0)
    physics = env.unwrapped.physics
    physics.expand("opt.gravity")[:] = 0.0
    angles, deflection = {}, {}
    for name, a in (("low", LOW), ("high", HIGH)):
        angles[name] = field(env, hold(env, [a] * 4, 2.0), "joint_angle")
        physics.qfrc_applied[0, :2] = 0.2  # N m on each joint
        deflection[name] = field(env, keep(env, [a] * 4, 2.0), "joint_angle") - angles[name]
    np.testing.assert_allclose(angles["low"], LEG.mid_angles, atol=np.radians(0.2))
    np.testing.assert_allclose(angles["high"], LEG.mid_angles, atol=np.radians(0.2))
    assert np.all(deflection["high"] < 0.75 * deflection["low"]) and np.all(deflection["high"] > 0)


def test_valve_switch_fills_the_pam_with_a_lag(env):
    """The solenoid valve switches the PAM to the P_h line through an orifice: the pressure rises
    over about a quarter second (Tomori2018 calls the air's delay the PAM's main difficulty, §1)."""
    env.reset(seed=0)
    trace = []
    for _ in range(100):
        obs, *_ = env.step(np.array([HIGH, LOW, LOW, LOW], np.float32))
        trace.append(field(env, obs, "pressure")[0])
    trace = np.array(trace)
    step = LEG.p_high - LEG.p_low
    assert trace[4] < LEG.p_low + 0.5 * step  # 50 ms after the switch: less than halfway
    assert trace[-1] > LEG.p_high - 0.01 * step  # 1 s: at the line's pressure
    assert trace.min() > LEG.p_low and trace.max() <= LEG.p_high + 1e-6  # no overshoot past the line


def test_observation_holds_time_valve_states_and_tip(env):
    obs, _ = env.reset(seed=3)
    assert field(env, obs, "time") == 0.0
    assert env.observation_space.shape == (15,) and env.layout.size == 15
    for _ in range(3):
        obs, *_ = env.step(np.array([HIGH, LOW, LOW, HIGH], np.float32))
    assert field(env, obs, "time") == pytest.approx(0.03)
    np.testing.assert_array_equal(field(env, obs, "valve_high"), [1, 0, 0, 1])
    np.testing.assert_allclose(field(env, obs, "tip_position"), tip_position(*field(env, obs, "joint_angle")))
    assert env.observation_space.contains(obs)


def test_tip_load_shrinks_the_swing_of_the_same_inputs():
    """Tomori2018 §5.3 blames the load's effect on the low joint stiffness: with 0.5 kg at the tip,
    Fig. 7's waves draw a smaller trajectory (lower f1). (The GA's learned f1 and f2 are compared
    by experiments/cyclic_leg_ga.py.)"""
    free_env = CyclicLegEnv(task="large")
    free = episode(free_env, rectangle_wave(free_env))[1]
    loaded_env = CyclicLegEnv(task="large", tip_load=0.5)
    loaded = episode(loaded_env, rectangle_wave(loaded_env))[1]
    assert loaded["f"] < free["f"] - 0.02
    assert loaded["width_x_m"] < free["width_x_m"] and loaded["width_y_m"] < free["width_y_m"]
    assert loaded_env.model.body_mass[loaded_env.model.body("load").id] == 0.5
    assert free_env.model.body_mass[free_env.model.body("load").id] < 1e-5


def hip_step(tip_load, hip_angle_from):
    """Hip angle (rad) at rest with all PAMs low, then over 4 s after PAM11 switches to P_h."""
    env = CyclicLegEnv(tip_load=tip_load, hip_angle_from=hip_angle_from, sensor_noise=0.0)
    start = field(env, hold(env, [LOW] * 4, 3.0), "joint_angle")[0]
    trace = [field(env, env.step(np.array([HIGH, LOW, LOW, LOW], np.float32))[0], "joint_angle")[0] for _ in range(400)]
    return start, np.array(trace)


@pytest.mark.parametrize("hip_angle_from", HIP_ANGLE_FROM)
def test_muscle_damping_keeps_the_loaded_hip_from_ringing(hip_angle_from):
    """The PAMs' damping (a measured PAM's 1.57 N s/mm, robots/cyclic_leg.py) holds the hip's step
    near critical without load and keeps it from ringing with the 0.5 kg load (4x the hip's
    inertia; measured overshoot 11 % from the horizontal, 8 % from the vertical): a lightly
    damped loaded leg would overshoot its static swing, and a GA would drive it wider than the
    unloaded one, against Tomori2018 Fig. 22."""
    overshoot = {}
    for load in (0.0, 0.5):
        start, trace = hip_step(load, hip_angle_from)
        final = trace[-1]
        overshoot[load] = (trace.max() - final) / (final - start)
    assert overshoot[0.0] < 0.05 and 0.02 < overshoot[0.5] < 0.2


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({"task": "circle"}, "task"),
        ({"tip_load": -0.1}, "tip_load"),
        ({"tip_load": 3.0}, "tip_load"),
        ({"drift": 1.0}, "drift"),
        ({"drift": -0.1}, "drift"),
        ({"hip_angle_from": "up"}, "hip_angle_from"),
    ],
)
def test_bad_arguments_raise(kwargs, word):
    with pytest.raises(ValueError, match=word):
        CyclicLegEnv(**kwargs)


def test_bad_params_raise():
    with pytest.raises(TypeError, match="params"):
        CyclicLegEnv(params={"pulley_radius": 0.03})
    for change, word in (
        ({"pulley_radius": 0.0}, "pulley_radius"),
        ({"p_high": 0.05e6}, "p_high"),
        ({"knee_range": (1.5, 1.0)}, "knee_range"),
        ({"pam_segments": 0}, "pam_segments"),
    ):
        with pytest.raises(ValueError, match=word):
            dataclasses.replace(LEG, **change)


def trial_metrics(seeds, **kwargs):
    """Final metrics (arrays over worlds) of one trial of Fig. 7's waves per seed, one world each."""
    vec = CyclicLegVectorEnv(len(seeds), nthread=1, **kwargs)
    policy = rectangle_wave(vec)
    obs, _ = vec.reset(seed=list(seeds))
    for _ in range(STEPS):
        obs, *_, info = vec.step(policy.predict(obs)[0])
    return info["metrics"]


def test_drift_changes_the_muscles_between_trials_when_on():
    """Time-varying PAMs (Tomori2018 §5.2): with drift, the same genes give different f from trial
    to trial."""
    assert len(set(np.round(trial_metrics(range(3), drift=0.1, sensor_noise=0.0)["f"], 6))) == 3
    assert len(set(np.round(trial_metrics(range(2), sensor_noise=0.0)["f"], 3))) == 1


def test_baseline_on_a_vector_env_gives_each_world_its_single_env_episode():
    """The rectangle waves keep one clock per world: on 4 worlds (world 2 re-seeded at step 100,
    its clock restarted by `episode_start`) each world's actions, rewards and metrics are those
    of the single env with the same seed."""
    worlds, seeds, restart_at, steps = 4, [11, 12, 13, 14], 100, 400
    vec = gym.make_vec("PAM/CyclicLeg-v2", num_envs=worlds, vectorization_mode="vector_entry_point", nthread=1)
    policy = rectangle_wave(vec, omega_12=0.5, phase_21=np.pi)
    obs, _ = vec.reset(seed=seeds)
    start = np.ones(worlds, bool)
    actions, rewards = np.zeros((steps, worlds, 4)), np.zeros((steps, worlds))
    for t in range(steps):
        if t == restart_at:
            mask = np.arange(worlds) == 2
            obs, _ = vec.reset(seed=[None, None, 99, None], options={"reset_mask": mask})
            start = mask
        actions[t], _ = policy.predict(obs, episode_start=start)
        start = np.zeros(worlds, bool)
        obs, rewards[t], _, _, info = vec.step(actions[t])
    for world in range(worlds):
        env = CyclicLegEnv()
        single = rectangle_wave(env, omega_12=0.5, phase_21=np.pi)
        first = restart_at if world == 2 else 0
        seed = 99 if world == 2 else seeds[world]
        obs, _ = env.reset(seed=seed)
        for t in range(first, steps):
            action, _ = single.predict(obs, episode_start=np.array([t == first]))
            np.testing.assert_array_equal(action, actions[t, world], err_msg=f"world {world}, step {t}")
            obs, reward, *_, single_info = env.step(action)
            assert reward == rewards[t, world], f"world {world}, step {t}"
        for name, value in single_info["metrics"].items():
            assert info["metrics"][name][world] == value, f"world {world}: {name}"


def test_rectangle_wave_needs_the_cyclic_leg():
    with pytest.raises(ValueError, match="CyclicLeg"):
        rectangle_wave(gym.make(next(env_id for env_id in pam_envs.ENV_IDS if "MuscleBench" in env_id)))
