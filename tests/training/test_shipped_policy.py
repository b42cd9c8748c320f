"""The trained policy shipped in `policies/` (the README points to it): data only, and its
evaluation command reproduces its eval.json exactly."""

import json
from pathlib import Path

import pytest

from pam_envs.training.evaluate import evaluate
from pam_envs.training.export import verify_export

POLICY = Path(__file__).resolve().parents[2] / "policies" / "cyclic-leg-v2-ppo"


@pytest.mark.skipif(not POLICY.exists(), reason="policies/ is in the source tree only")
def test_the_shipped_policy_reproduces_its_evaluation():
    verify_export(POLICY)  # every file's sha256 as export.json records it
    recorded = json.loads((POLICY / "eval.json").read_text())
    result = evaluate(recorded["env_id"], str(POLICY), recorded["episodes"], recorded["seed"], workers=1)
    assert result["returns"] == recorded["returns"]
    assert result["metrics"] == recorded["metrics"]
    paper = evaluate(recorded["env_id"], "baseline:rectangle_wave", recorded["episodes"], recorded["seed"], workers=1)
    assert result["metrics"]["f"] > paper["metrics"]["f"]  # above the paper's controller on the same seeds (README)
