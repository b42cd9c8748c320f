"""`bench --backend ray`: the same jobs as Ray tasks give the local backend's results bit for bit,
and a bench interrupted on Ray resumes the same way. Ray is started in the test with two CPUs."""

import shutil

import pytest

from pam_envs import ENV_IDS
from pam_envs.training.bench import bench, jobs
from pam_envs.training.leaderboard import slug
from pam_envs.training.presets import Preset

ray = pytest.importorskip("ray", reason="needs Ray (the ray extra): pip install 'pam-envs[ray]'")

KNEE = next(env_id for env_id in ENV_IDS if env_id.startswith("PAM/KneeExo-"))
PRESET = Preset(
    "ray",
    seeds=(0, 1),
    eval_episodes=2,
    train=(("cmaes", 1), ("ppo", 64)),
    overrides={"cmaes": {"population": 3}, "ppo": {"n_envs": 2, "n_steps": 16, "batch_size": 16, "n_epochs": 1}},
    env_kwargs={"max_episode_steps": 30},
)


def results(out):
    """Every result file of a bench folder: relative path -> bytes."""
    names = ("eval.json", "policy.json", "policy.pt", "curve.csv", "vecnormalize.json")
    return {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*")) if p.name in names}


@pytest.fixture
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


@pytest.mark.slow
def test_ray_tasks_give_the_local_results_bit_for_bit_and_resume(tmp_path, local_ray):
    out = tmp_path / "bench"
    bench(PRESET, out, [KNEE], workers=1, progress=False)
    local = results(out)
    out.rename(tmp_path / "local")  # the same --out path, so run folders' paths in eval.json agree
    bench(PRESET, out, [KNEE], progress=False, backend="ray")
    assert results(out) == local
    assert sum(name.endswith("eval.json") for name in local) == 2 * (len(jobs(PRESET, tmp_path / "none", [KNEE])) // 2)
    # resumable the same way: removed results are the only jobs left, and come back identical
    shutil.rmtree(out / slug(KNEE) / "random" / "seed1")
    shutil.rmtree(out / slug(KNEE) / "ppo" / "seed0")
    left = [args[:3] for _, args in jobs(PRESET, out, [KNEE])]
    assert left == [(KNEE, "ppo", 0), (KNEE, "random", 1)]
    bench(PRESET, out, [KNEE], progress=False, backend="ray")
    assert results(out) == local
