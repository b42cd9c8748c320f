"""Lei2017 on PAM/QuadrupedLeg-v1: the paper-vs-simulation numbers of docs/results/quadruped_leg.md.

    OMP_NUM_THREADS=1 python -m experiments.quadruped_leg [--drop-seeds 0 ... 9] [--stiffness-seeds 0 1 2]
        [--hop-seeds 0 1 2]

Prints: for the three ellipses of Lei2017 Fig. 7 the planner's joint stiffness beside a numerical
derivative of the simulated joint torques; the stiffness tracking error of each baseline; the
peak ground reaction forces (overall, in stance after the impact, raw), the ankle's deflection and
stored energy, bottoming out, coming to rest, the foot ball's sink and the land return of each
baseline over seeded drops (Lei2017 eq. 4's share of the forebody on the slider, the whole
forebody, and the share with the ankle locked), beside the impulse that stops the foot; a
compliance budget of the landings (the joint stiffness realized by the muscles while the leg is
loaded, beside the planned, the regulated and the closed-chamber values, and the part of the peak
force that stops the body); the hop error of each baseline. Each row's seeds run as the worlds of
one vector env through `run_episodes`. Throughput is benchmarks/throughput.py's.
"""

import argparse
from dataclasses import replace

import gymnasium as gym
import mujoco
import numpy as np

import pam_envs  # noqa: F401  (registers the ids)
from pam_envs.baselines.quadruped_leg import BASELINES, model_joint_stiffness, spring_pressures
from pam_envs.envs.base import task_of
from pam_envs.envs.quadruped_leg import (
    GRF_WINDOW,
    IMPACT_TIME,
    PNEUMATIC_DT,
    QuadrupedLegTask,
    QuadrupedLegVectorEnv,
)
from pam_envs.robots.quadruped_leg import (
    FIG7_ELLIPSES,
    LEG,
    G,
    closed_chamber_stiffness,
    desired_joint_stiffness,
    jacobian,
    joint_stiffness,
    static_torques,
)
from pam_envs.training.evaluate import make_vec, run_episodes

ENV_ID = "PAM/QuadrupedLeg-v1"
EPISODE_STEPS = 1000  # the registered limit: 10 s
LOCKED_ANKLE = 300.0  # N m/rad: the ankle nearly rigid (0.1° standing; much stiffer is unstable at 0.5 ms steps)
BASELINE_RUNS = (
    ("stiffness_ellipse", {}),
    ("fixed_cocontraction", {}),
    ("fixed_cocontraction", {"pressure": 0.8e6}),
)
SOFT_RUN = ("fixed_cocontraction", {"pressure": 0.2e6})  # bottoms out at a lower peak: the land reward must not pay it
# Landing plans the shipped one was chosen against ("Choices and why"): Fig. 7(d)'s ellipse at
# q* = (20°, 45°) carrying the whole weight, and the unconstrained search's best, whose hip
# extensor saturates
OTHER_PLANS = (
    (
        "stiffness_ellipse",
        {
            "ellipse_a": 3.6,
            "ellipse_b": 24.4,
            "ellipse_theta": 0.75 * np.pi,
            "stance_hip": float(np.radians(20.0)),
            "stance_knee": float(np.radians(45.0)),
            "support": 1.0,
        },
    ),
    (
        "stiffness_ellipse",
        {
            "ellipse_a": 2.10,
            "ellipse_b": 18.45,
            "ellipse_theta": 1.90,
            "stance_hip": float(np.radians(7.0)),
            "stance_knee": float(np.radians(52.6)),
            "support": 0.5,
        },
    ),
)
NO_PID = {"hip_kp": 0.0, "hip_ki": 0.0, "knee_kp": 0.0, "knee_ki": 0.0}


def fig7_check(q):
    """Per Fig. 7 ellipse at the joint angles `q` (rad): the ellipse, eq. 23's joint stiffness, the
    planner's (the Chou model at its pressures), the simulated muscles' -dτ/dθ (central
    differences of the env's muscle torques at those pressures) and the pressures (Pa)."""
    env = gym.make(ENV_ID, task="stiffness", sensor_noise=0.0)
    env.reset(seed=0)
    task, physics = task_of(env), env.unwrapped.physics
    h, rows = 1e-4, []
    for ellipse in FIG7_ELLIPSES:
        k_desired = desired_joint_stiffness(q, *ellipse)
        p = spring_pressures(q, k_desired, static_torques(q, LEG.weight))
        k_planned = model_joint_stiffness(q, p)
        numeric = np.array(
            [
                -(task.muscle_torques(physics, q + h * e, p)[i] - task.muscle_torques(physics, q - h * e, p)[i])
                / (2 * h)
                for i, e in enumerate(np.eye(2))
            ]
        )
        rows.append((ellipse, k_desired, k_planned, numeric, p))
    env.close()
    return rows


def episodes(name, params, seeds, env_kwargs, steps=EPISODE_STEPS, on_step=None, venv=None):
    """Baseline `name` (`params` to it) for one episode per seed, the seeds as the worlds of one
    vector env (`env_kwargs` to it, or `venv`), at most `steps` steps: `run_episodes`' results."""
    venv = venv or make_vec(ENV_ID, len(seeds), env_kwargs, max_episode_steps=steps)
    try:
        return run_episodes(venv, BASELINES[name](venv, **params), list(seeds), on_step=on_step)
    finally:
        venv.close()


def foot_momentum(model, data) -> tuple[float, float]:
    """Normal impulse (N s) that stops the foot now if it sticks: the z row of Λ v, with
    Λ = (J M^-1 J^T)^-1 the leg's inertia seen at the foot ball (x, z) and v its velocity; and
    the leg's kinetic energy (J)."""
    jac = np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jac, None, model.site("foot").id)
    jac = jac[[0, 2]]
    inertia = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, inertia)
    impulse = -float((np.linalg.inv(jac @ np.linalg.solve(inertia, jac.T)) @ jac @ data.qvel)[1])
    return impulse, 0.5 * float(data.qvel @ inertia @ data.qvel)


def landings(name, params, seeds, env_kwargs):
    """One drop per seed: each drop's last metrics, with "momentum" and "energy": the foot's
    momentum and the leg's kinetic energy at the start of the touchdown step, "largest": the
    largest hip, knee and ankle angles (rad), "rest": whether it came to rest within the episode,
    "return": the sum of the rewards, "sink": the foot ball's largest sink (m, at the 100 Hz
    steps), "stops": whether the hip, knee and ankle reached their bottoming-out angles there."""
    n = len(seeds)
    venv = make_vec(ENV_ID, n, env_kwargs, max_episode_steps=EPISODE_STEPS)
    task, physics = task_of(venv), venv.unwrapped.physics
    model = physics.world_model(0)  # the kinematics and inertia (no actuator quantity read)
    before, touched = np.zeros((n, 2)), np.zeros((n, 2))
    largest, sink, landed = np.full((n, 3), -np.inf), np.zeros(n), np.zeros(n, bool)

    def on_step(step):
        live = step.active & ~step.done  # a world that just ended shows its next episode
        np.maximum(largest, physics.qpos[:, 1:4], out=largest, where=live[:, None])
        np.maximum(sink, -task.foot_clearance(physics), out=sink, where=live)
        touching = live & ~landed & (step.info["metrics"]["peak_grf_raw_n"] > 0.0)  # the first touchdown step
        touched[touching] = before[touching]
        landed[touching] = True
        for w in np.flatnonzero(live & ~landed):
            before[w] = foot_momentum(model, physics.world_data(w))

    results = episodes(name, params, seeds, env_kwargs, on_step=on_step, venv=venv)
    return [
        {
            **r["metrics"],
            "momentum": touched[w, 0],
            "energy": touched[w, 1],
            "largest": largest[w],
            "rest": float(r["length"] < EPISODE_STEPS),
            "return": r["return"],
            "sink": sink[w],
            "stops": largest[w] >= task.flexion_stops,
        }
        for w, r in enumerate(results)
    ]


class RecordingTask(QuadrupedLegTask):
    """The task, keeping every world's samples at every pneumatic step from its construction on:
    foot force (N), forebody velocity (m/s), θ2, θ3 (rad), the four pressures (Pa) and the muscle
    torques τ = M F (N m), (worlds, 10) per sample."""

    def bind(self, physics):
        super().bind(physics)
        self.samples = []

    def after_pneumatic_step(self, physics):
        super().after_pneumatic_step(physics)
        bank = physics.bank
        self.samples.append(
            np.column_stack(
                [
                    self.foot_force(physics),
                    physics.qvel[:, 0],
                    physics.qpos[:, 1:3],
                    bank.pressure,
                    bank.force @ LEG.moment_arms.T,
                ]
            )
        )


class RecordingLegs(QuadrupedLegVectorEnv):
    task_class = RecordingTask


def compliance_budget(rec, slider_mass):
    """One drop's samples `rec` (RecordingTask's columns) loaded from touchdown to the peak of the
    20 ms-mean foot force: the realized joint stiffness -Δτ/Δθ; at touchdown the regulated
    stiffness (constant pressures, what the planner plans), the closed-chamber one (no air through
    the valves) and the vertical foot stiffness K_F[x, x] = (J^-T K_q J^-1)[x, x] of the latter
    (Lei2017 eq. 21, at eq. 1's point); the part of the peak force that decelerates the forebody,
    m_b (a + g)."""
    force, vz, q, p, tau = rec[:, 0], rec[:, 1], rec[:, 2:4], rec[:, 4:8], rec[:, 8:10]
    touch = int(np.argmax(force > 0))
    mean = np.convolve(force, np.ones(GRF_WINDOW) / GRF_WINDOW)[: len(force)]
    peak = touch + int(np.argmax(mean[touch:]))
    realized = -(tau[peak] - tau[touch]) / (q[peak] - q[touch])
    lengths = LEG.muscle_lengths(q[touch])
    closed = joint_stiffness(closed_chamber_stiffness(p[touch], lengths))
    inverse = np.linalg.inv(jacobian(q[touch]))
    vertical = (inverse.T @ np.diag(closed) @ inverse)[0, 0]
    body = slider_mass * ((vz[peak] - vz[peak - GRF_WINDOW]) / (GRF_WINDOW * PNEUMATIC_DT) + G)
    return {
        "realized": realized,
        "regulated": model_joint_stiffness(q[touch], p[touch]),
        "closed": closed,
        "vertical": vertical,
        "peak": mean[peak],
        "body": body,
        "time": (peak - touch) * PNEUMATIC_DT,
    }


def budgets(name, params, seeds, body_mass, drops, steps=100):
    """`compliance_budget` of one drop per seed (`steps` steps each: past the peak) and the policy."""
    venv = RecordingLegs(
        len(seeds), task="land", body_mass=body_mass, drop_height=drops, max_episode_steps=steps, nthread=1
    )
    task = task_of(venv)
    policy = BASELINES[name](venv, **params)
    try:
        run_episodes(venv, policy, list(seeds))
    finally:
        venv.close()
    samples = np.array(task.samples)  # (samples, worlds, 10)
    return [compliance_budget(samples[:, w], task.leg.slider_mass) for w in range(len(seeds))], policy


def print_fig7():
    q = np.radians([25.0, 50.0])
    print("Lei2017 Fig. 7 ellipses at θ2 = 25°, θ3 = 50° (k in N m/rad: eq. 23 | planned | -dτ/dθ of the sim)")
    for ellipse, k_desired, k_planned, numeric, p in fig7_check(q):
        error = np.max(np.abs(numeric - k_planned) / k_planned)
        print(
            f"  (a, b, θ) = ({ellipse[0]}, {ellipse[1]}, {ellipse[2]:.3f}): desired {np.round(k_desired, 3)}"
            f" planned {np.round(k_planned, 3)} simulated {np.round(numeric, 3)} (max rel. diff {error:.1e}),"
            f" pressures {np.round(p / 1e6, 3)} MPa"
        )


def print_tracking(seeds):
    print(f"\nstiffness task: RMS of k - k* over 10 s on seeds {list(seeds)} (N m/rad)")
    for name, params in (BASELINE_RUNS[0], ("stiffness_ellipse", NO_PID)) + BASELINE_RUNS[1:]:
        rmse = [r["metrics"]["stiffness_rmse_nm_per_rad"] for r in episodes(name, params, seeds, {"task": "stiffness"})]
        print(f"  {name} {params or ''}: {np.mean(rmse):.3f} (per seed {np.round(rmse, 3)})")


def print_landings(seeds):
    for body_mass, ankle_stiffness in (
        (LEG.slider_mass, LEG.ankle_stiffness),
        (LEG.m1, LEG.ankle_stiffness),
        (LEG.slider_mass, LOCKED_ANKLE),
    ):
        kwargs = {"task": "land", "body_mass": body_mass, "params": replace(LEG, ankle_stiffness=ankle_stiffness)}
        print(
            f"\nland task, {body_mass} kg on the slider, ankle {ankle_stiffness:g} N m/rad: drops of 0.1-0.3 m on"
            f" seeds {list(seeds)} (ground force in N: peak of the 20 ms mean | its peak from"
            f" {IMPACT_TIME * 1e3:.0f} ms after touchdown | raw 500 Hz peak; the foot ball's momentum / 20 ms;"
            f" largest ankle deflection, stop at {np.degrees(LEG.ankle_range[1]):.0f}°, and its spring's energy"
            f" there / the kinetic energy at touchdown; stops sampled at 100 Hz; the foot ball's largest sink;"
            f" the land return)"
        )
        nominal = body_mass == LEG.slider_mass and ankle_stiffness == LEG.ankle_stiffness
        runs = BASELINE_RUNS + (SOFT_RUN,) * nominal + OTHER_PLANS
        table = [(name, params, landings(name, params, seeds, kwargs)) for name, params in runs]
        for name, params, runs in table:
            peak, stance, raw, momentum, energy, largest, stops = (
                np.array([m[key] for m in runs])
                for key in (
                    "peak_grf_n",
                    "peak_grf_stance_n",
                    "peak_grf_raw_n",
                    "momentum",
                    "energy",
                    "largest",
                    "stops",
                )
            )
            ankle = largest[:, 2]
            stored = 0.5 * ankle_stiffness * ankle**2 / energy
            out, rest = (int(sum(m[key] for m in runs)) for key in ("bottomed_out", "rest"))
            returns = [m["return"] for m in runs]
            print(
                f"  {name} {params or ''}: peak {peak.mean():.1f} ± {peak.std():.1f}, stance"
                f" {stance.mean():.1f} ± {stance.std():.1f}, raw {raw.mean():.1f}, momentum"
                f" {momentum.mean() / 0.02:.1f}, ankle {np.degrees(ankle.max()):.0f}° ({stored.mean():.0%} ±"
                f" {stored.std():.0%}), bottomed out {out}/{len(seeds)} (hip/knee/ankle"
                f" {'/'.join(str(n) for n in stops.sum(axis=0))}), at rest {rest}/{len(seeds)}, sink"
                f" {1e3 * max(m['sink'] for m in runs):.1f} mm (Hertz at the raw peak"
                f" {1e3 * LEG.hertz_sink(raw.max()):.1f} mm), return {np.mean(returns):.1f} ({min(returns):.1f} to"
                f" {max(returns):.1f})"
            )
        planner, fixed = (np.array([m["peak_grf_n"] for m in runs]) for _, _, runs in table[:2])
        cut, saved = 1.0 - planner / fixed, fixed - planner
        print(
            f"  planner below fixed 0.5 MPa on {int(np.sum(cut > 0))}/{len(seeds)} drops, by {saved.min():.1f}-"
            f"{saved.max():.1f} N ({cut.min():.1%}-{cut.max():.1%}; paired {saved.mean():.1f} ±"
            f" {saved.std(ddof=1):.1f} N)"
        )


def print_budgets():
    print(
        "\ncompliance budget of the landings (5 drops each; joint stiffness (hip, knee) in N m/rad: realized"
        " -Δτ/Δθ from touchdown to the peak | regulated at touchdown (constant pressure) | closed chamber;"
        " vertical foot stiffness of the closed chamber, N/m; the forebody's part of the peak)"
    )
    for body_mass, drops in ((LEG.slider_mass, (0.1, 0.3)), (LEG.m1, (0.05, 0.15))):
        print(f"  {body_mass} kg on the slider, drops of {drops[0]}-{drops[1]} m:")
        for name, params in BASELINE_RUNS:
            runs, policy = budgets(name, params, range(5), body_mass, drops)
            mean = {key: np.mean([r[key] for r in runs], axis=0) for key in runs[0]}
            planned = ""
            if name == "stiffness_ellipse":
                par = policy.params
                k = desired_joint_stiffness(policy.stance, par.ellipse_a, par.ellipse_b, par.ellipse_theta)
                planned = f" planned {np.round(k, 1)} |"
            print(
                f"    {name} {params or ''}:{planned} realized {np.round(mean['realized'], 1)} | regulated"
                f" {np.round(mean['regulated'], 1)} | closed {np.round(mean['closed'], 1)};"
                f" K_F[x, x] {mean['vertical']:.0f}; peak {mean['peak']:.1f} N at {mean['time'] * 1e3:.0f} ms,"
                f" the forebody's {mean['body']:.1f} N ({mean['body'] / mean['peak']:.0%}), the links' and foot's"
                f" {mean['peak'] - mean['body']:.1f} N"
            )


def print_hops(seeds):
    print(f"\nhop task: mean |apex - target| over 10 s on seeds {list(seeds)} (m)")
    for name in ("hop_thrust", "fixed_cocontraction"):
        runs = [r["metrics"] for r in episodes(name, {}, seeds, {"task": "hop"})]
        error = [m["hop_height_error_m"] for m in runs]
        bottomed = int(sum(m["bottomed_out"] for m in runs))
        print(f"  {name}: {np.mean(error):.4f} (per seed {np.round(error, 4)}), bottomed out {bottomed}/{len(seeds)}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drop-seeds", type=int, nargs="+", default=list(range(10)), help="one drop per seed")
    parser.add_argument("--stiffness-seeds", type=int, nargs="+", default=[0, 1, 2], help="10 s stiffness episodes")
    parser.add_argument("--hop-seeds", type=int, nargs="+", default=[0, 1, 2], help="10 s hop episodes")
    parser.add_argument("--no-budget", action="store_true", help="skip the Fig. 7 check and the compliance budget")
    args = parser.parse_args()
    if not args.no_budget:
        print_fig7()
    print_tracking(args.stiffness_seeds)
    print_landings(args.drop_seeds)
    if not args.no_budget:
        print_budgets()
    print_hops(args.hop_seeds)


if __name__ == "__main__":
    main()
