"""Agent specs -> policies with SB3's `predict()`. A spec is a string, so it crosses processes:

``random``          uniform actions, seeded per episode (`RandomAgent.seed`)
``baseline:NAME``   the paper's controller NAME of the env (`pam_envs.baselines`)
``PATH``            a run directory written by `pam-envs train` (GA / CMA-ES `policy.json`, or
                    RL `policy.pt` + `vecnormalize.json`, the policy rebuilt from run.json's
                    config), or a file in it. Only data is read (JSON, and tensors through
                    ``torch.load(weights_only=True)``): loading a run folder never runs code
                    from it; `model.zip` is not read, folders holding pickles are refused.
                    An exported folder (`pam-envs export`) is such a folder with an
                    ``export.json``: its files' sha256 are checked before any is read.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

RL_ALGOS = ("ppo", "sac", "td3")
SEARCH_ALGOS = ("ga", "cmaes")
ALGOS = SEARCH_ALGOS + RL_ALGOS


class RandomAgent:
    """Uniform random actions in one world's action Box, for a batch of worlds: `seed(seeds)`
    gives world i its own generator seeded `seeds[i]` (an episode's seed)."""

    def __init__(self, action_space):
        self.action_space = action_space
        self.rngs = [np.random.default_rng(0)]

    def seed(self, seeds) -> None:
        self.rngs = [np.random.default_rng(int(s)) for s in np.atleast_1d(seeds)]

    def reset(self) -> None:
        pass

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        low, high = self.action_space.low, self.action_space.high
        obs = np.asarray(observation)
        rows = [rng.uniform(low, high) for rng in self.rngs[: 1 if obs.ndim == 1 else obs.shape[0]]]
        actions = np.asarray(rows, dtype=self.action_space.dtype)
        return (actions[0] if obs.ndim == 1 else actions), state


class SB3Agent:
    """A trained stable-baselines3 policy (or model: anything with SB3's `predict`), normalizing
    observations with its VecNormalize statistics (`obs_normalizer.normalize_obs`)."""

    def __init__(self, model, obs_normalizer=None):
        self.model, self.obs_normalizer = model, obs_normalizer

    def reset(self) -> None:
        pass

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = observation
        if self.obs_normalizer is not None:
            obs = self.obs_normalizer.normalize_obs(np.asarray(observation, dtype=np.float32))
        return self.model.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)


def baseline_names(env_id: str) -> list[str]:
    """The baselines of `env_id`."""
    from pam_envs.baselines import BASELINES

    return list(BASELINES[env_id])


def load_agent(spec: str, env_id: str, env):
    """The policy named by `spec` (see the module docstring) for `env_id`, built on `env`."""
    if spec == "random":
        return RandomAgent(getattr(env, "single_action_space", env.action_space))
    if spec.startswith("baseline:"):
        from pam_envs.baselines import make_baseline

        name = spec.split(":", 1)[1]
        if name not in baseline_names(env_id):
            raise ValueError(f"--agent: {env_id} has no baseline {name!r}; available: {baseline_names(env_id)}")
        return make_baseline(env_id, name, env=env)
    path = Path(spec)
    if not path.exists():
        raise ValueError(
            f"--agent {spec}: does not exist (an agent is 'random', 'baseline:NAME', an existing run "
            "folder / file or an exported folder)"
        )
    from .export import MANIFEST, verify_export
    from .runs import read_meta, refuse_pickles

    run_dir = path if path.is_dir() else path.parent
    if (run_dir / MANIFEST).exists():
        verify_export(run_dir)
    meta = read_meta(run_dir)
    if meta["env_id"] != env_id:
        raise ValueError(f"--agent {spec}: was trained on {meta['env_id']}, not {env_id}")
    refuse_pickles(run_dir)
    if meta["algo"] in SEARCH_ALGOS:
        return _load_parametric(run_dir / "policy.json", env_id, env)
    if meta["algo"] in RL_ALGOS:
        from .rl import load_policy

        policy, normalizer = load_policy(
            run_dir,
            meta,
            getattr(env, "single_observation_space", env.observation_space),
            getattr(env, "single_action_space", env.action_space),
        )
        return SB3Agent(policy, normalizer)
    raise ValueError(f"--agent {spec}: run.json names the algorithm {meta['algo']!r}, not one of {', '.join(ALGOS)}")


def _load_parametric(path: Path, env_id: str, env):
    from .parametric import Target
    from .runs import RunFolderError, read_json

    if not path.exists():
        raise RunFolderError(f"{path}: missing: the run has not finished a generation yet")
    data = read_json(path)
    if not isinstance(data, dict):
        raise RunFolderError(f"{path}: must hold a JSON object")
    for key in ("env_id", "baseline", "vector"):
        if key not in data:
            raise RunFolderError(f"{path}: has no {key!r} (not a policy.json of `pam-envs train`)")
    try:
        target = Target(
            str(data["env_id"]),
            str(data["baseline"]),
            tuple(map(float, data.get("obs_mean", ()))),
            tuple(map(float, data.get("obs_scale", ()))),
        )
        vector = np.asarray(data["vector"], dtype=float)
    except (TypeError, ValueError) as e:
        raise RunFolderError(f"{path}: malformed ({e})") from None
    if target.env_id != env_id:
        raise RunFolderError(f"{path}: a policy of {target.env_id}, not {env_id}")
    try:
        target.check(env)
    except ValueError as e:
        raise RunFolderError(f"{path}: {e}") from None
    genome = target.genome(env)
    if vector.shape != genome.low.shape or not np.all(np.isfinite(vector)):
        raise RunFolderError(f"{path}: 'vector' must be {genome.low.size} finite genes, got shape {vector.shape}")
    return target.policy(env, vector)
