"""Options of the MuJoCo UR5 backend (the ``[mujoco]`` table of a scenario).

Frames (see ``shared/CONVENTIONS.md``): ``w`` is the world, which is the robot's ``base_link``
frame (z up, the arm reaches along +x at ``q = 0``); ``e`` is the UR flange ``tool0``; ``c`` is
the camera in the OpenCV convention (x right, y down, z along the optical axis); ``o`` is the
target. The camera is rigidly mounted on the flange, ``e_T_c = hand_eye``, and the target is
fixed in the world, ``w_T_o = target_in_world``. A scenario's camera pose follows from its
``c_T_o``: ``w_T_c = w_T_o @ inv(c_T_o)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hybridvs.config import PoseSpec
from hybridvs.dataload import require_positive
from hybridvs.errors import ScenarioError


def _default_hand_eye() -> PoseSpec:
    # Camera looking along the flange z axis, 6 cm in front of the flange and 4 cm off-axis.
    return PoseSpec(translation_m=(0.0, -0.04, 0.06))


def _default_target() -> PoseSpec:
    # Target lying on the table 0.2 m below the robot base, in front of the arm, its z axis
    # pointing down into the table so that a camera looking down sees it with c_R_o ~ I.
    return PoseSpec(translation_m=(0.5, 0.12, -0.2), rpy_deg=(180.0, 0.0, 0.0))


@dataclass(frozen=True)
class ActuatorConfig:
    """Joint velocity servos: MuJoCo ``intvelocity`` actuators.

    The control is the commanded joint velocity ``u``; the actuator state integrates it,
    ``q_ref' = u``, and the torque is ``tau = kp (q_ref - q) - kv dq`` plus the passive gravity
    compensation of the links (the feed-forward of a real arm controller).

    Attributes:
        kp: Position gain of the servo (N m / rad).
        kv: Velocity damping (N m s / rad).
        armature: Reflected rotor inertia added to every joint (kg m^2).
        gravity_compensation: Compensate gravity (the links' weight) as a real controller does;
            without it the arm sags by ``tau_g / kp``.
    """

    kp: float = 3000.0
    kv: float = 60.0
    armature: float = 0.1
    gravity_compensation: bool = True

    def validate(self) -> None:
        require_positive(self, "kp", "kv")
        if self.armature < 0:
            raise ScenarioError("armature", f"must be >= 0, got {self.armature}")


@dataclass(frozen=True)
class ArmControlConfig:
    """Twist-to-joint-velocity mapping of the arm.

    Attributes:
        dls_damping: Largest damping ``mu_max`` of the damped least squares inverse (m/s or
            rad/s units of the twist); the damping grows as ``mu^2 = (1 - (s/eps)^2) mu_max^2``
            when the smallest singular value ``s`` of the camera Jacobian drops below ``eps``.
        singularity_threshold: ``eps``, the smallest singular value below which damping starts.
        singularity_stop: Smallest singular value below which the arm stops (status
            ``"singularity"``).
        velocity_limit_scale: Fraction of the URDF joint velocity limits the arm may use; a
            command exceeding it is scaled down uniformly (direction kept).
        joint_limit_margin_rad: The arm stops (status ``"joint limit"``) when a joint is this
            close to a URDF position limit and is commanded further.
        joint_limit_zone_rad: Within this distance of a limit (beyond the margin) the velocity
            of that joint towards the limit is scaled down linearly to zero at the margin.
    """

    dls_damping: float = 0.05
    singularity_threshold: float = 0.05
    singularity_stop: float = 0.005
    velocity_limit_scale: float = 0.5
    joint_limit_margin_rad: float = 0.05
    joint_limit_zone_rad: float = 0.3

    def validate(self) -> None:
        if self.dls_damping < 0:
            raise ScenarioError("dls_damping", f"must be >= 0, got {self.dls_damping}")
        if not self.singularity_threshold > self.singularity_stop >= 0:
            raise ScenarioError(
                "singularity_stop",
                "need 0 <= singularity_stop < singularity_threshold, got "
                f"{self.singularity_stop} and {self.singularity_threshold}",
            )
        if not 0 < self.velocity_limit_scale <= 1:
            raise ScenarioError(
                "velocity_limit_scale", f"must be in (0, 1], got {self.velocity_limit_scale}"
            )
        if self.joint_limit_margin_rad < 0:
            raise ScenarioError("joint_limit_margin_rad", "must be >= 0")
        if not self.joint_limit_zone_rad > 0:
            raise ScenarioError("joint_limit_zone_rad", "must be > 0")


@dataclass(frozen=True)
class RenderConfig:
    """Off-screen rendering options (all default to the fast settings for llvmpipe).

    Attributes:
        shadows, reflections, skybox: Costly visual effects, off by default.
        multisamples: MSAA samples of the off-screen buffer (0 = off).
        full_scene: Also draw the arm, its camera mount, the floor and the pedestal in the
            wrist image. They are out of its view in the servo tasks (the camera looks away
            from the arm, at the table); leaving them out saves ~2 ms per frame on llvmpipe.
    """

    shadows: bool = False
    reflections: bool = False
    skybox: bool = False
    multisamples: int = 0
    full_scene: bool = False

    def validate(self) -> None:
        if self.multisamples not in (0, 2, 4, 8, 16):
            raise ScenarioError(
                "multisamples", f"must be 0, 2, 4, 8 or 16, got {self.multisamples}"
            )


@dataclass(frozen=True)
class DetectionConfig:
    """Coloured-marker detector thresholds.

    Attributes:
        min_saturation, min_value: HSV thresholds (0..1) of marker pixels.
        max_hue_error_deg: Largest hue distance of a blob to its marker's hue.
        min_area_px: Smallest blob area accepted (smaller blobs are rejected as noise).
    """

    min_saturation: float = 0.5
    min_value: float = 0.25
    max_hue_error_deg: float = 20.0
    min_area_px: int = 12

    def validate(self) -> None:
        for name in ("min_saturation", "min_value"):
            if not 0 < getattr(self, name) < 1:
                raise ScenarioError(name, f"must be in (0, 1), got {getattr(self, name)}")
        if not 0 < self.max_hue_error_deg < 30:
            raise ScenarioError("max_hue_error_deg", "must be in (0, 30) degrees")
        if self.min_area_px < 1:
            raise ScenarioError("min_area_px", f"must be >= 1, got {self.min_area_px}")


@dataclass(frozen=True)
class MujocoConfig:
    """The MuJoCo UR5 backend.

    Attributes:
        hand_eye: ``e_T_c``, pose of the camera (OpenCV convention) in the flange ``tool0``.
        target_in_world: ``w_T_o``, pose of the target in the world (robot base) frame.
        timestep_s: Physics time step; the control period ``dt_s`` must be a multiple of it.
        marker_radius_m: Radius of the six marker spheres.
        actuator: Joint servo gains.
        control: Twist-to-joint mapping (damping, limits).
        render: Renderer options.
        detection: Marker detector thresholds.
        goal_from_image: Desired features from the rendered desired image (detected markers,
            PnP pose), as a real system would take them, so that detection bias cancels at the
            goal; when false, the exact projections at the scenario's desired pose are used.
    """

    hand_eye: PoseSpec = field(default_factory=_default_hand_eye)
    target_in_world: PoseSpec = field(default_factory=_default_target)
    timestep_s: float = 0.002
    marker_radius_m: float = 0.008
    actuator: ActuatorConfig = field(default_factory=ActuatorConfig)
    control: ArmControlConfig = field(default_factory=ArmControlConfig)
    render: RenderConfig = field(default_factory=RenderConfig)
    detection: DetectionConfig = field(default_factory=DetectionConfig)
    goal_from_image: bool = True

    def validate(self) -> None:
        if not 1e-4 <= self.timestep_s <= 0.01:
            raise ScenarioError(
                "timestep_s", f"must be in [1e-4, 0.01] s (1-2 ms typical), got {self.timestep_s}"
            )
        if not 0.001 <= self.marker_radius_m <= 0.05:
            raise ScenarioError(
                "marker_radius_m", f"must be in [0.001, 0.05] m, got {self.marker_radius_m}"
            )
        if np.linalg.norm(self.hand_eye.translation_m) > 0.3:
            raise ScenarioError("hand_eye.translation_m", "camera more than 0.3 m from the flange")

    def physics_steps(self, dt_s: float) -> int:
        """Number of physics steps in one control period ``dt_s``.

        Raises:
            ScenarioError: ``dt_s`` is not a whole multiple of ``timestep_s``.
        """
        n = round(dt_s / self.timestep_s)
        if n < 1 or abs(n * self.timestep_s - dt_s) > 1e-9:
            raise ScenarioError(
                "timestep_s",
                f"the control period dt_s = {dt_s} s must be a multiple of the physics step "
                f"{self.timestep_s} s",
            )
        return n
