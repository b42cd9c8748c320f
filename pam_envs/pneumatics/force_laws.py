"""Static force laws of pneumatic artificial muscles: force(gauge pressure, length).

Every law is vectorized over muscles (parameter arrays of shape (n,)), returns the pulling force
in N, never negative (a PAM only pulls), and its derivative in length, the muscle's stiffness
dF/dlength in N/m (positive: a longer muscle pulls harder). Pressures are gauge, in Pa. Laws are
stateless and elementwise: pressures and lengths may carry leading axes, e.g. (W, n) for W
worlds, against which the (n,) parameters broadcast.
"""

import numpy as np

from pam_envs.pneumatics.checks import as_array, in_range, positive, world_copy

NEUTRAL_BRAID_ANGLE = np.arctan(np.sqrt(2.0))  # rad, 54.7°: a braid at this angle gives no force


class ForceLaw:
    """Base class: subclasses implement `_raw(p_gauge, length)` -> (force, dforce/dlength)."""

    rest_length: np.ndarray  # m, relaxed (unpressurized, unloaded) length of each muscle
    # per-muscle parameters `_raw` reads, and the constants it uses (both world-shaped by `for_worlds`)
    _per_muscle: tuple[str, ...] = ("rest_length",)
    _constants: tuple[tuple[str, float], ...] = (("_one", 1.0), ("_zero", 0.0))
    _one = 1.0
    _zero = 0.0

    @property
    def n(self) -> int:
        shape = np.shape(self.rest_length)  # (n,), or (W, n) in a `for_worlds` copy
        return shape[-1] if shape else 1

    def for_worlds(self, worlds: int) -> "ForceLaw":
        """This law with its parameters and constants copied into `worlds` worlds, (W, n): for
        inputs of exactly that shape only (the bank's step); bitwise the same results."""
        return world_copy(self, self._per_muscle, worlds, self.n, self._constants)

    def contraction(self, length):
        """Contraction ratio ε = (l0 - l) / l0 (positive when shorter than at rest)."""
        return self._one - np.asarray(length) / self.rest_length

    def force_and_stiffness(self, p_gauge, length):
        """Force (N, >= 0) and dF/dlength (N/m, zero where the force is clipped at zero)."""
        force, slope = self._raw(np.asarray(p_gauge, dtype=float), np.asarray(length, dtype=float))
        zero = self._zero
        pulling = force > zero
        if np.count_nonzero(pulling) == pulling.size and slope.shape == pulling.shape:
            return force, slope  # every muscle pulls: the clip and the mask (and its broadcast) keep them
        return np.maximum(force, zero), slope * pulling

    def force(self, p_gauge, length):
        """Force (N, >= 0): the force of `force_and_stiffness` without computing the stiffness."""
        return np.maximum(
            self._raw_force(np.asarray(p_gauge, dtype=float), np.asarray(length, dtype=float)), self._zero
        )

    def _raw_force(self, p_gauge, length):
        """The force of `_raw` (laws may skip the slope's operations: the same force operations)."""
        return self._raw(p_gauge, length)[0]

    def stiffness(self, p_gauge, length):
        return self.force_and_stiffness(p_gauge, length)[1]

    def pressure_for_force(self, force, length, p_max: float, iterations: int = 40):
        """Smallest gauge pressure in [0, p_max] (Pa) giving `force` (N) at `length` (m), by
        bisection (every law is monotone in pressure); p_max where the force is out of reach."""
        force = np.asarray(force, dtype=float)
        low = np.zeros(np.broadcast(force, np.asarray(length)).shape)
        high = np.full_like(low, p_max)
        for _ in range(iterations):
            mid = 0.5 * (low + high)
            short = self.force(mid, length) < force
            low, high = np.where(short, mid, low), np.where(short, high, mid)
        return high

    def _raw(self, p_gauge, length):
        raise NotImplementedError


class ChouTondu(ForceLaw):
    """McKibben muscle from braid geometry and virtual work.

    F = π r0² p [β1 (1 - k ε)² - β2], β1 = 3 / tan² α0, β2 = 1 / sin² α0
    (Chandrapal2011 eq. 7.2; Lei2017 eq. 3 with d0 = 2 r0). `end_factor`
    k >= 1 is Tondu and Lopez's correction for the conical ends (k = 1: Chou and Hannaford).
    The force vanishes at the maximum contraction ε_max = (1 - sqrt(β2 / β1)) / k.
    """

    def __init__(self, rest_length, radius, braid_angle, end_factor=1.0):
        self.rest_length = np.atleast_1d(positive("rest_length", rest_length))
        n = self.rest_length.size
        self.radius = positive("radius", radius, n=n)
        self.braid_angle = in_range(
            "braid_angle", braid_angle, 0.0, NEUTRAL_BRAID_ANGLE, n=n, low_open=True, high_open=True
        )
        self.end_factor = in_range("end_factor", end_factor, 1.0, 3.0, n=n)
        self.area = np.pi * self.radius**2
        self.beta1 = 3.0 / np.tan(self.braid_angle) ** 2
        self.beta2 = 1.0 / np.sin(self.braid_angle) ** 2
        # k = 1 skips the multiplications by 1 (exact); otherwise 1 - k ε = (1 - k) + (k / l0) l
        # and dF/dl = area p (2 β1 k / l0) (1 - k ε), two operations each
        self._unit = bool(np.all(self.end_factor == 1.0))
        self._two_beta1 = self.beta1 * 2.0  # exact: (area_p * 2) * beta1 == area_p * (2 beta1) bitwise
        self._intercept = 1.0 - self.end_factor
        self._per_length = self.end_factor / self.rest_length
        self._slope_gain = self._two_beta1 * self._per_length

    _per_muscle = (
        "rest_length",
        "end_factor",
        "area",
        "beta1",
        "beta2",
        "_two_beta1",
        "_intercept",
        "_per_length",
        "_slope_gain",
    )

    @property
    def max_contraction(self) -> np.ndarray:
        return (1.0 - np.sqrt(self.beta2 / self.beta1)) / self.end_factor

    @staticmethod
    def braid_angle_for(max_contraction, end_factor=1.0):
        """Braid angle (rad) of a muscle with end factor k whose force vanishes at `max_contraction`:
        β1 (1 - k ε_max)² = β2 gives cos α0 = 1 / (√3 (1 - k ε_max)) (k = 1: Chou's muscle)."""
        k = float(in_range("end_factor", end_factor, 1.0, 3.0))
        eps = in_range(
            "max_contraction", max_contraction, 0.0, (1.0 - 1.0 / np.sqrt(3.0)) / k, low_open=True, high_open=True
        )
        return np.arccos(1.0 / (np.sqrt(3.0) * (1.0 - k * eps)))

    def _stretch(self, length):
        """1 - k ε."""
        if self._unit:
            return self._one - self.contraction(length)
        return self._intercept + self._per_length * length

    def _raw_force(self, p_gauge, length):
        stretch = self._stretch(length)
        return self.area * p_gauge * (self.beta1 * (stretch * stretch) - self.beta2)

    def _raw(self, p_gauge, length):
        stretch = self._stretch(length)
        area_p = self.area * p_gauge
        force = area_p * (self.beta1 * (stretch * stretch) - self.beta2)
        if self._unit:
            slope = area_p * self._two_beta1 * stretch / self.rest_length
        else:
            slope = area_p * self._slope_gain * stretch
        return force, slope


class IdentifiedPAM(ForceLaw):
    """Identified model of a self-made PAM (Li2025 eq. 12-13).

    F = p F0 f_la(l) + f_lp(l), f_la = 1 + a0 l + a1 l², f_lp = c0 + c1 l,
    with l the muscle length in m and p the gauge pressure in Pa (the paper leaves its units to its
    supplement). F0 (N/Pa) may be negative: with a0 = 0, a1 = -1/l_min² and F0 = -π r0² β2 the law
    is Chou's. `rest_length` is the relaxed length, used for the contraction ratio only.
    """

    def __init__(self, rest_length, gain, a0, a1, c0, c1):
        self.rest_length = np.atleast_1d(positive("rest_length", rest_length))
        n = self.rest_length.size
        self.gain = as_array("gain", gain, n)
        self.a0, self.a1 = as_array("a0", a0, n), as_array("a1", a1, n)
        self.c0, self.c1 = as_array("c0", c0, n), as_array("c1", c1, n)
        self._two_a1 = 2.0 * self.a1  # exact: (2 a1) l == 2 (a1 l) bitwise

    _per_muscle = ("rest_length", "gain", "a0", "a1", "c0", "c1", "_two_a1")

    def _raw_force(self, p_gauge, length):
        active = self._one + self.a0 * length + self.a1 * (length * length)
        return p_gauge * self.gain * active + self.c0 + self.c1 * length

    def _raw(self, p_gauge, length):
        active = self._one + self.a0 * length + self.a1 * (length * length)
        gain_p = p_gauge * self.gain
        force = gain_p * active + self.c0 + self.c1 * length
        slope = gain_p * (self.a0 + self._two_a1 * length) + self.c1
        return force, slope


class StaticPAM(ForceLaw):
    """Static model without weave geometry (Chandrapal2011 eq. 7.4).

    F = K_p(p) p [l_max (1 - ε) - l_min] = K_p(p) p (l - l_min), with l_max the relaxed length,
    l_min the fully contracted length and the experimentally determined K_p(p) = kp0 + kp1 p (m).
    """

    def __init__(self, rest_length, min_length, kp0, kp1=0.0):
        self.rest_length = np.atleast_1d(positive("rest_length", rest_length))
        n = self.rest_length.size
        self.min_length = in_range(
            "min_length", min_length, 0.0, float(np.min(self.rest_length)), n=n, low_open=True, high_open=True
        )
        self.kp0 = positive("kp0", kp0, n=n)
        self.kp1 = as_array("kp1", kp1, n)

    _per_muscle = ("rest_length", "min_length", "kp0", "kp1")

    def _raw(self, p_gauge, length):
        gain = (self.kp0 + self.kp1 * p_gauge) * p_gauge
        return gain * (length - self.min_length), gain


class TabulatedPAM(ForceLaw):
    """Measured force surface (e.g. a datasheet curve or a fitted surface), bilinearly interpolated.

    `forces[i, j]` (N) is measured at gauge pressure `pressures[i]` (Pa) and contraction
    `contractions[j]`; both axes ascending. Queries outside the table are clamped to its edges,
    except the force, which scales linearly with pressure above the last row (the surface is not
    extrapolated in contraction). One table serves all muscles; `rest_length` may differ.
    """

    def __init__(self, pressures, contractions, forces, rest_length):
        self.pressures = as_array("pressures", pressures)
        self.contractions = as_array("contractions", contractions)
        self.forces = as_array("forces", forces)
        self.rest_length = np.atleast_1d(positive("rest_length", rest_length))
        if self.forces.shape != (self.pressures.size, self.contractions.size):
            raise ValueError(
                f"forces must have shape (len(pressures), len(contractions)) = "
                f"{(self.pressures.size, self.contractions.size)}, got {self.forces.shape}"
            )
        for name, axis in (("pressures", self.pressures), ("contractions", self.contractions)):
            if axis.size < 2 or np.any(np.diff(axis) <= 0):
                raise ValueError(f"{name} must be strictly ascending with at least 2 entries")
        if np.any(self.pressures < 0):
            raise ValueError("pressures must be gauge pressures >= 0 Pa")

    @staticmethod
    def _cell(axis, x):
        i = np.clip(np.searchsorted(axis, x, side="right") - 1, 0, axis.size - 2)
        return i, (np.clip(x, axis[0], axis[-1]) - axis[i]) / (axis[i + 1] - axis[i])

    def _raw(self, p_gauge, length):
        eps = self.contraction(length)
        p_top = self.pressures[-1]
        scale = np.where(p_gauge > p_top, p_gauge / p_top, 1.0)
        i, u = self._cell(self.pressures, p_gauge)
        j, w = self._cell(self.contractions, eps)
        f = self.forces
        lo = f[i, j] + w * (f[i, j + 1] - f[i, j])
        hi = f[i + 1, j] + w * (f[i + 1, j + 1] - f[i + 1, j])
        force = scale * (lo + u * (hi - lo))
        d_eps = self.contractions[j + 1] - self.contractions[j]
        dforce_deps = ((1 - u) * (f[i, j + 1] - f[i, j]) + u * (f[i + 1, j + 1] - f[i + 1, j])) / d_eps
        inside = (eps >= self.contractions[0]) & (eps <= self.contractions[-1])
        slope = np.where(inside, -scale * dforce_deps / self.rest_length, 0.0)
        return force, slope
