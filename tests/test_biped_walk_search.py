"""benchmarks/biped_walk_search.py scores a candidate on the model its commit would give, and its
eq. 11 root check agrees with the controller's solver."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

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
x[-1] -= 6.0  # and the knee's extension stop 6° more flexed (the ankle's reference follows)
search.set_params(x)
turned = search.make_env().model
p = search.biped.PARAMS
xml = path("biped_walk.xml").read_text()
for body, angle in {"thigh": p.theta_h0, "shank": np.pi - p.theta_k0, "foot": p.theta_a0 - np.pi}.items():
    xml = re.sub(rf'(<body name="{body}_\w+"[^>]*euler="0 )[-\d.]+( 0")', rf"\g<1>{float(np.degrees(angle))!r}\g<2>", xml)
with tempfile.TemporaryDirectory() as folder:
    class Compiled(bw.BipedWalkEnv):
        model_xml = f"{folder}/biped_walk.xml"

    with open(Compiled.model_xml, "w") as file:
        file.write(xml)
    compiled = Compiled().model
names = ("body_quat", "body_invweight0", "dof_invweight0", "tendon_invweight0", "tendon_length0")
print(json.dumps({n: float(np.abs(getattr(turned, n) - getattr(compiled, n)).max()) for n in names}))
"""


def test_search_env_equals_the_mjcf_compiled_at_the_candidates_reference_angles():
    """The search turns the thighs, shanks and feet of the compiled model to a candidate's θ_H0,
    θ_K0 and θ_A0; the constants MuJoCo derives from the reference pose (the constraint solver's
    inverse weights, the tendons' reference lengths) must follow, as compiling an MJCF with those
    angles gives. Without `mj_setConst` they stay at the MJCF's angles (dof_invweight0 off by
    about 1e-2 at 0.3°)."""
    result = subprocess.run([sys.executable, "-c", CHECK, str(BENCHMARKS)], check=False,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    differences = json.loads(result.stdout.strip().splitlines()[-1])
    assert max(differences.values()) < 1e-9, differences


def test_search_root_check_agrees_with_the_slip_solver():
    """The search's `has_slip_root` (eq. 11's residual changes sign over P_m6 in [0, supply]) says
    yes exactly where the controller's solver `slip_pressure` finds a P_m6 inside the range that
    zeroes the residual, and no where it returns an end of the range (random poses, pressures)."""
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import biped_walk_search as search
    finally:
        sys.path.remove(str(BENCHMARKS))
    from pam_envs.robots import biped

    rng = np.random.default_rng(3)
    law, supply = biped.force_law(), biped.PARAMS.supply_pressure
    answers = []
    for _ in range(300):
        q = rng.uniform(biped.Q_RANGE[:, 0], biped.Q_RANGE[:, 1])
        p = rng.uniform(0.0, supply, 6)
        p6 = biped.slip_pressure(q, p, law)
        inside = 1e-6 * supply < p6 < (1 - 1e-6) * supply
        answers.append(search.has_slip_root(q, p, law))
        assert answers[-1] == inside, (q, p, p6)
    assert 0 < sum(answers) < len(answers)  # both cases were drawn
