"""The leaderboard pages: 3 significant figures, dashes where a metric does not apply, rl-zoo3's
columns, wall times, each row's env spec and versions, plots as linked PNG files, trajectories
by the env's observation layout."""

import json
import math
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pam_envs import ENV_IDS
from pam_envs.training.bench import bench
from pam_envs.training.evaluate import make_env
from pam_envs.training.leaderboard import VERSION_KEYS, env_table, fmt, fmt_ci, seed_band, trajectory_panels
from pam_envs.training.presets import PRESETS, Preset

KNEE, WRIST = (next(i for i in ENV_IDS if i.startswith(f"PAM/{name}-")) for name in ("KneeExo", "WristOrthosis"))
magnitudes = st.floats(1e-3, 9.99e5) | st.floats(-9.99e5, -1e-3)


def significant(text: str) -> int:
    """Significant digits of a plain decimal string (trailing zeros of an integer not counted)."""
    digits = text.lstrip("-").replace(".", "").lstrip("0")
    return len(digits if "." in text else digits.rstrip("0"))


@given(magnitudes)
def test_numbers_have_three_significant_figures(x):
    text = fmt(x)
    assert abs(float(text) - x) <= 5e-3 * abs(x) * (1 + 1e-9)  # rounded to 3 figures
    assert significant(text) <= 3


@given(magnitudes, st.floats(0, 1e6))
def test_an_interval_is_never_finer_than_its_mean(mean, ci):
    m, c = fmt_ci(mean, ci).split(" ± ")
    assert m == fmt(mean)
    decimals = lambda s: len(s.split(".")[1]) if "." in s else 0  # noqa: E731
    assert decimals(c) <= decimals(m)
    assert significant(c) <= 3 or float(c) == 0
    last_digit = 10.0 ** (math.floor(math.log10(abs(float(m)))) - 2)  # of the mean, to 3 figures
    own = 10.0 ** (math.floor(math.log10(ci)) - 2) if ci > 0 else 0.0  # of the interval, to 3 figures
    assert abs(float(c) - ci) <= 0.5 * max(last_digit, own) * (1 + 1e-9)


def test_the_old_page_s_ci_of_a_deterministic_baseline_reads_as_zero_at_the_mean_s_precision():
    assert fmt_ci(0.6247, 3.625e-08) == "0.625 ± 0.000"
    assert fmt_ci(-287.0, 0.0) == "-287 ± 0"
    assert fmt(float("nan")) == "-"


def result(seed, ret, metrics, **extra):
    return {"seed": seed, "mean_return": ret, "episodes": 2, "metrics": metrics, "agent": "x", "_dir": "",
            "_run": {}, "_timing": {}} | extra


def test_a_metric_that_does_not_apply_is_a_dash_and_trained_rows_show_steps_and_wall_time():
    groups = {
        "baseline:a": [result(0, 1.0, {"e": math.nan, "f": 2.0}), result(1, 2.0, {"e": math.nan, "f": 4.0})],
        "ppo": [result(s, 0.5, {"e": 3.0}, algo="ppo", budget=100, train_env_steps=128,
                       _timing={"wall_time_s": 30.0 + s, "resumed": s == 1}) for s in (0, 1)],
    }
    header, rows = env_table(KNEE, groups)
    table = {row[0]: dict(zip(header, row)) for row in rows}
    assert table["baseline:a"]["e"] == "-" and table["baseline:a"]["f"] == "3.00"
    assert table["ppo"]["f"] == "-"  # not measured for that agent
    assert table["ppo"]["n_timesteps"] == "128" and table["baseline:a"]["n_timesteps"] == "-"
    assert table["ppo"]["wall time"] == "≥ 30 s"  # a resumed job: its earlier part is not counted
    assert table["ppo"]["eval_episodes"] == "2" and table["ppo"]["seeds"] == "2"


@given(st.lists(st.tuples(st.integers(0, 50), st.integers(60, 200), st.floats(-5, 5)), min_size=2, max_size=5))
def test_a_learning_curve_band_holds_every_seed_over_their_common_range(specs):
    curves = [(np.arange(a, b, 7.0), slope * np.sin(np.arange(a, b, 7.0) / 9.0)) for a, b, slope in specs]
    x, mean, low, high = seed_band(curves)
    assert x[0] == max(c[0][0] for c in curves) and x[-1] == min(c[0][-1] for c in curves)
    for cx, cy in curves:
        y = np.interp(x, cx, cy)
        assert np.all((low <= y + 1e-12) & (y <= high + 1e-12))
    assert np.all((low <= mean + 1e-12) & (mean <= high + 1e-12))
    same = seed_band([curves[0], curves[0]])
    np.testing.assert_array_equal(same[2], same[3])
    assert seed_band([(np.array([0.0, 1.0]), np.zeros(2)), (np.array([2.0, 3.0]), np.zeros(2))]) is None


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_trajectory_panels_name_every_observation_entry_and_the_actions(env_id):
    panels = trajectory_panels(env_id, {})
    env = make_env(env_id)
    layout = env.unwrapped.layout
    observed = [p for p in panels if p[0] == "observation"]
    assert [(name, unit) for _, name, unit, _ in observed] == [(f.name, f.unit) for f in layout.fields]
    entries = np.concatenate([np.arange(s.start, s.stop) for *_, s in observed])
    np.testing.assert_array_equal(entries, np.arange(env.observation_space.shape[0]))
    assert panels[-1][0] == "action" and panels[-1][3] == slice(0, env.action_space.shape[0])
    env.close()


def test_the_leaderboard_protocol_runs_the_wrist_in_pressure_mode():
    for preset in PRESETS.values():
        assert preset.kwargs(WRIST)["action_mode"] == "pressure"
        assert preset.kwargs(KNEE) == preset.env_kwargs


def test_pages_link_their_plots_and_rows_carry_spec_and_versions(tmp_path):
    preset = Preset("t", seeds=(0,), eval_episodes=1, train=(("cmaes", 1),), overrides={"cmaes": {"population": 3}},
                    env_kwargs={"max_episode_steps": 30}, per_env_kwargs=PRESETS["quick"].per_env_kwargs)
    out, md = tmp_path / "bench", tmp_path / "docs" / "board.md"
    text = bench(preset, out, [KNEE, WRIST], workers=1, progress=False, md=md)
    page = (out / "leaderboard.html").read_text()
    assert "base64" not in page
    for folder, markdown in ((out / "leaderboard-plots", text), (tmp_path / "docs" / "board-plots", md.read_text())):
        links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", markdown)
        assert len(links) == 6 and all((folder.parent / link).is_file() for link in links)
        assert sorted(p.name for p in folder.iterdir()) == sorted(link.split("/")[1] for link in links)
    assert all(f'src="leaderboard-plots/{link.split("/")[1]}"' in page for link in re.findall(r"\]\(([^)]+)\)", text))
    rows = json.loads((out / "leaderboard.json").read_text())["envs"]
    for env_id, records in rows.items():
        for row in records:
            assert row["env_spec"]["id"] == env_id and row["env_spec"]["max_episode_steps"] == 30
            assert set(row["versions"]) == set(VERSION_KEYS) and "unknown" not in row["versions"].values()
            assert row["eval_episodes"] == 1 and row["seeds"] == [0]
    wrist = {row["agent"]: row for row in rows[WRIST]}
    assert wrist["cmaes"]["env_spec"]["kwargs"] == {"action_mode": "pressure"}
    assert wrist["cmaes"]["wall_time_s"][0] > 0 and wrist["cmaes"]["n_timesteps"] > 0
    # in pressure mode the pressure loop's error is measured (duty mode has none to measure)
    assert wrist["baseline:model_based_pd"]["metrics"]["pressure_error_max_mbar"] > 0
