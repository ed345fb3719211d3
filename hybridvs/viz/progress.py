"""A small progress bar on stderr for long runs and sweeps (no dependency).

The bar is drawn only when stderr is a terminal and the ``CI`` environment variable is not set;
otherwise every call is a no-op. It redraws at most every :data:`MIN_INTERVAL_S` seconds, so
calling :meth:`Progress.update` once per iteration costs about one clock read.

Use it around a loop::

    with Progress(total=scenario.max_iterations, label="jpc") as bar:
        run_scenario(scenario, on_iteration=bar.on_iteration)
"""

from __future__ import annotations

import os
import sys
import time
from typing import Any, TextIO

#: Smallest time between two redraws (s).
MIN_INTERVAL_S = 0.1
#: Width of the bar in characters.
WIDTH = 30


def progress_enabled(stream: TextIO | None = None) -> bool:
    """Whether a bar should be drawn on ``stream`` (default stderr): a TTY and not on CI.

    Args:
        stream: The output stream.

    Returns:
        ``True`` when the stream is an interactive terminal and ``CI`` is unset.
    """
    stream = sys.stderr if stream is None else stream
    if os.environ.get("CI"):
        return False
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # closed or not a real file
        return False


def format_bar(done: int, total: int, elapsed_s: float, label: str = "", width: int = WIDTH) -> str:
    """One line ``label [#####-----] done/total  rate it/s  eta``.

    Args:
        done: Steps completed.
        total: Total steps (``<= 0``: unknown, no bar or ETA).
        elapsed_s: Time since the start.
        label: Text in front of the bar.
        width: Bar width in characters.

    Returns:
        The line, without a newline.
    """
    rate = done / elapsed_s if elapsed_s > 0 else 0.0
    head = f"{label} " if label else ""
    if total > 0:
        frac = min(max(done / total, 0.0), 1.0)
        fill = round(frac * width)
        eta = (total - done) / rate if rate > 0 else float("nan")
        eta_text = f"eta {eta:5.1f}s" if rate > 0 else "eta   ?"
        return (
            f"{head}[{'#' * fill}{'-' * (width - fill)}] {done}/{total} {rate:7.1f} it/s {eta_text}"
        )
    return f"{head}{done} it {rate:7.1f} it/s {elapsed_s:6.1f}s"


class Progress:
    """A stderr progress bar, silent when not interactive (see the module docstring).

    Attributes:
        total: Expected number of steps (``<= 0`` when unknown).
        label: Text in front of the bar.
        done: Steps completed so far.
        enabled: Whether anything is drawn.
    """

    def __init__(
        self,
        total: int,
        label: str = "",
        *,
        stream: TextIO | None = None,
        enabled: bool | None = None,
    ) -> None:
        """Create a bar.

        Args:
            total: Expected number of steps (``<= 0`` when unknown).
            label: Text in front of the bar.
            stream: Output stream (default stderr).
            enabled: Force drawing on or off; ``None`` decides with :func:`progress_enabled`.
        """
        self.total = int(total)
        self.label = label
        self.stream = sys.stderr if stream is None else stream
        self.enabled = progress_enabled(self.stream) if enabled is None else enabled
        self.done = 0
        self._start = time.perf_counter()
        self._last = -float("inf")

    def update(self, n: int = 1) -> None:
        """Advance by ``n`` steps (redraw at most every :data:`MIN_INTERVAL_S`).

        Args:
            n: Number of steps done since the last call.
        """
        self.done += n
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self._last >= MIN_INTERVAL_S or self.done >= self.total > 0:
            self._last = now
            self._draw(now)

    def on_iteration(self, k: int, *_: Any) -> None:
        """Runner callback ``on_iteration(k, obs, out)``: sets the count to ``k + 1``."""
        self.update(k + 1 - self.done)

    def _draw(self, now: float) -> None:
        line = format_bar(self.done, self.total, now - self._start, self.label)
        self.stream.write(f"\r{line}\x1b[K")
        self.stream.flush()

    def close(self) -> None:
        """Draw the final state and end the line (nothing when disabled)."""
        if self.enabled:
            self._draw(time.perf_counter())
            self.stream.write("\n")
            self.stream.flush()
            self.enabled = False

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
