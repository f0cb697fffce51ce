"""Keep numpy's BLAS to one thread while the Rust core's threads simulate.

The diagnosis alternates batches of simulations on the core's rayon threads (all cores) with
small dense linear algebra in scipy (the trust-region solver's SVD of a tall Jacobian). A
threaded BLAS (OpenBLAS) leaves its worker threads spin-waiting after every call, and on a
machine with few cores they take those cores from the simulation threads: on ex06, 2 cores,
40 % of the profile's samples were OpenBLAS's ``blas_thread_server`` and the case took 44 s
against 24 s with one BLAS thread. One thread is also ample for matrices of this size.
``threadpoolctl`` (a kept library) sets the limit for the duration of a call and restores it.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

from threadpoolctl import threadpool_limits

__all__ = ["single_threaded_blas"]


@contextlib.contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Within the block, every loaded BLAS library (OpenBLAS, MKL, BLIS) uses one thread."""
    with threadpool_limits(limits=1, user_api="blas"):
        yield
