"""PAM/WristOrthosis-v1: the paper-vs-simulation numbers of docs/results/wrist_orthosis.md (Meng2015).

The `model_based_pd` baseline in `action_mode="pressure"` (the env runs the eq. 9 pressure loop
and measures its error: in the default duty mode there is no desired pressure and no
`pressure_error_max_mbar`) over whole episodes (40 s, about one trajectory
period), one world per seed through the one episode runner
(`pam_envs.training.evaluate.run_episodes`; world i of the batch is the single env seeded alike),
for random patients (the env's default draw) and variants: the muscles' hysteresis at other
half-widths (`--hysteresis`, the sensitivity of the angle error to that assumption), the load
cells' forces fed to the static model literally, and a stiff (impaired) wrist that reaches the
torque limit (Meng2015 Fig. 8). Also the 5x5 surface's error on the simulated muscle.
Throughput is `benchmarks/throughput.py`'s (docs/results/performance.md).

    OMP_NUM_THREADS=1 python -m experiments.wrist_orthosis [--steps 2000] [--seeds 0 1 2] [--hysteresis 0 20 60]
"""

import argparse

import numpy as np

import pam_envs  # noqa: F401  (registers the ids)
from pam_envs.baselines import make_baseline
from pam_envs.baselines.wrist_orthosis import calibrate, equilibrium_stroke
from pam_envs.envs.base import task_of
from pam_envs.robots.wrist_orthosis import DEG, ROBOT
from pam_envs.training.evaluate import Step, make_vec, run_episodes

ENV_ID = "PAM/WristOrthosis-v1"
IMPAIRED = {"impairment": (1.0, 1.0), "stiffness": (1.5, 1.5)}  # 6 N m/rad


def episodes(seeds: list[int], steps: int, env_kwargs=None, policy_kwargs=None) -> list[tuple[dict, dict]]:
    """One whole episode per seed, as the worlds of one vector env in pressure mode; per seed the
    metrics and the extras (first reversal, torque there, F1 + F2 variation, stiffness)."""
    vec = make_vec(ENV_ID, len(seeds), {"action_mode": "pressure", **(env_kwargs or {})}, max_episode_steps=steps)
    observations, torques, stiffness = [], [], []

    def trace(step: Step) -> None:
        if step.index == 1:  # the patients drawn at the reset, before any world starts its next episode
            stiffness.append(task_of(vec).hand["stiffness"].copy())
        obs = np.array(step.obs, dtype=float)
        for world in np.flatnonzero(step.done):  # the episode's last observation, not the next one's first
            obs[world] = step.info["final_obs"][world]
        observations.append(obs)
        torques.append(np.array(step.info["torque_nm"], dtype=float))

    try:
        policy = make_baseline(ENV_ID, "model_based_pd", env=vec, **(policy_kwargs or {}))
        results = run_episodes(vec, policy, seeds, on_step=trace)
        layout = task_of(vec).layout
    finally:
        vec.close()
    observations, torques = np.array(observations), np.array(torques)
    out = []
    for world, result in enumerate(results):
        reference = layout.get(observations[:, world], "reference_angle")
        speed = layout.get(observations[:, world], "reference_speed")
        total = layout.get(observations[:, world], "wire_force").sum(axis=1)
        reversals = np.flatnonzero(np.diff(np.sign(speed)) != 0)
        extra = {
            "first_reversal_deg": abs(reference[reversals[0]]) / DEG if reversals.size else float("nan"),
            "torque_at_reversal_nm": abs(torques[reversals[0], world]) if reversals.size else float("nan"),
            "force_sum_cv": total.std() / total.mean(),
            "stiffness": stiffness[0][world],
        }
        out.append((result["metrics"], extra))
    return out


def surface_error() -> tuple[float, float]:
    """RMS and max error (mbar) of the fitted surface on the simulated DMSP-20 (1-5 bar, 50-350 N, ±30°)."""
    law, surface = ROBOT.force_law(), calibrate()
    rng = np.random.default_rng(0)
    p, load = rng.uniform(1e5, 5e5, 20000), rng.uniform(50.0, 350.0, 20000)
    stroke = equilibrium_stroke(law, p, load)
    inside = np.isfinite(stroke) & (stroke > 0.004) & (stroke < 0.0195)
    error = surface(load[inside], stroke[inside]) - p[inside]
    return np.sqrt(np.mean(error**2)) / 100.0, np.abs(error).max() / 100.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="env steps per episode (50 Hz)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2], help="reset seeds, one world each")
    parser.add_argument(
        "--hysteresis",
        type=float,
        nargs="*",
        default=[0.0, 20.0, 60.0],
        help=f"other hysteresis half-widths (N) to run beside the default {ROBOT.hysteresis:.0f} N",
    )
    args = parser.parse_args()
    print(f"seeds {args.seeds}")

    rms, worst = surface_error()
    print(f"5x5 surface vs the simulated DMSP-20 (1-5 bar, 50-350 N, ±30°): RMS {rms:.1f} mbar, max {worst:.1f} mbar")

    cases = [(f"random patient, {ROBOT.hysteresis:.0f} N", {}, {})]
    cases += [(f"hysteresis {h:.0f} N", {"hysteresis": h}, {}) for h in args.hysteresis]
    cases += [("loads as measured", {}, {"loads": "measured"}), ("impaired (6 N m/rad)", {"patient": IMPAIRED}, {})]
    print(
        f"\n{'case':<24}{'seed':>7}{'K N m/rad':>10}{'angle RMSE °':>13}{'p err max mbar':>15}{'violations':>11}"
        f"{'ΔF std N':>9}{'ΣF cv':>7}{'1st reversal °':>15}{'T there N m':>12}"
    )
    for name, env_kwargs, policy_kwargs in cases:
        rows = episodes(args.seeds, args.steps, env_kwargs, policy_kwargs)
        for seed, (m, x) in zip(args.seeds, rows):
            print(
                f"{name:<24}{seed:>7}{x['stiffness']:>10.2f}{m['angle_rmse_deg']:>13.2f}"
                f"{m['pressure_error_max_mbar']:>15.1f}{m['torque_limit_violations']:>11.0f}"
                f"{m['differential_force_std_n']:>9.1f}{x['force_sum_cv']:>7.2f}{x['first_reversal_deg']:>15.1f}"
                f"{x['torque_at_reversal_nm']:>12.2f}"
            )
        angle = [m["angle_rmse_deg"] for m, _ in rows]
        print(f"{name:<24}{'range':>7}{'':>10}{min(angle):>6.2f}-{max(angle):<6.2f}")
    print(
        f"\npaper (Meng2015 §IV, Fig. 8-10): angle error 6°, pressure error under 25 mbar, forces at a constant "
        f"level, reversal at the torque limit ({ROBOT.torque_limit} N m here) before the angle limit "
        f"({ROBOT.angle_limit_deg:.0f}° here)"
    )


if __name__ == "__main__":
    main()
