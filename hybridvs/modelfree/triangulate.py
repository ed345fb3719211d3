"""Triangulation of calibrated image points from known relative poses (batched over points).

Two views ``a`` and ``b`` with ``a_T_b = (R, t)`` (``p_a = R p_b + t``) observe a point along the
rays ``p_a = la * m_a`` and ``p_a = lb * R m_b + t`` with ``m = [x, y, 1]``. The *midpoint*
method solves the 2x2 least squares ``[m_a, -R m_b] [la, lb]^T = t`` and returns the midpoint of
the two closest ray points; the *DLT* stacks, for each view ``i`` with ``i_T_a = [A_i | b_i]``,
the two rows ``x_i (r3 . P) - (r1 . P) = 0``, ``y_i (r3 . P) - (r2 . P) = 0`` of the projection
``P_i = [A_i | b_i]`` on homogeneous ``P`` and takes the smallest right singular vector.

The depth accuracy is governed by the parallax angle ``alpha`` between the two rays:
``sigma_Z / Z ~ sigma_x * Z / baseline ~ sigma_x / alpha``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


def homogeneous(xy: ArrayLike) -> FloatArray:
    """``[x, y] -> [x, y, 1]`` for arrays ``(..., 2)``."""
    xy = np.asarray(xy, dtype=float)
    return np.concatenate([xy, np.ones((*xy.shape[:-1], 1))], axis=-1)


@dataclass(frozen=True)
class Triangulation:
    """Result of a two-view triangulation of ``N`` points.

    Attributes:
        points_a: Points in frame ``a`` ``(N, 3)``.
        depth_a: Depths in view ``a`` ``(N,)``.
        depth_b: Depths in view ``b`` ``(N,)``.
        parallax_rad: Angle between the two rays of each point ``(N,)``.
    """

    points_a: FloatArray
    depth_a: FloatArray
    depth_b: FloatArray
    parallax_rad: FloatArray

    @property
    def in_front(self) -> BoolArray:
        """``(N,)`` cheirality: the point is in front of both cameras."""
        return (self.depth_a > 0) & (self.depth_b > 0)


def triangulate_midpoint(a_T_b: ArrayLike, xy_a: ArrayLike, xy_b: ArrayLike) -> Triangulation:
    """Midpoint triangulation of ``N`` correspondences between views ``a`` and ``b``.

    Args:
        a_T_b: Pose of view ``b`` in view ``a`` ``(4, 4)``.
        xy_a: Normalized points in view ``a`` ``(N, 2)``.
        xy_b: Normalized points in view ``b`` ``(N, 2)``.

    Returns:
        The :class:`Triangulation`. Rays that are (numerically) parallel give ``inf``/``NaN``
        depths rather than a wrong finite value.
    """
    T = np.asarray(a_T_b, dtype=float)
    R, t = T[:3, :3], T[:3, 3]
    ma = homogeneous(xy_a)
    mb = homogeneous(xy_b) @ R.T  # R m_b, in frame a
    # Normal equations of [ma, -mb] [la, lb]^T = t.
    aa = np.sum(ma * ma, axis=-1)
    bb = np.sum(mb * mb, axis=-1)
    ab = np.sum(ma * mb, axis=-1)
    at = ma @ t
    bt = mb @ t
    det = aa * bb - ab * ab
    with np.errstate(divide="ignore", invalid="ignore"):
        la = (bb * at - ab * bt) / det
        lb = (ab * at - aa * bt) / det
    p = 0.5 * (la[:, None] * ma + (lb[:, None] * mb + t))
    cosang = ab / np.sqrt(aa * bb)
    parallax = np.arccos(np.clip(cosang, -1.0, 1.0))
    depth_b = (p - t) @ R[:, 2]  # z of R^T (p - t)
    return Triangulation(points_a=p, depth_a=p[:, 2], depth_b=depth_b, parallax_rad=parallax)


def triangulate_dlt(
    views_T_a: ArrayLike, xy: ArrayLike, measured: ArrayLike | None = None
) -> FloatArray:
    """Linear (DLT) triangulation of ``N`` points seen in ``V >= 2`` views.

    Args:
        views_T_a: Poses ``i_T_a`` of the reference frame ``a`` in each view ``(V, 4, 4)``.
        xy: Normalized points in each view ``(V, N, 2)``.
        measured: ``(V, N)`` mask of valid observations (default: all finite ones).

    Returns:
        Points in frame ``a`` ``(N, 3)``; ``NaN`` for points seen in fewer than two views.
    """
    Ts = np.asarray(views_T_a, dtype=float)
    xy = np.asarray(xy, dtype=float)
    if measured is None:
        measured = np.all(np.isfinite(xy), axis=-1)
    measured = np.asarray(measured, dtype=bool)
    P = Ts[:, :3, :]  # (V, 3, 4)
    x = np.where(measured, xy[..., 0], 0.0)  # (V, N)
    y = np.where(measured, xy[..., 1], 0.0)
    w = measured.astype(float)
    rows_x = (x[..., None] * P[:, None, 2, :] - P[:, None, 0, :]) * w[..., None]  # (V, N, 4)
    rows_y = (y[..., None] * P[:, None, 2, :] - P[:, None, 1, :]) * w[..., None]
    A = np.concatenate([rows_x, rows_y], axis=0).transpose(1, 0, 2)  # (N, 2V, 4)
    _, _, Vt = np.linalg.svd(A)
    X = Vt[:, -1, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        pts = X[:, :3] / X[:, 3:]
    return np.where((measured.sum(axis=0) >= 2)[:, None], pts, np.nan)
