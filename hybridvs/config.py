"""Scenario configuration: typed dataclasses, the single source of truth of a run.

A scenario TOML file (see ``scenarios/`` and the README) is parsed with :mod:`tomllib` and loaded
into :class:`Scenario` by :func:`load_scenario`, which validates every field and reports the first
problem as a :class:`~hybridvs.errors.ScenarioError` naming the dotted field path.

Poses in a scenario are the pose of the *target in the camera frame*, ``c_T_o``, given as a
translation in metres plus one rotation: ``theta_u_rad`` (axis times angle), ``rpy_deg``
(URDF roll-pitch-yaw, ``R = Rz(yaw) Ry(pitch) Rx(roll)``) or ``rotation_matrix`` (3 rows).
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, ClassVar, Literal

import numpy as np
import tomli_w

from hybridvs.camera import Intrinsics
from hybridvs.dataload import from_dict, require_positive, to_dict
from hybridvs.errors import GeometryError, ScenarioError
from hybridvs.geometry import check_rotation, exp3, make_pose, rpy_deg_to_matrix, transform_points
from hybridvs.modelfree.config import ModelFreeConfig

Vec3 = tuple[float, float, float]

#: Six non-planar target points (target frame, metres): a 0.2 m square plus two points
#: 8 cm in front of / 6 cm behind its plane, placed so that no two project onto each other.
DEFAULT_TARGET_POINTS: tuple[Vec3, ...] = (
    (-0.1, -0.1, 0.0),
    (0.1, -0.1, 0.0),
    (0.1, 0.1, 0.0),
    (-0.1, 0.1, 0.0),
    (0.0, 0.03, -0.08),
    (0.05, -0.04, 0.06),
)


@dataclass(frozen=True)
class PoseSpec:
    """A rigid pose: translation plus exactly one (or no) rotation parametrisation.

    Attributes:
        translation_m: Translation in metres.
        theta_u_rad: Rotation as axis times angle (radians).
        rpy_deg: Rotation as URDF roll-pitch-yaw in degrees.
        rotation_matrix: Rotation as a 3x3 matrix (rows).
    """

    translation_m: Vec3 = (0.0, 0.0, 0.0)
    theta_u_rad: Vec3 | None = None
    rpy_deg: Vec3 | None = None
    rotation_matrix: tuple[Vec3, Vec3, Vec3] | None = None

    #: The rotation parametrisations, of which a pose gives at most one.
    ROTATION_FIELDS: ClassVar[tuple[str, ...]] = ("theta_u_rad", "rpy_deg", "rotation_matrix")
    #: Groups of alternatives (a partial table over a default pose that names one of them
    #: replaces the default's rotation; see :func:`hybridvs.dataload.from_dict`).
    EXCLUSIVE_FIELDS: ClassVar[tuple[tuple[str, ...], ...]] = (ROTATION_FIELDS,)

    def validate(self) -> None:
        given = [n for n in self.ROTATION_FIELDS if getattr(self, n)]
        if len(given) > 1:
            raise ScenarioError(given[1], f"give one rotation, not both {given[0]} and {given[1]}")
        if self.rotation_matrix is not None:
            try:
                check_rotation(np.array(self.rotation_matrix), tol=1e-6)
            except GeometryError as err:
                raise ScenarioError(
                    "rotation_matrix", f"{err}; give an orthonormal matrix"
                ) from None
        if not np.all(np.isfinite(self.translation_m)):
            raise ScenarioError("translation_m", "must be finite")

    def rotation(self) -> np.ndarray:
        """The 3x3 rotation matrix."""
        if self.theta_u_rad is not None:
            return exp3(np.array(self.theta_u_rad))
        if self.rpy_deg is not None:
            return rpy_deg_to_matrix(np.array(self.rpy_deg))
        if self.rotation_matrix is not None:
            return np.array(self.rotation_matrix, dtype=float)
        return np.eye(3)

    def matrix(self) -> np.ndarray:
        """The 4x4 homogeneous transform."""
        return make_pose(self.rotation(), np.array(self.translation_m))


# The [mujoco] table uses PoseSpec, so it is imported once PoseSpec exists (import cycle).
from hybridvs.sim.config import MujocoConfig  # noqa: E402


@dataclass(frozen=True)
class CameraConfig:
    """Pinhole intrinsics; ``focal_length_px`` sets ``fx = fy`` unless ``fx_px``/``fy_px`` given.

    The principal point defaults to the image centre ``((w - 1) / 2, (h - 1) / 2)`` (pixel
    centres at integer coordinates, as in OpenCV).
    """

    focal_length_px: float = 1000.0
    fx_px: float | None = None
    fy_px: float | None = None
    width_px: int = 640
    height_px: int = 480
    cx_px: float | None = None
    cy_px: float | None = None

    def validate(self) -> None:
        for name in ("focal_length_px", "fx_px", "fy_px"):
            v = getattr(self, name)
            if v is not None and not v > 0:
                raise ScenarioError(name, f"must be > 0 pixels, got {v}")
        for name in ("width_px", "height_px"):
            if not 8 <= getattr(self, name) <= 8192:
                raise ScenarioError(name, f"must be between 8 and 8192, got {getattr(self, name)}")

    def intrinsics(self) -> Intrinsics:
        """The :class:`~hybridvs.camera.Intrinsics` this table describes."""
        fx = self.fx_px if self.fx_px is not None else self.focal_length_px
        fy = self.fy_px if self.fy_px is not None else self.focal_length_px
        cx = self.cx_px if self.cx_px is not None else (self.width_px - 1) / 2.0
        cy = self.cy_px if self.cy_px is not None else (self.height_px - 1) / 2.0
        return Intrinsics(fx, fy, cx, cy, self.width_px, self.height_px)


@dataclass(frozen=True)
class TargetConfig:
    """The target's points (marker centres) in the target frame, metres."""

    points_m: tuple[Vec3, ...] = DEFAULT_TARGET_POINTS

    def validate(self) -> None:
        P = np.array(self.points_m, dtype=float).reshape(-1, 3)
        if len(P) < 3:
            raise ScenarioError("points_m", f"needs at least 3 points, got {len(P)}")
        if not np.all(np.isfinite(P)):
            raise ScenarioError("points_m", "must be finite")
        d = np.linalg.norm(P[:, None] - P[None], axis=-1) + np.eye(len(P))
        if d.min() < 1e-6:
            i, j = np.unravel_index(np.argmin(d), d.shape)
            raise ScenarioError("points_m", f"points {i} and {j} coincide; give distinct points")

    def array(self) -> np.ndarray:
        """Points as an ``(N, 3)`` array."""
        return np.array(self.points_m, dtype=float)


@dataclass(frozen=True)
class TaskConfig:
    """The positioning task: target pose in the initial and the desired camera frames."""

    initial: PoseSpec
    desired: PoseSpec


@dataclass(frozen=True)
class GainConfig:
    """Gain ``lambda``: constant, or adaptive ``lambda(x) = a exp(-b x) + c``.

    ``x`` is the infinity norm of the error (as ViSP's ``vpAdaptiveGain``). The adaptive gain is
    given either by ``a, b, c`` or, as in ViSP, by ``at_zero`` (``a + c``), ``at_infinity``
    (``c``) and ``slope_at_zero`` (``a b``).
    """

    type: Literal["constant", "adaptive"] = "constant"
    value: float = 0.5
    a: float | None = None
    b: float | None = None
    c: float | None = None
    at_zero: float | None = None
    at_infinity: float | None = None
    slope_at_zero: float | None = None

    def coefficients(self) -> tuple[float, float, float]:
        """``(a, b, c)`` of ``lambda(x) = a exp(-b x) + c`` (``(0, 0, value)`` when constant)."""
        if self.type == "constant":
            return 0.0, 0.0, self.value
        if self.at_zero is not None:
            a = self.at_zero - self.at_infinity
            return a, (self.slope_at_zero / a if a != 0 else 0.0), self.at_infinity
        return self.a, self.b, self.c

    def validate(self) -> None:
        if self.type == "constant":
            if not self.value > 0:
                raise ScenarioError("value", f"gain must be > 0, got {self.value}")
            return
        visp = (self.at_zero, self.at_infinity, self.slope_at_zero)
        abc = (self.a, self.b, self.c)
        if all(v is not None for v in visp) and all(v is None for v in abc):
            if not (self.at_zero > 0 and self.at_infinity > 0 and self.slope_at_zero >= 0):
                raise ScenarioError(
                    "at_zero",
                    "adaptive gain needs at_zero > 0, at_infinity > 0, slope_at_zero >= 0",
                )
        elif all(v is not None for v in abc) and all(v is None for v in visp):
            if not (self.c > 0 and self.a + self.c > 0 and self.b >= 0):
                raise ScenarioError("a", "adaptive gain needs c > 0, a + c > 0 and b >= 0")
        else:
            raise ScenarioError(
                "type",
                "adaptive gain needs either a, b, c or at_zero, "
                "at_infinity, slope_at_zero (all three of one set)",
            )


@dataclass(frozen=True)
class SaturationConfig:
    """Velocity saturation: all six components scaled by one factor so that every linear
    component is within ``max_linear_m_s`` and every angular one within ``max_angular_rad_s``
    (ViSP's ``vpRobot::saturateVelocities``; ``vpSimulatorCamera`` uses 0.2 m/s and 0.7 rad/s)."""

    max_linear_m_s: float = 0.2
    max_angular_rad_s: float = 0.7

    def validate(self) -> None:
        if not (self.max_linear_m_s > 0 and self.max_angular_rad_s > 0):
            raise ScenarioError("max_linear_m_s", "saturation limits must be > 0")


@dataclass(frozen=True)
class PinvConfig:
    """SVD pseudo-inverse: singular values below ``threshold * sigma_max`` are dropped (ViSP's
    default is 1e-6); ``damping`` mu > 0 uses ``sigma / (sigma^2 + mu^2)`` (damped least
    squares)."""

    threshold: float = 1e-6
    damping: float = 0.0

    def validate(self) -> None:
        if not 0 <= self.threshold < 1:
            raise ScenarioError("threshold", f"must be in [0, 1), got {self.threshold}")
        if self.damping < 0:
            raise ScenarioError("damping", f"must be >= 0, got {self.damping}")


@dataclass(frozen=True)
class IBVSOptions:
    """Options of ``ibvs``: which interaction matrix, and which depths in it."""

    interaction: Literal["current", "desired", "mean"] = "current"
    depth: Literal["true", "desired", "constant"] = "true"
    constant_depth_m: float = 0.5

    def validate(self) -> None:
        if not self.constant_depth_m > 0:
            raise ScenarioError("constant_depth_m", "must be > 0")


@dataclass(frozen=True)
class PBVSOptions:
    """Options of ``pbvs``: the translation feature, ``cd_t_c`` or ``c_t_o``."""

    translation: Literal["cd_t_c", "c_t_o"] = "cd_t_c"


@dataclass(frozen=True)
class TwoHalfDOptions:
    """Options of ``2.5d``: index of the reference point in ``target.points_m``."""

    reference_point: int = 0


@dataclass(frozen=True)
class WeightsConfig:
    """2D/3D weights ``lambda1`` (image error) and ``lambda2`` (pose error), paper Sec. IV-C.

    * ``constant``: the given ``lambda1``, ``lambda2``.
    * ``importance``: ``lambda1 = w2d / (w2d + w3d)``, ``lambda2 = w3d / (w2d + w3d)``.
    * ``schedule``: PBVS-heavy first, IBVS-heavy at the end:
      ``lambda2(t) = m + (1 - 2 m) exp(-t / tau_s)``, ``lambda1 = 1 - lambda2`` with
      ``m = min_weight``.
    """

    mode: Literal["constant", "importance", "schedule"] = "constant"
    lambda1: float = 1.0
    lambda2: float = 1.0
    omega_2d: float = 1.0
    omega_3d: float = 1.0
    tau_s: float = 2.0
    min_weight: float = 0.05

    def validate(self) -> None:
        require_positive(self, "lambda1", "lambda2", "omega_2d", "omega_3d", "tau_s")
        if not 0 < self.min_weight < 0.5:
            raise ScenarioError("min_weight", f"must be in (0, 0.5), got {self.min_weight}")


@dataclass(frozen=True)
class HybridOptions:
    """Options of the paper's stacked laws ``jtc``, ``jpc``, ``tmjc``, ``pmjc``.

    ``tmjc_gain``: ``"mean"`` uses ``v = -lambda J_mean^T e``; ``"paper"`` uses the paper's
    eq. (11) ``v = -2 lambda (J + J*)^T e``, i.e. four times the gain.
    ``weighting``: ``"cost"`` minimises the weighted cost ``lambda1 E2D + lambda2 E3D`` (rows of
    J and e scaled by the square roots of the weights, so JTC gets eq. (23)); ``"error"`` is the
    paper's eq. (29), ``v = -lambda J^+ diag(lambda1, lambda2) e``.
    ``rotation_error`` (model-free laws only): ``"paper"`` uses the paper's difference of
    theta-u vectors ``theta_u(c0_R_c) - theta_u(c0_R_cd)``; ``"geodesic"`` uses
    ``theta_u(c0_R_cd^T c0_R_c)``.
    """

    weights: WeightsConfig = field(default_factory=WeightsConfig)
    tmjc_gain: Literal["mean", "paper"] = "mean"
    weighting: Literal["cost", "error"] = "cost"
    rotation_error: Literal["paper", "geodesic"] = "paper"
    rotation_error: Literal["paper", "geodesic"] = "paper"


@dataclass(frozen=True)
class LawConfig:
    """The control law and its parameters; only the table of the chosen law family is used."""

    name: str = "jpc"
    gain: GainConfig = field(default_factory=GainConfig)
    saturation: SaturationConfig | None = None
    pinv: PinvConfig = field(default_factory=PinvConfig)
    ibvs: IBVSOptions = field(default_factory=IBVSOptions)
    pbvs: PBVSOptions = field(default_factory=PBVSOptions)
    twohalfd: TwoHalfDOptions = field(default_factory=TwoHalfDOptions)
    hybrid: HybridOptions = field(default_factory=HybridOptions)

    def validate(self) -> None:
        from hybridvs.laws import registry  # late import: laws depend on config

        registry.get(self.name)


@dataclass(frozen=True)
class StopConfig:
    """Stop rule, on what the controller measures.

    * ``pixel_rms``: RMS pixel distance of the measured points to the desired ones below
      ``threshold`` (px; with pixel noise choose a threshold above the noise level).
    * ``error_sumsquare``: squared norm of the law's error vector below ``threshold`` (ViSP's
      tutorials use 1e-4).

    ``on_feature_loss``: ``"stop"`` ends the run with stop_reason ``"features lost"`` when the
    law no longer has the points it needs; ``"continue"`` runs on.
    """

    rule: Literal["pixel_rms", "error_sumsquare"] = "pixel_rms"
    threshold: float = 0.1
    on_feature_loss: Literal["continue", "stop"] = "stop"

    def validate(self) -> None:
        require_positive(self, "threshold")


@dataclass(frozen=True)
class NoiseConfig:
    """Measurement noise: zero-mean Gaussian pixel noise of std ``pixel_std_px`` on each
    coordinate, drawn from the scenario's seed."""

    pixel_std_px: float = 0.0

    def validate(self) -> None:
        if self.pixel_std_px < 0:
            raise ScenarioError("pixel_std_px", f"must be >= 0, got {self.pixel_std_px}")


@dataclass(frozen=True)
class IdealConfig:
    """Ideal camera backend options. ``clip_to_image``: points outside the image are not
    measured (as a real camera); when false (ViSP's simulator) they are measured but flagged."""

    clip_to_image: bool = False


@dataclass(frozen=True)
class Scenario:
    """A complete, validated servoing scenario."""

    name: str
    task: TaskConfig
    description: str = ""
    seed: int = 0
    backend: Literal["ideal", "mujoco"] = "ideal"
    dt_s: float = 0.04
    max_iterations: int = 1500
    camera: CameraConfig = field(default_factory=CameraConfig)
    target: TargetConfig = field(default_factory=TargetConfig)
    law: LawConfig = field(default_factory=LawConfig)
    stop: StopConfig = field(default_factory=StopConfig)
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    ideal: IdealConfig = field(default_factory=IdealConfig)
    mujoco: MujocoConfig = field(default_factory=MujocoConfig)
    model_free: ModelFreeConfig = field(default_factory=ModelFreeConfig)

    def validate(self) -> None:
        if not self.dt_s > 0:
            raise ScenarioError("dt_s", f"must be > 0 seconds, got {self.dt_s}")
        if self.max_iterations < 1:
            raise ScenarioError("max_iterations", f"must be >= 1, got {self.max_iterations}")
        if self.seed < 0:
            raise ScenarioError("seed", f"must be >= 0, got {self.seed}")
        P = self.target.array()
        for which in ("initial", "desired"):
            Z = transform_points(getattr(self.task, which).matrix(), P)[:, 2]
            k = int(np.argmin(Z))
            if Z[k] <= 1e-3:
                raise ScenarioError(
                    f"task.{which}",
                    f"target point {k} is behind the camera (Z = {Z[k]:.3f} m); move the target "
                    "in front of the camera (positive z)",
                )
        from hybridvs.laws import registry

        spec = registry.get(self.law.name)
        if len(P) < spec.min_points:
            raise ScenarioError(
                "target.points_m",
                f"law {self.law.name!r} needs at least {spec.min_points} points, got {len(P)}",
            )
        if spec.family == "2.5d" and not 0 <= self.law.twohalfd.reference_point < len(P):
            raise ScenarioError(
                "law.twohalfd.reference_point",
                f"must index a target point (0..{len(P) - 1}), got "
                f"{self.law.twohalfd.reference_point}",
            )

    def with_law(self, name: str) -> Scenario:
        """A copy running law ``name`` (checked against the registry)."""
        return validated(replace(self, law=replace(self.law, name=name)))


def validated(scenario: Scenario) -> Scenario:
    """Re-run the loader's checks on a programmatically built scenario."""
    return from_dict(Scenario, to_dict(scenario))


def set_path(data: dict[str, Any], dotted: str, value: Any) -> None:
    """Set ``data[a][b][c] = value`` for ``dotted = "a.b.c"``, creating tables on the way."""
    keys = dotted.split(".")
    node = data
    for k in keys[:-1]:
        child = node.setdefault(k, {})
        if not isinstance(child, dict):
            raise ScenarioError(dotted, f"{k!r} is not a table, cannot set a field inside it")
        node = child
    node[keys[-1]] = value


def parse_override(text: str) -> tuple[str, Any]:
    """Parse ``key.path=value`` (value in TOML syntax; a bare word is taken as a string)."""
    if "=" not in text:
        raise ScenarioError("--set", f"expected key.path=value, got {text!r}")
    key, raw = text.split("=", 1)
    key = key.strip()
    if not key or any(not part for part in key.split(".")):
        raise ScenarioError("--set", f"bad key in {text!r}")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    return key, value


def load_scenario_dict(data: dict[str, Any], overrides: tuple[str, ...] = ()) -> Scenario:
    """Validate a parsed scenario table after applying ``--set`` style overrides."""
    for text in overrides:
        key, value = parse_override(text)
        set_path(data, key, value)
    return from_dict(Scenario, data)


def load_scenario(path: str | Path, overrides: tuple[str, ...] = ()) -> Scenario:
    """Read, override and validate a scenario TOML file.

    Raises:
        ScenarioError: the file is missing, is not TOML, or any field is invalid.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise ScenarioError(
            "", f"cannot read scenario file {str(path)!r}: {err.strerror}"
        ) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError("", f"{path}: not valid TOML ({err})") from None
    data.setdefault("name", path.stem)
    return load_scenario_dict(data, overrides)


def dump_scenario(scenario: Scenario) -> str:
    """The scenario as TOML text; ``load_scenario`` of it gives back an equal scenario."""
    return tomli_w.dumps(to_dict(scenario))
