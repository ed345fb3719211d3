"""Search for an IBVS local minimum with four coplanar points (Chaumette 1998).

Usage: python scripts/search_ibvs_local_minimum.py [--trials 20] [--seed 0]

IBVS ``v = -lambda L^+ e`` stops where ``e != 0`` lies in ``ker(L^T)``, i.e. where the share of the
error that the camera can move,

    h(pose) = |L L^+ e| / |e|,

vanishes. This script minimises ``h`` over camera poses orbiting the target (Nelder-Mead from
random starts; every point in front at 0.2-2 m depth and inside the image, pixel RMS error at
least 30 px) and prints the smallest ``h`` of each trial. A value near 0 is a candidate
minimum; the run from it would show whether IBVS stays there. Without any, the canonical suite's
IBVS case is Chaumette's pi rotation (a singular retreat), not a local minimum.
"""

from __future__ import annotations

import argparse

import numpy as np

from hybridvs.camera import project
from hybridvs.config import load_scenario
from hybridvs.features.points import point_interaction
from hybridvs.geometry import exp3, inv_pose, log3, make_pose, transform_points

SQUARE = np.array([[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]])
INFEASIBLE = 10.0


def nelder_mead(f, x0: np.ndarray, step: float, iterations: int = 3000):
    """Minimise ``f`` from ``x0`` (standard reflection / expansion / contraction / shrink)."""
    n = len(x0)
    xs = [x0] + [x0 + step * np.eye(n)[i] for i in range(n)]
    fs = [f(x) for x in xs]
    for _ in range(iterations):
        order = np.argsort(fs)
        xs, fs = [xs[i] for i in order], [fs[i] for i in order]
        c = np.mean(xs[:-1], axis=0)
        xr = 2 * c - xs[-1]
        fr = f(xr)
        if fr < fs[0]:
            xe = 3 * c - 2 * xs[-1]
            fe = f(xe)
            xs[-1], fs[-1] = (xe, fe) if fe < fr else (xr, fr)
        elif fr < fs[-2]:
            xs[-1], fs[-1] = xr, fr
        else:
            xc = 0.5 * (c + xs[-1])
            fc = f(xc)
            if fc < fs[-1]:
                xs[-1], fs[-1] = xc, fc
            else:
                xs = [xs[0]] + [0.5 * (x + xs[0]) for x in xs[1:]]
                fs = [fs[0]] + [f(x) for x in xs[1:]]
    i = int(np.argmin(fs))
    return xs[i], fs[i]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=20)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    base = load_scenario("scenarios/paper_rotation.toml", ('backend="ideal"',))
    intr = base.camera.intrinsics()
    cd_T_o = base.task.desired.matrix()
    xy_d, _ = project(transform_points(cd_T_o, SQUARE))
    uv_d = intr.to_pixels(xy_d)
    centre = transform_points(cd_T_o, SQUARE.mean(axis=0, keepdims=True))[0]

    def pose(x: np.ndarray) -> np.ndarray:
        """``c_T_o`` of the camera moved by ``x = [dt, theta_u]`` about the target centre."""
        R = exp3(x[3:])
        return inv_pose(make_pose(R, centre - R @ centre + x[:3])) @ cd_T_o

    def h(x: np.ndarray) -> float:
        xy, Z = project(transform_points(pose(x), SQUARE))
        if np.any(Z < 0.2) or np.any(Z > 2.0):
            return INFEASIBLE
        uv = intr.to_pixels(xy)
        if np.any(intr.border_margin(uv) < 0) or np.sqrt(((uv - uv_d) ** 2).sum(-1).mean()) < 30:
            return INFEASIBLE
        e = (xy - xy_d).ravel()
        L = point_interaction(xy, Z)
        return float(np.linalg.norm(L @ np.linalg.pinv(L) @ e) / np.linalg.norm(e))

    rng = np.random.default_rng(args.seed)
    best = []
    for trial in range(args.trials):
        x0 = np.concatenate([rng.uniform(-0.3, 0.3, 3), rng.normal(size=3) * 1.2])
        while h(x0) >= INFEASIBLE:
            x0 = np.concatenate([rng.uniform(-0.3, 0.3, 3), rng.normal(size=3) * 1.2])
        x, fx = nelder_mead(h, x0, 0.1)
        for step in (0.03, 0.01, 0.003, 0.001):  # refine promising minima
            if fx > 0.1:
                break
            x, fx = nelder_mead(h, x, step)
        T = pose(x)
        best.append(fx)
        print(
            f"trial {trial:3d}: min h = {fx:.2e} at c_T_o t = {np.round(T[:3, 3], 3).tolist()} m, "
            f"theta-u = {np.round(log3(T[:3, :3]), 3).tolist()} rad",
            flush=True,
        )
    print(f"smallest h over {args.trials} trials: {min(best):.2e} (0 would be a local minimum)")


if __name__ == "__main__":
    main()
