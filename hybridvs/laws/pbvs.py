"""Position-based visual servoing (PBVS) from the estimated target pose.

With ``cd_T_c = cd_T_o c_T_o^-1`` and ``theta_u = theta_u(cd_R_c)``:

* ``translation = "cd_t_c"``: ``e = [cd_t_c, theta_u]``, ``L = [[cd_R_c, 0], [0, L_w]]``; the
  camera centre then moves on a straight line.
* ``translation = "c_t_o"``: ``e = [c_t_o - cd_t_o, theta_u]``, ``L = [[-I, [c_t_o]x], [0, L_w]]``;
  the target origin then moves on a straight line in the image.

``v = -lambda L^+ e`` (ViSP ``vpFeatureTranslation`` + ``vpFeatureThetaU``).
"""

from __future__ import annotations

import numpy as np

from hybridvs.features.pose import (
    pose_features_cdc,
    pose_interaction_cdc,
    translation_cto_interaction,
)
from hybridvs.geometry import log3, log3_jacobian
from hybridvs.laws.base import Goal, Measurement, ServoLaw, current_to_desired, zero_where_not

MIN_POINTS = 4  # pose estimation


class PBVS(ServoLaw):
    """PBVS with the translation feature ``cd_t_c`` or ``c_t_o``."""

    def error_and_jacobian(self, meas: Measurement, goal: Goal, t: float):
        ok = meas.has_pose
        cdc = current_to_desired(meas, goal)
        if self.cfg.pbvs.translation == "cd_t_c":
            e = pose_features_cdc(cdc)
            J = pose_interaction_cdc(cdc)
        else:
            tu = log3(cdc[..., :3, :3])
            c_t_o = meas.c_T_o[..., :3, 3]
            e = np.concatenate([c_t_o - goal.cd_T_o[..., :3, 3], tu], axis=-1)
            J = np.zeros((*e.shape[:-1], 6, 6))
            J[..., :3, :] = translation_cto_interaction(c_t_o)
            J[..., 3:, 3:] = log3_jacobian(cdc[..., :3, :3])
        e, J = zero_where_not(ok, e, J)
        return e, J, None, (1.0, 1.0), ok
