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
