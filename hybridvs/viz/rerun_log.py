"""Stream a servo run to rerun: image plane, 3-D world, arm and time series.

One :class:`RerunLogger` per run, plugged into the runner as
``run_loop(..., on_iteration=logger.on_iteration)``. Every row is logged on two timelines,
``iteration`` (sequence ``k``) and ``sim_time`` (duration ``k dt``). Entity layout:

* ``world``: the world frame (the target frame on the ideal camera, the robot base on MuJoCo).
  ``world/target/points`` (static), ``world/goal`` (desired camera pose, static),
  ``world/straight_line`` (initial to desired camera centre, static), ``world/camera_path/segNNNN``
  (the camera centre's path, growing line strips).
* ``world/camera``: the current camera pose ``w_T_c``; ``world/camera/image`` is a
  :class:`rerun.Pinhole` in the OpenCV convention (RDF: x right, y down, z forward) with the
  scenario's intrinsics. Under it, in pixels: ``rgb`` (the rendered image when the backend gives
  one) or ``background`` (a blank synthetic image plane), ``border``, ``measured`` (detected
  points), ``projected`` (true projections), ``desired`` (points and "+" markers) and
  ``tracks/segNNNN`` (each feature's track, growing line strips).
* ``arm``: the UR5 URDF of example-robot-data (only when the backend reports joint positions
  ``obs.extras["q"]``), its joints animated from ``q`` through rerun's URDF transform frames.
* ``plots``: ``error/error_norm``, ``error/pixel_rms_px``, ``twist`` (six series vx..wz, camera
  frame), ``weights`` (lambda1, lambda2), ``gain`` and ``dq`` (one series per joint, when the
  backend reports ``extras["dq"]``) and ``extras/<key>`` for every other scalar backend extra
  (e.g. ``sigma_min``, ``detected``).

Growing line strips are cut into segments of :data:`SEGMENT` rows: each iteration re-logs only
the current segment, so the cost per iteration is bounded and scrubbing back in time shows the
track as it was.

Telemetry: rerun 0.41's usage analytics live in the viewer's pipeline (``re_analytics``); they
are off when the environment variable ``CI`` is set (to any value) or after
``rerun analytics disable``, unless ``FORCE_RERUN_ANALYTICS`` is set. The SDK's OTLP tracing is
off unless ``TELEMETRY_ENABLED=true``. Tests and CI set ``CI=1`` (and leave
``FORCE_RERUN_ANALYTICS`` unset).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import urllib.parse
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from hybridvs.backends.base import Observation
from hybridvs.camera import project
from hybridvs.config import Scenario
from hybridvs.errors import HybridVSError
from hybridvs.geometry import inv_pose, transform_points
from hybridvs.laws.base import LawOutput

if TYPE_CHECKING:
    import rerun as rr

FloatArray = NDArray[np.float64]
ViewerMode = Literal["save", "spawn", "serve", "none"]

#: The viewer modes of ``--viewer``.
VIEWER_MODES: tuple[str, ...] = ("save", "spawn", "serve", "none")
#: File name of the saved recording inside a run directory.
RECORDING_NAME = "recording.rrd"
#: Rows per growing line-strip segment.
SEGMENT = 64
#: Name of the rerun application (groups the recordings in the viewer).
APPLICATION_ID = "hybridvs"
#: Half size of the "+" markers of the desired points (px).
MARKER_PX = 8.0
#: URDF of the arm, relative to example-robot-data's model path.
UR5_URDF = "ur_description/urdf/ur5_robot.urdf"

#: Longest wait for a live viewer to take the last messages at the end (s).
FLUSH_TIMEOUT_S = 5.0

TWIST_NAMES = ("vx", "vy", "vz", "wx", "wy", "wz")

#: Per-feature colours (matplotlib's tab10), RGB.
PALETTE = np.array(
    [
        [31, 119, 180],
        [255, 127, 14],
        [44, 160, 44],
        [214, 39, 40],
        [148, 103, 189],
        [140, 86, 75],
        [227, 119, 194],
        [127, 127, 127],
        [188, 189, 34],
        [23, 190, 207],
    ],
    dtype=np.uint8,
)


def feature_colors(n: int) -> NDArray[np.uint8]:
    """``(n, 3)`` RGB colours, one per feature (cycling through :data:`PALETTE`)."""
    return PALETTE[np.arange(n) % len(PALETTE)]


def pose_transform(rr_mod: Any, T: FloatArray) -> rr.Transform3D:
    """A :class:`rerun.Transform3D` of the 4x4 pose ``T`` (child to parent)."""
    return rr_mod.Transform3D(translation=T[:3, 3], mat3x3=T[:3, :3])


def make_logger(
    scenario: Scenario, mode: str, out_dir: Path | str, *, task: int = 0
) -> RerunLogger | None:
    """The logger of ``--viewer MODE``, or ``None`` for ``"none"`` (nothing imported, no cost).

    Args:
        scenario: The resolved scenario of the run.
        mode: One of :data:`VIEWER_MODES`.
        out_dir: The run's output directory (the recording of ``"save"`` ends up there).
        task: Index of the batch entry to log.

    Returns:
        A :class:`RerunLogger`, or ``None`` when ``mode == "none"``.

    Raises:
        HybridVSError: ``mode`` is not a viewer mode.
    """
    if mode not in VIEWER_MODES:
        raise HybridVSError(f"--viewer must be one of {', '.join(VIEWER_MODES)}, got {mode!r}")
    if mode == "none":
        return None
    return RerunLogger(scenario, mode, Path(out_dir), task=task)


class _Segments:
    """Growing polylines stored as fixed-size segments (see the module docstring)."""

    def __init__(self, entity: str, length: int = SEGMENT) -> None:
        self.entity = entity
        self.length = length
        self.points: list[FloatArray] = []
        self.index = 0

    def add(self, p: FloatArray) -> tuple[str, FloatArray]:
        """Append ``p`` (``(S, d)``: one point per strip) and return the entity and the current
        segment ``(S, L, d)`` to log (segments overlap by one point, so the line is whole)."""
        if len(self.points) >= self.length:  # full: the next segment starts at its last point
            self.points = self.points[-1:]
            self.index += 1
        self.points.append(p)
        seg = np.stack(self.points, axis=1)
        return f"{self.entity}/seg{self.index:04d}", seg


class _Arm:
    """The UR5 URDF in the recording, animated from the joint positions ``q``."""

    def __init__(self, rr_mod: Any, rec: rr.RecordingStream) -> None:
        import example_robot_data

        root = Path(example_robot_data.getModelPath(UR5_URDF)).resolve()
        urdf = root / UR5_URDF
        # The URDF's meshes are ``package://example-robot-data/robots/...``: point ROS_PACKAGE_PATH
        # at the share directory holding ``example-robot-data`` while the importer runs.
        share = str(root.parent.parent)
        old = os.environ.get("ROS_PACKAGE_PATH")
        os.environ["ROS_PACKAGE_PATH"] = share if not old else f"{share}{os.pathsep}{old}"
        try:
            self.tree = rr_mod.urdf.UrdfTree.from_file_path(urdf, "arm", frame_prefix="ur5/")
            self.tree.log_urdf_to_recording(rec)
        finally:
            if old is None:
                del os.environ["ROS_PACKAGE_PATH"]
            else:
                os.environ["ROS_PACKAGE_PATH"] = old
        root_link = self.tree.root_link().name
        # The URDF's root frame is the hybridvs world (the MuJoCo world is the robot base).
        rec.log(
            "arm",
            rr_mod.Transform3D(parent_frame="tf#/world", child_frame=f"ur5/{root_link}"),
            static=True,
        )
        self.joints = [j for j in self.tree.joints() if j.joint_type in ("revolute", "continuous")]

    @property
    def joint_names(self) -> list[str]:
        """Names of the actuated joints, in URDF order (the order of ``q``)."""
        return [j.name for j in self.joints]

    def log(self, rec: rr.RecordingStream, q: FloatArray) -> None:
        """Log the joint transforms of the joint positions ``q`` (URDF order)."""
        for joint, value in zip(self.joints, q, strict=False):
            rec.log(f"arm/joint_states/{joint.name}", joint.compute_transform(float(value)))


class RerunLogger:
    """Streams a run to rerun, one call of :meth:`on_iteration` per recorded row.

    ``"save"`` records to a hidden file next to ``out_dir`` while the run goes on;
    :meth:`write_into` then moves it into the run directory as ``recording.rrd`` (use it as one
    of :func:`hybridvs.outputs.write_run`'s ``extra_writers``). ``"spawn"`` starts the native
    viewer; ``"serve"`` hosts a gRPC server and the web viewer on localhost and prints the
    address (call :meth:`keep_serving` at the end to keep it up).

    Attributes:
        mode: The viewer mode.
        address: The web viewer's address (``"serve"``), else ``None``.
        recording_path: Where ``"save"`` is writing (moved by :meth:`write_into`), else ``None``.
    """

    def __init__(
        self,
        scenario: Scenario,
        mode: str,
        out_dir: Path | str,
        *,
        task: int = 0,
        image_every: int = 1,
        jpeg_quality: int = 80,
        web_port: int | None = None,
        grpc_port: int | None = None,
        open_browser: bool = False,
    ) -> None:
        """Open the recording and log the static parts.

        Args:
            scenario: The resolved scenario of the run.
            mode: ``"save"``, ``"spawn"`` or ``"serve"``.
            out_dir: The run's output directory (``"save"``).
            task: Index of the batch entry to log.
            image_every: Log the rendered image every this many iterations.
            jpeg_quality: JPEG quality of the logged images (1..100).
            web_port: Port of the web viewer (``"serve"``; default 9090).
            grpc_port: Port of the gRPC server (``"serve"``; default 9876).
            open_browser: Open a browser on the web viewer (``"serve"``).

        Raises:
            HybridVSError: Unknown mode, or the viewer cannot be started.
        """
        import rerun as rr

        if mode not in VIEWER_MODES or mode == "none":
            raise HybridVSError(f"RerunLogger mode must be save, spawn or serve, got {mode!r}")
        self.rr = rr
        self.mode = mode
        self.scenario = scenario
        self.task = task
        self.image_every = max(1, int(image_every))
        self.jpeg_quality = int(jpeg_quality)
        self.intr = scenario.camera.intrinsics()
        self.points_o = scenario.target.array()
        self.cd_T_o = scenario.task.desired.matrix()
        xy, _ = project(transform_points(self.cd_T_o, self.points_o))
        self.goal_uv = self.intr.to_pixels(xy)
        self.address: str | None = None
        self.recording_path: Path | None = None
        self._closed = False
        self._started = False
        self._arm: _Arm | None = None
        self._arm_failed = False
        self._tracks = _Segments("world/camera/image/tracks")
        self._path = _Segments("world/camera_path")
        n = len(self.points_o)
        self._colors = feature_colors(n)
        self._labels = [str(j) for j in range(n)]

        self.rec = rr.RecordingStream(
            APPLICATION_ID, recording_id=f"{scenario.name}-{scenario.law.name}-{os.getpid()}"
        )
        blueprint = self.blueprint()
        try:
            if mode == "save":
                out = Path(out_dir)
                out.parent.mkdir(parents=True, exist_ok=True)
                self.recording_path = out.parent / f".{out.name}.{RECORDING_NAME}.part"
                self.rec.save(self.recording_path, default_blueprint=blueprint)
            elif mode == "spawn":
                if not has_display():
                    raise HybridVSError(
                        "--viewer spawn needs a display (DISPLAY or WAYLAND_DISPLAY is unset); "
                        "use --viewer serve (web viewer) or --viewer save and `hybridvs view`"
                    )
                # The viewer shipped with rerun-sdk, found even when the venv is not activated.
                rr.spawn(
                    recording=self.rec,
                    executable_path=rerun_executable(),
                    default_blueprint=blueprint,
                )
            else:
                url = self.rec.serve_grpc(grpc_port=grpc_port, default_blueprint=blueprint)
                port = 9090 if web_port is None else web_port
                rr.serve_web_viewer(web_port=port, open_browser=open_browser, connect_to=url)
                self.address = f"http://localhost:{port}/?url={urllib.parse.quote(url, safe='')}"
                print(f"rerun web viewer: {self.address}", file=sys.stderr, flush=True)
        except HybridVSError:
            raise
        except Exception as err:  # rerun raises plain RuntimeError/OSError here
            raise HybridVSError(f"cannot start the rerun {mode} sink: {err}") from None
        self._log_static()

    # -- layout -------------------------------------------------------------------------------

    def blueprint(self) -> Any:
        """The default layout: image view and 3-D view side by side, time series below."""
        rrb = self.rr.blueprint
        series = [
            rrb.TimeSeriesView(origin="plots/error/error_norm", name="|e|"),
            rrb.TimeSeriesView(origin="plots/error/pixel_rms_px", name="pixel RMS (px)"),
            rrb.TimeSeriesView(origin="plots/twist", name="twist (camera frame)"),
            rrb.TimeSeriesView(
                origin="plots", contents=["plots/weights", "plots/gain"], name="weights, gain"
            ),
        ]
        if self.scenario.backend == "mujoco":
            series.append(rrb.TimeSeriesView(origin="plots/dq", name="joint velocities"))
            series.append(rrb.TimeSeriesView(origin="plots/extras", name="backend"))
        return rrb.Blueprint(
            rrb.Vertical(
                rrb.Horizontal(
                    rrb.Spatial2DView(origin="world/camera/image", name="image"),
                    rrb.Spatial3DView(
                        origin="world",
                        contents=[
                            "+ $origin/**",
                            "+ /arm/**",
                            "- /arm/ur5/collision_geometries/**",
                        ],
                        name="world",
                    ),
                ),
                rrb.Horizontal(*series),
                row_shares=[3, 2],
            ),
            collapse_panels=False,
        )

    def _log_static(self) -> None:
        rr, rec, intr = self.rr, self.rec, self.intr
        # The MuJoCo world (robot base) is z up; the ideal camera's world is the target frame,
        # seen by the camera much as the camera frame itself (RDF).
        up = self.scenario.backend == "mujoco"
        rec.log(
            "world",
            rr.ViewCoordinates.RIGHT_HAND_Z_UP if up else rr.ViewCoordinates.RDF,
            static=True,
        )
        rec.log(
            "world/camera/image",
            rr.Pinhole(
                image_from_camera=intr.K,
                resolution=[intr.width, intr.height],
                camera_xyz=rr.ViewCoordinates.RDF,
                image_plane_distance=0.1,
            ),
            static=True,
        )
        w, h = intr.width - 0.5, intr.height - 0.5
        rec.log(
            "world/camera/image/border",
            rr.LineStrips2D(
                [[[-0.5, -0.5], [w, -0.5], [w, h], [-0.5, h], [-0.5, -0.5]]],
                colors=[[0, 0, 0]],
                radii=1.0,
            ),
            static=True,
        )
        g, m = self.goal_uv, MARKER_PX
        crosses = []
        for u, v in g:
            crosses += [[[u - m, v], [u + m, v]], [[u, v - m], [u, v + m]]]
        rec.log(
            "world/camera/image/desired",
            rr.LineStrips2D(crosses, colors=np.repeat(self._colors, 2, axis=0), radii=1.0),
            rr.Points2D(g, colors=self._colors, radii=1.0, labels=self._labels, show_labels=False),
            static=True,
        )
        styles = {
            "plots/twist": list(TWIST_NAMES),
            "plots/weights": ["lambda1 (2D)", "lambda2 (3D)"],
            "plots/gain": ["lambda"],
            "plots/error/error_norm": ["|e|"],
            "plots/error/pixel_rms_px": ["pixel RMS (px)"],
        }
        for path, labels in styles.items():
            rec.log(path, rr.SeriesLines(names=labels), static=True)

    def _log_first(self, obs: Observation) -> None:
        """Static parts that need the first observation (world poses, image or not, arm)."""
        rr, rec, b = self.rr, self.rec, self.task
        w_T_c0 = obs.true_w_T_c[b]
        w_T_o = w_T_c0 @ obs.true_c_T_o[b]
        w_T_cd = w_T_o @ inv_pose(self.cd_T_o)
        rec.log(
            "world/target/points",
            rr.Points3D(
                transform_points(w_T_o, self.points_o),
                colors=self._colors,
                radii=0.006,
                labels=self._labels,
            ),
            static=True,
        )
        rec.log("world/goal", pose_transform(rr, w_T_cd), rr.TransformAxes3D(0.05), static=True)
        rec.log(
            "world/goal/frustum",
            rr.Pinhole(
                image_from_camera=self.intr.K,
                resolution=[self.intr.width, self.intr.height],
                camera_xyz=rr.ViewCoordinates.RDF,
                image_plane_distance=0.05,
                color=[40, 160, 40],
            ),
            static=True,
        )
        rec.log(
            "world/straight_line",
            rr.LineStrips3D([[w_T_c0[:3, 3], w_T_cd[:3, 3]]], colors=[[40, 160, 40]], radii=0.001),
            static=True,
        )
        if obs.image is None:
            blank = np.full((self.intr.height, self.intr.width, 3), 235, dtype=np.uint8)
            rec.log(
                "world/camera/image/background",
                rr.Image(blank, draw_order=-20.0).compress(jpeg_quality=50),
                static=True,
            )
        if "q" in obs.extras:
            try:
                self._arm = _Arm(rr, rec)
            except Exception as err:  # optional: a missing URDF or mesh must not stop the run
                self._arm_failed = True
                print(f"hybridvs: rerun: arm model not logged ({err})", file=sys.stderr)
        if "dq" in obs.extras:
            n = np.asarray(obs.extras["dq"][self.task]).size
            names = self._arm.joint_names if self._arm is not None else []
            names = names if len(names) == n else [f"joint{i}" for i in range(n)]
            rec.log("plots/dq", rr.SeriesLines(names=names), static=True)

    # -- per iteration ------------------------------------------------------------------------

    def on_iteration(self, k: int, obs: Observation, out: LawOutput) -> None:
        """Log row ``k`` (the runner's ``on_iteration`` callback).

        Args:
            k: Iteration index.
            obs: The observation of this iteration.
            out: The law's output of this iteration.
        """
        if self._closed:
            return
        rr, rec, b = self.rr, self.rec, self.task
        if not self._started:
            self._log_first(obs)
            self._started = True
        rec.set_time("iteration", sequence=k)
        rec.set_time("sim_time", duration=k * self.scenario.dt_s)

        w_T_c = obs.true_w_T_c[b]
        rec.log("world/camera", pose_transform(rr, w_T_c))
        entity, seg = self._path.add(w_T_c[None, :3, 3])
        rec.log(entity, rr.LineStrips3D(seg, colors=[[30, 30, 200]], radii=0.0015))

        if obs.image is not None and k % self.image_every == 0:
            rec.log(
                "world/camera/image/rgb",
                rr.Image(obs.image, draw_order=-10.0).compress(jpeg_quality=self.jpeg_quality),
            )
        uv = obs.uv_px[b]
        seen = np.all(np.isfinite(uv), axis=-1)
        rec.log(
            "world/camera/image/measured",
            rr.Points2D(
                uv[seen], colors=self._colors[seen], radii=4.0, labels=np.array(self._labels)[seen]
            ),
        )
        rec.log(
            "world/camera/image/projected",
            rr.Points2D(obs.true_uv_px[b], colors=self._colors, radii=1.5),
        )
        entity, seg = self._tracks.add(obs.true_uv_px[b])
        rec.log(entity, rr.LineStrips2D(seg, colors=self._colors, radii=1.0))

        rms = float(np.sqrt(np.mean(np.sum((obs.true_uv_px[b] - self.goal_uv) ** 2, axis=-1))))
        rec.log("plots/error/error_norm", rr.Scalars(float(np.linalg.norm(out.error[b]))))
        rec.log("plots/error/pixel_rms_px", rr.Scalars(rms))
        rec.log("plots/twist", rr.Scalars(out.twist[b]))
        rec.log("plots/weights", rr.Scalars([out.lambda1[b], out.lambda2[b]]))
        rec.log("plots/gain", rr.Scalars(float(out.gain[b])))
        if self._arm is not None:
            self._arm.log(rec, np.asarray(obs.extras["q"][b], dtype=float).ravel())
        if "dq" in obs.extras:
            rec.log("plots/dq", rr.Scalars(np.asarray(obs.extras["dq"][b], dtype=float).ravel()))
        for key, values in obs.extras.items():
            if key not in ("q", "dq"):
                v = np.asarray(values[b], dtype=float).ravel()
                if v.size == 1:
                    rec.log(f"plots/extras/{key}", rr.Scalars(float(v[0])))

    # -- ending -------------------------------------------------------------------------------

    def flush(self) -> None:
        """Push everything logged so far to the sink."""
        if not self._closed:
            self.rec.flush()

    def write_into(self, directory: Path | str) -> Path | None:
        """Finish a ``"save"`` recording and move it to ``directory / "recording.rrd"``.

        Suitable as one of :func:`hybridvs.outputs.write_run`'s ``extra_writers`` (it is given
        the staging directory). Does nothing in the other modes.

        Args:
            directory: The (staging) run directory.

        Returns:
            The recording's path, or ``None`` when not saving.
        """
        if self.mode != "save" or self.recording_path is None:
            return None
        self._finish()
        dest = Path(directory) / RECORDING_NAME
        shutil.move(self.recording_path, dest)
        self.recording_path = None
        return dest

    def keep_serving(self) -> None:
        """``"serve"``: keep the process (and the web viewer) alive until Ctrl-C."""
        if self.mode != "serve" or self._closed:
            return
        self.flush()
        print(f"serving {self.address} - press Ctrl-C to stop", file=sys.stderr, flush=True)
        try:
            import threading

            threading.Event().wait()
        except KeyboardInterrupt:
            pass

    def _finish(self) -> None:
        """Flush and disconnect. A viewer that went away (spawn/serve) is reported, not raised:
        the run's own outputs matter more than the live view."""
        if self._closed:
            return
        self._closed = True
        try:
            self.rec.flush(timeout_sec=FLUSH_TIMEOUT_S if self.mode != "save" else 1e38)
            self.rec.disconnect()
        except Exception as err:  # rerun raises RuntimeError for an unreachable viewer
            if self.mode == "save":
                raise HybridVSError(f"cannot write the rerun recording: {err}") from None
            print(f"hybridvs: rerun viewer not reachable ({err})", file=sys.stderr)

    def close(self) -> None:
        """Flush and close the sink; a ``"save"`` recording never moved into a run directory
        (the run failed) is deleted. Safe to call twice."""
        self._finish()
        if self.recording_path is not None:
            self.recording_path.unlink(missing_ok=True)
            self.recording_path = None

    def __enter__(self) -> RerunLogger:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def view_run(run_dir: Path | str, *, wait: bool = False) -> subprocess.Popen[bytes]:
    """Open a saved run's ``recording.rrd`` in the native viewer (``hybridvs view RUN_DIR``).

    Args:
        run_dir: A run directory written with ``--viewer save`` (or the ``.rrd`` file itself).
        wait: Wait for the viewer to be closed.

    Returns:
        The viewer process.

    Raises:
        HybridVSError: There is no recording, or the viewer cannot be started.
    """
    path = Path(run_dir)
    rrd = path if path.suffix == ".rrd" else path / RECORDING_NAME
    if not path.exists():
        raise HybridVSError(f"{str(path)!r} does not exist; give a run directory")
    if not rrd.is_file():
        raise HybridVSError(
            f"no {RECORDING_NAME} in {str(path)!r}; record one with "
            "`hybridvs run SCENARIO --viewer save`"
        )
    if not has_display():
        raise HybridVSError(
            f"no display to open the viewer on; copy {str(rrd)!r} to a machine with one and run "
            f"`rerun {rrd.name}`, or open it in the web viewer (`rerun --web-viewer {rrd.name}`)"
        )
    exe = rerun_executable()
    try:
        proc = subprocess.Popen([exe, str(rrd)])
    except OSError as err:
        raise HybridVSError(f"cannot start the rerun viewer {exe!r}: {err.strerror}") from None
    if wait:
        proc.wait()
    return proc


def has_display() -> bool:
    """Whether a native viewer window can open (always on macOS/Windows; X11 or Wayland on
    Linux)."""
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def rerun_executable() -> str:
    """Path of the ``rerun`` CLI/viewer shipped with rerun-sdk (next to the Python, or on PATH).

    Raises:
        HybridVSError: No ``rerun`` executable is found.
    """
    local = Path(sys.executable).parent / "rerun"
    if local.is_file():
        return str(local)
    found = shutil.which("rerun")
    if found is None:
        raise HybridVSError("the rerun viewer is not installed (pip install rerun-sdk)")
    return found
