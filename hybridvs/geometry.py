"""Rigid-body geometry on SO(3) and SE(3), batched over leading axes.

Conventions (see ``shared/CONVENTIONS.md``):

* A pose ``a_T_b`` is a 4x4 homogeneous matrix mapping coordinates in frame ``b`` to frame
  ``a``: ``p_a = a_T_b @ p_b``.
* Rotations are exchanged as theta-u vectors ``theta * u`` (axis times angle, radians).
* A twist ``v = [vx, vy, vz, wx, wy, wz]`` is linear first, expressed in the moving (body) frame.

Every function accepts arrays with arbitrary leading batch dimensions ``(...)`` so that the
servo laws can run many tasks at once. The exponential and logarithm maps are Pinocchio's
(``exp3/log3/Jlog3/exp6/log6``, C++, about 0.5 us a call), applied task by task so that a task's
result does not depend on its batch; the rest is numpy.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from hybridvs.errors import GeometryError

FloatArray = NDArray[np.float64]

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


def _each(fn: Callable[[FloatArray], ArrayLike], a: ArrayLike, core: int, out: tuple[int, ...]):
    """Apply ``fn`` to each trailing block of ``a`` (its last ``core`` axes), over any batch.

    Every block is mapped on its own, so a task's result never depends on the rest of its
    batch (batched runs equal single runs, bit for bit).
    """
    a = np.asarray(a, dtype=float)
    batch = a.shape[: a.ndim - core]
    flat = a.reshape(-1, *a.shape[a.ndim - core :])
    res = np.empty((len(flat), *out))
    for i in range(len(flat)):
        res[i] = fn(flat[i])
    return res.reshape(*batch, *out)


def exp3(theta_u: ArrayLike) -> FloatArray:
    """Rotation matrix of a theta-u vector (Rodrigues, ``pinocchio.exp3``).

    ``R = I + sinc(t) [w]x + (1 - cos t) / t^2 [w]x^2`` with ``w = theta * u``, ``t = |w|``.

    Args:
        theta_u: Rotation vectors, shape ``(..., 3)``.

    Returns:
        Rotation matrices, shape ``(..., 3, 3)``.
    """
    return _each(pin.exp3, theta_u, 1, (3, 3))


def log3(R: ArrayLike) -> FloatArray:
    """Theta-u vector of a rotation matrix, ``theta in [0, pi]`` (``pinocchio.log3``).

    ``theta = acos((tr R - 1) / 2)`` and ``theta_u = theta / (2 sin theta) vee(R - R^T)``;
    Pinocchio switches to series near ``theta = 0`` and reads the axis from the symmetric part
    ``(R + R^T) / 2 - cos(theta) I = (1 - cos theta) u u^T`` near ``theta = pi``.

    Args:
        R: Rotation matrices, shape ``(..., 3, 3)``.

    Returns:
        Theta-u vectors, shape ``(..., 3)``.
    """
    return _each(pin.log3, R, 2, (3,))


def log3_jacobian(R: ArrayLike) -> FloatArray:
    """``J = d log3(R exp3(dw)) / d dw`` at ``dw = 0`` (``pinocchio.Jlog3``).

    For ``theta_u = log3(R)``, ``theta``, ``[u]x``:
    ``J = I + (theta / 2) [u]x + (1 - sinc(theta) / sinc^2(theta / 2)) [u]x^2``, so that
    ``d theta_u / dt = J omega`` when ``dR/dt = R [omega]x``.

    Args:
        R: Rotation matrices ``(..., 3, 3)``.

    Returns:
        ``(..., 3, 3)``.
    """
    return _each(pin.Jlog3, R, 2, (3, 3))


def exp6(xi: ArrayLike) -> FloatArray:
    """SE(3) exponential of a twist ``xi = [v, w]`` (linear first, ``pinocchio.exp6``).

    ``exp6(xi) = [[exp3(w), V(w) v], [0, 1]]`` with ``V = I + (1 - cos t)/t^2 [w]x +
    (t - sin t)/t^3 [w]x^2`` the left Jacobian of SO(3). Applied on the right,
    ``T @ exp6(v * dt)`` moves frame ``T`` by the body twist ``v`` held for ``dt``, which is what
    ViSP's ``vpSimulatorCamera`` does (``vpExponentialMap::direct``).

    Args:
        xi: Twists, shape ``(..., 6)``.

    Returns:
        Homogeneous transforms, shape ``(..., 4, 4)``.
    """
    return _each(lambda x: pin.exp6(x).homogeneous, xi, 1, (4, 4))


def log6(T: ArrayLike) -> FloatArray:
    """SE(3) logarithm, inverse of :func:`exp6`: ``[V(w)^-1 t, w]`` (``pinocchio.log6``)."""
    return _each(lambda M: pin.log6(M).vector, T, 2, (6,))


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
