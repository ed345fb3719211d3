"""Execution of one chunk in the current process: build its backend, run, compute metrics.

This is the function the executors ship to worker processes (local pool or Ray): it builds
every backend itself (:func:`hybridvs.runner.make_backend`), so a MuJoCo worker owns its model
and renderer, and it returns plain JSON-ready records.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from hybridvs.bench.perception import PerceivedLaw
from hybridvs.bench.plan import Chunk, RunSpec
from hybridvs.config import Scenario
from hybridvs.errors import BackendError
from hybridvs.geometry import inv_pose, rotation_angle
from hybridvs.laws.base import ServoLaw
from hybridvs.metrics import task_metrics
from hybridvs.runner import RunResult, run_scenarios

#: Bumped when a record's fields change meaning.
RECORD_VERSION = 1


def _law_wrapper(runs: list[RunSpec]):
    base = runs[0].scenario
    seeds = np.array([r.scenario.seed for r in runs], dtype=np.int64)

    def wrap(law: ServoLaw) -> PerceivedLaw:
        return PerceivedLaw(
            law, runs[0].perception, base.camera.intrinsics(), base.target.array(), seeds
        )

    return wrap


def run_perceived(runs: list[RunSpec]) -> RunResult:
    """Like :func:`hybridvs.runner.run_scenarios`, with the law behind a
    :class:`~hybridvs.bench.perception.PerceivedLaw` (all runs share one perception model).

    Uses the runner's ``wrap_law`` hook, so the runner's own goal and model-free handling
    apply.
    """
    return run_scenarios([r.scenario for r in runs], wrap_law=_law_wrapper(runs))


def run_parameters(run: RunSpec) -> dict[str, Any]:
    """The swept / descriptive parameters of a run, for the results table."""
    sc: Scenario = run.scenario
    cd_T_c0 = sc.task.desired.matrix() @ inv_pose(sc.task.initial.matrix())
    law = sc.law
    depth_prior = law.ibvs.constant_depth_m if law.ibvs.depth == "constant" else None
    p = run.perception
    return {
        "initial_translation_m": float(np.linalg.norm(cd_T_c0[:3, 3])),
        "initial_rotation_deg": float(np.rad2deg(rotation_angle(cd_T_c0[:3, :3]))),
        "pixel_noise_px": sc.noise.pixel_std_px,
        "focal_error_rel": p.focal_error_rel,
        "principal_point_error_px": float(np.hypot(*p.principal_point_error_px)),
        "dropout_prob": p.dropout_prob,
        "latency_frames": p.latency_frames,
        "ibvs_depth": law.ibvs.depth if law.name == "ibvs" else None,
        "depth_prior_m": depth_prior if law.name == "ibvs" else None,
        "max_iterations": sc.max_iterations,
    }


def not_run_metrics(reason: str) -> dict[str, Any]:
    """Metrics of a run the backend could not start (e.g. a camera pose the arm cannot reach):
    a failure with its reason, every measured value NaN."""
    return {
        "converged": False,
        "stop_reason": reason,
        "iterations": 0,
        **{
            k: math.nan
            for k in (
                "final_pixel_rms",
                "final_translation_error_m",
                "final_rotation_error_deg",
                "camera_retreat_m",
                "path_length_m",
                "path_length_ratio",
                "max_path_deviation_m",
                "min_border_margin_px",
                "max_feature_excursion_px",
                "max_abs_vz_m_s",
                "duration_s",
            )
        },
        "features_lost": 0,
    }


def run_chunk(chunk: Chunk) -> list[dict[str, Any]]:
    """Run the chunk's tasks as one batch; one record per run, in chunk order.

    A single-run chunk whose backend cannot be built (``BackendError``: an unreachable pose on
    the arm) gives a failed record with the reason instead of stopping the suite.
    """
    runs = list(chunk.runs)
    start = time.perf_counter()
    result = None
    try:
        if runs[0].perception.identity:
            result = run_scenarios([r.scenario for r in runs])
        else:
            result = run_perceived(runs)
    except BackendError as err:
        if len(runs) > 1:
            raise
        failure = not_run_metrics(f"not run: {err}")
    wall = time.perf_counter() - start
    records = []
    for b, run in enumerate(runs):
        m = failure if result is None else task_metrics(result, b)
        rec: dict[str, Any] = {
            "run_id": run.run_id,
            "config_hash": run.config_hash,
            "record_version": RECORD_VERSION,
            "suite": run.suite,
            "case": run.case,
            "group": run.group,
            "level": run.level,
            "law": run.law,
            "backend": run.backend,
            "seed": run.seed,
            "success": run.success.is_success(m),
        }
        rec.update(run_parameters(run))
        rec.update(m)
        rec["chunk_id"] = chunk.chunk_id
        rec["chunk_runs"] = len(runs)
        rec["chunk_iterations"] = 0 if result is None else int(result.iterations.sum())
        rec["chunk_wall_time_s"] = wall
        records.append(rec)
    return records
