"""Model-free 5D laws (paper Sec. III-B) and a model-free PBVS.

No target model: the 3D features are relative camera poses estimated from the images
(:mod:`hybridvs.modelfree`): ``c0_T_c`` (current w.r.t. initial, ``Measurement.c0_T_c``) and
``c0_T_cd`` (desired w.r.t. initial, ``Goal.c0_T_cd``).

Paper form (``rotation_error = "paper"``)::

    e_p  = [c0_t_c - c0_t_cd,  theta_u(c0_R_c) - theta_u(c0_R_cd)],
    J_p  = [[c0_R_c, 0], [0, L_w(theta_u(c0_R_c))]],
    J_p* = [[c0_R_cd, 0], [0, L_w(theta_u(c0_R_cd))]].

``d c0_t_c / dt = c0_R_c v`` because ``c0_T_c`` moves by the body twist (``c0_T_c exp6(v dt)``),
and ``d theta_u(c0_R_c) / dt = L_w(theta_u(c0_R_c)) omega`` with the same ``L_w`` as for
``cd_R_c`` (:func:`~hybridvs.geometry.log3_jacobian`): the formula holds for the
rotation of the moving camera w.r.t. *any* fixed frame (tests check it by finite differences).

The difference of two theta-u vectors is zero only at ``c0_R_c = c0_R_cd`` (theta-u is
one-to-one below pi) but it is not a rotation error: its norm is not the angle between the two
rotations and its gradient flow is not the geodesic. ``rotation_error = "geodesic"`` uses
``theta_u(c0_R_cd^T c0_R_c) = theta_u(cd_R_c)`` with ``L_w(theta_u(cd_R_c))`` (``J_p*`` block
``I``), which is the model-based rotation feature computed from the model-free poses.

Model-free PBVS (``pbvs-mf``): ``cd_T_c = c0_T_cd^-1 c0_T_c``, ``e = [cd_t_c, theta_u(cd_R_c)]``,
``L = [[cd_R_c, 0], [0, L_w]]``: the camera centre moves on a straight line in the desired
frame, as with the model-based PBVS (``pbvs`` with ``translation = "cd_t_c"``).

Rows whose ``c0_T_c`` or ``c0_T_cd`` is missing (``None`` or non-finite) get ``ok = False``
(zero twist); the model-based ``c_T_o`` is not used.
"""

from __future__ import annotations

import dataclasses
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from hybridvs.config import LawConfig
from hybridvs.features.pose import pose_features_cdc, pose_interaction_cdc
from hybridvs.geometry import inv_pose, log3, log3_jacobian
from hybridvs.laws import hybrid
from hybridvs.laws.base import Goal, Measurement, ServoLaw, zero_where_not

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

MIN_POINTS = 6  # two-view estimation of c0_T_cd

RotationError = Literal["paper", "geodesic"]


def model_free_available(meas: Measurement, goal: Goal) -> BoolArray:
    """``(B,)`` rows with finite ``meas.c0_T_c`` and ``goal.c0_T_cd``."""
    B = len(meas.xy)
    if meas.c0_T_c is None or goal.c0_T_cd is None:
        return np.zeros(B, dtype=bool)
    return np.all(np.isfinite(meas.c0_T_c), axis=(-2, -1)) & np.all(
        np.isfinite(goal.c0_T_cd), axis=(-2, -1)
    )


def model_free_pose_error(
    c0_T_c: FloatArray, c0_T_cd: FloatArray, rotation_error: RotationError = "paper"
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(e_p (B, 6), J_p (B, 6, 6), J_p* (B, 6, 6))`` of the model-free pose features.

    Args:
        c0_T_c: Current pose in the initial frame ``(B, 4, 4)``.
        c0_T_cd: Desired pose in the initial frame ``(B, 4, 4)``.
        rotation_error: ``"paper"``: ``theta_u(c0_R_c) - theta_u(c0_R_cd)``;
            ``"geodesic"``: ``theta_u(c0_R_cd^T c0_R_c)``.
    """
    R = c0_T_c[..., :3, :3]
    Rd = c0_T_cd[..., :3, :3]
    B = len(c0_T_c)
    e = np.empty((B, 6))
    e[:, :3] = c0_T_c[..., :3, 3] - c0_T_cd[..., :3, 3]
    J = np.zeros((B, 6, 6))
    Js = np.zeros((B, 6, 6))
    J[:, :3, :3] = R
    Js[:, :3, :3] = Rd
    if rotation_error == "paper":
        tu, tud = log3(R), log3(Rd)
        e[:, 3:] = tu - tud
        J[:, 3:, 3:] = log3_jacobian(R)
        Js[:, 3:, 3:] = log3_jacobian(Rd)
    else:
        cdR = np.swapaxes(Rd, -1, -2) @ R
        e[:, 3:] = log3(cdR)
        J[:, 3:, 3:] = log3_jacobian(cdR)
        Js[:, 3:, 3:] = np.eye(3)
    return e, J, Js


class _ModelFreeHybrid(hybrid.Hybrid):
    """Mixin logic: the pose part from ``c0_T_c``/``c0_T_cd``; ``ok`` from their presence.

    Args:
        cfg: Law configuration (the ``[law.hybrid]`` table applies as for the model-based laws).
        rotation_error: ``"paper"`` or ``"geodesic"``; default ``cfg.hybrid.rotation_error``.
    """

    def __init__(self, cfg: LawConfig, rotation_error: RotationError | None = None) -> None:
        super().__init__(cfg)
        self.rotation_error = (
            cfg.hybrid.rotation_error if rotation_error is None else rotation_error
        )

    def pose_error_and_jacobians(self, meas: Measurement, goal: Goal):
        ok = model_free_available(meas, goal)
        eye = np.broadcast_to(np.eye(4), (len(ok), 4, 4))
        c0c = np.where(ok[:, None, None], meas.c0_T_c if meas.c0_T_c is not None else eye, eye)
        c0cd = np.where(ok[:, None, None], goal.c0_T_cd if goal.c0_T_cd is not None else eye, eye)
        return model_free_pose_error(c0c, c0cd, self.rotation_error)

    def error_and_jacobian(self, meas: Measurement, goal: Goal, t: float):
        # The base class takes ``ok`` from ``meas.has_pose`` (finite c_T_o); hand it a proxy
        # whose c_T_o is finite exactly where the model-free estimates exist.
        ok = model_free_available(meas, goal)
        proxy_pose = np.where(ok[:, None, None], np.eye(4), np.nan)
        return super().error_and_jacobian(dataclasses.replace(meas, c_T_o=proxy_pose), goal, t)


class JTCModelFree(_ModelFreeHybrid, hybrid.JTC):
    """Model-free Jacobian transpose control."""


class JPCModelFree(_ModelFreeHybrid, hybrid.JPC):
    """Model-free Jacobian pseudo-inverse control (the paper's "model-free JPC")."""


class TMJCModelFree(_ModelFreeHybrid, hybrid.TMJC):
    """Model-free transpose of the mean Jacobian."""


class PMJCModelFree(_ModelFreeHybrid, hybrid.PMJC):
    """Model-free pseudo-inverse of the mean Jacobian."""


class PBVSModelFree(ServoLaw):
    """PBVS on ``cd_T_c = c0_T_cd^-1 c0_T_c``: ``v = -lambda L^+ [cd_t_c, theta_u(cd_R_c)]``."""

    def error_and_jacobian(self, meas: Measurement, goal: Goal, t: float):
        ok = model_free_available(meas, goal)
        eye = np.broadcast_to(np.eye(4), (len(ok), 4, 4))
        c0c = np.where(ok[:, None, None], meas.c0_T_c if meas.c0_T_c is not None else eye, eye)
        c0cd = np.where(ok[:, None, None], goal.c0_T_cd if goal.c0_T_cd is not None else eye, eye)
        cdc = inv_pose(c0cd) @ c0c
        e = pose_features_cdc(cdc)
        e, J = zero_where_not(ok, e, pose_interaction_cdc(cdc))
        return e, J, None, (1.0, 1.0), ok
