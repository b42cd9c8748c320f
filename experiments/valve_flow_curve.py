"""Mean flow of a PWM-driven on/off valve against its duty cycle (Chandrapal2011 Fig. 7.13), for
the envs' two valve pairs, each from its supply into the atmosphere:

  - PAM/KneeExo-v1 (Chandrapal2011 §7.4): Festo MHE2, 100 Hz, t1..t4 = 1 ms, orifice law
    (eq. 7.5), 600 kPa supply (`pam_envs.envs.knee_exo.make_valves`);
  - PAM/WristOrthosis-v1 (Meng2015 §III-A): Festo MHJ9, 50 Hz, delays t1 = t3 = 0.2 ms and spool
    travels t2 = t4 = 0.3 ms (assumed, `pam_envs.robots.wrist_orthosis.WristOrthosis`),
    square-root law (eq. 4-8), 6 bar.

Prints the curve (l/min ANR) and where the dead band ends and the saturation starts (measured on
the curve, beside the model's t1 / T_c and 1 - t3 / T_c). No env is stepped: each valve is
driven alone into a chamber held at atmosphere. The cost of the valves inside the envs is
`benchmarks/throughput.py`'s (docs/results/performance.md).

    python -m experiments.valve_flow_curve [--plot valve_flow_curve.png]
"""

import argparse

import numpy as np

from pam_envs.envs.knee_exo import make_valves
from pam_envs.envs.wrist_orthosis import WristOrthosisTask
from pam_envs.pneumatics.constants import P_ATM, RHO_ANR
from pam_envs.pneumatics.valves import PWMValvePair
from pam_envs.robots.knee_exo import VALVE as MHE2
from pam_envs.robots.wrist_orthosis import ROBOT as WRIST


def wrist_valves() -> PWMValvePair:
    """The wrist orthosis' inlet/exhaust pairs (two muscles), as PAM/WristOrthosis-v1 builds them."""
    (valves,) = WristOrthosisTask().make_bank(1).valves
    return valves


# name: (the valve pair, PWM Hz, pick-up delay t1 s, take-down delay t3 s)
VALVES = {
    "KneeExo MHE2 100 Hz orifice": (make_valves, MHE2.pwm_hz, MHE2.t1, MHE2.t3),
    "WristOrthosis MHJ9 50 Hz sqrt": (wrist_valves, WRIST.pwm_hz, WRIST.valve_delay, WRIST.valve_delay),
}
DUTIES = np.linspace(0.0, 1.0, 101)


def flow_curve(make, pwm_hz, periods=3, dt=2e-4):
    """Mean flow (l/min ANR) into the first muscle over the last of `periods` PWM periods, per duty in DUTIES."""
    valve = make()
    steps = round(1.0 / pwm_hz / dt)
    p, volume = np.full((1, valve.n), P_ATM), np.ones((1, valve.n))
    curve = []
    for duty in DUTIES:
        valve.reset()
        valve.set_command(np.broadcast_to([duty, 0.0], (1, valve.n, 2)))
        flows = [valve.mass_flows(np.array([k * dt]), dt, p, volume)[0][0, 0] for k in range(periods * steps)]
        curve.append(np.mean(flows[-steps:]) / RHO_ANR * 60e3)
    return np.array(curve)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plot", help="save the curves to this image file")
    args = parser.parse_args()

    curves = {name: flow_curve(make, pwm_hz) for name, (make, pwm_hz, _, _) in VALVES.items()}
    print("duty %  " + "  ".join(f"{name:>34}" for name in curves))
    for i in range(0, DUTIES.size, 5):
        print(f"{100 * DUTIES[i]:6.0f}  " + "  ".join(f"{curve[i]:34.1f}" for curve in curves.values()))
    for name, (_, pwm_hz, t1, t3) in VALVES.items():
        curve, period = curves[name], 1.0 / pwm_hz
        dead = DUTIES[curve > 0.0][0]
        saturated = DUTIES[np.isclose(curve, curve[-1], rtol=1e-9, atol=0.0)][0]
        print(
            f"{name}: flow from {100 * dead:.0f} % (model t1/T_c = {100 * t1 / period:.0f} %), "
            f"saturated from {100 * saturated:.0f} % (1 - t3/T_c = {100 * (1 - t3 / period):.0f} %), "
            f"full {curve[-1]:.1f} l/min"
        )

    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 4))
        for name, curve in curves.items():
            ax.plot(100 * DUTIES, curve, label=name)
        ax.set(
            xlabel="PWM duty cycle (%)",
            ylabel="mean flow (l/min ANR)",
            title="PWM valve flow against duty (cf. Chandrapal2011 Fig. 7.13)",
        )
        ax.legend()
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"saved {args.plot}")


if __name__ == "__main__":
    main()
