"""Triangulation: exact recovery, accuracy under noise, degenerate (parallel) rays."""

from __future__ import annotations

import numpy as np

from hybridvs.camera import project
from hybridvs.geometry import inv_pose, make_pose, rpy_deg_to_matrix, transform_points
from hybridvs.modelfree.triangulate import triangulate_dlt, triangulate_midpoint

F = 1000.0
RNG = np.random.default_rng(0)
PTS_A = RNG.uniform([-0.15, -0.15, 0.4], [0.15, 0.15, 0.7], (20, 3))  # in frame a
A_T_B = make_pose(rpy_deg_to_matrix([5, -10, 20]), [0.15, -0.05, 0.05])


def observe(a_T_b, noise_px=0.0, seed=0):
    rng = np.random.default_rng(seed)
    xa, za = project(PTS_A)
    xb, zb = project(transform_points(inv_pose(a_T_b), PTS_A))
    return (
        xa + rng.normal(0, noise_px / F, xa.shape),
        xb + rng.normal(0, noise_px / F, xb.shape),
        za,
        zb,
    )


def test_midpoint_exact():
    xa, xb, za, zb = observe(A_T_B)
    tri = triangulate_midpoint(A_T_B, xa, xb)
    np.testing.assert_allclose(tri.points_a, PTS_A, atol=1e-12)
    np.testing.assert_allclose(tri.depth_a, za, atol=1e-12)
    np.testing.assert_allclose(tri.depth_b, zb, atol=1e-12)
    assert np.all(tri.in_front) and np.all(tri.parallax_rad > 0.1)


def test_dlt_exact_three_views_and_mask():
    c_T_a = make_pose(rpy_deg_to_matrix([-5, 5, 0]), [-0.1, 0.0, 0.02])
    views = np.stack([np.eye(4), inv_pose(A_T_B), c_T_a])
    xy = np.stack([project(transform_points(T, PTS_A))[0] for T in views])
    measured = np.ones((3, len(PTS_A)), dtype=bool)
    measured[1, :5] = False  # still two views
    measured[1:, 5] = False  # only one view: NaN
    X = triangulate_dlt(views, xy, measured)
    np.testing.assert_allclose(np.delete(X, 5, 0), np.delete(PTS_A, 5, 0), atol=1e-10)
    assert np.all(np.isnan(X[5]))


def test_depth_accuracy_with_noise():
    """1 px noise, ~0.16 m baseline at ~0.55 m: depth error ~ Z^2 sigma / (f b) = 2-3 mm."""
    errs = []
    for seed in range(20):
        xa, xb, _, zb = observe(A_T_B, 1.0, seed)
        errs.append(triangulate_midpoint(A_T_B, xa, xb).depth_b - zb)
    rms_mm = 1000 * np.sqrt(np.mean(np.square(errs)))
    print(f"triangulated depth rms error at 1 px: {rms_mm:.2f} mm")
    assert 0.5 < rms_mm < 6.0
    X = triangulate_dlt(np.stack([np.eye(4), inv_pose(A_T_B)]), np.stack(observe(A_T_B, 1.0)[:2]))
    assert 1000 * np.sqrt(np.mean((X[:, 2] - PTS_A[:, 2]) ** 2)) < 6.0


def test_parallel_rays_do_not_give_a_finite_wrong_depth():
    """Pure rotation: zero parallax, the depths are not finite (never a plausible wrong value)."""
    a_T_b = make_pose(rpy_deg_to_matrix([0, 0, 30]), [0.0, 0.0, 0.0])
    xa, xb, _, _ = observe(a_T_b)
    tri = triangulate_midpoint(a_T_b, xa, xb)
    assert np.all(tri.parallax_rad < 1e-6)
    assert not np.any(
        np.isfinite(tri.depth_b) & (np.abs(tri.depth_b) > 0) & (np.abs(tri.depth_b) < 100)
    )
