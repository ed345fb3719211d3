"""Pinhole camera model (OpenCV / ViSP frame: x right, y down, z along the optical axis).

Pixels ``(u, v)`` and normalized coordinates ``(x, y)`` are related by
``u = fx * x + cx`` and ``v = fy * y + cy``; ``x = X / Z``, ``y = Y / Z`` for a point
``(X, Y, Z)`` in the camera frame. Pixel ``(0, 0)`` is the *centre* of the top-left pixel, as in
OpenCV, so the image covers ``u in [-0.5, width - 0.5]``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Intrinsics:
    """Intrinsic parameters of a distortion-free pinhole camera.

    Attributes:
        fx, fy: Focal lengths in pixels.
        cx, cy: Principal point in pixels.
        width, height: Image size in pixels.
    """

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    @classmethod
    def from_focal(cls, f_px: float, width: int, height: int) -> Intrinsics:
        """Square pixels and a centred principal point ``((w - 1) / 2, (h - 1) / 2)``."""
        return cls(f_px, f_px, (width - 1) / 2.0, (height - 1) / 2.0, width, height)

    @property
    def K(self) -> FloatArray:
        """The 3x3 calibration matrix ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]``."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def fovy_deg(self) -> float:
        """Vertical field of view, ``2 atan(h / (2 fy))`` in degrees (MuJoCo's ``fovy``)."""
        return float(np.rad2deg(2.0 * np.arctan(self.height / (2.0 * self.fy))))

    def to_pixels(self, xy: ArrayLike) -> FloatArray:
        """Normalized coordinates ``(..., 2)`` to pixels: ``[fx x + cx, fy y + cy]``."""
        return np.asarray(xy, dtype=float) * self._f + self._c

    def to_normalized(self, uv: ArrayLike) -> FloatArray:
        """Pixels ``(..., 2)`` to normalized coordinates ``(..., 2)``: ``[(u - cx) / fx, ...]``."""
        return (np.asarray(uv, dtype=float) - self._c) / self._f

    def border_margin(self, uv: ArrayLike) -> FloatArray:
        """Signed distance in pixels from each point to the nearest image border.

        Positive inside the image ``[-0.5, w - 0.5] x [-0.5, h - 0.5]``, negative outside:
        ``min(u + 0.5, w - 0.5 - u, v + 0.5, h - 0.5 - v)``.
        """
        uv = np.asarray(uv, dtype=float)
        return np.minimum(uv + 0.5, self._far - uv).min(axis=-1)

    @cached_property
    def _f(self) -> FloatArray:
        return np.array([self.fx, self.fy])

    @cached_property
    def _c(self) -> FloatArray:
        return np.array([self.cx, self.cy])

    @cached_property
    def _far(self) -> FloatArray:
        return np.array([self.width - 0.5, self.height - 0.5])


def project(points_c: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Perspective projection of camera-frame points.

    Args:
        points_c: Points ``(..., N, 3)`` in the camera frame.

    Returns:
        ``(xy, Z)``: normalized coordinates ``(..., N, 2)`` and depths ``(..., N)``. Points with
        ``Z <= 0`` get ``NaN`` coordinates (they are behind the camera).
    """
    p = np.asarray(points_c, dtype=float)
    Z = p[..., 2]
    in_front = Z > 0
    if in_front.all():
        return p[..., :2] / Z[..., None], Z
    with np.errstate(divide="ignore", invalid="ignore"):
        xy = p[..., :2] / Z[..., None]
    return np.where(in_front[..., None], xy, np.nan), Z
