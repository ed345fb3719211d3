"""MuJoCo UR5 backend: a wrist camera on a simulated arm, seen through its rendered images.

Frames (``shared/CONVENTIONS.md``): world ``w`` = robot base, target ``o`` fixed at
``w_T_o = mujoco.target_in_world``, camera ``c`` (OpenCV convention) at ``e_T_c =
mujoco.hand_eye`` on the flange. The initial and desired arm configurations are the inverse
kinematics of ``w_T_c0 = w_T_o @ inv(c0_T_o)`` and ``w_T_cd = w_T_o @ inv(cd_T_o)``.

Each control period:

* :meth:`MujocoArm.observe` renders the camera, detects the markers
  (:mod:`hybridvs.vision.detect`), estimates ``c_T_o`` by PnP (previous estimate as the initial
  guess) and the depths ``Z_k = (c_T_o P_k)_z`` from it. The ground truth (``true_w_T_c``,
  ``true_c_T_o``, ``true_uv_px``) comes from MuJoCo's state: the camera and target sites and the
  exact projection of the target points.
* :meth:`MujocoArm.apply` maps the camera twist to joint velocities by damped least squares on
  the Pinocchio camera Jacobian (re-evaluated every ``joint_update_period_s`` within the period,
  as the arm's joint-velocity controller would), sends them to the velocity servos and steps
  the physics for ``dt``. Commands are always finite; a joint limit or a singularity stops the
  arm and is reported in the next observation's ``status``.
"""

from __future__ import annotations

import hybridvs.sim  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)

# isort: split
import mujoco
import numpy as np
from numpy.typing import NDArray

from hybridvs.arm.kinematics import FLANGE_FRAME, ArmKinematics, JointCommand, pose_error
from hybridvs.backends.base import Observation
from hybridvs.camera import project
from hybridvs.config import Scenario
from hybridvs.errors import BackendError
from hybridvs.estimation.pnp import estimate_pose
from hybridvs.geometry import inv_pose, make_pose, transform_points
from hybridvs.laws.base import Goal, Measurement
from hybridvs.sim.render import CameraRenderer
from hybridvs.sim.scene import Scene, build_scene
from hybridvs.vision.detect import Detection, MarkerDetector

FloatArray = NDArray[np.float64]

#: Largest RMS reprojection error (px) accepted from a PnP refined from the previous estimate;
#: above it the pose is re-estimated without the guess.
MAX_GUESS_REPROJECTION_PX = 2.0
#: Joint-velocity controller period: the twist is re-mapped to joint velocities at this rate
#: (125 Hz, the UR CB-series controller rate).
JOINT_UPDATE_PERIOD_S = 0.008


class MujocoArm:
    """The UR5 + wrist camera backend for one task (``batch_size = 1``).

    Args:
        scenario: The scenario (camera, target, ``[mujoco]`` options, ``dt_s``).
        q0: Initial joint positions ``(6,)``.
        q_desired: Desired joint positions ``(6,)`` (for :meth:`desired_image`), or ``None``.
    """

    batch_size = 1

    def __init__(
        self, scenario: Scenario, q0: FloatArray, q_desired: FloatArray | None = None
    ) -> None:
        mj = scenario.mujoco
        self.scenario = scenario
        self.intrinsics = scenario.camera.intrinsics()
        self.points_o = scenario.target.array()
        self.kin = ArmKinematics(mj.hand_eye.matrix(), mj.control)
        flange = self.kin.model.frames[self.kin.model.getFrameId(FLANGE_FRAME)]
        self.scene: Scene = build_scene(
            scenario, np.array(flange.placement.homogeneous), self.kin.wrist_T_c
        )
        self.model = self.scene.model
        self.data = mujoco.MjData(self.model)
        self.n_steps = mj.physics_steps(scenario.dt_s)
        self.update_every = max(1, round(JOINT_UPDATE_PERIOD_S / mj.timestep_s))
        self.renderer = CameraRenderer(
            self.model,
            self.scene.camera_id,
            self.intrinsics.width,
            self.intrinsics.height,
            mj.render,
        )
        self.detector = MarkerDetector(self.scene.marker_rgb, mj.detection)
        self.q_initial = np.asarray(q0, dtype=float).copy()
        self.q_desired = None if q_desired is None else np.asarray(q_desired, dtype=float).copy()
        self._act_adr = self.model.actuator_actadr[self.scene.actuator_ids]
        self._last_pose: FloatArray | None = None
        self._last_command: JointCommand | None = None
        self.last_image: NDArray[np.uint8] | None = None
        self.last_detection: Detection | None = None
        self.reset(self.q_initial)

    @classmethod
    def from_scenario(cls, scenario: Scenario, c0_T_o: FloatArray | None = None) -> MujocoArm:
        """Build the backend with the arm at the IK solution of the scenario's initial pose.

        Args:
            scenario: The scenario.
            c0_T_o: Initial target pose in the camera ``(4, 4)`` or ``(1, 4, 4)``; defaults to
                ``scenario.task.initial``.

        Raises:
            BackendError: a camera pose is unreachable, or ``c0_T_o`` holds several tasks.
        """
        if c0_T_o is None:
            c0_T_o = scenario.task.initial.matrix()
        c0_T_o = np.asarray(c0_T_o, dtype=float)
        if c0_T_o.ndim == 3:
            if c0_T_o.shape[0] != 1:
                raise BackendError(
                    f"the MuJoCo backend runs one task at a time, got {c0_T_o.shape[0]}"
                )
            c0_T_o = c0_T_o[0]
        mj = scenario.mujoco
        kin = ArmKinematics(mj.hand_eye.matrix(), mj.control)
        w_T_o = mj.target_in_world.matrix()
        q0 = kin.inverse(w_T_o @ inv_pose(c0_T_o))
        qd = kin.inverse(w_T_o @ inv_pose(scenario.task.desired.matrix()), q_ref=q0)
        return cls(scenario, q0, qd)

    # -- state -----------------------------------------------------------------------------

    @property
    def q(self) -> FloatArray:
        """Joint positions ``(6,)``."""
        return self.data.qpos[self.scene.qpos_adr].copy()

    @property
    def dq(self) -> FloatArray:
        """Joint velocities ``(6,)``."""
        return self.data.qvel[self.scene.dof_adr].copy()

    def reset(self, q: FloatArray) -> None:
        """Put the arm at rest at ``q`` (servo references too) and forget the last estimate."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self.scene.qpos_adr] = q
        self.data.act[self._act_adr] = q
        mujoco.mj_forward(self.model, self.data)
        self._last_pose = None
        self._last_command = None

    def _site_pose(self, site_id: int) -> FloatArray:
        return make_pose(self.data.site_xmat[site_id].reshape(3, 3), self.data.site_xpos[site_id])

    def true_w_T_c(self) -> FloatArray:
        """Ground-truth camera pose ``(4, 4)`` (OpenCV frame) from MuJoCo."""
        return self._site_pose(self.scene.camera_site_id)

    def true_w_T_o(self) -> FloatArray:
        """Ground-truth target pose ``(4, 4)`` from MuJoCo."""
        return self._site_pose(self.scene.target_site_id)

    # -- Backend protocol --------------------------------------------------------------------

    def observe(self) -> Observation:
        """Render, detect, estimate; ground truth from the simulator (see module docstring)."""
        image = self.renderer.render(self.data)
        return self.observation(image, self.detector.detect(image))

    def observation(self, image: NDArray[np.uint8], det: Detection) -> Observation:
        """The observation of a rendered image and its detection (pose estimate + truth)."""
        self.last_image = image
        self.last_detection = det
        pose = self._estimate(det)
        w_T_c = self.true_w_T_c()
        c_T_o = inv_pose(w_T_c) @ self.true_w_T_o()
        xy, Z = project(transform_points(c_T_o, self.points_o))
        uv_true = self.intrinsics.to_pixels(xy)
        in_image = (Z > 0) & (self.intrinsics.border_margin(uv_true) >= 0)
        depth = transform_points(pose, self.points_o)[:, 2]
        if np.all(np.isfinite(pose)):
            err_m, err_rad = pose_error(pose, c_T_o)
        else:
            err_m, err_rad = np.nan, np.nan
        meas = Measurement(
            xy=self.intrinsics.to_normalized(det.uv_px)[None],
            measured=det.found[None],
            depth=depth[None],
            c_T_o=pose[None],
        )
        cmd = self._last_command
        extras = {
            "q": self.q[None],
            "dq": self.dq[None],
            "detected": np.array([float(det.count)]),
            "pose_err_mm": np.array([1e3 * err_m]),
            "pose_err_deg": np.array([np.rad2deg(err_rad)]),
            "sigma_min": np.array([np.nan if cmd is None else cmd.sigma_min]),
            "dq_scale": np.array([1.0 if cmd is None else cmd.scale]),
        }
        status = np.array(["" if cmd is None else cmd.status])
        return Observation(
            measurement=meas,
            uv_px=det.uv_px[None],
            true_uv_px=uv_true[None],
            in_image=in_image[None],
            true_w_T_c=w_T_c[None],
            true_c_T_o=c_T_o[None],
            extras=extras,
            status=status,
            image=image.copy(),
        )

    def apply(self, twist: FloatArray, dt: float) -> None:
        """Track the camera twist ``(1, 6)`` for ``dt`` seconds (a multiple of the physics step).

        Raises:
            BackendError: ``twist`` is not ``(1, 6)`` or ``dt`` is not the scenario's period.
        """
        twist = np.asarray(twist, dtype=float)
        if twist.shape != (1, 6):
            raise BackendError(f"MujocoArm.apply expects a (1, 6) twist, got {twist.shape}")
        n = self.n_steps
        if abs(dt - self.scenario.dt_s) > 1e-12:
            n = self.scenario.mujoco.physics_steps(dt)
        done = 0
        while done < n:
            cmd = self.kin.joint_velocities(self.q, twist[0])
            self._last_command = cmd
            dq = cmd.dq if cmd.status == "" or cmd.status.startswith("joint limit") else 0 * cmd.dq
            if not np.all(np.isfinite(dq)):  # never reached: JointCommand.dq is finite
                dq = np.zeros(6)
            self.data.ctrl[self.scene.actuator_ids] = dq
            k = min(self.update_every, n - done)
            mujoco.mj_step(self.model, self.data, nstep=k)
            done += k
            if cmd.status and not cmd.status.startswith("joint limit"):
                break
        self.data.ctrl[self.scene.actuator_ids] = 0.0
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)

    def close(self) -> None:
        """Release the renderer."""
        self.renderer.close()

    # -- helpers -----------------------------------------------------------------------------

    def _estimate(self, det: Detection) -> FloatArray:
        """PnP from the detected markers, previous estimate as the guess (checked)."""
        pose = estimate_pose(det.uv_px, det.found, self.points_o, self.intrinsics, self._last_pose)
        if (
            self._last_pose is not None
            and np.all(np.isfinite(pose))
            and self._reprojection_rms(pose, det) > MAX_GUESS_REPROJECTION_PX
        ):
            pose = estimate_pose(det.uv_px, det.found, self.points_o, self.intrinsics, None)
        self._last_pose = pose if np.all(np.isfinite(pose)) else None
        return pose

    def _reprojection_rms(self, c_T_o: FloatArray, det: Detection) -> float:
        xy, _ = project(transform_points(c_T_o, self.points_o[det.found]))
        d = self.intrinsics.to_pixels(xy) - det.uv_px[det.found]
        return float(np.sqrt(np.mean(np.sum(d * d, axis=-1))))

    def render_at(self, q: FloatArray) -> NDArray[np.uint8]:
        """The camera image with the arm at ``q`` (the simulation state is not changed)."""
        data = mujoco.MjData(self.model)
        data.qpos[self.scene.qpos_adr] = q
        mujoco.mj_forward(self.model, data)
        return self.renderer.render(data).copy()

    def desired_goal(self) -> Goal:
        """Desired features measured in the rendered desired image: detected points, and the
        PnP pose ``cd_T_o`` with the depths it gives (the simulation state is not changed).

        Raises:
            BackendError: not every marker is detected in the desired image.
        """
        det = self.detector.detect(self.desired_image())
        if not det.found.all():
            missing = ", ".join(str(i) for i in np.flatnonzero(~det.found))
            raise BackendError(
                f"the desired image does not show every marker (missing: {missing}); "
                "move task.desired so that the whole target is in view"
            )
        pose = estimate_pose(det.uv_px, det.found, self.points_o, self.intrinsics, None)
        xy = self.intrinsics.to_normalized(det.uv_px)
        depth = transform_points(pose, self.points_o)[:, 2]
        return Goal(xy=xy[None], depth=depth[None], cd_T_o=pose[None])

    def desired_image(self) -> NDArray[np.uint8]:
        """The camera image at the desired configuration.

        Raises:
            BackendError: the backend was built without a desired configuration.
        """
        if self.q_desired is None:
            raise BackendError("no desired configuration; build the backend with from_scenario")
        return self.render_at(self.q_desired)
