"""Run a suite: plan, skip what is done, execute the rest, store as it finishes, report."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from hybridvs.bench.executors import make_executor
from hybridvs.bench.plan import Chunk, plan_suite
from hybridvs.bench.store import ResultStore
from hybridvs.bench.suite import Suite


@dataclass
class BenchOutcome:
    """What :func:`run_suite` did.

    Attributes:
        records: The records of every planned run, in plan order.
        ran: Run ids executed now.
        reused: Run ids whose stored result was reused.
        chunks_run: Number of chunks executed.
        wall_time_s: Wall time of the execution phase.
        out_dir: The output directory.
    """

    records: list[dict[str, Any]]
    ran: list[str] = field(default_factory=list)
    reused: list[str] = field(default_factory=list)
    chunks_run: int = 0
    wall_time_s: float = 0.0
    out_dir: Path = Path()


def pending_chunks(chunks: list[Chunk], done: dict[str, dict[str, Any]]) -> list[Chunk]:
    """Chunks with at least one run not in ``done`` (matching run id and config hash)."""

    def is_done(r) -> bool:
        rec = done.get(r.run_id)
        return rec is not None and rec.get("config_hash") == r.config_hash

    return [c for c in chunks if not all(is_done(r) for r in c.runs)]


def run_suite(
    suite: Suite,
    out_dir: str | Path,
    backends: tuple[str, ...] | None = None,
    executor: str = "local",
    jobs: int = 1,
    address: str | None = None,
    command: str | None = None,
    report: bool = True,
    log: TextIO | None = sys.stderr,
) -> BenchOutcome:
    """Run every run of ``suite`` not already stored in ``out_dir``.

    Planning (and so every validation) happens before anything runs. Each finished chunk's
    records are appended to ``results.jsonl`` at once; ``results.csv`` is rewritten at the end,
    also after an interrupt, and ``report.md`` when the suite completed.

    Args:
        suite: The loaded suite.
        out_dir: Output directory (created; an existing one is resumed).
        backends: Backends to run (default: the suite's).
        executor: ``"local"`` or ``"ray"``.
        jobs: Worker processes (local) or CPUs of a new local Ray instance.
        address: Ray cluster address to join.
        command: The command line, recorded in the report.
        report: Write ``report.md`` (and figures) when done.
        log: Progress lines (``None``: silent).
    """
    chunks = plan_suite(suite, backends)
    store = ResultStore(out_dir)
    done = store.load()
    todo = pending_chunks(chunks, done)
    planned = {r.run_id: r for c in chunks for r in c.runs}
    outcome = BenchOutcome(records=[], out_dir=Path(out_dir))
    outcome.reused = [
        rid
        for rid, r in planned.items()
        if rid in done and done[rid].get("config_hash") == r.config_hash
    ]
    n_todo = sum(len(c.runs) for c in todo)
    if log is not None:
        print(
            f"{suite.name}: {len(planned)} runs, {len(outcome.reused)} done, "
            f"{n_todo} to run in {len(todo)} chunks ({executor}, jobs={jobs})",
            file=log,
        )
    start = time.perf_counter()
    try:
        if todo:
            ex = make_executor(executor, jobs, address)
            for k, (chunk, records) in enumerate(ex.run(todo), start=1):
                new = [
                    rec
                    for rec in records
                    if done.get(rec["run_id"], {}).get("config_hash") != rec["config_hash"]
                ]
                store.append(new)
                for rec in new:
                    done[rec["run_id"]] = rec
                    outcome.ran.append(rec["run_id"])
                outcome.chunks_run += 1
                if log is not None:
                    ok = sum(r["success"] for r in records)
                    print(
                        f"  [{k}/{len(todo)}] {chunk.runs[0].case} {chunk.runs[0].law} "
                        f"{chunk.runs[0].backend}: {ok}/{len(records)} succeeded",
                        file=log,
                    )
    finally:
        outcome.wall_time_s = time.perf_counter() - start
        outcome.records = [done[rid] for rid in planned if rid in done]
        store.write_csv(outcome.records)
    if report and len(outcome.records) == len(planned):
        from hybridvs.bench.report import write_report

        write_report(suite, outcome.records, Path(out_dir), command=command)
    return outcome
