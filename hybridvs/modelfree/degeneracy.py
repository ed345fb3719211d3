"""Degeneracy tests of two-view geometry: does a simpler model already explain the points?

* **Pure rotation / too small baseline.** Without translation the two views are related by the
  infinite homography ``m_a ~ R m_b`` (``H = K R K^-1`` in pixels). :func:`rotation_fit` finds the
  best rotation (Kabsch on the unit bearings, ``min_R sum |b_a - R b_b|^2``) and its transfer
  residual; a residual at the noise level means there is no measurable parallax, so neither the
  translation direction nor the structure can be recovered (the essential matrix is undefined).
* **Coplanar points.** For points on a plane ``n^T p_b = d`` the views are related by
  ``H = R + t n^T / d`` and the essential matrix is not unique (the linear 8-point system loses
  rank, the 5-point solver returns spurious solutions). :func:`homography_fit` measures how well
  one homography explains the points; :func:`planarity` measures the conditioning of a 3D
  configuration (ratio of the smallest to the largest principal extent).

Residuals are RMS over points of the 2D transfer error, in normalized units (multiply by the
focal length for pixels).
"""

from __future__ import annotations

from typing import Literal

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray

from hybridvs.errors import EstimationError
from hybridvs.modelfree.triangulate import homogeneous

FloatArray = NDArray[np.float64]

DegeneracyKind = Literal["too_few_points", "pure_rotation", "coplanar", "cheirality"]


class DegenerateGeometryError(EstimationError):
    """The correspondences do not determine the requested two-view model.

    Attributes:
        kind: ``"too_few_points" | "pure_rotation" | "coplanar" | "cheirality"``.
        value: The measured quantity that triggered it (point count or residual in px).
    """

    def __init__(self, kind: DegeneracyKind, message: str, value: float = float("nan")) -> None:
        self.kind = kind
        self.value = value
        super().__init__(f"{kind}: {message}")


def rotation_fit(xy_a: ArrayLike, xy_b: ArrayLike) -> tuple[FloatArray, float]:
    """Best pure rotation ``a_R_b`` with ``m_a ~ R m_b`` and its RMS transfer residual.

    ``R = U diag(1, 1, det(U V^T)) V^T`` from the SVD ``U S V^T`` of ``sum_k b_a,k b_b,k^T``
    (unit bearings ``b = m / |m|``).

    Args:
        xy_a, xy_b: Normalized points ``(N, 2)`` in views ``a`` and ``b``.

    Returns:
        ``(R (3, 3), rms)`` with ``rms = sqrt(mean_k |x_a,k - pi(R m_b,k)|^2)`` (normalized).
    """
    ba = homogeneous(xy_a)
    bb = homogeneous(xy_b)
    ba = ba / np.linalg.norm(ba, axis=-1, keepdims=True)
    bb = bb / np.linalg.norm(bb, axis=-1, keepdims=True)
    U, _, Vt = np.linalg.svd(ba.T @ bb)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    R = U @ D @ Vt
    q = bb @ R.T
    with np.errstate(divide="ignore", invalid="ignore"):
        proj = q[:, :2] / q[:, 2:]
    res = np.asarray(xy_a, dtype=float) - proj
    return R, float(np.sqrt(np.mean(np.sum(res * res, axis=-1))))


def homography_fit(xy_a: ArrayLike, xy_b: ArrayLike) -> tuple[FloatArray, float]:
    """Least-squares homography ``m_a ~ H m_b`` (all points, no RANSAC) and its residual.

    OpenCV's ``findHomography(method=0)``: normalized DLT followed by Levenberg-Marquardt on the
    transfer error; deterministic.

    Args:
        xy_a, xy_b: Normalized points ``(N >= 4, 2)``.

    Returns:
        ``(H (3, 3), rms)`` with ``rms`` the RMS of the symmetric transfer error
        ``sqrt(mean_k (|x_a - pi(H m_b)|^2 + |x_b - pi(H^-1 m_a)|^2) / 2)``; ``rms = inf`` when
        no homography can be fitted.
    """
    a = np.ascontiguousarray(xy_a, dtype=np.float64)
    b = np.ascontiguousarray(xy_b, dtype=np.float64)
    H, _ = cv2.findHomography(b, a, 0)
    if H is None or not np.all(np.isfinite(H)) or abs(np.linalg.det(H)) < 1e-15:
        return np.full((3, 3), np.nan), float("inf")
    fwd = homogeneous(b) @ H.T
    bwd = homogeneous(a) @ np.linalg.inv(H).T
    with np.errstate(divide="ignore", invalid="ignore"):
        ra = a - fwd[:, :2] / fwd[:, 2:]
        rb = b - bwd[:, :2] / bwd[:, 2:]
    ms = 0.5 * (np.sum(ra * ra, axis=-1) + np.sum(rb * rb, axis=-1))
    rms = float(np.sqrt(np.mean(ms)))
    return H / H[2, 2], rms if np.isfinite(rms) else float("inf")


def planarity(points: ArrayLike) -> float:
    """Ratio ``s3 / s1`` of the singular values of the centred 3D points ``(N, 3)``.

    0 for exactly coplanar (or collinear) points; about 0.3 for the default six-point target.
    """
    P = np.asarray(points, dtype=float)
    s = np.linalg.svd(P - P.mean(axis=0), compute_uv=False)
    return float(s[-1] / s[0]) if s[0] > 0 else 0.0
