"""Benchmark suites: many servo runs (laws x cases x backends x seeds), executed in parallel,
resumable, summarised as ``results.csv`` and ``report.md``.

A *suite* (``scenarios/suites/*.toml``, :mod:`hybridvs.bench.suite`) names a base scenario, the
laws, the backends, the success thresholds and a list of cases (fixed poses, random poses, sweeps
over a parameter). :func:`~hybridvs.bench.plan.plan_suite` expands it into validated
:class:`~hybridvs.bench.plan.RunSpec` s grouped into deterministic chunks;
:func:`~hybridvs.bench.engine.run_suite` executes the chunks that are not done yet on a local
process pool or Ray and appends each finished record to ``results.jsonl``.
"""

from hybridvs.bench.engine import BenchOutcome, run_suite
from hybridvs.bench.plan import Chunk, RunSpec, plan_suite
from hybridvs.bench.stats import wilson_interval
from hybridvs.bench.suite import Suite, load_suite, resolve_suite_path

__all__ = [
    "BenchOutcome",
    "Chunk",
    "RunSpec",
    "Suite",
    "load_suite",
    "plan_suite",
    "resolve_suite_path",
    "run_suite",
    "wilson_interval",
]
