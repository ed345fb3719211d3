"""Show that logging turned off costs nothing measurable.

Times the ideal-camera loop of a paper scenario (``run_scenario``, batch of one) with

* no callback at all (the baseline),
* ``--viewer none`` as the CLI wires it (``chain_callbacks(make_logger(..., "none", ...))``,
  which is ``None``),
* a disabled progress bar as the callback (the cost of a Python call per iteration),
* ``--viewer save`` (the full rerun recording written to a temporary directory),

and prints the median wall time of each over the repeats and its ratio to the baseline::

    python scripts/bench_logging.py [--scenario scenarios/paper_general.toml] [--repeats 15]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

os.environ.setdefault("CI", "1")  # rerun analytics off (see hybridvs.viz.rerun_log)

from hybridvs.config import Scenario, load_scenario
from hybridvs.runner import run_scenario
from hybridvs.viz.callbacks import chain_callbacks
from hybridvs.viz.progress import Progress
from hybridvs.viz.rerun_log import make_logger

ROOT = Path(__file__).resolve().parent.parent


def time_once(scenario: Scenario, mode: str, tmp: Path, i: int) -> float:
    """Wall time (s) of one run, including building and closing the logger.

    Args:
        scenario: The scenario to run.
        mode: ``"baseline"``, ``"none"``, ``"progress"`` or ``"save"``.
        tmp: Scratch directory for the recordings.
        i: Repeat index (names the run directory).

    Returns:
        Elapsed seconds.
    """
    start = time.perf_counter()
    close: Callable[[], None] = lambda: None  # noqa: E731
    if mode == "baseline":
        callback = None
    elif mode == "progress":
        bar = Progress(scenario.max_iterations, enabled=False)
        callback, close = bar.on_iteration, bar.close
    else:
        logger = make_logger(scenario, mode, tmp / f"{mode}-{i}")
        callback = chain_callbacks(logger.on_iteration if logger is not None else None)
        if logger is not None:
            close = logger.close
    run_scenario(scenario, on_iteration=callback)
    close()
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    """Print the medians and ratios."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "paper_general.toml")
    p.add_argument("--repeats", type=int, default=15)
    args = p.parse_args(argv)
    scenario = load_scenario(args.scenario, ('backend="ideal"',))
    modes = ("baseline", "none", "progress", "save")
    times: dict[str, list[float]] = {m: [] for m in modes}
    with tempfile.TemporaryDirectory() as tmp:
        run_scenario(scenario)  # warm-up (imports, caches)
        time_once(scenario, "save", Path(tmp), -1)
        for i in range(args.repeats):
            for mode in modes:  # interleaved, so drifts hit every mode alike
                times[mode].append(time_once(scenario, mode, Path(tmp), i))
    iterations = int(run_scenario(scenario).iterations[0])
    base = statistics.median(times["baseline"])
    base_min = min(times["baseline"])
    print(f"{scenario.name} [{scenario.law.name}], {iterations} iterations, {args.repeats} repeats")
    for mode in modes:
        med = statistics.median(times[mode])
        best = min(times[mode])
        print(
            f"  {mode:9s} median {1000 * med:8.2f} ms  ratio {med / base:5.3f}  "
            f"min {1000 * best:8.2f} ms  ratio {best / base_min:5.3f}  "
            f"per iteration {1e6 * med / iterations:7.1f} us"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
