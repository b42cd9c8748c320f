"""The robustness track's variants: named env kwargs, the same names for every env, defined here
only (`pam-envs variants` prints them; `pam-envs bench` evaluates every agent under each).

Each variant is a dict of env kwargs per env id, set on top of the preset's kwargs of that env
(which must not set the same keys: a variant is relative to the env's defaults):

``nominal``        no change (the agent's own evaluation, under the robustness job's seeds)
``randomize_0.1``  `randomize=0.1`: muscle strengths and valve parameters drawn within ±10 % per
                   episode
``supply_-20%``    `supply_scale=0.8`: every supply line of the valves 20 % lower
``drift``          `drift=0.05`: each muscle's strength drifts (an Ornstein-Uhlenbeck walk of its
                   log, stationary std 5 %, 60 s correlation time; Tomori2018 §5.2's time-varying PAMs)
``hysteresis_x2``  `hysteresis_scale=2`: the Maxwell-slip loop twice as wide; only the envs whose
                   muscles have a hysteresis model (MuscleBench 10 N, WristOrthosis 40 N): the
                   papers give no loop width for the others
``latency_+5ms``   `latency` of the smallest whole number of control steps >= 5 ms: one step on
                   every env (5 ms MuscleBench and BipedWalk, 10 ms CyclicLeg, KneeExo and
                   QuadrupedLeg, 20 ms WristOrthosis)
``noise_x2``       `sensor_noise=2`: every sensor's noise doubled
``load``           each robot's own load change: CyclicLeg a 0.5 kg tip load (Tomori2018 §5.3),
                   KneeExo its load off (`load="none"`, the frame alone: Chandrapal2011 Table 7.3's
                   "no load" against the 4.5 kg rig), QuadrupedLeg the whole 1.2 kg forebody on the
                   leg (`body_mass=1.2`, Lei2017 Table 1's m1, against its 0.3 kg share),
                   WristOrthosis a 0.5 N m flexing patient torque (`patient_torque=0.5`; assumed,
                   a third of the 1.5 N m torque limit: Meng2015 gives none); none on
                   MuscleBench (the servo imposes the muscle's length: it carries no load) and
                   BipedWalk (Li2025 tests no payload)

A variant that does not apply to an env is absent for it (the leaderboard shows a dash).
The leaderboard's robustness table shows each env's paper metric (`METRICS`) per agent per variant.
"""

from __future__ import annotations

import functools
import importlib
import math

import pam_envs

ENV_IDS = pam_envs.ENV_IDS
DRIFT_STD = 0.05  # relative std of the drift variant (the GA experiments' drift, experiments/cyclic_leg_ga.py)
LATENCY_MS = 5.0  # ms of the latency variant, rounded up to whole control steps


@functools.cache
def control_dt(env_id: str) -> float:
    """The control step (s) of `env_id` at its default kwargs, from its task (the one source)."""
    module, prefix, _ = pam_envs.ENV_SPECS[env_id]
    return float(getattr(importlib.import_module(module), f"{prefix}Env").task_class().control_dt)


HYSTERESIS_ENVS = ("PAM/MuscleBench-v2", "PAM/WristOrthosis-v1")  # muscles with a Maxwell-slip loop
LOADS: dict[str, dict] = {
    "PAM/CyclicLeg-v2": {"tip_load": 0.5},
    "PAM/KneeExo-v1": {"load": "none"},
    "PAM/QuadrupedLeg-v1": {"body_mass": 1.2},
    "PAM/WristOrthosis-v1": {"patient_torque": 0.5},
}

METRICS = {  # env id -> (the paper metric of its robustness table, whether higher is better)
    "PAM/MuscleBench-v2": ("force_rmse_n", False),
    "PAM/CyclicLeg-v2": ("f", True),
    "PAM/WristOrthosis-v1": ("angle_rmse_deg", False),
    "PAM/KneeExo-v1": ("tracking_rmse_pct", False),
    "PAM/QuadrupedLeg-v1": ("peak_grf_n", False),
    "PAM/BipedWalk-v1": ("speed_mps", True),
}


def latency_steps(env_id: str) -> int:
    """Control steps of the latency variant: the fewest whose time is >= `LATENCY_MS`."""
    return math.ceil(LATENCY_MS / (control_dt(env_id) * 1e3) - 1e-9)


def _every(kwargs: dict) -> dict[str, dict]:
    return {env_id: dict(kwargs) for env_id in ENV_IDS}


VARIANTS: dict[str, dict[str, dict]] = {
    "nominal": _every({}),
    "randomize_0.1": _every({"randomize": 0.1}),
    "supply_-20%": _every({"supply_scale": 0.8}),
    "drift": _every({"drift": DRIFT_STD}),
    "hysteresis_x2": {env_id: {"hysteresis_scale": 2.0} for env_id in HYSTERESIS_ENVS},
    "latency_+5ms": {env_id: {"latency": latency_steps(env_id) * control_dt(env_id)} for env_id in ENV_IDS},
    "noise_x2": _every({"sensor_noise": 2.0}),
    "load": {env_id: dict(kwargs) for env_id, kwargs in LOADS.items()},
}
NAMES = tuple(VARIANTS)


def env_variants(env_id: str) -> dict[str, dict]:
    """The variants that apply to `env_id`: name -> its env kwargs, in `NAMES` order."""
    return {name: dict(per_env[env_id]) for name, per_env in VARIANTS.items() if env_id in per_env}


def variant_kwargs(env_id: str, name: str, base: dict) -> dict:
    """The env kwargs of variant `name` of `env_id` on top of `base` (a preset's kwargs);
    ValueError if the variant does not apply to the env or `base` sets one of its keys."""
    if name not in VARIANTS:
        raise ValueError(f"variant: must be one of {', '.join(NAMES)}, got {name!r}")
    if env_id not in VARIANTS[name]:
        raise ValueError(f"variant {name!r} does not apply to {env_id}")
    extra = VARIANTS[name][env_id]
    clash = sorted(set(extra) & set(base))
    if clash:
        raise ValueError(f"variant {name!r} sets {', '.join(clash)}, which the preset's env kwargs set already")
    return base | extra


def _value(value) -> str:
    return f"{value:g}" if isinstance(value, float) else repr(value) if isinstance(value, str) else str(value)


def describe(kwargs: dict) -> str:
    """A variant's kwargs as `key=value, ...` ("(defaults)" for none)."""
    return ", ".join(f"{k}={_value(v)}" for k, v in kwargs.items()) or "(defaults)"


def variant_table(env_ids: list[str] | tuple[str, ...] = ENV_IDS) -> tuple[list[str], list[list[str]]]:
    """Header and rows (one per variant, one column per env: its kwargs, a dash where it does
    not apply) of the variants' definitions."""
    header = ["variant"] + [env_id.removeprefix("PAM/") for env_id in env_ids]
    rows = [
        [name] + [describe(per_env[e]) if e in per_env else "-" for e in env_ids] for name, per_env in VARIANTS.items()
    ]
    return header, rows
