"""Tracker / estimator: convergence with noisy odometry and pixels, zero baseline, determinism,
configuration validation."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hybridvs.camera import Intrinsics, project
from hybridvs.config import DEFAULT_TARGET_POINTS
from hybridvs.errors import ScenarioError
from hybridvs.geometry import (
    exp3,
    exp6,
    inv_pose,
    log3,
    log6,
    make_pose,
    rpy_deg_to_matrix,
    transform_points,
)
from hybridvs.modelfree.accuracy import pose_errors
from hybridvs.modelfree.config import ModelFreeConfig
from hybridvs.modelfree.estimator import ModelFreeEstimator
from hybridvs.modelfree.odometry import Odometry
from hybridvs.modelfree.tracker import adjoint

K = Intrinsics.from_focal(1000.0, 640, 480)
P = np.array(DEFAULT_TARGET_POINTS)
DT = 0.04
CD_T_O = make_pose(np.eye(3), [0.0, 0.0, 0.5])
C0_T_O = make_pose(rpy_deg_to_matrix([15, -20, 40]), [0.1, -0.05, 0.7])


def image(c_T_o, noise_px, rng):
    xy, _ = project(transform_points(c_T_o, P))
    return xy + rng.normal(0.0, noise_px / K.fx, xy.shape)


def run(cfg, twist_of_k, steps, noise_px=0.5, seed=0, c0_T_o=C0_T_O):
    """Move the camera by twist_of_k(k); return per-step errors (mm, deg) of the estimator and of
    dead reckoning with the same corrupted odometry."""
    rng = np.random.default_rng(100 + seed)
    est = ModelFreeEstimator(cfg, K, 1, [seed], noise_px)
    xd, zd = project(transform_points(CD_T_O, P))
    est.init(
        image(c0_T_o, noise_px, rng)[None],
        (xd + rng.normal(0, noise_px / K.fx, xd.shape))[None],
        [zd.mean()],
    )
    odo = Odometry(cfg, seed)  # the same stream as the estimator's
    c0_T_c = np.eye(4)
    dead = np.eye(4)
    out = est.update(image(c0_T_o, noise_px, rng)[None], np.ones((1, len(P)), bool), DT)
    errs, dead_errs = [], []
    for k in range(steps):
        u = twist_of_k(k)
        c0_T_c = c0_T_c @ exp6(u * DT)
        dead = dead @ exp6(odo.twist(u) * DT)
        c_T_o = inv_pose(c0_T_c) @ c0_T_o
        out = est.update(
            image(c_T_o, noise_px, rng)[None], np.ones((1, len(P)), bool), DT, twist=u[None]
        )
        errs.append([e[0] for e in pose_errors(out.c0_T_c, c0_T_c[None])])
        dead_errs.append(pose_errors(dead, c0_T_c))
    depth_true = transform_points(inv_pose(c0_T_c) @ c0_T_o, P)[:, 2]
    return np.array(errs), np.array(dead_errs), out.depth[0] - depth_true, est


NOISY = ModelFreeConfig(
    odometry_linear_std_m_s=0.01,
    odometry_angular_std_rad_s=0.01,
    odometry_linear_bias_m_s=(0.003, -0.002, 0.0),
    odometry_angular_bias_rad_s=(0.0, 0.002, 0.0),
)


def general_motion(k):
    return np.array([0.04, -0.02, 0.05, 0.1, -0.05, 0.2]) * np.cos(0.02 * k)


def test_tracker_beats_dead_reckoning_with_noisy_odometry_and_pixels():
    errs, dead, dz, _ = run(NOISY, general_motion, 150, noise_px=0.5)
    print(
        f"tracker final {errs[-1, 0]:.2f} mm {errs[-1, 1]:.3f} deg (max {errs[:, 0].max():.2f} mm "
        f"{errs[:, 1].max():.3f} deg); dead reckoning {dead[-1, 0]:.2f} mm {dead[-1, 1]:.3f} deg; "
        f"depth rms {1000 * np.sqrt(np.mean(dz**2)):.2f} mm"
    )
    assert dead[-1, 0] > 15.0 and dead[-1, 1] > 0.5  # the faults are significant
    assert errs[-1, 0] < 0.5 * dead[-1, 0] and errs[-1, 1] < 0.3 * dead[-1, 1]
    assert errs[:, 0].max() < 12.0 and errs[:, 1].max() < 0.5
    # Known limit: under odometry noise the EKF structure shrinks by a few percent (measured
    # 10-30 mm at 0.6 m over seeds) while the pose stays at a few mm.
    assert 1000 * np.sqrt(np.mean(dz**2)) < 40.0


def test_tracker_exact_data_is_exact():
    errs, _, dz, _ = run(ModelFreeConfig(), general_motion, 60, noise_px=0.0)
    assert errs[:, 0].max() < 1e-3 and errs[:, 1].max() < 1e-4 and np.abs(dz).max() < 1e-5


def test_zero_baseline_relies_on_the_prior_and_does_not_blow_up():
    """Pure rotation about the optical axis (the paper's task 1): no parallax. The rotation about
    the optical axis is corrected (infinite homography); the rotations about x/y trade off
    against translations (narrow field of view), so the errors follow the prior there but do
    not blow up."""
    c0_T_o = make_pose(exp3([0.0, 0.0, np.pi / 4]), [0.0, 0.0, 0.5])
    errs, dead, _, est = run(
        NOISY, lambda k: np.array([0, 0, 0, 0, 0, -0.3]), 100, 0.5, c0_T_o=c0_T_o
    )
    assert est.two_view[0].model == "rotation"
    print(
        f"zero baseline: tracker {errs[-1, 0]:.2f} mm {errs[-1, 1]:.3f} deg; "
        f"dead reckoning {dead[-1, 0]:.2f} mm {dead[-1, 1]:.3f} deg"
    )
    assert np.all(np.isfinite(errs))
    # measured: 4.1 mm / 0.52 deg vs dead reckoning 14.7 mm / 0.36 deg (x/y rotation traded
    # against translation)
    assert errs[:, 0].max() < dead[:, 0].max() + 2.0
    assert errs[:, 1].max() < 2.0 * dead[:, 1].max() + 0.1
    tz_est = log3(est.trackers[0].T[:3, :3])[2]
    assert abs(tz_est - (-0.3 * 100 * DT)) < 1e-3  # optical-axis rotation: 0.06 deg


def test_deterministic_given_seed():
    a = run(NOISY, general_motion, 20, seed=3)[0]
    b = run(NOISY, general_motion, 20, seed=3)[0]
    c = run(NOISY, general_motion, 20, seed=4)[0]
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_failed_init_rows_are_not_ok():
    est = ModelFreeEstimator(ModelFreeConfig(), K, 2, [0, 1])
    xa, _ = project(transform_points(C0_T_O, P))
    xb, zb = project(transform_points(CD_T_O, P))
    xa2 = xa.copy()
    xa2[:2] = np.nan  # 4 points only
    c0_T_cd = est.init(np.stack([xa, xa2]), np.stack([xb, xb]), zb.mean())
    assert np.all(np.isfinite(c0_T_cd[0])) and np.all(np.isnan(c0_T_cd[1]))
    assert "too_few_points" in est.errors[1]
    out = est.update(np.stack([xa, xa]), np.ones((2, 6), bool), DT, twist=np.zeros((2, 6)))
    np.testing.assert_array_equal(out.ok, [True, False])
    assert np.all(np.isnan(out.c0_T_c[1]))
    np.testing.assert_allclose(out.c0_T_c[0], np.eye(4), atol=1e-9)


def test_odometry_faults():
    cfg = ModelFreeConfig(odometry_linear_std_m_s=0.01, odometry_linear_bias_m_s=(0.1, 0, 0))
    odo = Odometry(cfg, 0)
    u = np.array([0.1, 0, 0, 0, 0, 0.2])
    samples = np.stack([odo.twist(u) for _ in range(4000)])
    np.testing.assert_allclose(samples.mean(0), u + np.array([0.1, 0, 0, 0, 0, 0]), atol=1e-3)
    np.testing.assert_allclose(samples.std(0), [0.01] * 3 + [0] * 3, atol=1e-3)
    inc = Odometry(ModelFreeConfig(), 0).increment(exp6(u * DT), DT)
    np.testing.assert_allclose(inc, exp6(u * DT), atol=1e-12)
    np.testing.assert_allclose(log6(inc) / DT, u, atol=1e-10)


def test_adjoint_transports_twists():
    T = make_pose(rpy_deg_to_matrix([10, 20, 30]), [0.1, -0.2, 0.3])
    xi = np.array([0.01, 0.02, -0.03, 0.02, -0.01, 0.03])
    np.testing.assert_allclose(T @ exp6(xi) @ inv_pose(T), exp6(adjoint(T) @ xi), atol=1e-12)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("odometry_linear_std_m_s", -1.0),
        ("odometry_angular_bias_rad_s", (0.0, float("nan"), 0.0)),
        ("scale_prior_rel_error", -0.95),
        ("depth_prior_m", 0.0),
        ("depth_prior_rel_std", 0.0),
        ("min_points", 5),
        ("degeneracy_px", 0.0),
        ("iterations", 0),
    ],
)
def test_config_validation_names_the_field(field, value):
    with pytest.raises(ScenarioError) as err:
        dataclasses.replace(ModelFreeConfig(), **{field: value}).validate()
    assert err.value.field == field


def test_config_priors():
    ModelFreeConfig().validate()
    cfg = ModelFreeConfig(scale_prior_rel_error=0.1, pixel_std_px=None)
    assert cfg.depth_prior(0.5) == pytest.approx(0.55)
    assert ModelFreeConfig(depth_prior_m=0.6).depth_prior(0.5) == pytest.approx(0.6)
    assert cfg.assumed_pixel_std_px(0.0) == cfg.min_pixel_std_px
    assert ModelFreeConfig(pixel_std_px=2.0).assumed_pixel_std_px(0.5) == 2.0
