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

from hybridvs.geometry import log3, sinc_nonneg, skew

FloatArray = NDArray[np.float64]
_I3 = np.eye(3)


def thetau_interaction(theta_u: ArrayLike) -> FloatArray:
    """``L_w`` with ``d(theta_u(cd_R_c))/dt = L_w @ omega`` (omega in the current frame).

    Args:
        theta_u: Theta-u vectors of ``cd_R_c``, shape ``(..., 3)``.

    Returns:
        ``(..., 3, 3)`` matrices. ``L_w @ theta_u = theta_u`` (so a PBVS rotation command is
        ``omega = -lambda * theta_u``).
    """
    w = np.asarray(theta_u, dtype=float)
    t2 = (w * w).sum(axis=-1)[..., None, None]
    theta = np.sqrt(t2)
    K = skew(w)  # theta [u]x
    # With K = theta [u]x: L_w = I + K / 2 + d K^2, d = (1 - sinc(t) / sinc^2(t/2)) / t^2,
    # whose series is 1/12 + t^2/720 (used below 1e-3 rad, where the formula cancels).
    if theta.min(initial=1.0) > 1e-3:
        h = sinc_nonneg(0.5 * theta)
        d = (1.0 - sinc_nonneg(theta) / (h * h)) / t2
    else:
        # Same arithmetic as the branch above wherever theta >= 1e-3, so a task's value does
        # not depend on the other tasks of its batch.
        ts = np.maximum(theta, 1e-3)
        h = sinc_nonneg(0.5 * ts)
        d_formula = (1.0 - sinc_nonneg(ts) / (h * h)) / np.maximum(t2, 1e-6)
        d = np.where(theta < 1e-3, 1.0 / 12.0 + t2 / 720.0, d_formula)
    return _I3 + 0.5 * K + d * (K @ K)


def pose_features_cdc(cd_T_c: ArrayLike) -> FloatArray:
    """``s = [cd_t_c, theta_u(cd_R_c)]`` of shape ``(..., 6)`` (desired value 0)."""
    T = np.asarray(cd_T_c, dtype=float)
    return np.concatenate([T[..., :3, 3], log3(T[..., :3, :3])], axis=-1)


def pose_interaction_cdc(cd_T_c: ArrayLike, theta_u: ArrayLike | None = None) -> FloatArray:
    """``L = [[cd_R_c, 0], [0, L_w]]`` of shape ``(..., 6, 6)`` (paper eq. (17)).

    Args:
        cd_T_c: Current camera pose in the desired camera frame ``(..., 4, 4)``.
        theta_u: ``theta_u(cd_R_c)`` if already computed (saves a logarithm).
    """
    T = np.asarray(cd_T_c, dtype=float)
    tu = log3(T[..., :3, :3]) if theta_u is None else theta_u
    L = np.zeros((*T.shape[:-2], 6, 6))
    L[..., :3, :3] = T[..., :3, :3]
    L[..., 3:, 3:] = thetau_interaction(tu)
    return L


def translation_cto_interaction(c_t_o: ArrayLike) -> FloatArray:
    """``L_t = [-I, [c_t_o]x]`` of shape ``(..., 3, 6)`` for the feature ``s_t = c_t_o``."""
    t = np.asarray(c_t_o, dtype=float)
    L = np.zeros((*t.shape[:-1], 3, 6))
    L[..., :3, :3] = -np.eye(3)
    L[..., :3, 3:] = skew(t)
    return L
