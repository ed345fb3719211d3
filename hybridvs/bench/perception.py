"""Perception errors between the camera and the law: wrong intrinsics, detection dropout,
latency. Applied by wrapping the law, so any backend and any registered law work unchanged.

With true intrinsics ``K`` and the law's ``K' = [[fx (1 + e_f), 0, cx + du], [0, fy (1 + e_f),
cy + dv], [0, 0, 1]]``, a measured pixel ``u`` reaches the law as ``x' = K'^-1 u`` instead of
``x = K^-1 u``; the desired image (taught once at the desired pose, exact pixels ``u*``) as
``x*' = K'^-1 u*``. Pose and depths are then re-estimated by PnP with ``K'`` from the pixels the
law sees, for the current view and for the desired one (``cd_T_o' = PnP(u*, K')``), as a real
system calibrated with ``K'`` would. Because both images go through the same wrong ``K'``, an
exact image match still means the true desired pose: calibration errors change the path and the
convergence domain, not the fixed point.

Dropout: each point of each frame is independently missed with probability ``p`` (seeded per
run; the pose is re-estimated from the remaining points, none when fewer than
:data:`~hybridvs.estimation.pnp.MIN_PNP_POINTS`). Latency ``L``: at iteration ``k`` the law sees
the measurement of iteration ``max(0, k - L)``. The stop rule and the metrics use the truth.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from hybridvs.camera import Intrinsics
from hybridvs.errors import ScenarioError
from hybridvs.estimation.pnp import estimate_pose
from hybridvs.geometry import transform_points
from hybridvs.laws.base import Goal, LawOutput, Measurement, ServoLaw

FloatArray = NDArray[np.float64]

#: Stream id mixed into a run's seed for the dropout draws (independent of the pixel noise).
DROPOUT_STREAM = 0xD209


@dataclass(frozen=True)
class PerceptionSpec:
    """Errors of the perception the law sees (the ``perception`` table of a suite case).

    Attributes:
        focal_error_rel: ``e_f``: the law's ``fx, fy`` are the true ones times ``1 + e_f``.
        principal_point_error_px: ``(du, dv)`` added to the law's principal point.
        dropout_prob: Probability that a point is not detected in a frame.
        latency_frames: Frames of delay between a measurement and its use by the law.
    """

    focal_error_rel: float = 0.0
    principal_point_error_px: tuple[float, float] = (0.0, 0.0)
    dropout_prob: float = 0.0
    latency_frames: int = 0

    def validate(self) -> None:
        if not -0.9 < self.focal_error_rel < 10.0:
            raise ScenarioError(
                "focal_error_rel", f"must be in (-0.9, 10), got {self.focal_error_rel}"
            )
        if not np.all(np.isfinite(self.principal_point_error_px)):
            raise ScenarioError("principal_point_error_px", "must be finite")
        if not 0.0 <= self.dropout_prob < 1.0:
            raise ScenarioError("dropout_prob", f"must be in [0, 1), got {self.dropout_prob}")
        if not 0 <= self.latency_frames <= 1000:
            raise ScenarioError(
                "latency_frames", f"must be in [0, 1000], got {self.latency_frames}"
            )

    @property
    def identity(self) -> bool:
        """True when the law sees exactly what the backend measures."""
        return self == PerceptionSpec()

    @property
    def intrinsics_perturbed(self) -> bool:
        return self.focal_error_rel != 0.0 or any(self.principal_point_error_px)

    def law_intrinsics(self, true: Intrinsics) -> Intrinsics:
        """``K'`` from the true intrinsics."""
        s = 1.0 + self.focal_error_rel
        du, dv = self.principal_point_error_px
        return replace(true, fx=true.fx * s, fy=true.fy * s, cx=true.cx + du, cy=true.cy + dv)


class PerceivedLaw:
    """A law that sees the backend's measurements through a :class:`PerceptionSpec`.

    Args:
        law: The wrapped law.
        spec: The perception errors.
        true_intrinsics: The camera's true intrinsics (the backend's).
        points_o: Target model points ``(N, 3)`` (for PnP).
        seeds: One seed per batch entry (the runs' seeds).
    """

    def __init__(
        self,
        law: ServoLaw,
        spec: PerceptionSpec,
        true_intrinsics: Intrinsics,
        points_o: FloatArray,
        seeds: NDArray[np.int64],
    ) -> None:
        self.law = law
        self.spec = spec
        self.true_intrinsics = true_intrinsics
        self.law_intrinsics = spec.law_intrinsics(true_intrinsics)
        self.points_o = np.asarray(points_o, dtype=float)
        self._rngs = [np.random.default_rng([int(s), DROPOUT_STREAM]) for s in seeds]
        self._reestimate = spec.intrinsics_perturbed or spec.dropout_prob > 0
        self._last_pose: FloatArray | None = None
        self._history: deque[Measurement] = deque(maxlen=spec.latency_frames + 1)
        self._goal_in: Goal | None = None
        self._goal_out: Goal | None = None

    def _pnp(self, uv: FloatArray, measured: NDArray[np.bool_], guess: FloatArray | None):
        return np.stack(
            [
                estimate_pose(
                    uv[b],
                    measured[b],
                    self.points_o,
                    self.law_intrinsics,
                    None if guess is None else guess[b],
                )
                for b in range(len(uv))
            ]
        )

    def perceive_goal(self, goal: Goal) -> Goal:
        """The desired features as the law sees them (exact desired pixels through ``K'``)."""
        if not self.spec.intrinsics_perturbed:
            return goal
        uv = self.true_intrinsics.to_pixels(goal.xy)
        all_points = np.ones(uv.shape[:2], dtype=bool)
        cd_T_o = self._pnp(uv, all_points, goal.cd_T_o)
        depth = transform_points(cd_T_o, self.points_o)[..., 2]
        xy = self.law_intrinsics.to_normalized(uv)
        return Goal(xy=xy, depth=depth, cd_T_o=cd_T_o, c0_T_cd=goal.c0_T_cd)

    def perceive(self, meas: Measurement) -> Measurement:
        """One frame's measurement after intrinsics error and dropout (no delay)."""
        if not self._reestimate:
            return meas
        uv = self.true_intrinsics.to_pixels(meas.xy)
        measured = meas.measured.copy()
        if self.spec.dropout_prob > 0:
            keep = np.stack([r.uniform(size=measured.shape[1]) for r in self._rngs])
            measured &= keep >= self.spec.dropout_prob
        uv = np.where(measured[..., None], uv, np.nan)
        pose = self._pnp(uv, measured, self._last_pose)
        self._last_pose = np.where(np.isfinite(pose), pose, np.nan)
        depth = transform_points(pose, self.points_o)[..., 2]
        return Measurement(
            xy=self.law_intrinsics.to_normalized(uv),
            measured=measured,
            depth=depth,
            c_T_o=pose,
            c0_T_c=meas.c0_T_c,
        )

    def compute(self, meas: Measurement, goal: Goal, t: float = 0.0) -> LawOutput:
        """The wrapped law on the perceived (and delayed) measurement and goal."""
        if goal is not self._goal_in:
            self._goal_in, self._goal_out = goal, self.perceive_goal(goal)
        self._history.append(self.perceive(meas))
        return self.law.compute(self._history[0], self._goal_out, t)
