"""experiments/biped_walk_search.py: it starts from the shipped robot, the shipped robot meets its
constraint, and its score prefers the walk it was searched for."""

import dataclasses

import numpy as np
import pytest

from pam_envs.robots import biped


@pytest.fixture(scope="module")
def search():
    from experiments import biped_walk_search

    return biped_walk_search


def test_current_is_the_shipped_robot(search):
    """The shipped numbers round-trip through a candidate vector (to rounding: θ's via degrees)."""
    params = search.params_of(search.current())
    for field in dataclasses.fields(biped.BipedParams):
        np.testing.assert_allclose(
            getattr(params, field.name), getattr(biped.PARAMS, field.name), rtol=1e-12, err_msg=field.name
        )


def test_shipped_numbers_meet_the_pid_reach_constraint(search):
    """Li2025 §5.2.3, the search's constraint: the shipped robot's swing-leg PID reaches Table 3's
    late pressures within 200 ms (the paper's bound); a 2x smaller proportional valve on #5 would
    not."""
    x = search.current()
    assert search.pid_reach(x) <= 0.2
    slow = x.copy()
    slow[13] = 0.5 * x[13]
    assert search.pid_reach(slow) > 0.2


def test_shipped_robot_holds_its_start_and_scores_its_walk_above_slip_off(search):
    """On one of the search's seeds the shipped robot starts as the score asks (front foot up, the
    back one carrying > 10 % of the weight, the front landing after a swing) and walks 3 s with >= 3 steps; the search's
    score puts it above `slip_off` on the same robot and seed, which falls."""
    x, seconds = search.current(), 3.0
    (walk,) = search.run_trials(x, [60], seconds)
    (off,) = search.run_trials(x, [60], seconds, slip_on=0.0)
    assert walk["front_hold_n"] == 0.0 and walk["back_hold_n"] > 0.1 * search.WEIGHT and walk["first_front_s"] >= 0.15
    assert walk["steps"] >= 3 and walk["walked_s"] == pytest.approx(seconds)
    assert off["fell"] == 1.0
    assert search.score(walk, seconds, 3.0) > search.score(off, seconds, 3.0)


def test_gait_gate_measures_the_excess_over_the_step_and_midstance_bounds(search):
    """The gate on the step and the mid-stance speed: 0 within both bounds, else each mean's
    excess relative to its bound, summed; a bound of 0 is off and a trial without the measure
    (a fall before a step) does not count."""
    trials = [
        {"step_m": 0.30, "midstance_mps": 0.5},
        {"step_m": 0.20, "midstance_mps": float("nan")},
    ]
    assert search.gait_excess(trials, 0.25, 0.5) == 0.0
    assert search.gait_excess(trials, 0.20, 0.4) == pytest.approx(0.25 + 0.25)
    assert search.gait_excess(trials, 0.0, 0.4) == pytest.approx(0.25)
    assert search.gait_excess(trials, 0.0, 0.0) == 0.0


def test_the_search_bounds_reach_the_papers_hip_contraction_and_a_real_valve(search):
    """The searched ranges include the hip PAMs' ~30 % contraction of Li2025 §3.1 and a solenoid
    as small as a 2.1 mm^2 MHE2-like valve (the core's `AREA_MHE2`), and contain the shipped robot."""
    from pam_envs.pneumatics.valves import AREA_MHE2

    names = search.NAMES
    assert search.HIGH[names.index("hip_contraction")] >= 0.30
    assert search.LOW[names.index("solenoid_area")] <= AREA_MHE2 < 2.2e-6
    assert np.all((search.LOW <= search.current()) & (search.current() <= search.HIGH))


def test_bound_replaces_one_range_and_rejects_bad_text(search):
    low, high = search.bounds(["hip_contraction=0.26:0.30"])
    i = search.NAMES.index("hip_contraction")
    assert (low[i], high[i]) == (0.26, 0.30)
    np.testing.assert_array_equal(np.delete(low, i), np.delete(search.LOW, i))
    for bad in ("hip=0.2:0.3", "hip_contraction=0.3:0.2", "hip_contraction=0.2", "r4=a:b"):
        with pytest.raises(ValueError, match="NAME=LOW:HIGH"):
            search.bounds([bad])
