"""Accuracy of pose estimates against the ground truth (batched, for reports and tests)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hybridvs.geometry import inv_pose, log3

FloatArray = NDArray[np.float64]


def pose_errors(T_est: ArrayLike, T_true: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Translation error (mm) and rotation error (deg) of ``T_est`` w.r.t. ``T_true``.

    ``e_t = 1000 |t_est - t_true|`` and ``e_R = |theta_u(R_true^T R_est)|`` in degrees, for poses
    of the same frames (e.g. ``c0_T_c``). NaN where the estimate is missing.

    Args:
        T_est, T_true: Poses ``(..., 4, 4)``.

    Returns:
        ``(translation_error_mm (...), rotation_error_deg (...))``.
    """
    A = np.asarray(T_est, dtype=float)
    B = np.asarray(T_true, dtype=float)
    et = 1000.0 * np.linalg.norm(A[..., :3, 3] - B[..., :3, 3], axis=-1)
    finite = np.all(np.isfinite(A), axis=(-2, -1))
    Rrel = (
        np.swapaxes(B[..., :3, :3], -1, -2) @ np.where(finite[..., None, None], A, 0.0)[..., :3, :3]
    )
    Rrel = np.where(finite[..., None, None], Rrel, np.eye(3))
    er = np.rad2deg(np.linalg.norm(log3(Rrel), axis=-1))
    return np.where(finite, et, np.nan), np.where(finite, er, np.nan)


def relative_to_initial(w_T_c0: ArrayLike, w_T_c: ArrayLike) -> FloatArray:
    """Ground-truth ``c0_T_c = w_T_c0^-1 w_T_c`` (e.g. from ``Observation.true_w_T_c``)."""
    return inv_pose(np.asarray(w_T_c0, dtype=float)) @ np.asarray(w_T_c, dtype=float)
