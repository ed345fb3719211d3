"""The paper's 5D (hybrid 2D/3D) laws on the stacked error ``e = [e_i; e_p]``.

Image part (``2N`` rows): ``e_i = s - s*``, ``J_i = L(s, Z)`` (paper eq. (18)).
Pose part (6 rows, model-based, paper eq. (17)): ``e_p = [cd_t_c, theta_u(cd_R_c)]``,
``J_p = [[cd_R_c, 0], [0, L_w]]``. At the desired pose ``J* = [L(s*, Z*); I_6]``.

With ``W = diag(lambda1 I_2N, lambda2 I_6)`` (paper Sec. IV-C):

* ``jtc``:  ``v = -lambda J^T W e``                    (gradient of ``lambda1 E2D + lambda2 E3D``)
* ``jpc``:  ``v = -lambda (W^1/2 J)^+ W^1/2 e``         (Gauss-Newton)
* ``tmjc``: ``v = -k lambda J_mean^T W e``, ``J_mean = (J + J*) / 2``, ``k = 1`` or the paper's 4
* ``pmjc``: ``v = -lambda (W^1/2 J_mean)^+ W^1/2 e``    (= the paper's eq. (12))

``weighting = "error"`` replaces the weighted least squares of jpc/pmjc by the paper's eq. (29),
``v = -lambda J^+ W e``. With ``lambda1 = lambda2 = 1`` all forms coincide with the paper's
eqs. (24) and (26).
"""

from __future__ import annotations

import numpy as np

from hybridvs.config import LawConfig, WeightsConfig
from hybridvs.features.pose import pose_features_cdc, pose_interaction_cdc
from hybridvs.laws.base import (
    Goal,
    Measurement,
    ServoLaw,
    current_to_desired,
    image_error_and_jacobian,
    zero_where_not,
)
from hybridvs.laws.linalg import pinv_solve

MIN_POINTS = 4
_I6 = np.eye(6)


def hybrid_weights(cfg: WeightsConfig, t: float) -> tuple[float, float]:
    """``(lambda1, lambda2)`` at time ``t`` for the configured weighting mode."""
    if cfg.mode == "importance":
        s = cfg.omega_2d + cfg.omega_3d
        return cfg.omega_2d / s, cfg.omega_3d / s
    if cfg.mode == "schedule":
        m = cfg.min_weight
        lam2 = m + (1.0 - 2.0 * m) * np.exp(-t / cfg.tau_s)
        return 1.0 - lam2, lam2
    return cfg.lambda1, cfg.lambda2


class Hybrid(ServoLaw):
    """Stacked 2D + 3D law; subclasses choose the solver and the Jacobian (current or mean)."""

    use_mean: bool = False

    def __init__(self, cfg: LawConfig) -> None:
        super().__init__(cfg)
        if self.solver == "transpose" and self.use_mean and cfg.hybrid.tmjc_gain == "paper":
            self.gain_factor = 4.0

    def pose_error_and_jacobians(
        self, meas: Measurement, goal: Goal
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Model-based pose part: ``(e_p (B, 6), J_p (B, 6, 6), J_p* (B, 6, 6))``."""
        cdc = current_to_desired(meas, goal)
        eye = np.broadcast_to(_I6, (len(cdc), 6, 6))
        s = pose_features_cdc(cdc)
        return s, pose_interaction_cdc(cdc), eye

    def error_and_jacobian(self, meas: Measurement, goal: Goal, t: float):
        ok = meas.has_pose
        e_i, J_i = image_error_and_jacobian(meas, goal)
        e_p, J_p, J_p_star = self.pose_error_and_jacobians(meas, goal)
        e = np.concatenate([e_i, e_p], axis=-1)
        J = np.concatenate([J_i, J_p], axis=-2)
        if self.use_mean:
            _, J_i_star = image_error_and_jacobian(meas, goal, goal.interaction)
            J = 0.5 * (J + np.concatenate([J_i_star, J_p_star], axis=-2))
        e, J = zero_where_not(ok, e, J)
        lam1, lam2 = hybrid_weights(self.cfg.hybrid.weights, t)
        w = None
        if lam1 != 1.0 or lam2 != 1.0:
            w = np.full(e.shape[-1], lam2)
            w[: e_i.shape[-1]] = lam1
        return e, J, w, (lam1, lam2), ok

    def solve(self, J: np.ndarray, e: np.ndarray, w: np.ndarray | None) -> np.ndarray:
        if self.solver == "pinv" and self.cfg.hybrid.weighting == "error" and w is not None:
            return pinv_solve(J, w * e, self.cfg.pinv.threshold, self.cfg.pinv.damping)
        return super().solve(J, e, w)


class JTC(Hybrid):
    """Jacobian transpose control (paper eq. (24))."""

    solver = "transpose"


class JPC(Hybrid):
    """Jacobian pseudo-inverse control (paper eq. (26))."""

    solver = "pinv"


class TMJC(Hybrid):
    """Transpose of the mean of the Jacobians (paper eq. (11))."""

    solver = "transpose"
    use_mean = True


class PMJC(Hybrid):
    """Pseudo-inverse of the mean of the Jacobians (paper eq. (12))."""

    solver = "pinv"
    use_mean = True
