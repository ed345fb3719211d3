"""Writing a run's outputs: resolved scenario, trajectory CSV and summary JSON.

All files are written into a staging directory next to the destination and moved into place in
one rename, so an interrupted or failed run leaves no partial output, and an existing directory
is never overwritten.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from hybridvs.config import Scenario, dump_scenario
from hybridvs.errors import HybridVSError
from hybridvs.geometry import pose_to_vector
from hybridvs.runner import RunResult

TWIST_NAMES = ("vx", "vy", "vz", "wx", "wy", "wz")
POSE_NAMES = ("tx", "ty", "tz", "tux", "tuy", "tuz")


def trajectory_columns(result: RunResult, b: int = 0) -> dict[str, np.ndarray]:
    """Columns of ``trajectory.csv`` for task ``b`` (documented in the README)."""
    n = int(result.iterations[b])
    cols: dict[str, np.ndarray] = {
        "iteration": np.arange(n),
        "time_s": result.time_s[:n],
    }
    for prefix, poses in (("c_T_o", result.c_T_o), ("w_T_c", result.w_T_c)):
        vec = pose_to_vector(poses[:n, b])
        for i, name in enumerate(POSE_NAMES):
            cols[f"{prefix}_{name}"] = vec[:, i]
    for i, name in enumerate(TWIST_NAMES):
        cols[name] = result.twist[:n, b, i]
    for key in ("error_norm", "pixel_rms", "gain", "lambda1", "lambda2"):
        cols[key if key != "pixel_rms" else "pixel_rms_px"] = getattr(result, key)[:n, b]
    cols["law_ok"] = result.law_ok[:n, b].astype(int)
    for j in range(result.uv_px.shape[2]):
        cols[f"u{j}_px"] = result.uv_px[:n, b, j, 0]
        cols[f"v{j}_px"] = result.uv_px[:n, b, j, 1]
        cols[f"u{j}_meas_px"] = result.uv_meas_px[:n, b, j, 0]
        cols[f"v{j}_meas_px"] = result.uv_meas_px[:n, b, j, 1]
        cols[f"in_image{j}"] = result.in_image[:n, b, j].astype(int)
        cols[f"measured{j}"] = result.measured[:n, b, j].astype(int)
    for key, values in result.extras.items():
        v = values[:n, b].reshape(n, -1)
        if v.shape[1] == 1:
            cols[key] = v[:, 0]
        else:
            for i in range(v.shape[1]):
                cols[f"{key}{i}"] = v[:, i]
    return cols


def write_trajectory_csv(path: Path, result: RunResult, b: int = 0) -> None:
    """Write one row per iteration (``repr``-exact floats)."""
    cols = trajectory_columns(result, b)
    names = list(cols)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        for row in zip(*(cols[k] for k in names), strict=True):
            w.writerow([repr(float(v)) if isinstance(v, np.floating) else int(v) for v in row])


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


def available_dir(root: Path, stem: str) -> Path:
    """``root/stem``, or ``root/stem-2``, ``-3``... the first that does not exist."""
    candidate = root / stem
    i = 2
    while candidate.exists():
        candidate = root / f"{stem}-{i}"
        i += 1
    return candidate


def check_out_dir(out: Path) -> None:
    """Refuse an existing non-empty output directory (nothing already written is lost)."""
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise HybridVSError(
            f"--out {str(out)!r} already exists and is not empty; choose a new directory"
        )


def write_run(
    out: Path,
    scenario: Scenario,
    result: RunResult,
    summary: dict[str, Any],
    extra_writers: tuple[Callable[[Path], None], ...] = (),
) -> Path:
    """Write ``scenario.toml``, ``trajectory.csv``, ``summary.json`` (and extras) atomically.

    Args:
        out: Destination directory (must not exist, or be empty).
        scenario: The resolved scenario (after overrides).
        result: The recorded run.
        summary: Metrics for ``summary.json``.
        extra_writers: Callables writing more files into the staging directory.

    Returns:
        ``out``.
    """
    check_out_dir(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(stage, 0o777 & ~umask)  # mkdtemp makes it private; a run directory is not
    try:
        (stage / "scenario.toml").write_text(dump_scenario(scenario))
        write_trajectory_csv(stage / "trajectory.csv", result)
        (stage / "summary.json").write_text(json.dumps(_jsonable(summary), indent=2) + "\n")
        for writer in extra_writers:
            writer(stage)
        if out.exists():
            out.rmdir()  # empty, checked above
        os.replace(stage, out)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    return out
