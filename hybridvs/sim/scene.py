"""Assembly of the MuJoCo scene with ``mujoco.MjSpec``.

Parts (``models/*.xml``, the project's own): the environment (``scene.xml``: floor, pedestal,
table, lights, render quality), the target board (``target.xml``) and the wrist camera mount
(``camera_mount.xml``). The UR5 comes from the installed example-robot-data URDF, read by
MuJoCo's URDF importer with its STL collision meshes as the visual geometry (the ``.dae``
visual meshes are discarded; no robot file is copied). The scene adds:

* one emissive sphere per target point ``target.points_m`` (the marker colours of
  :data:`MARKER_COLOURS`), each on a grey post to the board behind it;
* the camera at ``wrist_3_link @ wrist_T_c`` taken from the Pinocchio model (so that both
  simulators place it identically), with the scenario's intrinsics;
* ``intvelocity`` actuators on the six joints: the control is a joint velocity ``u``, the
  actuator state integrates it (``q_ref' = u``, clamped to the joint range) and the torque is
  ``kp (q_ref - q) - kv dq``; gravity is compensated on the links when configured.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from hybridvs.arm.kinematics import JOINT_NAMES, ur5_mesh_dir, ur5_urdf_path
from hybridvs.camera import Intrinsics
from hybridvs.config import Scenario
from hybridvs.errors import BackendError

FloatArray = NDArray[np.float64]


def _models_dir() -> Path:
    """The project's MJCF parts: ``models/`` of the source tree (editable install), else the
    copy a wheel installs under ``<prefix>/share/hybridvs/models``."""
    tree = Path(__file__).resolve().parents[2] / "models"
    installed = Path(sys.prefix) / "share" / "hybridvs" / "models"
    return tree if (tree / "scene.xml").is_file() else installed


#: Directory of the project's MJCF parts.
MODELS_DIR = _models_dir()

#: Marker colours (name, RGB in 0..1): six hues 60 degrees apart, each channel 0 or 1, so that
#: lighting on top of the full emission saturates to the same colour (flat, unbiased blobs).
MARKER_COLOURS: tuple[tuple[str, tuple[float, float, float]], ...] = (
    ("red", (1.0, 0.0, 0.0)),
    ("yellow", (1.0, 1.0, 0.0)),
    ("green", (0.0, 1.0, 0.0)),
    ("cyan", (0.0, 1.0, 1.0)),
    ("blue", (0.0, 0.0, 1.0)),
    ("magenta", (1.0, 0.0, 1.0)),
)

#: Gap (m) between the farthest marker and the board behind it.
BOARD_GAP_M = 0.012
#: Margin (m) of the board around the markers' footprint.
BOARD_MARGIN_M = 0.04

#: Name prefixes of the attached parts.
ROBOT_PREFIX = "ur5/"
MOUNT_PREFIX = "mount/"
TARGET_PREFIX = "target/"
#: Geom groups: the arm and its camera mount, and the scenery out of the wrist camera's view.
ROBOT_GROUP = 2
SCENERY_GROUP = 3
CAMERA_NAME = MOUNT_PREFIX + "wrist_camera"
CAMERA_SITE = MOUNT_PREFIX + "camera_cv"
TARGET_SITE = TARGET_PREFIX + "target_frame"


@dataclass(frozen=True)
class Scene:
    """A compiled scene and the indices the backend needs.

    Attributes:
        model: The compiled model.
        camera_id: Index of the wrist camera.
        camera_site_id: Site at the OpenCV camera frame (ground truth ``w_T_c``).
        target_site_id: Site at the target frame (ground truth ``w_T_o``).
        qpos_adr: ``(6,)`` qpos addresses of the joints, in :data:`JOINT_NAMES` order.
        dof_adr: ``(6,)`` dof addresses of the joints.
        actuator_ids: ``(6,)`` actuators of the joints.
        marker_rgb: ``(N, 3)`` marker colours.
    """

    model: mujoco.MjModel
    camera_id: int
    camera_site_id: int
    target_site_id: int
    qpos_adr: NDArray[np.int64]
    dof_adr: NDArray[np.int64]
    actuator_ids: NDArray[np.int64]
    marker_rgb: FloatArray


def marker_colours(n: int) -> FloatArray:
    """RGB colours ``(n, 3)`` of the first ``n`` markers.

    Raises:
        BackendError: more markers than distinct colours.
    """
    if n > len(MARKER_COLOURS):
        raise BackendError(
            f"the MuJoCo target has {len(MARKER_COLOURS)} marker colours; the scenario has "
            f"{n} target points (target.points_m)"
        )
    return np.array([rgb for _, rgb in MARKER_COLOURS[:n]])


def _quat_wxyz(R: FloatArray) -> FloatArray:
    """MuJoCo quaternion ``(w, x, y, z)`` of a rotation matrix."""
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, dtype=float).ravel())
    return q


def _set_pose(element: mujoco.MjsBody | mujoco.MjsFrame, T: FloatArray) -> None:
    element.pos = T[:3, 3]
    element.quat = _quat_wxyz(T[:3, :3])


def load_robot_spec() -> mujoco.MjSpec:
    """The UR5 of example-robot-data as an ``MjSpec``, collision STLs as the visual geometry.

    The URDF is read as installed; a ``<mujoco><compiler .../></mujoco>`` extension element
    points MuJoCo's mesh lookup at the STL directory and discards the ``.dae`` visuals.
    """
    text = ur5_urdf_path().read_text()
    ext = (
        f'<mujoco><compiler meshdir="{ur5_mesh_dir()}" strippath="true" discardvisual="true" '
        'fusestatic="true"/></mujoco>'
    )
    head = text.find(">", text.find("<robot")) + 1
    if head <= 0:
        raise BackendError(f"{ur5_urdf_path()}: no <robot> element")
    spec = mujoco.MjSpec.from_string(text[:head] + ext + text[head:])
    # The URDF's 1 cm collision box of ee_link has no visual meaning; remove it.
    for geom in list(spec.geoms):
        if geom.type == mujoco.mjtGeom.mjGEOM_BOX:
            spec.delete(geom)
    for geom in spec.geoms:
        geom.rgba = (0.72, 0.72, 0.74, 1.0)
        geom.group = ROBOT_GROUP
        geom.contype = 0
        geom.conaffinity = 0
    return spec


def _apply_intrinsics(cam: mujoco.MjsCamera, intr: Intrinsics) -> None:
    """Set MuJoCo's camera to the pinhole ``intr``.

    A centred principal point ``((w - 1) / 2, (h - 1) / 2)`` with square pixels is MuJoCo's
    ``fovy = 2 atan(h / (2 f))``. Otherwise the camera's ``resolution``, ``sensor_size``
    (= resolution, one length unit per pixel), ``focal_pixel`` and ``principal_pixel`` are set;
    MuJoCo measures the principal point as an offset of the image centre from it, in the
    camera's x (right) and y (up) axes: ``((w - 1) / 2 - cx, (h - 1) / 2 - cy)``
    (``tests/test_sim_camera.py`` renders known points to check both conventions).
    """
    centred = (
        abs(intr.cx - (intr.width - 1) / 2) < 1e-9 and abs(intr.cy - (intr.height - 1) / 2) < 1e-9
    )
    if centred and abs(intr.fx - intr.fy) < 1e-9:
        cam.fovy = intr.fovy_deg
        return
    cam.resolution = (intr.width, intr.height)
    cam.sensor_size = (float(intr.width), float(intr.height))
    cam.focal_pixel = (intr.fx, intr.fy)
    cam.principal_pixel = ((intr.width - 1) / 2 - intr.cx, (intr.height - 1) / 2 - intr.cy)


def _add_markers(
    spec: mujoco.MjSpec, target: mujoco.MjsBody, points: FloatArray, radius: float
) -> None:
    """Marker spheres and posts on the target body; the board sized and placed behind them.

    Each marker has its own fully emissive, non-specular material: it renders as a disc of
    uniform colour whatever the lighting, so its image centroid is not biased by shading.
    """
    rgb = marker_colours(len(points))
    z_board = float(points[:, 2].max()) + radius + BOARD_GAP_M
    board = target.first_geom()
    half = np.abs(points[:, :2]).max(axis=0) + BOARD_MARGIN_M
    board.size = (half[0], half[1], board.size[2])
    board.pos = (0.0, 0.0, z_board + board.size[2])
    for k, (p, c) in enumerate(zip(points, rgb, strict=True)):
        g = target.add_geom()
        g.name = f"{TARGET_PREFIX}marker_{k}"
        g.type = mujoco.mjtGeom.mjGEOM_SPHERE
        g.size = (radius, 0.0, 0.0)
        g.pos = p
        mat = spec.add_material()
        mat.name = f"{TARGET_PREFIX}marker_{k}"
        mat.rgba = (*c, 1.0)
        mat.emission = 1.0
        mat.specular = 0.0
        mat.shininess = 0.0
        mat.reflectance = 0.0
        g.material = mat.name
        g.contype = 0
        g.conaffinity = 0
        post = target.add_geom()
        post.name = f"{TARGET_PREFIX}marker_post_{k}"
        post.type = mujoco.mjtGeom.mjGEOM_CYLINDER
        post.fromto = (p[0], p[1], p[2] + 0.5 * radius, p[0], p[1], z_board)
        post.size = (0.25 * radius, 0.0, 0.0)
        post.material = TARGET_PREFIX + "post"
    for geom in target.geoms:
        geom.contype = 0
        geom.conaffinity = 0


def build_spec(
    scenario: Scenario, wrist_T_flange: FloatArray, wrist_T_c: FloatArray
) -> mujoco.MjSpec:
    """The scene's ``MjSpec`` (not compiled).

    Args:
        scenario: Camera intrinsics, target points and the ``[mujoco]`` options.
        wrist_T_flange: Pose of ``tool0`` in ``wrist_3_link`` (from the kinematic model).
        wrist_T_c: Pose of the OpenCV camera frame in ``wrist_3_link``.
    """
    mj = scenario.mujoco
    intr = scenario.camera.intrinsics()
    spec = mujoco.MjSpec.from_file(str(MODELS_DIR / "scene.xml"))
    spec.option.timestep = mj.timestep_s
    spec.visual.global_.offwidth = intr.width
    spec.visual.global_.offheight = intr.height
    spec.visual.quality.offsamples = mj.render.multisamples

    robot = load_robot_spec()
    for body in robot.bodies:
        if mj.actuator.gravity_compensation and body.name != "world":
            body.gravcomp = 1.0
    for joint in robot.joints:
        joint.armature = mj.actuator.armature
    spec.attach(robot, frame=spec.frame("robot_base"), prefix=ROBOT_PREFIX)

    wrist = spec.body(ROBOT_PREFIX + "wrist_3_link")
    flange = wrist.add_frame()
    _set_pose(flange, wrist_T_flange)
    mount_spec = mujoco.MjSpec.from_file(str(MODELS_DIR / "camera_mount.xml"))
    mount = flange.attach_body(mount_spec.body("camera_mount"), MOUNT_PREFIX, "")
    flange_T_c = np.linalg.inv(wrist_T_flange) @ wrist_T_c
    cam_body = mount.first_body()
    _set_pose(cam_body, flange_T_c)
    bracket = mount.add_geom()
    bracket.name = MOUNT_PREFIX + "bracket"
    bracket.type = mujoco.mjtGeom.mjGEOM_CAPSULE
    back = flange_T_c[:3, 3] - 0.044 * flange_T_c[:3, 2]
    bracket.fromto = (0.0, 0.0, 0.008, *back)
    bracket.size = (0.012, 0.0, 0.0)
    bracket.material = MOUNT_PREFIX + "mount"
    bracket.group = ROBOT_GROUP
    for body in (mount, cam_body):
        body.gravcomp = 1.0 if mj.actuator.gravity_compensation else 0.0
    for geom in mount.geoms + cam_body.geoms:
        geom.contype = 0
        geom.conaffinity = 0
    _apply_intrinsics(cam_body.first_camera(), intr)

    target_spec = mujoco.MjSpec.from_file(str(MODELS_DIR / "target.xml"))
    frame = spec.worldbody.add_frame()
    _set_pose(frame, mj.target_in_world.matrix())
    target = frame.attach_body(target_spec.body("target"), TARGET_PREFIX, "")
    _add_markers(spec, target, scenario.target.array(), mj.marker_radius_m)

    for name in JOINT_NAMES:
        act = spec.add_actuator()
        act.name = f"{name}_servo"
        act.target = ROBOT_PREFIX + name
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_intvelocity(kp=mj.actuator.kp, kv=mj.actuator.kv, inheritrange=True)
    return spec


def build_scene(scenario: Scenario, wrist_T_flange: FloatArray, wrist_T_c: FloatArray) -> Scene:
    """Compile the scene (see :func:`build_spec`) and look up its indices.

    Raises:
        BackendError: the model does not compile or lacks an expected element.
    """
    spec = build_spec(scenario, wrist_T_flange, wrist_T_c)
    try:
        model = spec.compile()
    except ValueError as err:
        raise BackendError(f"MuJoCo scene does not compile: {err}") from None
    joints = [model.joint(ROBOT_PREFIX + n) for n in JOINT_NAMES]
    acts = [model.actuator(f"{n}_servo").id for n in JOINT_NAMES]
    return Scene(
        model=model,
        camera_id=model.camera(CAMERA_NAME).id,
        camera_site_id=model.site(CAMERA_SITE).id,
        target_site_id=model.site(TARGET_SITE).id,
        qpos_adr=np.array([j.qposadr[0] for j in joints], dtype=np.int64),
        dof_adr=np.array([j.dofadr[0] for j in joints], dtype=np.int64),
        actuator_ids=np.array(acts, dtype=np.int64),
        marker_rgb=marker_colours(len(scenario.target.points_m)),
    )
