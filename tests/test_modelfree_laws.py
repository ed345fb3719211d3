"""Model-free 5D laws: Jacobian by finite differences, missing estimates, closed loops on the
ideal camera with the full estimation layer (observe -> estimator.update -> law -> apply)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hybridvs.backends.ideal import IdealCamera
from hybridvs.camera import Intrinsics
from hybridvs.config import DEFAULT_TARGET_POINTS, LawConfig
from hybridvs.geometry import exp3, exp6, inv_pose, make_pose, rpy_deg_to_matrix
from hybridvs.laws import modelfree as mf
from hybridvs.laws.base import Goal, Measurement
from hybridvs.modelfree.accuracy import pose_errors, relative_to_initial
from hybridvs.modelfree.config import ModelFreeConfig
from hybridvs.modelfree.estimator import ModelFreeEstimator

K = Intrinsics.from_focal(1000.0, 640, 480)
P = np.array(DEFAULT_TARGET_POINTS)
DT = 0.04
CD_T_O = make_pose(np.eye(3), [0.0, 0.0, 0.5])
ROTATION_TASK = make_pose(exp3([0.0, 0.0, np.pi / 4]), [0.0, 0.0, 0.5])
GENERAL_TASK = make_pose(rpy_deg_to_matrix([15, -20, 40]), [0.1, -0.05, 0.7])


@pytest.mark.parametrize("rotation_error", ["paper", "geodesic"])
def test_pose_jacobian_by_finite_differences(rotation_error):
    """de_p/dt = J_p v for the body twist v: e_p(c0_T_c exp6(h v)) - e_p(c0_T_c) ~ h J_p v."""
    c0_T_c = make_pose(rpy_deg_to_matrix([30, -50, 100]), [0.1, 0.2, -0.3])[None]
    c0_T_cd = make_pose(rpy_deg_to_matrix([-10, 20, 60]), [0.3, -0.1, 0.1])[None]
    _, J, _ = mf.model_free_pose_error(c0_T_c, c0_T_cd, rotation_error)
    h = 1e-6
    for i in range(6):
        v = np.zeros(6)
        v[i] = 1.0
        ep, _, _ = mf.model_free_pose_error(c0_T_c @ exp6(h * v), c0_T_cd, rotation_error)
        em, _, _ = mf.model_free_pose_error(c0_T_c @ exp6(-h * v), c0_T_cd, rotation_error)
        np.testing.assert_allclose((ep - em)[0] / (2 * h), J[0] @ v, atol=1e-7)


@pytest.mark.parametrize("rotation_error", ["paper", "geodesic"])
def test_desired_jacobian_is_the_jacobian_at_the_desired_pose(rotation_error):
    c0_T_cd = make_pose(rpy_deg_to_matrix([-10, 20, 60]), [0.3, -0.1, 0.1])[None]
    c0_T_c = make_pose(rpy_deg_to_matrix([30, -50, 100]), [0.1, 0.2, -0.3])[None]
    e, J_at_cd, _ = mf.model_free_pose_error(c0_T_cd, c0_T_cd, rotation_error)
    _, _, J_star = mf.model_free_pose_error(c0_T_c, c0_T_cd, rotation_error)
    np.testing.assert_allclose(e, 0.0, atol=1e-12)
    np.testing.assert_allclose(J_star, J_at_cd, atol=1e-12)


def test_missing_estimates_give_ok_false():
    B, n = 3, len(P)
    xy = np.zeros((B, n, 2))
    meas = Measurement(
        xy=xy,
        measured=np.ones((B, n), bool),
        depth=np.full((B, n), 0.5),
        c_T_o=np.full((B, 4, 4), np.nan),
        c0_T_c=np.stack([np.eye(4)] * B),
    )
    meas.c0_T_c[1] = np.nan
    goal = Goal(
        xy=xy + 0.01,
        depth=np.full((B, n), 0.5),
        cd_T_o=np.stack([CD_T_O] * B),
        c0_T_cd=np.stack([make_pose(np.eye(3), [0.0, 0.0, 0.1])] * B),
    )
    goal.c0_T_cd[2] = np.nan
    for cls in (
        mf.JTCModelFree,
        mf.JPCModelFree,
        mf.TMJCModelFree,
        mf.PMJCModelFree,
        mf.PBVSModelFree,
    ):
        out = cls(LawConfig()).compute(meas, goal)
        np.testing.assert_array_equal(out.ok, [True, False, False])
        assert np.all(out.twist[1:] == 0.0) and np.any(out.twist[0] != 0.0)
    meas.c0_T_c = None
    assert not np.any(mf.JPCModelFree(LawConfig()).compute(meas, goal).ok)


def closed_loop(c0_T_o, law, cfg=None, noise_px=0.0, iterations=600, seed=0):
    """Run the model-free loop; return a dict of measured figures."""
    cfg = cfg or ModelFreeConfig()
    cam = IdealCamera(K, P, c0_T_o[None], pixel_std_px=noise_px, seeds=np.array([seed]))
    true_goal = Goal.from_pose(CD_T_O[None], P)
    est = ModelFreeEstimator(cfg, K, 1, [seed], noise_px)
    obs = cam.observe()
    w_T_c0 = obs.true_w_T_c.copy()
    c0_T_cd = est.init(obs.measurement.xy, true_goal.xy, true_goal.depth.mean(axis=1))
    # A new Goal (its desired interaction matrix is cached): estimated desired depths and pose.
    goal = dataclasses.replace(true_goal, depth=est.desired_depth, c0_T_cd=c0_T_cd)
    twist = None
    dist, est_err, px_err = [], [], []
    for _ in range(iterations):
        obs = cam.observe()
        m = obs.measurement
        e = est.update(m.xy, m.measured, DT, twist=twist)
        m.c0_T_c, m.depth = e.c0_T_c, e.depth
        out = law.compute(m, goal)
        assert out.ok[0]
        twist = out.twist
        dist.append(np.linalg.norm(obs.true_w_T_c[0, :3, 3]))
        est_err.append(
            [x[0] for x in pose_errors(e.c0_T_c, relative_to_initial(w_T_c0, obs.true_w_T_c))]
        )
        px_err.append(
            np.sqrt(np.mean(np.sum((obs.true_uv_px[0] - K.to_pixels(goal.xy[0])) ** 2, -1)))
        )
        if px_err[-1] < 0.1:
            break
        cam.apply(twist, DT)
    dist = np.array(dist)
    final_pose_err = pose_errors(inv_pose(cam.w_T_c[0]), CD_T_O)
    return {
        "iterations": len(dist),
        "px": px_err[-1],
        "retreat_mm": 1000 * (dist.max() - max(dist[0], dist[-1])),
        "est_max_mm": float(np.max(np.array(est_err)[:, 0])),
        "est_max_deg": float(np.max(np.array(est_err)[:, 1])),
        "final_mm": float(final_pose_err[0]),
        "final_deg": float(final_pose_err[1]),
        "model": est.two_view[0].model,
    }


def test_jpc_mf_rotation_task_converges():
    """The paper's task 1 (pi/4 about the optical axis, target 0.5 m ahead, f = 1000 px,
    dt = 0.04 s, gain 0.5). Measured: 375 iterations, retreat 22.0 mm (the model-based JPC
    retreats 22.0 mm too: the two pose errors coincide for a pure rotation)."""
    r = closed_loop(ROTATION_TASK, mf.JPCModelFree(LawConfig(name="jpc")))
    print("jpc-mf rotation task:", r)
    assert r["model"] == "rotation"
    assert r["px"] < 0.1 and r["iterations"] < 420
    assert 15.0 < r["retreat_mm"] < 30.0
    assert r["est_max_mm"] < 0.5 and r["final_mm"] < 0.2


def test_pbvs_mf_rotation_task_has_no_retreat():
    r = closed_loop(ROTATION_TASK, mf.PBVSModelFree(LawConfig(name="pbvs")))
    assert r["px"] < 0.1 and r["retreat_mm"] < 1e-3


@pytest.mark.parametrize("rotation_error", ["paper", "geodesic"])
def test_jpc_mf_general_task_converges(rotation_error):
    r = closed_loop(GENERAL_TASK, mf.JPCModelFree(LawConfig(name="jpc"), rotation_error))
    print(f"jpc-mf ({rotation_error}) general task:", r)
    assert r["model"] == "essential"
    assert r["px"] < 0.1 and r["final_mm"] < 0.2 and r["final_deg"] < 0.05
    assert r["retreat_mm"] < 1.0


@pytest.mark.parametrize("cls", [mf.PMJCModelFree, mf.TMJCModelFree, mf.PBVSModelFree])
def test_other_model_free_laws_converge(cls):
    r = closed_loop(GENERAL_TASK, cls(LawConfig()), iterations=1500)
    assert r["px"] < 0.1, r


@pytest.mark.slow
def test_jpc_mf_with_noise_and_faults():
    """0.5 px pixel noise and noisy odometry (3 mm/s, 3 mrad/s) on both tasks; on the general
    task also a 2 mm/s odometry bias and a 5 % scale-prior error. The camera reaches the desired
    image to about a pixel.

    Known limit (measured, not asserted): on the rotation task (no parallax, structure
    unobservable) adding the bias and the scale error, or raising the odometry noise to
    10 mm/s + 10 mrad/s, makes the EKF structure scale collapse (depths shrink) and the
    estimate drift by 3-9 deg; the loop then stalls 10-50 px from the goal.
    """
    small = ModelFreeConfig(odometry_linear_std_m_s=0.003, odometry_angular_std_rad_s=0.003)
    faults = dataclasses.replace(
        small, odometry_linear_bias_m_s=(0.002, 0.0, 0.0), scale_prior_rel_error=0.05
    )
    for task, cfg in ((ROTATION_TASK, small), (GENERAL_TASK, faults)):
        r = closed_loop(task, mf.JPCModelFree(LawConfig(name="jpc")), cfg, 0.5, iterations=500)
        print("jpc-mf noisy:", r)
        assert r["px"] < 2.0 and r["est_max_mm"] < 10.0 and r["est_max_deg"] < 0.5
