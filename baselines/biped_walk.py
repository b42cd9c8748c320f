"""Baselines of PAM/BipedWalk-v0: the walking controller of 000_a7f91e9dbb803bb7.txt §5.2.

`slip`: walking initialization (Table 1, PID for `init_s`), support-leg control on touchdown
(SLIP controller of PAM #6, eq. 11, from touchdown; Table 2 solenoid actions from the lowest
point, where θ_K + θ_A is minimal), swing control after liftoff (Table 3: solenoid actions, then
PID to the late-stage pressures). `slip_off`: the same with PAM #6's valves closed in stance.
The walk starts at release (000 §5.1) with the left leg in its late swing (its Table 1 pressures
are Table 3's late-stage ones) and the right leg, on the ground, running its support actions
(Table 2): its Table 1 pressures are those a support push leaves (#1 0.5, #2 0.1 MPa).
Acts on the env's observation only: joint offsets, pressures, foot switches (and its own clock).
"""

from dataclasses import dataclass, replace

import numpy as np

from pam_envs.envs.biped_walk import CLOSED, EXHAUST, N_PAM, PID, SUPPLY, TABLE1
from pam_envs.robots import biped
from pam_envs.robots.biped import PARAMS

MODE_ACTION = {EXHAUST: -1.0, CLOSED: -0.25, PID: 0.25, SUPPLY: 1.0}  # inside each band of the env
S, E, C = SUPPLY, EXHAUST, CLOSED
TABLE2 = ((S, 0.080), (E, 0.080), (C, 0.0), (S, 0.050), (S, 0.050), (C, 0.0))  # 000 Table 2, #1-#6
TABLE3_EARLY = ((E, 0.080), (S, 0.080), (S, 0.050), (E, 0.050), (E, 0.050), (S, 0.050))  # Table 3
TABLE3_LATE = np.array([0.10, 0.50, 0.20, 0.20, 0.15, 0.30]) * 1e6  # Pa, Table 3 PID targets


@dataclass
class SlipParams:
    """Timing of the controller (000 §5.2); the action times of Tables 2-3 scale by the factors."""

    init_s: float = 1.0  # s, 000 §5.2.1: initialization by PID, while the robot is held
    support_time_scale: float = 1.0  # × Table 2 action times
    swing_time_scale: float = 1.0  # × Table 3 early-stage action times
    # rad, assumed (000 §5.2.2 gives no detector): θ_K + θ_A this far above its running minimum
    # after touchdown = past the lowest point (1.45°, 1.28° in sessions 5-7; a smaller margin,
    # 0.23° until session 5, fires at the touchdown bounce's local minimum, at 13 % of the stance,
    # docs/notes/issue_8.md); from benchmarks/biped_walk_search.py
    lowest_margin: float = 0.012718
    slip_on: float = 1.0  # 1: SLIP controller of PAM #6 in stance; 0: its valves closed

    GENES = ("support_time_scale", "swing_time_scale", "lowest_margin")  # what GA / CMA-ES tune

    @classmethod
    def bounds(cls):
        return np.array([0.3, 0.3, 0.002]), np.array([3.0, 3.0, 0.1])

    def to_vector(self):
        return np.array([getattr(self, name) for name in self.GENES])

    def from_vector(self, x):
        return replace(self, **{name: float(v) for name, v in zip(self.GENES, x)})


class SlipWalker:
    """The state machine of 000 Fig. 7 for both legs, on the env's 30-entry observation."""

    def __init__(self, params: SlipParams | None = None, dt: float = 1.0 / PARAMS.sensing_hz):
        self.params = params or SlipParams()
        self.dt = dt
        self._law = biped.force_law(PARAMS)
        self.reset()

    def reset(self):
        self.t = 0.0
        self.phase = ["swing_late", "stance_support"]  # 000 §5.1: left leg forward in the air
        self.since = [0.0, self.params.init_s]  # s, phase start: the right leg's support at release
        self.lowest = [np.inf, np.inf]
        self.was_on = np.array([False, True])

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation, dtype=float)
        if obs.ndim == 2:
            actions = np.stack([self.predict(o)[0] for o in obs])
            return actions, state
        q, pressure, switch = obs[:6], obs[12:24], obs[24:26] > 0.5
        target, mode = TABLE1.copy(), np.full(N_PAM, PID)
        if self.t >= self.params.init_s:
            for leg in range(2):
                self._update_phase(leg, q[3 * leg:3 * leg + 3], switch[leg])
                sl = slice(6 * leg, 6 * leg + 6)
                target[sl], mode[sl] = self._leg_command(leg, q[3 * leg:3 * leg + 3], pressure[sl])
        self.t += self.dt
        action = np.concatenate([2.0 * target / PARAMS.supply_pressure - 1.0,
                                 [MODE_ACTION[m] for m in mode]]).astype(np.float32)
        return np.clip(action, -1.0, 1.0), state

    def _update_phase(self, leg, q, on):
        if on and not self.was_on[leg]:  # touchdown: SLIP control until the lowest point
            self.phase[leg], self.since[leg], self.lowest[leg] = "stance_slip", self.t, np.inf
        elif self.was_on[leg] and not on:  # liftoff: swing, early stage
            self.phase[leg], self.since[leg] = "swing_early", self.t
        elif self.phase[leg] == "stance_slip":
            _, theta_k, theta_a = biped.paper_angles(q)
            total = theta_k + theta_a
            self.lowest[leg] = min(self.lowest[leg], total)
            if total > self.lowest[leg] + self.params.lowest_margin:  # past the lowest point
                self.phase[leg], self.since[leg] = "stance_support", self.t
        elif self.phase[leg] == "swing_early" and self.t - self.since[leg] >= 0.08 * self.params.swing_time_scale:
            self.phase[leg], self.since[leg] = "swing_late", self.t
        self.was_on[leg] = on

    def _leg_command(self, leg, q, pressure):
        elapsed = self.t - self.since[leg]
        phase = self.phase[leg]
        target, mode = pressure.copy(), np.full(6, CLOSED)
        if phase == "swing_late":
            target, mode = TABLE3_LATE.copy(), np.full(6, PID)
        elif phase == "swing_early":
            for i, (action, duration) in enumerate(TABLE3_EARLY):
                if elapsed < duration * self.params.swing_time_scale:
                    mode[i] = action
        elif phase == "stance_support":
            for i, (action, duration) in enumerate(TABLE2):
                if elapsed < duration * self.params.support_time_scale:
                    mode[i] = action
        if phase.startswith("stance") and self.params.slip_on:
            target[5] = biped.slip_pressure(q, pressure, self._law)
            mode[5] = PID
        return target, mode


def slip(env=None, **params):
    return SlipWalker(SlipParams(**params))


def slip_off(env=None, **params):
    return SlipWalker(SlipParams(**{**params, "slip_on": 0.0}))


BASELINES = {"slip": slip, "slip_off": slip_off}
