"""The generational loop shared by GA and CMA-ES: batched trials, checkpoints, learning curve.

A generation's population and its episodes run as the worlds of one batched vector env (member j
on worlds [j E, (j + 1) E)). Generation g evaluates every candidate on the same
`episodes_per_trial` training seeds
(``train_seed(seed, 1 + g * episodes_per_trial + e)``: common random numbers within a generation);
fitness is the mean episode return. After each generation the run folder gets, atomically,
``policy.json`` (the best candidate of the latest generation), ``curve.csv`` (generation, best and
mean fitness, env steps, simulated time) and, last, ``checkpoint.json``: JSON data only, the
target (what is optimized), the curve, the env steps, the best candidate and the optimizer's
`state_dict()` (GA: population and generator state; CMA-ES: the ask/tell history, replayed from
the seed on resume, see `pam_envs.training.cmaes`). A killed run restarts from its last complete
generation with the same result; nothing read back is unpickled.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from .evaluate import control_dt, default_workers, make_vec, run_episodes, train_seed
from .parametric import PopulationPolicy, Target, parse_target
from .runs import RunDir, RunFolderError, atomic_write_json, progress_bar, read_json, refuse_pickles

CHECKPOINT_FORMAT = "pam-envs search checkpoint 1"
CONFIG_KEYS = {
    "ga": ("policy", "population", "crossover_rate", "mutation_rate", "episodes_per_trial"),
    "cmaes": ("policy", "population", "sigma0", "episodes_per_trial"),
}


def evaluate_population(venv, target: Target, genes: list[np.ndarray], seeds: list[int]) -> tuple[np.ndarray, int]:
    """Mean return of each candidate over `seeds` (every candidate on the same seeds), all as one
    batch of len(genes) x len(seeds) worlds; and the env steps it took."""
    policy = PopulationPolicy([target.policy(venv, x) for x in genes], len(seeds))
    episodes = run_episodes(venv, policy, [s for _ in genes for s in seeds])
    returns = np.array([e["return"] for e in episodes]).reshape(len(genes), len(seeds))
    return returns.mean(axis=1), int(sum(e["length"] for e in episodes))


def make_optimizer(algo: str, genome, seed: int, config: dict):
    """GA or CMA-ES on `genome`, seeded from the run's seed, settings from `config`."""
    from . import cmaes, ga

    rng_seed = train_seed(seed, 0)
    if algo == "ga":
        return ga.GeneticAlgorithm(
            genome,
            np.random.default_rng(rng_seed),
            population=config.get("population", ga.POPULATION),
            crossover_rate=config.get("crossover_rate", ga.CROSSOVER_RATE),
            mutation_rate=config.get("mutation_rate", ga.MUTATION_RATE),
        )
    if algo == "cmaes":
        return cmaes.CMAES(
            genome, seed=rng_seed, population=config.get("population"), sigma0=config.get("sigma0", cmaes.SIGMA0)
        )
    raise ValueError(f"algo must be 'ga' or 'cmaes', got {algo!r}")


def check_config(algo: str, config: dict, env_id: str, env) -> None:
    """ValueError naming the key unless `config` is a valid GA / CMA-ES config on `env`."""
    from .parametric import LINEAR, Target

    if algo not in CONFIG_KEYS:
        raise ValueError(f"algo must be 'ga' or 'cmaes', got {algo!r}")
    unknown = sorted(set(config) - set(CONFIG_KEYS[algo]))
    if unknown:
        raise ValueError(
            f"--config: {algo} has no setting {', '.join(map(repr, unknown))}; "
            f"its settings: {', '.join(CONFIG_KEYS[algo])}"
        )
    n_ep = config.get("episodes_per_trial", 1)
    if isinstance(n_ep, bool) or not isinstance(n_ep, int) or n_ep < 1:
        raise ValueError(f"--config: episodes_per_trial must be an integer >= 1, got {n_ep!r}")
    population = config.get("population")
    if population is not None or algo == "ga":
        if isinstance(population, bool) or not isinstance(population, int) or population < 2:
            raise ValueError(f"--config: population must be an integer >= 2, got {population!r}")
    for key, low, high in (("crossover_rate", 0.0, 1.0), ("mutation_rate", 0.0, 1.0), ("sigma0", 0.0, 1.0)):
        value = config.get(key)
        if key in config and (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not (low < value <= high if key == "sigma0" else low <= value <= high)
        ):
            raise ValueError(
                f"--config: {key} must be a number in {'(' if key == 'sigma0' else '['}{low:g}, "
                f"{high:g}], got {value!r}"
            )
    spec = config.get("policy")
    if spec not in (None, "auto", LINEAR):
        if not isinstance(spec, str) or not spec.startswith("baseline:"):
            raise ValueError(f"--config: policy must be 'auto', 'linear' or 'baseline:NAME', got {spec!r}")
        try:
            Target(env_id, spec.split(":", 1)[1]).check(env)
        except ValueError as e:
            raise ValueError(f"--config: policy {spec}: {e}") from None


def _load_checkpoint(run: RunDir, algo: str, env_id: str, probe, config: dict, seed: int) -> dict | None:
    """The state saved by `run_search` (checkpoint.json), rebuilt: the target, the optimizer (its
    `load_state_dict`), curve, env steps, best. RunFolderError naming the file if it does not fit."""
    from .parametric import Target

    path = run.file("checkpoint.json")
    if not path.exists():
        return None
    data = read_json(path)
    try:
        if data.get("format") != CHECKPOINT_FORMAT or data.get("algo") != algo:
            raise ValueError(f"not a {algo} checkpoint of this pam-envs (format {CHECKPOINT_FORMAT!r})")
        t = data["target"]
        target = Target(
            str(t["env_id"]), str(t["baseline"]), tuple(map(float, t["obs_mean"])), tuple(map(float, t["obs_scale"]))
        )
        if target.env_id != env_id:
            raise ValueError(f"a checkpoint of {target.env_id}, not {env_id}")
        target.check(probe)
        optimizer = make_optimizer(algo, target.genome(probe), seed, config)
        optimizer.load_state_dict(data["optimizer"])
        best = data["best"]
        return {
            "target": target,
            "optimizer": optimizer,
            "curve": list(data["curve"]),
            "env_steps": int(data["env_steps"]),
            "best": (np.asarray(best["genes"], dtype=float), float(best["fitness"])),
        }
    except (KeyError, TypeError, ValueError, AttributeError) as e:
        raise RunFolderError(f"{path}: does not fit this run ({type(e).__name__}: {e})") from None


def _save_checkpoint(run: RunDir, algo: str, state: dict) -> None:
    best_x, best_f = state["best"]
    atomic_write_json(
        run.file("checkpoint.json"),
        {
            "format": CHECKPOINT_FORMAT,
            "algo": algo,
            "target": dataclasses.asdict(state["target"]),
            "optimizer": state["optimizer"].state_dict(),
            "curve": state["curve"],
            "env_steps": state["env_steps"],
            "best": {"genes": best_x, "fitness": best_f},
        },
    )


def run_search(
    run: RunDir,
    env_id: str,
    algo: str,
    seed: int,
    generations: int,
    config: dict,
    env_kwargs: dict | None = None,
    workers: int | None = None,
    progress: bool = True,
) -> dict:
    """Optimize the parametric policy of `config["policy"]` for `generations`; resumes from
    ``checkpoint.json`` if the folder has one. Returns the final checkpoint state: ``target``
    (`Target`), ``optimizer``, ``curve`` (rows of curve.csv), ``env_steps`` and ``best``
    (genes, fitness) of the latest generation's best candidate (what policy.json holds)."""
    if generations < 1:
        raise ValueError(f"--budget (generations) must be >= 1, got {generations}")
    refuse_pickles(run.path)
    env_kwargs = env_kwargs or {}
    n_ep = int(config.get("episodes_per_trial", 1))
    if n_ep < 1:
        raise ValueError(f"episodes_per_trial must be >= 1, got {n_ep}")
    workers = default_workers() if workers is None else workers
    probe = make_vec(env_id, 1, env_kwargs)
    dt = control_dt(probe)
    venv = None
    bar = None
    try:
        state = _load_checkpoint(run, algo, env_id, probe, config, seed)
        if state is None:
            target = parse_target(env_id, config.get("policy"), probe, train_seed(seed, 0), env_kwargs)
            state = {
                "target": target,
                "optimizer": make_optimizer(algo, target.genome(probe), seed, config),
                "curve": [],
                "env_steps": 0,
            }
        target, opt = state["target"], state["optimizer"]
        bar = progress_bar(progress, generations, opt.generation, f"{algo} {env_id} seed {seed}", "gen")
        mark = time.perf_counter()
        while opt.generation < generations:
            g = opt.generation
            seeds = [train_seed(seed, 1 + g * n_ep + e) for e in range(n_ep)]
            genes = opt.ask()
            if venv is None or venv.num_envs != len(genes) * n_ep:
                venv = make_vec(env_id, len(genes) * n_ep, env_kwargs, nthread=workers)
            fitness, steps = evaluate_population(venv, target, genes, seeds)
            best_x, best_f = opt.tell(fitness)
            state["env_steps"] += steps
            state["best"] = (best_x, best_f)
            state["curve"].append(
                {
                    "generation": g + 1,
                    "best_fitness": best_f,
                    "mean_fitness": float(fitness.mean()),
                    "env_steps": state["env_steps"],
                    "sim_time": state["env_steps"] * dt,
                }
            )
            atomic_write_json(
                run.file("policy.json"), target.describe(best_x, probe) | {"fitness": best_f, "generation": g + 1}
            )
            run.write_curve(state["curve"])
            _save_checkpoint(run, algo, state)
            now = time.perf_counter()
            run.record_wall_time(state["env_steps"], now - mark)
            mark = now
            if bar is not None:
                bar.update(1)
                bar.set_postfix(best=f"{best_f:.3g}")
    finally:
        if bar is not None:
            bar.close()
        if venv is not None:
            venv.close()
        probe.close()
    return state
