"""Random positioning tasks around a scenario's desired pose (for sweeps and Monte Carlo).

The initial camera is the desired one moved by a rigid motion ``cd_T_c0``: a rotation ``R`` of
angle uniform in ``[0, max_rotation_deg]`` about an axis uniform on the sphere, *through the
target centre* ``p`` (the centroid of the target points in the desired camera frame), followed by
a translation ``dt`` uniform in a ball of radius ``max_translation_m``::

    cd_T_c0 = [[R, p - R p + dt], [0, 1]],      c0_T_o = cd_T_c0^-1 cd_T_o.

Orbiting the target (rather than turning the camera about its own centre) keeps the target in
view for large rotations, so the drawn angles follow the requested range. Draws whose initial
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
    centre = transform_points(cd_T_o, P.mean(axis=0, keepdims=True))[0]
    out = []
    for _ in range(max_tries * n):
        dt = _unit(rng) * max_translation_m * rng.uniform() ** (1 / 3)
        R = exp3(_unit(rng) * np.deg2rad(max_rotation_deg) * rng.uniform())
        cd_T_c0 = make_pose(R, centre - R @ centre + dt)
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
