"""Throughput of every env on the batched core, as ratios to native MuJoCo measured in the same run.

Per env id:
  - batch: N worlds (`--worlds`, default 64) on all cores, aggregate env steps/s of the vector env
    with seeded random actions, beside `mujoco.batch` stepping the same model, worlds, threads and
    substeps with the PAM bias held fixed (physics alone). Target: ratio >= 0.6. Also the split of
    the env's run: ms inside `Batch.step` (its physics, one call per pneumatic step) and outside
    (the bank, valves, task, sensors, bookkeeping), and "bound", native / inside: the ratio the
    env would reach with no work outside `Batch.step`.
  - one world: `gym.make` steps/s beside `mj_step` of the same model over the same substeps;
    with `--old TREE` (a checkout of the pre-batched code) the same pair for it, in a subprocess,
    interleaved with ours. Target: ours >= the old env's steps/s, compared as ratios to native.
  - `--ppo`: SB3 PPO end to end (collection + updates) with the shipped config, env steps/s.
    Targets: KneeExo >= 5,000, BipedWalk >= 2,500.
  - `--memory`: resident memory of 4,096 BipedWalk worlds (a subprocess). Target: < 2 GiB.
Each timing is the best of `--repeats` runs (the machine is shared); one-world runs count the
process's CPU time (one thread), the batch's wall time (its threads).

    python benchmarks/throughput.py [--steps 300] [--worlds 64] [--old /path/to/old] [--ppo] [--memory]
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
import warnings

import gymnasium as gym
import mujoco
import mujoco.batch

import pam_envs


def best(run, repeats: int) -> float:
    return min(run() for _ in range(repeats))


class TimedBatch:
    """A `mujoco.batch.Batch` whose `step` calls add their wall time to `seconds`."""

    def __init__(self, batch):
        self.batch, self.seconds = batch, 0.0

    def __getattr__(self, name):
        return getattr(self.batch, name)

    def step(self, *args, **kwargs):
        start = time.perf_counter()
        try:
            return self.batch.step(*args, **kwargs)
        finally:
            self.seconds += time.perf_counter() - start


def vector_rate(env_id: str, worlds: int, steps: int, repeats: int) -> tuple[float, float, float, float]:
    """(env steps/s of the vector env, of native `mujoco.batch` physics, s of the env's best run
    inside `Batch.step`, s outside) for `worlds` worlds."""
    venv = gym.make_vec(env_id, num_envs=worlds, vectorization_mode="vector_entry_point", nthread=0)
    venv.action_space.seed(0)
    actions = [venv.action_space.sample() for _ in range(steps)]
    batch, physics = venv.unwrapped.batch, venv.unwrapped.physics
    timed = TimedBatch(physics.batch)

    def run_env():
        venv.reset(seed=0)
        physics.batch, timed.seconds = timed, 0.0
        start = time.perf_counter()
        for action in actions:
            venv.step(action)
        elapsed = time.perf_counter() - start
        physics.batch = timed.batch
        return elapsed, timed.seconds

    substeps = batch.pneumatic_per_control * physics.physics_per_pneumatic

    def run_native():
        venv.reset(seed=0)
        start = time.perf_counter()
        for _ in range(steps):
            physics.batch.step(nstep=substeps)
        return time.perf_counter() - start

    run_env()  # warm up
    elapsed, inside = min(run_env() for _ in range(repeats))
    native = best(run_native, repeats)
    venv.close()
    return worlds * steps / elapsed, worlds * steps / native, inside, elapsed - inside


def single_rate(env_id: str, steps: int, repeats: int) -> tuple[float, float]:
    """(env steps/s of `gym.make`, of native `mj_step` over the same substeps) for one world."""
    env = gym.make(env_id)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(steps)]
    base = env.unwrapped

    def run_env():
        env.reset(seed=0)
        start = time.process_time()
        for action in actions:
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        return time.process_time() - start

    substeps = base.batch.pneumatic_per_control * base.physics.physics_per_pneumatic

    def run_native():
        env.reset(seed=0)
        data = base.data
        start = time.process_time()
        for _ in range(steps):
            mujoco.mj_step(base.model, data, nstep=substeps)
        return time.process_time() - start

    run_env()
    rates = steps / best(run_env, repeats), steps / best(run_native, repeats)
    env.close()
    return rates


OLD_PROBE = """
import json, sys, time, warnings
sys.path.insert(0, sys.argv[1])
warnings.simplefilter("ignore")
import gymnasium as gym, mujoco, pam_envs
env_id, steps, repeats = sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
env = gym.make(env_id); env.action_space.seed(0)
actions = [env.action_space.sample() for _ in range(steps)]
base = env.unwrapped
def run_env():
    env.reset(seed=0); start = time.process_time()
    for a in actions:
        _, _, te, tr, _ = env.step(a)
        if te or tr: env.reset()
    return time.process_time() - start
def run_native():
    env.reset(seed=0); start = time.process_time()
    for _ in range(steps):
        mujoco.mj_step(base.model, base.data, nstep=base._pneumatic_per_control * base._physics_per_pneumatic)
    return time.process_time() - start
run_env()
print(json.dumps([steps / min(run_env() for _ in range(repeats)), steps / min(run_native() for _ in range(repeats))]))
"""


def old_rate(tree: str, env_id: str, steps: int, repeats: int) -> tuple[float, float]:
    old_id = env_id.rsplit("-v", 1)[0] + "-v0"  # the pre-batched tree registers the -v0 ids
    out = subprocess.run(
        [sys.executable, "-c", OLD_PROBE, tree, old_id, str(steps), str(repeats)],
        capture_output=True,
        text=True,
        check=True,
    )
    return tuple(json.loads(out.stdout.strip().splitlines()[-1]))


def ppo_rate(env_id: str, steps: int) -> float:
    """Env steps/s of `pam-envs train --algo ppo`'s learner (collection + updates), shipped config:
    the env and the model built, then the training, timed together; the one-time imports of a
    process are not (torch loads its compiler stack, seconds, when the first optimizer is made)."""
    import tempfile

    import torch

    from pam_envs.training.rl import run_rl
    from pam_envs.training.runs import RunDir
    from pam_envs.training.train import load_config

    torch.optim.Adam([torch.zeros(1, requires_grad=True)])  # the imports, outside the timing

    config = load_config("ppo", env_id)
    rollout = int(config["n_steps"]) * int(config["n_envs"])
    budget = rollout * max(2, steps // rollout)
    with tempfile.TemporaryDirectory() as folder:
        run = RunDir.create(
            f"{folder}/run",
            {"env_id": env_id, "algo": "ppo", "seed": 0, "budget": budget, "env_kwargs": {}},
            config,
            None,
        )
        start = time.perf_counter()
        run_rl(run, env_id, "ppo", 0, budget, config | {"checkpoint_every": budget}, progress=False)
        return budget / (time.perf_counter() - start)


MEMORY_PROBE = """
import resource, sys, gymnasium as gym, numpy as np, pam_envs
venv = gym.make_vec(sys.argv[1], num_envs=int(sys.argv[2]), vectorization_mode="vector_entry_point", nthread=0)
venv.reset(seed=0)
for _ in range(10):
    venv.step(np.zeros(venv.action_space.shape, np.float32))
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def resident_mib(env_id: str, worlds: int) -> float:
    out = subprocess.run(
        [sys.executable, "-c", MEMORY_PROBE, env_id, str(worlds)], capture_output=True, text=True, check=True
    )
    return int(out.stdout.strip().splitlines()[-1]) / 1024


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--worlds", type=int, default=64)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--ids", nargs="+", default=list(pam_envs.ENV_IDS))
    parser.add_argument("--old", help="a checkout of the pre-batched tree, to time its gym.make env alike")
    parser.add_argument("--ppo", action="store_true", help="time SB3 PPO end to end on KneeExo and BipedWalk")
    parser.add_argument("--memory", action="store_true", help="resident memory of 4,096 BipedWalk worlds")
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    head = (
        f"| env | {args.worlds} worlds steps/s | native batch steps/s | ratio | in Batch.step ms | outside ms | "
        f"bound | 1 world steps/s | native 1 steps/s | ratio |"
    )
    if args.old:
        head += " old 1 world steps/s | old native | old ratio |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for env_id in args.ids:
        env_rate, native_rate, inside, outside = vector_rate(env_id, args.worlds, args.steps, args.repeats)
        bound = args.worlds * args.steps / inside / native_rate  # the ratio with nothing outside Batch.step
        one, one_native = single_rate(env_id, args.steps, args.repeats)
        row = (
            f"| {env_id} | {env_rate:,.0f} | {native_rate:,.0f} | {env_rate / native_rate:.2f} | "
            f"{inside * 1e3:,.0f} | {outside * 1e3:,.0f} | {bound:.2f} | "
            f"{one:,.0f} | {one_native:,.0f} | {one / one_native:.2f} |"
        )
        if args.old:
            old, old_native = old_rate(args.old, env_id, args.steps, args.repeats)
            row += f" {old:,.0f} | {old_native:,.0f} | {old / old_native:.2f} |"
        print(row, flush=True)
    if args.ppo:
        for env_id in ("PAM/KneeExo-v1", "PAM/BipedWalk-v1"):
            rate = max(ppo_rate(env_id, 50_000) for _ in range(args.repeats))  # the best run: the machine is shared
            print(f"PPO end to end on {env_id}: {rate:,.0f} env steps/s", flush=True)
    if args.memory:
        print(
            f"4,096 BipedWalk worlds: {resident_mib('PAM/BipedWalk-v1', 4096):,.0f} MiB resident "
            f"(this process: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:,.0f} MiB)"
        )


if __name__ == "__main__":
    main()
