"""Image-point features ``s = [x1, y1, ..., xN, yN]`` in normalized coordinates.

The interaction matrix of one point (Chaumette & Hutchinson 2006, eq. (11); the paper's
eq. (18)) is::

    Lx = [-1/Z,    0, x/Z,     x*y, -(1+x^2),  y]
    Ly = [   0, -1/Z, y/Z,  1+y^2,     -x*y, -x]

so that ``d[x, y]/dt = [Lx; Ly] @ v`` for the camera twist ``v`` in the camera frame.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def point_features(xy: ArrayLike) -> FloatArray:
    """Flatten points ``(..., N, 2)`` into the feature vector ``(..., 2N)``."""
    xy = np.asarray(xy, dtype=float)
    return xy.reshape(*xy.shape[:-2], -1)


def point_interaction(xy: ArrayLike, Z: ArrayLike) -> FloatArray:
    """Stacked interaction matrix of N image points.

    Args:
        xy: Normalized coordinates ``(..., N, 2)``.
        Z: Depths ``(..., N)`` (broadcastable), in metres, positive in front of the camera.

    Returns:
        ``L`` of shape ``(..., 2N, 6)``; rows ``2k, 2k+1`` belong to point ``k``.
    """
    xy = np.asarray(xy, dtype=float)
    x = xy[..., 0]
    y = xy[..., 1]
    iz = 1.0 / np.asarray(Z, dtype=float)
    xy_ = x * y
    L = np.zeros((*x.shape, 2, 6))  # (..., N, 2, 6)
    L[..., 0, 0] = -iz
    L[..., 0, 2] = x * iz
    L[..., 0, 3] = xy_
    L[..., 0, 4] = -1.0 - x * x
    L[..., 0, 5] = y
    L[..., 1, 1] = -iz
    L[..., 1, 2] = y * iz
    L[..., 1, 3] = 1.0 + y * y
    L[..., 1, 4] = -xy_
    L[..., 1, 5] = -x
    return L.reshape(*x.shape[:-1], -1, 6)
