"""Two-view geometry: essential / homography / rotation recovery, cheirality, scale, degeneracy."""

from __future__ import annotations

import numpy as np
import pytest

from hybridvs.camera import project
from hybridvs.config import DEFAULT_TARGET_POINTS
from hybridvs.geometry import exp3, inv_pose, make_pose, rpy_deg_to_matrix, transform_points
from hybridvs.modelfree.accuracy import pose_errors
from hybridvs.modelfree.degeneracy import DegenerateGeometryError, planarity, rotation_fit
from hybridvs.modelfree.triangulate import triangulate_midpoint
from hybridvs.modelfree.twoview import (
    decompose_essential,
    essential_from_pose,
    essential_linear,
    essential_pose,
    homography_pose,
    relative_pose,
    sampson_distance,
    select_by_cheirality,
)

F = 1000.0
P6 = np.array(DEFAULT_TARGET_POINTS)
CD_T_O = make_pose(np.eye(3), [0.0, 0.0, 0.5])
GENERAL = [
    make_pose(rpy_deg_to_matrix([15, -20, 40]), [0.1, -0.05, 0.7]),
    make_pose(rpy_deg_to_matrix([5, 10, -60]), [-0.05, 0.05, 0.6]),
    make_pose(rpy_deg_to_matrix([-25, 10, 10]), [0.05, 0.0, 0.55]),
]


def views(c0_T_o, cd_T_o, points, noise_px=0.0, seed=0):
    """Normalized points in the initial and desired views, the truth c0_T_cd and depths."""
    rng = np.random.default_rng(seed)
    xa, _ = project(transform_points(c0_T_o, points))
    xb, zb = project(transform_points(cd_T_o, points))
    xa = xa + rng.normal(0.0, noise_px / F, xa.shape)
    xb = xb + rng.normal(0.0, noise_px / F, xb.shape)
    return xa, xb, c0_T_o @ inv_pose(cd_T_o), zb


@pytest.mark.parametrize("c0_T_o", GENERAL)
def test_essential_exact(c0_T_o):
    xa, xb, T, zb = views(c0_T_o, CD_T_O, P6)
    res = relative_pose(xa, xb, zb.mean(), F, 1.0)
    assert res.model == "essential"
    et, er = pose_errors(res.a_T_b, T)
    assert et < 1e-6 and er < 1e-6
    np.testing.assert_allclose(res.points_a, transform_points(c0_T_o, P6), atol=1e-9)
    np.testing.assert_allclose(res.depth_b, zb, atol=1e-9)
    assert res.sampson_rms_px < 1e-8


@pytest.mark.parametrize("noise_px", [0.5, 1.0])
def test_essential_noisy(noise_px):
    """Over 3 tasks x 10 seeds (6 points): measured median 5.3 mm / 0.57 deg at 0.5 px and
    10.6 mm / 1.14 deg at 1 px, worst 2x that; a wrong local minimum would be ~30 deg off."""
    et_all, er_all = [], []
    for c0_T_o in GENERAL:
        for seed in range(10):
            xa, xb, T, zb = views(c0_T_o, CD_T_O, P6, noise_px, seed)
            res = relative_pose(xa, xb, zb.mean(), F, max(1.0, 3 * noise_px), noise_px)
            et, er = pose_errors(res.a_T_b, T)
            et_all.append(et)
            er_all.append(er)
    et_all, er_all = np.array(et_all), np.array(er_all)
    print(
        f"noise {noise_px} px: median {np.median(et_all):.2f} mm {np.median(er_all):.3f} deg, "
        f"max {et_all.max():.2f} mm {er_all.max():.3f} deg"
    )
    assert np.median(et_all) < 13.0 * noise_px and np.median(er_all) < 1.4 * noise_px
    assert et_all.max() < 26.0 * noise_px and er_all.max() < 2.6 * noise_px


def test_linear_eight_point_exact():
    rng = np.random.default_rng(3)
    pts = rng.uniform([-0.2, -0.2, -0.1], [0.2, 0.2, 0.1], (12, 3))
    xa, xb, T, _ = views(GENERAL[0], CD_T_O, pts)
    E = essential_linear(xa, xb)
    E_true = essential_from_pose(T[:3, :3], T[:3, 3])
    E, E_true = E / np.linalg.norm(E), E_true / np.linalg.norm(E_true)
    assert min(np.abs(E - E_true).max(), np.abs(E + E_true).max()) < 1e-9
    assert np.abs(sampson_distance(E, xa, xb)).max() < 1e-12


def test_cheirality_selects_the_true_candidate():
    xa, xb, T, _ = views(GENERAL[1], CD_T_O, P6)
    E = essential_from_pose(T[:3, :3], T[:3, 3])
    cands = decompose_essential(E)
    counts = [int(triangulate_midpoint(make_pose(R, t), xa, xb).in_front.sum()) for R, t in cands]
    assert sorted(counts)[-1] == len(P6) and sorted(counts)[-2] < len(P6)  # unique winner
    R, t, n = select_by_cheirality(cands, xa, xb)
    assert n == len(P6)
    np.testing.assert_allclose(R, T[:3, :3], atol=1e-9)
    np.testing.assert_allclose(t, T[:3, 3] / np.linalg.norm(T[:3, 3]), atol=1e-9)


@pytest.mark.parametrize("rel_error", [-0.2, 0.1])
def test_scale_from_depth_prior(rel_error):
    """A prior off by e scales the translation and the structure by 1 + e; R is unchanged."""
    xa, xb, T, zb = views(GENERAL[0], CD_T_O, P6)
    res = relative_pose(xa, xb, zb.mean() * (1 + rel_error), F, 1.0)
    np.testing.assert_allclose(res.a_T_b[:3, 3], (1 + rel_error) * T[:3, 3], atol=1e-9)
    np.testing.assert_allclose(res.a_T_b[:3, :3], T[:3, :3], atol=1e-9)
    assert res.depth_b.mean() == pytest.approx(zb.mean() * (1 + rel_error), rel=1e-9)


def test_pure_rotation_detected_and_flagged():
    c0_T_o = make_pose(exp3([0.0, 0.0, np.pi / 4]), [0.0, 0.0, 0.5])  # the paper's task 1
    xa, xb, T, zb = views(c0_T_o, CD_T_O, P6, noise_px=0.5, seed=1)
    with pytest.raises(DegenerateGeometryError) as err:
        essential_pose(xa, xb, degenerate_rms=1.5 / F)
    assert err.value.kind == "pure_rotation"
    res = relative_pose(xa, xb, zb.mean(), F, 1.5, 0.5)
    assert res.model == "rotation" and not res.structure_observable
    np.testing.assert_array_equal(res.a_T_b[:3, 3], 0.0)
    _, er = pose_errors(res.a_T_b, T)
    assert er < 0.1
    R, rms = rotation_fit(xa, xb)
    assert rms * F < 1.5
    np.testing.assert_allclose(R, res.a_T_b[:3, :3], atol=1e-12)


def test_small_translation_is_pure_rotation_not_a_wrong_pose():
    """1 mm of baseline at 0.5 m is below the noise: flagged, never a random essential pose."""
    R = exp3([0.1, 0.0, 0.3])
    c0_T_o = make_pose(R, R @ [0.0, 0.0, 0.5] + [0.001, 0.0, 0.0])  # c0_t_cd = (1 mm, 0, 0)
    xa, xb, _, zb = views(c0_T_o, CD_T_O, P6, noise_px=1.0, seed=0)
    assert relative_pose(xa, xb, zb.mean(), F, 3.0, 1.0).model == "rotation"


def planar_points():
    g = np.linspace(-0.1, 0.1, 3)
    X, Y = np.meshgrid(g, g)
    return np.stack([X.ravel(), Y.ravel(), np.zeros(9)], axis=-1)


@pytest.mark.parametrize("noise_px", [0.0, 0.5])
def test_coplanar_detected_and_homography_used(noise_px):
    pts = planar_points()
    c0_T_o = make_pose(rpy_deg_to_matrix([10, -15, 30]), [0.08, -0.04, 0.6])
    cd_T_o = make_pose(rpy_deg_to_matrix([5, 5, 0]), [0.0, 0.0, 0.5])
    xa, xb, T, zb = views(c0_T_o, cd_T_o, pts, noise_px, seed=2)
    thr = max(1.0, 3 * noise_px)
    with pytest.raises(DegenerateGeometryError) as err:
        essential_pose(xa, xb, degenerate_rms=thr / F)
    assert err.value.kind == "coplanar"
    res = relative_pose(xa, xb, zb.mean(), F, thr, noise_px)
    assert res.model == "homography"
    et, er = pose_errors(res.a_T_b, T)
    print(f"homography, noise {noise_px} px: {et:.3f} mm {er:.4f} deg")
    assert et < 1e-3 + 20 * noise_px and er < 1e-4 + 2 * noise_px  # cv2 LM: ~1e-5 mm exact
    assert res.planarity < 1e-6 + 0.02 * noise_px


def test_homography_pose_normal():
    pts = planar_points()
    c0_T_o = make_pose(rpy_deg_to_matrix([0, 20, 0]), [0.1, 0.0, 0.6])
    xa, xb, T, _ = views(c0_T_o, CD_T_O, pts)
    R, t_d, n = homography_pose(xa, xb)
    np.testing.assert_allclose(R, T[:3, :3], atol=1e-6)
    np.testing.assert_allclose(n, [0.0, 0.0, 1.0], atol=1e-6)  # plane z = 0.5 in the desired view
    np.testing.assert_allclose(t_d, T[:3, 3] / 0.5, atol=1e-6)


@pytest.mark.parametrize("n", [3, 5])
def test_too_few_points(n):
    xa, xb, _, zb = views(GENERAL[0], CD_T_O, P6[:n])
    with pytest.raises(DegenerateGeometryError) as err:
        relative_pose(xa, xb, zb.mean(), F, 1.0)
    assert err.value.kind == "too_few_points"
    with pytest.raises(DegenerateGeometryError, match="too_few_points"):
        essential_pose(xa, xb)


def test_unmeasured_rows_are_ignored():
    xa, xb, T, zb = views(GENERAL[0], CD_T_O, np.vstack([P6, planar_points()[:3] + 0.01]))
    xa[2] = np.nan
    res = relative_pose(xa, xb, zb[np.isfinite(xa[:, 0])].mean(), F, 1.0)
    assert np.all(np.isnan(res.points_a[2])) and np.all(np.isfinite(np.delete(res.points_a, 2, 0)))
    assert pose_errors(res.a_T_b, T)[0] < 1e-6


def test_default_target_is_not_planar():
    assert planarity(P6) > 0.2
