"""The leaderboard, generated from stored results only (``<out>/<env>/<agent>/seed<k>/eval.json``,
plus ``run.json``, ``curve.csv`` and ``timing.json`` of trained runs):

``leaderboard.md``     a table per env, each followed by links to its plots
``leaderboard.json``   the same rows as data, each with its env spec (``env.spec.to_json()``),
                       env kwargs, package versions, seeds, wall times and run folders
``leaderboard.html``   the tables and the plots (it links the PNG files; nothing embedded)
``leaderboard-plots/`` PNGs per env: scores with 95 % CIs, learning curves, one trajectory
                       (observations and actions by name and unit, from the env's layout), the
                       robustness heat map

Robustness (``<out>/<env>/robustness/<agent>/seed<k>/<variant>.json``, `training.variants`): a
table per env of its paper metric per agent per variant (mean over the robustness seeds, 3
significant figures; `nominal` is the agent's own evaluation of those seeds; a dash where the
variant does not apply or was not run), and a heat map of each variant's metric relative to
nominal; the variants' definitions head the page.

Return column: mean over seeds of each seed's mean evaluation return, ± the 95 % t interval over
seeds, both to 3 significant figures (the interval at most to the mean's last digit). Metric
columns: the env's `info["metrics"]` averaged the same way; a dash where a metric does not
apply (the env reports NaN) or was not measured; the "paper" row shows the env class's
``paper_metrics`` (name -> the paper's value) where the env defines it. ``n_timesteps`` (rl-zoo3's
name): env steps trained (GA / CMA-ES: the env steps their generations used); ``wall time``:
mean over seeds of each training job's wall time (``≥``: a resumed job, whose earlier part
is not counted).
"""

from __future__ import annotations

import html
import json
import math
import shutil
from collections import defaultdict
from pathlib import Path

import numpy as np

from .evaluate import mean_ci95
from .runs import RunDir, atomic_write_json, atomic_write_text
from .variants import METRICS, NAMES, env_variants, variant_table

ROBUSTNESS = "robustness"  # the folder of an env's robustness results
PLOTS = "plots"  # the plot folder of a Markdown file `X.md` is `X-plots/`
Robustness = dict[str, dict[str, float | None]]  # agent label -> variant -> the env's paper metric
VERSION_KEYS = ("python", "numpy", "mujoco", "gymnasium", "stable-baselines3", "torch", "pam-envs")


def slug(name: str) -> str:
    return name.replace("/", "_").replace(":", "_")


def load_results(out: Path, env_id: str) -> dict[str, list[dict]]:
    """agent label -> its eval dicts (one per seed, sorted by seed), each with ``_dir`` (its
    folder), ``_run`` (run.json of a trained run, else {}) and ``_timing`` (timing.json or {})."""
    groups: dict[str, list[dict]] = defaultdict(list)
    for path in sorted((out / slug(env_id)).glob("*/seed*/eval.json")):
        result = json.loads(path.read_text())
        result["_dir"] = str(path.parent)
        result["_run"] = _optional_json(path.parent / "run.json")
        result["_timing"] = _optional_json(path.parent / "timing.json")
        groups[result.get("label") or result.get("algo") or result["agent"]].append(result)
    return {k: sorted(v, key=lambda r: r["seed"]) for k, v in groups.items()}


def _optional_json(path: Path) -> dict:
    return json.loads(path.read_text()) if path.exists() else {}


def paper_metrics(env_id: str) -> dict:
    import gymnasium as gym
    from gymnasium.envs.registration import load_env_creator

    return dict(getattr(load_env_creator(gym.registry[env_id].entry_point), "paper_metrics", {}) or {})  # type: ignore[arg-type]


def _decimals(x: float, figures: int = 3) -> int:
    """Decimals that show `x` to `figures` significant figures (negative: round to tens, ...),
    after the rounding (0.99999 -> 1.00, not 1.000)."""
    if x == 0 or not math.isfinite(x):
        return 0
    rounded = float(f"{x:.{figures - 1}e}")
    return figures - 1 - math.floor(math.log10(abs(rounded)))


def _fixed(x: float, decimals: int) -> str:
    text = f"{round(x, decimals):.{max(decimals, 0)}f}"
    return "0" if float(text) == 0 and decimals <= 0 else text


def fmt(x) -> str:
    """A number to 3 significant figures (plain digits between 1e-3 and 1e6); NaN: a dash."""
    if isinstance(x, str):
        return x
    x = float(x)
    if not math.isfinite(x):
        return "-" if math.isnan(x) else str(x)
    if x != 0 and not 1e-3 <= abs(x) < 1e6:
        return f"{x:.2e}"
    return _fixed(x, _decimals(x))


def fmt_ci(mean: float, ci: float) -> str:
    """``mean ± ci``: the mean to 3 significant figures, the interval to 3 as well but no finer
    than the mean's last digit (``0.625 ± 0.000``, not ``0.6247 ± 3.6e-08``)."""
    if not math.isfinite(mean) or not 1e-3 <= abs(mean) < 1e6:
        return f"{fmt(mean)} ± {fmt(ci)}"
    decimals = _decimals(mean)
    if ci == 0:
        return f"{fmt(mean)} ± 0"
    return f"{fmt(mean)} ± {_fixed(ci, min(_decimals(ci), decimals))}"


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.0f} min" if seconds < 7200 else f"{seconds / 3600:.1f} h"


def _sim_time(seconds: float) -> str:
    return "-" if seconds <= 0 else _duration(seconds)


def _wall_time(results: list[dict]) -> str:
    times = [r["_timing"]["wall_time_s"] for r in results if "wall_time_s" in r["_timing"]]
    if not times:
        return "-"
    resumed = any(r["_timing"].get("resumed") for r in results) or len(times) < len(results)
    return ("≥ " if resumed else "") + _duration(float(np.mean(times)))


def _budget(results: list[dict]) -> str:
    r = results[0]
    if not r.get("algo"):
        return "-"
    unit = "gen" if r["algo"] in ("ga", "cmaes") else "steps"
    return f"{r['budget']} {unit}"


def _n_timesteps(results: list[dict]) -> str:
    if not results[0].get("algo"):
        return "-"
    steps = sorted({int(r.get("train_env_steps", 0)) for r in results})
    return str(steps[0]) if len(steps) == 1 else f"{steps[0]}-{steps[-1]}"


def _ranked(groups: dict[str, list[dict]]) -> list[str]:
    return sorted(groups, key=lambda k: -np.mean([r["mean_return"] for r in groups[k]]))


def _metric_mean(results: list[dict], name: str) -> float | None:
    """Mean over seeds of metric `name` (NaN if any seed's is NaN: it does not apply), None if no
    seed has it."""
    values = [r["metrics"][name] for r in results if name in r["metrics"]]
    return float(np.mean(values)) if values else None


def _row_name(label: str, results: list[dict]) -> str:
    """`label`, with the env kwargs its runs trained under beyond those of their evaluation (e.g.
    domain randomization), if any."""
    trained = results[0]["_run"].get("env_kwargs") or {}
    extra = {k: v for k, v in trained.items() if results[0]["env_kwargs"].get(k) != v}
    return f"{label} (trained with {', '.join(f'{k}={v}' for k, v in extra.items())})" if extra else label


def env_table(env_id: str, groups: dict[str, list[dict]]) -> tuple[list[str], list[list[str]]]:
    """Header and rows of one env's table, best mean return first."""
    names = sorted({k for rs in groups.values() for r in rs for k in r["metrics"]})
    header = ["agent", "budget", "n_timesteps", "wall time", "sim. time trained", "return (mean ± 95 % CI)"]
    header += ["seeds", "eval_episodes"] + names
    rows = []
    for label in _ranked(groups):
        rs = groups[label]
        mean, _, ci = mean_ci95([r["mean_return"] for r in rs])
        metrics = [_metric_mean(rs, k) for k in names]
        episodes = sorted({int(r["episodes"]) for r in rs})
        rows.append(
            [
                _row_name(label, rs),
                _budget(rs),
                _n_timesteps(rs),
                _wall_time(rs),
                _sim_time(float(np.mean([r.get("train_sim_time", 0.0) for r in rs]))),
                fmt_ci(mean, ci),
                str(len(rs)),
                "/".join(map(str, episodes)),
            ]
            + ["-" if m is None else fmt(m) for m in metrics]
        )
    paper = paper_metrics(env_id)
    if paper:
        rows.append(["paper"] + [""] * 7 + [fmt(paper[k]) if k in paper else "" for k in names])
    return header, rows


def _env_spec(env_id: str, env_kwargs: dict) -> dict:
    from .evaluate import make_env

    env = make_env(env_id, env_kwargs)
    try:
        return json.loads(env.spec.to_json())  # type: ignore[union-attr]
    finally:
        env.close()


def _distinct(values: list):
    """The one value of `values` if they are all equal, else the list of the distinct ones."""
    out: list = []
    for v in values:
        if v not in out:
            out.append(v)
    return out[0] if len(out) == 1 else out


def _finite_or_none(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else x


def env_records(out: Path, env_id: str, groups: dict[str, list[dict]]) -> list[dict]:
    """The rows of one env as data (what leaderboard.json holds), best mean return first."""
    names = sorted({k for rs in groups.values() for r in rs for k in r["metrics"]})
    specs: dict[str, dict] = {}
    records = []
    for label in _ranked(groups):
        rs = groups[label]
        mean, _, ci = mean_ci95([r["mean_return"] for r in rs])
        kwargs = _distinct([r.get("env_kwargs") or {} for r in rs])
        key = json.dumps(kwargs, sort_keys=True)
        if key not in specs:
            specs[key] = _env_spec(env_id, kwargs) if isinstance(kwargs, dict) else {}
        versions = [r.get("versions") or r["_run"].get("versions") or {} for r in rs]
        records.append(
            {
                "agent": label,
                "algo": rs[0].get("algo"),
                "budget": rs[0].get("budget", 0),
                "n_timesteps": _distinct([int(r.get("train_env_steps", 0)) for r in rs]),
                "eval_episodes": _distinct([int(r["episodes"]) for r in rs]),
                "seeds": [r["seed"] for r in rs],
                "mean_return": mean,
                "ci95_return": ci,
                "metrics": {k: _finite_or_none(_metric_mean(rs, k)) for k in names},
                "wall_time_s": [r["_timing"].get("wall_time_s") for r in rs],
                "train_sim_time_s": [r.get("train_sim_time", 0.0) for r in rs],
                "env_kwargs": kwargs,
                "env_spec": specs[key],
                "versions": _distinct([{k: v.get(k, "unknown") for k in VERSION_KEYS} for v in versions]),
                "runs": [str(Path(r["_dir"]).relative_to(out)) for r in rs],
            }
        )
    return records


def load_robustness(out: Path, env_id: str) -> dict[str, dict[str, list[dict]]]:
    """agent label -> variant -> its robustness results (one per seed, sorted by seed)."""
    groups: dict[str, dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    for path in sorted((out / slug(env_id) / ROBUSTNESS).glob("*/seed*/*.json")):
        result = json.loads(path.read_text())
        groups[result["label"]][result["variant"]].append(result)
    return {label: {v: sorted(rs, key=lambda r: r["seed"]) for v, rs in by.items()} for label, by in groups.items()}


def robustness_values(
    env_id: str, groups: dict[str, list[dict]], robust: dict[str, dict[str, list[dict]]]
) -> Robustness:
    """agent label -> variant -> the env's paper metric, mean over the seeds the agent was
    evaluated under variants with (`nominal`: its own evaluation of those seeds); None where the
    variant does not apply, was not run, or the metric does not apply (NaN). Agents in the main
    table's order."""
    metric = METRICS[env_id][0]
    variants = env_variants(env_id)
    out: Robustness = {}
    for label in [k for k in _ranked(groups) if k in robust]:
        seeds = sorted({r["seed"] for rs in robust[label].values() for r in rs})
        runs = dict(robust[label], nominal=[r for r in groups[label] if r["seed"] in seeds])
        row: dict[str, float | None] = {}
        for name in NAMES:
            value = _metric_mean(runs[name], metric) if name in variants and runs.get(name) else None
            row[name] = _finite_or_none(value)
        out[label] = row
    return out


def robustness_table(env_id: str, values: Robustness) -> tuple[list[str], list[list[str]]]:
    """Header and rows of an env's robustness table (`robustness_values`), 3 significant figures."""
    header = ["agent"] + list(NAMES)
    rows = [[label] + ["-" if row[n] is None else fmt(row[n]) for n in NAMES] for label, row in values.items()]
    return header, rows


def relative_to_nominal(values: Robustness, higher_is_better: bool) -> np.ndarray:
    """(agents, variants) of each variant's metric over the agent's nominal one, oriented so that
    > 1 is better (the inverse ratio for a metric where lower is better); NaN where either is
    missing or the nominal one is 0."""
    table = np.full((len(values), len(NAMES)), np.nan)
    for i, row in enumerate(values.values()):
        nominal = row["nominal"]
        for j, name in enumerate(NAMES):
            value = row[name]
            if value is None or nominal is None or nominal == 0 or (value == 0 and not higher_is_better):
                continue
            table[i, j] = value / nominal if higher_is_better else nominal / value
    return table


def _robustness_plot(env_id: str, values: Robustness, path: Path) -> str:
    """Heat map of `relative_to_nominal` (log scale, green better, red worse, grey: a dash)."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    metric, higher = METRICS[env_id]
    ratio = relative_to_nominal(values, higher)
    fig, ax = plt.subplots(figsize=(1.0 * len(NAMES) + 2.5, 0.45 * len(values) + 1.6))
    cmap = plt.get_cmap("RdYlGn").with_extremes(bad="#dddddd")
    image = ax.imshow(np.ma.masked_invalid(ratio), cmap=cmap, norm=LogNorm(0.5, 2.0), aspect="auto")
    for (i, j), r in np.ndenumerate(ratio):
        ax.text(j, i, "-" if np.isnan(r) else fmt(r), ha="center", va="center", fontsize=7)
    ax.set_xticks(range(len(NAMES)), NAMES, rotation=30, ha="right", fontsize=8)
    ax.set_yticks(range(len(values)), list(values), fontsize=8)
    better = "variant / nominal" if higher else "nominal / variant"
    ticks = (0.5, 0.7, 1.0, 1.4, 2.0)
    bar = fig.colorbar(image, ax=ax, label=f"{better} (> 1: better)")
    bar.ax.minorticks_off()
    bar.set_ticks(ticks, labels=[f"{t:g}" for t in ticks])
    ax.set_title(f"{env_id}: {metric} under each variant, relative to nominal", fontsize=9)
    return _save(fig, path)


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


def _save(fig, path: Path) -> str:
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png", dpi=80, bbox_inches="tight")
    plt.close(fig)
    return path.name


def _score_plot(env_id: str, groups: dict[str, list[dict]], path: Path) -> str:
    import matplotlib.pyplot as plt

    labels = _ranked(groups)
    stats = [mean_ci95([r["mean_return"] for r in groups[k]]) for k in labels]
    fig, ax = plt.subplots(figsize=(6, 0.4 * len(labels) + 1))
    ax.barh(labels, [s[0] for s in stats], xerr=[s[2] for s in stats], capsize=3, color="tab:blue")
    ax.invert_yaxis()
    ax.set_xlabel("evaluation return (mean ± 95 % CI over seeds)")
    ax.set_title(env_id)
    return _save(fig, path)


def seed_band(curves: list[tuple[np.ndarray, np.ndarray]], points: int = 100):
    """(x, mean, min, max) over seeds of learning curves (x_k, y_k), each interpolated onto a
    common grid (env steps or wall time) over the range every curve covers; None if they share no range."""
    start, stop = max(float(x[0]) for x, _ in curves), min(float(x[-1]) for x, _ in curves)
    if not stop > start:
        return None
    grid = np.linspace(start, stop, points)
    ys = np.array([np.interp(grid, x, y) for x, y in curves])
    return grid, ys.mean(axis=0), ys.min(axis=0), ys.max(axis=0)


def _learning_curve(result: dict, wall_time: bool = False) -> tuple[np.ndarray, np.ndarray] | None:
    """(env steps, return) of a trained run: GA / CMA-ES's best of each generation, RL's
    training episodes' returns (a running mean of 5); with `wall_time`, (wall time in s, return),
    the env steps mapped through the run's timing.csv (None for runs without one)."""
    run = RunDir(result["_dir"])
    curve = run.read_curve()
    if not curve:
        return None
    key = "best_fitness" if "best_fitness" in curve[0] else "episode_return"
    x = np.array([row["env_steps"] for row in curve])
    y = np.array([row[key] for row in curve])
    if key == "episode_return" and y.size >= 5:
        y = np.convolve(y, np.ones(5) / 5, mode="valid")
        x = x[2:-2]
    if not wall_time:
        return x, y
    timing = run.read_wall_times()
    if not timing:
        return None
    steps = np.array([0.0] + [row["env_steps"] for row in timing])
    walls = np.array([0.0] + [row["wall_time_s"] for row in timing])
    return np.interp(x, steps, walls), y


def _curve_plot(env_id: str, trained: dict[str, list[dict]], path: Path) -> str | None:
    """Learning curves against env steps and against wall time: per algorithm the mean over
    seeds with the band of their min and max (the seeds' own lines where they share no range)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.5), sharey=True)
    for ax, wall_time in zip(axes, (False, True)):
        for i, (label, rs) in enumerate(sorted(trained.items())):
            curves = [c for c in (_learning_curve(r, wall_time) for r in rs) if c is not None]
            band = seed_band(curves) if len(curves) > 1 else None
            if band is not None:
                x, mean, low, high = band
                ax.fill_between(x, low, high, color=f"C{i}", alpha=0.25, lw=0)
                ax.plot(x, mean, color=f"C{i}", label=f"{label} (mean, min-max of {len(curves)} seeds)")
                continue
            for j, (x, y) in enumerate(curves):
                ax.plot(x, y, ".-" if len(x) < 20 else "-", color=f"C{i}", alpha=0.8, label=label if j == 0 else None)
        ax.set_xlabel("training wall time (s)" if wall_time else "training env steps")
    if not axes[0].get_legend_handles_labels()[0]:
        plt.close(fig)
        return None
    axes[0].set_ylabel("training return (GA/CMA-ES: best of generation)")
    fig.suptitle(env_id)
    axes[0].legend(fontsize=8)
    return _save(fig, path)


MAX_ENTRIES = 4  # entries of a multi-entry field drawn in a trajectory plot
_STYLES = ("-", "--", ":", "-.")


def _trajectory_agents(groups: dict[str, list[dict]]) -> list[str]:
    """The agents a trajectory plot shows: the best, the best baseline, random (those with one)."""
    ranked = [k for k in _ranked(groups) if "trajectory" in groups[k][0]]
    chosen = ranked[:1] + [k for k in ranked if k.startswith("baseline:")][:1] + [k for k in ranked if k == "random"]
    return list(dict.fromkeys(chosen))


def trajectory_panels(env_id: str, env_kwargs: dict) -> list[tuple[str, str, str, slice]]:
    """The panels of a trajectory plot: (source "observation" / "action", name, unit, entries),
    one per field of the env's observation layout, then the actions (normalized, with the action
    space's bounds)."""
    from .evaluate import make_env

    env = make_env(env_id, env_kwargs)
    layout, space = env.unwrapped.layout, env.action_space  # type: ignore[attr-defined]
    env.close()
    panels = [("observation", f.name, f.unit, layout[f.name]) for f in layout.fields]
    bounds = f"{fmt(float(np.min(space.low)))}..{fmt(float(np.max(space.high)))}"  # type: ignore[attr-defined]
    panels.append(("action", "action", f"normalized {bounds}", slice(0, int(np.prod(space.shape or (1,))))))
    return panels


def _trajectory_plot(env_id: str, groups: dict[str, list[dict]], path: Path) -> str | None:
    """Seed 0's first evaluation episode: one panel per observation field of the env's layout
    (name [unit]) and one of the actions."""
    import matplotlib.pyplot as plt

    agents = _trajectory_agents(groups)
    if not agents:
        return None
    panels = trajectory_panels(env_id, groups[agents[0]][0].get("env_kwargs") or {})
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 1.3 * len(panels) + 0.6), sharex=True, squeeze=False)
    for i, label in enumerate(agents):
        tr = groups[label][0]["trajectory"]
        obs = np.asarray(tr["observation"], float)
        act = np.asarray(tr["action"], float).reshape(len(tr["action"]), -1)
        t = np.arange(len(obs)) * tr["dt"]
        for ax, (source, name, unit, part) in zip(axes[:, 0], panels):
            data, time = (act, t[1:]) if source == "action" else (obs, t)
            entries = range(part.start, min(part.stop, part.start + MAX_ENTRIES))
            for j, entry in enumerate(entries):
                first = label if j == 0 else None
                ax.plot(time, data[:, entry], _STYLES[j], color=f"C{i}", lw=0.8, label=first)
            size = part.stop - part.start
            shown = f" ({MAX_ENTRIES} of {size})" if size > MAX_ENTRIES else ""
            ax.set_ylabel(f"{name}\n[{unit}]{shown}", fontsize=7)
    axes[0, 0].legend(fontsize=7, ncol=3)
    axes[0, 0].set_title(f"{env_id}: first evaluation episode of seed 0 (line styles: entries 0, 1, ...)", fontsize=9)
    axes[-1, 0].set_xlabel("time (s)")
    return _save(fig, path)


def plots(env_id: str, groups: dict[str, list[dict]], folder: Path, robustness: Robustness | None = None) -> list[str]:
    """Write the env's PNGs into `folder` (scores; learning curves of trained runs; seed 0's
    trajectories; the robustness heat map of `robustness`, `robustness_values`, if any);
    returns their file names."""
    import matplotlib

    matplotlib.use("Agg")
    stem = slug(env_id)
    names: list[str | None] = [_score_plot(env_id, groups, folder / f"{stem}-scores.png")]
    trained = {k: rs for k, rs in groups.items() if rs[0].get("algo")}
    names.append(_curve_plot(env_id, trained, folder / f"{stem}-curves.png") if trained else None)
    names.append(_trajectory_plot(env_id, groups, folder / f"{stem}-trajectory.png"))
    if robustness:
        names.append(_robustness_plot(env_id, robustness, folder / f"{stem}-robustness.png"))
    return [n for n in names if n is not None]


def plot_folder(md: Path) -> Path:
    """Where the plots of the Markdown file `md` go: ``<stem>-plots/`` next to it."""
    return md.with_name(f"{md.stem}-{PLOTS}")


def write_leaderboard(
    out: str | Path, env_ids: list[str], title: str = "pam-envs leaderboard", md: str | Path | None = None
) -> str:
    """Write leaderboard.md, leaderboard.json, leaderboard.html and leaderboard-plots/ into `out`
    (and, if given, the Markdown to `md` with a copy of its plots next to it); returns the
    Markdown."""
    out = Path(out)
    folder = plot_folder(out / "leaderboard.md")
    intro = (
        "Return: mean over seeds of each seed's mean evaluation return, ± the 95 % t confidence "
        "interval over seeds, to 3 significant figures; evaluation seeds are disjoint from training "
        'seeds. Metrics: the env\'s `info["metrics"]` at episode end, averaged the same way (a dash: '
        "does not apply or not measured); `paper` rows give the paper's values. Budget: env steps "
        "(RL) or generations (GA, CMA-ES); `n_timesteps`: env steps trained; wall time: per "
        "training job, mean over seeds. Env specs and versions of every row: `leaderboard.json`."
    )
    lines = [f"# {title}", "", intro, ""]
    body = [f"<h1>{html.escape(title)}</h1>", f"<p>{html.escape(intro)}</p>"]
    records: dict[str, list[dict]] = {}
    robustness: dict[str, Robustness] = {}
    written: list[str] = []
    sections: list[tuple[str, list[str], str, list[str]]] = []  # env id, its Markdown, its HTML, images
    for env_id in env_ids:
        groups = load_results(out, env_id)
        if not groups:
            continue
        header, rows = env_table(env_id, groups)
        records[env_id] = env_records(out, env_id, groups)
        values = robustness_values(env_id, groups, load_robustness(out, env_id))
        images = plots(env_id, groups, folder, values)
        written += images
        markdown = [f"## {env_id}", "", markdown_table(header, rows), ""]
        markup = _html_table(header, rows)
        if values:
            robustness[env_id] = values
            metric, higher = METRICS[env_id]
            caption = f"Robustness: `{metric}` ({'higher' if higher else 'lower'} is better) under each variant."
            r_header, r_rows = robustness_table(env_id, values)
            markdown += [caption, "", markdown_table(r_header, r_rows), ""]
            markup += f"<p>{html.escape(caption)}</p>" + _html_table(r_header, r_rows)
        markdown += [" ".join(f"![{name}]({folder.name}/{name})" for name in images), ""]
        sections.append((env_id, markdown, markup, images))
    if robustness:
        v_header, v_rows = variant_table(env_ids)
        note = "Robustness variants (`pam_envs.training.variants`; env kwargs, a dash: does not apply):"
        lines += [note, "", markdown_table(v_header, v_rows), ""]
        body += [f"<p>{html.escape(note)}</p>", _html_table(v_header, v_rows)]
    for env_id, markdown, markup, images in sections:
        lines += markdown
        imgs = "".join(
            f'<img src="{html.escape(folder.name)}/{html.escape(n)}" alt="{html.escape(n)}">' for n in images
        )
        body += [f"<h2>{html.escape(env_id)}</h2>", markup, f"<div>{imgs}</div>"]
    _remove_stale(folder, written)
    text = "\n".join(lines).rstrip() + "\n"
    style = (
        "body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:collapse}"
        "td,th{border:1px solid #ccc;padding:2px 6px;font-size:13px;white-space:nowrap}img{margin:4px;max-width:100%}"
    )
    atomic_write_text(out / "leaderboard.md", text)
    atomic_write_json(out / "leaderboard.json", {"title": title, "envs": records, "robustness": robustness})
    atomic_write_text(
        out / "leaderboard.html",
        f"<!doctype html><html><head><meta charset='utf-8'><link rel='icon' href='data:,'><title>"
        f"{html.escape(title)}</title><style>{style}</style></head><body>{''.join(body)}</body></html>\n",
    )
    if md is not None:
        md = Path(md)
        target = plot_folder(md)
        if target.resolve() != folder.resolve():
            target.mkdir(parents=True, exist_ok=True)
            for name in written:
                shutil.copyfile(folder / name, target / name)
            _remove_stale(target, written)
        atomic_write_text(md, text.replace(f"]({folder.name}/", f"]({target.name}/"))
    return text


def _html_table(header: list[str], rows: list[list[str]]) -> str:
    cells = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    trs = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><tr>{cells}</tr>{trs}</table>"


def _remove_stale(folder: Path, keep: list[str]) -> None:
    """Delete the PNGs of `folder` that this leaderboard did not write (envs no longer shown)."""
    if folder.is_dir():
        for png in folder.glob("*.png"):
            if png.name not in keep:
                png.unlink()
