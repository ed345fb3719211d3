"""MuJoCo UR5 backend: servo tracking under gravity, command guards, closed-loop servoing."""

from __future__ import annotations

import numpy as np
import pytest

from hybridvs.backends.mujoco import MujocoArm
from hybridvs.config import PoseSpec, Scenario, TaskConfig
from hybridvs.errors import BackendError
from hybridvs.geometry import exp6, inv_pose, log3
from hybridvs.sim.config import MujocoConfig

DT = 0.04


def _scenario(initial: PoseSpec, desired: PoseSpec, **mujoco) -> Scenario:
    return Scenario(
        name="arm",
        task=TaskConfig(initial, desired),
        backend="mujoco",
        mujoco=MujocoConfig(**mujoco),
    )


NEAR = _scenario(
    PoseSpec((0.03, -0.02, 0.64), rpy_deg=(4.0, -3.0, 12.0)), PoseSpec((0.0, 0.0, 0.6))
)


@pytest.fixture(scope="module")
def arm():
    a = MujocoArm.from_scenario(NEAR)
    yield a
    a.close()


def pbvs_twist(c_T_o: np.ndarray, cd_T_o: np.ndarray, gain: float) -> np.ndarray:
    """Reference PBVS on ``s = (cd_t_c, theta_u(cd_R_c))``: ``v = -l R^T t``, ``w = -l theta_u``.

    It makes ``s`` decay exponentially (``d/dt cd_t_c = cd_R_c v``; ``theta_u`` with ``L_w``
    close to identity); written here so the test does not depend on :mod:`hybridvs.laws`.
    """
    cd_T_c = cd_T_o @ inv_pose(c_T_o)
    R, t = cd_T_c[:3, :3], cd_T_c[:3, 3]
    return np.concatenate([-gain * R.T @ t, -gain * log3(R)])


def test_observation_layout(arm):
    arm.reset(arm.q_initial)
    obs = arm.observe()
    n = len(arm.points_o)
    assert arm.batch_size == 1
    assert obs.uv_px.shape == obs.true_uv_px.shape == (1, n, 2)
    assert obs.true_w_T_c.shape == obs.true_c_T_o.shape == (1, 4, 4)
    assert obs.image is not None and obs.image.shape == (480, 640, 3)
    assert obs.extras["q"].shape == obs.extras["dq"].shape == (1, 6)
    for key in ("detected", "pose_err_mm", "pose_err_deg", "sigma_min", "dq_scale"):
        assert obs.extras[key].shape == (1,)
    assert obs.status.tolist() == [""]
    # The arm starts where the scenario puts the camera.
    np.testing.assert_allclose(obs.true_c_T_o[0], NEAR.task.initial.matrix(), atol=1e-9)
    np.testing.assert_allclose(arm.kin.camera_pose(arm.q), obs.true_w_T_c[0], atol=1e-9)
    assert obs.extras["detected"][0] == n


def test_desired_configuration_and_image(arm):
    w_T_o = NEAR.mujoco.target_in_world.matrix()
    w_T_cd = w_T_o @ inv_pose(NEAR.task.desired.matrix())
    np.testing.assert_allclose(arm.kin.camera_pose(arm.q_desired), w_T_cd, atol=1e-9)
    img = arm.desired_image()
    assert img.shape == (480, 640, 3)
    det = arm.detector.detect(img)
    assert det.count == len(arm.points_o)


def test_arm_holds_still_under_gravity(arm):
    arm.reset(arm.q_initial)
    for _ in range(25):  # one second at rest
        arm.apply(np.zeros((1, 6)), DT)
    assert np.abs(arm.q - arm.q_initial).max() < 1e-6
    assert np.abs(arm.dq).max() < 1e-5


def test_constant_twist_is_tracked(arm):
    """After one period the camera moved like the ideal camera (exp6 of the twist), up to the
    servo lag ``kv dq / kp`` and the start-up transient."""
    arm.reset(arm.q_initial)
    v = np.array([0.02, -0.01, 0.015, 0.05, -0.04, 0.08])
    T0 = arm.true_w_T_c()
    for _ in range(10):
        arm.apply(v[None], DT)
    T1 = arm.true_w_T_c()
    ideal = T0 @ exp6(v * 10 * DT)
    err_t = np.linalg.norm(T1[:3, 3] - ideal[:3, 3])
    err_r = np.linalg.norm(log3(ideal[:3, :3].T @ T1[:3, :3]))
    moved = np.linalg.norm(ideal[:3, 3] - T0[:3, 3])
    assert err_t < 0.05 * moved and err_r < 0.05 * np.linalg.norm(v[3:] * 10 * DT)


def test_nan_twist_never_reaches_the_actuators(arm):
    arm.reset(arm.q_initial)
    arm.apply(np.full((1, 6), np.nan), DT)
    assert np.all(np.isfinite(arm.data.ctrl)) and np.all(np.isfinite(arm.data.qpos))
    assert np.abs(arm.q - arm.q_initial).max() < 1e-9
    assert arm.observe().status.tolist() == ["invalid twist"]
    arm.reset(arm.q_initial)


def test_bad_twist_shape_and_period_raise(arm):
    with pytest.raises(BackendError, match="twist"):
        arm.apply(np.zeros(6), DT)
    from hybridvs.errors import ScenarioError

    with pytest.raises(ScenarioError, match="multiple"):
        arm.apply(np.zeros((1, 6)), 0.0413)


def test_unreachable_scenario_raises():
    far = _scenario(
        PoseSpec((0.0, 0.0, 0.6)),
        PoseSpec((0.0, 0.0, 0.6)),
        target_in_world=PoseSpec((2.5, 0.0, -0.2), rpy_deg=(180.0, 0.0, 0.0)),
    )
    with pytest.raises(BackendError, match="unreachable"):
        MujocoArm.from_scenario(far)


def _servo(arm: MujocoArm, cd_T_o: np.ndarray, iterations: int, gain: float) -> np.ndarray:
    """Closed loop on the *estimated* pose; returns the final true ``c_T_o``."""
    for _ in range(iterations):
        obs = arm.observe()
        assert obs.status[0] == ""
        assert obs.measurement.has_pose[0]
        v = pbvs_twist(obs.measurement.c_T_o[0], cd_T_o, gain)
        arm.apply(v[None], DT)
    return arm.observe().true_c_T_o[0]


def _errors(c_T_o: np.ndarray, cd_T_o: np.ndarray) -> tuple[float, float]:
    cd_T_c = cd_T_o @ inv_pose(c_T_o)
    return 1e3 * np.linalg.norm(cd_T_c[:3, 3]), np.rad2deg(np.linalg.norm(log3(cd_T_c[:3, :3])))


def test_closed_loop_converges_from_nearby_start(arm):
    arm.reset(arm.q_initial)
    cd_T_o = NEAR.task.desired.matrix()
    mm, deg = _errors(_servo(arm, cd_T_o, 150, gain=1.0), cd_T_o)
    print(f"\nnearby start, 150 iterations: {mm:.3f} mm, {deg:.4f} deg from the desired pose")
    assert mm < 1.0 and deg < 0.1


@pytest.mark.slow
def test_closed_loop_pi_over_4_rotation_with_registry_law():
    """The paper's rotation task (pi/4 about the optical axis) with a law of the registry."""
    from hybridvs.config import GainConfig, LawConfig
    from hybridvs.laws import registry
    from hybridvs.laws.base import Goal

    scenario = _scenario(
        PoseSpec((0.0, 0.0, 0.6), theta_u_rad=(0.0, 0.0, np.pi / 4)), PoseSpec((0.0, 0.0, 0.6))
    )
    a = MujocoArm.from_scenario(scenario)
    try:
        cd_T_o = scenario.task.desired.matrix()
        goal = Goal.from_pose(cd_T_o[None], a.points_o)
        law = registry.make(LawConfig(name="pbvs", gain=GainConfig(value=1.0)))
        for k in range(250):
            obs = a.observe()
            assert obs.status[0] == ""
            a.apply(law.compute(obs.measurement, goal, k * DT).twist, DT)
        mm, deg = _errors(a.observe().true_c_T_o[0], cd_T_o)
    finally:
        a.close()
    print(f"\npi/4 rotation, pbvs, 250 iterations: {mm:.3f} mm, {deg:.4f} deg")
    assert mm < 1.0 and deg < 0.1
