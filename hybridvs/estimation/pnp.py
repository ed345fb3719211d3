"""Model-based pose of the target from image points (Perspective-n-Point).

Given the target's model points ``P_o`` (N, 3) and their measured pixels ``uv`` (N, 2), find
``c_T_o`` minimising the reprojection error ``sum_k |pi(K c_T_o P_k) - uv_k|^2``. OpenCV's SQPnP
gives a global initial solution (or the previous estimate is used as the initial guess), then
Levenberg-Marquardt refines it.
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from hybridvs.camera import Intrinsics
from hybridvs.geometry import exp3, log3, make_pose

FloatArray = NDArray[np.float64]

#: Fewest points for which the pose is estimated (SQPnP accepts 3, but 4 removes the
#: ambiguity of P3P in general position).
MIN_PNP_POINTS = 4


def estimate_pose(
    uv_px: FloatArray,
    measured: NDArray[np.bool_],
    points_o: FloatArray,
    intrinsics: Intrinsics,
    guess_c_T_o: FloatArray | None = None,
) -> FloatArray:
    """Estimate ``c_T_o`` from the measured points of one view.

    Args:
        uv_px: Pixel coordinates ``(N, 2)`` (rows of unmeasured points are ignored).
        measured: ``(N,)`` mask of measured points.
        points_o: Model points ``(N, 3)`` in the target frame.
        intrinsics: Camera intrinsics (no distortion).
        guess_c_T_o: Optional initial guess (e.g. the previous estimate).

    Returns:
        ``(4, 4)`` pose; all-NaN when fewer than :data:`MIN_PNP_POINTS` points are measured or
        the solver fails.
    """
    nan = np.full((4, 4), np.nan)
    idx = np.flatnonzero(measured)
    if len(idx) < MIN_PNP_POINTS:
        return nan
    obj = np.ascontiguousarray(points_o[idx], dtype=np.float64)
    img = np.ascontiguousarray(uv_px[idx], dtype=np.float64)
    K = intrinsics.K
    if guess_c_T_o is not None and np.all(np.isfinite(guess_c_T_o)):
        rvec = log3(guess_c_T_o[:3, :3]).reshape(3, 1)
        tvec = guess_c_T_o[:3, 3].reshape(3, 1).copy()
    else:
        ok, rvec, tvec = cv2.solvePnP(obj, img, K, None, flags=cv2.SOLVEPNP_SQPNP)
        if not ok:
            return nan
    rvec, tvec = cv2.solvePnPRefineLM(obj, img, K, None, rvec, tvec)
    T = make_pose(exp3(rvec.ravel()), tvec.ravel())
    if not np.all(np.isfinite(T)):
        return nan
    return T
