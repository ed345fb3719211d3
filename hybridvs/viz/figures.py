"""The paper's panels of a run as PNG files (matplotlib, Agg, no pyplot state).

For task ``b`` of a :class:`~hybridvs.runner.RunResult`:

* image-plane trajectories of the true projections, the desired positions marked "+", the
  initial ones "o", and the image border (pixels, ``v`` pointing down as in the image);
* the screw velocity: the six twist components (camera frame) against time;
* the 3-D camera path (world frame) with its start, goal and the straight line between them.

:func:`comparison_figure` puts one row per law side by side, as the paper's Figs. 2-5.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from hybridvs.config import Scenario
from hybridvs.runner import RunResult

#: Default resolution of the written PNGs (dots per inch).
DPI = 90
#: Smallest half-width of the camera-path axes (m).
MIN_HALF_M = 0.01
TWIST_LABELS = ("$v_x$", "$v_y$", "$v_z$", r"$\omega_x$", r"$\omega_y$", r"$\omega_z$")
TWIST_STYLES = ("-", "-", "-", "--", "--", "--")


def _rows(result: RunResult, b: int) -> int:
    return int(result.iterations[b])


def plot_image_trajectories(ax: Axes, result: RunResult, b: int = 0) -> None:
    """Draw the image-plane trajectories of task ``b`` on ``ax``.

    Args:
        ax: A 2-D axes.
        result: The recorded run.
        b: Task index.
    """
    n = _rows(result, b)
    intr = result.intrinsics
    uv = result.uv_px[:n, b]
    colors = [f"C{j % 10}" for j in range(uv.shape[1])]
    ax.add_patch(
        Rectangle(
            (-0.5, -0.5), intr.width, intr.height, fill=False, edgecolor="black", linewidth=1.0
        )
    )
    for j, c in enumerate(colors):
        ax.plot(uv[:, j, 0], uv[:, j, 1], color=c, linewidth=1.2)
        ax.plot(uv[0, j, 0], uv[0, j, 1], "o", color=c, markersize=4, fillstyle="none")
        ax.plot(*result.goal_uv_px[b, j], "+", color=c, markersize=10, markeredgewidth=1.5)
    lo = np.minimum(np.nanmin(uv, axis=(0, 1)), [-0.5, -0.5])
    hi = np.maximum(np.nanmax(uv, axis=(0, 1)), [intr.width - 0.5, intr.height - 0.5])
    pad = 0.04 * (hi - lo)
    ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    ax.set_ylim(hi[1] + pad[1], lo[1] - pad[1])  # v down, as in the image
    ax.set_aspect("equal")
    ax.set_xlabel("u (px)")
    ax.set_ylabel("v (px)")


def plot_velocity(ax: Axes, result: RunResult, b: int = 0, *, legend: bool = True) -> None:
    """Draw the six twist components of task ``b`` against time on ``ax``.

    Args:
        ax: A 2-D axes.
        result: The recorded run.
        b: Task index.
        legend: Draw the legend.
    """
    n = _rows(result, b)
    t = result.time_s[:n]
    for i in range(6):
        ax.plot(
            t,
            result.twist[:n, b, i],
            TWIST_STYLES[i],
            color=f"C{i}",
            label=TWIST_LABELS[i],
            linewidth=1.2,
        )
    ax.axhline(0.0, color="gray", linewidth=0.6)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("m/s, rad/s")
    if legend:
        ax.legend(loc="upper right", fontsize=7, ncol=2)
    ax.grid(True, linewidth=0.3)


def plot_camera_path(ax: Any, result: RunResult, b: int = 0, *, legend: bool = True) -> None:
    """Draw the 3-D camera path of task ``b`` (world frame) on a 3-D axes ``ax``.

    The axes are cubic and fit the path and the goal (at least :data:`MIN_HALF_M` each side).

    Args:
        ax: An axes made with ``projection="3d"``.
        result: The recorded run.
        b: Task index.
        legend: Draw the legend.
    """
    n = _rows(result, b)
    p = result.w_T_c[:n, b, :3, 3]
    goal = result.w_T_cd[b, :3, 3]
    ax.plot(p[:, 0], p[:, 1], p[:, 2], color="C0", linewidth=1.5, label="camera")
    ax.plot(*np.stack([p[0], goal]).T, "--", color="C2", linewidth=1.0, label="straight line")
    ax.scatter(*p[0], color="C0", marker="o", s=40, facecolors="none", label="start")
    ax.scatter(*goal, color="C2", marker="+", s=60, label="goal")
    # Scaled to the camera's motion (not to the target, which would hide a small retreat).
    pts = np.concatenate([p, goal[None]])
    centre = (pts.max(axis=0) + pts.min(axis=0)) / 2
    half = max(float(np.max(pts.max(axis=0) - pts.min(axis=0))) / 2 * 1.1, MIN_HALF_M)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_xlabel("x (m)", fontsize=7)
    ax.set_ylabel("y (m)", fontsize=7)
    ax.set_zlabel("z (m)", fontsize=7)
    ax.tick_params(labelsize=6)
    ax.locator_params(nbins=4)
    if legend:
        ax.legend(loc="upper left", fontsize=6)


def _save(fig: Figure, path: Path, dpi: int) -> Path:
    """Render ``fig`` and write it as a 256-colour PNG (about 3x smaller than RGBA)."""
    from PIL import Image  # matplotlib's own dependency

    path.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    fig.savefig(buf, dpi=dpi, format="png")
    buf.seek(0)
    with Image.open(buf) as im:
        im.convert("RGB").quantize(colors=256, dither=Image.Dither.NONE).save(path, optimize=True)
    return path


def write_figures(
    result: RunResult, scenario: Scenario, out_dir: Path | str, *, b: int = 0, dpi: int = DPI
) -> list[Path]:
    """Write ``image_trajectories.png``, ``velocity.png`` and ``camera_path.png`` of task ``b``.

    Args:
        result: The recorded run.
        scenario: Its scenario (for the titles).
        out_dir: Directory to write into (created if needed).
        b: Task index.
        dpi: Resolution.

    Returns:
        The written paths.
    """
    out = Path(out_dir)
    title = f"{scenario.name} - {scenario.law.name} ({scenario.backend})"
    paths = []
    fig = Figure(figsize=(5.5, 4.4), layout="constrained")
    plot_image_trajectories(fig.add_subplot(), result, b)
    fig.suptitle(f"{title}: image trajectories", fontsize=9)
    paths.append(_save(fig, out / "image_trajectories.png", dpi))
    fig = Figure(figsize=(5.5, 3.6), layout="constrained")
    plot_velocity(fig.add_subplot(), result, b)
    fig.suptitle(f"{title}: camera velocity", fontsize=9)
    paths.append(_save(fig, out / "velocity.png", dpi))
    fig = Figure(figsize=(5.0, 4.6), layout="constrained")
    plot_camera_path(fig.add_subplot(projection="3d"), result, b)
    fig.suptitle(f"{title}: camera path", fontsize=9)
    paths.append(_save(fig, out / "camera_path.png", dpi))
    return paths


def comparison_figure(
    results: dict[str, RunResult], title: str, path: Path | str, *, b: int = 0, dpi: int = DPI
) -> Path:
    """One row per law: image trajectories, velocity and 3-D camera path (paper Figs. 2-5).

    Args:
        results: Runs of the same task, keyed by the law's name (row label).
        title: Figure title.
        path: PNG file to write.
        b: Task index in each result.
        dpi: Resolution.

    Returns:
        ``path``.
    """
    rows = len(results)
    fig = Figure(figsize=(12.0, 3.3 * rows), layout="constrained")
    grid = fig.add_gridspec(rows, 3, width_ratios=[1.0, 1.1, 1.2])
    for r, (name, result) in enumerate(results.items()):
        ax = fig.add_subplot(grid[r, 0])
        plot_image_trajectories(ax, result, b)
        reason = str(result.stop_reason[b])
        ax.set_title(f"{name}: image ({reason}, {int(result.iterations[b])} it.)", fontsize=9)
        ax = fig.add_subplot(grid[r, 1])
        plot_velocity(ax, result, b, legend=r == 0)
        ax.set_title(f"{name}: camera velocity", fontsize=9)
        ax = fig.add_subplot(grid[r, 2], projection="3d")
        plot_camera_path(ax, result, b, legend=r == 0)
        ax.set_title(f"{name}: camera path", fontsize=9)
    fig.suptitle(title, fontsize=11)
    return _save(fig, Path(path), dpi)
