"""`tune`: hyperparameters of PPO, SAC or TD3 for one env, chosen by Optuna (as rl-zoo3 does) on
training seeds only.

Trial k samples settings from the algorithm's search space (`search_spaces`: rl-zoo3's ranges, trimmed
to what a few CPU cores train), trains ``budget`` env steps into ``OUT/trial-K/`` (a run folder of
`pam-envs train`, resumable) and is scored by the trained policy's mean return over
``episodes`` tuning seeds (`tuning_seeds`): seeds of the training side of the seed space, never an
evaluation seed (`pam_envs.training.evaluate.eval_seeds`), so the leaderboard's evaluation stays
held out. Trial k's settings come from a TPE sampler seeded with (seed, k) over the trials before
it, so an interrupted tuning resumes to the same trials and the same result. Every trial trains
with the run seed `seed`.

Written atomically after each trial: ``OUT/tuning.json`` (env, algo, budget, seeds, the base
config, every finished trial's settings and score, the best trial) and ``OUT/best.yml``, the best
settings keyed by the env id, in the form of ``configs/<algo>.yml`` (`pam-envs train --config`
reads it as it is).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .agents import RL_ALGOS
from .evaluate import EVAL_SEED_BASE, make_vec, run_episodes, train_seed
from .runs import RunDir, RunFolderError, atomic_write_json, atomic_write_text, progress_bar, read_json
from .train import _positive_int, load_config, validate

TUNING_SEED = 999_983  # tuning seeds are train_seed(TUNING_SEED, j): the training side of the seeds
FORMAT = "pam-envs tuning 1"


def search_spaces() -> dict:
    """Per algorithm, the Optuna distribution of each tuned setting."""
    from optuna.distributions import CategoricalDistribution as Choice
    from optuna.distributions import FloatDistribution as Float

    arch = Choice(["small", "medium"])  # net_arch [64, 64] or [256, 256]
    off_policy = {
        "learning_rate": Float(1e-4, 3e-3, log=True),
        "batch_size": Choice([128, 256, 512]),
        "gamma": Choice([0.98, 0.99, 0.995]),
        "tau": Choice([0.005, 0.01, 0.02]),
        "train_freq": Choice([1, 4, 8]),  # gradient steps = train_freq
        "learning_starts": Choice([1000, 10000]),
        "net_arch": arch,
    }
    return {
        "ppo": {
            "n_steps": Choice([64, 128, 256]),  # per world
            "batch_size": Choice([256, 512, 1024]),
            "n_epochs": Choice([5, 10, 20]),
            "learning_rate": Float(1e-5, 1e-3, log=True),
            "gamma": Choice([0.98, 0.99, 0.995, 0.999]),
            "gae_lambda": Choice([0.9, 0.95, 0.98]),
            "clip_range": Choice([0.1, 0.2, 0.3]),
            "ent_coef": Float(1e-8, 1e-2, log=True),
            "net_arch": arch,
        },
        "sac": off_policy,
        "td3": off_policy,
    }


ARCHITECTURES = {"small": [64, 64], "medium": [256, 256]}


def to_config(params: dict) -> dict:
    """A trial's sampled settings as config keys (net_arch into policy_kwargs; gradient steps =
    train_freq)."""
    config = {k: v for k, v in params.items() if k != "net_arch"}
    if "net_arch" in params:
        config["policy_kwargs"] = {"net_arch": ARCHITECTURES[params["net_arch"]]}
    if "train_freq" in params:
        config["gradient_steps"] = params["train_freq"]
    return config


def tuning_seeds(episodes: int) -> list[int]:
    """The seeds a trial is scored on: on the training side (< EVAL_SEED_BASE)."""
    seeds = [train_seed(TUNING_SEED, j) for j in range(episodes)]
    assert max(seeds) < EVAL_SEED_BASE
    return seeds


def _suggest(algo: str, seed: int, k: int, done: list[dict]) -> dict:
    """Trial k's settings: TPE seeded with (seed, k) over the finished trials `done`."""
    import optuna

    space = search_spaces()[algo]
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    sampler = optuna.samplers.TPESampler(seed=int(seed) * 10_007 + k, n_startup_trials=5)
    study = optuna.create_study(direction="maximize", sampler=sampler)
    for trial in done:
        study.add_trial(optuna.trial.create_trial(params=trial["params"], distributions=space, value=trial["score"]))
    return dict(study.ask(space).params)


def _score(env_id: str, run_dir: Path, env_kwargs: dict, episodes: int) -> float:
    """Mean return of the policy in `run_dir` over the tuning seeds, as one batch of worlds."""
    from .agents import load_agent

    seeds = tuning_seeds(episodes)
    venv = make_vec(env_id, len(seeds), env_kwargs, nthread=0)
    try:
        results = run_episodes(venv, load_agent(str(run_dir), env_id, venv), seeds)
    finally:
        venv.close()
    return float(np.mean([r["return"] for r in results]))


def tune(
    env_id: str,
    algo: str,
    trials: int,
    budget: int,
    out: str | Path,
    seed: int = 0,
    episodes: int = 8,
    env_kwargs: dict | None = None,
    config: dict | None = None,
    progress: bool = True,
) -> dict:
    """Run (or resume) `trials` trials of `budget` env steps each; returns tuning.json's content.
    `config`: the settings the trials start from (default: configs/<algo>.yml's for the env); the
    sampled ones replace theirs. Every argument is checked before anything is written."""
    from .rl import run_rl

    if algo not in RL_ALGOS:
        raise ValueError(f"--algo: tuning is for {', '.join(RL_ALGOS)}, got {algo!r}")
    trials = _positive_int("--trials", trials, "Optuna trials")
    episodes = _positive_int("--episodes", episodes, "tuning episodes per trial")
    env_kwargs = dict(env_kwargs or {})
    base = load_config(algo, env_id) if config is None else dict(config)
    space = search_spaces()[algo]
    out = Path(out)
    if out.is_dir() and any(out.iterdir()) and not (out / "tuning.json").exists():
        raise ValueError(f"--out {out}: the folder is not empty and holds no tuning.json; give a new or empty folder")
    # the env, its kwargs, the budget and the base config with the space's first choices build the
    # algorithm (a folder that does not exist: nothing is written)
    first = {k: d.choices[0] if hasattr(d, "choices") else d.low for k, d in space.items()}
    validate(env_id, algo, seed, budget, out / "unwritten", base | to_config(first), env_kwargs, 1, None)
    head: dict[str, Any] = {"format": FORMAT, "env_id": env_id, "algo": algo, "budget": int(budget)}
    head |= {"seed": int(seed), "episodes": episodes, "tuning_seeds": tuning_seeds(episodes)}
    head = json.loads(json.dumps(head | {"env_kwargs": env_kwargs, "base": base}))  # as tuning.json holds it
    state: dict[str, Any] = head | {"trials": []}
    if (out / "tuning.json").exists():
        state = read_json(out / "tuning.json")
        if not isinstance(state, dict) or not isinstance(state.get("trials"), list):
            raise RunFolderError(f"{out / 'tuning.json'}: not a tuning.json of `pam-envs tune`")
        if {k: state.get(k) for k in head} != head:
            raise ValueError(f"--out {out}: holds another tuning (env, algo, budget, seed or config differ)")
    out.mkdir(parents=True, exist_ok=True)
    bar = progress_bar(progress, trials, len(state["trials"]), f"tune {algo} {env_id}", "trial")
    try:
        for k in range(len(state["trials"]), trials):
            params = _suggest(algo, seed, k, state["trials"])
            config = base | to_config(params)
            run_dir = out / f"trial-{k}"
            identity = {"env_id": env_id, "algo": algo, "seed": seed, "budget": budget, "env_kwargs": env_kwargs}
            run_rl(RunDir.create(run_dir, identity, config), env_id, algo, seed, budget, config, env_kwargs, False)
            state["trials"].append(
                {"number": k, "params": params, "score": _score(env_id, run_dir, env_kwargs, episodes)}
            )
            state["best"] = max(state["trials"], key=lambda t: t["score"])
            atomic_write_json(out / "tuning.json", state)
            atomic_write_text(out / "best.yml", yaml.safe_dump({env_id: to_config(state["best"]["params"])}))
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return state
