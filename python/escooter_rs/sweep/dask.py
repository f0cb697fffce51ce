"""Dask scale-out of design sweeps: an executor that runs batches of work on a cluster.

It is given the work as a callable ``work(design, k, n_threads)`` — the sweep
passes :func:`escooter_rs.sweep.run.run_batch`, the very function the local
sweep runs — so its rows are the local rows bit for bit (same seed, same
realisation indices; the Rust engine's results do not depend on the thread
count). Batches come back in completion order and are persisted as they arrive.

Dask is optional: nothing here is imported unless a client or scheduler is given.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any

from .._extras import require
from ..errors import ParameterError

__all__ = ["connect", "run_batches"]


def _distributed() -> Any:
    return require("distributed", "Dask scale-out (--scheduler)")


def connect(scheduler: str, *, timeout_s: float = 5.0) -> Any:
    """A ``distributed.Client`` for ``tcp://HOST:PORT``; a scheduler that does not
    answer within ``timeout_s`` is a ParameterError (before any work starts)."""
    distributed = _distributed()
    if not isinstance(scheduler, str) or "://" not in scheduler:
        raise ParameterError(
            f"invalid scheduler address {scheduler!r}: expected tcp://HOST:PORT",
            "scheduler",
            repr(scheduler),
            "tcp://HOST:PORT",
        )
    try:
        return distributed.Client(scheduler, timeout=f"{float(timeout_s)}s", set_as_default=False)
    except (OSError, TimeoutError) as e:
        raise ParameterError(
            f"the Dask scheduler at {scheduler} did not answer within {timeout_s:g} s ({type(e).__name__}: {e})",
            "scheduler",
            scheduler,
            "a running dask scheduler",
        ) from None


def _indexed(
    work: Callable[[Any, int, int | None], Any], design: Any, k: int, n_threads: int | None
) -> tuple[int, Any]:
    return k, work(design, k, n_threads)


def run_batches(
    client: Any,
    work: Callable[[Any, int, int | None], Any],
    design: Any,
    batches: Sequence[int],
    *,
    n_threads: int | None = None,
) -> Iterator[tuple[int, Any]]:
    """Run ``work(design, k, n_threads)`` for each ``k`` in ``batches`` on the cluster;
    yields (batch index, result) as they complete."""
    distributed = _distributed()
    if not batches:
        return
    # The design is sent once and shared by every task (it holds the base model and road).
    design_future = client.scatter(design, broadcast=True)
    # pure=False: a batch is cheap to describe but must not be deduplicated across sweeps
    # that differ only in objects Dask would hash the same way.
    futures = [
        client.submit(
            _indexed,
            work,
            design_future,
            int(k),
            n_threads,
            pure=False,
            key=f"escooter-batch-{design.fingerprint()[:16]}-{k}",
        )
        for k in batches
    ]
    try:
        for fut in distributed.as_completed(futures, loop=client.loop):
            yield fut.result()
    finally:
        for fut in futures:
            fut.cancel()
