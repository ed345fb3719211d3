"""Every interaction matrix against finite differences of its feature along each twist axis.

For a camera twist ``v`` held for ``eps``, the camera moves to ``c' = c exp6(eps v)`` so the
target pose in the new camera frame is ``c'_T_o = exp6(eps v)^-1 c_T_o``; ``ds/dt ~ (s' - s)/eps``
must equal ``L v`` column by column.
"""

import numpy as np
import pytest

from hybridvs.camera import project
from hybridvs.config import DEFAULT_TARGET_POINTS
from hybridvs.features import (
    point_features,
    point_interaction,
    pose_features_cdc,
    pose_interaction_cdc,
    thetau_interaction,
    translation_cto_interaction,
    twohalfd_features,
    twohalfd_interaction,
)
from hybridvs.geometry import exp6, inv_pose, log3, pose_from_vector, transform_points

EPS = 1e-6
P = np.array(DEFAULT_TARGET_POINTS)
CD_T_O = pose_from_vector([0.02, -0.01, 0.6, 0.1, -0.05, 0.2])
POSES = [
    pose_from_vector([0.05, -0.03, 0.7, 0.2, -0.3, 0.785]),
    pose_from_vector([-0.1, 0.02, 0.9, -0.5, 0.4, -2.5]),
    pose_from_vector([0.0, 0.0, 0.6, 0.0, 0.0, 3.0]),
]


def moved(c_T_o, i, eps=EPS):
    v = np.zeros(6)
    v[i] = 1.0
    return inv_pose(exp6(v * eps)) @ c_T_o


def numeric_jacobian(feature, c_T_o):
    cols = []
    for i in range(6):
        plus = feature(moved(c_T_o, i, EPS))
        minus = feature(moved(c_T_o, i, -EPS))
        cols.append((plus - minus) / (2 * EPS))
    return np.stack(cols, axis=-1)


def points_of(c_T_o):
    xy, Z = project(transform_points(c_T_o, P))
    return xy, Z


@pytest.mark.parametrize("c_T_o", POSES)
def test_point_interaction(c_T_o):
    xy, Z = points_of(c_T_o)
    num = numeric_jacobian(lambda T: point_features(points_of(T)[0]), c_T_o)
    np.testing.assert_allclose(point_interaction(xy, Z), num, atol=1e-6)


@pytest.mark.parametrize("c_T_o", POSES)
def test_pose_cdc_interaction(c_T_o):
    def s(T):
        return pose_features_cdc(CD_T_O @ inv_pose(T))

    num = numeric_jacobian(s, c_T_o)
    np.testing.assert_allclose(pose_interaction_cdc(CD_T_O @ inv_pose(c_T_o)), num, atol=1e-6)


def test_thetau_interaction_sign_and_fixed_point():
    """The ``+theta/2`` sign is the right one: the opposite sign fails the FD check."""
    c_T_o = POSES[0]
    num = numeric_jacobian(lambda T: log3((CD_T_O @ inv_pose(T))[:3, :3]), c_T_o)[:, 3:]
    tu = log3((CD_T_O @ inv_pose(c_T_o))[:3, :3])
    Lw = thetau_interaction(tu)
    np.testing.assert_allclose(Lw, num, atol=1e-6)
    wrong = Lw.T  # the -theta/2 variant: same symmetric part, skew term flipped
    assert np.abs(wrong - num).max() > 1e-2
    np.testing.assert_allclose(Lw @ tu, tu, atol=1e-12)


@pytest.mark.parametrize("c_T_o", POSES)
def test_translation_cto_interaction(c_T_o):
    num = numeric_jacobian(lambda T: T[:3, 3], c_T_o)
    np.testing.assert_allclose(translation_cto_interaction(c_T_o[:3, 3]), num, atol=1e-6)


@pytest.mark.parametrize("c_T_o", POSES)
@pytest.mark.parametrize("k", [0, 4])
def test_twohalfd_interaction(c_T_o, k):
    Z_star = points_of(CD_T_O)[1][k]

    def s(T):
        xy, Z = points_of(T)
        return twohalfd_features(xy[k], Z[k], Z_star, (CD_T_O @ inv_pose(T))[:3, :3])

    xy, Z = points_of(c_T_o)
    L = twohalfd_interaction(xy[k], Z[k], (CD_T_O @ inv_pose(c_T_o))[:3, :3])
    np.testing.assert_allclose(L, numeric_jacobian(s, c_T_o), atol=1e-6)


def test_batched_interaction_equals_loop():
    Ts = np.stack(POSES)
    xy, Z = points_of(Ts)
    L = point_interaction(xy, Z)
    for b in range(len(POSES)):
        np.testing.assert_allclose(L[b], point_interaction(xy[b], Z[b]), atol=0)


@pytest.mark.parametrize("angle", [0.0, 1e-7, 9.99e-4, 1.001e-3, 1e-2])
def test_thetau_interaction_small_angles(angle):
    """Series and closed form agree across the 1e-3 rad switch and match finite differences."""
    tu = np.array([0.6, -0.48, 0.64]) * angle
    cd_T_c = pose_from_vector([0.01, 0.02, -0.03, *tu])
    c_T_o = inv_pose(cd_T_c) @ CD_T_O
    num = numeric_jacobian(lambda T: log3((CD_T_O @ inv_pose(T))[:3, :3]), c_T_o)[:, 3:]
    np.testing.assert_allclose(thetau_interaction(tu), num, atol=1e-6)
    batch = thetau_interaction(np.stack([tu, tu * 1e3 if angle else tu]))
    np.testing.assert_allclose(batch[0], thetau_interaction(tu), atol=1e-15)
