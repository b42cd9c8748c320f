"""The local cyclic controllers of Tomori2018 §4.1 for PAM/CyclicLeg-v2.

Each PAM_ij follows a rectangle wave w_ij = sin(2π ω_ij t + φ_ij) (Tomori2018 eq. 3, ω in Hz as in
Table 2 and Fig. 7, hence the 2π); a PAM is high only when its own wave is >= 0 and its partner's
is < 0, so both PAMs of a joint are low when both waves are >= 0 (Tomori2018 eq. 1-2). The 8 genes
(ω, φ for each of the 4 PAMs) are what the paper's GA tunes: ω in 0.1-0.5 Hz by 0.1, φ by π/16
(Tomori2018 Table 2). Table 2 prints the phase range as "50~90", the knee's joint range repeated
from Table 1; a phase spans one period, so φ takes the 32 values 0, π/16, ..., 31π/16.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from pam_envs.baselines.base import BatchPolicy, Tunable, gene
from pam_envs.envs.base import task_of
from pam_envs.envs.cyclic_leg import CyclicLegTask
from pam_envs.envs.layout import ObservationLayout

OMEGA_RANGE = (0.1, 0.5)  # Hz, Tomori2018 Table 2
OMEGA_STEP = 0.1  # Hz, Tomori2018 Table 2
PHASE_STEP = np.pi / 16  # rad, Tomori2018 Table 2
PHASE_RANGE = (0.0, 2 * np.pi - PHASE_STEP)  # rad, one period (see the module docstring)
PARTNER = np.array([1, 0, 3, 2])  # the other PAM of the same joint
PAMS = ("11", "12", "21", "22")  # the genes' suffixes, in the env's action order


def valve_highs(t, omega, phase) -> np.ndarray:
    """Tomori2018 eq. 1-3: which PAMs (order 11, 12, 21, 22) are at P_h at time t (s).

    omega (Hz) and phase (rad) are (4,) (one per PAM) or (N, 4) (one row per world, with t (N,));
    t broadcasts against their leading axes: the result has shape t.shape + (4,)."""
    w = np.sin(2 * np.pi * np.asarray(omega) * np.asarray(t, float)[..., None] + np.asarray(phase))
    positive = w >= 0
    return positive & ~positive[..., PARTNER]


def _omega(pam: str, default: float):
    return gene(default, *OMEGA_RANGE, step=OMEGA_STEP, doc=f"Hz, ω of {pam}'s rectangle wave (Tomori2018 eq. 3)")


def _phase(pam: str, default: float):
    return gene(default, *PHASE_RANGE, step=PHASE_STEP, doc=f"rad, φ of {pam}'s rectangle wave (Tomori2018 eq. 3)")


@dataclass(frozen=True)
class RectangleWaveParams(Tunable):
    """Frequencies (Hz) and phases (rad) of the 4 PAMs' waves; genes in the order ω11, φ11, ω12,
    φ12, ω21, φ21, ω22, φ22. Default: Tomori2018 Fig. 7's example on both joints (ω1 = 0.4 Hz,
    φ1 = π/2, ω2 = 0.2 Hz, φ2 = 23π/16)."""

    omega_11: float = _omega("PAM11", 0.4)
    phase_11: float = _phase("PAM11", np.pi / 2)
    omega_12: float = _omega("PAM12", 0.2)
    phase_12: float = _phase("PAM12", 23 * np.pi / 16)
    omega_21: float = _omega("PAM21", 0.4)
    phase_21: float = _phase("PAM21", np.pi / 2)
    omega_22: float = _omega("PAM22", 0.2)
    phase_22: float = _phase("PAM22", 23 * np.pi / 16)

    def __post_init__(self):
        for f in fields(self):
            value = float(getattr(self, f.name))
            low, high = OMEGA_RANGE if f.name.startswith("omega") else (-np.inf, np.inf)
            if not (np.isfinite(value) and low <= value <= high):
                raise ValueError(f"{f.name} must be a finite value in [{low}, {high}], got {getattr(self, f.name)!r}")
            object.__setattr__(self, f.name, value)

    @classmethod
    def of(cls, omega, phase) -> RectangleWaveParams:
        """From 4 frequencies (Hz) and 4 phases (rad), order PAM11, PAM12, PAM21, PAM22."""
        omega, phase = np.broadcast_to(omega, (4,)), np.broadcast_to(phase, (4,))
        return cls(
            **{f"omega_{pam}": float(w) for pam, w in zip(PAMS, omega)},
            **{f"phase_{pam}": float(p) for pam, p in zip(PAMS, phase)},
        )

    @property
    def omega(self) -> np.ndarray:
        """Hz, (4,), order PAM11, PAM12, PAM21, PAM22."""
        return np.array([getattr(self, f"omega_{pam}") for pam in PAMS])

    @property
    def phase(self) -> np.ndarray:
        """rad, (4,), same order."""
        return np.array([getattr(self, f"phase_{pam}") for pam in PAMS])


class RectangleWave(BatchPolicy):
    """Open-loop rectangle waves (Tomori2018 eq. 1-3) on a clock of each world's own: it starts
    at 0 with the world's episode (`episode_start`, or the first `predict`, or after `reset()`)
    and advances by the env's step `dt` (s) at every `predict`, as the trial time of the env's
    observation does without latency."""

    def __init__(self, params: RectangleWaveParams, layout: ObservationLayout, dt: float):
        super().__init__(params, layout)
        self.dt = float(dt)
        self._omega, self._phase = params.omega, params.phase
        self._clock = np.zeros(0)

    def allocate(self, worlds):
        self._clock = np.zeros(worlds)

    def restart(self, ids):
        self._clock[ids] = 0.0

    def act(self, obs):
        highs = valve_highs(self._clock, self._omega, self._phase)
        self._clock = self._clock + self.dt
        return np.where(highs, 1.0, -1.0)


def rectangle_wave(env=None, **params) -> RectangleWave:
    """The paper's local cyclic controller on `env` (a single, vector or SB3 env of
    PAM/CyclicLeg-v2; None: the default leg's layout and step); `params`: the genes of
    `RectangleWaveParams` (`omega_11`, `phase_11`, ...)."""
    task = CyclicLegTask() if env is None else task_of(env)
    if not isinstance(task, CyclicLegTask):
        raise ValueError(f"rectangle_wave drives PAM/CyclicLeg-v2, got an env of {type(task).__name__}")
    return RectangleWave(RectangleWaveParams(**params), task.layout, task.control_dt)


BASELINES = {"rectangle_wave": rectangle_wave}
