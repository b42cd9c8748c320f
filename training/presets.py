"""Benchmark presets: which agents `pam-envs bench` trains, with what budgets, on how many seeds.

Every registered env is run with each of its baselines, `random`, and the `train` list below.
Budgets: env steps for RL, generations for GA / CMA-ES. `overrides` patch the algorithm's config
(configs/<algo>.yml) for this preset only (e.g. a short PPO rollout for a tiny budget).
`env_kwargs` go to every env, `per_env_kwargs` (env id -> kwargs) to one env on top of them
(`Preset.kwargs`): WristOrthosis is benchmarked with `action_mode="pressure"`, the pressure-loop
interface of Meng2015 Fig. 7 in which its `pressure_error_max_mbar` (the paper's < 25 mbar) is
measured at all; in the default duty mode that metric does not apply.

Robustness track (`training.variants`): the agents of `robustness_seeds` (baselines and trained
ones; not `random`) are evaluated again under every variant of their env, on the same evaluation
seeds and episodes as their own evaluation (whose result is the `nominal` column). The quick preset
does it for seed 0 only (one episode per variant: a smoke run), the full one for every seed.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Preset:
    name: str
    seeds: tuple[int, ...]
    eval_episodes: int  # per seed
    train: tuple[tuple[str, int], ...]  # (algo, budget)
    overrides: dict = field(default_factory=dict)  # algo -> config keys
    env_kwargs: dict = field(default_factory=dict)  # gym.make kwargs for every env (default: none)
    per_env_kwargs: dict = field(default_factory=dict)  # env id -> gym.make kwargs of that env
    robustness_seeds: tuple[int, ...] = ()  # seeds evaluated under every variant (): no robustness track

    def __post_init__(self):
        extra = sorted(set(self.robustness_seeds) - set(self.seeds))
        if extra:
            raise ValueError(f"robustness_seeds: {extra} are not among the preset's seeds {list(self.seeds)}")

    def kwargs(self, env_id: str) -> dict:
        """The gym.make kwargs of `env_id` in this preset."""
        return self.env_kwargs | self.per_env_kwargs.get(env_id, {})


# The leaderboard's protocol per env (both presets).
LEADERBOARD_ENV_KWARGS = {"PAM/WristOrthosis-v1": {"action_mode": "pressure"}}


PRESETS = {
    # Minutes on 2 cores: a smoke run of the whole pipeline, not a result.
    "quick": Preset(
        "quick",
        seeds=(0, 1, 2),
        eval_episodes=1,
        train=(("ppo", 4096),),
        overrides={"ppo": {"n_envs": 16, "n_steps": 256, "checkpoint_every": 4096}},
        per_env_kwargs=LEADERBOARD_ENV_KWARGS,
        robustness_seeds=(0,),
    ),
    # The reference results in docs/results/leaderboard.md (hours on 2 cores).
    "full": Preset(
        "full",
        seeds=(0, 1, 2),
        eval_episodes=10,
        train=(("ga", 18), ("cmaes", 18), ("ppo", 100_000), ("sac", 50_000)),
        per_env_kwargs=LEADERBOARD_ENV_KWARGS,
        robustness_seeds=(0, 1, 2),
    ),
}


def get_preset(name: str) -> Preset:
    if name not in PRESETS:
        raise ValueError(f"--preset: must be one of {', '.join(PRESETS)}, got {name!r}")
    return PRESETS[name]
