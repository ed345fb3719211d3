"""Image-based visual servoing (IBVS) on the target's points.

``e = s - s*`` (normalized coordinates, ``2N`` rows) and ``v = -lambda L^+ e`` with

* ``current``: ``L = L(s, Z)``,
* ``desired``: ``L = L(s*, Z*)``,
* ``mean``: ``L = (L(s, Z) + L(s*, Z*)) / 2``  (ViSP ``vpServo::CURRENT | DESIRED | MEAN``),

where the current depths ``Z`` are the estimates (``depth = "true"``), the desired depths
(``"desired"``) or one constant (``"constant"``).
"""

from __future__ import annotations

import numpy as np

from hybridvs.features.points import point_features, point_interaction
from hybridvs.laws.base import Goal, Measurement, ServoLaw, nan_to_zero, point_mask_rows

MIN_POINTS = 3  # 2N >= 6 rows for a full-rank interaction matrix


class IBVS(ServoLaw):
    """Classical IBVS with a selectable interaction matrix and depth source."""

    def current_depth(self, meas: Measurement, goal: Goal) -> np.ndarray:
        """Depths used in the current interaction matrix."""
        opt = self.cfg.ibvs
        if opt.depth == "desired":
            return goal.depth
        if opt.depth == "constant":
            return np.full_like(goal.depth, opt.constant_depth_m)
        return meas.depth

    def error_and_jacobian(self, meas: Measurement, goal: Goal, t: float):
        mask = point_mask_rows(meas.measured)
        e = nan_to_zero(point_features(meas.xy) - point_features(goal.xy)) * mask
        mode = self.cfg.ibvs.interaction
        if mode == "desired":
            L = point_interaction(goal.xy, goal.depth)
        else:
            L = point_interaction(nan_to_zero(meas.xy), self.current_depth(meas, goal))
            if mode == "mean":
                L = 0.5 * (L + point_interaction(goal.xy, goal.depth))
        J = nan_to_zero(L) * mask[..., None]
        ones = np.ones(len(e))
        ok = meas.measured.sum(axis=-1) >= MIN_POINTS
        return e, J, np.ones_like(e), ones, ones, ok
