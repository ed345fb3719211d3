"""Model-free front end of the servo loop (paper Sec. III-B).

For the model-free laws the runner passes every observation through a
:class:`ModelFreePipeline`: at the first period it estimates ``c0_T_cd`` and the desired depths
from the initial and desired images (two-view geometry, scale from one depth prior); at every
period it predicts ``c0_T_c`` from the motion since the previous period (the commanded twist,
or the robot's measured pose increment) and corrects it with the current image (epipolar
geometry against the initial view). With ``refine_goal`` it also re-estimates ``c0_T_cd``
every period by PnP of the desired image's points on the tracker's current structure ``X``
(target points in the initial frame, refined by every view): ``cd_T_c0 = argmin sum_k
|pi(cd_T_c0 X_k) - uv*_k|^2``; the desired depths follow. The estimates replace the
measurement's ``c0_T_c`` and point depths and the goal's ``c0_T_cd`` and depths; their errors
against the ground truth are logged as extras:

* ``mf_err_mm``, ``mf_err_deg``: error of ``c0_T_c`` (translation mm, rotation deg).
* ``mf_goal_err_mm``, ``mf_goal_err_deg``: error of ``c0_T_cd``.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from hybridvs.backends.base import Observation
from hybridvs.config import Scenario
from hybridvs.estimation.pnp import estimate_pose
from hybridvs.geometry import inv_pose, transform_points
from hybridvs.laws.base import Goal
from hybridvs.modelfree.accuracy import pose_errors
from hybridvs.modelfree.estimator import ModelFreeEstimator

FloatArray = NDArray[np.float64]


class ModelFreePipeline:
    """Adds the model-free estimates to the observations of ``B`` tasks.

    Args:
        scenario: The scenario (its ``[model_free]`` table, camera and noise are used).
        seeds: ``(B,)`` seeds of the odometry faults, one per task.
    """

    def __init__(self, scenario: Scenario, seeds: NDArray[np.int64]) -> None:
        self.cfg = scenario.model_free
        self.estimator = ModelFreeEstimator(
            self.cfg,
            scenario.camera.intrinsics(),
            len(seeds),
            seeds,
            pixel_std_px=scenario.noise.pixel_std_px,
        )
        self.intrinsics = scenario.camera.intrinsics()
        self._w_T_c0: FloatArray | None = None
        self._prev_w_T_c: FloatArray | None = None
        self._goal_err: tuple[FloatArray, FloatArray] | None = None

    def start(self, obs: Observation, goal: Goal) -> Goal:
        """Estimate ``c0_T_cd`` from the initial (``obs``) and desired images; return the goal
        with the estimated ``c0_T_cd`` and desired depths."""
        c0_T_cd = self.estimator.init(obs.measurement.xy, goal.xy, goal.depth.mean(axis=-1))
        self._w_T_c0 = obs.true_w_T_c
        w_T_o = obs.true_w_T_c @ obs.true_c_T_o
        self._true_c0_T_cd = inv_pose(self._w_T_c0) @ w_T_o @ inv_pose(goal.cd_T_o)
        self._goal_err = pose_errors(c0_T_cd, self._true_c0_T_cd)
        return replace(goal, depth=self.estimator.desired_depth, c0_T_cd=c0_T_cd)

    def refine_goal(self, goal: Goal) -> Goal:
        """``c0_T_cd`` and desired depths by PnP of the desired points on the current structure
        (previous estimate as the initial guess); tasks without a tracker keep theirs."""
        c0_T_cd = goal.c0_T_cd.copy()
        depth = goal.depth.copy()
        uv_star = self.intrinsics.to_pixels(goal.xy)
        for i, tracker in enumerate(self.estimator.trackers):
            if tracker is None or not np.all(np.isfinite(c0_T_cd[i])):
                continue
            guess = inv_pose(c0_T_cd[i])
            cd_T_c0 = estimate_pose(uv_star[i], tracker.tracked, tracker.X, self.intrinsics, guess)
            if np.all(np.isfinite(cd_T_c0)):
                c0_T_cd[i] = inv_pose(cd_T_c0)
                depth[i] = np.where(
                    tracker.tracked, transform_points(cd_T_c0, tracker.X)[:, 2], depth[i]
                )
        self._goal_err = pose_errors(c0_T_cd, self._true_c0_T_cd)
        return replace(goal, c0_T_cd=c0_T_cd, depth=depth)

    def observe(self, obs: Observation, last_twist: FloatArray | None, dt: float) -> Observation:
        """Update the estimates with ``obs`` after ``last_twist`` was applied for ``dt``.

        Args:
            obs: The backend's observation of this period.
            last_twist: The twists ``(B, 6)`` applied since the previous period (``None`` at
                the first one).
            dt: Control period (s).
        """
        motion: dict[str, FloatArray] = {}
        if last_twist is not None:
            if self.cfg.motion_source == "measured":
                motion["increment"] = inv_pose(self._prev_w_T_c) @ obs.true_w_T_c
            else:
                motion["twist"] = last_twist
        self._prev_w_T_c = obs.true_w_T_c
        m = obs.measurement
        est = self.estimator.update(m.xy, m.measured, dt, **motion)
        err_mm, err_deg = pose_errors(est.c0_T_c, inv_pose(self._w_T_c0) @ obs.true_w_T_c)
        extras = {
            **obs.extras,
            "mf_err_mm": err_mm,
            "mf_err_deg": err_deg,
            "mf_goal_err_mm": self._goal_err[0],
            "mf_goal_err_deg": self._goal_err[1],
        }
        meas = replace(m, c0_T_c=est.c0_T_c, depth=est.depth)
        return replace(obs, measurement=meas, extras=extras)
