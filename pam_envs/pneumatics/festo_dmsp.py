"""Festo Fluidic Muscle DMSP/MAS static force law, built on the catalogue's characteristics.

The Festo catalogue "Fluidic Muscle DMSP/MAS" (cited by Meng2015 ref. [17])
states that the tensile force "is at its maximum at the start of the contraction and then
decreases in a virtually linear manner as a function of stroke" to zero, gives the theoretical
force at 6 bar and zero contraction (1500 N for the DMSP-20), a maximum stroke of 25 % of the
nominal length and 0-6 bar operating pressure. Its force/contraction diagram draws one such
falling line per pressure, the free (zero-force) contraction growing with pressure. This law is
that family of lines:

    F(p, ε) = F_th [ p / p_max - ε (N p_c / (ε_max p_max)) h(p / p_c) ],   h(x) = x / (1 - e^-x)

equivalently F = F_th (p / p_max) (1 - ε / ε_free(p)) with the free contraction
ε_free(p) = ε_max (1 - e^(-p / p_c)) / N, N = 1 - e^(-p_max / p_c): F(p_max, 0) = F_th,
F(p_max, ε_max) = 0, and at p = 0 a stretched muscle (ε < 0, the catalogue's pretension range)
still pulls. `p_c`, the pressure scale of the free contraction, is not a catalogue number:
assumed 2 bar, which puts the free contraction at about 10 % at 1 bar and 17 % at 2 bar. The
catalogue's diagram could not be re-read for this release: check F_th and p_c against the
current datasheet when refitting.
"""

import numpy as np

from pam_envs.pneumatics.checks import in_range, positive
from pam_envs.pneumatics.force_laws import ForceLaw

_SMALL = 1e-8  # below this p / p_c, h(x) = x / (1 - e^-x) is taken as its expansion 1 + x / 2


class FestoDMSP(ForceLaw):
    """Linear-in-stroke force lines of a Festo DMSP/MAS fluidic muscle (see module docstring).

    Args:
        rest_length: m, nominal (relaxed) length of each muscle.
        theoretical_force: N, force at `max_pressure` and zero contraction.
        max_pressure: Pa gauge, top of the catalogue's operating range.
        max_contraction: free contraction at `max_pressure` (fraction of the rest length).
        pressure_scale: Pa, p_c of the free contraction ε_free(p).
    """

    def __init__(
        self, rest_length, theoretical_force=1500.0, max_pressure=6e5, max_contraction=0.25, pressure_scale=2e5
    ):
        self.rest_length = positive("rest_length", rest_length)
        n = self.rest_length.size
        self.theoretical_force = positive("theoretical_force", theoretical_force, n=n)
        self.max_pressure = positive("max_pressure", max_pressure, n=n)
        self.max_contraction = in_range(
            "max_contraction", max_contraction, 0.0, 1.0, n=n, low_open=True, high_open=True
        )
        self.pressure_scale = positive("pressure_scale", pressure_scale, n=n)
        norm = -np.expm1(-self.max_pressure / self.pressure_scale)
        # N/1 of contraction at h = 1, divided by F_th: the slope of the lines' family
        self._slope = norm * self.pressure_scale / (self.max_contraction * self.max_pressure)
        self._force_slope = self.theoretical_force * self._slope  # F_th * slope, as `_raw` multiplies first

    _per_muscle = ("rest_length", "theoretical_force", "max_pressure", "pressure_scale", "_force_slope")
    _constants = (("_one", 1.0), ("_zero", 0.0), ("_half", 0.5), ("_small", _SMALL))
    _half = 0.5
    _small = _SMALL

    def free_contraction(self, p_gauge):
        """ε_free(p): contraction at which the force vanishes at gauge pressure p (Pa)."""
        p = np.maximum(np.asarray(p_gauge, dtype=float), 0.0)
        return p / (self.max_pressure * self._slope * _h(p / self.pressure_scale))

    def _raw(self, p_gauge, length):
        p = np.maximum(p_gauge, self._zero)
        x = p / self.pressure_scale
        small = x < self._small  # _h(x), its constants world-shaped in a `for_worlds` copy
        if np.count_nonzero(small):
            one = self._one
            h = np.where(small, one + self._half * x, x / -np.expm1(-np.where(small, one, x)))
        else:  # no x near 0 (the usual case): x / -expm1(-x), as (-x) / expm1(-x) (the same division)
            minus_x = np.negative(x)
            h = minus_x / np.expm1(minus_x)
        gain = self._force_slope * h  # N per unit ε
        force = self.theoretical_force * p / self.max_pressure - gain * self.contraction(length)
        return force, gain / self.rest_length


def _h(x):
    """x / (1 - e^-x), continuous at x = 0 (value 1)."""
    x = np.asarray(x, dtype=float)
    small = x < _SMALL
    return np.where(small, 1.0 + 0.5 * x, x / -np.expm1(-np.where(small, 1.0, x)))
