"""The papers' own controllers as policies with stable-baselines3's `predict()` signature.

Each robot module defines `BASELINES = {name: factory}`, `factory(env=None, **params)` returning a
policy with `predict(observation, state=None, episode_start=None, deterministic=True)`, `reset()`
and a parameter dataclass `.params`. This registry maps env ids to those modules, imported lazily.
"""

import importlib
from collections.abc import Mapping

_MODULES = {
    "PAM/MuscleBench-v2": "pam_envs.baselines.muscle_bench",
    "PAM/CyclicLeg-v2": "pam_envs.baselines.cyclic_leg",
    "PAM/WristOrthosis-v1": "pam_envs.baselines.wrist_orthosis",
    "PAM/KneeExo-v1": "pam_envs.baselines.knee_exo",
    "PAM/QuadrupedLeg-v1": "pam_envs.baselines.quadruped_leg",
    "PAM/BipedWalk-v1": "pam_envs.baselines.biped_walk",
}


def baselines_for(env_id: str) -> dict:
    """The `{name: factory}` baselines of `env_id` (empty if it has none)."""
    if env_id not in _MODULES:
        raise KeyError(f"unknown env id {env_id!r}; known: {sorted(_MODULES)}")
    return dict(importlib.import_module(_MODULES[env_id]).BASELINES)


def make_baseline(env_id: str, name: str, env=None, **params):
    """Build the baseline `name` of `env_id`, with `params` overriding its defaults."""
    available = baselines_for(env_id)
    if name not in available:
        raise KeyError(f"no baseline {name!r} for {env_id}; available: {sorted(available)}")
    return available[name](env=env, **params)


class _Registry(Mapping):
    """`BASELINES[env_id]` -> `{name: factory}`, importing the robot module on first use."""

    def __getitem__(self, env_id):
        return baselines_for(env_id)

    def __iter__(self):
        return iter(_MODULES)

    def __len__(self):
        return len(_MODULES)


BASELINES = _Registry()
