"""Force laws against their papers' equations and the physics every PAM obeys."""

import numpy as np
import pytest

from pam_envs.pneumatics.festo_dmsp import FestoDMSP
from pam_envs.pneumatics.force_laws import ChouTondu, IdentifiedPAM, StaticPAM, TabulatedPAM
from pam_envs.pneumatics.straight_fiber import StraightFiber
from pam_envs.pneumatics.volume import BraidVolume, LinearVolume
from pam_envs.robots.muscle_bench import MUSCLE

L0, R0, ALPHA = 0.24, 0.005, np.radians(25.0)  # Lei2017 Table 1: PAM2/3, d0 10 mm, braid 25°


def laws():
    chou = ChouTondu(L0, R0, ALPHA)
    identified = IdentifiedPAM(MUSCLE.rest_length, **MUSCLE.identified_parameters())
    static = StaticPAM(L0, 0.75 * L0, kp0=2e-4, kp1=1e-10)
    p_grid, c_grid = np.linspace(0, 6e5, 7), np.linspace(-0.05, 0.4, 10)
    table = TabulatedPAM(p_grid, c_grid, chou.force(p_grid[:, None], L0 * (1 - c_grid[None, :])), L0)
    return {"chou": chou, "identified": identified, "static": static, "table": table}


def test_chou_at_zero_contraction_is_p_area_beta_difference():
    law, p = ChouTondu(L0, R0, ALPHA), 4e5
    beta1, beta2 = 3 / np.tan(ALPHA) ** 2, 1 / np.sin(ALPHA) ** 2
    assert law.force(p, L0) == pytest.approx(p * np.pi * R0**2 * (beta1 - beta2), rel=1e-12)


def test_chou_zero_at_max_contraction_and_beyond():
    law = ChouTondu(L0, R0, ALPHA)
    eps_max = 1 - 1 / (np.sqrt(3) * np.cos(ALPHA))  # a (1 - ε)² = b
    assert law.max_contraction == pytest.approx(eps_max)
    assert law.force(5e5, L0 * (1 - eps_max)) == pytest.approx(0.0, abs=1e-9)
    assert law.force(5e5, L0 * (1 - eps_max - 0.05)) == 0.0
    assert law.force(5e5, L0 * (1 - eps_max + 0.01)) > 0.0


@pytest.mark.parametrize("end_factor", [1.0, 1.25, 1.4])
def test_tondu_end_factor_follows_its_equation_and_braid_angle_for_its_contraction(end_factor):
    """Tondu's correction: F = π r0² p [β1 (1 - k ε)² - β2]; `braid_angle_for(ε_max, k)` puts
    the zero of the force at ε_max."""
    angle = ChouTondu.braid_angle_for(0.3, end_factor)
    law, p, eps = ChouTondu(L0, R0, angle, end_factor), 4e5, 0.1
    beta1, beta2 = 3 / np.tan(angle) ** 2, 1 / np.sin(angle) ** 2
    expected = np.pi * R0**2 * p * (beta1 * (1 - end_factor * eps) ** 2 - beta2)
    assert law.force(p, L0 * (1 - eps)) == pytest.approx(expected, rel=1e-12)
    assert law.max_contraction == pytest.approx(0.3, rel=1e-12)
    assert law.force(p, L0 * 0.7) == pytest.approx(0.0, abs=1e-9)
    assert law.force(p, L0 * 0.71) > 0.0


def test_braid_angle_for_rejects_a_contraction_the_end_factor_cannot_reach():
    with pytest.raises(ValueError, match="max_contraction"):
        ChouTondu.braid_angle_for(0.35, 1.25)  # (1 - 1/√3) / 1.25 = 0.338


def test_chou_equals_virtual_work_of_braid_volume():
    """Chandrapal2011 eq. 7.1: F δl = -p δV, with V from the braid geometry."""
    law, volume = ChouTondu(L0, R0, ALPHA), BraidVolume(L0, R0, ALPHA)
    length, p, h = np.linspace(0.8 * L0, L0, 7), 3e5, 1e-7
    dv_dl = (volume.volume(length + h) - volume.volume(length - h)) / (2 * h)
    np.testing.assert_allclose(law.force(p, length), -p * dv_dl, rtol=1e-5)


@pytest.mark.parametrize("name", ["chou", "identified", "static", "table"])
def test_never_negative_and_monotone_in_pressure(name):
    law = laws()[name]
    length = np.linspace(0.5, 1.05, 40) * law.rest_length[0]
    forces = np.array([law.force(p, length) for p in np.linspace(0, 6e5, 13)])
    assert np.all(forces >= 0)
    assert np.all(np.diff(forces, axis=0) >= -1e-9)


@pytest.mark.parametrize("name", ["chou", "identified", "static", "table"])
def test_stiffness_is_derivative_of_force(name):
    law, h = laws()[name], 1e-6
    length = np.array([0.83, 0.9, 0.97]) * law.rest_length[0] + 1e-4  # off the table's grid lines
    numeric = (law.force(4e5, length + h) - law.force(4e5, length - h)) / (2 * h)
    np.testing.assert_allclose(law.stiffness(4e5, length), numeric, rtol=1e-4, atol=1e-6)


def test_identified_model_with_chou_coefficients_is_chou():
    chou = ChouTondu(L0, R0, ALPHA)
    l_min = L0 * (1 - chou.max_contraction[0])
    identified = IdentifiedPAM(L0, gain=-np.pi * R0**2 * chou.beta2[0], a0=0, a1=-1 / l_min**2, c0=0, c1=0)
    length = np.linspace(0.7, 1.0, 9) * L0
    np.testing.assert_allclose(identified.force(3e5, length), chou.force(3e5, length), rtol=1e-10)


def test_static_model_is_linear_in_length_and_zero_at_min_length():
    law = StaticPAM(0.29, 0.29 * 0.75, kp0=3e-4)  # Chandrapal2011: MAS-10-N290, 25 % contraction
    assert law.force(5e5, 0.29 * 0.75) == 0.0
    assert law.force(5e5, 0.29) == pytest.approx(3e-4 * 5e5 * 0.29 * 0.25)
    assert law.stiffness(5e5, 0.28) == pytest.approx(3e-4 * 5e5)


def test_table_reproduces_its_grid_and_is_exact_for_bilinear_data():
    p, c = np.array([0, 2e5, 6e5]), np.array([0.0, 0.1, 0.3])
    forces = 1e-3 * p[:, None] * (1 - 2 * c[None, :]) + 5.0
    law = TabulatedPAM(p, c, forces, 0.2)
    np.testing.assert_allclose(law.force(p[:, None], 0.2 * (1 - c[None, :])), forces)
    q, e = 3.3e5, 0.17
    assert law.force(q, 0.2 * (1 - e)) == pytest.approx(1e-3 * q * (1 - 2 * e) + 5.0)


@pytest.mark.parametrize("name", ["chou", "identified", "static", "table"])
def test_pressure_for_force_inverts_the_law(name):
    law = laws()[name]
    length = np.array([0.95, 0.9]) * law.rest_length[0]
    p = np.array([1.5e5, 4.2e5])
    np.testing.assert_allclose(law.pressure_for_force(law.force(p, length), length, 6e5), p, rtol=1e-6)


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({"rest_length": -0.1, "radius": R0, "braid_angle": ALPHA}, "rest_length"),
        ({"rest_length": L0, "radius": 0.0, "braid_angle": ALPHA}, "radius"),
        ({"rest_length": L0, "radius": R0, "braid_angle": np.radians(60)}, "braid_angle"),
        ({"rest_length": np.nan, "radius": R0, "braid_angle": ALPHA}, "rest_length"),
    ],
)
def test_impossible_parameters_raise_naming_them(kwargs, word):
    with pytest.raises(ValueError, match=word):
        ChouTondu(**kwargs)


def test_laws_and_volumes_take_a_worlds_axis():
    """(W, n) pressures and lengths against (n,) parameters: row w is bitwise the (n,) call."""
    rest = np.array([0.2, 0.24, 0.3])
    p_grid, c_grid = np.linspace(0, 6e5, 7), np.linspace(-0.05, 0.4, 10)
    table = ChouTondu(L0, R0, ALPHA).force(p_grid[:, None], L0 * (1 - c_grid[None, :]))
    chou = ChouTondu(rest, R0, ALPHA, end_factor=[1.0, 1.2, 1.1])
    laws = [
        chou,
        IdentifiedPAM(np.full(3, MUSCLE.rest_length), **MUSCLE.identified_parameters()),
        StaticPAM(rest, 0.15, kp0=2e-4, kp1=1e-10),
        TabulatedPAM(p_grid, c_grid, table, rest),
        StraightFiber(0.25, 0.01, 1e-3, 1e6, segments=2, n=3),
        FestoDMSP(rest),
    ]
    volumes = [BraidVolume(rest, R0, ALPHA), LinearVolume(30e-6, 2.0, rest), laws[4]]
    rng = np.random.default_rng(2)
    p = rng.uniform(0, 6e5, (4, 3))
    for law in laws:
        length = law.rest_length * rng.uniform(0.75, 1.02, (4, 3))
        force, stiffness = law.force_and_stiffness(p, length)
        target = law.force(p, length)
        inverse = law.pressure_for_force(target, length, 6e5)
        assert force.shape == stiffness.shape == inverse.shape == (4, 3)
        np.testing.assert_array_equal(law.contraction(length), 1 - length / law.rest_length)
        for w in range(4):
            np.testing.assert_array_equal(force[w], law.force(p[w], length[w]))
            np.testing.assert_array_equal(stiffness[w], law.stiffness(p[w], length[w]))
            np.testing.assert_array_equal(inverse[w], law.pressure_for_force(target[w], length[w], 6e5))
        if hasattr(law, "free_contraction"):
            free = law.free_contraction(p)
            assert free.shape == (4, 3)
            for w in range(4):
                np.testing.assert_array_equal(free[w], law.free_contraction(p[w]))
    assert chou.max_contraction.shape == (3,)
    for volume in volumes:
        length = volume.rest_length * rng.uniform(0.75, 1.02, (4, 3))
        v = volume.volume(length)
        assert v.shape == (4, 3)
        for w in range(4):
            np.testing.assert_array_equal(v[w], volume.volume(length[w]))
