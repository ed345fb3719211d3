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

from hybridvs.features.points import point_interaction
from hybridvs.laws.base import (
    Goal,
    Measurement,
    ServoLaw,
    image_error_and_jacobian,
    nan_to_zero,
)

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
        mode = self.cfg.ibvs.interaction
        L = None
        if mode == "desired":
            L = goal.interaction
        elif mode == "mean" or self.cfg.ibvs.depth != "true":
            L = point_interaction(nan_to_zero(meas.xy), self.current_depth(meas, goal))
            if mode == "mean":
                L = 0.5 * (L + goal.interaction)
        e, J = image_error_and_jacobian(meas, goal, L)
        ok = meas.measured.sum(axis=-1) >= MIN_POINTS
        return e, J, None, (1.0, 1.0), ok
