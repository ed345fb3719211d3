"""Random positioning tasks around a scenario's desired pose (for sweeps and Monte Carlo).

An initial pose is ``c0_T_o = exp6([dt, dw])^-1 cd_T_o``: the camera displaced from the desired
one by a translation ``dt`` uniform in a ball of radius ``max_translation_m`` and a rotation of
axis uniform on the sphere and angle uniform in ``[0, max_rotation_deg]``. Draws whose initial
view does not contain every target point (in front, inside the image) are rejected.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from hybridvs.camera import project
from hybridvs.config import PoseSpec, Scenario
from hybridvs.errors import HybridVSError
from hybridvs.geometry import exp3, inv_pose, log3, make_pose, transform_points


def _unit(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def random_initial_poses(
    base: Scenario,
    n: int,
    seed: int,
    max_rotation_deg: float = 45.0,
    max_translation_m: float = 0.15,
    max_tries: int = 1000,
) -> np.ndarray:
    """``n`` initial poses ``c0_T_o (n, 4, 4)`` around ``base``'s desired pose.

    Raises:
        HybridVSError: when fewer than ``n`` valid draws are found in ``max_tries * n`` tries.
    """
    rng = np.random.default_rng(seed)
    cd_T_o = base.task.desired.matrix()
    intr = base.camera.intrinsics()
    P = base.target.array()
    out = []
    for _ in range(max_tries * n):
        dt = _unit(rng) * max_translation_m * rng.uniform() ** (1 / 3)
        dw = _unit(rng) * np.deg2rad(max_rotation_deg) * rng.uniform()
        cd_T_c0 = make_pose(exp3(dw), dt)
        c0_T_o = inv_pose(cd_T_c0) @ cd_T_o
        xy, Z = project(transform_points(c0_T_o, P))
        if np.all(Z > 0.05) and np.all(intr.border_margin(intr.to_pixels(xy)) > 0):
            out.append(c0_T_o)
            if len(out) == n:
                return np.stack(out)
    raise HybridVSError(f"found only {len(out)} of {n} initial poses with every point in view")


def random_scenarios(base: Scenario, n: int, seed: int, **ranges: float) -> list[Scenario]:
    """``n`` copies of ``base`` with random initial poses and seeds ``seed + i``."""
    poses = random_initial_poses(base, n, seed, **ranges)
    out = []
    for i, T in enumerate(poses):
        spec = PoseSpec(translation_m=tuple(T[:3, 3]), theta_u_rad=tuple(log3(T[:3, :3])))
        out.append(replace(base, seed=seed + i, task=replace(base.task, initial=spec)))
    return out
