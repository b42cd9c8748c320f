"""PAM/BipedWalk-v1: pneumatics (Li2025 §3.2, §5.2), the force plate, the gait clock, the reward,
the walking controller's state machine (Li2025 §5.2, Tables 1-3) and its worlds."""

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy

import pam_envs  # noqa: F401  (registers the ids)
from experiments import biped_walk as trace
from pam_envs.baselines.biped_walk import PHASES, TABLE2, TABLE3_EARLY, TABLE3_LATE, SlipParams, SlipWalker, slip
from pam_envs.envs.base import PamEnv
from pam_envs.envs.biped_walk import (
    CLOSED,
    EXHAUST,
    MODE_EDGES,
    N_PAM,
    PID,
    SUPPLY,
    TABLE1,
    BipedWalkEnv,
    BipedWalkTask,
    GaitClock,
    foot_forces,
    observation_layout,
)
from pam_envs.pneumatics.constants import P_ATM
from pam_envs.robots import biped
from pam_envs.robots.biped import PARAMS
from pam_envs.sb3 import make_vec_env

SUPPLY_PA = PARAMS.supply_pressure
LAYOUT = observation_layout()


def action(target, mode):
    """Env action from gauge targets (Pa, 12) and valve modes (12)."""
    middle = {EXHAUST: -1.0, CLOSED: -0.25, PID: 0.25, SUPPLY: 1.0}
    return np.concatenate([2 * np.asarray(target) / SUPPLY_PA - 1, [middle[m] for m in mode]]).astype(np.float32)


def held_env():
    env = BipedWalkEnv(hold_s=5.0, sensor_noise=0.0)
    env.reset(seed=0)
    return env


def pressure(env):
    """The chambers' gauge pressures (Pa, 12)."""
    return env.physics.bank.pressure[0]


def test_mode_encoding_bands():
    assert np.digitize([-1.0, -0.25, 0.25, 1.0], MODE_EDGES).tolist() == [EXHAUST, CLOSED, PID, SUPPLY]


def test_constructor_arguments_are_validated():
    for kwargs, word in (
        ({"hold_s": -1.0}, "hold_s"),
        ({"air_cost": 1e3}, "air_cost"),
        ({"start_noise": 0.5}, "start_noise"),
        ({"params": "stiff"}, "params"),
    ):
        with pytest.raises(ValueError, match=word):
            BipedWalkEnv(**kwargs)
    with pytest.raises(ValueError, match="lowest_margin"):
        SlipParams(lowest_margin=1.0)


def test_pid_reaches_table3_late_pressures_within_200_ms():
    """Li2025 §5.2.3: the late-stage PID of the swing leg reaches the specified pressures within
    200 ms (tolerance 5 % as the initialization's, §5.2.1). On the held robot's left leg, in the
    air: from the support leg's pressures (Table 1, right leg) to Table 3's late stage."""
    env = held_env()
    for _ in range(40):  # the left leg to the support leg's pressures
        env.step(action(np.concatenate([TABLE1[6:], TABLE1[6:]]), [PID] * N_PAM))
    np.testing.assert_allclose(pressure(env)[:6], TABLE1[6:], rtol=0.1)  # the hips' ±10 % ripple
    target = np.concatenate([TABLE3_LATE, TABLE1[6:]])
    reached = np.full(6, np.inf)
    for k in range(1, 41):  # 200 ms at 200 Hz
        env.step(action(target, [PID] * N_PAM))
        inside = np.abs(pressure(env)[:6] - TABLE3_LATE) <= 0.05 * TABLE3_LATE
        reached = np.where(inside & np.isinf(reached), k * env.dt, reached)
    assert np.all(reached <= 0.2), reached
    assert np.any(reached >= 0.1)  # the 0.5 <-> 0.1 MPa hip muscles need most of it


def test_solenoid_exhaust_empties_and_supply_fills_like_the_open_proportional_valve():
    """The solenoid exhausts to atmosphere; its supply fills each chamber as fast per m^2 of
    orifice as the fully open proportional valve (one orifice law, valves of one size class,
    BipedParams): the solenoid's rapid action (Li2025 §3.2) is being fully open whatever the
    target, commanded at 200 Hz, not a larger orifice."""
    env = held_env()
    target = np.full(N_PAM, SUPPLY_PA)
    for _ in range(200):  # 1 s: the large knee and ankle extensors take most of it
        env.step(action(target, [EXHAUST] * N_PAM))
    assert np.all(pressure(env) < 0.02e6)
    start = pressure(env).copy()
    for _ in range(10):  # 50 ms, Table 2's action time of #4, #5: left by solenoid, right by PID
        env.step(action(target, [SUPPLY] * 6 + [PID] * 6))
    rise = pressure(env) - start
    assert np.all(rise > 0.04e6)
    prop_area = np.asarray(PARAMS.prop_area)
    assert np.all((prop_area / PARAMS.solenoid_area > 0.5) & (prop_area / PARAMS.solenoid_area < 2.0))
    np.testing.assert_allclose(rise[:6] / PARAMS.solenoid_area, rise[6:] / prop_area, rtol=0.35)  # hips near supply


def air_mass(env):
    """(p_abs V) of each chamber, proportional to its air mass (isothermal)."""
    bank = env.physics.bank
    volume = bank.volume_law.volume(env.physics.pam_length()[0]) + bank.dead_volume
    return (pressure(env) + P_ATM) * volume


def test_held_start_right_foot_on_the_ground_left_foot_in_the_air():
    """Li2025 §5.1: held upright with the left leg forward, not touching the ground, and the
    right leg back, touching it. The hands hold x, height and pitch, the right foot pressed into
    the ground (`hold_press`) carries part of the weight; closed valves keep the air (p V) while
    the legs settle."""
    env = held_env()
    m0, (x0, z0, pitch0) = air_mass(env), env.data.qpos[:3]
    mass = float(env.model.body_subtreemass[1])
    g = -env.model.opt.gravity[2]
    forces = []
    for k in range(100):
        _, _, _, _, info = env.step(action(TABLE1, [CLOSED] * N_PAM))
        if k >= 50:
            forces.append(info["grf"][:, 1])
    forces = np.array(forces)
    np.testing.assert_allclose(air_mass(env), m0, rtol=0.02)
    x, z, pitch = env.data.qpos[:3]
    assert abs(x - x0) < 1e-3 and abs(z - z0) < 1e-3 and abs(pitch - pitch0) < 1e-3
    assert forces[:, 0].max() == 0.0  # left foot in the air
    assert 0.1 * mass * g < forces[:, 1].min() and forces[:, 1].max() < mass * g  # right foot: part of the weight
    toe = env.data.site_xpos[[env.model.site(f"toe_{leg}").id for leg in ("left", "right")], 0]
    assert toe[0] > toe[1] + 0.2  # left leg forward


def test_force_plate_carries_the_weight_impulse_momentum():
    """Released from standing, ∫(GRF_z - m g) dt = m Δv_z of the COM (Newton), the feet's
    contact forces summed as a force plate would."""
    env = BipedWalkEnv(hold_s=0.0, sensor_noise=0.0)
    env.reset(seed=0)
    mass = float(env.model.body_subtreemass[1])
    g = -env.model.opt.gravity[2]
    com = [env.data.subtree_com[1][2]]
    impulse = 0.0
    steps = 40
    for _ in range(steps):
        _, _, terminated, _, info = env.step(action(TABLE1, [PID] * N_PAM))
        assert not terminated
        impulse += (info["grf"][:, 1].sum() - mass * g) * env.dt
        com.append(env.data.subtree_com[1][2])
    velocity_change = (com[-1] - com[-2]) / env.dt - (com[1] - com[0]) / env.dt
    assert impulse == pytest.approx(mass * velocity_change, abs=0.1 * mass * g * steps * env.dt)


def contact_loop(model, data):
    """The force plate summed over `data.contact` with `mj_contactForce`: per leg the GRF on the
    foot (N, world x and z) and its centre of pressure (m, x and z)."""
    floor, feet = model.geom("floor").id, [model.body(f"foot_{leg}").id for leg in ("left", "right")]
    grf, cop, weight, local = np.zeros((2, 2)), np.zeros((2, 2)), np.zeros(2), np.zeros(6)
    for i in range(data.ncon):
        contact = data.contact[i]
        if floor not in (contact.geom1, contact.geom2):
            continue
        robot_geom = contact.geom2 if contact.geom1 == floor else contact.geom1
        if model.geom_bodyid[robot_geom] not in feet:
            continue
        leg = feet.index(model.geom_bodyid[robot_geom])
        mujoco.mj_contactForce(model, data, i, local)
        force = contact.frame.reshape(3, 3).T @ local[:3]  # on geom2, world frame
        force = force if contact.geom2 == robot_geom else -force
        grf[leg] += force[[0, 2]]
        cop[leg] += max(force[2], 0.0) * contact.pos[[0, 2]]
        weight[leg] += max(force[2], 0.0)
    on = weight > 0
    cop[on] /= weight[on, None]
    return grf, cop


def test_contact_sensors_give_the_contact_loops_force_plate():
    """The pads' contact sensors (bindable per world) give the GRF and centre of pressure that a
    loop over the contacts with `mj_contactForce` gives, up to the summation order, on a scratch
    MjData of the env's model kicked around by random joint torques through landings and stances."""
    model = biped.build_spec().compile()
    data = mujoco.MjData(model)
    adr = np.array([[model.sensor(f"grf_{pad}_{leg}").adr[0] for pad in biped.PADS] for leg in biped.LEGS])
    rng = np.random.default_rng(0)
    data.qpos[1] = -0.05
    loaded = 0
    for k in range(3000):
        data.qfrc_applied[3:] = rng.normal(0.0, 3.0, model.nv - 3)
        if k % 500 == 0:
            data.qpos[1] += 0.03  # lift: touchdowns again
        mujoco.mj_step(model, data)
        grf, cop = foot_forces(data.sensordata[None], adr)
        expected_grf, expected_cop = contact_loop(model, data)
        np.testing.assert_allclose(grf[0], expected_grf, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(cop[0], expected_cop, rtol=1e-12, atol=1e-12)
        loaded += int(np.count_nonzero(expected_grf[:, 1] > 1.0))
    assert loaded > 1000  # not vacuous: the feet carried load in most samples


def test_reward_terms_sum_to_the_reward_and_are_zero_while_held():
    env = BipedWalkEnv(hold_s=0.05)
    env.reset(seed=5)
    env.action_space.seed(5)
    for _k in range(40):
        _, reward, terminated, _, info = env.step(env.action_space.sample())
        terms = info["reward_terms"]
        assert list(terms) == ["forward_velocity", "alive", "air"]
        assert reward == sum(terms.values())
        if not info["released"]:
            assert reward == 0.0
        else:
            assert terms["alive"] == 0.1 and terms["air"] <= 0.0
        if terminated:
            break
    assert info["released"]


def clock_metrics(events, duration, dt=0.005):
    """The gait clock's metrics for switch events {time (s): (left, right)}; the right foot starts
    on the ground and each touchdown lands 0.2 m ahead of the other foot."""
    clock = GaitClock(1)
    state, toe = (0, 1), np.array([0.0, 0.0])
    for k in range(int(duration / dt)):
        t = round(k * dt, 3)
        new = events.get(t, state)
        for leg in range(2):
            if new[leg] and not state[leg]:
                toe[leg] = toe[1 - leg] + 0.2
        state = new
        clock.update(np.array([t]), np.array([state], dtype=bool), toe[None].copy(), np.array([True]))
    return {name: float(value[0]) for name, value in clock.metrics().items()}


def test_gait_clock_durations_and_steps():
    """Switch events of two strides -> the durations the paper reports (Li2025 §6.1)."""
    # right starts on the ground, left touches down at 0.1 s, ...
    events = {0.1: (1, 1), 0.18: (1, 0), 0.9: (1, 1), 0.98: (0, 1), 1.67: (1, 1), 1.75: (1, 0)}
    m = clock_metrics(events, 1.8)
    assert m["double_support_s"] == pytest.approx(0.08)
    assert m["stance_s"] == pytest.approx(np.mean([0.88, 0.85]))  # left 0.1-0.98, right 0.9-1.75
    assert m["swing_s"] == pytest.approx(np.mean([0.72, 0.69]))  # right 0.18-0.9, left 0.98-1.67
    assert m["gait_cycle_s"] == pytest.approx(1.57)  # left touchdowns 0.1 -> 1.67
    assert m["steps"] == 3.0
    assert m["alternating_fraction"] == 1.0  # left, right, left, each 0.7 s apart


def test_alternating_fraction_counts_in_phase_touchdowns_as_a_hop():
    """Two alternating touchdowns, then the legs land together (20 ms apart: in phase), twice:
    2 of the 6 touchdowns alternate. A touchdown by the same leg again does not alternate."""
    events = {
        0.1: (1, 1),
        0.18: (1, 0),
        0.9: (1, 1),  # left, then right: alternating
        1.2: (0, 0),
        1.5: (1, 0),
        1.52: (1, 1),  # both in the air, left and right land together
        1.8: (0, 0),
        2.1: (0, 1),
        2.12: (1, 1),
    }  # again, right first
    assert clock_metrics(events, 2.3)["alternating_fraction"] == pytest.approx(2 / 6)
    bounce = {0.1: (1, 1), 0.2: (1, 0), 0.5: (0, 0), 0.8: (1, 0)}  # left lands, lifts, lands again
    assert clock_metrics(bounce, 1.0)["alternating_fraction"] == pytest.approx(1 / 2)


def test_gait_clock_worlds_are_independent():
    """Two worlds of one clock: the second hops first, is restarted at 0.2 s and then gets the
    first's events 0.3 s later; each gives the single-world clock's metrics of its own events."""
    events = {0.1: (1, 1), 0.18: (1, 0), 0.9: (1, 1), 0.98: (0, 1), 1.67: (1, 1), 1.75: (1, 0)}
    hop = {0.05: (1, 1), 0.1: (0, 0), 0.15: (1, 0)}
    clock, toe, states = GaitClock(2), np.zeros((2, 2)), [(0, 1), (0, 1)]
    for k in range(int(2.4 / 0.005)):
        t = round(k * 0.005, 3)
        if t == 0.2:
            clock.reset(np.array([1]))
            states[1] = (0, 1)
        for world, new in enumerate(
            (events.get(t, states[0]), hop.get(t, states[1]) if t < 0.2 else events.get(round(t - 0.3, 3), states[1]))
        ):
            for leg in range(2):
                if new[leg] and not states[world][leg]:
                    toe[world, leg] = toe[world, 1 - leg] + 0.2
            states[world] = new
        clock.update(np.array([t, t - 0.3]), np.array(states, dtype=bool), toe.copy(), np.array([True, True]))
    alone = clock_metrics(events, 2.1)
    for name, value in clock.metrics().items():
        assert value[0] == pytest.approx(alone[name]) and value[1] == pytest.approx(alone[name]), name


def obs(q_left, q_right, pressures, switches):
    o = np.zeros(LAYOUT.size)
    o[LAYOUT["joint_angle"]] = np.concatenate([q_left, q_right])
    o[LAYOUT["pressure"]] = pressures
    o[LAYOUT["foot_switch"]] = switches
    return o


def modes(act):
    return np.digitize(act[N_PAM:], MODE_EDGES)


def test_observation_fields_are_named_in_si_units():
    env = BipedWalkEnv(sensor_noise=0.0)
    observation, _ = env.reset(seed=0)
    assert env.layout.names == (
        "joint_angle",
        "joint_velocity",
        "pressure",
        "foot_switch",
        "pitch",
        "pitch_rate",
        "forward_velocity",
        "vertical_velocity",
    )
    assert env.layout.size == env.observation_space.shape[0] == 30
    np.testing.assert_array_equal(env.layout.get(observation, "pressure"), pressure(env))  # Pa
    assert env.layout.get(observation, "foot_switch").tolist() == [0.0, 1.0]  # the right foot down
    joints = [env.data.joint(f"{joint}_{leg}").qpos[0] for leg in biped.LEGS for joint in biped.JOINTS]
    np.testing.assert_array_equal(env.layout.get(observation, "joint_angle"), joints)  # rad


def test_controller_initializes_to_table1_then_runs_tables_2_and_3():
    walker = SlipWalker(SlipParams(init_s=0.01))
    stand = np.radians([0.0, 20.0, 0.0])
    a, _ = walker.predict(obs(stand, stand, TABLE1, [0, 1]))
    np.testing.assert_allclose((a[:N_PAM] + 1) / 2 * SUPPLY_PA, TABLE1, rtol=1e-6)  # Table 1 by PID
    assert np.all(modes(a) == PID)
    walker.predict(obs(stand, stand, TABLE1, [0, 1]))
    a, _ = walker.predict(obs(stand, stand, TABLE1, [0, 1]))  # released: the right leg pushes (Table 2)
    assert modes(a)[6:11].tolist() == [m for m, _ in TABLE2[:5]] and np.all(modes(a)[:6] == PID)
    # left touchdown: SLIP control of #6 (PID), the others closed, until the lowest point
    a, _ = walker.predict(obs(stand, stand, TABLE1, [1, 1]))
    assert PHASES[walker.phase[0, 0]] == "stance_slip" and modes(a)[5] == PID and np.all(modes(a)[:5] == CLOSED)
    p6 = biped.slip_pressure(stand, TABLE1[:6], biped.force_law())
    assert (a[5] + 1) / 2 * SUPPLY_PA == pytest.approx(p6, rel=1e-5)
    deeper = stand + np.radians([0, 8, -2])  # θ_K + θ_A falls (knee flexes more), then rises
    walker.predict(obs(deeper, stand, TABLE1, [1, 1]))
    a, _ = walker.predict(obs(stand, stand, TABLE1, [1, 1]))
    assert PHASES[walker.phase[0, 0]] == "stance_support"
    assert modes(a)[:6].tolist() == [m for m, _ in TABLE2[:5]] + [PID]  # Table 2, #6 by SLIP
    for _ in range(int(0.06 / walker.dt)):  # after 50 ms #4, #5 close; #1, #2 act for 80 ms
        a, _ = walker.predict(obs(stand, stand, TABLE1, [1, 1]))
    assert modes(a)[:5].tolist() == [SUPPLY, EXHAUST, CLOSED, CLOSED, CLOSED]
    # right liftoff: early swing (Table 3 solenoids), then the late stage's PID
    a, _ = walker.predict(obs(stand, stand, TABLE1, [1, 0]))
    assert modes(a)[6:].tolist() == [m for m, _ in TABLE3_EARLY]
    for _ in range(int(0.09 / walker.dt)):
        a, _ = walker.predict(obs(stand, stand, TABLE1, [1, 0]))
    assert np.all(modes(a)[6:] == PID)
    np.testing.assert_allclose((a[6:N_PAM] + 1) / 2 * SUPPLY_PA, TABLE3_LATE, rtol=1e-6)


def test_slip_off_closes_pam6_in_stance():
    walker = SlipWalker(SlipParams(init_s=0.0, slip_on=0.0))
    stand = np.radians([0.0, 20.0, 0.0])
    walker.predict(obs(stand, stand, TABLE1, [0, 1]))
    a, _ = walker.predict(obs(stand, stand, TABLE1, [1, 1]))
    assert modes(a)[5] == CLOSED and modes(a)[11] == CLOSED


def test_slip_solver_rows_are_independent():
    """The batched eq. 11 solver gives each leg the single leg's answer, whatever the others."""
    rng = np.random.default_rng(1)
    q = rng.uniform(biped.Q_RANGE[:, 0], biped.Q_RANGE[:, 1], (20, 3))
    p = rng.uniform(0.0, SUPPLY_PA, (20, 6))
    law = biped.force_law()
    alone = [biped.slip_pressure(a, b, law) for a, b in zip(q, p)]
    np.testing.assert_array_equal(biped.slip_pressure(q, p, law), alone)


class FineTask(BipedWalkTask):
    pneumatic_dt = 0.0005


class FineEnv(PamEnv):
    task_class = FineTask


def test_pneumatic_step_is_converged():
    """The chamber/valve integration at the env's pneumatic_dt follows the finest the env allows,
    the physics step (0.5 ms), within 3 % of supply through supply, PID and exhaust phases (the
    hip PAMs' 60 Hz PID loops are the most sensitive: 0.8 % here, 3.7 % at a 2.5 ms step)."""
    traces = []
    for cls in (BipedWalkEnv, FineEnv):
        env = cls(hold_s=5.0, sensor_noise=0.0)
        env.reset(seed=0)
        trace = []
        for k in range(30):  # supply 50 ms (Table 2), then PID to Table 3, exhaust, hold
            mode = [SUPPLY] * N_PAM if k < 10 else [PID] * N_PAM if k < 20 else [EXHAUST] * 6 + [CLOSED] * 6
            env.step(action(np.concatenate([TABLE3_LATE, TABLE3_LATE]), mode))
            trace.append(pressure(env).copy())
        traces.append(np.array(trace))
    assert np.abs(traces[0] - traces[1]).max() < 0.03 * SUPPLY_PA


def test_reset_restores_everything_same_seed_same_episode_on_one_instance():
    """A second episode on the same env replays the first (valves, switches, gait clock)."""
    env = BipedWalkEnv(hold_s=0.05)
    runs = []
    for _ in range(2):
        walker = slip(env, init_s=0.05)
        observation, _ = env.reset(seed=3)
        trace = []
        for _ in range(120):
            observation, reward, terminated, _, info = env.step(walker.predict(observation)[0])
            trace.append(np.append(observation, [reward, *info["metrics"].values()]))
            if terminated:
                break
        runs.append(np.array(trace))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_params_are_passed_in_never_mutated():
    """A robot with other numbers is built from them (its model, ropes and start pose), and the
    module's `PARAMS` and a default env stay as they were."""
    before = BipedWalkEnv(sensor_noise=0.0).reset(seed=0)[0]
    other = biped.BipedParams(theta_h0=PARAMS.theta_h0 + np.radians(2.0), hold_press=0.005)
    env = gym.make("PAM/BipedWalk-v1", params=other, sensor_noise=0.0)
    task = env.unwrapped.task
    assert task.params is other and biped.PARAMS == biped.BipedParams()
    np.testing.assert_allclose(task.tendon_offset, np.tile(biped.tendon_offsets(other), 2))
    np.testing.assert_allclose(task.start_pose, biped.start_pose(other))
    thigh = env.unwrapped.model.body("thigh_left").quat
    np.testing.assert_allclose(thigh, [np.cos(other.theta_h0 / 2), 0, np.sin(other.theta_h0 / 2), 0], atol=1e-15)
    env.reset(seed=0)
    data, model = env.unwrapped.data, env.unwrapped.model
    lowest = min(data.geom_xpos[model.geom(f"{pad}_right").id, 2] for pad in biped.PADS) - other.contact_radius
    assert lowest == pytest.approx(-other.hold_press, abs=1e-12)  # the back foot pressed by its params' press
    np.testing.assert_array_equal(BipedWalkEnv(sensor_noise=0.0).reset(seed=0)[0], before)


def single_episode(seed, steps, **kwargs):
    """`slip` on `gym.make` reset with `seed`: observations and rewards until the episode ends."""
    env = gym.make("PAM/BipedWalk-v1", max_episode_steps=steps, **kwargs)
    policy = slip(env)
    observation, _ = env.reset(seed=seed)
    observations, rewards = [observation], []
    while True:
        observation, reward, terminated, truncated, _ = env.step(policy.predict(observation)[0])
        observations.append(observation)
        rewards.append(reward)
        if terminated or truncated:
            return np.array(observations), np.array(rewards)


def test_slip_on_a_4_world_vector_env_runs_each_world_as_the_single_env():
    """One `slip` policy over 4 worlds keeps a clock and phases per world: each world's episode is
    bitwise the single env's with its seed (the controller once kept one clock for all rows)."""
    steps, seeds, kwargs = 160, [11, 12, 13, 14], {"hold_s": 0.25}
    vec = gym.make_vec(
        "PAM/BipedWalk-v1",
        num_envs=4,
        vectorization_mode="vector_entry_point",
        nthread=1,
        max_episode_steps=steps,
        **kwargs,
    )
    policy = slip(vec)
    observation, _ = vec.reset(seed=seeds)
    observations, rewards = [observation.copy()], []
    for _ in range(steps):
        observation, reward, *_ = vec.step(policy.predict(observation)[0])
        observations.append(observation.copy())
        rewards.append(reward)
    observations, rewards = np.array(observations), np.array(rewards)
    for world, seed in enumerate(seeds):
        expected_obs, expected_rewards = single_episode(seed, steps, **kwargs)
        assert len(expected_rewards) == steps  # no fall: the walk itself is compared
        np.testing.assert_array_equal(observations[:steps, world], expected_obs[:steps], err_msg=f"world {world}")
        np.testing.assert_array_equal(rewards[:, world], expected_rewards, err_msg=f"world {world}")


def test_evaluate_policy_on_a_2_env_vec_env_gives_the_single_env_returns():
    """SB3's `evaluate_policy` on a 2-world VecEnv: each world's episode return is the single env's
    with the same seed (one clock per row made `slip` fall here)."""
    steps, kwargs = 300, {"hold_s": 0.25}
    venv = make_vec_env("PAM/BipedWalk-v1", n_envs=2, seed=20, max_episode_steps=steps, nthread=1, **kwargs)
    returns, lengths = evaluate_policy(slip(venv), venv, n_eval_episodes=2, return_episode_rewards=True)
    expected = [single_episode(seed, steps, **kwargs)[1] for seed in (20, 21)]
    assert sorted(lengths) == sorted(len(r) for r in expected) == [steps, steps]
    np.testing.assert_allclose(sorted(returns), sorted(float(np.sum(r, dtype=np.float32)) for r in expected), rtol=1e-5)


PAPER_GAIT = {"gait_cycle_s": 1.574, "stance_s": 0.853, "swing_s": 0.721, "double_support_s": 0.080}  # Li2025 §6
SAME_ORDER = 3.0  # a "same order" claim: within this factor of the paper's number either way


def first_front_touchdown(rows, hold_s=1.0):
    """The front (left) foot's first touchdown after release in a trace of
    `experiments.biped_walk.run` (s; inf if none)."""
    down = np.flatnonzero(rows[:, trace.STANCE][:, 0] > 0.5)
    return rows[down[0], trace.TIME] - hold_s if down.size else np.inf


def test_slip_takes_three_steps_forward():
    (metrics,), _ = trace.run("slip", [1], steps=1000)  # 1 s held, 4 s walking
    assert metrics["steps"] >= 3 and metrics["distance_m"] > 0.3


@pytest.fixture(scope="module")
def unseen_walks():
    """`slip` for 10 s on seeds 100-109: no search of the robot's numbers ran on them, but they
    compared the search's final candidates, so they are not held out (docs/results/biped_walk.md)."""
    return trace.run("slip", range(100, 110))


@pytest.mark.slow
def test_slip_walks_from_the_papers_start_in_8_of_10_seeds(unseen_walks):
    """>= 3 steps (alternating touchdowns with forward progress) before any fall in >= 8 of 10
    seeded trials (Li2025 §6: 3 steps, site-limited; a bound, so one-sided), and 10 s without a
    fall in >= 8 of 10 too; the front foot, released in the air, lands after a swing (>= 0.15 s),
    never at once (the start that falls backwards)."""
    runs, rows = unseen_walks
    assert sum(m["steps"] >= 3 for m in runs) >= 8
    assert sum(not m["fell"] for m in runs) >= 8
    assert min(first_front_touchdown(r) for r in rows) >= 0.15


@pytest.mark.slow
def test_slip_gait_durations_are_the_papers_order(unseen_walks):
    """Li2025 §6's gait cycle, stance, swing and double support, each as the mean over the trials
    with that phase, within a factor of 3 of the paper's either way (the durations are misses in
    detail: 0.86 s against 1.574 s for the cycle; the search scored swing and stance against the
    paper's, docs/results/biped_walk.md)."""
    runs, _ = unseen_walks
    for name, paper in PAPER_GAIT.items():
        values = [m[name] for m in runs if m[name] > 0]
        assert paper / SAME_ORDER <= np.mean(values) <= paper * SAME_ORDER, (name, np.mean(values))


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="issue 24: the model walks at 0.89 m/s, 3.4x Li2025's 0.26 m/s")
def test_slip_speed_is_the_papers_order(unseen_walks):
    """Li2025 §6's 0.26 m/s within a factor of 3 either way, mean over the trials."""
    runs, _ = unseen_walks
    speed = np.mean([m["speed_mps"] for m in runs])
    assert 0.26 / SAME_ORDER <= speed <= 0.26 * SAME_ORDER, speed


@pytest.mark.slow
def test_slip_stance_force_is_m_shaped_around_body_weight(unseen_walks):
    """Li2025 Fig. 10: the vertical GRF of a stance is M-shaped around body weight. Mean over
    every stance of at least 0.15 s (the trailing toe's 15-45 ms re-touches left out), resampled
    to 20 points: two humps between 0.8 and 1.3 body weights (two-sided around the paper's 1) with
    a dip at least 0.05 below both (a straight-kneed model had a single hump: its dip was its
    second hump). The paper's M has no touchdown transient; the first 10 % stays below 1.3 body
    weights (the flexed knee gives 1.09, a straight-kneed model 1.59; docs/results/biped_walk.md).
    Calibrated: the search scored the M."""
    _, rows = unseen_walks
    profiles = trace.all_stances(rows, points=20, min_samples=round(0.15 * PARAMS.sensing_hz)) / trace.WEIGHT
    humps = trace.stance_humps(profiles.mean(axis=0))
    assert 0.8 <= humps["first"] <= 1.3 and 0.8 <= humps["second"] <= 1.3, humps
    assert humps["dip"] <= min(humps["first"], humps["second"]) - 0.05, humps
    assert humps["touchdown"] <= 1.3, humps


@pytest.mark.slow
def test_slip_keeps_the_grf_closer_to_the_com_vector_than_slip_off(unseen_walks):
    """Li2025 Fig. 12: eq. 15's angle has a smaller mean, variance and maximum with the SLIP
    controller (a direction, so one-sided). `slip_off` falls after one or two steps (the paper's
    walked), so each seed is compared over the same window, from release to the earlier fall:
    over `slip`'s whole 10 s the maximum grows with the steps sampled, the trailing toe dragged at
    the friction limit in each double support (docs/results/biped_walk.md). The whole episodes'
    mean and variance are smaller too. Each in >= 8 of the 10 seeds. Calibrated: the search
    scored these comparisons."""
    _, on_rows = unseen_walks
    _, off_rows = trace.run("slip_off", range(100, 110))
    smaller = sum(
        trace.fig12_smaller(*trace.counted_angles(on), trace.walked(on), *trace.counted_angles(off), trace.walked(off))
        for on, off in zip(on_rows, off_rows)
    )  # window: mean, variance, max; whole: mean, variance
    assert np.all(smaller >= 8), smaller


@pytest.mark.slow
def test_slip_keeps_walking_with_a_5ms_sensing_delay():
    """The env's `latency` (every sensor one 200 Hz sample late): `slip` still takes >= 3 steps on
    every one of seeds 100-109 and walks 10 s on most (36 of seeds 100-139; the numbers before the
    search scored the delay walked 10 s on none of seeds 0-19 with it, docs/results/biped_walk.md)."""
    runs, _ = trace.run("slip", range(100, 110), latency=0.005)
    assert all(m["steps"] >= 3 for m in runs)
    assert sum(not m["fell"] for m in runs) >= 6
