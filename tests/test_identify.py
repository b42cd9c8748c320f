"""Identification of Li2025 eq. 12-13 from bench recordings (§4.2), with the true law and without."""

import numpy as np
import pytest

from pam_envs.envs.muscle_bench import make_force_law
from pam_envs.identify import fit_chou, fit_identified, record_bench, tondu_as_identified
from pam_envs.pneumatics import IdentifiedPAM
from pam_envs.robots.muscle_bench import MUSCLE


def test_tondu_law_written_as_eq_12_13_is_the_same_law():
    tondu = make_force_law("tondu")
    same = IdentifiedPAM(MUSCLE.rest_length, **tondu_as_identified(tondu))
    p, length = np.linspace(1e5, 6e5, 6)[:, None], np.linspace(0.75, 1.0, 11) * MUSCLE.rest_length
    np.testing.assert_allclose(same.force(p, length), tondu.force(p, length), rtol=1e-10, atol=1e-9)


def test_identification_recovers_the_generating_parameters_of_an_eq_12_13_muscle():
    """v1's muscle (the bench's muscle *is* eq. 12-13, no hysteresis): the fit recovers its own law."""
    pressure, length, force = record_bench(seed=1, trials=8, trial_seconds=3.0, force_law="identified", hysteresis=0.0)
    fit = fit_identified(pressure, length, force)
    true = MUSCLE.identified_parameters()
    predicted = IdentifiedPAM(MUSCLE.rest_length, **fit.parameters).force(pressure, length)
    exact = IdentifiedPAM(MUSCLE.rest_length, **true).force(pressure, length)
    taut = exact > 8.0
    assert np.sqrt(np.mean((predicted - exact)[taut] ** 2)) < 2.0  # N, below the load cell's noise
    for name in ("gain", "a1", "c0", "c1"):
        assert fit.parameters[name] == pytest.approx(true[name], rel=0.1)


def test_identification_of_the_hysteretic_tondu_muscle_fits_like_the_paper_but_not_exactly():
    """v2's muscle (Chou-Tondu with 10 N of Maxwell-slip hysteresis): eq. 12-13 fits as well as
    the paper's (R² > 0.97) but the residual is the hysteresis, well above the sensors' noise
    (R² of a noise-only residual would be > 0.999), and the fitted law stays within the
    hysteresis width of the true static law."""
    pressure, length, force = record_bench(seed=1, trials=8, trial_seconds=3.0)
    fit = fit_identified(pressure, length, force)
    assert 0.97 < fit.r2 < 0.998
    tondu = make_force_law("tondu")
    predicted = IdentifiedPAM(MUSCLE.rest_length, **fit.parameters).force(pressure, length)
    taut = tondu.force(pressure, length) > 8.0
    error = (predicted - tondu.force(pressure, length))[taut]
    assert 1.0 < np.sqrt(np.mean(error**2)) < 10.0  # N: more than the noise, less than the loop
    chou = fit_chou(pressure, length, force, MUSCLE.rest_length)
    assert 0.97 < chou.r2 < fit.r2  # Chou's two coefficients fit worse than eq. 12-13's five


def test_identification_rejects_too_few_taut_samples():
    with pytest.raises(ValueError, match="at least 10 samples"):
        fit_identified(np.ones(50), np.ones(50), np.zeros(50))


def test_identified_model_predicts_the_suspended_joint_angle_to_the_papers_order():
    """Li2025 §4.3: the model identified on the bench predicts the suspended joint's angle with an
    RMSE of 6.750-8.493°; same order here (within a factor of 3 either way), and most of it is
    the link's weight the model neglects (the massless link's error is less than half)."""
    from experiments.muscle_bench import rig_samples, rmse_deg

    fit = fit_identified(*record_bench(seed=3))
    law = IdentifiedPAM(MUSCLE.rest_length, **fit.parameters)
    loaded = rmse_deg(rig_samples(3, {}, {}), law)
    massless = rmse_deg(rig_samples(3, {"link_mass": 0.0}, {}), law)
    assert 6.750 / 3 < loaded < 8.493 * 3
    assert massless < 0.5 * loaded
