"""2 1/2 D visual servoing (Malis, Chaumette & Boudet 1999).

``e = [x - x*, y - y*, log(Z / Z*), theta_u(cd_R_c)]`` of one reference point and
``v = -lambda L^+ e`` with the interaction matrix of
:func:`hybridvs.features.twohalfd.twohalfd_interaction`. The rotation comes from the pose estimate
(model-based); the depth ratio from the estimated depth of the reference point.
"""

from __future__ import annotations

import numpy as np

from hybridvs.features.twohalfd import twohalfd_features, twohalfd_interaction
from hybridvs.laws.base import Goal, Measurement, ServoLaw, current_to_desired, zero_where_not

MIN_POINTS = 4


class TwoHalfD(ServoLaw):
    """2.5D VS on the reference point ``cfg.twohalfd.reference_point``."""

    def error_and_jacobian(self, meas: Measurement, goal: Goal, t: float):
        k = self.cfg.twohalfd.reference_point
        ok = meas.has_pose & meas.measured[:, k]
        cdR = current_to_desired(meas, goal)[..., :3, :3]
        s = twohalfd_features(meas.xy[:, k], meas.depth[:, k], goal.depth[:, k], cdR)
        s_star = np.zeros_like(s)
        s_star[:, :2] = goal.xy[:, k]
        J = twohalfd_interaction(meas.xy[:, k], meas.depth[:, k], cdR)
        e, J = zero_where_not(ok, s - s_star, J)
        return e, J, None, (1.0, 1.0), ok
