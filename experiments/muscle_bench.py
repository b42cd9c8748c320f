"""PAM/MuscleBench-v2: the numbers of docs/results/muscle_bench.md (Li2025 §4.2-4.3).

§4.2, identification: per seed the bench is recorded as the paper did (20 trials, each at a
pressure drawn in 0.1-0.55 MPa while the servo stretches the muscle at random rates, 200 Hz,
sensor noise; `pam_envs.identify.record_bench`) and Li2025 eq. 12-13 is fitted by least squares.
The bench's muscle is *not* eq. 12-13: Chou's law with Tondu's end factor and a 10 N Maxwell-slip
hysteresis (the env's default), also without the hysteresis, the Festo catalogue law (outside
eq. 12-13's family) and v1's eq. 12-13 muscle (the circular case, for reference).

§4.3, the identified model predicting a joint angle: the suspended antagonistic joint
(`JointRigEnv`: two bench muscles on a pulley, a hanging 0.55 kg link), the flexor held at 0.15,
0.35 or 0.55 MPa (one world each) while the extensor rises from 0.1 to 0.6 MPa by 0.05 MPa every
0.1 s; the angle at the end of each 0.1 s step against `rig_equilibrium` with the law identified
on the same seed's bench recording, from the measured pressures (the paper's model: torques
balance, no mass). Both run through the one episode runner
(`pam_envs.training.evaluate.run_episodes`).

    OMP_NUM_THREADS=1 python -m experiments.muscle_bench [--seeds 148986 ...]
"""

import argparse

import numpy as np

import pam_envs  # noqa: F401  (registers the ids)
from pam_envs.envs.muscle_bench import RIG, JointRigVectorEnv, make_force_law, rig_equilibrium
from pam_envs.identify import (
    IDENTIFIED_NAMES,
    fit_chou,
    fit_identified,
    identified_law,
    record_bench,
    tondu_as_identified,
)
from pam_envs.robots.muscle_bench import BENCH, MUSCLE
from pam_envs.training.evaluate import Step, run_episodes

HELD_OUT = [148986, 153002, 213384, 331843, 351114, 416100, 486297, 568044, 656181, 698907]
# bench muscles: label -> env kwargs
MUSCLES = {
    "Chou-Tondu + 10 N hysteresis (v2 default)": {},
    "Chou-Tondu, no hysteresis": {"hysteresis": 0.0},
    "Festo DMSP law + 10 N hysteresis": {"force_law": "festo"},
    "eq. 12-13 itself, no hysteresis (v1, circular)": {"force_law": "identified", "hysteresis": 0.0},
}
# joint rigs: label -> (rig kwargs, env kwargs, model: "identified" or "true")
RIGS = {
    "as built": ({}, {}, "identified"),
    "as built, the true static law as the model": ({}, {}, "true"),
    "massless link": ({"link_mass": 0.0}, {}, "identified"),
    "massless link, the true static law as the model": ({"link_mass": 0.0}, {}, "true"),
    "massless link, no hysteresis, the true static law as the model": (
        {"link_mass": 0.0, "hysteresis": 0.0},
        {},
        "true",
    ),
    "muscles ±10 % apart (randomize=0.1)": ({}, {"randomize": 0.1}, "identified"),
}


class Staircase:
    """Li2025 §4.3's pressures as a policy (SB3's `predict()`): world j's flexor held at
    `RIG.flexor_pressures[j % 3]`, the extensor at the staircase's first pressure for
    `RIG.settle_s`, then one step every `RIG.step_s`."""

    def __init__(self, worlds: int, dt: float):
        self.flexor = np.array([RIG.flexor_pressures[j % len(RIG.flexor_pressures)] for j in range(worlds)])
        self.dt, self.steps = dt, 0

    def reset(self) -> None:
        self.steps = 0

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        levels = RIG.extensor_staircase()
        level = int(np.clip((self.steps * self.dt - RIG.settle_s) // RIG.step_s, 0, levels.size - 1))
        self.steps += 1
        pressures = np.column_stack([self.flexor, np.full(self.flexor.size, levels[level])])
        return 2.0 * pressures / BENCH.supply_pressure - 1.0, state


def identify(seed: int, env_kwargs: dict):
    pressure, length, force = record_bench(seed, **env_kwargs)
    return fit_identified(pressure, length, force), fit_chou(pressure, length, force, MUSCLE.rest_length)


def rig_samples(seed: int, rig_kwargs: dict, env_kwargs: dict) -> np.ndarray:
    """Observations (angle, flexor and extensor pressure) at the end of each extensor step, (3, levels, 3)."""
    worlds = len(RIG.flexor_pressures)
    dt = 1.0 / BENCH.sample_hz
    steps = int(round(RIG.seconds / dt))
    ends = {int(round((RIG.settle_s + (i + 1) * RIG.step_s) / dt)): i for i in range(RIG.extensor_staircase().size)}
    venv = JointRigVectorEnv(worlds, max_episode_steps=steps, **rig_kwargs, **env_kwargs)
    samples = np.zeros((worlds, len(ends), 3))

    def keep(step: Step) -> None:
        if step.index in ends:
            obs = np.array(step.obs, dtype=float)
            for world in np.flatnonzero(step.done):  # the episode's last observation
                obs[world] = step.info["final_obs"][world]
            samples[:, ends[step.index]] = obs

    run_episodes(venv, Staircase(worlds, dt), [seed * 10 + j for j in range(worlds)], on_step=keep)
    venv.close()
    return samples


def rmse_deg(samples: np.ndarray, law) -> float:
    predicted = rig_equilibrium(law, samples[..., 1], samples[..., 2])
    return float(np.degrees(np.sqrt(np.mean((samples[..., 0] - predicted) ** 2))))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=HELD_OUT)
    args = parser.parse_args(argv)
    seeds = args.seeds

    print(f"## Identification (Li2025 §4.2), {len(seeds)} recordings of 20 trials")
    print("| bench muscle | eq. 12-13 R² mean | min-max | Chou R² mean |")
    print("|---|---|---|---|")
    fits = {}
    for label, kwargs in MUSCLES.items():
        results = [identify(seed, kwargs) for seed in seeds]
        fits[label] = [fit for fit, _ in results]
        r2 = np.array([fit.r2 for fit, _ in results])
        chou = np.array([c.r2 for _, c in results])
        print(f"| {label} | {r2.mean():.4f} | {r2.min():.4f}-{r2.max():.4f} | {chou.mean():.4f} |")

    default, no_loop = list(MUSCLES)[:2]
    equivalent = tondu_as_identified(make_force_law("tondu"))
    for label in (default, no_loop):
        print(f"\n## Fitted parameters, {label}: mean and std over the recordings")
        print("| parameter | true law without hysteresis | fitted mean | std | std / abs(mean) |")
        print("|---|---|---|---|---|")
        for name in IDENTIFIED_NAMES:
            values = np.array([fit.parameters[name] for fit in fits[label]])
            spread = values.std(ddof=1)
            print(
                f"| {name} | {equivalent[name]:.5g} | {values.mean():.5g} | {spread:.3g} | "
                f"{100 * spread / abs(values.mean()):.1f} % |"
            )
    l0 = MUSCLE.rest_length
    grid_p, grid_l = np.linspace(0.1e6, 0.55e6, 10)[:, None], np.linspace(0.75, 1.0, 11) * l0
    true_force = make_force_law("tondu").force(grid_p, grid_l)
    taut = true_force > BENCH.preload
    for label in (default, no_loop):
        errors = [
            np.sqrt(np.mean((identified_law(fit, l0).force(grid_p, grid_l) - true_force)[taut] ** 2))
            for fit in fits[label]
        ]
        print(
            f"\n{label}: the identified law against the true static law over 0.1-0.55 MPa, 0.75-1.0 l0 "
            f"(taut): RMS {np.mean(errors):.2f} N (range {np.min(errors):.2f}-{np.max(errors):.2f} N)"
        )

    print(f"\n## Joint angle (Li2025 §4.3), {len(seeds)} seeds, RMSE in degrees (paper: 6.750-8.493)")
    print("| rig | model | RMSE mean | min-max |")
    print("|---|---|---|---|")
    for label, (rig_kwargs, env_kwargs, model) in RIGS.items():
        values = []
        for seed, fit in zip(seeds, fits[default]):
            law = identified_law(fit, l0) if model == "identified" else make_force_law("tondu")
            values.append(rmse_deg(rig_samples(seed, rig_kwargs, env_kwargs), law))
        v = np.array(values)
        print(f"| {label} | {model} | {v.mean():.2f} | {v.min():.2f}-{v.max():.2f} |")


if __name__ == "__main__":
    main()
