"""Performance metrics of a servo run, computed from the true (ground-truth) trajectory.

For task ``b`` with camera centres ``p_k`` (world), target centre ``o`` (centroid of the
target points), desired camera centre ``p*``, true pixels ``uv_{k,j}`` and desired pixels
``uv*_j`` (``k = 0..K-1`` recorded iterations, ``K-1`` the final one):

* ``final_pixel_rms``: ``sqrt(mean_j |uv_{K-1,j} - uv*_j|^2)`` (px).
* ``final_translation_error_m``: ``|p_{K-1} - p*|``; ``final_rotation_error_deg``: angle of
  ``cd_R_c`` at the last iteration.
* ``camera_retreat_m``: ``max(0, max_k |p_k - o| - max(|p_0 - o|, |p_{K-1} - o|))``: how far the
  camera moves away from the target beyond the larger of its initial and final distances.
* ``path_length_m``: ``sum_k |p_{k+1} - p_k|``; ``path_length_ratio``: path length over the
  straight distance ``|p_{K-1} - p_0|`` (``None`` when that is below 1 mm, e.g. a pure rotation).
* ``max_path_deviation_m``: largest distance of ``p_k`` from the segment ``[p_0, p*]``.
* ``min_border_margin_px``: smallest signed distance of any true projection to the image border
  over the run (negative: a point left the image).
* ``features_lost``: number of points that were outside the image or not measured at least once.
* ``max_feature_excursion_px``: largest distance of any point's image trajectory from the
  segment between its initial and desired pixel positions.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from hybridvs.geometry import inv_pose, rotation_angle, transform_points
from hybridvs.runner import RunResult

FloatArray = NDArray[np.float64]

#: Straight-line distance below which ``path_length_ratio`` is undefined (m).
MIN_STRAIGHT_M = 1e-3


def segment_distance(p: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Distance of points ``p (..., d)`` to the segments ``[a, b]`` (broadcast ``(..., d)``)."""
    ab = b - a
    denom = np.sum(ab * ab, axis=-1)
    s = np.clip(np.sum((p - a) * ab, axis=-1) / np.where(denom > 0, denom, 1.0), 0.0, 1.0)
    s = np.where(denom > 0, s, 0.0)
    return np.linalg.norm(p - (a + s[..., None] * ab), axis=-1)


def task_metrics(result: RunResult, b: int) -> dict[str, Any]:
    """All metrics of task ``b`` (see the module docstring)."""
    n = int(result.iterations[b])
    w_T_c = result.w_T_c[:n, b]
    p = w_T_c[:, :3, 3]
    centre = transform_points(result.w_T_o[b], result.points_o.mean(axis=0, keepdims=True))[0]
    p_star = result.w_T_cd[b, :3, 3]
    dist = np.linalg.norm(p - centre, axis=-1)
    retreat = max(0.0, float(dist.max() - max(dist[0], dist[-1])))
    steps = np.linalg.norm(np.diff(p, axis=0), axis=-1)
    length = float(steps.sum())
    straight = float(np.linalg.norm(p[-1] - p[0]))
    cd_T_c = inv_pose(result.w_T_cd[b]) @ w_T_c[-1]
    uv = result.uv_px[:n, b]
    goal_uv = result.goal_uv_px[b]
    margin = result.intrinsics.border_margin(uv)
    lost = ~(result.in_image[:n, b] & result.measured[:n, b])
    excursion = segment_distance(uv, uv[0][None], goal_uv[None])
    return {
        "converged": bool(result.converged[b]),
        "stop_reason": str(result.stop_reason[b]),
        "iterations": n,
        "final_pixel_rms": float(result.pixel_rms[n - 1, b]),
        "final_translation_error_m": float(np.linalg.norm(p[-1] - p_star)),
        "final_rotation_error_deg": float(np.rad2deg(rotation_angle(cd_T_c[:3, :3]))),
        "camera_retreat_m": retreat,
        "path_length_m": length,
        "path_length_ratio": length / straight if straight >= MIN_STRAIGHT_M else None,
        "max_path_deviation_m": float(segment_distance(p, p[0], p_star).max()),
        "min_border_margin_px": float(np.nanmin(margin)) if np.isfinite(margin).any() else None,
        "features_lost": int(lost.any(axis=0).sum()),
        "max_feature_excursion_px": float(np.nanmax(excursion)),
        "max_abs_vz_m_s": float(np.abs(result.twist[:n, b, 2]).max()),
        "duration_s": float(result.time_s[n - 1]),
    }


#: Backend / estimator extras that are estimation errors against the ground truth.
ESTIMATE_ERRORS = (
    "pose_err_mm",
    "pose_err_deg",
    "mf_err_mm",
    "mf_err_deg",
    "mf_goal_err_mm",
    "mf_goal_err_deg",
)


def estimation_errors(result: RunResult, b: int) -> dict[str, dict[str, float | None]]:
    """Median, max and final value of each estimation error of task ``b`` that was logged
    (model-based PnP ``pose_err_*``, model-free ``mf_err_*`` for ``c0_T_c`` and
    ``mf_goal_err_*`` for ``c0_T_cd``)."""
    n = int(result.iterations[b])
    out = {}
    for key in ESTIMATE_ERRORS:
        if key in result.extras:
            v = np.asarray(result.extras[key][:n, b], dtype=float).reshape(n)
            ok = v[np.isfinite(v)]
            out[key] = {
                "median": float(np.median(ok)) if len(ok) else None,
                "max": float(ok.max()) if len(ok) else None,
                "final": float(v[-1]) if np.isfinite(v[-1]) else None,
            }
    return out


def summary(result: RunResult, b: int = 0) -> dict[str, Any]:
    """Metrics of task ``b`` plus timing of the whole (batched) loop."""
    out = task_metrics(result, b)
    errors = estimation_errors(result, b)
    if errors:
        out["estimation"] = errors
    total = int(result.iterations.sum())
    out["wall_time_s"] = result.wall_time_s
    out["iterations_per_second"] = total / result.wall_time_s if result.wall_time_s > 0 else None
    return out
