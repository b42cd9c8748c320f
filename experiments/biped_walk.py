"""Li2025 on PAM/BipedWalk-v1: the walking statistics of `slip` and `slip_off` beside Li2025 §6,
Fig. 10's vertical and horizontal stance forces, the landings that set its touchdown transient,
Fig. 12's statistics, how `slip` copes with sensor noise, latency and randomized PAMs and valves,
with `--unseen` seeds 100, 101, ... (no search ran on them; they compared the final candidates),
with `--held-out` the 20 seeds drawn after the last choice (`HELD_OUT`), and the Fig. 10 / Fig. 12
plots (docs/results/biped_walk_grf.png, biped_walk_grf_com_angle.png). Each table's seeds run as
the worlds of one vector env through `run_episodes`. Throughput is benchmarks/throughput.py's.

    OMP_NUM_THREADS=1 python -m experiments.biped_walk [--seeds 10] [--steps 2200] [--unseen 40] [--held-out]
"""

import argparse
from pathlib import Path

import numpy as np

import pam_envs  # noqa: F401  (registers the ids)
from pam_envs.baselines.biped_walk import BASELINES
from pam_envs.robots import biped
from pam_envs.training.evaluate import make_vec, run_episodes
from pam_envs.training.runs import package_versions

ENV_ID = "PAM/BipedWalk-v1"
PAPER = {"speed_mps": 0.26, "gait_cycle_s": 1.574, "stance_s": 0.853, "swing_s": 0.721, "double_support_s": 0.080}
PAPER_OFF = {"gait_cycle_s": 1.456, "stance_s": 0.745, "swing_s": 0.711, "double_support_s": 0.040}
RESULTS = Path(__file__).resolve().parents[1] / "docs" / "results"
WEIGHT = biped.PARAMS.total_mass * 9.81  # N
DURATIONS = ("gait_cycle_s", "stance_s", "swing_s", "double_support_s")
ROBUSTNESS = {
    "nominal (sensor noise as specified)": {},
    "no sensor noise": {"sensor_noise": 0.0},
    "sensor noise x2": {"sensor_noise": 2.0},
    "sensing 5 ms late (latency, one sample)": {"latency": 0.005},
    "PAM strength and valves ±2 % (randomize)": {"randomize": 0.02},
    "the same ±5 %": {"randomize": 0.05},
    "the same ±10 %": {"randomize": 0.10},
}
# drawn with secrets.randbelow(10**6) after the shipped robot was chosen, recorded before they ran
HELD_OUT = (78317, 116564, 161778, 187767, 211682, 260543, 291264, 340456, 342506, 430858)
HELD_OUT += (472212, 583587, 654737, 693955, 745478, 786554, 823888, 859448, 874053, 946851)
# the columns of a trace row
TIME, GRF, ANGLE, STANCE, VZ, KNEE = 0, slice(1, 5), slice(5, 7), slice(7, 9), 9, slice(10, 12)


def run(name, seeds, steps=2200, roots=False, **env_kwargs):
    """One trial of baseline `name` per seed (`env_kwargs` to the env), the seeds as the worlds of
    one vector env played by `run_episodes`: per seed the episode's metrics, the time it lasted
    after release (s), the fraction of it with neither foot on the ground and, with `roots`, the
    share of the stance legs' samples in which eq. 11 has a root for P_m6; and per seed its trace
    after release (`trace_of`: the env's force plate and switches, the sensed body vertical
    velocity and knee offsets)."""
    seeds = list(seeds)
    venv = make_vec(ENV_ID, len(seeds), env_kwargs, max_episode_steps=steps)
    params = env_kwargs.get("params", biped.PARAMS)
    layout, dt, law = venv.unwrapped.layout, venv.unwrapped.dt, biped.force_law(params)
    policy = BASELINES[name](venv)
    rows, found = [[] for _ in seeds], [[] for _ in seeds]

    def on_step(step):
        info = step.info
        for w in np.flatnonzero(step.active & info["released"]):
            obs = last_observation(step, w)
            q = layout.get(obs, "joint_angle")
            rows[w].append(
                [
                    step.index * dt,
                    *info["grf"][w].ravel(),
                    *info["grf_com_angle_deg"][w],
                    *info["stance"][w],
                    layout.get(obs, "vertical_velocity"),
                    q[1],
                    q[4],
                ]
            )
            if roots:
                found[w] += stance_roots(obs, layout, policy.stance[w], law, params)

    try:
        episodes = run_episodes(venv, policy, seeds, on_step=on_step)
    finally:
        venv.close()
    results, traces = [], []
    for w, episode in enumerate(episodes):
        trace = np.array(rows[w]).reshape(-1, 12)
        survival = trace[-1, TIME] - trace[0, TIME] + dt if trace.size else 0.0
        flight = float(np.mean(~trace[:, STANCE].any(axis=1))) if trace.size else 0.0
        results.append(
            {
                **episode["metrics"],
                "survival_s": survival,
                "flight_fraction": flight,
                "root_share": float(np.mean(found[w])) if found[w] else 0.0,
                "root_samples": len(found[w]),
            }
        )
        traces.append(trace)
    return results, traces


def mean_ci(values, rng, resamples=2000):
    """Mean and its 95 % bootstrap percentile interval (seeded)."""
    values = np.asarray(values, dtype=float)
    means = rng.choice(values, (resamples, values.size)).mean(axis=1)
    return values.mean(), *np.percentile(means, [2.5, 97.5])


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--steps", type=int, default=2200)
    parser.add_argument("--unseen", type=int, default=0, help="also run seeds 100, 101, ... (no search ran on them)")
    parser.add_argument("--held-out", action="store_true", help="also run the held-out seeds (HELD_OUT)")
    args = parser.parse_args()
    # The gait is chaotic: a MuJoCo or numpy release moves single seeds' outcomes.
    print(", ".join(f"{name} {version}" for name, version in package_versions().items()), "\n")

    names = ("slip", "slip_off")
    results, traces = {}, {}
    for name in names:
        results[name], traces[name] = run(name, range(args.seeds), args.steps)

    keys = [
        "steps",
        "survival_s",
        "distance_m",
        "speed_mps",
        "gait_cycle_s",
        "stance_s",
        "swing_s",
        "double_support_s",
        "flight_fraction",
        "alternating_fraction",
        "grf_com_angle_mean_deg",
        "grf_com_angle_var_deg2",
        "grf_com_angle_max_deg",
        "air_used_g",
        "fell",
    ]
    rng = np.random.default_rng(0)
    print(f"\n{args.seeds} seeds each; mean [95 % bootstrap CI] (min-max)\n")
    print("| metric | paper | slip | paper, no controller | slip_off |")
    print("|---|---|---|---|---|")
    for key in keys:
        cells = {}
        for name in names:
            values = np.array([m[key] for m in results[name]])
            if key in DURATIONS:  # 0 in a trial without that phase: averaged over the trials with it
                values = values[values > 0]
            if not values.size:
                cells[name] = "none"
                continue
            mean, low, high = mean_ci(values, rng)
            count = f"; {values.size} trials" if key in DURATIONS else ""
            cells[name] = f"{mean:.3f} [{low:.3f}, {high:.3f}] ({values.min():.3f}-{values.max():.3f}{count})"
        print(f"| {key} | {PAPER.get(key, '')} | {cells['slip']} | {PAPER_OFF.get(key, '')} | {cells['slip_off']} |")
    print("\nFig. 12, slip - slip_off per seed (paired): mean [95 % bootstrap CI]")
    for key in ("grf_com_angle_mean_deg", "grf_com_angle_var_deg2", "grf_com_angle_max_deg"):
        diff = [a[key] - b[key] for a, b in zip(results["slip"], results["slip_off"])]
        mean, low, high = mean_ci(diff, rng)
        print(
            f"| {key} | {mean:.2f} [{low:.2f}, {high:.2f}] | smaller with slip in "
            f"{sum(d < 0 for d in diff)}/{len(diff)} |"
        )
    print("\nFig. 12 over the same window per seed (release to the earlier of the two falls), paired")
    windows = [min(a["survival_s"], b["survival_s"]) for a, b in zip(results["slip"], results["slip_off"])]
    stats = {name: np.array([angle_stats(rows, w) for rows, w in zip(traces[name], windows)]) for name in names}
    for k, key in enumerate(("mean", "variance", "max")):
        diff = stats["slip"][:, k] - stats["slip_off"][:, k]
        mean, low, high = mean_ci(diff, rng)
        print(
            f"| {key} | slip {stats['slip'][:, k].mean():.2f} | slip_off {stats['slip_off'][:, k].mean():.2f} | "
            f"{mean:.2f} [{low:.2f}, {high:.2f}] | smaller with slip in {sum(diff < 0)}/{len(diff)} |"
        )
    print(f"(window {np.mean(windows):.2f} s on average)")
    print("\nFig. 10, mean vertical GRF over all stances (body weights; stance_humps)")
    print("| | touchdown (0-10 %) | first hump (10-50 %) | dip | second hump (50-90 %) |")
    for name in names:
        curves = all_stances(traces[name])
        if not len(curves):  # it fell before any stance was complete
            print(f"| {name} | no complete stance | | | |")
            continue
        humps = stance_humps(curves.mean(axis=0) / WEIGHT)
        print(f"| {name} | " + " | ".join(f"{humps[k]:.2f}" for k in ("touchdown", "first", "dip", "second")) + " |")
    print(
        "\nFig. 10, mean horizontal GRF over all stances (body weights; + forward), at 0, 10, ..., 100 % of the stance"
    )
    for name in names:
        curves = all_stances(traces[name], axis=1)
        if not len(curves):
            print(f"| {name} | no complete stance |")
            continue
        at = np.interp(np.linspace(0, 1, 11), np.linspace(0, 1, curves.shape[1]), curves.mean(axis=0)) / WEIGHT
        print(f"| {name} | " + " | ".join(f"{v:+.2f}" for v in at) + " |")
    found = np.array([row for rows in traces["slip"] if rows.size for row in landings(rows)])
    if found.size:
        vz, peak, trailing = found.T
        print(
            f"\nLandings of slip (a foot's contact while the other carried the body for 0.1 s; {len(found)}): "
            f"body vertical velocity at contact {np.median(vz):+.2f} m/s (10-90 %: {np.percentile(vz, 10):+.2f} to "
            f"{np.percentile(vz, 90):+.2f}), peak force in the first 40 ms {np.median(peak):.2f} body weights, "
            f"the other leg's lowest force in the 0.1 s before {np.median(trailing):.2f}; "
            f"correlation of velocity and peak {np.corrcoef(vz, peak)[0, 1]:+.2f}"
        )
    print(f"\nslip when the env departs from its nominal model ({args.seeds} seeds each)")
    print("| env | >= 3 steps | 10 s without a fall | steps | speed (m/s) |")
    print("|---|---|---|---|---|")
    for label, kwargs in ROBUSTNESS.items():
        runs = results["slip"] if not kwargs else run("slip", range(args.seeds), args.steps, **kwargs)[0]
        print(
            f"| {label} | {sum(m['steps'] >= 3 for m in runs)}/{len(runs)} | "
            f"{sum(not m['fell'] for m in runs)}/{len(runs)} | {np.mean([m['steps'] for m in runs]):.1f} | "
            f"{np.mean([m['speed_mps'] for m in runs]):.2f} |"
        )
    for name in names:
        three = sum(m["steps"] >= 3 for m in results[name])
        print(
            f"{name}: >= 3 steps before a fall in {three}/{args.seeds} trials, "
            f"no fall in {sum(not m['fell'] for m in results[name])}/{args.seeds}"
        )
    if args.unseen:
        unseen(range(100, 100 + args.unseen), args.steps)
    if args.held_out:
        held_out(HELD_OUT, args.steps)
    plot(traces)


def held_out(seeds, steps):
    """`slip` and `slip_off` on the held-out seeds, and `slip` with ±10 % PAMs and valves: the
    walk counts, the gait's timing and Fig. 12's whole-episode statistics, slip against slip_off."""
    trials = {
        "slip": run("slip", seeds, steps)[0],
        "slip_off": run("slip_off", seeds, steps)[0],
        "slip, randomize=0.1": run("slip", seeds, steps, randomize=0.1)[0],
    }
    n = len(seeds)
    print(f"\nHeld-out seeds ({n}): " + ", ".join(map(str, seeds)))
    print("| controller | >= 3 steps | 10 s without a fall | speed (m/s) | " + " | ".join(DURATIONS) + " |")
    print("|---|---|---|---|" + "---|" * len(DURATIONS))
    for label, runs in trials.items():
        timing = []
        for key in DURATIONS:  # averaged over the trials that have the phase
            values = [m[key] for m in runs if m[key] > 0]
            timing.append(f"{np.mean(values):.3f}" if values else "none")
        print(
            f"| {label} | {sum(m['steps'] >= 3 for m in runs)}/{n} | {sum(not m['fell'] for m in runs)}/{n} | "
            f"{np.mean([m['speed_mps'] for m in runs]):.2f} | " + " | ".join(timing) + " |"
        )
    smaller = [
        sum(a[key] < b[key] for a, b in zip(trials["slip"], trials["slip_off"]))
        for key in ("grf_com_angle_mean_deg", "grf_com_angle_var_deg2", "grf_com_angle_max_deg")
    ]
    print(
        f"Fig. 12 (whole episodes): mean, variance, maximum smaller with slip in {smaller[0]}, {smaller[1]}, "
        f"{smaller[2]} of {n}"
    )


def unseen(seeds, steps):
    """`slip` on seeds no search ran on (they compared the final candidates), nominal and with a
    5 ms sensing delay: how many take 3 steps and walk without a fall, the stance knee's flexion
    and how often eq. 11 has a root."""
    nominal, rows = run("slip", seeds, steps, roots=True)
    delayed, _ = run("slip", seeds, steps, latency=0.005)
    flexion = np.degrees(np.concatenate([r[:, KNEE][r[:, STANCE] > 0.5] for r in rows if r.size]))
    samples = np.array([m["root_samples"] for m in nominal])
    share = np.sum([m["root_share"] * n for m, n in zip(nominal, samples)]) / max(samples.sum(), 1)
    n = len(nominal)
    print(
        f"\nslip on seeds {seeds[0]}-{seeds[-1]} (no search ran on them): >= 3 steps "
        f"{sum(m['steps'] >= 3 for m in nominal)}/{n}, no fall {sum(not m['fell'] for m in nominal)}/{n}; "
        f"sensing 5 ms late: >= 3 steps "
        f"{sum(m['steps'] >= 3 for m in delayed)}/{n}, no fall {sum(not m['fell'] for m in delayed)}/{n}; "
        f"stance knee flexion median {np.median(flexion):.1f}°; stance samples in which eq. 11 has a root for "
        f"P_m6 {100 * share:.1f} %"
    )


# --- the analysis of the traces (Li2025 eq. 11, Fig. 10, Fig. 12) ---------------------------------
def has_slip_root(q, p_gauge, law, params: biped.BipedParams = biped.PARAMS) -> bool:
    """Whether eq. 11 has a root for P_m6 in [0, supply] at the leg's joint offsets `q` and gauge
    pressures `p_gauge` (6 entries; #6 ignored) under the force law `law`: its residual changes
    sign between the ends (P_m6 enters through the ankle stiffness alone)."""
    pressures = np.tile(np.asarray(p_gauge, dtype=float), (2, 1))
    pressures[:, 5] = 0.0, params.supply_pressure
    stiffness = biped.joint_torque_and_stiffness(q, pressures, law, params)[1]
    low, high = (biped.slip_residual(q, k[1], k[2], params) for k in stiffness)
    return bool(low * high < 0.0)


def leg_vectors(q, pitch, params: biped.BipedParams = biped.PARAMS) -> np.ndarray:
    """Each leg's hip-to-toe vector (m, x forward, y down in the world's sagittal plane), (2, 2),
    left then right, from one observation's joint offsets `q` (6,) and body `pitch` (rad, > 0 nose
    down): eq. 1's toe in the body's frame turned by the pitch."""
    theta = biped.paper_angles(np.asarray(q, dtype=float).reshape(2, 3), params)
    toe = biped.foot_position(*theta, params)
    c, s = np.cos(pitch), np.sin(pitch)
    return np.stack([toe[:, 0] * c - toe[:, 1] * s, toe[:, 0] * s + toe[:, 1] * c], axis=-1)


class GaitGeometry:
    """Per world, the step and the vault of a walk from its observations: at each touchdown the
    toe-to-toe distance (m, the landing toe ahead of the other) and the angle between the legs'
    hip-toe lines (deg), and the body's forward velocity (m/s) at mid-stance (the single stance
    leg's toe passing under the hip). `update` takes one world's observation and switches after
    release; `medians` each world's medians, leaving out the release's first touchdown."""

    def __init__(self, worlds: int, layout, params: biped.BipedParams = biped.PARAMS):
        self.layout, self.params = layout, params
        self.on, self.ahead = np.zeros((worlds, 2), bool), np.zeros((worlds, 2), bool)
        self.steps, self.angles, self.midstance = ([[] for _ in range(worlds)] for _ in range(3))

    def update(self, world: int, obs, stance) -> None:
        """World `world`'s observation `obs` with its feet's switches `stance` (2,)."""
        q, pitch = self.layout.get(obs, "joint_angle"), float(self.layout.get(obs, "pitch"))
        legs, on = leg_vectors(q, pitch, self.params), np.asarray(stance, dtype=bool)
        angle = np.degrees(np.arctan2(legs[:, 0], legs[:, 1]))  # from the vertical, + forward
        for leg in np.flatnonzero(on & ~self.on[world]):
            self.steps[world].append(float(legs[leg, 0] - legs[1 - leg, 0]))
            self.angles[world].append(float(angle[leg] - angle[1 - leg]))
        single = on & ~on[::-1]
        if np.any(single & self.ahead[world] & (legs[:, 0] <= 0.0)):
            self.midstance[world].append(float(self.layout.get(obs, "forward_velocity")))
        self.on[world], self.ahead[world] = on, on & (legs[:, 0] > 0.0)

    def medians(self, world: int) -> dict:
        """`step_m`, `touchdown_legs_deg` and `midstance_mps` of world `world` (NaN without one)."""

        def median(values):
            return float(np.median(values)) if len(values) else float("nan")

        return {
            "step_m": median(self.steps[world][1:]),
            "touchdown_legs_deg": median(self.angles[world][1:]),
            "midstance_mps": median(self.midstance[world]),
        }


def last_observation(step, world: int):
    """World `world`'s observation after a `run_episodes` step: its episode's last one if it
    just ended (the step's `obs` then shows the next episode's first)."""
    return step.info["final_obs"][world] if step.done[world] else step.obs[world]


def stance_roots(obs, layout, stance, law, params: biped.BipedParams = biped.PARAMS) -> list[bool]:
    """`has_slip_root` of each leg in `stance` ((2,) booleans, left, right) at the joint offsets
    and pressures of the observation `obs` (read by the env's `layout`)."""
    q, p = layout.get(obs, "joint_angle"), layout.get(obs, "pressure")
    return [
        has_slip_root(q[3 * leg : 3 * leg + 3], p[6 * leg : 6 * leg + 6], law, params)
        for leg in range(2)
        if stance[leg]
    ]


def stance_profiles(on, force, points: int = 50, min_samples: int = 4) -> list:
    """Each complete stance in one foot's trace: `on` its switch per sample, `force` its vertical
    GRF; from a touchdown (off -> on) to the liftoff after it, of at least `min_samples` samples,
    resampled to `points` samples over 0-100 % of the stance. A stance under way at the start or
    the end of the trace is left out."""
    on, force = np.asarray(on, dtype=bool), np.asarray(force, dtype=float)
    edges = np.flatnonzero(np.diff(on.astype(int)))
    return [
        np.interp(np.linspace(0, 1, points), np.linspace(0, 1, end - start), force[start + 1 : end + 1])
        for start, end in zip(edges[:-1], edges[1:])
        if not on[start] and end - start >= min_samples
    ]


def stance_humps(profile) -> dict:
    """The M of Li2025 Fig. 10 in a vertical GRF resampled over one stance (touchdown to liftoff,
    any unit, >= 10 samples): `touchdown` the largest value in the first 10 % (an impact peak),
    `first` and `second` the largest in 10-50 % and 50-90 %, `dip` the smallest between those two.
    An M has a dip below both humps; a single hump has `dip` equal to the lower of them."""
    force = np.asarray(profile, dtype=float)
    start, middle, end = (round(f * force.size) for f in (0.1, 0.5, 0.9))
    first = start + int(np.argmax(force[start:middle]))
    second = middle + int(np.argmax(force[middle:end]))
    return {
        "touchdown": float(force[:start].max()),
        "first": float(force[first]),
        "dip": float(force[first : second + 1].min()),
        "second": float(force[second]),
    }


def fig12_stats(times, angles, until=np.inf) -> tuple[float, float, float]:
    """Fig. 12's statistics of eq. 15's angle (deg) sampled at `times` (s after release): mean,
    variance (deg²) and maximum over the samples up to `until` s (zeros without a sample)."""
    early = np.asarray(angles, dtype=float)[np.asarray(times, dtype=float) <= until]
    return (float(early.mean()), float(early.var()), float(early.max())) if early.size else (0.0, 0.0, 0.0)


def fig12_smaller(on_times, on_angles, on_walked, off_times, off_angles, off_walked) -> np.ndarray:
    """Which of Fig. 12's statistics are smaller with the SLIP controller (`on_*`) than without
    (`off_*`), each trial's angles sampled at its times (s after release) over the time it walked
    (s): mean, variance and maximum over the same window (release to the earlier end: `slip_off`
    falls after one or two steps where the paper's walked, and a maximum grows with the steps
    sampled), then mean and variance over the whole episodes (5 booleans)."""
    window = min(on_walked, off_walked)
    on, off = fig12_stats(on_times, on_angles, window), fig12_stats(off_times, off_angles, window)
    whole_on, whole_off = fig12_stats(on_times, on_angles), fig12_stats(off_times, off_angles)
    return np.less([*on, *whole_on[:2]], [*off, *whole_off[:2]])


def counted_angles(rows) -> tuple[np.ndarray, np.ndarray]:
    """A trace's eq. 15 angles (deg) that Fig. 12 counts (switch on, vertical GRF > 1 N, as the
    env's statistics) and their times (s after release)."""
    on = biped.angle_counted(rows[:, STANCE] > 0.5, rows[:, GRF].reshape(-1, 2, 2))
    times = np.broadcast_to(rows[:, :1] - rows[0, TIME], on.shape)
    return times[on], rows[:, ANGLE][on]


def angle_stats(rows, until):
    """Fig. 12's mean, variance and maximum of eq. 15's angle (deg) over a trace's counted stance
    samples in the first `until` seconds after release."""
    return fig12_stats(*counted_angles(rows), until)


def walked(rows) -> float:
    """The time (s) a trace lasted after release."""
    return float(rows[-1, TIME] - rows[0, TIME]) if rows.size else 0.0


def stances(rows, leg, axis=2, points=50, min_samples=4):
    """GRF (N; `axis` 2 vertical, 1 horizontal) of each complete stance of `leg` in a trace of at
    least `min_samples` samples, resampled to `points` samples from touchdown to liftoff
    (`stance_profiles`; the stance under way at release left out)."""
    return stance_profiles(rows[:, 7 + leg] > 0.5, rows[:, axis + 2 * leg], points, min_samples)


def all_stances(traces, axis=2, points=50, min_samples=4):
    """`stances` of both legs over all of a controller's traces, one row per stance."""
    return np.array(
        [c for rows in traces if rows.size for leg in (0, 1) for c in stances(rows, leg, axis, points, min_samples)]
    )


def landings(rows, before=20, peak=8):
    """Each landing in a trace: a foot's contact (vertical GRF above 1 N) after `before` samples
    in the air while the other foot carried the body: the body's vertical velocity (m/s) the
    sample before, the landing foot's peak vertical force in its first `peak` samples and the
    other foot's lowest in the `before` samples before (body weights)."""
    contact = rows[:, [2, 4]] > 1.0
    found = []
    for leg in (0, 1):
        for k in np.flatnonzero(contact[1:, leg] & ~contact[:-1, leg]) + 1:
            alone = not contact[k - before : k, leg].any() and contact[k - before : k, 1 - leg].all()
            if before <= k < len(rows) - peak and alone:
                found.append(
                    (
                        rows[k - 1, VZ],
                        rows[k : k + peak, 2 + 2 * leg].max() / WEIGHT,
                        rows[k - before : k, 4 - 2 * leg].min() / WEIGHT,
                    )
                )
    return found


def plot(traces):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    RESULTS.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(3, 1, figsize=(7, 7.5))
    for ax, name in zip(axes, ("slip", "slip_off")):
        rows = traces[name][0]
        if rows.size:
            t = rows[:, 0] - rows[0, 0]
            ax.plot(t, rows[:, 2], label="left z")
            ax.plot(t, rows[:, 4], label="right z")
            ax.plot(t, rows[:, 1], "--", label="left x")
            ax.plot(t, rows[:, 3], "--", label="right x")
        ax.axhline(WEIGHT, color="k", lw=0.8, label="body weight")
        ax.set_ylabel(f"GRF (N), {name}")
        ax.set_xlabel("time after release (s), seed 0")
        ax.legend(fontsize=7, ncol=5)
    ax = axes[2]
    phase = np.linspace(0, 100, 50)
    for name in ("slip", "slip_off"):
        curves = all_stances(traces[name])
        if curves.size:
            mean, std = curves.mean(axis=0), curves.std(axis=0)
            (line,) = ax.plot(phase, mean, label=f"{name}: mean of {len(curves)} stances, vertical")
            ax.fill_between(phase, mean - std, mean + std, alpha=0.2)
            ax.plot(
                phase,
                all_stances(traces[name], axis=1).mean(axis=0),
                "--",
                color=line.get_color(),
                label=f"{name}: horizontal",
            )
    ax.axhline(WEIGHT, color="k", lw=0.8, label="body weight")
    ax.set_xlabel("stance (% from touchdown to liftoff), all seeds")
    ax.set_ylabel("GRF (N)")
    ax.legend(fontsize=7)
    fig.suptitle("Ground reaction forces (cf. Li2025 Fig. 10-11)")
    fig.tight_layout()
    fig.savefig(RESULTS / "biped_walk_grf.png", dpi=100)

    fig, ax = plt.subplots(figsize=(5, 4))
    data = []
    names = ("slip", "slip_off")
    for name in names:
        data.append(np.concatenate([rows[:, ANGLE][rows[:, STANCE] > 0.5] for rows in traces[name] if rows.size]))
    ax.boxplot(data, showmeans=True)
    ax.set_xticks([1, 2], names)
    ax.set_ylabel("angle(COM, GRF) (deg), eq. 15")
    ax.set_title(f"GRF-COM angle in stance, {len(traces[names[0]])} seeds (cf. Li2025 Fig. 12)")
    fig.tight_layout()
    fig.savefig(RESULTS / "biped_walk_grf_com_angle.png", dpi=100)


if __name__ == "__main__":
    main()
