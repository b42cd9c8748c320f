"""Reinforcement learning with stable-baselines3 (PPO, SAC, TD3), resumable to the same result.

Training runs in chunks of ``checkpoint_every`` env steps; after each chunk K the run folder gets
a checkpoint made of data only (nothing in it is unpickled or executed when read back):

``checkpoint-K.pt``   `torch.save` of tensors and plain values, read with
                      ``torch.load(weights_only=True)``: the state dicts of the policy (with SAC's
                      and TD3's target networks) and of every optimizer, SAC's ``log_ent_coef``,
                      and torch's RNG state (a uint8 tensor)
``checkpoint-K.npz``  arrays, read with ``allow_pickle=False``: the algorithm's last observation
                      and episode starts, the replay buffer (SAC / TD3), the VecNormalize
                      statistics (mean, var, count of observations and returns, the running
                      returns), VecMonitor's running episodes, SB3's episode-info buffer, NumPy's
                      global MT19937 key, and the envs' `ReplayableVecEnv.snapshot`
``checkpoint.json``   the rest, written last (the commit point): chunk, env steps, the learning
                      curve, SB3's counters (``num_timesteps``, ``_n_updates``, ``_episode_num``,
                      ``_current_progress_remaining``, ...), the replay buffer's position, the
                      Python / NumPy / action-space generator states and the sha256 of both files

The algorithm itself is rebuilt from run.json's config, ``cls(policy, venv, **hyper)``, and
then given that state, so a run killed at any point and restarted with the same command ends with
the same weights as an uninterrupted run: resuming rebuilds every world exactly by replaying its
episode from its seed (worlds are deterministic given seed and actions). For `pam-envs eval`,
each chunk also writes ``policy.pt`` (the policy's state dict), ``vecnormalize.json`` (the
observation normalizer) and, for users, ``model.zip`` (SB3's format, never read by pam-envs).
The `n_envs` worlds step together in one batch (`pam_envs.sb3`). Every training reset is seeded:
world i of a run with `seed` resets its k-th episode with
``train_seed(train_seed(seed, 1 + i), k)``, disjoint from the evaluation seeds.

Config keys (configs/<algo>.yml, keyed by env id; anything else goes to the SB3 constructor):
``policy`` (default MlpPolicy), ``n_envs`` (1), ``nthread`` (threads stepping the worlds, default
1), ``normalize`` (false | true | VecNormalize kwargs), ``checkpoint_every`` (env steps; default a
quarter of the budget).
TensorBoard logs go to ``tb/`` in the run folder.
"""

from __future__ import annotations

import io
import math
import random
import time
from collections import deque
from pathlib import Path

import numpy as np
import stable_baselines3 as sb3
import torch
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

from pam_envs.sb3 import PamVecEnv

from .agents import RL_ALGOS
from .evaluate import control_dt, train_seed
from .runs import (
    RunDir,
    RunFolderError,
    atomic_write_bytes,
    atomic_write_json,
    load_npz,
    load_tensors,
    npz_bytes,
    progress_bar,
    read_json,
    refuse_pickles,
    remove_stale_checkpoints,
    sha256,
    tensor_bytes,
)

OFF_POLICY = ("sac", "td3")
CHECKPOINT_FORMAT = "pam-envs rl checkpoint 1"
_RUN_KEYS = ("policy", "n_envs", "nthread", "normalize", "checkpoint_every")
# Set by pam-envs itself; a config may not pass them to the SB3 constructor.
_RESERVED = ("env", "seed", "device", "tensorboard_log", "verbose", "_init_setup_model")
# SB3's counters that change during training (the rest of the algorithm comes from the config).
_COUNTERS = (
    "num_timesteps",
    "_total_timesteps",
    "_num_timesteps_at_start",
    "_episode_num",
    "_n_updates",
    "_current_progress_remaining",
)
# The algorithm's view of the envs between two learn() calls (SB3 does not save them).
_LAST = ("_last_obs", "_last_episode_starts", "_last_original_obs")
_BUFFER = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def _algo_class(algo: str):
    if algo not in RL_ALGOS:
        raise ValueError(f"algo must be one of {', '.join(RL_ALGOS)}, got {algo!r}")
    return getattr(sb3, algo.upper())


class ReplayableVecEnv(PamVecEnv):
    """The batched SB3 VecEnv seeding every episode itself (world i's k-th with
    ``train_seed(train_seed(seed, 1 + i), k)``, ignoring SB3's `seed()`) and keeping each world's
    actions since its reset, so that `restore(snapshot())` rebuilds every world's exact state."""

    def __init__(self, env_id: str, n_envs: int, seed: int, env_kwargs: dict, nthread: int = 1):
        self.render_mode = None  # read by SB3's VecEnv.__init__ (through get_attr)
        super().__init__(env_id, n_envs, None, nthread=nthread, **env_kwargs)
        self.base_seeds = [train_seed(seed, 1 + i) for i in range(self.num_envs)]
        self.resets = np.zeros(self.num_envs, np.int64)
        self.episode_seed = np.zeros(self.num_envs, np.int64)
        limit = self.batch.max_episode_steps
        if limit is None:
            raise ValueError(f"{env_id} needs max_episode_steps to be trained resumably")
        self.actions = np.zeros((self.num_envs, limit, *self.task.action_space.shape))
        self.count = np.zeros(self.num_envs, np.int64)

    def seed(self, seed: int | None = None):
        return list(self.base_seeds)

    def episode_seeds(self, ids: np.ndarray) -> list[int | None]:
        seeds = [train_seed(self.base_seeds[i], int(self.resets[i])) for i in ids]
        self.resets[ids] += 1
        self.episode_seed[ids] = seeds
        self.count[ids] = 0
        return seeds  # type: ignore[return-value]

    def step_async(self, actions: np.ndarray) -> None:
        super().step_async(actions)
        self.actions[np.arange(self.num_envs), self.count] = self._actions
        self.count += 1

    def snapshot(self) -> dict[str, np.ndarray]:
        """Arrays: resets, episode_seed, count (W,) and actions (W, max count, a), world i's
        recorded actions being actions[i, :count[i]]."""
        longest = int(self.count.max()) if self.count.size else 0
        return {
            "resets": self.resets.copy(),
            "episode_seed": self.episode_seed.copy(),
            "count": self.count.copy(),
            "actions": self.actions[:, :longest].copy(),
        }

    def restore(self, snap: dict[str, np.ndarray]) -> None:
        """Replay each world's episode: world i is reset with its seed `count[i]` steps before
        the end and then takes its recorded actions (a reset makes a world whatever it was)."""
        count, seeds = np.asarray(snap["count"]), [int(s) for s in snap["episode_seed"]]
        actions_in = np.asarray(snap["actions"])
        shape = (self.num_envs, int(count.max()) if count.size else 0, *self.task.action_space.shape)
        if (
            count.shape != (self.num_envs,)
            or actions_in.shape != shape
            or np.shape(snap["resets"]) != count.shape
            or len(seeds) != self.num_envs
            or count.min() < 0
            or count.max() > self.actions.shape[1]
        ):
            raise RunFolderError(
                f"the checkpoint's env snapshot does not fit {self.num_envs} worlds of "
                f"{self.env_id} (actions {actions_in.shape}, expected {shape})"
            )
        total = shape[1]
        self.batch.reset(None, seeds)
        actions = np.zeros((self.num_envs, *self.task.action_space.shape))
        for t in range(total):
            starting = np.flatnonzero(total - count == t)
            if t > 0 and starting.size:
                self.batch.reset(starting, [seeds[i] for i in starting])
            k = t - (total - count)
            for i in np.flatnonzero(k >= 0):
                actions[i] = actions_in[i, k[i]]
            self.batch.step(actions)
        ended = np.flatnonzero(count == 0)
        if total > 0 and ended.size:
            self.batch.reset(ended, [seeds[i] for i in ended])
        self.resets[:] = snap["resets"]
        self.episode_seed[:] = snap["episode_seed"]
        self.count[:] = count
        for i, n in enumerate(count):  # type: ignore[assignment]
            self.actions[i, :n] = actions_in[i, :n]


class SpacesVecEnv(VecEnv):
    """A VecEnv that has only its spaces: what an SB3 algorithm needs to be built from a config
    (to check the config, or to rebuild a trained policy for evaluation) without any world."""

    def __init__(self, num_envs: int, observation_space, action_space):
        self.render_mode = None
        super().__init__(num_envs, observation_space, action_space)

    def _no_worlds(self, *args, **kwargs):
        raise RuntimeError("a SpacesVecEnv has no worlds to step")

    reset = step_async = step_wait = _no_worlds

    def close(self) -> None:
        pass

    def seed(self, seed=None):
        return [None] * self.num_envs

    def get_attr(self, attr_name, indices=None):
        return [getattr(self, attr_name)] * len(list(self._get_indices(indices)))

    def set_attr(self, attr_name, value, indices=None):
        raise AttributeError(attr_name)

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        raise AttributeError(method_name)

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * len(list(self._get_indices(indices)))


def hyperparameters(config: dict) -> dict:
    """The config's keys for the SB3 constructor (all but pam-envs' own run keys)."""
    return {k: v for k, v in config.items() if k not in _RUN_KEYS}


def normalize_kwargs(config: dict) -> dict | None:
    """VecNormalize kwargs of the config (None: no normalization); its gamma is the algorithm's."""
    norm = config.get("normalize", False)
    if norm is False or norm is None:
        return None
    if norm is not True and not isinstance(norm, dict):
        raise ValueError(f"--config: normalize must be false, true or a mapping of VecNormalize kwargs, got {norm!r}")
    return {"gamma": config.get("gamma", 0.99)} | ({} if norm is True else dict(norm))


def build_model(algo: str, config: dict, venv, seed: int | None = None, tensorboard_log: str | None = None):
    """The SB3 algorithm of `config` on `venv`: ``cls(policy, venv, **hyper)``."""
    return _algo_class(algo)(
        config.get("policy", "MlpPolicy"),
        venv,
        seed=seed,
        device="cpu",
        tensorboard_log=tensorboard_log,
        verbose=0,
        **hyperparameters(config),
    )


def _int_key(config: dict, key: str, default: int, low: int) -> int:
    value = config.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ValueError(f"--config: {key} must be an integer >= {low}, got {value!r}")
    return int(value)


def check_config(algo: str, config: dict, observation_space, action_space) -> None:
    """ValueError naming the key unless `config` builds `algo` (and its VecNormalize): unknown or
    reserved keys, wrong types or values. Writes nothing, draws no random numbers."""
    _algo_class(algo)
    reserved = sorted(set(config) & set(_RESERVED))
    if reserved:
        raise ValueError(
            f"--config: {', '.join(reserved)} cannot be set in a config (pam-envs sets "
            f"{', '.join(_RESERVED[1:5])}; use --seed for the seed)"
        )
    n_envs = _int_key(config, "n_envs", 1, 1)
    _int_key(config, "nthread", 1, 0)
    if "checkpoint_every" in config:
        _int_key(config, "checkpoint_every", 1, 1)
    if not isinstance(config.get("policy", "MlpPolicy"), str):
        raise ValueError(
            f"--config: policy must be the name of an SB3 policy (e.g. MlpPolicy), got {config['policy']!r}"
        )
    stub = SpacesVecEnv(n_envs, observation_space, action_space)
    with torch.random.fork_rng(devices=[]):
        try:
            norm = normalize_kwargs(config)
            venv = stub if norm is None else VecNormalize(stub, **norm)
            build_model(algo, config, venv)
        except (TypeError, ValueError, AssertionError, KeyError) as e:
            text = str(e).strip().splitlines()
            raise ValueError(f"--config: {algo} rejects the config ({text[0] if text else type(e).__name__})") from None


def _make_venv(env_id: str, env_kwargs: dict, config: dict, seed: int) -> ReplayableVecEnv:
    n_envs = int(config.get("n_envs", 1))
    if n_envs < 1:
        raise ValueError(f"n_envs must be >= 1, got {n_envs}")
    return ReplayableVecEnv(env_id, n_envs, seed, env_kwargs, nthread=int(config.get("nthread", 1)))


def chunk_plan(algo: str, budget: int, config: dict) -> list[int]:
    """The env steps of each chunk: PPO chunks are whole rollouts (n_steps x n_envs)."""
    if budget < 1:
        raise ValueError(f"--budget (env steps) must be >= 1, got {budget}")
    every = int(config.get("checkpoint_every", max(1, budget // 4)))
    if algo == "ppo":
        rollout = int(config.get("n_steps", 2048)) * int(config.get("n_envs", 1))
        every = rollout * max(1, math.ceil(every / rollout))
        budget = rollout * math.ceil(budget / rollout)
    n = math.ceil(budget / every)
    return [min(every, budget - k * every) for k in range(n)]


class _CurveCallback(BaseCallback):
    """Appends (env steps, simulated time, return, length) of each finished training episode."""

    def __init__(self, rows: list, dt: float):
        super().__init__()
        self.rows, self.dt = rows, dt

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", []):
            if "episode" in info:
                steps = self.model.num_timesteps
                self.rows.append(
                    {
                        "env_steps": steps,
                        "sim_time": steps * self.dt,
                        "episode_return": float(info["episode"]["r"]),
                        "episode_length": float(info["episode"]["l"]),
                    }
                )
        return True


# --- the checkpoint as data --------------------------------------------------------------------


def _capture(
    model, vecnorm: VecNormalize | None, worlds: ReplayableVecEnv, monitor: VecMonitor, algo: str, state: dict
) -> tuple[dict, dict, dict]:
    """(JSON state, arrays, tensors) of everything a resume needs."""
    state_dicts, variables = model._get_torch_save_params()
    tensors = {
        "params": {name: _getattr_path(model, name).state_dict() for name in state_dicts},
        "variables": {name: _getattr_path(model, name).detach().clone() for name in variables},
        "torch_rng": torch.get_rng_state(),
    }
    arrays = {f"envs_{k}": v for k, v in worlds.snapshot().items()}
    arrays |= {f"monitor_{k}": getattr(monitor, f"episode_{k}").copy() for k in ("returns", "lengths")}
    for key in _LAST:
        if getattr(model, key, None) is not None:
            arrays[key.lstrip("_")] = np.asarray(getattr(model, key))
    infos = list(model.ep_info_buffer or [])
    for key in ("r", "l", "t"):
        arrays[f"ep_info_{key}"] = np.asarray([info[key] for info in infos])
    arrays["ep_success"] = np.asarray(list(model.ep_success_buffer or []), dtype=bool)
    numpy_rng = np.random.get_state(legacy=False)
    arrays["numpy_rng_key"] = numpy_rng["state"]["key"]
    meta = {
        "format": CHECKPOINT_FORMAT,
        "algo": algo,
        "chunk": state["chunk"],
        "env_steps": state["env_steps"],
        "curve": state["curve"],
        "counters": {k: getattr(model, k) for k in _COUNTERS},
        "monitor_episode_count": int(monitor.episode_count),
        "rng": {
            "python": random.getstate(),
            "numpy": {
                "pos": numpy_rng["state"]["pos"],
                "has_gauss": numpy_rng["has_gauss"],
                "gauss": numpy_rng["gauss"],
            },
            "action_space": model.action_space.np_random.bit_generator.state,
        },
    }
    if algo in OFF_POLICY:
        buffer = model.replay_buffer
        arrays |= {f"buffer_{k}": getattr(buffer, k) for k in _BUFFER if getattr(buffer, k, None) is not None}
        meta["replay_buffer"] = {"pos": int(buffer.pos), "full": bool(buffer.full)}
    if vecnorm is not None:
        arrays |= {
            "norm_obs_mean": vecnorm.obs_rms.mean,  # type: ignore[attr-defined]
            "norm_obs_var": vecnorm.obs_rms.var,  # type: ignore[attr-defined]
            "norm_ret_mean": vecnorm.ret_rms.mean,
            "norm_ret_var": vecnorm.ret_rms.var,
            "norm_returns": vecnorm.returns,
        }
        for key in ("old_obs", "old_reward"):  # the raw obs / rewards of the last step (set by a step)
            if getattr(vecnorm, key, None) is not None:
                arrays[f"norm_{key}"] = getattr(vecnorm, key)
        meta["vecnormalize"] = {
            "obs_count": float(vecnorm.obs_rms.count),  # type: ignore[attr-defined]
            "ret_count": float(vecnorm.ret_rms.count),
            # statistics that are NumPy scalars (after an update), not 0-d arrays
            "scalars": [
                f"{prefix}_{key}"
                for prefix, rms in (("obs", vecnorm.obs_rms), ("ret", vecnorm.ret_rms))
                for key in ("mean", "var")
                if isinstance(getattr(rms, key), np.generic)
            ],
        }
    return meta, arrays, tensors


def _getattr_path(obj, name: str):
    for part in name.split("."):
        obj = getattr(obj, part)
    return obj


def _checkpoint(
    run: RunDir,
    model,
    vecnorm: VecNormalize | None,
    algo: str,
    state: dict,
    worlds: ReplayableVecEnv,
    monitor: VecMonitor,
) -> None:
    """Checkpoint `state["chunk"]` (see the module docstring); the artifacts `pam-envs eval` reads
    (policy.pt, vecnormalize.json), model.zip and curve.csv; then checkpoint.json, which commits
    it (a run killed before that resumes from the previous checkpoint), and the old files go."""
    meta, arrays, tensors = _capture(model, vecnorm, worlds, monitor, algo, state)
    k = state["chunk"]
    files = {f"checkpoint-{k}.npz": npz_bytes(arrays), f"checkpoint-{k}.pt": tensor_bytes(tensors)}
    for name, data in files.items():
        atomic_write_bytes(run.file(name), data)
    meta["sha256"] = {name: sha256(data) for name, data in files.items()}
    atomic_write_bytes(run.file("policy.pt"), tensor_bytes(model.policy.state_dict()))
    if vecnorm is not None:
        atomic_write_json(run.file("vecnormalize.json"), normalizer_json(vecnorm))
    buf = io.BytesIO()
    model.save(buf)
    atomic_write_bytes(run.file("model.zip"), buf.getvalue())
    run.write_curve(state["curve"])
    atomic_write_json(run.file("checkpoint.json"), meta)
    remove_stale_checkpoints(run.path, keep=k)


def normalizer_json(vecnorm: VecNormalize) -> dict:
    """What evaluation needs of a VecNormalize: the observation statistics and settings."""
    return {
        "norm_obs": bool(vecnorm.norm_obs),
        "obs_mean": vecnorm.obs_rms.mean,  # type: ignore[attr-defined]
        "obs_var": vecnorm.obs_rms.var,  # type: ignore[attr-defined]
        "obs_count": float(vecnorm.obs_rms.count),  # type: ignore[attr-defined]
        "clip_obs": float(vecnorm.clip_obs),
        "epsilon": float(vecnorm.epsilon),
        "norm_reward": bool(vecnorm.norm_reward),
        "ret_mean": vecnorm.ret_rms.mean,
        "ret_var": vecnorm.ret_rms.var,
        "ret_count": float(vecnorm.ret_rms.count),
        "clip_reward": float(vecnorm.clip_reward),
        "gamma": float(vecnorm.gamma),
    }


def load_checkpoint(run: RunDir, algo: str) -> dict | None:
    """The run folder's checkpoint as data ({"meta", "arrays", "tensors"}), None if it has none.
    RunFolderError naming the file if any part is missing, altered or not plain data."""
    path = run.file("checkpoint.json")
    if not path.exists():
        return None
    meta = read_json(path)
    if not isinstance(meta, dict) or meta.get("format") != CHECKPOINT_FORMAT:
        raise RunFolderError(f"{path}: not a checkpoint of this pam-envs (format {CHECKPOINT_FORMAT!r})")
    if meta.get("algo") != algo:
        raise RunFolderError(f"{path}: a checkpoint of {meta.get('algo')!r}, not {algo}")
    chunk = meta.get("chunk")
    digests = meta.get("sha256")
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1 or not isinstance(digests, dict):
        raise RunFolderError(f"{path}: needs a chunk number >= 1 and the sha256 of its files")
    arrays = load_npz(run.file(f"checkpoint-{chunk}.npz"), digests.get(f"checkpoint-{chunk}.npz", ""))
    tensors = load_tensors(run.file(f"checkpoint-{chunk}.pt"), digests.get(f"checkpoint-{chunk}.pt", ""))
    if not isinstance(tensors, dict) or not {"params", "variables", "torch_rng"} <= set(tensors):
        raise RunFolderError(f"{run.file(f'checkpoint-{chunk}.pt')}: lacks params, variables or torch_rng")
    return {"meta": meta, "arrays": arrays, "tensors": tensors}


def _set_array(owner, name: str, value: np.ndarray, where: str) -> None:
    """owner.name = value, which must have the shape and dtype of the array it replaces."""
    current = getattr(owner, name)
    if current is not None and (np.shape(current) != value.shape or np.asarray(current).dtype != value.dtype):
        raise RunFolderError(
            f"{where}: {name} has shape {value.shape} {value.dtype}, the run's config gives "
            f"{np.shape(current)} {np.asarray(current).dtype}"
        )
    setattr(owner, name, value.copy())


def _restore(model, vecnorm: VecNormalize | None, monitor: VecMonitor, algo: str, ckpt: dict, where: Path) -> dict:
    """Give the freshly built `model` (and its VecNormalize, VecMonitor) the checkpoint's state;
    the RNG states last. Returns the loop state (chunk, curve, env_steps)."""
    meta, arrays, tensors = ckpt["meta"], ckpt["arrays"], ckpt["tensors"]
    try:
        state_dicts, variables = model._get_torch_save_params()
        if set(tensors["params"]) != set(state_dicts) or set(tensors["variables"]) != set(variables):
            raise RunFolderError(f"{where}: holds the parameters {sorted(tensors['params'])}, {algo} has {state_dicts}")
        model.set_parameters(tensors["params"], exact_match=True, device="cpu")
        for name in variables:
            _getattr_path(model, name).data = tensors["variables"][name].data
        for key in _COUNTERS:
            setattr(model, key, meta["counters"][key])
        window = model._stats_window_size
        model.ep_info_buffer = deque(
            (
                {"r": r, "l": l, "t": float(t)}
                for r, l, t in zip(arrays["ep_info_r"], arrays["ep_info_l"], arrays["ep_info_t"])
            ),
            maxlen=window,
        )
        model.ep_success_buffer = deque(arrays["ep_success"], maxlen=window)
        for key in _LAST:
            setattr(model, key, arrays[key.lstrip("_")].copy() if key.lstrip("_") in arrays else None)
        monitor.episode_returns = arrays["monitor_returns"].copy()
        monitor.episode_lengths = arrays["monitor_lengths"].copy()
        monitor.episode_count = int(meta["monitor_episode_count"])
        if algo in OFF_POLICY:
            buffer = model.replay_buffer
            for key in _BUFFER:
                if getattr(buffer, key, None) is not None:
                    _set_array(buffer, key, arrays[f"buffer_{key}"], str(where))
            buffer.pos, buffer.full = int(meta["replay_buffer"]["pos"]), bool(meta["replay_buffer"]["full"])
        if vecnorm is not None:
            scalars = meta["vecnormalize"]["scalars"]
            for rms, prefix in ((vecnorm.obs_rms, "obs"), (vecnorm.ret_rms, "ret")):
                for key in ("mean", "var"):
                    _set_array(rms, key, arrays[f"norm_{prefix}_{key}"], str(where))
                    if f"{prefix}_{key}" in scalars:
                        setattr(rms, key, getattr(rms, key)[()])
                rms.count = float(meta["vecnormalize"][f"{prefix}_count"])  # type: ignore[union-attr]
            _set_array(vecnorm, "returns", arrays["norm_returns"], str(where))
            for key in ("old_obs", "old_reward"):
                if f"norm_{key}" in arrays:
                    setattr(vecnorm, key, arrays[f"norm_{key}"].copy())
        rng = meta["rng"]
        torch.set_rng_state(tensors["torch_rng"])
        np.random.set_state(
            {
                "bit_generator": "MT19937",
                "state": {"key": arrays["numpy_rng_key"], "pos": rng["numpy"]["pos"]},
                "has_gauss": rng["numpy"]["has_gauss"],
                "gauss": rng["numpy"]["gauss"],
            }
        )
        version, internal, gauss = rng["python"]
        random.setstate((version, tuple(internal), gauss))
        model.action_space.np_random.bit_generator.state = rng["action_space"]
        return {"chunk": int(meta["chunk"]), "curve": list(meta["curve"]), "env_steps": int(meta["env_steps"])}
    except RunFolderError:
        raise
    except (KeyError, TypeError, ValueError, RuntimeError) as e:
        raise RunFolderError(f"{where}: does not fit this run ({type(e).__name__}: {e})") from None


def run_rl(
    run: RunDir,
    env_id: str,
    algo: str,
    seed: int,
    budget: int,
    config: dict,
    env_kwargs: dict | None = None,
    progress: bool = True,
) -> dict:
    """Train `algo` on `env_id` for `budget` env steps (resuming from the run folder's
    checkpoint if it has one). Returns the final state (``chunk``, ``curve``, ``env_steps``)."""
    torch.set_num_threads(1)
    refuse_pickles(run.path)
    env_kwargs = env_kwargs or {}
    plan = chunk_plan(algo, budget, config)
    norm = normalize_kwargs(config)
    ckpt = load_checkpoint(run, algo)  # read (and checked) before anything runs
    worlds = _make_venv(env_id, env_kwargs, config, seed)
    dt = control_dt(worlds)
    if ckpt is not None:
        worlds.restore({k[len("envs_") :]: v for k, v in ckpt["arrays"].items() if k.startswith("envs_")})
    monitor = venv = VecMonitor(worlds)
    vecnorm = None if norm is None else VecNormalize(venv, **norm)
    venv = vecnorm or venv  # type: ignore[assignment]
    bar = None
    try:
        model = build_model(algo, config, venv, seed=train_seed(seed, 0), tensorboard_log=str(run.file("tb")))
        if ckpt is not None:
            state = _restore(model, vecnorm, monitor, algo, ckpt, run.file("checkpoint.json"))
        else:
            state = {"chunk": 0, "curve": [], "env_steps": 0}
        bar = progress_bar(progress, sum(plan), sum(plan[: state["chunk"]]), f"{algo} {env_id} seed {seed}", "step")
        mark = time.perf_counter()
        for k in range(state["chunk"], len(plan)):
            rows: list = []
            model.learn(plan[k], callback=_CurveCallback(rows, dt), reset_num_timesteps=False, tb_log_name=algo.upper())
            state.update(chunk=k + 1, env_steps=int(model.num_timesteps))
            state["curve"] += rows
            _checkpoint(run, model, vecnorm, algo, state, worlds, monitor)
            now = time.perf_counter()
            run.record_wall_time(state["env_steps"], now - mark)
            mark = now
            if bar is not None:
                bar.update(plan[k])
    finally:
        if bar is not None:
            bar.close()
        venv.close()
    return state


# --- the trained policy, for evaluation --------------------------------------------------------


class ObsNormalizer:
    """VecNormalize's observation normalization from its statistics (vecnormalize.json):
    ``clip((obs - mean) / sqrt(var + epsilon), -clip_obs, clip_obs)`` as float32."""

    def __init__(self, mean, var, clip_obs: float, epsilon: float, norm_obs: bool = True):
        self.mean, self.var = np.asarray(mean, np.float64), np.asarray(var, np.float64)
        self.clip_obs, self.epsilon, self.norm_obs = float(clip_obs), float(epsilon), bool(norm_obs)

    @classmethod
    def from_json(cls, path: Path, shape: tuple[int, ...]) -> ObsNormalizer:
        data = read_json(path)
        try:
            out = cls(data["obs_mean"], data["obs_var"], data["clip_obs"], data["epsilon"], data["norm_obs"])
        except (KeyError, TypeError, ValueError) as e:
            raise RunFolderError(f"{path}: needs obs_mean, obs_var, clip_obs, epsilon and norm_obs ({e})") from None
        if out.mean.shape != shape or out.var.shape != shape:
            raise RunFolderError(f"{path}: statistics of shape {out.mean.shape}, the env's observations are {shape}")
        return out

    def normalize_obs(self, obs: np.ndarray) -> np.ndarray:
        if not self.norm_obs:
            return obs
        return np.clip((obs - self.mean) / np.sqrt(self.var + self.epsilon), -self.clip_obs, self.clip_obs).astype(
            np.float32
        )


def load_policy(run_dir: Path, meta: dict, observation_space, action_space):
    """(policy, normalizer or None) of a finished RL run: the policy rebuilt from run.json's config
    (``cls(policy, SpacesVecEnv, **hyper)``) with the weights of policy.pt (read with
    ``torch.load(weights_only=True)``), the normalizer from vecnormalize.json. model.zip is
    never read (SB3's loader unpickles code)."""
    algo, config = meta["algo"], meta["config"]
    path = run_dir / "policy.pt"
    if not path.exists():
        hint = (
            " (model.zip alone is not read: stable-baselines3's loader runs pickled code)"
            if (run_dir / "model.zip").exists()
            else ""
        )
        raise RunFolderError(
            f"{path}: missing: the run has not finished a chunk yet, or was written by an older "
            f"pam-envs{hint}; train it (again) with `pam-envs train`"
        )
    weights = load_tensors(path)
    try:
        reserved = sorted(set(config) & set(_RESERVED))
        if reserved:
            raise ValueError(f"{', '.join(reserved)} cannot be set in a config")
        normalized = normalize_kwargs(config) is not None
        n_envs = _int_key(config, "n_envs", 1, 1)
        with torch.random.fork_rng(devices=[]):  # the rebuilt policy's initial weights are replaced
            model = build_model(
                algo,
                config | ({"buffer_size": 1} if algo in OFF_POLICY else {}),
                SpacesVecEnv(n_envs, observation_space, action_space),
            )
    except (TypeError, ValueError, AssertionError, KeyError) as e:
        raise RunFolderError(f"{run_dir / 'run.json'}: its config does not build a {algo} policy ({e})") from None
    try:
        model.policy.load_state_dict(weights, strict=True)
    except (RuntimeError, TypeError, ValueError, AttributeError) as e:
        text = str(e).strip().splitlines()
        raise RunFolderError(
            f"{path}: does not fit the policy of run.json's config ({text[0] if text else type(e).__name__})"
        ) from None
    normalizer = None
    if normalized:
        norm_path = run_dir / "vecnormalize.json"
        if not norm_path.exists():
            raise RunFolderError(f"{norm_path}: missing (the run normalizes its observations)")
        normalizer = ObsNormalizer.from_json(norm_path, observation_space.shape)
    return model.policy, normalizer
