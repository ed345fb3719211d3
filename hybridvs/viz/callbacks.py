"""Combining the runner's per-iteration callbacks (viewer, progress bar) into one."""

from __future__ import annotations

from collections.abc import Callable

from hybridvs.backends.base import Observation
from hybridvs.laws.base import LawOutput

IterationCallback = Callable[[int, Observation, LawOutput], None]


def chain_callbacks(*callbacks: IterationCallback | None) -> IterationCallback | None:
    """One ``on_iteration(k, obs, out)`` calling each non-``None`` callback in order.

    Args:
        callbacks: Callbacks, ``None`` entries are skipped.

    Returns:
        ``None`` when there is none (the runner then pays nothing), the callback itself when
        there is one, else a function calling them all.
    """
    active = [cb for cb in callbacks if cb is not None]
    if not active:
        return None
    if len(active) == 1:
        return active[0]

    def chained(k: int, obs: Observation, out: LawOutput) -> None:
        for cb in active:
            cb(k, obs, out)

    return chained
