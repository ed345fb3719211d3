"""``hybridvs bench SUITE``: the command-line entry of the benchmark.

Wire it into :mod:`hybridvs.cli` with ``add_bench_parser(sub)``; until then it runs as
``python -m hybridvs.bench SUITE ...`` (same options, same exit codes).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from hybridvs.errors import HybridVSError

EXIT_USAGE = 2


def add_bench_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the ``bench`` sub-command to ``hybridvs``'s sub-parsers."""
    p = subparsers.add_parser(
        "bench",
        help="run a benchmark suite (resumable) and write results.csv and report.md",
        description="Run a benchmark suite; re-running the same command resumes it.",
    )
    p.add_argument("suite", help="suite name in scenarios/suites/ (e.g. paper) or a TOML path")
    p.add_argument(
        "--backend",
        choices=["ideal", "mujoco"],
        action="append",
        help="run only this backend (repeatable; default: the suite's backends)",
    )
    p.add_argument(
        "--executor",
        choices=["local", "ray"],
        default="local",
        help="local process pool (default) or Ray",
    )
    p.add_argument("--address", help="Ray cluster address to join (default: start a local Ray)")
    p.add_argument(
        "--jobs",
        type=int,
        default=1,
        help="worker processes (local) or CPUs of the local Ray instance (default 1)",
    )
    p.add_argument(
        "--out", help="output directory (default runs/bench/<suite>); an existing one is resumed"
    )
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_bench)
    return p


def cmd_bench(args: argparse.Namespace) -> int:
    """Run the suite of ``args``; prints where the results are."""
    from hybridvs.bench.engine import run_suite
    from hybridvs.bench.suite import load_suite

    if args.jobs < 1:
        raise HybridVSError(f"--jobs must be >= 1, got {args.jobs}")
    if args.address and args.executor != "ray":
        raise HybridVSError("--address needs --executor ray")
    suite = load_suite(args.suite)
    out = Path(args.out) if args.out else Path("runs") / "bench" / suite.name
    command = "hybridvs bench " + shlex.join(
        [args.suite]
        + [f"--backend={b}" for b in args.backend or []]
        + ([f"--executor={args.executor}"] if args.executor != "local" else [])
        + [f"--jobs={args.jobs}", f"--out={out.as_posix()}"]
    )
    log = None if args.quiet else sys.stderr
    outcome = run_suite(
        suite,
        out,
        backends=tuple(args.backend) if args.backend else None,
        executor=args.executor,
        jobs=args.jobs,
        address=args.address,
        command=command,
        log=log,
    )
    if not args.quiet:
        ok = sum(bool(r["success"]) for r in outcome.records)
        print(
            f"{suite.name}: {len(outcome.ran)} runs now, {len(outcome.reused)} reused, "
            f"{ok}/{len(outcome.records)} succeeded in {outcome.wall_time_s:.1f} s"
        )
        print(f"results: {out / 'results.csv'}  report: {out / 'report.md'}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """``python -m hybridvs.bench ARGS``: the same as ``hybridvs bench ARGS``."""
    from hybridvs.cli import main as hybridvs_main

    return hybridvs_main(["bench", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    sys.exit(main())
