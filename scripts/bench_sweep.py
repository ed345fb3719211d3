"""Sweep throughput: runs/s and servo iterations/s per backend and executor, and their scaling
with the number of jobs.

Usage: python scripts/bench_sweep.py [--runs 96] [--repeats 3] [--jobs 1 2]
       [--backends ideal mujoco] [--executors local ray] [--batch-size 16]

Each measurement runs a fresh suite of ``--runs`` random tasks (paper task 2's desired pose,
rotations up to 45 deg, translations up to 0.15 m) split over the two laws ``jpc`` and ``ibvs``,
from an empty output directory, and times the whole ``run_suite`` call (planning excluded,
executor start-up - process pool or Ray - included). MuJoCo runs are never batched; skipped
with the reason when the backend cannot be built. Prints the median over ``--repeats``.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from hybridvs.bench.engine import run_suite
from hybridvs.bench.plan import plan_suite
from hybridvs.bench.suite import load_suite_dict
from hybridvs.errors import HybridVSError

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def suite_for(runs: int, batch_size: int, backend: str):
    """A two-law random suite with ``runs`` runs in total."""
    per_law = max(1, runs // 2)
    return load_suite_dict(
        {
            "name": "throughput",
            "scenario": "../paper_general.toml",
            "laws": ["jpc", "ibvs"],
            "backends": [backend],
            "batch_size": batch_size,
            "set": ["max_iterations=1500"],
            "cases": [
                {
                    "name": "random",
                    "random": {
                        "n": per_law,
                        "seed": 123,
                        "max_rotation_deg": 45.0,
                        "max_translation_m": 0.15,
                    },
                }
            ],
        },
        source=str(SCENARIOS / "suites" / "throughput.toml"),
    )


def measure(suite, executor: str, jobs: int) -> tuple[float, int, int]:
    """``(wall s, runs, iterations)`` of one fresh run of ``suite``."""
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        out = run_suite(suite, Path(tmp), executor=executor, jobs=jobs, report=False, log=None)
        wall = time.perf_counter() - t0
    return wall, len(out.records), sum(int(r["iterations"]) for r in out.records)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=96)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--jobs", type=int, nargs="+", default=[1, 2])
    p.add_argument("--backends", nargs="+", default=["ideal", "mujoco"])
    p.add_argument("--executors", nargs="+", default=["local", "ray"])
    p.add_argument("--batch-size", type=int, default=16, help="ideal-backend batch size")
    args = p.parse_args()
    print(
        f"{'backend':8s} {'executor':8s} {'batch':>5s} {'jobs':>4s} {'runs/s':>9s} "
        f"{'iter/s':>10s} {'speed-up':>8s}"
    )
    for backend in args.backends:
        batches = [1, args.batch_size] if backend == "ideal" else [1]
        for executor in args.executors:
            if executor == "ray":
                try:
                    import ray  # noqa: F401
                except ImportError:
                    print(f"{backend:8s} ray      skipped: ray is not installed")
                    continue
            for batch in batches:
                suite = suite_for(
                    args.runs if backend == "ideal" else min(args.runs, 8), batch, backend
                )
                plan_suite(suite)  # validation and pose draws outside the timing
                base_rate = None
                for jobs in args.jobs:
                    samples = []
                    try:
                        for _ in range(args.repeats):
                            samples.append(measure(suite, executor, jobs))
                    except HybridVSError as err:
                        print(f"{backend:8s} {executor:8s} skipped: {err}")
                        break
                    wall = statistics.median(s[0] for s in samples)
                    runs, iters = samples[0][1], samples[0][2]
                    rate = runs / wall
                    base_rate = base_rate or rate
                    print(
                        f"{backend:8s} {executor:8s} {batch:5d} {jobs:4d} {rate:9.1f} "
                        f"{iters / wall:10.0f} {rate / base_rate:7.2f}x",
                        flush=True,
                    )


if __name__ == "__main__":
    main()
