"""benchmarks/biped_walk_search.py scores a candidate on the model its commit would give."""

import json
import subprocess
import sys
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"

# Run in its own process: the search writes its candidate into the global `biped.PARAMS`.
CHECK = r"""
import json, re, sys, tempfile
import numpy as np
sys.path.insert(0, sys.argv[1])
import biped_walk_search as search
import pam_envs.envs.biped_walk as bw
from pam_envs.assets import path

x = search.current()
x[0] += 2.0  # a candidate with the hip's reference angle 2° from the MJCF's
search.set_params(x)
turned = search.make_env().model
xml = re.sub(r'(<body name="thigh_\w+"[^>]*euler="0 )[-\d.]+( 0")', rf"\g<1>{float(x[0])!r}\g<2>",
             path("biped_walk.xml").read_text())
with tempfile.TemporaryDirectory() as folder:
    class Compiled(bw.BipedWalkEnv):
        model_xml = f"{folder}/biped_walk.xml"

    with open(Compiled.model_xml, "w") as file:
        file.write(xml)
    compiled = Compiled().model
names = ("body_quat", "body_invweight0", "dof_invweight0", "tendon_invweight0", "tendon_length0")
print(json.dumps({n: float(np.abs(getattr(turned, n) - getattr(compiled, n)).max()) for n in names}))
"""


def test_search_env_equals_the_mjcf_compiled_at_the_candidates_hip_angle():
    """The search turns the thighs of the compiled model to a candidate's θ_H0; the constants
    MuJoCo derives from the reference pose (the constraint solver's inverse weights, the tendons'
    reference lengths) must follow, as compiling an MJCF with that angle gives. Without
    `mj_setConst` they stay at the MJCF's angle (dof_invweight0 off by about 1e-2 at 0.3°)."""
    result = subprocess.run([sys.executable, "-c", CHECK, str(BENCHMARKS)], check=False,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    differences = json.loads(result.stdout.strip().splitlines()[-1])
    assert max(differences.values()) < 1e-9, differences
