"""Durable results: an append-only JSON-lines log, one record per finished run.

Each record is written as one ``write`` of one line followed by ``flush`` and ``fsync``, so a
crash or Ctrl-C loses at most the line being written; a torn last line (no trailing newline or
invalid JSON) is ignored when reading. When a run id appears more than once (a run re-done after
its configuration changed), the last record wins. ``results.csv`` is derived from the log and
replaced atomically (write to a temporary file, then ``os.replace``).
"""

from __future__ import annotations

import csv
import json
import math
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from hybridvs.errors import HybridVSError

#: Fields that measure the machine, not the servo run (excluded from result comparisons).
TIMING_FIELDS = frozenset({"chunk_wall_time_s"})


def _clean(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


class ResultStore:
    """The results of one output directory (``results.jsonl``, ``results.csv``)."""

    def __init__(self, out_dir: str | Path) -> None:
        self.out_dir = Path(out_dir)
        self.jsonl = self.out_dir / "results.jsonl"
        self.csv = self.out_dir / "results.csv"

    def load(self) -> dict[str, dict[str, Any]]:
        """Records by run id (last one wins); torn lines skipped."""
        out: dict[str, dict[str, Any]] = {}
        if not self.jsonl.exists():
            return out
        with self.jsonl.open("rb") as f:
            for line in f:
                if not line.endswith(b"\n"):
                    break  # torn final write
                try:
                    rec = json.loads(line)
                except json.JSONDecodeError:
                    continue
                if isinstance(rec, dict) and "run_id" in rec:
                    out[rec["run_id"]] = rec
        return out

    def append(self, records: Iterable[dict[str, Any]]) -> None:
        """Append records durably (one line each, flushed and synced)."""
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self._repair_tail()
        with self.jsonl.open("ab") as f:
            for rec in records:
                line = json.dumps({k: _clean(v) for k, v in rec.items()}, allow_nan=False)
                f.write(line.encode() + b"\n")
                f.flush()
                os.fsync(f.fileno())

    def _repair_tail(self) -> None:
        """Terminate a torn last line so that the next record starts on its own line."""
        if not self.jsonl.exists() or self.jsonl.stat().st_size == 0:
            return
        with self.jsonl.open("rb+") as f:
            f.seek(-1, os.SEEK_END)
            if f.read(1) != b"\n":
                f.write(b"\n")

    def write_csv(self, records: list[dict[str, Any]]) -> None:
        """Write ``results.csv`` (columns: union of the record keys, first-seen order)."""
        columns: list[str] = []
        for rec in records:
            columns += [k for k in rec if k not in columns]
        tmp = self.csv.with_suffix(".csv.tmp")
        try:
            with tmp.open("w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=columns, restval="")
                w.writeheader()
                for rec in records:
                    w.writerow({k: "" if v is None else v for k, v in rec.items()})
            os.replace(tmp, self.csv)
        except OSError as err:
            raise HybridVSError(f"cannot write {self.csv}: {err.strerror}") from None
