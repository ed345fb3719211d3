"""Common structure of the servo laws: inputs, outputs and the solve step.

Every law builds an error ``e`` and a Jacobian ``J`` (``de/dt = J v``) from a
:class:`Measurement` and a :class:`Goal`, then commands

* ``v = -lambda J^+ e`` (``solver = "pinv"``, Gauss-Newton), or
* ``v = -lambda J^T e`` (``solver = "transpose"``, gradient descent),

followed by the optional saturation. Rows of points that are not measured are zeroed in both
``e`` and ``J`` (they then neither pull the pseudo-inverse nor the transpose). All arrays carry a
leading batch axis ``B``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from hybridvs.camera import project
from hybridvs.config import LawConfig
from hybridvs.features.points import point_features, point_interaction
from hybridvs.geometry import inv_pose, transform_points
from hybridvs.laws.gain import gain_value, saturate
from hybridvs.laws.linalg import pinv_solve, transpose_solve

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass
class Measurement:
    """What a law may use at one iteration (batched).

    Attributes:
        xy: Measured normalized image points ``(B, N, 2)``, NaN where not measured.
        measured: ``(B, N)`` mask of measured points.
        depth: Depth estimates of the points ``(B, N)`` (m), used in interaction matrices.
        c_T_o: Estimated pose of the target in the camera frame ``(B, 4, 4)``; NaN when no
            estimate is available (too few points).
        c0_T_c: Model-free estimate of the current camera pose relative to the initial one
            ``(B, 4, 4)`` (two-view geometry + odometry), or ``None`` when not estimated.
    """

    xy: FloatArray
    measured: BoolArray
    depth: FloatArray
    c_T_o: FloatArray
    c0_T_c: FloatArray | None = None

    @property
    def has_pose(self) -> BoolArray:
        """``(B,)`` mask of batch entries with a finite pose estimate."""
        return np.all(np.isfinite(self.c_T_o), axis=(-2, -1))


@dataclass
class Goal:
    """The desired features, computed once from the desired pose ``cd_T_o`` (batched).

    Attributes:
        xy: Desired normalized points ``(B, N, 2)``.
        depth: Desired depths ``(B, N)``.
        cd_T_o: Desired pose of the target in the camera frame ``(B, 4, 4)``.
        c0_T_cd: Model-free estimate of the desired camera pose relative to the initial one
            ``(B, 4, 4)`` (from the initial and desired images), or ``None``.
    """

    xy: FloatArray
    depth: FloatArray
    cd_T_o: FloatArray
    c0_T_cd: FloatArray | None = None

    @cached_property
    def interaction(self) -> FloatArray:
        """``L(s*, Z*)`` ``(B, 2N, 6)``, constant over a run (computed once)."""
        return point_interaction(self.xy, self.depth)

    @classmethod
    def from_pose(cls, cd_T_o: FloatArray, points_o: FloatArray) -> Goal:
        """Project the target points ``(N, 3)`` at the desired pose(s) ``(B, 4, 4)``."""
        xy, Z = project(transform_points(cd_T_o, points_o))
        return cls(xy=xy, depth=Z, cd_T_o=cd_T_o)


@dataclass
class LawOutput:
    """Result of one law evaluation (batched).

    Attributes:
        twist: Commanded camera twist ``(B, 6)`` (zero where ``ok`` is false).
        error: The law's (unweighted) error vector ``(B, m)``.
        gain: ``lambda`` used ``(B,)``.
        lambda1: 2D weight ``(B,)`` (1 for non-hybrid laws).
        lambda2: 3D weight ``(B,)`` (1 for non-hybrid laws).
        ok: ``(B,)`` whether the law had the features it needs.
    """

    twist: FloatArray
    error: FloatArray
    gain: FloatArray
    lambda1: FloatArray
    lambda2: FloatArray
    ok: BoolArray


def current_to_desired(meas: Measurement, goal: Goal) -> FloatArray:
    """``cd_T_c = cd_T_o @ c_T_o^-1`` from the pose estimate (NaN where it is missing)."""
    return goal.cd_T_o @ inv_pose(meas.c_T_o)


def point_mask_rows(measured: BoolArray) -> FloatArray:
    """Row mask ``(B, 2N)`` of the stacked point features (1 measured, 0 not)."""
    return np.repeat(measured.astype(float), 2, axis=-1)


def nan_to_zero(a: FloatArray) -> FloatArray:
    """Replace non-finite entries by 0 (for masked rows)."""
    return np.where(np.isfinite(a), a, 0.0)


def image_error_and_jacobian(
    meas: Measurement, goal: Goal, L: FloatArray | None = None
) -> tuple[FloatArray, FloatArray]:
    """``e_i = s - s*`` ``(B, 2N)`` and ``J_i`` ``(B, 2N, 6)`` with unmeasured rows zeroed.

    Args:
        meas: The measurement; ``J_i = L(s, Z)`` from its points and depths unless given.
        goal: The desired points.
        L: An interaction matrix to use instead (e.g. the desired or mean one).
    """
    if meas.measured.all():  # fast path: every point measured, nothing to mask
        e = point_features(meas.xy) - point_features(goal.xy)
        return e, (point_interaction(meas.xy, meas.depth) if L is None else L)
    mask = point_mask_rows(meas.measured)
    xy = nan_to_zero(meas.xy)
    e = nan_to_zero(point_features(meas.xy) - point_features(goal.xy)) * mask
    if L is None:
        depth = np.where(meas.measured, meas.depth, 1.0)
        L = point_interaction(xy, depth)
    return e, nan_to_zero(L) * mask[..., None]


def zero_where_not(ok: BoolArray, *arrays: FloatArray) -> tuple[FloatArray, ...]:
    """Zero (and clean of NaN) the batch entries where ``ok`` is false."""
    if ok.all():
        return arrays
    return tuple(
        np.where(ok.reshape(-1, *([1] * (a.ndim - 1))), nan_to_zero(a), 0.0) for a in arrays
    )


class ServoLaw(ABC):
    """Base class: subclasses implement :meth:`error_and_jacobian`.

    Attributes:
        cfg: The law configuration.
        solver: ``"pinv"`` or ``"transpose"``.
        gain_factor: Extra constant factor on the gain (the paper's TMJC convention).
    """

    solver: str = "pinv"
    gain_factor: float = 1.0

    def __init__(self, cfg: LawConfig) -> None:
        self.cfg = cfg

    @abstractmethod
    def error_and_jacobian(
        self, meas: Measurement, goal: Goal, t: float
    ) -> tuple[FloatArray, FloatArray, FloatArray | None, tuple[float, float], BoolArray]:
        """Return ``(e, J, row_weights, weights_2d_3d, ok)``.

        ``e (B, m)`` and ``J (B, m, 6)`` are finite (masked rows set to zero);
        ``row_weights (m,)`` multiplies the rows before solving (``None``: all ones);
        ``weights_2d_3d = (lambda1, lambda2)`` for the record.
        """

    def compute(self, meas: Measurement, goal: Goal, t: float = 0.0) -> LawOutput:
        """Evaluate the law at time ``t`` (s)."""
        e, J, w, (lam1, lam2), ok = self.error_and_jacobian(meas, goal, t)
        lam = gain_value(self.cfg.gain, e) * self.gain_factor
        v = self.solve(J, e, w)
        v *= -lam[:, None]
        v = saturate(v, self.cfg.saturation)
        if not (ok.all() and np.isfinite(v).all()):
            v = np.where(ok[:, None] & np.all(np.isfinite(v), axis=-1, keepdims=True), v, 0.0)
        B = len(e)
        return LawOutput(
            twist=v, error=e, gain=lam, lambda1=np.full(B, lam1), lambda2=np.full(B, lam2), ok=ok
        )

    def solve(self, J: FloatArray, e: FloatArray, w: FloatArray | None) -> FloatArray:
        """``J^+ e`` or ``J^T e`` with row weights ``w`` (applied to ``e`` only for the
        transpose, and as ``sqrt(w)`` on both ``J`` and ``e`` for the pseudo-inverse)."""
        if self.solver == "transpose":
            return transpose_solve(J, e if w is None else w * e)
        if w is not None:
            sw = np.sqrt(w)
            J, e = sw[:, None] * J, sw * e
        return pinv_solve(J, e, self.cfg.pinv.threshold, self.cfg.pinv.damping)
