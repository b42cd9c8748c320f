"""The installed package: Gymnasium's own registration and the mapped import names."""

import subprocess
import sys
from pathlib import Path

import pam_envs

ROOT = Path(__file__).resolve().parents[1]


def run_fresh(code: str) -> str:
    """Run `code` in a new interpreter outside the source tree (so only the install is seen)."""
    result = subprocess.run([sys.executable, "-c", code], cwd="/", capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return result.stdout


def test_module_prefixed_id_works_without_importing_pam_envs():
    out = run_fresh(
        "import gymnasium\n"
        "env = gymnasium.make('pam_envs:PAM/MuscleBench-v2'); env.reset(seed=0)\n"
        "print(sorted(k for k in gymnasium.registry if k.startswith('PAM/')))\n")
    assert out.strip() == str(sorted(pam_envs.ENV_IDS))


def test_importing_pam_envs_registers_every_id_and_its_vector_entry_point():
    out = run_fresh(
        "import gymnasium, pam_envs\n"
        "print(all(gymnasium.spec(i).vector_entry_point for i in pam_envs.ENV_IDS))\n"
        "print('PAM/MuscleBench-v2' in gymnasium.registry)\n")
    assert out.split() == ["True", "True"]


def test_interpreter_start_imports_nothing_of_ours():
    result = subprocess.run([sys.executable, "-X", "importtime", "-c", "pass"], cwd="/", capture_output=True,
                            text=True, timeout=60)
    imported = [line.rsplit("|", 1)[-1].strip() for line in result.stderr.splitlines() if "|" in line]
    assert imported  # -X importtime printed its table
    assert not [m for m in imported if m.split(".")[0] in ("pam_envs", "gymnasium", "_pam_envs_plugins")]
    site = subprocess.run([sys.executable, "-c", "import site, sys; print(*site.getsitepackages())"],
                          capture_output=True, text=True, check=True).stdout.split()
    # an editable install's own finder (setuptools' __editable__ .pth) is the only .pth allowed
    ours = [p for folder in site for p in Path(folder).glob("*pam_envs*.pth") if not p.name.startswith("__editable__")]
    assert not ours


def test_folders_are_installed_under_pam_envs_not_as_bare_names():
    out = run_fresh(
        "import importlib.util, pam_envs.baselines, pam_envs.training, pam_envs.assets\n"
        "print(importlib.util.find_spec('baselines') is None, importlib.util.find_spec('training') is None)\n"
        "print(pam_envs.baselines.__file__); print(pam_envs.assets.path('muscle_bench.xml'))\n")
    bare_absent, baselines_file, asset = out.splitlines()
    assert bare_absent == "True True"
    assert Path(baselines_file).parent.name == "baselines"  # editable: the repo folder; wheel: site-packages
    assert Path(asset).is_file()
