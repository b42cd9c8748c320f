"""`train`: one run of any algorithm into a run folder, then its final evaluation (`eval.json`).

Configs are rl-zoo3 style: ``configs/<algo>.yml`` maps env ids (and ``default``) to settings,
read with `yaml.safe_load`; ``--config FILE`` overrides them (a flat mapping, or one keyed by env id).
Budget: env steps for RL (ppo, sac, td3), generations for GA / CMA-ES.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from .agents import ALGOS, RL_ALGOS
from .evaluate import MAX_EPISODES, check_env, check_workers, evaluate, make_vec
from .runs import RunDir, atomic_write_json

CONFIG_DIR = Path(__file__).parent / "configs"
EVAL_EPISODES = 5


def load_config(algo: str, env_id: str, path: str | Path | None = None) -> dict:
    """The settings of `algo` on `env_id`: ``default`` merged with the env's entry, then `path`."""
    if algo not in ALGOS:
        raise ValueError(f"--algo: must be one of {', '.join(ALGOS)}, got {algo!r}")
    table = yaml.safe_load((CONFIG_DIR / f"{algo}.yml").read_text()) or {}
    config = dict(table.get("default") or {}) | dict(table.get(env_id) or {})
    if path is not None:
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"--config {path}: no such file")
        try:
            user = yaml.safe_load(path.read_text()) or {}
        except yaml.YAMLError as e:
            raise ValueError(f"--config {path}: not plain YAML ({' '.join(str(e).split())})") from None
        except UnicodeDecodeError:
            raise ValueError(f"--config {path}: not a text file") from None
        if not isinstance(user, dict):
            raise ValueError(f"--config {path}: must hold a mapping, got {type(user).__name__}")
        chosen = user[env_id] if env_id in user else user
        if not isinstance(chosen, dict):
            raise ValueError(f"--config {path}: the entry of {env_id} must be a mapping, got {type(chosen).__name__}")
        config |= dict(chosen)
    return config


def _positive_int(flag: str, value, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{flag}: must be an integer >= 1 ({what}), got {value!r}")
    return int(value)


def validate(
    env_id: str,
    algo: str,
    seed: int,
    budget: int,
    out: str | Path,
    config: dict,
    env_kwargs: dict | None,
    eval_episodes: int,
    workers: int | None,
) -> bool:
    """Everything `train` checks before it writes anything: the arguments, the env and its kwargs
    (constructed once), the config (the algorithm built once, without an env), the run folder.
    Returns whether `out` holds this run already (a resume). ValueError naming the argument."""
    if algo not in ALGOS:
        raise ValueError(f"--algo: must be one of {', '.join(ALGOS)}, got {algo!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"--seed: must be an integer >= 0, got {seed!r}")
    _positive_int("--budget", budget, "env steps" if algo in RL_ALGOS else "generations")
    _positive_int("--eval-episodes", eval_episodes, "episodes of the final evaluation")
    if eval_episodes > MAX_EPISODES:
        raise ValueError(f"--eval-episodes: must be <= {MAX_EPISODES}, got {eval_episodes}")
    check_workers(workers)
    if not isinstance(config, dict):
        raise ValueError(f"--config: must be a mapping, got {type(config).__name__}")
    if env_kwargs is not None and not isinstance(env_kwargs, dict):
        raise ValueError(f"--env-kwargs: must be a mapping, got {type(env_kwargs).__name__}")
    probe = make_vec(env_id, 1, env_kwargs)  # unknown ids and bad env kwargs fail here
    try:
        if algo in RL_ALGOS:
            from .rl import check_config as check_rl_config

            if probe.unwrapped.batch.max_episode_steps is None:
                raise ValueError(f"--env {env_id}: needs max_episode_steps (in --env-kwargs) to be trained resumably")
            check_rl_config(algo, config, probe.single_observation_space, probe.single_action_space)
        else:
            from .search import check_config

            check_config(algo, config, env_id, probe)
    finally:
        probe.close()
    identity = {"env_id": env_id, "algo": algo, "seed": seed, "budget": budget, "env_kwargs": env_kwargs or {}}
    return RunDir.check(out, identity, config)


def train(
    env_id: str,
    algo: str,
    seed: int,
    budget: int,
    out: str | Path,
    config: dict | None = None,
    env_kwargs: dict | None = None,
    eval_episodes: int = EVAL_EPISODES,
    workers: int | None = None,
    progress: bool = True,
    trajectory: bool = False,
    command: str | None = None,
    eval_env_kwargs: dict | None = None,
) -> dict:
    """Train (or resume) into `out` and evaluate the result; returns the evaluation dict.
    `eval_env_kwargs`: the env kwargs of the evaluation (default: `env_kwargs`, the training's;
    e.g. a policy trained with `randomize` evaluated on the nominal env). `command` (recorded in
    run.json) is the command line that makes the run. Every argument is checked (`validate`)
    before anything is written."""
    config = load_config(algo, env_id) if config is None else config
    validate(env_id, algo, seed, budget, out, config, env_kwargs, eval_episodes, workers)
    if eval_env_kwargs is not None:
        check_env(env_id, eval_env_kwargs)
    identity = {"env_id": env_id, "algo": algo, "seed": seed, "budget": budget, "env_kwargs": env_kwargs or {}}
    run = RunDir.create(out, identity, config, command)
    if algo in RL_ALGOS:
        from .rl import run_rl

        state = run_rl(run, env_id, algo, seed, budget, config, env_kwargs, progress=progress)
    else:
        from .search import run_search

        state = run_search(run, env_id, algo, seed, budget, config, env_kwargs, workers=workers, progress=progress)
    result = evaluate(
        env_id,
        str(run.path),
        episodes=eval_episodes,
        seed=seed,
        env_kwargs=env_kwargs if eval_env_kwargs is None else eval_env_kwargs,
        workers=workers,
        trajectory=trajectory,
    )
    dt = result["sim_time"] / sum(result["lengths"])
    result |= {
        "algo": algo,
        "budget": budget,
        "train_env_steps": state["env_steps"],
        "train_sim_time": state["env_steps"] * dt,
    }
    atomic_write_json(run.file("eval.json"), result)
    return result
