"""UR5 camera kinematics: Pinocchio vs MuJoCo, Jacobian, DLS mapping, limits, IK."""

from __future__ import annotations

import numpy as np
import pytest

import hybridvs.sim  # noqa: F401  (MUJOCO_GL before mujoco)

# isort: split
import mujoco

from hybridvs.arm.kinematics import FLANGE_FRAME, JOINT_NAMES, Q_HOME, ArmKinematics
from hybridvs.config import PoseSpec, Scenario, TaskConfig
from hybridvs.errors import BackendError
from hybridvs.geometry import exp6, inv_pose, log6, make_pose
from hybridvs.sim.config import ArmControlConfig, MujocoConfig
from hybridvs.sim.scene import build_scene


@pytest.fixture(scope="module")
def kin() -> ArmKinematics:
    cfg = MujocoConfig()
    return ArmKinematics(cfg.hand_eye.matrix(), cfg.control)


@pytest.fixture(scope="module")
def sim(kin: ArmKinematics):
    task = TaskConfig(PoseSpec((0.0, 0.0, 0.6)), PoseSpec((0.0, 0.0, 0.6)))
    scenario = Scenario(name="t", task=task, backend="mujoco")
    flange = kin.model.frames[kin.model.getFrameId(FLANGE_FRAME)].placement.homogeneous
    scene = build_scene(scenario, np.array(flange), kin.wrist_T_c)
    return scene, mujoco.MjData(scene.model)


def _mj_camera_pose(sim, q: np.ndarray) -> np.ndarray:
    scene, data = sim
    data.qpos[scene.qpos_adr] = q
    mujoco.mj_kinematics(scene.model, data)
    i = scene.camera_site_id
    return make_pose(data.site_xmat[i].reshape(3, 3), data.site_xpos[i])


def _random_q(rng: np.random.Generator, n: int) -> np.ndarray:
    q = rng.uniform(-np.pi, np.pi, (n, 6))
    q[:, 2] = rng.uniform(-2.8, 2.8, n)
    return q


def test_mujoco_and_pinocchio_camera_fk_agree(kin, sim):
    rng = np.random.default_rng(1)
    worst = 0.0
    for q in _random_q(rng, 50):
        worst = max(worst, float(np.abs(_mj_camera_pose(sim, q) - kin.camera_pose(q)).max()))
    assert worst < 1e-9, f"max |T_mujoco - T_pinocchio| = {worst:.2e}"


def test_mujoco_camera_looks_along_site_z(sim):
    """The MuJoCo camera (-z forward, +y up) is the OpenCV site frame rotated by pi about x."""
    scene, data = sim
    data.qpos[scene.qpos_adr] = Q_HOME
    mujoco.mj_forward(scene.model, data)
    R_cv = data.site_xmat[scene.camera_site_id].reshape(3, 3)
    R_mj = data.cam_xmat[scene.camera_id].reshape(3, 3)
    np.testing.assert_allclose(R_mj, R_cv @ np.diag([1.0, -1.0, -1.0]), atol=1e-12)
    np.testing.assert_allclose(
        data.cam_xpos[scene.camera_id], data.site_xpos[scene.camera_site_id], atol=1e-12
    )


def test_small_joint_motion_moves_camera_as_jacobian_predicts(kin, sim):
    """``log6(T(q)^-1 T(q + h dq)) = h J(q) dq + O(h^2)`` with T from MuJoCo."""
    rng = np.random.default_rng(2)
    h = 1e-6
    for q in _random_q(rng, 10):
        dq = rng.normal(size=6)
        J = kin.camera_jacobian(q)
        moved = log6(inv_pose(_mj_camera_pose(sim, q)) @ _mj_camera_pose(sim, q + h * dq)) / h
        np.testing.assert_allclose(moved, J @ dq, atol=1e-5 * (1 + np.abs(J @ dq).max()))


def test_dls_realises_twist_away_from_singularities(kin):
    q = Q_HOME + np.array([0.1, 0.2, -0.3, 0.2, 0.3, 0.1])
    v = np.array([0.02, -0.01, 0.03, 0.05, -0.04, 0.1])
    cmd = kin.joint_velocities(q, v)
    assert cmd.status == ""
    assert cmd.sigma_min > kin.control.singularity_threshold
    np.testing.assert_allclose(kin.camera_jacobian(q) @ cmd.dq, v, atol=1e-12)


def test_velocity_limits_scale_uniformly(kin):
    q = Q_HOME + np.array([0.1, 0.2, -0.3, 0.2, 0.3, 0.1])
    v = np.array([2.0, -1.0, 3.0, 5.0, -4.0, 10.0])
    cmd = kin.joint_velocities(q, v)
    limit = kin.control.velocity_limit_scale * kin.velocity_limit
    assert cmd.scale < 1.0
    assert np.all(np.abs(cmd.dq) <= limit * (1 + 1e-12))
    assert np.isclose(np.max(np.abs(cmd.dq) / limit), 1.0)
    # Same direction as the unlimited solution: the camera twist keeps its direction.
    np.testing.assert_allclose(kin.camera_jacobian(q) @ cmd.dq, cmd.scale * v, atol=1e-9)


def test_singular_wrist_is_damped_then_stopped(kin):
    q = Q_HOME.copy()
    q[4] = 0.02  # wrist 2 near 0: wrist 1 and wrist 3 axes almost aligned
    s = np.linalg.svd(kin.camera_jacobian(q), compute_uv=False)[-1]
    assert kin.control.singularity_stop < s < kin.control.singularity_threshold
    v = np.array([0.0, 0.0, 0.0, 0.0, 0.3, 0.0])
    cmd = kin.joint_velocities(q, v)
    undamped = np.linalg.solve(kin.camera_jacobian(q), v)
    assert cmd.status == ""
    assert np.linalg.norm(cmd.dq) < np.linalg.norm(undamped)
    q[4] = 1e-4
    cmd = kin.joint_velocities(q, v)
    assert cmd.status == "singularity"
    assert np.all(cmd.dq == 0.0)


def test_joint_limit_brakes_and_stops(kin):
    """Within the zone a joint heading to its limit is slowed linearly, at the margin stopped."""
    c = kin.control
    j = 5  # wrist 3: its angle does not change the Jacobian's conditioning
    e_j = np.eye(6)[j]
    q = Q_HOME + np.array([0.1, 0.2, -0.3, 0.2, 0.3, 0.0])
    q[j] = kin.upper[j] - c.joint_limit_margin_rad - 0.5 * c.joint_limit_zone_rad
    v = kin.camera_jacobian(q) @ (0.2 * e_j)  # twist that moves only this joint
    braked = kin.joint_velocities(q, v)
    assert braked.status == ""
    np.testing.assert_allclose(braked.dq, 0.5 * 0.2 * e_j, atol=1e-9)
    q[j] = kin.upper[j] - 0.5 * c.joint_limit_margin_rad
    v = kin.camera_jacobian(q) @ (0.2 * e_j)
    stopped = kin.joint_velocities(q, v)
    assert stopped.status.startswith("joint limit") and JOINT_NAMES[j] in stopped.status
    assert np.all(np.abs(stopped.dq) < 1e-9)
    away = kin.joint_velocities(q, -v)  # moving away from the limit is allowed
    assert away.status == ""
    np.testing.assert_allclose(away.dq, -0.2 * e_j, atol=1e-9)


def test_invalid_twist_gives_zero_finite_command(kin):
    cmd = kin.joint_velocities(Q_HOME, np.array([np.nan, 0, 0, 0, 0, 0]))
    assert cmd.status == "invalid twist"
    assert np.all(cmd.dq == 0.0)


def test_ik_reaches_poses_deterministically(kin):
    rng = np.random.default_rng(3)
    for _ in range(5):
        q_true = Q_HOME + rng.uniform(-0.4, 0.4, 6)
        T = kin.camera_pose(q_true)
        q = kin.inverse(T)
        np.testing.assert_allclose(kin.camera_pose(q), T, atol=1e-9)
        np.testing.assert_array_equal(q, kin.inverse(T))
        assert np.all(kin.limit_distance(q) >= 2 * kin.control.joint_limit_margin_rad)


def test_ik_prefers_reference_branch(kin):
    q_ref = Q_HOME + np.array([0.2, -0.1, 0.3, -0.2, 0.1, 0.4])
    T = kin.camera_pose(q_ref) @ exp6(np.array([0.01, 0.0, 0.0, 0.0, 0.0, 0.05]))
    q = kin.inverse(T, q_ref=q_ref)
    assert np.linalg.norm(q - q_ref) < 0.2


def test_ik_unreachable_pose_raises_naming_it(kin):
    T = make_pose(np.eye(3), np.array([2.5, 0.0, 0.3]))
    with pytest.raises(BackendError, match=r"unreachable.*\[2\.5, 0\.0, 0\.3\]"):
        kin.inverse(T)


def test_control_config_validation_names_fields():
    from hybridvs.dataload import from_dict
    from hybridvs.errors import ScenarioError

    with pytest.raises(ScenarioError, match=r"^singularity_stop"):
        from_dict(ArmControlConfig, {"singularity_stop": 0.1})
    with pytest.raises(ScenarioError, match=r"^mujoco\.timestep_s"):
        from_dict(
            Scenario,
            {
                "name": "x",
                "task": {
                    "initial": {"translation_m": [0, 0, 0.6]},
                    "desired": {"translation_m": [0, 0, 0.6]},
                },
                "mujoco": {"timestep_s": 0.5},
            },
        )
    with pytest.raises(ScenarioError, match="multiple"):
        MujocoConfig().physics_steps(0.041)
