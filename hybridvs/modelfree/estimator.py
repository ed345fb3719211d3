"""The model-free estimation layer the runner calls (a loop over the batch of tasks).

Per task::

    init:   c0_T_cd, structure X (frame c0)  <- two-view geometry of the initial and desired
            images, scaled so that the mean desired depth equals the prior Z* (twoview.py);
    update: c0_T_c                          <- PoseTracker: odometry prediction (with the
            configured faults, odometry.py), iterated-EKF correction by the current image;
            depths Z_k = (c0_T_c^-1 X_k)_z of the tracked structure (the recursive
            triangulation of the initial rays; NaN rows fall back to the prior Z*).

The initial structure comes from the triangulation of the initial and desired views
(triangulate.py) with covariance :func:`~hybridvs.modelfree.tracker.structure_covariance`:
shared scale std ``depth_prior_rel_std``, per-point depth std
``min(depth_prior_rel_std, sqrt(2) sigma / parallax)`` and lateral std ``sigma`` (the image
noise). With a pure rotation between the initial and desired views the structure is
unobservable: all points start at the prior depth with std ``depth_prior_rel_std``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hybridvs.camera import Intrinsics
from hybridvs.errors import EstimationError
from hybridvs.geometry import inv_pose, log6, transform_points
from hybridvs.modelfree.config import ModelFreeConfig
from hybridvs.modelfree.odometry import Odometry
from hybridvs.modelfree.tracker import PoseTracker, UpdateInfo, structure_covariance
from hybridvs.modelfree.triangulate import triangulate_midpoint
from hybridvs.modelfree.twoview import TwoViewResult, relative_pose

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class ModelFreeEstimate:
    """Output of :meth:`ModelFreeEstimator.update` (batched).

    Attributes:
        c0_T_c: Estimated current pose in the initial frame ``(B, 4, 4)``, NaN where ``ok`` is
            false (put it in ``Measurement.c0_T_c``).
        depth: Point depths in the current camera ``(B, N)`` (put them in
            ``Measurement.depth``).
        ok: ``(B,)`` the task has an estimate (its initialisation succeeded).
        info: Per task correction diagnostics (``None`` where not ok).
    """

    c0_T_c: FloatArray
    depth: FloatArray
    ok: BoolArray
    info: list[UpdateInfo | None]


class ModelFreeEstimator:
    """Two-view initialisation plus tracking, for ``B`` independent tasks.

    Args:
        cfg: The ``[model_free]`` options (validated).
        intrinsics: Camera intrinsics (focal length for pixel thresholds).
        batch_size: ``B``.
        seeds: ``(B,)`` seeds of the odometry noise, one per task.
        pixel_std_px: The scenario's injected pixel noise (``noise.pixel_std_px``), used as the
            assumed measurement noise unless ``cfg.pixel_std_px`` overrides it.
    """

    def __init__(
        self,
        cfg: ModelFreeConfig,
        intrinsics: Intrinsics,
        batch_size: int,
        seeds: ArrayLike,
        pixel_std_px: float = 0.0,
    ) -> None:
        seeds = np.asarray(seeds, dtype=np.int64).reshape(-1)
        if len(seeds) != batch_size:
            raise ValueError(f"need {batch_size} seeds, got {len(seeds)}")
        self.cfg = cfg
        self.intrinsics = intrinsics
        self.batch_size = batch_size
        self.focal_px = float(np.sqrt(intrinsics.fx * intrinsics.fy))
        self.sigma_px = cfg.assumed_pixel_std_px(pixel_std_px)
        self.sigma = self.sigma_px / self.focal_px
        self.std_lin = float(np.hypot(cfg.odometry_linear_std_m_s, cfg.process_linear_std_m_s))
        self.std_ang = float(
            np.hypot(cfg.odometry_angular_std_rad_s, cfg.process_angular_std_rad_s)
        )
        self.odometry = [Odometry(cfg, int(s)) for s in seeds]
        self.trackers: list[PoseTracker | None] = [None] * batch_size
        self.two_view: list[TwoViewResult | None] = [None] * batch_size
        self.errors: list[str] = [""] * batch_size
        self.depth_prior_m = np.full(batch_size, np.nan)
        self.c0_T_cd = np.full((batch_size, 4, 4), np.nan)
        self.desired_depth: FloatArray | None = None

    @property
    def degenerate_px(self) -> float:
        """Residual threshold of the degeneracy tests, ``max(degeneracy_px, 3 sigma_px)``."""
        return max(self.cfg.degeneracy_px, 3.0 * self.sigma_px)

    def init(
        self, initial_xy: ArrayLike, desired_xy: ArrayLike, true_desired_depth_m: ArrayLike
    ) -> FloatArray:
        """Estimate ``c0_T_cd`` and the initial structure from the initial and desired images.

        Args:
            initial_xy: Normalized points in the initial image ``(B, N, 2)`` (NaN: unmeasured).
            desired_xy: Normalized points in the desired image ``(B, N, 2)``.
            true_desired_depth_m: ``(B,)`` (or scalar) true mean depth of the target points at
                the desired pose; the prior used is :meth:`ModelFreeConfig.depth_prior` of it
                (``depth_prior_m`` if configured, times ``1 + scale_prior_rel_error``).

        Returns:
            ``c0_T_cd`` ``(B, 4, 4)`` (put it in ``Goal.c0_T_cd``); NaN rows where the
            two-view estimate failed (the reason is in :attr:`errors`). Also sets
            :attr:`desired_depth` ``(B, N)`` (put it in ``Goal.depth``).
        """
        xa = np.asarray(initial_xy, dtype=float)
        xb = np.asarray(desired_xy, dtype=float)
        zt = np.broadcast_to(np.asarray(true_desired_depth_m, dtype=float), (self.batch_size,))
        n = xa.shape[1]
        self.desired_depth = np.full((self.batch_size, n), np.nan)
        for i in range(self.batch_size):
            prior = self.cfg.depth_prior(float(zt[i]))
            self.depth_prior_m[i] = prior
            try:
                res = relative_pose(
                    xa[i], xb[i], prior, self.focal_px, self.degenerate_px, self.sigma_px
                )
            except EstimationError as err:
                self.errors[i] = str(err)
                self.trackers[i] = None
                continue
            self.two_view[i] = res
            self.c0_T_cd[i] = res.a_T_b
            X = res.points_a
            tracked = np.all(np.isfinite(X), axis=-1)
            parallax = np.zeros(n)
            if res.structure_observable:
                tri = triangulate_midpoint(res.a_T_b, xa[i][tracked], xb[i][tracked])
                parallax[tracked] = tri.parallax_rad
            rel = self.cfg.depth_prior_rel_std
            with np.errstate(divide="ignore"):
                along = np.minimum(rel, np.sqrt(2.0) * self.sigma / parallax)
            cov = np.full((3 * n, 3 * n), np.nan)
            rows = np.repeat(tracked, 3)
            cov[np.ix_(rows, rows)] = structure_covariance(
                X[tracked], along[tracked], self.sigma, rel
            )
            self.trackers[i] = PoseTracker(X, cov, self.cfg.iterations)
            self.desired_depth[i] = transform_points(inv_pose(res.a_T_b), np.nan_to_num(X))[:, 2]
            self.desired_depth[i] = np.where(tracked, self.desired_depth[i], prior)
        return self.c0_T_cd.copy()

    def update(
        self,
        current_xy: ArrayLike,
        measured: ArrayLike,
        dt: float,
        twist: ArrayLike | None = None,
        increment: ArrayLike | None = None,
    ) -> ModelFreeEstimate:
        """Predict with the motion since the previous call, correct with the current image.

        Args:
            current_xy: Normalized points in the current image ``(B, N, 2)``.
            measured: ``(B, N)`` mask of measured points.
            dt: Control period (s).
            twist: Camera twists ``(B, 6)`` applied since the previous call (the commanded
                ones for ``motion_source = "commanded"``), or
            increment: measured pose increments ``c_prev_T_c`` ``(B, 4, 4)``
                (``motion_source = "measured"``). Give at most one; with neither (first call)
                there is no prediction. The configured odometry faults are applied here.

        Returns:
            The :class:`ModelFreeEstimate`.
        """
        if twist is not None and increment is not None:
            raise ValueError("give the motion as a twist or as an increment, not both")
        if self.desired_depth is None:
            raise EstimationError("ModelFreeEstimator.update called before init")
        xy = np.asarray(current_xy, dtype=float)
        meas = np.asarray(measured, dtype=bool)
        B, n = meas.shape
        c0_T_c = np.full((B, 4, 4), np.nan)
        depth = np.full((B, n), np.nan)
        ok = np.zeros(B, dtype=bool)
        infos: list[UpdateInfo | None] = [None] * B
        for i, tr in enumerate(self.trackers):
            if tr is None:
                continue
            if twist is not None:
                u = self.odometry[i].twist(np.asarray(twist, dtype=float)[i])
                tr.predict(u, dt, self.std_lin, self.std_ang)
            elif increment is not None:
                u0 = log6(np.asarray(increment, dtype=float)[i]) / dt
                tr.predict(self.odometry[i].twist(u0), dt, self.std_lin, self.std_ang)
            infos[i] = tr.correct(xy[i], meas[i], self.sigma)
            c0_T_c[i] = tr.T
            z = tr.depth
            depth[i] = np.where(np.isfinite(z) & (z > 0), z, self.depth_prior_m[i])
            ok[i] = True
        return ModelFreeEstimate(c0_T_c=c0_T_c, depth=depth, ok=ok, info=infos)
