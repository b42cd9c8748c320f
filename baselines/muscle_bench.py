"""Baseline of PAM/MuscleBench-v2: the muscle's static law inverted, with force feedback."""

from dataclasses import dataclass

import numpy as np

from pam_envs.baselines.base import BatchPolicy, Tunable, gene
from pam_envs.envs.base import task_of
from pam_envs.envs.muscle_bench import make_force_law
from pam_envs.robots.muscle_bench import BENCH


@dataclass(frozen=True)
class ModelInverseParams(Tunable):
    feedback_gain: float = gene(0.5, 0.0, 2.0, doc="dimensionless: the force error added to the reference")


class ModelInversePolicy(BatchPolicy):
    """Pressure from the bench muscle's static law (`force_law`, a `make_force_law` kind: the
    env's own, without its hysteresis) inverted at the measured length, for the reference force
    corrected by `feedback_gain` times the measured force error; for the regulator / proportional
    valve modes (pressure commands). Stateless."""

    def __init__(self, params: ModelInverseParams, layout, force_law: str = "tondu"):
        super().__init__(params, layout)
        self._law = make_force_law(force_law)

    def act(self, obs):
        get = self.layout.get
        length, force, reference = get(obs, "length"), get(obs, "force"), get(obs, "reference_force")
        target = reference + self.params.feedback_gain * (reference - force)
        pressure = self._law.pressure_for_force(np.maximum(target, 0.0), length, BENCH.supply_pressure)
        return (2.0 * pressure / BENCH.supply_pressure - 1.0)[:, None]


def model_inverse(env=None, **params):
    from pam_envs.envs.muscle_bench import MuscleBenchTask

    task = task_of(env) if env is not None else MuscleBenchTask()
    if task.valve_kind not in ("regulator", "proportional"):
        raise ValueError("model_inverse needs valve='regulator' or 'proportional' (pressure commands)")
    return ModelInversePolicy(ModelInverseParams(**params), task.layout, task.force_law_kind)


BASELINES = {"model_inverse": model_inverse}
