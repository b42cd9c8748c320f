"""PAM/CyclicLeg-v2: the leg's measured characteristics (Tomori2018), in one run, for one
hip-angle convention (`--hip-angle-from`, default the leg's):

  - the straight-fiber PAM: free contraction at P_l / P_h and the geometric limit;
  - each joint's stiffness with both PAMs low and both high (Tomori2018 §4.1: "much higher");
  - the joint angles with every PAM low and every PAM high (Tomori2018 §4.1: "the angle of the
    joint is same");
  - the valve's pneumatic lag: time from a switch to 90 % of the P_l -> P_h step;
  - the hip's step response (PAM11 to P_h) without and with the 0.5 kg tip load: overshoot;
  - the quasi-static envelope without and with the load: X, Y, f1, f2 of the 9 postures held by
    each joint's 3 valve states (one high, both low, the other high) - the trajectory a slow
    rectangle wave draws when the leg does not ring;
  - f, X, Y of the paper's Fig. 7 waves on every task, without and with the 0.5 kg tip load;
  - random genes on Table 2's grid (seeded), each driven without and with the load, for the leg
    and for variants of its hip stop and damping: best f1, f2, f3 of each condition, the share of
    genes whose f moves the paper's way with the load (Tomori2018 §5.3: f1, f2 lower, f3
    higher), the median ratios of X and Y and the share of the loaded trial the hip spends on a
    stop;
  - the error of the 5 ms pneumatic step: f against 1 ms steps;
  - the manipulability ellipse at [0, -600] mm (Tomori2018 Fig. 15).

Every episode runs through `pam_envs.training.evaluate.run_episodes`, as the worlds of one
batched vector env where the episodes share a condition. Throughput (env steps/s, the native
comparison) is measured by benchmarks/throughput.py.

    nice -n 5 env OMP_NUM_THREADS=1 python -m experiments.cyclic_leg [--genes 20] [--gene-seed 0] \\
        [--hip-angle-from vertical]
"""

import argparse
import dataclasses

import numpy as np

from pam_envs.baselines.cyclic_leg import rectangle_wave
from pam_envs.envs.cyclic_leg import make_muscles
from pam_envs.pneumatics.straight_fiber import MAX_CONTRACTION
from pam_envs.robots.cyclic_leg import (
    HIP_ANGLE_FROM,
    LEG,
    TASKS,
    CyclicLeg,
    evaluation,
    inverse_kinematics,
    manipulability_ellipse,
)
from pam_envs.training.evaluate import Step, make_vec, run_episodes
from pam_envs.training.parametric import PopulationPolicy, Target

ENV_ID = "PAM/CyclicLeg-v2"
TIP_LOAD = 0.5  # kg, Tomori2018 §5.3
HOLD_STEPS = 300  # 3 s at 100 Hz: long enough for a held posture to settle
STEP_STEPS = 400  # 4 s of the hip's step response
TORQUE = 0.2  # N m, the probe torque of the stiffness measurement
ALL_LOW, ALL_HIGH, PAM11_HIGH = [-1, -1, -1, -1], [1, 1, 1, 1], [1, -1, -1, -1]
PAPER_SIGN = {"large": -1, "horizontal": -1, "vertical": +1}  # how f moves with the load (Fig. 22)
STOP_BAND = np.radians(0.5)  # rad: the hip counts as on a stop within 0.5° of a range end


class Schedule:
    """Open-loop valve commands: `actions(k)` (worlds, 4) at the k-th step of the episode (k = 0
    first), the same clock for every world (they start together in `run_episodes`)."""

    def __init__(self, actions):
        self.actions, self.k = actions, 0

    def reset(self):
        self.k = 0

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        action = np.asarray(self.actions(self.k), np.float32)
        self.k += 1
        return action, state


def held(actions) -> Schedule:
    """Each world holds its row of `actions` (worlds, 4) for the whole episode."""
    rows = np.asarray(actions, np.float32)
    return Schedule(lambda k: rows)


def trace(kwargs: dict, make_policy, worlds: int, seeds=None, before=None, during=None):
    """Run one episode per world of a batched vector env of `kwargs` under `make_policy(venv)`;
    `before(venv)` edits the batch before the run, `during(venv, step)` acts after every step.
    Returns the episodes (`run_episodes`), every step's observations (steps, worlds, n) and the
    observation layout."""
    venv = make_vec(ENV_ID, worlds, kwargs)
    observations: list[np.ndarray] = []

    def on_step(step: Step) -> None:
        observations.append(np.array(step.obs))
        if during is not None:
            during(venv, step)

    try:
        if before is not None:
            before(venv)
        episodes = run_episodes(venv, make_policy(venv), list(seeds or [0] * worlds), on_step=on_step)
    finally:
        venv.close()
    return episodes, np.array(observations), venv.layout


def exact(leg: CyclicLeg, **kwargs) -> dict:
    """Env kwargs for measurements: the leg `leg`, no sensor noise."""
    return {"params": leg, "sensor_noise": 0.0} | kwargs


def held_angles(leg: CyclicLeg, actions, tip_load: float = 0.0) -> np.ndarray:
    """Joint angles (worlds, 2), rad, after each world held its row of `actions` from rest."""
    _, obs, layout = trace(exact(leg, tip_load=tip_load), lambda venv: held(actions), len(actions))
    return layout.get(obs[HOLD_STEPS - 1], "joint_angle")


def joint_stiffness(leg: CyclicLeg, action: float) -> np.ndarray:
    """N m/rad of hip and knee holding `action` on every valve without gravity: `TORQUE` on each
    joint after `HOLD_STEPS`, over the deflection it gives `HOLD_STEPS` later."""

    def no_gravity(venv):
        venv.physics.expand("opt.gravity")[:] = 0.0

    def push(venv, step):
        if step.index == HOLD_STEPS:
            venv.physics.qfrc_applied[:, :2] = TORQUE

    _, obs, layout = trace(exact(leg), lambda venv: held([np.full(4, action)]), 1, before=no_gravity, during=push)
    angles = layout.get(obs[:, 0], "joint_angle")
    return TORQUE / (angles[2 * HOLD_STEPS - 1] - angles[HOLD_STEPS - 1])


def lag_t90(leg: CyclicLeg) -> float:
    """s from switching PAM11 to P_h until its pressure has made 90 % of the P_l -> P_h step."""
    _, obs, layout = trace(exact(leg), lambda venv: held([PAM11_HIGH]), 1)
    pressure = layout.get(obs[:, 0], "pressure")[:, 0]
    target = leg.p_low + 0.9 * (leg.p_high - leg.p_low)
    return float((np.argmax(pressure >= target) + 1) * leg.control_dt)


def hip_overshoot(leg: CyclicLeg, tip_load: float) -> float:
    """Overshoot of the hip's step from all-low rest to PAM11 high, over its final rise."""
    schedule = Schedule(lambda k: [ALL_LOW if k < HOLD_STEPS else PAM11_HIGH])
    _, obs, layout = trace(exact(leg, tip_load=tip_load), lambda venv: schedule, 1)
    hip = layout.get(obs[:, 0], "joint_angle")[:, 0]
    start, rise = hip[HOLD_STEPS - 1], hip[HOLD_STEPS : HOLD_STEPS + STEP_STEPS]
    return float((rise.max() - rise[-1]) / (rise[-1] - start))


def static_envelope(leg: CyclicLeg, tip_load: float) -> tuple[float, float]:
    """X, Y (m) spanned by the 9 postures the valve states hold (each joint: PAM_i1 high, both
    low, PAM_i2 high)."""
    states = ([1, -1], [-1, -1], [-1, 1])
    actions = [hip + knee for hip in states for knee in states]
    _, obs, layout = trace(exact(leg, tip_load=tip_load), lambda venv: held(actions), len(actions))
    tips = layout.get(obs[HOLD_STEPS - 1], "tip_position")
    return float(np.ptp(tips[:, 0])), float(np.ptp(tips[:, 1]))


def fig7_widths(leg: CyclicLeg, tip_load: float) -> tuple[float, float]:
    """X, Y (m) of the default rectangle waves (Tomori2018 Fig. 7 on both joints), episode seed 0."""
    episodes, _, _ = trace({"params": leg, "tip_load": tip_load}, rectangle_wave, 1)
    m = episodes[0]["metrics"]
    return m["width_x_m"], m["width_y_m"]


def random_genes(leg: CyclicLeg, genes: int, tip_load: float, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """`genes` random rectangle-wave genes on Table 2's grid (drawn from `seed`, the same for
    every leg and load), all on episode seed 0: their widths X, Y (genes, 2), m, and the share
    of each trial the hip spends on a stop."""
    target = Target(ENV_ID, "rectangle_wave")

    def population(venv):
        sample = target.genome(venv).sample(np.random.default_rng(seed), genes)
        return PopulationPolicy([target.policy(venv, x) for x in sample], 1)

    episodes, obs, layout = trace({"params": leg, "tip_load": tip_load}, population, genes)
    widths = np.array([[e["metrics"]["width_x_m"], e["metrics"]["width_y_m"]] for e in episodes])
    hip = layout.get(obs, "joint_angle")[..., 0]
    low, high = leg.hip_range
    on_stop = (hip < low + STOP_BAND) | (hip > high - STOP_BAND)
    return widths, on_stop.mean(axis=0)


def load_effect(leg: CyclicLeg, genes: int, seed: int = 0) -> dict:
    """Random genes (drawn from `seed`) without and with the load on `leg`: best f per task of
    each load, the share of genes whose f moves the paper's way with the load, median X and Y
    ratios (loaded / unloaded) and the loaded hip's mean share of the trial on a stop."""
    (w0, _), (w5, stop) = random_genes(leg, genes, 0.0, seed), random_genes(leg, genes, TIP_LOAD, seed)
    out = {
        "x_ratio": float(np.median(w5[:, 0] / w0[:, 0])),
        "y_ratio": float(np.median(w5[:, 1] / w0[:, 1])),
        "hip_on_stop": float(stop.mean()),
    }
    for task in TASKS:
        f0, f5 = evaluation(task, *w0.T, leg), evaluation(task, *w5.T, leg)
        out[task] = (float(f0.max()), float(f5.max()), float(np.mean(PAPER_SIGN[task] * (f5 - f0) > 0)))
    return out


def variants(leg: CyclicLeg) -> dict[str, CyclicLeg]:
    """The leg and variants of its hip stop's elasticity and of its damping."""
    return {
        "the model": leg,
        "bouncy stops (damping ratio 0.1)": dataclasses.replace(leg, stop_solref=(leg.stop_solref[0], 0.1)),
        "PAM damping 157 N s/m": dataclasses.replace(leg, pam_damping=157.0),
        "light damping (PAM 20 N s/m, joint 0.5 N m s/rad)": dataclasses.replace(
            leg, pam_damping=20.0, joint_damping=0.5
        ),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--genes", type=int, default=20, help="random genes driven with and without the load")
    parser.add_argument("--gene-seed", type=int, default=0, help="seed the random genes are drawn from")
    parser.add_argument("--hip-angle-from", default=LEG.hip_angle_from, choices=HIP_ANGLE_FROM)
    args = parser.parse_args()
    leg = dataclasses.replace(LEG, hip_angle_from=args.hip_angle_from)
    print(f"θ1 measured from the {leg.hip_angle_from}")

    free = make_muscles(1, leg).free_contraction([leg.p_low, leg.p_high])
    print(
        f"straight-fiber PAM free contraction: {100 * free[0]:.1f} % at P_l, {100 * free[1]:.1f} % at P_h, "
        f"geometric limit {100 * MAX_CONTRACTION:.1f} %"
    )
    k_low, k_high = joint_stiffness(leg, -1.0), joint_stiffness(leg, 1.0)
    print(
        f"joint stiffness (N m/rad), both low: hip {k_low[0]:.2f}, knee {k_low[1]:.2f}; both high: hip "
        f"{k_high[0]:.2f}, knee {k_high[1]:.2f}"
    )
    low, high = np.degrees(held_angles(leg, [ALL_LOW, ALL_HIGH]))
    print(
        f"all PAMs low: θ1 {low[0]:.1f}°, θ2 {low[1]:.1f}°; all high: θ1 {high[0]:.1f}°, θ2 {high[1]:.1f}° "
        f"(apart {abs(high[0] - low[0]):.1f}° and {abs(high[1] - low[1]):.1f}°)"
    )
    print(f"valve lag: {1000 * lag_t90(leg):.0f} ms from the switch to 90 % of the P_l -> P_h step")
    print(
        f"hip step overshoot: {100 * hip_overshoot(leg, 0.0):.0f} % without load, "
        f"{100 * hip_overshoot(leg, TIP_LOAD):.0f} % with {TIP_LOAD} kg"
    )

    print("\nquasi-static envelope (9 held postures):")
    print("| tip load (kg) | X (mm) | Y (mm) | f1 | f2 |\n|---|---|---|---|---|")
    for load in (0.0, TIP_LOAD):
        width_x, width_y = static_envelope(leg, load)
        f1, f2 = (evaluation(task, width_x, width_y, leg) for task in ("large", "horizontal"))
        print(f"| {load:.1f} | {1000 * width_x:.0f} | {1000 * width_y:.0f} | {f1:.3f} | {f2:.3f} |")

    print("\nFig. 7's waves on both joints (default rectangle_wave, episode seed 0):")
    print("| tip load (kg) | f1 | f2 | f3 | X (mm) | Y (mm) |\n|---|---|---|---|---|---|")
    for load in (0.0, TIP_LOAD):
        width_x, width_y = fig7_widths(leg, load)
        fs = " | ".join(f"{evaluation(task, width_x, width_y, leg):.3f}" for task in TASKS)
        print(f"| {load:.1f} | {fs} | {1000 * width_x:.0f} | {1000 * width_y:.0f} |")

    print(
        f"\n{args.genes} random genes (seed {args.gene_seed}), each without / with {TIP_LOAD} kg: best f1, f2, f3 and "
        "the share of genes whose f moves the paper's way with the load (f1, f2 lower, f3 higher)"
    )
    print(
        "| variant | f1, 0 / 0.5 kg | f2, 0 / 0.5 kg | f3, 0 / 0.5 kg | paper's way f1, f2, f3 | median X, Y ratio "
        "| loaded hip on a stop |\n|---|---|---|---|---|---|---|"
    )
    for name, variant in variants(leg).items():
        e = load_effect(variant, args.genes, args.gene_seed)
        best = " | ".join(f"{e[t][0]:.3f} / {e[t][1]:.3f}" for t in TASKS)
        share = ", ".join(f"{100 * e[t][2]:.0f} %" for t in TASKS)
        print(
            f"| {name} | {best} | {share} | {e['x_ratio']:.2f}, {e['y_ratio']:.2f} | {100 * e['hip_on_stop']:.0f} % |"
        )

    coarse, fine = (dataclasses.replace(leg, pneumatic_dt=dt) for dt in (leg.pneumatic_dt, 0.001))
    f5, f1 = (evaluation("large", *fig7_widths(p, 0.0), p) for p in (coarse, fine))
    print(f"\npneumatic step 5 ms vs 1 ms: f1 = {f5:.4f} vs {f1:.4f} (difference {abs(f5 - f1):.1e})")

    axes, directions = manipulability_ellipse(*inverse_kinematics(0.0, -0.6, leg), leg)
    angle = np.degrees(np.arctan2(abs(directions[1, 0]), abs(directions[0, 0])))
    print(
        f"manipulability ellipse at [0, -600] mm: semi-axes {axes[0]:.3f} and {axes[1]:.3f} m/rad "
        f"(ratio {axes[0] / axes[1]:.1f}), major axis {angle:.1f}° from the horizontal"
    )


if __name__ == "__main__":
    main()
