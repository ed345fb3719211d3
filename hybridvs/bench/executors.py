"""Where chunks run: in this process, on a local process pool, or on Ray.

Every executor maps :func:`hybridvs.bench.execute.run_chunk` over chunks and yields each
chunk's records as soon as that chunk finishes (completion order), so the caller can store them
immediately. Workers build their own backends; nothing but the (picklable) chunk crosses the
process boundary.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, Protocol

from hybridvs.bench.execute import run_chunk
from hybridvs.bench.plan import Chunk
from hybridvs.errors import HybridVSError

Records = list[dict[str, Any]]


class Executor(Protocol):
    """Runs chunks, yielding ``(chunk, records)`` in completion order."""

    name: str

    def run(self, chunks: list[Chunk]) -> Iterator[tuple[Chunk, Records]]:
        """Execute every chunk."""
        ...


def _pool_context() -> mp.context.BaseContext:
    """``forkserver`` where available (no inherited threads or MuJoCo/GL state), else
    ``spawn``."""
    methods = mp.get_all_start_methods()
    return mp.get_context("forkserver" if "forkserver" in methods else "spawn")


class InlineExecutor:
    """Runs chunks one after the other in this process (``--jobs 1``)."""

    name = "inline"

    def run(self, chunks: list[Chunk]) -> Iterator[tuple[Chunk, Records]]:
        for chunk in chunks:
            yield chunk, run_chunk(chunk)


class LocalExecutor:
    """A :class:`~concurrent.futures.ProcessPoolExecutor` of ``jobs`` workers.

    At most ``2 * jobs`` chunks are in flight, so an interrupt cancels the rest cheaply.
    """

    name = "local"

    def __init__(self, jobs: int) -> None:
        if jobs < 1:
            raise HybridVSError(f"--jobs must be >= 1, got {jobs}")
        self.jobs = jobs

    def run(self, chunks: list[Chunk]) -> Iterator[tuple[Chunk, Records]]:
        pending = list(reversed(chunks))
        env = os.environ.get("OMP_NUM_THREADS")
        os.environ.setdefault("OMP_NUM_THREADS", "1")  # one BLAS thread per worker
        try:
            with ProcessPoolExecutor(self.jobs, mp_context=_pool_context()) as pool:
                running: dict[Future[Records], Chunk] = {}
                try:
                    while pending or running:
                        while pending and len(running) < 2 * self.jobs:
                            c = pending.pop()
                            running[pool.submit(run_chunk, c)] = c
                        done, _ = wait(running, return_when=FIRST_COMPLETED)
                        for fut in done:
                            chunk = running.pop(fut)
                            yield chunk, fut.result()
                except BaseException:
                    for fut in running:
                        fut.cancel()
                    pool.shutdown(wait=False, cancel_futures=True)
                    raise
        finally:
            if env is None:
                os.environ.pop("OMP_NUM_THREADS", None)


class RayExecutor:
    """Chunks as Ray tasks (one CPU each): a new local Ray instance with ``jobs`` CPUs, or the
    cluster at ``address``. Ray is imported only here (``pip install 'hybridvs[ray]'``)."""

    name = "ray"

    def __init__(self, jobs: int, address: str | None = None) -> None:
        try:
            import ray
        except ImportError:
            raise HybridVSError(
                "--executor ray needs Ray: pip install 'hybridvs[ray]' (or pip install ray)"
            ) from None
        self.ray = ray
        self.jobs = jobs
        self.address = address

    def run(self, chunks: list[Chunk]) -> Iterator[tuple[Chunk, Records]]:
        ray = self.ray
        started = not ray.is_initialized()
        if started:
            kwargs: dict[str, Any] = {
                "include_dashboard": False,
                "log_to_driver": False,
                "configure_logging": False,
            }
            if self.address:
                kwargs["address"] = self.address
            else:
                kwargs["num_cpus"] = self.jobs
            try:
                ray.init(**kwargs)
            except Exception as err:  # ray raises ConnectionError, RuntimeError, ...
                raise HybridVSError(
                    f"cannot start or join Ray ({self.address or 'local'}): {err}"
                ) from None
        try:
            remote = ray.remote(num_cpus=1, max_retries=0)(run_chunk)
            pending = list(reversed(chunks))
            running: dict[Any, Chunk] = {}
            limit = 2 * max(1, int(ray.cluster_resources().get("CPU", self.jobs)))
            try:
                while pending or running:
                    while pending and len(running) < limit:
                        c = pending.pop()
                        running[remote.remote(c)] = c
                    done, _ = ray.wait(list(running), num_returns=1)
                    for ref in done:
                        chunk = running.pop(ref)
                        yield chunk, ray.get(ref)
            except BaseException:
                for ref in running:
                    ray.cancel(ref, force=True)
                raise
        finally:
            if started:
                ray.shutdown()


def make_executor(name: str, jobs: int, address: str | None = None) -> Executor:
    """``"local"`` (inline when ``jobs == 1``) or ``"ray"``."""
    if name == "local":
        return InlineExecutor() if jobs == 1 else LocalExecutor(jobs)
    if name == "ray":
        return RayExecutor(jobs, address)
    raise HybridVSError(f"unknown executor {name!r}; use local or ray")
