"""PAM/QuadrupedLeg-v1: the Fig. 7 stiffness check, the regulator lag, the tasks' metrics and the
baselines (Lei2017), through the public API of the batched env."""

from dataclasses import replace

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import pam_envs  # noqa: F401  (registers the ids)
from pam_envs.baselines.quadruped_leg import BASELINES, model_joint_stiffness, spring_pressures
from pam_envs.envs.base import PamEnv
from pam_envs.envs.quadruped_leg import BOTTOM_OUT_COST, QuadrupedLegEnv, QuadrupedLegTask
from pam_envs.robots.quadruped_leg import (
    FIG7_ELLIPSES,
    LEG,
    closed_chamber_stiffness,
    desired_joint_stiffness,
    joint_stiffness,
    static_torques,
)

ENV_ID = "PAM/QuadrupedLeg-v1"


class RecordingTask(QuadrupedLegTask):
    """The task, keeping world 0's foot force (N) and foot ball sink (m) at every pneumatic step."""

    def bind(self, physics):
        super().bind(physics)
        self.samples = []

    def after_pneumatic_step(self, physics):
        super().after_pneumatic_step(physics)
        self.samples.append((self.foot_force(physics)[0], -self.foot_clearance(physics)[0]))


class RecordingLeg(PamEnv):
    task_class = RecordingTask


def run(env, policy, seed, steps=1000):
    """The last metrics of an episode of at most `steps`, with "at_rest": whether it terminated,
    and "return": the sum of its rewards."""
    obs, info = env.reset(seed=seed)
    policy.reset()
    total, terminated = 0.0, False
    for _ in range(steps):
        action, _ = policy.predict(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        total += reward
        if terminated or truncated:
            break
    return {**info["metrics"], "at_rest": terminated, "return": total}


def world(env) -> tuple[QuadrupedLegTask, object]:
    return env.task, env.physics


@pytest.mark.parametrize("ellipse", FIG7_ELLIPSES)
def test_planned_joint_stiffness_is_the_derivative_of_the_simulated_torques(ellipse):
    env = QuadrupedLegEnv(task="stiffness", sensor_noise=0.0)
    env.reset(seed=0)
    task, physics = world(env)
    q = np.radians([25.0, 50.0])
    k_desired = desired_joint_stiffness(q, *ellipse)
    torque = static_torques(q, LEG.weight)
    p = spring_pressures(q, k_desired, torque)
    k_planned = model_joint_stiffness(q, p)
    h = 1e-4

    def torque_at(angles):
        return task.muscle_torques(physics, angles, p)

    numeric = [-(torque_at(q + h * e)[i] - torque_at(q - h * e)[i]) / (2 * h) for i, e in enumerate(np.eye(2))]
    np.testing.assert_allclose(numeric, k_planned, rtol=1e-4)
    feasible = np.all((p > 0) & (p < LEG.max_pressure))
    if feasible:  # the Chou-model pressures then realize eq. 23 and the torque exactly
        np.testing.assert_allclose(k_planned, k_desired, rtol=1e-9)
        np.testing.assert_allclose(task.muscle_torques(physics, q, p), torque, atol=1e-6)
    assert feasible == (ellipse == FIG7_ELLIPSES[2])  # 7(b) too soft to carry the body, 7(c) beyond 0.8 MPa


def test_regulated_pressure_follows_the_first_order_lag():
    env = QuadrupedLegEnv(task="land", sensor_noise=0.0, drop_height=(0.3, 0.3))
    env.reset(seed=1)
    bank = env.physics.bank
    p0 = bank.pressure[0].copy()
    steps = int(round(LEG.regulator_time_constant / env.dt))
    for _ in range(steps):
        env.step(np.ones(4, np.float32))  # 0.8 MPa on every regulator, the leg held before its drop
    expected = LEG.max_pressure + (p0 - LEG.max_pressure) * np.exp(-1.0)  # Chandrapal2011 eq. 7.3 after T_m
    np.testing.assert_allclose(bank.pressure[0], expected, rtol=0.02)


def test_observation_is_si_and_named():
    """Pressures in Pa, the foot force in N, the ellipse's semi-axes in m (Fig. 7's numbers in mm)."""
    env = QuadrupedLegEnv(task="stiffness", sensor_noise=0.0)
    obs, _ = env.reset(seed=4)
    task, physics = world(env)
    for _ in range(20):
        obs, *_ = env.step(np.zeros(4, np.float32))
    layout = env.layout
    assert layout.names == (
        "joint_angle",
        "joint_velocity",
        "pressure",
        "foot_force",
        "height",
        "vertical_velocity",
        "ellipse_a",
        "ellipse_b",
        "ellipse_theta",
    )
    assert [layout.field(name).unit for name in ("pressure", "foot_force", "ellipse_a")] == ["Pa", "N", "m"]
    np.testing.assert_array_equal(layout.get(obs, "pressure"), physics.bank.pressure[0])
    assert 0.2e6 < layout.get(obs, "pressure").min() < LEG.max_pressure  # Pa, not MPa
    force = layout.get(obs, "foot_force")
    assert force == task.foot_force(physics)[0] and 0.5 * task.weight < force < 2.0 * task.weight  # N, standing
    np.testing.assert_array_equal(layout.get(obs, "joint_angle"), task.joint_angles(physics)[0])
    a, b, theta = task.ellipse()[0]
    np.testing.assert_allclose([layout.get(obs, "ellipse_a"), layout.get(obs, "ellipse_b")], [a * 1e-3, b * 1e-3])
    assert layout.get(obs, "ellipse_theta") == theta
    assert FIG7_ELLIPSES[1][0] >= a >= FIG7_ELLIPSES[2][0]  # between Fig. 7(c) and 7(d)


@pytest.mark.parametrize("task_name", ["land", "hop", "stiffness"])
def test_reward_is_the_sum_of_its_named_terms(task_name):
    env = QuadrupedLegEnv(task=task_name)
    obs, _ = env.reset(seed=6)
    policy = BASELINES["hop_thrust" if task_name == "hop" else "stiffness_ellipse"](env)
    names = {
        "land": ["overload", "impact_speed", "on_stop", "bottom_out"],
        "hop": ["apex"],
        "stiffness": ["stiffness_error"],
    }[task_name]
    nonzero = 0
    for _ in range(150):
        obs, reward, terminated, truncated, info = env.step(policy.predict(obs)[0])
        terms = info["reward_terms"]
        assert list(terms) == names
        assert reward == sum(terms.values())
        nonzero += reward != 0.0
        if terminated or truncated:
            break
    assert nonzero > 0


def test_land_holds_the_leg_until_its_pressures_settle_then_drops_it_from_the_drop_height():
    env = RecordingLeg(task="land", sensor_noise=0.0, drop_height=(0.2, 0.2))
    task, physics = world(env)
    layout = env.layout
    policy = BASELINES["fixed_cocontraction"](env)
    obs, _ = env.reset(seed=3)
    height, p0 = layout.get(obs, "height"), physics.bank.pressure[0].copy()
    for _ in range(task.hold_steps):  # the joints move freely under the muscles while the slider is held
        obs, reward, terminated, _, info = env.step(policy.predict(obs)[0])
        assert task.held[0] and reward == 0.0 and not terminated and info["metrics"]["peak_grf_n"] == 0.0
        assert layout.get(obs, "height") == pytest.approx(height, abs=1e-4)
        assert abs(layout.get(obs, "vertical_velocity")) < 5e-3  # within the 0.01 m/s noise
    assert task.hold_steps == 50  # 5 regulator time constants of 0.1 s
    assert np.all(np.abs(p0 - 0.5e6) > 0.1e6)  # 0.25-0.35 MPa at the start,
    np.testing.assert_allclose(physics.bank.pressure[0], 0.5e6, rtol=0.02)  # settled: the hip still sways
    task.samples.clear()
    obs, *_ = env.step(policy.predict(obs)[0])
    assert not task.held[0] and layout.get(obs, "vertical_velocity") < -0.05  # released: falling
    clearance = -np.array(task.samples)[:, 1]
    fall = 0.5 * 9.81 * (np.arange(1, len(clearance) + 1) * task.pneumatic_dt) ** 2
    np.testing.assert_allclose(clearance, 0.2 - fall, atol=5e-4)  # a free fall from 0.2 m of foot clearance


def test_planner_lands_ten_seeded_drops_softer_than_co_contraction_without_bottoming_out():
    env = QuadrupedLegEnv(task="land")  # 0.1-0.3 m, Lei2017 eq. 4's share of the forebody on the slider
    planner = [run(env, BASELINES["stiffness_ellipse"](env), s, 1000) for s in range(10)]
    fixed = [run(env, BASELINES["fixed_cocontraction"](env), s, 1000) for s in range(10)]
    weight = env.task.weight
    assert sum(m["bottomed_out"] for m in planner) == 0  # hip, knee and ankle stay off their stops
    assert all(m["at_rest"] for m in planner + fixed)  # and come to rest standing within the 10 s episode
    saved = [1.0 - p["peak_grf_n"] / f["peak_grf_n"] for p, f in zip(planner, fixed)]
    assert min(saved) > 0.06  # lower on every drop (7.6-11.5 % measured): a soft ellipse realized as planned
    assert all(m["peak_grf_stance_n"] == m["peak_grf_n"] for m in planner + fixed)  # it comes after the impact
    assert all(m["peak_grf_raw_n"] >= m["peak_grf_n"] > 3 * weight for m in planner + fixed)
    assert all(m["return"] > -BOTTOM_OUT_COST for m in planner + fixed)  # bottoming out costs more than any landing
    assert np.mean([m["return"] for m in planner]) > np.mean([m["return"] for m in fixed])


def test_bottoming_out_scores_below_co_contraction_whatever_ground_force_it_saves():
    env = QuadrupedLegEnv(task="land")
    for seed in (0, 1):  # 0.2 MPa co-contraction lands softer on its stops than 0.5 MPa off them
        soft, stiff = (run(env, BASELINES["fixed_cocontraction"](env, pressure=p), seed) for p in (0.2e6, 0.5e6))
        assert soft["bottomed_out"] == 1.0 and stiff["bottomed_out"] == 0.0
        assert soft["peak_grf_n"] < stiff["peak_grf_n"]
        assert soft["return"] < stiff["return"] - 0.5 * BOTTOM_OUT_COST


@pytest.mark.parametrize("baseline", ["stiffness_ellipse", "fixed_cocontraction"])
def test_landing_foot_ball_sinks_a_few_mm_as_hertz_law_of_rubber(baseline):
    env = RecordingLeg(task="land", sensor_noise=0.0, drop_height=(0.3, 0.3))  # the highest drop of the task
    run(env, BASELINES[baseline](env), 0, env.task.hold_steps + 60)
    force, sink = np.array(env.task.samples).T
    assert 80.0 < force.max() and sink.max() < 0.004  # a rubber foot ball, not the 16-19 mm of a soft contact
    # Hertz at the raw peak: co-contraction +25 %; the planner +37 % (the same 3.1 mm sink at a 11 % lower peak)
    assert sink.max() == pytest.approx(LEG.hertz_sink(force.max()), rel=0.4)


def test_landing_peak_is_set_by_the_links_on_the_ankle_spring_not_by_the_joint_stiffness():
    env = QuadrupedLegEnv(task="land", sensor_noise=0.0)
    steps = env.task.hold_steps + 60
    for seed in range(3):  # co-contraction at 0.5 and 0.8 MPa: the same posture, 1.6x the stiffness
        soft, stiff = (run(env, BASELINES["fixed_cocontraction"](env, pressure=p), seed, steps) for p in (0.5e6, 0.8e6))
        assert stiff["peak_grf_raw_n"] == pytest.approx(soft["peak_grf_raw_n"], rel=0.05)  # a mass on them: +26 %


@pytest.mark.parametrize("baseline", ["stiffness_ellipse", "fixed_cocontraction"])
def test_landing_joints_are_stiffened_by_the_air_trapped_behind_the_slow_regulators(baseline):
    env = QuadrupedLegEnv(task="land", sensor_noise=0.0)
    task, physics = world(env)
    policy = BASELINES[baseline](env)
    obs, _ = env.reset(seed=0)
    while task.foot_force(physics)[0] == 0.0:  # fall to the first contact
        obs, *_ = env.step(policy.predict(obs)[0])
    bank = physics.bank
    q0, p0, tau0 = task.joint_angles(physics)[0], bank.pressure[0].copy(), LEG.moment_arms @ bank.force[0]
    for _ in range(3):  # 30 ms of loading, well inside the regulators' T = 0.1 s
        obs, *_ = env.step(policy.predict(obs)[0])
    realized = -(LEG.moment_arms @ bank.force[0] - tau0) / (task.joint_angles(physics)[0] - q0)
    regulated = model_joint_stiffness(q0, p0)  # constant pressures: what the planner plans
    closed = joint_stiffness(closed_chamber_stiffness(p0, LEG.muscle_lengths(q0)))  # no air through the valves
    assert np.all(closed > 1.8 * regulated)  # the braid's volume change doubles the stiffness of a sealed muscle
    assert np.all(realized > 1.5 * regulated) and np.all(realized < 1.05 * closed)


def test_planner_tracks_the_desired_stiffness_far_better_than_fixed_cocontraction():
    """Lei2017 Figs. 9-10: "better tracking effectiveness" with the planner and its PID, curves
    only (no number to band around), so a direction: one-sided against co-contraction. Predicted
    (the paper's gains; nothing tuned on the error); the page's held-out seeds give 0.81 against
    6.25 N m/rad."""
    env = QuadrupedLegEnv(task="stiffness")
    planner = run(env, BASELINES["stiffness_ellipse"](env), 3, 300)["stiffness_rmse_nm_per_rad"]
    fixed = run(env, BASELINES["fixed_cocontraction"](env), 3, 300)["stiffness_rmse_nm_per_rad"]
    assert planner < 0.3 * fixed


def test_stiffness_reward_and_metric_use_the_true_joint_stiffness():
    env = QuadrupedLegEnv(task="stiffness", sensor_noise=0.0)
    task, physics = world(env)
    env.reset(seed=5)
    errors = []
    for _ in range(30):
        *_, reward, _, _, info = env.step(np.zeros(4, np.float32))
        k = model_joint_stiffness(task.joint_angles(physics)[0], physics.bank.pressure[0])
        np.testing.assert_allclose(info["joint_stiffness"], k, rtol=1e-4)  # the bank: one physics step stale
        np.testing.assert_allclose(info["desired_stiffness"], task.desired_stiffness(physics)[0])
        errors.extend(info["joint_stiffness"] - info["desired_stiffness"])
        assert reward == pytest.approx(-np.mean((np.array(errors[-2:]) / 10.0) ** 2))
    assert info["metrics"]["stiffness_rmse_nm_per_rad"] == pytest.approx(np.sqrt(np.mean(np.square(errors))))


def test_hop_error_is_the_distance_of_the_flight_apex_to_the_target():
    env = QuadrupedLegEnv(task="hop", sensor_noise=0.0)
    obs, info = env.reset(seed=2)
    target = env.layout.get(obs, "target_height")
    assert target == env.task.target[0]
    assert info["metrics"]["hop_height_error_m"] == pytest.approx(target)  # no apex yet
    env.physics.qpos[0, 0] += 0.05  # lift the standing leg 5 cm: it falls from an apex of 5 cm
    for _ in range(5):
        *_, info = env.step(np.zeros(4, np.float32))
    assert info["metrics"]["hop_height_error_m"] == pytest.approx(abs(0.05 - target), abs=2e-3)


def test_hop_thrust_hops_closer_to_the_target_than_co_contraction():
    env = QuadrupedLegEnv(task="hop")
    for seed in range(3):
        hop = run(env, BASELINES["hop_thrust"](env), seed, 500)
        fixed = run(env, BASELINES["fixed_cocontraction"](env), seed, 500)
        assert fixed["hop_height_error_m"] == pytest.approx(env.task.target[0])  # co-contraction never takes off
        assert hop["hop_height_error_m"] < 0.6 * fixed["hop_height_error_m"]
        assert hop["bottomed_out"] == 0.0


@pytest.mark.parametrize(
    "task_name, baseline, steps",
    [("land", "stiffness_ellipse", 260), ("hop", "hop_thrust", 150), ("stiffness", "fixed_cocontraction", 60)],
)
def test_baseline_on_four_worlds_plays_each_worlds_single_env_episode(task_name, baseline, steps):
    """Per-world policy state: world i of a 4-world vector env (seed 10 + i, same-step autoreset,
    episode_start passed on) gives bitwise the episode of the single env seeded 10 + i."""
    vec = gym.make_vec(ENV_ID, num_envs=4, vectorization_mode="vector_entry_point", nthread=1, task=task_name)
    policy = BASELINES[baseline](vec)
    obs, _ = vec.reset(seed=10)
    starts, trace, ends = np.ones(4, bool), [], 0
    for _ in range(steps):
        actions, _ = policy.predict(obs, episode_start=starts)
        obs, reward, terminated, truncated, _ = vec.step(actions)
        starts = terminated | truncated
        ends += starts.sum()
        trace.append((obs.copy(), reward))
    vec.close()
    if task_name == "land":
        assert ends > 0  # some worlds landed, came to rest and started a new drop meanwhile
    for i in range(4):
        env = gym.make(ENV_ID, task=task_name)
        single = BASELINES[baseline](env)
        obs, _ = env.reset(seed=10 + i)
        for t in range(steps):
            obs, reward, terminated, truncated, _ = env.step(single.predict(obs)[0])
            if terminated or truncated:
                obs, _ = env.reset()
                single.reset()
            np.testing.assert_array_equal(obs, trace[t][0][i], err_msg=f"world {i}, step {t}")
            assert reward == trace[t][1][i]
        env.close()


@pytest.mark.parametrize("body_mass", [LEG.slider_mass, LEG.m1])  # Lei2017 eq. 4's share, the whole forebody
def test_standing_leg_carries_its_weight_and_the_ankle_spring_balances_the_foot_force(body_mass):
    env = QuadrupedLegEnv(task="stiffness", sensor_noise=0.0, body_mass=body_mass)
    task, physics = world(env)
    policy = BASELINES["fixed_cocontraction"](env)  # a stiff hold: at rest within 1.5 s
    obs, _ = env.reset(seed=0)
    for _ in range(150):
        obs, *_ = env.step(policy.predict(obs)[0])
    assert env.model.body("forebody").mass[0] == body_mass
    assert task.weight == pytest.approx((body_mass + LEG.m2 + LEG.m3 + LEG.foot_mass) * 9.81)
    assert task.foot_force(physics)[0] == pytest.approx(task.weight, rel=0.01)  # at rest the floor carries the leg
    assert -task.foot_clearance(physics)[0] == pytest.approx(LEG.hertz_sink(task.weight), rel=0.15)  # 0.5-0.7 mm
    model = physics.world_model(0)  # world 0's model (its muscles' bias) and state, forwarded
    data = physics.batch.get_data(0)
    mujoco.mj_forward(model, data)
    (contact,) = data.contact[: data.ncon]
    local = np.zeros(6)
    mujoco.mj_contactForce(model, data, 0, local)
    on_foot = contact.frame.reshape(3, 3).T @ local[:3]  # world frame; the normal points from the floor to the ball
    foot, ankle = model.body("foot").id, model.joint("ankle").id
    axis, anchor = data.xaxis[ankle], data.xanchor[ankle]
    weight = [0.0, 0.0, -9.81 * LEG.foot_mass]
    moment = np.cross(contact.pos - anchor, on_foot) + np.cross(data.xipos[foot] - anchor, weight)
    assert task.ankle_angle(physics)[0] > 0.0  # the foot ball is pushed toward the horizontal
    assert LEG.ankle_stiffness * task.ankle_angle(physics)[0] == pytest.approx(np.dot(moment, axis), rel=0.01)


def test_params_set_the_model_and_the_tasks_numbers():
    """A stiffer ankle and heavier thigh passed as `params` reach the compiled model; the weight,
    flexion stops and hold follow the leg."""
    leg = replace(LEG, ankle_stiffness=30.0, m2=0.5, regulator_time_constant=0.05)
    env = QuadrupedLegEnv(params=leg, body_mass=0.6)
    model, task = env.model, env.task
    assert model.jnt_stiffness[model.joint("ankle").id] == 30.0 and model.body("thigh").mass[0] == 0.5
    assert model.body("forebody").mass[0] == 0.6 and task.leg.slider_mass == 0.6 and LEG.slider_mass == 0.3
    assert task.weight == pytest.approx((0.6 + 0.5 + LEG.m3 + LEG.foot_mass) * 9.81)
    assert task.hold_steps == 25
    np.testing.assert_allclose(task.flexion_stops, LEG.flexion_stops - np.radians(0.5))


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({"task": "fly"}, "task"),
        ({"drop_height": (0.3, 0.1)}, "drop_height"),
        ({"body_mass": 0.0}, "body_mass"),
        ({"body_mass": 3.0}, "body_mass"),
        ({"hop_height": (0.0, 0.1)}, "hop_height"),
        ({"stiffness_segment": 0.0}, "stiffness_segment"),
        ({"params": "leg"}, "params"),
        ({"params": replace(LEG, slider_mass=5.0)}, "body_mass"),
    ],
)
def test_bad_arguments_raise_naming_the_parameter(kwargs, word):
    with pytest.raises(ValueError, match=word):
        QuadrupedLegEnv(**kwargs)
