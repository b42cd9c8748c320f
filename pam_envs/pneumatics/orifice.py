"""Mass flow of air through a valve orifice: compressible orifice law and square-root law.

Both laws are signed (positive from `p_up` to `p_down`, negative when `p_down` is higher),
zero at equal pressures, and continuous. Pressures are ABSOLUTE (Pa), flows in kg/s.

Near equal pressures a turbulent law has an infinite slope d(flow)/d(pressure), which makes an
explicit chamber integration chatter around equilibrium. Above the pressure ratio
`LAMINAR_RATIO` both laws are therefore continued linearly in the pressure drop (the flow through
a small pressure difference becomes laminar, as in the laminar range of ISO 6358-3): for
r = p_down / p_up in [LAMINAR_RATIO, 1] the flow is the one at LAMINAR_RATIO times
(1 - r) / (1 - LAMINAR_RATIO), continuous at both ends and of finite slope at r = 1. Near
equilibrium a chamber then relaxes with τ = V / (R T k), k the laminar slope dṁ/dΔp: 2-5 ms on
30 cm^3 for the suite's valves (2 mm^2 orifice, MHJ9), so explicit steps below ~2τ are stable.
"""

import numpy as np

from pam_envs.pneumatics.checks import in_range, positive
from pam_envs.pneumatics.constants import KAPPA, R_AIR, RHO_ANR, T_AIR

CD = 0.8  # assumed: discharge coefficient of a small valve orifice; Chandrapal2011 fits C_f but prints none
LAMINAR_RATIO = 0.995  # assumed: pressure ratio above which the flow is laminar (linear in Δp)
CRITICAL_RATIO = (2 / (KAPPA + 1)) ** (KAPPA / (KAPPA - 1))  # 0.5283: Chandrapal2011 eq. 7.6 ("0.528")
C1 = np.sqrt(KAPPA / R_AIR * (2 / (KAPPA + 1)) ** ((KAPPA + 1) / (KAPPA - 1)))  # Chandrapal2011 eq. 7.6
C2 = np.sqrt(2 * KAPPA / (R_AIR * (KAPPA - 1)))  # subsonic constant, see orifice_mass_flow
_LAMINAR_SPAN = 1.0 - LAMINAR_RATIO
_Q_EXPONENT, _R_EXPONENT = (KAPPA - 1) / KAPPA, 1 / (KAPPA - 1)  # q = r^((κ-1)/κ), r^(1/κ) = q^(1/(κ-1))


def check_pressure(name, p) -> np.ndarray:
    """`p` as an array of absolute pressures (Pa), finite and > 0 (a NaN from a blown-up
    integration raises here instead of spreading)."""
    p = np.asarray(p, dtype=float)
    if not (np.minimum.reduce(p, axis=None) > 0.0 and np.maximum.reduce(p, axis=None) < np.inf):
        raise ValueError(f"{name} (absolute Pa) must be finite and > 0, got {p!r}")
    return p


# q = P_cr^((κ-1)/κ) and q^(1/(κ-1)) of a choked flow, by numpy's power loop (as `_orifice_law`'s)
_Q_CHOKED = float(np.power(np.array([CRITICAL_RATIO]), _Q_EXPONENT)[0])
_R_CHOKED = float(np.power(np.array([_Q_CHOKED]), _R_EXPONENT)[0])
# From this many elements (a valve's, conductances of the pressures' shape) `_orifice_law` raises to
# powers only where the flow is subsonic and the orifice open: a power costs about 20-40 ns an
# element, the masking a few numpy calls (~1 µs each).
_MASKED_POWERS = 1024

_CONSTANTS: dict[tuple[int, ...], tuple[np.ndarray, ...]] = {}


def _constants(shape):
    """The laws' constants (1, laminar span, laminar ratio, critical ratio, C2, and the choked q and
    q^(1/(κ-1))) as read-only arrays of `shape`: numpy's same-shape fast path, the same values as
    the scalars (bitwise results)."""
    constants = _CONSTANTS.get(shape)
    if constants is None:
        values = (1.0, _LAMINAR_SPAN, LAMINAR_RATIO, CRITICAL_RATIO, C2, _Q_CHOKED, _R_CHOKED)
        constants = tuple(np.full(shape, value) for value in values)
        for array in constants:
            array.flags.writeable = False
        _CONSTANTS[shape] = constants
    return constants


def _flow(law, p_a, p_b, conductance):
    """Signed flow from a to b: conductance (>= 0) * law(p_up, r) with the laminar continuation."""
    p_up = np.maximum(p_a, p_b)
    c = _constants(p_up.shape)
    ratio = np.minimum(p_a, p_b) / p_up
    laminar = np.minimum(c[0], (c[0] - ratio) / c[1])
    return np.copysign(conductance * laminar * law(p_up, np.minimum(ratio, c[2]), c, conductance), p_a - p_b)


def _orifice_law(p_up, ratio, c, conductance):
    """p_u C2 r^(1/κ) sqrt(1 - r^((κ-1)/κ)) at r clipped up to P_cr, where it equals p_u C1."""
    clipped = np.maximum(ratio, c[3])
    if clipped.size < _MASKED_POWERS or np.shape(conductance) != clipped.shape:
        q = clipped**_Q_EXPONENT
        return p_up * c[4] * q**_R_EXPONENT * np.sqrt(c[0] - q)
    # the powers only where the flow is subsonic and the orifice open; elsewhere the choked q (the
    # same value: r = P_cr there) or, where closed, a finite value that the zero conductance cancels
    subsonic = (ratio > c[3]) & (conductance > 0.0)
    q = np.power(clipped, _Q_EXPONENT, out=c[5].copy(), where=subsonic)
    return p_up * c[4] * np.power(q, _R_EXPONENT, out=c[6].copy(), where=subsonic) * np.sqrt(c[0] - q)


def _sqrt_law(p_up, ratio, c, conductance):
    return np.sqrt(p_up * (c[0] - ratio))


def orifice_flow(p_a, p_b, conductance):
    """Unchecked core of `orifice_mass_flow` for the valves: conductance = cd area / sqrt(T)."""
    return _flow(_orifice_law, p_a, p_b, conductance)


def sqrt_flow(p_a, p_b, conductance):
    """Unchecked core of `sqrt_mass_flow` for the valves: conductance = RHO_ANR a_v."""
    return _flow(_sqrt_law, p_a, p_b, conductance)


def orifice_mass_flow(p_up, p_down, area, cd=CD, temperature=T_AIR):
    """Mass flow (kg/s) through an orifice of `area` (m^2) from `p_up` to `p_down` (Pa absolute).

    Chandrapal2011 eq. 7.5-7.6, with r = p_d / p_u, T the upstream temperature (K):
        choked,   r <= P_cr = 0.528:  ṁ = C_f A C1 p_u / sqrt(T)
        subsonic, r >  P_cr:          ṁ = C_f A C2 p_u / sqrt(T) r^(1/κ) sqrt(1 - r^((κ-1)/κ))
    with C1 = sqrt(κ/R (2/(κ+1))^((κ+1)/(κ-1))) as printed. The printed subsonic branch, exponent
    κ - 1 on r and C2 = sqrt(κ/R 2/(κ+1)), is half the choked flow at P_cr (a jump); here the
    standard (Sanville, ISO 6358-type) subsonic form with C2 = sqrt(2κ / (R (κ-1))) is used,
    which equals the choked flow at P_cr = (2/(κ+1))^(κ/(κ-1)) exactly and has its maximum there.
    Laminar (linear) above r = LAMINAR_RATIO, see the module docstring.
    """
    area = in_range("area (m^2)", area, 0.0)
    cd = in_range("cd", cd, 0.0, 1.0, low_open=True)
    conductance = cd * area / np.sqrt(positive("temperature (K)", temperature))
    return orifice_flow(check_pressure("p_up", p_up), check_pressure("p_down", p_down), conductance)


def sqrt_mass_flow(p_up, p_down, av):
    """Mass flow (kg/s) of the square-root valve law of Meng2015 eq. 4-8.

    Q = a_v sqrt(Δp) (eq. 4, 7 with a_v = C_v / sqrt(S_g)), Q in m^3/s of air at the ISO 8778
    reference (ANR), converted to mass with RHO_ANR; `av` in m^3/(s Pa^0.5). Laminar (linear)
    above p_down / p_up = LAMINAR_RATIO, see the module docstring.
    """
    conductance = RHO_ANR * in_range("av (m^3/(s Pa^0.5))", av, 0.0)
    return sqrt_flow(check_pressure("p_up", p_up), check_pressure("p_down", p_down), conductance)


def nominal_area(flow_anr, p_up, p_down, cd=CD, temperature=T_AIR):
    """Orifice area (m^2) that passes `flow_anr` (m^3/s ANR) from `p_up` to `p_down` (Pa absolute):
    turns a datasheet's nominal flow into the `area` of `orifice_mass_flow`."""
    flow_anr = positive("flow_anr (m^3/s ANR)", flow_anr)
    return RHO_ANR * flow_anr / orifice_mass_flow(p_up, p_down, 1.0, cd, temperature)
