"""Configuration of the model-free estimation layer (the scenario's ``[model_free]`` table).

Two kinds of fields: *faults* injected into the signals the estimator receives (odometry noise
and drift, scale-prior error), and the estimator's own *noise model* (what it believes). Pixel
noise itself is injected by the backend (``noise.pixel_std_px``); ``pixel_std_px`` here is only
the estimator's assumed measurement noise.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from hybridvs.dataload import require_positive
from hybridvs.errors import ScenarioError

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class ModelFreeConfig:
    """Model-free estimator options and fault knobs.

    Attributes:
        motion_source: What the runner feeds the tracker's prediction: ``"commanded"`` (the
            camera twist the law commanded) or ``"measured"`` (the camera pose increment
            measured by the robot, e.g. forward kinematics between two periods).
        odometry_linear_std_m_s: Fault: std of the white Gaussian noise added to each linear
            component of the motion (as a velocity, so an increment gets ``std * dt``).
        odometry_angular_std_rad_s: Fault: the same for the angular components.
        odometry_linear_bias_m_s: Fault: constant bias (drift) added to the linear velocity,
            camera frame.
        odometry_angular_bias_rad_s: Fault: constant bias added to the angular velocity.
        depth_prior_m: The scale prior: approximate mean depth of the target points at the
            desired pose. ``None``: the runner passes the true mean desired depth.
        scale_prior_rel_error: Fault: the prior used is ``depth_prior * (1 + error)``.
        depth_prior_rel_std: Estimator belief: relative std of the scale prior and of the initial
            depths of the structure.
        process_linear_std_m_s: Estimator belief: unmodelled motion noise added (in quadrature)
            to ``odometry_linear_std_m_s`` in the process noise.
        process_angular_std_rad_s: The same for the angular part.
        pixel_std_px: Estimator belief: std of the image noise. ``None``: the scenario's
            ``noise.pixel_std_px`` (the runner passes it).
        min_pixel_std_px: Floor of the assumed image noise (keeps the filter well-conditioned on
            exact data).
        degeneracy_px: Residual (px) below which a two-view model is considered to explain the
            points (pure rotation, planar scene); the threshold used is
            ``max(degeneracy_px, 3 * pixel_std)``.
        min_points: Fewest correspondences for the two-view estimate.
        iterations: Gauss-Newton iterations of the iterated EKF update.
        refine_goal: Re-estimate ``c0_T_cd`` every period by PnP of the desired image's points
            on the tracker's current structure (the target points in the initial frame, refined
            by every view since), instead of keeping the two-view estimate of the start.
    """

    motion_source: Literal["commanded", "measured"] = "measured"
    odometry_linear_std_m_s: float = 0.0
    odometry_angular_std_rad_s: float = 0.0
    odometry_linear_bias_m_s: Vec3 = (0.0, 0.0, 0.0)
    odometry_angular_bias_rad_s: Vec3 = (0.0, 0.0, 0.0)
    depth_prior_m: float | None = None
    scale_prior_rel_error: float = 0.0
    depth_prior_rel_std: float = 0.05
    process_linear_std_m_s: float = 0.002
    process_angular_std_rad_s: float = 0.002
    pixel_std_px: float | None = None
    min_pixel_std_px: float = 0.1
    degeneracy_px: float = 1.0
    min_points: int = 6
    iterations: int = 3
    refine_goal: bool = True

    def validate(self) -> None:
        """Raise :class:`ScenarioError` naming the first invalid field (relative to the table)."""
        for name in (
            "odometry_linear_std_m_s",
            "odometry_angular_std_rad_s",
            "process_linear_std_m_s",
            "process_angular_std_rad_s",
        ):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ScenarioError(name, f"must be a finite std >= 0, got {v}")
        for name in ("odometry_linear_bias_m_s", "odometry_angular_bias_rad_s"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise ScenarioError(name, "must be finite")
        if self.depth_prior_m is not None and not self.depth_prior_m > 0:
            raise ScenarioError("depth_prior_m", f"must be > 0 metres, got {self.depth_prior_m}")
        if not -0.9 <= self.scale_prior_rel_error <= 10.0:
            raise ScenarioError(
                "scale_prior_rel_error",
                f"must be in [-0.9, 10] (relative error), got {self.scale_prior_rel_error}",
            )
        if not 0 < self.depth_prior_rel_std <= 10.0:
            raise ScenarioError(
                "depth_prior_rel_std", f"must be in (0, 10], got {self.depth_prior_rel_std}"
            )
        if self.pixel_std_px is not None and not self.pixel_std_px >= 0:
            raise ScenarioError("pixel_std_px", f"must be >= 0, got {self.pixel_std_px}")
        require_positive(self, "min_pixel_std_px")
        if not self.degeneracy_px > 0:
            raise ScenarioError("degeneracy_px", f"must be > 0 pixels, got {self.degeneracy_px}")
        if self.min_points < 6:
            raise ScenarioError(
                "min_points", f"must be >= 6 (essential matrix from N >= 6), got {self.min_points}"
            )
        if not 1 <= self.iterations <= 50:
            raise ScenarioError("iterations", f"must be in [1, 50], got {self.iterations}")

    def assumed_pixel_std_px(self, scenario_pixel_std_px: float) -> float:
        """The image noise std the estimator uses: ``max(pixel_std_px or scenario, floor)``."""
        s = scenario_pixel_std_px if self.pixel_std_px is None else self.pixel_std_px
        return max(float(s), self.min_pixel_std_px)

    def depth_prior(self, true_mean_desired_depth_m: float) -> float:
        """The scale prior used: ``(depth_prior_m or true) * (1 + scale_prior_rel_error)``."""
        base = true_mean_desired_depth_m if self.depth_prior_m is None else self.depth_prior_m
        return float(base) * (1.0 + self.scale_prior_rel_error)
