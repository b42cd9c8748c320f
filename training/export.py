"""`export`: a finished run folder -> a folder holding the trained policy as data, with a model card.

An exported folder holds (nothing in it is code, and nothing in it is unpickled when read):

``run.json``          the run: env id, algorithm, seed, budget, env kwargs, config, command,
                      package versions, git revision (what `pam-envs eval` rebuilds the policy from)
``policy.pt``         RL: the policy's state dict, tensors read with ``torch.load(weights_only=True)``
``vecnormalize.json`` RL with `normalize`: the observation normalization (mean, var, clip, epsilon)
``policy.json``       GA / CMA-ES: the parametric policy (baseline, genes, observation scaling)
``config.yml``        the algorithm's config alone (rl-zoo3's file name), for reading
``env_spec.json``     ``env.spec.to_json()`` of the env the policy was trained and evaluated on
``eval.json``         the run's final evaluation (`pam-envs eval` with the model card's command
                      reproduces it exactly)
``export.json``       format, the sha256 of every file but README.md (checked before anything
                      is read), the evaluation command
``README.md``         the model card, with Hugging Face's stable-baselines3 metadata block

The export is written into a temporary folder next to `--out` and renamed into place: an
interrupted export leaves nothing behind. SB3's ``model.zip`` is not exported (its loader
unpickles code).
"""

from __future__ import annotations

import json
import math
import os
import shlex
import shutil
import tempfile
from pathlib import Path

import yaml

from .agents import RL_ALGOS, SEARCH_ALGOS
from .runs import (
    RunFolderError,
    atomic_write_json,
    atomic_write_text,
    check_new_folder,
    read_json,
    read_meta,
    refuse_pickles,
    sha256,
)

EXPORT_FORMAT = "pam-envs exported policy 1"
MANIFEST = "export.json"


def policy_files(run_dir: Path, meta: dict) -> list[str]:
    """The files of the run's trained policy (RunFolderError naming a missing one)."""
    from .rl import normalize_kwargs

    if meta["algo"] in SEARCH_ALGOS:
        names = ["policy.json"]
    elif meta["algo"] in RL_ALGOS:
        names = ["policy.pt"] + (["vecnormalize.json"] if normalize_kwargs(meta["config"]) is not None else [])
    else:
        raise RunFolderError(f"{run_dir / 'run.json'}: names the algorithm {meta['algo']!r}, which has no policy")
    for name in names:
        if not (run_dir / name).is_file():
            raise RunFolderError(f"{run_dir / name}: missing: the run has not finished")
    return names


def check_source(run_dir: str | Path) -> tuple[dict, dict, list[str]]:
    """(run.json, eval.json, policy files) of a finished run folder whose policy loads; RunFolderError
    (or ValueError) naming the folder or file otherwise. Writes nothing."""
    from .agents import load_agent
    from .evaluate import make_vec

    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        what = "is a file" if run_dir.exists() else "does not exist"
        raise ValueError(f"RUN_DIR {run_dir}: {what}, not a run folder")
    if not (run_dir / "run.json").exists():
        hint = " (a baseline's evaluation: it has no trained policy)" if (run_dir / "eval.json").exists() else ""
        raise RunFolderError(f"RUN_DIR {run_dir}: no run.json, not a run folder of `pam-envs train`{hint}")
    meta = read_meta(run_dir)
    refuse_pickles(run_dir)
    names = policy_files(run_dir, meta)
    if not (run_dir / "eval.json").is_file():
        raise RunFolderError(f"{run_dir / 'eval.json'}: missing: the run has not finished its evaluation")
    result = read_json(run_dir / "eval.json")
    if not isinstance(result, dict) or not {"mean_return", "episodes", "seed", "metrics"} <= set(result):
        raise RunFolderError(f"{run_dir / 'eval.json'}: not the evaluation of `pam-envs train`")
    probe = make_vec(meta["env_id"], 1, meta["env_kwargs"])
    try:
        load_agent(str(run_dir), meta["env_id"], probe)
    finally:
        probe.close()
    return meta, result, names


def eval_command(out: Path, meta: dict, result: dict) -> str:
    """The `pam-envs eval` command that reproduces `result` with the exported policy in `out`."""
    words = ["pam-envs", "eval", "--env", meta["env_id"], "--agent", str(out)]
    words += ["--episodes", str(result["episodes"]), "--seed", str(result["seed"])]
    kwargs = result.get("env_kwargs") or {}
    if kwargs:
        words += ["--env-kwargs"] + [f"{k}={_yaml_value(v)}" for k, v in kwargs.items()]
    return shlex.join(words)


def _yaml_value(value) -> str:
    """`value` as the plain YAML `--env-kwargs` parses back to it."""
    if isinstance(value, str) and yaml.safe_load(value) == value:
        return value
    return json.dumps(value)


def export(run_dir: str | Path, out: str | Path) -> Path:
    """Export the finished run `run_dir` into the new (or empty) folder `out`; returns `out`.
    Everything is checked before anything is written."""
    from .evaluate import make_env

    run_dir, out = Path(run_dir), Path(out)
    check_new_folder("--out", out)
    meta, result, names = check_source(run_dir)
    env = make_env(meta["env_id"], meta["env_kwargs"])
    spec = env.spec.to_json()  # type: ignore[union-attr]
    env.close()
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.", suffix=".tmp"))
    try:
        for name in ["run.json", "eval.json"] + names:
            shutil.copyfile(run_dir / name, tmp / name)
        atomic_write_text(tmp / "config.yml", yaml.safe_dump(meta["config"], sort_keys=False))
        atomic_write_text(tmp / "env_spec.json", spec + "\n")
        command = eval_command(out, meta, result)
        atomic_write_text(tmp / "README.md", model_card(meta, result, command, tmp))
        files = sorted(p.name for p in tmp.iterdir() if p.name != "README.md")  # the card may be edited
        atomic_write_json(
            tmp / MANIFEST,
            {
                "format": EXPORT_FORMAT,
                "env_id": meta["env_id"],
                "algo": meta["algo"],
                "seed": meta["seed"],
                "eval_command": command,
                "sha256": {name: sha256((tmp / name).read_bytes()) for name in files},
            },
        )
        os.chmod(tmp, 0o777 & ~_umask())
        if out.exists():
            out.rmdir()  # empty (checked above)
        os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def verify_export(path: Path) -> None:
    """RunFolderError unless every file `export.json` lists has its recorded sha256 (an altered or
    truncated export is refused before any of it is read)."""
    manifest = read_json(path / MANIFEST)
    if not isinstance(manifest, dict) or manifest.get("format") != EXPORT_FORMAT:
        raise RunFolderError(f"{path / MANIFEST}: not an export of this pam-envs (format {EXPORT_FORMAT!r})")
    digests = manifest.get("sha256")
    if not isinstance(digests, dict) or "run.json" not in digests:
        raise RunFolderError(f"{path / MANIFEST}: needs the sha256 of its files, run.json among them")
    for name, digest in digests.items():
        file = path / str(name)
        if Path(str(name)).name != name or not file.is_file():
            raise RunFolderError(f"{file}: listed in {MANIFEST} but missing")
        if sha256(file.read_bytes()) != digest:
            raise RunFolderError(f"{file}: its sha256 does not match {MANIFEST} (the file was changed)")


def _metric_value(x: float) -> float | None:
    """A metric for the model-index: 4 significant figures, None (null) where it does not apply."""
    return float(f"{x:.4g}") if math.isfinite(x) else None


def model_card(meta: dict, result: dict, command: str, folder: Path) -> str:
    """README.md of an export: Hugging Face's stable-baselines3 model-card metadata (library,
    tags, model-index with the env id and the evaluation's metrics), then what the folder holds
    and how to evaluate and load it."""
    from .leaderboard import fmt, fmt_ci

    env_id, algo = meta["env_id"], meta["algo"]
    rl = algo in RL_ALGOS
    metrics = [
        {
            "type": "mean_reward",
            "value": f"{result['mean_return']:.2f} +/- {result.get('std_return', 0.0):.2f}",
            "name": "mean_reward",
            "verified": False,
        }
    ]
    for name, value in sorted(result["metrics"].items()):
        metrics.append({"type": name, "value": _metric_value(value), "name": name, "verified": False})
    header = {
        "library_name": "stable-baselines3" if rl else "pam-envs",
        "tags": [env_id, "pam-envs", "reinforcement-learning"]
        + (["deep-reinforcement-learning", "stable-baselines3"] if rl else ["evolution-strategies"]),
        "model-index": [
            {
                "name": algo.upper(),
                "results": [
                    {
                        "task": {"type": "reinforcement-learning", "name": "reinforcement-learning"},
                        "dataset": {"name": env_id, "type": env_id},
                        "metrics": metrics,
                    }
                ],
            }
        ],
    }
    files = sorted(p for p in folder.iterdir() if p.name != "README.md")
    kind = (
        "an SB3 policy, its state dict (tensors only) rebuilt from the config in `run.json`"
        if rl
        else "the parameters of the paper's controller found by the search (`policy.json`)"
    )
    budget = f"{meta['budget']} {'env steps' if rl else 'generations'}"
    table = "\n".join(f"| `{k}` | {fmt(v)} |" for k, v in sorted(result["metrics"].items()))
    sizes = "\n".join(f"| `{p.name}` | {p.stat().st_size:,} |" for p in files)
    return f"""---
{yaml.safe_dump(header, sort_keys=False).strip()}
---

# {algo.upper()} on {env_id}

A policy trained with pam-envs (`pam-envs train`, seed {meta["seed"]}, budget {budget}): {kind}.
Every file is data (JSON, YAML, and tensors read with `torch.load(weights_only=True)`); nothing is
unpickled. SB3's `model.zip` is not included: its loader runs pickled code.

## Evaluation

Return {fmt_ci(result["mean_return"], result.get("ci95_return", 0.0))} (mean ± 95 % t interval
over {result["episodes"]} episodes of evaluation seeds, which training never draws). This command
reproduces `eval.json` exactly:

```bash
{command}
```

| metric | value |
|---|---|
{table}

## Use

```python
from pam_envs.training.agents import load_agent
from pam_envs.training.evaluate import eval_seeds, make_vec, run_episodes

venv = make_vec("{env_id}", 2, {meta["env_kwargs"]!r})
agent = load_agent("PATH/TO/THIS/FOLDER", "{env_id}", venv)  # SB3's predict()
episodes = run_episodes(venv, agent, eval_seeds(0, 2))
```

## Training

Command: `{meta.get("command", "")}` (git revision {meta.get("git_revision", "unknown")}). The
config is in `config.yml` and `run.json`, the env in `env_spec.json`, the package versions in
`run.json`.

## Files

| file | bytes |
|---|---|
{sizes}
"""
