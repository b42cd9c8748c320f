"""The GA experiments of Tomori2018 §5 on PAM/CyclicLeg-v2, with the suite's GA
(`pam_envs.training.ga`, Tomori2018 §4.2 / Table 2: population 12, 18 generations) tuning the
`rectangle_wave` baseline's 8 genes, run through `pam_envs.training.search.run_search`
(a generation's trials as the worlds of one batched vector env, seeded, resumable: rerunning the
same command continues where it stopped, and finished runs are only read back).
`--algo cmaes` runs CMA-ES (`pam_envs.training.cmaes`) on the same genes with the same budget
(population 12, 18 generations) instead.

Conditions: every task of `--tasks` without the tip load, every task of `--loaded-tasks` with the
0.5 kg load (Tomori2018 §5.3), each for every hip-angle convention of `--hip-angle-from` and
every `--drift` (the relative std of the muscles' slow drift; 0 = off).

Prints (and writes `summary.json` in --out):
  - per condition, means over the seeds: best f of generation 1 and 18 (Tomori2018 Figs. 14,
    22), f of the final gene A re-driven on a fresh episode seed, and its widths X, Y (mm);
  - per convention, drift and task, the loaded / unloaded pairs of runs (every loaded seed
    against every unloaded seed) whose gen-18 best f moves the paper's way with the load
    (Tomori2018 §5.3, Fig. 22: f1 and f2 lower, f3 higher);
  - the manipulability ellipse at the paper's tip point [0, -600] mm (Tomori2018 Fig. 15).
Throughput (env steps/s) is measured by benchmarks/throughput.py, not here.

    nice -n 5 env OMP_NUM_THREADS=1 python -m experiments.cyclic_leg_ga --seeds 0 1 2 3 4 5 \\
        --hip-angle-from horizontal vertical --drift 0 0.05 --workers 1
    nice -n 5 env OMP_NUM_THREADS=1 python -m experiments.cyclic_leg_ga --algo cmaes --tasks large --loaded-tasks
"""

import argparse
import itertools
import json
from pathlib import Path

import numpy as np

from pam_envs.robots.cyclic_leg import HIP_ANGLE_FROM, LEG, TASKS, inverse_kinematics, manipulability_ellipse
from pam_envs.training.evaluate import make_vec, run_episodes
from pam_envs.training.runs import RunDir
from pam_envs.training.search import run_search

ENV_ID = "PAM/CyclicLeg-v2"
GENERATIONS = 18  # Tomori2018 Table 2
CONFIG = {"policy": "baseline:rectangle_wave", "population": 12, "episodes_per_trial": 1}
CHECK_SEED = 10_000  # fresh episode seed for re-driving the learned genes
TIP_LOAD = 0.5  # kg, Tomori2018 §5.3
PAPER_SIGN = {"large": -1, "horizontal": -1, "vertical": +1}  # how f moves with the load (Fig. 22)


def one_run(out: Path, algo: str, condition: dict, seed: int, workers: int) -> dict:
    """One GA (or CMA-ES) run of `condition` (the env kwargs) and its gene A re-driven."""
    c = condition
    name = f"{c['hip_angle_from']}_drift{c['drift']:g}_{c['task']}_load{c['tip_load']:g}_seed{seed}"
    identity = {"env": ENV_ID, "algo": algo, "seed": seed, "budget": GENERATIONS, "env_kwargs": c}
    run = RunDir.create(out / name, identity, CONFIG)
    state = run_search(run, ENV_ID, algo, seed, GENERATIONS, CONFIG, c, workers=workers, progress=False)
    curve, best_x = state["curve"], state["best"][0]
    venv = make_vec(ENV_ID, 1, c)
    try:
        episode = run_episodes(venv, state["target"].policy(venv, best_x), [CHECK_SEED])[0]
    finally:
        venv.close()
    m = episode["metrics"]
    return c | {
        "seed": seed,
        "first_best": curve[0]["best_fitness"],
        "last_best": curve[-1]["best_fitness"],
        "best_genes": np.asarray(best_x).tolist(),
        "f_check": m["f"],
        "width_x_m": m["width_x_m"],
        "width_y_m": m["width_y_m"],
    }


def paper_way_pairs(loaded: list[float], unloaded: list[float], task: str) -> tuple[int, int]:
    """(pairs moving the paper's way, all pairs): every loaded f against every unloaded f."""
    sign = PAPER_SIGN[task]
    hits = sum(sign * (a - b) > 0 for a, b in itertools.product(loaded, unloaded))
    return int(hits), len(loaded) * len(unloaded)


def table(results: list[dict], conditions: list[dict]) -> list[dict]:
    """One row per condition: means over its seeds."""
    rows = []
    for c in conditions:
        rs = [r for r in results if all(r[k] == v for k, v in c.items())]
        rows.append(
            c
            | {
                "first": float(np.mean([r["first_best"] for r in rs])),
                "last": float(np.mean([r["last_best"] for r in rs])),
                "check": float(np.mean([r["f_check"] for r in rs])),
                "width_x_mm": float(np.mean([1000 * r["width_x_m"] for r in rs])),
                "width_y_mm": float(np.mean([1000 * r["width_y_m"] for r in rs])),
                "seeds": sorted(r["seed"] for r in rs),
            }
        )
    return rows


def load_findings(results: list[dict]) -> list[dict]:
    """Per convention, drift and task run with and without the load: the pairs of gen-18 best f
    (and of re-driven f) that move the paper's way."""
    out = []
    keys = sorted({(r["hip_angle_from"], r["drift"], r["task"]) for r in results})
    for hip, drift, task in keys:
        same = [r for r in results if (r["hip_angle_from"], r["drift"], r["task"]) == (hip, drift, task)]
        loaded = [r for r in same if r["tip_load"] > 0]
        unloaded = [r for r in same if r["tip_load"] == 0]
        if not loaded or not unloaded:
            continue
        last = paper_way_pairs([r["last_best"] for r in loaded], [r["last_best"] for r in unloaded], task)
        check = paper_way_pairs([r["f_check"] for r in loaded], [r["f_check"] for r in unloaded], task)
        out.append(
            {"hip_angle_from": hip, "drift": drift, "task": task, "paper_way_last": last, "paper_way_check": check}
        )
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--algo", default="ga", choices=["ga", "cmaes"])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--tasks", nargs="+", default=list(TASKS), choices=TASKS)
    parser.add_argument(
        "--loaded-tasks", nargs="*", default=list(TASKS), choices=TASKS, help="tasks also run with the 0.5 kg tip load"
    )
    parser.add_argument(
        "--hip-angle-from",
        nargs="+",
        default=[LEG.hip_angle_from],
        choices=HIP_ANGLE_FROM,
        help="where θ1 is measured from (the env's hip_angle_from)",
    )
    parser.add_argument(
        "--drift",
        type=float,
        nargs="+",
        default=[0.0],
        help="relative std of the muscles' drift (the env's drift; 0 = off)",
    )
    parser.add_argument("--workers", type=int, default=2, help="threads stepping a generation's worlds")
    parser.add_argument("--out", type=Path, default=None, help="default runs/cyclic_leg_<algo>")
    args = parser.parse_args()
    out = args.out or Path(f"runs/cyclic_leg_{args.algo}")
    conditions = [
        {"task": task, "tip_load": load, "drift": drift, "hip_angle_from": hip}
        for hip in args.hip_angle_from
        for drift in args.drift
        for task, load in [(t, 0.0) for t in args.tasks] + [(t, TIP_LOAD) for t in args.loaded_tasks]
    ]
    results = []
    for seed in args.seeds:  # seed-major: an interrupted experiment has every condition at some seeds
        for c in conditions:
            r = one_run(out, args.algo, c, seed, args.workers)
            results.append(r)
            print(
                f"{c['hip_angle_from']:10s} drift {c['drift']:g} {c['task']:10s} load {c['tip_load']:.1f} "
                f"seed {seed}: gen1 best {r['first_best']:.3f} -> gen18 best {r['last_best']:.3f}; re-driven "
                f"f {r['f_check']:.3f}, X {r['width_x_m'] * 1000:.0f} mm, Y {r['width_y_m'] * 1000:.0f} mm",
                flush=True,
            )
    rows, findings = table(results, conditions), load_findings(results)
    print(
        "\n| θ1 from | drift | task | tip load (kg) | gen 1 best f | gen 18 best f | re-driven f | X (mm) | "
        "Y (mm) | seeds |\n|---|---|---|---|---|---|---|---|---|---|"
    )
    for row in rows:
        print(
            f"| {row['hip_angle_from']} | {row['drift']:g} | {row['task']} | {row['tip_load']:.1f} | "
            f"{row['first']:.3f} | {row['last']:.3f} | {row['check']:.3f} | {row['width_x_mm']:.0f} | "
            f"{row['width_y_mm']:.0f} | {len(row['seeds'])} |"
        )
    print("\nloaded / unloaded pairs moving the paper's way (f1, f2 lower, f3 higher with the load):")
    print("| θ1 from | drift | task | gen 18 best f | re-driven f |\n|---|---|---|---|---|")
    for fnd in findings:
        (a, n), (b, m) = fnd["paper_way_last"], fnd["paper_way_check"]
        print(f"| {fnd['hip_angle_from']} | {fnd['drift']:g} | {fnd['task']} | {a} of {n} | {b} of {m} |")
    axes, directions = manipulability_ellipse(*inverse_kinematics(0.0, -0.6))
    major = directions[:, 0]
    print(
        f"\nmanipulability ellipse at [0, -600] mm: semi-axes {axes[0]:.3f} / {axes[1]:.3f} m/rad, "
        f"major axis {np.degrees(np.arctan2(abs(major[1]), abs(major[0]))):.1f}° from the horizontal"
    )
    summary = {
        "runs": results,
        "table": rows,
        "load_findings": findings,
        "ellipse": {"semi_axes_m_per_rad": axes.tolist(), "major_direction": major.tolist()},
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
