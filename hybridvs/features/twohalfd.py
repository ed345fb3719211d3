"""2 1/2 D visual servoing features (Malis, Chaumette & Boudet 1999).

For one reference point ``k`` with current ``(x, y, Z)`` and desired ``(x*, y*, Z*)``::

    s = [x, y, log(Z / Z*), theta_u(cd_R_c)],   s* = [x*, y*, 0, 0, 0, 0]
    L = [[Lx], [Ly], [0, 0, -1/Z, -y, x, 0], [0, L_w]]

as in ViSP's ``vpFeaturePoint`` + ``vpFeatureDepth`` + ``vpFeatureThetaU(cdRc)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hybridvs.features.points import point_interaction
from hybridvs.geometry import log3, log3_jacobian

FloatArray = NDArray[np.float64]


def twohalfd_features(
    xy: ArrayLike, Z: ArrayLike, Z_star: ArrayLike, cd_R_c: ArrayLike
) -> FloatArray:
    """Feature vector ``[x, y, log(Z/Z*), theta_u(cd_R_c)]`` of shape ``(..., 6)``.

    Args:
        xy: Reference point, ``(..., 2)`` normalized.
        Z: Its current depth ``(...)``.
        Z_star: Its desired depth ``(...)``.
        cd_R_c: Rotation from current to desired camera frame ``(..., 3, 3)``.
    """
    xy = np.asarray(xy, dtype=float)
    logz = np.log(np.asarray(Z, dtype=float) / np.asarray(Z_star, dtype=float))
    return np.concatenate([xy, logz[..., None], log3(cd_R_c)], axis=-1)


def twohalfd_interaction(xy: ArrayLike, Z: ArrayLike, cd_R_c: ArrayLike) -> FloatArray:
    """Interaction matrix ``(..., 6, 6)`` of :func:`twohalfd_features`."""
    xy = np.asarray(xy, dtype=float)
    Z = np.asarray(Z, dtype=float)
    x = xy[..., 0]
    y = xy[..., 1]
    L = np.zeros((*x.shape, 6, 6))
    L[..., :2, :] = point_interaction(xy[..., None, :], Z[..., None])
    L[..., 2, 2] = -1.0 / Z
    L[..., 2, 3] = -y
    L[..., 2, 4] = x
    L[..., 3:, 3:] = log3_jacobian(cd_R_c)
    return L
