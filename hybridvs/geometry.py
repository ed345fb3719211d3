"""Rigid-body geometry on SO(3) and SE(3), batched over leading axes.

Conventions (see ``shared/CONVENTIONS.md``):

* A pose ``a_T_b`` is a 4x4 homogeneous matrix mapping coordinates in frame ``b`` to frame
  ``a``: ``p_a = a_T_b @ p_b``.
* Rotations are exchanged as theta-u vectors ``theta * u`` (axis times angle, radians).
* A twist ``v = [vx, vy, vz, wx, wy, wz]`` is linear first, expressed in the moving (body) frame.

Every function accepts arrays with arbitrary leading batch dimensions ``(...)`` so that the
servo laws can run many tasks at once. The formulas are the closed forms of Pinocchio's
``exp3/log3/exp6`` (and ViSP's ``vpExponentialMap::direct``); ``tests/test_geometry.py`` checks
them against Pinocchio to 1e-12.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hybridvs.errors import GeometryError

FloatArray = NDArray[np.float64]

_SMALL = 1e-8

#: Linear map from ``v`` to the 9 entries of ``[v]x`` (row-major): ``vec([v]x) = v @ _SKEW``.
_SKEW = np.zeros((3, 9))
for _k, (_i, _j) in enumerate(((2, 1), (0, 2), (1, 0))):
    _SKEW[_k, 3 * _i + _j] = 1.0
    _SKEW[_k, 3 * _j + _i] = -1.0


def skew(v: ArrayLike) -> FloatArray:
    """Cross-product matrix ``[v]x`` with ``[v]x @ w = v x w``.

    Args:
        v: Vectors of shape ``(..., 3)``.

    Returns:
        Matrices of shape ``(..., 3, 3)``.
    """
    v = np.asarray(v, dtype=float)
    return (v @ _SKEW).reshape(*v.shape[:-1], 3, 3)


_I3 = np.eye(3)
#: Flat (row-major) indices of ``vee(R - R^T) = R[_VEE_PLUS] - R[_VEE_MINUS]``.
_VEE_PLUS = np.array([7, 2, 3])
_VEE_MINUS = np.array([5, 6, 1])


def sinc(x: ArrayLike) -> FloatArray:
    """Unnormalised sinc, ``sin(x) / x`` with ``sinc(0) = 1`` (ViSP's ``vpMath::sinc``).

    ``sin(x) / x`` is accurate for every ``x != 0`` in floating point; adding ``1e-300`` to
    ``|x|`` (which changes no representable ``|x| > 1e-284``) makes ``x = 0`` give exactly 1.
    """
    xs = np.abs(np.asarray(x, dtype=float)) + 1e-300
    return np.sin(xs) / xs


def sinc_nonneg(x: FloatArray) -> FloatArray:
    """:func:`sinc` of an array known to be ``>= 0`` (no absolute value, same result)."""
    xs = x + 1e-300
    return np.sin(xs) / xs


def _norm3(v: FloatArray) -> FloatArray:
    return np.sqrt((v * v).sum(axis=-1))


def _so3_coeffs(theta: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``a = sin t / t``, ``b = (1 - cos t) / t^2 = sinc(t/2)^2 / 2``, ``c = (1 - a) / t^2``.

    ``a`` and ``b`` are evaluated in forms free of cancellation; ``c`` uses its Taylor expansion
    ``1/6 - t^2/120`` below ``1e-3`` rad.
    """
    a = sinc_nonneg(theta)
    h = sinc_nonneg(0.5 * theta)
    b = 0.5 * (h * h)
    t2 = theta * theta
    if theta.min(initial=1.0) > 1e-3:
        c = (1.0 - a) / t2
    else:
        # Same arithmetic as the branch above wherever theta >= 1e-3 (batch-independent).
        c = np.where(theta < 1e-3, 1.0 / 6.0 - t2 / 120.0, (1.0 - a) / np.maximum(t2, 1e-6))
    return a, b, c


def exp3(theta_u: ArrayLike) -> FloatArray:
    """Rotation matrix of a theta-u vector (Rodrigues).

    ``R = cos t I + sinc(t) [w]x + (1 - cos t) / t^2 w w^T`` with ``w = theta * u``, ``t = |w|``.

    Args:
        theta_u: Rotation vectors, shape ``(..., 3)``.

    Returns:
        Rotation matrices, shape ``(..., 3, 3)``.
    """
    w = np.asarray(theta_u, dtype=float)
    theta = _norm3(w)
    a = sinc(theta)
    b = 0.5 * sinc(0.5 * theta) ** 2
    R = (a[..., None, None] * skew(w)) + b[..., None, None] * (w[..., :, None] * w[..., None, :])
    R += np.cos(theta)[..., None, None] * np.eye(3)
    return R


def log3(R: ArrayLike) -> FloatArray:
    """Theta-u vector of a rotation matrix, ``theta in [0, pi]``.

    Uses ``theta = atan2(|vee(R - R^T)| / 2, (tr R - 1) / 2)``, exact to machine precision for
    small angles; near ``theta = pi`` the axis is read from the symmetric part
    ``(R + R^T) / 2 - cos(theta) I = (1 - cos theta) u u^T`` (see :func:`_log3_near_pi`).

    Args:
        R: Rotation matrices, shape ``(..., 3, 3)``.

    Returns:
        Theta-u vectors, shape ``(..., 3)``.
    """
    R = np.asarray(R, dtype=float)
    Rf = R.reshape(*R.shape[:-2], 9)  # row-major entries R00 R01 R02 R10 ... R22
    vee = Rf[..., _VEE_PLUS] - Rf[..., _VEE_MINUS]  # [R21 - R12, R02 - R20, R10 - R01]
    s = 0.5 * _norm3(vee)
    c = 0.5 * (Rf[..., 0] + Rf[..., 4] + Rf[..., 8] - 1.0)
    theta = np.arctan2(s, c)
    # Regular branch: theta_u = theta / (2 sin theta) * vee.
    out = vee * (0.5 / sinc_nonneg(theta))[..., None]
    near_pi = (1.0 + c) < 1e-4
    if near_pi.any():
        out = np.where(near_pi[..., None], _log3_near_pi(R, c, theta, vee), out)
    return out


def _log3_near_pi(R: FloatArray, c: FloatArray, theta: FloatArray, vee: FloatArray) -> FloatArray:
    """Near ``theta = pi``: ``(R + R^T)/2 - cos(theta) I = (1 - cos theta) u u^T``; the axis is
    the column of the largest diagonal entry, its sign fixed by ``vee(R - R^T)``."""
    B = 0.5 * (R + np.swapaxes(R, -1, -2)) - c[..., None, None] * np.eye(3)
    B = B / np.maximum(1.0 - c, _SMALL)[..., None, None]
    diag = np.diagonal(B, axis1=-2, axis2=-1)
    k = np.argmax(diag, axis=-1)
    col = np.take_along_axis(B, k[..., None, None].repeat(3, axis=-1), axis=-2)[..., 0, :]
    u = col / np.sqrt(np.maximum(np.take_along_axis(diag, k[..., None], axis=-1), _SMALL))
    sign = np.sign(np.sum(u * vee, axis=-1))
    sign = np.where(sign == 0.0, 1.0, sign)
    return (sign * theta)[..., None] * u


def left_jacobian3(theta_u: ArrayLike) -> FloatArray:
    """SO(3) left Jacobian ``V = I + (1 - cos t)/t^2 [w]x + (t - sin t)/t^3 [w]x^2``.

    It maps a body twist's linear part to the translation of ``exp6`` (see :func:`exp6`).
    """
    w = np.asarray(theta_u, dtype=float)
    _, b, c = _so3_coeffs(_norm3(w))
    K = skew(w)
    return np.eye(3) + b[..., None, None] * K + c[..., None, None] * (K @ K)


def exp6(xi: ArrayLike) -> FloatArray:
    """SE(3) exponential of a twist ``xi = [v, w]`` (linear first).

    ``exp6(xi) = [[exp3(w), V(w) v], [0, 1]]`` with ``V`` the left Jacobian of SO(3). Applied on
    the right, ``T @ exp6(v * dt)`` moves frame ``T`` by the body twist ``v`` held for ``dt``,
    which is what ViSP's ``vpSimulatorCamera`` does.

    Args:
        xi: Twists, shape ``(..., 6)``.

    Returns:
        Homogeneous transforms, shape ``(..., 4, 4)``.
    """
    xi = np.asarray(xi, dtype=float)
    w = xi[..., 3:]
    a, b, c = _so3_coeffs(_norm3(w)[..., None, None])  # each (..., 1, 1)
    K = skew(w)
    K2 = K @ K
    bK = b * K
    out = np.zeros((*xi.shape[:-1], 4, 4))
    out[..., :3, :3] = a * K + b * K2 + _I3
    out[..., :3, 3] = ((c * K2 + bK + _I3) @ xi[..., :3, None])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def log6(T: ArrayLike) -> FloatArray:
    """SE(3) logarithm, inverse of :func:`exp6`: returns ``[V(w)^-1 t, w]``."""
    T = np.asarray(T, dtype=float)
    w = log3(T[..., :3, :3])
    v = np.linalg.solve(left_jacobian3(w), T[..., :3, 3][..., None])[..., 0]
    return np.concatenate([v, w], axis=-1)


def make_pose(R: ArrayLike, t: ArrayLike) -> FloatArray:
    """Homogeneous transform from a rotation ``(..., 3, 3)`` and a translation ``(..., 3)``."""
    R = np.asarray(R, dtype=float)
    t = np.asarray(t, dtype=float)
    shape = np.broadcast_shapes(R.shape[:-2], t.shape[:-1])
    out = np.zeros((*shape, 4, 4))
    out[..., :3, :3] = R
    out[..., :3, 3] = t
    out[..., 3, 3] = 1.0
    return out


def pose_from_vector(p: ArrayLike) -> FloatArray:
    """Pose from ViSP's ``vpPoseVector`` layout ``[tx, ty, tz, tux, tuy, tuz]``."""
    p = np.asarray(p, dtype=float)
    return make_pose(exp3(p[..., 3:]), p[..., :3])


def pose_to_vector(T: ArrayLike) -> FloatArray:
    """Inverse of :func:`pose_from_vector`: ``[t, theta_u(R)]``."""
    T = np.asarray(T, dtype=float)
    return np.concatenate([T[..., :3, 3], log3(T[..., :3, :3])], axis=-1)


def inv_pose(T: ArrayLike) -> FloatArray:
    """Inverse of a rigid transform: ``[[R^T, -R^T t], [0, 1]]``."""
    T = np.asarray(T, dtype=float)
    out = np.zeros_like(T)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3:] = -(Rt @ T[..., :3, 3:])
    out[..., 3, 3] = 1.0
    return out


def transform_points(T: ArrayLike, p: ArrayLike) -> FloatArray:
    """Apply ``a_T_b`` to points ``p_b`` of shape ``(..., N, 3)``; returns ``p_a``."""
    T = np.asarray(T, dtype=float)
    p = np.asarray(p, dtype=float)
    return p @ np.swapaxes(T[..., :3, :3], -1, -2) + T[..., None, :3, 3]


def rpy_deg_to_matrix(rpy_deg: ArrayLike) -> FloatArray:
    """Rotation from roll-pitch-yaw angles in degrees: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``.

    This is the URDF / ROS ``rpy`` convention: rotations about the fixed axes x, then y, then z.
    """
    a = np.deg2rad(np.asarray(rpy_deg, dtype=float))
    ex = np.zeros(a.shape)
    ex[..., 0] = a[..., 0]
    ey = np.zeros(a.shape)
    ey[..., 1] = a[..., 1]
    ez = np.zeros(a.shape)
    ez[..., 2] = a[..., 2]
    return exp3(ez) @ exp3(ey) @ exp3(ex)


def rotation_angle(R: ArrayLike) -> FloatArray:
    """Geodesic angle of a rotation, ``|log3(R)|`` in radians."""
    return np.linalg.norm(log3(R), axis=-1)


def check_rotation(R: ArrayLike, tol: float = 1e-6) -> None:
    """Raise :class:`GeometryError` unless ``R`` is orthonormal with determinant +1."""
    R = np.asarray(R, dtype=float)
    if R.shape[-2:] != (3, 3):
        raise GeometryError(f"expected 3x3 rotation matrices, got shape {R.shape}")
    err = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max()
    if not np.isfinite(err) or err > tol or np.any(np.linalg.det(R) < 0):
        raise GeometryError(f"not a rotation matrix (|R^T R - I| = {err:.2e}, det must be +1)")
