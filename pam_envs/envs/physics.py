"""Physics: W worlds of one MuJoCo model stepped by `mujoco.batch`, and the muscle bank that pulls
their tendons, state over (worlds, muscles).

Coupling. Each PAM is a MuJoCo `general` actuator on its tendon (added here, not in the MJCF)
with an affine bias, force = b0 + b1 L + b2 L̇ clamped to [-F_max, 0] (pulling only). Every
pneumatic step the bank advances the chambers of every world and the bias (`actuator_biasprm`,
expanded per world) is refreshed from the exact force law linearized about each world's current
tendon length: b1 = -dF/dl, b0 = -(F - dF/dl L); b2 = -damping (constant, set at reset). So the
force follows the tendon length at every physics step natively (a PAM's stiffness comes from
that) without a Python call per physics step; the force law is quadratic in length and one
pneumatic step moves the muscle far less than its length, so the linearization error is tiny.
The tendon length read after a batch step is the one at the start of its last physics step (one
physics step stale, as with `mj_step`); the linearization absorbs it.

Rates. `physics_dt` (the MJCF timestep) < `pneumatic_dt` (chamber and valve integration, force
refresh) <= `control_dt` (one env step). Valves keep their own per-world clocks in the bank.

Blow-ups. MuJoCo counts a warning for NaN / huge states and resets that world's state itself; a
world whose count rose during a control step, or whose step raised, is flagged in `unstable`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import mujoco
import mujoco.batch
import numpy as np

from pam_envs.pneumatics.bank import MuscleBank

MAX_PAM_FORCE = 1e5  # N, clamp of the actuators' force range (far above any muscle here)
# bad qpos, qvel and qacc: consecutive in mjtWarning, so a slice (a view of the live counters)
_INSTABILITY_WARNINGS = slice(int(mujoco.mjtWarning.mjWARN_BADQPOS), int(mujoco.mjtWarning.mjWARN_BADQACC) + 1)
_NUMBER = 1  # column of a warning's count in `Batch.warning` (lastinfo, number)


def add_pam_actuators(spec: mujoco.MjSpec, tendons: Sequence[str]) -> None:
    """One pulling-only affine actuator per PAM tendon, named after it; its bias is written at
    run time."""
    for name in tendons:
        spec.add_actuator(
            name=name,
            target=name,
            trntype=mujoco.mjtTrn.mjTRN_TENDON,
            dyntype=mujoco.mjtDyn.mjDYN_NONE,
            gaintype=mujoco.mjtGain.mjGAIN_FIXED,
            biastype=mujoco.mjtBias.mjBIAS_AFFINE,
            gainprm=np.zeros(10),
            biasprm=np.zeros(10),
            forcelimited=mujoco.mjtLimited.mjLIMITED_TRUE,
            forcerange=[-MAX_PAM_FORCE, 0.0],
            ctrllimited=mujoco.mjtLimited.mjLIMITED_FALSE,
        )


def whole_ratio(name: str, slow: float, fast: float) -> int:
    """slow / fast as an int, ValueError naming `name` unless it is a whole number >= 1."""
    ratio = slow / fast
    if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
        raise ValueError(f"{name} ({slow:g} s) must be a whole multiple of {fast:g} s")
    return int(round(ratio))


class Physics:
    """W worlds of `model` and their muscle bank.

    Args:
        model: the compiled model, PAM actuators included (`add_pam_actuators`), already
            configured; the batch runs on a copy, per-world fields through `expand`.
        bank: the `MuscleBank` of all worlds (its `worlds` must be `worlds`).
        pam_tendons: the PAM tendons (and actuators), in the bank's muscle order.
        tendon_offset: m, PAM length = tendon length - offset (scalar or per muscle).
        pneumatic_dt: s, the bank's step; a whole multiple of the model's timestep.
        worlds: W >= 1; nthread: threads of the batch (0: all cores).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        bank: MuscleBank,
        pam_tendons: Sequence[str],
        tendon_offset,
        pneumatic_dt: float,
        worlds: int = 1,
        nthread: int = 0,
    ):
        if bank.worlds != worlds or bank.n != len(pam_tendons):
            raise ValueError(
                f"bank has {bank.worlds} worlds of {bank.n} muscles, expected {worlds} of "
                f"{len(pam_tendons)} (one per PAM tendon)"
            )
        self.model, self.bank, self.worlds = model, bank, int(worlds)
        self.batch = mujoco.batch.Batch(model, self.worlds, int(nthread))
        self.physics_dt = float(model.opt.timestep)
        self.pneumatic_dt = float(pneumatic_dt)
        self.physics_per_pneumatic = whole_ratio("pneumatic_dt", self.pneumatic_dt, self.physics_dt)
        self.tendon_ids = np.array([model.tendon(name).id for name in pam_tendons])
        first_tendon = int(self.tendon_ids[0])
        consecutive = np.array_equal(self.tendon_ids, np.arange(first_tendon, first_tendon + len(pam_tendons)))
        # a slice (a view) where the PAM tendons are consecutive, else their indices
        self._tendons = slice(first_tendon, first_tendon + len(pam_tendons)) if consecutive else self.tendon_ids
        actuators = np.array([model.actuator(name).id for name in pam_tendons])
        first = int(actuators[0])
        if not np.array_equal(actuators, np.arange(first, first + len(actuators))):
            raise ValueError("the PAM actuators must be consecutive (add them with add_pam_actuators)")
        self.actuator_ids = actuators
        self._actuators = slice(first, first + len(actuators))  # consecutive: a view
        self.offset = np.broadcast_to(np.asarray(tendon_offset, dtype=float), (len(pam_tendons),))
        self._offset = np.broadcast_to(self.offset, (self.worlds, len(pam_tendons))).copy()  # same-shape operand
        self._scratch = np.empty((self.worlds, len(pam_tendons)))
        bias = self.batch.expand("actuator_biasprm")[:, first : first + len(actuators)]
        self._bias = bias  # (W, n, 10), views into the batch's per-world model
        self._b0, self._b1 = bias[..., 0], bias[..., 1]
        # state fields (writable views of the worlds' state rows) and outputs (read-only)
        self.qpos, self.qvel = self.batch.bind("qpos"), self.batch.bind("qvel")
        self.ctrl, self.qfrc_applied = self.batch.bind("ctrl"), self.batch.bind("qfrc_applied")
        self.time = self.batch.bind("time")
        self.ten_length = self.batch.bind("ten_length")
        self.actuator_force = self.batch.bind("actuator_force")
        # live (W, n) views of the PAM tendons' lengths (where consecutive) and actuator forces
        self._pam_ten_length = self.ten_length[:, self._tendons] if consecutive else None
        self._pam_actuator_force = self.actuator_force[:, self._actuators]
        self.unstable = np.zeros(self.worlds, bool)
        self._warning_numbers = self.batch.warning[:, _INSTABILITY_WARNINGS, _NUMBER]  # (W, 3), live
        self._warnings = np.zeros(self.worlds, np.int64)
        self._scratch_model: mujoco.MjModel | None = None  # world_data's copy of a world's model

    # --- fields ---------------------------------------------------------------------------------
    def bind(self, name: str) -> np.ndarray:
        """A live (W, ...) view of an MjData field (see `mujoco.batch.Batch.bind`)."""
        return self.batch.bind(name)

    def expand(self, name: str) -> np.ndarray:
        """Per-world values (W, ...) of an MjModel field, writable (`Batch.expand`)."""
        return self.batch.expand(name)

    def pam_length(self) -> np.ndarray:
        """PAM lengths (W, n), m, from the tendon lengths."""
        return self.ten_length[:, self._tendons] - self._offset

    def pam_force(self) -> np.ndarray:
        """PAM tensions (W, n), N, pulling positive, as MuJoCo applied them at the last substep."""
        return -self._pam_actuator_force

    # --- episodes -------------------------------------------------------------------------------
    def reset(self, ids: np.ndarray) -> None:
        """The model's default state in worlds `ids`, nothing computed yet: set qpos etc., then
        `start_muscles`."""
        self.batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)

    def forward(self, ids: np.ndarray | None = None) -> None:
        """mj_forward in worlds `ids` (None: all)."""
        self.batch.forward(ids)

    def start_muscles(self, ids: np.ndarray, p_gauge: np.ndarray, rngs: Sequence[np.random.Generator]) -> None:
        """Start the chambers of worlds `ids` at gauge pressures (len(ids), n) Pa, at the current
        pose: computes the tendon lengths, sets the bias, then the actuator forces."""
        self.forward(ids)
        length = self.ten_length[ids][:, self.tendon_ids]
        self.bank.reset(ids, p_gauge, length - self.offset, rngs)
        self._bias[ids, :, 2] = -self.bank.damping
        force, stiffness = self.bank.force[ids], self.bank.stiffness[ids]
        self._b0[ids] = stiffness * length - force
        self._b1[ids] = -stiffness
        self.forward(ids)
        self.unstable[ids] = False
        self._warnings[ids] = self._warning_count()[ids]

    # --- the step -------------------------------------------------------------------------------
    def step(self, pneumatic_steps: int, after_pneumatic_step: Callable[[], None] | None = None) -> None:
        """Advance every world by `pneumatic_steps` pneumatic steps; flag blow-ups in `unstable`."""
        bank, dt, offset = self.bank, self.pneumatic_dt, self._offset
        b0, b1, scratch, lengths = self._b0, self._b1, self._scratch, self._pam_ten_length
        step, nstep = self.batch.step, self.physics_per_pneumatic
        subtract, multiply = np.subtract, np.multiply
        for k in range(pneumatic_steps):
            length = self.ten_length[:, self._tendons] if lengths is None else lengths
            bank.step(dt, subtract(length, offset), k == 0)  # pressures validated once per control step
            stiffness = bank.stiffness
            subtract(multiply(stiffness, length, out=scratch), bank.force, out=b0)
            np.negative(stiffness, out=b1)
            try:
                step(nstep=nstep)
            except mujoco.batch.SimulationError as error:  # those worlds kept their state
                self.unstable[error.ids] = True
            if after_pneumatic_step is not None:
                after_pneumatic_step()
        self.unstable |= self._warning_count() > self._warnings

    def _warning_count(self) -> np.ndarray:
        return np.add.reduce(self._warning_numbers, axis=1)

    # --- one world, for rendering and inspection --------------------------------------------------
    def world_model(self, world: int = 0, model: mujoco.MjModel | None = None) -> mujoco.MjModel:
        """World `world`'s model with its per-world fields (PAM bias, randomized parameters), as
        a copy, or written into `model` (one of this batch's models)."""
        return self.batch.get_model(world, model)

    def world_data(self, world: int = 0, data: mujoco.MjData | None = None) -> mujoco.MjData:
        """World `world`'s state as an MjData with its derived quantities computed on the world's
        own model (a snapshot: writes to it do not reach the batch)."""
        data = self.batch.get_data(world, data)
        self._scratch_model = self.world_model(world, self._scratch_model)
        mujoco.mj_forward(self._scratch_model, data)
        return data
