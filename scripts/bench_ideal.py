"""Ideal-camera throughput: one task's loop, and a batched sweep of many random tasks per law.

Usage: python scripts/bench_ideal.py [--tasks 1000] [--repeats 5] [--jobs 2]

Prints per-iteration cost of the single-task loop (median over repeats) for every law, and the
wall time of a sweep of N random tasks x every law (each law's tasks run as one batch; the laws
are spread over ``--jobs`` processes, the sweep's wall time includes their start-up).
"""

from __future__ import annotations

import argparse
import statistics
import time
from concurrent.futures import ProcessPoolExecutor

from hybridvs.config import load_scenario
from hybridvs.laws import registry
from hybridvs.runner import run_scenario, run_scenarios
from hybridvs.tasks import random_scenarios

SCENARIO = "scenarios/paper_general.toml"


def sweep_law(law: str, tasks: list) -> tuple[str, float, float, int]:
    """All tasks under ``law`` as one batch: ``(law, seconds, converged share, iterations)``."""
    t0 = time.perf_counter()
    res = run_scenarios([s.with_law(law) for s in tasks])
    return law, time.perf_counter() - t0, float(res.converged.mean()), int(res.iterations.sum())


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--tasks", type=int, default=1000)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--jobs", type=int, default=2, help="processes for the sweep (default 2)")
    p.add_argument(
        "--laws",
        default=",".join(n for n in registry.names() if not registry.get(n).model_free),
        help="comma-separated laws (default: the model-based ones; the model-free laws run "
        "their estimator task by task, ~1.6 ms per iteration)",
    )
    args = p.parse_args()
    laws = args.laws.split(",")
    print("single task, paper_general.toml, fixed 200 iterations (no early stop):")
    for law in laws:
        sc = load_scenario(
            SCENARIO,
            (f'law.name="{law}"', 'backend="ideal"', "max_iterations=200", "stop.threshold=1e-12"),
        )
        run_scenario(sc)  # warm-up (imports, caches), not timed
        times = []
        for _ in range(args.repeats):
            res = run_scenario(sc)
            times.append(res.wall_time_s / int(res.iterations[0]))
        print(
            f"  {law:5s} median {1e6 * statistics.median(times):7.1f} us/iteration "
            f"({1 / statistics.median(times):8.0f} it/s)"
        )
    base = load_scenario(SCENARIO, ('backend="ideal"',))
    tasks = random_scenarios(base, args.tasks, seed=1)
    total_iters = 0
    converged = 0
    start = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for law, sec, conv, iters in pool.map(sweep_law, laws, [tasks] * len(laws)):
            total_iters += iters
            converged += round(conv * args.tasks)
            print(
                f"  sweep {law:5s}: {args.tasks} tasks in {sec:6.2f} s, "
                f"{conv:.1%} converged, {iters} iterations"
            )
    wall = time.perf_counter() - start
    n_runs = args.tasks * len(laws)
    print(
        f"sweep: {n_runs} runs ({args.tasks} tasks x {len(laws)} laws, {args.jobs} processes) in "
        f"{wall:.1f} s = {n_runs / wall:.0f} runs/s, {total_iters / wall:.0f} task-iterations/s; "
        f"{converged}/{n_runs} converged"
    )


if __name__ == "__main__":
    main()
