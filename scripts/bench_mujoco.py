"""Per-iteration cost of the MuJoCo backend's closed loop, and closed-loop iterations per second.

Runs a scenario's law on the MuJoCo UR5 and times each stage of every iteration: render,
detect, estimate+truth (PnP, depths, ground truth), control (the law), joint mapping (twist -> joint
velocities, all the updates within one period) and physics (``mj_step``). Prints the medians
in milliseconds and the closed-loop rate measured on the full ``observe`` / ``compute`` /
``apply`` cycle.

Usage::

    MUJOCO_GL=egl python scripts/bench_mujoco.py [scenario.toml] [--law NAME] [--iterations N]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import hybridvs.sim  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)

# isort: split
import mujoco

from hybridvs.backends.mujoco import MujocoArm
from hybridvs.config import load_scenario
from hybridvs.laws import registry
from hybridvs.laws.base import Goal

ROOT = Path(__file__).resolve().parents[1]


def time_stages(arm: MujocoArm, law, goal: Goal, dt: float, n: int) -> dict[str, list[float]]:
    """Run ``n`` iterations stage by stage (same work as observe/apply) and time each stage."""
    stages: dict[str, list[float]] = {
        k: [] for k in ("render", "detect", "estimate+truth", "control", "joint mapping", "physics")
    }
    for k in range(n):
        t0 = time.perf_counter()
        image = arm.renderer.render(arm.data)
        t1 = time.perf_counter()
        det = arm.detector.detect(image)
        t2 = time.perf_counter()
        obs = arm.observation(image, det)
        t3 = time.perf_counter()
        out = law.compute(obs.measurement, goal, k * dt)
        t4 = time.perf_counter()
        mapping = 0.0
        physics = 0.0
        done = 0
        while done < arm.n_steps:
            a = time.perf_counter()
            cmd = arm.kin.joint_velocities(arm.q, out.twist[0])
            arm.data.ctrl[arm.scene.actuator_ids] = cmd.dq
            b = time.perf_counter()
            step = min(arm.update_every, arm.n_steps - done)
            mujoco.mj_step(arm.model, arm.data, nstep=step)
            c = time.perf_counter()
            done += step
            mapping += b - a
            physics += c - b
        mujoco.mj_kinematics(arm.model, arm.data)
        mujoco.mj_camlight(arm.model, arm.data)
        for key, v in zip(
            stages, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, mapping, physics), strict=True
        ):
            stages[key].append(v)
    return stages


def closed_loop_rate(arm: MujocoArm, law, goal: Goal, dt: float, n: int) -> float:
    """Iterations per second of the real ``observe`` / ``compute`` / ``apply`` loop."""
    start = time.perf_counter()
    for k in range(n):
        obs = arm.observe()
        out = law.compute(obs.measurement, goal, k * dt)
        arm.apply(out.twist, dt)
    return n / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default=str(ROOT / "scenarios/paper_rotation.toml"))
    parser.add_argument("--law", default=None, help="override the scenario's law")
    parser.add_argument("--iterations", type=int, default=200)
    args = parser.parse_args()
    overrides = ('backend="mujoco"',) + ((f'law.name="{args.law}"',) if args.law else ())
    scenario = load_scenario(args.scenario, overrides)
    intr = scenario.camera.intrinsics()
    goal = Goal.from_pose(scenario.task.desired.matrix()[None], scenario.target.array())
    law = registry.make(scenario.law)
    arm = MujocoArm.from_scenario(scenario)
    try:
        dt = scenario.dt_s
        stages = time_stages(arm, law, goal, dt, args.iterations)
        arm.reset(arm.q_initial)
        rate = closed_loop_rate(arm, law, goal, dt, args.iterations)
    finally:
        arm.close()
    print(
        f"{scenario.name} [{scenario.law.name}] {intr.width}x{intr.height}, dt = {dt} s, "
        f"{arm.n_steps} physics steps of {scenario.mujoco.timestep_s * 1e3:g} ms, joint mapping "
        f"every {arm.update_every} steps; medians over {args.iterations} iterations:"
    )
    total = 0.0
    for key, values in stages.items():
        med = 1e3 * float(np.median(values))
        total += med
        print(f"  {key:<14s} {med:7.3f} ms")
    print(f"  {'sum':<14s} {total:7.3f} ms  (-> {1e3 / total:.0f} it/s)")
    print(f"closed loop (observe + law + apply): {rate:.1f} it/s")


if __name__ == "__main__":
    main()
