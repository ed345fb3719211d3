"""SE(3)/SO(3) helpers against Pinocchio's reference implementation."""

import numpy as np
import pinocchio as pin
import pytest

from hybridvs import geometry as g
from hybridvs.errors import GeometryError

RNG = np.random.default_rng(1)


def random_thetau(n, max_angle=np.pi):
    axis = RNG.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    return axis * RNG.uniform(0, max_angle, size=(n, 1))


def test_exp3_log3_match_pinocchio():
    for w in random_thetau(200, 3.1):
        R = g.exp3(w)
        np.testing.assert_allclose(R, pin.exp3(w), atol=1e-12)
        np.testing.assert_allclose(g.log3(R), pin.log3(R), atol=1e-10)


def test_log3_small_and_near_pi():
    for angle in (0.0, 1e-9, 1e-5, np.pi - 1e-3, np.pi - 1e-7, np.pi):
        for w in random_thetau(20):
            w = w / np.linalg.norm(w) * angle
            R = g.exp3(w)
            back = g.exp3(g.log3(R))
            np.testing.assert_allclose(back, R, atol=1e-9)
            assert np.linalg.norm(g.log3(R)) == pytest.approx(angle, abs=1e-8)


def test_exp6_log6_match_pinocchio():
    xi = np.concatenate([RNG.normal(size=(100, 3)), random_thetau(100, 3.0)], axis=1)
    T = g.exp6(xi)
    for k in range(len(xi)):
        np.testing.assert_allclose(T[k], pin.exp6(pin.Motion(xi[k])).homogeneous, atol=1e-12)
    np.testing.assert_allclose(g.log6(T), xi, atol=1e-9)


def test_batched_shapes_and_inverse():
    T = g.exp6(RNG.normal(size=(4, 5, 6)))
    assert T.shape == (4, 5, 4, 4)
    np.testing.assert_allclose(T @ g.inv_pose(T), np.broadcast_to(np.eye(4), T.shape), atol=1e-12)
    p = RNG.normal(size=(4, 5, 7, 3))
    q = g.transform_points(T, p)
    np.testing.assert_allclose(g.transform_points(g.inv_pose(T), q), p, atol=1e-12)


def test_pose_vector_round_trip():
    v = np.concatenate([RNG.normal(size=(50, 3)), random_thetau(50, 3.0)], axis=1)
    np.testing.assert_allclose(g.pose_to_vector(g.pose_from_vector(v)), v, atol=1e-10)


def test_rpy_matches_pinocchio():
    rpy = RNG.uniform(-170, 170, size=(50, 3))
    for a in rpy:
        np.testing.assert_allclose(
            g.rpy_deg_to_matrix(a), pin.rpy.rpyToMatrix(np.deg2rad(a)), atol=1e-12
        )


def test_check_rotation_rejects_non_rotations():
    g.check_rotation(g.exp3([0.1, 0.2, 0.3]))
    with pytest.raises(GeometryError):
        g.check_rotation(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(GeometryError):
        g.check_rotation(np.eye(3) * 1.01)
