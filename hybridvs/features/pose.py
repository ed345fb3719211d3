"""Pose (3D) features and their interaction matrices.

Model-based PBVS / hybrid pose feature (ViSP ``vpFeatureTranslation::cdMc`` and
``vpFeatureThetaU::cdRc``)::

    s = [cd_t_c, theta_u(cd_R_c)],   s* = 0,
    L = [[cd_R_c, 0], [0, L_w]],
    L_w = I + (theta/2) [u]x + (1 - sinc(theta) / sinc^2(theta/2)) [u]x^2.

Alternative translation feature ``s_t = c_t_o`` (target origin in the camera frame, ViSP
``vpFeatureTranslation::cMo``), desired ``cd_t_o``, with ``L_t = [-I, [c_t_o]x]``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hybridvs.geometry import exp3, log3, log3_jacobian, skew

FloatArray = NDArray[np.float64]


def thetau_interaction(theta_u: ArrayLike) -> FloatArray:
    """``L_w`` with ``d(theta_u(cd_R_c))/dt = L_w @ omega`` (omega in the current frame).

    ``L_w = I + (theta/2) [u]x + (1 - sinc(theta) / sinc^2(theta/2)) [u]x^2`` is the Jacobian
    of the SO(3) logarithm at ``cd_R_c = exp3(theta_u)`` (:func:`~hybridvs.geometry.log3_jacobian`,
    whose series cover small angles).

    Args:
        theta_u: Theta-u vectors of ``cd_R_c``, shape ``(..., 3)``.

    Returns:
        ``(..., 3, 3)`` matrices. ``L_w @ theta_u = theta_u`` (so a PBVS rotation command is
        ``omega = -lambda * theta_u``).
    """
    return log3_jacobian(exp3(theta_u))


def pose_features_cdc(cd_T_c: ArrayLike) -> FloatArray:
    """``s = [cd_t_c, theta_u(cd_R_c)]`` of shape ``(..., 6)`` (desired value 0)."""
    T = np.asarray(cd_T_c, dtype=float)
    return np.concatenate([T[..., :3, 3], log3(T[..., :3, :3])], axis=-1)


def pose_interaction_cdc(cd_T_c: ArrayLike) -> FloatArray:
    """``L = [[cd_R_c, 0], [0, L_w]]`` of shape ``(..., 6, 6)`` (paper eq. (17)).

    Args:
        cd_T_c: Current camera pose in the desired camera frame ``(..., 4, 4)``.
    """
    T = np.asarray(cd_T_c, dtype=float)
    L = np.zeros((*T.shape[:-2], 6, 6))
    L[..., :3, :3] = T[..., :3, :3]
    L[..., 3:, 3:] = log3_jacobian(T[..., :3, :3])
    return L


def translation_cto_interaction(c_t_o: ArrayLike) -> FloatArray:
    """``L_t = [-I, [c_t_o]x]`` of shape ``(..., 3, 6)`` for the feature ``s_t = c_t_o``."""
    t = np.asarray(c_t_o, dtype=float)
    L = np.zeros((*t.shape[:-1], 3, 6))
    L[..., :3, :3] = -np.eye(3)
    L[..., :3, 3:] = skew(t)
    return L
