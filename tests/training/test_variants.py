"""The robustness variants: valid env kwargs of every env they list, each with its physical effect;
the common variation kwargs leave the envs unchanged at their defaults and reject bad values."""

import gymnasium as gym
import numpy as np
import pytest

import pam_envs
from pam_envs.pneumatics.valves import PressureRegulator, ProportionalValve, PWMValvePair, SwitchingValve
from pam_envs.sb3 import PamVecEnv
from pam_envs.training.presets import LEADERBOARD_ENV_KWARGS
from pam_envs.training.variants import (
    DRIFT_STD,
    HYSTERESIS_ENVS,
    LATENCY_MS,
    METRICS,
    NAMES,
    VARIANTS,
    control_dt,
    env_variants,
    latency_steps,
    variant_kwargs,
)
from tests.training.cli_helpers import cli, one_error_line

ENV_IDS = pam_envs.ENV_IDS
MUSCLE_BENCH = "PAM/MuscleBench-v2"


def make(env_id, **kwargs):
    return gym.make(env_id, **(LEADERBOARD_ENV_KWARGS.get(env_id, {}) | kwargs))


def trace(env, steps=60, seed=3):
    """Observations, rewards and metrics over `steps` seeded random actions."""
    obs, _ = env.reset(seed=seed)
    rng, rows = np.random.default_rng(0), [obs]
    for _ in range(steps):
        action = rng.uniform(env.action_space.low, env.action_space.high).astype(env.action_space.dtype)
        obs, reward, _, _, info = env.step(action)
        rows.append(np.concatenate([obs, [reward], list(info["metrics"].values())]))
    return rows


def supply_lines(valve) -> np.ndarray:
    """The gauge supply pressures (Pa) feeding a valve: its supply, or its lines above atmosphere."""
    if isinstance(valve, SwitchingValve):
        return valve.line_pressures[valve.line_pressures > 0]
    assert isinstance(valve, (PressureRegulator, ProportionalValve, PWMValvePair))
    return valve.supply_pressure


def test_every_variant_is_defined_for_the_same_names_and_only_where_it_applies():
    assert NAMES == (
        "nominal",
        "randomize_0.1",
        "supply_-20%",
        "drift",
        "hysteresis_x2",
        "latency_+5ms",
        "noise_x2",
        "load",
    )
    for name in ("nominal", "randomize_0.1", "supply_-20%", "drift", "latency_+5ms", "noise_x2"):
        assert set(VARIANTS[name]) == set(ENV_IDS)
    assert set(VARIANTS["hysteresis_x2"]) == set(HYSTERESIS_ENVS)
    assert set(VARIANTS["load"]) == set(ENV_IDS) - {MUSCLE_BENCH, "PAM/BipedWalk-v1"}
    assert set(METRICS) == set(ENV_IDS)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_variants_are_valid_env_kwargs(env_id):
    """gym.make takes each variant (on top of the leaderboard's kwargs) and its metric is reported."""
    for name, kwargs in env_variants(env_id).items():
        env = make(env_id, **kwargs)
        env.reset(seed=0)
        _, _, _, _, info = env.step(env.action_space.sample())
        assert METRICS[env_id][0] in info["metrics"], name
        env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_common_kwargs_at_their_defaults_change_nothing_bitwise(env_id):
    explicit = trace(make(env_id, supply_scale=1.0, drift=0.0, hysteresis_scale=1.0))
    for a, b in zip(trace(make(env_id)), explicit):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_supply_scale_scales_every_supply_line_and_the_banks_bound(env_id):
    nominal = make(env_id).unwrapped.physics.bank
    low = make(env_id, **variant_kwargs(env_id, "supply_-20%", {})).unwrapped.physics.bank
    assert low.supply_pressure == pytest.approx(0.8 * nominal.supply_pressure, rel=1e-12)
    for a, b in zip(nominal.valves, low.valves, strict=True):
        np.testing.assert_allclose(supply_lines(b), 0.8 * supply_lines(a), rtol=1e-12)


def steady_pressure(**kwargs) -> float:
    """The muscle bench's chamber pressure (Pa) after 2 s at full command (sensor noise off)."""
    env = gym.make(MUSCLE_BENCH, sensor_noise=0.0, **kwargs)
    env.reset(seed=1)
    for _ in range(400):
        obs, *_ = env.step(np.ones(1, np.float32))
    return float(obs[env.unwrapped.layout["pressure"]][0])


def test_supply_minus_20_percent_lowers_the_steady_pressure_at_full_command_by_20_percent():
    assert steady_pressure(supply_scale=0.8) / steady_pressure() == pytest.approx(0.8, abs=0.01)


def strength_over_time(env_id, **kwargs) -> np.ndarray:
    """exp(log scale) of the muscles' drift at every step of a 5 s episode, (steps, muscles)."""
    env = make(env_id, **kwargs)
    env.reset(seed=2)
    drift = env.unwrapped.physics.bank.drift
    scales = []
    for _ in range(int(round(5.0 / env.unwrapped.dt))):
        env.step(env.action_space.sample())
        scales.append(np.exp(drift.log_scale[0]))
    return np.array(scales)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_drift_makes_the_muscles_strength_vary_over_time(env_id):
    assert make(env_id).unwrapped.physics.bank.drift is None
    kwargs = variant_kwargs(env_id, "drift", {})
    assert make(env_id, **kwargs).unwrapped.physics.bank.drift.std == DRIFT_STD
    scale = strength_over_time(env_id, **kwargs)
    # an OU walk of 60 s correlation time over 5 s: the strength moves by ~ std sqrt(2 * 5 / 60) = 2 %
    change = np.abs(scale[-1] - scale[0])
    assert 1e-3 < change.max() < 0.2


def test_drift_scales_the_muscle_force_by_its_strength():
    """The bench muscle's force under drift over the force without it (same seed, actions,
    pressures): the drift's strength factor at every step."""
    forces, scales = [], []
    for drift in (0.0, DRIFT_STD):
        env = gym.make(MUSCLE_BENCH, drift=drift, hysteresis=0.0, sensor_noise=0.0)
        env.reset(seed=4)
        rng, force = np.random.default_rng(5), []
        for _ in range(600):
            env.step(rng.uniform(-1, 1, 1).astype(np.float32))
            bank = env.unwrapped.physics.bank
            force.append(bank.force[0, 0])
            if bank.drift is not None:
                scales.append(np.exp(bank.drift.log_scale[0, 0]))
        forces.append(np.array(force))
    ratio = forces[1][100:] / forces[0][100:]
    np.testing.assert_allclose(ratio, np.array(scales)[100:], rtol=0.02)
    assert np.ptp(ratio) > 3e-3  # it varies over the episode


def loop_offsets(**kwargs) -> np.ndarray:
    """The Maxwell-slip force offsets (N) of the bench muscle over a random episode."""
    env = gym.make(MUSCLE_BENCH, sensor_noise=0.0, **kwargs)
    env.reset(seed=6)
    rng, offsets = np.random.default_rng(7), []
    for _ in range(400):
        env.step(rng.uniform(-1, 1, 1).astype(np.float32))
        offsets.append(env.unwrapped.physics.bank.hysteresis.state[0, 0].sum())
    return np.array(offsets)


def test_hysteresis_x2_doubles_the_force_loop_width():
    nominal, doubled = loop_offsets(), loop_offsets(**variant_kwargs(MUSCLE_BENCH, "hysteresis_x2", {}))
    assert np.ptp(nominal) == pytest.approx(2 * 10.0, rel=0.05)  # the loop spans ±10 N, SiliconePAM.hysteresis
    assert np.ptp(doubled) / np.ptp(nominal) == pytest.approx(2.0, rel=0.03)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_latency_variant_is_the_fewest_whole_control_steps_of_at_least_5_ms(env_id):
    env = make(env_id)
    assert control_dt(env_id) == env.unwrapped.dt
    latency = variant_kwargs(env_id, "latency_+5ms", {})["latency"]
    steps = latency_steps(env_id)
    assert latency == pytest.approx(steps * env.unwrapped.dt)
    assert latency >= LATENCY_MS / 1e3 - 1e-12 > (steps - 1) * env.unwrapped.dt
    assert make(env_id, latency=latency).unwrapped.batch.latency_steps == steps


def test_load_variants_change_each_robots_load():
    cyclic = make("PAM/CyclicLeg-v2", **variant_kwargs("PAM/CyclicLeg-v2", "load", {})).unwrapped.model
    assert cyclic.body("load").mass[0] == 0.5
    quadruped = make("PAM/QuadrupedLeg-v1", **variant_kwargs("PAM/QuadrupedLeg-v1", "load", {})).unwrapped.model
    assert quadruped.body("forebody").mass[0] == 1.2
    knee = make("PAM/KneeExo-v1", **variant_kwargs("PAM/KneeExo-v1", "load", {})).unwrapped
    assert knee.task.load == "none" and make("PAM/KneeExo-v1").unwrapped.task.load == "rig"
    wrist = make("PAM/WristOrthosis-v1", **variant_kwargs("PAM/WristOrthosis-v1", "load", {})).unwrapped
    assert wrist.task.patient_torque == 0.5


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"supply_scale": 0.4}, r"supply_scale must lie in \[0.5, 1.5\]"),
        ({"supply_scale": 1.6}, "supply_scale"),
        ({"supply_scale": float("nan")}, "supply_scale"),
        ({"drift": 0.6}, r"drift must lie in \[0, 0.5\]"),
        ({"drift": -0.1}, "drift"),
        ({"hysteresis_scale": -1.0}, r"hysteresis_scale must lie in \[0, 10\]"),
        ({"hysteresis_scale": 11.0}, "hysteresis_scale"),
    ],
)
def test_bad_variation_values_raise_errors_naming_the_parameter(kwargs, name):
    for build in (
        lambda: gym.make(MUSCLE_BENCH, **kwargs),
        lambda: gym.make_vec(MUSCLE_BENCH, num_envs=2, vectorization_mode="vector_entry_point", **kwargs),
        lambda: PamVecEnv(MUSCLE_BENCH, 2, **kwargs),
    ):
        with pytest.raises(ValueError, match=name):
            build()


def test_hysteresis_scale_does_not_apply_to_muscles_without_hysteresis():
    with pytest.raises(ValueError, match=r"hysteresis_scale \(2\) does not apply"):
        gym.make("PAM/KneeExo-v1", hysteresis_scale=2.0)
    assert gym.make("PAM/KneeExo-v1", hysteresis_scale=1.0).unwrapped.physics.bank.hysteresis is None


def test_a_variant_refuses_an_env_it_does_not_apply_to_and_preset_kwargs_it_would_override():
    with pytest.raises(ValueError, match="'load' does not apply to PAM/BipedWalk-v1"):
        variant_kwargs("PAM/BipedWalk-v1", "load", {})
    with pytest.raises(ValueError, match="sets randomize, which the preset's env kwargs set already"):
        variant_kwargs(MUSCLE_BENCH, "randomize_0.1", {"randomize": 0.2})
    with pytest.raises(ValueError, match="variant: must be one of"):
        variant_kwargs(MUSCLE_BENCH, "wind", {})
    assert variant_kwargs(MUSCLE_BENCH, "drift", {"valve": "pwm"}) == {"valve": "pwm", "drift": DRIFT_STD}


def test_pam_envs_variants_prints_every_variant_with_a_dash_where_it_does_not_apply():
    code, out, err = cli("variants")
    assert code == 0 and err == ""
    rows = {line.split("|")[1].strip(): line for line in out.splitlines() if line.startswith("| ")}
    assert set(rows) == {"variant", *NAMES}
    cells = [c.strip() for c in rows["load"].split("|")[2:-1]]
    assert [cell == "-" for cell in cells] == [env_id not in VARIANTS["load"] for env_id in ENV_IDS]
    assert "tip_load=0.5" in rows["load"] and "supply_scale=0.8" in rows["supply_-20%"]
    code, _, err = cli("variants", "--env", "x")
    one_error_line(code, err, "unrecognized arguments")
