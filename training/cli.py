"""The `pam-envs` console script: list, variants, train, tune, eval, bench, export. `pam-envs COMMAND --help` for each.

Errors: every expected failure (a bad argument, a bad file, a run folder that cannot be used)
prints one line ``pam-envs: error: <the argument or file>: <what>`` on stderr and exits with 2;
everything is checked before anything is written. Ctrl-C stops, says how to resume (training
keeps its last checkpoint) and exits with 130.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
from pathlib import Path

import yaml

from .agents import ALGOS

EXIT_USAGE, EXIT_INTERRUPTED = 2, 130


class _Parser(argparse.ArgumentParser):
    """argparse with the one-line error of every other failure (no usage block)."""

    def error(self, message: str):
        _fail(f"{message} (see `{self.prog} --help`)")


def _one_line(text: str) -> str:
    """`text` on one line of printable characters (a message may quote a file's contents)."""
    return "".join(c if c.isprintable() else "?" for c in " ".join(str(text).split()))


def _fail(message: str):
    sys.stderr.write(f"pam-envs: error: {_one_line(message)}\n")
    raise SystemExit(EXIT_USAGE)


def _env_kwargs(items: list[str]) -> dict:
    """``KEY=VALUE`` pairs; values parsed with `yaml.safe_load` (``3`` -> int, ``true`` -> bool,
    ``step`` -> str; YAML tags such as ``!!python/...`` are refused)."""
    out = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"--env-kwargs {item}: takes KEY=VALUE pairs")
        if not key.isidentifier():
            raise ValueError(f"--env-kwargs {item}: {key!r} is not a keyword name")
        try:
            out[key] = yaml.safe_load(value)
        except yaml.YAMLError as e:
            problem = getattr(e, "problem", None) or str(e)
            raise ValueError(f"--env-kwargs {item}: not a plain YAML value ({problem})") from None
    return out


def cmd_list(args) -> None:
    from .agents import baseline_names
    from .evaluate import available_env_ids, make_env
    from .parametric import LINEAR, optimizable_baseline
    from .presets import PRESETS

    print("envs: baselines; what GA / CMA-ES optimize with `policy: auto`")
    for env_id in available_env_ids():
        env = make_env(env_id)
        target = optimizable_baseline(env_id, env) or LINEAR
        env.close()
        print(f"  {env_id}: {', '.join(baseline_names(env_id)) or '(none yet)'}; optimizes {target}")
    print(f"algorithms: {', '.join(ALGOS)}")
    print("agents: random, baseline:NAME, or a run folder of `pam-envs train`")
    print(f"bench presets: {', '.join(PRESETS)}")


def cmd_variants(args) -> None:
    from .leaderboard import markdown_table
    from .variants import variant_table

    print("robustness variants (pam_envs.training.variants): env kwargs per env, a dash: does not apply")
    print(markdown_table(*variant_table()))


def cmd_train(args) -> None:
    from .train import load_config, train

    env_kwargs = _env_kwargs(args.env_kwargs)
    config = load_config(args.algo, args.env, args.config)
    result = train(
        args.env,
        args.algo,
        args.seed,
        args.budget,
        args.out,
        config=config,
        env_kwargs=env_kwargs,
        eval_episodes=args.eval_episodes,
        workers=args.workers,
        progress=not args.quiet,
        command="pam-envs " + shlex.join(args.argv),
    )
    print(
        f"{args.env} {args.algo} seed {args.seed}: evaluation return {result['mean_return']:.4g} "
        f"± {result['ci95_return']:.3g} over {result['episodes']} episodes -> {Path(args.out) / 'eval.json'}"
    )


def cmd_tune(args) -> None:
    from .train import load_config
    from .tune import tune

    config = load_config(args.algo, args.env, args.config)
    state = tune(
        args.env,
        args.algo,
        args.trials,
        args.budget,
        args.out,
        seed=args.seed,
        episodes=args.episodes,
        env_kwargs=_env_kwargs(args.env_kwargs),
        config=config,
        progress=not args.quiet,
    )
    best = state["best"]
    print(
        f"{args.env} {args.algo}: best of {len(state['trials'])} trials is trial {best['number']}, mean return "
        f"{best['score']:.4g} on the tuning seeds -> {Path(args.out) / 'best.yml'} (use with `train --config`)"
    )


def _check_video(path: str) -> None:
    import importlib.util

    from .runs import check_output_file

    check_output_file("--video", path)
    suffix = Path(path).suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"--video {path}: must end in .gif or .mp4")
    if suffix == ".mp4" and importlib.util.find_spec("imageio_ffmpeg") is None:
        raise ValueError(f"--video {path}: .mp4 needs the imageio-ffmpeg package (or write a .gif)")


def _agent_env(agent: str) -> str:
    """The env id of a run or exported folder `agent` (what `eval` uses when --env is omitted)."""
    from .runs import read_meta

    path = Path(agent)
    if agent == "random" or agent.startswith("baseline:") or not path.exists():
        raise ValueError(f"--env: required with --agent {agent} (only a run or exported folder names its env)")
    return str(read_meta(path if path.is_dir() else path.parent)["env_id"])


def cmd_eval(args) -> None:
    from .agents import load_agent
    from .evaluate import check_workers, eval_seeds, evaluate, make_vec, record_video
    from .runs import atomic_write_json, check_output_file

    env_kwargs = _env_kwargs(args.env_kwargs)
    if args.env is None:
        args.env = _agent_env(args.agent)
    eval_seeds(args.seed, args.episodes)
    check_workers(args.workers)
    if args.json:
        check_output_file("--json", args.json)
    if args.video:
        _check_video(args.video)
    probe = make_vec(args.env, 1, env_kwargs)  # the env, its kwargs and the agent, once, before any episode
    try:
        load_agent(args.agent, args.env, probe)
    finally:
        probe.close()
    result = evaluate(
        args.env, args.agent, episodes=args.episodes, seed=args.seed, env_kwargs=env_kwargs, workers=args.workers
    )
    if args.json:
        atomic_write_json(args.json, result)
    if args.video:
        record_video(args.env, args.agent, args.seed, args.video, env_kwargs)
    summary = {k: result[k] for k in ("mean_return", "std_return", "ci95_return", "episodes", "metrics")}
    print(json.dumps(summary, indent=2))


def cmd_export(args) -> None:
    from .export import export

    out = export(args.run_dir, args.out)
    print(f"exported {args.run_dir} -> {out} (model card: {out / 'README.md'})")


def cmd_bench(args) -> None:
    from .backends import check_backend
    from .bench import bench
    from .evaluate import available_env_ids, check_env, check_workers
    from .presets import get_preset
    from .runs import check_output_file

    check_backend(args.backend, args.address)
    preset = get_preset(args.preset)
    env_ids = args.env or available_env_ids()
    known = available_env_ids()
    for env_id in env_ids:
        if env_id not in known:
            raise ValueError(f"--env: {env_id!r} is not an available env; available: {known}")
    out = Path(args.out or f"runs/bench-{preset.name}")
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: is a file, not a results folder")
    for label in args.train or []:
        preset.row(label)
    workers = check_workers(args.workers)
    if args.md:
        check_output_file("--md", args.md)
    for env_id in env_ids:
        check_env(env_id, preset.kwargs(env_id))
    title = f"pam-envs leaderboard (`pam-envs {' '.join(args.argv)}`)"
    text = bench(
        preset,
        out,
        env_ids,
        workers=workers,
        progress=not args.quiet,
        algos=args.train,
        title=title,
        backend=args.backend,
        address=args.address,
        md=args.md,
    )
    print(text)
    print(f"\nresults, leaderboard.md, leaderboard.html and their plots in {out}", file=sys.stderr)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="pam-envs",
        description="Train, evaluate and benchmark agents on the pam-envs Gymnasium environments (PAM-driven robots).",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("list", help="envs, their baselines, algorithms")
    p.set_defaults(func=cmd_list)

    p = sub.add_parser("variants", help="the robustness track's variants: env kwargs per env")
    p.set_defaults(func=cmd_variants)

    def common(p, seed_help, env_required=True, workers=True):
        p.add_argument(
            "--env",
            required=env_required,
            default=None,
            help="env id, e.g. PAM/KneeExo-v1 (see `pam-envs list`)"
            + ("" if env_required else "; default: the env of a run or exported --agent folder"),
        )
        p.add_argument("--seed", type=int, default=0, help=seed_help)
        p.add_argument(
            "--env-kwargs",
            nargs="*",
            default=[],
            metavar="KEY=VALUE",
            help="keyword arguments to gym.make, values as plain YAML (e.g. task=step)",
        )
        if workers:
            p.add_argument("--workers", type=int, default=None, help="local processes (default: 2 or the core count)")

    p = sub.add_parser("train", help="train an agent into a run folder (resumes if the folder has a checkpoint)")
    common(p, "training seed (evaluation then uses the disjoint evaluation seeds of this seed)")
    p.add_argument("--algo", required=True, choices=ALGOS)
    p.add_argument("--budget", type=int, required=True, help="env steps (ppo, sac, td3) or generations (ga, cmaes)")
    p.add_argument("--config", default=None, help="YAML overriding configs/<algo>.yml (flat, or keyed by env id)")
    p.add_argument(
        "--out",
        required=True,
        help="run folder (created; an existing one of the same run resumes; "
        "a non-empty folder that is not a run is refused)",
    )
    p.add_argument("--eval-episodes", type=int, default=5, help="episodes of the final evaluation")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("tune", help="choose an RL algorithm's hyperparameters with Optuna, on training seeds only")
    common(p, "the trials' training seed", workers=False)
    p.add_argument("--algo", required=True, choices=("ppo", "sac", "td3"))
    p.add_argument("--trials", type=int, required=True, help="Optuna trials (TPE), each a training run")
    p.add_argument("--budget", type=int, required=True, help="env steps per trial")
    p.add_argument("--episodes", type=int, default=8, help="tuning episodes scoring each trial (training-side seeds)")
    p.add_argument("--config", default=None, help="YAML overriding configs/<algo>.yml, the settings trials start from")
    p.add_argument("--out", required=True, help="tuning folder: trial-K/ run folders, tuning.json, best.yml (resumes)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=cmd_tune)

    p = sub.add_parser("eval", help="evaluate an agent on fixed evaluation seeds")
    common(p, "evaluation seed: episodes use seeds 2**31 + 10000 * SEED + i", env_required=False)
    p.add_argument(
        "--agent",
        required=True,
        help="random | baseline:NAME | a run folder of `pam-envs train` or a folder of `pam-envs export` "
        "(only data is read from it: JSON and weights, never code)",
    )
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--json", default=None, help="write the full results (per-episode metrics) to this file")
    p.add_argument("--video", default=None, help="record the first episode to this file (.gif or .mp4)")
    p.set_defaults(func=cmd_eval)

    p = sub.add_parser("bench", help="every env x every agent x seeds, then the leaderboard")
    p.add_argument(
        "--preset",
        default="quick",
        help="quick (minutes) | medium (hours on 2 cores) | full (the converged reference: days on 2 cores, "
        "hours on a Ray cluster)",
    )
    p.add_argument("--env", nargs="*", default=None, help="only these env ids (default: every available env)")
    p.add_argument("--out", default=None, help="results folder (default runs/bench-PRESET); re-runs skip finished work")
    p.add_argument(
        "--train",
        nargs="*",
        default=None,
        metavar="ROW",
        help="train only these of the preset's trained rows (e.g. ppo ga_10x; default: all); the others can be "
        "added later",
    )
    p.add_argument("--md", default=None, help="also write the leaderboard Markdown here (its plots next to it)")
    p.add_argument(
        "--workers", type=int, default=None, help="local processes, or local Ray CPUs (default: 2 or the core count)"
    )
    p.add_argument(
        "--backend",
        default="local",
        choices=("local", "ray"),
        help="local: a pool of --workers processes; ray: one Ray task per job (the ray extra)",
    )
    p.add_argument(
        "--address",
        default=None,
        help="with --backend ray: an existing Ray cluster (e.g. ray://head:10001 or auto; "
        "--out on a file system every node shares); default: start a local Ray",
    )
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=cmd_bench)

    p = sub.add_parser(
        "export", help="write a finished run's policy as data (weights, normalization, env spec, model card)"
    )
    p.add_argument("run_dir", metavar="RUN_DIR", help="a finished run folder of `pam-envs train` or `bench`")
    p.add_argument("--out", required=True, help="the export folder (new or empty); `pam-envs eval --agent` reads it")
    p.set_defaults(func=cmd_export)
    return parser


def _interrupted(args) -> str:
    """What Ctrl-C leaves behind, and the command that continues it."""
    command = "pam-envs " + shlex.join(args.argv)
    if args.command == "tune" and Path(args.out).exists():
        return f"interrupted; finished trials are kept and the tuning continues with the same command: {command}"
    if args.command == "train" and (Path(args.out) / "run.json").exists():
        return (
            f"interrupted; the run in {args.out} keeps its last checkpoint and resumes from it with "
            f"the same command: {command}"
        )
    if args.command == "bench":
        return f"interrupted; finished results are kept and the bench continues with the same command: {command}"
    return "interrupted"


# the `training` extra's modules (a plain install evaluates and benchmarks the baselines without them)
TRAINING_EXTRA = ("stable_baselines3", "torch", "cma", "matplotlib", "tqdm", "tensorboard", "optuna")


def main(argv: list[str] | None = None) -> int:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if "DISPLAY" not in os.environ:  # headless: render --video offscreen (read when mujoco is imported)
        os.environ.setdefault("MUJOCO_GL", "egl")
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    try:
        args.func(args)
    except KeyboardInterrupt:
        sys.stderr.write(f"\npam-envs: {_interrupted(args)}\n")
        return EXIT_INTERRUPTED
    except ModuleNotFoundError as e:
        if e.name not in TRAINING_EXTRA:
            raise
        _fail(f"{e.name} is not installed: training agents need the training extra, pip install 'pam-envs[training]'")
    except ValueError as e:  # every check of pam-envs (RunFolderError included)
        _fail(e.args[0] if e.args else str(e))
    except OSError as e:  # a path given on the command line: missing, a folder, not writable, disk full
        _fail(f"{e.filename}: {e.strerror}" if e.filename and e.strerror else str(e))
    return 0


if __name__ == "__main__":
    sys.exit(main())
