"""Benchmark presets: which agents `pam-envs bench` trains, with what budgets, on how many seeds.

Every registered env is run with each of its baselines, `random`, and the `train` list below
(`Trained` rows; a plain ``(algo, budget)`` pair is a row named after its algorithm). Budgets:
env steps for RL, generations for GA / CMA-ES. `overrides` patch the algorithm's config
(configs/<algo>.yml) for this preset only (e.g. a short PPO rollout for a tiny budget).
`env_kwargs` go to every env, `per_env_kwargs` (env id -> kwargs) to one env on top of them
(`Preset.kwargs`): WristOrthosis is benchmarked with `action_mode="pressure"`, the pressure-loop
interface of Meng2015 Fig. 7 in which its `pressure_error_max_mbar` (the paper's < 25 mbar) is
measured at all; in the default duty mode that metric does not apply.

Robustness track (`training.variants`): the agents of `robustness_seeds` (baselines and trained
ones; not `random`) are evaluated again under every variant of their env, on the same evaluation
seeds and episodes as their own evaluation (whose result is the `nominal` column). The quick preset
does it for seed 0 only (one episode per variant: a smoke run), medium and full for every seed.
The `ppo_dr` rows train PPO with domain randomization (`DOMAIN_RANDOMIZATION`) and are evaluated,
robustness included, like every other row.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Trained:
    """One trained row of the leaderboard: `algo` trained for `budget` (env steps or generations),
    its row and run folders named `label` (default: the algorithm); `train_kwargs` are env kwargs
    set while it trains only (its evaluations, robustness included, use the preset's): e.g.
    domain randomization, ``{"randomize": 0.1}``; `budgets`: env id -> that env's budget where
    it differs (an env whose learning curve flattens later)."""

    algo: str
    budget: int
    label: str = ""
    train_kwargs: dict = field(default_factory=dict)
    budgets: dict = field(default_factory=dict)

    def __post_init__(self):
        if not self.label:
            object.__setattr__(self, "label", self.algo)

    def budget_for(self, env_id: str) -> int:
        """The row's budget on `env_id`."""
        return self.budgets.get(env_id, self.budget)


@dataclass(frozen=True)
class Preset:
    name: str
    seeds: tuple[int, ...]
    eval_episodes: int  # per seed
    train: tuple  # Trained rows (or (algo, budget) pairs, made rows named after the algorithm)
    overrides: dict = field(default_factory=dict)  # algo -> config keys
    env_kwargs: dict = field(default_factory=dict)  # gym.make kwargs for every env (default: none)
    per_env_kwargs: dict = field(default_factory=dict)  # env id -> gym.make kwargs of that env
    robustness_seeds: tuple[int, ...] = ()  # seeds evaluated under every variant (): no robustness track

    def __post_init__(self):
        rows = tuple(row if isinstance(row, Trained) else Trained(*row) for row in self.train)
        object.__setattr__(self, "train", rows)
        labels = [row.label for row in rows]
        if len(set(labels)) != len(labels):
            raise ValueError(f"train: every row needs its own label, got {labels}")
        extra = sorted(set(self.robustness_seeds) - set(self.seeds))
        if extra:
            raise ValueError(f"robustness_seeds: {extra} are not among the preset's seeds {list(self.seeds)}")

    def kwargs(self, env_id: str) -> dict:
        """The gym.make kwargs of `env_id` in this preset."""
        return self.env_kwargs | self.per_env_kwargs.get(env_id, {})

    def row(self, label: str) -> Trained:
        """The trained row `label`; ValueError naming --train if the preset has none."""
        for row in self.train:
            if row.label == label:
                return row
        labels = [row.label for row in self.train]
        raise ValueError(f"--train: {label!r} is not trained by preset {self.name} (its rows: {labels})")


# The leaderboard's protocol per env (both presets).
LEADERBOARD_ENV_KWARGS = {"PAM/WristOrthosis-v1": {"action_mode": "pressure"}}


DOMAIN_RANDOMIZATION = {"randomize": 0.1}  # the ppo_dr row trains under it (evaluated on the nominal env)
# The full preset's PPO budget where 2M env steps is short: QuadrupedLeg's return still rose 3 % of
# its rise from 2M to 4M (experiments/ppo_plateau.py, docs/results/learning_curves.md); every other
# env's curve is flat by 2M (BipedWalk's at a policy that falls).
PPO_BUDGETS = {"PAM/QuadrupedLeg-v1": 4_000_000}

PRESETS = {
    # Minutes on 2 cores: a smoke run of the whole pipeline, not a result.
    "quick": Preset(
        "quick",
        seeds=(0, 1, 2),
        eval_episodes=1,
        train=(("ppo", 4096), Trained("ppo", 4096, "ppo_dr", DOMAIN_RANDOMIZATION)),
        overrides={"ppo": {"n_envs": 16, "n_steps": 256, "checkpoint_every": 4096}},
        per_env_kwargs=LEADERBOARD_ENV_KWARGS,
        robustness_seeds=(0,),
    ),
    # Hours on 2 cores: the protocol of the committed docs/results/leaderboard.md (short RL budgets).
    "medium": Preset(
        "medium",
        seeds=(0, 1, 2),
        eval_episodes=10,
        train=(("ga", 18), ("cmaes", 18), ("ppo", 100_000), ("sac", 50_000)),
        per_env_kwargs=LEADERBOARD_ENV_KWARGS,
        robustness_seeds=(0, 1, 2),
    ),
    # The reference leaderboard: 5 seeds, RL to where its learning curves flatten (2M PPO env steps,
    # 4M on QuadrupedLeg; 500k SAC), GA (Tomori2018 Table 2's 18 generations) and CMA-ES with a 10x
    # row each, a domain-randomized PPO row. About 140M PPO and 15M SAC env steps: days on 2 cores,
    # hours on a Ray cluster (`pam-envs bench --preset full --backend ray --address ADDR`).
    "full": Preset(
        "full",
        seeds=(0, 1, 2, 3, 4),
        eval_episodes=10,
        train=(
            ("ga", 18),
            Trained("ga", 180, "ga_10x"),
            ("cmaes", 18),
            Trained("cmaes", 180, "cmaes_10x"),
            Trained("ppo", 2_000_000, budgets=PPO_BUDGETS),
            ("sac", 500_000),
            Trained("ppo", 2_000_000, "ppo_dr", DOMAIN_RANDOMIZATION, budgets=PPO_BUDGETS),
        ),
        per_env_kwargs=LEADERBOARD_ENV_KWARGS,
        robustness_seeds=(0, 1, 2, 3, 4),
    ),
}


def get_preset(name: str) -> Preset:
    if name not in PRESETS:
        raise ValueError(f"--preset: must be one of {', '.join(PRESETS)}, got {name!r}")
    return PRESETS[name]
