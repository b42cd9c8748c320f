"""PPO to 2M env steps (or another budget) on every env with the shipped settings
(`training/configs/ppo.yml`): where each learning curve flattens, the evidence for the `full`
preset's PPO budget, and the trained policy's paper metric beside the papers' controllers on the
same evaluation episodes (docs/results/learning_curves.md, its figure docs/results/ppo_plateau.png).

Each env is trained as `pam-envs train --algo ppo` would (the leaderboard's env kwargs:
WristOrthosis in `action_mode=pressure`), resumable, once per seed; the baselines are evaluated on
each run's evaluation seeds and episodes, and both are aggregated over seeds as the leaderboard
does (the mean of each seed's mean, a 95 % t interval over seeds).

    nice -n 5 python -m experiments.ppo_plateau --out runs/plateau [--budget 2000000] [--seeds 0 1 2] \\
        [--env ID ...] [--plot docs/results/ppo_plateau.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import pam_envs  # noqa: F401  (registers the ids)
from pam_envs.training.agents import baseline_names
from pam_envs.training.evaluate import available_env_ids, evaluate, mean_ci95
from pam_envs.training.leaderboard import fmt, fmt_ci, slug
from pam_envs.training.presets import LEADERBOARD_ENV_KWARGS
from pam_envs.training.runs import RunDir
from pam_envs.training.train import train
from pam_envs.training.variants import METRICS

BIN = 100_000  # env steps per bin of the training return
FINAL_SHARE = 0.1  # the final return: the mean of the last 10 % of the bins
LEVELS = (0.95, 0.99)  # shares of the rise (first bin to final) whose reaching the page reports


def binned(steps, returns, width: int = BIN) -> tuple[np.ndarray, np.ndarray]:
    """(each bin's end, the median return of the training episodes that ended in it: a rare
    catastrophic exploration episode does not move it), bins of `width` env steps from 0; empty
    bins left out."""
    steps, returns = np.asarray(steps, dtype=float), np.asarray(returns, dtype=float)
    index = (steps // width).astype(int)
    bins = np.unique(index)
    return (bins + 1.0) * width, np.array([np.median(returns[index == b]) for b in bins])


def plateau(ends, values, levels=LEVELS) -> dict:
    """Where a binned learning curve (`values` at the bins' `ends`) flattens: `start` (the first
    bin's value), `final` (the mean of the last 10 % of the bins, at least one), `reached_at` (per
    share s of `levels`, env steps: the end of the first bin from which the curve stays at or
    beyond start + s x the rise to final) and `late_gain` (the share of the rise gained after half
    the budget: final minus the curve at half, over the rise; 0 on a flat curve)."""
    ends, values = np.asarray(ends, dtype=float), np.asarray(values, dtype=float)
    last = max(1, int(round(FINAL_SHARE * values.size)))
    start, final = float(values[0]), float(values[-last:].mean())
    rise = final - start
    if rise == 0.0:
        return {"start": start, "final": final, "reached_at": {s: float(ends[0]) for s in levels}, "late_gain": 0.0}
    progress = (values - start) / rise
    reached = {}
    for share in levels:
        below = np.flatnonzero(progress < share)
        reached[share] = float(ends[0 if below.size == 0 else min(int(below[-1]) + 1, values.size - 1)])
    half = float(np.interp(ends[-1] / 2, ends, values))
    return {"start": start, "final": final, "reached_at": reached, "late_gain": (final - half) / rise}


def run_env(env_id: str, out: Path, seeds: list[int], budget: int, episodes: int) -> dict:
    """Train (or resume) PPO on `env_id` into out/<env>/ppo-<budget>/seed<k> for each seed, evaluate
    each run and the baselines on that seed's evaluation episodes: a row of the page."""
    env_kwargs = LEADERBOARD_ENV_KWARGS.get(env_id, {})
    runs, curves, walls = [], [], []
    for seed in seeds:
        path = out / slug(env_id) / f"ppo-{budget}" / f"seed{seed}"
        command = f"python -m experiments.ppo_plateau --out {out} --env {env_id} --budget {budget} --seeds {seed}"
        runs.append(
            train(
                env_id,
                "ppo",
                seed,
                budget,
                path,
                env_kwargs=env_kwargs,
                eval_episodes=episodes,
                progress=False,
                command=command,
            )
        )
        run = RunDir(path)
        curve = run.read_curve()
        curves.append(binned([r["env_steps"] for r in curve], [r["episode_return"] for r in curve]))
        timing = run.read_wall_times()
        walls.append(timing[-1]["wall_time_s"] if timing else np.nan)
    grid = curves[0][0]  # every run has the same budget, so the same bins
    per_seed = np.array([np.interp(grid, ends, values) for ends, values in curves])
    baselines = {
        name: [
            evaluate(env_id, f"baseline:{name}", episodes=episodes, seed=seed, env_kwargs=env_kwargs) for seed in seeds
        ]
        for name in baseline_names(env_id)
    }
    return {
        "env_id": env_id,
        "budget": budget,
        "seeds": seeds,
        "curve": (grid, per_seed),
        "plateau": plateau(grid, per_seed.mean(axis=0)),
        "wall_time_s": float(np.mean(walls)),
        "ppo": runs,
        "baselines": baselines,
    }


def metric(results: list[dict], name: str) -> tuple[float, float]:
    """(mean over seeds of each seed's mean of metric `name` over its episodes, the 95 % CI
    half-width over seeds; over the episodes when there is one seed)."""
    if len(results) == 1:
        values = [episode[name] for episode in results[0]["per_episode"]]
    else:
        values = [np.mean([episode[name] for episode in r["per_episode"]]) for r in results]
    mean, _, ci = mean_ci95(values)
    return mean, ci


def table(rows: list[dict]) -> str:
    """The page's Markdown table: per env the plateau and PPO's paper metric beside the baselines'."""
    lines = [
        "| env | budget (env steps) | seeds | 95 % of the rise at | 99 % at | rise in the second half "
        "| wall time per run | paper metric | PPO | baselines | PPO better than the best baseline |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        name, higher = METRICS[row["env_id"]]
        ppo = metric(row["ppo"], name)
        scores = {agent: metric(r, name) for agent, r in row["baselines"].items()}
        best = max(scores, key=lambda k: scores[k][0] if higher else -scores[k][0])
        gap = (ppo[0] - scores[best][0]) * (1 if higher else -1)
        verdict = "tie (the CIs overlap)" if abs(gap) <= ppo[1] + scores[best][1] else ("yes" if gap > 0 else "no")
        shown = ", ".join(f"`{agent}` {fmt_ci(*v)}" for agent, v in scores.items())
        p = row["plateau"]
        lines.append(
            f"| {row['env_id']} | {row['budget'] / 1e6:g}M | {len(row['seeds'])} | "
            f"{p['reached_at'][0.95] / 1e6:.1f}M | {p['reached_at'][0.99] / 1e6:.1f}M | "
            f"{100 * p['late_gain']:.1f} % | {row['wall_time_s'] / 60:.0f} min | "
            f"`{name}` ({'higher' if higher else 'lower'} is better) | {fmt_ci(*ppo)} | {shown} | "
            f"{verdict}, against `{best}` |"
        )
    return "\n".join(lines)


def metrics_table(row: dict) -> str:
    """Every metric of the env (its `info["metrics"]` at episode end, mean over episodes and
    seeds) for PPO and each baseline: what the paper metric alone does not show (e.g. a safety
    limit)."""
    agents = {f"ppo ({row['budget'] / 1e6:g}M)": row["ppo"]} | {
        f"`{name}`": rs for name, rs in row["baselines"].items()
    }
    names = sorted({k for rs in agents.values() for r in rs for k in r["metrics"]})
    lines = ["| agent | return | " + " | ".join(f"`{n}`" for n in names) + " |", "|---" * (len(names) + 2) + "|"]
    for label, rs in agents.items():
        values = [fmt(np.mean([r["metrics"][n] for r in rs])) if n in rs[0]["metrics"] else "-" for n in names]
        lines.append(f"| {label} | {fmt(np.mean([r['mean_return'] for r in rs]))} | {' | '.join(values)} |")
    return "\n".join(lines)


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lines = -(-len(rows) // 3)
    fig, axes = plt.subplots(lines, 3, figsize=(13, 3.25 * lines + 0.3), squeeze=False)
    for ax, row in zip(axes.flat, rows):
        ends, per_seed = row["curve"]
        p = row["plateau"]
        if len(per_seed) > 1:
            ax.fill_between(ends / 1e6, per_seed.min(axis=0), per_seed.max(axis=0), color="C0", alpha=0.25, lw=0)
        label = "training return: median per 100k env steps (mean over seeds, band: their min-max)"
        ax.plot(ends / 1e6, per_seed.mean(axis=0), ".-", color="C0", label=label)
        for share, style in zip(LEVELS, ("--", ":")):
            ax.axvline(p["reached_at"][share] / 1e6, color="C1", ls=style, label=f"{share:.0%} of the rise")
        ax.axhline(p["final"], color="0.5", lw=0.8)
        ax.set_title(f"{row['env_id']} ({len(per_seed)} seed{'s' if len(per_seed) > 1 else ''})", fontsize=10)
        ax.set_xlabel("training env steps (millions)")
    for ax in axes[:, 0]:
        ax.set_ylabel("episode return")
    for ax in list(axes.flat)[len(rows) :]:
        ax.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=3, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.3 / fig.get_figheight()))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="folder of the runs (resumes)")
    parser.add_argument("--budget", type=int, default=2_000_000, help="env steps per run")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0], help="training seeds")
    parser.add_argument(
        "--env-seeds", nargs="*", default=[], metavar="ENV=S,S", help="other training seeds for one env (e.g. ID=0)"
    )
    parser.add_argument(
        "--env-budget", nargs="*", default=[], metavar="ENV=STEPS", help="another budget for one env (env steps)"
    )
    parser.add_argument("--episodes", type=int, default=10, help="evaluation episodes")
    parser.add_argument("--env", nargs="*", default=None, help="env ids (default: every env)")
    parser.add_argument("--plot", type=Path, default=None, help="write the curves' figure here")
    args = parser.parse_args()
    env_ids = args.env or available_env_ids()

    def per_env(flag: str, items: list[str]) -> dict[str, str]:
        """ENV=VALUE items as {env id: value}; a parser error names `flag` otherwise."""
        pairs = dict(item.partition("=")[::2] for item in items)
        for env_id, value in pairs.items():
            if env_id not in env_ids or not value:
                parser.error(f"{flag}: {env_id}={value} must be ENV=VALUE with ENV one of {env_ids}")
        return pairs

    seeds = {env_id: list(args.seeds) for env_id in env_ids}
    seeds |= {env_id: [int(s) for s in v.split(",")] for env_id, v in per_env("--env-seeds", args.env_seeds).items()}
    budgets = {env_id: args.budget for env_id in env_ids}
    budgets |= {env_id: int(v) for env_id, v in per_env("--env-budget", args.env_budget).items()}
    rows = [run_env(env_id, args.out, seeds[env_id], budgets[env_id], args.episodes) for env_id in env_ids]
    print(table(rows))
    for row in rows:
        print(f"\n{row['env_id']}\n\n{metrics_table(row)}")
    if args.plot is not None:
        plot(rows, args.plot)


if __name__ == "__main__":
    main()
