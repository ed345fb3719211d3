"""Tracking ``c0_T_c`` with an iterated error-state EKF (odometry prediction, image correction).

**State.** The pose ``T = c0_T_c`` and the target points ``X_k`` in the initial frame ``c0``
(``k = 1..N``). The error state is ``d = [xi (6), dX (3N)]`` with ``T = T_hat exp6(xi)`` (right,
body-frame perturbation) and ``X = X_hat + dX``; its covariance is ``P`` ((6+3N) x (6+3N)).
``c0`` is the reference: ``T = I`` exactly at the start (zero pose covariance); the scale is
carried by the odometry and by the prior of the structure.

**Prediction** (process model) with the odometry twist ``u`` over ``dt``:
``T <- T exp6(u dt)``; the error propagates as ``xi <- Ad(exp6(-u dt)) xi + w`` with
``w ~ N(0, Q)``, ``Q = diag(s_lin^2 I3, s_ang^2 I3) dt^2`` (velocity white noise); ``X`` is static.
``Ad([R, p]) = [[R, [p]x R], [0, R]]``.

**Correction** (measurement model) with the current normalized points ``x_k``:
``x_k = pi(T^-1 X_k) + v_k``, ``v_k ~ N(0, sigma^2 I2)``. Since the points are anchored on their
initial rays by the prior, this is the two-view geometry of the initial and current images:
eliminating the unknown depth of ``X_k`` along its initial ray leaves exactly the epipolar
constraint (the residual orthogonal to the epipolar line), while the prior on the depths keeps
the correction well-posed when the baseline vanishes (then ``x_k ~ pi(R^T m0_k)``, the infinite
homography, and only the rotation is corrected; the translation follows the prediction).
Jacobians, with ``p = T^-1 X_k = R^T (X_k - t)`` and ``dpi/dp = [[1, 0, -x], [0, 1, -y]] / Z``:
``dp/dxi = [-I, [p]x]`` (so ``dpi/dxi`` is the point interaction matrix) and
``dp/dX_k = R^T``. The update is the iterated EKF (Gauss-Newton on the MAP cost,
``d_{i+1} = K_i (r_i + H_i d_i)``, ``K_i = P H_i^T (H_i P H_i^T + sigma^2 I)^-1``), with the
Joseph-form covariance. Points with a predicted depth below :data:`MIN_DEPTH_M` are skipped.
Everything is deterministic (no sampling).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hybridvs.errors import EstimationError
from hybridvs.geometry import exp6, inv_pose, skew

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: Points predicted closer than this (m) to the camera plane are not used.
MIN_DEPTH_M = 1e-3


def adjoint(T: ArrayLike) -> FloatArray:
    """Adjoint ``Ad(T) = [[R, [p]x R], [0, R]]`` of ``T = [R, p]`` acting on ``[v, w]``."""
    T = np.asarray(T, dtype=float)
    R, p = T[:3, :3], T[:3, 3]
    A = np.zeros((6, 6))
    A[:3, :3] = R
    A[:3, 3:] = skew(p) @ R
    A[3:, 3:] = R
    return A


def structure_covariance(
    points: ArrayLike, along_std_rel: ArrayLike, lateral_std: float, scale_rel_std: float
) -> FloatArray:
    """Prior covariance ``(3N, 3N)`` of points ``X_k`` (initial frame) seen on their initial rays.

    ``Sigma = scale_rel_std^2 vec(X) vec(X)^T + blockdiag_k(
    (|X_k| along_std_rel_k)^2 u_k u_k^T + (Z_k lateral_std)^2 (I - u_k u_k^T))``,
    ``u_k = X_k / |X_k|``: one shared scale (the scale prior) plus independent depth errors along
    each ray and the image noise across it.

    Args:
        points: ``(N, 3)`` points in the initial camera frame (in front of it).
        along_std_rel: ``(N,)`` relative std of each depth beyond the shared scale.
        lateral_std: Image noise (normalized units) of the initial observations.
        scale_rel_std: Relative std of the common scale.
    """
    X = np.asarray(points, dtype=float)
    n = len(X)
    r = np.linalg.norm(X, axis=-1)
    u = X / r[:, None]
    uu = np.einsum("ni,nj->nij", u, u)
    a = (r * np.broadcast_to(along_std_rel, (n,))) ** 2
    lat = (X[:, 2] * lateral_std) ** 2
    blocks = a[:, None, None] * uu + lat[:, None, None] * (np.eye(3) - uu)
    S = scale_rel_std**2 * np.outer(X.ravel(), X.ravel())
    for k in range(n):
        S[3 * k : 3 * k + 3, 3 * k : 3 * k + 3] += blocks[k]
    return S


@dataclass(frozen=True)
class UpdateInfo:
    """Diagnostics of one correction.

    Attributes:
        n_used: Points used.
        nis: Normalized innovation squared per degree of freedom (about 1 when consistent).
        translation_gain: ``1 - sqrt(tr P_t+ / tr P_t-)``: how much the image constrained the
            translation (0 at zero baseline, where the prediction is kept).
    """

    n_used: int
    nis: float
    translation_gain: float


class PoseTracker:
    """Iterated error-state EKF of ``c0_T_c`` and the structure (one task).

    Args:
        points_c0: Initial structure ``(N, 3)`` in the initial frame (NaN rows: not tracked).
        points_cov: Its covariance ``(3N, 3N)`` (rows of NaN points are ignored).
        iterations: Gauss-Newton iterations per correction.
    """

    def __init__(self, points_c0: ArrayLike, points_cov: ArrayLike, iterations: int = 3) -> None:
        X = np.asarray(points_c0, dtype=float)
        self.tracked: BoolArray = np.all(np.isfinite(X), axis=-1)
        if not np.any(self.tracked):
            raise EstimationError("tracker needs at least one initial point")
        self.X = np.where(self.tracked[:, None], X, 0.0)
        n = len(X)
        self.P = np.zeros((6 + 3 * n, 6 + 3 * n))
        C = np.asarray(points_cov, dtype=float)
        rows = np.repeat(self.tracked, 3)
        self.P[6:, 6:] = np.where(np.outer(rows, rows), np.nan_to_num(C), 0.0)
        self.P[6:, 6:] += np.diag(np.where(rows, 0.0, 1.0))  # untracked: dummy, unobserved
        self.T = np.eye(4)
        self.iterations = iterations

    @property
    def depth(self) -> FloatArray:
        """Depths of the points in the current camera ``(N,)`` (NaN if not tracked)."""
        p = (self.X - self.T[:3, 3]) @ self.T[:3, :3]
        return np.where(self.tracked, p[:, 2], np.nan)

    def predict(self, twist: ArrayLike, dt: float, std_lin: float, std_ang: float) -> None:
        """Move by the odometry twist ``(6,)`` held for ``dt``; add the process noise."""
        D = exp6(np.asarray(twist, dtype=float) * dt)
        self.T = self.T @ D
        F = adjoint(inv_pose(D))
        P = self.P
        P[:6, :] = F @ P[:6, :]
        P[:, :6] = P[:, :6] @ F.T
        P[:6, :6] += np.diag([std_lin**2] * 3 + [std_ang**2] * 3) * dt * dt

    def _linearize(
        self, T: FloatArray, X: FloatArray, idx: NDArray[np.int64]
    ) -> tuple[FloatArray, FloatArray, BoolArray]:
        """Predicted points ``(M, 2)``, Jacobian ``(2M, 6+3N)`` and the depth-valid mask."""
        p = (X[idx] - T[:3, 3]) @ T[:3, :3]
        Z = p[:, 2]
        ok = Z > MIN_DEPTH_M
        Zs = np.where(ok, Z, 1.0)
        x, y = p[:, 0] / Zs, p[:, 1] / Zs
        m = len(idx)
        dpi = np.zeros((m, 2, 3))
        dpi[:, 0, 0] = dpi[:, 1, 1] = 1.0 / Zs
        dpi[:, 0, 2] = -x / Zs
        dpi[:, 1, 2] = -y / Zs
        dp_dxi = np.concatenate([np.broadcast_to(-np.eye(3), (m, 3, 3)), skew(p)], axis=-1)
        H = np.zeros((m, 2, self.P.shape[0]))
        H[:, :, :6] = dpi @ dp_dxi
        dX = dpi @ T[:3, :3].T  # dp/dX = R^T
        for j, k in enumerate(idx):
            H[j, :, 6 + 3 * k : 9 + 3 * k] = dX[j]
        return np.stack([x, y], axis=-1), H.reshape(2 * m, -1), ok

    def correct(self, xy: ArrayLike, measured: ArrayLike, sigma: float) -> UpdateInfo:
        """Iterated EKF correction with the current normalized points ``(N, 2)``.

        Args:
            xy: Measured normalized points ``(N, 2)``.
            measured: ``(N,)`` mask.
            sigma: Image noise std (normalized units), > 0.

        Returns:
            :class:`UpdateInfo`; with no usable point the state is left unchanged.
        """
        xy = np.asarray(xy, dtype=float)
        use = np.asarray(measured, dtype=bool) & self.tracked & np.all(np.isfinite(xy), axis=-1)
        idx = np.flatnonzero(use)
        if len(idx) == 0:
            return UpdateInfo(0, float("nan"), 0.0)
        n_state = self.P.shape[0]
        d = np.zeros(n_state)
        P = self.P
        for _ in range(self.iterations):
            T = self.T @ exp6(d[:6])
            X = self.X + d[6:].reshape(-1, 3)
            h, H, ok = self._linearize(T, X, idx)
            rows = np.repeat(ok, 2)
            if not np.any(rows):
                return UpdateInfo(0, float("nan"), 0.0)
            H = H[rows]
            r = (xy[idx] - h).ravel()[rows]
            S = H @ P @ H.T + sigma**2 * np.eye(len(r))
            K = np.linalg.solve(S, H @ P).T
            d = K @ (r + H @ d)
        nis = float(r @ np.linalg.solve(S, r)) / len(r)
        prior_t = np.trace(P[:3, :3])
        A = np.eye(n_state) - K @ H
        self.P = A @ P @ A.T + sigma**2 * (K @ K.T)
        self.P = 0.5 * (self.P + self.P.T)
        self.T = self.T @ exp6(d[:6])
        self.X = self.X + d[6:].reshape(-1, 3)
        gain = 1.0 - np.sqrt(np.trace(self.P[:3, :3]) / prior_t) if prior_t > 0 else 0.0
        return UpdateInfo(int(np.sum(ok)), nis, float(gain))
