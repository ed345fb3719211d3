"""Ideal (kinematic) camera: exact projection and exact SE(3) integration of the twist.

The world frame is the target frame (``w_T_o = I``). Each control period the camera moves by
``w_T_c <- w_T_c @ exp6(v * dt)`` (ViSP's ``vpSimulatorCamera``, saturation handled by the law).
With no pixel noise the laws see the exact points, depths and pose; with noise ``sigma`` the
measured pixels are ``uv + N(0, sigma^2)`` and pose and depths are estimated by PnP from them.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hybridvs.backends.base import Observation
from hybridvs.camera import Intrinsics, project
from hybridvs.estimation.pnp import MIN_PNP_POINTS, estimate_pose
from hybridvs.geometry import exp6, inv_pose, transform_points
from hybridvs.laws.base import Measurement

FloatArray = NDArray[np.float64]


class IdealCamera:
    """Batched ideal camera backend.

    Args:
        intrinsics: Camera intrinsics.
        points_o: Target points ``(N, 3)``.
        c0_T_o: Initial target poses in the camera ``(B, 4, 4)``.
        pixel_std_px: Std of the Gaussian pixel noise (0: exact measurements).
        clip_to_image: Points outside the image are not measured when true.
        seeds: One seed per task ``(B,)`` for the noise.
    """

    def __init__(
        self,
        intrinsics: Intrinsics,
        points_o: FloatArray,
        c0_T_o: FloatArray,
        pixel_std_px: float = 0.0,
        clip_to_image: bool = False,
        seeds: NDArray[np.int64] | None = None,
    ) -> None:
        self.intrinsics = intrinsics
        self.points_o = np.asarray(points_o, dtype=float)
        self.w_T_c = inv_pose(np.asarray(c0_T_o, dtype=float))
        self.batch_size = len(self.w_T_c)
        self.pixel_std_px = pixel_std_px
        self.clip_to_image = clip_to_image
        seeds = np.zeros(self.batch_size, dtype=np.int64) if seeds is None else seeds
        self._rngs = [np.random.default_rng(int(s)) for s in seeds]
        self._last_pose: FloatArray | None = None

    def observe(self) -> Observation:
        """Project the target, add noise, estimate pose and depths when noisy."""
        c_T_o = inv_pose(self.w_T_c)
        xy, Z = project(transform_points(c_T_o, self.points_o))
        uv = self.intrinsics.to_pixels(xy)
        in_front = Z > 0
        in_image = in_front & (self.intrinsics.border_margin(uv) >= 0)
        measured = in_image if self.clip_to_image else in_front
        if self.pixel_std_px > 0:
            noise = np.stack([r.normal(0.0, self.pixel_std_px, uv.shape[1:]) for r in self._rngs])
            uv_meas = np.where(measured[..., None], uv + noise, np.nan)
            pose = np.stack(
                [
                    estimate_pose(
                        uv_meas[b],
                        measured[b],
                        self.points_o,
                        self.intrinsics,
                        None if self._last_pose is None else self._last_pose[b],
                    )
                    for b in range(self.batch_size)
                ]
            )
            self._last_pose = pose
            depth = transform_points(pose, self.points_o)[..., 2]
            xy_meas = self.intrinsics.to_normalized(uv_meas)
        elif measured.all():  # exact and complete: the laws see the true projections
            uv_meas, xy_meas, pose, depth = uv, xy, c_T_o, Z
        else:
            uv_meas = np.where(measured[..., None], uv, np.nan)
            xy_meas = np.where(measured[..., None], xy, np.nan)
            enough = measured.sum(axis=-1) >= MIN_PNP_POINTS
            pose = np.where(enough[:, None, None], c_T_o, np.nan)
            depth = Z
        meas = Measurement(xy=xy_meas, measured=measured, depth=depth, c_T_o=pose)
        return Observation(
            measurement=meas,
            uv_px=uv_meas,
            true_uv_px=uv,
            in_image=in_image,
            true_w_T_c=self.w_T_c,  # apply() rebinds, never mutates, w_T_c
            true_c_T_o=c_T_o,
        )

    def apply(self, twist: FloatArray, dt: float) -> None:
        """``w_T_c <- w_T_c @ exp6(v dt)``."""
        self.w_T_c = self.w_T_c @ exp6(np.asarray(twist) * dt)

    def close(self) -> None:
        """Nothing to release."""
