"""PAM/KneeExo-v1 against Chandrapal2011: the paper-vs-simulation numbers of docs/results/knee_exo.md.

1. The valve's mean flow against PWM duty (Fig. 7.13): dead band and saturation.
2. The 2 Hz, 17 % rectified-sinusoid track (§7.5.4.1, Figs. 7.23-7.24): the untrained fuzzy
   controller against the SOFC with the table trained for 80 s (`baselines/data/knee_exo_sofc.npz`,
   baseline `sofc`, frozen), tracking RMSE over 10 s episodes, mean over `--seeds` (the
   controllers read only the noise-free encoder, so seeds differ only with `randomize`: muscle
   strength, valve area and delays drawn per episode within ±20 %); `--retrain` first retrains the
   table (80 s of simulated training, as the paper).
3. Step responses of Table 7.3 (5 / 10 / 15 % with the 4.55 kg load, 10 % without): mean
   |error| over the last second of a 10 s episode, for `fuzzy`, `sofc` (the trained table
   frozen, the paper's protocol: §7.7 runs the trained surface as a fixed array) and
   `sofc_online` (the same table learning within each episode, the paper's next step, §7.7).

Each row runs its seeds as the worlds of one vector env through the one episode runner
(`pam_envs.training.evaluate.run_episodes`; world i seeded like `gym.make` reset with that seed).
Throughput is `benchmarks/throughput.py`'s (docs/results/performance.md).

With `--plot FILE`, also draws the 2 Hz tracking of both controllers over 2 s (the simulated
counterpart of Figs. 7.23-7.24).

    python -m experiments.knee_exo [--seeds 0 1 2] [--retrain] [--plot docs/results/knee_exo_track.png]
"""

import argparse
import time

import numpy as np

import pam_envs  # noqa: F401  (registers the ids)
from pam_envs.baselines import make_baseline
from pam_envs.baselines.knee_exo import train_sofc
from pam_envs.envs.knee_exo import make_valves, observation_layout
from pam_envs.pneumatics.constants import P_ATM, RHO_ANR
from pam_envs.robots.knee_exo import EXO
from pam_envs.training.evaluate import Step, make_vec, run_episodes

ENV_ID = "PAM/KneeExo-v1"
TABLE_7_3 = ((0.05, "rig", 1.2), (0.10, "rig", 1.76), (0.15, "rig", 1.25), (0.10, "none", 0.07))
EPISODE = 1000  # steps: 10 s at 100 Hz
STEP_CONTROLLERS = ("fuzzy", "sofc", "sofc_online")


def valve_curve(duties):
    """Mean inflow (l/min ANR) over the third PWM period into a chamber at atmosphere."""
    out = []
    for duty in duties:
        valve = make_valves()
        valve.set_command(valve.duty_from_signed(np.array([[duty]])))
        for k in range(3):
            inflow, _ = valve.mass_flows(np.array([k * 0.01]), 0.01, np.array([[P_ATM]]), np.array([[1e-3]]))
        out.append(inflow[0, 0] / RHO_ANR * 60e3)
    return np.array(out)


def episodes(name: str, seeds: list[int], steps: int = EPISODE, on_step=None, **env_kwargs) -> list[dict]:
    """Each seed's final metrics of one `steps`-step episode of baseline `name`, one world per seed."""
    vec = make_vec(ENV_ID, len(seeds), env_kwargs, max_episode_steps=steps)
    try:
        results = run_episodes(vec, make_baseline(ENV_ID, name, env=vec), seeds, on_step=on_step)
    finally:
        vec.close()
    return [r["metrics"] for r in results]


def mean_metric(results: list[dict], name: str) -> float:
    return float(np.mean([m[name] for m in results]))


def last_observations(step: Step) -> np.ndarray:
    """Each world's observation after `step` (its episode's last one where it just ended)."""
    obs = np.array(step.obs, dtype=float)
    for world in np.flatnonzero(step.done):
        obs[world] = step.info["final_obs"][world]
    return obs


def track_trace(name: str, steps: int) -> tuple[list, list, float]:
    """Reference and contraction (%) at each of the first `steps` steps of the 2 Hz track under
    baseline `name` (seed 0), and the tracking RMSE (%) over them."""
    layout = observation_layout("track")
    ref, eps = [], []

    def trace(step: Step) -> None:
        ref.append(100 * layout.get(last_observations(step)[0], "reference"))
        eps.append(100 * step.info["contraction"][0])

    (metrics,) = episodes(name, [0], steps, on_step=trace, task="track")
    return ref, eps, metrics["tracking_rmse_pct"]


def plot_tracking(path, seconds=2.0):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = int(round(seconds * EXO.control_hz))
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.2), sharey=True)
    titles = ("before training (fuzzy table)", "after 80 s of SOFC training")
    for ax, name, title in zip(axes, ("fuzzy", "sofc"), titles):
        ref, eps, rmse = track_trace(name, steps)
        t = np.arange(1, steps + 1) / EXO.control_hz
        ax.plot(t, ref, "k--", label="reference")
        ax.plot(t, eps, label="PAM contraction")
        ax.set_title(f"{title}: RMSE {rmse:.2f} %")
        ax.set_xlabel("time (s)")
    axes[0].set_ylabel("contraction (%)")
    axes[0].legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2], help="reset seeds, one world each")
    parser.add_argument("--retrain", action="store_true", help="retrain the SOFC table (80 s) first")
    parser.add_argument("--plot", help="save the 2 Hz tracking of both controllers to this image")
    args = parser.parse_args()
    print(f"seeds {args.seeds}")

    duties = np.linspace(0.0, 1.0, 11)
    flows = valve_curve(duties)
    print("1. valve mean flow vs duty (l/min ANR, into atmosphere, 600 kPa supply; Fig. 7.13):")
    print("   duty " + " ".join(f"{d:6.1f}" for d in duties))
    print("   flow " + " ".join(f"{f:6.1f}" for f in flows))
    fine = np.linspace(0.0, 1.0, 101)
    fine_flows = valve_curve(fine)
    dead = fine[fine_flows > 0][0]
    saturated = fine[np.isclose(fine_flows, fine_flows[-1], rtol=1e-6)][0]
    print(
        f"   dead band up to duty {dead - 0.01:.2f} (t1/Tc = 0.10), saturation from {saturated:.2f} (1 - t3/Tc = 0.90)"
    )

    if args.retrain:
        start = time.perf_counter()
        train_sofc()
        print(f"   (SOFC table retrained for 80 s of simulated time in {time.perf_counter() - start:.0f} s)")
    if args.plot:
        plot_tracking(args.plot)
    print("2. 2 Hz 17 % track, tracking RMSE (contraction, percentage points), 10 s episodes:")
    for load, randomize in (("rig", 0.0), ("rig", 0.2), ("leg", 0.0)):
        row = []
        for name in ("fuzzy", "sofc"):
            results = episodes(name, args.seeds, task="track", load=load, randomize=randomize)
            row.append((mean_metric(results, "tracking_rmse_pct"), mean_metric(results, "air_used_g")))
        (f, fa), (s, sa) = row
        print(
            f"   load={load:<4} randomize={randomize:.1f}  fuzzy {f:5.2f} % ({fa:.2f} g air)  "
            f"SOFC trained 80 s {s:5.2f} % ({sa:.2f} g air)  -> error {100 * (s / f - 1):+.0f} %"
        )
    print("3. steps (Table 7.3): steady-state error, mean |error| over the last second (%):")
    print("   target  load   paper " + " ".join(f"{name:>11}" for name in STEP_CONTROLLERS))
    for target, load, paper in TABLE_7_3:
        step = {"task": "step", "step_target": target, "load": load}
        errors = [mean_metric(episodes(n, args.seeds, **step), "steady_state_error_pct") for n in STEP_CONTROLLERS]
        print(f"   {100 * target:4.0f} %  {load:<5} {paper:6.2f} " + " ".join(f"{e:11.2f}" for e in errors))


if __name__ == "__main__":
    main()
