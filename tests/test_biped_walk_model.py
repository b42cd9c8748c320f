"""The biped's model against Li2025: geometry (eq. 1, 2, 9), stiffness (eq. 10), the SLIP
constraint (eq. 11), the GRF-COM angle (eq. 15) and the MuJoCo model built from `BipedParams`."""

import dataclasses

import mujoco
import numpy as np
import pytest

from pam_envs.assets import path as asset_path
from pam_envs.robots import biped
from pam_envs.robots.biped import JOINTS, PAM_JOINT, PARAMS, Q_RANGE

RNG = np.random.default_rng(0)
POSES = Q_RANGE[:, 0] + RNG.random((15, 3)) * (Q_RANGE[:, 1] - Q_RANGE[:, 0])
STANCE = np.array([0.5, 0.1, 0.2, 0.15, 0.3, 0.3]) * 1e6  # Pa: Li2025 Table 1, right (support) leg
STANCE_POSES = np.radians([[0, k, a] for k in range(0, 51, 5) for a in range(-15, 31, 5)])  # the knee and ankle ranges
# another robot: other reference angles, links and attachment points
OTHER = dataclasses.replace(
    PARAMS,
    theta_h0=PARAMS.theta_h0 + np.radians(2.0),
    theta_k0=PARAMS.theta_k0 - np.radians(6.0),
    theta_a0=PARAMS.theta_a0 - np.radians(6.0),
    l1=0.42,
    l3=0.15,
    attach_parent=((-0.05, 0.05), *PARAMS.attach_parent[1:4], (-0.25, 0.01), PARAMS.attach_parent[5]),
    attach_child=(*PARAMS.attach_child[:3], (-0.04, 0.03), *PARAMS.attach_child[4:]),
)


def compiled(params=PARAMS):
    m = biped.build_spec(params).compile()
    return m, mujoco.MjData(m)


@pytest.fixture(scope="module")
def model():
    return compiled()


def set_left(model, q):
    m, d = model
    for j, name in enumerate(JOINTS):
        d.joint(f"{name}_left").qpos = q[j]
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    mujoco.mj_tendon(m, d)
    return d.ten_length[:6].copy()


def test_paper_mass_height_and_joint_ranges(model):
    m, d = model
    assert sum(m.body_mass) == pytest.approx(PARAMS.total_mass, abs=0.05)  # Li2025 §3.1: 12 kg
    assert m.body_mass[m.body("torso").id] == pytest.approx(PARAMS.body_mass)  # 10 kg at the hip
    limits = {name: np.degrees(m.joint(f"{name}_left").range) for name in JOINTS}
    np.testing.assert_allclose(limits["hip"], [-10, 10])  # 10° flexion / 10° extension
    np.testing.assert_allclose(limits["knee"], [0, 50])  # 50° flexion
    np.testing.assert_allclose(limits["ankle"], [-15, 30])  # 15° dorsi / 30° plantarflexion
    np.testing.assert_allclose(m.dof_damping[3:], PARAMS.joint_damping)  # the legs' joints, BipedParams
    pads = [m.geom(f"{pad}_{leg}") for pad in ("toe", "heel") for leg in ("left", "right")]
    for pad in pads:  # the soles, BipedParams
        np.testing.assert_allclose(pad.solref, PARAMS.pad_solref)
        assert pad.size[0] == pytest.approx(PARAMS.contact_radius)
    q = np.array([0.0, PARAMS.stand_knee, 0.0])
    hip_height = np.hypot(*biped.foot_position(*biped.paper_angles(q))) + PARAMS.contact_radius  # over the toe
    body = m.geom("body")
    np.testing.assert_allclose(body.size, PARAMS.body_half_size)
    assert body.pos[2] == pytest.approx(PARAMS.body_com_height)
    top = hip_height + body.pos[2] + body.size[2]
    assert top == pytest.approx(PARAMS.height, abs=0.02)  # Li2025 §3.1: 970 mm


def test_the_asset_holds_no_copy_of_the_params():
    """The MJCF has no leg, site, tendon or sensor: `build_spec` makes them from `BipedParams`."""
    spec = mujoco.MjSpec.from_file(str(asset_path("biped_walk.xml")))
    assert [b.name for b in spec.bodies] == ["world", "torso"]
    assert not spec.sites and not spec.tendons and not spec.sensors
    assert [g.name for g in spec.geoms] == ["floor"]


@pytest.mark.parametrize("params", [PARAMS, OTHER], ids=["PARAMS", "other"])
def test_model_tendons_have_the_lengths_and_moment_arms_of_eq9(params):
    model = compiled(params)
    for q in POSES:
        length, slope, curvature = biped.muscle_geometry(q, params)
        np.testing.assert_allclose(set_left(model, q), length, atol=1e-9)
        for i in range(6):
            dq = np.eye(3)[PAM_JOINT[i]] * 1e-5
            fd = (set_left(model, q + dq)[i] - set_left(model, q - dq)[i]) / 2e-5
            fd2 = (set_left(model, q + dq)[i] - 2 * length[i] + set_left(model, q - dq)[i]) / 1e-10
            assert fd == pytest.approx(slope[i], abs=1e-6)
            assert fd2 == pytest.approx(curvature[i], abs=2e-3)


@pytest.mark.parametrize("params", [PARAMS, OTHER], ids=["PARAMS", "other"])
def test_eq1_toe_matches_the_model(params):
    model = compiled(params)
    m, d = model
    for q in POSES:
        set_left(model, q)
        toe = d.site_xpos[m.site("toe_left").id] - d.xpos[m.body("thigh_left").id]
        p = biped.foot_position(*biped.paper_angles(q, params), params)
        np.testing.assert_allclose([toe[0], -toe[2]], p, atol=1e-9)  # eq. 1: y down


def test_both_legs_are_the_same_leg(model):
    """The right leg is the left one beside it: same tendon lengths and toe at the same pose."""
    m, d = model
    for q in POSES[:5]:
        for j, name in enumerate(JOINTS):
            d.joint(f"{name}_left").qpos = d.joint(f"{name}_right").qpos = q[j]
        mujoco.mj_kinematics(m, d)
        mujoco.mj_tendon(m, d)
        np.testing.assert_allclose(d.ten_length[:6], d.ten_length[6:12], atol=1e-12)
        left, right = (d.site_xpos[m.site(f"toe_{leg}").id] for leg in ("left", "right"))
        np.testing.assert_allclose(left[[0, 2]], right[[0, 2]], atol=1e-12)
        assert left[1] - right[1] == pytest.approx(2 * PARAMS.hip_half_width)


def test_jacobian_is_the_derivative_of_eq1():
    for q in POSES:
        theta = np.array(biped.paper_angles(q))
        jac = biped.jacobian(*theta)
        for k in (1, 2):
            step = np.eye(3)[k] * 1e-6
            fd = (biped.foot_position(*(theta + step)) - biped.foot_position(*(theta - step))) / 2e-6
            np.testing.assert_allclose(jac[:, k - 1], fd, atol=1e-7)


def test_extensor_arms_exceed_flexor_arms_and_the_range_spans_the_contraction():
    length, slope, _ = biped.muscle_geometry(np.array([0.0, PARAMS.stand_knee, 0.0]))
    arm = np.abs(slope)
    assert arm[3] > arm[2] and arm[4] > arm[5]  # Li2025 Fig. 2B, knee and ankle
    t = np.linspace(0, 1, 41)[:, None]
    lengths = biped.muscle_geometry(Q_RANGE[:, 0] + t * (Q_RANGE[:, 1] - Q_RANGE[:, 0]))[0]
    contraction = 1 - (lengths - biped.tendon_offsets()) / biped.rest_lengths()
    assert contraction.min() == pytest.approx(0.0, abs=1e-9)  # at rest at one end of the range
    np.testing.assert_allclose(contraction.max(axis=0), PARAMS.range_contraction)  # at the other end
    assert np.all(biped.tendon_offsets() > 0)  # a rope of positive length links each PAM


def test_stiffness_is_the_derivative_of_the_torque_eq10():
    law = biped.force_law()
    pressure = np.array([0.3, 0.2, 0.25, 0.4, 0.35, 0.3]) * 1e6
    for q in POSES[:5]:
        torque, stiffness = biped.joint_torque_and_stiffness(q, pressure, law)
        for j, dtheta_dq in enumerate((1.0, -1.0, 1.0)):
            dq = np.eye(3)[j] * 1e-6
            up = biped.joint_torque_and_stiffness(q + dq, pressure, law)[0][j]
            down = biped.joint_torque_and_stiffness(q - dq, pressure, law)[0][j]
            assert (up - down) / 2e-6 * dtheta_dq == pytest.approx(stiffness[j], rel=1e-4, abs=1e-3)


def test_slip_residual_is_eq11_with_the_leg_stiffness_matrix():
    """The residual k_K r_K + k_A r_A is p × (J⁻ᵀ diag(k_K, k_A) J⁻¹ p), eq. 11 as printed."""
    for q, (k_k, k_a) in zip(POSES, RNG.uniform(-50.0, 5.0, (len(POSES), 2))):
        theta = biped.paper_angles(q)
        p = biped.foot_position(*theta)
        jac_inv = np.linalg.inv(biped.jacobian(*theta))
        force = jac_inv.T @ np.diag([k_k, k_a]) @ jac_inv @ p
        assert biped.slip_residual(q, k_k, k_a) == pytest.approx(p[0] * force[1] - p[1] * force[0], rel=1e-9, abs=1e-12)


def test_slip_pressure_satisfies_eq11_and_ignores_the_hip_angle():
    law = biped.force_law()
    solved = 0
    for q in STANCE_POSES:
        p6 = biped.slip_pressure(q, STANCE, law)
        assert 0.0 <= p6 <= PARAMS.supply_pressure
        if 0.0 < p6 < PARAMS.supply_pressure:
            solved += 1
            pressure = STANCE.copy()
            pressure[5] = p6
            _, k = biped.joint_torque_and_stiffness(q, pressure, law)
            scale = abs(k[1]) * np.sum(biped.foot_position(*biped.paper_angles(q)) ** 2) * 1e2
            assert abs(biped.slip_residual(q, k[1], k[2])) < 1e-3 * scale
            other_hip = q + np.array([0.1, 0.0, 0.0])
            assert biped.slip_pressure(other_hip, STANCE, law) == pytest.approx(p6, rel=1e-9)
    assert solved >= 1  # not vacuous: the root exists at a few poses (2 of 110, docs/results/biped_walk.md)


def test_start_pose_balances_table1_with_the_hips_at_their_limits():
    """Li2025 §5.1, §4.3: the left hip at its flexion limit, the right at its extension limit, the
    knees and ankles inside their ranges where Table 1's pressures leave no torque."""
    pose = biped.start_pose()
    np.testing.assert_allclose(pose[:, 0], Q_RANGE[0])
    law = biped.force_law()
    for leg in range(2):
        torque = biped.joint_torque_and_stiffness(pose[leg], biped.TABLE1[6 * leg : 6 * leg + 6], law)[0]
        assert np.all((Q_RANGE[1:, 0] < pose[leg, 1:]) & (pose[leg, 1:] < Q_RANGE[1:, 1])), pose
        np.testing.assert_allclose(torque[1:], 0.0, atol=1e-3)  # N m


def test_grf_com_angle_eq15():
    assert biped.grf_com_angle(np.array([0.0, 1.0]), np.array([0.0, 50.0])) == pytest.approx(0.0)
    assert biped.grf_com_angle(np.array([0.1, 0.8]), np.array([-0.8, 0.1])) == pytest.approx(90.0)
    assert biped.grf_com_angle(np.array([1.0, 1.0]), np.array([0.0, 2.0])) == pytest.approx(45.0)
    np.testing.assert_allclose(biped.grf_com_angle([[0.0, 1.0], [1.0, 1.0]], [[0.0, 50.0], [0.0, 2.0]]), [0.0, 45.0])
