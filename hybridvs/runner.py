"""The servo loop: observe, compute the law, check the stop rule, move; batched over tasks.

At iteration ``k`` (time ``t = k dt``) the runner observes the scene, evaluates the law and
records the row; then it stops a task when its stop rule holds (the command of that iteration is
then *not* applied), when the law lacks features (``on_feature_loss = "stop"``), when the
backend reports a fault, or when the twist is not finite. Otherwise the twist is applied for
``dt``. Tasks still running after ``max_iterations`` stop with ``"max iterations"``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from hybridvs.backends.base import Backend, Observation
from hybridvs.camera import Intrinsics
from hybridvs.config import Scenario
from hybridvs.geometry import inv_pose
from hybridvs.laws import registry
from hybridvs.laws.base import Goal, LawOutput, ServoLaw

if TYPE_CHECKING:
    from hybridvs.modelfree.pipeline import ModelFreePipeline

FloatArray = NDArray[np.float64]

CONVERGED = "converged"
FEATURES_LOST = "features lost"
MAX_ITERATIONS = "max iterations"
NOT_FINITE = "non-finite command"


@dataclass
class RunResult:
    """Recorded trajectory of ``B`` tasks over ``K`` iterations (rows ``k >= iterations[b]`` of
    task ``b`` repeat its last state and must be ignored: use :meth:`valid`).

    Attributes:
        time_s: ``(K,)``.
        w_T_c: True camera poses ``(K, B, 4, 4)``.
        c_T_o: True target poses in the camera ``(K, B, 4, 4)``.
        twist: Commanded twists ``(K, B, 6)`` (zero when not applied).
        error_norm: ``|e|`` of the law's error ``(K, B)``.
        error_sumsquare: ``|e|^2`` ``(K, B)``.
        pixel_rms: True pixel RMS distance to the desired points ``(K, B)``.
        uv_px: True pixel positions ``(K, B, N, 2)``.
        uv_meas_px: Measured pixel positions ``(K, B, N, 2)`` (NaN when not measured).
        in_image: ``(K, B, N)``; measured: ``(K, B, N)``.
        gain, lambda1, lambda2: ``(K, B)``; law_ok: ``(K, B)``.
        extras: Backend extras, each ``(K, B, ...)``.
        iterations: Rows recorded per task ``(B,)``.
        stop_reason: ``(B,)`` strings; converged: ``(B,)``.
        goal_uv_px: Desired pixel positions ``(B, N, 2)``.
        w_T_cd: Desired camera poses in the world ``(B, 4, 4)``.
        w_T_o: Target poses in the world ``(B, 4, 4)``.
        wall_time_s: Wall-clock time of the loop.
    """

    time_s: FloatArray
    w_T_c: FloatArray
    c_T_o: FloatArray
    twist: FloatArray
    error_norm: FloatArray
    error_sumsquare: FloatArray
    pixel_rms: FloatArray
    uv_px: FloatArray
    uv_meas_px: FloatArray
    in_image: NDArray[np.bool_]
    measured: NDArray[np.bool_]
    gain: FloatArray
    lambda1: FloatArray
    lambda2: FloatArray
    law_ok: NDArray[np.bool_]
    extras: dict[str, FloatArray]
    iterations: NDArray[np.int64]
    stop_reason: NDArray[np.str_]
    converged: NDArray[np.bool_]
    goal_uv_px: FloatArray
    w_T_cd: FloatArray
    w_T_o: FloatArray
    intrinsics: Intrinsics
    points_o: FloatArray
    wall_time_s: float

    def valid(self) -> NDArray[np.bool_]:
        """``(K, B)`` mask of recorded rows."""
        return np.arange(len(self.time_s))[:, None] < self.iterations[None, :]


@dataclass
class _Recorder:
    """Accumulates per-iteration arrays (lists of ``(B, ...)`` arrays)."""

    rows: dict[str, list[FloatArray]] = field(default_factory=dict)

    def add(self, **values: FloatArray) -> None:
        """Append one row per key (backends return fresh arrays every period, so no copy)."""
        for key, v in values.items():
            self.rows.setdefault(key, []).append(v)

    def stacked(self, key: str) -> FloatArray:
        return np.stack(self.rows[key]) if key in self.rows else np.zeros((0,))


def stop_satisfied(scenario: Scenario, out: LawOutput, pixel_rms: FloatArray) -> NDArray[np.bool_]:
    """``(B,)`` whether the scenario's stop rule holds."""
    if scenario.stop.rule == "error_sumsquare":
        return out.ok & (np.sum(out.error**2, axis=-1) < scenario.stop.threshold)
    return out.ok & (pixel_rms < scenario.stop.threshold)


def stop_reasons(
    scenario: Scenario, out: LawOutput, rms: FloatArray, status: NDArray[np.str_] | None
) -> tuple[NDArray[np.bool_], NDArray[np.object_] | None]:
    """``(stopping (B,), reason (B,))``, first match of: converged, features lost (when the
    scenario stops on loss), a backend fault, a non-finite command. ``reason`` is ``None``
    when no task stops."""
    conditions = [(stop_satisfied(scenario, out, rms), CONVERGED)]
    if scenario.stop.on_feature_loss == "stop" and not out.ok.all():
        conditions.append((~out.ok, FEATURES_LOST))
    if status is not None:
        conditions.append((status != "", None))
    finite = np.isfinite(out.twist).all(axis=-1)
    if not finite.all():
        conditions.append((~finite, NOT_FINITE))
    stopping = conditions[0][0]
    for cond, _ in conditions[1:]:
        stopping = stopping | cond
    if not stopping.any():
        return stopping, None
    reason = np.full(len(rms), "", dtype=object)
    for cond, label in reversed(conditions):  # the first condition wins
        reason[cond] = status[cond] if label is None else label
    return stopping, reason


def pixel_rms(uv: FloatArray, goal_uv: FloatArray) -> FloatArray:
    """RMS over points of the pixel distance ``|uv_k - uv*_k|``: ``(B, N, 2) -> (B,)``."""
    d = uv - goal_uv
    return np.sqrt((d * d).sum(axis=(-2, -1)) / uv.shape[-2])


def measured_pixel_rms(obs: Observation, goal_uv: FloatArray) -> FloatArray:
    """RMS pixel distance of the measured points to their desired pixels ``(B,)`` (NaN when
    none is measured)."""
    if obs.measurement.measured.all():
        return pixel_rms(obs.uv_px, goal_uv)
    d2 = np.sum((obs.uv_px - goal_uv) ** 2, axis=-1)
    m = np.isfinite(d2)
    n = m.sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, np.sqrt(np.where(m, d2, 0.0).sum(axis=-1) / n), np.nan)


def run_loop(
    scenario: Scenario,
    backend: Backend,
    law: ServoLaw,
    goal: Goal,
    on_iteration: Callable[[int, Observation, LawOutput], None] | None = None,
    model_free: ModelFreePipeline | None = None,
    true_goal: Goal | None = None,
) -> RunResult:
    """Run the servo loop of ``scenario`` on ``backend`` (batched over its tasks).

    The stop rule sees what the controller sees: the measured pixels against the desired ones
    (``goal``); the recorded ``pixel_rms`` and the metrics use the ground truth (``true_goal``).

    Args:
        scenario: Shared settings (dt, stop rule, limits, camera, target).
        backend: The simulated camera(s).
        law: The control law.
        goal: Desired features of each task, as the law uses them.
        true_goal: The exact desired features (default ``goal``), for the record.
        on_iteration: Optional callback (viewer, progress) called after each recorded row.
        model_free: For the model-free laws, the pipeline that estimates ``c0_T_cd`` at the
            first period and ``c0_T_c`` and the depths at every period.

    Returns:
        The recorded :class:`RunResult`.
    """
    B = backend.batch_size
    intr = scenario.camera.intrinsics()
    true_goal = goal if true_goal is None else true_goal
    goal_uv = intr.to_pixels(goal.xy)
    true_goal_uv = intr.to_pixels(true_goal.xy)
    dt = scenario.dt_s
    rec = _Recorder()
    active = np.ones(B, dtype=bool)
    iterations = np.zeros(B, dtype=np.int64)
    reasons = np.full(B, MAX_ITERATIONS, dtype=object)
    times: list[float] = []
    w_T_o = None
    twist = None
    start = time.perf_counter()
    for k in range(scenario.max_iterations):
        obs = backend.observe()
        if w_T_o is None:
            w_T_o = obs.true_w_T_c @ obs.true_c_T_o
            if model_free is not None:
                goal = model_free.start(obs, goal)
        if model_free is not None:
            obs = model_free.observe(obs, twist, dt)
            if model_free.cfg.refine_goal:
                goal = model_free.refine_goal(goal)
        out = law.compute(obs.measurement, goal, k * dt)
        rms = pixel_rms(obs.true_uv_px, true_goal_uv)
        if obs.uv_px is obs.true_uv_px and goal is true_goal:
            meas_rms = rms  # exact measurements of the exact goal: the same number
        else:
            meas_rms = measured_pixel_rms(obs, goal_uv)
        stopping, reason = stop_reasons(scenario, out, meas_rms, obs.status)
        if reason is not None or not active.all():
            stopping &= active
            twist = np.where((active & ~stopping)[:, None], out.twist, 0.0)
        else:
            twist = out.twist
        sumsq = (out.error * out.error).sum(axis=-1)
        times.append(k * dt)
        rec.add(
            w_T_c=obs.true_w_T_c,
            c_T_o=obs.true_c_T_o,
            twist=twist,
            error_norm=np.sqrt(sumsq),
            error_sumsquare=sumsq,
            pixel_rms=rms,
            uv_px=obs.true_uv_px,
            uv_meas_px=obs.uv_px,
            in_image=obs.in_image,
            measured=obs.measurement.measured,
            gain=out.gain,
            lambda1=out.lambda1,
            lambda2=out.lambda2,
            law_ok=out.ok,
        )
        for key, v in obs.extras.items():
            rec.add(**{f"extra:{key}": np.array(v, copy=True)})
        iterations += active
        if reason is not None:
            reasons[stopping] = reason[stopping]
            active &= ~stopping
        if on_iteration is not None:
            on_iteration(k, obs, out)
        if reason is not None and not active.any():
            break
        backend.apply(twist, dt)
    wall = time.perf_counter() - start
    w_T_o = np.broadcast_to(np.eye(4), (B, 4, 4)) if w_T_o is None else w_T_o
    S = rec.stacked
    return RunResult(
        time_s=np.array(times),
        w_T_c=S("w_T_c"),
        c_T_o=S("c_T_o"),
        twist=S("twist"),
        error_norm=S("error_norm"),
        error_sumsquare=S("error_sumsquare"),
        pixel_rms=S("pixel_rms"),
        uv_px=S("uv_px"),
        uv_meas_px=S("uv_meas_px"),
        in_image=S("in_image"),
        measured=S("measured"),
        gain=S("gain"),
        lambda1=S("lambda1"),
        lambda2=S("lambda2"),
        law_ok=S("law_ok"),
        extras={k[6:]: S(k) for k in rec.rows if k.startswith("extra:")},
        iterations=iterations,
        stop_reason=reasons.astype(str),
        converged=reasons.astype(str) == CONVERGED,
        goal_uv_px=true_goal_uv,
        w_T_cd=w_T_o @ inv_pose(true_goal.cd_T_o),
        w_T_o=w_T_o,
        intrinsics=intr,
        points_o=scenario.target.array(),
        wall_time_s=wall,
    )


def task_poses(scenarios: list[Scenario]) -> tuple[FloatArray, FloatArray]:
    """Stack ``(c0_T_o, cd_T_o)`` of several scenarios: two ``(B, 4, 4)`` arrays."""
    c0 = np.stack([s.task.initial.matrix() for s in scenarios])
    cd = np.stack([s.task.desired.matrix() for s in scenarios])
    return c0, cd


def make_backend(scenario: Scenario, c0_T_o: FloatArray, seeds: NDArray[np.int64]) -> Backend:
    """Build the scenario's backend for the initial poses ``c0_T_o (B, 4, 4)``."""
    if scenario.backend == "ideal":
        from hybridvs.backends.ideal import IdealCamera

        return IdealCamera(
            scenario.camera.intrinsics(),
            scenario.target.array(),
            c0_T_o,
            pixel_std_px=scenario.noise.pixel_std_px,
            clip_to_image=scenario.ideal.clip_to_image,
            seeds=seeds,
        )
    from hybridvs.backends.mujoco import MujocoArm

    return MujocoArm.from_scenario(scenario, c0_T_o)


def run_scenarios(
    scenarios: list[Scenario],
    on_iteration: Callable[[int, Observation, LawOutput], None] | None = None,
    wrap_law: Callable[[ServoLaw], ServoLaw] | None = None,
) -> RunResult:
    """Run several tasks that share everything but their poses and seeds, as one batch.

    Args:
        scenarios: Scenarios identical except for ``task`` and ``seed`` (the first one's
            settings are used for the rest).
        on_iteration: See :func:`run_loop`.
        wrap_law: Optional wrapper around the law (e.g. the benchmark's perception errors:
            wrong intrinsics, dropout, latency), applied after the law is built.
    """
    base = scenarios[0]
    c0, cd = task_poses(scenarios)
    seeds = np.array([s.seed for s in scenarios], dtype=np.int64)
    backend = make_backend(base, c0, seeds)
    try:
        true_goal = Goal.from_pose(cd, base.target.array())
        goal = true_goal
        if base.backend == "mujoco" and base.mujoco.goal_from_image:
            goal = backend.desired_goal()
        law = registry.make(base.law)
        if wrap_law is not None:
            law = wrap_law(law)
        model_free = None
        if registry.get(base.law.name).model_free:
            from hybridvs.modelfree.pipeline import ModelFreePipeline

            model_free = ModelFreePipeline(base, seeds)
        return run_loop(base, backend, law, goal, on_iteration, model_free, true_goal)
    finally:
        backend.close()


def run_scenario(
    scenario: Scenario,
    on_iteration: Callable[[int, Observation, LawOutput], None] | None = None,
) -> RunResult:
    """Run one scenario (a batch of one)."""
    return run_scenarios([scenario], on_iteration)
