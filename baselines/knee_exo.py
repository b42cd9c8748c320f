"""The knee exoskeleton's controllers (Chandrapal2011 §7.5): a PD-type fuzzy controller compiled
into a 41 x 41 lookup table (`fuzzy`) and its self-organizing version (`sofc`).

Both read the contraction error e = ε_ref - ε and its rate from the env's observation (fields
`reference` and `contraction`), scale them into the universe [-1, 1], look up the PWM duty cycle
in the table (inputs quantized to 0.05, Chandrapal2011 §7.5.2) and return it as the action
(negative deflates). Both keep their state per world (`BatchPolicy`): the previous error and,
for the SOFC, its own table.
"""

from dataclasses import asdict, dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from pam_envs.baselines.base import BatchPolicy, Tunable, gene
from pam_envs.envs.base import task_of
from pam_envs.envs.knee_exo import KneeExoEnv, observation_layout
from pam_envs.envs.layout import ObservationLayout
from pam_envs.robots.knee_exo import EXO

LABELS = ("NB", "NM", "NS", "ZO", "PS", "PM", "PB")

# Input membership functions over [-1, 1] as trapezoids (a, b, c, d) (a triangle when b = c),
# triangles in the middle and trapezoids at the ends, narrower toward the centre (Chandrapal2011
# Fig. 7.17). The figure's breakpoints are not printed; these reproduce the degrees the text reads
# off it for e = -0.5 (NM 0.82, NS 0.22) and ce = 0.6 (PM 0.22, PB 0.66) (Chandrapal2011 Fig. 7.18).
_POSITIVE_INPUT = {
    "ZO": (-0.2, 0.0, 0.0, 0.2),
    "PS": (0.0, 0.2, 0.2, 0.585),
    "PM": (0.2, 0.47, 0.47, 0.637),
    "PB": (0.5, 0.652, 1.0, 1.0),
}
# Output: the same shapes, but a trapezoid at the centre for the valves' dead band (Chandrapal2011
# §7.5.2); assumed: a plateau of ±0.05 duty.
_POSITIVE_OUTPUT = {**_POSITIVE_INPUT, "ZO": (-0.2, -0.05, 0.05, 0.2)}

# Rule base, Chandrapal2011 Table 7.2: RULES[i][j] is the output for change in error LABELS[i],
# error LABELS[j].
RULES = (
    ("NB", "NB", "NB", "NB", "NM", "NS", "ZO"),
    ("NB", "NB", "NM", "NM", "NS", "ZO", "PS"),
    ("NB", "NM", "NM", "NS", "ZO", "PS", "PM"),
    ("NB", "NM", "NS", "ZO", "PS", "PM", "PB"),
    ("NM", "NS", "ZO", "PS", "PM", "PM", "PB"),
    ("NS", "ZO", "PS", "PM", "PM", "PB", "PB"),
    ("ZO", "PS", "PM", "PB", "PB", "PB", "PB"),
)

GRID = np.round(np.linspace(-1.0, 1.0, 41), 10)  # the quantized universe, steps of 0.05 (Chandrapal2011 §7.5.2)
_UNIVERSE = np.linspace(-1.0, 1.0, 2001)  # output universe sampled for the centroid (Chandrapal2011 eq. 7.8)


def _mirror(positive: dict) -> np.ndarray:
    """(7, 4) trapezoids NB..PB from the ZO..PB halves (odd symmetry about 0)."""
    shapes = {name: np.array(abcd) for name, abcd in positive.items()}
    for p, n in (("PS", "NS"), ("PM", "NM"), ("PB", "NB")):
        shapes[n] = -shapes[p][::-1]
    return np.array([shapes[name] for name in LABELS])


INPUT_SETS = _mirror(_POSITIVE_INPUT)
OUTPUT_SETS = _mirror(_POSITIVE_OUTPUT)


def membership(x, sets: np.ndarray = INPUT_SETS) -> np.ndarray:
    """Degrees (..., 7) of x (...) in the trapezoids `sets`; the end sets stay 1 beyond ±1."""
    x = np.clip(np.asarray(x, dtype=float), -1.0, 1.0)[..., None]
    a, b, c, d = sets.T
    with np.errstate(divide="ignore", invalid="ignore"):
        rise = np.where(b > a, (x - a) / (b - a), 1.0)
        fall = np.where(d > c, (d - x) / (d - c), 1.0)
    return np.clip(np.minimum(rise, fall), 0.0, 1.0)


def infer(e, ce) -> np.ndarray:
    """Crisp duty cycle of the Mamdani engine at scaled inputs e, ce (Chandrapal2011 §7.5.2): min
    for AND and implication, max aggregation, centroid of area (eq. 7.8)."""
    mu_e, mu_ce = membership(e), membership(ce)  # (..., 7)
    strength = np.minimum(mu_ce[..., :, None], mu_e[..., None, :])  # (..., ce, e)
    rule_out = np.array([[LABELS.index(label) for label in row] for row in RULES])
    activation = np.zeros(strength.shape[:-2] + (7,))
    for k in range(7):
        activation[..., k] = np.max(np.where(rule_out == k, strength, 0.0), axis=(-2, -1))
    out_mu = membership(_UNIVERSE, OUTPUT_SETS)  # (points, 7)
    aggregate = np.max(np.minimum(out_mu, activation[..., None, :]), axis=-1)  # (..., points)
    area = aggregate.sum(axis=-1)
    return np.where(area > 0, (aggregate * _UNIVERSE).sum(axis=-1) / np.maximum(area, 1e-12), 0.0)


@lru_cache(maxsize=1)
def fuzzy_table() -> np.ndarray:
    """The 41 x 41 lookup table, table[i, j] = duty at e = GRID[i], ce = GRID[j] (Chandrapal2011
    §7.5.2); computed once (read-only)."""
    e, ce = np.meshgrid(GRID, GRID, indexing="ij")
    table = infer(e, ce)
    table.flags.writeable = False
    return table


def grid_index(x) -> np.ndarray:
    """Index of the 0.05 quantization level nearest to x (clipped to [-1, 1])."""
    return np.rint((np.clip(x, -1.0, 1.0) + 1.0) / 0.05).astype(int)


# --- the policies ------------------------------------------------------------------------------
SOFC_TABLE = Path(__file__).resolve().parent / "data" / "knee_exo_sofc.npz"
POSITION_LAYOUT = observation_layout("track")  # the observation of the tasks `track` and `step`


@dataclass
class FuzzyParams(Tunable):
    """Input and output gains of the fuzzy controller (Chandrapal2011 §7.5.2: "the input gains for
    each variable can be adjusted"); assumed values, tuned on the simulated 2 Hz track."""

    error_gain: float = gene(3.0, 2.0, 100.0, doc="1 per unit contraction: a 33 % contraction error -> e = 1")
    rate_gain: float = gene(0.5, 0.0, 5.0, doc="s: a contraction-error rate of 2 /s -> ce = 1")
    output_gain: float = gene(1.0, 0.2, 1.5, doc="duty per unit of the table's output")


class FuzzyController(BatchPolicy):
    """PD-type fuzzy controller as a 41 x 41 lookup table (Chandrapal2011 §7.5.2), over worlds:
    each world keeps its previous error for the change in error (0 at an episode's first step).

    Args: params; table (41, 41) (default `fuzzy_table()`); layout, the env's observation layout
    (default the `track` / `step` one); sample_time (s, default one 10 ms PWM period, §7.7)."""

    params: FuzzyParams

    def __init__(
        self,
        params: FuzzyParams | None = None,
        table: np.ndarray | None = None,
        layout: ObservationLayout = POSITION_LAYOUT,
        sample_time: float = 1.0 / EXO.control_hz,
    ):
        super().__init__(params or FuzzyParams(), layout)
        self.initial_table = np.array(fuzzy_table() if table is None else table, dtype=float)
        if self.initial_table.shape != (41, 41):
            raise ValueError(f"table must have shape (41, 41), got {self.initial_table.shape}")
        self.initial_table.flags.writeable = False
        self.sample_time = float(sample_time)

    def allocate(self, worlds):
        self._previous_error = np.zeros(worlds)
        self._fresh = np.ones(worlds, bool)  # no previous error yet

    def restart(self, ids):
        self._fresh[ids] = True

    def _inputs(self, obs):
        """Contraction errors and their rates (1/s) of every world, (N,) each."""
        error = self.layout.get(obs, "reference") - self.layout.get(obs, "contraction")
        rate = np.where(self._fresh, 0.0, (error - self._previous_error) / self.sample_time)
        self._previous_error, self._fresh = error, np.zeros_like(self._fresh)
        return error, rate

    def _cells(self, error, rate):
        """The table cells (i, j) the scaled inputs fall in, (N,) each."""
        p = self.params
        return grid_index(p.error_gain * error), grid_index(p.rate_gain * rate)

    def _duty(self, values):
        return np.clip(self.params.output_gain * values, -1.0, 1.0)[:, None]

    def act(self, obs):
        i, j = self._cells(*self._inputs(obs))
        return self._duty(self.initial_table[i, j])


@dataclass
class SOFCParams(FuzzyParams):
    """The self-organizing modifier (Chandrapal2011 §7.5.3-7.5.4, after Jantzen): assumed values,
    tuned in simulation within the paper's rules."""

    learning_gain: float = gene(10.0, 0.0, 50.0, doc="G_p of Chandrapal2011 eq. 7.10, 1/s: ΔP = G_p (e + τ ė) T_s")
    time_constant: float = gene(
        0.04,
        0.0,
        0.2,
        doc="τ of Chandrapal2011 eq. 7.10 (s), within eq. 7.11: dead time "
        "(~30 ms: PWM latch, spool, fill) <= τ <= dead time + plant lag "
        "(~0.1 s)",
    )
    delay: int = 3  # samples d of Chandrapal2011 eq. 7.9: the plant's dead time from duty to contraction (~30 ms)
    max_correction: float = 0.1  # each ΔP at most this fraction of the table's maximum (Chandrapal2011 §7.5.4)
    learn: bool = True  # modify the table while acting (False: a frozen, trained table)


class SOFController(FuzzyController):
    """Self-organizing fuzzy controller (Chandrapal2011 §7.5.3-7.5.4): the fuzzy table corrected
    online by u_{i-d} += ΔP_i (eq. 7.9), ΔP_i = G_p (e_i + τ ė_i) T_s (eq. 7.10) on the scaled
    error e, |ΔP| <= max_correction * max|table|, table entries kept within [-1, 1].

    Each world learns its own table (`tables`, (N, 41, 41)), restored to the starting table at
    each of its episode starts: a world's episode then depends only on its own observations, as
    in a single env, whatever the other worlds do and whatever the order of the episodes."""

    params: SOFCParams

    def __init__(
        self,
        params: SOFCParams | None = None,
        table: np.ndarray | None = None,
        layout: ObservationLayout = POSITION_LAYOUT,
        sample_time: float = 1.0 / EXO.control_hz,
    ):
        super().__init__(params or SOFCParams(), table, layout, sample_time)
        if self.params.delay < 0:
            raise ValueError(f"delay (samples) must be >= 0, got {self.params.delay}")

    def allocate(self, worlds):
        super().allocate(worlds)
        self.tables = np.repeat(self.initial_table[None], worlds, axis=0)
        self._used = np.zeros((worlds, self.params.delay + 1, 2), np.int64)  # cells of the last d + 1 steps
        self._steps = np.zeros(worlds, np.int64)  # steps since the episode start
        self._worlds = np.arange(worlds)

    def restart(self, ids):
        super().restart(ids)
        self.tables[ids] = self.initial_table
        self._steps[ids] = 0

    def act(self, obs):
        error, rate = self._inputs(obs)
        i, j = self._cells(error, rate)
        duty = self._duty(self.tables[self._worlds, i, j])
        slots = self.params.delay + 1
        self._used[self._worlds, self._steps % slots] = np.stack([i, j], axis=1)
        if self.params.learn:
            self._learn(error, rate)
        self._steps += 1
        return duty

    def _learn(self, error, rate):
        """Correct, in every world with d steps behind it, the cell used d steps ago."""
        p = self.params
        ready = np.flatnonzero(self._steps >= p.delay)
        if ready.size == 0:
            return
        scaled = p.error_gain * (error[ready] + p.time_constant * rate[ready])
        limit = p.max_correction * np.maximum(np.abs(self.tables[ready]).max(axis=(1, 2)), 1e-3)
        correction = np.clip(p.learning_gain * scaled * self.sample_time, -limit, limit)
        i, j = self._used[ready, (self._steps[ready] - p.delay) % (p.delay + 1)].T
        self.tables[ready, i, j] = np.clip(self.tables[ready, i, j] + correction, -1.0, 1.0)


def load_sofc_table(path: Path = SOFC_TABLE) -> np.ndarray:
    """The table trained by `train_sofc` (saved in `baselines/data/knee_exo_sofc.npz`)."""
    with np.load(path) as data:
        return data["table"]


def train_sofc(seconds: float = 80.0, seed: int = 0, path: Path | None = SOFC_TABLE, **params) -> np.ndarray:
    """Train the SOFC offline on the simulated 2 Hz track for `seconds` (80 s as Chandrapal2011
    §7.5.4.1), from the fuzzy table; save the table (with its parameters) to `path` unless None."""
    policy = SOFController(SOFCParams(**params))
    env = KneeExoEnv(task="track")  # one continuous run, no time limit
    obs, _ = env.reset(seed=seed)
    for _ in range(int(round(seconds * EXO.control_hz))):
        obs, *_ = env.step(policy.predict(obs)[0])
    env.close()
    table = policy.tables[0].copy()
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        np.savez(path, table=table, seconds=seconds, seed=seed, **asdict(policy.params))
    return table


def _position_task(env):
    """The env's observation layout and control step; ValueError for `assist`."""
    if env is None:
        return {}
    task = task_of(env)
    if task.task_kind == "assist":
        raise ValueError(
            "task='assist' needs a force controller: the paper's fuzzy controllers are "
            "position (contraction) controllers (Chandrapal2011 §7.5.4.1, §7.7); use task 'track' "
            "or 'step'"
        )
    return {"layout": task.layout, "sample_time": task.control_dt}


def fuzzy(env=None, **params):
    """The untrained fuzzy controller (Chandrapal2011 §7.5.2)."""
    return FuzzyController(FuzzyParams(**params), **_position_task(env))


def _sofc(env, trained: bool, learn: bool, name: str, params: dict) -> SOFController:
    """The SOFC with its protocol fixed by the baseline's name; `params["learn"]` (what the
    optimizers pass back) must agree with it."""
    if params.pop("learn", learn) != learn:
        other = "sofc_online" if not learn else "sofc"
        raise ValueError(f"learn: baseline {name!r} has learn={learn}; use baseline {other!r} for the other protocol")
    table = load_sofc_table() if trained else None
    return SOFController(SOFCParams(learn=learn, **params), table, **_position_task(env))


def sofc(env=None, trained: bool = True, **params):
    """The SOFC with its table frozen: Table 7.3's protocol (Chandrapal2011 §7.7: the table
    trained offline for 80 s, `trained`, runs as a fixed array; online training is the paper's
    next step). `trained=False` starts from the fuzzy table."""
    return _sofc(env, trained, False, "sofc", params)


def sofc_online(env=None, trained: bool = True, **params):
    """The SOFC learning online (eq. 7.9-7.10 on every step) from the trained table (`trained`)
    or the fuzzy one: each world adapts its table within its episode and starts the next one
    from the starting table again (Chandrapal2011 §7.7's next step)."""
    return _sofc(env, trained, True, "sofc_online", params)


BASELINES = {"fuzzy": fuzzy, "sofc": sofc, "sofc_online": sofc_online}
