"""Kinematics of the UR5 wrist camera with Pinocchio (same URDF as the MuJoCo scene).

A ``camera`` frame is added to the model at ``tool0 @ e_T_c`` (OpenCV convention: z along the
optical axis). With ``J(q)`` the camera Jacobian in ``ReferenceFrame.LOCAL`` (body twist of the
camera, linear first, as the servo laws command), the joint velocities of a camera twist ``v``
are the damped least-squares solution

    dq = J^T (J J^T + mu^2 I)^-1 v = sum_i  s_i / (s_i^2 + mu^2) V_i U_i^T v,

with ``mu^2 = (1 - (s_min / eps)^2) mu_max^2`` when the smallest singular value ``s_min < eps``
and ``mu = 0`` otherwise (Nakamura & Hanafusa; Chiaverini's singular-region damping). The result
is then braked near joint position limits and scaled uniformly into the joint velocity limits.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import example_robot_data
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from hybridvs.errors import BackendError
from hybridvs.geometry import inv_pose, log3, pose_to_vector
from hybridvs.sim.config import ArmControlConfig

FloatArray = NDArray[np.float64]

#: Path of the UR5 URDF inside example-robot-data's model directory.
UR5_URDF = "ur_description/urdf/ur5_robot.urdf"
#: The UR5's STL collision meshes (MuJoCo cannot read the ``.dae`` visual meshes).
UR5_MESHES = "ur_description/meshes/ur5/collision"
#: Flange frame of the UR5 and the camera frame added to it.
FLANGE_FRAME = "tool0"
CAMERA_FRAME = "camera"
#: Joint names in actuator / configuration order.
JOINT_NAMES = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
#: Elbow-up, wrist-down configuration: the flange points at the floor in front of the arm.
Q_HOME = np.array([0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, -np.pi / 2, 0.0])


def ur5_urdf_path() -> Path:
    """Absolute path of the installed UR5 URDF (example-robot-data)."""
    return Path(example_robot_data.getModelPath(UR5_URDF)) / UR5_URDF


def ur5_mesh_dir() -> Path:
    """Directory of the installed UR5 STL meshes."""
    return Path(example_robot_data.getModelPath(UR5_URDF)) / UR5_MESHES


@dataclass(frozen=True)
class JointCommand:
    """Joint velocities for one camera twist, and why the arm could not follow it.

    Attributes:
        dq: Joint velocities ``(6,)`` rad/s, always finite.
        sigma_min: Smallest singular value of the camera Jacobian.
        scale: Uniform factor applied to fit the joint velocity limits (1 when within).
        status: ``""`` when the twist is followed; ``"singularity"``, ``"joint limit"`` or
            ``"invalid twist"`` when the arm must stop.
    """

    dq: FloatArray
    sigma_min: float
    scale: float
    status: str


class ArmKinematics:
    """UR5 + wrist camera kinematics.

    Args:
        e_T_c: Pose of the camera (OpenCV frame) in the flange ``tool0``, ``(4, 4)``.
        control: Damping, singularity and limit parameters.
    """

    def __init__(self, e_T_c: FloatArray, control: ArmControlConfig) -> None:
        self.control = control
        self.model = pin.buildModelFromUrdf(str(ur5_urdf_path()))
        names = tuple(self.model.names[1:])
        if names != JOINT_NAMES:
            raise BackendError(f"unexpected UR5 joints {names}; expected {JOINT_NAMES}")
        flange = self.model.getFrameId(FLANGE_FRAME)
        parent = self.model.frames[flange]
        placement = parent.placement * pin.SE3(np.asarray(e_T_c, dtype=float))
        self.camera_id = self.model.addFrame(
            pin.Frame(CAMERA_FRAME, parent.parentJoint, flange, placement, pin.FrameType.OP_FRAME)
        )
        self.data = self.model.createData()
        self.lower = np.array(self.model.lowerPositionLimit, dtype=float)
        self.upper = np.array(self.model.upperPositionLimit, dtype=float)
        self.velocity_limit = np.array(self.model.velocityLimit, dtype=float)

    @property
    def wrist_T_c(self) -> FloatArray:
        """Pose of the camera in the frame of the last joint (``wrist_3_link``)."""
        return np.array(self.model.frames[self.camera_id].placement.homogeneous)

    def camera_pose(self, q: FloatArray) -> FloatArray:
        """Forward kinematics ``w_T_c(q)``, ``(4, 4)`` (world = robot base)."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return np.array(self.data.oMf[self.camera_id].homogeneous)

    def camera_jacobian(self, q: FloatArray) -> FloatArray:
        """Camera Jacobian in ``LOCAL``: ``v_c = J(q) dq`` with ``v_c = [v, w]`` in the camera.

        Returns:
            ``(6, 6)`` matrix, rows linear then angular.
        """
        q = np.asarray(q, dtype=float)
        return np.array(
            pin.computeFrameJacobian(
                self.model, self.data, q, self.camera_id, pin.ReferenceFrame.LOCAL
            )
        )

    def limit_distance(self, q: FloatArray) -> FloatArray:
        """Distance of each joint to its nearest position limit (rad)."""
        q = np.asarray(q, dtype=float)
        return np.minimum(q - self.lower, self.upper - q)

    def joint_velocities(self, q: FloatArray, twist: FloatArray) -> JointCommand:
        """Joint velocities realising the camera twist, damped, braked and limited.

        Steps: damped least squares (module docstring); each joint moving towards a position
        limit is scaled by ``clip((d - margin) / zone, 0, 1)`` with ``d`` its distance to that
        limit; finally ``dq <- dq / max(1, max_i |dq_i| / (scale * dq_max_i))``.

        Args:
            q: Joint positions ``(6,)``.
            twist: Camera twist ``(6,)`` in the camera frame, linear first.

        Returns:
            The :class:`JointCommand`; ``dq`` is zero when the status asks to stop.
        """
        c = self.control
        q = np.asarray(q, dtype=float)
        twist = np.asarray(twist, dtype=float)
        zero = np.zeros(6)
        if twist.shape != (6,) or not np.all(np.isfinite(twist)):
            return JointCommand(zero, float("nan"), 1.0, "invalid twist")
        U, s, Vt = np.linalg.svd(self.camera_jacobian(q))
        s_min = float(s[-1])
        if s_min < c.singularity_stop:
            return JointCommand(zero, s_min, 1.0, "singularity")
        mu2 = 0.0
        if s_min < c.singularity_threshold:
            mu2 = (1.0 - (s_min / c.singularity_threshold) ** 2) * c.dls_damping**2
        dq = Vt.T @ ((s / (s * s + mu2)) * (U.T @ twist))
        towards = np.where(dq > 0, self.upper - q, q - self.lower)
        brake = np.clip((towards - c.joint_limit_margin_rad) / c.joint_limit_zone_rad, 0.0, 1.0)
        blocked = (brake == 0.0) & (dq != 0.0)
        dq = dq * brake
        ratio = float(np.max(np.abs(dq) / (c.velocity_limit_scale * self.velocity_limit)))
        scale = 1.0 / ratio if ratio > 1.0 else 1.0
        dq = dq * scale
        if not np.all(np.isfinite(dq)):
            return JointCommand(zero, s_min, scale, "invalid twist")
        if np.any(blocked):
            names = ", ".join(JOINT_NAMES[i] for i in np.flatnonzero(blocked))
            return JointCommand(dq, s_min, scale, f"joint limit ({names})")
        return JointCommand(dq, s_min, scale, "")

    def inverse(
        self,
        w_T_c: FloatArray,
        q_ref: FloatArray | None = None,
        n_random: int = 24,
        tol: float = 1e-10,
        max_iterations: int = 200,
    ) -> FloatArray:
        """Joint positions that put the camera at ``w_T_c`` (damped Gauss-Newton, many seeds).

        From each seed (``q_ref``, :data:`Q_HOME` and its elbow/wrist variants, then
        ``n_random`` configurations drawn from a fixed seed), iterate
        ``q <- q - J_e^T (J_e J_e^T + 1e-6 I)^-1 e`` with ``e = log6(w_T_c^-1 w_T_c(q))`` and
        ``J_e = Jlog6(e) J(q)``. Among converged solutions whose joints are all at least
        ``2 * joint_limit_margin_rad`` from their limits and whose Jacobian's smallest singular
        value is above ``singularity_threshold``, return the one closest to ``q_ref`` (or to the
        home configuration). Deterministic.

        Args:
            w_T_c: Desired camera pose in the world ``(4, 4)``.
            q_ref: Preferred configuration (e.g. the current one), also the first seed.
            n_random: Number of extra random seeds.
            tol: Convergence threshold on ``|e|``.
            max_iterations: Gauss-Newton iterations per seed.

        Returns:
            ``(6,)`` joint positions, angles wrapped towards ``q_ref``.

        Raises:
            BackendError: no seed reaches the pose within limits (the message names it).
        """
        target = pin.SE3(np.asarray(w_T_c, dtype=float))
        ref = Q_HOME if q_ref is None else np.asarray(q_ref, dtype=float)
        rng = np.random.default_rng(0)
        seeds = [ref, *_home_variants(), *rng.uniform(-np.pi, np.pi, (n_random, 6))]
        best: FloatArray | None = None
        best_cost = np.inf
        for seed in seeds:
            q = self._solve(target, np.array(seed, dtype=float), tol, max_iterations)
            if q is None:
                continue
            q = self._wrap_towards(q, ref)
            if np.any(self.limit_distance(q) < 2 * self.control.joint_limit_margin_rad):
                continue
            s_min = np.linalg.svd(self.camera_jacobian(q), compute_uv=False)[-1]
            if s_min < self.control.singularity_threshold:
                continue
            cost = float(np.linalg.norm(q - ref))
            if cost < best_cost:
                best, best_cost = q, cost
        if best is None:
            p = pose_to_vector(np.asarray(w_T_c, dtype=float))
            raise BackendError(
                "camera pose unreachable by the UR5: w_T_c translation "
                f"{np.round(p[:3], 4).tolist()} m, theta-u {np.round(p[3:], 4).tolist()} rad "
                "(world = robot base); move the target (mujoco.target_in_world) or change the "
                "task poses"
            )
        return best

    def _solve(
        self, target: pin.SE3, q: FloatArray, tol: float, max_iterations: int
    ) -> FloatArray | None:
        """Damped Gauss-Newton from ``q``; ``None`` when it does not converge."""
        for _ in range(max_iterations):
            pin.framesForwardKinematics(self.model, self.data, q)
            err = pin.log6(target.actInv(self.data.oMf[self.camera_id])).vector
            if np.linalg.norm(err) < tol:
                return q
            J = pin.Jlog6(target.actInv(self.data.oMf[self.camera_id])) @ self.camera_jacobian(q)
            step = J.T @ np.linalg.solve(J @ J.T + 1e-6 * np.eye(6), err)
            q = q - np.clip(step, -0.5, 0.5)
        return None

    def _wrap_towards(self, q: FloatArray, ref: FloatArray) -> FloatArray:
        """Shift each angle by a multiple of ``2 pi`` towards ``ref`` while within limits."""
        out = q.copy()
        for i in range(6):
            k = np.round((ref[i] - q[i]) / (2 * np.pi))
            cand = q[i] + 2 * np.pi * k
            if self.lower[i] <= cand <= self.upper[i]:
                out[i] = cand
        return out


def _home_variants() -> list[FloatArray]:
    """Deterministic seeds around the home pose: both elbows, both wrist flips."""
    out = []
    for elbow in (1.0, -1.0):
        for wrist in (1.0, -1.0):
            q = Q_HOME.copy()
            q[1] = -np.pi / 2 + (0.0 if elbow > 0 else -0.6)
            q[2] = elbow * np.pi / 2
            q[4] = wrist * -np.pi / 2
            out.append(q)
    return out


def pose_error(a_T_b: FloatArray, ref_T_b: FloatArray) -> tuple[float, float]:
    """Translation (m) and rotation (rad) distance between two poses of the same frame."""
    d = inv_pose(ref_T_b) @ a_T_b
    return float(np.linalg.norm(d[:3, 3])), float(np.linalg.norm(log3(d[:3, :3])))
