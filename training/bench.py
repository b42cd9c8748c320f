"""`bench`: every env x every agent x seeds -> ``<out>/<env>/<agent>/seed<k>/eval.json`` and the
leaderboard. Jobs (one evaluation or one training run each) run on a backend (`backends`: local
processes, or Ray tasks); the results do not depend on it. Each result is written once:
re-running an interrupted bench skips finished jobs and resumes unfinished training runs from
their checkpoints. A training job also writes ``timing.json`` (its wall time, kept out of
eval.json, which is the same on every backend).

Robustness track (a preset's `robustness_seeds`): each agent but `random` is evaluated under every
variant of its env (`variants`) on its own evaluation seeds, one job per (agent, seed, variant),
into ``<out>/<env>/robustness/<agent>/seed<k>/<variant>.json``; the trained agents' jobs run once
their training jobs have finished."""

from __future__ import annotations

import json
import time
from pathlib import Path

from .agents import baseline_names
from .backends import run_jobs
from .evaluate import available_env_ids, check_env, check_workers, evaluate
from .leaderboard import ROBUSTNESS, slug, write_leaderboard
from .presets import Preset, Trained
from .runs import atomic_write_json, package_versions, progress_bar, read_json
from .train import load_config, train, validate
from .variants import env_variants, variant_kwargs


def _eval_job(env_id: str, agent: str, seed: int, episodes: int, env_kwargs: dict, trajectory: bool, path: Path) -> str:
    result = evaluate(env_id, agent, episodes, seed, env_kwargs=env_kwargs, workers=1, trajectory=trajectory)
    extra = {"algo": None, "budget": 0, "train_env_steps": 0, "train_sim_time": 0.0, "versions": package_versions()}
    atomic_write_json(path, result | extra)
    return f"{env_id} {agent} seed {seed}: {result['mean_return']:.4g}"


def _train_job(
    env_id: str,
    row: Trained,
    seed: int,
    config: dict,
    episodes: int,
    env_kwargs: dict,
    trajectory: bool,
    run_dir: Path,
) -> str:
    """Train `row` (with its `train_kwargs` on top of `env_kwargs`), evaluate it under
    `env_kwargs`; eval.json gets the row's label."""
    algo, budget, train_kwargs = row.algo, row.budget_for(env_id), env_kwargs | row.train_kwargs
    command = f"pam-envs train --env {env_id} --algo {algo} --seed {seed} --budget {budget} --out {run_dir}"
    resumed = (Path(run_dir) / "checkpoint.json").exists()  # the wall time is then the last part only
    start = time.perf_counter()
    result = train(
        env_id,
        algo,
        seed,
        budget,
        run_dir,
        config=config,
        env_kwargs=train_kwargs,
        eval_env_kwargs=env_kwargs,
        eval_episodes=episodes,
        workers=1,
        progress=False,
        trajectory=trajectory,
        command=command,
    )
    atomic_write_json(Path(run_dir) / "eval.json", result | {"label": row.label})
    wall = time.perf_counter() - start
    atomic_write_json(Path(run_dir) / "timing.json", {"wall_time_s": wall, "resumed": resumed})
    return f"{env_id} {row.label} seed {seed}: {result['mean_return']:.4g} ({wall:.0f} s)"


def _finished(path: Path, env_kwargs: dict) -> bool:
    """Whether the job of `path` (an eval.json) is done; ValueError if it was done with other env
    kwargs (an older preset's protocol: its results would be mixed with this one's)."""
    if not path.exists():
        return False
    done = read_json(path).get("env_kwargs") or {}
    if json.loads(json.dumps(env_kwargs)) != done:
        raise ValueError(
            f"--out: {path} was evaluated with env kwargs {done}, the preset gives {env_kwargs}; "
            "use another --out (or delete that result)"
        )
    return True


def variant_file(variant: str) -> str:
    """The file name of a variant's result (``supply_-20%`` -> ``supply_-20pct.json``)."""
    return f"{variant.replace('%', 'pct')}.json"


def robustness_path(out: Path, env_id: str, label: str, seed: int, variant: str) -> Path:
    return out / slug(env_id) / ROBUSTNESS / slug(label) / f"seed{seed}" / variant_file(variant)


def _robustness_job(
    env_id: str, agent: str, label: str, seed: int, episodes: int, variant: str, env_kwargs: dict, path: Path
) -> str:
    result = evaluate(env_id, agent, episodes, seed, env_kwargs=env_kwargs, workers=1)
    atomic_write_json(path, result | {"label": label, "variant": variant, "versions": package_versions()})
    return f"{env_id} {label} seed {seed} {variant}: {result['mean_return']:.4g}"


def robustness_jobs(
    preset: Preset, out: Path, env_ids: list[str], algos: list[str] | None = None, trained: bool = False
) -> list[tuple]:
    """The unfinished robustness jobs of `preset`: its baselines' (or, with `trained`, its trained
    agents' of `algos`: they need those runs finished) under every variant but `nominal` (that is
    the agent's own evaluation), for each of `preset.robustness_seeds`."""
    todo = []
    for env_id in env_ids:
        base = preset.kwargs(env_id)
        if trained:
            agents = [row.label for row in preset.train if algos is None or row.label in algos]
        else:
            agents = [f"baseline:{name}" for name in baseline_names(env_id)]
        for label in agents:
            for seed in preset.robustness_seeds:
                spec = str(out / slug(env_id) / label / f"seed{seed}") if trained else label
                for variant in env_variants(env_id):
                    if variant == "nominal":
                        continue
                    kwargs = variant_kwargs(env_id, variant, base)
                    path = robustness_path(out, env_id, label, seed, variant)
                    if not _finished(path, kwargs):
                        todo.append(
                            (_robustness_job, (env_id, spec, label, seed, preset.eval_episodes, variant, kwargs, path))
                        )
    return todo


def jobs(preset: Preset, out: Path, env_ids: list[str], algos: list[str] | None = None) -> list[tuple]:
    """The unfinished jobs of `preset` (only the trained rows labelled `algos`, if given) that need no
    other job: (function, args) pairs, training first (the long ones), then evaluations and the
    baselines' robustness jobs (the trained agents' ones: `robustness_jobs(..., trained=True)`)."""
    todo, evals = [], []
    for env_id in env_ids:
        env_dir, env_kwargs = out / slug(env_id), preset.kwargs(env_id)
        for agent in [f"baseline:{name}" for name in baseline_names(env_id)] + ["random"]:
            for seed in preset.seeds:
                path = env_dir / slug(agent) / f"seed{seed}" / "eval.json"
                if not _finished(path, env_kwargs):
                    evals.append(
                        (
                            _eval_job,
                            (
                                env_id,
                                agent,
                                seed,
                                preset.eval_episodes,
                                env_kwargs,
                                seed == preset.seeds[0],
                                path,
                            ),
                        )
                    )
        for row in preset.train:
            if algos is not None and row.label not in algos:
                continue
            config = load_config(row.algo, env_id) | preset.overrides.get(row.algo, {})
            for seed in preset.seeds:
                run_dir = env_dir / row.label / f"seed{seed}"
                if not _finished(run_dir / "eval.json", env_kwargs):
                    args = (
                        env_id,
                        row,
                        seed,
                        config,
                        preset.eval_episodes,
                        env_kwargs,
                        seed == preset.seeds[0],
                        run_dir,
                    )
                    todo.append((_train_job, args))
    return todo + evals + robustness_jobs(preset, out, env_ids, algos)


def bench(
    preset: Preset,
    out: str | Path,
    env_ids: list[str] | None = None,
    workers: int | None = None,
    progress: bool = True,
    algos: list[str] | None = None,
    title: str | None = None,
    backend: str = "local",
    address: str | None = None,
    md: str | Path | None = None,
) -> str:
    """Run `preset` (its trained agents restricted to `algos` if given) into `out` on `backend`
    (`workers` local processes or local Ray CPUs; `address`: a Ray cluster) and write the
    leaderboard of everything stored there (also to `md`, with its plots next to it); returns
    its Markdown."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: is a file, not a results folder")
    env_ids = available_env_ids() if env_ids is None else env_ids
    todo = jobs(preset, out, env_ids, algos)
    later = robustness_jobs(preset, out, env_ids, algos, trained=True)
    workers = check_workers(workers)
    for fn, args in todo:  # every run folder is checked before any job writes (another run, pickles)
        if fn is _train_job:
            env_id, row, seed, config, episodes, env_kwargs, _, run_dir = args
            budget = row.budget_for(env_id)
            validate(env_id, row.algo, seed, budget, run_dir, config, env_kwargs | row.train_kwargs, episodes, 1)
            check_env(env_id, env_kwargs)  # its evaluations' env
    bar = progress_bar(progress, len(todo) + len(later), 0, f"bench {preset.name} ({backend})", "job")

    def finished(message: str) -> None:
        if bar is not None:
            bar.update(1)
            bar.write(message)

    try:
        run_jobs(todo, backend, workers, address, finished)
        if later:  # the trained agents' robustness: their run folders are finished now
            run_jobs(later, backend, workers, address, finished)
    finally:
        if bar is not None:
            bar.close()
    title = title or f"pam-envs leaderboard (`pam-envs bench --preset {preset.name}`)"
    return write_leaderboard(out, env_ids, title=title, md=md)
