"""Rendered wrist camera vs the pinhole model: principal point, centroids, PnP accuracy."""

from __future__ import annotations

import numpy as np
import pytest

from hybridvs.backends.mujoco import MujocoArm
from hybridvs.config import CameraConfig, PoseSpec, Scenario, TaskConfig
from hybridvs.estimation.pnp import MIN_PNP_POINTS
from hybridvs.geometry import exp3, inv_pose, make_pose

DESIRED = PoseSpec((0.0, 0.0, 0.6))


def _scenario(camera: CameraConfig | None = None) -> Scenario:
    task = TaskConfig(PoseSpec((0.0, 0.0, 0.6)), DESIRED)
    return Scenario(name="cam", task=task, backend="mujoco", camera=camera or CameraConfig())


def _place(arm: MujocoArm, c_T_o: np.ndarray) -> None:
    """Put the arm (at rest) where the camera sees the target at ``c_T_o``."""
    w_T_o = arm.scenario.mujoco.target_in_world.matrix()
    arm.reset(arm.kin.inverse(w_T_o @ inv_pose(c_T_o), q_ref=arm.q))


@pytest.fixture(scope="module")
def arm():
    a = MujocoArm.from_scenario(_scenario())
    yield a
    a.close()


@pytest.fixture(scope="module")
def offset_arm():
    cam = CameraConfig(fx_px=1000.0, fy_px=960.0, cx_px=301.25, cy_px=262.75)
    a = MujocoArm.from_scenario(_scenario(cam))
    yield a
    a.close()


def _views(n: int, seed: int) -> list[np.ndarray]:
    """Target poses in the camera: 0.55-0.8 m away, tilted up to 20 deg, any roll."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        tilt = rng.normal(size=3) * np.array([1.0, 1.0, 0.0])
        tilt *= np.deg2rad(rng.uniform(0, 20)) / np.linalg.norm(tilt)
        R = exp3(np.array([0.0, 0.0, rng.uniform(-np.pi, np.pi)])) @ exp3(tilt)
        t = np.array([rng.uniform(-0.04, 0.04), rng.uniform(-0.03, 0.03), rng.uniform(0.55, 0.8)])
        out.append(make_pose(R, t))
    return out


@pytest.mark.parametrize("which", ["arm", "offset_arm"])
def test_point_on_the_optical_axis_renders_at_the_principal_point(which, request):
    """MuJoCo's principal-point convention: a marker on the axis lands on (cx, cy).

    The offset camera's principal point is fractional (x.25, x.75), so the rendered disc is
    sampled asymmetrically: up to ~0.07 px of quantisation; a wrong sign would be ~36 px off.
    """
    a: MujocoArm = request.getfixturevalue(which)
    P0 = a.points_o[0]
    _place(a, make_pose(np.eye(3), np.array([0.0, 0.0, 0.6]) - P0))
    obs = a.observe()
    intr = a.intrinsics
    np.testing.assert_allclose(obs.true_uv_px[0, 0], (intr.cx, intr.cy), atol=1e-9)
    assert obs.measurement.measured[0, 0]
    err = np.linalg.norm(obs.uv_px[0, 0] - (intr.cx, intr.cy))
    assert err < 0.1, f"on-axis marker at {obs.uv_px[0, 0]}, principal point {intr.cx, intr.cy}"


@pytest.mark.parametrize("which", ["arm", "offset_arm"])
def test_rendered_centroids_match_exact_projection(which, request):
    a: MujocoArm = request.getfixturevalue(which)
    errors, pose_mm, pose_deg, found = [], [], [], 0
    for c_T_o in _views(12, seed=4):
        _place(a, c_T_o)
        obs = a.observe()
        m = obs.measurement.measured[0]
        found += int(m.sum())
        # Every detected marker is inside the image; no marker is detected at a wrong place.
        assert np.all(obs.in_image[0][m])
        errors.append(np.linalg.norm(obs.uv_px[0][m] - obs.true_uv_px[0][m], axis=-1))
        # A pose is estimated exactly when at least MIN_PNP_POINTS markers are detected.
        assert obs.measurement.has_pose[0] == (m.sum() >= MIN_PNP_POINTS)
        if obs.measurement.has_pose[0]:
            pose_mm.append(obs.extras["pose_err_mm"][0])
            pose_deg.append(obs.extras["pose_err_deg"][0])
    e = np.concatenate(errors)
    print(
        f"\n{which}: {found} markers in 12 views; centroid error median {np.median(e):.3f} px, "
        f"max {e.max():.3f} px; PnP error median {np.median(pose_mm):.3f} mm "
        f"/ {np.median(pose_deg):.4f} deg, max {np.max(pose_mm):.3f} mm "
        f"/ {np.max(pose_deg):.4f} deg"
    )
    assert found >= 12 * 5 and len(pose_mm) >= 10
    assert np.median(e) < 0.15 and e.max() < 0.4
    assert np.max(pose_mm) < 1.0 and np.max(pose_deg) < 0.1


def test_marker_out_of_the_image_is_missing(arm):
    """Shift the view so that marker 2 leaves the image: reported missing, others found."""
    P = arm.points_o
    c_t_o = np.array([0.0, 0.0, 0.5]) - P[2] + np.array([0.2, 0.0, 0.0])
    _place(arm, make_pose(np.eye(3), c_t_o))
    obs = arm.observe()
    assert not obs.in_image[0, 2]
    assert not obs.measurement.measured[0, 2] and np.all(np.isnan(obs.uv_px[0, 2]))
    inside = obs.in_image[0] & (arm.intrinsics.border_margin(obs.true_uv_px[0]) > 20)
    assert np.all(obs.measurement.measured[0][inside])


def test_occluded_marker_is_missing(arm):
    """Sink marker 3 behind the board: not visible, so not measured (nothing guessed)."""
    _place(arm, make_pose(np.eye(3), np.array([0.0, 0.0, 0.6])))
    model = arm.model
    g = model.geom("target/marker_3").id
    original = model.geom_pos[g].copy()
    try:
        model.geom_pos[g][2] = model.geom("target/board").pos[2] + 0.02
        arm.reset(arm.q)  # recompute the geoms' world poses
        obs = arm.observe()
    finally:
        model.geom_pos[g] = original
        arm.reset(arm.q)
    assert obs.in_image[0, 3]
    assert not obs.measurement.measured[0, 3]
    assert obs.measurement.measured[0, [0, 1, 2, 4, 5]].all()
    assert obs.measurement.has_pose[0]
