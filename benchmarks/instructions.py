"""Instructions per env step of a world of one (`gym.make`), counted by valgrind's callgrind: a
measure the shared machine's load does not move, to compare the batched core with the
pre-batched code (`throughput.py --old`'s tree) instruction for instruction.

Each env runs `--warmup` steps of seeded random actions, then `--steps` more between callgrind's
ZERO_STATS and DUMP_STATS client requests (a tiny C helper, compiled with `cc`), so imports and
construction are not counted. Valgrind cannot run BipedWalk (an instruction of MuJoCo's collision
code it does not emulate); compare that one by CPU time (`throughput.py`).

    python benchmarks/instructions.py [--tree PATH] [--steps 200] [--ids PAM/KneeExo-v1 ...] [--kwargs JSON]

prints one row per env: id, instructions per step. PATH is put first on sys.path (a checkout of
the pre-batched tree, whose `-v0` ids stand in for ours). `--kwargs` are passed to every
`gym.make`, e.g. '{"force_law": "identified", "hysteresis": 0}' makes MuscleBench-v2's muscle
the pre-batched v0's (like for like).
"""

from __future__ import annotations

import argparse
import pathlib
import subprocess
import sys
import tempfile

HELPER = """#include <valgrind/callgrind.h>
void cg_zero(void) { CALLGRIND_ZERO_STATS; }
void cg_dump(const char *name) { CALLGRIND_DUMP_STATS_AT(name); }
"""

PROBE = """
import ctypes, json, sys, warnings
sys.path.insert(0, sys.argv[1])
warnings.simplefilter("ignore")
import gymnasium as gym, numpy as np, pam_envs
cg = ctypes.CDLL(sys.argv[2])
warmup, steps, kwargs = int(sys.argv[3]), int(sys.argv[4]), json.loads(sys.argv[5])
for env_id in sys.argv[6:]:
    name = env_id.rsplit("-v", 1)[0]  # the newest version the tree registers
    versions = [k for k in gym.registry if k.rsplit("-v", 1)[0] == name]
    env = gym.make(max(versions, key=lambda k: int(k.rsplit("-v", 1)[1])), **kwargs)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (warmup + steps, *env.action_space.shape)).astype(env.action_space.dtype)
    env.reset(seed=0)
    for action in actions[:warmup]:
        env.step(action)
    cg.cg_zero()
    for action in actions[warmup:]:
        if any(env.step(action)[2:4]):
            env.reset()
    cg.cg_dump(env_id.encode())
"""

IDS = ("PAM/MuscleBench-v2", "PAM/CyclicLeg-v2", "PAM/WristOrthosis-v1", "PAM/KneeExo-v1", "PAM/QuadrupedLeg-v1")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tree", default=str(pathlib.Path(__file__).resolve().parents[1]))
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--warmup", type=int, default=20)
    parser.add_argument("--ids", nargs="+", default=list(IDS))
    parser.add_argument("--kwargs", default="{}", help="JSON of keyword arguments for every gym.make")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        work = pathlib.Path(folder)
        (work / "helper.c").write_text(HELPER)
        subprocess.run(["cc", "-O2", "-shared", "-fPIC", "-o", work / "helper.so", work / "helper.c"], check=True)
        command = [
            "valgrind",
            "--tool=callgrind",
            f"--callgrind-out-file={work / 'out'}",
            sys.executable,
            "-c",
            PROBE,
            args.tree,
            str(work / "helper.so"),
            str(args.warmup),
            str(args.steps),
            args.kwargs,
            *args.ids,
        ]
        subprocess.run(command, check=True, capture_output=True)
        for dump in sorted(work.glob("out.*"), key=lambda path: int(path.suffix[1:])):
            text = dump.read_text()
            env_id = text.split("Client Request: ", 1)[1].split("\n", 1)[0]
            total = int(text.split("\nsummary: ", 1)[1].split()[0])
            print(f"{env_id} {total / args.steps:,.0f}", flush=True)


if __name__ == "__main__":
    main()
