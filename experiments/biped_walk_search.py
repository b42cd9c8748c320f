"""CMA-ES over the biped's assumed hardware numbers (docs/results/biped_walk.md).

The paper's Tables 1-3, action times, masses, joint ranges and supply are fixed (Li2025); searched
are the hip reference angle θ_H0, the hip PAM radius and the contraction its range takes (long,
soft hip PAMs), the hold's press of the back foot, the knee and ankle PAM radii, the solenoid area,
the lowest-point margin, the braid damping, the contraction the knee and ankle extensors reach at
their joints' extension stops, the ankle extensor #5's proportional-valve area, and the knee's
extension stop θ_K0 (the knee angle at q_knee = 0; the ankle's θ_A0 follows it, so the foot keeps
its angle to the thigh; a straight stance knee leaves eq. 11 without a root). Each candidate is a
`BipedParams` (`params_of`) passed to the env (`params=`), which builds its model from it; nothing
global is changed. Each candidate first has to meet Li2025 §5.2.3 (the swing leg's PID reaches
Table 3's late pressures within 200 ms); then it runs `slip` on `--seeds` for `--seconds` after
release, and on `--perturbed-seeds` in an env with `--randomize`'s PAM and valve spread and
`--latency`'s sensing delay (the same seeds, so the same draws, for every candidate). The score
per trial rewards >= 3 steps, time walking (time standing, with fewer steps, counts 0.3 of it: a
search without that found standing still the best), alternating touchdowns and a swing near the
paper's 0.721 s, and penalizes a front foot touching the ground in the hold or right after
release, and flight; `--m-shape W` adds W times a score of the M of Fig. 10 in the mean stance
force over all trials (humps near 1.1 body weights, a dip between them, no impact peak);
`--root-weight W` adds W times the share of stance samples in which eq. 11 has a root for P_m6
(the SLIP controller acting continuously rather than at a pressure end); `--fig12-weight W` adds
W times the share of Fig. 12's comparisons with `slip_off` (run on the nominal seeds too) that
`slip` wins. `--gate-walks N` makes the nominal walk a constraint: the perturbed trials run (and
count) only for a candidate whose nominal trials walk `--seconds` in at least N, with a mean gait
cycle of at least `--gate-cycle` and a mean alternation of at least `--gate-alternation` (their
shortfalls are also penalized, 10 per s and per unit); the others score their perturbed trials as
falls at once. `--gate-step S` and `--gate-midstance V` add the step and the vault to that gate:
the nominal trials' mean step (toe to toe at touchdown, m) and mean body speed at mid-stance (m/s,
`experiments.biped_walk.GaitGeometry`) at most S and V, their relative excess penalized 10 per
unit; with `--cadence-weight 0` the score then leaves the swing and stance durations out, so the
cadence follows from the step and the speed instead of being scored. `--bound NAME=LOW:HIGH`
replaces one searched number's range (e.g. `hip_contraction=0.26:0.30`, Li2025 §3.1's ~30 %).
The shipped numbers (`biped.PARAMS`) come from generation 1 of a run with
`--seeds 60 61 62 63 64 65 --seconds 10 --walk-weight 1 --gate-cycle 1.0 --fig12-weight 30
--seed 32 --sigma 0.08` from an earlier flexed-knee walker, chosen among the run's best on seeds
100-109 (Fig. 12's comparisons) and 0-9 (walking without sensor noise), rounded to 5 digits. It
starts from the numbers in `biped.PARAMS` (or `--start FILE`, a JSON list in NAMES order) and
prints one JSON line per candidate:
    OMP_NUM_THREADS=1 python -m experiments.biped_walk_search [--generations 30] [--seeds 60 ... 67]
        [--perturbed-seeds 68 ... 75 --latency 0.005 [--gate-walks 6 --gate-cycle 0.94
        --gate-alternation 0.81]]
"""

import argparse
import dataclasses
import json
from pathlib import Path

import cma
import numpy as np

from experiments.biped_walk import (
    ENV_ID,
    WEIGHT,
    GaitGeometry,
    fig12_smaller,
    last_observation,
    stance_humps,
    stance_profiles,
    stance_roots,
)
from pam_envs.baselines.biped_walk import MODE_ACTION, TABLE3_LATE, SlipParams, slip
from pam_envs.envs.biped_walk import N_PAM, PID, TABLE1
from pam_envs.pneumatics.valves import AREA_MHE2
from pam_envs.robots import biped
from pam_envs.training.evaluate import make_vec, run_episodes

NAMES = (
    "theta_h0_deg",
    "hip_radius",
    "hip_contraction",
    "hold_press",
    "r3",
    "r4",
    "r5",
    "r6",
    "solenoid_area",
    "lowest_margin",
    "damping",
    "c4",
    "c5",
    "prop_area_5",
    "theta_k0_deg",
)
# the solenoid from a 2.1 mm^2 MHE2-like valve (`AREA_MHE2`) up; the hip PAMs' contraction up
# to the braid's 30 % (Li2025 §3.1)
LOW = np.array(
    [60.0, 0.0035, 0.06, 0.0, 0.009, 0.012, 0.012, 0.012, AREA_MHE2, 0.004, 100.0, 0.24, 0.24, 5.0e-6, 150.0]
)
HIGH = np.array(
    [92.0, 0.0110, 0.30, 0.016, 0.015, 0.030, 0.034, 0.024, 5.5e-6, 0.030, 400.0, 0.36, 0.36, 1.0e-5, 175.0]
)
FOOT_FROM_KNEE = biped.PARAMS.theta_a0 - biped.PARAMS.theta_k0  # rad: θ_A0 - θ_K0, kept


def current() -> np.ndarray:
    """The shipped numbers (biped.PARAMS, SlipParams) in NAMES order."""
    p = biped.PARAMS
    return np.array(
        [
            np.degrees(p.theta_h0),
            p.pam_radius[0],
            p.range_contraction[0],
            p.hold_press,
            *p.pam_radius[2:],
            p.solenoid_area,
            SlipParams().lowest_margin,
            p.damping,
            *p.range_contraction[3:5],
            p.prop_area[4],
            np.degrees(p.theta_k0),
        ]
    )


def params_of(x, base: biped.BipedParams = biped.PARAMS) -> biped.BipedParams:
    """Candidate `x` (NAMES order) as the robot's numbers: `base` with the searched ones replaced."""
    th, hip_r, hip_c, press, r3, r4, r5, r6, solenoid, _, damping, c4, c5, prop, tk = map(float, x)
    contraction, area = base.range_contraction, base.prop_area
    return dataclasses.replace(
        base,
        theta_h0=float(np.radians(th)),
        theta_k0=float(np.radians(tk)),
        theta_a0=float(np.radians(tk) + FOOT_FROM_KNEE),
        pam_radius=(hip_r, hip_r, r3, r4, r5, r6),
        range_contraction=(hip_c, hip_c, contraction[2], c4, c5, contraction[5]),
        hold_press=press,
        solenoid_area=solenoid,
        damping=damping,
        prop_area=(*area[:4], prop, area[5]),
    )


HOLD_S = 1.0  # s held before release: Li2025 §5.2.1, the env's default


class Scripted:
    """A policy that plays `actions` in order (the last one from then on), the same in every world."""

    def __init__(self, actions):
        self.actions, self.k = np.asarray(actions, dtype=np.float32), 0

    def reset(self):
        self.k = 0

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        action = self.actions[min(self.k, len(self.actions) - 1)]
        self.k += 1
        return np.tile(action, (len(obs), 1)), state


def pid_reach(x) -> float:
    """Slowest time (s) in which the airborne left leg's PID brings its six PAMs from the support
    leg's pressures (Table 1, right) to within 5 % of Table 3's late ones (Li2025 §5.2.3: 200 ms):
    the robot of candidate `x` held (no sensor noise, so the observed pressures are the chambers'),
    40 steps to Table 1's right-leg pressures, then 80 to Table 3's."""
    params, settle, steps = params_of(x), 40, 80
    modes = np.full(N_PAM, MODE_ACTION[PID])  # PID on every PAM

    def act(target):
        return np.concatenate([2 * np.asarray(target) / params.supply_pressure - 1, modes])

    policy = Scripted(
        [act(np.concatenate([TABLE1[6:], TABLE1[6:]]))] * settle
        + [act(np.concatenate([TABLE3_LATE, TABLE1[6:]]))] * steps
    )
    venv = make_vec(ENV_ID, 1, {"params": params, "hold_s": 5.0, "sensor_noise": 0.0}, max_episode_steps=settle + steps)
    layout, dt, reached = venv.unwrapped.layout, venv.unwrapped.dt, np.full(6, np.inf)

    def on_step(step):
        nonlocal reached
        k = step.index - settle
        if k >= 1:
            inside = np.abs(layout.get(step.obs[0], "pressure")[:6] - TABLE3_LATE) <= 0.05 * TABLE3_LATE
            reached = np.where(inside & np.isinf(reached), k * dt, reached)

    try:
        run_episodes(venv, policy, [0], on_step=on_step)
    finally:
        venv.close()
    return float(reached.max())


def run_trials(x, seeds, seconds, count_roots=False, slip_on=1.0, hold_s=HOLD_S, **env_kwargs) -> list[dict]:
    """One `slip` episode (`slip_off` with `slip_on` 0) of candidate `x` per seed, held `hold_s`
    then `seconds` after release (`env_kwargs` to the env: `randomize`, `latency`, ...), the seeds
    as the worlds of one vector env played by `run_episodes`. Per seed: the metrics, the time
    walked, the airborne fraction, the front foot's largest force in the last half of the hold,
    the back foot's mean force over its last 0.1 s (N), the front foot's first touchdown after
    release (s), the vertical force of each complete stance of at least 0.15 s resampled to 20
    points (body weights), eq. 15's angle (deg) per counted stance sample (switch on, vertical
    GRF > 1 N, as the env's statistics) and its time after release (s), and, with `count_roots`,
    the share of the stance samples in which eq. 11 has a root for P_m6 in [0, supply]
    (`root_share`; about half a trial's time, so counted only when scored), and the step and the
    vault (`GaitGeometry`: `step_m`, `touchdown_legs_deg`, `midstance_mps`)."""
    seeds, params = list(seeds), params_of(x)
    venv = make_vec(
        ENV_ID,
        len(seeds),
        {"params": params, "hold_s": hold_s, **env_kwargs},
        max_episode_steps=int((hold_s + seconds) * params.sensing_hz),
    )
    layout, dt, law = venv.unwrapped.layout, venv.unwrapped.dt, biped.force_law(params)
    policy = slip(venv, lowest_margin=float(x[9]), slip_on=slip_on)
    n, geometry = len(seeds), GaitGeometry(len(seeds), layout, params)
    airborne, released, front, first = np.zeros(n), np.zeros(n), np.zeros(n), np.full(n, 9.0)
    back, on, vertical, roots, angles = ([[] for _ in seeds] for _ in range(5))

    def on_step(step):
        info, t = step.info, step.index * dt - hold_s
        for w in np.flatnonzero(step.active):
            stance, grf = info["stance"][w], info["grf"][w]
            if not info["released"][w]:
                if t > -hold_s / 2:
                    front[w] = max(front[w], float(grf[0, 1]))
                    back[w].append(float(grf[1, 1]))
                continue
            released[w] += 1
            airborne[w] += not stance.any()
            geometry.update(w, last_observation(step, w), stance)
            if first[w] == 9.0 and stance[0]:
                first[w] = t
            on[w].append(stance)
            vertical[w].append(grf[:, 1] / WEIGHT)
            angles[w] += [(t, a) for a in info["grf_com_angle_deg"][w][biped.angle_counted(stance, grf)]]
            if count_roots:
                roots[w] += stance_roots(last_observation(step, w), layout, policy.stance[w], law, params)

    try:
        episodes = run_episodes(venv, policy, seeds, on_step=on_step)
    finally:
        venv.close()
    minimum = round(0.15 * params.sensing_hz)
    return [
        {
            **e["metrics"],
            "walked_s": e["sim_time"] - hold_s,
            "airborne": airborne[w] / max(released[w], 1),
            "front_hold_n": front[w],
            "back_hold_n": float(np.mean(back[w][-20:])),
            "first_front_s": first[w],
            "root_share": float(np.mean(roots[w])) if roots[w] else 0.0,
            **geometry.medians(w),
            "angles": np.array(angles[w]).reshape(-1, 2),
            "profiles": [
                p
                for leg in range(2)
                for p in stance_profiles(
                    np.array(on[w])[:, leg], np.array(vertical[w])[:, leg], points=20, min_samples=minimum
                )
            ],
        }
        for w, e in enumerate(episodes)
    ]


def fig12_share(x, nominal, args):
    """The share of Fig. 12's comparisons (`fig12_smaller`: mean, variance, maximum over the same
    window, mean and variance over whole episodes) that `slip` wins against `slip_off` on the
    nominal seeds; `nominal` the `slip` trials on `args.seeds`."""
    offs = run_trials(x, args.seeds, args.seconds, slip_on=0.0)
    wins = [
        fig12_smaller(*m["angles"].T, m["walked_s"], *off["angles"].T, off["walked_s"]) for m, off in zip(nominal, offs)
    ]
    return float(np.mean(wins))


def score(m, seconds, walk_weight, cadence_weight=1.0):
    """Larger is better: a start with the front foot in the air and the back one loaded, the front
    foot landing after a swing, then >= 3 steps, time walking, alternation, no flight, and, times
    `cadence_weight`, swing and stance near the paper's (Li2025 §6: 0.721, 0.853 s)."""
    s = -3.0 * (m["front_hold_n"] > 1.0) - min(m["front_hold_n"], 100.0) / 25.0 - (m["back_hold_n"] < 20.0)
    s -= 3.0 * (m["first_front_s"] < 0.1)
    if m["steps"] < 3:
        return s + m["steps"] - 10.0 + 0.3 * m["walked_s"]
    s += walk_weight * m["walked_s"] + 3.0 + 0.4 * min(m["walked_s"], seconds) + 2.0 * m["alternating_fraction"]
    s -= 8.0 * m["airborne"]
    cadence = 5.0 * abs(np.log(max(m["swing_s"], 0.02) / 0.721)) + abs(np.log(max(m["stance_s"], 0.02) / 0.853))
    return s - cadence_weight * cadence


def gait_excess(trials, step_m, midstance_mps) -> float:
    """How far the trials' mean step (m, toe to toe at touchdown) and mid-stance speed (m/s)
    exceed `step_m` and `midstance_mps`, each relative to its bound and summed (0 within both;
    a gate bound of 0 is off). A trial without a step or a mid-stance counts as within."""
    excess = 0.0
    for key, bound in (("step_m", step_m), ("midstance_mps", midstance_mps)):
        values = [m[key] for m in trials if np.isfinite(m[key])]
        if bound > 0 and values:
            excess += max(0.0, float(np.mean(values)) - bound) / bound
    return excess


def m_score(profiles):
    """Fig. 10's M in the mean of the stance forces (body weights): a dip below both humps (up to
    0.25 counts), humps near 1.1, no touchdown peak above 1.4; None with fewer than 4 stances."""
    if len(profiles) < 4:
        return None
    h = stance_humps(np.mean(profiles, axis=0))
    return (
        4.0 * min(min(h["first"], h["second"]) - h["dip"], 0.25)
        - 2.0 * (abs(h["first"] - 1.1) + abs(h["second"] - 1.1))
        - 2.0 * max(0.0, h["touchdown"] - 1.4)
    )


# float options of the perturbed trials, the gate and the score: (flag, default, help)
GATE_OPTIONS = (
    ("--randomize", 0.0, "the env's PAM and valve spread in the perturbed trials"),
    ("--latency", 0.0, "the env's sensing delay (s) in the perturbed trials"),
    ("--gate-cycle", 0.0, "the gate's least mean gait cycle (s)"),
    ("--gate-alternation", 0.0, "the gate's least mean alternating fraction"),
    ("--gate-step", 0.0, "the gate's longest mean step, toe to toe at touchdown (m; 0: off)"),
    ("--gate-midstance", 0.0, "the gate's fastest mean mid-stance speed (m/s; 0: off)"),
    ("--cadence-weight", 1.0, "weight of the swing and stance durations in the score"),
)


def bounds(texts) -> tuple[np.ndarray, np.ndarray]:
    """The searched ranges (NAMES order): LOW and HIGH with each `NAME=LOW:HIGH` of `texts`
    replacing one; a ValueError names a text that is not of that form or gives LOW >= HIGH."""
    low, high = LOW.copy(), HIGH.copy()
    for text in texts:
        name, _, span = text.partition("=")
        try:
            a, b = map(float, span.split(":"))
        except ValueError:
            a = b = np.nan
        if name not in NAMES or not a < b:
            raise ValueError(f"--bound {text!r}: NAME=LOW:HIGH, LOW < HIGH, NAME one of {', '.join(NAMES)}")
        low[NAMES.index(name)], high[NAMES.index(name)] = a, b
    return low, high


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--generations", type=int, default=30)
    parser.add_argument("--population", type=int, default=8)
    parser.add_argument("--seed", type=int, default=31)
    parser.add_argument("--sigma", type=float, default=0.08)
    parser.add_argument(
        "--seeds", type=int, nargs="*", default=[60, 61, 62, 63, 64, 65, 66, 67], help="seeds of the nominal trials"
    )
    parser.add_argument(
        "--perturbed-seeds",
        type=int,
        nargs="*",
        default=[],
        help="seeds of the trials run with --randomize and --latency",
    )
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--walk-weight", type=float, default=3.0)
    parser.add_argument("--m-shape", type=float, default=4.0, help="weight of the Fig. 10 M score (0: off)")
    parser.add_argument(
        "--root-weight",
        type=float,
        default=0.0,
        help="weight of the share of stance samples in which eq. 11 has a root (0: off)",
    )
    parser.add_argument(
        "--fig12-weight",
        type=float,
        default=0.0,
        help="weight of the share of Fig. 12's comparisons with slip_off won on the nominal seeds (0: off)",
    )
    parser.add_argument("--start", help="JSON list in NAMES order (default: the shipped numbers)")
    for flag, default, text in GATE_OPTIONS:
        parser.add_argument(flag, type=float, default=default, help=text)
    parser.add_argument(
        "--gate-walks",
        type=int,
        default=0,
        help="nominal trials that must walk --seconds before the perturbed ones count (0: no gate)",
    )
    parser.add_argument(
        "--bound",
        action="append",
        default=[],
        metavar="NAME=LOW:HIGH",
        help="replace one searched number's bounds (NAMES), e.g. hip_contraction=0.26:0.30",
    )
    args = parser.parse_args()
    try:
        low, high = bounds(args.bound)
    except ValueError as error:
        parser.error(str(error))
    if not args.seeds + args.perturbed_seeds:
        parser.error("--seeds and --perturbed-seeds: give at least one seed")
    if args.gate_walks > len(args.seeds):
        parser.error(f"--gate-walks: at most the {len(args.seeds)} nominal --seeds")
    perturbed = {"randomize": args.randomize, "latency": args.latency}
    start = np.array(json.loads(Path(args.start).read_text())) if args.start else current()
    es = cma.CMAEvolutionStrategy(
        list(np.clip((start - low) / (high - low), 0, 1)),
        args.sigma,
        {"popsize": args.population, "bounds": [0, 1], "seed": args.seed, "verbose": -9},
    )
    for generation in range(args.generations):
        unit = es.ask()
        losses = []
        for u in unit:
            x = low + np.clip(u, 0, 1) * (high - low)
            reach = pid_reach(x)
            row = {"generation": generation, **dict(zip(NAMES, map(float, x))), "pid_reach_s": reach}
            if reach > 0.2:  # misses §5.2.3's 200 ms: not a candidate
                losses.append(100.0 + reach)
            else:
                count = args.root_weight > 0
                trials = run_trials(x, args.seeds, args.seconds, count) if args.seeds else []
                walked = sum(m["walked_s"] >= args.seconds - 0.01 for m in trials)
                cycle = float(np.nanmean([m["gait_cycle_s"] for m in trials])) if trials else np.nan
                alternation = float(np.mean([m["alternating_fraction"] for m in trials])) if trials else np.nan
                excess = gait_excess(trials, args.gate_step, args.gate_midstance)
                gaited = not (cycle < args.gate_cycle or alternation < args.gate_alternation or excess > 0)
                if walked >= args.gate_walks and gaited:
                    if args.perturbed_seeds:
                        trials += run_trials(x, args.perturbed_seeds, args.seconds, count, **perturbed)
                else:  # the nominal walk is the constraint: the perturbed trials count as falls at once
                    trials += [{**trials[0], "steps": 0, "walked_s": 0.0, "profiles": []} for _ in args.perturbed_seeds]
                total = float(np.mean([score(m, args.seconds, args.walk_weight, args.cadence_weight) for m in trials]))
                total -= 10.0 * (max(0.0, args.gate_cycle - cycle) + max(0.0, args.gate_alternation - alternation))
                total -= 10.0 * excess
                shape = m_score([p for m in trials for p in m["profiles"]])
                walks = all(m["steps"] >= 3 for m in trials) and np.mean([m["walked_s"] for m in trials]) >= 2.0
                if args.m_shape:
                    total += args.m_shape * shape if walks and shape is not None else -6.0
                root_share = float(np.mean([m["root_share"] for m in trials])) if count else None
                if count:
                    total += args.root_weight * root_share * walks
                fig12 = fig12_share(x, trials[: len(args.seeds)], args) if args.fig12_weight else None
                if args.fig12_weight:
                    total += args.fig12_weight * fig12 * walks
                losses.append(-total)
                row.update(
                    steps=[m["steps"] for m in trials],
                    walked_s=[round(m["walked_s"], 2) for m in trials],
                    swing_s=[round(m["swing_s"], 3) for m in trials],
                    m_score=shape,
                    root_share=root_share,
                    fig12=fig12,
                    nominal_cycle_s=cycle,
                    nominal_alternation=alternation,
                    step_m=[round(m["step_m"], 3) for m in trials],
                    midstance_mps=[round(m["midstance_mps"], 3) for m in trials],
                )
            print(json.dumps({"loss": round(losses[-1], 3), **row}), flush=True)
        es.tell(unit, losses)


if __name__ == "__main__":
    main()
